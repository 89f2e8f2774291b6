"""The ``pillars`` family: fields of cylinders or small boxes of varying density, some with BARN-like channels.

A plain field scatters pillars with a drawn surface-to-surface gap, so a dense field leaves some gaps
narrower than the robot.  A channel field (BARN's kind) is denser still, with one or two free channels
meandering across it; the robot then has to find and follow a channel.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Tuple

import numpy as np

from .base import (
    Drawing,
    FamilyConfig,
    FamilyConfigError,
    Range,
    Sketch,
    check_passable,
    check_probability,
    check_range,
    draw,
    make_scenario,
)

MAX_DENSITY = 4.0
"""Most pillars per m^2 a density may ask for (a field stops earlier, once no more fit)."""
MAX_RADIUS = 1.0
"""Largest pillar radius, m."""
MAX_CHANNELS = 10
"""Most channels across one field."""


@dataclass(frozen=True)
class PillarsConfig(FamilyConfig):
    """A pillar field; one world draws one density, one pillar size range and one gap."""

    density_range: Range = (0.05, 0.25)
    """Pillars per m^2 aimed at (a field stops early when no more fit)."""
    radius_range: Range = (0.1, 0.3)
    """Pillar radius (half the side of a square pillar), m."""
    gap_range: Range = (0.5, 1.2)
    """Smallest surface-to-surface gap between two pillars of a world, m (below the robot's 0.6 m some gaps close)."""
    square_probability: float = 0.3
    """Probability that a world's pillars are small boxes instead of cylinders."""
    channel_probability: float = 0.35
    """Probability that a world is a dense field with free channels through it (BARN-like)."""
    channel_width_range: Range = (1.0, 1.8)
    """Width of a channel, m."""
    channel_count_range: Range = (1, 2)
    """Channels across a channel field."""
    channel_density: float = 0.8
    """Pillars per m^2 aimed at in a channel field, with the gap range's lower end."""

    def validate(self, family: str, robot_radius: float) -> None:
        FamilyConfig.validate(self, family, robot_radius)
        check_range(family, "density_range", self.density_range, high=MAX_DENSITY)
        check_range(family, "radius_range", self.radius_range, low=self.resolution, high=MAX_RADIUS)
        check_range(family, "gap_range", self.gap_range)
        check_range(family, "channel_width_range", self.channel_width_range)
        check_range(family, "channel_count_range", self.channel_count_range, low=1, high=MAX_CHANNELS)
        for name in ("square_probability", "channel_probability"):
            check_probability(family, name, getattr(self, name))
        if not 0.0 <= self.channel_density <= MAX_DENSITY:
            raise FamilyConfigError("%s.channel_density must be in [0, %g] pillars per m^2, got %s"
                                    % (family, MAX_DENSITY, self.channel_density))
        if self.channel_probability > 0.0:
            check_passable(family, "channel_width_range", self.channel_width_range[0], robot_radius,
                           self.resolution)


def draw_pillars(config: PillarsConfig, rng: np.random.Generator, width: float, height: float) -> Drawing:
    """Border walls, the channels' centre lines (if any), then pillars by rejection sampling."""
    sketch = Sketch(width, height, config.resolution)
    width, height = sketch.width, sketch.height
    sketch.border(config.wall_thickness)
    channels = rng.random() < config.channel_probability
    square = rng.random() < config.square_probability
    if channels:
        density, gap = config.channel_density, config.gap_range[0]
        count = int(rng.integers(int(config.channel_count_range[0]), int(config.channel_count_range[1]) + 1))
        lines = [_channel_line(rng, width, height) for _ in range(count)]
        channel_width = draw(rng, config.channel_width_range)
    else:
        density, gap = draw(rng, config.density_range), draw(rng, config.gap_range)
        lines, channel_width = [], 0.0
    target = int(round(density * width * height))
    pillars: List[Tuple[float, float, float]] = []
    margin = config.wall_thickness
    misses = 0
    while len(pillars) < target and misses < 300:
        r = draw(rng, config.radius_range)
        x = float(rng.uniform(margin + r, width - margin - r))
        y = float(rng.uniform(margin + r, height - margin - r))
        # A square's corner reaches r * sqrt 2 from its centre.
        reach = r * (math.sqrt(2.0) if square else 1.0)
        clear = all(math.hypot(x - px, y - py) >= reach + pr + gap for px, py, pr in pillars)
        if clear and lines:
            clear = all(_distance_to_polyline(x, y, line) >= reach + channel_width / 2 for line in lines)
        if not clear:
            misses += 1
            continue
        misses = 0
        pillars.append((x, y, reach))
        if square:
            sketch.solid(x - r, y - r, x + r, y + r)
        else:
            sketch.disc(x, y, r)
    params = {"width": width, "height": height, "pillars": len(pillars), "density": density, "gap": gap,
              "square": bool(square), "channels": len(lines), "channel_width": channel_width}
    text = "pillars world, %.1f x %.1f m: %d %s, gaps from %.2f m%s" % (
        width, height, len(pillars), "boxes" if square else "cylinders", gap,
        ", %d channel(s) %.2f m wide" % (len(lines), channel_width) if lines else "")
    return Drawing(sketch, make_scenario(config, width, height), params, text)


def _channel_line(rng: np.random.Generator, width: float, height: float) -> List[Tuple[float, float]]:
    """A meandering polyline from one side of the map to the opposite one (left-right or bottom-top)."""
    along_x = rng.random() < 0.5
    length, across = (width, height) if along_x else (height, width)
    steps = max(3, int(length // 2.5))
    points = []
    offset = float(rng.uniform(0.25, 0.75)) * across
    for i in range(steps + 1):
        t = length * i / steps
        points.append((t, offset) if along_x else (offset, t))
        offset = float(np.clip(offset + rng.uniform(-1.5, 1.5), 1.0, across - 1.0))
    return points


def _distance_to_polyline(x: float, y: float, line: List[Tuple[float, float]]) -> float:
    best = math.inf
    for (ax, ay), (bx, by) in zip(line[:-1], line[1:]):
        dx, dy = bx - ax, by - ay
        t = min(max(((x - ax) * dx + (y - ay) * dy) / max(dx * dx + dy * dy, 1e-12), 0.0), 1.0)
        best = min(best, math.hypot(x - ax - t * dx, y - ay - t * dy))
    return best
