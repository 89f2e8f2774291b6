"""The evaluation entry point: run the protocol for every agent and world, write metrics, figures, report.

``python -m drl_nav evaluate --model DIR [--model DIR ...] --world test1,test2,test3 [--episodes N]
[--seed S] [--noise-std X --dropout P] [--record-bags] --out OUT`` maps one to one onto
:func:`evaluate`'s arguments.
"""
from __future__ import annotations

import dataclasses
import math
import numbers
import os
import sys
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

from ..baselines.dwa import DWAConfig
from ..config import ConfigError, config_to_dict
from ..env.global_path import GlobalPathConfig
from ..env.recovery import RecoveryConfig
from ..sim.world import World
from .episodes.parallel import EpisodePlayer, play_plans, resolve_jobs
from .episodes.policies import (
    DWA_SPEC,
    EvaluatedAgent,
    load_agents,
    numerics_description,
    pin_eval_numerics,
    refuse_unrouted,
)
from .episodes.protocol import DEFAULT_EVAL_SEED, ProtocolConfig, episode_plan, is_fixed_world
from .episodes.records import EpisodeRecord
from .episodes.runner import guided
from .metrics.aggregate import Metrics, collect_metrics
from .outputs.figures import make_figures
from .outputs.out_dir import prepare_out
from .outputs.report import (
    format_main_table,
    write_episodes_csv,
    write_json,
    write_metrics_csv,
    write_report,
    write_trajectories,
)
from .suites.noise_sweep import sweep_agents, write_noise_outputs

DEFAULT_WORLDS = ("test1", "test2", "test3")


def split_worlds(worlds: Union[str, Sequence[str]]) -> List[str]:
    """'test1,test2' or ['test1', 'test2,test3'] -> ['test1', 'test2', 'test3']."""
    items = [worlds] if isinstance(worlds, str) else list(worlds)
    return [w.strip() for item in items for w in item.split(",") if w.strip()]


