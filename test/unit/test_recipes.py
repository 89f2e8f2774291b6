"""Every training recipe shipped in config/ builds the typed configs that ``train --config`` builds from it."""
from pathlib import Path

import pytest

from drl_nav.agents.config import AgentConfig, TrainerConfig
from drl_nav.config import build_config
from drl_nav.env.world_mix import WorldMixConfig
from drl_nav.training import load_recipe

CONFIG_DIR = Path(__file__).resolve().parents[2] / "config"
RECIPES = ("fast.yaml", "movers.yaml", "generalist.yaml", "generalist_low_smoothing.yaml",
           "generalist_every_step.yaml", "generalist_history32.yaml", "generalist_mover_term.yaml",
           "generalist_more_epochs.yaml")
"""The recipes (``train --config``); the other files in config/ are node parameters."""
AGENTS = ("td3", "gru_td3", "gru_attention_td3")


@pytest.mark.parametrize("name", RECIPES)
def test_recipe_builds_its_configs_for_every_agent(name):
    recipe = load_recipe(str(CONFIG_DIR / name))
    for agent in AGENTS:
        build_config(AgentConfig, dict(recipe.get("agent") or {}, agent=agent), source="agent")
    build_config(TrainerConfig, dict(recipe.get("trainer") or {}), source="trainer")
    if "worlds" in recipe:
        assert WorldMixConfig.from_yaml(recipe["worlds"]).families


def _values(name):
    recipe = load_recipe(str(CONFIG_DIR / name))
    agent = build_config(AgentConfig, dict(recipe["agent"], agent="gru_attention_td3"), source="agent")
    trainer = build_config(TrainerConfig, dict(recipe["trainer"]), source="trainer")
    return agent, trainer, recipe["worlds"]


@pytest.mark.parametrize("candidate, changed", [
    ("generalist_low_smoothing.yaml", {"policy_noise": 0.05}),
    ("generalist_every_step.yaml", {"train_every": 1, "epochs": 50}),
    ("generalist_history32.yaml", {"history_length": 32}),
])
def test_ab_candidates_change_only_what_they_say(candidate, changed):
    base_agent, base_trainer, base_worlds = _values("generalist.yaml")
    agent, trainer, worlds = _values(candidate)
    assert worlds == base_worlds
    differing = {}
    for base, other in ((base_agent, agent), (base_trainer, trainer)):
        for field, value in vars(other).items():
            if getattr(base, field) != value:
                differing[field] = value
    assert differing == changed


def test_the_mover_term_fine_tune_and_its_control_differ_only_in_the_term_on_the_recipes_worlds():
    agent, trainer, worlds = _values("generalist_mover_term.yaml")
    control_agent, control_trainer, control_worlds = _values("generalist_more_epochs.yaml")
    assert worlds == control_worlds == _values("generalist.yaml")[2]
    assert agent == control_agent and agent.history_length == 16
    assert trainer.mover_penalty > 0 and control_trainer.mover_penalty == 0
    assert {f for f, v in vars(trainer).items() if getattr(control_trainer, f) != v} == {"mover_penalty"}
    assert trainer.init_from == "generalist/{agent}"
