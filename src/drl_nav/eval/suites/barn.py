"""The BARN benchmark suite: ``python -m drl_nav evaluate --model M --suite barn [--barn SRC] [--runs N]``.

Every agent (and the DWA baseline) drives from BARN's start to its goal in each imported world
(:mod:`drl_nav.eval.suites.barn_worlds`) under the fixed-world protocol of :mod:`drl_nav.eval.episodes.protocol`:
run 0 is the nominal noise-free one, later runs have laser noise ``repeat_noise_std`` (0.02 m), and
``--noise-std`` sets the noise of every run.  Episodes are played by the parallel episode runner
(:mod:`drl_nav.eval.episodes.parallel`).

One episode gives both successes: it runs to the project's own goal tolerance (``EnvConfig
.goal_tolerance``, 0.1 m) or a collision or the 100 s limit, and BARN's success is read from its
trajectory: the first pose within 1 m of the goal, which ends a BARN run (a later collision does not
count).  Scores (:func:`drl_nav.eval.suites.barn_protocol.barn_score`) use BARN's success and time, with
T_opt over the challenge's 2 m/s and over this robot's own v_max.

Outputs in OUT: ``barn_runs.csv`` (one row per run), ``barn.json`` (summaries per agent: all runs,
nominal, noisy, and the train / validation split of :func:`barn_split`), ``barn.md`` (the tables).
"""
from __future__ import annotations

import csv
import dataclasses
import math
import os
import sys
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from ...baselines.dwa import DWAConfig
from ...env.config import EnvConfig
from ...env.global_path import GlobalPathConfig
from ...env.recovery import RecoveryConfig
from ...sim.config import SimConfig
from ...sim.importers.sdf import WorldImportError
from ...sim.importers.world_writer import check_scenario
from ...sim.world import World
from ..episodes.parallel import EpisodePlayer, play_plans, resolve_jobs
from ..episodes.policies import DWA_SPEC, load_agents, refuse_unrouted
from ..episodes.protocol import DEFAULT_EVAL_SEED, episode_plan
from ..episodes.records import EpisodeRecord
from ..episodes.runner import guided
from ..outputs.report import markdown_table, write_json
from .barn_protocol import BarnProtocol, barn_score, barn_split, first_arrival_step
from .barn_worlds import BarnWorld, load_barn_worlds
from .registry import SuiteOptions, register_suite

DEFAULT_RUNS = 2
"""Runs per world: the nominal one and one with the protocol's 0.02 m laser noise."""
OUTCOME_UNREACHABLE = "unreachable"
"""A world whose goal the footprint cannot reach on the raster: counted as a failure, not played."""

RUN_COLUMNS = ("agent", "world", "index", "run", "noise_std", "nominal", "outcome", "time_s", "success_tol",
               "time_tol_s", "outcome_tol", "reference_length", "score_challenge", "score_own", "min_clearance")


@dataclass(frozen=True)
class BarnRun:
    """One run of one agent in one BARN world, scored."""

    agent: str
    index: int
    """BARN world index."""
    run: int
    noise_std: float
    nominal: bool
    outcome: str
    """BARN's outcome: success (within 1 m), collision, timeout, or unreachable."""
    time_s: float
    """Time to BARN's success, s (NaN otherwise)."""
    success_tol: bool
    """Reached the project's goal tolerance (0.1 m)."""
    time_tol_s: float
    """Time to the project's goal tolerance, s (NaN otherwise)."""
    outcome_tol: str
    """The episode's own outcome: goal, collision, timeout (or unreachable)."""
    reference_length: float
    """Start -> reference path -> goal, m."""
    score_challenge: float
    """BARN score with T_opt over the challenge's v_max (2 m/s)."""
    score_own: float
    """BARN score with T_opt over this robot's v_max."""
    min_clearance: float

    @property
    def success(self) -> bool:
        return self.outcome == "success"

    def row(self) -> Dict[str, Any]:
        values = dataclasses.asdict(self)
        values["world"] = "barn_%d" % self.index
        return {k: (round(v, 4) if isinstance(v, float) and math.isfinite(v) else v) for k, v in values.items()}


