"""The shipped policies in models/<agent>/ still behave as their MANIFEST says (a stale model is caught)."""
from __future__ import annotations

import os

import pytest
import torch
import yaml

from drl_nav.agents.policy import HistoryPolicy
from drl_nav.agents.rollout import evaluate
from drl_nav.env import NavEnv
from drl_nav.eval.episodes.policies import checkpoint_global_path
from drl_nav.training import recipe_global_path
from ros_fixtures import REPO_ROOT

MODELS = REPO_ROOT / "models"
AGENTS = ("td3", "gru_td3", "gru_attention_td3")
TRACKS = ("generalist", "generalist_scan_route")
MODEL_DIRS = AGENTS + tuple("%s/%s" % (track, agent) for track in TRACKS for agent in AGENTS
                            if (MODELS / track / agent).is_dir())
"""The paper track's models and those of the other tracks that are shipped (models/<track>/<agent>)."""
TOLERANCE = 0.10  # success-rate points: the same seeds give the same episodes, so only code changes move it


def shipped(model):
    folder = MODELS / model
    if not (folder / "MANIFEST").is_file():
        pytest.skip("no shipped model %s yet" % model)
    return folder


@pytest.mark.parametrize("model", MODEL_DIRS)
def test_shipped_model_has_everything_a_user_needs(model):
    folder, agent = shipped(model), model.split("/")[-1]
    for name in ("checkpoints/best.pt", "config.yaml", "log.csv", "MANIFEST"):
        assert (folder / name).is_file(), name
    manifest = yaml.safe_load((folder / "MANIFEST").read_text())
    for key in ("train_command", "seed", "commit", "wall_time_s", "test1_success_20", "train_success_20"):
        assert key in manifest, key
    assert manifest["agent"] == agent and "--agent %s" % agent in manifest["train_command"]
    assert os.path.getsize(folder / "checkpoints" / "best.pt") < 2_000_000


@pytest.mark.parametrize("model", MODEL_DIRS)
def test_shipped_model_reproduces_its_manifest_success_on_test1(model):
    folder, agent = shipped(model), model.split("/")[-1]
    manifest = yaml.safe_load((folder / "MANIFEST").read_text())
    torch.set_num_threads(1)
    policy = HistoryPolicy.from_checkpoint(str(folder / "checkpoints" / "best.pt"), agent)
    first = int(str(manifest["test1_success_seeds"]).split("..")[0])
    # Along the route it was trained along, if any, as tools/ship_model.py measured it.
    route = recipe_global_path({"global_path": checkpoint_global_path(str(folder / "checkpoints" / "best.pt"))})
    assert (route is None) == ("global_path" not in manifest)
    result = evaluate(policy, NavEnv.from_world("test1", seed=first, global_path=route), 20, first)
    assert abs(result.rates()["success_rate"] - manifest["test1_success_20"]) <= TOLERANCE
