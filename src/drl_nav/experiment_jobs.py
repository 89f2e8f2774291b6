"""The jobs of an experiment: one (agent, seed) training run and its evaluation, and how far each has got.

A job is plain data (picklable), so the same functions run in-process (``--backend local``) or as Ray tasks
(:mod:`drl_nav.experiment_ray`).  Both stages are idempotent: training resumes from ``last.pt`` (a finished run
returns at once), and an evaluation of the same checkpoint, worlds and episodes is read back from disk.
"""
from __future__ import annotations

import json
import math
import os
import threading
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Optional, Sequence

from .agents.runlog import read_log_csv


@dataclass(frozen=True)
class ExperimentSettings:
    """What every job of one experiment shares (paths absolute, so any worker's working directory does)."""

    out: str
    """Experiment directory."""
    worlds: str = "test1,test2,test3"
    """Evaluation worlds, comma-separated names or world YAML paths."""
    epochs: Optional[int] = None
    """Epochs per run (None: the recipe's)."""
    epoch_steps: Optional[int] = None
    """Env steps per epoch (None: the recipe's)."""
    config_path: Optional[str] = None
    """Recipe YAML, as for ``train --config``."""
    episodes: Optional[int] = None
    """Evaluation episodes per world (None: the protocol's)."""
    eval_jobs: int = 1
    """Worker processes of each evaluation (0: one per core)."""
    suite: Optional[str] = None
    """Evaluate on this named suite instead of ``worlds`` (``generalization``:
    :mod:`drl_nav.eval.suites.generalization`, whose families, ``overall``, paper worlds and ``barn`` become the
    table's worlds)."""
    suite_extra: Dict[str, Any] = field(default_factory=dict)
    """The suite's own settings (:class:`drl_nav.eval.suites.registry.SuiteOptions` ``extra``), e.g.
    ``worlds_per_family`` or ``barn_worlds``."""


@dataclass(frozen=True)
class ExperimentJob:
    """One agent trained with one seed, then evaluated."""

    agent: str
    seed: int

    @property
    def name(self) -> str:
        return "%s/seed_%d" % (self.agent, self.seed)

    def run_dir(self, settings: ExperimentSettings) -> str:
        return os.path.join(settings.out, "runs", self.agent, "seed_%d" % self.seed)

    def eval_dir(self, settings: ExperimentSettings) -> str:
        return os.path.join(settings.out, "eval", "seed_%d" % self.seed, self.agent)


def train_job(job: ExperimentJob, settings: ExperimentSettings) -> str:
    """Train (or resume, or find finished) the job's run; return its directory."""
    from .training import train_from_cli

    run_dir = job.run_dir(settings)
    train_from_cli(agent=job.agent, world=None, seed=job.seed, out=run_dir, epochs=settings.epochs,
                   epoch_steps=settings.epoch_steps, resume=True, config_path=settings.config_path, progress=False)
    return run_dir


def evaluate_job(job: ExperimentJob, settings: ExperimentSettings) -> Dict[str, Any]:
    """The metrics of the job's best.pt on the worlds: from an earlier identical evaluation, else measured."""
    from .eval.evaluate import evaluate

    run_dir, eval_dir = job.run_dir(settings), job.eval_dir(settings)
    suite = (settings.suite, settings.suite_extra) if settings.suite else None
    metrics = cached_metrics(eval_dir, [run_dir], settings.worlds, settings.episodes, suite)
    if metrics is None:
        # The old key goes first: an evaluation killed after writing its metrics.json, but before the key below,
        # would otherwise leave these metrics under the key of the evaluation they replaced.
        stale = os.path.join(eval_dir, "evaluated.json")
        if os.path.exists(stale):
            os.remove(stale)
        if settings.suite:
            metrics = _run_suite(run_dir, eval_dir, settings)
        else:
            metrics = evaluate([run_dir], worlds=settings.worlds, episodes=settings.episodes, out=eval_dir,
                               baseline=False, progress=False, print_table=False, jobs=settings.eval_jobs)
        with open(os.path.join(eval_dir, "evaluated.json"), "w") as handle:
            json.dump(_eval_key([run_dir], settings.worlds, settings.episodes, suite), handle)
    return metrics


