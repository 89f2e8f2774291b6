"""The learning core that every trainer drives, step by step: the in-process loop and the ROS node alike.

It owns what a training run is apart from where its transitions come from:

  - setup: the learner, its replay buffer, one seeded generator each for exploration and replay sampling, the
    training-only reward (:meth:`drl_nav.agents.config.TrainerConfig.training_reward`);
  - the exploration schedule (:meth:`LearningCore.explore`: uniform random actions for ``start_steps``, then the
    policy plus decaying Gaussian noise);
  - the updates (:meth:`LearningCore.add_transition` stores a transition and runs the due updates);
  - the log row of an epoch (columns :data:`drl_nav.agents.runlog.LOG_COLUMNS`, plus ``success_<family>`` when
    the evaluation episodes name their world family);
  - best.pt selection (:mod:`drl_nav.agents.run_selection`) and the checkpoints: ``last.pt`` holds the learner,
    the replay buffer, both generators, the counters and the rows, so that :meth:`LearningCore.resume` continues
    exactly (what a resume may change: :mod:`drl_nav.agents.resume_check`).

A driver calls :meth:`begin_epoch`, then for each env step :meth:`explore` and :meth:`add_transition` (and
:meth:`end_training_episode` when an episode ends), then :meth:`end_epoch_training`, plays the evaluation and
selection episodes and hands them to :meth:`record_evaluation`.  An evaluation may be played later, by another
process, on the snapshot that :meth:`end_epoch_training` returns (see :mod:`drl_nav.agents.async_eval`).
"""
from __future__ import annotations

import copy
import hashlib
import os
import time
import warnings
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple

import numpy as np

from drl_nav.agents.checkpoint import (
    FORMAT,
    CheckpointError,
    arrays_to_tensors,
    load_checkpoint,
    remove_orphaned_temporaries,
    save_atomic,
    tensors_to_arrays,
)
from drl_nav.agents.config import AgentConfig, TrainerConfig
from drl_nav.agents.cpu import available_cores
from drl_nav.agents.policy import HistoryPolicy
from drl_nav.agents.replay import SequenceReplayBuffer
from drl_nav.agents.resume_check import resume_differences
from drl_nav.agents.rollout import EvalResult, evaluate
from drl_nav.agents.run_selection import selection_score
from drl_nav.agents.runlog import rates, read_config_yaml, write_config_yaml, write_log_csv
from drl_nav.agents.td3 import TD3, Batch, TrainStats
from drl_nav.checkpoint_paths import resolve_checkpoint
from drl_nav.config import config_to_dict
from drl_nav.package_files import shipped_dir


class TrainingWarning(UserWarning):
    """A run that will run but cannot learn what its user expects (e.g. shorter than its random start)."""


@dataclass
class EpochSnapshot:
    """An epoch whose training is done and whose evaluation is due: its row so far and the learner's state."""

    epoch: int
    row: Dict[str, Any]
    """The row's training columns; :meth:`LearningCore.record_evaluation` adds the evaluation's."""
    learner_state: Dict[str, Any] = field(repr=False)
    """A copy of :meth:`TD3.state_dict` at the end of the epoch (best.pt is written from it)."""


