"""Kinematics, collision, resets and sensor models of the simulator, on a hand-made world."""
from __future__ import annotations

import math
import subprocess
import sys

import cv2
import numpy as np
import pytest

from drl_nav.config import replace_config
from drl_nav.sim import LaserConfig, ResetError, RobotConfig, SimConfig, Simulator, World, WorldFileError

WORLD = """image: room.pgm
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
scenario:
{scenario}
"""


def make_world(folder, scenario="  start: [1.0, 2.5, 0.0]\n  goal: [4.0, 2.5]\n  max_steps: 50", extra=""):
    """A 5 x 5 m room (walls 0.1 m thick) with a 0.5 m block whose left face is at x = 3.0 m."""
    pixels = np.full((100, 100), 254, np.uint8)
    pixels[:2, :] = pixels[-2:, :] = 0
    pixels[:, :2] = pixels[:, -2:] = 0
    pixels[100 - 60: 100 - 40, 60:70] = 0  # rows flipped: y in [2.0, 3.0], x in [3.0, 3.5]
    cv2.imwrite(str(folder / "room.pgm"), pixels)
    (folder / "room.yaml").write_text(WORLD.format(scenario=scenario) + extra)
    return World.load(str(folder / "room.yaml"))


def test_straight_line_and_arc_kinematics(tmp_path):
    sim = Simulator(make_world(tmp_path), SimConfig())
    sim.reset(0)
    sim.set_command(0.6, 0.0)
    for _ in range(30):  # one second
        sim.tick()
    assert sim.pose.x == pytest.approx(1.6, abs=1e-9)
    assert sim.twist.v == pytest.approx(0.6)
    sim.reset(0)
    sim.set_command(0.5, 0.5)  # radius 1 m arc: after pi seconds... check a quarter turn
    ticks = int(round(math.pi / 0.5 / 2 * 30))
    for _ in range(ticks):
        sim.tick()
    expected_yaw = 0.5 * ticks / 30.0
    assert sim.pose.yaw == pytest.approx(expected_yaw, abs=1e-9)
    assert sim.pose.x == pytest.approx(1.0 + math.sin(expected_yaw), abs=1e-9)
    assert sim.pose.y == pytest.approx(2.5 + 1.0 - math.cos(expected_yaw), abs=1e-9)


def test_commands_are_clipped_and_nan_stops(tmp_path):
    sim = Simulator(make_world(tmp_path), SimConfig())
    sim.reset(0)
    clipped = sim.set_command(3.0, -7.0)
    assert (clipped.v, clipped.omega) == (1.0, -1.0)
    assert sim.set_command(-1.0, 0.2).v == 0.0
    stopped = sim.set_command(float("nan"), 0.5)
    assert (stopped.v, stopped.omega) == (0.0, 0.0)


def test_acceleration_limits_when_enabled(tmp_path):
    config = replace_config(SimConfig(), robot=RobotConfig(accel_limits=True, max_lin_accel=1.5))
    sim = Simulator(make_world(tmp_path), config)
    sim.reset(0)
    sim.set_command(1.0, 0.0)
    sim.tick()
    assert sim.twist.v == pytest.approx(1.5 / 30.0)


def test_collision_is_exact_and_stalls_the_robot(tmp_path):
    sim = Simulator(make_world(tmp_path), SimConfig())
    sim.reset(0)
    # Block face at x = 3.0; radius 0.25: touching means x > 2.75.
    assert not sim.footprint_collides(2.7499, 2.5)
    assert sim.footprint_collides(2.7501, 2.5)
    # Diagonal to the block's corner (3.0, 2.0): exact disc-square distance, not cell centres.
    off = 0.25 / math.sqrt(2.0)
    assert not sim.footprint_collides(3.0 - off - 1e-4, 2.0 - off - 1e-4)
    assert sim.footprint_collides(3.0 - off + 1e-4, 2.0 - off + 1e-4)
    sim.set_command(1.0, 0.0)
    contact_seen = False
    for _ in range(90):
        sim.tick()
        contact_seen = contact_seen or sim.in_contact
    assert contact_seen and sim.in_contact
    assert sim.pose.x <= 2.75 and sim.twist.v == 0.0
    assert sim.step_control(1.0, 0.0) is True


