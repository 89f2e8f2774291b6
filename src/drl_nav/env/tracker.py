"""One episode's per-step logic, shared by the ``gazebo_env`` ROS node and the in-process NavEnv.

Feed it plain data after every action: the scan (LaserScan-shaped), the robot's pose in the map
frame (x, y in m, yaw in rad), its measured twist (v in m/s, omega in rad/s, from odometry), and
whether it touched an obstacle during the step.  It returns the state, reward, ``terminated``,
``truncated`` and outcome, and keeps the episode's step count, return and path length.  Given
the same numbers, both paths therefore produce the same transitions.

``terminated`` (goal or collision: the value target does not bootstrap) and ``truncated`` (step
limit: it does) are never both True; reaching the goal or colliding on the last allowed step is
a termination.

With a ``waypoint`` function (a global planner's, :mod:`drl_nav.env.global_path`) the state's goal distance
and angle are those of the waypoint it gives for the robot's position; everything else (the goal test, the
outcome, ``distance_to_goal``) still concerns the goal.
"""
from __future__ import annotations

import math
from typing import Any, Callable, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from .config import EnvConfig
from .reward import goal_reached, laser_collision, step_reward
from .sectors import bin_scan_into_sectors
from .state import goal_distance_and_angle, normalise_state

OUTCOME_RUNNING = "running"
OUTCOME_GOAL = "goal"
OUTCOME_COLLISION = "collision"
OUTCOME_TIMEOUT = "timeout"
OUTCOMES = (OUTCOME_RUNNING, OUTCOME_GOAL, OUTCOME_COLLISION, OUTCOME_TIMEOUT)
"""Episode outcomes, spelled as the OUTCOME_* constants of NavState.msg and EpisodeResult.msg."""


Waypoint = Callable[[Any, Any], Tuple[float, float]]
"""(pose, scan) of the robot -> (x, y) of the point the state's goal components point at, m, map frame
(:meth:`drl_nav.env.global_path.GlobalPath.guide`)."""


class EpisodeFinishedError(RuntimeError):
    """``step`` was called before ``reset`` or after the episode ended."""


class StepResult(NamedTuple):
    """What one step produced (distances in m, angles in rad)."""

    state: np.ndarray
    """Normalised state after the step, float32 (layout: :mod:`drl_nav.env.state`)."""
    reward: float
    terminated: bool
    """Goal reached or collision: no bootstrap."""
    truncated: bool
    """Step limit reached without terminating: bootstrap."""
    outcome: str
    """One of :data:`OUTCOMES`."""
    step: int
    """Steps taken in this episode, this one included."""
    distance_to_goal: float
    angle_to_goal: float
    path_length: float
    """Distance travelled this episode (sum of the steps' straight segments), m."""
    episode_return: float
    """Undiscounted sum of this episode's rewards."""
    min_sector_range: float
    """Smallest sector range after the step, m (cleaned: NaN/+inf read range_max)."""
    collided: bool
    reached_goal: bool


