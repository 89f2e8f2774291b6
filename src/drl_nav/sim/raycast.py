"""Exact, vectorised 2D ray casting on an occupancy grid.

The range of a beam is the distance from its origin to the first point where
it enters a blocked cell (cells are squares of side ``resolution``).  A scan
is cast in a few bulk steps, each vectorised over all beams, with the
per-sample work done by OpenCV in C:

1. *Coarse sampling*: every beam is sampled once per cell length on an image
   holding both the grid dilated by one cell (bit 0) and the grid itself
   (bit 1).  A ray that enters a blocked cell at distance t* has a sample
   within half a cell of that point, and that sample lies in the dilated
   grid; the first dilated sample j_d therefore bounds t* >= j_d - 1/2.  The
   first sample inside a blocked cell, j_b, bounds t* <= j_b.
2. *Exact segment tests* between those bounds: the beam is cut into
   unit-length segments; each crosses at most one vertical and one horizontal
   cell border, so it touches at most three cells, and the entry distance
   into the first blocked one follows in closed form.  Beams with a short
   bracket (nearly all) are tested together in one array operation, the few
   that graze an obstacle for a while in a second one.

Precomputed beam tables (sample offsets per beam) keep a scan at a handful of
numpy and OpenCV calls whatever the beam count.  Ranges are exact to
floating-point precision, corner cuts included.

Where ``make setup`` has built ``libdrl_nav_raycast.so`` (``raycast.c``: one
Amanatides-Woo traversal per beam, same ranges), :meth:`RayCaster.cast` calls
it instead, which is several times faster at a few hundred beams;
``_raycast_c.py`` says where it is looked for.  ``RayCaster.backend`` tells
which path runs.
"""
from __future__ import annotations

import math

import cv2
import numpy as np

from ._raycast_c import cast_function, cast_shapes_function

_ONE_BATCH = 8  # brackets up to this many cells are tested together; longer ones in a second batch


_DILATED = 1  # bit of the coarse image: within one cell of a blocked cell
_BLOCKED = 2  # bit of the coarse image: blocked


