"""World pictures: size, orientation (+y up), and the colours of goal, scan, boxes and path."""
from __future__ import annotations

import os
import subprocess
import sys

import cv2
import numpy as np
import pytest

from drl_nav.sim import SimConfig, Simulator, World, render
from drl_nav.sim.render import layout_for, render_world, save_world_png
from ros_fixtures import SRC_DIR


def make_sim(name: str, seed: int = 0) -> Simulator:
    sim = Simulator(World.load(name), SimConfig(), np.random.default_rng(seed))
    sim.reset(seed)
    return sim


def map_area(image: np.ndarray, layout) -> np.ndarray:
    return image[layout.map_top: layout.map_top + layout.map_height,
                 layout.map_left: layout.map_left + layout.map_width]


def count(image: np.ndarray, colour) -> int:
    return int(np.all(image == np.array(colour, dtype=np.uint8), axis=2).sum())


def pixel_of(layout, x: float, y: float, height_m: float):
    """(row, col) of map point (x, y) m on the canvas, +y up."""
    return (int(layout.map_top + (height_m - y) * layout.scale), int(layout.map_left + x * layout.scale))


@pytest.mark.parametrize("name, scale", [("train", None), ("test3", None), ("test1", 25.0)])
def test_image_has_the_layout_size(name, scale):
    sim = make_sim(name)
    image = render_world(sim, scan=sim.scan(), scale=scale)
    layout = layout_for(*sim.world.grid.size_m, scale=scale)
    assert image.shape == (layout.height, layout.width, 3)
    assert image.dtype == np.uint8
    assert layout.map_width == int(round(sim.world.grid.size_m[0] * layout.scale))
    if scale is None:
        assert max(layout.map_width, layout.map_height) == render.MAP_SIDE_PX


def test_goal_and_scan_colours_appear_on_the_map():
    sim = make_sim("train", seed=3)
    layout = layout_for(*sim.world.grid.size_m)
    plain = map_area(render_world(sim), layout)
    scanned = map_area(render_world(sim, scan=sim.scan()), layout)
    assert count(plain, render.GOAL_COLOUR) > 0
    assert count(scanned, render.GOAL_COLOUR) > 0
    assert count(plain, render.SCAN_COLOUR) == 0
    assert count(scanned, render.SCAN_COLOUR) > 20
    # The goal's red sits where the goal is.
    row, col = pixel_of(layout, *sim.episode.goal, sim.world.grid.size_m[1])
    image = render_world(sim)
    assert tuple(image[row, col]) == render.GOAL_COLOUR


def test_invalid_ranges_are_skipped():
    sim = make_sim("train")
    scan = sim.scan()
    scan.ranges = np.full_like(scan.ranges, np.nan)
    scan.ranges[::3] = np.inf
    scan.ranges[1::3] = -np.inf
    layout = layout_for(*sim.world.grid.size_m)
    image = render_world(sim, scan=scan)
    assert count(map_area(image, layout), render.SCAN_COLOUR) == 0


def test_plus_y_is_up():
    # test2 has a 1 x 1 m block at x 3-4, y 3-4 (lower left) and free space at (3.5, 16.5).
    sim = make_sim("test2")
    layout = layout_for(*sim.world.grid.size_m)
    image = render_world(sim)
    height_m = sim.world.grid.size_m[1]
    assert tuple(image[pixel_of(layout, 3.5, 3.5, height_m)]) == render.WALL_COLOUR
    assert tuple(image[pixel_of(layout, 3.5, 16.5, height_m)]) == render.FREE_COLOUR
    row, _ = pixel_of(layout, 3.5, 3.5, height_m)
    assert row > layout.map_top + layout.map_height / 2


def test_boxes_and_path_are_drawn():
    sim = make_sim("train")
    assert sim.episode.boxes
    layout = layout_for(*sim.world.grid.size_m)
    plain = map_area(render_world(sim), layout)
    assert count(plain, render.BOX_COLOUR) > 0
    assert count(plain, render.PATH_COLOUR) == 0
    start = sim.episode.start
    path = [(start.x, start.y), sim.episode.goal]
    with_path = map_area(render_world(sim, path=path), layout)
    assert count(with_path, render.PATH_COLOUR) > 0


def test_fixed_worlds_have_no_box_colour():
    sim = make_sim("test3")
    layout = layout_for(*sim.world.grid.size_m)
    assert count(map_area(render_world(sim), layout), render.BOX_COLOUR) == 0


def test_movers_are_drawn_where_they_are_in_their_shapes_colour():
    sim = make_sim("test4")
    layout = layout_for(*sim.world.grid.size_m)
    image = render_world(sim)
    height_m = sim.world.grid.size_m[1]
    for mover in sim.movers.states():  # a point inside it, behind its centre (the arrow starts there)
        speed = max(np.hypot(mover.vx, mover.vy), 1e-9)
        back = 0.25 * min(mover.sx, mover.sy)
        row, col = pixel_of(layout, mover.x - back * mover.vx / speed, mover.y - back * mover.vy / speed, height_m)
        assert tuple(image[row, col]) == render.mover_colour(mover.shape)
    static = make_sim("test1")
    for shape in ("disc", "box"):
        assert count(map_area(render_world(static), layout), render.mover_colour(shape)) == 0


def test_save_world_png_writes_the_picture(tmp_path):
    out = tmp_path / "world.png"
    assert save_world_png("test1", str(out), seed=4) == str(out)
    image = cv2.imread(str(out), cv2.IMREAD_COLOR)
    layout = layout_for(10.0, 10.0)
    assert image.shape == (layout.height, layout.width, 3)
    assert count(map_area(image, layout), render.SCAN_COLOUR) > 0
    assert count(map_area(image, layout), render.GOAL_COLOUR) > 0


def test_same_seed_same_picture(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    save_world_png("train", str(a), seed=9)
    save_world_png("train", str(b), seed=9)
    assert np.array_equal(cv2.imread(str(a)), cv2.imread(str(b)))


def test_render_needs_neither_matplotlib_nor_ros():
    code = (
        "import sys, drl_nav.sim.render\n"
        "bad = [m for m in sys.modules if m.split('.')[0] in ('matplotlib', 'rospy', 'rosgraph')]\n"
        "assert not bad, bad\n"
    )
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (env.get("PYTHONPATH"), str(SRC_DIR)) if p)
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, env=env)
    assert result.returncode == 0, result.stderr
