"""Play test episodes on several CPU cores: the same records as one process, in the same order.

Every test episode is independent: ``NavEnv.reset(seed)`` draws its start, goal, boxes and noise stream,
and each policy forgets the last episode on ``reset``.  So the episodes of an (agent, world) plan can be
cut into chunks and played by worker processes in any order; the records are put back in plan order,
and are identical to a one-process run (tested).

Workers are started with ``spawn`` (a forked child of a process that has used torch's thread pool can
hang), load the agents themselves from the model arguments, and keep their worlds' envs between chunks.
"""
from __future__ import annotations

import math
import multiprocessing
import os
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from ...baselines.dwa import DWAConfig
from ...env.recovery import RecoveryConfig
from ...sim.world import World
from ..outputs.bags import bag_path, remove_active_bags
from .policies import DWA_SPEC, EvaluatedAgent, load_agents, pin_eval_numerics
from .protocol import EpisodeSpec
from .records import EpisodeRecord
from .runner import WorldEnvs, run_episode


@dataclass(frozen=True)
class EpisodeTask:
    """A chunk of one world's plan for one agent."""

    agent: int
    """Index of the agent in the list of model arguments."""
    world: str
    """Path of the world YAML."""
    episodes: Tuple[EpisodeSpec, ...]
    bag_dir: Optional[str] = None
    """Write each episode's rosbag under this OUT directory (see :func:`drl_nav.eval.outputs.bags.bag_path`)."""


class EpisodePlayer:
    """Plays :class:`EpisodeTask` chunks with loaded agents; keeps one :class:`WorldEnvs` per world."""

    def __init__(self, agents: Sequence[EvaluatedAgent], max_steps: Optional[int] = None,
                 worlds: Optional[Dict[str, World]] = None, env_overrides: Optional[Dict[str, Any]] = None,
                 recovery: Optional[RecoveryConfig] = None) -> None:
        self.agents = list(agents)
        self.max_steps = max_steps
        self.env_overrides = dict(env_overrides or {})
        """NavEnv overrides of every env (see :class:`WorldEnvs`), in this process and the workers."""
        self.recovery = recovery
        """The stuck-robot recovery of every learned agent's episodes (:mod:`drl_nav.env.recovery`); None: none."""
        self._worlds = {w.path: w for w in (worlds or {}).values()}
        self._envs: Dict[str, WorldEnvs] = {}

    def envs(self, world_path: str) -> WorldEnvs:
        if world_path not in self._envs:
            world = self._worlds.get(world_path) or World.load(world_path)
            self._envs[world_path] = WorldEnvs(world, max_steps=self.max_steps, overrides=self.env_overrides)
        return self._envs[world_path]

    def play(self, task: EpisodeTask) -> List[EpisodeRecord]:
        envs = self.envs(task.world)
        agent = self.agents[task.agent]
        recovery = None if agent.kind == DWA_SPEC else self.recovery
        return [run_episode(envs, agent.policy, spec, None if task.bag_dir is None else
                            bag_path(task.bag_dir, agent.name, envs.world.name, spec.index), recovery)
                for spec in task.episodes]


_WORKER: Optional[EpisodePlayer] = None


def _start_worker(models: Sequence[str], dwa_config: Optional[DWAConfig], max_steps: Optional[int],
                  torch_threads: Optional[int], env_overrides: Optional[Dict[str, Any]] = None,
                  recovery: Optional[RecoveryConfig] = None) -> None:
    global _WORKER
    agents = load_agents(models, dwa_config=dwa_config)
    if any(a.kind != DWA_SPEC for a in agents):
        pin_eval_numerics(torch_threads)
    _WORKER = EpisodePlayer(agents, max_steps, env_overrides=env_overrides, recovery=recovery)


def _play_in_worker(numbered: Tuple[int, EpisodeTask]) -> Tuple[int, List[EpisodeRecord]]:
    assert _WORKER is not None, "worker not started"
    return numbered[0], _WORKER.play(numbered[1])


def resolve_jobs(jobs: Optional[int]) -> int:
    """``jobs`` worker processes; 0 or None: one per CPU core."""
    if jobs is None or jobs <= 0:
        return max(1, os.cpu_count() or 1)
    return int(jobs)


