"""Exact ranges on hand-made grids, and agreement with brute force on random ones.

The tests taking ``backend`` run once on the compiled fast path (``libdrl_nav_raycast.so``, built by
``make setup``) and once on the numpy path.  The compiled one is skipped when the library is not
found, or fails when ``DRL_NAV_REQUIRE_ROS=1`` (``make test``, which builds and sources it).
"""
from __future__ import annotations

import math
import os

import numpy as np
import pytest

from drl_nav.sim import RayCaster, _raycast_c

RES = 0.1


def compiled_cast(monkeypatch):
    """The library's ``drl_nav_cast``, or skip (fail under ``make test``) when it is not built."""
    monkeypatch.delenv(_raycast_c.PURE_PYTHON_ENV, raising=False)
    function = _raycast_c.cast_function()
    if function is None:
        reason = "%s not found (make setup builds it; source .catkin_ws/devel/setup.bash)" % _raycast_c.LIBRARY_NAME
        if os.environ.get("DRL_NAV_REQUIRE_ROS") == "1":
            pytest.fail(reason, pytrace=False)
        pytest.skip(reason)
    return function


@pytest.fixture(params=["c", "numpy"])
def backend(request, monkeypatch):
    """Every RayCaster built in the test uses this path of ``cast``."""
    if request.param == "c":
        compiled_cast(monkeypatch)
    else:
        monkeypatch.setenv(_raycast_c.PURE_PYTHON_ENV, "1")
    return request.param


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
def test_exact_ranges_to_walls(x, y, heading, expected, backend):
    caster = RayCaster(walled(), RES, beam_angles=np.zeros(1), max_range=10.0)
    assert caster.backend == backend
    assert caster.cast(x, y, heading)[0] == pytest.approx(expected, abs=1e-9)


def test_a_single_cell_is_hit_on_its_near_face_and_missed_beside_it(backend):
    grid = np.zeros((50, 50), bool)
    grid[20, 30] = True  # the square [3.0, 3.1] x [2.0, 2.1]
    caster = RayCaster(grid, RES, beam_angles=np.zeros(1), max_range=10.0)
    assert caster.cast(1.0, 2.05, 0.0)[0] == pytest.approx(2.0, abs=1e-9)
    # Just below the cell: nothing until the map border (5 m wide map: blocked outside).
    assert caster.cast(1.0, 1.99, 0.0)[0] == pytest.approx(4.0, abs=1e-9)


def test_a_corner_cut_counts_as_a_hit(backend):
    grid = np.zeros((50, 50), bool)
    grid[20, 30] = True  # square [3.0, 3.1] x [2.0, 2.1]
    caster = RayCaster(grid, RES, beam_angles=np.zeros(1), max_range=10.0)
    # At 45 degrees through (3.0, 2.095): in by the left face, out by the top 7 mm later.
    heading = math.pi / 4
    start = (3.0 - 2.0 * math.cos(heading), 2.095 - 2.0 * math.sin(heading))
    assert caster.cast(start[0], start[1], heading)[0] == pytest.approx(2.0, abs=1e-9)


def test_out_of_range_is_inf_and_inside_an_obstacle_is_zero(backend):
    grid = walled(400)  # 40 m: the walls are beyond 10 m
    caster = RayCaster(grid, RES, beam_angles=np.array([0.0, 0.5]), max_range=10.0)
    assert np.isinf(caster.cast(20.0, 20.0, 0.0)).all()
    assert (caster.cast(0.05, 0.05, 0.0) == 0.0).all()


def test_random_grids_agree_with_exact_grid_traversal(backend):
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


def test_outside_the_map_or_at_nan_every_beam_is_zero(backend):
    caster = RayCaster(walled(), RES, origin_xy=(-1.0, 2.0), beam_angles=np.array([0.0, 1.0]), max_range=10.0)
    for x, y in ((-1.5, 3.0), (5.0, 3.0), (1.0, 1.9), (1.0, 7.5), (math.nan, 3.0), (1.0, math.nan)):
        assert (caster.cast(x, y, 0.3) == 0.0).all()


