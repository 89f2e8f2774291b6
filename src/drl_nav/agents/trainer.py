"""In-process training loop: epochs of env steps with exploration, TD3 updates, then a noise-free evaluation.

Run directory ``DIR``:
  - ``DIR/config.yaml``: the full configuration (sections ``agent``, ``trainer`` and any extra ones);
  - ``DIR/log.csv``: one row per epoch (columns in :data:`drl_nav.agents.runlog.LOG_COLUMNS`);
  - ``DIR/checkpoints/last.pt``: learner, RNG states, counters and the replay buffer, every epoch;
  - ``DIR/checkpoints/best.pt``: the learner of the epoch with the highest success rate on the selection
    episodes (``TrainerConfig.select_episodes``), mean return breaking ties.

Resuming continues exactly where an uninterrupted run would be: checkpoints are taken at epoch ends, and every
epoch starts with a fresh episode from ``env.reset(seed=<seed of that epoch>)`` (an episode still running when an
epoch ends is stored as truncated, i.e. it bootstraps like a timeout), so no env state needs saving.
"""
from __future__ import annotations

import math
import os
import time
import warnings
from collections import deque
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Optional

import numpy as np

from drl_nav.agents.checkpoint import (
    CheckpointError,
    arrays_to_tensors,
    load_checkpoint,
    remove_orphaned_temporaries,
    tensors_to_arrays,
)
from drl_nav.agents.config import AgentConfig, TrainerConfig
from drl_nav.agents.cpu import cpu_settings
from drl_nav.agents.policy import HistoryPolicy
from drl_nav.agents.replay import SequenceReplayBuffer
from drl_nav.agents.rollout import evaluate
from drl_nav.agents.runlog import ProgressBar, rates, write_config_yaml, write_log_csv
from drl_nav.agents.td3 import TD3, Batch, TrainStats
from drl_nav.config import config_to_dict
from drl_nav.env.shaping import ProgressShaping

RESUMABLE_CHANGES = ("epochs", "progress", "torch_threads", "select_episodes", "select_seed")
"""Trainer fields that may differ between a run and its resumption (none of them changes what is trained)."""


@dataclass
class TrainResult:
    """What :func:`train` leaves behind in memory (the files are in ``run_dir``)."""

    learner: TD3
    replay: SequenceReplayBuffer
    rows: List[Dict[str, Any]]
    run_dir: str


