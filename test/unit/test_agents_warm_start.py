"""TrainerConfig.init_from: a run whose networks start from another run's checkpoint (the generalist warm start)."""
from __future__ import annotations

import hashlib

import pytest
import torch
import yaml

from drl_nav.agents import AgentConfig, TrainerConfig, train
from drl_nav.agents.checkpoint import load_checkpoint
from drl_nav.agents.td3 import TD3
from drl_nav.checkpoint_paths import CheckpointError
from toy_env import PointGoalEnv

SMALL = dict(hidden_sizes=(16, 16), gru_hidden=8, attention_size=8, batch_size=16)
NETWORKS = ("actor", "critic", "actor_target", "critic_target")


pytestmark = pytest.mark.usefixtures("one_torch_thread")  # test/conftest.py


def saved_learner(tmp_path, agent="gru_attention_td3", seed=1, **overrides):
    learner = TD3(AgentConfig(agent=agent, history_length=8, **dict(SMALL, **overrides)), 24, 2, seed)
    path = str(tmp_path / ("%s_%d.pt" % (agent, seed)))
    learner.save(path)
    return learner, path


def assert_same_networks(a, b):
    for name in NETWORKS:
        for key, value in getattr(a, name).state_dict().items():
            assert torch.equal(value, getattr(b, name).state_dict()[key]), (name, key)


def test_warm_start_takes_the_networks_and_leaves_the_optimizers_fresh(tmp_path):
    source, path = saved_learner(tmp_path)
    learner = TD3(AgentConfig(agent="gru_attention_td3", history_length=16, **SMALL), 24, 2, seed=2)
    learner.warm_start(path)  # another history length: the encoders' weights do not depend on it
    assert_same_networks(source, learner)
    assert learner.total_it == 0 and not learner.critic_optimizer.state and not learner.actor_optimizer.state


@pytest.mark.parametrize("agent, overrides, named", [("gru_td3", {}, "gru_attention_td3"),
                                                     ("gru_attention_td3", {"gru_hidden": 16}, "gru_hidden")])
def test_warm_start_from_another_agent_or_architecture_is_refused_by_name(tmp_path, agent, overrides, named):
    _, path = saved_learner(tmp_path)
    learner = TD3(AgentConfig(agent=agent, **dict(SMALL, **overrides)), 24, 2, seed=2)
    with pytest.raises(CheckpointError, match=named):
        learner.warm_start(path)


def test_a_run_with_init_from_starts_there_records_it_and_resumes_without_it(tmp_path):
    source, path = saved_learner(tmp_path, agent="gru_td3")
    agent = AgentConfig(agent="gru_td3", start_steps=10_000, buffer_size=2000, **SMALL)  # no update: weights kept

    def trainer(epochs):
        return TrainerConfig(epochs=epochs, steps_per_epoch=60, eval_episodes=1, select_episodes=0, progress=False,
                             init_from=str(tmp_path / "{agent}_1.pt"))

    run = tmp_path / "run"
    with pytest.warns(UserWarning, match="init_from policy"):
        train(agent, trainer(1), lambda: PointGoalEnv(max_steps=20), str(run))
    assert_same_networks(source, TD3.from_checkpoint(str(run / "checkpoints" / "last.pt")))
    recorded = yaml.safe_load((run / "config.yaml").read_text())["init_checkpoint"]
    with open(path, "rb") as handle:
        assert recorded == {"path": path, "sha256": hashlib.sha256(handle.read()).hexdigest()}

    (tmp_path / "gru_td3_1.pt").unlink()  # a resume reads last.pt only: the init checkpoint is not needed
    with pytest.warns(UserWarning):
        train(agent, trainer(2), lambda: PointGoalEnv(max_steps=20), str(run), resume=True)
    assert load_checkpoint(str(run / "checkpoints" / "last.pt"))["extra"]["trainer"]["epoch"] == 2
    assert_same_networks(source, TD3.from_checkpoint(str(run / "checkpoints" / "last.pt")))
    # config.yaml still says what the run started from (the resume took it from last.pt)
    assert yaml.safe_load((run / "config.yaml").read_text())["init_checkpoint"] == recorded


def test_a_missing_init_checkpoint_is_a_clear_error(tmp_path):
    agent = AgentConfig(agent="td3", start_steps=10, buffer_size=500, **SMALL)
    trainer = TrainerConfig(epochs=1, steps_per_epoch=20, eval_episodes=1, select_episodes=0, progress=False,
                            init_from=str(tmp_path / "nowhere" / "{agent}"))
    with pytest.raises(CheckpointError, match="trainer.init_from .*nowhere/td3"):
        train(agent, trainer, lambda: PointGoalEnv(max_steps=20), str(tmp_path / "run"))


def test_train_init_from_fine_tunes_a_shipped_model_and_names_a_missing_one(tmp_path):
    import subprocess
    import sys

    from ros_fixtures import REPO_ROOT

    def train_cli(*extra):
        return subprocess.run([sys.executable, "-m", "drl_nav", "train", "--agent", "td3", "--epochs", "1",
                               "--epoch-steps", "50", "--no-progress", "--out", str(tmp_path / extra[0])]
                              + list(extra[1:]), cwd=str(REPO_ROOT), capture_output=True, text=True, timeout=300)

    done = train_cli("tuned", "--init-from", "{agent}")  # the shipped paper TD3
    assert done.returncode == 0, done.stderr[-2000:]
    recorded = yaml.safe_load((tmp_path / "tuned" / "config.yaml").read_text())["init_checkpoint"]
    assert recorded["path"] == "models/td3/checkpoints/best.pt"
    refused = train_cli("missing", "--init-from", str(tmp_path / "no_such_model"))
    assert refused.returncode == 1 and "trainer.init_from" in refused.stderr
    assert "Traceback" not in refused.stderr and len(refused.stderr.strip().splitlines()) == 1, refused.stderr
