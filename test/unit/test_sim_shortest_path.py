"""The SPL reference path (8-connected shortest path on the inflated map) and the footprint clearance."""
from __future__ import annotations

import heapq
import math
import os

import numpy as np
import pytest

from drl_nav.eval.metrics.clearance import min_footprint_clearance
from drl_nav.sim import _raycast_c
from drl_nav.sim.geometry import disc_clearance
from drl_nav.sim.occupancy import OccupancyGrid
from drl_nav.sim.shortest_path import distance_field, grid_path_length, shortest_path_length
from drl_nav.sim.simulator import Simulator
from drl_nav.sim.world import World


@pytest.fixture(params=["c", "numpy"])
def backend(request, monkeypatch):
    """distance_field runs its compiled path (skipped, or failed under ``make test``, when the library is not
    built) or its numpy path."""
    if request.param == "numpy":
        monkeypatch.setenv(_raycast_c.PURE_PYTHON_ENV, "1")
        return request.param
    monkeypatch.delenv(_raycast_c.PURE_PYTHON_ENV, raising=False)
    if _raycast_c.distance_field_function() is None:
        reason = "%s with drl_nav_distance_field not built (make setup)" % _raycast_c.LIBRARY_NAME
        if os.environ.get("DRL_NAV_REQUIRE_ROS") == "1":
            pytest.fail(reason, pytrace=False)
        pytest.skip(reason)
    return request.param


def test_grid_path_on_an_empty_grid_is_the_octile_distance():
    free = np.ones((5, 7), dtype=bool)
    assert grid_path_length(free, (0, 0), (4, 6)) == pytest.approx(2 + 4 * math.sqrt(2))


def test_grid_path_goes_through_the_only_gap_of_a_wall():
    free = np.ones((5, 5), dtype=bool)
    free[0:4, 2] = False  # column 2 is blocked except in the top row (row 4)
    # (0,0) -> (4,2) -> (0,4): 2 diagonals + 2 straight moves each way.
    assert grid_path_length(free, (0, 0), (0, 4)) == pytest.approx(4 + 4 * math.sqrt(2))


def test_grid_path_unreachable_or_blocked_ends_are_infinite(backend):
    free = np.ones((4, 4), dtype=bool)
    free[:, 2] = False
    assert grid_path_length(free, (0, 0), (0, 3)) == math.inf
    assert grid_path_length(free, (0, 2), (0, 0)) == math.inf
    assert grid_path_length(free, (0, 0), (0, 2)) == math.inf  # a blocked goal
    assert grid_path_length(free, (0, 0), (4, 0)) == math.inf  # off the grid


def _dijkstra_cells(free, start, goal):
    """Reference: textbook Dijkstra over the 8-connected free cells, length in cells."""
    best = {start: 0.0}
    frontier = [(0.0, start)]
    while frontier:
        g, (r, c) = heapq.heappop(frontier)
        if (r, c) == goal:
            return g
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nr, nc = r + dr, c + dc
                if (dr or dc) and 0 <= nr < free.shape[0] and 0 <= nc < free.shape[1] and free[nr, nc]:
                    ng = g + (math.sqrt(2.0) if dr and dc else 1.0)
                    if ng < best.get((nr, nc), math.inf):
                        best[(nr, nc)] = ng
                        heapq.heappush(frontier, (ng, (nr, nc)))
    return math.inf


def test_the_distance_field_is_every_cells_shortest_path_on_random_grids(backend):
    rng = np.random.default_rng(7)
    for _ in range(3):
        free = rng.random((18, 23)) > 0.3
        goal = (int(rng.integers(18)), int(rng.integers(23)))
        free[goal] = True
        field = distance_field(free, goal)
        for start in zip(*np.nonzero(free)):
            assert field[start] == pytest.approx(_dijkstra_cells(free, tuple(start), goal), rel=1e-12)
        assert np.all(np.isinf(field[~free]))


def _weighted_dijkstra_field(free, goal, cell, weights):
    """Reference: Dijkstra outward from ``goal``; a move costs cell (or cell sqrt 2) times the weight of the cell
    it leaves on its way to the goal, in float64."""
    field = np.full(free.shape, math.inf)
    field[goal] = 0.0
    frontier = [(0.0, goal)]
    while frontier:
        g, (r, c) = heapq.heappop(frontier)
        if g > field[r, c]:
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nr, nc = r + dr, c + dc
                if (dr or dc) and 0 <= nr < free.shape[0] and 0 <= nc < free.shape[1] and free[nr, nc]:
                    ng = g + (cell * math.sqrt(2.0) if dr and dc else cell) * float(weights[nr, nc])
                    if ng < field[nr, nc]:
                        field[nr, nc] = ng
                        heapq.heappush(frontier, (ng, (nr, nc)))
    return field


