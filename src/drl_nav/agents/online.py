"""Step-driven training, for an agent that does not own its env loop (the agent node over ROS).

The env (gazebo_env) decides when episodes start and end; each call hands over the state, the reward of the
transition that led to it, and the termination flags.  Everything else is the
:class:`~drl_nav.agents.learning_core.LearningCore` of the in-process trainer: exploration, updates, the log row,
best.pt selection and ``last.pt`` with the replay buffer and generators, so a run resumes (``resume=True``).

The epoch evaluation differs only in who picks the episodes: over ROS the env does, so once the run's env steps
reach ``epoch * steps_per_epoch`` (at the end of the episode then running, so an epoch that overshoots leaves
the next one fewer steps and the run's total stays on the in-process schedule) the next ``eval_episodes`` episodes run
without exploration noise (R_epoch), then the next ``select_episodes`` (the selection episodes that choose
best.pt, by the same rule as in-process).  They are the world's next episodes, not fixed seeds, so a resumed run
sees other episodes than an uninterrupted one would; the learner, replay and generators continue exactly.
"""
from __future__ import annotations

from typing import Any, Callable, Dict, List, Mapping, Optional

import numpy as np
import torch

from drl_nav.agents.config import AgentConfig, TrainerConfig
from drl_nav.agents.learning_core import EpochSnapshot, LearningCore
from drl_nav.agents.rollout import EvalResult
from drl_nav.config import ConfigError

TRAIN, EVALUATE, SELECT = "train", "evaluate", "select"
"""Phases of an online epoch: exploring and learning, R_epoch's episodes, the selection episodes."""


class OnlineTrainer:
    """Call :meth:`start` with an episode's first state, then :meth:`step` with every later one.

    Both return the action to send, or None when the episode has ended (no command is due).
    """

    def __init__(self, agent_config: AgentConfig, trainer_config: TrainerConfig, run_dir: str,
                 state_dim: int = 24, action_dim: int = 2, extra_config: Optional[Mapping[str, Any]] = None,
                 sector_range_scale: float = 10.0, omega_max: float = 1.0, resume: bool = False,
                 read_stored_config: Optional[Callable[[Mapping[str, Any]], Mapping[str, Any]]] = None):
        if trainer_config.stall_steps:
            raise ConfigError("trainer.stall_steps: ending stalled episodes needs in-process training "
                              "(python -m drl_nav train); over ROS the world ends episodes")
        if trainer_config.mover_penalty:
            raise ConfigError("trainer.mover_penalty: the mover term reads the movers from the simulator, which "
                              "needs in-process training (python -m drl_nav train)")
        torch.set_num_threads(trainer_config.torch_threads)
        self.agent_config, self.config, self.run_dir = agent_config, trainer_config, run_dir
        self.core = LearningCore(agent_config, trainer_config, run_dir, state_dim, action_dim, extra_config,
                                 sector_range_scale=sector_range_scale, omega_max=omega_max, path_available=False,
                                 read_stored_config=read_stored_config)
        self.training_reward = self.core.training_reward
        self.learner, self.policy, self.replay = self.core.learner, self.core.policy, self.core.replay
        self.core.prepare(resume)
        self._prev: Optional[tuple] = None  # (state, action, distance) awaiting its outcome
        self._episode_return, self._episode_length = 0.0, 0
        self._snapshot: Optional[EpochSnapshot] = self.core.pending  # an epoch awaiting its evaluation
        self._phase = TRAIN if self._snapshot is None else EVALUATE
        self._evaluation, self._selection = EvalResult(), EvalResult()
        self.core.begin_epoch()

    @property
    def done(self) -> bool:
        """True once ``epochs`` epochs (each with its evaluation) are complete."""
        return self.core.epoch >= self.config.epochs and self._snapshot is None

    @property
    def epoch(self) -> int:
        """Epochs completed, evaluation included (the number of rows)."""
        return len(self.core.rows)

    @property
    def rows(self) -> List[Dict[str, Any]]:
        return self.core.rows

    @property
    def env_steps(self) -> int:
        return self.core.env_steps

    def start(self, state: np.ndarray, distance: float) -> np.ndarray:
        """First state of an episode; returns its action."""
        self.policy.reset()
        self._episode_return, self._episode_length = 0.0, 0
        return self._act(state, distance)

    def step(self, state: np.ndarray, distance: float, reward: float, terminated: bool, truncated: bool,
             outcome: str) -> Optional[np.ndarray]:
        """A later state of the episode and the (paper) reward that led to it."""
        self._episode_return += reward
        self._episode_length += 1
        if self._prev is not None and self._phase == TRAIN:
            if self.config.flush_denormal:  # per thread, and ROS callbacks may come on any thread
                torch.set_flush_denormal(True)
            prev_state, prev_action, prev_distance = self._prev
            shaped = self.training_reward(reward, terminated, prev_distance, distance, state, prev_state)
            self.core.add_transition(prev_state, prev_action, shaped, state, terminated, truncated)
        if terminated or truncated:
            self._prev = None
            self._end_episode(outcome)
            return None
        return self._act(state, distance)

    # ----------------------------------------------------------------------------------------------- internals
    def _act(self, state: np.ndarray, distance: float) -> np.ndarray:
        if self._phase == TRAIN:
            action = self.core.explore(state)
        else:
            action = self.policy.act(state)
        action = np.asarray(action, dtype=np.float32)
        self._prev = (np.asarray(state, dtype=np.float32), action, float(distance))
        return action

    def _end_episode(self, outcome: str) -> None:
        if self._phase == TRAIN:
            self.core.end_training_episode(outcome)
            if self.core.env_steps >= (self.core.epoch + 1) * self.config.steps_per_epoch:
                self._snapshot = self.core.end_epoch_training()  # the next episodes run without noise
                self._phase = EVALUATE
            return
        played = self._evaluation if self._phase == EVALUATE else self._selection
        played.add(self._episode_return, outcome, self._episode_length)
        if self._phase == EVALUATE and len(played.returns) >= self.config.eval_episodes:
            self._phase = SELECT
        if self._phase == SELECT and len(self._selection.returns) >= self.config.select_episodes:
            self._finish_epoch()

    def _finish_epoch(self) -> None:
        selection = self._selection if self.config.select_episodes > 0 else None
        self.core.record_evaluation(self._snapshot, self._evaluation, selection)
        self.core.save_last()
        self._snapshot, self._phase = None, TRAIN
        self._evaluation, self._selection = EvalResult(), EvalResult()
        self.core.begin_epoch()
