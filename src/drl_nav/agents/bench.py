"""Speed of the learners: gradient updates per second and per-action inference latency.

All measured learners train on random windows from one filled replay buffer.  They run interleaved in short
chunks (round robin), so a machine shared with other jobs slows them alike.  ``updates_per_s`` is the median
wall-clock chunk rate, ``updates_per_s_best`` the fastest chunk, and ``updates_per_s_cpu`` the median rate per
second of this thread's CPU time, which other jobs on the machine disturb much less (with one torch thread all
the work is on this thread).  The straightforward GRU-TD3 of :mod:`drl_nav.agents.naive` is measured side by
side; ``speedup_vs_naive`` compares CPU-time rates.
"""
from __future__ import annotations

import os
import tempfile
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import torch

from drl_nav.agents.config import AGENT_NAMES, AgentConfig, TrainerConfig
from drl_nav.agents.cpu import cpu_settings
from drl_nav.agents.naive import LeanMLPTD3, NaiveGRUTD3
from drl_nav.agents.policy import HistoryPolicy
from drl_nav.agents.replay import SequenceReplayBuffer
from drl_nav.agents.td3 import TD3, Batch
from drl_nav.package_files import shipped_dir

NAIVE_NAMES = {"td3": "sfujim_td3", "gru_td3": "naive_gru_td3", "gru_attention_td3": "naive_gru_attention_td3"}
"""The straightforward baseline each agent is compared with (sfujim/TD3 itself for the MLP agent)."""


def fill_random_replay(capacity: int, state_dim: int, action_dim: int, rng: np.random.Generator,
                       episode_length: int = 60) -> SequenceReplayBuffer:
    """A full buffer of random transitions in episodes of ``episode_length`` steps."""
    replay = SequenceReplayBuffer(capacity, state_dim, action_dim)
    for i in range(capacity):
        end = (i + 1) % episode_length == 0
        replay.add(rng.random(state_dim, dtype=np.float32), rng.uniform(-1, 1, action_dim), rng.normal(),
                   rng.random(state_dim, dtype=np.float32), end and rng.random() < 0.5, end)
    return replay


def _interleaved_rates(steps: Dict[str, Callable[[], Any]], seconds: float, chunk_s: float) -> Dict[str, Any]:
    rates: Dict[str, List[float]] = {name: [] for name in steps}
    cpu_rates: Dict[str, List[float]] = {name: [] for name in steps}
    chunk_updates = {name: 1 for name in steps}
    for name, step in steps.items():  # warm up and size the chunks
        start = time.perf_counter()
        for _ in range(5):
            step()
        chunk_updates[name] = max(2, int(chunk_s / max(1e-6, (time.perf_counter() - start) / 5)))
    deadline = time.perf_counter() + seconds * len(steps)
    while time.perf_counter() < deadline or min(len(r) for r in rates.values()) < 3:
        for name, step in steps.items():
            start, cpu_start = time.perf_counter(), time.thread_time()
            for _ in range(chunk_updates[name]):
                step()
            rates[name].append(chunk_updates[name] / (time.perf_counter() - start))
            cpu_rates[name].append(chunk_updates[name] / max(1e-9, time.thread_time() - cpu_start))
    return rates, cpu_rates


def infer_ms(learner: TD3, state_dim: int, calls: int = 300) -> float:
    """Median time of one ``HistoryPolicy.act`` (history full, one thread), in ms."""
    policy = HistoryPolicy(learner)
    rng = np.random.default_rng(0)
    states = rng.random((calls + 20, state_dim), dtype=np.float32)
    times = []
    for i, state in enumerate(states):
        start = time.perf_counter()
        policy.act(state)
        if i >= 20:
            times.append(time.perf_counter() - start)
    return float(np.median(times) * 1e3)


