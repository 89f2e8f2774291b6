"""``make demo``'s generalist stage: every shipped generalist beside the paper's model of the same agent, in a
world none of them trained in.

The world is the generalization suite's first ``office`` world (a validation seed, never drawn in training),
written as a map_server world into the demo's output.  All models play the same episodes; the stage writes
evaluate's usual report, metrics and trajectory figure.  Without a shipped generalist it says so and does
nothing else.
"""
from __future__ import annotations

import os
from typing import List, Optional

from .checkpoint_paths import checkpoint_in, shipped_model_dir

DEMO_AGENTS = ("td3", "gru_td3", "gru_attention_td3")
"""The agents whose paper and generalist models the stage compares (those with a shipped generalist), in order."""
DEMO_FAMILY = "office"
"""The family of the world they meet: the paper models' hardest (docs/generalist.md)."""
DEMO_EPISODES = 20
"""Episodes per model in that world."""


def generalist_model(agent: str) -> str:
    """``models/generalist/<agent>`` of the checkout or the installed package (it may not exist)."""
    return shipped_model_dir(os.path.join("generalist", agent))


def shipped_generalists() -> List[str]:
    """The agents of :data:`DEMO_AGENTS` whose generalist is shipped."""
    return [agent for agent in DEMO_AGENTS if checkpoint_in(generalist_model(agent)) is not None]


def paper_model_of(generalist: str) -> str:
    """The shipped paper model (``models/<agent>``) of the generalist's agent."""
    from .agents.checkpoint import load_checkpoint

    return shipped_model_dir(str(load_checkpoint(checkpoint_in(generalist))["agent"]))


def run_generalist_demo(out: str, generalist: Optional[str] = None, paper: Optional[str] = None,
                        episodes: int = DEMO_EPISODES, jobs: int = 0,
                        max_steps: Optional[int] = None) -> Optional[dict]:
    """Evaluate each generalist and the paper model of its agent in the demo world (default: every shipped
    generalist; ``generalist``: that one only, beside ``paper`` or its agent's paper model); returns evaluate's
    metrics, or None (with a line saying why) without a generalist."""
    from .eval.evaluate import evaluate
    from .eval.suites.generalization import validation_world_seeds
    from .sim.families import generate_world

    generalists = [generalist] if generalist else [generalist_model(a) for a in shipped_generalists()]
    if not generalists or checkpoint_in(generalists[0]) is None:
        print("no generalist model (models/generalist/<agent>) yet: this stage is skipped (docs/generalist.md)")
        return None
    models: List[str] = []
    for model in generalists:
        models += [paper if paper is not None else paper_model_of(model), model]
    seed = validation_world_seeds(DEMO_FAMILY, 1)[0]
    world = generate_world(DEMO_FAMILY, seed).write(os.path.join(out, "worlds"))
    print("%s world %s (validation seed %d), %d episodes per model" % (DEMO_FAMILY, os.path.basename(world), seed,
                                                                        episodes))
    return evaluate(models, worlds=world, episodes=episodes, out=out, baseline=False, jobs=jobs,
                    max_steps=max_steps, progress=True)
