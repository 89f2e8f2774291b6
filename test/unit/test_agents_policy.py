"""Deployment side: the per-episode history, HistoryPolicy, evaluation episodes, Python 3.8 syntax."""
from __future__ import annotations

import ast
import pathlib

import numpy as np
import pytest

from drl_nav.agents import TD3, AgentConfig, HistoryPolicy, ObservationHistory, evaluate
from toy_env import PointGoalEnv

AGENTS_DIR = pathlib.Path(__file__).resolve().parents[2] / "src" / "drl_nav" / "agents"
SMALL = dict(hidden_sizes=(32, 32), gru_hidden=16, attention_size=8, history_length=4)


pytestmark = pytest.mark.usefixtures("one_torch_thread")  # test/conftest.py


def test_history_is_left_padded_shifted_and_reset():
    history = ObservationHistory(state_dim=2, history_length=3)
    history.push(np.array([1.0, 1.0]))
    window, mask = history.view()
    np.testing.assert_array_equal(mask, [0, 0, 1])
    np.testing.assert_array_equal(window[-1], [1, 1])
    for value in (2.0, 3.0, 4.0):
        history.push(np.array([value, value]))
    np.testing.assert_array_equal(window[:, 0], [2, 3, 4])
    np.testing.assert_array_equal(mask, [1, 1, 1])
    history.reset()
    np.testing.assert_array_equal(mask, [0, 0, 0])
    np.testing.assert_array_equal(window, 0)


def test_policy_acts_on_the_episode_history_and_exposes_attention():
    policy = HistoryPolicy(TD3(AgentConfig(agent="gru_attention_td3", **SMALL)))
    rng = np.random.default_rng(0)
    policy.reset()
    first = policy.act(rng.random(24, dtype=np.float32))
    assert first.shape == (2,) and np.all(np.abs(first) <= 1)
    np.testing.assert_allclose(policy.attention, [0, 0, 0, 1])  # one state so far
    for _ in range(5):
        policy.act(rng.random(24, dtype=np.float32))
    assert np.all(policy.attention > 0)
    np.testing.assert_allclose(policy.attention.sum(), 1.0, rtol=1e-6)
    policy.reset()
    policy.act(rng.random(24, dtype=np.float32))
    np.testing.assert_allclose(policy.attention, [0, 0, 0, 1])


def test_mlp_policy_uses_only_the_current_state():
    learner = TD3(AgentConfig(agent="td3", **SMALL))
    policy = HistoryPolicy(learner)
    state = np.random.default_rng(1).random(24, dtype=np.float32)
    policy.reset()
    policy.act(np.zeros(24, dtype=np.float32))
    np.testing.assert_array_equal(policy.act(state), learner.select_action(state))
    assert policy.attention is None


def test_evaluation_is_repeatable_with_its_own_seeds():
    policy = HistoryPolicy(TD3(AgentConfig(agent="gru_td3", **SMALL)))
    env = PointGoalEnv(max_steps=20)
    a, b = evaluate(policy, env, 3, seed=5), evaluate(policy, env, 3, seed=5)
    assert a.returns == b.returns and a.outcomes == b.outcomes and len(a.returns) == 3
    assert set(a.outcomes) <= {"goal", "collision", "timeout"}
    assert sum(a.rates().values()) == 1.0


def test_agent_modules_are_python38_syntax_with_postponed_annotations():
    for path in sorted(AGENTS_DIR.glob("*.py")):
        source = path.read_text()
        ast.parse(source, filename=str(path), feature_version=(3, 8))
        assert "from __future__ import annotations" in source, path.name
