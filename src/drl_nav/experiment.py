"""``python -m drl_nav experiment``: every agent x every seed, trained and evaluated, reported as mean ± sd.

    DIR/runs/<agent>/seed_<S>/        one training run each (``python -m drl_nav train``)
    DIR/eval/seed_<S>/<agent>/        the evaluation of that run (``python -m drl_nav evaluate``)
    DIR/experiment.json, .md          per agent and world: mean and sd over seeds of each metric
"""
from __future__ import annotations

import json
import os
from typing import Dict, List, Optional, Sequence

import numpy as np

from .eval.evaluate import evaluate
from .training import train_from_cli

SUMMARY_METRICS = ("success_rate", "collision_rate", "timeout_rate", "mean_return", "mean_steps", "spl")


def run_experiment(agents: Sequence[str], seeds: Sequence[int], out: str, worlds: str = "test1,test2,test3",
                   epochs: Optional[int] = None, epoch_steps: Optional[int] = None,
                   config_path: Optional[str] = None, episodes: Optional[int] = None,
                   jobs: Optional[int] = 1) -> Dict[str, dict]:
    """Train each agent with each seed (resuming finished or interrupted runs), evaluate, aggregate.

    A run whose checkpoint was already evaluated with the same worlds and episodes is not evaluated again, so
    seeds and agents can be run by separate processes and aggregated by a last call over all of them.
    ``jobs``: worker processes of each evaluation (0 or None: one per core)."""
    per_seed: Dict[int, dict] = {}
    for seed in seeds:
        per_seed[seed] = {}
        for agent in agents:
            run_dir = os.path.join(out, "runs", agent, "seed_%d" % seed)
            train_from_cli(agent=agent, world="train", seed=seed, out=run_dir, epochs=epochs,
                           epoch_steps=epoch_steps, resume=True, config_path=config_path, progress=False)
            eval_dir = os.path.join(out, "eval", "seed_%d" % seed, agent)
            metrics = cached_metrics(eval_dir, [run_dir], worlds, episodes)
            if metrics is None:
                metrics = evaluate([run_dir], worlds=worlds, episodes=episodes, out=eval_dir, baseline=False,
                                   progress=False, print_table=False, jobs=jobs)
                with open(os.path.join(eval_dir, "evaluated.json"), "w") as handle:
                    json.dump(_eval_key([run_dir], worlds, episodes), handle)
            per_seed[seed].update(metrics)
    summary = summarise(per_seed)
    with open(os.path.join(out, "experiment.json"), "w") as handle:
        json.dump({"seeds": list(seeds), "agents": list(agents), "summary": summary}, handle, indent=2)
    text = format_summary(summary, seeds)
    with open(os.path.join(out, "experiment.md"), "w") as handle:
        handle.write(text)
    print(text)
    return summary


def _eval_key(models: Sequence[str], worlds: str, episodes: Optional[int]) -> dict:
    """What an evaluation depends on: the checkpoints (by modification time), the worlds and the episodes."""
    stamps = {}
    for run_dir in models:
        path = os.path.join(run_dir, "checkpoints", "best.pt")
        stamps[run_dir] = os.path.getmtime(path) if os.path.exists(path) else None
    return {"models": stamps, "worlds": worlds, "episodes": episodes}


def cached_metrics(eval_dir: str, models: Sequence[str], worlds: str, episodes: Optional[int]) -> Optional[dict]:
    """The metrics of an earlier evaluation of exactly these checkpoints, worlds and episodes, else None."""
    try:
        with open(os.path.join(eval_dir, "evaluated.json")) as handle:
            if json.load(handle) != _eval_key(models, worlds, episodes):
                return None
        with open(os.path.join(eval_dir, "metrics.json")) as handle:
            return json.load(handle)
    except (OSError, ValueError):
        return None


def summarise(per_seed: Dict[int, dict]) -> Dict[str, dict]:
    """{agent: {world: {metric: [mean, sd, n]}}} over the seeds (agents keyed by their metrics name)."""
    values: Dict[str, Dict[str, Dict[str, List[float]]]] = {}
    for metrics in per_seed.values():
        for agent, worlds in metrics.items():
            for world, m in worlds.items():
                slot = values.setdefault(agent, {}).setdefault(world, {})
                for key in SUMMARY_METRICS:
                    if key in m and m[key] is not None:
                        slot.setdefault(key, []).append(float(m[key]))
    return {agent: {world: {key: [float(np.mean(v)), float(np.std(v, ddof=1)) if len(v) > 1 else 0.0, len(v)]
                            for key, v in ms.items()}
                    for world, ms in worlds.items()}
            for agent, worlds in values.items()}


def _mean_sd(m: dict, key: str, scale: float = 1.0, fmt: str = "%.0f") -> str:
    if key not in m:
        return "-"
    mean, sd, _ = m[key]
    return (fmt + " ± " + fmt) % (mean * scale, sd * scale)


def format_summary(summary: Dict[str, dict], seeds: Sequence[int]) -> str:
    lines = ["| agent | world | success | collisions | mean return | SPL |", "|---|---|---|---|---|---|"]
    for agent, worlds in summary.items():
        for world, m in worlds.items():
            lines.append("| %s | %s | %s %% | %s %% | %s | %s |" % (
                agent, world, _mean_sd(m, "success_rate", 100), _mean_sd(m, "collision_rate", 100),
                _mean_sd(m, "mean_return", 1, "%.1f"), _mean_sd(m, "spl", 1, "%.2f")))
    lines.append("")
    lines.append("Mean ± sd over seeds %s." % ", ".join(str(s) for s in seeds))
    return "\n".join(lines) + "\n"
