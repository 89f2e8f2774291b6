"""NavEnv on a tiny hand-made world: goal, collision and timeout episodes, seeding, overrides, info."""
from __future__ import annotations

import math
import subprocess
import sys

import cv2
import numpy as np
import pytest
import yaml

from drl_nav.config import ConfigError
from drl_nav.env import (
    OUTCOME_COLLISION,
    OUTCOME_GOAL,
    OUTCOME_TIMEOUT,
    EnvConfig,
    EpisodeFinishedError,
    EpisodeTracker,
    NavEnv,
)
from drl_nav.sim import Pose2D, Scan, SimConfig, Twist2D

RESOLUTION = 0.05
WIDTH_M, HEIGHT_M = 4.0, 2.0
FORWARD = (1.0, 0.0)          # v = 1 m/s, omega = 0: 0.1 m per step
SPIN = (-1.0, 0.5)            # v = 0, omega = 0.5 rad/s


def write_world(folder, name, scenario) -> str:
    """A 4 m x 2 m room with 0.1 m walls, as map_server YAML + PGM; returns the YAML path."""
    pixels = np.full((int(HEIGHT_M / RESOLUTION), int(WIDTH_M / RESOLUTION)), 254, dtype=np.uint8)
    pixels[:2, :] = pixels[-2:, :] = pixels[:, :2] = pixels[:, -2:] = 0
    image = folder / "room.pgm"
    if not image.exists():
        cv2.imwrite(str(image), pixels)
    path = folder / ("%s.yaml" % name)
    path.write_text(yaml.safe_dump({
        "image": "room.pgm", "resolution": RESOLUTION, "origin": [0.0, 0.0, 0.0], "negate": 0,
        "occupied_thresh": 0.65, "free_thresh": 0.196, "scenario": scenario,
    }))
    return str(path)


@pytest.fixture
def worlds(tmp_path):
    return {
        "ahead": write_world(tmp_path, "ahead", {"start": [0.5, 1.0, 0.0], "goal": [2.05, 1.0],
                                                 "max_steps": 40}),
        "wall": write_world(tmp_path, "wall", {"start": [0.5, 1.0, math.pi], "goal": [3.0, 1.0],
                                               "max_steps": 40}),
        "random": write_world(tmp_path, "random", {
            "spawn_region": [0.4, 0.4, 1.6, 1.6], "goal_region": [2.4, 0.4, 3.6, 1.6],
            "min_goal_distance": 1.0, "max_steps": 30,
            "boxes": {"count": 1, "size_range": [0.2, 0.3], "region": [1.8, 0.3, 2.2, 1.7], "clearance": 0.1},
        }),
    }


def run_episode(env, action, seed=None):
    obs, info = env.reset(seed)
    transitions = []
    while True:
        obs, reward, terminated, truncated, info = env.step(action)
        transitions.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            return transitions


def test_driving_at_the_goal_reaches_it(worlds):
    env = NavEnv.from_world(worlds["ahead"], seed=1)
    obs, info = env.reset()
    assert obs.shape == (env.observation_size,) == (24,) and obs.dtype == np.float32
    assert obs[21] == pytest.approx(0.5, abs=1e-6)  # goal straight ahead
    transitions = run_episode(env, FORWARD)
    obs, reward, terminated, truncated, info = transitions[-1]
    assert (info["outcome"], terminated, truncated, reward) == (OUTCOME_GOAL, True, False, 80.0)
    assert len(transitions) == info["step"] == 15  # within 0.1 m of the goal 1.55 m ahead after 1.5 m
    assert info["path_length"] == pytest.approx(1.5, abs=1e-6)
    assert info["episode_return"] == pytest.approx(14 * 1.0 + 80.0)
    assert all(t[1] == pytest.approx(1.0) for t in transitions[:-1])  # v - |omega| with v = 1, omega = 0


def test_driving_into_a_wall_collides(worlds):
    env = NavEnv.from_world(worlds["wall"], seed=1)
    transitions = run_episode(env, FORWARD)
    obs, reward, terminated, truncated, info = transitions[-1]
    assert (info["outcome"], terminated, truncated, reward) == (OUTCOME_COLLISION, True, False, -100.0)
    assert len(transitions) == 2  # the footprint reaches the wall 0.15 m ahead during step 2
    assert info["collided"] and info["pose"].x > 0.1 + 0.25


def test_step_limit_truncates_with_timeout(worlds):
    env = NavEnv.from_world(worlds["ahead"], seed=1, max_steps=5)
    transitions = run_episode(env, SPIN)
    assert [t[2] for t in transitions] == [False] * 5
    assert [t[3] for t in transitions] == [False] * 4 + [True]
    assert transitions[-1][4]["outcome"] == OUTCOME_TIMEOUT
    assert all(t[1] == pytest.approx(-0.5) for t in transitions)
    assert transitions[-1][4]["velocity"] == Twist2D(0.0, 0.5)


def test_max_steps_defaults_to_the_scenario(worlds):
    assert NavEnv.from_world(worlds["ahead"]).max_steps == 40
    assert NavEnv.from_world(worlds["ahead"], max_steps=7).max_steps == 7


