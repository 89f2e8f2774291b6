"""The global route and its waypoint: round walls, through doors, around obstacles the laser finds off the map."""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from drl_nav.env import EnvConfig, EpisodeTracker, NavEnv
from drl_nav.env.global_path import GlobalPath, GlobalPathConfig
from drl_nav.env.state import ANGLE, DISTANCE
from drl_nav.sim.types import Scan

RES = 0.05


def walled_room() -> np.ndarray:
    """8 x 8 m at 0.05 m, a wall across y = 4 m with a 1 m door at x = 6.5-7.5 m."""
    blocked = np.zeros((160, 160), dtype=bool)
    blocked[78:82, :130] = True
    blocked[78:82, 150:] = True
    return blocked


def pose(x, y, yaw=0.0):
    return SimpleNamespace(x=x, y=y, yaw=yaw)


def ring_scan(x, y, yaw, hit, range_max=10.0, n=360):
    """A full-ring scan from (x, y, yaw): beams whose ray passes within 0.15 m of point ``hit`` return there,
    the others return nothing (+inf)."""
    angles = -math.pi + 2 * math.pi * np.arange(n) / n
    ranges = np.full(n, np.inf)
    dx, dy = hit[0] - x, hit[1] - y
    distance = math.hypot(dx, dy)
    bearing = math.atan2(dy, dx) - yaw
    near = np.abs((angles - bearing + math.pi) % (2 * math.pi) - math.pi) < math.atan2(0.15, distance)
    ranges[near] = distance
    return Scan(angle_min=-math.pi, angle_max=math.pi - 2 * math.pi / n, angle_increment=2 * math.pi / n,
                range_min=0.1, range_max=range_max, ranges=ranges)


def test_the_route_goes_through_the_door_and_the_waypoint_is_lookahead_along_it():
    path = GlobalPath(walled_room(), RES, (0.0, 0.0), goal_xy=(1.0, 6.0), robot_radius=0.25)
    route = path.route(1.0, 2.0)
    assert route[-1] == (1.0, 6.0)
    xs = np.array([p[0] for p in route])
    ys = np.array([p[1] for p in route])
    crossing = np.flatnonzero((ys[:-1] < 4.0) & (ys[1:] >= 4.0))
    assert 6.5 < xs[crossing[0]] < 7.5  # through the door, not the wall
    length = float(np.sum(np.hypot(np.diff(xs), np.diff(ys))))
    assert length > 2 * math.hypot(5.5, 2.0)  # over to the door and back: much longer than the straight 4 m
    waypoint = path.waypoint(1.0, 2.0)
    assert math.hypot(waypoint[0] - 1.0, waypoint[1] - 2.0) == pytest.approx(2.0, abs=0.25)
    assert waypoint[0] > 2.5 and waypoint[1] < 4.0  # heading east along the wall, away from the goal's bearing


def test_the_waypoint_is_the_goal_once_the_goal_is_nearer_than_the_lookahead():
    path = GlobalPath(walled_room(), RES, (0.0, 0.0), goal_xy=(7.05, 6.05), robot_radius=0.25)
    assert path.waypoint(7.0, 4.8) == (7.05, 6.05)
    assert path.route(7.06, 6.07) == [(7.06, 6.07), (7.05, 6.05)]  # in the goal's own cell


def test_the_route_keeps_off_the_walls_where_there_is_room():
    blocked = np.zeros((60, 200), dtype=bool)  # a 3 m wide, 10 m long corridor
    blocked[:2, :], blocked[-2:, :] = True, True
    hugging = GlobalPath(blocked, RES, (0.0, 0.0), (9.5, 0.6), 0.25, GlobalPathConfig(clearance=0.0))
    central = GlobalPath(blocked, RES, (0.0, 0.0), (9.5, 0.6), 0.25)
    # from the corridor's far wall side to a goal by the near wall: the shortest route runs diagonally onto it
    mid = lambda route: np.mean([abs(p[1] - 1.5) for p in route if 3.0 < p[0] < 7.0])  # noqa: E731
    assert mid(central.route(0.5, 2.4)) < mid(hugging.route(0.5, 2.4))


