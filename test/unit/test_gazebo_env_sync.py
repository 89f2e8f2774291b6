"""The gazebo_env sync helper without a master: pairing by stamp, stale messages, the control-period gate."""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from drl_nav.env import bin_scan_into_sectors
from drl_nav.ros.env_sync import (
    ControlPeriodGate,
    Observation,
    ScanMonitor,
    StampPairer,
    centre_float32_scan,
    odometry_problem,
)
from drl_nav.sim import Simulator, World
from drl_nav.sim.types import Pose2D, Scan, Twist2D
from ros_fixtures import SRC_DIR

MS = 1_000_000  # ns


def scan(beams=180, value=2.0, fov_deg=180.0):
    half = math.radians(fov_deg) / 2.0
    angles = np.linspace(-half, half, beams)
    return Scan(angle_min=-half, angle_max=half, angle_increment=float(angles[1] - angles[0]), range_min=0.05,
                range_max=10.0, ranges=np.full(beams, value, dtype=np.float32))


def pose(x=0.0):
    return Pose2D(x, 0.0, 0.0)


STILL = Twist2D(0.0, 0.0)


def feed(pairer, stamp, contact=False, order="oc s"):
    """Add odom, contact and scan at ``stamp`` in ``order``; return the observations completed."""
    out = []
    for kind in order.replace(" ", ""):
        if kind == "o":
            out += pairer.add_odom(stamp, pose(stamp / 1e9), STILL)
        elif kind == "c":
            out += pairer.add_contact(stamp, contact)
        else:
            out += pairer.add_scan(stamp, scan())
    return out


@pytest.mark.parametrize("order", ["ocs", "osc", "soc", "sco", "cos", "cso"])
def test_equal_stamps_pair_whatever_the_arrival_order(order):
    pairer = StampPairer()
    observations = feed(pairer, 100 * MS, contact=True, order=order)
    assert [o.stamp for o in observations] == [100 * MS]
    assert observations[0].contact is True and observations[0].pose.x == pytest.approx(0.1)
    # The observation is complete only when the last of the three arrives.
    partial = StampPairer()
    assert feed(partial, 100 * MS, order=order[:2]) == []


def test_mismatched_stamps_are_never_paired_in_exact_mode():
    pairer = StampPairer()
    assert pairer.add_scan(100 * MS, scan()) == []
    assert pairer.add_odom(101 * MS, pose(1.0), STILL) == []
    assert pairer.add_contact(100 * MS, False) == []
    assert pairer.add_contact(101 * MS, False) == []
    # Only the odometry of the scan's own stamp completes it.
    observations = pairer.add_odom(100 * MS, pose(0.5), STILL)
    assert len(observations) == 1 and observations[0].pose.x == 0.5 and observations[0].odom_stamp == 100 * MS


def test_out_of_order_messages_are_dropped_not_paired_with_newer_ones():
    pairer = StampPairer()
    assert [o.stamp for o in feed(pairer, 200 * MS)] == [200 * MS]
    # A whole step from the past arrives late: nothing at or before 200 ms can form a state any more.
    assert feed(pairer, 100 * MS) == []
    assert pairer.dropped["stale_scan"] == 1 and pairer.dropped["stale_odom"] == 1
    assert pairer.dropped["stale_contact"] == 1
    # A late odom must not complete a newer scan.
    assert pairer.add_scan(300 * MS, scan()) == []
    assert pairer.add_contact(300 * MS, False) == []
    assert pairer.add_odom(150 * MS, pose(9.0), STILL) == []
    observations = pairer.add_odom(300 * MS, pose(0.3), STILL)
    assert [(o.stamp, o.pose.x) for o in observations] == [(300 * MS, 0.3)]


def test_a_newer_complete_observation_gives_up_an_older_incomplete_one():
    pairer = StampPairer()
    pairer.add_scan(100 * MS, scan())
    pairer.add_contact(100 * MS, False)  # the odometry of 100 ms never comes
    observations = feed(pairer, 200 * MS)
    assert [o.stamp for o in observations] == [200 * MS]
    assert pairer.dropped["unpaired_scan"] == 1
    assert pairer.add_odom(100 * MS, pose(), STILL) == []  # stale now


def test_contact_is_any_contact_since_the_previous_observation():
    pairer = StampPairer()
    feed(pairer, 100 * MS)
    # Contacts between two observations (the realtime world publishes one per tick) are ORed.
    pairer.add_contact(133 * MS, True)
    pairer.add_contact(166 * MS, False)
    observations = feed(pairer, 200 * MS, contact=False)
    assert observations[0].contact is True
    assert feed(pairer, 300 * MS, contact=False)[0].contact is False


def test_without_contact_topic_scan_and_odom_suffice():
    pairer = StampPairer(use_contact=False)
    assert pairer.add_scan(100 * MS, scan()) == []
    observations = pairer.add_odom(100 * MS, pose(), STILL)
    assert len(observations) == 1 and observations[0].contact is False
    assert pairer.add_contact(200 * MS, True) == []


