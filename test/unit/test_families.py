"""World families: deterministic per seed, every drawn episode reachable, parameters in their ranges, clear
errors for impossible parameters, and files that World.load and NavEnv read back unchanged."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from drl_nav.cli import build_parser
from drl_nav.config import ConfigError
from drl_nav.env import NavEnv
from drl_nav.sim import RobotConfig, SimConfig, Simulator, World
from drl_nav.sim.families import (
    TRAINING_SEEDS,
    VALIDATION_SEEDS,
    FamilyConfigError,
    family_config,
    family_names,
    generate_world,
    passable_width,
)
from drl_nav.sim.geometry import disc_clearance, inflate, same_component

FAMILIES = ("office", "corridors", "maze", "pillars", "open")
ROBOT_RADIUS = RobotConfig().radius


def test_every_family_is_registered():
    assert family_names() == FAMILIES


@pytest.mark.parametrize("family", FAMILIES)
def test_same_seed_draws_the_same_world_and_another_seed_another(family):
    a, b = generate_world(family, 41), generate_world(family, 41)
    assert np.array_equal(a.world.grid.values, b.world.grid.values)
    assert a.world.scenario == b.world.scenario
    assert a.params == b.params
    c = generate_world(family, 42)
    assert c.world.grid.values.shape != a.world.grid.values.shape or \
        not np.array_equal(c.world.grid.values, a.world.grid.values)


@pytest.mark.parametrize("family", FAMILIES)
def test_every_drawn_episode_is_reachable_for_the_footprint(family):
    sim_config = SimConfig()
    need = ROBOT_RADIUS + sim_config.spawn_margin
    for seed in range(12):
        world = generate_world(family, seed).world
        sim = Simulator(world, sim_config, np.random.default_rng(seed))
        grid = world.grid
        free = ~inflate(sim._static_blocked, ROBOT_RADIUS / grid.resolution)
        for k in range(3):
            episode = sim.reset(seed * 100 + k)
            start, goal = episode.start, episode.goal
            free_now = ~inflate(sim.blocked, ROBOT_RADIUS / grid.resolution)
            assert same_component(free_now, grid.world_to_cell(start.x, start.y), grid.world_to_cell(*goal)), \
                (family, seed, k)
            assert free[grid.world_to_cell(start.x, start.y)]
            origin = grid.origin[:2]
            assert disc_clearance(sim.blocked, grid.resolution, origin, start.x, start.y, need + 0.1) > need - 1e-9
            assert np.hypot(goal[0] - start.x, goal[1] - start.y) >= world.scenario.min_goal_distance


@pytest.mark.parametrize("family", FAMILIES)
def test_sizes_stay_in_the_size_range(family):
    config = family_config(family)
    low, high = config.size_range
    for seed in range(15):
        width, height = generate_world(family, seed).world.grid.size_m
        # A maze rounds down to whole cells (one cell at most: the widest passage plus a wall).
        slack = config.passage_width_range[1] + config.wall_thickness if family == "maze" else 0.06
        for side in (width, height):
            assert low - slack <= side <= high + 0.06, (family, seed, side)


def test_minimum_goal_distance_grows_with_the_size():
    small = generate_world("open", 3, size=(8.0, 8.0)).world.scenario.min_goal_distance
    large = generate_world("open", 3, size=(20.0, 20.0)).world.scenario.min_goal_distance
    assert small >= 2.0 and large > 2 * small
    small_steps = generate_world("open", 3, size=(8.0, 8.0)).world.scenario.max_steps
    assert generate_world("open", 3, size=(20.0, 20.0)).world.scenario.max_steps > 2 * small_steps


def test_office_doors_and_corridors_in_their_ranges_also_when_set_from_yaml():
    config = family_config("office", {"door_width_range": [1.0, 1.1], "corridor_width_range": [1.5, 1.6]})
    seen = []
    for seed in range(10):
        params = generate_world("office", seed, config=config).params
        seen += params["door_widths"]
        assert 1.5 <= params["corridor_width"] <= 1.6
        assert params["rooms"] >= 2
    assert min(seen) >= 1.0 - 1e-9 and max(seen) <= 1.1 + 1e-9
    defaults = [d for seed in range(10) for d in generate_world("office", seed).params["door_widths"]]
    assert 0.8 - 1e-9 <= min(defaults) and max(defaults) <= 1.5 + 1e-9
    assert any(generate_world("office", seed).params["second_doors"] for seed in range(10))


def test_maze_passages_corridor_widths_and_pillar_gaps_in_their_ranges():
    braids = []
    for seed in range(12):
        maze = generate_world("maze", seed).params
        assert 1.2 - 0.03 <= maze["passage_width"] <= 2.5 + 0.03
        braids.append(maze["braid"])
        widths = generate_world("corridors", seed).params["corridor_widths"]
        assert min(widths) >= 1.0 and max(widths) <= 2.5
        pillars = generate_world("pillars", seed).params
        assert 0.5 <= pillars["gap"] <= 1.2
        if pillars["channels"]:
            assert 1.0 <= pillars["channel_width"] <= 1.8
    assert 0.0 in braids and any(b > 0.0 for b in braids)  # perfect and braided mazes both occur


def test_corridor_networks_have_dead_ends_and_pockets():
    params = [generate_world("corridors", seed).params for seed in range(10)]
    assert all(p["dead_ends"] >= 1 for p in params)
    assert any(p["pockets"] for p in params) and any(p["loops"] for p in params)


@pytest.mark.parametrize("family, key, value, message", [
    ("office", "door_width_range", [0.3, 0.9], "door_width_range: 0.30 m is narrower than the robot"),
    ("maze", "passage_width_range", [0.4, 1.0], "passage_width_range: 0.40 m is narrower than the robot"),
    ("corridors", "width_range", [0.5, 2.0], "width_range: 0.50 m is narrower than the robot"),
    ("pillars", "channel_width_range", [0.45, 1.0], "channel_width_range: 0.45 m is narrower than the robot"),
    ("open", "wall_length_range", [3.0, 1.0], r"wall_length_range must be \[min, max\]"),
    # absurd values: each hung, crashed inside numpy, or reported a free-space failure before
    ("office", "furniture_per_room_range", [0, 1e6], r"<= max <= 20, got"),
    ("office", "room_width_range", [2.5, 1e4], r"<= max <= 20, got"),
    ("office", "steps_per_m", float("nan"), "steps_per_m must be positive and finite"),
    ("office", "goal_distance_fraction", 5.0, r"goal_distance_fraction must be in \[0, 1\]"),
    ("office", "goal_distance_fraction", -1.0, r"goal_distance_fraction must be in \[0, 1\]"),
    ("office", "min_goal_distance", float("nan"), "min_goal_distance must be in"),
    ("office", "second_door_probability", float("nan"), r"second_door_probability must be in \[0, 1\], got nan"),
    ("pillars", "radius_range", [0.1, 100.0], r"radius_range must be .*<= 1, got"),
    ("pillars", "channel_density", float("nan"), "channel_density must be in"),
    ("pillars", "channel_count_range", [1, 1e6], r"<= max <= 10, got"),
    ("maze", "braid_range", [0.2, 1.5], r"braid_range must be .*<= 1, got"),
    ("corridors", "node_share_range", [0.5, float("nan")], "node_share_range must be"),
    ("open", "box_density_range", [3.0, 1e6], r"<= max <= 100, got"),
])
def test_impossible_parameters_give_a_clear_error(family, key, value, message):
    """Set through the Python API (a YAML recipe refuses NaN earlier, in build_config)."""
    config = dataclasses.replace(family_config(family), **{key: tuple(value) if isinstance(value, list) else value})
    with pytest.raises(FamilyConfigError, match=message):
        generate_world(family, 0, config=config)


def test_a_door_narrower_than_a_larger_robot_is_an_error():
    robot = RobotConfig(radius=0.45)
    assert passable_width(robot.radius, 0.05) > 0.8
    with pytest.raises(FamilyConfigError, match="door_width_range.*narrower than the robot"):
        generate_world("office", 0, robot=robot)


def test_unknown_family_and_unknown_key_name_the_nearest_valid_one():
    with pytest.raises(ConfigError, match="did you mean 'maze'"):
        generate_world("mazes", 0)
    with pytest.raises(ConfigError, match="did you mean 'door_width_range'"):
        family_config("office", {"door_widths_range": [1.0, 1.2]})


def test_training_and_validation_seed_ranges_are_disjoint():
    assert TRAINING_SEEDS.stop <= VALIDATION_SEEDS.start
    assert not set(range(TRAINING_SEEDS.start, TRAINING_SEEDS.start + 10)) & set(VALIDATION_SEEDS)


@pytest.mark.parametrize("family", FAMILIES)
def test_written_world_loads_back_identically(tmp_path, family):
    generated = generate_world(family, 5)
    path = generated.write(str(tmp_path))
    loaded = World.load(path)
    assert loaded.name == generated.name == "%s_5" % family
    assert np.array_equal(loaded.grid.values, generated.world.grid.values)
    assert loaded.scenario == generated.world.scenario
    assert generated.description and loaded.grid.resolution == generated.world.grid.resolution


def test_worlds_generate_cli_writes_worlds_that_navenv_loads(tmp_path):
    out = tmp_path / "worlds"
    args = build_parser().parse_args(["worlds", "generate", "--family", "maze", "--seed", "7", "--size", "10", "12",
                                      "--count", "2", "--out", str(out)])
    assert args.func(args) == 0
    assert sorted(p.name for p in out.iterdir()) == ["maze_7.pgm", "maze_7.yaml", "maze_8.pgm", "maze_8.yaml"]
    env = NavEnv.from_world(str(out / "maze_7.yaml"), seed=0)
    obs, info = env.reset(seed=3)
    assert obs.shape == (24,) and info["outcome"] == "running"
    width, height = env.world.grid.size_m
    cell = 2.5 + 0.15  # a maze rounds its size down to whole cells (widest passage plus a wall)
    assert 10.0 - cell <= width <= 10.0 and 12.0 - cell <= height <= 12.0
    assert np.array_equal(env.world.grid.values, generate_world("maze", 7, size=(10.0, 12.0)).world.grid.values)


def test_a_family_passes_its_movers_section_to_the_scenario(tmp_path):
    config = family_config("open", {"movers": {"count": 2, "motion": "patrol"}})
    generated = generate_world("open", 4, config=config)
    assert generated.world.scenario.movers.count == 2 and generated.world.scenario.movers.motion == "patrol"
    assert World.load(generated.write(str(tmp_path))).scenario == generated.world.scenario
    episode = Simulator(generated.world, SimConfig(), np.random.default_rng(0)).reset(1)
    assert episode.start is not None