class RayCaster:
    """Casts beams on a boolean ``blocked[row, col]`` grid (row 0 = lowest y).

    Positions are map-frame metres; ``origin_xy`` is the map-frame position of
    the grid's lower-left corner.  Everything outside the grid is blocked.
    Beam angles are fixed at construction (relative to the sensor heading), so
    that the sample tables are computed once.
    """

    def __init__(
        self,
        blocked: np.ndarray,
        resolution: float,
        origin_xy=(0.0, 0.0),
        beam_angles: np.ndarray = None,
        max_range: float = 10.0,
    ) -> None:
        self.resolution = float(resolution)
        self.origin_x = float(origin_xy[0])
        self.origin_y = float(origin_xy[1])
        self.max_range = float(max_range)
        self._t_max = self.max_range / self.resolution
        self._cast_c = cast_function()
        self._cast_shapes_c = cast_shapes_function()
        self.set_grid(blocked)
        self.set_beams(np.zeros(1) if beam_angles is None else beam_angles)

    def set_grid(self, blocked: np.ndarray) -> None:
        """Replace the grid (e.g. with the episode's boxes drawn in) and rebuild the dilated copy."""
        blocked = np.asarray(blocked, dtype=bool)
        # One ring of blocked cells around the map keeps every beam inside the arrays.
        padded = np.ones((blocked.shape[0] + 2, blocked.shape[1] + 2), dtype=np.uint8)
        padded[1:-1, 1:-1] = blocked
        self._height, self._width = padded.shape
        self._grid = padded
        self._blocked_flat = padded.ravel().astype(bool)
        dilated = cv2.dilate(padded, np.ones((3, 3), np.uint8))
        self._coarse_image = (dilated * _DILATED + padded * _BLOCKED).astype(np.uint8)

    def set_beams(self, beam_angles: np.ndarray) -> None:
        """Set the beam angles (rad, relative to the sensor heading) and precompute the sample tables."""
        self.beam_angles = np.asarray(beam_angles, dtype=np.float64).ravel()
        n = self.beam_angles.size
        self._cos = np.cos(self.beam_angles)
        self._sin = np.sin(self.beam_angles)
        self._cos_address, self._sin_address = self._cos.ctypes.data, self._sin.ctypes.data
        coarse = np.arange(int(np.ceil(self._t_max)) + 2, dtype=np.float64)
        # Pad the coarse count to a multiple of 8 so rows can be scanned as uint64 words.
        coarse = np.arange(coarse.size + (-coarse.size) % 8, dtype=np.float64)
        self._coarse_steps = coarse
        self._steps = np.arange(coarse.size + 4, dtype=np.float64)  # segment offsets, up to the whole range
        self._coarse_table = self._sample_table(coarse)
        self._coarse_xy = np.empty_like(self._coarse_table)
        # Rows 0..n-1: "near a blocked cell" samples; rows n..2n-1: "inside a blocked cell" samples.
        self._coarse_planes = np.empty((2 * n, coarse.size), dtype=np.uint8)
        self._plane_rows = np.arange(2 * n)
        self._all_beams = np.arange(n)

    def _sample_table(self, steps: np.ndarray) -> np.ndarray:
        table = np.empty((self.beam_angles.size, steps.size, 2), dtype=np.float32)
        table[:, :, 0] = self._cos[:, None] * steps[None, :]
        table[:, :, 1] = self._sin[:, None] * steps[None, :]
        return table

    @property
    def backend(self) -> str:
        """``"c"`` when :meth:`cast` runs the compiled library, ``"numpy"`` otherwise."""
        return "numpy" if self._cast_c is None else "c"

    def cast(self, x: float, y: float, heading: float) -> np.ndarray:
        """Ranges in m of every beam from map-frame (x, y) m with the sensor at ``heading`` rad.

        A beam that hits nothing within ``max_range`` returns ``inf``; a sensor inside a
        blocked cell returns 0 for every beam.
        """
        if self._cast_c is None:
            return self._cast_numpy(x, y, heading)
        inv = 1.0 / self.resolution
        out = np.empty(self.beam_angles.size)
        self._cast_c(
            self._grid, self._height, self._width,
            (x - self.origin_x) * inv + 1.0, (y - self.origin_y) * inv + 1.0,  # cells, past the padding ring
            math.cos(heading), math.sin(heading), self._cos, self._sin, self.beam_angles.size,
            # One cell of slack: raycast.c decides whether a hit is in range on the range in m.
            self._t_max + 1.0, self.resolution, self.max_range, out,
        )
        return out

    @property
    def shapes_backend(self) -> str:
        """``"c"`` when :meth:`cast_shapes` runs the compiled library, ``"numpy"`` otherwise."""
        return "numpy" if self._cast_shapes_c is None else "c"

    def cast_shapes(self, x: float, y: float, heading: float, shapes: np.ndarray, ranges: np.ndarray) -> np.ndarray:
        """Lower ``ranges`` (m, from :meth:`cast` at the same pose) in place to the moving shapes' ranges.

        ``shapes`` is an ``(n, 5)`` float64 array of rows ``cx, cy, hx, hy, r`` in the map frame, m: a
        disc of radius ``r`` when ``r > 0``, else the axis-aligned box of half sizes ``hx``, ``hy``.
        A beam's range becomes the distance at which it enters the nearest shape, when that is
        nearer and within ``max_range``; a sensor inside a shape reads 0.  Returns ``ranges``.
        """
        if shapes.shape[0] == 0:
            return ranges
        if self._cast_shapes_c is None:
            return cast_shapes_numpy(x, y, heading, self._cos, self._sin, shapes, self.max_range, ranges)
        for array in (shapes, ranges):
            if array.dtype != np.float64 or not array.flags.c_contiguous:
                raise ValueError("cast_shapes needs C-ordered float64 shapes and ranges")
        if ranges.shape != (self.beam_angles.size,) or shapes.ndim != 2 or shapes.shape[1] != 5:
            raise ValueError("cast_shapes needs (n, 5) shapes and one range per beam")
        self._cast_shapes_c(x, y, math.cos(heading), math.sin(heading), self._cos_address, self._sin_address,
                            self.beam_angles.size, shapes.ctypes.data, shapes.shape[0], self.max_range,
                            ranges.ctypes.data)
        return ranges

    def _cast_numpy(self, x: float, y: float, heading: float) -> np.ndarray:
        """:meth:`cast` in numpy and OpenCV (the steps of the module docstring)."""
        inv = 1.0 / self.resolution
        ox = (x - self.origin_x) * inv + 1.0  # cell units, shifted by the padding ring
        oy = (y - self.origin_y) * inv + 1.0
        n = self.beam_angles.size
        if not (0.0 <= ox < self._width and 0.0 <= oy < self._height) or self._blocked_flat[
            int(oy) * self._width + int(ox)
        ]:
            return np.zeros(n)
        c, s = np.cos(heading), np.sin(heading)
        dx = self._cos * c - self._sin * s
        dy = self._cos * s + self._sin * c
        # A huge finite stand-in for 1/0 keeps 0 * (1/0) from becoming NaN.
        inv_dx = 1.0 / np.where(dx == 0.0, 1e-300, dx)
        inv_dy = 1.0 / np.where(dy == 0.0, 1e-300, dy)
        out = np.full(n, np.inf)
        near, inside = self._coarse_bracket(ox, oy, c, s)
        beams = np.flatnonzero(near >= 0)
        if beams.size == n:  # the usual case indoors: every beam comes near something
            beams = self._all_beams
        else:
            near, inside = near[beams], inside[beams]
            dx, dy, inv_dx, inv_dy = dx[beams], dy[beams], inv_dx[beams], inv_dy[beams]
        if beams.size:
            t0 = np.maximum(near - 1.0, 0.0)
            # Last segment end: past the first blocked sample, or the end of the range.
            t1 = np.where(inside >= 0, inside + 1.0, self._t_max + 1.0)
            segments = np.ceil(t1 - t0).astype(np.intp)
            longest = int(segments.max())
            if longest <= _ONE_BATCH:
                self._test_segments(ox, oy, dx, dy, inv_dx, inv_dy, beams, t0, out, longest)
            else:
                short = segments <= _ONE_BATCH
                for g, count in ((short, _ONE_BATCH), (~short, longest)):
                    self._test_segments(ox, oy, dx[g], dy[g], inv_dx[g], inv_dy[g], beams[g], t0[g], out, count)
        out *= self.resolution
        out[~(out <= self.max_range)] = np.inf
        return out

    def _coarse_bracket(self, ox: float, oy: float, c: float, s: float):
        """Per beam: index of the first sample near a blocked cell and of the first inside one (-1: none)."""
        # remap's nearest-neighbour lookup rounds, so pixel k covers [k - 1/2, k + 1/2).
        affine = np.array([[c, -s, ox - 0.5], [s, c, oy - 0.5]], dtype=np.float32)
        cv2.transform(self._coarse_table, affine, dst=self._coarse_xy)
        n = self.beam_angles.size
        near_plane = self._coarse_planes[:n]
        cv2.remap(
            self._coarse_image, self._coarse_xy, None, cv2.INTER_NEAREST, dst=near_plane,
            borderMode=cv2.BORDER_CONSTANT, borderValue=_DILATED | _BLOCKED,
        )
        np.right_shift(near_plane, 1, out=self._coarse_planes[n:])
        # The sensor's own cell is free (checked exactly); its float32 sample may round into a neighbour.
        self._coarse_planes[n:, 0] = 0
        first = _first_nonzero_per_row(self._coarse_planes, self._plane_rows)
        return first[:n], first[n:]

    def _test_segments(self, ox, oy, bdx, bdy, inv_dx, inv_dy, beams, t0, out, segments) -> None:
        """Test ``segments`` unit segments per beam from ``t0`` (cells); write exact hits into ``out``.

        The point at ``t0`` must lie in a free cell.
        """
        width = self._width
        t = t0[:, None] + self._steps[: segments + 1]
        col = np.floor(bdx[:, None] * t + ox)
        row = np.floor(bdy[:, None] * t + oy)
        flat = (row * width + col).astype(np.intp)
        # Segments past a beam's hit may leave the grid; mode="clip" keeps the lookups valid.
        end_blocked = self._blocked_flat.take(flat[:, 1:], mode="clip")
        d_col = col[:, 1:] - col[:, :-1]
        d_row = row[:, 1:] - row[:, :-1]
        # Ray parameters where each segment crosses its vertical / horizontal border.
        tx = (np.maximum(col[:, :-1], col[:, 1:]) - ox) * inv_dx[:, None]
        ty = (np.maximum(row[:, :-1], row[:, 1:]) - oy) * inv_dy[:, None]
        x_first = tx < ty
        # The cell between the two crossings, when both borders are crossed.
        mid = flat[:, :-1] + np.where(x_first, d_col, d_row * width).astype(np.intp)
        mid_blocked = (d_col != 0) & (d_row != 0) & self._blocked_flat.take(mid, mode="clip")
        # Entry into the end cell is the later crossing of those made, into the middle cell the earlier one.
        tx[d_col == 0] = -np.inf
        ty[d_row == 0] = -np.inf
        entry = np.where(mid_blocked, np.minimum(tx, ty), np.maximum(tx, ty))
        hit = end_blocked | mid_blocked
        k = hit.argmax(axis=1)
        index = np.arange(beams.size)
        resolved = hit[index, k]
        out[beams[resolved]] = entry[index, k][resolved]


