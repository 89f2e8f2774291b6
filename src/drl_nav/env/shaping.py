"""Potential-based progress shaping for training (Ng, Harada & Russell, 1999).

The paper's reward (+80 goal, -100 collision, v - |omega|) is sparse in what matters
most: nothing pulls the robot towards a goal it has not yet found.  Training may add

    F(s, s') = k * (d(s) - gamma * d(s')),

the potential-based term for the potential -k * d (d: distance to the goal, m).  Such a
term leaves the optimal policy unchanged, and it is used for *training only*: every
return this project reports (R_epoch, R_ep) is the paper's reward, from an unwrapped env.

It can also scale the running term v - |omega| of non-terminal steps (``running_scale``): taken
literally, a collision-free drive until the bootstrapped timeout is worth about as much as
reaching the goal, which leaves goal-seeking only weakly preferred.
"""
from __future__ import annotations

from typing import Any, Tuple

import numpy as np


class ProgressShaping:
    """Wraps a NavEnv-like env; ``step`` returns the shaped reward, ``info['paper_reward']`` the original."""

    def __init__(self, env: Any, coefficient: float, gamma: float, running_scale: float = 1.0) -> None:
        self.env = env
        self.coefficient = float(coefficient)
        self.gamma = float(gamma)
        self.running_scale = float(running_scale)
        self._distance = 0.0

    def __getattr__(self, name: str) -> Any:
        return getattr(self.env, name)

    def reset(self, seed=None) -> Tuple[np.ndarray, dict]:
        obs, info = self.env.reset(seed=seed)
        self._distance = float(info["distance_to_goal"])
        return obs, info

    def step(self, action) -> Tuple[np.ndarray, float, bool, bool, dict]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        distance = float(info["distance_to_goal"])
        info["paper_reward"] = reward
        if not terminated:  # goal and collision rewards stay; the running term v - |omega| is scaled
            reward = reward * self.running_scale
        shaped = reward + self.coefficient * (self._distance - self.gamma * distance)
        self._distance = distance
        return obs, shaped, terminated, truncated, info
