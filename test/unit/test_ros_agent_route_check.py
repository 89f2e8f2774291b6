"""agent_node checks a checkpoint trained along a global route against the gazebo_env beside it."""
from __future__ import annotations

import pytest

pytest.importorskip("rospy")

from drl_nav.ros.agent_node import route_check  # noqa: E402

SCAN, MAP = {"use_map": False, "lookahead": 2.0}, {"use_map": True}


def test_a_matching_gazebo_env_is_only_noted():
    warn, line = route_check("m.pt", SCAN, True, False)
    assert not warn and "global_path:=scan" in line and line.endswith("as gazebo_env does")
    assert route_check("m.pt", MAP, True, True)[0] is False


@pytest.mark.parametrize("env_global_path, env_use_map, says", [
    (False, True, "gazebo_env runs without one: run it with global_path:=scan"),
    (True, True, "gazebo_env runs with global_path:=true: run it with global_path:=scan"),
    (None, True, "no gazebo_env beside this node to check, so run it with global_path:=scan"),
])
def test_a_missing_or_different_route_is_a_warning_that_says_what_to_pass(env_global_path, env_use_map, says):
    warn, line = route_check("m.pt", SCAN, env_global_path, env_use_map)
    assert warn and says in line


def test_a_map_trained_model_beside_a_scan_only_gazebo_env_is_a_warning():
    warn, line = route_check("m.pt", MAP, True, False)
    assert warn and "runs with global_path:=scan: run it with global_path:=true" in line
