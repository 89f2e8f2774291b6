"""The Stage-like simulator core: map_server worlds, a differential-drive robot, a 2D laser.

Never imports rospy.
"""
from .config import LaserConfig, RobotConfig, SimConfig
from .occupancy import OccupancyGrid, WorldFileError, load_map
from .raycast import RayCaster
from .scenario import BoxesConfig, Scenario
from .simulator import Episode, ResetError, Simulator, wrap_angle
from .types import Box, Pose2D, Scan, Twist2D
from .world import World, available_worlds, resolve_world_path, worlds_dir

__all__ = [
    "Box", "BoxesConfig", "Episode", "LaserConfig", "OccupancyGrid", "Pose2D", "RayCaster", "ResetError",
    "RobotConfig", "Scan", "Scenario", "SimConfig", "Simulator", "Twist2D", "World", "WorldFileError",
    "available_worlds", "load_map", "resolve_world_path", "worlds_dir", "wrap_angle",
]
