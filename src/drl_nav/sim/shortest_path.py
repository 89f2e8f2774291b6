"""Shortest collision-free paths on an occupancy grid: the one routine behind SPL and the path-distance reward.

:func:`distance_field` gives, for every cell, the 8-connected path length to one goal cell (moves cost 1 or
sqrt 2 cells; corners may be cut, as in the simulator's reachability test).  Evaluation reads one cell of it
(:func:`shortest_path_length`, the reference path of SPL, on the full-resolution map); the training reward reads
the whole field on a coarser grid (:class:`drl_nav.env.path_distance.PathDistance`).  Both inflate the map by the
robot radius (:func:`drl_nav.sim.geometry.inflate`), so a free cell is one where the footprint's centre may stand.
"""
from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from . import _raycast_c
from .geometry import inflate
from .occupancy import OccupancyGrid

_SQRT2 = math.sqrt(2.0)


def distance_field(free: np.ndarray, goal_rc: Sequence[int], cell: float = 1.0,
                   weights: Optional[np.ndarray] = None) -> np.ndarray:
    """Per cell, the 8-connected path length through ``free`` cells to ``goal_rc``, in units of ``cell``
    (``inf``: no path).  ``cell``: the side of one cell (m, or 1.0 for lengths in cells).  ``weights`` (same
    shape, each >= 1): a move's length is multiplied by the weight of the cell it leaves, so that a path
    keeps away from costly cells (:mod:`drl_nav.env.global_path`); None: every weight is 1.

    The compiled fast path (``shortest_path.c``: Dijkstra with a bucket queue, five to ten times faster) runs
    when the library is built; without it, or with ``DRL_NAV_PURE_PYTHON=1``, a vectorised Bellman-Ford in
    numpy gives the same doubles bit for bit (both reach the one fixed point of "a cell's length is its
    cheapest neighbour's plus the move's cost").  Every sweep relaxes each cell from its 8 neighbours, until
    nothing changes (a shortest path visits a cell at most once, so at most one sweep per cell).  A sweep
    changes a cell only through a neighbour that changed in the sweep before, so each sweep relaxes just the
    box around the last sweep's changes: the same values as relaxing the whole grid, in a third of the time.
    A move's cost depends only on the cell it leaves and on whether it is diagonal, so a sweep takes the
    nearest of the four straight and of the four diagonal neighbours first and adds that move's cost once:
    since rounding is monotonic, ``min(a, b) + cost`` is exactly ``min(a + cost, b + cost)``.
    """
    height, width = free.shape
    if not (0 <= int(goal_rc[0]) < height and 0 <= int(goal_rc[1]) < width):
        raise ValueError("goal cell %r is not on the %d x %d grid" % (tuple(goal_rc), height, width))
    goal = (int(goal_rc[0]) + 1, int(goal_rc[1]) + 1)  # on the grid padded with a ring of blocked cells
    # The cost of a straight and of a diagonal move out of each cell; inf out of a blocked cell, which therefore
    # stays at inf (the goal keeps its 0, since no candidate is below it).
    straight = np.full((height + 2, width + 2), np.inf)
    diagonal = np.full((height + 2, width + 2), np.inf)
    scale = np.ones(free.shape) if weights is None else np.asarray(weights, dtype=np.float64)
    straight[1:-1, 1:-1] = np.where(free, cell * scale, np.inf)
    diagonal[1:-1, 1:-1] = np.where(free, (cell * _SQRT2) * scale, np.inf)
    compiled = _raycast_c.distance_field_function()
    if compiled is not None:
        field = np.empty_like(straight)
        status = compiled(straight.ctypes.data, diagonal.ctypes.data, height + 2, width + 2,
                          goal[0] * (width + 2) + goal[1], field.ctypes.data)
        if status == -1:
            raise MemoryError("distance_field: no memory for a %d x %d grid" % (height, width))
        if status == 0:
            return field[1:-1, 1:-1].copy()
        # else -2: costs the bucket queue does not take (0, or spanning millions of buckets): the numpy path
    return _swept_distance_field(straight, diagonal, goal)