def _run_suite(run_dir: str, eval_dir: str, settings: ExperimentSettings) -> Dict[str, Any]:
    """The run's best.pt on ``settings.suite`` (episodes per generated world: ``settings.episodes``); its
    {agent: {family or world: metrics}} is also written to ``eval_dir/metrics.json``, as ``evaluate`` does."""
    from .eval.suites.registry import SuiteOptions, run_suite

    options = SuiteOptions(models=(run_dir,), out=eval_dir, runs=settings.episodes, baseline=False,
                           jobs=settings.eval_jobs, progress=False, extra=dict(settings.suite_extra))
    metrics = run_suite(str(settings.suite), options)
    with open(os.path.join(eval_dir, "metrics.json"), "w") as handle:
        json.dump(metrics, handle, indent=2)
    return metrics


def _eval_key(models: Sequence[str], worlds: str, episodes: Optional[int], suite: Any = None) -> dict:
    """What an evaluation depends on: the checkpoints (by modification time), the worlds and the episodes, or
    the suite and its settings."""
    stamps = {}
    for run_dir in models:
        path = os.path.join(run_dir, "checkpoints", "best.pt")
        stamps[run_dir] = os.path.getmtime(path) if os.path.exists(path) else None
    key = {"models": stamps, "worlds": worlds, "episodes": episodes}
    if suite is not None:
        key["suite"] = [suite[0], dict(suite[1])]
    return key


def cached_metrics(eval_dir: str, models: Sequence[str], worlds: str, episodes: Optional[int],
                   suite: Any = None) -> Optional[dict]:
    """The metrics of an earlier evaluation of exactly these checkpoints, worlds and episodes (and suite, a
    (name, settings) pair), else None."""
    try:
        with open(os.path.join(eval_dir, "evaluated.json")) as handle:
            if json.load(handle) != json.loads(json.dumps(_eval_key(models, worlds, episodes, suite))):
                return None
        with open(os.path.join(eval_dir, "metrics.json")) as handle:
            return json.load(handle)
    except (OSError, ValueError):
        return None


def _last_log_row(run_dir: str) -> Dict[str, Any]:
    """The last row of the run's ``log.csv``; empty when it has none (or no readable file)."""
    try:
        rows = read_log_csv(os.path.join(run_dir, "log.csv"))
    except (OSError, ValueError):
        return {}
    return rows[-1] if rows else {}


def run_progress(run_dir: str) -> Dict[str, float]:
    """How far a run has got from its ``log.csv``: ``epoch`` and ``success`` (the last epoch's selection
    success, else R_epoch's); empty before the first epoch."""
    last = _last_log_row(run_dir)
    if not last:
        return {}
    success = _float(last.get("select_success_rate"))
    if math.isnan(success):
        success = _float(last.get("success_rate"))
    return {"epoch": int(_float(last.get("epoch"), 0)), "success": success}


def training_cost(run_dir: str) -> Dict[str, float]:
    """What a run cost, from its ``log.csv``: ``epochs``, ``env_steps`` and ``wall_time_s`` (the trainer's own
    clock, pauses of a stopped process included); empty before the first epoch."""
    last = _last_log_row(run_dir)
    if not last:
        return {}
    return {"epochs": int(_float(last.get("epoch"), 0)), "env_steps": int(_float(last.get("env_steps"), 0)),
            "wall_time_s": _float(last.get("wall_time_s"))}


def _float(text: Any, default: float = float("nan")) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return default


class LogWatcher:
    """A daemon thread that hands ``run_progress(run_dir)`` to ``report`` every ``interval_s`` while a job runs
    (for workers whose files the experiment's process cannot read)."""

    def __init__(self, run_dir: str, report: Callable[[Dict[str, float]], None], interval_s: float = 5.0) -> None:
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, args=(run_dir, report, interval_s), daemon=True)

    def _watch(self, run_dir: str, report: Callable[[Dict[str, float]], None], interval_s: float) -> None:
        last: Dict[str, float] = {}
        while not self._stop.wait(interval_s):
            now = run_progress(run_dir)
            if now and now != last:
                report(now)
                last = now

    def __enter__(self) -> LogWatcher:
        self._thread.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self._stop.set()