class EpisodeTracker:
    """Turns (scan, pose, twist, contact) per step into transitions for one episode at a time."""

    def __init__(self, config: EnvConfig = None, max_steps: Optional[int] = None) -> None:
        self.config = config or EnvConfig()
        limit = max_steps if max_steps is not None else self.config.max_steps
        if limit is None or isinstance(limit, bool) or not (math.isfinite(limit) and limit == int(limit) >= 1):
            raise ValueError("EpisodeTracker needs max_steps >= 1 (argument or EnvConfig.max_steps), got %r"
                             % limit)
        self.max_steps = int(limit)
        fov_deg = self.config.sector_fov_deg
        self._sector_fov = None if fov_deg is None else math.radians(fov_deg)
        self.goal: Optional[Tuple[float, float]] = None
        self.waypoint: Optional[Waypoint] = None
        """This episode's waypoint function, or None: the state points at the goal."""
        self.state: Optional[np.ndarray] = None
        self.outcome = OUTCOME_RUNNING
        self.steps = 0
        self.path_length = 0.0
        self.episode_return = 0.0
        self._xy: Optional[Tuple[float, float]] = None

    @property
    def done(self) -> bool:
        """True once the episode terminated or was truncated (or before the first reset)."""
        return self.goal is None or self.outcome != OUTCOME_RUNNING

    def reset(self, scan: Any, pose: Any, twist: Any, goal: Sequence[float],
              waypoint: Optional[Waypoint] = None) -> np.ndarray:
        """Start an episode towards ``goal`` (x, y in m, map frame), the state pointing at ``waypoint``'s points
        if given; returns the initial state."""
        goal_xy = (float(goal[0]), float(goal[1]))
        if not all(math.isfinite(v) for v in goal_xy):
            raise ValueError("goal must be finite, got (%r, %r)" % goal_xy)
        self.goal = goal_xy
        self.waypoint = waypoint
        self.outcome = OUTCOME_RUNNING
        self.steps = 0
        self.path_length = 0.0
        self.episode_return = 0.0
        self._xy = _checked_xy(pose, twist)
        self.state, _, _, _ = self._observe(scan, pose, twist)
        return self.state

    def step(self, scan: Any, pose: Any, twist: Any, contact: bool) -> StepResult:
        """Account for one action: ``contact`` is True if the base touched an obstacle during it."""
        if self.goal is None:
            raise EpisodeFinishedError("call reset() before step()")
        if self.done:
            raise EpisodeFinishedError("episode already ended (%s); call reset() first" % self.outcome)
        xy = _checked_xy(pose, twist)
        reached = goal_reached(self._xy, xy, self.goal, self.config.goal_tolerance)
        collided = bool(contact) or laser_collision(scan, self.config.laser_collision_range)
        reward = step_reward(reached, collided, twist, self.config.reward)
        self.steps += 1
        self.path_length += math.hypot(xy[0] - self._xy[0], xy[1] - self._xy[1])
        self.episode_return += reward
        self._xy = xy
        if collided:
            self.outcome = OUTCOME_COLLISION
        elif reached:
            self.outcome = OUTCOME_GOAL
        elif self.steps >= self.max_steps:
            self.outcome = OUTCOME_TIMEOUT
        self.state, distance, angle, min_range = self._observe(scan, pose, twist)
        return StepResult(
            state=self.state,
            reward=reward,
            terminated=self.outcome in (OUTCOME_GOAL, OUTCOME_COLLISION),
            truncated=self.outcome == OUTCOME_TIMEOUT,
            outcome=self.outcome,
            step=self.steps,
            distance_to_goal=distance,
            angle_to_goal=angle,
            path_length=self.path_length,
            episode_return=self.episode_return,
            min_sector_range=min_range,
            collided=collided,
            reached_goal=reached,
        )

    def _observe(self, scan: Any, pose: Any, twist: Any) -> Tuple[np.ndarray, float, float, float]:
        sectors = bin_scan_into_sectors(scan, self.config.n_sectors, self._sector_fov)
        distance, angle = goal_distance_and_angle(pose, self.goal)
        if self.waypoint is None:
            state = normalise_state(sectors, distance, angle, twist, self.config)
        else:
            towards = goal_distance_and_angle(pose, self.waypoint(pose, scan))
            state = normalise_state(sectors, towards[0], towards[1], twist, self.config)
        return state, distance, angle, float(sectors.min())


def _checked_xy(pose: Any, twist: Any) -> Tuple[float, float]:
    values = (float(pose.x), float(pose.y), float(pose.yaw), float(twist.v), float(twist.omega))
    if not all(math.isfinite(v) for v in values):
        raise ValueError("pose and twist must be finite, got pose (%r, %r, %r), twist (%r, %r)" % values)
    return values[0], values[1]
