"""The shipped worlds: their files, their scenarios, and every episode a reset can draw.

Each world is reset 1,000 times with different seeds; every draw must give a
free, clear start and goal inside their regions (or the fixed ones), boxes that
keep off both, and a goal reachable on the map inflated by the robot radius.
The long worlds (test2, test3) must also be passable through corridors at least
0.9 m wide, and test3 must offer several distinct routes.
"""
from __future__ import annotations

import heapq
import math
import subprocess
import sys

import cv2
import numpy as np
import pytest

from drl_nav.sim import SimConfig, Simulator, World, available_worlds
from drl_nav.sim.geometry import disc_clearance, inflate, same_component
from drl_nav.sim.occupancy import UNKNOWN
from ros_fixtures import REPO_ROOT

WORLD_NAMES = ("train", "test1", "test2", "test3")
RESETS_PER_WORLD = 1000
LONG_START = (1.5, 1.5, 0.785)
LONG_GOAL = (18.5, 18.5)
MIN_CORRIDOR = 0.9
"""Narrowest corridor the long worlds may rely on, m."""


def make_sim(name: str, seed: int = 0) -> Simulator:
    return Simulator(World.load(name), SimConfig(), np.random.default_rng(seed))


def inside(region, x: float, y: float) -> bool:
    return region[0] <= x <= region[2] and region[1] <= y <= region[3]


def point_box_distance(x: float, y: float, box) -> float:
    xmin, ymin, xmax, ymax = box.bounds()
    return math.hypot(max(xmin - x, 0.0, x - xmax), max(ymin - y, 0.0, y - ymax))


def shortest_path(free: np.ndarray, start_rc, goal_rc):
    """A* over 8-connected ``free`` cells; the list of (row, col) from start to goal, or None."""
    height, width = free.shape
    if not (free[start_rc] and free[goal_rc]):
        return None
    flat = free.ravel()
    start = start_rc[0] * width + start_rc[1]
    goal = goal_rc[0] * width + goal_rc[1]
    gr, gc = goal_rc
    moves = [(dr, dc, math.hypot(dr, dc)) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]
    best = {start: 0.0}
    parent = {start: -1}
    queue = [(0.0, 0.0, start)]
    while queue:
        _, cost, node = heapq.heappop(queue)
        if node == goal:
            path = []
            while node >= 0:
                path.append(divmod(node, width))
                node = parent[node]
            return path[::-1]
        if cost > best[node]:
            continue
        r, c = divmod(node, width)
        for dr, dc, step in moves:
            nr, nc = r + dr, c + dc
            if not (0 <= nr < height and 0 <= nc < width):
                continue
            nxt = nr * width + nc
            if not flat[nxt]:
                continue
            new_cost = cost + step
            if new_cost < best.get(nxt, math.inf):
                best[nxt] = new_cost
                parent[nxt] = node
                ddr, ddc = abs(gr - nr), abs(gc - nc)
                octile = max(ddr, ddc) + (math.sqrt(2.0) - 1.0) * min(ddr, ddc)
                heapq.heappush(queue, (new_cost + octile, new_cost, nxt))
    return None


def path_length_m(path, resolution: float) -> float:
    steps = np.diff(np.asarray(path, dtype=np.float64), axis=0)
    return float(np.hypot(steps[:, 0], steps[:, 1]).sum() * resolution)


# ---------------------------------------------------------------------- files
def test_the_four_worlds_are_shipped():
    assert set(WORLD_NAMES) <= set(available_worlds())


def test_a_family_name_given_as_a_world_says_how_to_write_one():
    from drl_nav.sim import WorldFileError

    with pytest.raises(WorldFileError, match="'maze' is a world family.*worlds generate --family maze"):
        World.load("maze")
    with pytest.raises(WorldFileError, match="did you mean 'test4'"):
        World.load("test5")
    with pytest.raises(WorldFileError, match="did you mean the world family 'office'"):
        World.load("offic")
    with pytest.raises(WorldFileError, match="'mix' is not a world but the in-process trainer's world distribution"):
        World.load("mix")


def test_generator_reproduces_the_shipped_files():
    result = subprocess.run(
        [sys.executable, str(REPO_ROOT / "tools" / "make_worlds.py"), "--check"],
        capture_output=True, text=True, timeout=120,
    )
    assert result.returncode == 0, result.stdout + result.stderr