def test_tolerance_pairs_the_nearest_odometry_once_a_later_one_arrived():
    pairer = StampPairer(tolerance=0.02, use_contact=False)
    pairer.add_odom(90 * MS, pose(0.09), STILL)
    assert pairer.add_scan(100 * MS, scan()) == []  # a nearer odometry may still come
    observations = pairer.add_odom(105 * MS, pose(0.105), STILL)
    assert [(o.stamp, o.odom_stamp) for o in observations] == [(100 * MS, 105 * MS)]
    # Nearest wins, earlier or later.
    pairer.add_odom(198 * MS, pose(), STILL)
    pairer.add_scan(200 * MS, scan())
    assert [o.odom_stamp for o in pairer.add_odom(215 * MS, pose(), STILL)] == [198 * MS]
    # Farther than the tolerance on both sides: never paired.
    pairer.add_odom(260 * MS, pose(), STILL)
    pairer.add_scan(300 * MS, scan())
    assert pairer.add_odom(340 * MS, pose(), STILL) == []


def test_observations_only_move_forward_in_time():
    rng = np.random.default_rng(0)
    pairer = StampPairer()
    messages = [(kind, stamp) for stamp in range(1, 40) for kind in "osc"]
    rng.shuffle(messages)  # heavily out of order across and within topics
    stamps = []
    for kind, stamp in messages:
        stamp *= 33 * MS
        if kind == "o":
            out = pairer.add_odom(stamp, pose(stamp / 1e9), STILL)
        elif kind == "s":
            out = pairer.add_scan(stamp, scan())
        else:
            out = pairer.add_contact(stamp, False)
        for observation in out:
            assert observation.odom_stamp == observation.stamp  # never a mismatched pair
            assert observation.pose.x == pytest.approx(observation.stamp / 1e9)
            stamps.append(observation.stamp)
    assert stamps == sorted(set(stamps)) and stamps


def test_gate_passes_one_observation_per_control_period_and_keeps_contacts():
    gate = ControlPeriodGate(period=0.1, slack=0.005)
    gate.restart(0)
    tick = 1_000_000_000 // 30

    def observation(k, contact=False):
        return Observation(k * tick, None, None, None, contact, k * tick)

    passed = [gate.offer(observation(k, contact=(k == 4))) for k in range(1, 10)]
    assert [p.stamp // tick if p else None for p in passed] == [None, None, 3, None, None, 6, None, None, 9]
    assert passed[5].contact is True  # the touch at tick 4 shows up in the state of tick 6
    assert passed[8].contact is False
    every = ControlPeriodGate(period=0.0)
    assert every.offer(observation(1)) is not None and every.offer(observation(2)) is not None


def test_scan_monitor_flags_nan_scans_and_beam_count_changes_but_uses_them():
    monitor = ScanMonitor(n_sectors=20)
    assert monitor.check(scan()) == (True, [])
    all_nan = scan(value=np.nan)
    usable, problems = monitor.check(all_nan)
    assert usable and [key for key, _ in problems] == ["scan_no_finite"]
    inf = scan(value=np.inf)
    assert monitor.check(inf)[0] and monitor.check(inf)[1][0][0] == "scan_no_finite"
    usable, problems = monitor.check(scan(beams=90))
    assert usable and [key for key, _ in problems] == ["scan_beams"]
    assert "180 to 90" in problems[0][1]


def test_scan_monitor_rejects_scans_the_sectors_cannot_use():
    monitor = ScanMonitor(n_sectors=20, sector_fov=math.radians(180.0))
    usable, problems = monitor.check(scan(fov_deg=90.0))
    assert not usable and problems[0][0] == "scan_geometry"
    broken = scan()
    broken = Scan(broken.angle_min, broken.angle_max, float("nan"), broken.range_min, broken.range_max, broken.ranges)
    assert monitor.check(broken)[0] is False
    one_beam = Scan(0.0, 0.0, 0.01, 0.05, 10.0, np.ones(1, dtype=np.float32))
    assert monitor.check(one_beam)[0] is False


def test_float32_scan_angles_bin_like_the_float64_originals():
    """LaserScan carries angles as float32; centring the limits again keeps the first beam in sector 0."""
    sim = Simulator(World.load("train"))
    sim.reset(3)
    for _ in range(50):
        sim.step_control(0.5, 0.7)
        original = sim.scan()
        over_ros = Scan(*(float(np.float32(v)) for v in (original.angle_min, original.angle_max,
                                                          original.angle_increment, original.range_min,
                                                          original.range_max)), original.ranges.copy())
        np.testing.assert_array_equal(bin_scan_into_sectors(centre_float32_scan(over_ros)),
                                      bin_scan_into_sectors(original))
    off_centre = scan()
    off_centre.angle_min += 0.01
    assert centre_float32_scan(off_centre).angle_min == pytest.approx(-math.pi / 2 + 0.01)


def test_odometry_problem_names_non_finite_values():
    assert odometry_problem(pose(), STILL) is None
    assert "non-finite" in odometry_problem(Pose2D(float("nan"), 0.0, 0.0), STILL)
    assert odometry_problem(pose(), Twist2D(float("inf"), 0.0)) is not None


def test_sync_and_core_import_without_ros():
    code = ("import sys; import drl_nav.ros.env_sync, drl_nav.ros.env_core; "
            "print([m for m in sys.modules if m.startswith(('rospy', 'genpy', 'rosgraph')) or m.endswith('.msg')])")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                            env={"PYTHONPATH": str(SRC_DIR), "PATH": "/usr/bin:/bin"})
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"