def score_record(record: EpisodeRecord, world: BarnWorld, protocol: BarnProtocol, control_period: float,
                 own_v_max: float) -> BarnRun:
    """The BARN figures of one played episode."""
    arrival = first_arrival_step(record.xs, record.ys, protocol.goal, protocol.success_radius)
    success = arrival >= 0
    time_s = arrival * control_period if success else float("nan")
    outcome = "success" if success else record.outcome
    length = world.reference_length
    return BarnRun(
        agent=record.agent, index=world.index, run=record.index, noise_std=record.noise_std, nominal=record.nominal,
        outcome=outcome, time_s=time_s, success_tol=record.success,
        time_tol_s=record.steps * control_period if record.success else float("nan"), outcome_tol=record.outcome,
        reference_length=length,
        score_challenge=barn_score(success, time_s, length / protocol.challenge_v_max, protocol.time_clip),
        score_own=barn_score(success, time_s, length / own_v_max, protocol.time_clip),
        min_clearance=record.min_clearance)


def unreachable_run(agent: str, world: BarnWorld, run: int, noise_std: float, nominal: bool) -> BarnRun:
    nan = float("nan")
    return BarnRun(agent, world.index, run, noise_std, nominal, OUTCOME_UNREACHABLE, nan, False, nan,
                   OUTCOME_UNREACHABLE, world.reference_length, 0.0, 0.0, nan)


def summarise_runs(runs: Sequence[BarnRun]) -> Dict[str, Any]:
    """Rates in [0, 1], mean times (s, over the successes), mean scores over every run."""
    n = len(runs)
    if n == 0:
        return {"n_runs": 0}

    def rate(outcome: str) -> float:
        return sum(r.outcome == outcome for r in runs) / n

    def mean(values: List[float]) -> Optional[float]:
        finite = [v for v in values if math.isfinite(v)]
        return float(np.mean(finite)) if finite else None

    return {
        "n_runs": n, "n_worlds": len({r.index for r in runs}),
        "success_rate": rate("success"), "collision_rate": rate("collision"), "timeout_rate": rate("timeout"),
        "unreachable_rate": rate(OUTCOME_UNREACHABLE),
        "mean_time_s": mean([r.time_s for r in runs]),
        "score_challenge": float(np.mean([r.score_challenge for r in runs])),
        "score_own": float(np.mean([r.score_own for r in runs])),
        "success_tol_rate": sum(r.success_tol for r in runs) / n,
        "mean_time_tol_s": mean([r.time_tol_s for r in runs]),
    }


def summarise_agent(runs: Sequence[BarnRun]) -> Dict[str, Any]:
    """All runs, nominal and noisy runs, and the two parts of :func:`barn_split`."""
    train, validation = barn_split(sorted({r.index for r in runs}))
    train_set, validation_set = set(train), set(validation)
    return {
        "all": summarise_runs(runs),
        "nominal": summarise_runs([r for r in runs if r.nominal]),
        "noisy": summarise_runs([r for r in runs if not r.nominal]),
        "train": summarise_runs([r for r in runs if r.index in train_set]),
        "validation": summarise_runs([r for r in runs if r.index in validation_set]),
    }


def reachable_worlds(worlds: Sequence[BarnWorld], sim_config: SimConfig) -> Dict[int, bool]:
    """Per world index: can the footprint get from start to goal on the raster (the simulator's own test)?"""
    result = {}
    for world in worlds:
        loaded = World.load(world.path)
        try:
            check_scenario(loaded.grid, loaded.scenario, sim_config, world.path)
            result[world.index] = True
        except WorldImportError:
            result[world.index] = False
    return result


