"""Episode bags against ROS itself: its rosbag API reads them, and `rosbag play` delivers them to subscribers."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from drl_nav.eval import evaluate
from drl_nav.eval.outputs.bags import read_bag_summary
from ros_fixtures import REPO_ROOT

pytestmark = pytest.mark.ros
PROBES = REPO_ROOT / "test" / "integration" / "probes"
STEPS = 15


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    """Bags of the DWA baseline: 2 episodes in test1 and 2 in test2 (the nominal one and a noisy repeat)."""
    out = tmp_path_factory.mktemp("bags")
    evaluate(["dwa"], "test1,test2", episodes=2, out=str(out), record_bags=True, max_steps=STEPS, figures=False,
             print_table=False, progress=False)
    paths = sorted(str(p) for p in out.glob("bags/dwa/*/episode_*.bag"))
    assert len(paths) == 4
    return paths


def read_with_rosbag(paths):
    result = subprocess.run([sys.executable, str(PROBES / "bag_read.py")] + list(paths), capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-3000:]
    return json.loads(result.stdout.strip().splitlines()[-1]), result.stderr


def test_ros_rosbag_reads_every_bag(bags):
    found, stderr = read_with_rosbag(bags)
    # rosbag warns on stderr when a stored md5sum does not match the stored definition.
    assert "WARNING" not in stderr and "md5sum" not in stderr, stderr
    for path in bags:
        ours = read_bag_summary(path)
        ros = found[path]
        assert set(ros["topics"]) == set(ours["topics"]) == {
            "/scan", "/odom", "/r1/cmd_vel", "/tf", "/r1/nav_state", "/goal", "/map"}
        for topic, entry in ros["topics"].items():
            assert entry["count"] == entry["read"] == ours["topics"][topic]["count"], topic
            assert entry["read_type"] == entry["type"], topic
            assert entry["md5sum"] == ros["installed_md5"][entry["type"]], topic
        assert ros["topics"]["/r1/nav_state"]["type"] == "drl_nav/NavState"
        assert ros["topics"]["/r1/nav_state"]["count"] == ros["topics"]["/r1/cmd_vel"]["count"] + 1
        assert ros["start"] == pytest.approx(ours["start"], abs=1e-6)
        assert ros["end"] == pytest.approx(ours["end"], abs=1e-6)
        assert ros["end"] > ros["start"]


def test_rosbag_check_finds_nothing_to_migrate(bags):
    """The definitions are ROS's own text (with its comments), as rosbag record writes them."""
    for path in bags[:2]:
        result = subprocess.run(["rosbag", "check", path], capture_output=True, text=True, timeout=120)
        assert result.returncode == 0 and "does not need any migrations" in result.stdout, result.stdout[-2000:]


def test_rosbag_play_delivers_every_topic_to_typed_subscribers(roscore, bags):
    bag = bags[0]
    expected = {topic: entry["count"] for topic, entry in read_bag_summary(bag)["topics"].items()}
    listener = roscore.launch([sys.executable, str(PROBES / "bag_listen.py"), str(expected["/r1/nav_state"]), "60"],
                              name="bag_listen")
    roscore.wait_for_node("/bag_listener")
    played = roscore.run(["rosbag", "play", "--clock", "-r", "5", "--wait-for-subscribers", bag], timeout=120,
                         check=False)
    assert played.returncode == 0, played.stdout[-2000:] + played.stderr[-2000:] + roscore.logs()
    assert listener.wait(timeout=90) == 0, roscore.logs()
    seen = json.loads(listener.output().strip().splitlines()[-1])
    assert seen["use_sim_time"] is False
    counts = seen["counts"]
    for topic, count in expected.items():
        assert counts[topic] == count, (topic, counts)
    steps = [s[0] for s in seen["nav_states"]]
    assert steps == list(range(len(steps)))
    assert all(s[3] == 24 for s in seen["nav_states"])
    assert seen["map"] == [200, 200]
    # --clock publishes the bag's own (simulator) time.
    summary = read_bag_summary(bag)
    assert counts["/clock"] > 0
    assert summary["start"] - 0.05 <= seen["clock"][0] and seen["clock"][1] <= summary["end"] + 0.05
