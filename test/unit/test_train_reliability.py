"""Training hardening: no run overwritten, bad schedules refused, no half-written or private files, no writes into
the checkout, and a SIGKILLed ``python -m drl_nav train`` resumed to exactly the uninterrupted run."""
from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import time
import warnings

import pytest
import torch

from drl_nav.agents import AgentConfig, TrainerConfig, train
from drl_nav.agents.checkpoint import load_checkpoint
from drl_nav.agents.runlog import WALL_TIME_COLUMNS, read_log_csv
from drl_nav.agents.trainer import TrainingWarning
from drl_nav.config import ConfigError
from drl_nav.training import RunExistsError, git_commit, prepare_run_dir, train_from_cli
from ros_fixtures import REPO_ROOT
from toy_env import PointGoalEnv

SMALL = dict(hidden_sizes=(16, 16), batch_size=8, buffer_size=2000)
RECIPE = ("agent:\n  start_steps: 100\n  buffer_size: 5000\n  hidden_sizes: [32, 32]\n  batch_size: 16\n"
          "trainer:\n  eval_episodes: 1\n  select_episodes: 1\n")


def make_env() -> PointGoalEnv:
    return PointGoalEnv(max_steps=30)


def toy_configs(start_steps=50, epochs=1, steps=100):
    return (AgentConfig(agent="td3", start_steps=start_steps, **SMALL),
            TrainerConfig(epochs=epochs, steps_per_epoch=steps, eval_episodes=1, select_episodes=1, progress=False))


def test_a_directory_holding_a_run_is_refused_unless_resumed_or_overwritten(tmp_path):
    run = tmp_path / "run"
    prepare_run_dir(str(run), resume=False, overwrite=False)  # new: created
    train(*toy_configs(), make_env, str(run))
    with pytest.raises(RunExistsError, match="already holds a training run .*--resume.*--overwrite"):
        prepare_run_dir(str(run), resume=False, overwrite=False)
    prepare_run_dir(str(run), resume=True, overwrite=False)
    assert (run / "checkpoints" / "best.pt").is_file()
    prepare_run_dir(str(run), resume=False, overwrite=True)  # the old run's files go, nothing stale survives
    assert not (run / "log.csv").exists() and not (run / "checkpoints" / "best.pt").exists()


@pytest.mark.parametrize("field,value", [("steps_per_epoch", 0), ("epochs", 0), ("eval_episodes", 0),
                                         ("select_episodes", -1), ("steps_per_epoch", 2.5)])
def test_a_schedule_without_steps_or_episodes_is_a_clear_error(field, value):
    with pytest.raises(ValueError, match="%s must be an integer" % field):
        TrainerConfig(**{field: value})


def test_epoch_steps_zero_fails_before_anything_is_written(tmp_path):
    with pytest.raises(ConfigError, match="steps_per_epoch must be an integer >= 1, got 0"):
        train_from_cli("td3", "train", 0, str(tmp_path / "run"), epochs=1, epoch_steps=0, progress=False)
    assert not (tmp_path / "run").exists()


def test_a_run_within_start_steps_warns_that_it_learns_nothing(tmp_path):
    with pytest.warns(TrainingWarning, match="no gradient update will run"):
        result = train(*toy_configs(start_steps=500, epochs=2, steps=100), make_env, str(tmp_path / "short"))
    assert result.rows[-1]["updates"] == 0
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        train(*toy_configs(start_steps=50, epochs=1, steps=100), make_env, str(tmp_path / "long"))
    assert not [w for w in caught if issubclass(w.category, TrainingWarning)]


def test_orphaned_temporaries_are_removed_and_files_follow_the_umask(tmp_path):
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    orphans = [run / "checkpoints" / ".last.pt.abc123.tmp", run / "checkpoints" / ".best.pt.x.tmp",
               run / ".log.csv.q.tmp"]
    for path in orphans:
        path.write_bytes(b"half a checkpoint")
    unrelated = run / "checkpoints" / ".notes.tmp"
    unrelated.write_text("kept")
    previous = os.umask(0o022)
    try:
        train(*toy_configs(), make_env, str(run), resume=True)
    finally:
        os.umask(previous)
    assert not any(p.exists() for p in orphans) and unrelated.exists()
    for path in (run / "log.csv", run / "config.yaml", run / "checkpoints" / "last.pt",
                 run / "checkpoints" / "best.pt"):
        assert stat.S_IMODE(path.stat().st_mode) == 0o644, path


