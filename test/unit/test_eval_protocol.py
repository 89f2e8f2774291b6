"""The test protocol: seeds, nominal and noisy repeats, and identical episodes for every agent."""
from __future__ import annotations

import numpy as np
import pytest

from drl_nav.eval.episodes.protocol import DEFAULT_EVAL_SEED, ProtocolConfig, episode_plan, is_fixed_world
from drl_nav.eval.episodes.runner import WorldEnvs, run_episode
from drl_nav.sim.world import World


class ConstantPolicy:
    def __init__(self, name, action):
        self.name = self.kind = name
        self.action = np.asarray(action, dtype=np.float64)

    def reset(self):
        pass

    def act(self, obs, info):
        return self.action


def test_random_world_episode_i_uses_seed_base_plus_i_without_noise():
    world = World.load("test1")
    assert not is_fixed_world(world)
    plan = episode_plan(world, seed=500)
    assert len(plan) == ProtocolConfig().random_world_episodes == 100
    assert [s.seed for s in plan] == list(range(500, 600))
    assert all(s.nominal and s.noise_std == 0.0 and s.dropout == 0.0 for s in plan)


def test_fixed_world_has_one_nominal_episode_and_noisy_repeats():
    world = World.load("test2")
    assert is_fixed_world(world)
    plan = episode_plan(world)
    assert len(plan) == 21
    assert plan[0].nominal and plan[0].noise_std == 0.0 and plan[0].seed == DEFAULT_EVAL_SEED
    assert all(not s.nominal and s.noise_std == pytest.approx(0.02) for s in plan[1:])
    assert len({s.seed for s in plan}) == 21
    assert [s.index for s in episode_plan(world, episodes=1)] == [0]


def test_explicit_noise_replaces_the_protocol_noise_everywhere():
    plan = episode_plan(World.load("test3"), episodes=3, noise_std=0.1, dropout=0.05)
    assert [(s.noise_std, s.dropout) for s in plan] == [(0.1, 0.05)] * 3


def test_every_agent_meets_the_same_episodes():
    world = World.load("test1")
    plan = episode_plan(world, episodes=4, seed=77)
    envs = WorldEnvs(world, max_steps=5)
    ahead = [run_episode(envs, ConstantPolicy("ahead", [1.0, 0.0]), spec) for spec in plan]
    spin = [run_episode(envs, ConstantPolicy("spin", [-1.0, 1.0]), spec) for spec in plan]
    for a, b in zip(ahead, spin):
        assert (a.seed, a.start, a.goal, a.boxes) == (b.seed, b.start, b.goal, b.boxes)
    assert len({r.start for r in ahead}) == 4
    # An episode does not depend on what ran before it: a fresh env draws the same one.
    alone = run_episode(WorldEnvs(world, max_steps=5), ConstantPolicy("spin", [-1.0, 1.0]), plan[2])
    assert (alone.start, alone.goal, alone.boxes) == (spin[2].start, spin[2].goal, spin[2].boxes)
    np.testing.assert_allclose(alone.xs, spin[2].xs)


def test_noisy_repeats_of_a_fixed_world_differ_only_in_the_noise():
    world = World.load("test2")
    plan = episode_plan(world, episodes=3)
    envs = WorldEnvs(world, max_steps=3)
    records = [run_episode(envs, ConstantPolicy("ahead", [1.0, 0.0]), spec) for spec in plan]
    assert {r.start for r in records} == {(1.5, 1.5, 0.785)}
    assert {r.goal for r in records} == {(18.5, 18.5)}
