"""Reliability figures kept true at unit-test size (the full-size ones: docs/reliability.md).

* every shipped world resets without a failure for SECONDS_PER_WORLD (some 150 to 900 resets; ``bench resets``
  runs 10,000 per world);
* every malformed world of issue 18 is rejected when it is loaded, naming the file, the key and what
  was expected, and a fixed start or goal the robot cannot use says so;
* a config value of the wrong type is rejected for every component config (one generic check);
* a checkpoint whose weights are NaN or inf is refused, naming the file.
"""
from __future__ import annotations

import copy
import math
import time

import numpy as np
import pytest
import torch
import yaml

from drl_nav.agents.checkpoint import CheckpointError, load_checkpoint
from drl_nav.agents.config import AgentConfig, TrainerConfig
from drl_nav.config import ConfigError, UserError, build_config
from drl_nav.env.config import EnvConfig
from drl_nav.sim import SimConfig, Simulator, World, available_worlds
from drl_nav.sim.occupancy import WorldFileError
from drl_nav.sim.reset_bench import bench_world_resets
from drl_nav.sim.simulator import ResetError
from ros_fixtures import REPO_ROOT

SECONDS_PER_WORLD = 4.0
"""Wall time of the resets of one shipped world here, s (at most MAX_RESETS, at least MIN_RESETS)."""
MAX_RESETS = 2000
MIN_RESETS = 50


# ---------------------------------------------------------------------- resets
@pytest.mark.slow  # time-boxed: SECONDS_PER_WORLD per world
@pytest.mark.parametrize("name", available_worlds())
def test_every_shipped_world_resets_without_failure(name):
    figures = bench_world_resets(name, resets=MAX_RESETS, max_seconds=SECONDS_PER_WORLD)
    assert figures.resets >= MIN_RESETS
    assert figures.failures == 0, figures.first_failure


def test_a_failing_reset_is_counted(tmp_path):
    """The counter can see a failure: a goal region that holds no goal far enough from any start."""
    path = write_world(tmp_path, {"scenario.spawn_region": [1.0, 1.0, 1.5, 1.5],
                                  "scenario.goal_region": [1.0, 1.0, 1.5, 1.5],
                                  "scenario.min_goal_distance": 5.0})
    figures = bench_world_resets(str(path), resets=2, config=SimConfig(max_reset_tries=20))
    assert figures.failures == 2 and "ResetError" in figures.first_failure


# ---------------------------------------------------------------------- malformed worlds
def write_world(folder, changes, base="train"):
    """A copy of a shipped world with ``changes`` ({dotted key: value}) applied, beside a copy of its image."""
    data = yaml.safe_load((REPO_ROOT / "worlds" / (base + ".yaml")).read_text())
    data = copy.deepcopy(data)
    for key, value in changes.items():
        node = data
        parts = key.split(".")
        for part in parts[:-1]:
            node = node[part]
        node[parts[-1]] = value
    (folder / data["image"]).write_bytes((REPO_ROOT / "worlds" / data["image"]).read_bytes())
    path = folder / ("%s_changed.yaml" % base)
    path.write_text(yaml.safe_dump(data))
    return path


MALFORMED = [
    # (dotted key, value, what the message must say)
    ("resolution", math.nan, "finite number"),
    ("resolution", math.inf, "finite number"),
    ("resolution", -0.05, "positive"),
    ("origin", [math.nan, 0.0, 0.0], "finite number"),
    ("origin", [0.0, 0.0], "[x, y, yaw]"),
    ("negate", "yes", "0 or 1"),
    ("free_thresh", 0.9, "free_thresh <= occupied_thresh"),
    ("scenario", 5, "mapping"),
    ("scenario.boxes", 5, "section"),
    ("scenario.boxes.size_range", [0.5], "list of 2 numbers"),
    ("scenario.boxes.count", 2.5, "an integer"),
    ("scenario.boxes.count", True, "an integer"),
    ("scenario.boxes.count", 1_000_000, "at most"),
    ("scenario.min_goal_distance", "far", "a number"),
    ("scenario.max_steps", 300.7, "an integer"),
    ("scenario.spawn_region", [0.5, 0.5, 9.5], "list of 4 numbers"),
    ("scenario.spawn_region", [20.0, 20.0, 30.0, 30.0], "outside the map"),
    ("scenario.movers", {"count": 2, "region": [20.0, 20.0, 30.0, 30.0]}, "outside the map"),
    ("scenario.start", [0.02, 5.0, 0.0], "inside a wall"),
    ("scenario.goal", [50.0, 5.0], "outside the map"),
    ("name", ["x"], "a string"),
]


@pytest.mark.parametrize("key, value, expected", MALFORMED, ids=["%s=%r" % (k, v) for k, v, _ in MALFORMED])
def test_malformed_world_is_rejected_at_load_naming_file_and_key(tmp_path, key, value, expected):
    path = write_world(tmp_path, {key: value})
    started = time.perf_counter()
    with pytest.raises(WorldFileError) as caught:
        World.load(str(path))
    message = str(caught.value)
    assert time.perf_counter() - started < 2.0  # at load, before any reset (1,000,000 boxes used to hang)
    assert str(path) in message
    top = key.split(".")[0]
    named = key if top == "scenario" and key != "scenario" else top
    assert "'%s" % named in message, message
    assert expected in message, message
    assert isinstance(caught.value, UserError)


