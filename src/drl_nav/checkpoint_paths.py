"""From what a user names as a model to the checkpoint file: the one resolver behind ``evaluate --model``,
``agent_node``'s ``~model`` and the shipped models.

A model is named by
  - a checkpoint file (``.pt``): used as it is;
  - a model or run directory (``models/td3``, a ``train --out DIR``): its ``checkpoints/best.pt``, else
    ``checkpoints/last.pt``;
  - the name of a shipped model (``td3``, ``gru_td3``, ``gru_attention_td3``, ``generalist/td3``...) where
    no such path exists: the package's ``models/<name>`` (so a launch whose working directory is ROS_HOME
    finds them too).

Imports neither torch nor rospy, so it serves the DWA-only evaluation and the nodes alike.
"""
from __future__ import annotations

import os
from typing import List, Optional

from .config import UserError, suggest_key

CHECKPOINT_NAMES = ("best.pt", "last.pt")
"""Checkpoints looked for in ``MODEL_DIR/checkpoints/``, in this order."""


class CheckpointError(UserError, RuntimeError):
    """A checkpoint is missing, unreadable, or does not match what was asked for; the message names the file."""


def shipped_model_dir(name: str) -> str:
    """``models/<name>`` of the checkout or of the installed package (it may not exist)."""
    from .package_files import shipped_dir

    return os.path.join(shipped_dir("models"), name)


def shipped_model_names() -> List[str]:
    """Names of the shipped models (``td3``, ``generalist/td3``...): folders of ``models/`` with a checkpoint."""
    from .package_files import shipped_dir

    root = shipped_dir("models")
    names = []
    for dirpath, dirnames, _ in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if d != "checkpoints")
        if dirpath != root and checkpoint_in(dirpath) is not None:
            names.append(os.path.relpath(dirpath, root).replace(os.sep, "/"))
    return sorted(names)


def checkpoint_in(folder: str) -> Optional[str]:
    """``folder/checkpoints/best.pt``, else ``last.pt``; None where neither is a file."""
    for name in CHECKPOINT_NAMES:
        candidate = os.path.join(folder, "checkpoints", name)
        if os.path.isfile(candidate):
            return candidate
    return None


def resolve_checkpoint(model: str, what: str = "model") -> str:
    """The checkpoint file that ``model`` names (see the module docstring); ``what`` names the argument in the
    error (e.g. '~model').  Raises :class:`CheckpointError` naming the path when there is none."""
    path = os.path.expanduser(model)
    if os.path.isfile(path):
        return path
    if not os.path.exists(path) and not os.path.isabs(path) and os.path.isdir(shipped_model_dir(model)):
        path = shipped_model_dir(model)
    if os.path.isdir(path):
        found = checkpoint_in(path)
        if found is None:
            raise CheckpointError("%s %s: no checkpoints/%s" % (
                what, path, " or checkpoints/".join(CHECKPOINT_NAMES)))
        return found
    where = "" if os.path.isabs(path) else " (relative to the working directory %s)" % os.getcwd()
    raise CheckpointError("%s %s: no such checkpoint or model directory%s%s" % (what, path, where,
                                                                              _shipped_hint(model)))


def _shipped_hint(model: str) -> str:
    """What to name instead of a name that is not a path: the nearest shipped model, and the shipped names."""
    names = shipped_model_names()
    if not names or os.path.isabs(model) or model.endswith(".pt"):
        return ""
    prefixed = [name for name in names if name.startswith(model)]
    hint = " (did you mean '%s'?)" % prefixed[0] if len(prefixed) == 1 else suggest_key(model, names)
    agent = model.replace("\\", "/").rstrip("/").split("/")[-1]
    if model.startswith(("dynamic/", "models/dynamic/")) and "generalist/" + agent in names:
        hint = " (the models trained among movers are the generalists: did you mean 'generalist/%s'?)" % agent
    return "%s; shipped models: %s" % (hint, ", ".join(names))
