"""In-process training loop: epochs of env steps with exploration, TD3 updates, then a noise-free evaluation.

The loop only moves the env; everything else is the :class:`~drl_nav.agents.learning_core.LearningCore` that the
ROS training node drives too.  Run directory ``DIR``:
  - ``DIR/config.yaml``: the full configuration (sections ``agent``, ``trainer`` and any extra ones; from
    ``python -m drl_nav train`` also ``commit``, the latest code's, and ``commits``, the one of each resumed
    piece with the epoch it began at; resuming a finished run leaves the file as it is);
  - ``DIR/log.csv``: one row per epoch (columns in :data:`drl_nav.agents.runlog.LOG_COLUMNS`);
  - ``DIR/checkpoints/last.pt``: learner, RNG states, counters and the replay buffer, every epoch;
  - ``DIR/checkpoints/best.pt``: the learner of the epoch with the highest success rate on the selection
    episodes (``TrainerConfig.select_episodes``), mean return breaking ties.

Resuming continues exactly where an uninterrupted run would be: checkpoints are taken at epoch ends, and every
epoch starts with a fresh episode from ``env.reset(seed=<seed of that epoch>)`` (an episode still running when an
epoch ends is stored as truncated, i.e. it bootstraps like a timeout), so no env state needs saving.

With ``TrainerConfig.async_evaluation`` the evaluation and selection episodes of epoch k run in a worker process
on a snapshot of the epoch's learner while epoch k + 1 trains (:mod:`drl_nav.agents.async_eval`); the files at
the end are the same, only ``log.csv`` and best.pt lag one epoch behind during the run.
"""
from __future__ import annotations

import errno
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Optional

from drl_nav.agents.config import AgentConfig, TrainerConfig
from drl_nav.agents.cpu import cpu_settings
from drl_nav.agents.learning_core import LearningCore, TrainingWarning, play_evaluation, warn_if_no_updates  # noqa: F401  (re-exported)
from drl_nav.agents.replay import SequenceReplayBuffer
from drl_nav.agents.resume_check import RESUMABLE_CHANGES  # noqa: F401  (re-exported)
from drl_nav.agents.run_selection import best_row, has_selection, selection_score  # noqa: F401  (re-exported)
from drl_nav.agents.runlog import ProgressBar
from drl_nav.agents.td3 import TD3
from drl_nav.config import UserError
from drl_nav.env.curriculum import STAGE_COLUMN, next_stage
from drl_nav.env.shaping import ProgressShaping

STORAGE_ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EROFS)
"""Errors of the disk, not of the run: a full disk, a quota, a file system mounted read-only."""


class RunStorageError(UserError, OSError):
    """The run directory cannot take the run's files any more (see :data:`STORAGE_ERRNOS`)."""


@dataclass
class TrainResult:
    """What :func:`train` leaves behind in memory (the files are in ``run_dir``)."""

    learner: TD3
    replay: SequenceReplayBuffer
    rows: List[Dict[str, Any]]
    run_dir: str


