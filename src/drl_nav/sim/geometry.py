"""Small exact geometry on occupancy grids: footprint overlap, clearance, box rasterising."""
from __future__ import annotations

from typing import Sequence

import cv2
import numpy as np

from .types import Box


def disc_clearance(blocked: np.ndarray, resolution: float, origin_xy, x: float, y: float, reach: float) -> float:
    """Distance in m from (x, y) to the nearest blocked square within ``reach`` m (``inf`` if none).

    Cells outside the grid count as blocked.  Exact: it measures to each square's
    nearest point, not to cell centres.
    """
    res = resolution
    gx = (x - origin_xy[0]) / res
    gy = (y - origin_xy[1]) / res
    r = reach / res
    c_lo, c_hi = int(np.floor(gx - r)), int(np.floor(gx + r))
    r_lo, r_hi = int(np.floor(gy - r)), int(np.floor(gy + r))
    height, width = blocked.shape
    if c_lo < 0 or r_lo < 0 or c_hi >= width or r_hi >= height:
        window = np.ones((r_hi - r_lo + 1, c_hi - c_lo + 1), dtype=bool)
        rr0, cc0 = max(r_lo, 0), max(c_lo, 0)
        rr1, cc1 = min(r_hi, height - 1), min(c_hi, width - 1)
        if rr0 <= rr1 and cc0 <= cc1:
            window[rr0 - r_lo: rr1 - r_lo + 1, cc0 - c_lo: cc1 - c_lo + 1] = blocked[rr0: rr1 + 1, cc0: cc1 + 1]
    else:
        window = blocked[r_lo: r_hi + 1, c_lo: c_hi + 1]
    rows, cols = np.nonzero(window)
    if rows.size == 0:
        return float("inf")
    cols = cols + c_lo
    rows = rows + r_lo
    # Nearest point of each square [c, c+1] x [r, r+1] to (gx, gy).
    ddx = np.maximum(np.maximum(cols - gx, gx - (cols + 1)), 0.0)
    ddy = np.maximum(np.maximum(rows - gy, gy - (rows + 1)), 0.0)
    return float(np.sqrt(ddx * ddx + ddy * ddy).min() * res)


def rasterise_boxes(blocked: np.ndarray, resolution: float, origin_xy, boxes: Sequence[Box]) -> np.ndarray:
    """Copy of ``blocked`` with every cell that a box overlaps (by more than a sliver) marked blocked."""
    out = blocked.copy()
    height, width = out.shape
    eps = 1e-9
    for box in boxes:
        xmin, ymin, xmax, ymax = box.bounds()
        c0 = max(int(np.floor((xmin - origin_xy[0]) / resolution + eps)), 0)
        c1 = min(int(np.ceil((xmax - origin_xy[0]) / resolution - eps)), width)
        r0 = max(int(np.floor((ymin - origin_xy[1]) / resolution + eps)), 0)
        r1 = min(int(np.ceil((ymax - origin_xy[1]) / resolution - eps)), height)
        out[r0:r1, c0:c1] = True
    return out


def inflate(blocked: np.ndarray, radius_cells: float) -> np.ndarray:
    """Blocked grid grown by a disc: cells whose centre is within ``radius_cells`` of a blocked square."""
    # Centre-to-centre distance to the nearest blocked cell, minus half a cell to reach its border.
    return (distance_to_blocked(blocked) - 0.5) < radius_cells