def evaluate(
    models: Sequence[str],
    worlds: Union[str, Sequence[str]] = DEFAULT_WORLDS,
    episodes: Optional[int] = None,
    seed: int = DEFAULT_EVAL_SEED,
    noise_std: Optional[float] = None,
    dropout: Optional[float] = None,
    record_bags: bool = False,
    out: str = "eval_output",
    baseline: bool = True,
    noise_sweep_episodes: int = 0,
    max_steps: Optional[int] = None,
    figures: bool = True,
    print_table: bool = True,
    progress: bool = True,
    protocol: ProtocolConfig = None,
    dwa_config: DWAConfig = None,
    torch_threads: Optional[int] = 1,
    ros: bool = False,
    jobs: Optional[int] = 1,
    bag_episodes: Optional[int] = None,
    global_path: Optional[GlobalPathConfig] = None,
    recovery: Optional[RecoveryConfig] = None,
) -> Metrics:
    """Evaluate ``models`` (model directories, checkpoints, or 'dwa') in ``worlds``; return the metrics.

    ``episodes`` per world (None: the protocol's, see :mod:`drl_nav.eval.episodes.protocol`); ``seed`` is
    episode 0's reset seed; ``noise_std`` (m) / ``dropout`` replace the protocol's sensor noise in
    every episode; ``record_bags`` writes ``OUT/bags/<agent>/<world>/episode_XXX.bag``.  Beyond the CLI's
    flags: ``baseline`` adds the DWA planner when it is not among the models; ``noise_sweep_episodes``
    > 0 also runs the noise sweep on the first random world (else the first world) with that many
    episodes per setting; ``max_steps`` overrides the worlds' step limits (for quick runs); torch runs
    on ``torch_threads`` threads (small networks are fastest on one), with denormals kept (not flushed), in
    this process and every worker, so that the records do not depend on ``jobs`` or on what the process ran
    before; ``ros`` plays every agent's episodes, the DWA baseline's too (agent_node ``~agent dwa``, given
    ``dwa_config``), through the real nodes (:mod:`drl_nav.ros.ros_eval`; no bags then); ``bag_episodes``
    records bags of the first that many episodes of each agent and world only (None: all of them);
    ``global_path`` steers every agent to a global route's waypoint on each world's map instead of to the goal
    (:mod:`drl_nav.env.global_path`; in-process only); ``recovery`` turns a stuck learned agent towards the goal
    (:mod:`drl_nav.env.recovery`; in-process only).

    Writes ``metrics.json`` ({agent: {world: {...}}}), ``metrics.csv``, ``episodes.csv``,
    ``trajectories.json``, ``run.json`` (the settings), the figures and ``report.md`` into ``out``,
    and prints the main table when ``print_table``.  ``out`` must be writable (checked before any episode
    runs); an earlier evaluation's files there, bags included, are removed first (:mod:`.outputs.out_dir`),
    so that ``out`` holds this run's results only.
    """
    protocol = protocol or ProtocolConfig()
    _check_arguments(seed, episodes, noise_std, dropout, bag_episodes)
    if ros and global_path is not None:
        raise ConfigError("global_path: evaluate --ros plays through the nodes; run test.launch global_path:=true "
                          "for the nodes' own planner, or leave out --ros")
    if ros and recovery is not None:
        raise ConfigError("recovery: evaluate --ros plays through the nodes; run test.launch recovery:=true, or "
                          "leave out --ros")
    if ros and record_bags:
        raise ConfigError("record_bags: evaluate --ros plays every episode through the nodes, which write no bags "
                          "here; record them with test.launch record:=true, or leave out --ros")
    specs = list(models) + ([DWA_SPEC] if baseline and DWA_SPEC not in models else [])
    if not specs:
        raise ConfigError("nothing to evaluate: give at least one model (or 'dwa')")
    agents = load_agents(specs, dwa_config=dwa_config)
    refuse_unrouted(agents, global_path)
    if any(a.kind != DWA_SPEC for a in agents):
        pin_eval_numerics(torch_threads)
    loaded = _load_worlds(split_worlds(worlds))
    removed = prepare_out(out)
    if removed and progress:
        print("evaluate: replaced the earlier evaluation in %s (%d files removed)" % (out, len(removed)),
              file=sys.stderr, flush=True)

    jobs = resolve_jobs(jobs)
    player = EpisodePlayer(agents, max_steps, loaded, env_overrides=guided(global_path), recovery=recovery)
    bag_dir = out if record_bags else None
    plans = {name: episode_plan(world, episodes, seed, noise_std, dropout, protocol) for name, world in loaded.items()}
    # Every (world, agent) plan; over ROS they all run in the session below instead.
    groups = [(name, index) for name in loaded for index in range(len(agents))]
    in_process = [] if ros else groups
    report = PlanProgress(groups, agents, progress)
    played = dict(zip(in_process, play_plans([(index, loaded[name].path, plans[name]) for name, index in in_process],
                                             player, specs, jobs, dwa_config, torch_threads, bag_dir,
                                             bag_episodes=bag_episodes, on_plan_done=report.plan_done)))
    records: List[EpisodeRecord] = []
    session = None
    if ros:
        from ..ros.ros_eval import RosEvaluation  # the only path of evaluate that needs rospy

        session = RosEvaluation().__enter__()
    try:
        for position, (name, index) in enumerate(groups):
            if (name, index) in played:
                done = played[(name, index)]
            else:
                done = session.run(player.envs(loaded[name].path), agents[index], plans[name])
                report.plan_done(position, done)
            records += done
    finally:
        if session is not None:
            session.__exit__(None, None, None)
    metrics = collect_metrics(records)
    write_json(os.path.join(out, "metrics.json"), metrics)
    write_metrics_csv(os.path.join(out, "metrics.csv"), metrics)
    write_episodes_csv(os.path.join(out, "episodes.csv"), records)
    write_trajectories(os.path.join(out, "trajectories.json"), records)
    write_json(os.path.join(out, "run.json"), _run_description(agents, loaded, specs, episodes, seed, noise_std,
                                                               dropout, record_bags, max_steps, protocol,
                                                               dwa_config, global_path, recovery))
    if figures:
        env = player.envs(next(iter(loaded.values())).path).get(0.0, 0.0)
        make_figures(out, records, agents, loaded, goal_tolerance=env.config.goal_tolerance,
                     robot_radius=env.sim_config.robot.radius)
    if noise_sweep_episodes > 0:
        target = next((w for w in loaded.values() if not is_fixed_world(w)), next(iter(loaded.values())))
        results = sweep_agents(agents, target, noise_sweep_episodes, seed, max_steps=max_steps, progress=progress,
                               jobs=jobs, models=specs, dwa_config=dwa_config, torch_threads=torch_threads)
        write_noise_outputs(out, agents, target, noise_sweep_episodes, seed, results)
    write_report(out)
    if print_table:
        print(format_main_table(metrics, {a.name: a.label for a in agents}))
    return metrics


