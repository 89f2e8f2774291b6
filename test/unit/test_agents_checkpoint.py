"""Checkpoints: exact round trip, atomic writes, and clear errors for wrong agent, missing or corrupt files."""
from __future__ import annotations

import os

import numpy as np
import pytest
import torch

from drl_nav.agents import TD3, AgentConfig, CheckpointError, HistoryPolicy
from drl_nav.agents.bench import fill_random_replay
from drl_nav.agents.td3 import Batch

SMALL = dict(hidden_sizes=(32, 32), gru_hidden=16, attention_size=8, history_length=4, batch_size=16)


pytestmark = pytest.mark.usefixtures("one_torch_thread")  # test/conftest.py


def trained(agent: str, updates: int = 3, seed: int = 0) -> TD3:
    learner = TD3(AgentConfig(agent=agent, **SMALL), seed=seed)
    rng = np.random.default_rng(seed)
    replay = fill_random_replay(200, 24, 2, rng)
    for _ in range(updates):
        learner.train(Batch.from_replay(replay.sample(16, learner.history_length, rng)))
    return learner


def batch_for(learner: TD3) -> Batch:
    rng = np.random.default_rng(7)
    return Batch.from_replay(fill_random_replay(100, 24, 2, rng).sample(16, learner.history_length, rng))


def test_round_trip_restores_networks_optimizers_counter_and_noise(tmp_path):
    path = str(tmp_path / "ckpt.pt")
    original = trained("gru_attention_td3")
    original.save(path, extra={"note": "hello"})
    assert [f for f in os.listdir(tmp_path) if f.endswith(".tmp")] == []  # atomic: no temporary left behind
    copy = TD3(AgentConfig(agent="gru_attention_td3", **SMALL), seed=99)
    assert copy.load(path) == {"note": "hello"}
    assert copy.total_it == original.total_it
    for name in ("actor", "actor_target", "critic", "critic_target"):
        for a, b in zip(getattr(original, name).parameters(), getattr(copy, name).parameters()):
            assert torch.equal(a, b)
    # Same optimizer moments and noise generator: the next updates are identical.
    batch = batch_for(original)
    for _ in range(2):
        np.testing.assert_equal(tuple(original.train(batch)), tuple(copy.train(batch)))


def test_from_checkpoint_builds_the_stored_agent_for_deployment(tmp_path):
    path = str(tmp_path / "best.pt")
    original = trained("gru_td3")
    original.save(path)
    policy = HistoryPolicy.from_checkpoint(path, agent="gru_td3")
    window = np.random.default_rng(0).random((4, 24), dtype=np.float32)
    np.testing.assert_array_equal(policy.learner.select_action(window), original.select_action(window))
    assert policy.learner.config == original.config


def test_mismatched_agent_is_a_clear_error(tmp_path):
    path = str(tmp_path / "mlp.pt")
    trained("td3").save(path)
    learner = TD3(AgentConfig(agent="gru_attention_td3", **SMALL))
    with pytest.raises(CheckpointError) as error:
        learner.load(path)
    message = str(error.value)
    assert path in message and "expected agent 'gru_attention_td3'" in message and "found 'td3'" in message
    with pytest.raises(CheckpointError, match="expected agent 'gru_td3', found 'td3'"):
        TD3.from_checkpoint(path, agent="gru_td3")


def test_mismatched_architecture_names_the_fields(tmp_path):
    path = str(tmp_path / "gru.pt")
    trained("gru_td3").save(path)
    learner = TD3(AgentConfig(agent="gru_td3", **{**SMALL, "gru_hidden": 32}))
    with pytest.raises(CheckpointError, match="gru_hidden expected 32 found 16"):
        learner.load(path)


def test_missing_file_is_a_clear_error(tmp_path):
    path = str(tmp_path / "nothing_here.pt")
    with pytest.raises(CheckpointError, match="nothing_here.pt: file not found"):
        TD3(AgentConfig(**SMALL)).load(path)


@pytest.mark.parametrize("content", [b"", b"not a checkpoint at all", None])
def test_corrupt_file_is_a_clear_error(tmp_path, content):
    path = str(tmp_path / "broken.pt")
    if content is None:  # a truncated real checkpoint
        trained("td3").save(path)
        with open(path, "rb") as stream:
            data = stream.read()
        content = data[: len(data) // 2]
    with open(path, "wb") as stream:
        stream.write(content)
    with pytest.raises(CheckpointError, match="broken.pt: cannot be read"):
        TD3(AgentConfig(**SMALL)).load(path)


def test_foreign_torch_file_is_rejected(tmp_path):
    path = str(tmp_path / "weights.pt")
    torch.save({"state_dict": {}}, path)
    with pytest.raises(CheckpointError, match="expected format 'drl_nav.agents/1', found None"):
        TD3(AgentConfig(**SMALL)).load(path)
