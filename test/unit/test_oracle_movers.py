"""tools/oracle_movers.py: its twin foretells blind movers exactly, and what it knows of them decides episodes."""
from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from drl_nav.env import NavEnv
from ros_fixtures import REPO_ROOT

spec = importlib.util.spec_from_file_location("oracle_movers", str(REPO_ROOT / "tools" / "oracle_movers.py"))
oracle_movers = importlib.util.module_from_spec(spec)
spec.loader.exec_module(oracle_movers)


def test_blind_movers_move_the_same_whatever_the_robot_does_until_it_is_touched():
    """The premise of --predict future: a twin with the robot out of the way foretells the episode's movers."""
    future = oracle_movers.mover_future("test4", 20001, 400)
    env = NavEnv.from_world("test4")
    env.reset(seed=20001)
    sim, start = env.simulator, env.simulator.ticks
    rng = np.random.default_rng(0)
    for _ in range(120):
        assert np.array_equal(sim.movers.shapes, future[sim.ticks - start])
        _, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 2))
        if terminated or truncated:
            break


@pytest.mark.slow
def test_what_the_planner_knows_of_the_movers_decides_episode_0_of_test4():
    """Episode 0 of test4 (reset seed 20000): knowing where the movers will be reaches the goal; planning with
    a snapshot of where they are is run into (docs/moving_obstacles.md, "What a planner that knows the movers
    achieves")."""
    assert oracle_movers.play("test4", "future", 1, 3.0, 0.05)["outcomes"] == {"goal": 1}
    assert oracle_movers.play("test4", "snapshot", 1, 3.0, 0.05)["outcomes"] == {"collision": 1}


def test_future_needs_blind_movers_and_a_world_without_movers_is_refused():
    with pytest.raises(SystemExit, match="blind movers"):
        oracle_movers.play("test4_reactive", "future", 1, 3.0, 0.05)
    with pytest.raises(SystemExit, match="no movers"):
        oracle_movers.play("test1", "velocity", 1, 3.0, 0.05)