def cast_shapes_numpy(x: float, y: float, heading: float, beam_cos: np.ndarray, beam_sin: np.ndarray,
                      shapes: np.ndarray, max_range: float, ranges: np.ndarray) -> np.ndarray:
    """:meth:`RayCaster.cast_shapes` in numpy: analytic ray-disc and ray-box (slab) entry distances.

    The same operations in the same order as ``drl_nav_cast_shapes`` in raycast.c, vectorised over
    beams (rows) and shapes (columns).
    """
    c, s = math.cos(heading), math.sin(heading)
    dx = (beam_cos * c - beam_sin * s)[:, None]
    dy = (beam_cos * s + beam_sin * c)[:, None]
    cx, cy, hx, hy, r = (shapes[None, :, j] for j in range(5))
    with np.errstate(divide="ignore", invalid="ignore"):
        # Discs: |m + t d|^2 = r^2 with m the sensor relative to the centre.
        mx, my = x - cx, y - cy
        b = mx * dx + my * dy
        cc = mx * mx + my * my - r * r
        disc = b * b - cc
        t_disc = np.where(cc <= 0.0, 0.0, np.where((disc < 0.0) | (b >= 0.0), np.inf, -b - np.sqrt(disc)))
        # Boxes: the slab test; a beam parallel to a slab misses unless the sensor is strictly inside it.
        near, far = _slab(x, dx, cx - hx, cx + hx)
        near_y, far_y = _slab(y, dy, cy - hy, cy + hy)
        near = np.where(near_y > near, near_y, near)
        far = np.where(far_y < far, far_y, far)
        t_box = np.where((near > far) | (far <= 0.0), np.inf, np.where(near > 0.0, near, 0.0))
    t = np.where(r > 0.0, t_disc, t_box)
    t[~(t <= max_range)] = np.inf
    nearest = t.min(axis=1)
    np.minimum(ranges, nearest, out=ranges)
    return ranges


def _slab(origin: float, d: np.ndarray, low: np.ndarray, high: np.ndarray):
    """Entry and exit ray parameters of one axis slab [low, high]; (+inf, -inf) for a parallel miss."""
    t1 = (low - origin) / d
    t2 = (high - origin) / d
    near = np.where(t1 < t2, t1, t2)
    far = np.where(t1 < t2, t2, t1)
    parallel = d == 0.0
    inside = (origin > low) & (origin < high)
    near = np.where(parallel, np.where(inside, -np.inf, np.inf), near)
    far = np.where(parallel, np.where(inside, np.inf, -np.inf), far)
    return near, far


def _first_nonzero_per_row(rows: np.ndarray, row_index: np.ndarray) -> np.ndarray:
    """Column of the first non-zero byte in each row of a uint8 array (width a multiple of 8), or -1.

    ``row_index`` is ``arange(rows.shape[0])``, passed in so it is not rebuilt every scan.
    """
    words = rows.view(np.uint64)
    word = (words != 0).argmax(axis=1)
    found = words[row_index, word] != 0
    in_word = (rows.reshape(words.shape[0], -1, 8)[row_index, word] != 0).argmax(axis=1)
    return np.where(found, word * 8 + in_word, -1)
