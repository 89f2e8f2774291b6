"""A stuck-robot recovery around any policy: when the robot has hardly moved for a while, turn it in place
towards the goal's bearing, then hand control back (as move_base's rotate recovery does for a local planner).

A learned policy can settle into a deadlock: in front of an obstacle with the goal (or the route's waypoint) off
to one side, it turns a little left, a little right, and never drives (docs/recovery.md).  The
recovery watches only the 24-value state the policy sees, so it runs alike in-process (``evaluate --recovery``)
and behind ROS (``test.launch recovery:=true``):

* stuck: over the last ``window`` steps the state's measured forward speed averaged under ``min_speed``;
* then, unless the goal's bearing is already within ``align_angle``, the action is replaced by a turn in place
  (v = 0, omega = +-omega_max) towards it, until the bearing is within ``align_angle`` or ``max_turn_steps``
  have passed;
* the watch then starts afresh, so the policy has ``window`` steps before the next recovery.

The policy still acts on every state during a turn (its history stays unbroken); only its command is replaced.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any, Deque

import numpy as np

from ..config import require_ints
from .config import EnvConfig
from .state import ANGLE, LINEAR_VELOCITY


@dataclass(frozen=True)
class RecoveryConfig:
    """When a robot counts as stuck, and how it turns."""

    window: int = 40
    """Steps over which the forward speed is averaged (40 steps: 4 s at the 0.1 s control period)."""
    min_speed: float = 0.04
    """The robot is stuck when its mean measured forward speed over ``window`` steps is below this, m/s."""
    align_angle: float = 0.3
    """The turn ends when the goal's bearing is within this of straight ahead, rad."""
    max_turn_steps: int = 70
    """The turn ends after this many steps in any case (70 steps: a full turn at 1 rad/s and 0.1 s a step)."""

    def __post_init__(self) -> None:
        require_ints(self, (("window", 1), ("max_turn_steps", 1)))
        if not 0.0 <= self.min_speed < math.inf:
            raise ValueError("min_speed must be >= 0 m/s and finite, got %r" % (self.min_speed,))
        if not 0.0 < self.align_angle < math.pi:
            raise ValueError("align_angle must be in (0, pi) rad, got %r" % (self.align_angle,))


class StuckRecovery:
    """One robot's recovery state: feed it every state and the policy's action with :meth:`filter`."""

    def __init__(self, config: RecoveryConfig = None, env_config: EnvConfig = None) -> None:
        self.config = config or RecoveryConfig()
        self.env_config = env_config or EnvConfig()
        self._speeds: Deque[float] = deque(maxlen=int(self.config.window))
        self._turn_steps = 0
        self.turning = False
        """True while a recovery turn replaces the policy's actions."""
        self.recoveries = 0
        """Recovery turns started since the last :meth:`reset` (a stuck robot already facing the goal gets none)."""

    def reset(self) -> None:
        """Forget the watch (a new episode)."""
        self._speeds.clear()
        self._turn_steps = 0
        self.turning = False
        self.recoveries = 0

    def filter(self, state: Any, action: Any) -> np.ndarray:
        """The action to send for ``state`` (the 24-value state the policy saw): the policy's ``action``, or a
        turn in place towards the goal while recovering."""
        state = np.asarray(state, dtype=np.float64)
        self._speeds.append(float(state[LINEAR_VELOCITY]) * self.env_config.v_max)
        bearing = float(state[ANGLE]) * 2.0 * math.pi - math.pi  # the state's (phi + pi) / (2 pi), undone
        if not self.turning and len(self._speeds) == self._speeds.maxlen \
                and sum(self._speeds) / len(self._speeds) < self.config.min_speed:
            self._speeds.clear()  # a robot already facing the goal gets no turn, and a fresh window
            if abs(bearing) > self.config.align_angle:
                self.turning = True
                self._turn_steps = 0
                self.recoveries += 1
        if self.turning:
            if abs(bearing) <= self.config.align_angle or self._turn_steps >= self.config.max_turn_steps:
                self.turning = False
                self._speeds.clear()
            else:
                self._turn_steps += 1
                return np.array([-1.0, 1.0 if bearing > 0.0 else -1.0])
        return np.asarray(action, dtype=np.float64)