def run_barn(models: Sequence[str], out: str, source: Optional[str] = None, runs: int = DEFAULT_RUNS,
             seed: int = DEFAULT_EVAL_SEED, noise_std: Optional[float] = None,
             footprint_radius: Optional[float] = None, baseline: bool = True, jobs: int = 0,
             max_steps: Optional[int] = None, indices: Optional[Sequence[int]] = None, progress: bool = True,
             protocol: BarnProtocol = None, torch_threads: Optional[int] = 1,
             global_path: Optional[GlobalPathConfig] = None,
             recovery: Optional[RecoveryConfig] = None) -> Dict[str, Any]:
    """Run the BARN protocol for ``models`` (+ DWA unless ``baseline`` is False); returns the summary.

    ``source``: a BARN folder or tarball (default: the shipped one); ``indices``: a subset of worlds (each
    played once, however often it is named);
    ``footprint_radius`` (m) replaces the robot's radius in the simulator, the reachability check and
    DWA; ``max_steps`` shortens the 100 s limit (quick runs only); ``global_path`` steers every agent along a
    global route on each world's map (:mod:`drl_nav.env.global_path`); ``recovery`` turns a stuck learned agent
    towards the goal (:mod:`drl_nav.env.recovery`).
    """
    protocol = protocol or BarnProtocol()
    models = list(models)
    if baseline and DWA_SPEC not in models:
        models.append(DWA_SPEC)
    sim_config = SimConfig()
    overrides: Dict[str, Any] = guided(global_path)
    dwa_config = DWAConfig()
    if footprint_radius is not None:
        overrides["radius"] = float(footprint_radius)
        sim_config = dataclasses.replace(sim_config, robot=dataclasses.replace(sim_config.robot,
                                                                               radius=float(footprint_radius)))
        dwa_config = dataclasses.replace(dwa_config, robot_radius=float(footprint_radius))
    worlds = load_barn_worlds(source, None if indices is None else sorted(set(indices)), protocol)
    reachable = reachable_worlds(worlds, sim_config)
    agents = load_agents(models, dwa_config=dwa_config)
    refuse_unrouted(agents, global_path)
    loaded = {w.index: World.load(w.path) for w in worlds}
    plans = {w.index: episode_plan(loaded[w.index], episodes=runs, seed=seed, noise_std=noise_std) for w in worlds}
    player = EpisodePlayer(agents, max_steps, worlds={w.name: w for w in loaded.values()}, env_overrides=overrides,
                           recovery=recovery)
    playable = [w for w in worlds if reachable[w.index]]
    jobs = resolve_jobs(jobs)
    if progress:
        print("barn: %d worlds (%d unreachable for a %.2f m footprint), %d runs each, %d agents, %d workers"
              % (len(worlds), len(worlds) - len(playable), sim_config.robot.radius, runs, len(agents), jobs),
              file=sys.stderr)
    by_world = {w.path: w for w in worlds}
    results: List[BarnRun] = []
    own_v_max = EnvConfig().v_max
    summary: Dict[str, Any] = {
        "protocol": dataclasses.asdict(protocol), "runs": runs, "seed": seed, "noise_std": noise_std,
        "footprint_radius": sim_config.robot.radius, "own_v_max": own_v_max, "source": source or "shipped",
        "max_steps": max_steps, "worlds": [w.index for w in worlds],
        "recovery": None if recovery is None else dataclasses.asdict(recovery),
        "unreachable": [w.index for w in worlds if not reachable[w.index]],
        "split": dict(zip(("train", "validation"), barn_split([w.index for w in worlds]))), "agents": {},
    }
    # One agent at a time, the outputs rewritten after each: an interrupted run keeps the agents it finished.
    for index, agent in enumerate(agents):
        tasks = [(index, w.path, plans[w.index]) for w in playable]
        for (_, path, _), records in zip(tasks, play_plans(tasks, player, models, jobs, dwa_config, torch_threads)):
            results += [score_record(r, by_world[path], protocol, sim_config.control_period, own_v_max)
                        for r in records]
        for world in worlds:
            if not reachable[world.index]:
                results += [unreachable_run(agent.name, world, spec.index, spec.noise_std, spec.nominal)
                            for spec in plans[world.index]]
        summary["agents"][agent.name] = {"label": agent.label, "model": agent.model,
                                         **summarise_agent([r for r in results if r.agent == agent.name])}
        _write_outputs(out, summary, results)
        if progress:
            done = summary["agents"][agent.name]["all"]
            print("barn: %s: success %.0f %%, score %.3f (2 m/s)" % (
                agent.label, 100 * done["success_rate"], done["score_challenge"]), file=sys.stderr)
    if progress:
        print(format_barn_tables(summary))
    return summary


def _write_outputs(out: str, summary: Dict[str, Any], results: Sequence[BarnRun]) -> None:
    os.makedirs(out, exist_ok=True)
    _write_runs_csv(os.path.join(out, "barn_runs.csv"), sorted(results, key=lambda r: (r.agent, r.index, r.run)))
    write_json(os.path.join(out, "barn.json"), summary)
    with open(os.path.join(out, "barn.md"), "w") as handle:
        handle.write(format_barn_tables(summary) + "\n")