@pytest.mark.parametrize("name", WORLD_NAMES)
def test_world_files_follow_map_server_conventions(name):
    world = World.load(name)
    assert world.map_yaml["resolution"] == 0.05
    assert list(world.map_yaml["origin"]) == [0.0, 0.0, 0.0]
    assert world.map_yaml["negate"] == 0
    assert world.map_yaml["occupied_thresh"] == 0.65
    assert world.map_yaml["free_thresh"] == 0.196
    image_path = REPO_ROOT / "worlds" / world.map_yaml["image"]
    raw = image_path.read_bytes()
    assert raw.startswith(b"P5\n"), "8-bit binary PGM expected"
    pixels = np.frombuffer(raw[-world.grid.width * world.grid.height:], dtype=np.uint8)
    assert set(np.unique(pixels).tolist()) <= {0, 254}
    assert not (world.grid.values == UNKNOWN).any()


@pytest.mark.parametrize("name, size", [("train", 10), ("test1", 10), ("test2", 20), ("test3", 20)])
def test_world_size_and_closed_border(name, size):
    grid = World.load(name).grid
    assert grid.size_m == pytest.approx((size, size))
    ring = max(1, int(round(0.1 / grid.resolution)))  # at least 0.1 m of wall all round
    blocked = grid.blocked
    assert blocked[:ring].all() and blocked[-ring:].all()
    assert blocked[:, :ring].all() and blocked[:, -ring:].all()
    assert (~blocked).mean() > 0.6, "mostly free space expected"


def test_scenarios_match_the_paper_setup():
    train, test1, test2, test3 = (World.load(name).scenario for name in WORLD_NAMES)
    for scenario in (train, test1):
        assert scenario.start is None and scenario.goal is None
        assert 4 <= scenario.boxes.count <= 6
        assert scenario.min_goal_distance >= 2.0
        assert scenario.max_steps >= 200
    for scenario in (test2, test3):
        assert scenario.start == LONG_START and scenario.goal == LONG_GOAL
        assert scenario.boxes.count == 0
        assert scenario.max_steps >= 1000
    assert test3.max_steps >= test2.max_steps


# ---------------------------------------------------------------------- resets
@pytest.mark.slow
@pytest.mark.parametrize("name", WORLD_NAMES)
def test_every_reset_draws_a_valid_reachable_episode(name):
    sim = make_sim(name)
    world, config = sim.world, sim.config
    scenario, grid = world.scenario, world.grid
    radius = config.robot.radius
    need = radius + config.spawn_margin
    origin = (grid.origin[0], grid.origin[1])
    keep_out = radius + scenario.boxes.clearance
    width_m, height_m = grid.size_m
    whole = (origin[0], origin[1], origin[0] + width_m, origin[1] + height_m)
    box_region = scenario.boxes.region or whole
    low, high = scenario.boxes.size_range
    inflated_static = inflate(grid.blocked, radius / grid.resolution)
    for seed in range(RESETS_PER_WORLD):
        episode = sim.reset(seed)
        start, goal = episode.start, episode.goal
        where = "%s seed %d: %s" % (name, seed, episode)
        # Fixed start and goal are honoured; random ones come from their regions.
        if scenario.start is not None:
            assert (start.x, start.y, start.yaw) == tuple(scenario.start), where
        else:
            assert inside(scenario.spawn_region or whole, start.x, start.y), where
            assert -math.pi <= start.yaw <= math.pi, where
        if scenario.goal is not None:
            assert goal == tuple(scenario.goal), where
        else:
            assert inside(scenario.goal_region or whole, goal[0], goal[1]), where
        if scenario.start is None or scenario.goal is None:
            assert math.hypot(goal[0] - start.x, goal[1] - start.y) >= scenario.min_goal_distance, where
        # Boxes: as many as asked, in range, and clear of start and goal.
        assert len(episode.boxes) == scenario.boxes.count, where
        for box in episode.boxes:
            assert low <= box.sx <= high and low <= box.sy <= high, where
            assert inside(box_region, box.cx, box.cy), where
            assert point_box_distance(start.x, start.y, box) >= keep_out, where
            assert point_box_distance(goal[0], goal[1], box) >= keep_out, where
        # Start and goal are free, with the spawn margin, on the map with the boxes drawn in.
        assert (sim.pose.x, sim.pose.y) == (start.x, start.y), where
        for x, y in ((start.x, start.y), goal):
            assert not sim.footprint_collides(x, y), where
            assert disc_clearance(sim.blocked, grid.resolution, origin, x, y, need + 0.1) >= need, where
        # The goal is reachable on the inflated map.
        free = ~(inflate(sim.blocked, radius / grid.resolution) if episode.boxes else inflated_static)
        assert same_component(free, grid.world_to_cell(start.x, start.y), grid.world_to_cell(*goal)), where


