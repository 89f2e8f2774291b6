"""Draw obstacle footprints (discs, convex polygons) into an occupancy grid, conservatively.

A cell is occupied when the footprint overlaps it by more than a sliver (``OVERLAP_EPS``), the rule
``rasterise_boxes`` uses for random boxes: no obstacle thinner than a cell disappears, and a gap in
the world never comes out wider than it is (it can come out narrower by up to a cell).
"""
from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from ..occupancy import FREE, OCCUPIED, OccupancyGrid
from .sdf import Footprint, WorldImportError

OVERLAP_EPS = 1e-6
"""Overlap (m) below which a footprint that only touches a cell's border leaves it free."""

MAX_CELLS = 40_000_000
"""Largest raster drawn (cells); a bigger one is almost always a unit or resolution mistake."""


def raster_bounds(footprints: Sequence[Footprint], resolution: float, margin: float,
                  points: Sequence[Tuple[float, float]] = ()) -> Tuple[float, float, int, int]:
    """(x0, y0, width, height): origin (m, a multiple of ``resolution``) and size (cells) of a raster that
    holds every footprint and point with ``margin`` m of free space around them."""
    boxes = [f.bounds() for f in footprints] + [(x, y, x, y) for x, y in points]
    if not boxes:
        raise ValueError("nothing to draw")
    xmin = min(b[0] for b in boxes) - margin
    ymin = min(b[1] for b in boxes) - margin
    xmax = max(b[2] for b in boxes) + margin
    ymax = max(b[3] for b in boxes) + margin
    x0 = math.floor(xmin / resolution + 1e-9) * resolution
    y0 = math.floor(ymin / resolution + 1e-9) * resolution
    width = int(math.ceil((xmax - x0) / resolution - 1e-9))
    height = int(math.ceil((ymax - y0) / resolution - 1e-9))
    return round(x0, 9), round(y0, 9), max(width, 1), max(height, 1)


def rasterise_footprints(footprints: Sequence[Footprint], resolution: float, margin: float = 1.0,
                         points: Sequence[Tuple[float, float]] = (), source: str = "world",
                         bounds: Optional[Tuple[float, float, int, int]] = None) -> OccupancyGrid:
    """An :class:`OccupancyGrid` (0 free, 100 occupied) with every footprint drawn.

    The grid covers the footprints and ``points`` (e.g. start and goal) with ``margin`` m around them,
    unless ``bounds`` (see :func:`raster_bounds`) fixes it.
    """
    if not resolution > 0.0:
        raise WorldImportError("%s: resolution must be positive, got %r" % (source, resolution))
    x0, y0, width, height = bounds or raster_bounds(footprints, resolution, margin, points)
    if width * height > MAX_CELLS:
        raise WorldImportError("%s: a %d x %d cell raster (%.0f x %.0f m at %g m) is too large; use a coarser "
                               "--resolution" % (source, width, height, width * resolution, height * resolution,
                                                 resolution))
    occupied = np.zeros((height, width), dtype=bool)
    for footprint in footprints:
        _draw(occupied, footprint, resolution, x0, y0)
    values = np.where(occupied, OCCUPIED, FREE).astype(np.int8)
    return OccupancyGrid(values, resolution, (x0, y0, 0.0))


def _draw(occupied: np.ndarray, footprint: Footprint, res: float, x0: float, y0: float) -> None:
    xmin, ymin, xmax, ymax = footprint.bounds()
    height, width = occupied.shape
    c0, c1 = max(int(math.floor((xmin - x0) / res)), 0), min(int(math.floor((xmax - x0) / res)) + 1, width)
    r0, r1 = max(int(math.floor((ymin - y0) / res)), 0), min(int(math.floor((ymax - y0) / res)) + 1, height)
    if c0 >= c1 or r0 >= r1:
        return
    # Cell squares of the window: [cx0, cx0 + res] x [cy0, cy0 + res].
    cx0 = (x0 + np.arange(c0, c1) * res)[None, :]
    cy0 = (y0 + np.arange(r0, r1) * res)[:, None]
    if footprint.is_disc:
        px, py = footprint.centre
        dx = np.maximum(np.maximum(cx0 - px, px - (cx0 + res)), 0.0)
        dy = np.maximum(np.maximum(cy0 - py, py - (cy0 + res)), 0.0)
        hit = dx * dx + dy * dy < (footprint.radius - OVERLAP_EPS) ** 2
    else:
        hit = _polygon_overlap(np.asarray(footprint.vertices, dtype=np.float64), cx0, cy0, res)
    occupied[r0:r1, c0:c1] |= hit


def _polygon_overlap(vertices: np.ndarray, cx0: np.ndarray, cy0: np.ndarray, res: float) -> np.ndarray:
    """Separating-axis test of a convex polygon against every cell square of the window."""
    hit = (vertices[:, 0].max() > cx0 + OVERLAP_EPS) & (vertices[:, 0].min() < cx0 + res - OVERLAP_EPS)
    hit = hit & (vertices[:, 1].max() > cy0 + OVERLAP_EPS) & (vertices[:, 1].min() < cy0 + res - OVERLAP_EPS)
    hit = np.broadcast_to(hit, (cy0.shape[0], cx0.shape[1])).copy()
    if len(vertices) < 3:
        return hit
    centre_x, centre_y = cx0 + res / 2.0, cy0 + res / 2.0
    edges = np.roll(vertices, -1, axis=0) - vertices
    for ex, ey in edges:
        length = math.hypot(ex, ey)
        if length < 1e-12:
            continue
        nx, ny = -ey / length, ex / length
        projected = vertices @ np.array([nx, ny])
        centre = centre_x * nx + centre_y * ny
        half = res / 2.0 * (abs(nx) + abs(ny))
        hit &= (centre + half > projected.min() + OVERLAP_EPS) & (centre - half < projected.max() - OVERLAP_EPS)
    return hit
