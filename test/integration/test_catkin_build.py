"""The built catkin workspace: generated messages, package lookup, node relays, and the roscore fixture."""
from __future__ import annotations

import io
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

import ros_fixtures
from ros_fixtures import PACKAGE, REPO_ROOT, SRC_DIR

pytestmark = pytest.mark.ros


def is_running(pid: int) -> bool:
    """True while ``pid`` exists and is not a zombie waiting to be reaped."""
    try:
        with open("/proc/%d/stat" % pid) as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_generated_messages_import_next_to_the_core():
    """The devel space joins src/drl_nav and the generated drl_nav.msg / drl_nav.srv in one package."""
    import drl_nav
    import drl_nav.config
    from drl_nav.msg import Contact, EpisodeResult, NavState
    from drl_nav.srv import ResetWorld, ResetWorldRequest, ResetWorldResponse

    assert Path(drl_nav.config.__file__).resolve().parent == (SRC_DIR / PACKAGE).resolve()
    assert NavState._type == "drl_nav/NavState"
    assert ResetWorld._type == "drl_nav/ResetWorld"
    assert ResetWorld._request_class is ResetWorldRequest and ResetWorld._response_class is ResetWorldResponse
    assert dict(zip(Contact.__slots__, Contact._slot_types))["in_contact"] == "bool"
    assert "geometry_msgs/Pose2D" in EpisodeResult._slot_types


def test_nav_state_round_trips_through_serialization():
    from drl_nav.msg import NavState

    state = NavState(episode=3, step=7, state=[0.5] * 24, reward=-1.25, terminated=True, truncated=False,
                     outcome=NavState.OUTCOME_COLLISION, distance_to_goal=2.0)
    buffer = io.BytesIO()
    state.serialize(buffer)
    decoded = NavState().deserialize(buffer.getvalue())
    assert list(decoded.state) == [0.5] * 24
    assert (decoded.episode, decoded.step, decoded.outcome) == (3, 7, "collision")
    assert decoded.terminated and not decoded.truncated


def test_rospack_finds_this_repository():
    found = subprocess.run(["rospack", "find", PACKAGE], capture_output=True, text=True, check=True)
    package_dir = Path(found.stdout.strip())
    assert (package_dir / "package.xml").resolve() == (REPO_ROOT / "package.xml").resolve()


def test_roslaunch_finds_node_relays_that_can_import_torch():
    """roslaunch runs catkin's devel-space relay of each node; its interpreter must be the venv's."""
    import roslib.packages

    interpreters = {}
    for node in sorted((REPO_ROOT / "nodes").iterdir()):
        matches = roslib.packages.find_node(PACKAGE, node.name)
        assert matches, "roslaunch cannot find node %s" % node.name
        shebang = Path(matches[0]).read_text().splitlines()[0]
        interpreters.setdefault(shebang[2:].strip(), []).append(matches[0])
    for interpreter, relays in interpreters.items():
        probe = subprocess.run(interpreter.split() + ["-c", "import torch, rospy"],
                               capture_output=True, text=True)
        assert probe.returncode == 0, "%s run under %s, which cannot import torch and rospy:\n%s" % (
            ", ".join(relays), interpreter, probe.stderr)


def test_roscore_fixture_starts_a_master_on_its_own_port(roscore):
    assert roscore.master.getPid() > 0
    assert roscore.uri.endswith(":%d" % roscore.port) and roscore.port != 11311
    assert roscore.env["ROS_MASTER_URI"] == roscore.uri == os.environ["ROS_MASTER_URI"]
    assert Path(roscore.env["ROS_LOG_DIR"]).is_dir()
    assert roscore.master.lookupNode("/rosout")


def test_launched_processes_reach_the_master_and_stop(roscore):
    talker = roscore.launch(["rostopic", "pub", "-r", "5", "/chatter", "std_msgs/String", "data: hello"])
    assert roscore.wait_for_topic("/chatter") == "std_msgs/String"
    assert roscore.echo_once("/chatter") == {"data": "hello"}
    talker.stop()
    assert not talker.is_running()


def test_rosrun_resolves_each_node_to_its_relay():
    """One match per node: the workspace's package view keeps .catkin_ws out of rosrun's search."""
    import roslib.packages

    for node in sorted((REPO_ROOT / "nodes").iterdir()):
        resolved = subprocess.run(["rosrun", "--prefix", "echo", PACKAGE, node.name],
                                  stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=60)
        assert resolved.stdout.strip() == roslib.packages.find_node(PACKAGE, node.name)[0], resolved.stdout


def test_launch_file_nodes_stop_with_the_fixture(roscore, tmp_path):
    """roslaunch resolves $(find drl_nav); it puts each node in its own session, yet stopping it ends them."""
    launch_file = tmp_path / "talker.launch"
    launch_file.write_text(
        '<launch>\n'
        '  <arg name="text" doc="what the talker says"/>\n'
        '  <param name="package_dir" value="$(find drl_nav)"/>\n'
        '  <node pkg="rostopic" type="rostopic" name="talker"\n'
        '        args="pub -r 5 /chatter std_msgs/String \'data: $(arg text)\'"/>\n'
        '</launch>\n'
    )
    launched = roscore.launch(str(launch_file), {"text": "hi"})
    roscore.wait_for_node("/talker")
    assert roscore.echo_once("/chatter") == {"data": "hi"}
    package_dir = Path(roscore.master.getParam("/package_dir"))
    assert (package_dir / "package.xml").resolve() == (REPO_ROOT / "package.xml").resolve()
    node_pids = ros_fixtures.descendants(launched.pid)
    assert node_pids
    launched.stop()
    still_running = [pid for pid in node_pids if is_running(pid)]
    assert not still_running, roscore.logs()


def test_a_process_ignoring_sigint_is_killed(roscore):
    stubborn = roscore.launch(["bash", "-c", "trap '' INT; echo trapped; sleep 300"])
    deadline = time.monotonic() + 30
    while "trapped" not in stubborn.output():  # bash has installed the trap (on a loaded CPU, not within 0.2 s)
        assert time.monotonic() < deadline and stubborn.is_running(), stubborn.output()
        time.sleep(0.05)
    assert stubborn.stop(timeout=1.0) == -signal.SIGKILL
