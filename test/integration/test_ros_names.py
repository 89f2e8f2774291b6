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


TRAIN_IN_NAMESPACE = """<launch>
  <!-- One robot's training stack in its own namespace; /clock and /tf move into it (they are global in ROS). -->
  <group ns="{ns}">
    <remap from="/clock" to="clock"/>
    <remap from="/tf" to="tf"/>
    <remap from="/tf_static" to="tf_static"/>
    <include file="$(find drl_nav)/launch/train.launch">
      <arg name="agent" value="td3"/><arg name="seed" value="{seed}"/><arg name="epochs" value="1"/>
      <arg name="epoch_steps" value="300"/><arg name="eval_episodes" value="1"/><arg name="select_episodes" value="0"/>
      <arg name="out" value="{out}"/>
    </include>
  </group>
</launch>
"""


#: The nodes of one train.launch stack.
STACK = ("world_node", "gazebo_env", "agent_node")
#: (publisher, subscriber, topic) pairs of one stack that must meet inside its namespace.
STACK_LINKS = (("agent_node", "world_node", "r1/cmd_vel"), ("gazebo_env", "agent_node", "r1/nav_state"),
               ("agent_node", "gazebo_env", "r1/agent_ready"), ("world_node", "gazebo_env", "scan"),
               ("world_node", "agent_node", "clock"))


@pytest.mark.slow
def test_two_robots_train_side_by_side_on_one_master(roscore, tmp_path):
    """Two train.launch stacks under /run_a and /run_b, each its own roslaunch: each trains and ends by itself,
    and every name a node of one stack used lies in its own namespace.

    Checked on what the runs leave behind, not on the live graph: such a short run may end before a test could
    look at its topics. The master's log keeps every registration of nodes that have exited since."""
    import csv

    launches = {}
    for ns, seed in (("run_a", 1), ("run_b", 2)):
        wrapper = tmp_path / ("%s.launch" % ns)
        wrapper.write_text(TRAIN_IN_NAMESPACE.format(ns=ns, seed=seed, out=tmp_path / ns))
        launches[ns] = roscore.launch(str(wrapper), name=ns)
    for ns, launch in launches.items():
        try:
            assert launch.wait(timeout=300) == 0, launch.output()[-3000:]
        except subprocess.TimeoutExpired:
            raise AssertionError("%s did not end\n%s" % (ns, roscore.logs())) from None
        assert "agent_node: finished: trained td3 in %s: 1 epochs" % (tmp_path / ns) in launch.output()
        rows = list(csv.DictReader(open(tmp_path / ns / "log.csv")))
        assert len(rows) == 1 and int(rows[0]["env_steps"]) >= 300, rows
        assert (tmp_path / ns / "checkpoints" / "best.pt").is_file()
    registrations = roscore.topic_registrations()
    nodes = {node for _, _, node in registrations} - {"/rosout"}
    assert nodes == {"/%s/%s" % (ns, node) for ns in launches for node in STACK}, sorted(nodes)
    for ns in launches:
        used = {(kind, topic, node) for kind, topic, node in registrations if node.startswith("/%s/" % ns)}
        stray = sorted(item for item in used if not item[1].startswith("/%s/" % ns) and item[1] != "/rosout")
        assert not stray, stray  # e.g. a /r1/cmd_vel, /scan or /clock shared by both stacks
        for publisher, subscriber, topic in STACK_LINKS:
            name = "/%s/%s" % (ns, topic)
            assert ("PUB", name, "/%s/%s" % (ns, publisher)) in used, (name, publisher, sorted(used))
            assert ("SUB", name, "/%s/%s" % (ns, subscriber)) in used, (name, subscriber, sorted(used))
