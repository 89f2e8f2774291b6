"""Policy side of a trained agent: the per-episode history of states and the action for the current one.

Used by the trainer, the evaluator and the ROS node.  Exploration noise is the trainer's business, not this one's.
"""
from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

from drl_nav.agents.td3 import TD3


class ObservationHistory:
    """The last ``history_length`` states of the current episode, oldest first, left-padded with zeros."""

    def __init__(self, state_dim: int, history_length: int) -> None:
        self.window = np.zeros((history_length, state_dim), dtype=np.float32)
        """(L, D) states; the current state is the last row."""
        self.mask = np.zeros(history_length, dtype=np.float32)
        """(L,) 1.0 for states of this episode, 0.0 for padding."""

    def reset(self) -> None:
        """Forget the episode (call at every new episode or goal)."""
        self.window[:] = 0.0
        self.mask[:] = 0.0

    def push(self, state: np.ndarray) -> None:
        """Append the current state, dropping the oldest."""
        self.window[:-1] = self.window[1:]
        self.mask[:-1] = self.mask[1:]
        self.window[-1] = state
        self.mask[-1] = 1.0

    def view(self) -> Tuple[np.ndarray, np.ndarray]:
        """(window, mask) as they are now (no copies; do not modify)."""
        return self.window, self.mask


class HistoryPolicy:
    """Deterministic policy over the episode's history: ``reset()`` at each episode, ``act(state)`` each step."""

    def __init__(self, learner: TD3) -> None:
        self.learner = learner
        self.history = ObservationHistory(learner.state_dim, learner.history_length)

    @classmethod
    def from_checkpoint(cls, path: str, agent: Optional[str] = None) -> HistoryPolicy:
        """Load a trained learner (see :meth:`TD3.from_checkpoint`) and wrap it."""
        return cls(TD3.from_checkpoint(path, agent))

    def reset(self) -> None:
        """Start a new episode: the history is cleared."""
        self.history.reset()

    def observe(self, state: np.ndarray) -> None:
        """Record ``state`` without choosing an action (e.g. while the trainer takes random actions)."""
        self.history.push(state)

    def act(self, state: np.ndarray) -> np.ndarray:
        """Record ``state`` (24 values in [0, 1]) and return the action in [-1, 1]^2 for it."""
        self.history.push(state)
        window, mask = self.history.view()
        return self.learner.select_action(window, mask)

    @property
    def attention(self) -> Optional[np.ndarray]:
        """(L,) attention weights of the last action over the history (gru_attention_td3), else None."""
        return self.learner.last_attention
