"""TensorBoard event files beside a run's ``log.csv``: ``tensorboard --logdir runs/`` plots every run.

Each ``log.csv`` row becomes one scalar per numeric column at ``global_step = env_steps``, under a
tag grouped by what it measures (``eval/R_epoch``, ``eval/success_rate``, ``train/critic_loss``,
``train/mean_q``, ``select/select_success_rate``, ``speed/env_steps_per_s``...).  The files go to
``DIR/tensorboard/``.

The events always match ``log.csv``: the first write of a process rewrites every row after a
``purge_step`` of 0, so that TensorBoard hides every event written before: what an interrupted run
had written past the checkpoint it resumed from, and all of a run that ``--overwrite`` replaced
(whose epochs may fall at other steps).  TensorBoard reads a folder's event files in the order of their
names (time, host, pid, writer number); an older file that sorts after the new one (the same second, a
longer pid or writer number) would be read after the purge and shown, so it is deleted.

Without the ``tensorboard`` package nothing is written (one warning).  ``DRL_NAV_TENSORBOARD=0`` turns
the files off.
"""
from __future__ import annotations

import logging
import math
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence

TENSORBOARD_DIR = "tensorboard"
"""Subdirectory of the run directory that holds the event files."""
DISABLE_ENV = "DRL_NAV_TENSORBOARD"

_COLUMN_GROUPS = {
    "mean_q": "train", "critic_loss": "train", "actor_loss": "train", "updates": "train",
    "env_steps_per_s": "speed", "updates_per_s": "speed", "wall_time_s": "speed",
}
_PREFIX_GROUPS = (("select_", "select"), ("train_", "train"))
_NOT_SCALARS = ("epoch", "env_steps")

_log = logging.getLogger(__name__)


def scalar_tag(column: str) -> str:
    """The TensorBoard tag of a ``log.csv`` column: ``group/column``, the group from the column's name."""
    group = _COLUMN_GROUPS.get(column)
    for prefix, prefix_group in _PREFIX_GROUPS:
        if group is None and column.startswith(prefix):
            group = prefix_group
    return "%s/%s" % (group or "eval", column)


def row_scalars(row: Mapping[str, Any]) -> Dict[str, float]:
    """The finite numeric values of a row, by tag (nan and text are left out)."""
    scalars = {}
    for column, value in row.items():
        if column in _NOT_SCALARS:
            continue
        try:
            number = float(value)
        except (TypeError, ValueError):
            continue
        if math.isfinite(number):
            scalars[scalar_tag(column)] = number
    return scalars


def row_step(row: Mapping[str, Any]) -> int:
    """The row's x value: its ``env_steps`` (its ``epoch`` if it has none)."""
    return int(float(row.get("env_steps", row.get("epoch", 0))))


class TensorBoardLog:
    """Writes the rows of one run directory's log as they grow (see the module docstring)."""

    def __init__(self, run_dir: str) -> None:
        self.run_dir = run_dir
        self.directory = os.path.join(run_dir, TENSORBOARD_DIR)
        self._writer: Any = None
        self._written = 0  # rows of the log already in the event file

    def write(self, rows: Sequence[Mapping[str, Any]]) -> None:
        """Add the rows not written yet; if the log shrank (a resume), start over from its first row."""
        if self._writer is None or len(rows) < self._written:
            if not rows:
                return
            self._open(purge_step=0)  # every row follows: nothing written before may stay visible
        for row in rows[self._written:]:
            step = row_step(row)
            for tag, value in row_scalars(row).items():
                self._writer.add_scalar(tag, value, global_step=step)
        self._written = len(rows)
        self._writer.flush()

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def _open(self, purge_step: int) -> None:
        from torch.utils.tensorboard import SummaryWriter

        self.close()
        before = set(_event_files(self.directory))
        self._writer = SummaryWriter(log_dir=self.directory, purge_step=purge_step)
        self._written = 0
        new = sorted(set(_event_files(self.directory)) - before)
        if new:
            for name in before:
                if name > new[-1]:
                    os.remove(os.path.join(self.directory, name))


def _event_files(directory: str) -> List[str]:
    """Names of the TensorBoard event files in ``directory`` (none if it does not exist)."""
    if not os.path.isdir(directory):
        return []
    return [name for name in os.listdir(directory) if name.startswith("events.out.tfevents.")]


_current: List[TensorBoardLog] = []  # the run being written: one at a time per process
_unavailable: List[str] = []  # memo: why TensorBoard cannot be written (empty: not known yet or fine)


def mirror_rows(rows: Sequence[Mapping[str, Any]], run_dir: str) -> Optional[TensorBoardLog]:
    """Mirror a run's log rows into ``run_dir/tensorboard/`` (see the module docstring).

    A call for another run directory closes the previous run's writer.  Returns the writer, or None
    when TensorBoard is off or not installed.
    """
    if os.environ.get(DISABLE_ENV) == "0" or not _tensorboard_available():
        return None
    run_dir = os.path.abspath(run_dir)
    if _current and _current[0].run_dir != run_dir:
        _current.pop().close()
    if not _current:
        _current.append(TensorBoardLog(run_dir))
    try:
        _current[0].write(rows)
    except OSError as error:  # the events are a view of log.csv: losing them must not stop a run
        _log.warning("TensorBoard events not written to %s: %s", _current[0].directory, error)
        _current.pop().close()
        return None
    return _current[0]


def _tensorboard_available() -> bool:
    if not _unavailable:
        try:
            import tensorboard  # noqa: F401
        except ImportError:
            _unavailable.append("the tensorboard package is not installed")
            _log.warning("no TensorBoard event files: %s (pip install tensorboard)", _unavailable[0])
        else:
            _unavailable.append("")
    return not _unavailable[0]
