"""Count how a model's episodes end on a cut of the generalization suite, telling a robot that stands still
from one that wanders (docs/generalist.md, "What the generalists fail at").

A timeout counts as standing still when the robot moved less than ``--still-m`` (5 cm) over its last 100 steps.
The worlds are the suite's first ``--worlds`` of each family, ``--episodes`` each, reset seeds 40000 + i (the
suite's first episodes).

    python tools/standing_still.py models/generalist/td3 [--worlds 6] [--episodes 2] [--action-noise 0.1]

``--action-noise SIGMA`` adds Gaussian noise of std SIGMA to every action (seeded, clipped to [-1, 1]): a
diagnostic of how many failures are only the deterministic policy's fixed point, not a way to deploy.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
from collections import Counter

import numpy as np
import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from drl_nav.agents.policy import HistoryPolicy  # noqa: E402
from drl_nav.checkpoint_paths import resolve_checkpoint  # noqa: E402
from drl_nav.env import NavEnv  # noqa: E402
from drl_nav.eval.suites.generalization import GeneralizationConfig, validation_world_seeds  # noqa: E402
from drl_nav.sim.families import generate_world  # noqa: E402

TAIL_STEPS = 100


def episode_end(env: NavEnv, policy: HistoryPolicy, seed: int, still_m: float, noise: float = 0.0) -> str:
    """'goal', 'collision', 'still' or 'wander' for one episode (action noise of std ``noise``, seeded by
    ``seed``; 0 is the noise-free protocol)."""
    obs, _ = env.reset(seed=seed)
    policy.reset()
    rng = np.random.default_rng(seed)
    positions = []
    while True:
        action = policy.act(obs)
        if noise > 0.0:
            action = np.clip(action + rng.normal(0.0, noise, size=np.shape(action)), -1.0, 1.0)
        obs, _, terminated, truncated, info = env.step(action)
        positions.append((info["pose"].x, info["pose"].y))
        if terminated or truncated:
            break
    outcome = info.get("outcome", "timeout")
    if outcome != "timeout":
        return outcome
    spread = np.ptp(np.array(positions[-TAIL_STEPS:]), axis=0)
    return "still" if float(np.linalg.norm(spread)) < still_m else "wander"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("model", help="a model or run directory, or a checkpoint")
    parser.add_argument("--worlds", type=int, default=6, help="generated worlds per family")
    parser.add_argument("--episodes", type=int, default=2, help="episodes per world")
    parser.add_argument("--still-m", type=float, default=0.05, help="metres; see the module doc")
    parser.add_argument("--action-noise", type=float, default=0.0, help="std of the action noise (default 0)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    policy = HistoryPolicy.from_checkpoint(resolve_checkpoint(args.model))
    seed0 = GeneralizationConfig().episode_seed
    ends = {}
    with tempfile.TemporaryDirectory() as folder:
        for family in GeneralizationConfig().families:
            counts = ends.setdefault(family, Counter())
            for world_seed in validation_world_seeds(family, args.worlds):
                env = NavEnv.from_world(generate_world(family, world_seed).write(folder), seed=seed0)
                for episode in range(args.episodes):
                    counts[episode_end(env, policy, seed0 + episode, args.still_m, args.action_noise)] += 1
    total = sum(ends.values(), Counter())
    for family, counts in list(ends.items()) + [("all", total)]:
        print("%-10s %s" % (family, "  ".join("%s %d" % kv for kv in sorted(counts.items()))))


if __name__ == "__main__":
    main()