def test_fixed_start_too_close_to_a_wall_says_so(tmp_path):
    path = write_world(tmp_path, {"scenario.start": [1.5, 0.35, 0.0], "scenario.goal": [8.0, 8.0],
                                  "scenario.boxes.count": 0}, base="test2")
    world = World.load(str(path))  # the point itself is free: only the robot does not fit
    with pytest.raises(ResetError, match=r"scenario.start.*closer than 0.35 m to a wall"):
        Simulator(world, SimConfig())


def test_fixed_goal_cut_off_from_the_start_says_so(tmp_path):
    """test2's start corner and a goal boxed in by a wall ring drawn into the image: no route at all."""
    path = write_world(tmp_path, {"scenario.goal": [10.0, 10.0]}, base="test2")
    image_path = tmp_path / "test2.pgm"
    raw = bytearray(image_path.read_bytes())
    world = World.load(str(path))
    height, width = world.grid.height, world.grid.width
    pixels = np.frombuffer(bytes(raw[-width * height:]), dtype=np.uint8).reshape(height, width).copy()
    row, col = height - 1 - int(10.0 / 0.05), int(10.0 / 0.05)  # image rows run top-down
    pixels[row - 30:row + 31, col - 30:col + 31] = 0
    pixels[row - 26:row + 27, col - 26:col + 27] = 254
    raw[-width * height:] = pixels.tobytes()
    image_path.write_bytes(bytes(raw))
    with pytest.raises(ResetError, match=r"scenario.goal.*cannot be reached from scenario.start"):
        Simulator(World.load(str(path)), SimConfig())


def test_missing_world_file_names_it(tmp_path):
    with pytest.raises(WorldFileError, match="world file not found: .*nothing.yaml"):
        World.load(str(tmp_path / "nothing.yaml"))


# ---------------------------------------------------------------------- every component config
BAD_VALUES = [
    (SimConfig, {"max_reset_tries": 2.5}, "max_reset_tries", "an integer"),
    (SimConfig, {"sim_rate": math.nan}, "sim_rate", "a finite number"),
    (SimConfig, {"laser": 5}, "laser", "a section"),
    (SimConfig, {"laser": {"beams": "many"}}, "laser.beams", "an integer"),
    (SimConfig, {"robot": {"accel_limits": 1}}, "robot.accel_limits", "true or false"),
    (EnvConfig, {"goal_tolerance": math.inf}, "goal_tolerance", "a finite number"),
    (EnvConfig, {"max_steps": 10.5}, "max_steps", "an integer or null"),
    (AgentConfig, {"hidden_sizes": [64, 6.5]}, "hidden_sizes", "a list of integers"),
    (AgentConfig, {"agent": 3}, "agent", "a string"),
    (TrainerConfig, {"epochs": "ten"}, "epochs", "an integer"),
]


@pytest.mark.parametrize("cls, values, key, expected", BAD_VALUES, ids=[k for _, _, k, _ in BAD_VALUES])
def test_config_value_of_the_wrong_type_names_key_and_type(cls, values, key, expected):
    with pytest.raises(ConfigError) as caught:
        build_config(cls, values, source="recipe.yaml")
    message = str(caught.value)
    assert message.startswith("recipe.yaml: key '%s': expected %s" % (key, expected)), message


def test_config_values_of_the_right_type_are_kept_and_converted():
    sim = build_config(SimConfig, {"sim_rate": 60, "laser": {"beams": 90, "noise_std": 0}})
    assert sim.sim_rate == 60.0 and isinstance(sim.sim_rate, float)
    assert sim.laser.beams == 90 and isinstance(sim.laser.noise_std, float)
    agent = build_config(AgentConfig, {"hidden_sizes": [64, 32]})
    assert agent.hidden_sizes == (64, 32)
    assert build_config(EnvConfig, {"max_steps": None}).max_steps is None


# ---------------------------------------------------------------------- checkpoints
def test_checkpoint_with_non_finite_weights_is_refused_naming_the_file(tmp_path):
    payload = torch.load(str(REPO_ROOT / "models" / "td3" / "checkpoints" / "best.pt"), weights_only=True)
    load_checkpoint_ok = tmp_path / "good.pt"
    torch.save(payload, str(load_checkpoint_ok))
    assert load_checkpoint(str(load_checkpoint_ok))["agent"] == "td3"
    for value, name in ((math.nan, "nan.pt"), (math.inf, "inf.pt")):
        broken = copy.deepcopy(payload)
        weight = next(iter(broken["learner"]["actor"]))
        broken["learner"]["actor"][weight].view(-1)[3] = value
        path = tmp_path / name
        torch.save(broken, str(path))
        with pytest.raises(CheckpointError, match=r"%s: its weights are not finite .*learner\.actor\." % name):
            load_checkpoint(str(path))
