"""The world mix: a new world per episode from the recipe's distribution, seeded, training seeds only, and the
trainer's entry point (a recipe's ``worlds:`` section)."""
from __future__ import annotations

import csv

import numpy as np
import pytest
import yaml

from drl_nav.config import ConfigError
from drl_nav.env import world_mix
from drl_nav.env.world_mix import WorldMixConfig, WorldMixEnv
from drl_nav.sim.families import TRAINING_SEEDS, VALIDATION_SEEDS, generate_world
from drl_nav.sim.geometry import inflate, same_component
from drl_nav.training import train_from_cli


def play(env: WorldMixEnv, episodes: int, seed: int = None, steps: int = 3):
    """World name, family and first observation of each episode (a few random steps each)."""
    rng = np.random.default_rng(0)
    out = []
    for i in range(episodes):
        obs, info = env.reset(seed=None if seed is None else seed + i)
        out.append((info["world"], info["world_family"], obs.copy()))
        for _ in range(steps):
            obs, _, terminated, truncated, step_info = env.step(rng.uniform(-1, 1, 2))
            assert step_info["world_family"] == info["world_family"] and step_info["world"] == info["world"]
            if terminated or truncated:
                break
    return out


def test_each_episode_draws_a_new_world_from_every_family():
    episodes = play(WorldMixEnv(seed=3), 30)
    names = [name for name, _, _ in episodes]
    assert len(set(names)) >= 28  # a world seed repeats with probability ~1e-6
    assert {family for _, family, _ in episodes} == {"office", "corridors", "maze", "pillars", "open"}


def test_the_seed_fixes_the_worlds_and_the_episodes():
    a, b = play(WorldMixEnv(seed=11), 6), play(WorldMixEnv(seed=11), 6)
    assert [x[0] for x in a] == [x[0] for x in b]
    assert all(np.array_equal(x[2], y[2]) for x, y in zip(a, b))
    # reset(seed) gives the same world and start whatever came before.
    env = WorldMixEnv(seed=0)
    first = play(env, 1, seed=500)[0]
    play(env, 3)
    again = play(env, 1, seed=500)[0]
    assert first[0] == again[0] and np.array_equal(first[2], again[2])


def test_world_seeds_come_from_the_training_range_only(monkeypatch):
    drawn = []

    def spy(family, seed, **kwargs):
        drawn.append(seed)
        return generate_world(family, seed, **kwargs)

    monkeypatch.setattr(world_mix, "generate_world", spy)
    play(WorldMixEnv(seed=5), 25, steps=0)
    assert len(drawn) >= 25
    assert all(s in TRAINING_SEEDS and s not in VALIDATION_SEEDS for s in drawn)


def test_every_drawn_episode_is_reachable():
    env = WorldMixEnv(seed=8)
    for i in range(40):
        env.reset(seed=1000 + i)
        sim = env.simulator
        grid = sim.world.grid
        free = ~inflate(sim.blocked, sim.config.robot.radius / grid.resolution)
        start, goal = sim.episode.start, sim.episode.goal
        assert same_component(free, grid.world_to_cell(start.x, start.y), grid.world_to_cell(*goal))


def test_weights_paths_and_episodes_per_world(tmp_path):
    folder = tmp_path / "mine"
    for seed in (1, 2):
        generate_world("maze", seed).write(str(folder))
    mix = WorldMixConfig.from_yaml({"families": {"pillars": {"weight": 0.0}, "office": {"weight": 1.0}},
                                    "paths": [str(folder)], "paths_weight": 1.0, "episodes_per_world": 2})
    episodes = play(WorldMixEnv(mix, seed=2), 20, steps=0)
    families = [family for _, family, _ in episodes]
    assert set(families) == {"office", "mine"}
    assert {name for name, family, _ in episodes if family == "mine"} <= {"maze_1", "maze_2"}
    # Two episodes in each world before the next is drawn.
    names = [name for name, _, _ in episodes]
    assert all(names[i] == names[i + 1] for i in range(0, 20, 2))