def test_an_obstacle_off_the_map_is_marked_from_the_laser_and_the_route_goes_round_it():
    blocked = np.zeros((60, 200), dtype=bool)  # 3 x 10 m, open
    config = GlobalPathConfig(obstacle_range=6.0)
    path = GlobalPath(blocked, RES, (0.0, 0.0), (9.0, 1.5), 0.25, config)
    before = path.route(1.0, 1.5)
    assert all(abs(p[1] - 1.5) < 0.2 for p in before)  # straight along the middle
    box = (4.0, 1.5)  # a box the map does not have, on the route
    waypoint = path.guide(pose(1.0, 1.5), ring_scan(1.0, 1.5, 0.0, box))
    assert path.marked.any() and path.replans == 1
    after = path.route(1.0, 1.5)
    assert min(math.hypot(p[0] - box[0], p[1] - box[1]) for p in after) > 0.3
    assert waypoint == path.waypoint(1.0, 1.5)


def test_a_mark_is_cleared_when_a_later_beam_passes_through_it():
    blocked = np.zeros((60, 200), dtype=bool)
    path = GlobalPath(blocked, RES, (0.0, 0.0), (9.0, 1.5), 0.25, GlobalPathConfig(obstacle_range=6.0))
    path.guide(pose(1.0, 1.5), ring_scan(1.0, 1.5, 0.0, (4.0, 1.5)))
    assert path.marked.any()
    path.guide(pose(1.0, 1.5), ring_scan(1.0, 1.5, 0.0, (8.5, 2.8)))  # the box has gone: beams reach past it
    row, col = path.cell_of(4.0, 1.5)
    assert not path.marked[row, col]


def test_returns_on_the_map_s_own_walls_mark_nothing_and_no_obstacle_range_means_the_map_alone():
    path = GlobalPath(walled_room(), RES, (0.0, 0.0), (1.0, 6.0), 0.25, GlobalPathConfig(obstacle_range=6.0))
    path.guide(pose(2.0, 2.0), ring_scan(2.0, 2.0, 0.0, (2.0, 3.9)))  # the wall's face
    assert not path.marked.any() and path.replans == 0
    blind = GlobalPath(np.zeros((60, 200), dtype=bool), RES, (0.0, 0.0), (9.0, 1.5), 0.25,
                       GlobalPathConfig(obstacle_range=0.0))
    blind.guide(pose(1.0, 1.5), ring_scan(1.0, 1.5, 0.0, (4.0, 1.5)))
    assert not blind.marked.any() and blind.replans == 0


def test_marks_that_close_every_way_fall_back_to_the_map():
    blocked = np.zeros((20, 200), dtype=bool)  # a 1 m corridor: one box closes it
    path = GlobalPath(blocked, RES, (0.0, 0.0), (9.0, 0.5), 0.25, GlobalPathConfig(obstacle_range=6.0))
    path.guide(pose(1.0, 0.5), ring_scan(1.0, 0.5, 0.0, (4.0, 0.5)))
    assert path.reachable
    assert path.route(1.0, 0.5)[-1] == (9.0, 0.5)


def test_the_tracker_points_the_state_at_the_waypoint_and_judges_the_goal():
    config = EnvConfig(n_sectors=4)
    tracker = EpisodeTracker(config, max_steps=10)
    scan = ring_scan(0.0, 0.0, 0.0, (5.0, 5.0))
    state = tracker.reset(scan, pose(0.0, 0.0), SimpleNamespace(v=0.0, omega=0.0), goal=(6.0, 0.0),
                          waypoint=lambda p, s: (0.0, 2.0))
    assert state[DISTANCE] == pytest.approx(2.0 / config.goal_distance_scale)
    assert state[ANGLE] == pytest.approx((math.pi / 2 + math.pi) / (2 * math.pi))  # to the left
    result = tracker.step(scan, pose(0.1, 0.0), SimpleNamespace(v=0.1, omega=0.0), contact=False)
    assert result.distance_to_goal == pytest.approx(5.9)  # the goal's, not the waypoint's
    assert result.outcome == "running"


@pytest.mark.parametrize("field, value", [("lookahead", 0.0), ("cell", -1.0), ("clearance", -0.1),
                                          ("obstacle_range", math.inf), ("replan_period", 0),
                                          ("replan_period", 2.5)])
def test_bad_values_are_refused(field, value):
    with pytest.raises(ValueError, match=field):
        GlobalPathConfig(**{field: value})


