"""Placing an episode's movers: shapes, speeds, headings, patrol routes, clear of everything.

Every draw comes from the movers' own generator (see :mod:`drl_nav.sim.movers`).
"""
from __future__ import annotations

import math
from typing import List, Optional, Tuple

import numpy as np

from .mover_config import _PATROL, MIXED, MOTIONS, MoverPlacementError, MoversConfig, Region
from .movers import MovingObstacles, StaticObstacles, _pair_hits

PLACEMENT_TRIES = 300
"""Positions tried per mover (and per patrol waypoint) before placement gives up."""
MIN_LEG = 1.0
"""Shortest patrol leg, m."""


def place_movers(config: MoversConfig, rng: np.random.Generator, static: StaticObstacles, region: Region,
                 keep_out: np.ndarray, dt: float) -> MovingObstacles:
    """Draw ``config.count`` movers in ``region``, clear of walls, boxes, the keep-out discs
    ``(x, y, radius)`` and each other; patrol routes are drawn with straight, clear legs."""
    n = config.count
    _check_region_meets_map(static, region)
    keep_out = np.asarray(keep_out, dtype=np.float64).reshape(-1, 3)
    shapes = np.zeros((n, 5))
    velocity = np.zeros((n, 2))
    motions = np.zeros(n, dtype=np.intp)
    routes: List[Optional[np.ndarray]] = [None] * n
    for k in range(n):
        no_room = no_route = 0  # tries whose shape did not fit in the region; patrol tries with no route
        for _ in range(PLACEMENT_TRIES):
            shape = _draw_shape(config, rng)
            motion = _draw_motion(config, rng)
            speed = float(rng.uniform(*config.speed_range))
            xy = _draw_point(rng, region, shape)
            if xy is None:
                no_room += 1
                continue
            if not _clear(static, keep_out, shape, xy, shapes[:k], config.spacing):
                continue
            if motion == _PATROL:
                route = _draw_route(config, rng, static, region, keep_out, shape, xy)
                if route is None:
                    no_route += 1
                    continue
                routes[k] = route
                heading = math.atan2(route[1, 1] - xy[1], route[1, 0] - xy[0])
            else:
                heading = _draw_heading(config, rng)
            shapes[k] = (xy[0], xy[1], shape[0], shape[1], shape[2])
            velocity[k] = (speed * math.cos(heading), speed * math.sin(heading))
            motions[k] = motion
            break
        else:
            raise MoverPlacementError(_placement_failure(config, k, no_room, no_route))
    order = np.argsort(motions, kind="stable")  # grouped by motion model (see MovingObstacles)
    return MovingObstacles(config, rng, static, region, keep_out, dt, shapes[order], velocity[order], motions[order],
                           [routes[k] for k in order])


def _check_region_meets_map(static: StaticObstacles, region: Region) -> None:
    """Raise :class:`MoverPlacementError` naming the key when ``region`` misses the map altogether."""
    height, width = static.blocked.shape
    x0, y0 = static.origin_xy
    x1, y1 = x0 + width * static.resolution, y0 + height * static.resolution
    if not (region[0] < x1 and region[2] > x0 and region[1] < y1 and region[3] > y0):
        raise MoverPlacementError("key 'scenario.movers.region': %s lies outside the map (x %g..%g m, y %g..%g m)"
                                  % (list(region), x0, x1, y0, y1))


def _placement_failure(config: MoversConfig, k: int, no_room: int, no_route: int) -> str:
    """Why mover ``k`` could not be placed, and what to change."""
    if no_room == PLACEMENT_TRIES:
        why = "every shape drawn was wider or taller than movers.region"
    elif no_route:
        why = ("%d of them found a clear spot for a patrol mover but no route from it (%d waypoints in movers.region "
               "joined by straight legs of at least %g m, clear of the map, the start and the goal)"
               % (no_route, config.patrol_points, MIN_LEG))
    else:
        why = "none was clear of the map, the start, the goal and the other movers"
    return ("cannot place mover %d of %d in %d tries: %s; lower movers.count or the sizes, or widen movers.region"
            % (k + 1, config.count, PLACEMENT_TRIES, why))