def test_compiled_and_numpy_paths_give_the_same_ranges(monkeypatch):
    """Many poses on random grids (4 % obstacles, walls), full rings and fans, several resolutions."""
    compiled_cast(monkeypatch)
    rng = np.random.default_rng(11)
    rings = (np.linspace(-math.pi, math.pi, 180, endpoint=False), np.linspace(-math.pi / 2, math.pi / 2, 61))
    compared = 0
    for trial in range(24):
        resolution = (0.05, 0.1, 0.25, 1.0)[trial % 4]
        rows, cols = rng.integers(20, 90, 2)
        grid = rng.random((rows, cols)) < 0.04
        if trial % 3:
            grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = True
        origin = tuple(rng.uniform(-3.0, 3.0, 2))
        max_range = rng.uniform(1.0, 12.0) * resolution * 10
        caster = RayCaster(grid, resolution, origin, rings[trial % 2], max_range=max_range)
        assert caster.backend == "c"
        width, height = cols * resolution, rows * resolution
        for pose in range(40):
            # A little outside the map too.  (Not on cell faces: see the test below.)
            x = origin[0] + rng.uniform(-0.05, 1.05) * width
            y = origin[1] + rng.uniform(-0.05, 1.05) * height
            heading = rng.uniform(-4.0, 4.0) if pose % 7 else 0.0
            got, want = caster.cast(x, y, heading), caster._cast_numpy(x, y, heading)
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-9, err_msg="pose %r" % ((x, y, heading),))
            compared += np.isfinite(want).sum()
    assert compared > 50000  # most beams hit something


@pytest.mark.parametrize("offset", [0.0, 1e-12, 1e-7])
def test_a_sensor_on_the_face_of_a_blocked_cell_sees_past_it(offset, backend):
    # The numpy path's coarse samples are float32: at t = 0 the sample can round into the blocked cell.
    grid = walled()
    grid[20, 31] = True  # the square [3.1, 3.2] x [2.0, 2.1]
    angles = np.array([-1.0, 0.0, 1.0])
    caster = RayCaster(grid, RES, beam_angles=angles, max_range=10.0)
    x, y = 3.2 + offset, 2.05
    want = [reference_range(grid, x, y, a, 10.0) for a in angles]
    np.testing.assert_allclose(caster.cast(x, y, 0.0), want, rtol=0, atol=1e-9)


def test_a_ray_through_a_grid_vertex_steps_vertically_first(monkeypatch):
    """At an exact tie of the two crossings the traversal enters the cell above (``t_x < t_y`` else y)."""
    cast = compiled_cast(monkeypatch)
    diagonal = math.sqrt(0.5)
    beam = np.array([diagonal])  # cos = sin exactly: every vertex on the ray is an exact tie

    def range_from_centre_of_cell_2_2(blocked_cells):
        grid = np.zeros((8, 8), np.uint8)
        for row, col in blocked_cells:
            grid[row, col] = 1
        out = np.empty(1)
        cast(grid, 8, 8, 2.5, 2.5, 1.0, 0.0, beam, beam, 1, 100.0, 1.0, 100.0, out)
        return out[0]

    first_vertex = 0.5 / diagonal
    assert range_from_centre_of_cell_2_2([(3, 2)]) == pytest.approx(first_vertex, abs=1e-12)  # the cell above
    # The cell to the right is only touched at its corner; the ray leaves the grid through the top.
    assert range_from_centre_of_cell_2_2([(2, 3)]) == pytest.approx(5.5 / diagonal, abs=1e-12)
    assert range_from_centre_of_cell_2_2([(3, 3)]) == pytest.approx(first_vertex, abs=1e-12)  # diagonal


def test_without_the_library_or_with_pure_python_the_numpy_path_runs(monkeypatch):
    grid = walled()
    monkeypatch.setenv(_raycast_c.PURE_PYTHON_ENV, "1")
    assert RayCaster(grid, RES).backend == "numpy"
    monkeypatch.delenv(_raycast_c.PURE_PYTHON_ENV)
    monkeypatch.setattr(_raycast_c, "_loaded", [])
    monkeypatch.setattr(_raycast_c, "candidate_paths", lambda: ["/nonexistent/" + _raycast_c.LIBRARY_NAME])
    caster = RayCaster(grid, RES, beam_angles=np.zeros(1))
    assert caster.backend == "numpy"
    assert caster.cast(2.55, 2.55, 0.0)[0] == pytest.approx(4.9 - 2.55, abs=1e-9)


def test_the_library_is_looked_for_in_the_env_var_then_the_sourced_prefixes(monkeypatch):
    name = _raycast_c.LIBRARY_NAME
    monkeypatch.setenv(_raycast_c.LIBRARY_ENV, "/explicit/lib.so")
    monkeypatch.setenv("CMAKE_PREFIX_PATH", os.pathsep.join(["/ws/devel", "/opt/ros/noetic"]))
    monkeypatch.setenv("LD_LIBRARY_PATH", "/ws/devel/lib")
    paths = _raycast_c.candidate_paths()
    assert paths[:4] == [
        "/explicit/lib.so", "/ws/devel/lib/" + name, "/opt/ros/noetic/lib/" + name, "/ws/devel/lib/" + name,
    ]
    assert paths[-2].endswith(os.path.join(".catkin_ws", "devel", "lib", name))
    assert paths[-1] == os.path.join(os.path.dirname(os.path.realpath(_raycast_c.__file__)), name)  # pip install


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
