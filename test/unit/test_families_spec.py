"""The world families and the world mix held to their spec's edges: map sizes 8-20 m (a clear error outside),
(a maze up to one cell smaller), impossible family ranges refused before training starts, listed world files
that are drawn, weights that are numbers, an unlucky seed re-drawn, and a YAML header that reproduces it."""
from __future__ import annotations

import numpy as np
import pytest

from drl_nav.cli import build_parser
from drl_nav.config import ConfigError
from drl_nav.env import world_mix
from drl_nav.env.world_mix import WorldMixConfig, WorldMixEnv
from drl_nav.sim import World
from drl_nav.sim.families import FamilyConfigError, base, family_config, generate_world, registry
from drl_nav.sim.families.maze import MazeConfig

FAMILIES = ("office", "corridors", "maze", "pillars", "open")


def test_size_limits_are_the_spec_s_8_to_20_m():
    assert base.SIZE_LIMITS == (8.0, 20.0)


@pytest.mark.parametrize("family", FAMILIES)
def test_sizes_at_the_bounds_are_accepted(family):
    # A maze rounds its sides down to whole cells (passage + wall), so it may fall short by one cell.
    slack = 0.0
    if family == "maze":
        maze = MazeConfig()
        slack = maze.passage_width_range[1] + maze.wall_thickness
    for size in ((8.0, 8.0), (20.0, 20.0), (8.0, 20.0), (20.0, 8.0)):
        width, height = generate_world(family, 3, size=size).world.grid.size_m
        assert 8.0 - slack - 1e-6 <= min(width, height) and max(width, height) <= 20.0 + 1e-6, (family, size)


@pytest.mark.parametrize("size", [(7.9, 10.0), (10.0, 20.1), (25.0, 25.0), (4.0, 4.0), (float("nan"), 10.0),
                                  (10.0, float("inf"))])
def test_a_size_outside_8_to_20_m_is_a_clear_error(size):
    for family in FAMILIES:
        with pytest.raises(FamilyConfigError, match=r"size .* outside 8-20 m"):
            generate_world(family, 0, size=size)


@pytest.mark.parametrize("size_range", [[4.0, 12.0], [8.0, 30.0], [8.0, 1e6]])
def test_a_size_range_outside_8_to_20_m_is_a_clear_error(size_range):
    config = family_config("open", {"size_range": size_range})
    with pytest.raises(FamilyConfigError, match=r"size_range must lie in \[8, 20\] m"):
        generate_world("open", 0, config=config)


def test_worlds_generate_refuses_a_size_outside_the_range(tmp_path):
    args = build_parser().parse_args(["worlds", "generate", "--family", "office", "--seed", "1", "--size", "30", "30",
                                      "--out", str(tmp_path / "w")])
    with pytest.raises(FamilyConfigError, match="outside 8-20 m"):
        args.func(args)
    assert not (tmp_path / "w").exists()


def test_the_mix_refuses_impossible_family_ranges_before_the_first_episode():
    mix = WorldMixConfig.from_yaml({"families": {"open": {"weight": 1.0},
                                                 "office": {"weight": 0.001, "door_width_range": [0.3, 0.9]}}})
    with pytest.raises(FamilyConfigError, match="door_width_range: 0.30 m is narrower than the robot"):
        WorldMixEnv(mix, seed=0)


def test_listed_world_files_without_a_weight_are_an_error_not_silently_dropped():
    with pytest.raises(ConfigError, match="paths_weight is 0"):
        WorldMixConfig.from_yaml({"paths": ["train"]})
    with pytest.raises(ConfigError, match="paths_weight is 0"):
        WorldMixConfig(paths=("train",))
    mix = WorldMixConfig.from_yaml({"families": {"open": {"weight": 1.0}}, "paths": ["train"], "paths_weight": 1.0})
    families = {WorldMixEnv(mix, seed=0).reset(seed=s)[1]["world_family"] for s in range(12)}
    assert families == {"open", "train"}


@pytest.mark.parametrize("weight", [float("nan"), float("inf"), "abc", [1.0]])
def test_a_weight_that_is_no_finite_number_is_a_clear_error(weight):
    with pytest.raises(ConfigError, match="worlds.families.maze.weight must be a finite number >= 0"):
        WorldMixConfig.from_yaml({"families": {"maze": {"weight": weight}, "open": {}}})
    if isinstance(weight, float):
        with pytest.raises(ConfigError, match="paths_weight must be a finite number >= 0"):
            WorldMixConfig.from_yaml({"paths": ["train"], "paths_weight": weight})


def test_a_worlds_section_of_the_wrong_shape_is_a_clear_error():
    with pytest.raises(ConfigError, match="worlds.families must map a family name"):
        WorldMixConfig.from_yaml({"families": ["maze", "open"]})
    with pytest.raises(ConfigError, match="worlds.episodes_per_world must be an integer"):
        WorldMixConfig.from_yaml({"episodes_per_world": 1.5})


def test_a_seed_whose_world_cannot_be_drawn_is_replaced_by_another(monkeypatch):
    calls = []

    def unlucky_first(family, seed, **kwargs):
        calls.append(seed)
        if len(calls) == 2:  # the first reset's world (the constructor drew the first)
            raise registry.WorldDrawError("%s seed %d: no world in 20 draws" % (family, seed))
        return generate_world(family, seed, **kwargs)

    monkeypatch.setattr(world_mix, "generate_world", unlucky_first)
    env = WorldMixEnv(seed=0)
    obs, info = env.reset()
    assert obs.shape == (24,) and len(calls) == 3 and info["world"].endswith("_%d" % calls[-1])


def test_generation_failure_names_the_seed_and_is_a_world_draw_error():
    config = family_config("pillars", {"min_free_share": 0.99})
    with pytest.raises(registry.WorldDrawError, match="pillars seed 0: no world in"):
        generate_world("pillars", 0, config=config)
    assert issubclass(registry.WorldDrawError, FamilyConfigError)


def test_the_yaml_header_names_the_command_that_draws_the_same_world(tmp_path):
    import shlex

    generated = generate_world("maze", 7, size=(10.0, 12.0))
    path = generated.write(str(tmp_path / "a"))
    header = open(path).readline()
    command = header.split("`")[1]
    assert "--size 10 12" in command
    args = build_parser().parse_args(shlex.split(command)[3:] + ["--out", str(tmp_path / "b")])
    assert args.func(args) == 0
    again = World.load(str(tmp_path / "b" / "maze_7.yaml"))
    assert np.array_equal(again.grid.values, generated.world.grid.values)
    # A non-default family config says so (its values are in the recipe, not on the command line).
    custom = generate_world("maze", 7, config=family_config("maze", {"passage_width_range": [1.5, 2.0]}))
    assert "--config" in open(custom.write(str(tmp_path / "c"))).readline()
