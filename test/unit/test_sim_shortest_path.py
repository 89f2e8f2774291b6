"""The SPL reference path (8-connected A* on the inflated map) and the footprint clearance."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drl_nav.eval.clearance import min_footprint_clearance
from drl_nav.eval.shortest_path import astar_length, octile_distance, shortest_path_length
from drl_nav.sim.geometry import disc_clearance
from drl_nav.sim.occupancy import OccupancyGrid
from drl_nav.sim.simulator import Simulator
from drl_nav.sim.world import World


def test_astar_on_an_empty_grid_is_the_octile_distance():
    free = np.ones((5, 7), dtype=bool)
    assert astar_length(free, (0, 0), (4, 6)) == pytest.approx(2 + 4 * math.sqrt(2))
    assert octile_distance((0, 0), (4, 6)) == pytest.approx(2 + 4 * math.sqrt(2))


def test_astar_goes_through_the_only_gap_of_a_wall():
    free = np.ones((5, 5), dtype=bool)
    free[0:4, 2] = False  # column 2 is blocked except in the top row (row 4)
    # (0,0) -> (4,2) -> (0,4): 2 diagonals + 2 straight moves each way.
    assert astar_length(free, (0, 0), (0, 4)) == pytest.approx(4 + 4 * math.sqrt(2))


def test_astar_unreachable_or_blocked_ends_are_infinite():
    free = np.ones((4, 4), dtype=bool)
    free[:, 2] = False
    assert astar_length(free, (0, 0), (0, 3)) == math.inf
    assert astar_length(free, (0, 2), (0, 0)) == math.inf


def test_shortest_path_length_in_metres_with_stubs_and_goal_tolerance():
    values = np.zeros((10, 10), dtype=np.int8)
    grid = OccupancyGrid(values, 0.1)
    # Robot radius 0.1 m = 1 cell: the outer ring of cells is inflated away; start and goal are cell centres.
    length = shortest_path_length(grid.blocked, grid, 0.1, (0.25, 0.25), (0.75, 0.25), goal_tolerance=0.1)
    assert length == pytest.approx(0.5 - 0.1)
    # Off-centre points add their straight stubs to the centres.
    off = shortest_path_length(grid.blocked, grid, 0.1, (0.27, 0.25), (0.75, 0.25))
    assert off == pytest.approx(0.5 + 0.02)


def test_shortest_path_in_a_test_world_is_at_least_the_straight_line():
    world = World.load("test1")
    sim = Simulator(world)
    episode = sim.reset(5)
    start, goal = (episode.start.x, episode.start.y), episode.goal
    length = shortest_path_length(sim.blocked, world.grid, sim.config.robot.radius, start, goal)
    assert math.hypot(goal[0] - start[0], goal[1] - start[1]) - 0.1 <= length < 40.0


def test_min_footprint_clearance_matches_brute_force():
    world = World.load("test1")
    sim = Simulator(world)
    sim.reset(3)
    rng = np.random.default_rng(0)
    xs, ys = rng.uniform(0.5, 9.5, 60), rng.uniform(0.5, 9.5, 60)
    grid = world.grid
    brute = min(disc_clearance(sim.blocked, grid.resolution, (0.0, 0.0), x, y, 15.0) for x, y in zip(xs, ys))
    assert min_footprint_clearance(sim.blocked, grid, 0.25, xs, ys) == pytest.approx(brute - 0.25, abs=1e-9)
