"""The training loop on a toy env: determinism, exact resume, run-directory files, a learning smoke test."""
from __future__ import annotations

import io
import math
import os
import re

import numpy as np
import pytest
import torch
import yaml

from drl_nav.agents import TD3, AgentConfig, HistoryPolicy, Trainer, TrainerConfig, evaluate, train
from drl_nav.agents.checkpoint import CheckpointError, load_checkpoint
from drl_nav.agents.runlog import LOG_COLUMNS, WALL_TIME_COLUMNS, ProgressBar, read_log_csv
from drl_nav.agents.trainer import TrainingWarning, best_row, has_selection, selection_score
from toy_env import PointGoalEnv

SMALL = dict(hidden_sizes=(32, 32), gru_hidden=16, attention_size=8, history_length=4, batch_size=16)


pytestmark = pytest.mark.usefixtures("one_torch_thread")  # test/conftest.py


def make_env() -> PointGoalEnv:
    return PointGoalEnv(max_steps=40)


def configs(agent: str = "gru_attention_td3", epochs: int = 1, steps: int = 1000, **trainer):
    agent_config = AgentConfig(agent=agent, start_steps=200, buffer_size=5000, **SMALL)
    trainer.setdefault("select_episodes", 2)
    trainer_config = TrainerConfig(epochs=epochs, steps_per_epoch=steps, eval_episodes=2, progress=False, **trainer)
    return agent_config, trainer_config


@pytest.mark.slow
def test_same_seed_gives_identical_transitions_and_losses(tmp_path):
    runs = []
    for name in ("a", "b"):
        trainer = Trainer(*configs(), make_env, str(tmp_path / name))
        trainer.run()
        runs.append(trainer)
    first, second = runs
    state_a, state_b = first.replay.state_dict(), second.replay.state_dict()
    assert state_a["total_added"] == 1000
    for key in ("obs", "action", "reward", "next_obs", "terminated", "truncated", "episode_step"):
        np.testing.assert_array_equal(state_a[key], state_b[key])
    assert len(first.epoch_updates) == 801
    np.testing.assert_array_equal(np.array(first.epoch_updates), np.array(second.epoch_updates))
    other = Trainer(*configs(steps=300, seed=1), make_env, str(tmp_path / "c"))
    other.run()
    assert not np.array_equal(other.replay.state_dict()["action"], state_a["action"][:300])


def strip_wall_time(rows):
    return [{k: v for k, v in row.items() if k not in WALL_TIME_COLUMNS} for row in rows]


@pytest.mark.parametrize("agent", ["td3", "gru_attention_td3"])
def test_resumed_run_equals_uninterrupted_run(tmp_path, agent):
    full = train(*configs(agent, epochs=3, steps=250), make_env, str(tmp_path / "full"))
    run_dir = str(tmp_path / "resumed")
    train(*configs(agent, epochs=2, steps=250), make_env, run_dir)
    resumed = train(*configs(agent, epochs=3, steps=250), make_env, run_dir, resume=True)
    assert strip_wall_time(read_log_csv(os.path.join(run_dir, "log.csv"))) == strip_wall_time(
        read_log_csv(os.path.join(str(tmp_path / "full"), "log.csv")))
    assert len(resumed.rows) == 3
    for a, b in zip(full.learner.state_dict()["critic"].values(), resumed.learner.state_dict()["critic"].values()):
        assert torch.equal(a, b)
    for a, b in zip(full.learner.actor.parameters(), resumed.learner.actor.parameters()):
        assert torch.equal(a, b)
    np.testing.assert_array_equal(full.replay.state_dict()["obs"], resumed.replay.state_dict()["obs"])


def test_resume_refuses_changed_hyperparameters(tmp_path):
    run_dir = str(tmp_path / "run")
    train(*configs("td3", epochs=1, steps=250), make_env, run_dir)
    agent_config, trainer_config = configs("td3", epochs=2, steps=300)
    with pytest.raises(CheckpointError, match="trainer.steps_per_epoch expected 300 found 250"):
        train(agent_config, trainer_config, make_env, run_dir, resume=True)


def test_resume_refuses_another_env_or_world_and_keeps_the_rest_of_the_config(tmp_path):
    """The env and the world are the run's too: a resume on others would mix two trainings under one config."""
    run_dir = str(tmp_path / "run")
    extra = {"world": "train", "env": {"max_steps": None, "v_max": 1.0}, "sim": {"robot": {"radius": 0.2}},
             "env_overrides": {}, "commit": "aaa"}
    train(*configs("td3", epochs=1, steps=250), make_env, run_dir, extra_config=extra)
    changed = [(dict(extra, env={"max_steps": 50, "v_max": 1.0}), "env.max_steps expected 50 found None"),
               (dict(extra, world="test1"), "world expected 'test1' found 'train'"),
               (dict(extra, worlds={"families": {}}), "worlds expected {...} found (absent)")]
    for other, named in changed:
        with pytest.raises(CheckpointError, match=re.escape(named)):
            train(*configs("td3", epochs=2, steps=250), make_env, run_dir, resume=True, extra_config=other)
    # Another commit, or the same env written as overrides, is the same run.
    train(*configs("td3", epochs=2, steps=250), make_env, run_dir, resume=True,
          extra_config=dict(extra, commit="bbb", env_overrides={"max_steps": None}))
    with open(os.path.join(run_dir, "config.yaml")) as stream:
        assert yaml.safe_load(stream)["commit"] == "bbb"


