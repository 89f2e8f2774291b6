"""Noise-free episodes of a policy in a Gymnasium-style env (``info['outcome']`` names how an episode ended)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, List

import numpy as np

from drl_nav.agents.policy import HistoryPolicy
from drl_nav.agents.runlog import rates


@dataclass
class EvalResult:
    """Summary of evaluation episodes."""

    returns: List[float] = field(default_factory=list)
    """Undiscounted return of each episode."""
    outcomes: List[str] = field(default_factory=list)
    """'goal', 'collision' or 'timeout' for each episode."""
    lengths: List[int] = field(default_factory=list)
    """Steps of each episode."""

    @property
    def mean_return(self) -> float:
        return float(np.mean(self.returns)) if self.returns else float("nan")

    @property
    def mean_length(self) -> float:
        return float(np.mean(self.lengths)) if self.lengths else float("nan")

    def rates(self) -> dict:
        return rates(self.outcomes)


def run_episode(policy: HistoryPolicy, env: Any, seed: int, max_steps: int = 100_000) -> tuple:
    """One episode from ``env.reset(seed=seed)`` with deterministic actions; returns (return, outcome, length)."""
    obs, _ = env.reset(seed=seed)
    policy.reset()
    total, outcome = 0.0, "timeout"
    for step in range(1, max_steps + 1):
        obs, reward, terminated, truncated, info = env.step(policy.act(obs))
        total += float(reward)
        if terminated or truncated:
            outcome = info.get("outcome", "timeout" if truncated else "collision")
            return total, outcome, step
    return total, outcome, max_steps


def evaluate(policy: HistoryPolicy, env: Any, episodes: int, seed: int) -> EvalResult:
    """Run ``episodes`` episodes; episode i resets with ``seed + i`` so every call sees the same episodes."""
    result = EvalResult()
    for i in range(episodes):
        total, outcome, length = run_episode(policy, env, seed + i)
        result.returns.append(total)
        result.outcomes.append(outcome)
        result.lengths.append(length)
    return result