def test_navenv_with_a_global_path_points_its_state_along_the_route_and_ends_at_the_goal():
    from drl_nav.env import NavEnv

    env = NavEnv.from_world("test3", seed=0, global_path=GlobalPathConfig(lookahead=1.5))
    state, info = env.reset(seed=0)
    assert info["distance_to_goal"] > 10.0  # test3's goal is far
    assert state[DISTANCE] * env.config.goal_distance_scale == pytest.approx(1.5, abs=0.2)
    assert env.global_path is not None and env.global_path.goal == tuple(env.episode.goal)
    _, _, terminated, truncated, info = env.step([1.0, 0.0])
    assert not (terminated or truncated) and info["distance_to_goal"] > 10.0


def test_evaluate_records_the_planner_and_lookahead_needs_global_path(tmp_path):
    import json

    from drl_nav.cli import main
    from drl_nav.eval.evaluate import evaluate

    evaluate(["dwa"], worlds="test2", episodes=1, out=str(tmp_path / "eval"), max_steps=5, figures=False,
             print_table=False, progress=False, global_path=GlobalPathConfig(lookahead=3.0))
    run = json.loads((tmp_path / "eval" / "run.json").read_text())
    assert run["global_path"]["lookahead"] == 3.0
    with pytest.raises(SystemExit) as exited:
        main(["evaluate", "--model", "dwa", "--world", "test2", "--lookahead", "3", "--out", str(tmp_path / "x")])
    assert exited.value.code == 1


def test_a_large_map_is_planned_on_coarser_cells_up_to_max_cells_and_keeps_thin_walls():
    blocked = np.zeros((1000, 1000), dtype=bool)  # 50 x 50 m at 0.05 m
    blocked[500, :900] = True  # a wall one map cell thin, with a 5 m gap at the east end
    coarser = GlobalPath(blocked, RES, (0.0, 0.0), (5.0, 45.0), 0.25, GlobalPathConfig(max_cells=60_000))
    assert coarser.field.size <= 60_000 and coarser.cell == pytest.approx(0.25)
    capped = GlobalPath(blocked, RES, (0.0, 0.0), (5.0, 45.0), 0.25, GlobalPathConfig(max_cells=1_000))
    assert capped.cell == pytest.approx(0.3)  # the robot's radius plus one map cell, at most
    for path in (coarser, capped):
        route = path.route(5.0, 5.0)
        assert route[-1] == (5.0, 45.0) and max(p[0] for p in route) > 45.0  # round the wall's end


def test_route_distance_reads_the_route_s_length_along_the_waypoint_s_bearing():
    plain = GlobalPath(walled_room(), RES, (0.0, 0.0), (1.0, 6.0), 0.25)
    far = GlobalPath(walled_room(), RES, (0.0, 0.0), (1.0, 6.0), 0.25, GlobalPathConfig(route_distance=True))
    scan = ring_scan(1.0, 2.0, 0.0, (9.0, 9.0))  # sees nothing off the map
    waypoint, point = plain.guide(pose(1.0, 2.0), scan), far.guide(pose(1.0, 2.0), scan)
    route = far.route(1.0, 2.0)
    length = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(route, route[1:]))
    assert math.hypot(point[0] - 1.0, point[1] - 2.0) == pytest.approx(length)
    assert math.atan2(point[1] - 2.0, point[0] - 1.0) == pytest.approx(math.atan2(waypoint[1] - 2.0, waypoint[0] - 1.0))


def closed_room() -> np.ndarray:
    """:func:`walled_room` with walls all round."""
    blocked = walled_room()
    blocked[:2, :], blocked[-2:, :], blocked[:, :2], blocked[:, -2:] = True, True, True, True
    return blocked


def cast_scan(blocked, x, y, yaw, range_max=4.0, n=180):
    """A 180-degree scan from (x, y, yaw) against ``blocked`` (at RES), marched in 0.01 m steps."""
    angles = -math.pi / 2 + math.pi * np.arange(n) / (n - 1)
    ranges = np.full(n, np.inf)
    for i, angle in enumerate(angles):
        for r in np.arange(0.01, range_max, 0.01):
            row, col = int((y + r * math.sin(angle + yaw)) / RES), int((x + r * math.cos(angle + yaw)) / RES)
            if not (0 <= row < blocked.shape[0] and 0 <= col < blocked.shape[1]) or blocked[row, col]:
                ranges[i] = r
                break
    return Scan(angle_min=-math.pi / 2, angle_max=math.pi / 2, angle_increment=math.pi / (n - 1),
                range_min=0.1, range_max=range_max, ranges=ranges)


