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


@pytest.mark.parametrize("field, value", [
    ("horizon", 0.05), ("horizon", math.nan), ("clearance_cap", 0.0), ("direction_step_deg", 0.0),
    ("direction_step_deg", -1.0), ("max_lin_accel", -1.0), ("v_samples", 2.5), ("robot_radius", -0.1),
])
def test_dwa_config_refuses_out_of_range_values(field, value):
    with pytest.raises(ValueError, match=field):
        DWAConfig(**{field: value})


def _open_scan(increment_sign=1.0, ranges=None, **fields):
    n = 181
    angle = increment_sign * math.pi / 2
    values = dict(angle_min=-angle, angle_max=angle, angle_increment=increment_sign * math.pi / (n - 1),
                  range_min=0.05, range_max=10.0, ranges=np.full(n, 3.0) if ranges is None else ranges)
    values.update(fields)
    return _Namespace(**values)


class _Namespace:
    def __init__(self, **fields):
        self.__dict__.update(fields)


def _obs():
    obs = np.full(24, 0.5, dtype=np.float32)
    obs[-4] = 0.3  # goal 3 m straight ahead, robot at rest
    return obs


def test_dwa_plans_the_same_on_a_clockwise_scan():
    forward = DWAPolicy().act(_obs(), {"scan": _open_scan(1.0)})
    clockwise = DWAPolicy().act(_obs(), {"scan": _open_scan(-1.0)})
    assert clockwise.tolist() == forward.tolist()


def test_dwa_ignores_finite_ranges_outside_the_valid_interval():
    ranges = np.full(181, 3.0)
    ranges[80:100] = 0.0  # "no reading" of a pre-REP-117 driver
    ranges[10:20] = 50.0  # beyond range_max
    points = scan_points(_open_scan(ranges=ranges))
    assert points.shape == (151, 2)
    assert np.hypot(points[:, 0], points[:, 1]) == pytest.approx(3.0)


def test_dwa_takes_a_scan_without_range_min():
    scan = _open_scan(ranges=np.full(181, 3.0))
    bare = _Namespace(**{k: getattr(scan, k) for k in ("angle_min", "angle_max", "angle_increment", "range_max",
                                                      "ranges")})
    assert DWAPolicy().act(_obs(), {"scan": bare}).tolist() == DWAPolicy().act(_obs(), {"scan": scan}).tolist()


def test_dwa_actions_on_a_noisy_simulated_episode_are_unchanged():
    """Recorded before the degenerate-input fixes: the sim's scans (-inf, NaN, +inf, noise) give the same actions."""
    from drl_nav.env.nav_env import NavEnv

    env = NavEnv.from_world("train", seed=3, noise_std=0.05, dropout=0.05, max_steps=60)
    policy = DWAPolicy()
    obs, info = env.reset(seed=3)
    actions, done = [], False
    while not done:
        actions.append(policy.act(obs, info))
        obs, _, terminated, truncated, info = env.step(actions[-1])
        done = terminated or truncated
    actions = np.array(actions)
    assert (len(actions), info["outcome"]) == (60, "timeout")
    assert float(actions.sum()) == pytest.approx(17.10669542902282, abs=1e-9)
    assert float((actions * actions).sum()) == pytest.approx(77.8680248027188, abs=1e-9)
    assert float(obs.astype(np.float64).sum()) == pytest.approx(6.326055247336626, abs=1e-9)
