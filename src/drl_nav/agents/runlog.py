"""Run-directory files: ``log.csv``, ``config.yaml`` (both written atomically) and a one-line progress bar."""
from __future__ import annotations

import csv
import io
import math
import os
import sys
import tempfile
import time
from typing import Any, Dict, Mapping, Optional, Sequence, TextIO

import yaml

from ..env.curriculum import STAGE_COLUMN
from .tensorboard_log import mirror_rows

WALL_TIME_COLUMNS = ("env_steps_per_s", "updates_per_s", "wall_time_s")
"""Columns that depend on the machine's speed; everything else is reproducible from the seed."""
LOG_COLUMNS = (
    "epoch", "env_steps", "updates", "R_epoch", "success_rate", "collision_rate", "timeout_rate",
    "eval_episode_length", "select_success_rate", "select_return", "train_episodes", "train_success_rate",
    "mean_q", "critic_loss", "actor_loss",
) + WALL_TIME_COLUMNS
"""Columns of ``log.csv``, one row per epoch.  Rates are fractions of the evaluation episodes; ``select_*`` are
those of the selection episodes that choose best.pt.  A value that does not apply to an epoch is an empty cell,
not ``nan``: ``select_*`` in a run without selection episodes, ``mean_q``, ``critic_loss`` and ``actor_loss`` in
an epoch without a gradient update (within ``start_steps``; ``updates`` says how many ran), ``train_success_rate``
in an epoch where no training episode ended.  CSV readers (pandas, spreadsheets) read an empty cell as missing."""
FAMILY_PREFIX = "success_"
"""Prefix of the per-world-family success columns (``success_<family>``): success rate of that family's episodes
among an epoch's evaluation and selection episodes, when the env names a family in ``info['world_family']``."""


def umask_file_mode() -> int:
    """The mode ``open()`` gives a new file under the process umask (mkstemp's files are always 0600)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def write_text_atomic(text: str, path: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and ``os.replace``."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    handle, tmp = tempfile.mkstemp(prefix=".%s." % os.path.basename(path), suffix=".tmp", dir=folder)
    try:
        os.fchmod(handle, umask_file_mode())
        with os.fdopen(handle, "w") as stream:
            stream.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def write_log_csv(rows: Sequence[Mapping[str, Any]], path: str) -> None:
    """Rewrite the whole log (it is short) so that it always matches the checkpoint's rows exactly."""
    columns = log_columns(rows)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _format(row.get(k, float("nan"))) for k in columns})
    write_text_atomic(buffer.getvalue(), path)
    mirror_rows(rows, os.path.dirname(os.path.abspath(path)))  # the same rows as TensorBoard events


def log_columns(rows: Sequence[Mapping[str, Any]]) -> Sequence[str]:
    """:data:`LOG_COLUMNS`, then ``curriculum_stage`` in a run with a curriculum (:mod:`drl_nav.env.curriculum`),
    then a ``success_<family>`` column per world family that any row names (sorted)."""
    families = sorted({k for row in rows for k in row if k.startswith(FAMILY_PREFIX) and k not in LOG_COLUMNS})
    stage = (STAGE_COLUMN,) if any(STAGE_COLUMN in row for row in rows) else ()
    return tuple(LOG_COLUMNS) + stage + tuple(families)


def read_log_csv(path: str) -> list:
    """Rows of a ``log.csv`` as dicts of strings."""
    with open(path, newline="") as stream:
        return list(csv.DictReader(stream))


def write_config_yaml(config: Mapping[str, Any], path: str) -> None:
    """The run's full configuration, one section per component."""
    write_text_atomic(yaml.safe_dump(dict(config), sort_keys=False), path)


def read_config_yaml(path: str) -> Dict[str, Any]:
    """A run's ``config.yaml`` as written by :func:`write_config_yaml` (empty when there is none)."""
    if not os.path.exists(path):
        return {}
    with open(path) as handle:
        return dict(yaml.safe_load(handle) or {})


def _format(value: Any) -> str:
    """A cell of ``log.csv``: empty for a value that does not apply (nan), else the number's repr."""
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)


def progress_line(epoch: int, epochs: int, step: int, total_steps: int, success: float, r_epoch: float,
                  width: int = 24) -> str:
    """``[#####.....] epoch 3/100 step 12000/500000 success 0.45 R_epoch 12.30``; nan values print as '-'.

    ``success``: of the last training episodes; ``r_epoch``: of the last evaluated epoch.  The in-process trainer
    draws it as its progress bar, the ROS trainer logs it once per epoch."""
    total_steps = max(1, total_steps)
    filled = int(width * min(1.0, step / total_steps))
    return "[%s%s] epoch %d/%d step %d/%d success %s R_epoch %s" % (
        "#" * filled, "." * (width - filled), epoch, epochs, step, total_steps,
        "-" if math.isnan(success) else "%.2f" % success, "-" if math.isnan(r_epoch) else "%.2f" % r_epoch)


def training_summary(agent: str, run_dir: str, rows: Sequence[Mapping[str, Any]]) -> str:
    """``trained td3 in DIR: 2 epochs, final R_epoch -83.6, success 0 %, wall 2 s``: a training run's last line."""
    last = rows[-1] if rows else {}
    return "trained %s in %s: %d epochs, final R_epoch %.1f, success %.0f %%, wall %.0f s" % (
        agent, run_dir, len(rows), last.get("R_epoch", float("nan")), 100 * last.get("success_rate", float("nan")),
        last.get("wall_time_s", float("nan")))


class ProgressBar:
    """:func:`progress_line` redrawn in place on stderr.

    On a stream that is not a terminal (a file, a CI log) there are no ``\\r`` redraws: one plain line
    per forced update (each epoch's end) and at most one more every ``line_interval_s`` seconds.
    ``interactive`` (default: ``stream.isatty()``) chooses between the two.
    """

    def __init__(self, total_steps: int, enabled: bool = True, stream: Optional[TextIO] = None,
                 width: int = 24, min_interval_s: float = 0.2, interactive: Optional[bool] = None,
                 line_interval_s: float = 60.0) -> None:
        self.total_steps = max(1, total_steps)
        self.enabled = enabled
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.interactive = _is_terminal(self.stream) if interactive is None else interactive
        self.min_interval_s = min_interval_s if self.interactive else line_interval_s
        self._last = -math.inf  # the first update always draws
        self._length = 0

    def update(self, epoch: int, epochs: int, step: int, success: float, r_epoch: float,
               force: bool = False) -> None:
        """Redraw (at most every ``min_interval_s`` unless ``force``); nan values print as '-'."""
        now = time.monotonic()
        if not self.enabled or (not force and now - self._last < self.min_interval_s):
            return
        self._last = now
        line = progress_line(epoch, epochs, step, self.total_steps, success, r_epoch, self.width)
        if not self.interactive:
            self.stream.write(line + "\n")
            self.stream.flush()
            return
        self.stream.write("\r" + line + " " * max(0, self._length - len(line)))
        self.stream.flush()
        self._length = len(line)

    def close(self) -> None:
        if self.enabled and self._length:
            self.stream.write("\n")
            self.stream.flush()
        self._length = 0


def _is_terminal(stream: TextIO) -> bool:
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


def rates(outcomes: Sequence[str]) -> Dict[str, float]:
    """Fractions of 'goal', 'collision' and 'timeout' among episode outcomes (nan if there are none)."""
    n = len(outcomes)
    def frac(name: str) -> float:
        return sum(o == name for o in outcomes) / n if n else float("nan")
    return {"success_rate": frac("goal"), "collision_rate": frac("collision"), "timeout_rate": frac("timeout")}
