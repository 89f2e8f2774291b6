"""``experiment`` on Ray: the same table as the local backend; a job killed mid-run is reported by name and the
next call resumes it; the progress display; failures never dropped silently."""
from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from drl_nav.experiment import ExperimentError, run_experiment
from drl_nav.experiment_jobs import ExperimentJob, ExperimentSettings, run_progress
from drl_nav.experiment_progress import DONE, FAILED, TRAINING, ExperimentProgress
from ros_fixtures import REPO_ROOT

RECIPE = "trainer:\n  eval_episodes: 2\n  select_episodes: 2\nagent:\n  start_steps: 100\n  buffer_size: 5000\n"
TINY = dict(agents="td3,gru_td3", seeds="0,1", epochs=3, epoch_steps=150, world="test1", episodes=2)


def experiment_command(out, recipe, *extra):
    args = ["experiment", "--agents", TINY["agents"], "--seeds", TINY["seeds"], "--epochs", TINY["epochs"],
            "--epoch-steps", TINY["epoch_steps"], "--world", TINY["world"], "--episodes", TINY["episodes"],
            "--config", recipe, "--out", out] + list(extra)
    return [sys.executable, "-m", "drl_nav"] + [str(a) for a in args]


def parent_pid(pid):
    """The parent of process ``pid`` (0 once it is gone)."""
    try:
        with open("/proc/%d/stat" % pid) as handle:
            return int(handle.read().rsplit(")", 1)[1].split()[1])
    except (OSError, IndexError, ValueError):
        return 0


def ray_task_pids(ancestor, name="ray::train_task"):
    """The Ray training-task workers among ``ancestor``'s descendants (never another experiment's on this machine)."""
    pids = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open("/proc/%s/cmdline" % entry, "rb") as handle:
                    if not handle.read().split(b"\0")[0].decode(errors="replace").startswith(name):
                        continue
            except OSError:
                continue
            pid = int(entry)
            while pid > 1 and pid != ancestor:
                pid = parent_pid(pid)
            if pid == ancestor:
                pids.append(int(entry))
    return pids


@pytest.mark.slow
def test_ray_gives_the_local_table_and_resumes_a_killed_job(tmp_path):
    pytest.importorskip("ray")
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text(RECIPE)
    local = run_experiment(TINY["agents"].split(","), [0, 1], str(tmp_path / "local"), worlds=TINY["world"],
                           epochs=TINY["epochs"], epoch_steps=TINY["epoch_steps"], config_path=str(recipe),
                           episodes=TINY["episodes"], backend="local", progress=False, print_table=False)
    out = tmp_path / "ray"
    # First call: kill one training task's worker once a run has logged its first epoch (retries off).
    process = subprocess.Popen(experiment_command(out, recipe, "--backend", "ray", "--retries", "0"),
                               cwd=str(REPO_ROOT), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    killed, deadline = [], time.monotonic() + 900  # generous: Ray's workers run niced on a busy machine
    try:
        while not killed and process.poll() is None and time.monotonic() < deadline:
            runs = [ExperimentJob(a, s).run_dir(ExperimentSettings(out=str(out))) for a in ("td3", "gru_td3")
                    for s in (0, 1)]
            if any(0 < run_progress(r).get("epoch", 0) < TINY["epochs"] for r in runs):
                for pid in ray_task_pids(process.pid)[:1]:
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
            time.sleep(0.05)
        stdout, stderr = process.communicate(timeout=900)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    assert killed, "no training task was caught mid-run: " + stderr[-2000:]
    assert process.returncode == 1, stderr[-3000:]
    report = json.loads((out / "experiment.json").read_text())
    assert len(report["failed"]) == 1 and report["failed"][0]["job"] in stderr
    assert "Failed jobs" in (out / "experiment.md").read_text()
    # Second call: the killed job resumes from its last.pt; the finished ones are reused.
    again = subprocess.run(experiment_command(out, recipe, "--backend", "ray"), cwd=str(REPO_ROOT),
                           capture_output=True, text=True, timeout=900)
    assert again.returncode == 0, again.stderr[-3000:]
    report = json.loads((out / "experiment.json").read_text())
    assert report["failed"] == [] and report["summary"] == local


def test_a_failing_job_is_reported_by_name_and_the_others_still_run(tmp_path):
    recipe = tmp_path / "recipe.yaml"
    # A model to start from is looked up when the job trains (a bad recipe value fails before any job starts).
    recipe.write_text(RECIPE.replace("trainer:\n", "trainer:\n  init_from: %s\n" % (tmp_path / "none.pt")))
    with pytest.raises(ExperimentError, match=r"td3/seed_0: train: CheckpointError: .*none.pt"):
        run_experiment(["td3"], [0], str(tmp_path / "exp"), worlds="test1", epochs=1, epoch_steps=50,
                       config_path=str(recipe), episodes=1, backend="local", progress=False, print_table=False)
    report = json.loads((tmp_path / "exp" / "experiment.json").read_text())
    assert [f["job"] for f in report["failed"]] == ["td3/seed_0"]


def test_progress_writes_plain_lines_when_not_a_terminal():
    stream = io.StringIO()
    progress = ExperimentProgress(["td3/seed_0", "td3/seed_1"], epochs=3, stream=stream, line_interval_s=0.0)
    progress.set_state("td3/seed_0", TRAINING)
    progress.set_epoch("td3/seed_0", {"epoch": 2, "success": 0.5})
    progress.set_state("td3/seed_0", DONE)
    progress.set_state("td3/seed_1", FAILED, "train: killed")
    progress.close()
    text = stream.getvalue()
    assert "\r" not in text and text.endswith("\n")
    assert "td3/seed_0 epoch 2/3 success 0.50" in text and "experiment: td3/seed_1 failed: train: killed" in text
    assert text.splitlines()[-1] == "jobs 1/2 done, 0 running, 1 failed"
    assert progress.counts() == {"done": 1, "running": 0, "failed": 1, "total": 2}