def test_recording_the_commit_never_writes_into_the_checkout(tmp_path):
    repo = tmp_path / "repo"
    repo.mkdir()
    env = dict(os.environ, GIT_AUTHOR_NAME="t", GIT_AUTHOR_EMAIL="t@t", GIT_COMMITTER_NAME="t",
               GIT_COMMITTER_EMAIL="t@t")
    for args in (["init", "-q"], ["add", "."], ["commit", "-q", "--allow-empty", "-m", "x"]):
        subprocess.run(["git"] + args, cwd=str(repo), check=True, env=env)
    tracked = repo / "a.txt"
    tracked.write_text("one")
    subprocess.run(["git", "add", "a.txt"], cwd=str(repo), check=True, env=env)
    subprocess.run(["git", "commit", "-q", "-m", "a"], cwd=str(repo), check=True, env=env)
    time.sleep(1.1)
    tracked.write_text("two")  # stale stat info: `git status` would rewrite .git/index here
    index = repo / ".git" / "index"
    before = (index.read_bytes(), index.stat().st_mtime_ns)
    commit = git_commit(str(repo))
    assert commit.endswith("-dirty") and len(commit) == 40 + len("-dirty")
    assert (index.read_bytes(), index.stat().st_mtime_ns) == before
    assert not (repo / ".git" / "index.lock").exists()
    tracked.write_text("one")
    assert not git_commit(str(repo)).endswith("-dirty")


def _train_command(out, epochs, recipe, resume=False):
    return [sys.executable, "-m", "drl_nav", "train", "--agent", "td3", "--epochs", str(epochs), "--epoch-steps",
            "300", "--seed", "4", "--config", str(recipe), "--out", str(out), "--no-progress"] + (
        ["--resume"] if resume else [])


def _strip_wall_time(rows):
    return [{k: v for k, v in row.items() if k not in WALL_TIME_COLUMNS} for row in rows]


@pytest.mark.slow
def test_sigkilled_training_resumes_to_exactly_the_uninterrupted_run(tmp_path):
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text(RECIPE)
    epochs = 3
    full, killed = tmp_path / "full", tmp_path / "killed"
    subprocess.run(_train_command(full, epochs, recipe), cwd=str(REPO_ROOT), check=True, capture_output=True,
                   timeout=300)
    process = subprocess.Popen(_train_command(killed, epochs, recipe), cwd=str(REPO_ROOT),
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 240
    try:  # kill it once the first epoch's checkpoint is there, while the second epoch trains
        while not (killed / "log.csv").exists() and time.monotonic() < deadline and process.poll() is None:
            time.sleep(0.02)
        time.sleep(0.3)
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    rows_at_kill = len(read_log_csv(str(killed / "log.csv")))
    assert process.returncode == -signal.SIGKILL and rows_at_kill < epochs
    subprocess.run(_train_command(killed, epochs, recipe, resume=True), cwd=str(REPO_ROOT), check=True,
                   capture_output=True, timeout=300)
    assert _strip_wall_time(read_log_csv(str(killed / "log.csv"))) == _strip_wall_time(
        read_log_csv(str(full / "log.csv")))
    for name in ("last.pt", "best.pt"):
        a = load_checkpoint(str(full / "checkpoints" / name))["learner"]
        b = load_checkpoint(str(killed / "checkpoints" / name))["learner"]
        for net in ("actor", "critic", "actor_target", "critic_target"):
            for key in a[net]:
                assert torch.equal(a[net][key], b[net][key]), (name, net, key)
    assert not [p for p in os.listdir(str(killed / "checkpoints")) if p.endswith(".tmp")]
