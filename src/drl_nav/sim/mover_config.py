"""What describes movers: the ``movers:`` scenario section (:class:`MoversConfig`), one mover's state
(:class:`MoverState`), the shape and motion names and their display colours.

The motion itself is :mod:`drl_nav.sim.movers`; placing an episode's movers is :mod:`drl_nav.sim.mover_placement`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

Region = Tuple[float, float, float, float]

SHAPES = ("disc", "box")
MOTIONS = ("bounce", "patrol", "random_walk")
MIXED = "mixed"
_BOUNCE, _PATROL, _WALK = 0, 1, 2
DISPLAY_RGBA = {"disc": (1.0, 0.8, 0.0, 0.9), "box": (0.85, 0.3, 0.1, 0.9)}
"""Colour of each shape wherever movers are drawn (rviz markers, bags, figures): gold discs and vermilion
boxes, apart from the black walls and random boxes, rviz's magenta path and cyan scan, and the agents'
colours in the figures (drl_nav.eval.outputs.colours)."""


class MoverPlacementError(ValueError):
    """The movers of a scenario cannot be placed clear of the map, the keep-out discs and each other."""


@dataclass(frozen=True)
class MoversConfig:
    """Moving obstacles drawn afresh at every reset (the ``movers:`` section of a scenario)."""

    count: int = 0
    """Number of movers per episode; 0 gives a static world."""
    shape: str = MIXED
    """``disc``, ``box``, or ``mixed`` (each mover a disc or a box with probability 1/2)."""
    radius_range: Tuple[float, float] = (0.15, 0.3)
    """Range of a disc's radius, m."""
    size_range: Tuple[float, float] = (0.3, 0.6)
    """Range of each side length of a box, m."""
    speed_range: Tuple[float, float] = (0.1, 0.5)
    """Range of a mover's speed, m/s (a random walk stays inside it)."""
    motion: str = "bounce"
    """``bounce``, ``patrol``, ``random_walk``, or ``mixed`` (one of the three per mover, equally likely)."""
    region: Optional[Region] = None
    """Where movers are placed and stay, ``[xmin, ymin, xmax, ymax]`` m; ``None`` means the whole map."""
    heading_range: Optional[Tuple[float, float]] = None
    """Initial heading of bounce and random-walk movers, rad, drawn in this range or its reverse
    (+pi); ``None`` means any heading."""
    patrol_points: int = 2
    """Waypoints of a patrol route (the first is where the mover starts)."""
    patrol_loop: bool = False
    """Patrol round a loop (last waypoint back to the first) instead of back and forth."""
    turn_rate_max: float = 1.0
    """Largest turn rate of a random walk, rad/s."""
    turn_noise: float = 2.0
    """Standard deviation of a random walk's turn-rate change over 1 s, rad/s (scaled by sqrt(dt) per tick)."""
    speed_noise: float = 0.3
    """Standard deviation of a random walk's speed change over 1 s, m/s (scaled by sqrt(dt) per tick)."""
    clearance: float = 0.5
    """Radius of the keep-out discs around the robot's start and the goal, beyond the footprint radius, m."""
    spacing: float = 0.2
    """Smallest gap between two movers when they are placed, m."""
    robot_gap: Optional[float] = None
    """Movers that see the robot: a move that ends within this gap (m) of the robot's footprint and nearer
    the robot's centre is not made, so a mover never runs into the robot (the robot may still drive into
    one).  ``None``: movers are blind to the robot, and one that runs into it is a contact."""

    def __post_init__(self) -> None:
        if self.count < 0:
            raise ValueError("movers.count must be >= 0")
        if self.shape not in SHAPES + (MIXED,):
            raise ValueError("movers.shape must be one of %s, got '%s'" % (", ".join(SHAPES + (MIXED,)), self.shape))
        if self.motion not in MOTIONS + (MIXED,):
            raise ValueError("movers.motion must be one of %s, got '%s'"
                             % (", ".join(MOTIONS + (MIXED,)), self.motion))
        for name in ("radius_range", "size_range", "speed_range"):
            low, high = getattr(self, name)
            if not 0.0 < low <= high:
                raise ValueError("movers.%s must be [min, max] with 0 < min <= max" % name)
        region = self.region
        if region is not None and (len(region) != 4 or region[0] >= region[2] or region[1] >= region[3]):
            raise ValueError("movers.region must be [xmin, ymin, xmax, ymax] with min < max")
        if self.heading_range is not None and len(self.heading_range) != 2:
            raise ValueError("movers.heading_range must be [min, max], rad")
        if self.patrol_points < 2:
            raise ValueError("movers.patrol_points must be >= 2")
        if self.turn_rate_max < 0.0 or self.turn_noise < 0.0 or self.speed_noise < 0.0:
            raise ValueError("movers.turn_rate_max, turn_noise and speed_noise must be >= 0")
        if self.clearance < 0.0 or self.spacing < 0.0:
            raise ValueError("movers.clearance and movers.spacing must be >= 0")
        if self.robot_gap is not None and not self.robot_gap > 0.0:
            raise ValueError("movers.robot_gap must be > 0 m, or left out for movers blind to the robot")


@dataclass(frozen=True)
class MoverState:
    """One mover now, map frame: centre (m), velocity (m/s), full size (m; a disc's is its diameter)."""

    id: int
    shape: str
    motion: str
    x: float
    y: float
    vx: float
    vy: float
    sx: float
    sy: float

    @property
    def heading(self) -> float:
        """Direction of motion, rad (0 when standing)."""
        return math.atan2(self.vy, self.vx) if (self.vx or self.vy) else 0.0