def test_scan_ranges_and_rep117_values(tmp_path):
    config = replace_config(SimConfig(), laser=LaserConfig(beams=3, fov_deg=180.0, range_min=0.05, range_max=10.0))
    sim = Simulator(make_world(tmp_path), config)
    sim.reset(0)
    scan = sim.scan()
    assert scan.ranges.dtype == np.float32
    assert scan.angle_min == pytest.approx(-math.pi / 2) and scan.angle_increment == pytest.approx(math.pi / 2)
    # Right (-y): wall face at y = 0.1; ahead: block face at x = 3.0; left: wall at y = 4.9.
    np.testing.assert_allclose(scan.ranges, [2.4, 2.0, 2.4], atol=1e-6)
    short = replace_config(config, laser=replace_config(config.laser, range_max=1.0))
    far = Simulator(make_world(tmp_path), short)
    far.reset(0)
    assert np.isposinf(far.scan().ranges).all()


def test_noise_and_dropout_come_from_the_seeded_rng(tmp_path):
    laser = LaserConfig(beams=90, noise_std=0.05, dropout=0.2)
    config = replace_config(SimConfig(), laser=laser)
    scans = []
    for _ in range(2):
        sim = Simulator(make_world(tmp_path), config, np.random.default_rng(3))
        sim.reset(5)
        scans.append(sim.scan().ranges)
    np.testing.assert_array_equal(scans[0], scans[1])
    assert np.isnan(scans[0]).any() and np.isfinite(scans[0]).any()


def test_random_resets_are_valid_reachable_and_seeded(tmp_path):
    scenario = ("  spawn_region: [0.4, 0.4, 4.6, 4.6]\n  goal_region: [0.4, 0.4, 4.6, 4.6]\n"
                "  min_goal_distance: 1.0\n  boxes: {count: 3, size_range: [0.3, 0.5], clearance: 0.3}")
    world = make_world(tmp_path, scenario)
    sim = Simulator(world, SimConfig())
    for seed in range(100):
        episode = sim.reset(seed)
        assert not sim.footprint_collides(episode.start.x, episode.start.y)
        assert not sim.footprint_collides(*episode.goal)
        assert len(episode.boxes) == 3
        assert math.hypot(episode.goal[0] - episode.start.x, episode.goal[1] - episode.start.y) >= 1.0
    assert Simulator(world).reset(11) == Simulator(world).reset(11)
    assert Simulator(world).reset(11) != Simulator(world).reset(12)


def test_unreachable_goal_fails_with_the_world_name(tmp_path):
    # A fixed goal inside the block is refused when the world loads, naming the key.
    with pytest.raises(WorldFileError, match=r"room.yaml: key 'scenario.goal': \(3.2, 2.5\) is inside a wall"):
        make_world(tmp_path, "  start: [1.0, 2.5, 0.0]\n  goal: [3.2, 2.5]")
    # Random goals drawn inside the block: never free, so every draw fails.
    world = make_world(tmp_path, "  start: [1.0, 2.5, 0.0]\n  goal_region: [3.1, 2.1, 3.4, 2.9]")
    config = replace_config(SimConfig(), max_reset_tries=5)
    with pytest.raises(ResetError, match="room"):
        Simulator(world, config).reset(0)


def test_unknown_world_key_suggests_the_nearest(tmp_path):
    with pytest.raises(WorldFileError, match="did you mean 'scenario'"):
        make_world(tmp_path, extra="scenaro: {}\n")
    with pytest.raises(WorldFileError, match="did you mean 'max_steps'"):
        make_world(tmp_path, "  max_step: 10")


def test_map_with_boxes_marks_box_cells(tmp_path):
    scenario = "  start: [1.0, 1.0, 0.0]\n  goal: [1.0, 4.0]\n  boxes: {count: 2, region: [1.5, 1.5, 2.5, 3.5]}"
    world = make_world(tmp_path, scenario)
    sim = Simulator(world)
    episode = sim.reset(1)
    grid = sim.occupancy_with_boxes()
    box = episode.boxes[0]
    row, col = grid.world_to_cell(box.cx, box.cy)
    assert grid.values[row, col] == 100
    assert world.grid.values[row, col] == 0


def test_importing_the_core_does_not_load_rospy():
    code = "import sys, drl_nav.sim, drl_nav.config; assert 'rospy' not in sys.modules, 'rospy loaded'"
    subprocess.run([sys.executable, "-c", code], check=True)



def test_the_map_edge_counts_as_an_obstacle(tmp_path):
    """A map without border walls: the footprint may not hang off the grid."""
    cv2.imwrite(str(tmp_path / "open.pgm"), np.full((40, 40), 254, np.uint8))
    (tmp_path / "open.yaml").write_text(
        "image: open.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nscenario:\n  start: [1.0, 1.0, 0.0]\n"
        "  goal: [1.5, 1.0]\n")
    sim = Simulator(World.load(str(tmp_path / "open.yaml")))
    sim.reset(0)
    assert sim.footprint_collides(0.1, 1.0)
    assert not sim.footprint_collides(0.26, 1.0)
