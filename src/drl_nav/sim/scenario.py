"""Episode scenarios: where the robot starts, where the goal is, which boxes appear.

A scenario is the ``scenario:`` section of a world YAML, beside map_server's
own keys (map_server and rviz ignore it).  Regions are axis-aligned
rectangles ``[xmin, ymin, xmax, ymax]`` in the map frame, m.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Tuple

from .mover_config import MoversConfig

Region = Tuple[float, float, float, float]


@dataclass(frozen=True)
class BoxesConfig:
    """Random axis-aligned box obstacles, drawn afresh at every reset."""

    count: int = 0
    """Number of boxes per episode."""
    size_range: Tuple[float, float] = (0.4, 1.0)
    """Range of each side length, m."""
    region: Optional[Region] = None
    """Where box centres are drawn, m; ``None`` means the whole map."""
    clearance: float = 0.5
    """Minimum gap between a box and the start or goal point, beyond the footprint radius, m."""

    def __post_init__(self) -> None:
        if self.count < 0:
            raise ValueError("boxes.count must be >= 0")
        if not 0.0 < self.size_range[0] <= self.size_range[1]:
            raise ValueError("boxes.size_range must be [min, max] with 0 < min <= max")
        if self.clearance < 0.0:
            raise ValueError("boxes.clearance must be >= 0")
        region = self.region
        if region is not None and (region[0] >= region[2] or region[1] >= region[3]):
            raise ValueError("boxes.region must be [xmin, ymin, xmax, ymax] with min < max")


@dataclass(frozen=True)
class Scenario:
    """How each episode of a world is set up."""

    spawn_region: Optional[Region] = None
    """Where random starts are drawn, m; ``None`` means the whole map."""
    goal_region: Optional[Region] = None
    """Where random goals are drawn, m; ``None`` means the whole map."""
    start: Optional[Tuple[float, float, float]] = None
    """Fixed start pose ``[x, y, yaw]`` (m, m, rad); ``None`` draws one in ``spawn_region``."""
    goal: Optional[Tuple[float, float]] = None
    """Fixed goal ``[x, y]``, m; ``None`` draws one in ``goal_region``."""
    min_goal_distance: float = 1.5
    """Smallest straight-line distance between a random start and goal, m."""
    max_steps: int = 500
    """Episode step limit (agent actions); reaching it truncates the episode."""
    boxes: BoxesConfig = field(default_factory=BoxesConfig)
    movers: MoversConfig = field(default_factory=MoversConfig)
    """Moving obstacles (:class:`drl_nav.sim.mover_config.MoversConfig`); none by default."""

    def __post_init__(self) -> None:
        for name in ("spawn_region", "goal_region"):
            region = getattr(self, name)
            if region is not None and (len(region) != 4 or region[0] >= region[2] or region[1] >= region[3]):
                raise ValueError("%s must be [xmin, ymin, xmax, ymax] with min < max" % name)
        if self.start is not None and len(self.start) != 3:
            raise ValueError("start must be [x, y, yaw]")
        if self.goal is not None and len(self.goal) != 2:
            raise ValueError("goal must be [x, y]")
        if self.max_steps < 1:
            raise ValueError("max_steps must be >= 1")
        if self.min_goal_distance < 0.0:
            raise ValueError("min_goal_distance must be >= 0")
