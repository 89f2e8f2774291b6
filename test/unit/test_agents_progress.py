"""Progress output: redrawn in place on a terminal, plain lines in a file or CI log."""
from __future__ import annotations

import io

from drl_nav.agents.runlog import ProgressBar


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_terminal_gets_redraws_and_a_file_gets_lines():
    assert ProgressBar(10, stream=FakeTerminal()).interactive
    assert not ProgressBar(10, stream=io.StringIO()).interactive


def test_no_carriage_returns_off_a_terminal():
    stream = io.StringIO()
    bar = ProgressBar(1000, stream=stream, line_interval_s=3600.0)
    bar.update(1, 2, 10, float("nan"), float("nan"))  # the first update: a start line
    for step in range(11, 500):
        bar.update(1, 2, step, 0.1, 1.0)  # within line_interval_s: nothing
    bar.update(1, 2, 500, 0.25, 2.0, force=True)  # an epoch's end: always a line
    bar.update(2, 2, 1000, 0.5, 3.0, force=True)
    bar.close()
    lines = stream.getvalue().splitlines()
    assert "\r" not in stream.getvalue() and stream.getvalue().endswith("\n")
    assert len(lines) == 3
    assert lines[0].endswith("epoch 1/2 step 10/1000 success - R_epoch -")
    assert lines[1].endswith("epoch 1/2 step 500/1000 success 0.25 R_epoch 2.00")
    assert lines[2] == "[########################] epoch 2/2 step 1000/1000 success 0.50 R_epoch 3.00"


def test_a_terminal_redraws_one_line():
    stream = FakeTerminal()
    bar = ProgressBar(1000, stream=stream, min_interval_s=0.0)
    bar.update(1, 2, 500, 0.25, 1.0)
    bar.update(2, 2, 1000, 0.5, 3.0)
    bar.close()
    assert stream.getvalue().count("\r") == 2 and stream.getvalue().count("\n") == 1
