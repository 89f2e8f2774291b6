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


@pytest.mark.parametrize("agents, seeds, recipe, message", [
    (["td3", "gru_tdd3"], [0], None, "agent: agent must be one of td3, gru_td3, gru_attention_td3, got 'gru_tdd3'"),
    (["td3"], [0, -1], None, "trainer: seed must be an integer >= 0, got -1"),
    (["td3"], [], None, "at least one agent and one seed"),
    (["td3"], [0], "trainer: {eval_episodes: 0}", "trainer: eval_episodes must be an integer >= 1, got 0"),
    (["td3"], [0], "env: {max_stepz: 10}", "max_stepz"),
    (["td3"], [0], "worlds: {families: {ofice: {weight: 1.0}}}", "ofice"),
    (["td3"], [0], "worlds: {families: {maze: {weight: 1.0}, office: {weight: 0.01, door_width_range: [0.3, 0.4]}}}",
     "door"),
])
def test_experiment_checks_every_run_before_any_starts(tmp_path, agents, seeds, recipe, message):
    """A bad agent, seed or recipe fails the call at once: no job trains and no folder is written."""
    from drl_nav.config import ConfigError

    config_path = None
    if recipe is not None:
        config_path = tmp_path / "recipe.yaml"
        config_path.write_text(recipe + "\n")
    out = tmp_path / "exp"
    with pytest.raises(ConfigError, match=message):
        run_experiment(agents, seeds, str(out), epochs=1, config_path=config_path and str(config_path),
                       backend="local", progress=False)
    assert not out.exists()