def _draw_shape(config: MoversConfig, rng: np.random.Generator) -> Tuple[float, float, float]:
    """(hx, hy, r), m."""
    disc = config.shape == "disc" or (config.shape == MIXED and rng.random() < 0.5)
    if disc:
        return (0.0, 0.0, float(rng.uniform(*config.radius_range)))
    return (float(rng.uniform(*config.size_range)) / 2.0, float(rng.uniform(*config.size_range)) / 2.0, 0.0)


def _draw_motion(config: MoversConfig, rng: np.random.Generator) -> int:
    if config.motion == MIXED:
        return int(rng.integers(len(MOTIONS)))
    return MOTIONS.index(config.motion)


def _draw_heading(config: MoversConfig, rng: np.random.Generator) -> float:
    if config.heading_range is None:
        return float(rng.uniform(-math.pi, math.pi))
    heading = float(rng.uniform(*config.heading_range))
    return heading + math.pi if rng.random() < 0.5 else heading


def _draw_point(rng: np.random.Generator, region: Region, shape) -> Optional[Tuple[float, float]]:
    ext_x, ext_y = shape[0] + shape[2], shape[1] + shape[2]
    x0, y0, x1, y1 = region[0] + ext_x, region[1] + ext_y, region[2] - ext_x, region[3] - ext_y
    if x0 >= x1 or y0 >= y1:
        return None
    return (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)))


def _clear(static: StaticObstacles, keep_out: np.ndarray, shape, xy, placed: np.ndarray, spacing: float) -> bool:
    """Is the shape at ``xy`` clear of the grid, the keep-out discs and (by ``spacing``) the placed movers?"""
    point = np.array([xy], dtype=np.float64)
    half = np.array([[shape[0], shape[1]]])
    radius = np.array([shape[2]])
    if keep_out.size and _pair_hits(point, half, radius, keep_out[:, :2], np.zeros((keep_out.shape[0], 2)),
                                    keep_out[:, 2]).any():
        return False
    if placed.size and _pair_hits(point, half, radius, placed[:, :2], placed[:, 2:4], placed[:, 4], spacing).any():
        return False
    return not static.hits(xy[0], xy[1], shape[0], shape[1], shape[2])


def _draw_route(config: MoversConfig, rng: np.random.Generator, static: StaticObstacles, region: Region,
                keep_out: np.ndarray, shape, start) -> Optional[np.ndarray]:
    """Waypoints from ``start`` whose legs (and, for a loop, the closing leg) are straight and clear."""
    points = [start]
    for _ in range(config.patrol_points - 1):
        for _attempt in range(PLACEMENT_TRIES):
            xy = _draw_point(rng, region, shape)
            if xy is None:
                return None
            if math.hypot(xy[0] - points[-1][0], xy[1] - points[-1][1]) < MIN_LEG:
                continue
            if _leg_clear(static, keep_out, shape, points[-1], xy):
                points.append(xy)
                break
        else:
            return None
    if config.patrol_loop and not _leg_clear(static, keep_out, shape, points[-1], points[0]):
        return None
    return np.array(points, dtype=np.float64)


def _leg_clear(static: StaticObstacles, keep_out: np.ndarray, shape, a, b) -> bool:
    """Is the shape clear at every point of the straight leg from ``a`` to ``b`` (sampled at a quarter cell)?"""
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    samples = max(2, int(math.ceil(length / (0.25 * static.resolution))) + 1)
    t = np.linspace(0.0, 1.0, samples)
    xy = np.column_stack([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])
    half = np.tile([[shape[0], shape[1]]], (samples, 1))
    radius = np.full(samples, shape[2])
    if keep_out.size and _pair_hits(xy, half, radius, keep_out[:, :2], np.zeros((keep_out.shape[0], 2)),
                                    keep_out[:, 2]).any():
        return False
    reach = math.hypot(shape[0], shape[1]) + shape[2]
    for j in np.flatnonzero(static.maybe_hit(xy, np.full(samples, reach))):
        if static.hits(xy[j, 0], xy[j, 1], shape[0], shape[1], shape[2]):
            return False
    return True
