"""Per agent and world: the paper's R_ep, N_step and N_coll, outcome rates, SPL, smoothness, clearance.

Every figure is over a list of :class:`EpisodeRecord`.  A fixed world (nominal episode + noisy
repeats) also gets a ``nominal`` block (the paper's Tables 3 and 4) and a ``repeats`` block
(their spread).  Means of an empty set are ``None`` in JSON.
"""
from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from ..episodes.records import EpisodeRecord

Metrics = Dict[str, Dict[str, Dict[str, Any]]]
"""{agent: {world: {metric: value}}}, the layout of ``metrics.json``."""


def _mean(values: Sequence[float]) -> Optional[float]:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else None


def _std(values: Sequence[float]) -> Optional[float]:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.std(finite)) if finite else None


def spl(records: Sequence[EpisodeRecord]) -> float:
    """Success weighted by path length: mean over episodes of S_i * l_i / max(p_i, l_i)."""
    return float(np.mean([r.spl for r in records])) if records else 0.0


def summarise(records: Sequence[EpisodeRecord]) -> Dict[str, Any]:
    """Figures over ``records`` (rates in [0, 1], lengths and clearances in m, omega in rad/s; ``n_recovered``:
    episodes with at least one stuck-robot recovery turn, :mod:`drl_nav.env.recovery`)."""
    n = len(records)
    if n == 0:
        raise ValueError("no episodes to summarise")
    successes = [r for r in records if r.success]
    n_coll = sum(r.collision for r in records)
    n_timeout = sum(r.timeout for r in records)
    clearances = [r.min_clearance for r in records]
    return {
        "n_episodes": n,
        "success_rate": len(successes) / n,
        "collision_rate": n_coll / n,
        "timeout_rate": n_timeout / n,
        "n_success": len(successes),
        "n_coll": n_coll,
        "n_timeout": n_timeout,
        "mean_return": _mean([r.episode_return for r in records]),
        "std_return": _std([r.episode_return for r in records]),
        "mean_steps": _mean([float(r.steps) for r in records]),
        "std_steps": _std([float(r.steps) for r in records]),
        "mean_steps_to_goal": _mean([float(r.steps) for r in successes]),
        "spl": spl(records),
        "mean_path_length": _mean([r.path_length for r in records]),
        "mean_shortest_path_length": _mean([r.shortest_path_length for r in records]),
        "mean_abs_omega": _mean([r.mean_abs_omega for r in records]),
        "min_clearance": _mean(clearances),
        "worst_clearance": float(min(clearances)) if clearances else None,
        "n_recovered": sum(r.recoveries > 0 for r in records),
    }


def nominal_summary(record: EpisodeRecord) -> Dict[str, Any]:
    """The nominal episode as a table row: steps, return, collision, path length, SPL."""
    return {
        "outcome": record.outcome, "steps": record.steps, "return": record.episode_return,
        "collision": record.collision, "success": record.success, "path_length": record.path_length,
        "shortest_path_length": record.shortest_path_length, "spl": record.spl,
        "mean_abs_omega": record.mean_abs_omega, "min_clearance": record.min_clearance,
    }


def world_metrics(records: Sequence[EpisodeRecord]) -> Dict[str, Any]:
    """:func:`summarise` over all of one agent's episodes in one world, with nominal/repeats blocks."""
    out = summarise(records)
    repeats = [r for r in records if not r.nominal]
    if repeats:
        nominal = [r for r in records if r.nominal]
        if nominal:
            out["nominal"] = nominal_summary(nominal[0])
        block = summarise(repeats)
        block["noise_std"] = float(np.mean([r.noise_std for r in repeats]))
        out["repeats"] = block
    out["noise_std"] = float(max(r.noise_std for r in records))
    out["dropout"] = float(max(r.dropout for r in records))
    return out


def collect_metrics(records: Sequence[EpisodeRecord]) -> Metrics:
    """{agent: {world: world_metrics}} in the order agents and worlds first appear."""
    grouped: Dict[str, Dict[str, List[EpisodeRecord]]] = {}
    for record in records:
        grouped.setdefault(record.agent, {}).setdefault(record.world, []).append(record)
    return {agent: {world: world_metrics(rs) for world, rs in worlds.items()} for agent, worlds in grouped.items()}


def block_means(records: Sequence[EpisodeRecord], block: int = 10) -> List[float]:
    """Mean return of consecutive blocks of ``block`` episodes (the paper's Fig. 12); a short last block counts."""
    ordered = sorted(records, key=lambda r: r.index)
    returns = [r.episode_return for r in ordered]
    return [float(np.mean(returns[i: i + block])) for i in range(0, len(returns), block)]