def _write_runs_csv(path: str, runs: Sequence[BarnRun]) -> None:
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=RUN_COLUMNS)
        writer.writeheader()
        for run in runs:
            writer.writerow(run.row())


def _pct(value: Optional[float]) -> str:
    return "-" if value is None else "%.0f %%" % (100.0 * value)


def _num(value: Optional[float], digits: int = 3) -> str:
    return "-" if value is None else "%.*f" % (digits, value)


TABLE_HEADER = ("agent", "runs", "worlds", "success (1 m)", "collision", "timeout", "mean time, s",
                "score (2 m/s)", "score (own v_max)", "success (0.1 m)")


def table_rows(summary: Dict[str, Any], part: str) -> List[List[str]]:
    """One row per agent of ``part`` ('all', 'nominal', 'noisy', 'train', 'validation')."""
    rows = []
    for agent in summary["agents"].values():
        s = agent[part]
        if not s.get("n_runs"):
            continue
        rows.append([agent["label"], str(s["n_runs"]), str(s["n_worlds"]), _pct(s["success_rate"]),
                     _pct(s["collision_rate"]), _pct(s["timeout_rate"]), _num(s["mean_time_s"], 1),
                     _num(s["score_challenge"]), _num(s["score_own"]), _pct(s["success_tol_rate"])])
    return rows


def format_barn_tables(summary: Dict[str, Any]) -> str:
    """Markdown tables: every part with runs in it, with a line on the set-up."""
    lines = ["BARN: %d worlds, %d runs each, footprint radius %.2f m, noise %s; unreachable worlds: %s" % (
        len(summary["worlds"]), summary["runs"], summary["footprint_radius"],
        "protocol (run 0 nominal, later runs 0.02 m)" if summary["noise_std"] is None
        else "%g m in every run" % summary["noise_std"], summary["unreachable"] or "none")]
    titles = {"nominal": "nominal runs", "noisy": "runs with laser noise", "all": "all runs",
              "train": "train part of the split", "validation": "validation part of the split"}
    for part in ("nominal", "noisy", "all", "validation"):
        rows = table_rows(summary, part)
        if rows:
            lines += ["", "**%s**" % titles[part], "", markdown_table(TABLE_HEADER, rows)]
    return "\n".join(lines)


def select_worlds(spec: Optional[str]) -> Optional[List[int]]:
    """World indices, ascending and each once, of a ``--barn-worlds`` value: 'all' or None (every world in the
    source), 'train', 'validation' (:func:`barn_split`), or indices and ranges such as '1,5,10-20'."""
    if spec is None or spec.strip() in ("", "all"):
        return None
    spec = spec.strip()
    if spec in ("train", "validation"):
        train, validation = barn_split()
        return train if spec == "train" else validation
    indices: List[int] = []
    try:
        for item in spec.split(","):
            low, _, high = item.strip().partition("-")
            first, last = int(low), int(high or low)
            if last < first:  # would select nothing, silently
                raise ValueError(item)
            indices += list(range(first, last + 1))
    except ValueError:
        raise ValueError("--barn-worlds: expected all, train, validation or indices like 1,5,10-20 (ranges "
                         "low-high); got '%s'" % spec) from None
    return sorted(set(indices))


def run_barn_suite(options: SuiteOptions) -> Dict[str, Any]:
    """The ``barn`` suite of :mod:`drl_nav.eval.suites.registry`; ``options.extra``: ``indices`` (a list) or
    ``worlds`` (a :func:`select_worlds` value)."""
    indices = options.extra.get("indices")
    if indices is None:
        indices = select_worlds(options.extra.get("worlds"))
    return run_barn(options.models, options.out, source=options.data,
                    runs=DEFAULT_RUNS if options.runs is None else options.runs, seed=options.seed,
                    noise_std=options.noise_std, footprint_radius=options.footprint_radius,
                    global_path=options.global_path, recovery=options.recovery,
                    baseline=options.baseline, jobs=options.jobs, max_steps=options.max_steps,
                    indices=indices, progress=options.progress)


register_suite("barn", run_barn_suite,
               "the BARN benchmark: 250 static worlds, start (-2.25, 3) to goal (-2.25, 13), its success and score")