def test_a_paths_folder_named_like_a_drawn_family_is_refused(tmp_path):
    """Its episodes would land in that family's success column of log.csv."""
    folder = tmp_path / "office"
    generate_world("maze", 1).write(str(folder))
    mix = WorldMixConfig.from_yaml({"families": {"office": {"weight": 1.0}, "maze": {"weight": 0.0}},
                                    "paths": [str(folder)], "paths_weight": 1.0})
    with pytest.raises(ConfigError, match="'office' is named like a family of the mix"):
        WorldMixEnv(mix, seed=0)
    maze = tmp_path / "maze"  # a family left out of the mix (weight 0) has no column to share
    generate_world("maze", 2).write(str(maze))
    WorldMixEnv(WorldMixConfig.from_yaml({"families": {"office": {"weight": 1.0}, "maze": {"weight": 0.0}},
                                          "paths": [str(maze)], "paths_weight": 1.0}), seed=0)


def test_worlds_section_errors_and_round_trip():
    with pytest.raises(ConfigError, match="did you mean 'families'"):
        WorldMixConfig.from_yaml({"familys": {}})
    with pytest.raises(ConfigError, match="did you mean 'door_width_range'"):
        WorldMixConfig.from_yaml({"families": {"office": {"door_width": [1, 2]}}})
    with pytest.raises(ConfigError, match="positive weight"):
        WorldMixConfig.from_yaml({"families": {"maze": {"weight": 0.0}}})
    mix = WorldMixConfig.from_yaml({"families": {"maze": {"weight": 2.0, "passage_width_range": [1.5, 2.0]}},
                                    "episodes_per_world": 3})
    assert WorldMixConfig.from_yaml(mix.to_dict()) == mix
    assert mix.families[0].config.passage_width_range == (1.5, 2.0)


def test_train_with_a_worlds_section_trains_on_the_mix(tmp_path):
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text(yaml.safe_dump({
        "agent": {"start_steps": 20, "batch_size": 8, "history_length": 4},
        "trainer": {"eval_episodes": 2, "select_episodes": 0},
        "env": {"max_steps": 40},
        "worlds": {"families": {"maze": {"weight": 1.0}, "open": {"weight": 1.0}}},
    }))
    out = tmp_path / "run"
    result = train_from_cli(agent="gru_td3", world=None, seed=0, out=str(out), epochs=1, epoch_steps=60,
                            config_path=str(recipe), progress=False)
    assert result.rows[0]["env_steps"] == 60 and result.rows[0]["updates"] > 0
    config = yaml.safe_load((out / "config.yaml").read_text())
    assert config["world"] == "mix"
    assert set(config["worlds"]["families"]) == {"maze", "open"}
    with open(out / "log.csv") as handle:
        assert len(list(csv.DictReader(handle))) == 1
    # A world named beside the recipe's worlds: would be ignored, so it is refused before anything is written.
    from drl_nav.config import ConfigError

    with pytest.raises(ConfigError, match="has a worlds: section.*--world test1 would be ignored"):
        train_from_cli(agent="gru_td3", world="test1", seed=0, out=str(tmp_path / "other"), epochs=1,
                       epoch_steps=60, config_path=str(recipe), progress=False)
    assert not (tmp_path / "other").exists()


def test_a_run_saved_before_a_family_field_existed_resumes_and_a_changed_value_is_still_refused(tmp_path):
    """A field added to a family's config since a run's checkpoint was written (the movers' robot_gap) takes its
    default, the behaviour the run trained with, so the run resumes; a value that differs is still refused."""
    import torch

    from drl_nav.checkpoint_paths import CheckpointError

    recipe = tmp_path / "recipe.yaml"
    recipe.write_text(yaml.safe_dump({
        "agent": {"start_steps": 20, "batch_size": 8, "history_length": 4},
        "trainer": {"eval_episodes": 1, "select_episodes": 0},
        "env": {"max_steps": 30},
        "worlds": {"families": {"open": {"movers": {"count": 1}}}}}))
    out = tmp_path / "run"
    run = dict(agent="td3", world=None, seed=0, out=str(out), epoch_steps=40, config_path=str(recipe),
               progress=False)
    train_from_cli(epochs=1, **run)
    last = out / "checkpoints" / "last.pt"

    def rewrite_stored_movers(change):
        payload = torch.load(str(last), weights_only=False)
        change(payload["extra"]["trainer"]["run_config"]["worlds"]["families"]["open"]["movers"])
        torch.save(payload, str(last))

    rewrite_stored_movers(lambda movers: movers.pop("robot_gap"))  # as an older version wrote it
    assert len(train_from_cli(epochs=2, resume=True, **run).rows) == 2
    rewrite_stored_movers(lambda movers: movers.update(count=3))
    with pytest.raises(CheckpointError, match="worlds.families.open.movers.count expected 1 found 3"):
        train_from_cli(epochs=3, resume=True, **run)
