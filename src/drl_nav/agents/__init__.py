"""drl_nav.agents: TD3, GRU-TD3 and GRU-Attention TD3 (pure torch + numpy, no ROS).

One learner (:class:`TD3`) for all three agents; they differ only in the history encoder they plug in
(``AgentConfig.agent``).  Deployment code uses :class:`HistoryPolicy`; training uses :func:`train`.
"""
from __future__ import annotations

from drl_nav.agents.checkpoint import CheckpointError
from drl_nav.agents.config import AGENT_NAMES, AgentConfig, TrainerConfig
from drl_nav.agents.policy import HistoryPolicy, ObservationHistory
from drl_nav.agents.replay import ReplaySample, SequenceReplayBuffer
from drl_nav.agents.rollout import EvalResult, evaluate, run_episode
from drl_nav.agents.td3 import TD3, Batch, TrainStats, polyak_update
from drl_nav.agents.trainer import Trainer, TrainResult, train

__all__ = [
    "AGENT_NAMES", "AgentConfig", "Batch", "CheckpointError", "EvalResult", "HistoryPolicy", "ObservationHistory",
    "ReplaySample", "SequenceReplayBuffer", "TD3", "TrainResult", "TrainStats", "Trainer", "TrainerConfig",
    "evaluate", "make_agent", "polyak_update", "run_episode", "train",
]


def make_agent(name: str, state_dim: int = 24, action_dim: int = 2, seed: int = 0, **overrides) -> TD3:
    """Registry by name: a learner for 'td3', 'gru_td3' or 'gru_attention_td3' with default hyperparameters."""
    return TD3(AgentConfig(agent=name, **overrides), state_dim, action_dim, seed)
