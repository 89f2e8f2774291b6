"""The world node over a real roscore: topics, stamps and frames, both stepping modes, bad input."""
from __future__ import annotations

import json
import sys

import pytest

from ros_fixtures import REPO_ROOT

pytestmark = pytest.mark.ros
PROBE = str(REPO_ROOT / "test" / "integration" / "probes" / "world_probe.py")


def probe(roscore, *args, timeout=60.0):
    result = roscore.run([sys.executable, PROBE] + [str(a) for a in args], timeout=timeout, check=False)
    assert result.returncode == 0, result.stderr[-3000:] + roscore.logs()
    return json.loads(result.stdout.strip().splitlines()[-1])


def test_lockstep_advances_one_control_period_per_command(roscore):
    roscore.launch("world.launch", {"world": "train", "mode": "lockstep", "seed": 3})
    roscore.wait_for_service("/reset_world")
    seen = probe(roscore, "lockstep", 6)
    replies = seen["replies"]
    steps = [round(b - a, 6) for a, b in zip(replies, replies[1:])]
    assert steps == [0.1] * 5, steps
    # Scan, odom and contact of one step carry the same stamp; the clock has reached it.
    odom_stamps = [o[0] for o in seen["odom"]]
    contact_stamps = [c[0] for c in seen["contact"]]
    for stamp in replies:
        assert stamp in odom_stamps and stamp in contact_stamps
    assert max(seen["clock"]) >= replies[-1]
    scan = seen["scan"][-1]
    assert scan[1] == "laser" and scan[2] == 180 and scan[5] == pytest.approx(10.0)
    odom = seen["odom"][-1]
    assert odom[1:3] == ["odom", "base_link"]
    # The out-of-range command is clipped: measured v is 1 m/s, omega 0.3 rad/s (or 0 after a stall).
    assert all(o[5] <= 1.0 + 1e-9 for o in seen["odom"])
    assert any(o[5] == pytest.approx(1.0) for o in seen["odom"])
    frames = {tuple(pair) for message in seen["tf"] for pair in message}
    assert ("odom", "base_link") in frames
    assert seen["map"][0][:3] == [200, 200, pytest.approx(0.05)]
    assert seen["goal"][0][0] == "map"


def test_nan_command_stops_the_robot_and_warns(roscore):
    launch = roscore.launch("world.launch", {"world": "train", "mode": "lockstep", "seed": 3})
    roscore.wait_for_service("/reset_world")
    seen = probe(roscore, "lockstep", 4)
    # Command 2 was NaN: that step's measured velocity is zero.
    nan_step = next(o for o in seen["odom"] if o[0] == seen["replies"][2])
    assert nan_step[5] == 0.0 and nan_step[6] == 0.0
    assert "non-finite cmd_vel" in launch.output()


def test_realtime_mode_ticks_at_the_sim_rate(roscore):
    roscore.launch("world.launch", {"world": "train", "mode": "realtime", "real_time_factor": 1.0})
    roscore.wait_for_topic("/scan")
    seen = probe(roscore, "realtime", 3)
    stamps = [s[0] for s in seen["scan"]]
    rate = len(stamps) / seen["wall_seconds"]
    assert 20.0 < rate < 36.0, rate
    gaps = {round(b - a, 6) for a, b in zip(stamps, stamps[1:])}
    assert gaps == {round(1 / 30.0, 6)}
    assert stamps == sorted(stamps)


def test_realtime_factor_zero_runs_lockstep_so_it_never_outruns_the_agent(roscore):
    """"As fast as possible" is as fast as the agent answers: each command advances one control period."""
    launch = roscore.launch("world.launch", {"world": "train", "mode": "realtime", "real_time_factor": 0})
    roscore.wait_for_service("/reset_world")
    idle = probe(roscore, "realtime", 1)
    assert len({s[0] for s in idle["scan"]}) <= 1  # no command, no time: at most the latest scan
    seen = probe(roscore, "lockstep", 4)
    steps = [round(b - a, 6) for a, b in zip(seen["replies"], seen["replies"][1:])]
    assert steps == [0.1] * 3, steps
    assert "real_time_factor 0: running in lockstep" in launch.output()


def test_a_paused_world_keeps_its_clock_until_unpaused(roscore):
    roscore.launch("world.launch", {"world": "train", "mode": "realtime", "paused": True})
    roscore.wait_for_service("/unpause_physics")
    paused = probe(roscore, "realtime", 1)
    assert len({s[0] for s in paused["scan"]}) <= 1, paused["scan"]
    roscore.call_service("/unpause_physics")
    running = probe(roscore, "realtime", 1)
    assert len(running["scan"]) > 10 and running["scan"][-1][0] > running["scan"][0][0]
    roscore.call_service("/pause_physics")
    again = probe(roscore, "realtime", 1)
    assert len({s[0] for s in again["scan"]}) <= 1, again["scan"]


def test_a_paused_lockstep_world_steps_a_command_only_once_unpaused(roscore):
    """pause_physics stops a lockstep world too: the command waits, and unpause_physics steps it once."""
    launch = roscore.launch("world.launch", {"world": "train", "mode": "lockstep", "paused": True})
    roscore.wait_for_service("/unpause_physics")
    seen = probe(roscore, "held", 1.0)
    assert seen["while_paused"] == [], seen["while_paused"]
    stamps = sorted({s[0] for s in seen["scan"]})
    assert len(stamps) == 1, stamps  # the held command's one control period, no more
    assert [o[5] for o in seen["odom"]] == [pytest.approx(0.5)]
    assert "unpaused at" in launch.output()


def test_reset_service_draws_the_seeded_episode(roscore):
    roscore.launch("world.launch", {"world": "train", "mode": "lockstep"})
    roscore.wait_for_service("/reset_world")
    first = roscore.call_service("/reset_world", {"seed": 7})
    second = roscore.call_service("/reset_world", {"seed": 7})
    assert first["success"] and second["success"]
    assert first["start"] == second["start"] and first["goal"] == second["goal"]
    assert second["episode"] == first["episode"] + 1
    from drl_nav.sim import Simulator, World

    episode = Simulator(World.load("train")).reset(7)
    assert first["start"]["x"] == pytest.approx(episode.start.x)
    assert first["goal"]["y"] == pytest.approx(episode.goal[1])


@pytest.mark.parametrize("args, message", [
    ({"world": "no_such_world"}, "unknown world 'no_such_world'"),
    ({"world": "train", "mode": "lockstepp"}, "mode must be one of"),
    ({"world": "train", "seed": -5}, "seed must be an integer >= 0, got -5"),
    ({"world": "train", "watchdog_timeout": -0.5}, "watchdog_timeout must be > 0 s, got -0.5"),
])
def test_bad_world_or_param_ends_the_node_with_a_clear_message(roscore, args, message):
    node = roscore.launch("world_node", args)
    assert node.wait(timeout=30) != 0
    assert message in node.output()


def test_unknown_param_suggests_the_nearest_key(roscore, tmp_path):
    node = roscore.launch("world_node", {"world": "train", "real_time_factr": 2.0})
    assert node.wait(timeout=30) != 0
    assert "did you mean 'real_time_factor'" in node.output()


def test_malformed_world_file_names_the_file(roscore, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("image: missing.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nscenaro: {}\n")
    node = roscore.launch("world_node", {"world": str(bad)})
    assert node.wait(timeout=30) != 0
    assert "bad.yaml" in node.output() and "did you mean 'scenario'" in node.output()