def test_without_a_map_the_route_runs_straight_until_the_laser_sees_a_wall_then_round_what_it_saw():
    config = GlobalPathConfig(use_map=False)
    path = GlobalPath.unknown((1.0, 2.0), (1.0, 6.0), 0.25, config)
    assert path.cell == pytest.approx(0.1)
    assert path.origin == pytest.approx((1.0 - 8.0, 2.0 - 8.0)) and path.field.shape == (200, 160)
    assert all(abs(p[0] - 1.0) < 0.11 for p in path.route(1.0, 2.0))  # nothing known: straight at the goal
    seen = closed_room()
    path.guide(pose(1.0, 2.0, math.pi / 2), cast_scan(seen, 1.0, 2.0, math.pi / 2))
    assert path.marked.sum() > 50 and path.replans == 1  # the wall ahead blocked the route: replanned at once
    route = path.route(1.0, 2.0)
    assert route[-1] == (1.0, 6.0)
    xs, ys = np.array([p[0] for p in route]), np.array([p[1] for p in route])
    crossing = xs[np.flatnonzero((ys[:-1] < 4.0) & (ys[1:] >= 4.0))[0]]
    # the wall seen 2 m ahead runs from the west wall to x = 4.4 m (4 m range); the route passes one seen end
    # (round the east end, or west beyond the stretch of the west wall the laser saw): never through it
    assert crossing < 0.0 or crossing > 4.2


def test_without_a_map_a_waypoint_follower_finds_the_door_it_could_not_see():
    """Drive a unicycle (pure pursuit, no obstacle avoidance of its own) at a waypoint 0.5 m ahead, with the
    walls known only through a 4 m, 180-degree laser: it leaves the straight line, runs along the wall as it
    comes into view, and passes the door to the goal."""
    seen = closed_room()
    path = GlobalPath.unknown((1.0, 2.0), (1.0, 6.0), 0.25, GlobalPathConfig(use_map=False, lookahead=0.5))
    x, y, yaw = 1.0, 2.0, math.pi / 2
    for _ in range(1500):
        wx, wy = path.guide(pose(x, y, yaw), cast_scan(seen, x, y, yaw, n=60))
        turn = (math.atan2(wy - y, wx - x) - yaw + math.pi) % (2 * math.pi) - math.pi
        yaw += max(-0.3, min(0.3, turn))
        speed = 0.1 if abs(turn) < 0.5 else 0.0
        x, y = x + speed * math.cos(yaw), y + speed * math.sin(yaw)
        assert not seen[int(y / RES), int(x / RES)]  # never inside a wall
        if math.hypot(x - 1.0, y - 6.0) < 0.3:
            break
    assert math.hypot(x - 1.0, y - 6.0) < 0.3


def test_use_map_false_needs_the_laser():
    with pytest.raises(ValueError, match="obstacle_range"):
        GlobalPathConfig(use_map=False, obstacle_range=0.0)


def test_navenv_without_a_map_plans_on_free_ground_around_the_start_and_the_goal():
    from drl_nav.env import NavEnv

    env = NavEnv.from_world("test3", seed=0, global_path=GlobalPathConfig(use_map=False))
    env.reset(seed=0)
    start, goal = env.episode.start, env.episode.goal
    assert env.global_path.origin == pytest.approx((min(start.x, goal[0]) - 8.0, min(start.y, goal[1]) - 8.0))
    assert env.global_path.marked.any()  # the first scan's walls, and nothing of the map
    assert env.global_path._map_free[3:-3, 3:-3].all()  # free ground inside a ring at the grid's edge


@pytest.mark.parametrize("argv, expected", [([], None), (["--global-path"], True), (["--global-path", "map"], True),
                                            (["--global-path", "scan", "--lookahead", "3"], False)])
def test_the_cli_s_global_path_takes_map_or_scan(argv, expected):
    from drl_nav.cli import build_parser
    from drl_nav.eval.suites.registry import global_path_from_cli

    args = build_parser().parse_args(["evaluate", "--model", "dwa", "--out", "x"] + argv)
    config = global_path_from_cli(args)
    assert (config is None) if expected is None else (config.use_map is expected)
    if "--lookahead" in argv:
        assert config.lookahead == 3.0


