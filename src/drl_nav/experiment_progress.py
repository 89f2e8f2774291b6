"""The progress display of an experiment: jobs done / running / failed, and per job its epoch and recent success.

On a terminal one status line is redrawn in place; into a file or a CI log it writes plain lines instead: one
per job event (started, done, failed) and the status line at most every ``line_interval_s`` while it changes.
"""
from __future__ import annotations

import math
import sys
import time
from typing import Dict, List, Optional, Sequence, TextIO

PENDING, TRAINING, EVALUATING, DONE, FAILED = "pending", "training", "evaluating", "done", "failed"
"""States of a job, in order."""


class ExperimentProgress:
    """Call :meth:`set_state` on job events and :meth:`set_epoch` as runs log epochs."""

    def __init__(self, names: Sequence[str], epochs: Optional[int] = None, stream: Optional[TextIO] = None,
                 enabled: bool = True, line_interval_s: float = 60.0) -> None:
        self.names = list(names)
        self.epochs = epochs
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.interactive = bool(getattr(self.stream, "isatty", lambda: False)())
        self.line_interval_s = line_interval_s
        self.states: Dict[str, str] = {n: PENDING for n in self.names}
        self.progress: Dict[str, Dict[str, float]] = {n: {} for n in self.names}
        self.errors: Dict[str, str] = {}
        self._last_line, self._last_time, self._drawn = "", 0.0, 0

    def set_state(self, name: str, state: str, error: Optional[str] = None) -> None:
        if self.states.get(name) == state and error is None:
            return
        self.states[name] = state
        if error is not None:
            self.errors[name] = error
        if state in (TRAINING, DONE, FAILED) or error is not None:
            self._event("%s %s%s" % (name, state, ": " + error if error else ""))
        self.draw()

    def set_epoch(self, name: str, progress: Dict[str, float]) -> None:
        if progress and progress != self.progress.get(name):
            self.progress[name] = dict(progress)
            self.draw()

    def counts(self) -> Dict[str, int]:
        running = sum(s in (TRAINING, EVALUATING) for s in self.states.values())
        return {"done": sum(s == DONE for s in self.states.values()), "running": running,
                "failed": sum(s == FAILED for s in self.states.values()), "total": len(self.names)}

    def status_line(self) -> str:
        c = self.counts()
        parts: List[str] = ["jobs %d/%d done, %d running, %d failed" % (c["done"], c["total"], c["running"],
                                                                       c["failed"])]
        for name in self.names:
            if self.states[name] in (TRAINING, EVALUATING):
                p = self.progress.get(name) or {}
                epoch = "epoch %d%s" % (p["epoch"], "/%d" % self.epochs if self.epochs else "") if p else "epoch 0"
                success = p.get("success", float("nan"))
                parts.append("%s %s%s%s" % (name, epoch, "" if math.isnan(success) else " success %.2f" % success,
                                            " (evaluating)" if self.states[name] == EVALUATING else ""))
        return " | ".join(parts)

    def draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        line = self.status_line()
        now = time.monotonic()
        if self.interactive:
            self.stream.write("\r" + line + " " * max(0, self._drawn - len(line)))
            self._drawn = len(line)
        elif force or (line != self._last_line and now - self._last_time >= self.line_interval_s):
            self.stream.write(line + "\n")
            self._last_time = now
        else:
            return
        self._last_line = line
        self.stream.flush()

    def _event(self, text: str) -> None:
        if not self.enabled:
            return
        if self.interactive and self._drawn:
            self.stream.write("\r" + " " * self._drawn + "\r")
            self._drawn = 0
        self.stream.write("experiment: %s\n" % text)
        self.stream.flush()

    def close(self) -> None:
        if not self.enabled:
            return
        if self.interactive:
            self.stream.write("\n")
            self._drawn = 0
        else:
            self.draw(force=True)
        self.stream.flush()