class Trainer:
    """One training run; see the module docstring.  ``make_env()`` is called twice: training and evaluation."""

    def __init__(self, agent_config: AgentConfig, trainer_config: TrainerConfig, make_env: Callable[[], Any],
                 run_dir: str, state_dim: int = 24, action_dim: int = 2,
                 extra_config: Optional[Mapping[str, Any]] = None) -> None:
        self.agent_config, self.config = agent_config, trainer_config
        self.run_dir = run_dir
        self.checkpoint_dir = os.path.join(run_dir, "checkpoints")
        # Training sees the shaped reward (if any); evaluation always the env's own, the paper's.
        self.env, self.eval_env = make_env(), make_env()
        env_config = getattr(self.env, "config", None)
        self.training_reward = trainer_config.training_reward(
            agent_config.gamma, getattr(env_config, "n_sectors", state_dim - 4),
            getattr(env_config, "sector_range_scale", 10.0), path_available=hasattr(self.env, "simulator"),
            omega_max=getattr(env_config, "omega_max", 1.0))
        if not self.training_reward.is_paper_reward:
            self.env = ProgressShaping(self.env, self.training_reward)
        self.learner = TD3(agent_config, state_dim, action_dim, seed=trainer_config.seed)
        self.policy = HistoryPolicy(self.learner)
        self.replay = SequenceReplayBuffer(agent_config.buffer_size, state_dim, action_dim)
        # One generator per component: exploration (noise and random actions) and replay sampling.
        explore_seed, replay_seed = np.random.SeedSequence(trainer_config.seed).spawn(2)
        self.explore_rng = np.random.Generator(np.random.PCG64(explore_seed))
        self.replay_rng = np.random.Generator(np.random.PCG64(replay_seed))
        self.epoch, self.env_steps, self.best_return, self.wall_time = 0, 0, -float("inf"), 0.0
        self.best_by = "select" if trainer_config.select_episodes > 0 else "eval"
        """Which episodes best_return was scored on; a resumed run scored on others starts its best afresh."""
        self.rows: List[Dict[str, Any]] = []
        self.recent_outcomes: deque = deque(maxlen=20)
        self._last_success = float("nan")
        self.epoch_updates: List[TrainStats] = []
        """Statistics of every update of the last epoch (for diagnostics and determinism tests)."""
        self.full_config = {"agent": config_to_dict(agent_config), "trainer": config_to_dict(trainer_config)}
        self.full_config.update(extra_config or {})

    # ------------------------------------------------------------------------------------------------- the loop
    def run(self, resume: bool = False) -> TrainResult:
        with cpu_settings(self.config.torch_threads, self.config.flush_denormal):
            return self._run(resume)

    def _run(self, resume: bool) -> TrainResult:
        last = os.path.join(self.checkpoint_dir, "last.pt")
        remove_orphaned_temporaries(self.checkpoint_dir, ("last.pt", "best.pt"))
        remove_orphaned_temporaries(self.run_dir, ("log.csv", "config.yaml"))
        warn_if_no_updates(self.agent_config, self.config)
        if resume and os.path.exists(last):
            self._restore(last)
        write_config_yaml(self.full_config, os.path.join(self.run_dir, "config.yaml"))
        bar = ProgressBar(self.config.epochs * self.config.steps_per_epoch, enabled=self.config.progress)
        try:
            while self.epoch < self.config.epochs:
                self._run_epoch(bar)
        finally:
            bar.close()
        return TrainResult(self.learner, self.replay, self.rows, self.run_dir)

    def _run_epoch(self, bar: ProgressBar) -> None:
        a, k = self.agent_config, self.config.steps_per_epoch
        start = time.perf_counter()
        losses: Dict[str, List[float]] = {"critic": [], "actor": [], "q": []}
        outcomes: List[str] = []
        self.epoch_updates = []
        last_r = self.rows[-1]["R_epoch"] if self.rows else float("nan")
        obs, _ = self.env.reset(seed=self.epoch_seed(self.epoch))
        self.policy.reset()
        for step in range(k):
            action = self._explore(obs)
            next_obs, reward, terminated, truncated, info = self.env.step(action)
            epoch_end = step == k - 1
            self.replay.add(obs, action, reward, next_obs, terminated, truncated or epoch_end)
            self.env_steps += 1
            if self.env_steps >= a.start_steps and self.env_steps % a.train_every == 0:
                for _ in range(a.updates_per_train):
                    self._update(losses)
            if terminated or truncated:
                outcomes.append(info.get("outcome", "timeout" if truncated else "collision"))
                self.recent_outcomes.append(outcomes[-1])
                if not epoch_end:
                    obs, _ = self.env.reset()
                    self.policy.reset()
            else:
                obs = next_obs
            success = (sum(o == "goal" for o in self.recent_outcomes) / len(self.recent_outcomes)
                       if self.recent_outcomes else float("nan"))
            bar.update(self.epoch + 1, self.config.epochs, self.env_steps, success, last_r)
        self._last_success = success
        train_time = time.perf_counter() - start
        result = evaluate(self.policy, self.eval_env, self.config.eval_episodes, self.config.eval_seed)
        select = None
        if self.config.select_episodes > 0:
            select = evaluate(self.policy, self.eval_env, self.config.select_episodes, self.config.select_seed)
        self.epoch += 1
        self.wall_time += time.perf_counter() - start
        row = {"epoch": self.epoch, "env_steps": self.env_steps, "updates": self.learner.total_it,
               "R_epoch": result.mean_return, **result.rates(), "eval_episode_length": result.mean_length,
               "select_success_rate": select.rates()["success_rate"] if select else float("nan"),
               "select_return": select.mean_return if select else float("nan"),
               "train_episodes": len(outcomes), "train_success_rate": rates(outcomes)["success_rate"],
               "mean_q": _mean(losses["q"]), "critic_loss": _mean(losses["critic"]),
               "actor_loss": _mean(losses["actor"]), "env_steps_per_s": k / train_time,
               "updates_per_s": len(losses["critic"]) / train_time, "wall_time_s": self.wall_time}
        self.rows.append(row)
        self._checkpoint(row)
        write_log_csv(self.rows, os.path.join(self.run_dir, "log.csv"))
        bar.update(self.epoch, self.config.epochs, self.env_steps, self._last_success, row["R_epoch"], force=True)

    def _explore(self, obs: np.ndarray) -> np.ndarray:
        """Uniform random actions for ``start_steps``, then the policy plus Gaussian noise, clipped to [-1, 1]."""
        a = self.agent_config
        if self.env_steps < a.start_steps:
            self.policy.observe(obs)
            return self.explore_rng.uniform(-1.0, 1.0, self.learner.action_dim).astype(np.float32)
        noise = self.explore_rng.normal(0.0, a.exploration_std(self.env_steps), self.learner.action_dim)
        return np.clip(self.policy.act(obs) + noise, -1.0, 1.0).astype(np.float32)

    def _update(self, losses: Dict[str, List[float]]) -> None:
        sample = self.replay.sample(self.agent_config.batch_size, self.learner.history_length, self.replay_rng)
        stats = self.learner.train(Batch.from_replay(sample))
        self.epoch_updates.append(stats)
        losses["critic"].append(stats.critic_loss)
        losses["q"].append(stats.mean_q)
        if not np.isnan(stats.actor_loss):
            losses["actor"].append(stats.actor_loss)

    def epoch_seed(self, epoch: int) -> int:
        """Seed of the training env's reset at the start of ``epoch`` (derived from the run seed)."""
        return int(np.random.SeedSequence([self.config.seed, epoch]).generate_state(1)[0])

    # ---------------------------------------------------------------------------------------------- checkpoints
    def _checkpoint(self, row: Dict[str, Any]) -> None:
        state = {
            "epoch": self.epoch, "env_steps": self.env_steps, "best_return": self.best_return,
            "best_by": self.best_by,
            "wall_time": self.wall_time, "rows": self.rows, "recent_outcomes": list(self.recent_outcomes),
            "explore_rng": self.explore_rng.bit_generator.state, "replay_rng": self.replay_rng.bit_generator.state,
            "config": config_to_dict(self.config),
        }
        replay = arrays_to_tensors(self.replay.state_dict()) if self.config.save_replay else None
        # "Best" is the most successful evaluation (the selection episodes', else R_epoch's), the mean return
        # breaking ties: under the paper's reward a collision-free drive until the timeout can out-score the goal.
        score = selection_score(row)
        if score > self.best_return:
            self.best_return = state["best_return"] = score
            self.learner.save(os.path.join(self.checkpoint_dir, "best.pt"), {
                "epoch": self.epoch, "R_epoch": row["R_epoch"], "success_rate": row["success_rate"],
                "select_success_rate": row.get("select_success_rate", float("nan"))})
        self.learner.save(os.path.join(self.checkpoint_dir, "last.pt"), {"trainer": state, "replay": replay})

    def _restore(self, path: str) -> None:
        payload = load_checkpoint(path)
        extra = self.learner.restore(payload, path)
        state, replay = extra.get("trainer"), extra.get("replay")
        if state is None or replay is None:
            raise CheckpointError("checkpoint %s: no trainer and replay state to resume from (saved with "
                                  "save_replay=False?)" % path)
        # Resuming exactly needs the same hyperparameters; only the number of epochs and display may change.
        wrong = _differences("agent", config_to_dict(self.agent_config), payload.get("config", {}), (),
                             config_to_dict(AgentConfig(agent=self.agent_config.agent)))
        wrong += _differences("trainer", config_to_dict(self.config), state["config"], RESUMABLE_CHANGES,
                              config_to_dict(TrainerConfig()))
        if wrong:
            raise CheckpointError("checkpoint %s: config differs from the run being resumed: %s"
                                  % (path, "; ".join(wrong)))
        self.replay.load_state_dict(tensors_to_arrays(replay))
        self.explore_rng.bit_generator.state = state["explore_rng"]
        self.replay_rng.bit_generator.state = state["replay_rng"]
        self.epoch, self.env_steps = int(state["epoch"]), int(state["env_steps"])
        self.best_return, self.wall_time = float(state["best_return"]), float(state["wall_time"])
        if state.get("best_by", "eval") != self.best_by:  # scored on other episodes: not comparable
            self.best_return = -float("inf")
        self.rows = [dict(r) for r in state["rows"]]
        self.recent_outcomes.extend(state["recent_outcomes"])
        write_log_csv(self.rows, os.path.join(self.run_dir, "log.csv"))


