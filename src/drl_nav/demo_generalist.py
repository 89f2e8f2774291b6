"""``make demo``'s generalist stage: a shipped generalist beside the paper's model of the same agent, in a world
neither trained in.

The world is the generalization suite's first ``office`` world (a validation seed, never drawn in training),
written as a map_server world into the demo's output.  Both models play the same episodes; the stage writes
evaluate's usual report, metrics and trajectory figure.  Without a shipped generalist it says so and does
nothing else.
"""
from __future__ import annotations

import os
from typing import Optional

from .checkpoint_paths import checkpoint_in, shipped_model_dir

DEMO_AGENTS = ("gru_attention_td3", "gru_td3", "td3")
"""The agents whose paper and generalist models the stage may compare: the first with a shipped generalist."""
DEMO_FAMILY = "office"
"""The family of the world they meet: the paper models' hardest (docs/generalist.md)."""
DEMO_EPISODES = 20
"""Episodes per model in that world."""


def generalist_model(agent: str) -> str:
    """``models/generalist/<agent>`` of the checkout or the installed package (it may not exist)."""
    return shipped_model_dir(os.path.join("generalist", agent))


def shipped_generalist() -> Optional[str]:
    """The agent of :data:`DEMO_AGENTS` whose generalist is shipped first, or None."""
    for agent in DEMO_AGENTS:
        if checkpoint_in(generalist_model(agent)) is not None:
            return agent
    return None


def run_generalist_demo(out: str, generalist: Optional[str] = None, paper: Optional[str] = None,
                        episodes: int = DEMO_EPISODES, jobs: int = 0,
                        max_steps: Optional[int] = None) -> Optional[dict]:
    """Evaluate ``paper`` and ``generalist`` in the demo world (default: the first agent of :data:`DEMO_AGENTS`
    with a shipped generalist, and its paper model); returns evaluate's metrics, or None (with a line saying
    why) without a generalist."""
    from .eval.evaluate import evaluate
    from .eval.suites.generalization import validation_world_seeds
    from .sim.families import generate_world

    agent = shipped_generalist()
    generalist = generalist or (generalist_model(agent) if agent else "")
    if not generalist or checkpoint_in(generalist) is None:
        print("no generalist model (models/generalist/<agent>) yet: this stage is skipped (docs/generalist.md)")
        return None
    if paper is None:  # the paper model of the generalist's agent
        from .agents.checkpoint import load_checkpoint

        paper = shipped_model_dir(str(load_checkpoint(checkpoint_in(generalist))["agent"]))
    seed = validation_world_seeds(DEMO_FAMILY, 1)[0]
    world = generate_world(DEMO_FAMILY, seed).write(os.path.join(out, "worlds"))
    print("%s world %s (validation seed %d), %d episodes per model" % (DEMO_FAMILY, os.path.basename(world), seed,
                                                                        episodes))
    return evaluate([paper, generalist], worlds=world, episodes=episodes, out=out, baseline=False, jobs=jobs,
                    max_steps=max_steps, progress=True)
