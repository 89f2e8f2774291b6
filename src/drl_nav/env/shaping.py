"""Training-only reward terms added to the paper's reward.

The paper's reward (+80 goal, -100 collision, v - |omega|) is sparse in what matters most:
nothing pulls the robot towards a goal it has not yet found, and nothing warns it of an
obstacle before it hits one.  Training may add

    progress   k * (d(s) - gamma * d(s'))          (d: distance to the goal, m, straight or along the path)
    proximity  -c * max(0, 1 - r_min(s') / r_p)    (r_min: the nearest laser sector, m)
    turn change  -c_w * |omega(s') - omega(s)|      (omega: the measured turn rate in the state, rad/s)
    mover        -c_m * threat(s')                   (how soon a mover will pass too close: drl_nav.env.mover_threat)

scale the running term v - |omega| of non-terminal steps, charge a constant per step, and end an episode in
which the robot has stood still too long (:class:`ProgressShaping`).  With gamma equal to the
agent's discount the progress term is potential-based (potential -k * d), which leaves the
optimal policy unchanged (Ng, Harada & Russell, 1999); with gamma = 1 it is a plain progress
reward k * (d - d'), which does favour approaching the goal.  The proximity term is the
obstacle term of Cimurs et al.'s TD3 navigation reward.  Taken literally, the paper's reward
makes a collision-free drive until the bootstrapped timeout worth about as much as reaching the
goal; these terms make goal-seeking clearly preferred.

They are used for *training only*: every return this project reports (R_epoch, R_ep) is the
paper's reward, from an unwrapped env.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Tuple

import numpy as np

from .mover_threat import mover_threat
from .path_distance import PathDistance
from .state import ANGULAR_VELOCITY, LINEAR_VELOCITY


@dataclass(frozen=True)
class TrainingReward:
    """The training reward of one step, from the paper's reward and the states around it."""

    progress: float = 0.0
    """k of the progress term (0 = off)."""
    progress_gamma: float = 1.0
    """gamma of the progress term."""
    running_scale: float = 1.0
    """Factor on the paper's running term v - |omega| (non-terminal steps)."""
    step_penalty: float = 0.0
    """Subtracted on every non-terminal step: standing still is no longer free."""
    proximity: float = 0.0
    """c of the proximity term (0 = off)."""
    proximity_range: float = 1.0
    """r_p, m: the proximity term starts below this range."""
    turn_change: float = 0.0
    """c_w of the turn-change term (0 = off): reversing the turn costs, turning on steadily does not."""
    mover: float = 0.0
    """c_m of the mover term (0 = off; needs the simulator: in-process training)."""
    mover_horizon: float = 2.0
    """s: how far ahead the mover term looks."""
    mover_clearance: float = 0.3
    """m between the footprint and the disc round a mover within which the mover counts."""
    stall_steps: int = 0
    """A training episode in which the robot has stood still (state v below 1 % of v_max, |omega| below 2.5 % of
    omega_max) for this many consecutive steps ends there, terminated, with reward -stall_penalty (0 = off;
    applied by :class:`ProgressShaping`)."""
    stall_penalty: float = 0.0
    """Reward of the step that ends a stalled training episode (see ``stall_steps``), negated."""
    omega_max: float = 1.0
    """rad/s that the state's omega value spans ((omega / omega_max + 1) / 2)."""
    n_sectors: int = 20
    """Laser sectors at the start of the state."""
    sector_range_scale: float = 10.0
    """Range (m) that the state's sector values are divided by."""
    path_distance: bool = False
    """The progress term measures d along the shortest collision-free path (:mod:`drl_nav.env.path_distance`)
    instead of the straight line; needs the simulator (in-process training)."""

    @property
    def is_paper_reward(self) -> bool:
        """True when every term is off and the running scale is 1: the training reward is the paper's."""
        return (not (self.progress or self.proximity or self.step_penalty or self.turn_change or self.stall_steps
                     or self.mover) and self.running_scale == 1.0)

    def stalled(self, state: Any) -> bool:
        """The robot stands still in ``state`` (see ``stall_steps``)."""
        return float(state[LINEAR_VELOCITY]) < 0.01 and abs(2.0 * float(state[ANGULAR_VELOCITY]) - 1.0) < 0.025

    def __call__(self, reward: float, terminated: bool, distance_before: float, distance_after: float,
                 state_after: Any = None, state_before: Any = None, mover_threat: float = 0.0) -> float:
        if not terminated:  # goal and collision rewards stay; the running term v - |omega| is scaled
            reward = reward * self.running_scale - self.step_penalty
        reward += self.progress * (distance_before - self.progress_gamma * distance_after)
        if self.proximity and state_after is not None and not terminated:
            nearest = float(np.min(np.asarray(state_after)[: self.n_sectors])) * self.sector_range_scale
            reward -= self.proximity * max(0.0, 1.0 - nearest / self.proximity_range)
        if self.turn_change and state_after is not None and state_before is not None and not terminated:
            turn_after, turn_before = float(state_after[ANGULAR_VELOCITY]), float(state_before[ANGULAR_VELOCITY])
            change = 2.0 * self.omega_max * abs(turn_after - turn_before)  # state values back to rad/s
            reward -= self.turn_change * change
        if self.mover and not terminated:
            reward -= self.mover * mover_threat
        return float(reward)