def test_threads_beyond_the_cores_or_another_thread_count_on_resume_warn(tmp_path, monkeypatch):
    """64 threads on 2 cores trained 7 times slower; another count changes the sums' last bits, so a resume with it
    is no longer the uninterrupted run."""
    import drl_nav.agents.learning_core as learning_core

    monkeypatch.setattr(learning_core, "available_cores", lambda: 1, raising=False)
    run_dir = str(tmp_path / "run")
    with pytest.warns(TrainingWarning, match="torch_threads = 2 is more than the 1 CPU cores"):
        train(*configs("td3", epochs=1, steps=250, torch_threads=2), make_env, run_dir)
    monkeypatch.setattr(learning_core, "available_cores", lambda: 2, raising=False)
    with pytest.warns(TrainingWarning, match="torch_threads = 1 where it trained with 2.*no longer bit for bit"):
        train(*configs("td3", epochs=2, steps=250, torch_threads=1), make_env, run_dir, resume=True)


def test_run_directory_holds_config_log_and_checkpoints(tmp_path):
    run_dir = str(tmp_path / "run")
    result = train(*configs("td3", epochs=2, steps=300), make_env, run_dir, extra_config={"env": {"k": 1}})
    with open(os.path.join(run_dir, "config.yaml")) as stream:
        config = yaml.safe_load(stream)
    assert config["agent"]["agent"] == "td3" and config["trainer"]["steps_per_epoch"] == 300
    assert config["agent"]["hidden_sizes"] == [32, 32] and config["env"] == {"k": 1}
    rows = read_log_csv(os.path.join(run_dir, "log.csv"))
    assert [r["epoch"] for r in rows] == ["1", "2"] and list(rows[0]) == list(LOG_COLUMNS)
    assert rows[1]["env_steps"] == "600" and int(rows[1]["updates"]) == 401
    for row in result.rows:
        assert math.isclose(row["success_rate"] + row["collision_rate"] + row["timeout_rate"], 1.0)
    assert sorted(os.listdir(os.path.join(run_dir, "checkpoints"))) == ["best.pt", "last.pt"]


def test_values_that_do_not_apply_are_empty_cells_not_nan(tmp_path):
    """Within start_steps no update runs (no losses) and without selection episodes there is no select_*."""
    run_dir = str(tmp_path / "run")
    with pytest.warns(TrainingWarning):
        train(*configs("td3", epochs=1, steps=100, select_episodes=0), make_env, run_dir)
    with open(os.path.join(run_dir, "log.csv")) as stream:
        assert "nan" not in stream.read()
    row = read_log_csv(os.path.join(run_dir, "log.csv"))[0]
    assert row["updates"] == "0" and tuple(row) == LOG_COLUMNS
    empty = {"mean_q", "critic_loss", "actor_loss", "select_success_rate", "select_return"}
    assert {k for k, v in row.items() if v == ""} == empty
    assert not has_selection(row)


def test_progress_bar_redraws_one_line():
    stream = io.StringIO()
    bar = ProgressBar(1000, stream=stream, min_interval_s=0.0, interactive=True)
    bar.update(1, 2, 500, 0.25, float("nan"))
    bar.update(2, 2, 1000, 0.5, 3.0)
    bar.close()
    text = stream.getvalue()
    assert text.count("\r") == 2 and text.endswith("\n") and "\n" not in text[:-1]
    assert "epoch 2/2 step 1000/1000 success 0.50 R_epoch 3.00" in text and "R_epoch -" in text


@pytest.mark.slow
def test_learning_smoke_on_the_toy_env(tmp_path):
    agent_config = AgentConfig(agent="td3", start_steps=500, batch_size=64, hidden_sizes=(64, 64))
    trainer_config = TrainerConfig(epochs=4, steps_per_epoch=1000, eval_episodes=10, select_episodes=10,
                                   progress=False)
    untrained = evaluate(HistoryPolicy(TD3(agent_config, seed=trainer_config.seed)), make_env(),
                         trainer_config.eval_episodes, trainer_config.eval_seed)
    rows = train(agent_config, trainer_config, make_env, str(tmp_path / "run")).rows
    assert rows[-1]["success_rate"] >= 0.6 > untrained.rates()["success_rate"]
    assert rows[-1]["R_epoch"] > untrained.mean_return + 5.0


