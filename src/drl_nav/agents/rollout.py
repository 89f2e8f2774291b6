"""Noise-free episodes of a policy in a Gymnasium-style env (``info['outcome']`` names how an episode ended)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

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
    families: List[Optional[str]] = field(default_factory=list)
    """World family of each episode (its final ``info['world_family']``), None where the env names none."""

    @property
    def mean_return(self) -> float:
        return float(np.mean(self.returns)) if self.returns else float("nan")

    @property
    def mean_length(self) -> float:
        return float(np.mean(self.lengths)) if self.lengths else float("nan")

    def rates(self) -> dict:
        return rates(self.outcomes)

    def add(self, total: float, outcome: str, length: int, family: Optional[str] = None) -> None:
        """Record one episode."""
        self.returns.append(float(total))
        self.outcomes.append(outcome)
        self.lengths.append(int(length))
        self.families.append(family)

    def success_by_family(self) -> Dict[str, float]:
        """{family: success rate} over the episodes that name a world family (empty when none does)."""
        outcomes: Dict[str, List[str]] = {}
        for family, outcome in zip(self.families, self.outcomes):
            if family is not None:
                outcomes.setdefault(str(family), []).append(outcome)
        return {family: rates(o)["success_rate"] for family, o in sorted(outcomes.items())}


def run_episode(policy: HistoryPolicy, env: Any, seed: int, max_steps: int = 100_000) -> tuple:
    """One episode from ``env.reset(seed=seed)`` with deterministic actions; returns (return, outcome, length,
    world family or None)."""
    obs, _ = env.reset(seed=seed)
    policy.reset()
    total, outcome = 0.0, "timeout"
    for step in range(1, max_steps + 1):
        obs, reward, terminated, truncated, info = env.step(policy.act(obs))
        total += float(reward)
        if terminated or truncated:
            outcome = info.get("outcome", "timeout" if truncated else "collision")
            return total, outcome, step, info.get("world_family")
    return total, outcome, max_steps, None


def evaluate(policy: HistoryPolicy, env: Any, episodes: int, seed: int) -> EvalResult:
    """Run ``episodes`` episodes; episode i resets with ``seed + i`` so every call sees the same episodes."""
    result = EvalResult()
    for i in range(episodes):
        result.add(*run_episode(policy, env, seed + i))
    return result
