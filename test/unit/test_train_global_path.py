"""Training along a global route (a recipe's global_path: section): the state follows the route in training as
in evaluation, the run records it, resumes with it, and its model is refused where it would run without one."""
from __future__ import annotations

import pytest
import torch
import yaml

from drl_nav.checkpoint_paths import CheckpointError
from drl_nav.config import ConfigError
from drl_nav.env.global_path import GlobalPathConfig
from drl_nav.env.world_mix import WorldMixEnv
from drl_nav.training import train_from_cli


def recipe_file(tmp_path, async_evaluation=False, **sections):
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text(yaml.safe_dump(dict({
        "agent": {"start_steps": 20, "batch_size": 8, "history_length": 4},
        "trainer": {"eval_episodes": 1, "select_episodes": 0, "async_evaluation": async_evaluation},
        "env": {"max_steps": 30},
        "worlds": {"families": {"maze": {"weight": 1.0}}}}, **sections)))
    return str(recipe)


def test_a_world_mix_steers_every_world_s_state_along_the_route():
    plain = WorldMixEnv.from_recipe({"families": {"maze": {}}}, seed=3)
    routed = WorldMixEnv.from_recipe({"families": {"maze": {}}}, seed=3, global_path=GlobalPathConfig(use_map=False))
    state, _ = plain.reset()
    routed_state, _ = routed.reset()
    assert routed._env.global_path is not None and not routed._env.global_path.config.use_map
    assert plain.episode.goal == routed.episode.goal
    assert routed_state[:20].tolist() == state[:20].tolist()  # the same laser sectors
    route = routed._env.global_path.route(routed.episode.start.x, routed.episode.start.y)
    assert len(route) > 2  # a route to follow, whose waypoint the goal components point at


def test_a_recipe_s_global_path_trains_along_it_records_it_and_resumes(tmp_path):
    run = dict(agent="td3", world=None, seed=0, out=str(tmp_path / "run"), epoch_steps=40, progress=False,
               config_path=recipe_file(tmp_path, async_evaluation=True,
                                       global_path={"use_map": False, "lookahead": 1.5}))
    train_from_cli(epochs=1, **run)
    stored = yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())
    assert stored["global_path"]["use_map"] is False and stored["global_path"]["lookahead"] == 1.5
    assert len(train_from_cli(epochs=2, resume=True, **run).rows) == 2
    other = dict(run, config_path=recipe_file(tmp_path, async_evaluation=True, global_path={"use_map": True}))
    with pytest.raises(CheckpointError, match="global_path.use_map expected True found False"):
        train_from_cli(epochs=3, resume=True, **other)
    with pytest.raises(ConfigError, match="global_path.*lookahed"):
        train_from_cli(epochs=1, **dict(run, out=str(tmp_path / "x"),
                                         config_path=recipe_file(tmp_path, global_path={"lookahed": 2.0})))


def test_a_run_from_before_the_section_existed_resumes_without_a_route(tmp_path):
    run = dict(agent="td3", world=None, seed=0, out=str(tmp_path / "run"), epoch_steps=40, progress=False,
               config_path=recipe_file(tmp_path))
    train_from_cli(epochs=1, **run)
    last = tmp_path / "run" / "checkpoints" / "last.pt"
    payload = torch.load(str(last), weights_only=False)
    assert "global_path" not in payload["extra"]["trainer"]["run_config"]  # as older versions wrote it
    assert len(train_from_cli(epochs=2, resume=True, **run).rows) == 2
    routed = dict(run, config_path=recipe_file(tmp_path, global_path={"use_map": False}))
    with pytest.raises(CheckpointError, match="global_path"):
        train_from_cli(epochs=3, resume=True, **routed)


def test_a_model_trained_along_a_route_is_refused_without_one(tmp_path):
    from drl_nav.eval.evaluate import evaluate

    run = dict(agent="td3", world=None, seed=0, out=str(tmp_path / "run"), epoch_steps=40, progress=False,
               config_path=recipe_file(tmp_path, global_path={"use_map": False}))
    train_from_cli(epochs=1, **run)
    common = dict(worlds="test2", episodes=1, max_steps=5, figures=False, print_table=False, progress=False,
                  baseline=False)
    with pytest.raises(ConfigError, match="trained along a global path \\(scan\\).*--global-path scan"):
        evaluate([str(tmp_path / "run")], out=str(tmp_path / "eval"), **common)
    metrics = evaluate([str(tmp_path / "run")], out=str(tmp_path / "eval2"),
                       global_path=GlobalPathConfig(use_map=False), **common)
    assert metrics  # played
