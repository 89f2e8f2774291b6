"""The world mix's curriculum: stages laid over the mix's families, the stage rule, the worlds each stage draws,
and a training run that moves through its stages, logs them, evaluates on the full mix and resumes exactly."""
from __future__ import annotations

import csv

import pytest
import yaml

from drl_nav.config import ConfigError
from drl_nav.env.curriculum import CurriculumConfig, next_stage
from drl_nav.env.world_mix import WorldMixConfig, WorldMixEnv
from drl_nav.training import train_from_cli

SECTION = {
    "families": {"office": {"weight": 1.0}, "maze": {"weight": 1.0}},
    "curriculum": {
        "advance_at": 0.5, "patience": 2,
        "stages": [{"families": {"maze": {"weight": 0.0}, "office": {"size_range": [8, 10]}}},
                   {"families": {"office": {"size_range": [8, 14]}}}],
    },
}


def test_stages_lay_their_values_over_the_mix_and_round_trip():
    mix = WorldMixConfig.from_yaml(SECTION)
    first, second = mix.curriculum.stages
    assert [(f.name, f.weight) for f in first.families] == [("office", 1.0), ("maze", 0.0)]
    assert first.families[0].config.size_range == (8, 10) and second.families[0].config.size_range == (8, 14)
    assert second.families[1].weight == 1.0  # not changed by the stage: the mix's own
    assert mix.stage(0) is first and mix.stage(2) is mix and mix.stage(9) is mix
    assert WorldMixConfig.from_yaml(mix.to_dict()) == mix
    assert "curriculum" not in WorldMixConfig.from_yaml({"families": {"maze": {}}}).to_dict()


@pytest.mark.parametrize("curriculum, message", [
    ({"stages": []}, "at least one stage"),
    ({"stages": [{"families": {"pillars": {}}}]}, "'pillars' is not in worlds.families"),
    ({"stages": [{"famlies": {}}]}, "did you mean 'families'"),
    ({"stages": [{"families": {"office": {"door_width_range": [0.2, 0.9]}}}]}, "narrower than the robot"),
    ({"stages": [{}], "advance_at": 1.5}, r"advance_at must be a success rate in \[0, 1\]"),
    ({"stages": [{}], "patience": 0}, "patience must be an integer >= 1"),
    ({"stages": [{}], "advance": 0.5}, "did you mean 'advance_at'"),
])
def test_a_bad_curriculum_is_one_error_naming_its_key(curriculum, message):
    with pytest.raises(ConfigError, match=message):
        WorldMixEnv(WorldMixConfig.from_yaml({"families": {"office": {}, "maze": {}}, "curriculum": curriculum}))


def test_the_next_stage_needs_patience_epochs_in_a_row_at_advance_at_and_never_goes_back():
    curriculum = CurriculumConfig(stages=(WorldMixConfig(), WorldMixConfig()), advance_at=0.5, patience=2)
    assert next_stage([], curriculum) == 0
    assert next_stage([(0, 0.6), (0, 0.4), (0, 0.7)], curriculum) == 0  # not in a row
    assert next_stage([(0, 0.6), (0, 0.4), (0, 0.7), (0, 0.5)], curriculum) == 1
    assert next_stage([(0, 0.9), (0, 0.9), (1, 0.9), (1, ""), (1, 0.9)], curriculum) == 1  # no episode: below
    assert next_stage([(0, 0.9), (0, 0.9), (1, 0.9), (1, 0.9), (2, 0.0), (2, 0.0)], curriculum) == 2  # the last


def test_each_stage_draws_its_own_families_and_a_fresh_env_the_full_mix():
    env = WorldMixEnv(WorldMixConfig.from_yaml(SECTION), seed=0)
    assert env.stage == 2  # evaluation envs: the full mix
    env.set_stage(0)
    sizes = []
    for s in range(12):
        assert env.reset(seed=s)[1]["world_family"] == "office"
        sizes.append(max(env.world.grid.size_m))
    assert max(sizes) <= 10.0 + 1e-6
    env.set_stage(2)
    assert {env.reset(seed=s)[1]["world_family"] for s in range(12)} == {"office", "maze"}


def recipe(tmp_path, async_evaluation=False):
    path = tmp_path / "recipe.yaml"
    path.write_text(yaml.safe_dump({
        "agent": {"start_steps": 20, "batch_size": 8, "history_length": 4, "hidden_sizes": [16, 16]},
        "trainer": {"eval_episodes": 6, "select_episodes": 0, "async_evaluation": async_evaluation},
        "env": {"max_steps": 30},
        "worlds": dict(SECTION, curriculum=dict(SECTION["curriculum"], advance_at=0.0, patience=1)),
    }))
    return str(path)


def log(run):
    with open(run / "log.csv") as handle:
        return list(csv.DictReader(handle))


@pytest.mark.parametrize("async_evaluation", [False, True])
def test_training_moves_through_the_stages_logs_them_and_resumes_exactly(tmp_path, async_evaluation):
    """advance_at 0 and patience 1: every epoch advances, so epochs train in stages 0, 1, 2 (the full mix), 2;
    with the evaluation in a worker process, its rows lag the training by an epoch."""
    whole = tmp_path / "whole"
    train_from_cli(agent="td3", world=None, seed=0, out=str(whole), epochs=4, epoch_steps=40,
                   config_path=recipe(tmp_path, async_evaluation), progress=False)
    rows = log(whole)
    assert [r["curriculum_stage"] for r in rows] == ["0", "1", "2", "2"]
    assert rows[0]["success_maze"] != ""  # stage 0 trains without mazes, but evaluates on the full mix
    config = yaml.safe_load((whole / "config.yaml").read_text())
    assert len(config["worlds"]["curriculum"]["stages"]) == 2
    part = tmp_path / "part"
    train_from_cli(agent="td3", world=None, seed=0, out=str(part), epochs=2, epoch_steps=40,
                   config_path=recipe(tmp_path, async_evaluation), progress=False)
    train_from_cli(agent="td3", world=None, seed=0, out=str(part), epochs=4, epoch_steps=40,
                   config_path=recipe(tmp_path, async_evaluation), progress=False, resume=True)
    wall = ("env_steps_per_s", "updates_per_s", "wall_time_s")
    assert [{k: v for k, v in r.items() if k not in wall} for r in log(part)] == \
        [{k: v for k, v in r.items() if k not in wall} for r in rows]