def split_plan(agent: int, world: str, plan: Sequence[EpisodeSpec], jobs: int,
               bag_dir: Optional[str] = None) -> List[EpisodeTask]:
    """Cut one plan into about two chunks per worker (one chunk when ``jobs`` is 1)."""
    size = len(plan) if jobs <= 1 else max(1, math.ceil(len(plan) / (2 * jobs)))
    return [EpisodeTask(agent, world, tuple(plan[i:i + size]), bag_dir) for i in range(0, len(plan), size)]


TaskDone = Callable[[int, List[EpisodeRecord]], None]
"""Called with a task's (or plan's) index and its records as soon as it has been played."""
PlanDone = TaskDone


def play_tasks(tasks: Sequence[EpisodeTask], player: EpisodePlayer, models: Sequence[str], jobs: int = 1,
               dwa_config: Optional[DWAConfig] = None, torch_threads: Optional[int] = 1,
               on_task_done: Optional[TaskDone] = None) -> List[List[EpisodeRecord]]:
    """The records of every task, in task order: in this process (``jobs`` 1, with ``player``'s agents) or
    on ``jobs`` worker processes, each of which loads ``models`` (the same arguments ``player``'s agents
    were loaded from, so names match).  ``on_task_done`` hears of each task as it finishes (in any order)."""
    results: List[Any] = [None] * len(tasks)
    if jobs <= 1 or len(tasks) <= 1:
        for index, task in enumerate(tasks):
            results[index] = player.play(task)
            if on_task_done is not None:
                on_task_done(index, results[index])
        return results
    context = multiprocessing.get_context("spawn")
    with context.Pool(min(jobs, len(tasks)), initializer=_start_worker,
                      initargs=(list(models), dwa_config, player.max_steps, torch_threads,
                                player.env_overrides, player.recovery)) as pool:
        for index, records in pool.imap_unordered(_play_in_worker, list(enumerate(tasks))):
            results[index] = records
            if on_task_done is not None:
                on_task_done(index, records)
    return results


def play_plans(plans: Sequence[Tuple[int, str, Sequence[EpisodeSpec]]], player: EpisodePlayer,
               models: Sequence[str], jobs: int = 1, dwa_config: Optional[DWAConfig] = None,
               torch_threads: Optional[int] = 1, bag_dir: Optional[str] = None,
               bag_episodes: Optional[int] = None,
               on_plan_done: Optional[PlanDone] = None) -> List[List[EpisodeRecord]]:
    """The records of each (agent index, world path, plan), in plan order: every plan is cut into chunks
    (:func:`split_plan`) and all chunks are played together (:func:`play_tasks`).  With ``bag_dir``, the first
    ``bag_episodes`` episodes of each plan (None: all) record a bag.  ``on_plan_done`` hears of each plan, with
    its records in plan order, as soon as its last chunk is played (for progress lines)."""
    tasks: List[EpisodeTask] = []
    spans = []
    for agent, world, plan in plans:
        bagged = len(plan) if bag_dir is None or bag_episodes is None else min(len(plan), bag_episodes)
        chunks = (split_plan(agent, world, plan[:bagged], jobs, bag_dir) if bagged else []) + (
            split_plan(agent, world, plan[bagged:], jobs, None) if bagged < len(plan) else [])
        spans.append(range(len(tasks), len(tasks) + len(chunks)))
        tasks += chunks
    task_done = None
    if on_plan_done is not None:
        plan_of = {task: plan for plan, span in enumerate(spans) for task in span}
        left = [len(span) for span in spans]
        chunks_played: Dict[int, List[EpisodeRecord]] = {}
        for plan, span in enumerate(spans):
            if not span:
                on_plan_done(plan, [])

        def task_done(index: int, records: List[EpisodeRecord]) -> None:
            plan = plan_of[index]
            chunks_played[index] = records
            left[plan] -= 1
            if left[plan] == 0:
                on_plan_done(plan, [r for i in spans[plan] for r in chunks_played.pop(i)])
    try:
        played = play_tasks(tasks, player, models, jobs, dwa_config, torch_threads, task_done)
    except BaseException:
        if bag_dir is not None:
            remove_active_bags(bag_dir)  # a worker stopped mid-episode (Ctrl-C, then the pool's SIGTERM)
        raise
    return [[record for i in span for record in played[i]] for span in spans]

