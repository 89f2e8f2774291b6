"""The generalization suite: a fixed, seeded set of generated worlds per family, plus the paper's test worlds.

Every family gets ``worlds_per_family`` worlds drawn from :data:`drl_nav.sim.families.VALIDATION_SEEDS` (a range
training never draws from), ``episodes_per_world`` episodes each (noise-free, reset seeds ``episode_seed + i``),
so that every agent meets exactly the same episodes.  The paper's test1 / test2 / test3 run under their own
protocol (:mod:`drl_nav.eval.episodes.protocol`), and the BARN worlds (:mod:`drl_nav.eval.suites.barn`) under
BARN's, one nominal run per world by default.  Episodes are played by the parallel runner
(:mod:`drl_nav.eval.episodes.parallel`).

Writes into ``out``: ``worlds/`` (the generated worlds, map_server YAML + PGM), ``generalization.json``
({agent: {family or world: metrics}}, ``overall`` over the families, ``barn`` over the BARN runs),
``generalization.md`` (the table), ``episodes.csv``, ``success_per_family.png`` and ``barn/`` (BARN's own
outputs: per-run CSV, scores).
"""
from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

from ...config import config_to_dict
from ...env.global_path import GlobalPathConfig
from ...env.recovery import RecoveryConfig
from ...sim.families import TRAINING_SEEDS, VALIDATION_SEEDS, family_names, generate_world
from ...sim.world import World
from ..episodes.parallel import EpisodePlayer, play_plans, resolve_jobs
from ..episodes.policies import EvaluatedAgent, load_agents, refuse_unrouted
from ..episodes.protocol import DEFAULT_EVAL_SEED, EpisodeSpec, episode_plan
from ..episodes.records import EpisodeRecord
from ..episodes.runner import guided
from ..metrics.aggregate import summarise, world_metrics
from ..outputs.colours import agent_colour
from ..outputs.report import markdown_table, write_episodes_csv, write_json
from .barn import run_barn, select_worlds
from .registry import SuiteOptions, register_suite

BARN = "barn"
"""Key of the figures over the BARN runs."""
OVERALL = "overall"
"""Key of the figures over every family's episodes together."""
FAMILY_SEED_STRIDE = 10_000
"""World seeds of family k start at VALIDATION_SEEDS.start + k * FAMILY_SEED_STRIDE."""


@dataclass(frozen=True)
class GeneralizationConfig:
    """Which worlds and episodes the suite plays."""

    families: Tuple[str, ...] = tuple(family_names())
    """World families in the suite."""
    worlds_per_family: int = 25
    """Generated worlds per family."""
    episodes_per_world: int = 4
    """Episodes per generated world (25 x 4 = 100 per family)."""
    episode_seed: int = DEFAULT_EVAL_SEED + 20_000
    """Reset seed of episode 0 in every generated world (episode i: + i)."""
    paper_worlds: Tuple[str, ...] = ("test1", "test2", "test3")
    """Shipped worlds played under the paper's protocol as well (empty: none)."""
    paper_seed: int = DEFAULT_EVAL_SEED
    """Reset seed of episode 0 in the paper's worlds."""
    barn_worlds: Optional[str] = "all"
    """BARN worlds played as well: ``all`` (250), ``train``, ``validation`` (its split) or indices such as
    ``1-50``; ``None``: no BARN."""
    barn_runs: int = 1
    """Runs per BARN world (run 0 is noise-free; later runs add BARN's laser noise)."""
    barn_source: Optional[str] = None
    """A BARN folder or tarball (``None``: the shipped one)."""
    world_seeds: str = "validation"
    """The generated worlds' seeds: ``validation`` (the suite's, never trained on) or ``development`` (a block
    at the top of TRAINING_SEEDS, from the training distribution: for choosing settings, such as a planner's,
    without looking at the suite)."""

    def __post_init__(self) -> None:
        if self.worlds_per_family < 1 or self.episodes_per_world < 1:
            raise ValueError("worlds_per_family and episodes_per_world must be >= 1")
        if self.barn_runs < 1:
            raise ValueError("barn_runs must be >= 1")
        if self.worlds_per_family > FAMILY_SEED_STRIDE:
            raise ValueError("worlds_per_family must be <= %d" % FAMILY_SEED_STRIDE)
        if self.world_seeds not in ("validation", "development"):
            raise ValueError("world_seeds must be validation or development, got %r" % (self.world_seeds,))
        unknown = [f for f in self.families if f not in family_names()]
        if unknown:
            raise ValueError("unknown families %s; families: %s" % (unknown, ", ".join(family_names())))