def train(agent_config: AgentConfig, trainer_config: TrainerConfig, make_env: Callable[[], Any], run_dir: str,
          resume: bool = False, state_dim: int = 24, action_dim: int = 2,
          extra_config: Optional[Mapping[str, Any]] = None) -> TrainResult:
    """Train in ``run_dir`` (see the module docstring); ``resume`` continues from ``checkpoints/last.pt``."""
    trainer = Trainer(agent_config, trainer_config, make_env, run_dir, state_dim, action_dim, extra_config)
    return trainer.run(resume=resume)


class TrainingWarning(UserWarning):
    """A run that will run but cannot learn what its user expects (e.g. shorter than its random start)."""


def warn_if_no_updates(agent_config: AgentConfig, trainer_config: TrainerConfig) -> None:
    """Warn when the whole run stays within ``start_steps``: no update runs, the checkpoints hold a random policy."""
    total = trainer_config.epochs * trainer_config.steps_per_epoch
    if total <= agent_config.start_steps:
        warnings.warn("the run has %d env steps (%d epochs x %d), not more than agent.start_steps = %d random "
                      "steps: no gradient update will run and the checkpoints hold an untrained policy; train "
                      "longer or lower start_steps" % (total, trainer_config.epochs, trainer_config.steps_per_epoch,
                                                       agent_config.start_steps), TrainingWarning, stacklevel=3)


