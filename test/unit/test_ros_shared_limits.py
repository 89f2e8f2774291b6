"""robot_limits: one v_max / omega_max / control period for every node, and a clear error where a node disagrees."""
from __future__ import annotations

import pytest

pytest.importorskip("rospy")

from drl_nav.config import ConfigError  # noqa: E402
from drl_nav.ros.shared_limits import RobotLimits, apply_limits  # noqa: E402

SIM_KEYS = {"v_max": "robot/v_max", "omega_max": "robot/omega_max", "control_period": "control_period"}


def test_shared_limits_fill_in_a_nodes_config_and_unset_ones_keep_its_default():
    own = {"laser": {"noise_std": 0.05}}
    merged = apply_limits(RobotLimits(v_max=0.5, control_period=0.2), own, SIM_KEYS, "/world_node")
    assert merged == {"laser": {"noise_std": 0.05}, "robot": {"v_max": 0.5}, "control_period": 0.2}
    assert own == {"laser": {"noise_std": 0.05}}  # not modified
    assert apply_limits(RobotLimits(), own, SIM_KEYS, "/world_node") == own


def test_a_node_that_sets_a_different_value_is_an_error_naming_both():
    with pytest.raises(ConfigError) as error:
        apply_limits(RobotLimits(v_max=0.5), {"v_max": 0.8}, {"v_max": "v_max"}, "/agent_node", prefix="env/")
    message = str(error.value)
    assert "/agent_node: ~env/v_max is 0.8 but /robot_limits/v_max is 0.5" in message
    assert apply_limits(RobotLimits(v_max=0.5), {"v_max": 0.5}, {"v_max": "v_max"}, "/agent_node") == {"v_max": 0.5}


@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf"), "fast"])
def test_limits_must_be_finite_and_positive(value):
    with pytest.raises(ValueError):
        RobotLimits(v_max=value)
