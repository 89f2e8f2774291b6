"""Trajectory figures of a world with movers draw each mover's track (faded) and its final outline."""
from __future__ import annotations

import numpy as np

from drl_nav.baselines.dwa import DWAPolicy
from drl_nav.eval.episodes.protocol import episode_plan
from drl_nav.eval.episodes.runner import WorldEnvs, run_episode
from drl_nav.eval.outputs.trajectories import MapFigure, PathStyle, draw_episode_figure
from drl_nav.sim.world import World


def test_records_carry_mover_tracks_and_figures_draw_them():
    world = World.load("crossing")
    spec = episode_plan(world, episodes=1)[0]
    record = run_episode(WorldEnvs(world, max_steps=20), DWAPolicy(), spec)
    count = world.scenario.movers.count
    assert record.mover_xy.shape == (record.steps + 1, count, 2) and len(record.movers) == count
    assert np.abs(record.mover_xy[-1] - record.mover_xy[0]).max() > 0.0
    image = draw_episode_figure(world, [PathStyle("DWA path", (180, 0, 180), record)], "t")
    bare = record.__class__(**{**record.__dict__, "mover_xy": None, "movers": ()})
    without = draw_episode_figure(world, [PathStyle("DWA path", (180, 0, 180), bare)], "t")
    assert image.shape == without.shape and (image != without).any()
    figure = MapFigure(world, record, "t")
    figure.mover_tracks(record)
    assert any(label.startswith("moving ") for label, _, _ in figure.legend)
    # Where the last mover ended, the figure differs from the map without movers.
    col, row = (int(round(v)) for v in figure.px(*record.mover_xy[-1, -1]))
    plain = MapFigure(world, bare, "t")
    window = (slice(row - 12, row + 13), slice(col - 12, col + 13))
    assert (figure.image[window] != plain.image[window]).any()


def test_static_world_records_have_no_mover_tracks():
    world = World.load("test1")
    record = run_episode(WorldEnvs(world, max_steps=3), DWAPolicy(), episode_plan(world, episodes=1)[0])
    assert record.mover_xy is None and record.movers == ()
