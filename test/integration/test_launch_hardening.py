"""test.launch and train.launch under pressure: a slow agent on a loaded CPU, real_time_factor 0, two launches on
one master, failures a script must see, and bag folders no shell may touch."""
from __future__ import annotations

import re
import subprocess
import sys
import time

import pytest
import yaml

from ros_fixtures import REPO_ROOT

pytestmark = pytest.mark.ros
SHIPPED = REPO_ROOT / "models" / "gru_attention_td3"
RESULT = re.compile(r"gazebo_env: episode (\d+): (\w+) after (\d+) steps, return (-?[\d.]+), path ([\d.]+) m, "
                    r"([\d.]+) s")


def poll(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, "timed out waiting for %s" % what
        time.sleep(0.1)


def param(roscore, name):
    """A parameter's value, or None while it is not set (a launch's clear_params may delete it at any moment)."""
    import rosgraph

    try:
        return roscore.master.getParam(name)
    except rosgraph.MasterError:
        return None


def shipped_model():
    if not (SHIPPED / "checkpoints" / "best.pt").is_file():
        pytest.skip("no shipped gru_attention_td3 model")
    return str(SHIPPED)


def results(log):
    """(episode, outcome, steps, return, path m, sim s) of every finished episode in a launch's output."""
    return [(int(m[0]), m[1], int(m[2]), float(m[3]), float(m[4]), float(m[5])) for m in RESULT.findall(log)]


def in_process_steps(world_name, model, seed=0):
    """Outcome and steps of the episode of ``seed`` played in-process (the reference of a lockstep run)."""
    from drl_nav.eval.episodes.policies import LearnedPolicy
    from drl_nav.eval.episodes.protocol import episode_plan
    from drl_nav.eval.episodes.runner import WorldEnvs, run_episode
    from drl_nav.sim.world import World

    world = World.load(world_name)
    spec = episode_plan(world, episodes=1, seed=seed)[0]
    assert spec.seed == seed and spec.noise_std == 0.0
    record = run_episode(WorldEnvs(world), LearnedPolicy.from_model_dir(model), spec)
    return record.outcome, record.steps


class BusyCores:
    """Two busy-loop processes (each ends by itself after ``seconds``): a CPU as loaded as the issue's."""

    def __init__(self, seconds=120.0, count=2):
        loop = "import time\nend = time.time() + %f\nwhile time.time() < end:\n    pass\n" % seconds
        self.processes = [subprocess.Popen([sys.executable, "-c", loop]) for _ in range(count)]

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        for process in self.processes:
            process.kill()
            process.wait()


def wait_for_end(launch, roscore, timeout):
    try:
        return launch.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        raise AssertionError("the launch did not end by itself\n" + roscore.logs()) from None


@pytest.mark.slow
def test_no_episode_before_the_agent_is_ready_on_a_loaded_cpu(roscore):
    """Both cores busy while torch loads: the world waits, every step is acted on, and the launch ends."""
    model = shipped_model()
    reference = in_process_steps("test2", model)
    with BusyCores():
        # The run: realtime mode, real_time_factor 0, recorded; it used to run its episode before the agent.
        fast = roscore.launch("test.launch", dict(world="test2", model=model, episodes=1, real_time_factor=0,
                                                  record=True, bag_dir=roscore.work_dir / "bags"), name="fast")
        assert wait_for_end(fast, roscore, 240) == 0
        # Realtime: the world's clock stays stopped while the agent loads (it took seconds of sim time before).
        watched = roscore.launch("test.launch", dict(world="test2", model=model, episodes=1, max_steps=20,
                                                     real_time_factor=2), name="watched")
        assert wait_for_end(watched, roscore, 240) == 0
    for launch in (fast, watched):
        log = launch.output()
        assert log.index("agent_node: ready") < log.index("gazebo_env: episode 1 ("), log[-3000:]
        assert "REQUIRED process" not in log and "agent_node: finished: 1 episodes done" in log, log[-3000:]
    (episode, outcome, steps, _, _, _), = results(fast.output())
    assert (outcome, steps) == reference  # lockstep: the in-process episode, every step acted on
    (episode, outcome, steps, _, path, seconds), = results(watched.output())
    assert (outcome, steps) == ("timeout", 20) and path > 0.5
    start = re.search(r"\[INFO\] \[[\d.]+, ([\d.]+)\]: gazebo_env: episode 1 \(", watched.output())
    assert float(start.group(1)) < 0.5, watched.output()[-3000:]  # sim time at the first episode's start


@pytest.mark.slow
def test_first_realtime_episode_takes_the_steps_of_the_later_identical_ones(roscore):
    """test2 has one fixed start and goal: every episode is the same, the first one included (291 vs 252 before).

    Equal on an idle machine (252 and 252 at factors 1 and 2). Realtime on a loaded, shared CPU can shift any
    episode by a step (252 and 253 seen under a load average of 12), and a load spike can make the agent miss
    several control periods in one episode (252 then 351 seen in CI), which no launch can prevent. The start-up
    skew was systematic (34 to 39 steps in every launch), so up to three launches are tried: the skew fails
    all of them, a spike only the launch it hit."""
    model = shipped_model()
    attempts = []
    for attempt in range(3):
        launch = roscore.launch("test.launch", dict(world="test2", model=model, episodes=2, real_time_factor=2),
                                name="realtime_%d" % attempt)
        assert wait_for_end(launch, roscore, 120) == 0
        found = results(launch.output())
        assert len(found) == 2, launch.output()[-3000:]
        attempts.append(found)
        first, second = found
        if first[1] == second[1] and abs(first[2] - second[2]) <= 2:  # outcome, steps
            assert first[4] == pytest.approx(second[4], abs=0.2), found  # path length, m
            return
    raise AssertionError("the first episode differed from the second in all three launches: %s" % attempts)


def test_real_time_factor_0_runs_lockstep_and_the_bag_names_are_resolved(roscore, tmp_path, gru_att_model):
    """real_time_factor 0 in realtime mode: the world never outruns the agent; the bag's names are absolute."""
    # The folder has a space and a command substitution: neither may reach a shell.
    bag_dir = tmp_path / "my bags" / "b`touch INJECTED`d"
    launch = roscore.launch("test.launch", dict(world="test2", model=gru_att_model, episodes=1, max_steps=40,
                                                real_time_factor=0, record=True, bag_dir=bag_dir))
    assert wait_for_end(launch, roscore, 90) == 0
    log = launch.output()
    assert "world_node: real_time_factor 0: running in lockstep" in log
    (_, outcome, steps, _, _, _), = results(log)
    assert (outcome, steps) == ("timeout", 40)
    injected = [p for p in (tmp_path, REPO_ROOT) for p in p.rglob("INJECTED")]
    assert not injected, injected
    bags = list(bag_dir.glob("gru_attention_td3_*.bag"))
    assert len(bags) == 1, list(tmp_path.rglob("*.bag*"))
    info = yaml.safe_load(roscore.run(["rosbag", "info", "--yaml", str(bags[0])]).stdout)
    counts = {topic["topic"]: topic["messages"] for topic in info["topics"]}
    assert {"/scan", "/odom", "/r1/cmd_vel", "/tf", "/r1/nav_state", "/r1/episode_result", "/goal", "/map",
            "/clock"} <= set(counts), counts
    assert all(topic.startswith("/") for topic in counts), counts
    # The recorder was connected before episode 1 (gazebo_env waited for it): every state and every one of the
    # 40 answers. agent_node's stop command after the last episode races the launch's end, so it may be missing.
    assert (counts["/r1/nav_state"], counts["/r1/episode_result"]) == (41, 1), counts
    assert counts["/r1/cmd_vel"] in (40, 41), counts
    assert "gazebo_env: /recorder connected to every publisher" in log


def test_parameters_do_not_leak_from_one_launch_into_the_next(roscore, tmp_path):
    """The issue's run: train.launch epochs:=1, then train.launch agent:=gru_td3 on the same master."""
    first = roscore.launch("train.launch", dict(agent="td3", epochs=1, out=tmp_path / "a"), name="first")
    poll(lambda: roscore.master.hasParam("/agent_node/epochs"), 60, "the first launch's parameters")
    first.stop()
    second = roscore.launch("train.launch", dict(agent="gru_td3", out=tmp_path / "b"), name="second")
    poll(lambda: param(roscore, "/agent_node/agent") == "gru_td3", 60, "the second launch's parameters")
    assert not roscore.master.hasParam("/agent_node/epochs")  # agent_node's default (10), not the first's 1
    second.stop()


def run_launch(roscore, *args, timeout=180):
    return subprocess.run([sys.executable, "-m", "drl_nav.ros.run_launch"] + [str(a) for a in args],
                          env=roscore.env, cwd=str(roscore.work_dir), capture_output=True, text=True, timeout=timeout)


def test_run_launch_exits_non_zero_when_a_node_fails_and_zero_after_its_episodes(roscore, gru_att_model):
    failed = run_launch(roscore, "test.launch", "model:=missing.pt", "world:=test2")
    assert failed.returncode == 1, failed.stdout[-3000:] + failed.stderr
    last = failed.stderr.strip().splitlines()[-1]
    assert last.startswith("run_launch: test.launch failed: agent_node exited with status 1: agent_node: ~model "), last
    assert "missing.pt" in last and "no such checkpoint or model directory" in last, last
    done = run_launch(roscore, "test.launch", "model:=%s" % gru_att_model, "world:=test2", "mode:=lockstep",
                      "max_steps:=5", "episodes:=1")
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr
    assert "agent_node: finished: 1 episodes done" in done.stdout and "REQUIRED" not in done.stdout


def node_pid(roscore, node):
    from xmlrpc.client import ServerProxy

    code, message, pid = ServerProxy(roscore.wait_for_node(node, timeout=60)).getPid("/pytest")
    assert code == 1, message
    return pid


def is_alive(pid):
    """The process runs (an exited one whose parent has not reaped it yet is a zombie, state Z)."""
    try:
        with open("/proc/%d/stat" % pid) as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except FileNotFoundError:
        return False


def parent_pid(pid):
    with open("/proc/%d/stat" % pid) as stat:
        return int(stat.read().rsplit(")", 1)[1].split()[1])


def test_the_nodes_shut_down_when_their_roslaunch_is_killed(roscore, tmp_path, gru_att_model):
    """roslaunch killed (SIGKILL: it cannot stop its nodes) must not leave them waiting on a dead launch, nor
    the recorder recording into a ``.bag.active`` for ever: it closes the bag."""
    import os
    import signal

    bag_dir = tmp_path / "bags"
    launch = roscore.launch("test.launch", dict(world="test2", model=gru_att_model, mode="lockstep", episodes=0,
                                                record=True, bag_dir=bag_dir))
    pids = {node: node_pid(roscore, node) for node in ("/world_node", "/gazebo_env", "/agent_node", "/recorder")}
    pids["rosbag"] = parent_pid(pids["/recorder"])  # the node is rosbag's C++ recorder, started by rosbag record
    assert all(is_alive(pid) for pid in pids.values()), pids
    poll(lambda: list(bag_dir.glob("*.bag.active")), 30, "the recording to start")
    os.kill(launch.pid, signal.SIGKILL)  # roslaunch alone: each node runs in a process group of its own
    try:
        poll(lambda: not any(is_alive(pid) for pid in pids.values()), 20, "the nodes to exit: %s" % pids)
    finally:  # a failure must not leave them running either
        for pid in filter(is_alive, pids.values()):
            os.kill(pid, signal.SIGKILL)
    assert "roslaunch (pid %d) has exited; shutting down" % launch.pid in launch.output(), launch.output()[-3000:]
    bags = sorted(p.name for p in bag_dir.iterdir())
    assert len(bags) == 1 and bags[0].endswith(".bag"), bags  # closed and indexed, as after Ctrl-C
