"""Atomic checkpoint files with clear errors.

A checkpoint is a ``torch.save`` of a plain dict holding only tensors, numbers, strings, lists and dicts, so that
it loads with ``weights_only=True`` (no code runs on load).  numpy arrays are stored as tensors.
"""
from __future__ import annotations

import glob
import os
import tempfile
from typing import Any, Dict, Iterable, List, Optional

import numpy as np
import torch

from drl_nav.agents.runlog import umask_file_mode
from drl_nav.checkpoint_paths import CheckpointError

FORMAT = "drl_nav.agents/1"
"""Value of the ``format`` key written into every checkpoint."""


def arrays_to_tensors(value: Any) -> Any:
    """Recursively replace numpy arrays by tensors (for weights-only pickling)."""
    if isinstance(value, np.ndarray):
        return torch.from_numpy(np.ascontiguousarray(value))
    if isinstance(value, dict):
        return {k: arrays_to_tensors(v) for k, v in value.items()}
    return value


def tensors_to_arrays(value: Any) -> Any:
    """Inverse of :func:`arrays_to_tensors`."""
    if isinstance(value, torch.Tensor):
        return value.numpy()
    if isinstance(value, dict):
        return {k: tensors_to_arrays(v) for k, v in value.items()}
    return value


def remove_orphaned_temporaries(folder: str, names: Iterable[str]) -> List[str]:
    """Delete the temporary files that :func:`save_atomic` (or a kill during it) left for ``names`` in
    ``folder``; return their paths."""
    removed = []
    for name in names:
        for path in glob.glob(os.path.join(glob.escape(folder), ".%s.*.tmp" % glob.escape(name))):
            os.remove(path)
            removed.append(path)
    return removed


def save_atomic(payload: Dict[str, Any], path: str) -> None:
    """Write ``payload`` to ``path`` through a temporary file in the same folder and ``os.replace``."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    handle, tmp = tempfile.mkstemp(prefix=".%s." % os.path.basename(path), suffix=".tmp", dir=folder)
    try:
        os.fchmod(handle, umask_file_mode())
        with os.fdopen(handle, "wb") as stream:
            torch.save(payload, stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def load_checkpoint(path: str) -> Dict[str, Any]:
    """Read a checkpoint written by :func:`save_atomic`; raise :class:`CheckpointError` if absent or corrupt."""
    if not os.path.isfile(path):
        raise CheckpointError("checkpoint %s: file not found" % path)
    try:
        try:
            payload = torch.load(path, map_location="cpu", weights_only=True)
        except TypeError:  # torch < 1.13 has no weights_only
            payload = torch.load(path, map_location="cpu")
    except Exception as exc:  # unpickling raises many types; all mean "not a readable checkpoint"
        raise CheckpointError("checkpoint %s: cannot be read (%s: %s)" % (path, type(exc).__name__, exc)) from exc
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        found = payload.get("format") if isinstance(payload, dict) else type(payload).__name__
        raise CheckpointError("checkpoint %s: expected format '%s', found %r" % (path, FORMAT, found))
    bad = first_non_finite(payload.get("learner"), "learner")
    if bad is not None:
        raise CheckpointError("checkpoint %s: its weights are not finite (NaN or inf in %s); the run that wrote it "
                              "diverged, so it cannot act or resume" % (path, bad))
    return payload


def first_non_finite(value: Any, name: str) -> Optional[str]:
    """The dotted name of the first floating-point tensor or array in ``value`` holding a NaN or an inf, or None."""
    if isinstance(value, torch.Tensor):  # through numpy: torch's thread pool makes this 100 times slower
        array = value.detach().cpu()
        array = array.float() if array.dtype == torch.bfloat16 else array  # numpy has no bfloat16
        finite = not value.is_floating_point() or bool(np.isfinite(array.numpy()).all())
        return None if finite else name
    if isinstance(value, np.ndarray):
        finite = not np.issubdtype(value.dtype, np.floating) or bool(np.isfinite(value).all())
        return None if finite else name
    if isinstance(value, float):
        return None if np.isfinite(value) else name
    if isinstance(value, dict):
        for key, item in value.items():
            found = first_non_finite(item, "%s.%s" % (name, key))
            if found is not None:
                return found
    if isinstance(value, (list, tuple)):
        for index, item in enumerate(value):
            found = first_non_finite(item, "%s[%d]" % (name, index))
            if found is not None:
                return found
    return None
