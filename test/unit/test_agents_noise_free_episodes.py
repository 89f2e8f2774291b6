"""TrainerConfig.noise_free_episodes: a share of training episodes played by the deterministic policy."""
from __future__ import annotations

import numpy as np
import pytest

from drl_nav.agents import AgentConfig, TrainerConfig
from drl_nav.agents.learning_core import LearningCore

pytestmark = pytest.mark.usefixtures("one_torch_thread")  # test/conftest.py
SMALL = dict(hidden_sizes=(16, 16), gru_hidden=8, attention_size=8, batch_size=16, start_steps=0, buffer_size=500)


def episode_actions(tmp_path, share, episodes=40):
    """One step per episode: the action explore() chose, and the state it saw."""
    core = LearningCore(AgentConfig(agent="gru_td3", **SMALL), TrainerConfig(noise_free_episodes=share,
                                                                             progress=False), str(tmp_path))
    core.begin_epoch()
    rng = np.random.default_rng(0)
    played = []
    for _ in range(episodes):
        core.policy.reset()
        obs = rng.random(24, dtype=np.float32)
        played.append((core.explore(obs), obs))
        core.end_training_episode("timeout")
    return core, played


def deterministic(core, obs):
    core.policy.reset()
    return core.policy.act(obs)


def test_a_share_of_episodes_is_played_without_noise(tmp_path):
    core, played = episode_actions(tmp_path, 0.5)
    free = [np.array_equal(action, deterministic(core, obs)) for action, obs in played]
    assert 10 <= sum(free) <= 30  # about half of 40, drawn per episode


@pytest.mark.parametrize("share, expected", [(0.0, 0), (1.0, 40)])
def test_none_or_all(tmp_path, share, expected):
    core, played = episode_actions(tmp_path, share)
    free = [np.array_equal(action, deterministic(core, obs)) for action, obs in played]
    assert sum(free) == expected


def test_the_share_is_checked():
    with pytest.raises(ValueError, match="noise_free_episodes"):
        TrainerConfig(noise_free_episodes=1.5)
