"""The launch files as a person runs them: world.launch, test.launch, train.launch and robot.launch.

env.launch's own behaviour (NavEnv equivalence, seeds, goals, a namespace) is tested in test_gazebo_env.py;
here: what the launch files add (args, the agent, the end of a run, recording, side-by-side runs, a robot).
"""
from __future__ import annotations

import json
import math
import re
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

import pytest
import yaml

from ros_fixtures import REPO_ROOT

pytestmark = pytest.mark.ros
LAUNCH_DIR = REPO_ROOT / "launch"
PROBE = str(REPO_ROOT / "test" / "integration" / "probes" / "launch_probe.py")
LAUNCH_FILES = sorted(path.name for path in LAUNCH_DIR.glob("*.launch"))
#: Each node's private parameters come from this file of config/.
NODE_CONFIG = {"world_node": "world.yaml", "gazebo_env": "env.yaml", "agent_node": "agent.yaml"}
#: An episode's line at INFO (world_node's start-up placement, "reset 1 (start-up) in", is not one).
EPISODE_LINE = re.compile(r"\[INFO\] [^\n]*(gazebo_env: episode \d+|world_node: reset \d+ in|agent_node: episode \d+)")


def probe(roscore, *args, timeout=90.0):
    result = roscore.run([sys.executable, PROBE] + [str(a) for a in args], timeout=timeout, check=False)
    assert result.returncode == 0, result.stderr[-3000:] + roscore.logs()
    return json.loads(result.stdout.strip().splitlines()[-1])


