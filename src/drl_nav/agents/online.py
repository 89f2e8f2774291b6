"""Step-driven training, for an agent that does not own its env loop (the agent node over ROS).

The env (gazebo_env) decides when episodes start and end; each call hands over the state,
the reward of the transition that led to it, and the termination flags.  The learner, the
replay buffer, the exploration and the checkpoints are the in-process trainer's own; only the
epoch evaluation differs: over ROS the env picks the episodes, so "evaluation" is the next
``eval_episodes`` episodes run without exploration noise.
"""
from __future__ import annotations

import os
import time
from typing import Any, Dict, List, Mapping, Optional

import numpy as np
import torch

from drl_nav.agents.config import AgentConfig, TrainerConfig
from drl_nav.agents.policy import HistoryPolicy
from drl_nav.agents.replay import SequenceReplayBuffer
from drl_nav.agents.runlog import rates, write_config_yaml, write_log_csv
from drl_nav.agents.td3 import TD3, Batch
from drl_nav.agents.trainer import selection_score
from drl_nav.config import config_to_dict


class OnlineTrainer:
    """Call :meth:`start` with an episode's first state, then :meth:`step` with every later one.

    Both return the action to send, or None when the episode has ended (no command is due).
    """

    def __init__(self, agent_config: AgentConfig, trainer_config: TrainerConfig, run_dir: str,
                 state_dim: int = 24, action_dim: int = 2, extra_config: Optional[Mapping[str, Any]] = None,
                 sector_range_scale: float = 10.0, omega_max: float = 1.0):
        torch.set_num_threads(trainer_config.torch_threads)
        self.agent_config, self.config, self.run_dir = agent_config, trainer_config, run_dir
        self.training_reward = trainer_config.training_reward(agent_config.gamma, state_dim - 4, sector_range_scale,
                                                              path_available=False, omega_max=omega_max)
        self.learner = TD3(agent_config, state_dim, action_dim, seed=trainer_config.seed)
        self.policy = HistoryPolicy(self.learner)
        self.replay = SequenceReplayBuffer(agent_config.buffer_size, state_dim, action_dim)
        explore_seed, replay_seed = np.random.SeedSequence(trainer_config.seed).spawn(2)
        self.explore_rng = np.random.Generator(np.random.PCG64(explore_seed))
        self.replay_rng = np.random.Generator(np.random.PCG64(replay_seed))
        self.env_steps = 0
        self.epoch = 0
        self.rows: List[Dict[str, Any]] = []
        self.best_return = -float("inf")
        self._prev: Optional[tuple] = None  # (state, action, distance) awaiting its outcome
        self._evaluating = False
        self._eval_returns: List[float] = []
        self._eval_outcomes: List[str] = []
        self._episode_return = 0.0
        self._train_outcomes: List[str] = []
        self._losses: Dict[str, List[float]] = {"critic": [], "actor": [], "q": []}
        self._epoch_start = time.perf_counter()
        self._started = time.perf_counter()
        os.makedirs(run_dir, exist_ok=True)
        full = {"agent": config_to_dict(agent_config), "trainer": config_to_dict(trainer_config)}
        full.update(extra_config or {})
        write_config_yaml(full, os.path.join(run_dir, "config.yaml"))

    @property
    def done(self) -> bool:
        """True once ``epochs`` epochs (each with its evaluation) are complete."""
        return self.epoch >= self.config.epochs

    def start(self, state: np.ndarray, distance: float) -> np.ndarray:
        """First state of an episode; returns its action."""
        self.policy.reset()
        self._episode_return = 0.0
        return self._act(state, distance)

    def step(self, state: np.ndarray, distance: float, reward: float, terminated: bool, truncated: bool,
             outcome: str) -> Optional[np.ndarray]:
        """A later state of the episode and the (paper) reward that led to it."""
        self._episode_return += reward
        if self._prev is not None and not self._evaluating:
            prev_state, prev_action, prev_distance = self._prev
            shaped = self.training_reward(reward, terminated, prev_distance, distance, state, prev_state)
            self.replay.add(prev_state, prev_action, shaped, state, terminated, truncated)
            self.env_steps += 1
            a = self.agent_config
            if self.env_steps >= a.start_steps and self.env_steps % a.train_every == 0:
                for _ in range(a.updates_per_train):
                    self._update()
        if terminated or truncated:
            self._prev = None
            self._end_episode(outcome)
            return None
        return self._act(state, distance)

    # ----------------------------------------------------------------------------------------------- internals
    def _act(self, state: np.ndarray, distance: float) -> np.ndarray:
        a = self.agent_config
        if self._evaluating:
            action = self.policy.act(state)
        elif self.env_steps < a.start_steps:
            self.policy.observe(state)
            action = self.explore_rng.uniform(-1.0, 1.0, self.learner.action_dim)
        else:
            noise = self.explore_rng.normal(0.0, a.exploration_std(self.env_steps), self.learner.action_dim)
            action = np.clip(self.policy.act(state) + noise, -1.0, 1.0)
        action = np.asarray(action, dtype=np.float32)
        self._prev = (np.asarray(state, dtype=np.float32), action, float(distance))
        return action

    def _update(self) -> None:
        if self.config.flush_denormal:  # per thread, and ROS callbacks may come on any thread
            torch.set_flush_denormal(True)
        sample = self.replay.sample(self.agent_config.batch_size, self.learner.history_length, self.replay_rng)
        stats = self.learner.train(Batch.from_replay(sample))
        self._losses["critic"].append(stats.critic_loss)
        self._losses["q"].append(stats.mean_q)
        if not np.isnan(stats.actor_loss):
            self._losses["actor"].append(stats.actor_loss)

    def _end_episode(self, outcome: str) -> None:
        if self._evaluating:
            self._eval_returns.append(self._episode_return)
            self._eval_outcomes.append(outcome)
            if len(self._eval_returns) >= self.config.eval_episodes:
                self._finish_epoch()
            return
        self._train_outcomes.append(outcome)
        if self.env_steps >= (self.epoch + 1) * self.config.steps_per_epoch:
            self._evaluating = True  # the next eval_episodes episodes run without noise

    def _finish_epoch(self) -> None:
        self.epoch += 1
        elapsed = time.perf_counter() - self._epoch_start
        mean = float(np.mean(self._eval_returns))
        row = {"epoch": self.epoch, "env_steps": self.env_steps, "updates": self.learner.total_it,
               "R_epoch": mean, **rates(self._eval_outcomes), "eval_episode_length": float("nan"),
               "train_episodes": len(self._train_outcomes),
               "train_success_rate": rates(self._train_outcomes)["success_rate"],
               "mean_q": _mean(self._losses["q"]), "critic_loss": _mean(self._losses["critic"]),
               "actor_loss": _mean(self._losses["actor"]), "env_steps_per_s": float("nan"),
               "updates_per_s": len(self._losses["critic"]) / max(elapsed, 1e-9),
               "wall_time_s": time.perf_counter() - self._started}
        self.rows.append(row)
        checkpoints = os.path.join(self.run_dir, "checkpoints")
        score = selection_score(row)
        if score > self.best_return:
            self.best_return = score
            self.learner.save(os.path.join(checkpoints, "best.pt"), {"epoch": self.epoch, "R_epoch": mean})
        self.learner.save(os.path.join(checkpoints, "last.pt"), {"epoch": self.epoch, "rows": self.rows})
        write_log_csv(self.rows, os.path.join(self.run_dir, "log.csv"))
        self._evaluating = False
        self._eval_returns, self._eval_outcomes, self._train_outcomes = [], [], []
        self._losses = {"critic": [], "actor": [], "q": []}
        self._epoch_start = time.perf_counter()


def _mean(values: List[float]) -> float:
    return float(np.mean(values)) if values else float("nan")
