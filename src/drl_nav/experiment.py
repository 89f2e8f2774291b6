"""``python -m drl_nav experiment``: every agent x every seed, trained and evaluated, reported as mean ± sd.

    DIR/runs/<agent>/seed_<S>/        one training run each (``python -m drl_nav train``)
    DIR/eval/seed_<S>/<agent>/        the evaluation of that run (``python -m drl_nav evaluate``)
    DIR/experiment.json, .md          per agent and world: mean and sd over seeds of each metric, what each run
                                      cost (epochs, env steps, wall time), and the jobs that failed (named,
                                      never silently left out)

With ``suite="generalization"`` each run is evaluated on the generalization suite instead of ``worlds``: the
table's worlds are then its families, ``overall``, the paper's worlds and ``barn``.

The (agent, seed) jobs run on a backend: ``ray`` (default where Ray is installed: an embedded local Ray with one
job per core, or a cluster with ``ray_address`` / ``RAY_ADDRESS``; :mod:`drl_nav.experiment_ray`) or ``local``
(one job after the other in this process).  Finished runs and evaluations are reused by every later call, and an
interrupted run resumes from its ``last.pt``.
"""
from __future__ import annotations

import importlib.util
import json
import os
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from .experiment_jobs import (  # noqa: F401  (cached_metrics: re-exported)
    ExperimentJob,
    ExperimentSettings,
    cached_metrics,
    evaluate_job,
    run_progress,
    train_job,
    training_cost,
)
from .experiment_progress import DONE, EVALUATING, FAILED, TRAINING, ExperimentProgress

SUMMARY_METRICS = ("success_rate", "collision_rate", "timeout_rate", "mean_return", "mean_steps", "spl")
EXPERIMENT_SUITES = ("generalization",)
"""Suites an experiment can evaluate on (their summaries are {agent: {family or world: metrics}})."""
BACKENDS = ("auto", "ray", "local")
"""``auto``: Ray when it is installed, else local."""


class ExperimentError(RuntimeError):
    """Some jobs failed; the files hold the others' table and the failures by name."""


def _check_jobs(agents: Sequence[str], seeds: Sequence[int], epochs: Optional[int], epoch_steps: Optional[int],
                config_path: Optional[str]) -> None:
    """Every run's configs, built before any job starts: a bad agent, seed or recipe value fails at once, not as
    a failed job after the others have trained (raises :class:`drl_nav.config.ConfigError`)."""
    from .config import ConfigError
    from .training import load_recipe, run_configs

    if not agents or not seeds:
        raise ConfigError("an experiment needs at least one agent and one seed, got agents %s and seeds %s"
                          % (list(agents), list(seeds)))
    # A repeated agent or seed would be two jobs training in one run directory (at once, on Ray).
    for what, values in (("agent", [str(a) for a in agents]), ("seed", [int(s) for s in seeds])):
        repeated = sorted({v for v in values if values.count(v) > 1})
        if repeated:
            raise ConfigError("each %s may be named once, got %s twice or more in %s"
                              % (what, ", ".join(str(v) for v in repeated), ",".join(str(v) for v in values)))
    recipe = load_recipe(config_path)
    for agent in agents:
        for seed in seeds:
            run_configs(recipe, agent, seed, epochs=epochs, epoch_steps=epoch_steps)
    from .env import EnvConfig
    from .env.overrides import apply_overrides
    from .sim import SimConfig

    _, sim_config = apply_overrides(EnvConfig(), SimConfig(), dict(recipe.get("env") or {}))
    if recipe.get("worlds") is not None:
        from .env.world_mix import WorldMixConfig

        # The families' ranges against the robot too (a door narrower than it), as the trainer's mix checks them.
        WorldMixConfig.from_yaml(recipe["worlds"]).validate(sim_config.robot.radius)


