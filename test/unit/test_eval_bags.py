"""Episode bags written with rosbags and read back with rosbags (no ROS needed)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from drl_nav.baselines.dwa import DWAPolicy
from drl_nav.env.sectors import bin_scan_into_sectors
from drl_nav.eval.episodes.protocol import episode_plan
from drl_nav.eval.episodes.runner import WorldEnvs, run_episode
from drl_nav.eval.outputs.bags import EpisodeBagWriter, bag_path, read_bag_messages, read_bag_summary, ros1_typestore
from drl_nav.sim.world import World
from ros_fixtures import REPO_ROOT

pytest.importorskip("rosbags")

# md5sums of ROS noetic's message classes (and of msg/NavState.msg), as rosbag and rospy compare them.
EXPECTED = {
    "/scan": ("sensor_msgs/msg/LaserScan", "90c7ef2dc6895d81024acba2ac42f369"),
    "/odom": ("nav_msgs/msg/Odometry", "cd5e73d190d741a2f92e81eda573aca7"),
    "/r1/cmd_vel": ("geometry_msgs/msg/Twist", "9f195f881246fdfa2798d1d3eebca84a"),
    "/tf": ("tf2_msgs/msg/TFMessage", "94810edda583a504dfda3829e70d7eec"),
    "/goal": ("geometry_msgs/msg/PoseStamped", "d3812c3cbc69362b77dc0b19b345f8f5"),
    "/map": ("nav_msgs/msg/OccupancyGrid", "3381f2d731d4076ec5c71b0759edbe4e"),
    "/r1/nav_state": ("drl_nav/msg/NavState", "9eb676a9b0e047484201f419f31c0e6a"),
}
STEPS = 12


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """One noisy test1 episode of the DWA baseline, recorded, and the same episode run again without a bag."""
    out = str(tmp_path_factory.mktemp("bags"))
    world = World.load("test1")
    spec = episode_plan(world, episodes=1, seed=11, noise_std=0.05, dropout=0.05)[0]
    path = bag_path(out, "dwa", "test1", spec.index)
    with_bag = run_episode(WorldEnvs(world, max_steps=STEPS), DWAPolicy(), spec, bag_path=path)
    without = run_episode(WorldEnvs(world, max_steps=STEPS), DWAPolicy(), spec)
    return path, with_bag, without


def test_bag_goes_to_agent_world_episode_path(recorded):
    path, record, _ = recorded
    assert path.endswith("bags/dwa/test1/episode_000.bag") and record.bag == path


def test_topics_types_md5sums_and_counts(recorded):
    path, record, _ = recorded
    summary = read_bag_summary(path)
    topics = summary["topics"]
    assert {t: (v["type"], v["md5sum"]) for t, v in topics.items()} == EXPECTED
    n = record.steps + 1  # after the reset and after every step
    counts = {t: v["count"] for t, v in topics.items()}
    assert counts == {"/map": 1, "/goal": 1, "/scan": n, "/odom": n, "/tf": n, "/r1/nav_state": n,
                      "/r1/cmd_vel": record.steps}
    assert summary["end"] - summary["start"] == pytest.approx(0.1 * record.steps, abs=1e-6)


def test_recording_does_not_change_the_episode(recorded):
    _, with_bag, without = recorded
    np.testing.assert_array_equal(with_bag.xs, without.xs)
    assert with_bag.episode_return == without.episode_return


def test_nav_state_and_scan_are_what_the_agent_saw(recorded):
    path, record, _ = recorded
    states = read_bag_messages(path, "/r1/nav_state")
    scans = read_bag_messages(path, "/scan")
    assert [m.step for _, m in states] == list(range(record.steps + 1))
    assert states[-1][1].outcome == record.outcome
    assert states[-1][1].truncated == (record.outcome == "timeout")
    assert sum(m.reward for _, m in states) == pytest.approx(record.episode_return, abs=1e-3)
    for (t_state, state), (t_scan, scan) in zip(states, scans):
        assert t_state == t_scan == pytest.approx(state.header.stamp.sec + 1e-9 * state.header.stamp.nanosec)
        sectors = bin_scan_into_sectors(scan, 20)
        np.testing.assert_allclose(state.state[:20], np.clip(sectors / 10.0, 0, 1), atol=1e-6)
    assert np.isnan(np.concatenate([s.ranges for _, s in scans])).any()  # the dropped beams are in the bag


def test_odometry_tf_map_and_goal_content(recorded):
    path, record, _ = recorded
    odom = read_bag_messages(path, "/odom")
    assert odom[-1][1].pose.pose.position.x == pytest.approx(record.xs[-1])
    assert (odom[0][1].header.frame_id, odom[0][1].child_frame_id) == ("odom", "base_link")
    tf = read_bag_messages(path, "/tf")[0][1]
    assert [(t.header.frame_id, t.child_frame_id) for t in tf.transforms] == [
        ("map", "odom"), ("odom", "base_link"), ("base_link", "laser")]
    (_, grid), = read_bag_messages(path, "/map")
    assert (grid.info.width, grid.info.height, grid.info.resolution) == (200, 200, pytest.approx(0.05))
    assert (grid.data == 100).sum() > 0
    (_, goal), = read_bag_messages(path, "/goal")
    assert (goal.pose.position.x, goal.pose.position.y) == pytest.approx(record.goal)
    cmd = read_bag_messages(path, "/r1/cmd_vel")
    assert cmd[0][0] == pytest.approx(odom[0][0])  # the first command is given at the reset's time
    assert all(0.0 <= m.linear.x <= 1.0 and abs(m.angular.z) <= 1.0 for _, m in cmd)


def test_typestore_knows_nav_state_constants():
    msgdef, md5 = ros1_typestore().generate_msgdef("drl_nav/msg/NavState")
    assert "string OUTCOME_COLLISION=collision" in msgdef and md5 == EXPECTED["/r1/nav_state"][1]


class InterruptAfter:
    """DWA, then Ctrl-C (KeyboardInterrupt) at its ``steps``-th action: an episode cut short."""

    def __init__(self, steps):
        self.policy = DWAPolicy()
        self.name = self.policy.name
        self.steps = steps
        self.acted = 0

    def reset(self):
        self.policy.reset()

    def act(self, obs, info):
        self.acted += 1
        if self.acted >= self.steps:
            raise KeyboardInterrupt
        return self.policy.act(obs, info)


def test_an_episode_cut_short_leaves_no_bag_and_no_active_file(tmp_path):
    world = World.load("test1")
    spec = episode_plan(world, episodes=1, seed=11)[0]
    path = bag_path(str(tmp_path), "dwa", "test1", spec.index)
    with pytest.raises(KeyboardInterrupt):
        run_episode(WorldEnvs(world, max_steps=STEPS), InterruptAfter(5), spec, bag_path=path)
    assert [p for p in tmp_path.rglob("*") if p.is_file()] == []


def test_a_rerun_replaces_the_bag_only_once_its_episode_is_whole(tmp_path):
    world = World.load("test1")
    spec = episode_plan(world, episodes=1, seed=11)[0]
    path = bag_path(str(tmp_path), "dwa", "test1", spec.index)
    run_episode(WorldEnvs(world, max_steps=STEPS), DWAPolicy(), spec, bag_path=path)
    writer = EpisodeBagWriter(path)  # a second run of the same episode, written while the first bag exists
    assert writer.active_path.endswith("episode_000.bag.active")
    assert not os.path.exists(path)  # the old bag is not left to pass for this run's
    writer.close()  # abandoned before its episode ended
    assert not os.path.exists(writer.active_path) and not os.path.exists(path)


def complete_episode_problem(path):
    """Why the bag at ``path`` is not one whole episode, or None."""
    try:
        states = read_bag_messages(path, "/r1/nav_state")
        summary = read_bag_summary(path)
    except Exception as exc:  # noqa: BLE001 - any read error means a broken bag
        return "unreadable: %r" % exc
    steps = [m.step for _, m in states]
    if not states or steps != list(range(len(steps))):
        return "steps %s" % steps[:5]
    if not (states[-1][1].terminated or states[-1][1].truncated):
        return "ends at step %d, neither terminated nor truncated" % steps[-1]
    if summary["topics"]["/r1/cmd_vel"]["count"] != len(steps) - 1:
        return "cmd_vel count %d for %d steps" % (summary["topics"]["/r1/cmd_vel"]["count"], len(steps) - 1)
    return None


def _default_sigint():
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("jobs, delay", [(1, 0.0), (2, 0.15)])
def test_sigint_to_evaluate_record_bags_leaves_only_whole_episodes(tmp_path, jobs, delay):
    """Ctrl-C to the process group of ``evaluate --record-bags`` while it writes bags (in-process, 2 workers)."""
    out = tmp_path / "eval"
    cmd = [sys.executable, "-m", "drl_nav", "evaluate", "--model", "dwa", "--world", "test1", "--episodes", "50",
           "--no-baseline", "--no-progress", "--record-bags", "--jobs", str(jobs), "--out", str(out)]
    # A shell's background job (`make test &`, nohup) starts with SIGINT ignored, and Python then installs no
    # KeyboardInterrupt handler: give the command the default disposition, as an interactive terminal does.
    process = subprocess.Popen(cmd, cwd=str(REPO_ROOT), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               start_new_session=True, preexec_fn=_default_sigint)
    try:
        deadline = time.monotonic() + 60
        while not list(out.glob("bags/*/*/episode_*.bag")):
            assert process.poll() is None, process.stdout.read().decode()[-3000:]
            assert time.monotonic() < deadline, "no bag after 60 s"
            time.sleep(0.01)
        time.sleep(delay)
        os.killpg(process.pid, signal.SIGINT)
        process.wait(timeout=60)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    bags = sorted(out.glob("bags/*/*/episode_*.bag"))
    assert bags and len(bags) < 50  # interrupted mid-run
    assert not list(out.rglob("*.active"))
    problems = {p.name: complete_episode_problem(str(p)) for p in bags}
    assert not any(problems.values()), problems


def test_an_episode_bag_does_not_depend_on_what_the_env_played_before(tmp_path):
    """The env's clock runs on over episodes (other agents', other chunks under --jobs); a bag is stamped from its
    episode's reset, so one episode gives one bag however the episodes were scheduled."""
    world = World.load("test1")
    first, later = episode_plan(world, episodes=2, seed=11)
    fresh = bag_path(str(tmp_path / "fresh"), "dwa", "test1", later.index)
    run_episode(WorldEnvs(world, max_steps=STEPS), DWAPolicy(), later, bag_path=fresh)
    envs = WorldEnvs(world, max_steps=STEPS)
    run_episode(envs, DWAPolicy(), first)  # another episode on the same env first
    after = bag_path(str(tmp_path / "after"), "dwa", "test1", later.index)
    run_episode(envs, DWAPolicy(), later, bag_path=after)
    with open(fresh, "rb") as a, open(after, "rb") as b:
        assert a.read() == b.read()
    dt = envs.get(0.0, 0.0).simulator.config.dt
    assert read_bag_summary(after)["start"] == pytest.approx(dt, abs=1e-9)  # the reset, one tick in
