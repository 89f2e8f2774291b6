"""The DWA baseline: action mapping, corridor and arc helpers, and reaching goals from the scan alone."""
from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from drl_nav.baselines.dwa import DWAConfig, DWAPolicy, free_corridors, rollout_arcs, scan_points
from drl_nav.env.action import action_to_velocity
from drl_nav.env.config import EnvConfig
from drl_nav.eval.episodes.protocol import episode_plan
from drl_nav.eval.episodes.runner import WorldEnvs, run_episode
from drl_nav.sim.types import Scan
from drl_nav.sim.world import World


def write_room_world(folder, size_m=6.0, start=(1.0, 1.0, 0.0), goal=(5.0, 5.0), block=None, max_steps=300):
    """A walled square room (0.05 m cells) as a map_server world; ``block`` = (xmin, ymin, xmax, ymax) m."""
    cells = int(round(size_m / 0.05))
    image = np.full((cells, cells), 254, dtype=np.uint8)
    image[:2, :] = image[-2:, :] = 0
    image[:, :2] = image[:, -2:] = 0
    if block is not None:
        x0, y0, x1, y1 = (int(round(v / 0.05)) for v in block)
        image[cells - y1: cells - y0, x0:x1] = 0  # image rows run top-down
    cv2.imwrite(str(folder / "room.pgm"), image)
    (folder / "room.yaml").write_text(
        "image: room.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
        "free_thresh: 0.196\nname: room\nscenario:\n  start: [%g, %g, %g]\n  goal: [%g, %g]\n  max_steps: %d\n"
        "  boxes:\n    count: 0\n" % (start + goal + (max_steps,)))
    return str(folder / "room.yaml")


def run_dwa(world_path, episodes=1, noise_std=None):
    world = World.load(world_path)
    envs = WorldEnvs(world)
    return [run_episode(envs, DWAPolicy(), spec) for spec in episode_plan(world, episodes, noise_std=noise_std)]


def test_velocity_to_action_inverts_the_env_mapping():
    policy = DWAPolicy()
    for v, omega in [(0.0, 0.0), (1.0, -1.0), (0.35, 0.4)]:
        command = action_to_velocity(policy.velocity_to_action(v, omega), EnvConfig())
        assert (command.v, command.omega) == pytest.approx((v, omega))


def test_scan_points_follow_rep_117():
    scan = Scan(angle_min=-math.pi / 2, angle_max=math.pi / 2, angle_increment=math.pi / 2, range_min=0.05,
                range_max=10.0, ranges=np.array([1.0, np.inf, -np.inf], dtype=np.float32))
    points = scan_points(scan)
    np.testing.assert_allclose(points, [[0.0, -1.0], [0.0, 0.05]], atol=1e-6)
    scan.ranges = np.array([np.nan, 2.0, np.nan], dtype=np.float32)
    np.testing.assert_allclose(scan_points(scan), [[2.0, 0.0]], atol=1e-6)


def test_rollout_arcs_are_exact_arcs_and_lines():
    arcs = rollout_arcs(np.array([1.0, 1.0]), np.array([0.0, 1.0]), np.array([math.pi / 2]))
    np.testing.assert_allclose(arcs[0, 0], [math.pi / 2, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(arcs[1, 0], [1.0, 1.0, math.pi / 2], atol=1e-9)


def test_a_point_blocks_only_the_corridors_it_lies_in():
    points = np.array([[1.0, 0.0]])
    # At -0.3 rad the point is 0.30 m to the side (inside 0.35 m); at -0.5 rad 0.48 m (outside).
    free = free_corridors(points, np.array([0.0, math.pi / 2, -0.3, -0.5]), length=2.0, half_width=0.35)
    assert free.tolist() == [False, True, False, True]
    assert free_corridors(points, np.array([0.0]), length=0.5, half_width=0.35).tolist() == [True]


def test_dwa_reaches_the_goal_in_an_empty_room(tmp_path):
    (record,) = run_dwa(write_room_world(tmp_path))
    assert record.outcome == "goal", record
    assert record.steps < 120
    assert record.path_length < 1.2 * math.hypot(4.0, 4.0)
    assert record.min_clearance > 0.0


def test_dwa_goes_round_a_block_between_start_and_goal(tmp_path):
    (record,) = run_dwa(write_room_world(tmp_path, start=(1.0, 3.0, 0.0), goal=(5.0, 3.0), block=(2.5, 2.0, 3.5, 4.0)))
    assert record.outcome == "goal", record
    assert record.min_clearance >= DWAConfig().safety_margin - 0.05


def test_dwa_reaches_the_goal_in_test2():
    (record,) = run_dwa("test2")
    assert record.outcome == "goal", record


def test_boxed_in_dwa_turns_on_the_spot():
    policy = DWAPolicy()
    obs = np.zeros(24, dtype=np.float32)
    obs[-4], obs[-3], obs[-1] = 0.5, 0.5, 0.5  # goal 5 m straight ahead, standing still
    angles = np.linspace(-math.pi / 2, math.pi / 2, 181)
    wall = np.stack([0.3 * np.cos(angles), 0.3 * np.sin(angles)], axis=1)  # a ring of points 0.3 m away
    v, omega = policy.plan(obs, wall)
    assert v == 0.0 and abs(omega) == pytest.approx(1.0)


def test_the_baselines_import_neither_rospy_nor_torch():
    import subprocess
    import sys

    code = ("import sys, drl_nav.baselines; "
            "print([m for m in ('rospy', 'torch') if m in sys.modules], drl_nav.baselines.DWAPolicy.__module__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["[]", "drl_nav.baselines.dwa"]
