"""Speed of the learners: gradient updates per second and per-action inference latency.

All measured learners train on random windows from one filled replay buffer.  They run interleaved in short
chunks (round robin), so a machine shared with other jobs slows them alike.  ``updates_per_s`` is the median
wall-clock chunk rate, ``updates_per_s_best`` the fastest chunk, and ``updates_per_s_cpu`` the median rate per
second of this thread's CPU time, which other jobs on the machine disturb much less (with one torch thread all
the work is on this thread).  The straightforward GRU-TD3 of :mod:`drl_nav.agents.naive` is measured side by
side; ``speedup_vs_naive`` compares CPU-time rates.
"""
from __future__ import annotations

import time
from typing import Any, Callable, Dict, List, Optional, Sequence

import numpy as np
import torch

from drl_nav.agents.config import AGENT_NAMES, AgentConfig, TrainerConfig
from drl_nav.agents.cpu import cpu_settings
from drl_nav.agents.naive import LeanMLPTD3, NaiveGRUTD3
from drl_nav.agents.policy import HistoryPolicy
from drl_nav.agents.replay import SequenceReplayBuffer
from drl_nav.agents.td3 import TD3, Batch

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
    return "\n".join(lines)
