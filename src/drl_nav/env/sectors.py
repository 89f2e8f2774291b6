"""Laser scan -> the minimum range in each of N angular sectors in front of the robot.

Works on anything shaped like ``sensor_msgs/LaserScan`` (``angle_min``, ``angle_increment``,
``range_max``, ``ranges``, optionally ``range_min``): the simulator's :class:`drl_nav.sim.Scan`, a
converted ROS message, any beam count and field of view.  Angles are in the laser frame, rad,
counter-clockwise, 0 = forward.

Sectors split ``[-sector_fov / 2, +sector_fov / 2]`` into equal parts; sector 0 is the rightmost
(most negative angle), as in a LaserScan with a positive increment.  Each beam belongs to the
sector its angle falls in.  A sector that no beam falls in (beams sparser than sectors) takes
the beam nearest to its centre, so every sector always has a value.

Range values (REP 117), cleaned by :func:`clean_ranges`:

* ``+inf`` (no return within range) and ``NaN`` (invalid or dropped beam) read ``range_max``:
  nothing was seen, so nothing is assumed to be there.
* ``-inf`` (an object closer than ``range_min``) reads 0 m, the conservative value: the object
  may be touching the sensor.
* Finite values above ``range_max`` read ``range_max``; finite values below ``range_min`` are
  invalid by LaserScan's definition (drivers that predate REP 117 use 0 for "no reading") and
  read ``range_max`` too.

The beam -> sector mapping depends only on the scan geometry, so it is computed and checked once
per (angle_min, angle_increment, beam count, sectors, sector FOV) and cached: binning a scan is
then a couple of numpy operations.
"""
from __future__ import annotations

import functools
import math
from typing import Any, Optional, Tuple

import numpy as np

_TWO_PI = 2.0 * math.pi
_ANGLE_EPS = 1e-6  # rad: LaserScan carries angles as float32 (~1e-7 rad of rounding)


class ScanGeometryError(ValueError):
    """The scan cannot cover the requested sectors (too narrow, off-centre, or malformed)."""


def clean_ranges(ranges: Any, range_min: float, range_max: float) -> np.ndarray:
    """REP 117 ranges -> finite float64 ranges in [0, range_max], m (see the module docstring)."""
    r = np.asarray(ranges, dtype=np.float64)
    too_close = r == -np.inf
    no_reading = ~np.isfinite(r) | (r < range_min)
    out = np.where(no_reading, range_max, np.minimum(r, range_max))
    out[too_close] = 0.0
    return out


def bin_scan_into_sectors(scan: Any, n_sectors: int = 20, sector_fov: Optional[float] = None) -> np.ndarray:
    """Minimum cleaned range of each sector, m (float64, shape ``(n_sectors,)``).

    ``sector_fov`` is the width of all sectors together, rad, centred on 0 (forward); ``None``
    uses the laser's own FOV (from the first to the last beam, or 2 pi for a full ring).
    Raises :class:`ScanGeometryError` if the scan does not cover that FOV.
    """
    ranges = np.asarray(scan.ranges)
    fov = None if sector_fov is None else float(sector_fov)
    geometry = (float(scan.angle_min), float(scan.angle_increment), int(ranges.size), int(n_sectors), fov)
    layout = sector_layout(*geometry)
    range_max = float(scan.range_max)
    if not 0.0 < range_max < math.inf:
        raise ScanGeometryError("scan range_max must be positive and finite, got %r" % range_max)
    cleaned = clean_ranges(ranges, float(getattr(scan, "range_min", 0.0)), float(scan.range_max))
    return cleaned[layout].min(axis=1)


def laser_fov(angle_increment: float, n_beams: int) -> float:
    """FOV of a scan, rad: first to last beam, or 2 pi when the beams close a full ring."""
    span = abs(angle_increment) * n_beams
    if span >= _TWO_PI - _ANGLE_EPS:
        return _TWO_PI
    return abs(angle_increment) * (n_beams - 1)