def test_line_of_sight_keeps_the_waypoint_from_lying_across_a_corner():
    from drl_nav.sim.geometry import inflate

    blocked = np.ones((120, 120), dtype=bool)  # 6 x 6 m of rock with an L of 1 m corridors
    blocked[20:40, 0:100] = False  # y 1-2 m, x 0-5 m
    blocked[20:100, 80:100] = False  # x 4-5 m, y 1-5 m
    footprint = inflate(blocked, 0.15 / RES)  # the robot's 0.25 m, less one 0.1 m planner cell

    def crosses_rock(a, b):
        t = np.linspace(0.0, 1.0, 200)
        rows = ((a[1] + t * (b[1] - a[1])) / RES).astype(int)
        cols = ((a[0] + t * (b[0] - a[0])) / RES).astype(int)
        return bool(footprint[rows, cols].any())

    plain = GlobalPath(blocked, RES, (0.0, 0.0), (4.5, 4.5), 0.25, GlobalPathConfig(clearance=0.0))
    sighted = GlobalPath(blocked, RES, (0.0, 0.0), (4.5, 4.5), 0.25,
                         GlobalPathConfig(clearance=0.0, line_of_sight=True))
    robot = (3.0, 1.5)
    assert crosses_rock(robot, plain.waypoint(*robot))  # 2 m along the route: round the corner
    waypoint = sighted.waypoint(*robot)
    assert not crosses_rock(robot, waypoint) and math.hypot(waypoint[0] - 3.0, waypoint[1] - 1.5) > 0.8
    assert sighted.waypoint(4.5, 1.5) == plain.waypoint(4.5, 1.5)  # at the corner the line is clear again


def test_the_marks_grid_puts_the_laser_s_marks_where_they_were_seen():
    path = GlobalPath.unknown((1.0, 2.0), (1.0, 6.0), 0.25, GlobalPathConfig(use_map=False))
    path.guide(pose(1.0, 2.0, math.pi / 2), cast_scan(closed_room(), 1.0, 2.0, math.pi / 2))
    grid = path.marks_grid()
    assert grid.resolution == path.cell and grid.origin[:2] == path.origin
    rows, cols = np.nonzero(grid.values == 100)
    assert rows.size == path.marked.sum() and set(np.unique(grid.values)) == {0, 100}
    ys = grid.origin[1] + (rows + 0.5) * grid.resolution
    xs = grid.origin[0] + (cols + 0.5) * grid.resolution
    on_wall = (np.abs(ys - 4.0) < 0.2) | (xs < 0.2)  # the wall across y = 4 m, and the west wall
    assert on_wall.mean() > 0.95


def test_inflating_round_the_changed_marks_equals_inflating_the_whole_grid():
    from drl_nav.env.global_path import _inflate_cells, _reinflate_around

    rng = np.random.default_rng(4)
    for radius in (0.8, 2.5, 3.0):
        marked = np.zeros((45, 60), dtype=bool)
        marked[20, 30] = True
        inflated = _inflate_cells(marked, radius)
        for _ in range(150):
            before = marked.copy()
            # A scan's worth of change: marks set and cleared in one patch, which may touch the grid's edges.
            r, c = int(rng.integers(-5, 45)), int(rng.integers(-5, 60))
            patch = (slice(max(r, 0), max(r + 12, 0)), slice(max(c, 0), max(c + 12, 0)))
            marked[patch] = rng.random(marked[patch].shape) < 0.15
            marked[20, 30] = True  # some mark stays, as in the planner's windowed case
            changed = marked != before
            if changed.any():
                _reinflate_around(marked, inflated, changed, radius)
            np.testing.assert_array_equal(inflated, _inflate_cells(marked, radius))


def test_the_marks_inflated_in_a_scan_only_episode_are_those_of_the_whole_grid():
    from drl_nav.env.global_path import _inflate_cells

    env = NavEnv.from_world("test3", seed=0, global_path=GlobalPathConfig(use_map=False))
    env.reset(seed=2)
    rng = np.random.default_rng(0)
    for _ in range(150):
        _, _, terminated, truncated, _ = env.step(np.array([rng.uniform(0.0, 1.0), rng.uniform(-0.6, 0.6)]))
        route = env.global_path
        np.testing.assert_array_equal(route._marked_inflated, _inflate_cells(route.marked, route._radius_cells))
        if terminated or truncated:
            env.reset()