def validation_world_seeds(family: str, count: int, source: str = "validation") -> List[int]:
    """The suite's world seeds of ``family``: a block of :data:`VALIDATION_SEEDS` per family; with ``source``
    ``development``, a block of the last ``len(families) * FAMILY_SEED_STRIDE`` seeds of :data:`TRAINING_SEEDS`
    instead (see :attr:`GeneralizationConfig.world_seeds`)."""
    pool = VALIDATION_SEEDS if source == "validation" else TRAINING_SEEDS[-len(family_names()) * FAMILY_SEED_STRIDE:]
    start = pool.start + list(family_names()).index(family) * FAMILY_SEED_STRIDE
    seeds = list(range(start, start + count))
    assert all(s in pool for s in seeds)
    return seeds


def write_suite_worlds(config: GeneralizationConfig, folder: str) -> Dict[str, List[World]]:
    """Generate and write the suite's worlds into ``folder``; {family: [World loaded back from its YAML]}."""
    worlds: Dict[str, List[World]] = {}
    for family in config.families:
        worlds[family] = [World.load(generate_world(family, seed).write(folder))
                          for seed in validation_world_seeds(family, config.worlds_per_family, config.world_seeds)]
    return worlds


def run_generalization(models: Sequence[str], out: str, config: GeneralizationConfig = None,
                       jobs: Optional[int] = 0, max_steps: Optional[int] = None, torch_threads: Optional[int] = 1,
                       progress: bool = True, global_path: Optional[GlobalPathConfig] = None,
                       recovery: Optional[RecoveryConfig] = None) -> Dict[str, Dict[str, dict]]:
    """Play the suite with every model (model directories, checkpoints or 'dwa'); returns and writes the metrics.

    ``jobs`` worker processes (0 or None: one per core); ``max_steps`` overrides every world's step limit (for
    quick runs); ``global_path`` steers every agent along a global route on each world's map
    (:mod:`drl_nav.env.global_path`) in every world, BARN's included; ``recovery`` turns a stuck learned agent
    towards the goal (:mod:`drl_nav.env.recovery`), BARN's worlds included."""
    config = config or GeneralizationConfig()
    if not models:
        raise ValueError("nothing to evaluate: give at least one model (or 'dwa')")
    os.makedirs(out, exist_ok=True)
    agents = load_agents(list(models))
    refuse_unrouted(agents, global_path)
    suite = write_suite_worlds(config, os.path.join(out, "worlds"))
    family_of = {w.path: family for family, ws in suite.items() for w in ws}
    paper = {name: World.load(name) for name in config.paper_worlds}
    loaded = {w.name: w for ws in suite.values() for w in ws}
    loaded.update(paper)
    plans: List[Tuple[int, str, Sequence[EpisodeSpec]]] = []
    for index in range(len(agents)):
        for ws in suite.values():
            plans += [(index, w.path, episode_plan(w, config.episodes_per_world, config.episode_seed)) for w in ws]
        plans += [(index, w.path, episode_plan(w, None, config.paper_seed)) for w in paper.values()]
    player = EpisodePlayer(agents, max_steps, loaded, env_overrides=guided(global_path), recovery=recovery)
    played = play_plans(plans, player, list(models), resolve_jobs(jobs), None, torch_threads)
    records: List[EpisodeRecord] = [r for done in played for r in done]
    metrics = suite_metrics(agents, records, family_of_world={w.name: family_of[w.path] for ws in suite.values()
                                                              for w in ws})
    write_episodes_csv(os.path.join(out, "episodes.csv"), records)
    if config.barn_worlds is not None:
        add_barn(metrics, run_barn(list(models), os.path.join(out, BARN), source=config.barn_source,
                                   runs=config.barn_runs, seed=config.paper_seed, baseline=False, jobs=jobs,
                                   max_steps=max_steps, indices=select_worlds(config.barn_worlds),
                                   progress=False, torch_threads=torch_threads, global_path=global_path,
                                   recovery=recovery))
    columns = list(config.families) + [OVERALL] + list(config.paper_worlds) + [BARN]
    described = dict(_describe(config, models),
                     global_path=None if global_path is None else config_to_dict(global_path),
                     recovery=None if recovery is None else config_to_dict(recovery))
    write_json(os.path.join(out, "generalization.json"), {"config": described, "metrics": metrics})
    table = format_table(agents, metrics, columns)
    with open(os.path.join(out, "generalization.md"), "w") as handle:
        handle.write(table)
    plot_success(agents, metrics, columns, os.path.join(out, "success_per_family.png"),
                 along_route=global_path is not None)
    if progress:
        print(table, file=sys.stderr)
    return metrics