def run_experiment(agents: Sequence[str], seeds: Sequence[int], out: str, worlds: str = "test1,test2,test3",
                   epochs: Optional[int] = None, epoch_steps: Optional[int] = None,
                   config_path: Optional[str] = None, episodes: Optional[int] = None,
                   jobs: Optional[int] = 1, backend: str = "auto", ray_address: Optional[str] = None,
                   retries: int = 1, num_cpus: Optional[int] = None, progress: bool = True,
                   print_table: bool = True, suite: Optional[str] = None,
                   suite_extra: Optional[Dict[str, Any]] = None) -> Dict[str, dict]:
    """Train each agent with each seed (resuming finished or interrupted runs), evaluate, aggregate.

    A run whose checkpoint was already evaluated with the same worlds and episodes is not evaluated again, so
    seeds and agents can be run by separate calls and aggregated by a last call over all of them.
    ``jobs``: worker processes of each evaluation on the local backend (0 or None: one per core; on Ray each
    evaluation is one process).  ``suite``: evaluate on that named suite (``generalization``) instead of
    ``worlds``, with ``suite_extra`` its settings and ``episodes`` its episodes per generated world.
    ``retries``: how often Ray reruns a job whose worker died.  Raises :class:`ExperimentError` after writing the
    files if any job failed.
    """
    if backend not in BACKENDS:
        raise ValueError("backend must be one of %s, got '%s'" % (", ".join(BACKENDS), backend))
    if suite is not None and suite not in EXPERIMENT_SUITES:
        raise ValueError("experiment suites: %s; got '%s'" % (", ".join(EXPERIMENT_SUITES), suite))
    _check_jobs(agents, seeds, epochs, epoch_steps, config_path)
    if backend == "auto":
        backend = "ray" if ray_address or importlib.util.find_spec("ray") is not None else "local"
    out = os.path.abspath(out)
    settings = ExperimentSettings(out=out, worlds=_absolute_worlds(worlds), epochs=epochs, epoch_steps=epoch_steps,
                                  config_path=os.path.abspath(config_path) if config_path else None,
                                  episodes=episodes, eval_jobs=1 if backend == "ray" else (jobs or 0),
                                  suite=suite, suite_extra=dict(suite_extra or {}))
    job_list = [ExperimentJob(agent, int(seed)) for seed in seeds for agent in agents]
    display = ExperimentProgress([j.name for j in job_list], epochs=epochs, enabled=progress)
    try:
        if backend == "ray":
            from .experiment_ray import run_jobs_on_ray

            results = run_jobs_on_ray(job_list, settings, display, address=ray_address, retries=retries,
                                      num_cpus=num_cpus)
        else:
            results = run_jobs_locally(job_list, settings, display)
    finally:
        display.close()
    per_seed: Dict[int, dict] = {int(s): {} for s in seeds}
    failed: List[dict] = []
    for job in job_list:
        metrics, error = results.get(job.name, (None, "not run"))
        if error is not None:
            failed.append({"job": job.name, "agent": job.agent, "seed": job.seed, "error": error})
        else:
            per_seed[job.seed].update(metrics)
    summary = summarise(per_seed)
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "experiment.json"), "w") as handle:
        json.dump({"seeds": list(seeds), "agents": list(agents), "suite": suite, "summary": summary,
                   "training": {job.name: training_cost(job.run_dir(settings)) for job in job_list},
                   "failed": failed}, handle, indent=2)
    text = format_summary(summary, seeds, failed)
    with open(os.path.join(out, "experiment.md"), "w") as handle:
        handle.write(text)
    if print_table:
        print(text)
    if failed:
        raise ExperimentError("%d of %d jobs failed (%s); %s"
                              % (len(failed), len(job_list), "; ".join("%s: %s" % (f["job"], f["error"])
                                                                      for f in failed), _rerun_hint(failed)))
    return summary


