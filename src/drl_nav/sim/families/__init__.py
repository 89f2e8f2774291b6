"""Procedural world families (office, corridors, maze, pillars, open): seeded worlds in memory or as files.

Never imports rospy.  ``generate_world("maze", seed=3).write("out/")`` writes a map_server world.
"""
from .base import FamilyConfig, FamilyConfigError, GeneratedWorld, passable_width, reachable_share, write_world
from .corridors import CorridorsConfig
from .maze import MazeConfig
from .office import OfficeConfig
from .open_space import OpenConfig
from .pillars import PillarsConfig
from .registry import (
    FAMILIES,
    TRAINING_SEEDS,
    VALIDATION_SEEDS,
    WorldDrawError,
    family_config,
    family_names,
    generate_world,
)

__all__ = [
    "FAMILIES", "CorridorsConfig", "FamilyConfig", "FamilyConfigError", "GeneratedWorld", "MazeConfig",
    "OfficeConfig", "OpenConfig", "PillarsConfig", "TRAINING_SEEDS", "VALIDATION_SEEDS", "WorldDrawError",
    "family_config", "family_names", "generate_world", "passable_width", "reachable_share", "write_world",
]