@pytest.mark.parametrize("name", WORLD_NAMES)
def test_same_seed_same_episode(name):
    a, b = make_sim(name, seed=1), make_sim(name, seed=2)
    for seed in (0, 7, 12345):
        assert a.reset(seed) == b.reset(seed)
        assert np.array_equal(a.blocked, b.blocked)


@pytest.mark.parametrize("name", ["train", "test1"])
def test_different_seeds_give_different_episodes(name):
    sim = make_sim(name)
    episodes = [sim.reset(seed) for seed in range(50)]
    starts = {(e.start.x, e.start.y) for e in episodes}
    goals = set(e.goal for e in episodes)
    boxes = set(e.boxes for e in episodes)
    assert len(starts) == len(goals) == len(boxes) == 50


@pytest.mark.parametrize("name", ["test2", "test3"])
def test_fixed_worlds_are_deterministic(name):
    sim = make_sim(name)
    first = sim.reset(0)
    for seed in (1, 99, 2024):
        episode = sim.reset(seed)
        assert (episode.start, episode.goal, episode.boxes) == (first.start, first.goal, first.boxes)


# ---------------------------------------------------------------------- routes
def _free_for(world: World, clearance_m: float) -> np.ndarray:
    """Cells where a disc of ``clearance_m`` fits (the map inflated by it)."""
    return ~inflate(world.grid.blocked, clearance_m / world.grid.resolution)


@pytest.mark.parametrize("name", ["test2", "test3"])
def test_long_worlds_are_passable(name):
    world = World.load(name)
    grid = world.grid
    start = grid.world_to_cell(*LONG_START[:2])
    goal = grid.world_to_cell(*LONG_GOAL)
    # With the robot's footprint, and through corridors no narrower than MIN_CORRIDOR.
    for clearance in (SimConfig().robot.radius, MIN_CORRIDOR / 2):
        path = shortest_path(_free_for(world, clearance), start, goal)
        assert path is not None, "%s: no path with %.2f m clearance" % (name, clearance)
    length = path_length_m(path, grid.resolution)
    straight = math.hypot(LONG_GOAL[0] - LONG_START[0], LONG_GOAL[1] - LONG_START[1])
    assert straight < length < 40.0, "%s: shortest 0.9 m-wide route is %.1f m" % (name, length)
    # The straight line is blocked: the robot has to go round obstacles.
    xs = np.linspace(LONG_START[0], LONG_GOAL[0], 400)
    ys = np.linspace(LONG_START[1], LONG_GOAL[1], 400)
    assert any(grid.blocked[grid.world_to_cell(x, y)] for x, y in zip(xs, ys))
    # A robot driving at 0.5 m/s along it finishes well within the step limit (0.1 s per step).
    assert length / 0.5 / SimConfig().control_period < world.scenario.max_steps


def test_test3_has_three_distinct_routes():
    """Block a tube round each route found so far; the next search must find another way.

    A 1 m tube covers a whole 1 m corridor or door, so each new route goes through a
    different gap in the barrier.  Routes are searched on the map inflated by half of
    MIN_CORRIDOR, so each of them is at least that wide everywhere.
    """
    world = World.load("test3")
    grid = world.grid
    res = grid.resolution
    start = grid.world_to_cell(*LONG_START[:2])
    goal = grid.world_to_cell(*LONG_GOAL)
    free = _free_for(world, MIN_CORRIDOR / 2)
    rows, cols = np.indices(free.shape)
    near_ends = np.zeros_like(free)
    for r, c in (start, goal):
        near_ends |= np.hypot(rows - r, cols - c) * res < 2.5
    tube_cells = int(round(1.0 / res))
    kernel = np.zeros((2 * tube_cells + 1, 2 * tube_cells + 1), np.uint8)
    cv2.circle(kernel, (tube_cells, tube_cells), tube_cells, 1, -1)
    lengths = []
    for _ in range(3):
        path = shortest_path(free, start, goal)
        assert path is not None, "test3: only %d distinct routes (lengths %s)" % (len(lengths), lengths)
        lengths.append(round(path_length_m(path, res), 1))
        on_path = np.zeros(free.shape, np.uint8)
        on_path[tuple(np.asarray(path).T)] = 1
        tube = cv2.dilate(on_path, kernel).astype(bool)
        free = free & ~(tube & ~near_ends)
    assert lengths == sorted(lengths)
