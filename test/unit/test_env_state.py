"""The 24-value state (each in [0, 1]), angle wrap-around, and the action -> velocity mapping."""
from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from drl_nav.env import STATE_SIZE, EnvConfig, action_to_velocity, goal_distance_and_angle, normalise_state
from drl_nav.env.state import ANGLE, ANGULAR_VELOCITY, DISTANCE, LINEAR_VELOCITY
from drl_nav.sim import Pose2D, Twist2D

CONFIG = EnvConfig()
SECTORS = np.full(20, 5.0)


def state_for(distance=1.0, angle=0.0, v=0.0, omega=0.0, sectors=SECTORS, config=CONFIG) -> np.ndarray:
    return normalise_state(sectors, distance, angle, Twist2D(v, omega), config)


def test_paper_defaults():
    assert STATE_SIZE == 24
    assert (CONFIG.n_sectors, CONFIG.sector_range_scale, CONFIG.goal_distance_scale) == (20, 10.0, 10.0)
    assert (CONFIG.v_max, CONFIG.omega_max, CONFIG.goal_tolerance) == (1.0, 1.0, 0.1)
    assert (CONFIG.reward.goal_reward, CONFIG.reward.collision_reward) == (80.0, -100.0)
    assert CONFIG.laser_collision_range is None and CONFIG.max_steps is None


def test_state_is_float32_of_24():
    state = state_for()
    assert state.shape == (24,) and state.dtype == np.float32


EXTREME_DISTANCES = [0.0, 0.05, 10.0, 14.2, 28.3, 1e6]
EXTREME_ANGLES = [-math.pi, -math.pi + 1e-12, -1.0, 0.0, 1.0, math.pi - 1e-12, math.pi, 3 * math.pi, -7.5]
EXTREME_V = [-0.2, 0.0, 0.5, 1.0, 3.0]
EXTREME_OMEGA = [-5.0, -1.0, 0.0, 1.0, 5.0]


def test_every_component_stays_in_unit_interval_for_extreme_inputs():
    sector_sets = [np.zeros(20), np.full(20, 10.0), np.full(20, 30.0), np.linspace(0.0, 40.0, 20)]
    inputs = itertools.product(EXTREME_DISTANCES, EXTREME_ANGLES, EXTREME_V, EXTREME_OMEGA)
    for distance, angle, v, omega in inputs:
        for sectors in sector_sets:
            state = state_for(distance, angle, v, omega, sectors)
            assert np.all((state >= 0.0) & (state <= 1.0)), (distance, angle, v, omega)


@pytest.mark.parametrize("component, inputs, expected", [
    (DISTANCE, dict(distance=0.0), 0.0),
    (DISTANCE, dict(distance=5.0), 0.5),
    (DISTANCE, dict(distance=25.0), 1.0),           # 20x20 worlds: clipped at the fixed 10 m scale
    (ANGLE, dict(angle=0.0), 0.5),                  # straight ahead
    (ANGLE, dict(angle=math.pi / 2), 0.75),         # to the left
    (ANGLE, dict(angle=-math.pi / 2), 0.25),        # to the right
    (ANGLE, dict(angle=-math.pi), 0.0),
    (ANGLE, dict(angle=3 * math.pi / 2), 0.25),     # wrapped to -pi/2
    (LINEAR_VELOCITY, dict(v=0.0), 0.0),
    (LINEAR_VELOCITY, dict(v=0.5), 0.5),
    (LINEAR_VELOCITY, dict(v=1.0), 1.0),
    (ANGULAR_VELOCITY, dict(omega=-1.0), 0.0),
    (ANGULAR_VELOCITY, dict(omega=0.0), 0.5),
    (ANGULAR_VELOCITY, dict(omega=1.0), 1.0),
])
def test_component_values(component, inputs, expected):
    assert state_for(**inputs)[component] == pytest.approx(expected, abs=1e-6)


def test_sectors_are_scaled_by_the_fixed_range_and_clipped():
    state = state_for(sectors=np.array([0.0, 2.5, 10.0, 12.0] * 5))
    np.testing.assert_allclose(state[:20], [0.0, 0.25, 1.0, 1.0] * 5)


@pytest.mark.parametrize("bearing_deg, yaw_deg, expected_deg", [
    (179.0, -179.0, -2.0),   # across the +-180 deg seam
    (-179.0, 179.0, 2.0),
    (90.0, 0.0, 90.0),
    (0.0, 90.0, -90.0),
    (45.0, 45.0, 0.0),
])
def test_goal_angle_wraps_around(bearing_deg, yaw_deg, expected_deg):
    bearing = math.radians(bearing_deg)
    pose = Pose2D(1.0, 2.0, math.radians(yaw_deg))
    goal = (1.0 + 3.0 * math.cos(bearing), 2.0 + 3.0 * math.sin(bearing))
    distance, angle = goal_distance_and_angle(pose, goal)
    assert distance == pytest.approx(3.0)
    assert math.degrees(angle) == pytest.approx(expected_deg, abs=1e-9)
    assert state_for(distance, angle)[ANGLE] == pytest.approx((angle + math.pi) / (2 * math.pi), abs=1e-7)


@pytest.mark.parametrize("action, v, omega", [
    ((-1.0, -1.0), 0.0, -1.0),
    ((1.0, 1.0), 1.0, 1.0),
    ((0.0, 0.0), 0.5, 0.0),
    ((0.5, -0.25), 0.75, -0.25),
    ((5.0, -5.0), 1.0, -1.0),      # clipped
    (np.array([[-3.0, 2.0]]), 0.0, 1.0),
])
def test_action_to_velocity(action, v, omega):
    command = action_to_velocity(action, CONFIG)
    assert (command.v, command.omega, command.valid) == (pytest.approx(v), pytest.approx(omega), True)


def test_action_scale_follows_the_config():
    command = action_to_velocity((1.0, -1.0), EnvConfig(v_max=0.5, omega_max=2.0))
    assert (command.v, command.omega) == (0.5, -2.0)


@pytest.mark.parametrize("action", [(float("nan"), 0.0), (0.0, float("nan")), (float("inf"), 0.0)])
def test_non_finite_action_stops_and_is_flagged(action):
    assert tuple(action_to_velocity(action, CONFIG)) == (0.0, 0.0, False)


@pytest.mark.parametrize("action", [(1.0,), (1.0, 0.0, 0.0)])
def test_wrong_action_size_raises(action):
    with pytest.raises(ValueError, match="2 components"):
        action_to_velocity(action, CONFIG)


@pytest.mark.parametrize("field, value", [
    ("n_sectors", 0), ("sector_fov_deg", 400.0), ("goal_distance_scale", 0.0), ("v_max", -1.0),
    ("goal_tolerance", -0.1), ("laser_collision_range", 0.0), ("max_steps", 0),
])
def test_invalid_config_values_raise(field, value):
    with pytest.raises(ValueError, match=field):
        EnvConfig(**{field: value})
