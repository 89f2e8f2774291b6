"""The generalization suite: validation worlds apart from training's, per-family metrics, table and figure."""
from __future__ import annotations

import json
import os

import pytest

from drl_nav.eval.suites.generalization import (
    BARN,
    OVERALL,
    GeneralizationConfig,
    run_generalization,
    validation_world_seeds,
)
from drl_nav.eval.suites.registry import SuiteOptions, get_suite
from drl_nav.sim import World
from drl_nav.sim.families import TRAINING_SEEDS, VALIDATION_SEEDS, family_names
from ros_fixtures import REPO_ROOT

MODEL = os.path.join(REPO_ROOT, "models", "td3")


def test_validation_world_seeds_never_meet_the_training_seeds():
    default = GeneralizationConfig()
    assert default.worlds_per_family * default.episodes_per_world >= 100
    seen = set()
    for family in family_names():
        seeds = validation_world_seeds(family, default.worlds_per_family)
        assert all(s in VALIDATION_SEEDS and s not in TRAINING_SEEDS for s in seeds)
        assert not seen & set(seeds)
        seen |= set(seeds)


def test_development_world_seeds_are_training_seeds_apart_from_the_suite_s():
    seen = set()
    for family in family_names():
        seeds = validation_world_seeds(family, 25, "development")
        assert all(s in TRAINING_SEEDS for s in seeds) and not set(seeds) & set(validation_world_seeds(family, 25))
        assert not seen & set(seeds)
        seen |= set(seeds)
    with pytest.raises(ValueError, match="world_seeds"):
        GeneralizationConfig(world_seeds="training")


@pytest.mark.slow
def test_suite_plays_every_family_and_writes_metrics_table_and_figure(tmp_path):
    config = GeneralizationConfig(worlds_per_family=2, episodes_per_world=1, paper_worlds=("test2",),
                                  barn_worlds="1-3")
    out = str(tmp_path / "suite")
    metrics = run_generalization([MODEL, "dwa"], out, config, jobs=1, max_steps=8, progress=False)
    assert set(metrics) == {"td3", "dwa"}
    for agent in metrics.values():
        assert set(agent) == set(family_names()) | {OVERALL, "test2", BARN}
        assert agent[BARN]["n_episodes"] == 3 and agent[BARN]["n_worlds"] == 3
        assert all(agent[f]["n_episodes"] == 2 for f in family_names())
        assert agent[OVERALL]["n_episodes"] == 10
        assert agent["test2"]["n_episodes"] == 21 and "nominal" in agent["test2"]
        for m in agent.values():
            assert abs(m["success_rate"] + m["collision_rate"] + m["timeout_rate"] - 1.0) < 1e-9
    with open(os.path.join(out, "generalization.json")) as handle:
        saved = json.load(handle)
    assert saved["metrics"]["td3"]["maze"]["n_episodes"] == 2
    assert saved["metrics"]["dwa"][BARN]["n_episodes"] == 3 and saved["config"]["barn_worlds"] == "1-3"
    assert os.path.exists(os.path.join(out, "barn", "barn_runs.csv"))
    worlds = sorted(n for n in os.listdir(os.path.join(out, "worlds")) if n.endswith(".yaml"))
    assert len(worlds) == 10
    for name in worlds:
        seed = int(name[:-5].rsplit("_", 1)[1])
        assert seed in VALIDATION_SEEDS
        World.load(os.path.join(out, "worlds", name))
    assert os.path.getsize(os.path.join(out, "success_per_family.png")) > 10_000
    table = open(os.path.join(out, "generalization.md")).read()
    assert "| TD3 | maze |" in table and "| DWA | overall |" in table and "| TD3 | barn |" in table


def test_suite_is_registered_for_evaluate_suite(tmp_path):
    suite = get_suite("generalization")
    options = SuiteOptions(models=(MODEL,), out=str(tmp_path / "s"), runs=1, baseline=False, jobs=1, max_steps=3,
                           progress=False, extra={"worlds_per_family": 1, "families": ["pillars", "open"],
                                                  "paper_worlds": [], "worlds": "none"})
    metrics = suite.run(options)
    assert set(metrics["td3"]) == {"pillars", "open", OVERALL}
    assert metrics["td3"]["pillars"]["n_episodes"] == 1