def test_a_weighted_field_is_every_cells_cheapest_path_even_with_float32_weights(backend):
    rng = np.random.default_rng(11)
    for _ in range(3):
        free = rng.random((21, 17)) > 0.25
        goal = (int(rng.integers(21)), int(rng.integers(17)))
        free[goal] = True
        weights = (1.0 + 3.0 * rng.random(free.shape)).astype(np.float32)  # as from cv2's distance transform
        field = distance_field(free, goal, 0.1, weights)
        expected = _weighted_dijkstra_field(free, goal, 0.1, weights)
        np.testing.assert_array_equal(np.isinf(field), np.isinf(expected))
        finite = np.isfinite(expected)
        np.testing.assert_allclose(field[finite], expected[finite], rtol=1e-12, atol=0.0)


def test_a_serpentine_longer_than_four_grid_perimeters_is_still_exact(backend):
    # Walls on every other row, each with one gap at alternating ends: the path winds through all corridors.
    free = np.ones((41, 41), dtype=bool)
    for row in range(1, 41, 2):
        free[row, :] = False
        free[row, 40 if row % 4 == 1 else 0] = True
    length = grid_path_length(free, (0, 0), (40, 0))
    assert length > 4 * (41 + 41)
    assert length == pytest.approx(_dijkstra_cells(free, (0, 0), (40, 0)), rel=1e-12)


def _field(backend, monkeypatch, *args):
    if backend == "numpy":
        monkeypatch.setenv(_raycast_c.PURE_PYTHON_ENV, "1")
    else:
        monkeypatch.delenv(_raycast_c.PURE_PYTHON_ENV, raising=False)
    return distance_field(*args)


def test_the_compiled_and_numpy_fields_are_the_same_doubles_bit_for_bit(monkeypatch):
    monkeypatch.delenv(_raycast_c.PURE_PYTHON_ENV, raising=False)
    if _raycast_c.distance_field_function() is None:
        pytest.skip("%s with drl_nav_distance_field not built (make setup)" % _raycast_c.LIBRARY_NAME)
    rng = np.random.default_rng(5)
    for k in range(60):
        height, width = (int(n) for n in rng.integers(1, 40, 2))
        free = rng.random((height, width)) > rng.uniform(0.0, 0.6)  # the goal's cell may be blocked
        goal = (int(rng.integers(height)), int(rng.integers(width)))
        weights = None if k % 3 == 0 else 1.0 + 3.0 * rng.random((height, width))
        args = (free, goal, [1.0, 0.1, 0.05][k % 3], weights)
        compiled, numpy_path = _field("c", monkeypatch, *args), _field("numpy", monkeypatch, *args)
        assert compiled[goal] == 0.0
        np.testing.assert_array_equal(compiled, numpy_path)


def test_weights_spanning_a_billion_to_one_still_give_the_cheapest_paths(backend):
    # Beyond the compiled bucket queue's range: it hands such costs to the numpy path.
    rng = np.random.default_rng(2)
    free = rng.random((15, 19)) > 0.2
    free[7, 9] = True
    weights = np.where(rng.random(free.shape) > 0.9, 1e9, 1.0)
    field = distance_field(free, (7, 9), 0.1, weights)
    expected = _weighted_dijkstra_field(free, (7, 9), 0.1, weights)
    np.testing.assert_array_equal(np.isinf(field), np.isinf(expected))
    np.testing.assert_allclose(field[np.isfinite(expected)], expected[np.isfinite(expected)], rtol=1e-12)


def test_a_goal_off_the_grid_is_refused(backend):
    with pytest.raises(ValueError, match="not on the 3 x 4 grid"):
        distance_field(np.ones((3, 4), dtype=bool), (3, 0))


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


# Lengths (m, goal tolerance 0.3 m) that the previous A* implementation gave on the shipped worlds, recorded before
# it was replaced by the distance field: the SPL figures must not change.
_ASTAR_LENGTHS = {
    ("test1", 0): 10.187147687483156, ("test1", 1): 7.912701144002976, ("test1", 2): 3.5589277017648646,
    ("test2", 0): 25.21822868876596, ("test3", 0): 27.824978336205643,
}


@pytest.mark.parametrize("world_name, seed", sorted(_ASTAR_LENGTHS))
def test_shortest_path_lengths_on_shipped_worlds_match_the_former_astar(world_name, seed):
    world = World.load(world_name)
    sim = Simulator(world)
    episode = sim.reset(seed)
    length = shortest_path_length(sim.blocked, world.grid, sim.config.robot.radius,
                                  (episode.start.x, episode.start.y), episode.goal, goal_tolerance=0.3)
    assert length == pytest.approx(_ASTAR_LENGTHS[(world_name, seed)], rel=1e-12)
