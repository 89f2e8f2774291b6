"""``experiment --suite generalization``: each run evaluated on the suite, mean ± sd per family, the training
cost of every run, and a second call that reuses the evaluations it already has."""
from __future__ import annotations

import json
import os

import pytest

from drl_nav.experiment import run_experiment
from drl_nav.experiment_jobs import ExperimentJob, ExperimentSettings

RECIPE = "trainer:\n  eval_episodes: 1\n  select_episodes: 0\nagent:\n  start_steps: 50\n  buffer_size: 2000\n"
SUITE = {"worlds_per_family": 1, "families": ["open", "pillars"], "paper_worlds": ["test2"], "barn_worlds": "none"}


@pytest.mark.slow
def test_experiment_on_the_suite_aggregates_families_and_reuses_evaluations(tmp_path):
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text(RECIPE)
    out = str(tmp_path / "exp")

    def experiment():
        return run_experiment(["td3"], [0, 1], out, epochs=1, epoch_steps=100, config_path=str(recipe), episodes=1,
                              backend="local", progress=False, print_table=False, suite="generalization",
                              suite_extra=SUITE, jobs=1)

    summary = experiment()
    assert set(summary["td3"]) == {"open", "pillars", "overall", "test2"}
    mean, sd, n = summary["td3"]["overall"]["success_rate"]
    assert n == 2 and 0.0 <= mean <= 1.0 and sd >= 0.0
    report = json.loads(open(os.path.join(out, "experiment.json")).read())
    assert report["suite"] == "generalization" and report["failed"] == []
    assert report["training"]["td3/seed_0"]["env_steps"] == 100 and report["training"]["td3/seed_1"]["epochs"] == 1
    assert report["training"]["td3/seed_0"]["wall_time_s"] > 0
    eval_dir = ExperimentJob("td3", 0).eval_dir(ExperimentSettings(out=out))
    assert os.path.exists(os.path.join(eval_dir, "generalization.json"))
    played = os.path.getmtime(os.path.join(eval_dir, "metrics.json"))
    assert experiment() == summary  # finished runs, evaluations read back from disk
    assert os.path.getmtime(os.path.join(eval_dir, "metrics.json")) == played
    assert "| td3 | pillars |" in open(os.path.join(out, "experiment.md")).read()


def test_experiment_refuses_an_unknown_suite(tmp_path):
    with pytest.raises(ValueError, match="experiment suites: generalization"):
        run_experiment(["td3"], [0], str(tmp_path / "exp"), backend="local", suite="barn", progress=False)
