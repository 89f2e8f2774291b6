"""The ``maze`` family: perfect mazes (one route between any two cells) and braided ones (loops, fewer dead ends).

The maze is a grid of square cells of side passage + wall, carved by a seeded depth-first search; braiding
then opens a wall at a drawn share of the dead ends.  The map's size is rounded down to whole cells, so a side
drawn near 8 m can come out up to one cell (passage + wall) smaller.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Set, Tuple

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

Cell = Tuple[int, int]


@dataclass(frozen=True)
class MazeConfig(FamilyConfig):
    """A maze; one world draws one passage width and one braid share."""

    passage_width_range: Range = (1.2, 2.5)
    """Free width of the passages, m."""
    perfect_probability: float = 0.4
    """Probability that a world is a perfect maze (no braiding)."""
    braid_range: Range = (0.2, 0.8)
    """Share of dead ends that a braided maze opens into a neighbour cell."""
    steps_per_m: float = 40.0
    """Episode step limit per m of the map's half perimeter (mazes' routes are long)."""

    def validate(self, family: str, robot_radius: float) -> None:
        FamilyConfig.validate(self, family, robot_radius)
        check_range(family, "passage_width_range", self.passage_width_range)
        check_passable(family, "passage_width_range", self.passage_width_range[0], robot_radius, self.resolution)
        check_range(family, "braid_range", self.braid_range, high=1.0)
        check_probability(family, "perfect_probability", self.perfect_probability)
        cell = self.passage_width_range[1] + self.wall_thickness
        if self.size_range[0] < 2 * cell + self.wall_thickness:
            raise FamilyConfigError("%s: size_range starts below two cells of the widest passage (%.2f m)"
                                    % (family, 2 * cell + self.wall_thickness))


def draw_maze(config: MazeConfig, rng: np.random.Generator, width: float, height: float) -> Drawing:
    passage = _snap(draw(rng, config.passage_width_range), config.resolution)
    wall = _snap(config.wall_thickness, config.resolution)
    cell = passage + wall
    nx = max(2, int(math.floor((width - wall) / cell)))
    ny = max(2, int(math.floor((height - wall) / cell)))
    braid = 0.0 if rng.random() < config.perfect_probability else draw(rng, config.braid_range)
    links = carve_perfect_maze(nx, ny, rng)
    opened = braid_dead_ends(links, nx, ny, braid, rng)
    sketch = Sketch(nx * cell + wall, ny * cell + wall, config.resolution, solid=True)
    for i in range(nx):
        for j in range(ny):
            x0, y0 = wall + i * cell, wall + j * cell
            sketch.carve(x0, y0, x0 + passage, y0 + passage)
    for (a, b) in links:
        (i, j), (k, m) = sorted((a, b))
        x0, y0 = wall + i * cell, wall + j * cell
        if k > i:  # east neighbour: open the wall between them
            sketch.carve(x0 + passage, y0, x0 + cell, y0 + passage)
        else:  # north neighbour
            sketch.carve(x0, y0 + passage, x0 + passage, y0 + cell)
    w, h = sketch.width, sketch.height
    dead_ends = sum(1 for c in _cells(nx, ny) if _degree(links, c) == 1)
    params = {"width": w, "height": h, "passage_width": passage, "cells": [nx, ny], "braid": braid,
              "opened": opened, "dead_ends": dead_ends}
    text = "maze world, %.1f x %.1f m: %d x %d cells, passages %.2f m, %s" % (
        w, h, nx, ny, passage, "perfect" if braid == 0.0 else "braided (%.0f %% of dead ends opened)" % (100 * braid))
    return Drawing(sketch, make_scenario(config, w, h), params, text)


def carve_perfect_maze(nx: int, ny: int, rng: np.random.Generator) -> Set[Tuple[Cell, Cell]]:
    """The links of a perfect maze on an ``nx`` x ``ny`` cell grid (iterative depth-first search)."""
    start = (int(rng.integers(nx)), int(rng.integers(ny)))
    seen = {start}
    stack = [start]
    links: Set[Tuple[Cell, Cell]] = set()
    while stack:
        here = stack[-1]
        options = [n for n in _neighbours(here, nx, ny) if n not in seen]
        if not options:
            stack.pop()
            continue
        nxt = options[int(rng.integers(len(options)))]
        links.add(_link(here, nxt))
        seen.add(nxt)
        stack.append(nxt)
    return links


def braid_dead_ends(links: Set[Tuple[Cell, Cell]], nx: int, ny: int, share: float,
                    rng: np.random.Generator) -> int:
    """Open one more wall at ``share`` of the dead ends (in place); returns how many were opened."""
    opened = 0
    for cell in _cells(nx, ny):
        if _degree(links, cell) != 1 or rng.random() >= share:
            continue
        closed = [n for n in _neighbours(cell, nx, ny) if _link(cell, n) not in links]
        if closed:
            links.add(_link(cell, closed[int(rng.integers(len(closed)))]))
            opened += 1
    return opened


def _cells(nx: int, ny: int) -> List[Cell]:
    return [(i, j) for j in range(ny) for i in range(nx)]


def _neighbours(cell: Cell, nx: int, ny: int) -> List[Cell]:
    i, j = cell
    return [(a, b) for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)) if 0 <= a < nx and 0 <= b < ny]


def _link(a: Cell, b: Cell) -> Tuple[Cell, Cell]:
    return (a, b) if a < b else (b, a)


def _degree(links: Set[Tuple[Cell, Cell]], cell: Cell) -> int:
    return sum(1 for a, b in links if a == cell or b == cell)


def _snap(value: float, resolution: float) -> float:
    return round(value / resolution) * resolution
