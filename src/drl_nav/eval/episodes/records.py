"""What one test episode produced: outcome, the paper's figures, and the trajectory for plotting."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, Optional, Tuple

import numpy as np

from ...env.tracker import OUTCOME_COLLISION, OUTCOME_GOAL, OUTCOME_TIMEOUT
from ...sim.types import Box

EPISODE_COLUMNS = (
    "agent", "world", "episode", "seed", "nominal", "noise_std", "dropout", "outcome", "steps", "return",
    "path_length", "shortest_path_length", "spl", "mean_abs_omega", "min_clearance",
    "start_x", "start_y", "start_yaw", "goal_x", "goal_y", "final_x", "final_y", "recoveries", "bag",
)
"""Columns of ``episodes.csv``, one row per episode (lengths in m, angles in rad, omega in rad/s)."""


@dataclass
class EpisodeRecord:
    """One finished test episode of one agent."""

    agent: str
    world: str
    index: int
    """Position in the world's episode plan."""
    seed: int
    nominal: bool
    noise_std: float
    """Laser range noise of the episode, m."""
    dropout: float
    outcome: str
    """goal, collision or timeout."""
    steps: int
    """N_step: agent actions taken."""
    episode_return: float
    """R_ep: undiscounted sum of rewards."""
    path_length: float
    """Distance the robot travelled, m."""
    shortest_path_length: float
    """Shortest collision-free path (8-connected, inflated map), m; ``inf`` if unknown."""
    mean_abs_omega: float
    """Mean |omega| of the commands, rad/s (a smoothness figure)."""
    min_clearance: float
    """Smallest gap between the footprint's edge and an obstacle over the episode, m."""
    start: Tuple[float, float, float]
    goal: Tuple[float, float]
    xs: np.ndarray = field(repr=False)
    """Robot x after the reset and after every step, m (map frame)."""
    ys: np.ndarray = field(repr=False)
    boxes: Tuple[Box, ...] = ()
    """The episode's random boxes (for drawing its map)."""
    bag: Optional[str] = None
    """Path of the episode's rosbag, if one was recorded."""
    movers: Tuple[Any, ...] = ()
    """The episode's movers at the reset (:class:`drl_nav.sim.mover_config.MoverState`), for drawing them."""
    mover_xy: Optional[np.ndarray] = field(default=None, repr=False)
    """Mover centres after the reset and after every step, ``(steps + 1, movers, 2)`` m; None without movers."""
    recoveries: int = 0
    """Stuck-robot recovery turns of the episode (:mod:`drl_nav.env.recovery`; 0 when played without one)."""

    @property
    def success(self) -> bool:
        return self.outcome == OUTCOME_GOAL

    @property
    def collision(self) -> bool:
        return self.outcome == OUTCOME_COLLISION

    @property
    def timeout(self) -> bool:
        return self.outcome == OUTCOME_TIMEOUT

    @property
    def final_xy(self) -> Tuple[float, float]:
        return float(self.xs[-1]), float(self.ys[-1])

    @property
    def spl(self) -> float:
        """S * l / max(p, l) (Anderson et al. 2018): 0 on failure."""
        return spl_term(self.success, self.shortest_path_length, self.path_length)

    def to_row(self) -> Dict[str, Any]:
        """The ``episodes.csv`` row."""
        fx, fy = self.final_xy
        return {
            "agent": self.agent, "world": self.world, "episode": self.index, "seed": self.seed,
            "nominal": int(self.nominal), "noise_std": self.noise_std, "dropout": self.dropout,
            "outcome": self.outcome, "steps": self.steps, "return": round(self.episode_return, 4),
            "path_length": round(self.path_length, 4), "shortest_path_length": round(self.shortest_path_length, 4),
            "spl": round(self.spl, 4), "mean_abs_omega": round(self.mean_abs_omega, 4),
            "min_clearance": round(self.min_clearance, 4),
            "start_x": self.start[0], "start_y": self.start[1], "start_yaw": self.start[2],
            "goal_x": self.goal[0], "goal_y": self.goal[1], "final_x": round(fx, 4), "final_y": round(fy, 4),
            "recoveries": self.recoveries, "bag": self.bag or "",
        }

    def trajectory_dict(self) -> Dict[str, Any]:
        """Key fields and the path (mm precision) for ``trajectories.json``."""
        return {
            "agent": self.agent, "world": self.world, "episode": self.index, "seed": self.seed,
            "outcome": self.outcome, "start": list(self.start), "goal": list(self.goal),
            "boxes": [[b.cx, b.cy, b.sx, b.sy] for b in self.boxes],
            "x": np.round(self.xs, 3).tolist(), "y": np.round(self.ys, 3).tolist(),
        }


def spl_term(success: bool, shortest: float, path: float) -> float:
    """One episode's SPL term S * l / max(p, l); 0 when it failed or l is unknown."""
    if not success or not math.isfinite(shortest):
        return 0.0
    longest = max(path, shortest)
    return 1.0 if longest <= 0.0 else shortest / longest
