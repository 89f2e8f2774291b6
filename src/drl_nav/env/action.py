"""Agent action in [-1, 1]^2 -> velocity command (v, omega); the one mapping both the node and NavEnv use."""
from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from .config import EnvConfig

ACTION_SIZE = 2
"""Length of an action: (linear, angular), each in [-1, 1]."""


class VelocityCommand(NamedTuple):
    """A velocity command: v in m/s, omega in rad/s; ``valid`` is False when the action was not finite."""

    v: float
    omega: float
    valid: bool


def action_to_velocity(action: Any, config: EnvConfig) -> VelocityCommand:
    """Map an action to v = (a0 + 1) / 2 * v_max (m/s) and omega = a1 * omega_max (rad/s).

    Each component is clipped to [-1, 1] first.  An action with a NaN or infinite component
    (a diverged network) stops the robot (v = omega = 0) and comes back with ``valid=False``.
    """
    a = np.asarray(action, dtype=np.float64).reshape(-1)
    if a.size != ACTION_SIZE:
        raise ValueError("action must have %d components (linear, angular), got shape %s"
                         % (ACTION_SIZE, np.shape(action)))
    if not np.all(np.isfinite(a)):
        return VelocityCommand(0.0, 0.0, False)
    linear, angular = np.clip(a, -1.0, 1.0)
    v = (linear + 1.0) / 2.0 * config.v_max
    return VelocityCommand(float(v), float(angular * config.omega_max), True)
