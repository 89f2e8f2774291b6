"""Training over ROS resumes: train.launch resume:=true continues the run in `out` from its last.pt (learner,
replay buffer, RNG states and counters), and best.pt is chosen on the selection episodes."""
from __future__ import annotations

import csv

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.slow]

ARGS = {"agent": "td3", "seed": 5, "epoch_steps": 2100, "eval_episodes": 2, "select_episodes": 3}


def rows(out):
    with open(out / "log.csv") as handle:
        return list(csv.DictReader(handle))


def test_train_launch_resumes_from_last_pt(roscore, tmp_path):
    from drl_nav.agents.checkpoint import load_checkpoint

    out = tmp_path / "run"
    first = roscore.launch("train.launch", dict(ARGS, epochs=1, out=str(out)), name="first")
    assert first.wait(timeout=300) == 0, first.output()[-4000:]
    one = rows(out)
    last = load_checkpoint(str(out / "checkpoints" / "last.pt"))["extra"]
    assert last["replay"] is not None and last["trainer"]["env_steps"] == int(one[0]["env_steps"])
    second = roscore.launch("train.launch", dict(ARGS, epochs=2, out=str(out), resume="true"), name="second")
    assert second.wait(timeout=300) == 0, second.output()[-4000:]
    two = rows(out)
    assert len(two) == 2 and two[0] == one[0]  # the first epoch's row is kept, not retrained
    # Epoch k ends with the episode running at env step k * epoch_steps (agents/online.py), so the resumed
    # epoch trains on to the second boundary: an epoch that overshot its boundary leaves the next one fewer steps.
    assert int(two[1]["env_steps"]) >= 2 * 2100 and int(two[1]["env_steps"]) > int(one[0]["env_steps"])
    assert int(two[1]["updates"]) > int(one[0]["updates"])  # updates continue (the random start is not redone)
    assert all(r["select_success_rate"] not in ("", "nan") for r in two)
    from drl_nav.agents.run_selection import best_row

    best = load_checkpoint(str(out / "checkpoints" / "best.pt"))["extra"]
    assert str(best["epoch"]) == best_row(two)["epoch"]
