"""How soon a mover will pass too close to the robot, if both go on as they move now: the training-only mover term.

Movers that do not see the robot (no ``robot_gap``) run into a robot standing in their way, and that is the
robot's collision.  The laser shows where a mover is, not where it is going, so the -100 of the collision comes
late and rarely.  The mover term charges every step on which some mover will come within ``clearance`` m of
the footprint inside ``horizon`` seconds, robot and mover going on at their present velocities, the more the
sooner: ``1 - t / horizon``, where ``t`` is when the first mover comes that close (0 while one is).  It reads
the movers from the simulator, privileged information used in the training reward only
(:class:`drl_nav.env.shaping.TrainingReward`); the agents never see it.
"""
from __future__ import annotations

import math

import numpy as np


def mover_threat(robot_x: float, robot_y: float, robot_yaw: float, robot_v: float, robot_radius: float,
                 shapes: np.ndarray, velocity: np.ndarray, horizon: float, clearance: float) -> float:
    """The threat in [0, 1] (see the module docstring); ``shapes`` rows ``cx, cy, hx, hy, r`` (a box's half
    sides and rounding, or a disc's radius) and ``velocity`` rows ``vx, vy`` are the movers' (map frame, m and
    m/s).  A box counts as the disc round it."""
    if len(shapes) == 0:
        return 0.0
    p = shapes[:, :2] - (robot_x, robot_y)
    u = velocity - (robot_v * math.cos(robot_yaw), robot_v * math.sin(robot_yaw))
    reach = robot_radius + np.hypot(shapes[:, 2], shapes[:, 3]) + shapes[:, 4] + clearance
    # The first time t >= 0 at which |p + u t| = reach: a root of uu t^2 + 2 pu t + pp - reach^2.
    uu = np.einsum("ij,ij->i", u, u)
    pu = np.einsum("ij,ij->i", p, u)
    inside = np.einsum("ij,ij->i", p, p) - reach * reach
    discriminant = pu * pu - uu * inside
    with np.errstate(divide="ignore", invalid="ignore"):
        enter = np.where(inside <= 0.0, 0.0,
                         np.where((pu < 0.0) & (discriminant >= 0.0) & (uu > 1e-12),
                                  (-pu - np.sqrt(np.maximum(discriminant, 0.0))) / uu, np.inf))
    soonest = float(enter.min())
    return 0.0 if soonest >= horizon else 1.0 - soonest / horizon
