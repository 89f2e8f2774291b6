"""A tiny point-goal environment with the NavEnv interface, for tests and smoke runs of the trainer.

A point robot starts in the middle of a 10 m x 10 m room, heading within 60 degrees of a goal 0.5 to 1.5 m
away, and drives to it.  The 24-value state mimics NavEnv's:
20 "laser sectors" (here the normalised distance to the room walls in 20 directions), goal distance, goal angle,
v and omega, all in [0, 1].  Actions a in [-1, 1]^2 map to v = (a0 + 1) / 2 m/s and omega = a1 rad/s.
Reward: 5 per metre of progress towards the goal, -0.01 per step; outcomes: 'goal' within 0.35 m (terminated,
+10), 'collision' within 0.1 m of a wall (terminated, -5), 'timeout' after ``max_steps`` (truncated), else
'running'.  Mild on purpose: TD3 learns it in a few thousand steps, which is what a smoke test needs.
"""
from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

import numpy as np

STATE_DIM = 24
ACTION_DIM = 2


class PointGoalEnv:
    """Gymnasium-style ``reset(seed=None) -> (obs, info)``, ``step(a) -> (obs, r, terminated, truncated, info)``."""

    size = 10.0
    dt = 0.25
    goal_radius = 0.35
    wall_margin = 0.1
    progress_reward = 5.0
    goal_reward = 10.0
    collision_reward = -5.0

    def __init__(self, max_steps: int = 60) -> None:
        self.max_steps = max_steps
        self._rng = np.random.default_rng()
        self._angles = np.linspace(-math.pi, math.pi, 20, endpoint=False)
        self.pose = np.zeros(3)
        self.goal = np.zeros(2)
        self.steps = 0
        self.v = 0.0
        self.omega = 0.0

    def reset(self, seed: Optional[int] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        lo, hi = 0.3 * self.size, 0.7 * self.size
        start = self._rng.uniform(lo, hi, 2)
        distance, bearing = self._rng.uniform(0.5, 1.5), self._rng.uniform(-math.pi, math.pi)
        self.goal = start + distance * np.array([math.cos(bearing), math.sin(bearing)])
        self.pose = np.array([start[0], start[1], bearing + self._rng.uniform(-math.pi / 3, math.pi / 3)])
        self.steps, self.v, self.omega = 0, 0.0, 0.0
        return self._observe(), {"outcome": "running", "distance_to_goal": self._goal_distance()}

    def step(self, action: np.ndarray) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        self.v, self.omega = (a[0] + 1.0) / 2.0, float(a[1])
        before = self._goal_distance()
        x, y, yaw = self.pose
        yaw = (yaw + self.omega * self.dt + math.pi) % (2 * math.pi) - math.pi
        self.pose = np.array([x + self.v * math.cos(yaw) * self.dt, y + self.v * math.sin(yaw) * self.dt, yaw])
        self.steps += 1
        distance = self._goal_distance()
        reward = self.progress_reward * (before - distance) - 0.01
        terminated, outcome = False, "running"
        if distance < self.goal_radius:
            terminated, outcome, reward = True, "goal", self.goal_reward
        elif min(self.pose[0], self.pose[1], self.size - self.pose[0], self.size - self.pose[1]) < self.wall_margin:
            terminated, outcome, reward = True, "collision", self.collision_reward
        truncated = not terminated and self.steps >= self.max_steps
        if truncated:
            outcome = "timeout"
        return self._observe(), float(reward), terminated, truncated, {"outcome": outcome, "distance_to_goal": distance}

    def _goal_distance(self) -> float:
        return float(np.hypot(*(self.goal - self.pose[:2])))

    def _observe(self) -> np.ndarray:
        x, y, yaw = self.pose
        directions = yaw + self._angles
        cos, sin = np.cos(directions), np.sin(directions)
        with np.errstate(divide="ignore"):
            tx = np.where(cos > 0, (self.size - x) / cos, np.where(cos < 0, -x / cos, np.inf))
            ty = np.where(sin > 0, (self.size - y) / sin, np.where(sin < 0, -y / sin, np.inf))
        sectors = np.clip(np.minimum(tx, ty) / (self.size * math.sqrt(2)), 0.0, 1.0)
        dx, dy = self.goal - self.pose[:2]
        bearing = (math.atan2(dy, dx) - yaw + math.pi) % (2 * math.pi) - math.pi
        extra = [min(1.0, self._goal_distance() / (self.size * math.sqrt(2))), (bearing + math.pi) / (2 * math.pi),
                 self.v, (self.omega + 1.0) / 2.0]
        return np.concatenate([sectors, extra]).astype(np.float32)
