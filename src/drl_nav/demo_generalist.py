"""``make demo``'s generalist stage: a shipped generalist beside the paper's model in a world neither trained in.

The world is the generalization suite's first ``office`` world (a validation seed, never drawn in training),
written as a map_server world into the demo's output.  Both models play the same episodes; the stage writes
evaluate's usual report, metrics and trajectory figure.  Without a shipped generalist it says so and does
nothing else.
"""
from __future__ import annotations

import os
from typing import Optional

from .checkpoint_paths import checkpoint_in, shipped_model_dir

DEMO_AGENT = "gru_attention_td3"
"""The agent whose paper model and generalist model the stage compares."""
DEMO_FAMILY = "office"
"""The family of the world they meet: the paper models' hardest (docs/generalist.md)."""
DEMO_EPISODES = 20
"""Episodes per model in that world."""


def generalist_model(agent: str = DEMO_AGENT) -> str:
    """``models/generalist/<agent>`` of the checkout or the installed package (it may not exist)."""
    return shipped_model_dir(os.path.join("generalist", agent))


def run_generalist_demo(out: str, generalist: Optional[str] = None, paper: Optional[str] = None,
                        episodes: int = DEMO_EPISODES, jobs: int = 0,
                        max_steps: Optional[int] = None) -> Optional[dict]:
    """Evaluate ``paper`` (default: the shipped paper model) and ``generalist`` (default: the shipped generalist)
    in the demo world; returns evaluate's metrics, or None (with a line saying why) without a generalist."""
    from .eval.evaluate import evaluate
    from .eval.suites.generalization import validation_world_seeds
    from .sim.families import generate_world

    generalist = generalist or generalist_model()
    paper = paper or shipped_model_dir(DEMO_AGENT)
    if checkpoint_in(generalist) is None:
        print("no generalist model in %s yet: this stage is skipped (docs/generalist.md)" % generalist)
        return None
    seed = validation_world_seeds(DEMO_FAMILY, 1)[0]
    world = generate_world(DEMO_FAMILY, seed).write(os.path.join(out, "worlds"))
    print("%s world %s (validation seed %d), %d episodes per model" % (DEMO_FAMILY, os.path.basename(world), seed,
                                                                        episodes))
    return evaluate([paper, generalist], worlds=world, episodes=episodes, out=out, baseline=False, jobs=jobs,
                    max_steps=max_steps, progress=True)