class LearningCore:
    """One training run's learner, replay, exploration, counters, rows and checkpoints; see the module docstring.

    ``n_sectors``, ``sector_range_scale``, ``omega_max`` and ``path_available`` describe the env for the
    training-only reward terms.
    """

    def __init__(self, agent_config: AgentConfig, trainer_config: TrainerConfig, run_dir: str,
                 state_dim: int = 24, action_dim: int = 2, extra_config: Optional[Mapping[str, Any]] = None,
                 n_sectors: Optional[int] = None, sector_range_scale: float = 10.0, omega_max: float = 1.0,
                 path_available: bool = False,
                 read_stored_config: Optional[Callable[[Mapping[str, Any]], Mapping[str, Any]]] = None) -> None:
        self.agent_config, self.config = agent_config, trainer_config
        self.read_stored_config = read_stored_config
        """Reads the run config of a checkpoint being resumed through today's typed configs, so that a field
        added since (at its default) is not a difference; None compares the stored tree as it is."""
        self.run_dir = run_dir
        self.checkpoint_dir = os.path.join(run_dir, "checkpoints")
        self.training_reward = trainer_config.training_reward(
            agent_config.gamma, state_dim - 4 if n_sectors is None else n_sectors, sector_range_scale,
            path_available=path_available, omega_max=omega_max)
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
        self.epoch_updates: List[TrainStats] = []
        """Statistics of every update of the current (or last) epoch (for diagnostics and determinism tests)."""
        self.pending: Optional[EpochSnapshot] = None
        """An epoch whose evaluation has not been recorded yet (stored in last.pt and evaluated on resume)."""
        self.full_config = {"agent": config_to_dict(agent_config), "trainer": config_to_dict(trainer_config)}
        self.full_config.update(extra_config or {})
        self._losses: Dict[str, List[float]] = {"critic": [], "actor": [], "q": []}
        self._train_outcomes: List[str] = []
        self._epoch_start = self._train_end = time.perf_counter()
        self._uncounted_since: Optional[float] = None  # end of an epoch whose evaluation overlaps the next one
        self._epoch_env_steps = 0
        self._noise_free = False

    # -------------------------------------------------------------------------------------------------- setup
    def prepare(self, resume: bool) -> None:
        """Remove what a kill left half-written, restore ``last.pt`` when resuming (if there is one) or else take
        the ``init_from`` networks, warn about a run too short to learn, and write ``config.yaml``."""
        remove_orphaned_temporaries(self.checkpoint_dir, ("last.pt", "best.pt"))
        remove_orphaned_temporaries(self.run_dir, ("log.csv", "config.yaml"))
        last = os.path.join(self.checkpoint_dir, "last.pt")
        if resume and os.path.exists(last):
            self.resume(last)
            if self.epoch >= self.config.epochs:
                return  # finished: nothing trains, so config.yaml keeps the commits that trained the run
        elif self.config.init_from:
            self.full_config["init_checkpoint"] = self.warm_start()
        if "commit" in self.full_config:
            self.full_config["commits"] = self._commit_history()
        warn_if_no_updates(self.agent_config, self.config)
        warn_if_oversubscribed(self.config)
        write_config_yaml(self.full_config, os.path.join(self.run_dir, "config.yaml"))

    def _commit_history(self) -> List[Dict[str, Any]]:
        """Which commit trained which epochs: ``[{from_epoch, commit}, ...]``, the stored run's list plus this
        process's commit from its first epoch on when it differs from the last one (``from_epoch`` is null for
        the commit of a run begun before the list was kept)."""
        commit = self.full_config["commit"]
        history: List[Dict[str, Any]] = []
        if self.epoch > 0:
            stored = read_config_yaml(os.path.join(self.run_dir, "config.yaml"))
            history = list(stored.get("commits") or [])
            if not history and stored.get("commit"):
                history = [{"from_epoch": None, "commit": stored["commit"]}]
        if not history or history[-1].get("commit") != commit:
            history.append({"from_epoch": self.epoch + 1, "commit": commit})
        return history

    def warm_start(self) -> Dict[str, str]:
        """Start the learner's networks from ``TrainerConfig.init_from``; return which checkpoint that was (its
        path, relative for a shipped model, and its SHA-256) for config.yaml."""
        path = resolve_checkpoint(self.config.init_from.replace("{agent}", self.agent_config.agent),
                                  "trainer.init_from")
        self.learner.warm_start(path)
        with open(path, "rb") as handle:
            digest = hashlib.sha256(handle.read()).hexdigest()
        models = os.path.abspath(shipped_dir("models"))
        shown = os.path.abspath(path)
        if shown.startswith(models + os.sep):
            shown = os.path.join("models", os.path.relpath(shown, models))
        return {"path": shown, "sha256": digest}

    @property
    def done(self) -> bool:
        """True once ``epochs`` epochs are trained and their evaluations recorded."""
        return self.epoch >= self.config.epochs and self.pending is None

    @property
    def recent_success(self) -> float:
        """Success rate of the last 20 training episodes (nan before the first)."""
        if not self.recent_outcomes:
            return float("nan")
        return sum(o == "goal" for o in self.recent_outcomes) / len(self.recent_outcomes)

    def epoch_seed(self, epoch: int) -> int:
        """Seed of the training env's reset at the start of ``epoch`` (derived from the run seed)."""
        return int(np.random.SeedSequence([self.config.seed, epoch]).generate_state(1)[0])

    # ------------------------------------------------------------------------------------------ the env steps
    def begin_epoch(self) -> None:
        """Start the statistics of a new epoch."""
        self._losses = {"critic": [], "actor": [], "q": []}
        self._train_outcomes = []
        self.epoch_updates = []
        self._epoch_env_steps = 0
        self._epoch_start = time.perf_counter()
        self._draw_episode_noise()  # every epoch starts a training episode
        if self._uncounted_since is not None:  # waiting for an overlapped evaluation, checkpoints: the run's time
            self.wall_time += self._epoch_start - self._uncounted_since
            self._uncounted_since = None

    def explore(self, obs: np.ndarray) -> np.ndarray:
        """The action to take in ``obs`` while training: uniform random for ``start_steps``, then the policy
        plus Gaussian noise of std :meth:`AgentConfig.exploration_std`, clipped to [-1, 1]."""
        a = self.agent_config
        if self.env_steps < a.start_steps:
            self.policy.observe(obs)
            return self.explore_rng.uniform(-1.0, 1.0, self.learner.action_dim).astype(np.float32)
        if self._noise_free:
            return np.clip(self.policy.act(obs), -1.0, 1.0).astype(np.float32)
        noise = self.explore_rng.normal(0.0, a.exploration_std(self.env_steps), self.learner.action_dim)
        return np.clip(self.policy.act(obs) + noise, -1.0, 1.0).astype(np.float32)

    def _draw_episode_noise(self) -> None:
        """Whether the training episode now starting is played without noise (``noise_free_episodes``); no draw
        when the share is 0, so that runs without it keep their exploration stream."""
        share = self.config.noise_free_episodes
        self._noise_free = bool(share > 0.0 and self.explore_rng.random() < share)

    def add_transition(self, obs: np.ndarray, action: np.ndarray, reward: float, next_obs: np.ndarray,
                       terminated: bool, truncated: bool) -> None:
        """Store one (training-reward) transition and run the updates that are due after it."""
        self.replay.add(obs, action, reward, next_obs, terminated, truncated)
        self.env_steps += 1
        self._epoch_env_steps += 1
        a = self.agent_config
        if self.env_steps >= a.start_steps and self.env_steps % a.train_every == 0:
            for _ in range(a.updates_per_train):
                self._update()

    def end_training_episode(self, outcome: str) -> None:
        """A training episode ended with ``outcome`` ('goal', 'collision' or 'timeout')."""
        self._train_outcomes.append(outcome)
        self.recent_outcomes.append(outcome)
        self._draw_episode_noise()

    def _update(self) -> None:
        sample = self.replay.sample(self.agent_config.batch_size, self.learner.history_length, self.replay_rng)
        stats = self.learner.train(Batch.from_replay(sample))
        self.epoch_updates.append(stats)
        self._losses["critic"].append(stats.critic_loss)
        self._losses["q"].append(stats.mean_q)
        if not np.isnan(stats.actor_loss):
            self._losses["actor"].append(stats.actor_loss)

    # ------------------------------------------------------------------------------------------------- epochs
    def end_epoch_training(self) -> EpochSnapshot:
        """The epoch's env steps are done: count the epoch and return its snapshot for the evaluation."""
        self._train_end = time.perf_counter()
        train_time = max(self._train_end - self._epoch_start, 1e-9)
        self.wall_time += train_time
        self._uncounted_since = self._train_end
        self.epoch += 1
        row = {"epoch": self.epoch, "env_steps": self.env_steps, "updates": self.learner.total_it,
               "train_episodes": len(self._train_outcomes),
               "train_success_rate": rates(self._train_outcomes)["success_rate"],
               "mean_q": _mean(self._losses["q"]), "critic_loss": _mean(self._losses["critic"]),
               "actor_loss": _mean(self._losses["actor"]), "env_steps_per_s": self._epoch_env_steps / train_time,
               "updates_per_s": len(self._losses["critic"]) / train_time, "wall_time_s": self.wall_time}
        return EpochSnapshot(self.epoch, row, copy.deepcopy(self.learner.state_dict()))

    def record_evaluation(self, snapshot: EpochSnapshot, evaluation: EvalResult,
                          selection: Optional[EvalResult] = None, overlapped: bool = False) -> Dict[str, Any]:
        """Complete ``snapshot``'s row with its evaluation (R_epoch's episodes) and selection episodes, write
        best.pt if it is the best epoch so far, then ``log.csv``; return the row.

        ``overlapped``: the evaluation ran beside the training (another process), so its time is not the run's;
        otherwise the time since :meth:`end_epoch_training` is added to the run's wall time.
        """
        row = dict(snapshot.row)
        if not overlapped:
            self.wall_time += time.perf_counter() - self._train_end
            self._uncounted_since = None
            row["wall_time_s"] = self.wall_time
        row.update({"R_epoch": evaluation.mean_return, **evaluation.rates(),
                    "eval_episode_length": evaluation.mean_length,
                    "select_success_rate": selection.rates()["success_rate"] if selection else float("nan"),
                    "select_return": selection.mean_return if selection else float("nan")})
        pooled = EvalResult()
        for result in (evaluation, selection):
            if result is not None:
                for episode in zip(result.returns, result.outcomes, result.lengths, result.families):
                    pooled.add(*episode)
        row.update({"success_%s" % family: rate for family, rate in pooled.success_by_family().items()})
        self.rows.append(row)
        # "Best" is the most successful evaluation (the selection episodes', else R_epoch's), the mean return
        # breaking ties: under the paper's reward a collision-free drive until the timeout can out-score the goal.
        score = selection_score(row)
        if score > self.best_return:
            self.best_return = score
            self._save_learner(os.path.join(self.checkpoint_dir, "best.pt"), snapshot.learner_state, {
                "epoch": snapshot.epoch, "R_epoch": row["R_epoch"], "success_rate": row["success_rate"],
                "select_success_rate": row.get("select_success_rate", float("nan"))})
        if self.pending is snapshot:
            self.pending = None
        write_log_csv(self.rows, os.path.join(self.run_dir, "log.csv"))
        return row

    # ---------------------------------------------------------------------------------------------- checkpoints
    def save_last(self, pending: Optional[EpochSnapshot] = None) -> None:
        """Write ``last.pt``: the learner, replay, generators, counters and rows (and ``pending``, an epoch
        whose evaluation is still running: a resume plays it again)."""
        self.pending = pending
        state = {
            "epoch": self.epoch, "env_steps": self.env_steps, "best_return": self.best_return,
            "best_by": self.best_by,
            "wall_time": self.wall_time, "rows": self.rows, "recent_outcomes": list(self.recent_outcomes),
            "explore_rng": self.explore_rng.bit_generator.state, "replay_rng": self.replay_rng.bit_generator.state,
            "config": config_to_dict(self.config), "run_config": self._run_config(),
        }
        if pending is not None:
            state["pending_row"] = pending.row
        replay = arrays_to_tensors(self.replay.state_dict()) if self.config.save_replay else None
        self.learner.save(os.path.join(self.checkpoint_dir, "last.pt"), {"trainer": state, "replay": replay})

    def _run_config(self) -> Dict[str, Any]:
        """The sections of config.yaml beside ``agent`` and ``trainer`` (env, world, warm start...)."""
        return {key: value for key, value in self.full_config.items() if key not in ("agent", "trainer")}

    def _save_learner(self, path: str, learner_state: Dict[str, Any], extra: Dict[str, Any]) -> None:
        """What :meth:`TD3.save` writes, for a learner state taken earlier (the snapshot of an epoch)."""
        learner = self.learner
        save_atomic({"format": FORMAT, "agent": learner.agent, "config": config_to_dict(learner.config),
                     "state_dim": learner.state_dim, "action_dim": learner.action_dim,
                     "learner": learner_state, "extra": extra}, path)

    def resume(self, path: str) -> None:
        """Continue from ``last.pt`` at ``path``; a changed hyperparameter raises :class:`CheckpointError`."""
        payload = load_checkpoint(path)
        extra = self.learner.restore(payload, path)
        state, replay = extra.get("trainer"), extra.get("replay")
        if state is None or replay is None:
            raise CheckpointError("checkpoint %s: no trainer and replay state to resume from (saved with "
                                  "save_replay=False, or by an older online trainer?)" % path)
        stored = state.get("run_config")  # absent from checkpoints of older versions: not compared
        wrong = resume_differences(self.agent_config, self.config, self._run_config(), payload.get("config", {}),
                                   state["config"], stored, self.read_stored_config)
        threads = state["config"].get("torch_threads", self.config.torch_threads)
        if threads != self.config.torch_threads:
            warnings.warn("resuming %s with trainer.torch_threads = %d where it trained with %d: torch splits its sums "
                          "over the threads, so the run goes on, but no longer bit for bit as an uninterrupted one"
                          % (path, self.config.torch_threads, threads), TrainingWarning, stacklevel=3)
        if wrong:
            more = " and %d more" % (len(wrong) - 6) if len(wrong) > 6 else ""
            raise CheckpointError("checkpoint %s: config differs from the run being resumed: %s%s"
                                  % (path, "; ".join(wrong[:6]), more))
        if int(state["epoch"]) > self.config.epochs:
            raise CheckpointError("checkpoint %s: the run has trained %d epochs, more than epochs = %d, so there is "
                                  "nothing to resume; leave --epochs out or pass at least %d (its best.pt and "
                                  "log.csv are the %d-epoch run's)"
                                  % (path, int(state["epoch"]), self.config.epochs, int(state["epoch"]),
                                     int(state["epoch"])))
        self.replay.load_state_dict(tensors_to_arrays(replay))
        self.explore_rng.bit_generator.state = state["explore_rng"]
        self.replay_rng.bit_generator.state = state["replay_rng"]
        self.epoch, self.env_steps = int(state["epoch"]), int(state["env_steps"])
        self.best_return, self.wall_time = float(state["best_return"]), float(state["wall_time"])
        if state.get("best_by", "eval") != self.best_by:  # scored on other episodes: not comparable
            self.best_return = -float("inf")
        if stored is not None and stored.get("init_checkpoint") is not None:  # what the run started from
            self.full_config["init_checkpoint"] = stored["init_checkpoint"]
        self.rows = [dict(r) for r in state["rows"]]
        self.recent_outcomes.extend(state["recent_outcomes"])
        if state.get("pending_row") is not None:  # its evaluation did not finish: play it again
            self.pending = EpochSnapshot(self.epoch, dict(state["pending_row"]),
                                         copy.deepcopy(self.learner.state_dict()))
        write_log_csv(self.rows, os.path.join(self.run_dir, "log.csv"))


