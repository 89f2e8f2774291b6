"""make demo's generalist stage: the paper models and the generalists in a validation office world, or a clear skip."""
from __future__ import annotations

import json
import os
import shutil

from drl_nav.demo_generalist import DEMO_FAMILY, run_generalist_demo, shipped_generalists
from drl_nav.eval.suites.generalization import validation_world_seeds
from drl_nav.sim.families import TRAINING_SEEDS
from ros_fixtures import REPO_ROOT


def test_without_a_generalist_the_stage_says_so_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "generalist"
    assert run_generalist_demo(str(out), generalist=str(tmp_path / "missing")) is None
    assert "no generalist model" in capsys.readouterr().out
    assert not out.exists()


def test_the_paper_model_and_the_generalist_play_the_same_validation_world(tmp_path):
    generalist = tmp_path / "models" / "generalist" / "td3"  # a stand-in: any checkpoint of the agent
    shutil.copytree(os.path.join(REPO_ROOT, "models", "td3"), str(generalist))
    out = tmp_path / "demo"
    metrics = run_generalist_demo(str(out), generalist=str(generalist), episodes=2, jobs=1, max_steps=15)
    seed = validation_world_seeds(DEMO_FAMILY, 1)[0]
    assert seed not in TRAINING_SEEDS
    world = "%s_%d" % (DEMO_FAMILY, seed)
    assert set(metrics) == {"td3", "td3@generalist"}
    assert all(metrics[a][world]["n_episodes"] == 2 for a in metrics)
    assert (out / "worlds" / (world + ".yaml")).exists()
    assert (out / ("trajectories_%s.png" % world)).exists()  # both models on one map
    assert not list(out.glob("trajectories_td3_vs_gru_attention_td3_*"))  # two TD3s are not the paper's pair
    run = json.loads((out / "run.json").read_text())
    assert len(run["agents"]) == 2 and (out / "report.md").exists()
    assert os.path.samefile(run["agents"][0]["checkpoint"], os.path.join(REPO_ROOT, "models", "td3", "checkpoints",
                                                                         "best.pt"))  # the same agent's paper model


def test_by_default_every_shipped_generalist_plays_beside_its_paper_model(tmp_path):
    agents = shipped_generalists()
    assert "td3" in agents  # models/generalist/td3 is shipped
    metrics = run_generalist_demo(str(tmp_path / "demo"), episodes=1, jobs=1, max_steps=5)
    expected = set(agents) | {agent + "@generalist" for agent in agents}
    assert set(metrics) == expected
