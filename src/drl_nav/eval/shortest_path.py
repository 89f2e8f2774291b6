"""The shortest collision-free path that SPL compares against: 8-connected A* on the inflated map.

The map (with the episode's boxes) is inflated by the robot radius (:func:`drl_nav.sim.geometry.inflate`),
so a free cell is one where the footprint's centre may stand.  Moves go to the 8 neighbours (cost 1 or
sqrt 2 cells, corners may be cut, as in the simulator's reachability test); the heuristic is the octile
distance, which is exact on an empty grid, so A* returns the optimal 8-connected length.
"""
from __future__ import annotations

import heapq
import math
from typing import Sequence, Tuple

import numpy as np

from ..sim.geometry import inflate
from ..sim.occupancy import OccupancyGrid

_SQRT2 = math.sqrt(2.0)
_MOVES = ((-1, -1, _SQRT2), (-1, 0, 1.0), (-1, 1, _SQRT2), (0, -1, 1.0), (0, 1, 1.0),
          (1, -1, _SQRT2), (1, 0, 1.0), (1, 1, _SQRT2))


def octile_distance(a_rc: Tuple[int, int], b_rc: Tuple[int, int]) -> float:
    """Length in cells of the shortest 8-connected path between two cells of an empty grid."""
    dr, dc = abs(a_rc[0] - b_rc[0]), abs(a_rc[1] - b_rc[1])
    return max(dr, dc) + (_SQRT2 - 1.0) * min(dr, dc)


def astar_length(free: np.ndarray, start_rc: Tuple[int, int], goal_rc: Tuple[int, int]) -> float:
    """Length in cells of the shortest 8-connected path through ``free`` cells (``inf`` if none)."""
    height, width = free.shape
    for r, c in (start_rc, goal_rc):
        if not (0 <= r < height and 0 <= c < width) or not free[r, c]:
            return math.inf
    cost = np.full(free.shape, np.inf)
    done = np.zeros(free.shape, dtype=bool)
    cost[start_rc] = 0.0
    frontier = [(octile_distance(start_rc, goal_rc), 0.0, start_rc)]
    while frontier:
        _, g, cell = heapq.heappop(frontier)
        if cell == goal_rc:
            return g
        if done[cell]:
            continue
        done[cell] = True
        r, c = cell
        for dr, dc, step in _MOVES:
            nr, nc = r + dr, c + dc
            if 0 <= nr < height and 0 <= nc < width and free[nr, nc] and not done[nr, nc]:
                ng = g + step
                if ng < cost[nr, nc]:
                    cost[nr, nc] = ng
                    heapq.heappush(frontier, (ng + octile_distance((nr, nc), goal_rc), ng, (nr, nc)))
    return math.inf


def shortest_path_length(
    blocked: np.ndarray, grid: OccupancyGrid, robot_radius: float,
    start_xy: Sequence[float], goal_xy: Sequence[float], goal_tolerance: float = 0.0,
) -> float:
    """Shortest collision-free path from ``start_xy`` to within ``goal_tolerance`` of ``goal_xy``, m.

    ``blocked`` is the episode's blocked grid (boxes included) on ``grid``'s cells.  The length is the
    A* length between the two cells' centres, plus the straight stubs from the exact start and goal
    points to those centres, minus the goal tolerance (the episode ends that far from the goal);
    ``inf`` when the goal cannot be reached.
    """
    free = ~inflate(blocked, robot_radius / grid.resolution)
    start_rc = grid.world_to_cell(start_xy[0], start_xy[1])
    goal_rc = grid.world_to_cell(goal_xy[0], goal_xy[1])
    cells = astar_length(free, start_rc, goal_rc)
    if not math.isfinite(cells):
        return math.inf
    sx, sy = grid.cell_center(*start_rc)
    gx, gy = grid.cell_center(*goal_rc)
    stubs = math.hypot(start_xy[0] - sx, start_xy[1] - sy) + math.hypot(goal_xy[0] - gx, goal_xy[1] - gy)
    return max(cells * grid.resolution + stubs - goal_tolerance, 0.0)
