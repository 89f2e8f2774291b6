"""The navigation environment: scan/odometry/goal -> the paper's 24-value state, reward, termination.

* :class:`EpisodeTracker` holds the per-step logic; the ``gazebo_env`` ROS node and
  :class:`NavEnv` (the in-process simulator) both feed it, so both give identical transitions.
* :func:`bin_scan_into_sectors` reduces any LaserScan-shaped scan to sector minima.
* :func:`action_to_velocity` maps an agent action in [-1, 1]^2 to (v, omega).

Never imports rospy.
"""
from .action import ACTION_SIZE, VelocityCommand, action_to_velocity
from .config import EnvConfig, RewardConfig
from .nav_env import NavEnv
from .overrides import apply_overrides, override_keys
from .reward import goal_reached, laser_collision, point_to_segment_distance, step_reward
from .sectors import ScanGeometryError, bin_scan_into_sectors, clean_ranges, laser_fov, sector_bounds
from .state import goal_distance_and_angle, normalise_state, state_size
from .tracker import (
    OUTCOME_COLLISION,
    OUTCOME_GOAL,
    OUTCOME_RUNNING,
    OUTCOME_TIMEOUT,
    OUTCOMES,
    EpisodeFinishedError,
    EpisodeTracker,
    StepResult,
)

STATE_SIZE = state_size(EnvConfig())
"""Length of the default state vector (the paper's 24)."""

__all__ = [
    "ACTION_SIZE", "EnvConfig", "EpisodeFinishedError", "EpisodeTracker", "NavEnv", "OUTCOMES",
    "OUTCOME_COLLISION", "OUTCOME_GOAL", "OUTCOME_RUNNING", "OUTCOME_TIMEOUT", "RewardConfig", "STATE_SIZE",
    "ScanGeometryError", "StepResult", "VelocityCommand", "action_to_velocity", "apply_overrides",
    "bin_scan_into_sectors", "clean_ranges", "goal_distance_and_angle", "goal_reached", "laser_collision",
    "laser_fov", "normalise_state", "override_keys", "point_to_segment_distance", "sector_bounds",
    "state_size", "step_reward",
]