def suite_metrics(agents: Sequence[EvaluatedAgent], records: Sequence[EpisodeRecord],
                  family_of_world: Dict[str, str]) -> Dict[str, Dict[str, dict]]:
    """{agent: {family: summary, 'overall': summary over the families, paper world: world_metrics}}."""
    out: Dict[str, Dict[str, dict]] = {}
    for agent in agents:
        mine = [r for r in records if r.agent == agent.name]
        by_family: Dict[str, List[EpisodeRecord]] = {}
        others: Dict[str, List[EpisodeRecord]] = {}
        for r in mine:
            if r.world in family_of_world:
                by_family.setdefault(family_of_world[r.world], []).append(r)
            else:
                others.setdefault(r.world, []).append(r)
        block = {family: summarise(rs) for family, rs in by_family.items()}
        generated = [r for rs in by_family.values() for r in rs]
        if generated:
            block[OVERALL] = summarise(generated)
        block.update({world: world_metrics(rs) for world, rs in others.items()})
        out[agent.name] = block
    return out


def add_barn(metrics: Dict[str, Dict[str, dict]], summary: Dict[str, Any]) -> None:
    """Put each agent's BARN figures over all its runs (:func:`drl_nav.eval.suites.barn.run_barn`'s summary)
    under ``barn``, with the keys of the suite's other columns (SPL: BARN's challenge score stands in)."""
    for name, agent in summary["agents"].items():
        runs = agent["all"]
        metrics[name][BARN] = {"success_rate": runs["success_rate"], "collision_rate": runs["collision_rate"],
                               "timeout_rate": runs["timeout_rate"], "n_episodes": runs["n_runs"],
                               "n_worlds": runs["n_worlds"], "unreachable_rate": runs["unreachable_rate"],
                               "score_challenge": runs["score_challenge"], "mean_time_s": runs["mean_time_s"]}


def format_table(agents: Sequence[EvaluatedAgent], metrics: Dict[str, Dict[str, dict]], columns: List[str]) -> str:
    """Markdown: one row per agent and family / world: success, collision, timeout, SPL, episodes."""
    rows = []
    for agent in agents:
        for key in columns:
            m = metrics[agent.name].get(key)
            if m is None:
                continue
            quality = m["spl"] if "spl" in m else m["score_challenge"]
            rows.append([agent.label, key, _percent(m["success_rate"]), _percent(m["collision_rate"]),
                         _percent(m["timeout_rate"]), "%.2f" % quality, str(m["n_episodes"])])
    header = ["agent", "family / world", "success", "collision", "timeout", "SPL (BARN: score)", "episodes"]
    return markdown_table(header, rows) + "\n"


def _percent(rate: float) -> str:
    return "%.0f %%" % (100 * rate)


