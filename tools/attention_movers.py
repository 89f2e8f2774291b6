#!/usr/bin/env python3
"""GRU-Attention TD3's attention over its state history while a mover approaches (a figure).

Usage::

    python tools/attention_movers.py                       # docs/images/attention_movers.png
    python tools/attention_movers.py --world test4 --model models/gru_attention_td3 --episodes 40 --panels 3

It plays test episodes of a world with movers (the protocol's seeds, no exploration noise) with a
GRU-Attention TD3 model, keeps at every step the attention weights over the last ``history_length``
states (oldest first) and the gap between the robot's footprint and the nearest mover, and draws
the ``--panels`` episodes in which a mover came closest (successful ones, and the closest
failure): on top the weights (one column per step,
newest state at the bottom), below the gap to the nearest mover (m) and the commanded v (m/s).
It also prints the mean weight on the current state and on states older than 5 steps, over all
steps and over those with a mover within 1 m.
"""
from __future__ import annotations

import argparse
import os
import sys
from typing import Dict, List, Optional, Sequence

import numpy as np

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def nearest_mover_gap(movers, x: float, y: float, radius: float) -> float:
    """Distance from the robot's footprint (a disc of ``radius`` m at (x, y)) to the nearest mover, m."""
    shapes = movers.shapes
    dx = np.maximum(np.abs(shapes[:, 0] - x) - shapes[:, 2], 0.0)
    dy = np.maximum(np.abs(shapes[:, 1] - y) - shapes[:, 3], 0.0)
    return float((np.hypot(dx, dy) - shapes[:, 4]).min() - radius)


def record_episodes(model: str, world_name: str, episodes: int, seed: int) -> List[Dict[str, object]]:
    """Per episode: attention (steps, L), nearest-mover gap (steps,), v (steps,) and the outcome."""
    from drl_nav.env.nav_env import NavEnv
    from drl_nav.eval.episodes.policies import LearnedPolicy, pin_eval_numerics
    from drl_nav.eval.episodes.protocol import episode_plan
    from drl_nav.sim import World

    pin_eval_numerics()
    world = World.load(world_name)
    if world.scenario.movers.count == 0:
        raise SystemExit("world '%s' has no movers" % world_name)
    policy = LearnedPolicy.from_model_dir(model)
    if policy.kind != "gru_attention_td3":
        raise SystemExit("%s is a %s model; attention weights need gru_attention_td3" % (model, policy.kind))
    env = NavEnv.from_world(world, seed=0)
    radius = env.sim_config.robot.radius
    out = []
    for spec in episode_plan(world, episodes=episodes, seed=seed):
        obs, info = env.reset(seed=spec.seed)
        policy.reset()
        weights, gaps, speeds = [], [], []
        while True:
            action = policy.act(obs, info)
            weights.append(np.asarray(policy.attention, dtype=np.float64).ravel())
            pose = info["pose"]
            gaps.append(nearest_mover_gap(env.simulator.movers, pose.x, pose.y, radius))
            obs, _, terminated, truncated, info = env.step(action)
            speeds.append(info["velocity"].v)
            if terminated or truncated:
                break
        out.append({"seed": spec.seed, "index": spec.index, "outcome": info["outcome"],
                    "attention": np.array(weights), "gap": np.array(gaps), "v": np.array(speeds)})
    return out


