"""Reliability of the live nodes: a flood of bad input leaves world_node and gazebo_env alive, answering, and
with flat memory (the bag side of "keep it so", bags complete after SIGINT, is in test/unit/test_eval_bags.py)."""
from __future__ import annotations

import json
import os
import sys
import xmlrpc.client

import pytest

from ros_fixtures import REPO_ROOT

pytestmark = pytest.mark.ros
FLOOD = str(REPO_ROOT / "test" / "integration" / "probes" / "flood_probe.py")
#: RSS growth allowed between the first and the last part of the flood, bytes. A node that kept one
#: 20,000-beam scan (80 kB) of every hundred it received would grow past it.
RSS_SLACK = 12 * 1024 * 1024


def node_pid(roscore, name):
    code, _, pid = xmlrpc.client.ServerProxy(roscore.wait_for_node(name)).getPid("/pytest")
    assert code == 1
    return int(pid)


def rss_bytes(pid):
    with open("/proc/%d/status" % pid) as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    raise AssertionError("no VmRSS for pid %d" % pid)


def flood(roscore, seconds):
    result = roscore.run([sys.executable, FLOOD, str(seconds)], timeout=seconds + 60, check=False)
    assert result.returncode == 0, result.stderr[-3000:] + roscore.logs()
    return json.loads(result.stdout.strip().splitlines()[-1])


def test_bad_commands_and_inputs_at_a_high_rate_leave_the_nodes_alive_with_flat_memory(roscore):
    launch = roscore.launch("env.launch", dict(world="test1", mode="realtime"))
    roscore.wait_for_topic("/r1/nav_state", timeout=60)
    pids = {name: node_pid(roscore, name) for name in ("/world_node", "/gazebo_env")}
    # A publisher of the wrong type on the command topic, beside the flood: ROS refuses its connection.
    roscore.launch(["rostopic", "pub", "-r", "200", "/r1/cmd_vel", "std_msgs/String", "data: not a twist"],
                   name="wrong_type")
    sent = flood(roscore, 2.0)  # warms up every path (warnings, throttles, buffers)
    before = {name: rss_bytes(pid) for name, pid in pids.items()}
    sent_more = flood(roscore, 4.0)
    after = {name: rss_bytes(pid) for name, pid in pids.items()}
    print("flood: %s then %s messages; RSS before %s, after %s" % (sent, sent_more, before, after))
    assert sent["cmd_vel"] > 2000 and sent_more["scan"] > 1000, (sent, sent_more)
    for name, pid in pids.items():
        assert os.path.exists("/proc/%d" % pid), "%s died\n%s" % (name, roscore.logs())
        assert after[name] - before[name] < RSS_SLACK, (name, before[name], after[name])
    assert launch.is_running(), roscore.logs()
    # Still answering: the world ticks and publishes its scan, gazebo_env its states; nothing raised.
    assert len(roscore.echo_once("/scan", timeout=20)["ranges"]) > 0
    assert roscore.echo_once("/r1/nav_state", timeout=20)["outcome"]
    log = launch.output()
    assert "Traceback" not in log, log[-4000:]
    assert "ignoring non-finite cmd_vel" in log  # the bad commands were seen, and refused with a warning