@functools.lru_cache(maxsize=64)
def sector_layout(
    angle_min: float, angle_increment: float, n_beams: int, n_sectors: int, sector_fov: Optional[float]
) -> np.ndarray:
    """Beam indices of each sector, shape ``(n_sectors, k)``; short rows repeat a beam (min is unchanged).

    Checked and cached per scan geometry; raises :class:`ScanGeometryError`.
    """
    finite = math.isfinite(angle_increment) and math.isfinite(angle_min)
    if n_beams < 2 or not finite or angle_increment == 0.0:
        raise ScanGeometryError(
            "scan needs >= 2 beams and a finite, non-zero angle_increment (got %d beams, angle_min %r, "
            "angle_increment %r)" % (n_beams, angle_min, angle_increment)
        )
    if n_sectors < 1:
        raise ScanGeometryError("n_sectors must be >= 1, got %d" % n_sectors)
    fov = laser_fov(angle_increment, n_beams) if sector_fov is None else sector_fov
    if not 0.0 < fov <= _TWO_PI + _ANGLE_EPS:
        raise ScanGeometryError("sector FOV must be in (0, 2 pi] rad, got %r" % fov)
    fov = min(fov, _TWO_PI)
    angles = _wrap(angle_min + angle_increment * np.arange(n_beams))
    _check_coverage(angles, abs(angle_increment), fov, angle_min, angle_increment, n_beams)

    lower = -fov / 2.0
    width = fov / n_sectors
    # Angle of each beam past the right edge of the sectors, in [-eps, 2 pi - eps).
    past_edge = np.mod(angles - lower + _ANGLE_EPS, _TWO_PI) - _ANGLE_EPS
    inside = past_edge <= fov + _ANGLE_EPS
    sector_of_beam = np.clip(np.floor(np.maximum(past_edge, 0.0) / width), 0, n_sectors - 1).astype(int)
    members = [np.flatnonzero(inside & (sector_of_beam == i)) for i in range(n_sectors)]
    for i, beams in enumerate(members):
        if beams.size == 0:  # beams sparser than sectors: take the beam nearest the sector's centre
            centre = lower + (i + 0.5) * width
            members[i] = np.array([int(np.argmin(np.abs(_wrap(angles - centre))))])
    k = max(beams.size for beams in members)
    layout = np.stack([np.concatenate([beams, np.full(k - beams.size, beams[0])]) for beams in members])
    layout.setflags(write=False)
    return layout


def _check_coverage(angles: np.ndarray, spacing: float, fov: float, angle_min: float, increment: float,
                    n_beams: int) -> None:
    """Every angle in the sector FOV must lie within half a beam spacing of some beam."""
    half = spacing / 2.0 * (1.0 + 1e-6) + _ANGLE_EPS
    ordered = np.sort(angles)
    gaps = np.diff(np.append(ordered, ordered[0] + _TWO_PI))
    lower = -fov / 2.0
    for start, gap in zip(ordered, gaps):
        if gap <= 2.0 * half:
            continue
        # Angles (start + half, start + gap - half) are farther than half a spacing from any beam.
        hole_start = (float(start) + half - lower) % _TWO_PI
        hole_length = gap - 2.0 * half
        if hole_start < fov - _ANGLE_EPS or hole_start + hole_length > _TWO_PI + _ANGLE_EPS:
            raise ScanGeometryError(_coverage_message(fov, angle_min, increment, n_beams))


def _coverage_message(fov: float, angle_min: float, increment: float, n_beams: int) -> str:
    first, last = angle_min, angle_min + increment * (n_beams - 1)
    symmetric = 2.0 * min(-min(first, last), max(first, last)) if first * last < 0 else 0.0
    return (
        "laser scan (%d beams from %.2f to %.2f deg) does not cover the sector FOV of %.2f deg centred on "
        "the heading; the widest centred FOV it covers is about %.2f deg (set sector_fov_deg to at most that)"
        % (n_beams, math.degrees(first), math.degrees(last), math.degrees(fov), math.degrees(symmetric))
    )


def _wrap(angles: Any) -> Any:
    """Wrap angles to [-pi, pi), rad."""
    return np.mod(np.asarray(angles) + math.pi, _TWO_PI) - math.pi


def sector_bounds(n_sectors: int, sector_fov: float) -> Tuple[np.ndarray, np.ndarray]:
    """(lower, upper) angle of each sector, rad, for plotting and tests."""
    edges = np.linspace(-sector_fov / 2.0, sector_fov / 2.0, n_sectors + 1)
    return edges[:-1], edges[1:]