def _load_worlds(names: Sequence[str]) -> Dict[str, World]:
    loaded: Dict[str, World] = {}
    for name in names:
        world = World.load(name)
        if world.name in loaded and loaded[world.name].path != world.path:
            raise ConfigError("two worlds are named '%s' (%s, %s)" % (world.name, loaded[world.name].path, world.path))
        loaded[world.name] = world
    if not loaded:
        raise ConfigError("no worlds given")
    return loaded


def _check_arguments(seed: int, episodes: Optional[int], noise_std: Optional[float], dropout: Optional[float],
                     bag_episodes: Optional[int]) -> None:
    """:class:`ConfigError` for a value no episode could run with (before any model or world is loaded)."""
    def is_int(value: Any) -> bool:
        return isinstance(value, numbers.Integral) and not isinstance(value, bool)

    if not is_int(seed) or seed < 0:
        raise ConfigError("seed: expected an integer >= 0 (numpy seeds are non-negative), got %r" % (seed,))
    if episodes is not None and (not is_int(episodes) or episodes < 1):
        raise ConfigError("episodes: expected an integer >= 1, got %r" % (episodes,))
    if bag_episodes is not None and (not is_int(bag_episodes) or bag_episodes < 0):
        raise ConfigError("bag_episodes: expected an integer >= 0 or None (all), got %r" % (bag_episodes,))
    if noise_std is not None and not (math.isfinite(noise_std) and noise_std >= 0.0):
        raise ConfigError("noise_std: expected a finite number >= 0 (m), got %r" % (noise_std,))
    if dropout is not None and not 0.0 <= dropout <= 1.0:
        raise ConfigError("dropout: expected a probability in [0, 1], got %r" % (dropout,))


class PlanProgress:
    """One stderr line per (world, agent) plan as soon as it is played: how many plans are done, the agent,
    the world, its successes, and the wall time since the evaluation started (silent unless ``enabled``)."""

    def __init__(self, groups: Sequence[Tuple[str, int]], agents: Sequence[EvaluatedAgent], enabled: bool) -> None:
        self.groups, self.agents, self.enabled = list(groups), list(agents), enabled
        self.done = 0
        self.start = time.monotonic()

    def plan_done(self, position: int, records: Sequence[EpisodeRecord]) -> None:
        self.done += 1
        if self.enabled:
            name, index = self.groups[position]
            print("evaluate: [%d/%d] %s in %s: %d/%d reached the goal (%.0f s)"
                  % (self.done, len(self.groups), self.agents[index].label, name, sum(r.success for r in records),
                     len(records), time.monotonic() - self.start), file=sys.stderr, flush=True)


def _run_description(agents: Sequence[EvaluatedAgent], worlds: Dict[str, World], models: Sequence[str],
                     episodes: Optional[int], seed: int, noise_std: Optional[float], dropout: Optional[float],
                     record_bags: bool, max_steps: Optional[int], protocol: ProtocolConfig,
                     dwa_config: Optional[DWAConfig], global_path: Optional[GlobalPathConfig] = None,
                     recovery: Optional[RecoveryConfig] = None) -> dict:
    return {
        "models": list(models), "agents": [a.describe() for a in agents],
        "worlds": [{"name": w.name, "path": w.path, "fixed": is_fixed_world(w)} for w in worlds.values()],
        "episodes": episodes, "seed": seed, "noise_std": noise_std, "dropout": dropout, "record_bags": record_bags,
        "max_steps": max_steps, "protocol": dataclasses.asdict(protocol),
        "dwa": config_to_dict(dwa_config or DWAConfig()),
        "global_path": None if global_path is None else config_to_dict(global_path),
        "recovery": None if recovery is None else config_to_dict(recovery),
        "numerics": numerics_description(),
    }