def test_best_checkpoint_is_chosen_on_the_selection_episodes(tmp_path):
    run = str(tmp_path / "run")
    rows = train(*configs(agent="td3", epochs=3, steps=400, select_episodes=4), make_env, run).rows
    assert all(0.0 <= r["select_success_rate"] <= 1.0 and np.isfinite(r["select_return"]) for r in rows)
    best = load_checkpoint(os.path.join(run, "checkpoints", "best.pt"))["extra"]
    assert best["epoch"] == best_row(rows)["epoch"] == max(rows, key=selection_score)["epoch"]
    logged = read_log_csv(os.path.join(run, "log.csv"))
    assert best_row(logged)["epoch"] == str(best["epoch"])
    scores = [r["select_success_rate"] * 1e7 + r["select_return"] for r in rows]
    assert selection_score(rows[0]) == scores[0]


def test_selection_episodes_do_not_change_what_is_trained(tmp_path):
    runs = [Trainer(*configs(agent="td3", epochs=2, steps=300, select_episodes=n), make_env, str(tmp_path / str(n)))
            for n in (0, 3)]
    for trainer in runs:
        trainer.run()
    np.testing.assert_array_equal(runs[0].replay.state_dict()["action"], runs[1].replay.state_dict()["action"])
    np.testing.assert_array_equal(np.array(runs[0].epoch_updates), np.array(runs[1].epoch_updates))
    assert np.isnan(runs[0].rows[-1]["select_success_rate"]) and not has_selection(runs[0].rows[-1])


def test_resuming_with_selection_episodes_chooses_best_afresh(tmp_path):
    run = str(tmp_path / "run")
    train(*configs(agent="td3", epochs=1, steps=300, select_episodes=0), make_env, run)
    rows = train(*configs(agent="td3", epochs=2, steps=300, select_episodes=3), make_env, run, resume=True).rows
    assert not has_selection(rows[0]) and has_selection(rows[1])
    assert load_checkpoint(os.path.join(run, "checkpoints", "best.pt"))["extra"]["epoch"] == 2
    assert best_row(rows)["epoch"] == 2


def test_online_trainer_reads_turn_rates_at_the_env_omega_max(tmp_path):
    """Over ROS the turn-change term converts the state's omega back to rad/s with gazebo_env's omega_max."""
    from drl_nav.agents.online import OnlineTrainer

    config = TrainerConfig(turn_change_penalty=1.0, proximity_penalty=0.0, progress_shaping=0.0)
    rewards = {}
    for omega_max in (1.0, 0.5):
        trainer = OnlineTrainer(AgentConfig(), config, str(tmp_path / str(omega_max)), omega_max=omega_max)
        assert trainer.training_reward.omega_max == omega_max
        before, after = np.full(24, 0.5, np.float32), np.full(24, 0.5, np.float32)
        after[-1] = 1.0  # omega from 0 to omega_max
        rewards[omega_max] = trainer.training_reward(0.0, False, 1.0, 1.0, after, before)
    assert rewards[1.0] == pytest.approx(-1.0) and rewards[0.5] == pytest.approx(-0.5)


def test_td3_training_does_not_depend_on_the_history_length(tmp_path):
    """config/generalist_history32.yaml changes only history_length: TD3's runs equal the recipe's."""
    runs = []
    for length in (4, 32):
        agent_config, trainer_config = configs(agent="td3", steps=400)
        agent_config = AgentConfig(**dict(vars(agent_config), history_length=length))
        trainer = Trainer(agent_config, trainer_config, make_env, str(tmp_path / str(length)))
        trainer.run()
        runs.append(trainer)
    short, long = (run.replay.state_dict() for run in runs)
    for key in ("obs", "action", "reward"):
        np.testing.assert_array_equal(short[key], long[key])
    np.testing.assert_array_equal(np.array(runs[0].epoch_updates), np.array(runs[1].epoch_updates))


def test_config_yaml_lists_the_commit_of_each_piece_and_a_finished_run_resumed_keeps_it(tmp_path):
    run_dir = str(tmp_path / "run")
    extra = {"world": "train", "env": {}, "env_overrides": {}, "commit": "aaa"}

    def commits():
        with open(os.path.join(run_dir, "config.yaml")) as stream:
            stored = yaml.safe_load(stream)
        return stored["commit"], stored["commits"]

    train(*configs("td3", epochs=1, steps=250), make_env, run_dir, extra_config=extra)
    assert commits() == ("aaa", [{"from_epoch": 1, "commit": "aaa"}])
    train(*configs("td3", epochs=2, steps=250), make_env, run_dir, resume=True, extra_config=dict(extra, commit="bbb"))
    train(*configs("td3", epochs=3, steps=250), make_env, run_dir, resume=True, extra_config=dict(extra, commit="bbb"))
    pieces = [{"from_epoch": 1, "commit": "aaa"}, {"from_epoch": 2, "commit": "bbb"}]
    assert commits() == ("bbb", pieces)
    # Resuming the finished run trains nothing, so its config.yaml still names the commits that trained it.
    train(*configs("td3", epochs=3, steps=250), make_env, run_dir, resume=True, extra_config=dict(extra, commit="ccc"))
    assert commits() == ("bbb", pieces)
