"""Reward cases, the swept goal test, collision precedence, and terminated vs truncated in EpisodeTracker."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drl_nav.env import (
    OUTCOME_COLLISION,
    OUTCOME_GOAL,
    OUTCOME_RUNNING,
    OUTCOME_TIMEOUT,
    EnvConfig,
    EpisodeFinishedError,
    EpisodeTracker,
    RewardConfig,
    point_to_segment_distance,
    step_reward,
)
from drl_nav.sim import Pose2D, Scan, Twist2D

REWARD = RewardConfig()
STILL = Twist2D(0.0, 0.0)


def open_scan(ranges=None) -> Scan:
    """A 180 deg, 180-beam scan (the simulator's default laser) seeing nothing unless told."""
    values = np.full(180, np.inf) if ranges is None else ranges
    values = np.asarray(values, dtype=np.float32)
    return Scan(-math.pi / 2, math.pi / 2, math.pi / 179, 0.05, 10.0, values)


def scan_with_one_return(range_m: float) -> Scan:
    ranges = np.full(180, np.inf, dtype=np.float32)
    ranges[90] = range_m
    return open_scan(ranges)


def tracker_at(x=0.0, y=0.0, goal=(5.0, 0.0), max_steps=100, **config) -> EpisodeTracker:
    tracker = EpisodeTracker(EnvConfig(**config), max_steps=max_steps)
    tracker.reset(open_scan(), Pose2D(x, y, 0.0), STILL, goal)
    return tracker


@pytest.mark.parametrize("reached, collided, twist, expected", [
    (True, False, Twist2D(0.3, 0.2), 80.0),
    (False, True, Twist2D(0.3, 0.2), -100.0),
    (True, True, Twist2D(0.3, 0.2), -100.0),      # collision wins
    (False, False, Twist2D(1.0, 0.0), 1.0),
    (False, False, Twist2D(0.5, -0.75), -0.25),   # v - |omega|
    (False, False, Twist2D(0.0, 1.0), -1.0),
])
def test_step_reward(reached, collided, twist, expected):
    assert step_reward(reached, collided, twist, REWARD) == pytest.approx(expected)


def test_reward_weights_are_configurable():
    config = RewardConfig(goal_reward=100.0, collision_reward=-50.0, linear_weight=2.0, angular_weight=0.5)
    assert step_reward(True, False, STILL, config) == 100.0
    assert step_reward(False, True, STILL, config) == -50.0
    assert step_reward(False, False, Twist2D(0.5, -1.0), config) == pytest.approx(0.5)


@pytest.mark.parametrize("point, start, end, expected", [
    ((0.5, 0.05), (0.0, 0.0), (1.0, 0.0), 0.05),   # beside the middle
    ((2.0, 0.0), (0.0, 0.0), (1.0, 0.0), 1.0),     # past the end
    ((-0.3, 0.4), (0.0, 0.0), (1.0, 0.0), 0.5),    # before the start
    ((1.0, 1.0), (0.0, 0.0), (0.0, 0.0), math.sqrt(2.0)),  # zero-length step
])
def test_point_to_segment_distance(point, start, end, expected):
    assert point_to_segment_distance(point, start, end) == pytest.approx(expected)


@pytest.mark.parametrize("goal, outcome", [
    ((0.5, 0.05), OUTCOME_GOAL),      # passed within 0.1 m between two samples 0.5 m from it
    ((0.5, -0.1), OUTCOME_GOAL),      # exactly on the tolerance
    ((0.5, 0.15), OUTCOME_RUNNING),
    ((1.05, 0.0), OUTCOME_GOAL),      # end point within tolerance
    ((1.2, 0.0), OUTCOME_RUNNING),
])
def test_swept_goal_check(goal, outcome):
    tracker = tracker_at(goal=goal)
    result = tracker.step(open_scan(), Pose2D(1.0, 0.0, 0.0), Twist2D(1.0, 0.0), contact=False)
    assert result.outcome == outcome
    assert result.terminated == (outcome == OUTCOME_GOAL) and not result.truncated
    assert result.reward == pytest.approx(80.0 if outcome == OUTCOME_GOAL else 1.0)


def test_goal_tolerance_is_configurable():
    tracker = tracker_at(goal=(0.5, 0.3), goal_tolerance=0.35)
    assert tracker.step(open_scan(), Pose2D(1.0, 0.0, 0.0), STILL, False).outcome == OUTCOME_GOAL


def test_collision_terminates():
    result = tracker_at().step(open_scan(), Pose2D(0.1, 0.0, 0.0), STILL, contact=True)
    assert (result.outcome, result.terminated, result.truncated) == (OUTCOME_COLLISION, True, False)
    assert result.reward == -100.0


def test_collision_wins_over_goal_in_the_same_step():
    result = tracker_at(goal=(0.5, 0.0)).step(open_scan(), Pose2D(0.5, 0.0, 0.0), STILL, contact=True)
    assert (result.outcome, result.reward, result.terminated) == (OUTCOME_COLLISION, -100.0, True)
    assert result.reached_goal and result.collided


def test_step_limit_truncates():
    tracker = tracker_at(max_steps=3)
    spin = Twist2D(0.0, 1.0)
    results = [tracker.step(open_scan(), Pose2D(0.0, 0.0, 0.1 * i), spin, False) for i in range(1, 4)]
    assert [r.outcome for r in results] == [OUTCOME_RUNNING, OUTCOME_RUNNING, OUTCOME_TIMEOUT]
    assert [r.truncated for r in results] == [False, False, True]
    assert not any(r.terminated for r in results)
    assert results[-1].episode_return == pytest.approx(-3.0)


@pytest.mark.parametrize("contact, goal, outcome", [
    (False, (0.1, 0.0), OUTCOME_GOAL),
    (True, (5.0, 0.0), OUTCOME_COLLISION),
])
def test_terminating_on_the_last_step_is_not_a_truncation(contact, goal, outcome):
    tracker = tracker_at(goal=goal, max_steps=1)
    result = tracker.step(open_scan(), Pose2D(0.1, 0.0, 0.0), STILL, contact)
    assert (result.outcome, result.terminated, result.truncated) == (outcome, True, False)


@pytest.mark.parametrize("range_m, threshold, collided", [
    (0.15, 0.2, True),
    (0.25, 0.2, False),
    (-np.inf, 0.2, True),     # closer than range_min
    (np.nan, 0.2, False),     # a dropped beam is not an obstacle
    (0.15, None, False),      # laser collision is off by default
])
def test_laser_collision_range(range_m, threshold, collided):
    tracker = tracker_at(laser_collision_range=threshold)
    result = tracker.step(scan_with_one_return(range_m), Pose2D(0.1, 0.0, 0.0), STILL, contact=False)
    assert result.collided == collided
    assert result.outcome == (OUTCOME_COLLISION if collided else OUTCOME_RUNNING)


def test_step_before_reset_and_after_the_end_raise():
    with pytest.raises(EpisodeFinishedError, match="reset"):
        EpisodeTracker(max_steps=10).step(open_scan(), Pose2D(0.0, 0.0, 0.0), STILL, False)
    tracker = tracker_at()
    tracker.step(open_scan(), Pose2D(0.1, 0.0, 0.0), STILL, contact=True)
    with pytest.raises(EpisodeFinishedError, match="collision"):
        tracker.step(open_scan(), Pose2D(0.1, 0.0, 0.0), STILL, contact=False)


def test_max_steps_is_required():
    with pytest.raises(ValueError, match="max_steps"):
        EpisodeTracker(EnvConfig())
    assert EpisodeTracker(EnvConfig(max_steps=7)).max_steps == 7


def test_path_length_return_and_step_count_accumulate():
    tracker = tracker_at()
    poses = [Pose2D(0.3, 0.4, 0.0), Pose2D(0.3, 1.4, 0.0)]
    for pose in poses:
        result = tracker.step(open_scan(), pose, Twist2D(0.5, 0.25), False)
    assert result.step == 2 == tracker.steps
    assert result.path_length == pytest.approx(1.5)
    assert result.episode_return == pytest.approx(0.5)
    assert result.distance_to_goal == pytest.approx(math.hypot(4.7, 1.4))


def test_reset_starts_a_fresh_episode():
    tracker = tracker_at()
    tracker.step(open_scan(), Pose2D(0.1, 0.0, 0.0), STILL, contact=True)
    state = tracker.reset(open_scan(), Pose2D(0.0, 0.0, 0.0), STILL, (3.0, 4.0))
    assert (tracker.outcome, tracker.steps) == (OUTCOME_RUNNING, 0)
    assert (tracker.path_length, tracker.episode_return) == (0.0, 0.0)
    assert state[20] == pytest.approx(0.5)  # 5 m of the 10 m scale


def test_non_finite_pose_or_twist_raises():
    tracker = tracker_at()
    with pytest.raises(ValueError, match="finite"):
        tracker.step(open_scan(), Pose2D(float("nan"), 0.0, 0.0), STILL, False)
    with pytest.raises(ValueError, match="finite"):
        tracker.step(open_scan(), Pose2D(0.0, 0.0, 0.0), Twist2D(0.0, float("inf")), False)


def test_ros_shaped_inputs_give_identical_results():
    """What the gazebo_env node hands over (tuples of Python floats) gives the numbers of numpy float32."""
    rng = np.random.default_rng(7)
    ranges = rng.uniform(0.3, 12.0, 180).astype(np.float32)
    ranges[::17] = np.nan
    ranges[5] = -np.inf

    class Message:
        angle_min, angle_increment, range_min, range_max = -math.pi / 2, math.pi / 179, 0.05, 10.0

    message = Message()
    message.ranges = tuple(float(r) for r in ranges)
    results = []
    for scan in (open_scan(ranges), message):
        tracker = tracker_at(goal=(2.0, 1.0))
        results.append(tracker.step(scan, Pose2D(0.2, 0.1, 0.3), Twist2D(0.4, -0.2), False))
    np.testing.assert_array_equal(results[0].state, results[1].state)
    assert results[0].reward == results[1].reward
