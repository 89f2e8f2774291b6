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
from drl_nav.agents.td3 import TD3
from drl_nav.agents.trainer import TrainingWarning
from drl_nav.checkpoint_paths import CheckpointError
from drl_nav.config import ConfigError
from drl_nav.training import RunExistsError, git_commit, load_recipe, prepare_run_dir, run_configs, train_from_cli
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


def test_resume_without_last_pt_refuses_a_trained_folder_but_not_a_first_epoch_kill(tmp_path):
    """A model folder (shipped, copied, or a run whose last.pt was deleted) is not trained afresh over; a kill in
    the first epoch, between best.pt and last.pt, still resumes (it starts again)."""
    run = tmp_path / "run"
    train(*toy_configs(epochs=2), make_env, str(run))
    (run / "checkpoints" / "last.pt").unlink()
    with pytest.raises(RunExistsError, match="2 trained epochs .*no checkpoints/last.pt.*--overwrite"):
        prepare_run_dir(str(run), resume=True, overwrite=False)
    models = tmp_path / "models"  # best.pt alone says how far its run got; one not ours is a model too
    TD3(AgentConfig(agent="td3", **SMALL)).save(str(models / "checkpoints" / "best.pt"), {"epoch": 7})
    with pytest.raises(RunExistsError, match="7 trained epochs"):
        prepare_run_dir(str(models), resume=True, overwrite=False)
    (models / "checkpoints" / "best.pt").write_bytes(b"someone else's model")
    with pytest.raises(RunExistsError):
        prepare_run_dir(str(models), resume=True, overwrite=False)
    first = tmp_path / "first"
    train(*toy_configs(epochs=1), make_env, str(first))
    (first / "checkpoints" / "last.pt").unlink()
    prepare_run_dir(str(first), resume=True, overwrite=False)
    prepare_run_dir(str(tmp_path / "new"), resume=True, overwrite=False)  # nothing there yet: a fresh start


def test_resume_with_overwrite_and_resume_with_fewer_epochs_than_trained_are_refused(tmp_path):
    """Both did nothing the user could see: --overwrite was ignored, and fewer epochs trained nothing."""
    run = tmp_path / "run"
    train(*toy_configs(epochs=2), make_env, str(run))
    with pytest.raises(RunExistsError, match="--resume .* --overwrite .*pass one of them"):
        prepare_run_dir(str(run), resume=True, overwrite=True)
    with pytest.raises(CheckpointError, match="trained 2 epochs, more than epochs = 1.*at least 2"):
        train(*toy_configs(epochs=1), make_env, str(run), resume=True)
    assert len(train(*toy_configs(epochs=2), make_env, str(run), resume=True).rows) == 2  # as many: finished


@pytest.mark.parametrize("section,field,value", [
    ("agent", "buffer_size", 0), ("agent", "batch_size", 0), ("agent", "start_steps", -1),
    ("agent", "actor_lr", -1e-3), ("agent", "gamma", 1.5), ("agent", "tau", 0.0), ("agent", "expl_noise_start", -0.1),
    ("agent", "noise_clip", -0.5), ("trainer", "stall_steps", -1), ("trainer", "proximity_range", 0.0)])
def test_a_value_out_of_range_is_refused_before_training(section, field, value):
    """Each of these failed only deep in the run (a negative noise std after start_steps, a division by a zero
    range), or trained nonsense without a word (no batch, every episode stalled at its first step)."""
    recipe = {section: {field: value}}
    with pytest.raises(ConfigError, match="%s: %s must be" % (section, field)):
        run_configs(recipe, "td3", 0)


def test_a_recipe_section_must_be_a_mapping_and_a_misspelt_one_is_named(tmp_path):
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text("trainr:\n  epochs: 1\n")
    with pytest.raises(ConfigError, match="unknown section 'trainr' \\(did you mean 'trainer'\\?\\)"):
        load_recipe(str(recipe))
    for text in ("env: [1, 2]\n", "worlds: 5\n"):
        recipe.write_text(text)
        with pytest.raises(ConfigError, match="section '(env|worlds)' must be a mapping"):
            load_recipe(str(recipe))
    recipe.write_text("env:\ntrainer:\n  epochs: 1\n")  # an empty section is no section
    assert run_configs(load_recipe(str(recipe)), "td3")[1].epochs == 1


def test_the_recipe_seed_holds_unless_a_flag_sets_one_and_the_agent_is_the_flags():
    recipe = {"agent": {"agent": "gru_td3"}, "trainer": {"seed": 3, "progress": False}}
    _, trainer = run_configs(recipe, "gru_td3")
    assert trainer.seed == 3 and trainer.progress is False
    assert run_configs(recipe, "gru_td3", seed=5)[1].seed == 5
    assert run_configs({}, "td3")[1].seed == 0
    with pytest.raises(ConfigError, match="agent.agent is 'gru_td3' but --agent is td3"):
        run_configs(recipe, "td3")


def test_a_full_disk_is_one_clear_error_and_the_run_resumes(tmp_path, monkeypatch):
    import errno

    import drl_nav.agents.checkpoint as checkpoint
    from drl_nav.agents.trainer import RunStorageError
    from drl_nav.config import UserError

    run = tmp_path / "run"
    train(*toy_configs(epochs=1), make_env, str(run))
    real_save = torch.save

    def full_disk(payload, stream):
        real_save(payload, stream)
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(checkpoint.torch, "save", full_disk)
    with pytest.raises(RunStorageError, match="No space left on device.*last.pt.*--resume") as caught:
        train(*toy_configs(epochs=2), make_env, str(run), resume=True)
    assert isinstance(caught.value, UserError)
    monkeypatch.setattr(checkpoint.torch, "save", real_save)
    assert load_checkpoint(str(run / "checkpoints" / "last.pt"))["extra"]["trainer"]["epoch"] == 1
    assert not [p for p in os.listdir(str(run / "checkpoints")) if p.endswith(".tmp")]
    assert len(train(*toy_configs(epochs=2), make_env, str(run), resume=True).rows) == 2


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
