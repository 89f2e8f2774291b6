"""Footprint clearance along a trajectory: how close the robot's edge came to any obstacle."""
from __future__ import annotations

import math

import numpy as np

from ...sim.geometry import disc_clearance, distance_to_blocked
from ...sim.occupancy import OccupancyGrid


def min_footprint_clearance(
    blocked: np.ndarray, grid: OccupancyGrid, robot_radius: float, xs: np.ndarray, ys: np.ndarray
) -> float:
    """min over the points of (distance from the centre to the nearest blocked square - radius), m.

    Exact (:func:`drl_nav.sim.geometry.disc_clearance`, cells beyond the map count as blocked), but
    measured only at the few points a distance transform cannot rule out: a cell's centre-to-centre
    distance d (cells) to the nearest blocked cell bounds the exact distance of any point in it to
    [d - sqrt 2, d + sqrt 2 / 2] cells.  0 means touching; the simulator never lets it go below.
    """
    xs = np.asarray(xs, dtype=np.float64)
    ys = np.asarray(ys, dtype=np.float64)
    if xs.size == 0:
        return math.inf
    res = grid.resolution
    coarse = distance_to_blocked(blocked)
    cols = np.clip(np.floor((xs - grid.origin[0]) / res).astype(int), 0, grid.width - 1)
    rows = np.clip(np.floor((ys - grid.origin[1]) / res).astype(int), 0, grid.height - 1)
    centre_cells = coarse[rows, cols]
    lower = (centre_cells - math.sqrt(2.0)) * res
    upper = float(((centre_cells + math.sqrt(2.0) / 2.0) * res).min())
    origin = (grid.origin[0], grid.origin[1])
    best = math.inf
    for k in np.nonzero(lower <= upper)[0]:
        best = min(best, disc_clearance(blocked, res, origin, float(xs[k]), float(ys[k]), upper + res))
    return best - robot_radius
