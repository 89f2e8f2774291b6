"""Typed configuration of the navigation environment, with the paper's defaults written once here.

The same :class:`EnvConfig` drives the in-process :class:`drl_nav.env.NavEnv` and the
``gazebo_env`` ROS node (``~params`` map onto its fields), so both compute identical states,
rewards and terminations.  The velocity limits and the laser range are the paper's robot values,
taken from :mod:`drl_nav.sim.config` so that they are written only once.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import Optional

from ..sim.config import LaserConfig, RobotConfig


@dataclass(frozen=True)
class RewardConfig:
    """The paper's reward (3.5): r_g on reaching the goal, r_c on collision, else v - |omega|."""

    goal_reward: float = 80.0
    """r_g, the reward of the step that reaches the goal, which ends the episode (paper: 80)."""
    collision_reward: float = -100.0
    """r_c, the reward of the step that collides, which ends the episode (paper: -100)."""
    linear_weight: float = 1.0
    """Weight of the measured linear velocity v (m/s) in the running reward (paper: 1)."""
    angular_weight: float = 1.0
    """Weight of the measured |omega| (rad/s) subtracted in the running reward (paper: 1)."""

    def __post_init__(self) -> None:
        for name in ("goal_reward", "collision_reward", "linear_weight", "angular_weight"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError("%s must be finite, got %r" % (name, getattr(self, name)))


@dataclass(frozen=True)
class EnvConfig:
    """State layout, normalisation constants, action scaling, goal and collision tests of one step."""

    n_sectors: int = 20
    """Laser sectors in the state, spread evenly over ``sector_fov_deg`` (paper: 20)."""
    sector_fov_deg: Optional[float] = None
    """Angular width of the sectors, degrees, centred on the heading; ``None``: the laser's FOV."""
    sector_range_scale: float = LaserConfig.range_max
    """Range that normalises to 1 in the sector part of the state, m (the paper's 10 m laser)."""
    goal_distance_scale: float = 10.0
    """Goal distance that normalises to 1, m; fixed (not the world's size) so that a policy
    trained in the 10x10 m world sees the same scale in the 20x20 m test worlds."""
    v_max: float = RobotConfig.v_max
    """Linear velocity of action a0 = +1 and of state value 1, m/s (a0 = -1 is 0 m/s)."""
    omega_max: float = RobotConfig.omega_max
    """Angular velocity of action a1 = +1 and of state value 1, rad/s (a1 = -1 is -omega_max)."""
    goal_tolerance: float = 0.1
    """eta: the goal is reached when the path of the last step passes within this distance, m."""
    laser_collision_range: Optional[float] = None
    """Also count a collision when any laser range is below this, m; ``None``: contact flag only
    (a real robot has no contact sensor, so it needs this)."""
    max_steps: Optional[int] = None
    """Step limit (agent actions) that truncates an episode; ``None``: the world's ``scenario.max_steps``."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    """The reward terms (the ``reward:`` section), the paper's by default."""

    def __post_init__(self) -> None:
        if not _is_integer(self.n_sectors) or self.n_sectors < 1:
            raise ValueError("n_sectors must be an integer >= 1, got %r" % (self.n_sectors,))
        if self.sector_fov_deg is not None and not 0.0 < self.sector_fov_deg <= 360.0:
            raise ValueError("sector_fov_deg must be in (0, 360] or None")
        for name in ("sector_range_scale", "goal_distance_scale", "v_max", "omega_max"):
            if not 0.0 < getattr(self, name) < math.inf:
                raise ValueError("%s must be positive and finite, got %r" % (name, getattr(self, name)))
        if not 0.0 <= self.goal_tolerance < math.inf:
            raise ValueError("goal_tolerance must be >= 0 and finite, got %r" % (self.goal_tolerance,))
        if self.laser_collision_range is not None and not 0.0 < self.laser_collision_range < math.inf:
            raise ValueError("laser_collision_range must be positive and finite, or None")
        if self.max_steps is not None and (not _is_integer(self.max_steps) or self.max_steps < 1):
            raise ValueError("max_steps must be an integer >= 1 or None, got %r" % (self.max_steps,))


def _is_integer(value: object) -> bool:
    """An int (or numpy integer), not a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)
