"""The paper's goal test, collision test and reward (3.5) for one step.

Decisions (each is tested):

* **Swept goal test.**  The goal counts as reached when the straight segment between the
  robot's positions before and after the step passes within ``goal_tolerance`` of it, so a fast
  pass through the 0.1 m disc between two samples is not missed.  The segment is the chord of
  the step's arc; at 1 m/s and 1 rad/s over 0.1 s the arc leaves it by under 1.3 mm.
* **Collision** is the contact flag (the simulator's, or a bumper's), or, when
  ``laser_collision_range`` is set, any cleaned laser range below it (``-inf`` reads 0 m, so a
  too-close return always counts; NaN and ``+inf`` never do).
* **Collision wins** when both happen in one step: the reward is r_c and the outcome
  ``collision``.  A success must be collision-free, and the collision counts stay honest.
* The running reward ``v - |omega|`` uses the *measured* velocity after the step (odometry, or
  the simulator's twist over its last tick), the same values that enter the state.
"""
from __future__ import annotations

import math
from typing import Any, Optional, Sequence

import numpy as np

from .config import RewardConfig
from .sectors import clean_ranges


def point_to_segment_distance(point: Sequence[float], start: Sequence[float], end: Sequence[float]) -> float:
    """Distance from ``point`` to the segment ``start``-``end``, all (x, y) in m."""
    px, py = float(point[0]), float(point[1])
    ax, ay = float(start[0]), float(start[1])
    dx, dy = float(end[0]) - ax, float(end[1]) - ay
    length_sq = dx * dx + dy * dy
    t = 0.0 if length_sq == 0.0 else min(max(((px - ax) * dx + (py - ay) * dy) / length_sq, 0.0), 1.0)
    return math.hypot(px - (ax + t * dx), py - (ay + t * dy))


def goal_reached(
    previous_xy: Sequence[float], xy: Sequence[float], goal: Sequence[float], tolerance: float
) -> bool:
    """Did the step from ``previous_xy`` to ``xy`` pass within ``tolerance`` (m) of ``goal``?"""
    return point_to_segment_distance(goal, previous_xy, xy) <= tolerance


def laser_collision(scan: Any, collision_range: Optional[float]) -> bool:
    """Is any laser range below ``collision_range`` (m)?  Always False when it is ``None``."""
    if collision_range is None:
        return False
    ranges = clean_ranges(scan.ranges, float(getattr(scan, "range_min", 0.0)), float(scan.range_max))
    return bool(np.any(ranges < collision_range))


def step_reward(reached_goal: bool, collided: bool, twist: Any, config: RewardConfig) -> float:
    """r_c on collision (wins over the goal), else r_g on reaching the goal, else v - |omega| (measured)."""
    if collided:
        return float(config.collision_reward)
    if reached_goal:
        return float(config.goal_reward)
    return float(config.linear_weight * float(twist.v) - config.angular_weight * abs(float(twist.omega)))