def selection_score(row: Mapping[str, Any]) -> float:
    """Order of epochs for best.pt: success rate first, then mean return (|return| < 1e6 for any episode); on the
    selection episodes when the row has them, else on R_epoch's."""
    if has_selection(row):
        return float(row["select_success_rate"]) * 1e7 + float(row["select_return"])
    return float(row["success_rate"]) * 1e7 + float(row["R_epoch"])


def has_selection(row: Mapping[str, Any]) -> bool:
    """True when ``row`` (numbers, or the strings of a read log.csv) was scored on selection episodes."""
    try:
        return not math.isnan(float(row.get("select_success_rate", "nan")))
    except (TypeError, ValueError):
        return False


def best_row(rows: List[Mapping[str, Any]]) -> Mapping[str, Any]:
    """The epoch whose checkpoint is best.pt: the best-scoring row among those scored like the last one (a run
    resumed with selection episodes, from epochs without, chose its best afresh)."""
    scored_alike = [r for r in rows if has_selection(r) == has_selection(rows[-1])]
    return max(scored_alike, key=selection_score)


def _mean(values: List[float]) -> float:
    return float(np.mean(values)) if values else float("nan")


def _differences(section: str, expected: Mapping[str, Any], found: Mapping[str, Any], allowed: tuple,
                 defaults: Mapping[str, Any] = None) -> list:
    """Fields that differ; a field missing from an older checkpoint matches if the run leaves it at its default."""
    defaults = defaults or {}
    return ["%s.%s expected %r found %r" % (section, key, value, found.get(key))
            for key, value in expected.items()
            if key not in allowed and found.get(key, defaults.get(key, object())) != value]
