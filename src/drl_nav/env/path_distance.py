"""Path distance to the goal: the length of the shortest collision-free route, for training-time shaping.

The straight-line distance d is a poor guide behind a wall: every step of the detour makes d grow, so a
progress reward k * (d - d') punishes exactly the route that reaches the goal, and an agent learns to stop
in front of the wall.  Training may use the path distance instead: a distance field over the episode's map
(boxes included, inflated by the robot radius), computed once per episode on a coarser grid
(:func:`drl_nav.sim.shortest_path.distance_field`, the routine SPL uses too).  It is
privileged information of the simulator, used only in the training reward: the agents never see it.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..sim.geometry import coarsen_any, grid_cell, inflate, nearest_cell
from ..sim.shortest_path import distance_field


class PathDistance:
    """Path distance (m) from any point of one episode's map to its goal (see the module docstring)."""

    def __init__(self, blocked: np.ndarray, resolution: float, origin_xy: Sequence[float], goal_xy: Sequence[float],
                 robot_radius: float, cell: float = 0.1) -> None:
        factor = max(1, int(round(cell / resolution)))
        free = coarsen_any(~inflate(blocked, robot_radius / resolution), factor)
        self.cell = resolution * factor
        self.origin = (float(origin_xy[0]), float(origin_xy[1]))
        self.goal = (float(goal_xy[0]), float(goal_xy[1]))
        goal_rc = self._cell_of(*self.goal, shape=free.shape)
        free[goal_rc] = True
        self.field = distance_field(free, goal_rc, self.cell)
        # Cells the footprint's centre cannot reach (next to walls) take their nearest finite neighbour's value.
        finite = np.isfinite(self.field)
        if finite.any() and not finite.all():
            self.field = np.where(finite, self.field, self.field.ravel()[nearest_cell(finite)])

    def _cell_of(self, x: float, y: float, shape=None) -> tuple:
        return grid_cell(x, y, self.origin, self.cell, shape if shape is not None else self.field.shape)

    def __call__(self, x: float, y: float) -> float:
        """Path distance from (x, y) to the goal, m: the field interpolated bilinearly between cell centres (so
        that it changes smoothly as the robot moves), and the straight line within two cells of the goal."""
        straight = math.hypot(x - self.goal[0], y - self.goal[1])
        if straight <= 2.0 * self.cell:
            return straight
        fx = (x - self.origin[0]) / self.cell - 0.5
        fy = (y - self.origin[1]) / self.cell - 0.5
        height, width = self.field.shape
        c0 = min(max(int(math.floor(fx)), 0), width - 2)
        r0 = min(max(int(math.floor(fy)), 0), height - 2)
        tx = min(max(fx - c0, 0.0), 1.0)
        ty = min(max(fy - r0, 0.0), 1.0)
        f = self.field[r0:r0 + 2, c0:c0 + 2]
        value = (f[0, 0] * (1 - tx) + f[0, 1] * tx) * (1 - ty) + (f[1, 0] * (1 - tx) + f[1, 1] * tx) * ty
        if not math.isfinite(value):  # no route at all (cannot happen for a drawn episode): the straight line
            return straight
        return max(float(value), straight)
