"""Training over ROS reads like ``python -m drl_nav train``: one line per epoch and no per-episode INFO lines,
a log.csv without ``nan`` cells, and Ctrl-C ends it with an "interrupted" line, exit status 130 and a run that
resumes."""
from __future__ import annotations

import csv
import math
import os
import re
import signal
import subprocess
import sys
import time

import pytest

from drl_nav.agents.runlog import LOG_COLUMNS

pytestmark = pytest.mark.ros

# Short epochs of TD3 (the lightest learner), inside its 2000 random start steps: no update runs, so the
# loss columns do not apply and must be empty cells.
ARGS = {"agent": "td3", "seed": 3, "epoch_steps": 200, "eval_episodes": 2, "select_episodes": 2}
LOSS_COLUMNS = ("mean_q", "critic_loss", "actor_loss")
EPOCH_LINE = re.compile(r"\[INFO\] [^\n]*agent_node: \[[#.]+\] epoch (\d+)/(\d+) step \d+/\d+ success \S+ R_epoch \S+")
EPISODE_LINE = re.compile(r"\[INFO\] [^\n]*(gazebo_env: episode \d+|world_node: reset \d+ in|agent_node: episode \d+)")


def rows(out):
    with open(os.path.join(str(out), "log.csv"), newline="") as handle:
        return list(csv.DictReader(handle))


def test_train_launch_logs_one_line_per_epoch_and_writes_no_nan(roscore, tmp_path):
    out = tmp_path / "run"
    launch = roscore.launch("train.launch", dict(ARGS, epochs=2, out=str(out)))
    assert launch.wait(timeout=120) == 0, launch.output()[-4000:]
    log = launch.output()
    assert [m.group(1, 2) for m in EPOCH_LINE.finditer(log)] == [("1", "2"), ("2", "2")], log[-4000:]
    assert "agent_node: finished: trained td3 in %s: 2 epochs" % out in log
    assert log.count("agent_node: finished") == 1, log[-4000:]  # ends once (the lockstep world kept stepping)
    assert not EPISODE_LINE.search(log), EPISODE_LINE.search(log).group(0)
    logged = rows(out)
    assert len(logged) == 2 and tuple(logged[0]) == LOG_COLUMNS
    for row in logged:
        for column, cell in row.items():
            assert cell.lower() != "nan", (column, row)
            if cell == "":  # a value that does not apply: a loss of an epoch without updates
                assert column in LOSS_COLUMNS and row["updates"] == "0", (column, row)
            else:
                assert math.isfinite(float(cell)), (column, row)


def test_train_launch_verbose_logs_each_episode(roscore, tmp_path):
    launch = roscore.launch("train.launch", dict(ARGS, epochs=1, epoch_steps=50, out=str(tmp_path / "run"),
                                                 verbose="true"))
    assert launch.wait(timeout=120) == 0, launch.output()[-4000:]
    log = launch.output()
    for line in ("gazebo_env: episode 1 (reset", "gazebo_env: episode 1: ", "world_node: reset 2 in"):
        assert re.search(r"\[INFO\] [^\n]*" + re.escape(line), log), line


def test_ctrl_c_ends_ros_training_with_status_130_and_a_resumable_run(roscore, tmp_path):
    from drl_nav.agents.checkpoint import load_checkpoint

    out = tmp_path / "run"
    args = ["%s:=%s" % item for item in dict(ARGS, epochs=20, out=str(out)).items()]
    log_path = tmp_path / "interrupted.out"
    with open(str(log_path), "wb") as log_file:
        # A shell's background job starts with SIGINT ignored (Python then raises no KeyboardInterrupt, and
        # roslaunch inherits it): give the command the default disposition, as an interactive terminal does.
        process = subprocess.Popen([sys.executable, "-m", "drl_nav.ros.run_launch", "train.launch"] + args,
                                   env=roscore.env, cwd=str(tmp_path), stdin=subprocess.DEVNULL, stdout=log_file,
                                   stderr=subprocess.STDOUT, start_new_session=True,
                                   preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline = time.monotonic() + 90
        while not EPOCH_LINE.search(log_path.read_text(errors="replace")):
            assert process.poll() is None, log_path.read_text(errors="replace")[-4000:]
            assert time.monotonic() < deadline, "no epoch line after 90 s"
            time.sleep(0.1)
        os.killpg(process.pid, signal.SIGINT)  # Ctrl-C: the terminal signals the whole foreground group
        code = process.wait(timeout=40)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    log = log_path.read_text(errors="replace")
    assert code == 130, log[-4000:]
    match = re.search(r"\[WARN\] [^\n]*agent_node: interrupted: training stopped in epoch (\d+)/20 at env step "
                      r"(\d+); (\S+) \(epoch (\d+), env step (\d+)\) kept: resume with resume:=true", log)
    assert match, log[-4000:]
    assert "run_launch: train.launch interrupted" in log and "bad callback" not in log, log[-4000:]
    epoch, kept = int(match.group(1)), int(match.group(4))
    assert kept == epoch - 1 >= 1 and match.group(3) == str(out / "checkpoints" / "last.pt")
    before = rows(out)
    assert len(before) == kept and before[-1]["env_steps"] == match.group(5)
    state = load_checkpoint(str(out / "checkpoints" / "last.pt"))["extra"]
    assert state["trainer"]["epoch"] == kept and state["replay"] is not None
    resumed = roscore.launch("train.launch", dict(ARGS, epochs=kept + 1, out=str(out), resume="true"),
                             name="resumed")
    assert resumed.wait(timeout=120) == 0, resumed.output()[-4000:]
    after = rows(out)
    assert len(after) == kept + 1 and after[:kept] == before  # the kept epochs are continued, not retrained
    steps = int(after[-1]["env_steps"])
    assert steps > int(before[-1]["env_steps"]) and steps >= (kept + 1) * ARGS["epoch_steps"]