def draw(episodes: Sequence[Dict[str, object]], world_name: str, path: str) -> str:
    """One column of panels per episode: attention heat map over the steps, nearest-mover gap and v."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(episodes), figsize=(5.2 * len(episodes), 5.6), squeeze=False,
                             gridspec_kw={"height_ratios": [1.2, 1.0], "wspace": 0.45}, sharex="col")
    image = None
    for column, episode in enumerate(episodes):
        attention = episode["attention"]
        steps, length = attention.shape
        top, bottom = axes[0][column], axes[1][column]
        image = top.imshow(attention.T, aspect="auto", origin="upper", cmap="viridis", vmin=0.0, vmax=1.0,
                           extent=(-0.5, steps - 0.5, length - 0.5, -0.5))
        top.set_yticks([0, length - 1])
        top.set_yticklabels(["t-%d" % (length - 1), "t"])
        top.set_ylabel("history (oldest on top)")
        closest = int(np.argmin(episode["gap"]))
        top.set_title("%s episode %d (seed %d): %s\nclosest mover %.2f m at step %d" % (
            world_name, episode["index"], episode["seed"], episode["outcome"], episode["gap"][closest], closest),
            fontsize=9)
        bottom.plot(np.arange(steps), np.maximum(episode["gap"], 0.0), color="#d62728", label="gap to nearest mover")
        for ax in (top, bottom):
            ax.axvline(closest, color="#d62728", lw=1.0, ls="--")
        bottom.set_ylabel("gap (m)")
        bottom.set_xlabel("step (0.1 s)")
        bottom.set_ylim(bottom=0.0)
        twin = bottom.twinx()
        twin.plot(np.arange(steps), episode["v"], color="#1f77b4", lw=1.0, label="v")
        twin.set_ylabel("v (m/s)")
        twin.set_ylim(0.0, 1.05)
        lines = bottom.get_lines()[:1] + twin.get_lines()
        bottom.legend(lines, [line.get_label() for line in lines], fontsize=8, loc="upper right")
    fig.colorbar(image, ax=axes.ravel().tolist(), label="attention weight", fraction=0.02, pad=0.06)
    fig.suptitle("GRU-Attention TD3: attention over the last states while movers pass (red line: closest)",
                 fontsize=10)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


NEAR_M = 1.0
"""A step counts as 'a mover near' when the nearest mover's gap is below this (m)."""


def attention_summary(episodes: Sequence[Dict[str, object]]) -> str:
    """Mean attention weight on the current state and on the states older than 0.5 s, over every step and over
    the steps with a mover nearer than :data:`NEAR_M` (the figures behind the plot, in one line)."""
    weights = np.concatenate([e["attention"] for e in episodes])
    near = np.concatenate([e["gap"] for e in episodes]) < NEAR_M

    def shares(rows: np.ndarray) -> str:
        if len(rows) == 0:
            return "no steps"
        return "current %.2f, older than 5 steps %.2f (%d steps)" % (
            rows[:, -1].mean(), rows[:, :-5].sum(axis=1).mean(), len(rows))

    return "attention: all steps: %s; mover within %.1f m: %s" % (shares(weights), NEAR_M, shares(weights[near]))


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--model", default=os.path.join(REPO_ROOT, "models", "gru_attention_td3"))
    parser.add_argument("--world", default="crossing", help="a world with movers (default: crossing)")
    parser.add_argument("--episodes", type=int, default=20, help="episodes to play before choosing (default 20)")
    parser.add_argument("--panels", type=int, default=3, help="episodes drawn (default 3)")
    parser.add_argument("--seed", type=int, default=20000, help="reset seed of episode 0 (the protocol's)")
    parser.add_argument("--out", default=os.path.join(REPO_ROOT, "docs", "images", "attention_movers.png"))
    args = parser.parse_args(argv)
    episodes = record_episodes(args.model, args.world, args.episodes, args.seed)
    # Where a mover came closest: successful episodes and one that failed, drawn in episode order.
    def gap(episode):
        return float(np.min(episode["gap"]))

    goals = sorted((e for e in episodes if e["outcome"] == "goal"), key=gap)
    failed = sorted((e for e in episodes if e["outcome"] != "goal"), key=gap)
    chosen = goals[: args.panels - 1] + failed[:1]
    chosen += sorted((e for e in episodes if not any(e is c for c in chosen)), key=gap)[: args.panels - len(chosen)]
    chosen.sort(key=lambda e: e["index"])
    print(attention_summary(episodes))
    print("wrote %s" % draw(chosen, args.world, args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
