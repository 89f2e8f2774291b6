"""The paper's state vector (3.2), every component normalised to [0, 1].

Layout (``n_sectors`` = 20 gives the paper's 24 values)::

    [0, n)    sector minima r_i / sector_range_scale, clipped   (sector 0 = rightmost)
    n         goal distance d / goal_distance_scale, clipped
    n + 1     goal angle phi, wrapped to [-pi, pi), as (phi + pi) / (2 pi)   (0.5 = straight ahead)
    n + 2     measured linear velocity v / v_max, clipped
    n + 3     measured angular velocity (omega / omega_max + 1) / 2, clipped   (0.5 = not turning)

phi is the goal's bearing in the map frame minus the robot's yaw, so positive phi means the goal
is to the left (counter-clockwise, REP 103).
"""
from __future__ import annotations

import math
from typing import Any, Sequence, Tuple

import numpy as np

from ..sim.simulator import wrap_angle
from .config import EnvConfig

DISTANCE, ANGLE, LINEAR_VELOCITY, ANGULAR_VELOCITY = range(-4, 0)
"""Indices of the four non-laser components, counted from the end of the state."""


def state_size(config: EnvConfig) -> int:
    """Length of the state vector: the sectors plus distance, angle, v and omega (paper: 24)."""
    return config.n_sectors + 4


def goal_distance_and_angle(pose: Any, goal: Sequence[float]) -> Tuple[float, float]:
    """Distance (m) and angle (rad, in [-pi, pi), 0 = ahead, + = left) from ``pose`` to ``goal`` (x, y)."""
    dx = float(goal[0]) - float(pose.x)
    dy = float(goal[1]) - float(pose.y)
    return math.hypot(dx, dy), wrap_angle(math.atan2(dy, dx) - float(pose.yaw))


def normalise_state(
    sector_ranges: np.ndarray, distance: float, angle: float, twist: Any, config: EnvConfig
) -> np.ndarray:
    """The state vector (float32, see the module docstring) from sectors (m), goal (m, rad) and twist."""
    state = np.empty(config.n_sectors + 4, dtype=np.float64)
    state[: config.n_sectors] = np.asarray(sector_ranges, dtype=np.float64) / config.sector_range_scale
    state[DISTANCE] = distance / config.goal_distance_scale
    state[ANGLE] = (wrap_angle(angle) + math.pi) / (2.0 * math.pi)
    state[LINEAR_VELOCITY] = float(twist.v) / config.v_max
    state[ANGULAR_VELOCITY] = (float(twist.omega) / config.omega_max + 1.0) / 2.0
    return np.clip(state, 0.0, 1.0).astype(np.float32)