def plot_success(agents: Sequence[EvaluatedAgent], metrics: Dict[str, Dict[str, dict]], columns: List[str],
                 path: str, along_route: bool = False) -> str:
    """Grouped bars: success rate per family (and overall, and each paper world), one bar per agent;
    ``along_route``: the agents were steered along a global route (said in the title)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    columns = [c for c in columns if any(c in metrics[a.name] for a in agents)]
    x = np.arange(len(columns))
    width = 0.8 / max(1, len(agents))
    fig, ax = plt.subplots(figsize=(max(8.0, 2.5 + 0.3 * len(columns) * max(1, len(agents))), 4.5))
    for i, agent in enumerate(agents):
        values = [100 * metrics[agent.name][c]["success_rate"] if c in metrics[agent.name] else 0.0 for c in columns]
        bars = ax.bar(x + (i - (len(agents) - 1) / 2) * width, values, width, label=agent.label,
                      color=agent.colour or agent_colour(agent.kind, i))
        for bar, value in zip(bars, values):
            ax.text(bar.get_x() + bar.get_width() / 2, value + 1, "%.0f" % value, ha="center", va="bottom", fontsize=7)
    ax.set_xticks(x)
    ax.set_xticklabels(columns)
    ax.set_ylim(0, 110)
    ax.set_ylabel("success rate (%)")
    ax.set_title("Generalization suite: success per world family and in the paper's test worlds"
                 + (", every agent steered along a global route on the map" if along_route else ""))
    if OVERALL in columns:  # the generated families and their overall | the paper's worlds
        ax.axvline(columns.index(OVERALL) + 0.5, color="#999999", linewidth=0.8, linestyle=":")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def run_generalization_suite(options: SuiteOptions) -> Dict[str, Any]:
    """``evaluate --suite generalization``: ``runs`` sets the episodes per generated world (default 4), ``seed``
    the paper worlds' first reset seed (the generated worlds' episodes start at seed + 20000); ``extra`` may set
    ``worlds_per_family``, ``families``, ``paper_worlds`` and ``barn_worlds`` (or ``worlds``, from
    ``--barn-worlds``; ``none``: no BARN); ``data`` is the BARN source.  The DWA baseline joins unless
    ``baseline`` is off."""
    models = list(options.models) + (["dwa"] if options.baseline and "dwa" not in options.models else [])
    values: Dict[str, Any] = {"paper_seed": options.seed, "episode_seed": options.seed + 20_000}
    if options.runs is not None:
        values["episodes_per_world"] = int(options.runs)
    for key in ("worlds_per_family", "families", "paper_worlds"):
        if key in options.extra:
            value = options.extra[key]
            values[key] = int(value) if key == "worlds_per_family" else tuple(value)
    value = options.extra.get("barn_worlds", options.extra.get("worlds"))  # ``worlds``: evaluate --barn-worlds
    if value is not None or "barn_worlds" in options.extra:
        values["barn_worlds"] = None if value in (None, "none", "") else str(value)
    if options.data is not None:
        values["barn_source"] = options.data
    config = GeneralizationConfig(**values)
    return run_generalization(models, options.out, config, jobs=options.jobs, max_steps=options.max_steps,
                              progress=options.progress, global_path=options.global_path,
                              recovery=options.recovery)


register_suite("generalization", run_generalization_suite,
               "generated worlds of every family (validation seeds, 100 episodes each), test1-3 and the BARN worlds")


def _describe(config: GeneralizationConfig, models: Sequence[str]) -> dict:
    return {"models": list(models), "families": list(config.families), "worlds_per_family": config.worlds_per_family,
            "episodes_per_world": config.episodes_per_world, "episode_seed": config.episode_seed,
            "paper_worlds": list(config.paper_worlds), "paper_seed": config.paper_seed,
            "barn_worlds": config.barn_worlds, "barn_runs": config.barn_runs,
            "world_seeds": {f: [validation_world_seeds(f, config.worlds_per_family, config.world_seeds)[0],
                                validation_world_seeds(f, config.worlds_per_family, config.world_seeds)[-1]]
                            for f in config.families}}