class Trainer:
    """One training run; see the module docstring.  ``make_env()`` is called twice: training and evaluation
    (with ``async_evaluation`` the evaluation env is built in the worker process)."""

    def __init__(self, agent_config: AgentConfig, trainer_config: TrainerConfig, make_env: Callable[[], Any],
                 run_dir: str, state_dim: int = 24, action_dim: int = 2,
                 extra_config: Optional[Mapping[str, Any]] = None,
                 read_stored_config: Optional[Callable[[Mapping[str, Any]], Mapping[str, Any]]] = None) -> None:
        self.agent_config, self.config = agent_config, trainer_config
        self.run_dir = run_dir
        self.make_env = make_env
        self.env = make_env()
        mix = getattr(self.env, "mix", None)
        self.curriculum = getattr(mix, "curriculum", None)
        """The world mix's curriculum (:mod:`drl_nav.env.curriculum`), or None."""
        self._mix_env = self.env  # the curriculum's stage is set on the world mix, below any reward wrapper
        env_config = getattr(self.env, "config", None)
        self.core = LearningCore(agent_config, trainer_config, run_dir, state_dim, action_dim, extra_config,
                                 n_sectors=getattr(env_config, "n_sectors", state_dim - 4),
                                 sector_range_scale=getattr(env_config, "sector_range_scale", 10.0),
                                 omega_max=getattr(env_config, "omega_max", 1.0),
                                 path_available=hasattr(self.env, "simulator"),
                                 read_stored_config=read_stored_config)
        # Training sees the shaped reward (if any); evaluation always the env's own, the paper's.
        self.training_reward = self.core.training_reward
        if not self.training_reward.is_paper_reward:
            self.env = ProgressShaping(self.env, self.training_reward)
        self.eval_env = None if trainer_config.async_evaluation else make_env()
        self.learner, self.policy, self.replay = self.core.learner, self.core.policy, self.core.replay

    @property
    def rows(self) -> List[Dict[str, Any]]:
        return self.core.rows

    @property
    def epoch(self) -> int:
        return self.core.epoch

    @property
    def epoch_updates(self) -> list:
        """Statistics of every update of the last epoch (for diagnostics and determinism tests)."""
        return self.core.epoch_updates

    # ------------------------------------------------------------------------------------------------- the loop
    def run(self, resume: bool = False) -> TrainResult:
        with cpu_settings(self.config.torch_threads, self.config.flush_denormal):
            try:
                return self._run(resume)
            except OSError as error:
                if error.errno not in STORAGE_ERRNOS:
                    raise
                raise RunStorageError("cannot write the run's files in %s (%s); every file is replaced atomically, "
                                      "so checkpoints/last.pt of the last epoch saved is intact: make room, then "
                                      "continue with --resume" % (self.run_dir, error)) from error

    def _run(self, resume: bool) -> TrainResult:
        core = self.core
        core.prepare(resume)
        self._curriculum_step()
        bar = ProgressBar(self.config.epochs * self.config.steps_per_epoch, enabled=self.config.progress)
        worker = None
        try:
            if self.config.async_evaluation:
                from drl_nav.agents.async_eval import EvaluationWorker

                worker = EvaluationWorker(self.make_env, self.agent_config, self.config, self.learner.state_dim,
                                          self.learner.action_dim)
                if core.pending is not None:  # a resumed run whose last evaluation did not finish
                    worker.submit(core.pending)
            elif core.pending is not None:
                self._evaluate(core.pending, bar)
            while core.epoch < self.config.epochs:
                self._train_epoch(bar)
                snapshot = core.end_epoch_training()
                self._curriculum_step(snapshot.row)
                if worker is None:
                    self._evaluate(snapshot, bar)
                    continue
                if worker.busy:
                    self._record(worker, bar)
                core.save_last(pending=snapshot)
                worker.submit(snapshot)
            if worker is not None and worker.busy:
                self._record(worker, bar)
                core.save_last()
        finally:
            if worker is not None:
                worker.close()
            bar.close()
        return TrainResult(self.learner, self.replay, self.rows, self.run_dir)

    def _train_epoch(self, bar: ProgressBar) -> None:
        core, k = self.core, self.config.steps_per_epoch
        core.begin_epoch()
        last_r = self.rows[-1]["R_epoch"] if self.rows else float("nan")
        obs, _ = self.env.reset(seed=core.epoch_seed(core.epoch))
        self.policy.reset()
        for step in range(k):
            action = core.explore(obs)
            next_obs, reward, terminated, truncated, info = self.env.step(action)
            epoch_end = step == k - 1
            core.add_transition(obs, action, reward, next_obs, terminated, truncated or epoch_end)
            if terminated or truncated:
                core.end_training_episode(info.get("outcome", "timeout" if truncated else "collision"))
                if not epoch_end:
                    obs, _ = self.env.reset()
                    self.policy.reset()
            else:
                obs = next_obs
            bar.update(core.epoch + 1, self.config.epochs, core.env_steps, core.recent_success, last_r)

    def _curriculum_step(self, finished_row: Optional[Dict[str, Any]] = None) -> None:
        """Record the stage ``finished_row``'s epoch trained in, and set the stage of the next epoch from every
        epoch's stage and training success so far (the rows of last.pt, for a resumed run)."""
        if self.curriculum is None:
            return
        if finished_row is not None:
            finished_row[STAGE_COLUMN] = self._mix_env.stage
        rows = list(self.core.rows)
        if self.core.pending is not None and self.core.pending.row is not finished_row:
            rows.append(self.core.pending.row)
        if finished_row is not None:
            rows.append(finished_row)
        history = [(row[STAGE_COLUMN], row.get("train_success_rate")) for row in rows if STAGE_COLUMN in row]
        self._mix_env.set_stage(next_stage(history, self.curriculum))

    def _evaluate(self, snapshot, bar: ProgressBar) -> None:
        """Play the epoch's evaluation here, on the learner as it stands (the snapshot's weights)."""
        if self.eval_env is None:
            self.eval_env = self.make_env()
        evaluation, selection = play_evaluation(self.policy, self.eval_env, self.config)
        row = self.core.record_evaluation(snapshot, evaluation, selection)
        self.core.save_last()
        self._show(row, bar)

    def _record(self, worker, bar: ProgressBar) -> None:
        snapshot, (evaluation, selection) = worker.result()
        self._show(self.core.record_evaluation(snapshot, evaluation, selection, overlapped=True), bar)

    def _show(self, row: Mapping[str, Any], bar: ProgressBar) -> None:
        bar.update(int(row["epoch"]), self.config.epochs, int(row["env_steps"]), self.core.recent_success,
                   row["R_epoch"], force=True)


def train(agent_config: AgentConfig, trainer_config: TrainerConfig, make_env: Callable[[], Any], run_dir: str,
          resume: bool = False, state_dim: int = 24, action_dim: int = 2,
          extra_config: Optional[Mapping[str, Any]] = None,
          read_stored_config: Optional[Callable[[Mapping[str, Any]], Mapping[str, Any]]] = None) -> TrainResult:
    """Train in ``run_dir`` (see the module docstring); ``resume`` continues from ``checkpoints/last.pt``
    (``read_stored_config``: see :class:`LearningCore`)."""
    trainer = Trainer(agent_config, trainer_config, make_env, run_dir, state_dim, action_dim, extra_config,
                      read_stored_config)
    return trainer.run(resume=resume)
