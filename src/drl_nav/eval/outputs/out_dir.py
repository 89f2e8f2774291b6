"""The OUT folder of an evaluation: checked to be writable before any episode runs, and emptied of an earlier
evaluation's files, so that everything in it (report.md embeds every figure it finds there) is this run's.

Only the files an evaluation writes are removed (:data:`OUTPUT_FILES`, :data:`OUTPUT_PATTERNS` and the bags
under ``OUT/bags/<agent>/<world>/``), and only where OUT holds an earlier evaluation; anything else in OUT is kept.
"""
from __future__ import annotations

import fnmatch
import os
import tempfile
from typing import List

from ...config import ConfigError

OUTPUT_FILES = ("metrics.json", "metrics.csv", "episodes.csv", "trajectories.json", "run.json", "report.md",
                "noise.json")
"""Files of every evaluation (``noise.json``: with a noise sweep)."""
FIGURE_NAMES = {
    "training": "training_%s.png",  # an agent
    "training_all": "training_moving_averages.png",
    "block_rewards": "%s_block_rewards.png",  # a world
    "collisions": "%s_collisions.png",  # a world
    "trajectory": "trajectory_%s_%s.png",  # an agent, a world
    "overlay": "trajectories_%s.png",  # a world
    "paper_overlay": "trajectories_td3_vs_gru_attention_td3_%s.png",  # a world
    "noise": "noise_robustness.png",
}
"""File name of each figure, ``%s`` for its agent and world (:func:`drl_nav.eval.outputs.figures.make_figures`
and the noise sweep write them under these names)."""
OUTPUT_PATTERNS = tuple(sorted({name.replace("%s", "*") for name in FIGURE_NAMES.values()}))
"""The figures as file name patterns."""
EVIDENCE_FILES = ("metrics.json", "run.json", "episodes.csv", "trajectories.json", "noise.json")
"""Any of these in OUT means that an evaluation ran there before."""
BAGS_FOLDER = "bags"


def prepare_out(out: str) -> List[str]:
    """Make the folder ``out``, check that files can be written there, and remove an earlier evaluation's
    outputs from it; returns the paths removed.  :class:`ConfigError` (naming ``--out``) when the folder cannot
    be made or written into, before anything is removed or any episode is played."""
    try:
        os.makedirs(out, exist_ok=True)
        handle, probe = tempfile.mkstemp(prefix=".drl_nav_write_check_", dir=out)
        os.close(handle)
        os.remove(probe)
    except OSError as error:
        why = "a file is in the way" if isinstance(error, (FileExistsError, NotADirectoryError)) else \
            error.strerror or str(error)
        raise ConfigError("--out %s: cannot write the evaluation there (%s)" % (out, why)) from None
    if not _holds_an_evaluation(out):
        return []
    removed = [os.path.join(out, name) for name in sorted(os.listdir(out))
               if os.path.isfile(os.path.join(out, name)) and _is_output(name)]
    removed += _bag_files(os.path.join(out, BAGS_FOLDER))
    for path in removed:
        os.remove(path)
    _remove_empty_folders(os.path.join(out, BAGS_FOLDER))
    return removed


def _is_output(name: str) -> bool:
    return name in OUTPUT_FILES or any(fnmatch.fnmatchcase(name, pattern) for pattern in OUTPUT_PATTERNS)


def _holds_an_evaluation(out: str) -> bool:
    return any(os.path.isfile(os.path.join(out, name)) for name in EVIDENCE_FILES) or \
        bool(_bag_files(os.path.join(out, BAGS_FOLDER)))


def _bag_files(bags: str) -> List[str]:
    """``bags/<agent>/<world>/episode_*.bag`` (and ``.bag.active``) files, as the evaluation names them."""
    found = []
    if not os.path.isdir(bags):
        return found
    for root, _, files in os.walk(bags):
        if os.path.relpath(root, bags).count(os.sep) != 1:  # <agent>/<world> only
            continue
        found += [os.path.join(root, name) for name in sorted(files)
                  if fnmatch.fnmatchcase(name, "episode_*.bag") or fnmatch.fnmatchcase(name, "episode_*.bag.active")]
    return found


def _remove_empty_folders(bags: str) -> None:
    if not os.path.isdir(bags):
        return
    for root, _, _ in os.walk(bags, topdown=False):  # a folder's subfolders come before it
        try:
            os.rmdir(root)  # only succeeds when empty
        except OSError:
            pass
