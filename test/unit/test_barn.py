"""The BARN suite: protocol geometry, score, split, cache, and a short run of the real suite."""
from __future__ import annotations

import math
import os

import numpy as np
import pytest

from drl_nav.eval.episodes.records import EpisodeRecord
from drl_nav.eval.suites import registry
from drl_nav.eval.suites.barn import run_barn, score_record, select_worlds
from drl_nav.eval.suites.barn_protocol import (
    BARN_INDICES,
    BarnProtocol,
    barn_score,
    barn_split,
    first_arrival_step,
    lattice_to_world,
    reference_path_length,
)
from drl_nav.eval.suites.barn_worlds import BarnWorld, default_barn_source, load_barn_worlds, read_barn_source
from drl_nav.eval.suites.registry import SuiteOptions, get_suite, register_suite, run_suite, suite_names
from drl_nav.sim import World


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("DRL_NAV_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_score_formula_on_hand_computed_numbers():
    # T_opt = 10 m / 2 m/s = 5 s: the time is clipped to [10, 40] s.
    assert barn_score(True, 8.0, 5.0) == pytest.approx(0.5)
    assert barn_score(True, 10.0, 5.0) == pytest.approx(0.5)
    assert barn_score(True, 20.0, 5.0) == pytest.approx(0.25)
    assert barn_score(True, 50.0, 5.0) == pytest.approx(0.125)
    assert barn_score(False, 8.0, 5.0) == 0.0
    assert barn_score(True, 8.0, 5.0, time_clip=(4.0, 8.0)) == pytest.approx(0.25)  # the other run.py version


def test_protocol_geometry():
    protocol = BarnProtocol()
    sx, sy, yaw = protocol.start
    gx, gy = protocol.goal
    assert math.hypot(gx - sx, gy - sy) == pytest.approx(10.0)
    assert (math.cos(yaw), math.sin(yaw)) == pytest.approx((0.0, 1.0))  # facing the goal, along +y
    assert protocol.max_steps(0.1) == 1000
    # Lattice cell (c, r) -> x = c * 0.15 - 0.075 - 4.5, y = r * 0.15 + 0.075 + 5.
    np.testing.assert_allclose(lattice_to_world([[0, 0], [15, 29]]), [[-4.575, 5.075], [-2.325, 9.425]])
    # start -> (-2.325, 5.075) -> goal.
    expected = math.hypot(0.075, 2.075) + math.hypot(0.075, 7.925)
    assert reference_path_length(np.array([[15, 0]])) == pytest.approx(expected)


def test_split_is_disjoint_and_covers_the_shipped_worlds():
    assert len(BARN_INDICES) == 250 and 0 not in BARN_INDICES and 6 not in BARN_INDICES and 299 in BARN_INDICES
    train, validation = barn_split()
    assert len(train) == 200 and len(validation) == 50
    assert not set(train) & set(validation) and sorted(train + validation) == list(BARN_INDICES)
    assert validation[:3] == [5, 10, 15]


def test_world_selection():
    assert select_worlds(None) is None and select_worlds("all") is None
    assert select_worlds("validation") == barn_split()[1] and len(select_worlds("train")) == 200
    assert select_worlds("1,5,10-12") == [1, 5, 10, 11, 12]
    with pytest.raises(ValueError, match="--barn-worlds"):
        select_worlds("first ten")


def test_first_arrival_and_scoring_of_a_record():
    xs = np.array([0.0, 0.0, 0.0, 0.0, 0.0])
    ys = np.array([0.0, 5.0, 8.5, 9.2, 9.2])  # + 3: y = 11.5 is 1.5 m short, 12.2 is within 1 m
    assert first_arrival_step(xs - 2.25, ys + 3.0, (-2.25, 13.0), 1.0) == 3
    record = EpisodeRecord(agent="td3", world="barn_1", index=0, seed=0, nominal=True, noise_std=0.0, dropout=0.0,
                           outcome="collision", steps=4, episode_return=0.0, path_length=9.2,
                           shortest_path_length=12.0, mean_abs_omega=0.0, min_clearance=0.0,
                           start=(-2.25, 3.0, math.pi / 2), goal=(-2.25, 13.0), xs=xs - 2.25, ys=ys + 3.0)
    world = BarnWorld(index=1, path="unused", reference_length=10.0)
    run = score_record(record, world, BarnProtocol(), control_period=0.1, own_v_max=1.0)
    # Within 1 m at step 3 (0.3 s): a BARN success even though the episode went on to collide.
    assert run.outcome == "success" and run.time_s == pytest.approx(0.3) and run.outcome_tol == "collision"
    assert not run.success_tol
    assert run.score_challenge == pytest.approx(barn_score(True, 0.3, 5.0))
    assert run.score_own == pytest.approx(barn_score(True, 0.3, 10.0))


def test_shipped_tarball_and_cached_import(cache):
    worlds, paths = read_barn_source(default_barn_source())
    assert sorted(worlds) == list(BARN_INDICES) and sorted(paths) == list(BARN_INDICES)
    loaded = load_barn_worlds(indices=[1, 2])
    assert [w.index for w in loaded] == [1, 2]
    assert loaded[0].path.startswith(str(cache)) and os.path.isfile(loaded[0].path)
    world = World.load(loaded[0].path)
    assert world.name == "barn_1" and world.scenario.goal == (-2.25, 13.0) and world.scenario.max_steps == 1000
    # Every cell of the reference path is free on the raster.
    for x, y in lattice_to_world(paths[1]):
        row, col = world.grid.world_to_cell(x, y)
        assert not world.grid.blocked[row, col]
    mtime = os.path.getmtime(loaded[0].path)
    again = load_barn_worlds(indices=[1])
    assert again[0].path == loaded[0].path and os.path.getmtime(again[0].path) == mtime  # not imported again


def test_suite_registry():
    assert "barn" in suite_names()
    seen = []
    register_suite("test_echo", lambda options: seen.append(options.models) or {"n": len(options.models)}, "echo")
    try:
        assert run_suite("test_echo", SuiteOptions(models=("a", "b"), out="x")) == {"n": 2} and seen == [("a", "b")]
    finally:
        registry._SUITES.pop("test_echo", None)
    with pytest.raises(ValueError, match="unknown suite 'bran' \\(did you mean 'barn'\\?\\)"):
        get_suite("bran")


def test_short_barn_run_with_dwa(cache, tmp_path):
    summary = run_barn(["dwa"], str(tmp_path / "out"), indices=[1], runs=2, max_steps=30, jobs=1, progress=False)
    dwa = summary["agents"]["dwa"]
    assert dwa["all"]["n_runs"] == 2 and dwa["nominal"]["n_runs"] == 1 and dwa["noisy"]["n_runs"] == 1
    assert dwa["all"]["timeout_rate"] == 1.0 and dwa["all"]["score_challenge"] == 0.0  # 3 s cannot reach 10 m
    for name in ("barn_runs.csv", "barn.json", "barn.md"):
        assert os.path.isfile(tmp_path / "out" / name)
    # A footprint too wide for the channel's start area makes the world unreachable: a failure, not a crash.
    wide = run_barn(["dwa"], str(tmp_path / "wide"), indices=[1], runs=1, max_steps=30, jobs=1, progress=False,
                    footprint_radius=2.5)
    assert wide["unreachable"] == [1] and wide["agents"]["dwa"]["all"]["unreachable_rate"] == 1.0


def test_world_selection_has_no_duplicates_and_no_silent_empty_range(cache, tmp_path):
    assert select_worlds("1-3,2,3") == [1, 2, 3]
    with pytest.raises(ValueError, match="--barn-worlds.*10-5"):
        select_worlds("10-5")
    # A world named twice is played once: its runs are not counted twice.
    summary = run_barn(["dwa"], str(tmp_path / "out"), indices=[1, 1], runs=1, max_steps=5, jobs=1, progress=False)
    assert summary["worlds"] == [1] and summary["agents"]["dwa"]["all"]["n_runs"] == 1