def test_stepping_after_the_end_raises(worlds):
    env = NavEnv.from_world(worlds["wall"])
    with pytest.raises(EpisodeFinishedError, match="reset"):
        env.step(FORWARD)
    run_episode(env, FORWARD)
    with pytest.raises(EpisodeFinishedError, match="collision"):
        env.step(FORWARD)


def test_non_finite_action_stops_the_robot(worlds):
    env = NavEnv.from_world(worlds["ahead"])
    env.reset()
    _, reward, _, _, info = env.step((float("nan"), 0.3))
    assert not info["action_valid"] and info["velocity"] == Twist2D(0.0, 0.0)
    assert info["pose"] == env.episode.start and reward == 0.0


def test_info_carries_the_episode_bookkeeping(worlds):
    env = NavEnv.from_world(worlds["ahead"])
    _, info = env.reset()
    assert info["start"] == Pose2D(0.5, 1.0, 0.0) and info["goal"] == (2.05, 1.0) and info["step"] == 0
    _, _, _, _, info = env.step((0.0, 0.0))
    for key in ("outcome", "pose", "goal", "step", "path_length", "episode_return", "velocity", "twist",
                "distance_to_goal", "min_sector_range", "action_valid", "sim_time"):
        assert key in info
    assert info["velocity"] == Twist2D(0.5, 0.0) and info["distance_to_goal"] == pytest.approx(1.5)


def test_same_seed_gives_identical_episodes(worlds):
    def rollout(env, episodes=3):
        actions = np.random.default_rng(11)
        record = []
        for _ in range(episodes):
            obs, info = env.reset()
            record.append((obs, info["start"], info["goal"], info["boxes"]))
            done = False
            while not done:
                obs, reward, terminated, truncated, info = env.step(actions.uniform(-1.0, 1.0, 2))
                record.append((obs, reward, terminated, truncated, info["pose"]))
                done = terminated or truncated
        return record

    first = rollout(NavEnv.from_world(worlds["random"], seed=5, noise_std=0.02, dropout=0.05))
    second = rollout(NavEnv.from_world(worlds["random"], seed=5, noise_std=0.02, dropout=0.05))
    assert len(first) == len(second)
    for a, b in zip(first, second):
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:] == b[1:]
    other = rollout(NavEnv.from_world(worlds["random"], seed=6, noise_std=0.02, dropout=0.05), episodes=1)
    assert other[0][1:] != first[0][1:]


def test_reset_seed_reseeds_and_reset_continues_the_stream(worlds):
    env = NavEnv.from_world(worlds["random"], seed=3)
    episodes = [env.reset()[1]["start"] for _ in range(4)]
    assert len(set(episodes)) == 4
    again = NavEnv.from_world(worlds["random"], seed=3)
    assert [again.reset()[1]["start"] for _ in range(4)] == episodes
    assert again.reset(seed=3)[1]["start"] == episodes[0]
    assert again.reset()[1]["start"] == episodes[1]


def test_the_tracker_fed_ros_shaped_copies_of_the_inputs_gives_the_same_transitions(worlds, monkeypatch):
    """The gazebo_env path: scan ranges as a tuple of Python floats, pose and twist as plain float64 fields."""
    env = NavEnv.from_world(worlds["random"], seed=2, noise_std=0.02, dropout=0.05)
    scans = []
    cast = env.simulator.scan
    monkeypatch.setattr(env.simulator, "scan", lambda: scans.append(cast()) or scans[-1])

    def as_message(scan: Scan) -> Scan:
        return Scan(scan.angle_min, scan.angle_max, scan.angle_increment, scan.range_min, scan.range_max,
                    tuple(float(r) for r in scan.ranges))

    def as_fields(pose: Pose2D, twist: Twist2D):
        return Pose2D(float(pose.x), float(pose.y), float(pose.yaw)), Twist2D(float(twist.v), float(twist.omega))

    tracker = EpisodeTracker(env.config, env.max_steps)
    obs, info = env.reset(seed=9)
    pose, twist = as_fields(info["pose"], info["twist"])
    np.testing.assert_array_equal(tracker.reset(as_message(scans[-1]), pose, twist, info["goal"]), obs)
    actions = np.random.default_rng(4)
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(actions.uniform(-1.0, 1.0, 2))
        pose, twist = as_fields(info["pose"], info["twist"])
        result = tracker.step(as_message(scans[-1]), pose, twist, info["collided"])
        np.testing.assert_array_equal(result.state, obs)
        assert (result.reward, result.terminated, result.truncated) == (reward, terminated, truncated)
        done = terminated or truncated


def test_overrides_reach_env_and_simulator_configs(worlds):
    env = NavEnv.from_world(worlds["ahead"], goal_tolerance=0.3, noise_std=0.05, dropout=0.1, radius=0.2,
                            goal_reward=100.0, sim_rate=20.0, v_max=0.5)
    assert env.config.goal_tolerance == 0.3 and env.config.reward.goal_reward == 100.0
    laser = env.sim_config.laser
    assert (laser.noise_std, laser.dropout) == (0.05, 0.1)
    assert (env.sim_config.robot.radius, env.sim_config.sim_rate) == (0.2, 20.0)
    assert env.config.v_max == env.sim_config.robot.v_max == 0.5  # one key sets both


