"""The launch helpers without a master: run_launch's reading of roslaunch output, evaluate --ros's error text,
and bag_recorder's name resolution and rosbag command (no shell, resolved names)."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

pytest.importorskip("rosgraph")

from drl_nav.ros import run_launch  # noqa: E402
from drl_nav.ros.bag_recorder import resolve_topics, rosbag_command  # noqa: E402
from drl_nav.ros.ros_eval import launch_errors  # noqa: E402
from drl_nav.ros.run_launch import LaunchWatch, absolute_path_args, roslaunch_command  # noqa: E402

LAUNCH_DIR = Path(__file__).resolve().parents[2] / "launch"
FATAL = ("[FATAL] [1797443938.011018, 0.000000]: agent_node: ~model missing.pt: no such checkpoint or model "
         "directory (relative to this node's working directory /home/me/.ros)")
# What roslaunch printed when test.launch's agent_node failed (colour codes included).
RULE = "=" * 80
FAILED_LAUNCH = """process[agent_node-3]: started with pid [17756]
%s
\x1b[31m%sREQUIRED process [agent_node-3] has died!
process has died [pid 17756, exit code 1, cmd /ws/devel/lib/drl_nav/agent_node __name:=agent_node].
log file: /home/me/.ros/log/x/agent_node-3*.log
Initiating shutdown!
%s\x1b[0m
[agent_node-3] killing on exit
""" % (FATAL, RULE, RULE)
FINISHED_LAUNCH = """[INFO] [1.0, 25.3]: agent_node: finished: 2 episodes done
[agent_node-3] killing on exit
shutting down processing monitor...
"""


def watch(text):
    found = LaunchWatch()
    for line in text.splitlines(True):
        found.feed(line)
    return found


def test_a_required_node_that_died_is_named_with_its_status_and_fatal_message():
    found = watch(FAILED_LAUNCH)
    assert found.exit_codes == {"agent_node-3": 1}
    assert found.failure() == ("agent_node exited with status 1: agent_node: ~model missing.pt: no such checkpoint "
                               "or model directory (relative to this node's working directory /home/me/.ros)")


def test_a_node_that_died_unrequired_and_a_clean_end():
    found = watch("[gazebo_env-2] process has died [pid 12, exit code -11, cmd x].\n")
    assert found.failure() == "gazebo_env exited with status -11"
    assert watch("[recorder-4] process has finished cleanly\n" + FINISHED_LAUNCH).failure() is None


# Ctrl-C to agent_node alone: it logs where training stopped, exits 130, and roslaunch reports a required death.
INTERRUPTED_LAUNCH = """\x1b[33m[WARN] [1.0, 80.0]: agent_node: interrupted: training stopped in epoch 2/5 at env step
552; /runs/td3/checkpoints/last.pt (epoch 1, env step 317) kept: resume with resume:=true\x1b[0m
\x1b[31m%sREQUIRED process [agent_node-3] has died!
process has died [pid 21828, exit code 130, cmd /ws/devel/lib/drl_nav/agent_node __name:=agent_node].
""" % RULE


def test_an_interrupted_node_is_no_failure_but_a_status_130_without_its_line_is():
    found = watch(INTERRUPTED_LAUNCH)
    assert found.interrupted == ["agent_node"] and found.exit_codes == {"agent_node-3": 130}
    assert found.failure() is None
    assert watch(INTERRUPTED_LAUNCH.replace("interrupted:", "stopped:")).failure() == (
        "agent_node exited with status 130")
    assert watch(FINISHED_LAUNCH).interrupted == []

def test_roslaunch_command_for_a_package_file_or_a_path(tmp_path):
    assert roslaunch_command("test.launch", ["world:=test2"]) == [
        "roslaunch", "--screen", "drl_nav", "test.launch", "world:=test2"]
    path = str(tmp_path / "mine.launch")
    assert roslaunch_command(path, []) == ["roslaunch", "--screen", path]


def test_evaluate_ros_error_keeps_every_fatal_line_whole():
    text = launch_errors(FAILED_LAUNCH)
    assert FATAL in text  # the whole line, not a tail cut mid-word
    assert "process has died [pid 17756, exit code 1" in text and "\x1b" not in text
    assert launch_errors("[INFO] [1, 2]: all good\n") == ""


def test_recorded_topics_are_resolved_in_the_namespace_and_remaps():
    argv = ["bag_recorder", "__name:=recorder", "__ns:=/run_a", "/clock:=clock", "scan:=laser/scan"]
    topics = ["scan", "odom", "r1/cmd_vel", "/tf", "/clock"]
    assert resolve_topics(topics, "/run_a/recorder", argv) == [
        "/run_a/laser/scan", "/run_a/odom", "/run_a/r1/cmd_vel", "/tf", "/run_a/clock"]
    assert resolve_topics(topics, "/recorder", ["bag_recorder"]) == ["/scan", "/odom", "/r1/cmd_vel", "/tf", "/clock"]


def test_rosbag_command_is_an_argument_vector_with_the_folder_as_given():
    folder = "my bags/b`touch INJECTED`d"
    command = rosbag_command(folder, "td3", ["/scan", "/r1/cmd_vel"], ["x", "__name:=recorder", "__log:=/l.log",
                                                                      "scan:=laser"])
    assert command == ["rosbag", "record", "-o", folder + "/td3", "/scan", "/r1/cmd_vel", "__name:=recorder",
                       "__log:=/l.log"]


def test_run_launch_makes_relative_file_arguments_absolute(tmp_path):
    (tmp_path / "worlds").mkdir()
    (tmp_path / "worlds" / "mine.yaml").write_text("image: x.pgm\n")
    args = ["model:=models/td3", "out:=runs/a", "bag_dir:=my bags", "world:=test2", "world:=worlds/mine.yaml",
            "model:=/abs/m.pt", "episodes:=5", "rviz:=true"]
    assert absolute_path_args(args, str(tmp_path)) == [
        "model:=%s/models/td3" % tmp_path, "out:=%s/runs/a" % tmp_path, "bag_dir:=%s/my bags" % tmp_path,
        "world:=test2", "world:=%s/worlds/mine.yaml" % tmp_path, "model:=/abs/m.pt", "episodes:=5", "rviz:=true"]


def test_run_launch_leaves_a_shipped_models_name_alone_unless_such_a_path_exists_here(tmp_path):
    from drl_nav.checkpoint_paths import shipped_model_dir

    if not os.path.isdir(shipped_model_dir("generalist/td3")):
        pytest.skip("no shipped generalist td3 model")
    assert absolute_path_args(["model:=generalist/td3"], str(tmp_path)) == ["model:=generalist/td3"]
    (tmp_path / "generalist" / "td3").mkdir(parents=True)
    assert absolute_path_args(["model:=generalist/td3"], str(tmp_path)) == ["model:=%s/generalist/td3" % tmp_path]


def test_run_launch_refuses_an_argument_the_launch_file_does_not_take_before_starting_anything(tmp_path, monkeypatch,
                                                                                              capsys):
    """roslaunch drops ``wrold:=test2`` silently and runs the default world; run_launch names the typo."""
    pytest.importorskip("roslaunch")

    def no_roslaunch(*args, **kwargs):
        raise AssertionError("roslaunch started")

    monkeypatch.setattr(run_launch.subprocess, "Popen", no_roslaunch)
    test_launch = str(LAUNCH_DIR / "test.launch")
    assert run_launch.run(test_launch, ["wrold:=test2", "episodes:=1"]) == run_launch.EXIT_USAGE
    error = capsys.readouterr().err
    assert "test.launch has no argument 'wrold' (did you mean 'world'?)" in error, error
    mine = tmp_path / "mine.launch"
    mine.write_text('<launch><arg name="a" default="1"/><group ns="g"><arg name="b" default="2"/></group>'
                    '<include file="other.launch"><arg name="c" value="3"/></include></launch>')
    assert run_launch.launch_arg_names(str(mine)) == ["a", "b"]
    assert run_launch.unknown_arg_error(str(mine), ["a:=1", "b:=2", "__ns:=x"]) is None
    assert "has no argument 'c'" in run_launch.unknown_arg_error(str(mine), ["c:=3"])
    assert run_launch.unknown_arg_error(test_launch, ["world:=test2", "robot:=r2", "record:=true"]) is None
