"""Replay buffer of single transitions that samples fixed-length windows of states.

Storage is a preallocated numpy ring.  ``sample`` returns, for each sampled step t, the window of the L states
ending at s_t and the next window shifted by one step (ending at s_{t+1} = next_obs_t).  Windows never cross an
episode boundary and never reach into overwritten slots: such steps are padded on the left with zeros and masked
out (mask 0).  A timeout is stored as ``truncated``; only ``terminated`` ends the bootstrap.
"""
from __future__ import annotations

from typing import Any, Dict, NamedTuple

import numpy as np


class ReplaySample(NamedTuple):
    """A batch of windows; shapes use B = batch, L = history length, D = state size, A = action size."""

    obs: np.ndarray
    """(B, L, D) states s_{t-L+1} .. s_t, zero where padded."""
    obs_mask: np.ndarray
    """(B, L) 1.0 for valid steps, 0.0 for padding (always 1.0 at the last step)."""
    action: np.ndarray
    """(B, A) action a_t in [-1, 1]."""
    reward: np.ndarray
    """(B,) reward r_t."""
    next_obs: np.ndarray
    """(B, L, D) states s_{t-L+2} .. s_{t+1}, zero where padded."""
    next_mask: np.ndarray
    """(B, L) validity of next_obs."""
    terminated: np.ndarray
    """(B,) 1.0 where s_{t+1} is terminal (goal or collision): no bootstrap."""
    truncated: np.ndarray
    """(B,) 1.0 where the episode was cut after t (timeout, epoch end); such steps still bootstrap."""


_ARRAYS = ("obs", "next_obs", "action", "reward", "terminated", "truncated", "episode_step")


class SequenceReplayBuffer:
    """Ring buffer of transitions (s, a, r, s', terminated, truncated) with their step index in the episode."""

    def __init__(self, capacity: int, state_dim: int, action_dim: int) -> None:
        if capacity < 1:
            raise ValueError("capacity must be positive")
        self.capacity = int(capacity)
        self.state_dim = int(state_dim)
        self.action_dim = int(action_dim)
        self.obs = np.zeros((capacity, state_dim), dtype=np.float32)
        self.next_obs = np.zeros((capacity, state_dim), dtype=np.float32)
        self.action = np.zeros((capacity, action_dim), dtype=np.float32)
        self.reward = np.zeros(capacity, dtype=np.float32)
        self.terminated = np.zeros(capacity, dtype=np.float32)
        self.truncated = np.zeros(capacity, dtype=np.float32)
        self.episode_step = np.zeros(capacity, dtype=np.int64)
        """Index of the transition inside its episode; 0 marks an episode start."""
        self.total_added = 0
        self._next_episode_step = 0

    def __len__(self) -> int:
        return min(self.total_added, self.capacity)

    def add(
        self, obs: np.ndarray, action: np.ndarray, reward: float, next_obs: np.ndarray,
        terminated: bool, truncated: bool,
    ) -> None:
        """Store one transition; after ``terminated`` or ``truncated`` the next one starts a new episode."""
        slot = self.total_added % self.capacity
        self.obs[slot] = obs
        self.next_obs[slot] = next_obs
        self.action[slot] = action
        self.reward[slot] = reward
        self.terminated[slot] = float(terminated)
        self.truncated[slot] = float(truncated)
        self.episode_step[slot] = self._next_episode_step
        self.total_added += 1
        self._next_episode_step = 0 if (terminated or truncated) else self._next_episode_step + 1

    def start_episode(self) -> None:
        """Mark that the next transition starts a new episode (e.g. the env was reset without a done flag)."""
        self._next_episode_step = 0

    def sample(self, batch_size: int, history_length: int, rng: np.random.Generator) -> ReplaySample:
        """Sample ``batch_size`` steps uniformly and return their windows of ``history_length`` states."""
        if self.total_added == 0:
            raise ValueError("cannot sample from an empty replay buffer")
        oldest = max(0, self.total_added - self.capacity)
        step = rng.integers(oldest, self.total_added, size=batch_size)  # absolute insertion indices
        slot = step % self.capacity
        offsets = np.arange(1 - history_length, 1)  # (L,): -(L-1) .. 0
        absolute = step[:, None] + offsets[None, :]
        # Valid: inside the same episode (no further back than its first step) and not yet overwritten.
        valid = (offsets[None, :] >= -self.episode_step[slot][:, None]) & (absolute >= oldest)
        window_slots = absolute % self.capacity
        mask = valid.astype(np.float32)
        obs = self.obs[window_slots]
        obs *= mask[..., None]
        # The next window drops the oldest state and appends s_{t+1}; its validity shifts the same way.
        next_obs = np.concatenate([obs[:, 1:], self.next_obs[slot][:, None]], axis=1)
        next_mask = np.concatenate([mask[:, 1:], np.ones((batch_size, 1), dtype=np.float32)], axis=1)
        return ReplaySample(
            obs=obs, obs_mask=mask, action=self.action[slot], reward=self.reward[slot], next_obs=next_obs,
            next_mask=next_mask, terminated=self.terminated[slot], truncated=self.truncated[slot],
        )

    def state_dict(self) -> Dict[str, Any]:
        """The stored transitions (oldest first, at most ``capacity``) and counters, for checkpoints."""
        n = len(self)
        order = (np.arange(self.total_added - n, self.total_added) % self.capacity) if n else np.arange(0)
        state: Dict[str, Any] = {name: getattr(self, name)[order].copy() for name in _ARRAYS}
        state.update(capacity=self.capacity, total_added=self.total_added,
                     next_episode_step=self._next_episode_step)
        return state

    def load_state_dict(self, state: Dict[str, Any]) -> None:
        """Restore what :meth:`state_dict` returned; the buffer's capacity and sizes must match."""
        if int(state["capacity"]) != self.capacity or state["obs"].shape[1:] != self.obs.shape[1:]:
            raise ValueError(
                "replay state has capacity %s and state size %s, buffer has %d and %d"
                % (state["capacity"], state["obs"].shape[1:], self.capacity, self.state_dim)
            )
        self.total_added = int(state["total_added"])
        self._next_episode_step = int(state["next_episode_step"])
        n = len(self)
        order = np.arange(self.total_added - n, self.total_added) % self.capacity
        for name in _ARRAYS:
            getattr(self, name)[order] = np.asarray(state[name])
