"""The ``open`` family: open ground with a few walls, fixed blocks and random boxes, like the train world."""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Tuple

import numpy as np

from ..scenario import BoxesConfig
from .base import SIZE_LIMITS, Drawing, FamilyConfig, FamilyConfigError, Range, Sketch, check_range, draw, make_scenario

Rect = Tuple[float, float, float, float]
MAX_DENSITY_PER_100M2 = 100.0
"""Most walls, blocks or boxes per 100 m^2 a range may ask for (one per m^2)."""


@dataclass(frozen=True)
class OpenConfig(FamilyConfig):
    """Open ground: counts are per 100 m^2 of map, so a larger map holds more of everything."""

    wall_density_range: Range = (1.0, 4.0)
    """Straight interior walls per 100 m^2."""
    wall_length_range: Range = (1.5, 4.0)
    """Length of each interior wall, m."""
    block_density_range: Range = (1.0, 4.0)
    """Fixed square-ish blocks per 100 m^2."""
    block_size_range: Range = (0.5, 1.2)
    """Side length of each fixed block, m."""
    obstacle_gap: float = 1.0
    """Smallest gap between two fixed obstacles (walls and blocks), m."""
    box_density_range: Range = (3.0, 6.0)
    """Random boxes per 100 m^2, drawn afresh every episode (the train world has 5 in 100 m^2)."""
    box_size_range: Range = (0.3, 0.8)
    """Side length of each random box, m."""

    def validate(self, family: str, robot_radius: float) -> None:
        FamilyConfig.validate(self, family, robot_radius)
        for name in ("wall_density_range", "block_density_range", "box_density_range"):
            check_range(family, name, getattr(self, name), high=MAX_DENSITY_PER_100M2)
        for name in ("wall_length_range", "block_size_range", "box_size_range"):
            check_range(family, name, getattr(self, name), low=1e-3)
        if not 0.0 <= self.obstacle_gap <= SIZE_LIMITS[1]:
            raise FamilyConfigError("%s.obstacle_gap must be in [0, %g] m, got %s"
                                    % (family, SIZE_LIMITS[1], self.obstacle_gap))


def draw_open(config: OpenConfig, rng: np.random.Generator, width: float, height: float) -> Drawing:
    """Border walls, then walls and blocks placed apart by ``obstacle_gap``; boxes come with each episode."""
    sketch = Sketch(width, height, config.resolution)
    width, height = sketch.width, sketch.height
    sketch.border(config.wall_thickness)
    area = width * height / 100.0
    placed: List[Rect] = []
    walls = int(round(draw(rng, config.wall_density_range) * area))
    blocks = int(round(draw(rng, config.block_density_range) * area))
    for kind, count in (("wall", walls), ("block", blocks)):
        for _ in range(count):
            for _attempt in range(30):
                rect = _draw_wall(config, rng, width, height) if kind == "wall" else \
                    _draw_block(config, rng, width, height)
                if all(not _too_close(rect, other, config.obstacle_gap) for other in placed):
                    placed.append(rect)
                    sketch.solid(*rect)
                    break
    box_count = int(round(draw(rng, config.box_density_range) * area))
    inner = (0.5, 0.5, round(width - 0.5, 2), round(height - 0.5, 2))
    boxes = BoxesConfig(count=box_count, size_range=tuple(config.box_size_range), region=inner, clearance=0.5)
    params = {"width": width, "height": height, "walls": walls, "blocks": blocks, "boxes": box_count,
              "placed": len(placed)}
    text = ("open world, %.1f x %.1f m: %d walls and blocks, %d random boxes per episode"
            % (width, height, len(placed), box_count))
    return Drawing(sketch, make_scenario(config, width, height, boxes), params, text)


def _draw_wall(config: OpenConfig, rng: np.random.Generator, width: float, height: float) -> Rect:
    length = draw(rng, config.wall_length_range)
    t = config.wall_thickness
    if rng.random() < 0.5:  # horizontal
        x0 = float(rng.uniform(0.0, max(width - length, 0.0)))
        y = float(rng.uniform(1.0, height - 1.0))
        return (x0, y - t / 2, x0 + length, y + t / 2)
    y0 = float(rng.uniform(0.0, max(height - length, 0.0)))
    x = float(rng.uniform(1.0, width - 1.0))
    return (x - t / 2, y0, x + t / 2, y0 + length)


def _draw_block(config: OpenConfig, rng: np.random.Generator, width: float, height: float) -> Rect:
    sx, sy = draw(rng, config.block_size_range), draw(rng, config.block_size_range)
    cx = float(rng.uniform(1.0 + sx / 2, width - 1.0 - sx / 2))
    cy = float(rng.uniform(1.0 + sy / 2, height - 1.0 - sy / 2))
    return (cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2)


def _too_close(a: Rect, b: Rect, gap: float) -> bool:
    """True when rectangles ``a`` and ``b`` are closer than ``gap`` m (or overlap)."""
    dx = max(b[0] - a[2], a[0] - b[2], 0.0)
    dy = max(b[1] - a[3], a[1] - b[3], 0.0)
    return (dx * dx + dy * dy) < gap * gap
