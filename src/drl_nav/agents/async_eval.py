"""An epoch's evaluation in a worker process, on a snapshot of the learner, while the next epoch trains.

The worker is forked once per run, so it inherits ``make_env`` (any callable, no pickling) and the CPU
settings; it builds its own evaluation env and learner and plays :func:`~drl_nav.agents.learning_core.
play_evaluation` on every snapshot it is sent, in order.  Because every evaluation episode resets on its own
fixed seed and the policy is deterministic, it plays exactly the episodes that the training process would.
"""
from __future__ import annotations

import multiprocessing
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Any, Callable, Dict, Optional, Tuple

import torch

from drl_nav.agents.config import AgentConfig, TrainerConfig
from drl_nav.agents.learning_core import EpochSnapshot, play_evaluation
from drl_nav.agents.policy import HistoryPolicy
from drl_nav.agents.rollout import EvalResult
from drl_nav.agents.td3 import TD3

_worker: Dict[str, Any] = {}
"""The worker process's env, learner and schedule (set by :func:`_start_worker`)."""


def _start_worker(make_env: Callable[[], Any], agent_config: AgentConfig, trainer_config: TrainerConfig,
                  state_dim: int, action_dim: int) -> None:
    torch.set_num_threads(trainer_config.torch_threads)
    if trainer_config.flush_denormal:
        torch.set_flush_denormal(True)
    learner = TD3(agent_config, state_dim, action_dim, seed=trainer_config.seed)
    _worker.update(env=make_env(), learner=learner, policy=HistoryPolicy(learner), config=trainer_config)


def _evaluate_networks(networks: Dict[str, Any]) -> Tuple[EvalResult, Optional[EvalResult]]:
    learner = _worker["learner"]
    learner.actor.load_state_dict(networks["actor"])
    learner.critic.load_state_dict(networks["critic"])  # the actor reads the critic's history encoder
    return play_evaluation(_worker["policy"], _worker["env"], _worker["config"])


class EvaluationWorker:
    """One worker process; :meth:`submit` a snapshot, then :meth:`result` waits for its episodes."""

    def __init__(self, make_env: Callable[[], Any], agent_config: AgentConfig, trainer_config: TrainerConfig,
                 state_dim: int = 24, action_dim: int = 2) -> None:
        self._pool = ProcessPoolExecutor(
            max_workers=1, mp_context=multiprocessing.get_context("fork"), initializer=_start_worker,
            initargs=(make_env, agent_config, trainer_config, state_dim, action_dim))
        self._job: Optional[Tuple[EpochSnapshot, Future]] = None

    @property
    def busy(self) -> bool:
        """True while a submitted snapshot's result has not been collected."""
        return self._job is not None

    def submit(self, snapshot: EpochSnapshot) -> None:
        """Start ``snapshot``'s evaluation (one at a time: collect the previous :meth:`result` first)."""
        if self._job is not None:
            raise RuntimeError("EvaluationWorker: collect the previous result before submitting epoch %d"
                               % snapshot.epoch)
        networks = {name: {k: v.clone() for k, v in snapshot.learner_state[name].items()}
                    for name in ("actor", "critic")}
        self._job = (snapshot, self._pool.submit(_evaluate_networks, networks))

    def result(self) -> Tuple[EpochSnapshot, Tuple[EvalResult, Optional[EvalResult]]]:
        """Wait for the submitted evaluation; return its snapshot and (evaluation, selection)."""
        if self._job is None:
            raise RuntimeError("EvaluationWorker: nothing submitted")
        snapshot, future = self._job
        self._job = None
        return snapshot, future.result()

    def close(self) -> None:
        self._pool.shutdown(wait=True)