def play_evaluation(policy: HistoryPolicy, env: Any, config: TrainerConfig) -> Tuple[EvalResult,
                                                                                     Optional[EvalResult]]:
    """An epoch's noise-free episodes in ``env``: R_epoch's ``eval_episodes`` and the ``select_episodes`` that
    choose best.pt (None when there are none), each on its own fixed seeds."""
    evaluation = evaluate(policy, env, config.eval_episodes, config.eval_seed)
    selection = None
    if config.select_episodes > 0:
        selection = evaluate(policy, env, config.select_episodes, config.select_seed)
    return evaluation, selection


def warn_if_no_updates(agent_config: AgentConfig, trainer_config: TrainerConfig) -> None:
    """Warn when the whole run stays within ``start_steps``: no update runs, the checkpoints hold a random policy."""
    total = trainer_config.epochs * trainer_config.steps_per_epoch
    if total <= agent_config.start_steps:
        warnings.warn("the run has %d env steps (%d epochs x %d), not more than agent.start_steps = %d random "
                      "steps: no gradient update will run and the checkpoints hold %s; train longer or lower "
                      "start_steps" % (total, trainer_config.epochs, trainer_config.steps_per_epoch,
                                       agent_config.start_steps,
                                       "the init_from policy" if trainer_config.init_from else "an untrained policy"),
                      TrainingWarning, stacklevel=4)


def warn_if_oversubscribed(trainer_config: TrainerConfig) -> None:
    """Warn when ``torch_threads`` is more than the process's cores: the threads then wait for each other and
    every update runs slower (several times, measured on 2 cores with 64 threads)."""
    cores = available_cores()
    if trainer_config.torch_threads > cores:
        warnings.warn("trainer.torch_threads = %d is more than the %d CPU cores this process may use: the threads "
                      "contend and training runs slower; set at most %d (1 is fastest for these small networks)"
                      % (trainer_config.torch_threads, cores, cores), TrainingWarning, stacklevel=4)


def _mean(values: List[float]) -> float:
    return float(np.mean(values)) if values else float("nan")
