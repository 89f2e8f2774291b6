"""What an evaluation's OUT holds: only this run's results, a writable folder, Markdown tables that render, and
trajectory figures that fit maps of any size and origin."""
from __future__ import annotations

import errno
import importlib
import re

import cv2
import numpy as np
import pytest

from drl_nav.config import ConfigError
from drl_nav.eval import evaluate
from drl_nav.eval.episodes.records import EpisodeRecord
from drl_nav.eval.outputs import trajectories
from drl_nav.eval.outputs.trajectories import MapFigure, PathStyle, draw_episode_figure, tile_images
from drl_nav.sim import render
from drl_nav.sim.world import World

QUICK = dict(max_steps=4, jobs=1, progress=False, print_table=False)


def listing(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_a_rerun_into_the_same_out_leaves_only_its_own_results(tmp_path):
    out = tmp_path / "out"
    evaluate(["dwa"], "test1,test4", episodes=2, out=str(out), record_bags=True, noise_sweep_episodes=1, **QUICK)
    (out / "notes.txt").write_text("mine\n")
    evaluate(["dwa"], "test1", episodes=1, out=str(out), **QUICK)
    fresh = tmp_path / "fresh"
    evaluate(["dwa"], "test1", episodes=1, out=str(fresh), **QUICK)
    assert listing(out) == sorted(listing(fresh) + ["notes.txt"])  # no test4 figure, noise file or old bag
    report = (out / "report.md").read_text()
    assert "test4" not in report and "Noise robustness" not in report
    assert report == (fresh / "report.md").read_text()


def test_an_out_that_cannot_be_written_is_refused_before_any_episode(tmp_path, monkeypatch):
    in_the_way = tmp_path / "a_file"
    in_the_way.write_text("")
    with pytest.raises(ConfigError, match="--out .*a_file: cannot write the evaluation there"):
        evaluate(["dwa"], "test1", episodes=1, out=str(in_the_way), **QUICK)

    def read_only(*args, **kwargs):
        raise OSError(errno.EROFS, "Read-only file system")

    earlier = tmp_path / "earlier"
    evaluate(["dwa"], "test1", episodes=1, out=str(earlier), **QUICK)
    before = listing(earlier)
    monkeypatch.setattr("tempfile.mkstemp", read_only)
    evaluate_module = importlib.import_module("drl_nav.eval.evaluate")  # drl_nav.eval.evaluate is the function
    monkeypatch.setattr(evaluate_module, "play_plans", lambda *a, **k: pytest.fail("episodes were played"))
    with pytest.raises(ConfigError, match="Read-only file system"):
        evaluate(["dwa"], "test1", episodes=1, out=str(earlier), **QUICK)
    assert listing(earlier) == before  # the earlier results are kept


def test_every_markdown_table_in_the_report_has_as_many_cells_as_columns(tmp_path):
    evaluate(["dwa"], "test1,test2", episodes=2, out=str(tmp_path), figures=False, **QUICK)
    lines = (tmp_path / "report.md").read_text().splitlines()
    tables = 0
    for k, line in enumerate(lines):
        if re.fullmatch(r"\|(---\|)+", line):  # a delimiter row: the header is above it, the rows below
            tables += 1
            columns = line.count("---")
            body = lines[k + 1:]
            rows = [lines[k - 1]] + body[:next((n for n, row in enumerate(body) if not row.startswith("|")), len(body))]
            for row in rows:
                cells = re.split(r"(?<!\\)\|", row)[1:-1]
                assert len(cells) == columns, row
    assert tables >= 3  # all agents and worlds, test1 beside the paper, test2
    assert "\\|omega\\| (rad/s)" in "\n".join(lines)


def write_world(folder, name, width_m, height_m, origin, start=None, goal=None):
    """A walled map_server world of ``width_m`` x ``height_m`` m at 0.05 m cells."""
    res = 0.05
    rows, cols = int(round(height_m / res)), int(round(width_m / res))
    image = np.full((rows, cols), 254, np.uint8)
    image[:3, :] = image[-3:, :] = 0
    image[:, :3] = image[:, -3:] = 0
    cv2.imwrite(str(folder / (name + ".pgm")), image)
    scenario = ""
    if start is not None:
        scenario = "scenario:\n  start: [%g, %g, 0.0]\n  goal: [%g, %g]\n" % (start + goal)
    (folder / (name + ".yaml")).write_text(
        "image: %s.pgm\nresolution: %g\norigin: [%g, %g, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
        "free_thresh: 0.196\n%s" % (name, res, origin[0], origin[1], scenario))
    return World.load(str(folder / (name + ".yaml")))


def record_on(world, xs, ys, outcome):
    return EpisodeRecord(agent="a", world=world.name, index=0, seed=0, nominal=True, noise_std=0.0, dropout=0.0,
                         outcome=outcome, steps=len(xs) - 1, episode_return=0.0, path_length=1.0,
                         shortest_path_length=1.0, mean_abs_omega=0.0, min_clearance=0.1,
                         start=(float(xs[0]), float(ys[0]), 0.0), goal=(float(xs[-1]), float(ys[-1])),
                         xs=np.asarray(xs, float), ys=np.asarray(ys, float))


def test_ticks_of_a_large_map_with_an_odd_origin_are_round_and_apart(tmp_path):
    world = write_world(tmp_path, "big", 40.0, 40.0, (-20.3, -15.7))
    figure = MapFigure(world, record_on(world, [0.0, 1.0], [0.0, 1.0], "goal"), "t")
    tick_step, round_values = trajectories.tick_step, trajectories.round_values
    step = tick_step(figure.scale)
    assert step == 5.0 and step * figure.scale >= 56  # labels such as '-15' do not run into each other
    assert round_values(-20.3, 19.7, step) == [-20.0, -15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0]
    assert round_values(0.0, 10.0, tick_step(64.0)) == [float(k) for k in range(11)]  # the shipped 10 m worlds
    assert str(round_values(-1.0, 1.0, 1.0)[1]) == "0.0"  # never a '-0' label
    # A tick of the x axis at x = 0 m, none at the origin's -20.3 m.
    bottom = figure.top + figure.map_h
    tick_row = figure.image[bottom + 2]
    dark = np.flatnonzero((tick_row == render.TEXT_COLOUR).all(axis=1))
    assert int(round(figure.px(0.0, 0.0)[0])) in dark
    assert int(round(figure.px(-20.3, 0.0)[0])) not in dark


def test_the_legend_of_a_flat_map_is_not_cut_off(tmp_path):
    world = write_world(tmp_path, "corridor", 20.0, 2.5, (0.0, 0.0), start=(1.0, 1.25), goal=(18.0, 1.25))
    crash = record_on(world, [1.0, 5.0], [1.25, 1.25], "collision")
    stuck = record_on(world, [1.0, 9.0], [1.25, 1.5], "timeout")
    image = draw_episode_figure(world, [PathStyle("crash", (255, 0, 0), crash), PathStyle("stuck", (0, 0, 255), stuck)],
                                "t")
    figure = MapFigure(world, crash, "t")
    rows = 7  # wall, start, goal, two paths, collision, timeout
    last_row_centre = figure.top + 24 + (rows - 1) * 24 + 12
    assert image.shape[0] > last_row_centre + 8
    legend = image[last_row_centre - 8: last_row_centre + 8, figure.left + figure.map_w:]
    assert (legend != render.BACKGROUND_COLOUR).any(axis=2).any()  # the timeout row is drawn
    tall = np.zeros((30, 20, 3), np.uint8)
    tiled = tile_images([tall, np.zeros((20, 20, 3), np.uint8), tall], columns=2)
    assert tiled.shape == (60, 40, 3)
