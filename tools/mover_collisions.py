#!/usr/bin/env python3
"""Who hit whom: the collisions of a model's episodes in a world with moving obstacles, by their cause.

    python tools/mover_collisions.py models/generalist/gru_attention_td3 [--world test4] [--episodes 100]

Plays the evaluation protocol's episodes (reset seeds 20000 + i, noise-free) and, for every episode that ends
in a collision, looks at the tick that raised the contact flag (docs/moving_obstacles.md, "Collisions"):

* ``robot into wall``: the robot's next pose overlapped the static map;
* ``robot into mover``: the robot's next pose overlapped a mover;
* ``mover into robot``: a mover ran into the robot (the robot moved or not), split by whether the robot was
  standing (``|v| < --standing`` m/s) and by where the mover came from: inside the laser's field of view (the
  bearing of its centre from the robot's heading) or outside it, where no state the agent has ever had could
  show it.

Prints the counts and one line per collision.  A diagnostic of what a collision target can ask of a policy
that sees the world only through its 24-value state, not a benchmark of the model.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
from collections import Counter
from typing import Dict, List, Optional

import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from drl_nav.agents.policy import HistoryPolicy  # noqa: E402
from drl_nav.checkpoint_paths import resolve_checkpoint  # noqa: E402
from drl_nav.env import NavEnv  # noqa: E402
from drl_nav.sim.simulator import wrap_angle  # noqa: E402

PROTOCOL_SEED = 20000


class ContactProbe:
    """Records, tick by tick, which test raised the simulator's contact flag (the simulator is not changed:
    its own methods are wrapped on the instance and called as they are)."""

    def __init__(self, sim) -> None:
        self.sim = sim
        self.last: Optional[Dict] = None
        original = sim.footprint_collides

        def footprint_collides(x: float, y: float) -> bool:
            hit = original(x, y)
            if hit:
                mover = sim.movers is not None and sim.movers.overlaps_disc(x, y, sim.config.robot.radius)
                self._record("robot into mover" if mover else "robot into wall")
            return hit

        sim.footprint_collides = footprint_collides

    def arm(self) -> None:
        """Wrap the episode's movers (a reset places new ones)."""
        self.last = None
        movers = self.sim.movers
        if movers is None:
            return
        original = movers.step

        def step(robot_x: float, robot_y: float, robot_radius: float) -> bool:
            before = movers.states()
            hit = original(robot_x, robot_y, robot_radius)
            if hit:
                self._record("mover into robot", before)
            return hit

        movers.step = step

    def _record(self, kind: str, movers=None) -> None:
        sim = self.sim
        pose, twist = sim.pose, sim.twist
        states = movers if movers is not None else (sim.movers.states() if sim.movers is not None else ())
        entry = {"kind": kind, "v": float(twist.v), "tick": sim.ticks}
        if states:
            def gap(m) -> float:
                return math.hypot(m.x - pose.x, m.y - pose.y) - max(m.sx, m.sy) / 2.0

            nearest = min(states, key=gap)
            entry["bearing_deg"] = math.degrees(wrap_angle(math.atan2(nearest.y - pose.y, nearest.x - pose.x)
                                                           - pose.yaw))
            entry["mover_speed"] = math.hypot(nearest.vx, nearest.vy)
        self.last = entry


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("model", help="a model or run directory, or a checkpoint")
    parser.add_argument("--world", default="test4")
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--standing", type=float, default=0.05, help="|v| below which the robot stands, m/s")
    args = parser.parse_args()
    torch.set_num_threads(1)
    policy = HistoryPolicy.from_checkpoint(resolve_checkpoint(args.model))
    env = NavEnv.from_world(args.world, seed=PROTOCOL_SEED)
    probe = ContactProbe(env.simulator)
    half_fov = env.simulator.config.laser.fov_deg / 2.0
    outcomes: Counter = Counter()
    causes: Counter = Counter()
    lines: List[str] = []
    for i in range(args.episodes):
        seed = PROTOCOL_SEED + i
        obs, _ = env.reset(seed=seed)
        probe.arm()
        policy.reset()
        while True:
            obs, _, terminated, truncated, info = env.step(policy.act(obs))
            if terminated or truncated:
                break
        outcome = info.get("outcome", "timeout")
        outcomes[outcome] += 1
        if outcome != "collision" or probe.last is None:
            continue
        hit = probe.last
        cause = hit["kind"]
        if cause == "mover into robot":
            where = "in view" if abs(hit["bearing_deg"]) <= half_fov else "from outside the laser's view"
            cause = "%s, robot %s, %s" % (cause, "standing" if abs(hit["v"]) < args.standing else "moving", where)
        causes[cause] += 1
        lines.append("  episode %3d (seed %d): %s; v %.2f m/s%s" % (
            i, seed, cause, hit["v"], "" if "bearing_deg" not in hit else
            ", nearest mover at %+.0f deg, %.2f m/s" % (hit["bearing_deg"], hit["mover_speed"])))
    print("%s in %s, %d episodes: %s" % (args.model, args.world, args.episodes,
                                         ", ".join("%s %d" % kv for kv in sorted(outcomes.items()))))
    for cause, count in causes.most_common():
        print("  %3d  %s" % (count, cause))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
