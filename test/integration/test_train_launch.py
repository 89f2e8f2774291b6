"""Training over ROS: train.launch runs world (lockstep) + gazebo_env + agent_node in train mode to the end."""
from __future__ import annotations

import csv

import pytest

pytestmark = pytest.mark.ros


def test_train_launch_trains_one_short_epoch_and_ends(roscore, tmp_path):
    out = tmp_path / "run"
    launch = roscore.launch("train.launch", {
        "agent": "gru_attention_td3", "seed": 3, "epochs": 1, "epoch_steps": 2200, "eval_episodes": 2,
        "out": str(out),
    })
    code = launch.wait(timeout=240)
    assert code == 0, launch.output()[-4000:]
    rows = list(csv.DictReader(open(out / "log.csv")))
    assert len(rows) == 1 and int(rows[0]["env_steps"]) >= 2200
    assert float(rows[0]["updates"]) >= 150  # updates start after the 2000 random start steps
    assert (out / "checkpoints" / "best.pt").is_file() and (out / "config.yaml").is_file()
    from drl_nav.agents.policy import HistoryPolicy

    policy = HistoryPolicy.from_checkpoint(str(out / "checkpoints" / "best.pt"), "gru_attention_td3")
    assert policy.learner.history_length == 8
