"""Exact ranges on hand-made grids, and agreement with brute force on random ones."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drl_nav.sim import RayCaster

RES = 0.1


def walled(n=50):
    grid = np.zeros((n, n), bool)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = True
    return grid


@pytest.mark.parametrize(
    "x, y, heading, expected",
    [
        (2.55, 2.55, 0.0, 4.9 - 2.55),          # +x to the inner face of the right wall at 4.9 m
        (2.55, 2.55, math.pi, 2.55 - 0.1),      # -x to the left wall's inner face at 0.1 m
        (2.55, 2.55, math.pi / 2, 4.9 - 2.55),  # +y
        (2.55, 2.55, -math.pi / 2, 2.55 - 0.1),
        (1.0, 1.0, math.pi / 4, (4.9 - 1.0) * math.sqrt(2.0)),  # diagonal into the far corner
    ],
)
def test_exact_ranges_to_walls(x, y, heading, expected):
    caster = RayCaster(walled(), RES, beam_angles=np.zeros(1), max_range=10.0)
    assert caster.cast(x, y, heading)[0] == pytest.approx(expected, abs=1e-9)


def test_a_single_cell_is_hit_on_its_near_face_and_missed_beside_it():
    grid = np.zeros((50, 50), bool)
    grid[20, 30] = True  # the square [3.0, 3.1] x [2.0, 2.1]
    caster = RayCaster(grid, RES, beam_angles=np.zeros(1), max_range=10.0)
    assert caster.cast(1.0, 2.05, 0.0)[0] == pytest.approx(2.0, abs=1e-9)
    # Just below the cell: nothing until the map border (5 m wide map: blocked outside).
    assert caster.cast(1.0, 1.99, 0.0)[0] == pytest.approx(4.0, abs=1e-9)


def test_a_corner_cut_counts_as_a_hit():
    grid = np.zeros((50, 50), bool)
    grid[20, 30] = True  # square [3.0, 3.1] x [2.0, 2.1]
    caster = RayCaster(grid, RES, beam_angles=np.zeros(1), max_range=10.0)
    # At 45 degrees through (3.0, 2.095): in by the left face, out by the top 7 mm later.
    heading = math.pi / 4
    start = (3.0 - 2.0 * math.cos(heading), 2.095 - 2.0 * math.sin(heading))
    assert caster.cast(start[0], start[1], heading)[0] == pytest.approx(2.0, abs=1e-9)


def test_out_of_range_is_inf_and_inside_an_obstacle_is_zero():
    grid = walled(400)  # 40 m: the walls are beyond 10 m
    caster = RayCaster(grid, RES, beam_angles=np.array([0.0, 0.5]), max_range=10.0)
    assert np.isinf(caster.cast(20.0, 20.0, 0.0)).all()
    assert (caster.cast(0.05, 0.05, 0.0) == 0.0).all()


def test_random_grids_agree_with_exact_grid_traversal():
    rng = np.random.default_rng(7)
    angles = np.linspace(-math.pi / 2, math.pi / 2, 61)
    for _ in range(20):
        grid = rng.random((60, 60)) < 0.04
        grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = True
        caster = RayCaster(grid, RES, beam_angles=angles, max_range=4.0)
        x, y = rng.uniform(0.5, 5.5, 2)
        if grid[int(y / RES), int(x / RES)]:
            continue
        heading = rng.uniform(-math.pi, math.pi)
        got = caster.cast(x, y, heading)
        want = np.array([reference_range(grid, x, y, heading + a, 4.0) for a in angles])
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


def reference_range(grid, x, y, angle, max_range):
    """Textbook Amanatides-Woo traversal, one cell at a time (slow, obviously right)."""
    dx, dy = math.cos(angle), math.sin(angle)
    cx, cy = int(math.floor(x / RES)), int(math.floor(y / RES))
    step_x = 1 if dx > 0 else -1
    step_y = 1 if dy > 0 else -1
    t_x = ((cx + (step_x > 0)) * RES - x) / dx if dx != 0 else math.inf
    t_y = ((cy + (step_y > 0)) * RES - y) / dy if dy != 0 else math.inf
    dt_x = RES / abs(dx) if dx != 0 else math.inf
    dt_y = RES / abs(dy) if dy != 0 else math.inf
    while True:
        if t_x < t_y:
            t, cx, t_x = t_x, cx + step_x, t_x + dt_x
        else:
            t, cy, t_y = t_y, cy + step_y, t_y + dt_y
        if t > max_range:
            return math.inf
        if not (0 <= cx < grid.shape[1] and 0 <= cy < grid.shape[0]) or grid[cy, cx]:
            return t