def coarsen_any(mask: np.ndarray, factor: int, keep_edges: bool = False) -> np.ndarray:
    """``mask`` on a grid ``factor`` times coarser: a coarse cell is True when any of its fine cells is (a free
    mask keeps narrow passages open).  The last partial row and column of coarse cells are dropped, or with
    ``keep_edges`` kept, their missing fine cells counted False."""
    rows, cols = mask.shape
    if keep_edges:
        padded = np.zeros((-(-rows // factor) * factor, -(-cols // factor) * factor), dtype=bool)
        padded[:rows, :cols] = mask
        mask = padded
    else:
        mask = mask[:(rows // factor) * factor, :(cols // factor) * factor]
    return mask.reshape(mask.shape[0] // factor, factor, mask.shape[1] // factor, factor).any(axis=(1, 3))


def distance_to_blocked(blocked: np.ndarray) -> np.ndarray:
    """Per cell, the centre-to-centre distance (cells) to the nearest blocked cell, beyond the map included.

    The map is padded with a ring of blocked cells first, because everything outside the grid
    counts as blocked.
    """
    free = np.zeros((blocked.shape[0] + 2, blocked.shape[1] + 2), dtype=np.uint8)
    free[1:-1, 1:-1] = ~blocked
    return cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)[1:-1, 1:-1]


def nearest_cell(mask: np.ndarray) -> np.ndarray:
    """Per cell, the flat index of the nearest ``mask`` cell (cv2's 5 x 5 Euclidean approximation); a ``mask``
    cell is its own nearest.  ``mask`` must hold at least one true cell."""
    _, labels = cv2.distanceTransformWithLabels((~mask).astype(np.uint8), cv2.DIST_L2, 5,
                                                labelType=cv2.DIST_LABEL_PIXEL)
    flat = np.zeros(int(labels.max()) + 1, dtype=np.int64)
    flat[labels[mask]] = np.flatnonzero(mask)
    return flat[labels]


def grid_cell(x: float, y: float, origin_xy, cell: float, shape) -> tuple:
    """(row, col) of the cell of side ``cell`` holding (x, y) on a grid of ``shape`` whose cell (0, 0) has its
    lower-left corner at ``origin_xy``, clamped onto the grid."""
    row = min(max(int((y - origin_xy[1]) // cell), 0), shape[0] - 1)
    col = min(max(int((x - origin_xy[0]) // cell), 0), shape[1] - 1)
    return row, col


def same_component(free: np.ndarray, a_rc, b_rc) -> bool:
    """True when cells ``a_rc`` and ``b_rc`` (row, col) are 8-connected through ``free`` cells."""
    h, w = free.shape
    for r, c in (a_rc, b_rc):
        if not (0 <= r < h and 0 <= c < w) or not free[r, c]:
            return False
    _, labels = cv2.connectedComponents(free.astype(np.uint8), connectivity=8)
    return bool(labels[a_rc] == labels[b_rc])


def rounded_box_hits_grid(blocked: np.ndarray, resolution: float, origin_xy, cx: float, cy: float, hx: float,
                          hy: float, radius: float) -> bool:
    """Does a rounded box overlap a blocked square?

    The shape is the axis-aligned box of half sizes ``hx``, ``hy`` (m) centred on (cx, cy), grown
    by ``radius`` (m): a disc when ``hx = hy = 0``, a plain box when ``radius = 0``.  Touching a
    square's border is no overlap; a shape whose bounding box leaves the grid overlaps.
    """
    res = resolution
    x0 = (cx - hx - radius - origin_xy[0]) / res
    x1 = (cx + hx + radius - origin_xy[0]) / res
    y0 = (cy - hy - radius - origin_xy[1]) / res
    y1 = (cy + hy + radius - origin_xy[1]) / res
    c_lo, c_hi = int(np.floor(x0)), int(np.floor(x1))
    r_lo, r_hi = int(np.floor(y0)), int(np.floor(y1))
    height, width = blocked.shape
    if c_lo < 0 or r_lo < 0 or c_hi >= width or r_hi >= height:
        return True
    rows, cols = np.nonzero(blocked[r_lo: r_hi + 1, c_lo: c_hi + 1])
    if rows.size == 0:
        return False
    # Each square [c, c+1] x [r, r+1] in cells, against the core box in cells.
    gx, gy, bx, by = (cx - origin_xy[0]) / res, (cy - origin_xy[1]) / res, hx / res, hy / res
    cols = cols + c_lo
    rows = rows + r_lo
    ddx = np.maximum(np.maximum(cols - (gx + bx), (gx - bx) - (cols + 1)), 0.0)
    ddy = np.maximum(np.maximum(rows - (gy + by), (gy - by) - (rows + 1)), 0.0)
    if radius > 0.0:
        rr = radius / res
        return bool((ddx * ddx + ddy * ddy < rr * rr).any())
    inside_x = (cols < gx + bx) & (cols + 1 > gx - bx)
    inside_y = (rows < gy + by) & (rows + 1 > gy - by)
    return bool((inside_x & inside_y).any())
