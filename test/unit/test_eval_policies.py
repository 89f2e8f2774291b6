"""Policies under test: the history window, loading a model directory, agent names."""
from __future__ import annotations

import os
import re

import numpy as np
import pytest

from drl_nav.config import ConfigError
from drl_nav.eval.episodes.policies import LearnedPolicy, load_agents, training_log_path


def save_untrained(folder, agent, name="best.pt", seed=0):
    from drl_nav.agents.config import AgentConfig
    from drl_nav.agents.td3 import TD3

    learner = TD3(AgentConfig(agent=agent), 24, 2, seed=seed)
    (folder / "checkpoints").mkdir(parents=True, exist_ok=True)
    learner.save(str(folder / "checkpoints" / name))
    return learner


def test_learned_policy_acts_on_its_window_like_the_learner(tmp_path):
    learner = save_untrained(tmp_path, "gru_attention_td3")
    policy = LearnedPolicy.from_model_dir(str(tmp_path))
    assert (policy.name, policy.kind) == ("gru_attention_td3", "gru_attention_td3")
    rng = np.random.default_rng(0)
    states = rng.random((3, 24)).astype(np.float32)
    policy.reset()
    for state in states:
        action = policy.act(state, {})
    assert action.shape == (2,) and np.all(np.abs(action) <= 1.0)
    # The window holds this episode's 3 states, left-padded with zeros and masked.
    length = learner.history_length
    window = np.zeros((length, 24), dtype=np.float32)
    window[-3:] = states
    mask = np.zeros(length, dtype=np.float32)
    mask[-3:] = 1.0
    np.testing.assert_allclose(action, learner.select_action(window, mask), atol=1e-6)
    assert policy.attention is not None and policy.attention.shape == (length,)
    policy.reset()
    first = policy.act(states[0], {})
    window[:] = 0.0
    window[-1] = states[0]
    mask[:] = 0.0
    mask[-1] = 1.0
    np.testing.assert_allclose(first, learner.select_action(window, mask), atol=1e-6)


def test_load_agents_names_a_second_model_of_one_type_by_its_folder(tmp_path):
    for folder in ("run_a", "run_b"):
        save_untrained(tmp_path / folder, "td3")
    (tmp_path / "run_a" / "log.csv").write_text("epoch,R_epoch\n1,0.5\n")
    agents = load_agents([str(tmp_path / "run_a"), str(tmp_path / "run_b"), "dwa"])
    assert [a.name for a in agents] == ["td3", "td3@run_b", "dwa"]
    assert [a.label for a in agents] == ["TD3", "TD3 (run_b)", "DWA"]
    assert agents[0].policy.name == "td3" and agents[1].policy.name == "td3@run_b"
    assert len({a.colour for a in agents}) == 3
    assert agents[0].training_log == training_log_path(str(tmp_path / "run_a")) is not None
    assert agents[1].training_log is None


def test_a_second_model_in_a_folder_named_after_its_agent_is_named_by_the_folder_above(tmp_path):
    save_untrained(tmp_path / "models" / "td3", "td3")
    save_untrained(tmp_path / "models" / "generalist" / "td3", "td3")
    save_untrained(tmp_path / "models" / "generalist" / "td3", "td3", name="last.pt")
    checkpoint = tmp_path / "models" / "generalist" / "td3" / "checkpoints" / "last.pt"
    agents = load_agents([str(tmp_path / "models" / "td3"), str(tmp_path / "models" / "generalist" / "td3"),
                          str(checkpoint)])
    assert [a.name for a in agents] == ["td3", "td3@generalist", "td3@models-generalist"]
    assert agents[1].label == "TD3 (generalist)"


def test_the_shipped_paper_model_keeps_the_plain_name_wherever_it_is_listed(tmp_path):
    save_untrained(tmp_path / "models" / "generalist" / "td3", "td3")
    agents = load_agents([str(tmp_path / "models" / "generalist" / "td3"), "td3", "dwa"])
    assert [a.name for a in agents] == ["td3@generalist", "td3", "dwa"]
    assert agents[1].checkpoint.endswith(os.path.join("models", "td3", "checkpoints", "best.pt"))
    assert agents[1].colour != agents[0].colour


def test_two_runs_in_folders_of_one_name_get_different_names(tmp_path):
    runs = ("scratch", "warm", os.path.join("a", "warm"), os.path.join("b", "scratch"), os.path.join("c", "warm"))
    for run in runs:
        save_untrained(tmp_path / run / "td3" / "seed_0", "td3")
    agents = load_agents(["dwa"] + [str(tmp_path / run / "td3" / "seed_0") for run in runs])
    assert [a.name for a in agents] == ["dwa", "td3", "td3@seed_0", "td3@warm-seed_0", "td3@scratch-seed_0",
                                        "td3@seed_0-5"]
    assert agents[3].label == "TD3 (warm-seed_0)"


def test_one_model_given_twice_is_refused_naming_both_arguments(tmp_path):
    """``--model td3 --model models/td3`` (or a model and its checkpoint) would play one model twice, listed as two
    agents; ``dwa`` twice likewise."""
    save_untrained(tmp_path / "run", "td3")
    folder, checkpoint = str(tmp_path / "run"), str(tmp_path / "run" / "checkpoints" / "best.pt")
    with pytest.raises(ConfigError, match="--model %s and --model %s are the same model" % (
            re.escape(folder), re.escape(checkpoint))):
        load_agents([folder, "dwa", checkpoint])
    with pytest.raises(ConfigError, match="--model dwa and --model dwa"):
        load_agents(["dwa", "dwa"])