def _measure(learners: Dict[str, Any], batch_size: int, history_length: int, seconds: float, threads: int,
             seed: int) -> Dict[str, Dict[str, float]]:
    with cpu_settings(threads, TrainerConfig.flush_denormal):  # as in training
        rng = np.random.default_rng(seed)
        replay = fill_random_replay(5000, 24, 2, rng)

        def stepper(learner: Any) -> Callable[[], Any]:
            length = learner.history_length if isinstance(learner, TD3) else (
                1 if isinstance(learner, LeanMLPTD3) else history_length)
            return lambda: learner.train(Batch.from_replay(replay.sample(batch_size, length, rng)))

        steps = {n: stepper(lr) for n, lr in learners.items()}
        rates, cpu_rates = _interleaved_rates(steps, seconds, chunk_s=min(0.25, seconds / 3))
        torch.set_num_threads(1)  # inference latency is specified on one thread
        results: Dict[str, Dict[str, float]] = {}
        for name, learner in learners.items():
            entry = {"updates_per_s": float(np.median(rates[name])), "updates_per_s_best": max(rates[name]),
                     "updates_per_s_cpu": float(np.median(cpu_rates[name])),
                     "batch_size": batch_size, "history_length": history_length, "threads": threads}
            if isinstance(learner, TD3):
                entry["infer_ms"] = infer_ms(learner, 24)
            results[name] = entry
        return results


def _naive(agent: str, batch_size: int, history_length: int, seed: int) -> Any:
    config = AgentConfig(agent=agent, history_length=history_length, batch_size=batch_size,
                         share_critic_encoder=False, share_actor_encoder=False)
    if agent == "td3":
        return LeanMLPTD3(config, 24, 2, seed)
    return NaiveGRUTD3(config, 24, 2, seed, attention=agent == "gru_attention_td3")


def bench_train(agents: Sequence[str] = AGENT_NAMES, batch_size: Optional[int] = None,
                history_length: Optional[int] = None, seconds: float = 3.0, threads: int = 1,
                naive: bool = True, seed: int = 0, **overrides: Any) -> Dict[str, Dict[str, float]]:
    """Measure ``updates_per_s`` and ``infer_ms`` per agent (defaults of :class:`AgentConfig` unless given;
    ``overrides`` are further AgentConfig fields, e.g. ``share_actor_encoder=False``).

    With ``naive`` each agent's straightforward baseline (:data:`NAIVE_NAMES`) runs alongside, and the agent's
    entry gains ``speedup_vs_naive`` (ratio of median CPU-time rates).  ``seconds`` is the measuring time per
    learner; the state has 24 values and the action 2.
    """
    defaults = AgentConfig()
    batch_size = batch_size or defaults.batch_size
    history_length = history_length or defaults.history_length
    learners: Dict[str, Any] = {}
    for name in agents:
        config = AgentConfig(agent=name, history_length=history_length, batch_size=batch_size, **overrides)
        learners[name] = TD3(config, 24, 2, seed)
        if naive and name in NAIVE_NAMES:
            learners[NAIVE_NAMES[name]] = _naive(name, batch_size, history_length, seed)
    results = _measure(learners, batch_size, history_length, seconds, threads, seed)
    for name, naive_name in NAIVE_NAMES.items():
        if name in results and naive_name in results:
            results[name]["speedup_vs_naive"] = (results[name]["updates_per_s_cpu"]
                                                 / results[naive_name]["updates_per_s_cpu"])
    return results


def naive_gru_baseline(batch_size: Optional[int] = None, history_length: Optional[int] = None,
                       seconds: float = 3.0, threads: int = 1, attention: bool = False,
                       seed: int = 0) -> Dict[str, float]:
    """``updates_per_s`` of the straightforward GRU-TD3 (or GRU-Attention TD3) alone; see :mod:`.naive`."""
    defaults = AgentConfig()
    batch_size = batch_size or defaults.batch_size
    history_length = history_length or defaults.history_length
    agent = "gru_attention_td3" if attention else "gru_td3"
    learner = _naive(agent, batch_size, history_length, seed)
    return _measure({NAIVE_NAMES[agent]: learner}, batch_size, history_length, seconds, threads, seed)[
        NAIVE_NAMES[agent]]


def format_results(results: Dict[str, Dict[str, float]]) -> str:
    """A small text table of :func:`bench_train`'s results."""
    lines = ["%-26s %10s %10s %10s %9s %9s" % ("learner", "updates/s", "best", "cpu-time", "infer_ms",
                                                "speed-up")]
    for name, r in results.items():
        lines.append("%-26s %10.1f %10.1f %10.1f %9s %9s" % (
            name, r["updates_per_s"], r["updates_per_s_best"], r["updates_per_s_cpu"],
            "%.3f" % r["infer_ms"] if "infer_ms" in r else "-",
            "%.2fx" % r["speedup_vs_naive"] if "speedup_vs_naive" in r else "-"))
    walls = {name: r for name, r in results.items() if "wall_s_per_100k_steps" in r}
    if walls:
        lines += ["", "%-26s %14s %14s %9s %14s %14s %9s" % ("training run", "s/100k recipe", "s/100k fast",
                                                            "speed-up", "cpu s recipe", "cpu s fast", "speed-up")]
        for name, r in walls.items():
            lines.append("%-26s %14.0f %14.0f %8.2fx %14.0f %14.0f %8.2fx" % (
                name, r["wall_s_per_100k_steps"], r["wall_s_per_100k_steps_fast"], r["wall_speedup_fast"],
                r["cpu_s_per_100k_steps"], r["cpu_s_per_100k_steps_fast"], r["cpu_speedup_fast"]))
    return "\n".join(lines)


