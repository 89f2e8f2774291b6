"""The path distance of the training reward: detours count, open ground is straight-line distance."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drl_nav.env.path_distance import PathDistance
from drl_nav.sim.shortest_path import distance_field


def test_distance_field_on_open_ground_is_the_octile_distance():
    field = distance_field(np.ones((5, 7), dtype=bool), (2, 3), cell=0.5)
    assert field[2, 3] == 0.0
    assert field[2, 6] == pytest.approx(1.5)
    assert field[0, 1] == pytest.approx(0.5 * 2 * math.sqrt(2.0))


def test_distance_field_goes_round_a_wall_and_leaves_closed_rooms_at_inf():
    free = np.ones((7, 7), dtype=bool)
    free[3, :6] = False  # a wall with a gap at the right-hand end
    free[0, 5], free[1, 6], free[0, 6], free[1, 5] = False, False, True, False  # cell (0, 6) walled in
    field = distance_field(free, (5, 0), cell=1.0)
    assert field[1, 0] > 4.0 + 5.0  # straight down is 4 cells, but the way round is through column 6
    assert math.isinf(field[0, 6])
    assert math.isinf(field[3, 0])


def test_path_distance_in_metres_behind_a_wall_and_near_the_goal():
    blocked = np.zeros((100, 100), dtype=bool)  # 5 m x 5 m at 0.05 m
    blocked[48:52, 0:80] = True  # wall at y = 2.4 .. 2.6 m from x = 0 to 4 m
    path = PathDistance(blocked, 0.05, (0.0, 0.0), goal_xy=(1.0, 1.0), robot_radius=0.25, cell=0.1)
    assert path(1.03, 1.04) == pytest.approx(0.05)  # near the goal: the straight line
    steps = [path(3.0 - 0.01 * i, 1.0) for i in range(100)]
    assert np.all(np.diff(steps) < 0) and np.all(np.diff(steps) > -0.02)  # smooth: no jumps at cell borders
    assert path(3.0, 1.0) == pytest.approx(2.0, abs=0.15)  # open ground: about the straight line
    behind = path(1.0, 4.0)  # 3 m straight, but round the wall's end at x = 4 m
    assert behind > 2 * math.hypot(3.0, 1.5) - 0.3
    assert path(0.0, 2.5) > 0.0  # inside the wall's inflation: the nearest reachable cell's value


def test_shaping_measures_progress_along_the_path_in_navenv():
    from drl_nav.env import NavEnv
    from drl_nav.env.shaping import ProgressShaping, TrainingReward

    env = ProgressShaping(NavEnv.from_world("train", seed=0), TrainingReward(progress=10.0, path_distance=True))
    _, info = env.reset(seed=1000000)
    assert env._distance >= info["distance_to_goal"] - 1e-9
    before = env._distance
    _, shaped, _, _, info = env.step(np.array([1.0, 0.0]))
    assert shaped == pytest.approx(info["paper_reward"] + 10.0 * (before - env._distance))


# Path distances (m) that the training reward's previous implementation (before SPL and the reward shared one
# routine) gave in the train world: the reward must not change.  (reset seed, point) -> value.
_RECORDED = {
    (1000000, "start"): 5.648236278883706, (1000000, (2.0, 3.0)): 6.901219330881968,
    (1000000, (8.5, 1.5)): 6.216295090390219, (1000001, "start"): 4.760803143952174,
    (1000001, (2.0, 3.0)): 7.715432893255064, (1000001, (8.5, 1.5)): 11.776093065034873,
    (1000002, "start"): 4.283176793029229, (1000002, (8.5, 1.5)): 3.081407912356704,
}


def test_path_distances_in_the_train_world_are_the_recorded_ones():
    from drl_nav.env import NavEnv

    env = NavEnv.from_world("train", seed=0)
    for seed in sorted({s for s, _ in _RECORDED}):
        env.reset(seed=seed)
        sim = env.simulator
        grid = sim.world.grid
        path = PathDistance(sim.blocked, grid.resolution, grid.origin[:2], sim.episode.goal[:2],
                            sim.config.robot.radius)
        for (key_seed, point), value in _RECORDED.items():
            if key_seed == seed:
                xy = (sim.episode.start.x, sim.episode.start.y) if point == "start" else point
                assert path(*xy) == value, (seed, point)  # bit for bit