def dump_params(launch_file, *args):
    """The parameters roslaunch would set (``roslaunch --dump-params``; no master, nothing started)."""
    result = subprocess.run(["roslaunch", "--dump-params", "drl_nav", launch_file] + list(args),
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    return yaml.safe_load(result.stdout)


@pytest.mark.parametrize("launch_file", LAUNCH_FILES)
def test_every_arg_is_documented_and_every_node_loads_its_config(launch_file):
    root = ElementTree.parse(str(LAUNCH_DIR / launch_file)).getroot()
    for arg in root.iter("arg"):
        if "default" in arg.attrib:  # a declaration (an <include>'s <arg value=...> passes one on)
            assert arg.get("doc"), "%s: <arg name=%r> has no doc" % (launch_file, arg.get("name"))
    for node in root.iter("node"):
        if node.get("pkg") == "drl_nav" and node.get("type") in NODE_CONFIG:  # bag_recorder has no config file
            loads = [r.get("file") for r in node.iter("rosparam") if r.get("command") == "load"]
            config = "$(find drl_nav)/config/%s" % NODE_CONFIG[node.get("type")]
            assert config in loads, "%s: node %s does not load %s" % (launch_file, node.get("name"), config)
    dump_params(launch_file)  # every substitution resolves with the defaults


def test_train_launch_passes_agent_seed_epochs_and_out_to_a_train_mode_agent():
    params = dump_params("train.launch", "agent:=gru_td3", "seed:=7", "epochs:=3", "out:=/tmp/run7")
    assert params["/use_sim_time"] is True
    assert params["/world_node/mode"] == "lockstep" and params["/world_node/world"] == "train"
    agent = {key.split("/")[-1]: value for key, value in params.items() if key.startswith("/agent_node/")}
    assert agent == {"mode": "train", "agent": "gru_td3", "seed": 7, "epochs": 3, "out": "/tmp/run7",
                     "max_speed": 1.0, "resume": False}
    assert params["/world_node/seed"] == 7 and params["/gazebo_env/first_seed"] == 7
    assert "/agent_node/epochs" not in dump_params("train.launch")  # default: the training config's


def test_test_launch_verbose_sets_every_nodes_log_episodes():
    for args, expected in (((), True), (("verbose:=false",), False)):
        params = dump_params("test.launch", *args)
        for node in ("world_node", "gazebo_env", "agent_node"):
            assert params["/%s/log_episodes" % node] is expected, (args, node)


def test_scan_rate_in_realtime_mode(roscore, tmp_path):
    """rostest's hztest on scan: 30 Hz of wall time (the sim rate) at real_time_factor 1."""
    # rostest runs .test files of a package: a throwaway one, on ROS_PACKAGE_PATH for this call only.
    package = tmp_path / "drl_nav_launch_tests"
    package.mkdir()
    (package / "package.xml").write_text(
        '<package format="2"><name>drl_nav_launch_tests</name><version>0.0.0</version>'
        '<description>hztest of drl_nav</description><maintainer email="a@b.c">a</maintainer>'
        '<license>BSD</license></package>')
    (package / "scan_hz.test").write_text("""<launch>
  <include file="$(find drl_nav)/launch/world.launch"><arg name="world" value="train"/></include>
  <test test-name="scan_hz" pkg="rostest" type="hztest" name="scan_hz" time-limit="60">
    <param name="topic" value="scan"/>
    <param name="hz" value="30.0"/>
    <param name="hzerror" value="4.0"/>
    <param name="test_duration" value="5.0"/>
    <param name="wait_time" value="30.0"/>
    <param name="wall_clock" value="true"/>
  </test>
</launch>
""")
    env = dict(roscore.env, ROS_PACKAGE_PATH="%s:%s" % (tmp_path, roscore.env.get("ROS_PACKAGE_PATH", "")))
    result = subprocess.run(["rostest", "--reuse-master", "--text", "drl_nav_launch_tests", "scan_hz.test"],
                            env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]
    # With --text (the test's output on stdout) rostest exits 0 even when hztest fails: read the summary.
    assert "* RESULT: SUCCESS" in result.stdout, result.stdout[-4000:]


def test_test_launch_runs_its_episodes_records_them_and_ends(roscore, tmp_path, gru_att_model):
    bag_dir = tmp_path / "bags"  # does not exist yet: record:=true creates it
    launch = roscore.launch("test.launch", dict(world="test2", mode="lockstep", max_steps=30, episodes=2,
                                                model=gru_att_model, record=True, bag_dir=bag_dir))
    try:
        launch.wait(timeout=90)  # the agent node ends the launch after 2 episodes
    except subprocess.TimeoutExpired:
        states = roscore.echo_once("/r1/nav_state", timeout=10)
        hint = ""
        if states["step"] == 0:  # lockstep waits for the agent's first command, which never came
            hint = "the run is stuck at step 0: agent_node's first r1/cmd_vel went out before world_node subscribed\n"
        raise AssertionError("test.launch did not end after its 2 episodes\n" + hint + roscore.logs()) from None
    log = launch.output()
    lines = [line for line in log.splitlines() if "gazebo_env: episode" in line and "after" in line]
    assert len(lines) == 2, log[-4000:]
    assert "gazebo_env: episode 1: timeout after 30 steps, return" in lines[0]  # one readable line each
    assert re.search(r"\[INFO\] [^\n]*agent_node: episode 2 ended: timeout after 30 steps", log), log[-4000:]
    assert "Traceback" not in log
    # A normal end reads as one: a "finished" line, then roslaunch's own shutdown, as after Ctrl-C.
    assert "REQUIRED process" not in log and "agent_node: finished: 2 episodes done" in log, log[-3000:]
    assert launch.popen.returncode == 0
    bags = list(bag_dir.glob("gru_attention_td3_*.bag"))
    assert len(bags) == 1, (list(bag_dir.iterdir()), log[-3000:])  # closed: no .bag.active left
    info = yaml.safe_load(roscore.run(["rosbag", "info", "--yaml", str(bags[0])]).stdout)
    counts = {topic["topic"]: topic["messages"] for topic in info["topics"]}
    # Resolved names, as `rosbag record` users expect. (Only some of the commands: lockstep runs 30 steps in a
    # fraction of a second, and the recorder may connect to the agent's publisher after the first ones.)
    for topic in ("/scan", "/odom", "/r1/cmd_vel", "/tf", "/tf_static", "/r1/nav_state", "/goal", "/map", "/clock"):
        assert counts.get(topic, 0) > 0, (topic, counts)
    assert counts["/r1/episode_result"] == 2


def test_test_launch_takes_the_agent_from_the_checkpoint_when_agent_is_not_given(roscore, tmp_path):
    from drl_nav.agents.config import AgentConfig
    from drl_nav.agents.td3 import TD3

    (tmp_path / "run" / "checkpoints").mkdir(parents=True)
    TD3(AgentConfig(agent="gru_td3"), 24, 2, seed=0).save(str(tmp_path / "run" / "checkpoints" / "best.pt"))
    launch = roscore.launch("test.launch", dict(world="test2", mode="lockstep", max_steps=10, episodes=1,
                                                model=tmp_path / "run"))
    try:
        assert launch.wait(timeout=90) == 0, launch.output()[-4000:]
    except subprocess.TimeoutExpired:
        raise AssertionError("test.launch without agent:= did not end after its episode\n" + roscore.logs()) from None
    log = launch.output()
    assert "agent_node: gru_td3 policy from %s" % (tmp_path / "run" / "checkpoints" / "best.pt") in log, log[-4000:]
    assert "agent_node: finished: 1 episodes done" in log, log[-4000:]


def test_bags_are_named_after_the_agent_else_the_model():
    def prefix(*args):
        return dump_params("test.launch", "record:=true", *args)["/recorder/prefix"]

    assert prefix() == "gru_attention_td3"
    assert prefix("agent:=td3") == "td3"
    assert prefix("model:=generalist/gru_td3") == "gru_td3"
    assert prefix("model:=/data/runs/seed_1/checkpoints/best.pt") == "best"
    assert prefix("agent:=gru_td3", "model:=/data/runs/seed_1/") == "gru_td3"


def test_test_launch_verbose_false_logs_no_episode_at_info(roscore, gru_att_model):
    launch = roscore.launch("test.launch", dict(world="test2", mode="lockstep", max_steps=20, episodes=2,
                                                model=gru_att_model, verbose=False))
    try:
        assert launch.wait(timeout=90) == 0, launch.output()[-4000:]
    except subprocess.TimeoutExpired:
        raise AssertionError("test.launch verbose:=false did not end after its 2 episodes\n" + roscore.logs()) from None
    log = launch.output()
    assert "agent_node: finished: 2 episodes done" in log, log[-4000:]
    assert not EPISODE_LINE.search(log), EPISODE_LINE.search(log).group(0)


SIDE_BY_SIDE = """<launch>
  <!-- Two runs on one master: everything relative, /clock and /tf moved into each run's namespace. -->
  <group ns="run_a">
    <remap from="/clock" to="clock"/>
    <remap from="/tf" to="tf"/>
    <remap from="/tf_static" to="tf_static"/>
    <remap from="scan" to="laser/scan"/>
    <include file="$(find drl_nav)/launch/test.launch">
      <arg name="world" value="test1"/><arg name="model" value="{model}"/><arg name="episodes" value="0"/>
      <arg name="real_time_factor" value="2.0"/>
    </include>
  </group>
  <group ns="run_b">
    <remap from="/clock" to="clock"/>
    <remap from="/tf" to="tf"/>
    <remap from="/tf_static" to="tf_static"/>
    <include file="$(find drl_nav)/launch/test.launch">
      <arg name="world" value="test2"/><arg name="model" value="{model}"/><arg name="episodes" value="0"/>
      <arg name="real_time_factor" value="1.0"/>
    </include>
  </group>
</launch>
"""


def test_two_test_launches_run_side_by_side_under_namespaces(roscore, tmp_path, gru_att_model):
    wrapper = tmp_path / "side_by_side.launch"
    wrapper.write_text(SIDE_BY_SIDE.format(model=gru_att_model))
    roscore.launch(str(wrapper))
    for ns in ("/run_a", "/run_b"):
        roscore.wait_for_topic(ns + "/r1/cmd_vel", timeout=60)  # the agents have loaded their policies
    seen = probe(roscore, "watch", 4.0, "--ns", "/run_a", "--ns", "/run_b", "--clock")
    topics = dict(roscore.master.getPublishedTopics(""))
    for name in ("/clock", "/tf", "/scan", "/odom", "/r1/cmd_vel", "/r1/nav_state", "/run_a/scan"):
        assert name not in topics, name
    for name in ("/run_a/laser/scan", "/run_b/scan", "/run_a/tf", "/run_b/tf", "/run_a/r1/path", "/run_b/goal"):
        assert name in topics, name
    # Each run has its own world: test2's fixed goal is 18.5, 18.5 (a distance of 24 m at the start).
    goal_a, goal_b = (roscore.echo_once(ns + "/goal")["pose"]["position"] for ns in ("/run_a", "/run_b"))
    assert (goal_b["x"], goal_b["y"]) == (18.5, 18.5) and (goal_a["x"], goal_a["y"]) != (18.5, 18.5)
    for ns in ("/run_a", "/run_b"):
        run = seen[ns]
        assert len(run["states"]) > 10 and len(run["odom"]) > 10, ns
        moved = math.hypot(run["odom"][-1][1] - run["odom"][0][1], run["odom"][-1][2] - run["odom"][0][2])
        assert moved > 0.05 or run["results"], (ns, run["odom"][0], run["odom"][-1])  # the agent drives
        assert run["clock"] and run["clock"][-1] >= run["states"][-1][4]
    # Each run keeps its own sim time: run_a ticks twice as fast as run_b.
    span = {ns: seen[ns]["clock"][-1] - seen[ns]["clock"][0] for ns in seen}
    assert span["/run_a"] == pytest.approx(2.0 * span["/run_b"], rel=0.25), span


ROBOT_SIM = """<launch>
  <!-- The world node standing in for a robot: its topics renamed as a driver would name them, and its
       own goal announcement moved away (a real robot has none; goals come from rviz). -->
  <remap from="scan" to="/p3dx/laser/scan"/>
  <remap from="odom" to="/p3dx/pose"/>
  <remap from="goal" to="/sim/goal"/>
  <include file="$(find drl_nav)/launch/world.launch">
    <arg name="world" value="{world}"/>
    <arg name="robot" value="/p3dx"/>  <!-- its command topic: /p3dx/cmd_vel -->
  </include>
</launch>
"""


def test_robot_launch_drives_toward_a_2d_nav_goal(roscore, tmp_path, gru_att_model):
    """robot.launch on a 'robot' with renamed topics: no resets, no contact; an rviz goal starts an episode."""
    from test_gazebo_env import room_world

    world = room_world(tmp_path)  # start (1, 1) facing +x in a 5 x 5 m room
    robot = tmp_path / "robot_sim.launch"
    robot.write_text(ROBOT_SIM.format(world=world))
    roscore.launch(str(robot), name="robot_sim")
    launch = roscore.launch("robot.launch", dict(model=gru_att_model, scan="/p3dx/laser/scan", odom="/p3dx/pose",
                                                 cmd_vel="/p3dx/cmd_vel", map_frame="map", use_sim_time=True,
                                                 max_speed=0.2))
    roscore.wait_for_topic("/p3dx/cmd_vel", timeout=60)  # the agent has loaded its policy
    seen = probe(roscore, "goal", 3.0, 2.5, "/move_base_simple/goal", 3.0, "--odom", "/p3dx/pose")["/"]
    first = seen["states"][0]
    assert first[:3] == [1, 0, "running"]
    assert first[3] == pytest.approx(math.hypot(3.0 - 1.0, 2.5 - 1.0), abs=0.05)  # toward the rviz goal
    assert len(seen["states"]) > 10
    speeds = [odom[3] for odom in seen["odom"]]
    assert max(speeds) > 0.0 and max(speeds) <= 0.2 + 1e-6, max(speeds)  # moving, under ~max_speed
    assert "Traceback" not in launch.output()
    robot_log = roscore.processes[0].output()
    assert "world_node: reset 1 (start-up)" in robot_log and "world_node: reset 2 " not in robot_log  # no reset