FAST_RECIPE = os.path.join(shipped_dir("config"), "fast.yaml")
"""The fast training setting (agent and trainer overrides of the recipe), docs/performance.md."""


def fast_overrides(path: str = FAST_RECIPE) -> Dict[str, Dict[str, Any]]:
    """The ``agent`` and ``trainer`` sections of the fast recipe."""
    from drl_nav.training import load_recipe

    recipe = load_recipe(path)
    return {"agent": dict(recipe.get("agent") or {}), "trainer": dict(recipe.get("trainer") or {})}


def training_wall_s(agent: str, overrides: Dict[str, Dict[str, Any]], epochs: int = 3, steps_per_epoch: int = 1000,
                    start_steps: int = 200, world: str = "train", seed: int = 0) -> Tuple[float, float]:
    """(wall s, CPU s of this process) of a real ``epochs`` x ``steps_per_epoch`` training run (evaluation
    included), updates from env step ``start_steps`` on; the epoch's evaluation and selection episodes are the
    recipe's, scaled to the shorter epoch (10 and 50 per 5000 steps), so evaluation weighs what it weighs in a
    real run.  The CPU time leaves out an evaluation worker process: on an otherwise idle machine with a core
    for each, it is the run's wall time, and other jobs on the machine disturb it much less."""
    from drl_nav.agents.trainer import Trainer
    from drl_nav.config import build_config
    from drl_nav.env import NavEnv

    recipe = TrainerConfig()
    scale = steps_per_epoch / recipe.steps_per_epoch
    agent_config = build_config(AgentConfig, dict(overrides.get("agent", {}), agent=agent, start_steps=start_steps),
                                source="agent")
    trainer_values = dict(overrides.get("trainer", {}), epochs=epochs, steps_per_epoch=steps_per_epoch, seed=seed,
                          eval_episodes=max(1, round(recipe.eval_episodes * scale)),
                          select_episodes=max(1, round(recipe.select_episodes * scale)), progress=False)
    trainer_config = build_config(TrainerConfig, trainer_values, source="trainer")
    with tempfile.TemporaryDirectory(prefix="drl_nav-bench-") as run_dir:
        trainer = Trainer(agent_config, trainer_config, lambda: NavEnv.from_world(world, seed=seed), run_dir)
        start, cpu_start = time.perf_counter(), time.process_time()
        trainer.run()
        return time.perf_counter() - start, time.process_time() - cpu_start


def bench_training_wall(agents: Sequence[str] = AGENT_NAMES, epochs: int = 3, steps_per_epoch: int = 1000,
                        fast_recipe: str = FAST_RECIPE) -> Dict[str, Dict[str, float]]:
    """Per agent: ``wall_s_per_100k_steps`` of the recipe's setting and ``wall_s_per_100k_steps_fast`` of the fast
    one, measured one after the other in this call (see :func:`training_wall_s`), and their ratio; the same for
    the training process's CPU time (``cpu_s_per_100k_steps``...)."""
    fast = fast_overrides(fast_recipe)
    per_100k = 1e5 / (epochs * steps_per_epoch)
    results: Dict[str, Dict[str, float]] = {}
    for agent in agents:
        today, today_cpu = (x * per_100k for x in training_wall_s(agent, {}, epochs, steps_per_epoch))
        quick, quick_cpu = (x * per_100k for x in training_wall_s(agent, fast, epochs, steps_per_epoch))
        results[agent] = {"wall_s_per_100k_steps": today, "wall_s_per_100k_steps_fast": quick,
                          "wall_speedup_fast": today / quick, "cpu_s_per_100k_steps": today_cpu,
                          "cpu_s_per_100k_steps_fast": quick_cpu, "cpu_speedup_fast": today_cpu / quick_cpu,
                          "wall_bench_steps": epochs * steps_per_epoch}
    return results