def run_jobs_locally(jobs: Sequence[ExperimentJob], settings: ExperimentSettings,
                     display: ExperimentProgress) -> Dict[str, tuple]:
    """One job after the other in this process; a job's exception is reported by name, the others still run."""
    results: Dict[str, tuple] = {}
    for job in jobs:
        stage = "train"
        try:
            display.set_state(job.name, TRAINING)
            train_job(job, settings)
            display.set_epoch(job.name, run_progress(job.run_dir(settings)))
            stage = "evaluate"
            display.set_state(job.name, EVALUATING)
            results[job.name] = (evaluate_job(job, settings), None)
            display.set_state(job.name, DONE)
        except KeyboardInterrupt:
            raise
        except Exception as error:  # reported by name with the table of the others
            message = "%s: %s: %s" % (stage, type(error).__name__, error)
            results[job.name] = (None, message)
            display.set_state(job.name, FAILED, message)
    return results


OTHER_SETTINGS = "config differs from the run being resumed"
"""What a job's error says when its run directory holds a run of another recipe or other flags."""


def _rerun_hint(failed: Sequence[dict]) -> str:
    """What to do about the failed jobs: rerun to resume them, unless a run was made with other settings (a rerun
    would fail the same way)."""
    if any(OTHER_SETTINGS in f["error"] for f in failed):
        return ("a run made with another recipe or other flags is never mixed in: use another --out, or the recipe "
                "and flags that made it; run the same command again to resume the others")
    return "run the same command again to resume them"


def _absolute_worlds(worlds: str) -> str:
    """World YAML paths made absolute (workers may run elsewhere); shipped world names unchanged."""
    return ",".join(os.path.abspath(w) if os.path.exists(w) else w for w in worlds.split(",") if w)


def summarise(per_seed: Dict[int, dict]) -> Dict[str, dict]:
    """{agent: {world: {metric: [mean, sd, n]}}} over the seeds (agents keyed by their metrics name); sd is the
    sample standard deviation, None (JSON null) where only one seed has the metric."""
    values: Dict[str, Dict[str, Dict[str, List[float]]]] = {}
    for metrics in per_seed.values():
        for agent, worlds in metrics.items():
            for world, m in worlds.items():
                slot = values.setdefault(agent, {}).setdefault(world, {})
                for key in SUMMARY_METRICS:
                    if key in m and m[key] is not None:
                        slot.setdefault(key, []).append(float(m[key]))
    return {agent: {world: {key: [float(np.mean(v)), float(np.std(v, ddof=1)) if len(v) > 1 else None, len(v)]
                            for key, v in ms.items()}
                    for world, ms in worlds.items()}
            for agent, worlds in values.items()}


def _mean_sd(m: dict, key: str, scale: float = 1.0, fmt: str = "%.0f") -> str:
    """``mean ± sd``; the mean alone where one seed gave it (no sd to show)."""
    if key not in m:
        return "-"
    mean, sd, _ = m[key]
    if sd is None:
        return fmt % (mean * scale)
    return (fmt + " ± " + fmt) % (mean * scale, sd * scale)


def _seed_count(m: dict) -> str:
    """How many seeds a row's figures come from (fewer than asked where a job failed)."""
    counts = sorted({n for _, _, n in m.values()})
    return "/".join(str(n) for n in counts) if counts else "0"


def format_summary(summary: Dict[str, dict], seeds: Sequence[int], failed: Sequence[dict] = ()) -> str:
    lines = ["| agent | world | seeds | success | collisions | mean return | SPL |", "|---|---|---|---|---|---|---|"]
    for agent, worlds in summary.items():
        for world, m in worlds.items():
            lines.append("| %s | %s | %s | %s %% | %s %% | %s | %s |" % (
                agent, world, _seed_count(m), _mean_sd(m, "success_rate", 100), _mean_sd(m, "collision_rate", 100),
                _mean_sd(m, "mean_return", 1, "%.1f"), _mean_sd(m, "spl", 1, "%.2f")))
    lines.append("")
    lines.append("Mean ± sd over seeds %s (a row from one seed: its mean alone, as it has no sd)."
                 % ", ".join(str(s) for s in seeds))
    if failed:
        lines.append("")
        lines.append("Failed jobs, not in the table (%s):" % _rerun_hint(failed))
        lines.extend("- %s: %s" % (f["job"], f["error"]) for f in failed)
    return "\n".join(lines) + "\n"
