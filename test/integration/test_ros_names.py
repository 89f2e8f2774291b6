"""ROS names: relative in every node, the robot's namespace set once by the launch files' ``robot`` argument, and
v_max / omega_max / control period shared by every node through one ``robot_limits`` parameter."""
from __future__ import annotations

import re
import subprocess

import pytest

pytestmark = pytest.mark.ros
RESULT = re.compile(r"gazebo_env: episode 1: (\w+) after (\d+) steps, return (-?[\d.]+), path ([\d.]+) m")


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    """An untrained GRU-Attention TD3 checkpoint."""
    from drl_nav.agents.config import AgentConfig
    from drl_nav.agents.td3 import TD3

    path = tmp_path_factory.mktemp("model") / "best.pt"
    TD3(AgentConfig(agent="gru_attention_td3"), 24, 2, seed=0).save(str(path))
    return str(path)


def test_the_robot_argument_moves_every_robot_topic_into_its_namespace(roscore, model):
    launch = roscore.launch("test.launch", dict(world="test2", model=model, robot="r2", mode="lockstep",
                                                episodes=0, max_steps=20))
    for topic in ("/r2/cmd_vel", "/r2/nav_state", "/r2/episode_result", "/r2/agent_ready"):
        roscore.wait_for_topic(topic, timeout=60)
    assert roscore.echo_once("/r2/nav_state", timeout=30)["step"] >= 0
    topics = dict(roscore.master.getPublishedTopics(""))
    assert not [t for t in topics if t.startswith("/r1/")], sorted(topics)
    assert "/scan" in topics and "/odom" in topics  # the world's sensors stay where they were
    assert launch.is_running(), roscore.logs()


def test_robot_limits_set_once_reach_the_world_and_the_agent(roscore, model):
    launch = roscore.launch("test.launch", dict(world="test2", model=model, mode="lockstep", episodes=1,
                                                max_steps=20, v_max=0.5, omega_max=0.5))
    try:
        assert launch.wait(timeout=90) == 0, roscore.logs()
    except subprocess.TimeoutExpired:
        raise AssertionError("the launch did not end\n" + roscore.logs()) from None
    found = RESULT.search(launch.output())
    assert found and int(found.group(2)) == 20, launch.output()[-3000:]
    assert 0.0 < float(found.group(4)) <= 0.5 * 0.1 * 20 + 1e-6  # never faster than the shared v_max


def test_a_node_that_disagrees_with_robot_limits_ends_naming_both(roscore, model):
    roscore.run(["rosparam", "set", "/robot_limits", "{v_max: 0.5}"])
    cases = [("agent_node", {"mode": "test", "model": model, "env": "{v_max: 0.8}"}, "~env/v_max is 0.8"),
             ("world_node", {"world": "test1", "sim": "{robot: {v_max: 0.8}}"}, "~sim/robot/v_max is 0.8")]
    for node, args, mine in cases:
        process = roscore.launch(node, args)
        assert process.wait(timeout=60) != 0
        output = process.output()
        assert mine in output and "/robot_limits/v_max is 0.5" in output, output[-2000:]
