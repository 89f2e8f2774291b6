"""The one learning core: the in-process loop and the online (ROS) trainer share it; async evaluation equals the
in-line one; the online trainer resumes exactly; per-world-family success columns."""
from __future__ import annotations

import os

import numpy as np
import pytest
import torch

from drl_nav.agents import AgentConfig, TrainerConfig, train
from drl_nav.agents.checkpoint import load_checkpoint
from drl_nav.agents.online import OnlineTrainer
from drl_nav.agents.runlog import WALL_TIME_COLUMNS, read_log_csv
from toy_env import PointGoalEnv

SMALL = dict(hidden_sizes=(32, 32), gru_hidden=16, attention_size=8, history_length=4, batch_size=16)


pytestmark = pytest.mark.usefixtures("one_torch_thread")  # test/conftest.py


def make_env() -> PointGoalEnv:
    return PointGoalEnv(max_steps=40)


def configs(agent="gru_td3", epochs=3, steps=250, **trainer):
    trainer.setdefault("select_episodes", 3)
    return (AgentConfig(agent=agent, start_steps=100, buffer_size=5000, **SMALL),
            TrainerConfig(epochs=epochs, steps_per_epoch=steps, eval_episodes=2, progress=False, **trainer))


def strip(rows):
    return [{k: v for k, v in row.items() if k not in WALL_TIME_COLUMNS} for row in rows]


def networks(path):
    learner = load_checkpoint(path)["learner"]
    return {net: learner[net] for net in ("actor", "critic", "actor_target", "critic_target")}


def assert_same_networks(a, b):
    for net in a:
        for key in a[net]:
            assert torch.equal(a[net][key], b[net][key]), (net, key)


@pytest.mark.slow
def test_evaluation_in_a_worker_process_gives_the_same_rows_and_checkpoints(tmp_path):
    inline = train(*configs(), make_env, str(tmp_path / "inline"))
    overlapped = train(*configs(async_evaluation=True), make_env, str(tmp_path / "async"))
    assert strip(overlapped.rows) == strip(inline.rows) and len(inline.rows) == 3
    assert strip(read_log_csv(str(tmp_path / "async" / "log.csv"))) == strip(
        read_log_csv(str(tmp_path / "inline" / "log.csv")))
    for name in ("best.pt", "last.pt"):
        a = load_checkpoint(str(tmp_path / "inline" / "checkpoints" / name))
        b = load_checkpoint(str(tmp_path / "async" / "checkpoints" / name))
        assert_same_networks(networks(str(tmp_path / "inline" / "checkpoints" / name)),
                             networks(str(tmp_path / "async" / "checkpoints" / name)))
        if name == "best.pt":
            assert a["extra"] == b["extra"]
    assert load_checkpoint(str(tmp_path / "async" / "checkpoints" / "last.pt"))["extra"]["trainer"].get(
        "pending_row") is None


@pytest.mark.slow
def test_async_run_killed_with_an_evaluation_pending_resumes_exactly(tmp_path):
    """last.pt of an async run holds the epoch whose evaluation was running; a resume plays it again."""
    full = train(*configs(epochs=3, async_evaluation=True), make_env, str(tmp_path / "full"))
    run = str(tmp_path / "cut")
    train(*configs(epochs=2, async_evaluation=True), make_env, run)
    # What a kill during epoch 2's evaluation leaves: last.pt of epoch 2 with its row still pending.
    payload = load_checkpoint(os.path.join(run, "checkpoints", "last.pt"))
    state = payload["extra"]["trainer"]
    state["pending_row"] = {k: v for k, v in state["rows"][-1].items()
                            if k not in ("R_epoch", "success_rate", "collision_rate", "timeout_rate",
                                         "eval_episode_length", "select_success_rate", "select_return")}
    state["rows"] = state["rows"][:-1]
    from drl_nav.agents.checkpoint import save_atomic

    save_atomic(payload, os.path.join(run, "checkpoints", "last.pt"))
    resumed = train(*configs(epochs=3), make_env, run, resume=True)
    assert strip(resumed.rows) == strip(full.rows)
    assert_same_networks(networks(os.path.join(run, "checkpoints", "best.pt")),
                         networks(str(tmp_path / "full" / "checkpoints" / "best.pt")))


class OnlineDriver:
    """Feeds an OnlineTrainer from the toy env the way gazebo_env does; each episode's seed follows from the
    trainer's restored counters, so a resumed drive sees the episodes an uninterrupted one would."""

    def __init__(self, trainer: OnlineTrainer) -> None:
        self.trainer, self.env = trainer, make_env()

    def run(self) -> None:
        t = self.trainer
        while not t.done:
            seed = t.env_steps * 100 + len(t.core.rows) * 10 + len(t._evaluation.returns) + len(t._selection.returns)
            obs, _ = self.env.reset(seed=seed)
            action = t.start(obs, self.env._goal_distance())
            while action is not None:
                obs, reward, terminated, truncated, info = self.env.step(action)
                action = t.step(obs, self.env._goal_distance(), reward,
                                terminated, truncated, info.get("outcome", "timeout"))


def online(tmp_path, name, epochs, resume=False):
    agent_config, trainer_config = configs(epochs=epochs, proximity_penalty=0.0)
    trainer = OnlineTrainer(agent_config, trainer_config, str(tmp_path / name), resume=resume)
    OnlineDriver(trainer).run()
    return trainer


def test_online_trainer_resumes_exactly_and_chooses_best_on_the_selection_episodes(tmp_path):
    full = online(tmp_path, "full", 3)
    online(tmp_path, "cut", 2)
    resumed = online(tmp_path, "cut", 3, resume=True)
    assert len(resumed.rows) == 3 and strip(resumed.rows) == strip(full.rows)
    assert all(0.0 <= r["select_success_rate"] <= 1.0 for r in full.rows)
    assert all(np.isfinite(r["env_steps_per_s"]) and np.isfinite(r["eval_episode_length"]) for r in full.rows)
    last = load_checkpoint(str(tmp_path / "cut" / "checkpoints" / "last.pt"))["extra"]
    assert last["replay"] is not None and last["trainer"]["env_steps"] == full.env_steps
    assert_same_networks(networks(str(tmp_path / "cut" / "checkpoints" / "last.pt")),
                         networks(str(tmp_path / "full" / "checkpoints" / "last.pt")))
    from drl_nav.agents.trainer import best_row

    best = load_checkpoint(str(tmp_path / "full" / "checkpoints" / "best.pt"))["extra"]
    assert best["epoch"] == best_row(full.rows)["epoch"]


class FamilyEnv(PointGoalEnv):
    """The toy env whose episodes alternate between two named world families."""

    def reset(self, seed=None):
        self._family = "open" if (seed or 0) % 2 == 0 else "maze"
        return super().reset(seed=seed)

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        return obs, reward, terminated, truncated, dict(info, world_family=self._family)


def test_rows_get_a_success_column_per_world_family(tmp_path):
    rows = train(*configs(agent="td3", epochs=1, steps=200, select_episodes=4), lambda: FamilyEnv(max_steps=40),
                 str(tmp_path / "run")).rows
    assert {"success_open", "success_maze"} <= set(rows[0])
    logged = read_log_csv(str(tmp_path / "run" / "log.csv"))
    assert list(logged[0])[-2:] == ["success_maze", "success_open"]
    assert 0.0 <= float(logged[0]["success_open"]) <= 1.0
    plain = train(*configs(agent="td3", epochs=1, steps=200), make_env, str(tmp_path / "plain")).rows
    assert not [k for k in plain[0] if k.startswith("success_") and k != "success_rate"]