def test_unknown_override_suggests_the_nearest_key(worlds):
    with pytest.raises(ConfigError, match="did you mean 'max_steps'"):
        NavEnv.from_world(worlds["ahead"], max_step=10)


def test_action_scale_beyond_the_robot_limits_is_rejected(worlds):
    from drl_nav.sim import World

    with pytest.raises(ConfigError, match="exceed the robot"):
        NavEnv(World.load(worlds["ahead"]), EnvConfig(v_max=2.0), SimConfig())


def test_sector_fov_wider_than_the_laser_fails_at_reset(worlds):
    from drl_nav.env import ScanGeometryError

    env = NavEnv.from_world(worlds["ahead"], sector_fov_deg=270.0)
    with pytest.raises(ScanGeometryError, match="does not cover"):
        env.reset()


def test_env_core_does_not_import_rospy():
    code = ("import sys, drl_nav.env; "
            "print(any(m.split('.')[0] in ('rospy', 'rosgraph', 'genpy') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={"PYTHONPATH": str(__import__("ros_fixtures").SRC_DIR)})
    assert out.stdout.strip() == "False"


def test_training_shaping_keeps_terminal_rewards_and_scales_the_running_term():
    from drl_nav.env.shaping import ProgressShaping, TrainingReward

    class Scripted:
        def __init__(self):
            self.steps = [(1.0, 0.5, False), (80.0, 0.0, True)]  # (paper reward, distance after, terminated)

        def reset(self, seed=None):
            return None, {"distance_to_goal": 1.0}

        def step(self, action):
            reward, distance, terminated = self.steps.pop(0)
            return None, reward, terminated, False, {"distance_to_goal": distance}

    env = ProgressShaping(Scripted(), TrainingReward(progress=5.0, progress_gamma=0.9, running_scale=0.1))
    env.reset()
    _, shaped, _, _, info = env.step(None)
    assert info["paper_reward"] == 1.0
    assert shaped == pytest.approx(0.1 + 5.0 * (1.0 - 0.9 * 0.5))
    _, shaped, _, _, info = env.step(None)
    assert shaped == pytest.approx(80.0 + 5.0 * (0.5 - 0.0))


def test_training_reward_proximity_term_grows_as_the_nearest_sector_closes_in():
    from drl_nav.env.shaping import TrainingReward

    reward = TrainingReward(proximity=2.0, proximity_range=1.0, n_sectors=3, sector_range_scale=10.0)
    far, near = np.array([0.5, 0.2, 0.3, 0.5]), np.array([0.5, 0.05, 0.3, 0.5])  # nearest 2 m, then 0.5 m
    assert reward(1.0, False, 1.0, 1.0, far) == pytest.approx(1.0)
    assert reward(1.0, False, 1.0, 1.0, near) == pytest.approx(1.0 - 2.0 * 0.5)
    assert reward(-100.0, True, 1.0, 1.0, near) == pytest.approx(-100.0)  # terminal rewards stay the paper's
    plain = TrainingReward(progress=10.0, progress_gamma=1.0)
    assert plain(0.5, False, 3.0, 2.9) == pytest.approx(0.5 + 1.0)
    assert TrainingReward().is_paper_reward and not plain.is_paper_reward
    charged = TrainingReward(step_penalty=0.2)
    assert charged(0.0, False, 1.0, 1.0) == pytest.approx(-0.2) and charged(80.0, True, 1.0, 1.0) == 80.0
    assert not charged.is_paper_reward


def test_training_reward_turn_change_term_charges_reversing_the_turn_only():
    from drl_nav.env.shaping import ProgressShaping, TrainingReward

    reward = TrainingReward(turn_change=0.5, omega_max=1.0)
    left, right, left_again = np.array([0.5, 0.75]), np.array([0.5, 0.25]), np.array([0.5, 0.75])  # omega +-0.5
    assert not reward.is_paper_reward
    assert reward(0.0, False, 1.0, 1.0, left_again, left) == pytest.approx(0.0)  # turning on steadily is free
    assert reward(0.0, False, 1.0, 1.0, right, left) == pytest.approx(-0.5 * 1.0)  # +0.5 -> -0.5 rad/s
    assert reward(-100.0, True, 1.0, 1.0, right, left) == pytest.approx(-100.0)
    assert reward(0.0, False, 1.0, 1.0, right) == pytest.approx(0.0)  # no state before: nothing to compare

    class Scripted:
        def __init__(self):
            self.states = [right, left_again]

        def reset(self, seed=None):
            return left, {"distance_to_goal": 1.0}

        def step(self, action):
            return self.states.pop(0), 0.0, False, False, {"distance_to_goal": 1.0}

    env = ProgressShaping(Scripted(), reward)
    env.reset()
    assert env.step(None)[1] == pytest.approx(-0.5)  # left -> right
    assert env.step(None)[1] == pytest.approx(-0.5)  # right -> left: compared with the step before, not the reset