def _swept_distance_field(straight: np.ndarray, diagonal: np.ndarray, goal: Tuple[int, int]) -> np.ndarray:
    """:func:`distance_field` in numpy, from the costs of the moves out of each cell of the padded grid and the
    goal's padded cell (see there)."""
    height, width = straight.shape[0] - 2, straight.shape[1] - 2
    dist = np.full_like(straight, np.inf)
    r, c = goal
    dist[r, c] = 0.0
    # [r0, r1) x [c0, c1): the box (padded coordinates) of the cells the next sweep may change.
    r0, r1, c0, c1 = max(r - 1, 1), min(r + 2, height + 1), max(c - 1, 1), min(c + 2, width + 1)
    for _ in range(max(4 * (height + width), height * width)):
        old = dist[r0:r1, c0:c1]
        # Rows r0 - 1 .. r1: the nearer of each cell's left and right neighbours.
        sideways = np.minimum(dist[r0 - 1:r1 + 1, c0 - 1:c1 - 1], dist[r0 - 1:r1 + 1, c0 + 1:c1 + 1])
        best = np.minimum(dist[r0 - 1:r1 - 1, c0:c1], dist[r0 + 1:r1 + 1, c0:c1])
        np.minimum(best, sideways[1:-1], out=best)
        best += straight[r0:r1, c0:c1]
        corner = np.minimum(sideways[:-2], sideways[2:])
        corner += diagonal[r0:r1, c0:c1]
        np.minimum(best, corner, out=best)
        np.minimum(best, old, out=best)
        changed = best != old
        if not changed.any():
            break
        rows = np.flatnonzero(changed.any(axis=1))
        cols = np.flatnonzero(changed.any(axis=0))
        old[...] = best
        r0, r1 = max(r0 + rows[0] - 1, 1), min(r0 + rows[-1] + 2, height + 1)
        c0, c1 = max(c0 + cols[0] - 1, 1), min(c0 + cols[-1] + 2, width + 1)
    return dist[1:-1, 1:-1].copy()


def grid_path_length(free: np.ndarray, start_rc: Sequence[int], goal_rc: Sequence[int]) -> float:
    """Length in cells of the shortest 8-connected path through ``free`` cells (``inf`` if none, or if an end
    is off the grid or not free)."""
    height, width = free.shape
    for r, c in (start_rc, goal_rc):
        if not (0 <= r < height and 0 <= c < width) or not free[r, c]:
            return math.inf
    return float(distance_field(free, goal_rc)[tuple(start_rc)])


def shortest_path_length(
    blocked: np.ndarray, grid: OccupancyGrid, robot_radius: float,
    start_xy: Sequence[float], goal_xy: Sequence[float], goal_tolerance: float = 0.0,
) -> float:
    """Shortest collision-free path from ``start_xy`` to within ``goal_tolerance`` of ``goal_xy``, m.

    ``blocked`` is the episode's blocked grid (boxes included) on ``grid``'s cells.  The length is the
    grid path between the two cells' centres, plus the straight stubs from the exact start and goal
    points to those centres, minus the goal tolerance (the episode ends that far from the goal);
    ``inf`` when the goal cannot be reached.
    """
    free = ~inflate(blocked, robot_radius / grid.resolution)
    start_rc = grid.world_to_cell(start_xy[0], start_xy[1])
    goal_rc = grid.world_to_cell(goal_xy[0], goal_xy[1])
    cells = grid_path_length(free, start_rc, goal_rc)
    if not math.isfinite(cells):
        return math.inf
    sx, sy = grid.cell_center(*start_rc)
    gx, gy = grid.cell_center(*goal_rc)
    stubs = math.hypot(start_xy[0] - sx, start_xy[1] - sy) + math.hypot(goal_xy[0] - gx, goal_xy[1] - gy)
    return max(cells * grid.resolution + stubs - goal_tolerance, 0.0)
