"""The shipped models still play their recorded test episodes exactly (test/data/reference_episodes.json).

Written by tools/record_reference_episodes.py.  The same episodes are played here as ``evaluate`` plays
them, in this process and on two worker processes, and with torch on two threads: the records must match
the recorded ones (steps and outcome exactly, return, path and final position to 1e-6).

On a machine whose numerics differ from the recorded ones (another CPU vendor or vector unit, other torch or
numpy versions), float32 rounding in the networks may differ in the last bits (docs/reliability.md): there
steps and outcome must still match and the figures agree to 1e-3.
"""
from __future__ import annotations

import json

import pytest
import torch

from drl_nav.eval.episodes.policies import numerics_description
from drl_nav.eval.episodes.reference_episodes import REFERENCE_EPISODES, play_reference_episodes
from ros_fixtures import REPO_ROOT

REFERENCE = json.loads((REPO_ROOT / "test" / "data" / "reference_episodes.json").read_text())
NUMERICS_KEYS = ("cpu", "cpu_vendor", "torch", "torch_cpu_capability", "numpy", "ray_caster")
"""What the float results depend on beyond the code (see
:func:`drl_nav.eval.episodes.policies.numerics_description`)."""
SAME_NUMERICS = all(numerics_description().get(k) == REFERENCE["numerics"].get(k) for k in NUMERICS_KEYS)
TOLERANCE = 1e-6 if SAME_NUMERICS else 1e-3


def assert_matches_reference(played):
    recorded = REFERENCE["episodes"]
    assert [(e["model"], e["world"], e["seed"]) for e in played] == [
        (e["model"], e["world"], e["seed"]) for e in recorded]
    for now, then in zip(played, recorded):
        where = "%(model)s %(world)s seed %(seed)d" % then
        assert (now["outcome"], now["steps"]) == (then["outcome"], then["steps"]), where
        for key in ("return", "path_length", "final_x", "final_y"):
            assert now[key] == pytest.approx(then[key], abs=TOLERANCE), "%s: %s" % (where, key)


def test_reference_file_covers_the_reference_episodes():
    assert [(e["model"], e["world"], e["seed"]) for e in REFERENCE["episodes"]] == [
        tuple(e) for e in REFERENCE_EPISODES]
    assert {e["outcome"] for e in REFERENCE["episodes"]} == {"goal", "collision"}


def test_shipped_models_replay_their_recorded_episodes():
    assert_matches_reference(play_reference_episodes())


def test_replay_does_not_depend_on_threads_or_denormal_flushing():
    """A process that trained before (denormals flushed, more threads) evaluates exactly the same."""
    threads = torch.get_num_threads()
    torch.set_flush_denormal(True)
    try:
        assert_matches_reference(play_reference_episodes(torch_threads=2))
    finally:
        torch.set_flush_denormal(False)
        torch.set_num_threads(threads)


@pytest.mark.slow
def test_replay_on_worker_processes_matches():
    assert_matches_reference(play_reference_episodes(jobs=2))
