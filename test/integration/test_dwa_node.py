"""The DWA baseline over ROS: test.launch agent:=dwa runs it through agent_node, with no model."""
from __future__ import annotations

import re
import subprocess

import pytest

pytestmark = pytest.mark.ros


def in_process_dwa_episode(world_name: str, seed: int):
    from drl_nav.baselines import DWAPolicy
    from drl_nav.eval.episodes.protocol import EpisodeSpec
    from drl_nav.eval.episodes.runner import WorldEnvs, run_episode
    from drl_nav.sim.world import World

    spec = EpisodeSpec(index=0, seed=seed, noise_std=0.0, dropout=0.0, nominal=True)
    return run_episode(WorldEnvs(World.load(world_name)), DWAPolicy(), spec)


def test_test_launch_runs_dwa_through_agent_node_to_the_goal_in_test2(roscore):
    launch = roscore.launch("test.launch", dict(world="test2", mode="lockstep", episodes=1, agent="dwa", seed=20000,
                                                model="no_such_model"))
    try:
        launch.wait(timeout=150)
    except subprocess.TimeoutExpired:
        raise AssertionError("test.launch agent:=dwa did not end its episode\n" + roscore.logs()) from None
    log = launch.output()
    assert "agent_node: dwa policy from the DWA baseline" in log, log[-3000:]
    lines = [line for line in log.splitlines() if "gazebo_env: episode 1:" in line and "after" in line]
    assert len(lines) == 1 and "gazebo_env: episode 1: goal after" in lines[0], log[-4000:]
    assert "Traceback" not in log and "no scan" not in log, log[-4000:]
    assert launch.popen.returncode == 0
    # Lockstep over ROS plays the episode NavEnv plays in-process: the same steps and return.
    steps, episode_return = re.search(r"goal after (\d+) steps, return (-?[\d.]+)", lines[0]).groups()
    expected = in_process_dwa_episode("test2", 20000)
    assert expected.outcome == "goal"
    assert (int(steps), float(episode_return)) == (expected.steps, pytest.approx(expected.episode_return, abs=0.01))


def test_agent_node_refuses_to_train_dwa(roscore, tmp_path):
    launch = roscore.launch("train.launch", dict(agent="dwa", out=tmp_path / "run", epochs=1))
    try:
        launch.wait(timeout=60)
    except subprocess.TimeoutExpired:
        raise AssertionError("train.launch agent:=dwa did not fail\n" + roscore.logs()) from None
    assert "~agent dwa runs in test mode only" in launch.output(), launch.output()[-3000:]


def test_agent_node_refuses_an_unknown_dwa_setting(roscore):
    launch = roscore.launch("test.launch", dict(world="test2", mode="lockstep", episodes=1, agent="dwa",
                                                dwa="{safety_margn: 0.2}"))
    try:
        launch.wait(timeout=60)
    except subprocess.TimeoutExpired:
        raise AssertionError("test.launch with a bad ~dwa did not fail\n" + roscore.logs()) from None
    assert "~dwa: unknown key 'safety_margn' (did you mean 'safety_margin'?)" in launch.output(), \
        launch.output()[-3000:]
