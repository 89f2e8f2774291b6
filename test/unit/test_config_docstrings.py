"""Every config field says what it does (STYLE.md 5, 13); what was tried and its figures live in docs/recipe.md."""
from __future__ import annotations

import ast
import dataclasses
import inspect
import re
import textwrap

import pytest

from drl_nav.agents.config import AgentConfig, TrainerConfig
from drl_nav.env.config import EnvConfig, RewardConfig
from drl_nav.env.global_path import GlobalPathConfig
from drl_nav.sim.config import LaserConfig, RobotConfig, SimConfig

CONFIGS = [AgentConfig, TrainerConfig, EnvConfig, RewardConfig, GlobalPathConfig, SimConfig, RobotConfig,
           LaserConfig]
EXPERIMENT_HISTORY = re.compile(r"\bwas tried\b|\btried\b.*\bgave\b|\d+ / \d+ %|\d+ and \d+ %|held-out|\bseeds? \d")


def field_docstrings(cls: type) -> dict:
    """``{field: docstring}`` from the string literal under each annotated field of the class body."""
    body = ast.parse(textwrap.dedent(inspect.getsource(cls))).body[0].body
    docs = {}
    for node, following in zip(body, body[1:] + [None]):
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            is_doc = isinstance(following, ast.Expr) and isinstance(getattr(following, "value", None), ast.Constant)
            docs[node.target.id] = following.value.value if is_doc else None
    return docs


@pytest.mark.parametrize("cls", CONFIGS, ids=[c.__name__ for c in CONFIGS])
def test_every_field_has_a_docstring(cls):
    docs = field_docstrings(cls)
    missing = [f.name for f in dataclasses.fields(cls) if not (docs.get(f.name) or "").strip()]
    assert not missing, "%s fields without a docstring: %s" % (cls.__name__, ", ".join(missing))


@pytest.mark.parametrize("cls", CONFIGS, ids=[c.__name__ for c in CONFIGS])
def test_no_docstring_tells_an_experiment_story(cls):
    stories = {name: doc for name, doc in field_docstrings(cls).items() if doc and EXPERIMENT_HISTORY.search(doc)}
    assert not stories, "move these figures to docs/recipe.md: %s" % stories


def test_the_story_pattern_catches_what_was_moved():
    assert EXPERIMENT_HISTORY.search("0.1 was tried against TD3's timeouts: 77 and 82 % (best.pt, seeds 0 and 1)")
    assert not EXPERIMENT_HISTORY.search("Std of the Gaussian exploration noise after the linear decay.")
