"""bin_scan_into_sectors: any beam count and FOV, REP 117 values, and scans that cannot cover the sectors."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drl_nav.env import ScanGeometryError, bin_scan_into_sectors, clean_ranges
from drl_nav.env.sectors import sector_layout
from drl_nav.sim import Scan

RANGE_MIN, RANGE_MAX = 0.05, 10.0
FAR, NEAR = 5.0, 0.5


def make_scan(n_beams: int, fov_deg: float, ranges=None, angle_min: float = None,
              full_ring: bool = False) -> Scan:
    """A laser centred on the heading (both end beams at +-fov/2), or a full ring of n beams."""
    fov = math.radians(fov_deg)
    increment = fov / n_beams if full_ring else fov / (n_beams - 1)
    first = -fov / 2.0 if angle_min is None else angle_min
    if ranges is None:
        ranges = np.full(n_beams, FAR)
    return Scan(first, first + increment * (n_beams - 1), increment, RANGE_MIN, RANGE_MAX,
                np.asarray(ranges, dtype=np.float32))


def beam_angles(scan: Scan) -> np.ndarray:
    return scan.angle_min + scan.angle_increment * np.arange(len(scan.ranges))


GEOMETRIES = [  # (beams, laser FOV deg, sector FOV deg or None)
    (20, 180.0, None), (180, 180.0, None), (360, 180.0, None), (720, 180.0, None),
    (20, 270.0, None), (180, 270.0, None), (360, 270.0, None), (720, 270.0, None),
    (20, 270.0, 180.0), (180, 270.0, 180.0), (360, 270.0, 180.0), (720, 270.0, 180.0),
]


def beams_denser_than_sectors(n_beams, laser_fov_deg, sector_fov_deg) -> bool:
    return laser_fov_deg / (n_beams - 1) <= (sector_fov_deg or laser_fov_deg) / 20


DENSE_GEOMETRIES = [g for g in GEOMETRIES if beams_denser_than_sectors(*g)]


@pytest.mark.parametrize("n_beams, laser_fov_deg, sector_fov_deg", DENSE_GEOMETRIES)
def test_one_near_beam_shows_in_exactly_its_own_sector(n_beams, laser_fov_deg, sector_fov_deg):
    scan = make_scan(n_beams, laser_fov_deg)
    sector_fov = math.radians(sector_fov_deg if sector_fov_deg is not None else laser_fov_deg)
    width = sector_fov / 20
    angles = beam_angles(scan)
    for beam in range(0, n_beams, max(1, n_beams // 60)):
        ranges = np.full(n_beams, FAR, dtype=np.float32)
        ranges[beam] = NEAR
        scan.ranges = ranges
        sectors = bin_scan_into_sectors(scan, 20, None if sector_fov_deg is None else sector_fov)
        assert sectors.shape == (20,)
        if abs(angles[beam]) > sector_fov / 2 + 1e-9:
            assert np.all(sectors == FAR), "beam outside the sector FOV must not count"
            continue
        expected = min(int(math.floor((angles[beam] + sector_fov / 2) / width + 1e-9)), 19)
        assert sectors[expected] == pytest.approx(NEAR)
        assert np.count_nonzero(sectors == np.float32(NEAR)) == 1


@pytest.mark.parametrize("n_beams, laser_fov_deg, sector_fov_deg", GEOMETRIES)
def test_every_sector_has_a_beam(n_beams, laser_fov_deg, sector_fov_deg):
    scan = make_scan(n_beams, laser_fov_deg)
    sector_fov = None if sector_fov_deg is None else math.radians(sector_fov_deg)
    layout = sector_layout(scan.angle_min, scan.angle_increment, n_beams, 20, sector_fov)
    assert layout.shape[0] == 20 and layout.shape[1] >= 1
    assert np.all(np.isfinite(bin_scan_into_sectors(scan, 20, sector_fov)))


def test_sector_zero_is_the_rightmost():
    ranges = np.linspace(1.0, 9.0, 180)  # range grows from right (angle_min) to left
    sectors = bin_scan_into_sectors(make_scan(180, 180.0, ranges))
    assert np.all(np.diff(sectors) > 0)
    assert sectors[0] == pytest.approx(1.0)


@pytest.mark.parametrize("n_beams, laser_fov_deg, sector_fov_deg", [
    (10, 180.0, 180.0), (20, 180.0, 180.0), (20, 270.0, 270.0), (20, 270.0, 180.0), (7, 90.0, 50.0),
])
def test_beams_sparser_than_sectors_take_the_nearest_beam(n_beams, laser_fov_deg, sector_fov_deg):
    ranges = np.random.default_rng(n_beams).uniform(0.5, 9.0, n_beams)
    scan = make_scan(n_beams, laser_fov_deg, ranges)
    fov = math.radians(sector_fov_deg)
    sectors = bin_scan_into_sectors(scan, 20, fov)
    angles = beam_angles(scan)
    width = fov / 20
    for i in range(20):
        lower = -fov / 2 + i * width
        inside = np.flatnonzero((angles >= lower - 1e-9) & (angles < lower + width - 1e-9))
        if inside.size:
            expected = ranges[inside].min()
        else:
            expected = ranges[np.argmin(np.abs(angles - (lower + width / 2)))]
        assert sectors[i] == pytest.approx(expected, rel=1e-6), "sector %d" % i


def test_clockwise_laser_gives_the_same_sectors():
    ranges = np.random.default_rng(3).uniform(0.2, 9.0, 360).astype(np.float32)
    ccw = make_scan(360, 270.0, ranges)
    cw = Scan(ccw.angle_max, ccw.angle_min, -ccw.angle_increment, RANGE_MIN, RANGE_MAX, ranges[::-1].copy())
    expected = bin_scan_into_sectors(ccw, 20, math.pi)
    np.testing.assert_array_equal(bin_scan_into_sectors(cw, 20, math.pi), expected)


def test_full_ring_from_zero_to_two_pi_wraps_onto_the_front():
    ring = make_scan(360, 360.0, angle_min=0.0, full_ring=True)
    angles = beam_angles(ring)
    ranges = np.full(360, FAR, dtype=np.float32)
    ranges[np.argmin(np.abs(angles - math.radians(350.0)))] = NEAR  # 10 deg to the right
    ring.ranges = ranges
    sectors = bin_scan_into_sectors(ring, 20, math.pi)  # 9 deg sectors: -10 deg is in sector 8
    assert sectors[8] == pytest.approx(NEAR)
    assert np.count_nonzero(sectors == np.float32(NEAR)) == 1
    assert np.all(np.isfinite(bin_scan_into_sectors(ring, 20)))  # default: the whole ring


@pytest.mark.parametrize("value, expected", [
    (np.inf, RANGE_MAX),     # no return within range_max
    (np.nan, RANGE_MAX),     # dropped / invalid beam
    (-np.inf, 0.0),          # closer than range_min: conservative 0 m
    (25.0, RANGE_MAX),       # above range_max
    (0.0, RANGE_MAX),        # below range_min: invalid by LaserScan's definition
    (-1.0, RANGE_MAX),
    (3.25, 3.25),
])
def test_rep117_values(value, expected):
    assert clean_ranges([value], RANGE_MIN, RANGE_MAX)[0] == pytest.approx(expected)
    ranges = np.full(180, np.inf, dtype=np.float32)
    ranges[90] = value
    sectors = bin_scan_into_sectors(make_scan(180, 180.0, ranges))
    assert np.all(np.isfinite(sectors))
    assert sectors[10] == pytest.approx(expected)


def test_all_nan_scan_reads_range_max():
    sectors = bin_scan_into_sectors(make_scan(180, 180.0, np.full(180, np.nan)))
    np.testing.assert_array_equal(sectors, RANGE_MAX)


def test_accepts_a_message_shaped_object_with_tuple_ranges():
    class Message:  # what rospy hands over: ranges as a tuple of Python floats
        angle_min, angle_increment, range_min, range_max = -math.pi / 2, math.pi / 179, RANGE_MIN, RANGE_MAX
        ranges = tuple(float(v) for v in np.linspace(1.0, 2.0, 180, dtype=np.float32))

    expected = bin_scan_into_sectors(make_scan(180, 180.0, np.linspace(1.0, 2.0, 180)))
    np.testing.assert_array_equal(bin_scan_into_sectors(Message()), expected)


@pytest.mark.parametrize("scan, sector_fov_deg", [
    (make_scan(180, 180.0), 270.0),                      # asks for more than the laser sees
    (make_scan(360, 270.0), 360.0),
    (make_scan(180, 180.0, angle_min=0.0), None),         # left half only: the right is uncovered
    (make_scan(180, 180.0, angle_min=0.2), 180.0),
])
def test_uncovered_sector_fov_raises(scan, sector_fov_deg):
    with pytest.raises(ScanGeometryError, match="does not cover"):
        bin_scan_into_sectors(scan, 20, None if sector_fov_deg is None else math.radians(sector_fov_deg))


@pytest.mark.parametrize("n_beams, increment", [(1, 0.01), (180, 0.0), (180, float("nan"))])
def test_malformed_geometry_raises(n_beams, increment):
    scan = Scan(-1.0, 1.0, increment, RANGE_MIN, RANGE_MAX, np.ones(n_beams, dtype=np.float32))
    with pytest.raises(ScanGeometryError):
        bin_scan_into_sectors(scan)


def test_geometry_is_checked_once_and_cached():
    scan = make_scan(540, 270.0)
    bin_scan_into_sectors(scan, 20, math.pi)
    hits = sector_layout.cache_info().hits
    for _ in range(5):
        bin_scan_into_sectors(scan, 20, math.pi)
    assert sector_layout.cache_info().hits == hits + 5
