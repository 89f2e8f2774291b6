#!/usr/bin/env python3
"""What a planner achieves among movers when it knows their future, their present velocity, or only a snapshot.

    python tools/oracle_movers.py [--world test4] [--predict future] [--episodes 100] [--horizon 3.0]

At every control step the planner scores a fan of two-piece velocity plans over ``--horizon`` seconds, tick by
tick, against the map's clearance (the episode's boxes drawn in) and every mover's predicted shape at that tick,
and sends the first command of the best plan: one that touches nothing and stays nearest the goal by path
distance all along (a plan that touches something counts by how late it does).  ``--predict`` says what it
knows of the movers:

* ``future``: where each will be.  Blind movers (no ``robot_gap``) move the same whatever the robot does until
  one touches it, when the episode has ended in a collision, so a twin simulator reset with the episode's seed
  foretells them exactly (checked every tick);
* ``velocity``: where each is and its velocity now, extrapolated in a straight line (what tracking a mover
  over a few scans could give);
* ``snapshot``: where each is now, as if it stood still (what one scan shows).

With ``velocity`` or ``snapshot``, ``--spread S`` grows each predicted mover by S m per second ahead: room for
the turns and bounces a straight line does not foresee.

The episodes are the evaluation protocol's (reset seeds 20000 + i), played in the real env, so success,
collision and timeout count as for a model.  All three are privileged (the agents see only their 24-value
state: no mover's identity, velocity or future), and ``future`` is a lower bound on what perfect knowledge
allows (a planner searching longer plans may do better).  A diagnostic of the targets, not a baseline to
compare models with (docs/moving_obstacles.md, "What a planner that knows the movers achieves").
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from collections import Counter
from typing import Dict, List

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from drl_nav.cli import non_negative_float, positive_float, positive_int  # noqa: E402
from drl_nav.config import UserError  # noqa: E402
from drl_nav.env import NavEnv  # noqa: E402
from drl_nav.env.path_distance import PathDistance  # noqa: E402

PROTOCOL_SEED = 20000
FAR = 1.0e6  # where the twin's robot stands: out of every mover's way


def mover_future(world: str, seed: int, ticks: int) -> np.ndarray:
    """``(ticks + 1, n, 5)`` mover shapes (cx, cy, hx, hy, r) of the episode of reset ``seed``: index t holds
    them after t ticks of motion (index 0: as the reset placed them)."""
    twin = NavEnv.from_world(world)
    twin.reset(seed=seed)
    movers = twin.simulator.movers
    out = np.empty((ticks + 1,) + movers.shapes.shape)
    out[0] = movers.shapes
    for t in range(1, ticks + 1):
        movers.step(FAR, FAR, twin.simulator.config.robot.radius)
        out[t] = movers.shapes
    return out


PREDICTIONS = ("future", "velocity", "snapshot")


class Planner:
    """The planner of one episode (see the module docstring); ``future`` is :func:`mover_future`'s array for
    ``predict='future'``, else None."""

    def __init__(self, env: NavEnv, predict: str, future, horizon_s: float, margin: float,
                 spread: float = 0.0) -> None:
        sim = env.simulator
        self.spread = spread
        grid = sim.world.grid
        self.env, self.predict, self.future = env, predict, future
        self.dt = sim.config.dt
        self.ticks_per_control = sim.config.ticks_per_control
        self.radius = sim.config.robot.radius
        self.margin = margin
        self.v_max, self.omega_max = env.config.v_max, env.config.omega_max
        self.resolution, self.origin = grid.resolution, (grid.origin[0], grid.origin[1])
        # Clearance from each cell centre to the nearest blocked cell (boxes drawn in), less half a cell's diagonal.
        free = (~sim.blocked).astype(np.uint8)
        self.clearance = cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_PRECISE) * grid.resolution \
            - 0.75 * grid.resolution
        goal = sim.episode.goal
        self.goal = (float(goal[0]), float(goal[1]))
        self.tolerance = env.config.goal_tolerance
        # The field's routes keep more than the plans' clearance, so that none leads into a gap plans cannot pass.
        self.path = PathDistance(sim.blocked, grid.resolution, self.origin, self.goal,
                                 self.radius + margin + grid.resolution)
        self.steps = max(2, int(round(horizon_s / sim.config.control_period)))
        self.plans = self._plans()

    def _plans(self) -> np.ndarray:
        """``(k, steps, 2)`` (v, omega): a first piece of 1 s and a second to the horizon, each from a grid."""
        first = [(v, w) for v in np.linspace(0.0, 1.0, 5) for w in np.linspace(-1.0, 1.0, 7)]
        second = [(v, w) for v in (0.0, 0.5, 1.0) for w in (-1.0, 0.0, 1.0)]
        split = min(10, self.steps - 1)
        plans = np.empty((len(first) * len(second), self.steps, 2))
        for i, a in enumerate(first):
            for j, b in enumerate(second):
                plans[i * len(second) + j, :split] = a
                plans[i * len(second) + j, split:] = b
        plans[..., 0] *= self.v_max
        plans[..., 1] *= self.omega_max
        return plans

    def action(self, tick: int) -> np.ndarray:
        """The best plan's first command as an action in [-1, 1]^2, planned at episode tick ``tick``."""
        pose = self.env.simulator.pose
        k = self.plans.shape[0]
        x, y, yaw = np.full(k, pose.x), np.full(k, pose.y), np.full(k, pose.yaw)
        hit_at = np.full(k, np.inf)
        goal_at = np.full(k, np.inf)
        closest = np.full(k, np.inf)
        progress = np.zeros(k)  # the path distance summed over the plan's control steps: waiting costs
        movers = self.env.simulator.movers
        now, velocity = movers.shapes.copy(), np.hstack([movers.velocity, np.zeros((movers.count, 3))])
        n = 0
        for step in range(self.steps):
            v, w = self.plans[:, step, 0], self.plans[:, step, 1]
            for _ in range(self.ticks_per_control):
                n += 1
                turning = np.abs(w) > 1e-9
                new_yaw = yaw + w * self.dt
                safe_w = np.where(turning, w, 1.0)
                x = np.where(turning, x + v / safe_w * (np.sin(new_yaw) - np.sin(yaw)), x + v * self.dt * np.cos(yaw))
                y = np.where(turning, y - v / safe_w * (np.cos(new_yaw) - np.cos(yaw)), y + v * self.dt * np.sin(yaw))
                yaw = new_yaw
                if self.predict == "future":
                    shapes = self.future[min(tick + n, self.future.shape[0] - 1)]
                else:
                    shapes = now + velocity * (n * self.dt) if self.predict == "velocity" else now
                    if self.spread:  # the prediction's uncertainty: each mover grows with the time ahead
                        shapes = shapes + np.array([0.0, 0.0, 0.0, 0.0, self.spread * n * self.dt])
                gap = np.minimum(self._static_gap(x, y), self._mover_gap(x, y, shapes))
                closest = np.minimum(closest, gap)
                hit_at = np.where(np.isinf(hit_at) & (gap < self.margin) & np.isinf(goal_at), n, hit_at)
                reached = np.hypot(x - self.goal[0], y - self.goal[1]) <= self.tolerance
                goal_at = np.where(np.isinf(goal_at) & reached & np.isinf(hit_at), n, goal_at)
            progress += self._path_distance(x, y)
        # Safe plans first (nearest the goal all along, then the widest berth); colliding plans by how late
        # they collide.  Summing over the plan, not taking its end, keeps "wait, then go" from always beating
        # "go": replanned every step, the first would wait for ever.
        cost = np.where(np.isfinite(goal_at), -1e4 + goal_at,
                        np.where(np.isfinite(hit_at), 1e6 - hit_at,
                                 progress / self.steps - 0.2 * np.minimum(closest, 0.5)))
        best = int(np.argmin(cost))
        v, w = self.plans[best, 0]
        return np.array([2.0 * v / self.v_max - 1.0, w / self.omega_max])

    def _path_distance(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The path distance to the goal at each point, m (the field's cell the point lies in)."""
        field, cell, origin = self.path.field, self.path.cell, self.path.origin
        rows = np.clip(((y - origin[1]) / cell).astype(int), 0, field.shape[0] - 1)
        cols = np.clip(((x - origin[0]) / cell).astype(int), 0, field.shape[1] - 1)
        return field[rows, cols]

    def _static_gap(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        rows = np.clip(((y - self.origin[1]) / self.resolution).astype(int), 0, self.clearance.shape[0] - 1)
        cols = np.clip(((x - self.origin[0]) / self.resolution).astype(int), 0, self.clearance.shape[1] - 1)
        return self.clearance[rows, cols] - self.radius

    def _mover_gap(self, x: np.ndarray, y: np.ndarray, shapes: np.ndarray) -> np.ndarray:
        dx = np.maximum(np.abs(shapes[None, :, 0] - x[:, None]) - shapes[None, :, 2], 0.0)
        dy = np.maximum(np.abs(shapes[None, :, 1] - y[:, None]) - shapes[None, :, 3], 0.0)
        return (np.hypot(dx, dy) - shapes[None, :, 4]).min(axis=1) - self.radius


def play(world: str, predict: str, episodes: int, horizon_s: float, margin: float,
         spread: float = 0.0) -> Dict[str, object]:
    env = NavEnv.from_world(world)
    movers = env.simulator.world.scenario.movers
    if movers.count == 0:
        raise SystemExit("%s has no movers" % world)
    if predict == "future" and movers.robot_gap is not None:
        raise SystemExit("%s: --predict future needs blind movers (no robot_gap): movers that see the robot move "
                         "as it does, so no twin foretells them; try --predict velocity" % world)
    outcomes: List[str] = []
    for i in range(episodes):
        seed = PROTOCOL_SEED + i
        env.reset(seed=seed)
        sim = env.simulator
        future = None
        if predict == "future":
            future = mover_future(world, seed, (env.tracker.max_steps + 2) * sim.config.ticks_per_control + 200)
        start_tick = sim.ticks
        planner = Planner(env, predict, future, horizon_s, margin, spread)
        while True:
            tick = sim.ticks - start_tick
            if future is not None and not np.allclose(sim.movers.shapes, future[tick]):
                raise AssertionError("episode %d: the twin's movers left the episode's at tick %d" % (i, tick))
            _, _, terminated, truncated, info = env.step(planner.action(tick))
            if terminated or truncated:
                break
        outcomes.append(info["outcome"])
        print("episode %3d: %s after %d steps" % (i, info["outcome"], info["step"]), flush=True)
    counts = Counter(outcomes)
    return {"world": world, "predict": predict, "spread_m_per_s": spread, "episodes": episodes,
            "horizon_s": horizon_s, "margin_m": margin,
            "outcomes": dict(counts), "success_rate": counts.get("goal", 0) / episodes,
            "collision_rate": counts.get("collision", 0) / episodes}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="test4")
    parser.add_argument("--predict", choices=PREDICTIONS, default="future", help="what the planner knows of the movers")
    parser.add_argument("--episodes", type=positive_int, default=100)
    parser.add_argument("--horizon", type=positive_float, default=3.0, help="plan length, s")
    parser.add_argument("--margin", type=non_negative_float, default=0.05, help="clearance a plan keeps, m")
    parser.add_argument("--spread", type=non_negative_float, default=0.0,
                        help="with velocity or snapshot: each predicted mover grows by this much per second ahead, m/s")
    parser.add_argument("--out", help="write the figures as JSON here")
    args = parser.parse_args()
    try:
        result = play(args.world, args.predict, args.episodes, args.horizon, args.margin, args.spread)
    except UserError as error:
        raise SystemExit("oracle_movers: %s" % error) from None
    print(json.dumps(result))
    if args.out:
        with open(args.out, "w") as handle:
            json.dump(result, handle, indent=1)


if __name__ == "__main__":
    main()
