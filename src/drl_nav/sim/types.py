"""Message-shaped plain data, so that converting to and from ROS messages is a field copy."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Tuple

import numpy as np


@dataclass(frozen=True)
class Pose2D:
    """A planar pose in the map frame: x, y in m, yaw in rad (REP 103, counter-clockwise)."""

    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class Twist2D:
    """Body-frame velocity of a differential-drive base: v in m/s, omega in rad/s."""

    v: float
    omega: float


@dataclass
class Scan:
    """A 2D laser scan with ``sensor_msgs/LaserScan``'s field names (angles in rad, ranges in m).

    ``ranges`` follows REP 117: ``+inf`` for no return within ``range_max``, ``nan`` for a
    dropped (invalid) beam, ``-inf`` for an object closer than ``range_min``.
    """

    angle_min: float
    angle_max: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: np.ndarray = field(repr=False)
    time_increment: float = 0.0
    scan_time: float = 0.0


@dataclass(frozen=True)
class Box:
    """An axis-aligned box obstacle in the map frame: centre (cx, cy) and size (sx, sy), in m."""

    cx: float
    cy: float
    sx: float
    sy: float

    def bounds(self) -> Tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) in m."""
        return (self.cx - self.sx / 2, self.cy - self.sy / 2, self.cx + self.sx / 2, self.cy + self.sy / 2)