class ProgressShaping:
    """Wraps a NavEnv-like env; ``step`` returns the training reward, ``info['paper_reward']`` the original.

    With ``reward.stall_steps`` it also ends a training episode whose robot has stood still that long:
    ``terminated`` with reward ``-stall_penalty`` and ``info['outcome'] = 'stall'``.  A deterministic policy
    that stops in a static scene sees the same state again and never moves on (a fixed point), and a timeout
    bootstraps, so without it the critic unlearns the value of standing still only slowly.
    """

    def __init__(self, env: Any, reward: TrainingReward) -> None:
        self.env = env
        self.reward = reward
        self._distance = 0.0

    def __getattr__(self, name: str) -> Any:
        return getattr(self.env, name)

    def reset(self, seed=None) -> Tuple[np.ndarray, dict]:
        obs, info = self.env.reset(seed=seed)
        self._path = None
        if self.reward.path_distance:
            sim = self.env.simulator
            grid = sim.world.grid
            self._path = PathDistance(sim.blocked, grid.resolution, grid.origin[:2], sim.episode.goal[:2],
                                      sim.config.robot.radius)
        self._distance = self._goal_distance(info)
        self._obs = obs
        self._still = 0
        return obs, info

    def _goal_distance(self, info: dict) -> float:
        if self._path is None:
            return float(info["distance_to_goal"])
        pose = self.env.simulator.pose
        return self._path(pose.x, pose.y)

    def _mover_threat(self) -> float:
        """The mover term's threat now (0 without the term or without movers)."""
        if not self.reward.mover:
            return 0.0
        sim = self.env.simulator
        if sim.movers is None:
            return 0.0
        pose = sim.pose
        return mover_threat(pose.x, pose.y, pose.yaw, sim.twist.v, sim.config.robot.radius, sim.movers.shapes,
                            sim.movers.velocity, self.reward.mover_horizon, self.reward.mover_clearance)

    def step(self, action) -> Tuple[np.ndarray, float, bool, bool, dict]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        distance = self._goal_distance(info)
        info["paper_reward"] = reward
        shaped = self.reward(reward, terminated, self._distance, distance, obs, self._obs, self._mover_threat())
        self._distance = distance
        self._obs = obs
        if self.reward.stall_steps and not terminated:
            self._still = self._still + 1 if self.reward.stalled(obs) else 0
            if self._still >= self.reward.stall_steps:
                info["outcome"] = "stall"
                return obs, -float(self.reward.stall_penalty), True, False, info
        return obs, shaped, terminated, truncated, info
