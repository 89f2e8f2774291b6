"""Robustness to sensor noise (beyond the paper): success rate against laser noise sigma and beam dropout."""
from __future__ import annotations

import os
import sys
import time
from typing import Any, Dict, List, Optional, Sequence

from ...baselines.dwa import DWAConfig
from ...sim.world import World
from ..episodes.parallel import EpisodePlayer, play_plans, resolve_jobs
from ..episodes.policies import EvaluatedAgent, load_agents, refuse_unrouted
from ..episodes.protocol import DEFAULT_EVAL_SEED, episode_plan
from ..episodes.records import EpisodeRecord
from ..metrics.aggregate import summarise
from ..outputs.charts import plot_noise_robustness
from ..outputs.out_dir import FIGURE_NAMES
from ..outputs.report import write_json, write_report

NOISE_LEVELS = (0.0, 0.05, 0.1, 0.2)
"""Laser range noise sigma of the sweep, m."""
DROPOUT_LEVELS = (0.0, 0.05)
"""Beam dropout probabilities of the sweep."""


def sweep_agents(agents: Sequence[EvaluatedAgent], world: World, episodes: int = 20, seed: int = DEFAULT_EVAL_SEED,
                 noise_levels: Sequence[float] = NOISE_LEVELS, dropouts: Sequence[float] = DROPOUT_LEVELS,
                 max_steps: Optional[int] = None, progress: bool = False, jobs: int = 1,
                 models: Optional[Sequence[str]] = None, dwa_config: Optional[DWAConfig] = None,
                 torch_threads: Optional[int] = 1) -> Dict[str, List[Dict[str, Any]]]:
    """{agent: [{noise_std, dropout, success_rate, collision_rate, timeout_rate, mean_return, n_episodes}]}.

    Every setting replays the same episode seeds, so only the sensor noise differs.  With ``jobs`` > 1 the
    episodes are played by worker processes that load ``models`` (the arguments ``agents`` came from).
    """
    if jobs > 1 and models is None:
        raise ValueError("sweep_agents: jobs > 1 needs the model arguments the agents were loaded from")
    player = EpisodePlayer(agents, max_steps, {world.name: world})
    settings, plans = [], []
    for dropout in dropouts:
        for sigma in noise_levels:
            plan = episode_plan(world, episodes, seed, noise_std=sigma, dropout=dropout)
            for index, agent in enumerate(agents):
                settings.append((agent, sigma, dropout))
                plans.append((index, world.path, plan))
    left = {a.name: sum(1 for s in settings if s[0] is a) for a in agents}
    start = time.monotonic()

    def plan_done(position: int, records: List[EpisodeRecord]) -> None:
        agent = settings[position][0]
        left[agent.name] -= 1
        if progress and left[agent.name] == 0:
            print("noise sweep: %s: %d settings x %d episodes done (%.0f s)" % (
                agent.label, len(noise_levels) * len(dropouts), episodes, time.monotonic() - start),
                file=sys.stderr, flush=True)

    played = play_plans(plans, player, models or [], jobs, dwa_config, torch_threads, on_plan_done=plan_done)
    results: Dict[str, List[Dict[str, Any]]] = {a.name: [] for a in agents}
    for (agent, sigma, dropout), records in zip(settings, played):
        summary = summarise(records)
        results[agent.name].append({
            "noise_std": float(sigma), "dropout": float(dropout), "n_episodes": summary["n_episodes"],
            "success_rate": summary["success_rate"], "collision_rate": summary["collision_rate"],
            "timeout_rate": summary["timeout_rate"], "mean_return": summary["mean_return"]})
    return results


def write_noise_outputs(out: str, agents: Sequence[EvaluatedAgent], world: World, episodes: int, seed: int,
                        results: Dict[str, List[Dict[str, Any]]]) -> List[str]:
    """``noise.json`` and ``noise_robustness.png`` in OUT."""
    os.makedirs(out, exist_ok=True)
    data = {"world": world.name, "episodes": episodes, "seed": seed, "results": results}
    written = [write_json(os.path.join(out, "noise.json"), data)]
    colours = {a.label: a.colour for a in agents}
    by_label = {a.label: results[a.name] for a in agents}
    written.append(plot_noise_robustness(by_label, colours, os.path.join(out, FIGURE_NAMES["noise"]), world.name))
    return written


def noise_sweep(models: Sequence[str], world: str = "test1", episodes: int = 20, seed: int = DEFAULT_EVAL_SEED,
                noise_levels: Sequence[float] = NOISE_LEVELS, dropouts: Sequence[float] = DROPOUT_LEVELS,
                out: Optional[str] = None, max_steps: Optional[int] = None, baseline: bool = True,
                progress: bool = True, jobs: int = 1) -> Dict[str, List[Dict[str, Any]]]:
    """Success rate vs laser noise sigma at each dropout rate, for every model and (``baseline``) DWA.

    With ``out``, writes ``noise.json`` and ``noise_robustness.png`` there, and rebuilds ``report.md``
    when OUT already holds an evaluation's ``metrics.json``.
    """
    specs = list(models) + (["dwa"] if baseline and "dwa" not in models else [])
    agents = load_agents(specs)
    refuse_unrouted(agents, None)  # the sweep steers at the goal
    loaded = World.load(world)
    results = sweep_agents(agents, loaded, episodes, seed, noise_levels, dropouts, max_steps, progress,
                           jobs=resolve_jobs(jobs), models=specs)
    if out is not None:
        write_noise_outputs(out, agents, loaded, episodes, seed, results)
        if os.path.isfile(os.path.join(out, "metrics.json")):
            write_report(out)
    return results
