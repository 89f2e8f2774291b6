"""Degenerate inputs and out-of-range config values are refused with an error naming the field."""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from drl_nav.env.config import EnvConfig, RewardConfig
from drl_nav.env.sectors import ScanGeometryError, bin_scan_into_sectors
from drl_nav.env.tracker import EpisodeTracker

SCAN = SimpleNamespace(angle_min=-math.pi / 2, angle_max=math.pi / 2, angle_increment=math.pi / 179,
                       range_min=0.05, range_max=10.0, ranges=np.full(180, 3.0))
POSE = SimpleNamespace(x=0.0, y=0.0, yaw=0.0)
TWIST = SimpleNamespace(v=0.0, omega=0.0)


@pytest.mark.parametrize("field, value", [
    ("goal_tolerance", math.nan), ("goal_tolerance", math.inf), ("max_steps", math.inf), ("max_steps", 2.5),
    ("max_steps", True), ("n_sectors", 2.5), ("laser_collision_range", math.inf), ("sector_range_scale", math.inf),
    ("goal_distance_scale", math.inf),
])
def test_env_config_refuses_non_finite_or_non_integer_values(field, value):
    with pytest.raises(ValueError, match=field):
        EnvConfig(**{field: value})


@pytest.mark.parametrize("field", ["goal_reward", "collision_reward", "linear_weight", "angular_weight"])
def test_reward_config_refuses_non_finite_values(field):
    with pytest.raises(ValueError, match=field):
        RewardConfig(**{field: math.nan})


def test_env_config_still_takes_numpy_integers():
    assert EnvConfig(max_steps=np.int64(50), n_sectors=np.int32(20)).max_steps == 50


@pytest.mark.parametrize("limit", [math.inf, math.nan, 2.5])
def test_tracker_refuses_a_non_integer_step_limit(limit):
    with pytest.raises(ValueError, match="max_steps"):
        EpisodeTracker(EnvConfig(), max_steps=limit)


def test_a_non_finite_goal_is_refused_rather_than_put_into_the_state():
    tracker = EpisodeTracker(EnvConfig(max_steps=5))
    with pytest.raises(ValueError, match="goal"):
        tracker.reset(SCAN, POSE, TWIST, (math.nan, 1.0))


@pytest.mark.parametrize("range_max", [math.nan, math.inf, 0.0])
def test_a_scan_without_a_finite_range_max_is_refused(range_max):
    scan = SimpleNamespace(**dict(vars(SCAN), range_max=range_max, ranges=np.full(180, np.inf)))
    with pytest.raises(ScanGeometryError, match="range_max"):
        bin_scan_into_sectors(scan, 20)
