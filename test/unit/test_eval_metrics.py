"""Metrics of the evaluation: SPL, outcome rates, N_coll, the nominal/repeats split, 10-episode blocks."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drl_nav.eval.episodes.records import EpisodeRecord, spl_term
from drl_nav.eval.metrics.aggregate import block_means, collect_metrics, spl, summarise, world_metrics


def record(outcome="goal", steps=100, ret=50.0, path=10.0, shortest=10.0, index=0, nominal=True, agent="td3",
           world="test1", omega=0.1, clearance=0.3, noise=0.0):
    return EpisodeRecord(agent=agent, world=world, index=index, seed=100 + index, nominal=nominal, noise_std=noise,
                         dropout=0.0, outcome=outcome, steps=steps, episode_return=ret, path_length=path,
                         shortest_path_length=shortest, mean_abs_omega=omega, min_clearance=clearance,
                         start=(1.0, 1.0, 0.0), goal=(5.0, 5.0), xs=np.array([1.0, 2.0]), ys=np.array([1.0, 2.0]))


def test_spl_term_weights_success_by_the_shortest_over_the_longer_path():
    assert spl_term(True, 10.0, 12.5) == pytest.approx(0.8)
    assert spl_term(True, 10.0, 9.0) == pytest.approx(1.0)  # shorter than the grid path: capped at 1
    assert spl_term(False, 10.0, 10.0) == 0.0
    assert spl_term(True, math.inf, 10.0) == 0.0


def test_spl_is_the_mean_of_the_episode_terms():
    records = [record(path=12.5), record(path=10.0), record("collision", path=3.0), record("timeout", path=20.0)]
    assert spl(records) == pytest.approx((0.8 + 1.0 + 0.0 + 0.0) / 4)


def test_rates_counts_and_means():
    records = [record("goal", steps=100, ret=80.0), record("goal", steps=200, ret=60.0),
               record("collision", steps=10, ret=-100.0, clearance=0.0), record("timeout", steps=300, ret=20.0)]
    m = summarise(records)
    assert m["n_episodes"] == 4
    assert (m["success_rate"], m["collision_rate"], m["timeout_rate"]) == (0.5, 0.25, 0.25)
    assert (m["n_success"], m["n_coll"], m["n_timeout"]) == (2, 1, 1)
    assert m["mean_return"] == pytest.approx(15.0)
    assert m["mean_steps"] == pytest.approx(152.5)
    assert m["mean_steps_to_goal"] == pytest.approx(150.0)
    assert m["min_clearance"] == pytest.approx(0.225)
    assert m["worst_clearance"] == 0.0
    assert m["n_recovered"] == 0


def test_episodes_with_a_recovery_turn_are_counted():
    import dataclasses

    records = [dataclasses.replace(record(), recoveries=n) for n in (0, 2, 1, 0)]
    assert summarise(records)["n_recovered"] == 2


def test_no_success_gives_no_steps_to_goal():
    assert summarise([record("collision")])["mean_steps_to_goal"] is None


def test_fixed_world_has_nominal_and_repeat_blocks():
    records = [record("goal", steps=150, ret=84.0, index=0, nominal=True)]
    records += [record("goal" if i % 2 else "collision", steps=100 + i, index=i, nominal=False, noise=0.02)
                for i in range(1, 5)]
    m = world_metrics(records)
    assert m["nominal"]["steps"] == 150 and m["nominal"]["return"] == 84.0 and m["nominal"]["collision"] is False
    assert m["repeats"]["n_episodes"] == 4 and m["repeats"]["success_rate"] == 0.5
    assert m["repeats"]["noise_std"] == pytest.approx(0.02)
    assert m["n_episodes"] == 5


def test_random_world_has_no_repeat_block():
    assert "repeats" not in world_metrics([record(index=i) for i in range(3)])


def test_collect_metrics_layout_is_agent_then_world():
    records = [record(agent="td3", world="test1"), record(agent="td3", world="test2"),
               record(agent="dwa", world="test1", outcome="collision")]
    m = collect_metrics(records)
    assert list(m) == ["td3", "dwa"]
    assert list(m["td3"]) == ["test1", "test2"]
    assert m["dwa"]["test1"]["n_coll"] == 1


def test_block_means_of_ten_episodes_with_a_short_last_block():
    records = [record(index=i, ret=float(i)) for i in range(25)]
    assert block_means(records, 10) == pytest.approx([4.5, 14.5, 22.0])
