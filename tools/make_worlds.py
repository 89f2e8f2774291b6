#!/usr/bin/env python3
"""Generate the shipped worlds: ``worlds/<name>.pgm`` + ``worlds/<name>.yaml``.

Usage::

    python tools/make_worlds.py              # (re)write worlds/
    python tools/make_worlds.py --check      # exit 1 if worlds/ differs from what this script writes
    python tools/make_worlds.py --out-dir D  # write elsewhere

The output is deterministic (no randomness, fixed file formats), so the files
in ``worlds/`` are exactly what this script writes and ``--check`` can guard
them.

The worlds follow the paper's section 3.2: rectangular areas on a 1 m grid,
fixed obstacles, starts and goals partly or fully random.

* ``train`` (10 x 10 m): open ground for direct motion, single blocks to go
  round, a doorway and a passage between walls; random start, goal and boxes.
* ``test1`` (10 x 10 m): another layout of the same kinds of obstacle;
  random start, goal and boxes.
* ``test2`` (20 x 20 m): a field of 1 x 1 m blocks and short walls; fixed start
  and goal near opposite corners; no random boxes.
* ``test3`` (20 x 20 m): a staircase barrier with three ways through (a narrow
  channel on each side and a narrow door in the middle), pockets that open
  towards the start, a dead-end channel; the same start and goal as ``test2``.
* ``test4`` (10 x 10 m): ``test1``'s layout and boxes with 5 moving obstacles (discs and boxes;
  bouncing, patrolling and random-walking); the same starts, goals and boxes as ``test1`` seed
  for seed.
* ``crossing`` (12 x 8 m): an east-west corridor crossed by two north-south ones; movers bounce
  up and down the crossings, across the robot's way from the west end to the east end.
* ``train_movers`` (10 x 10 m): ``train`` with 4 movers, for training among moving obstacles.
* ``test4_reactive`` and ``crossing_reactive``: ``test4`` and ``crossing`` with movers that see the
  robot and keep 0.3 m from it (``movers.robot_gap``); otherwise the same, seed for seed until a
  mover first turns away from the robot.

Images follow map_server's conventions: 8-bit binary PGM (P5), 254 = free,
0 = occupied, ``negate: 0``, thresholds 0.65 / 0.196, origin at the lower-left
pixel.  Obstacles are axis-aligned rectangles in metres, on multiples of the
0.05 m resolution, so rasterising them is exact.
"""
from __future__ import annotations

import argparse
import os
import sys
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

RESOLUTION = 0.05
"""Map resolution, m/pixel."""
OUTER_WALL = 0.15
"""Thickness of the border walls, m (inside the map rectangle)."""
WALL = 0.1
"""Thickness of interior walls, m (centred on a 1 m grid line unless placed by ``rect``)."""
FREE_VALUE = 254
OCCUPIED_VALUE = 0

Rect = Tuple[float, float, float, float]  # xmin, ymin, xmax, ymax in m

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


# ---------------------------------------------------------------------- shapes
def rect(xmin: float, ymin: float, xmax: float, ymax: float) -> Rect:
    """An axis-aligned obstacle, m."""
    return (float(xmin), float(ymin), float(xmax), float(ymax))


def hwall(y: float, x0: float, x1: float, thickness: float = WALL) -> Rect:
    """A horizontal wall on the line ``y`` from ``x0`` to ``x1``, m."""
    return rect(x0, y - thickness / 2, x1, y + thickness / 2)


def vwall(x: float, y0: float, y1: float, thickness: float = WALL) -> Rect:
    """A vertical wall on the line ``x`` from ``y0`` to ``y1``, m."""
    return rect(x - thickness / 2, y0, x + thickness / 2, y1)


def block(x: float, y: float, sx: float = 1.0, sy: float = 1.0) -> Rect:
    """A solid block with its lower-left corner at (x, y), ``sx`` by ``sy`` m (default one 1 m cell)."""
    return rect(x, y, x + sx, y + sy)


def outer_walls(width: float, height: float, thickness: float = OUTER_WALL) -> List[Rect]:
    """The four border walls, inside the map rectangle."""
    return [
        rect(0, 0, width, thickness),
        rect(0, height - thickness, width, height),
        rect(0, 0, thickness, height),
        rect(width - thickness, 0, width, height),
    ]


# ---------------------------------------------------------------------- worlds
@dataclass
class WorldSpec:
    """One world: its size (m), its obstacles and the ``scenario:`` section of its YAML."""

    name: str
    description: str
    width: float
    height: float
    obstacles: List[Rect]
    scenario: Dict[str, Any] = field(default_factory=dict)
    min_gap: float = 1.0
    """Narrowest gap allowed between two obstacles that do not touch, m (design rule: :func:`narrow_gaps`)."""


def train_world() -> WorldSpec:
    obstacles = outer_walls(10, 10) + [
        # A wall across the middle with a 1.5 m doorway (x 3.5-5) and open ground past its right end.
        hwall(5, 0, 3.5),
        hwall(5, 5, 7),
        # A passage between two parallel walls, 1.4 m wide and 3 m long.
        hwall(2, 5, 8),
        hwall(3.5, 5, 8),
        # A wall spur from the top wall.
        vwall(8, 6, 10),
        # Single objects to go round.
        block(2, 2),
        block(2, 7),
        block(5, 7),
    ]
    scenario = {
        "spawn_region": [0.5, 0.5, 9.5, 9.5],
        "goal_region": [0.5, 0.5, 9.5, 9.5],
        "min_goal_distance": 2.0,
        # 30 s at 0.1 s per action: a 10 x 10 m crossing (<= ~14 m with detours) at >= 0.5 m/s fits.
        "max_steps": 300,
        "boxes": {"count": 5, "size_range": [0.3, 0.8], "region": [0.5, 0.5, 9.5, 9.5], "clearance": 0.5},
    }
    return WorldSpec(
        "train",
        "Training world, 10 x 10 m: open ground, single blocks, a doorway and a passage between walls; "
        "random start, goal and 5 boxes per episode.",
        10, 10, obstacles, scenario, min_gap=1.2,
    )


def test1_world() -> WorldSpec:
    obstacles = outer_walls(10, 10) + [
        # Wall spurs from the left, right and top walls.
        hwall(4, 0, 3),
        hwall(6, 7, 10),
        vwall(5, 7, 10),
        vwall(2, 0, 2),
        # A 2 x 2 m block in the middle and two single ones.
        block(4, 3, 2, 2),
        block(7, 2),
        block(2, 7),
    ]
    scenario = {
        "spawn_region": [0.5, 0.5, 9.5, 9.5],
        "goal_region": [0.5, 0.5, 9.5, 9.5],
        "min_goal_distance": 2.0,
        "max_steps": 300,
        "boxes": {"count": 5, "size_range": [0.3, 0.8], "region": [0.5, 0.5, 9.5, 9.5], "clearance": 0.5},
    }
    return WorldSpec(
        "test1",
        "Test world I, 10 x 10 m: a different layout of walls and blocks; random start, goal and 5 boxes.",
        10, 10, obstacles, scenario,
    )


# test2 and test3 share the start near the lower-left corner and the goal near the upper-right one.
LONG_START = [1.5, 1.5, 0.785]
LONG_GOAL = [18.5, 18.5]


def test2_world() -> WorldSpec:
    blocks = [
        # A staggered field of 1 x 1 m blocks (lower-left corners, m).
        (3, 3), (7, 2), (11, 3), (15, 2),
        (2, 7), (5, 5), (9, 6), (13, 5), (17, 6),
        (4, 10), (7, 9), (11, 10), (15, 9),
        (2, 12), (6, 13), (9, 12), (13, 13), (17, 12),
        (4, 16), (8, 16), (11, 15), (15, 16),
        (13, 17), (6, 17),
    ]
    obstacles = outer_walls(20, 20) + [block(x, y) for x, y in blocks] + [
        # Short walls on the grid.
        hwall(8, 12, 14),
        vwall(16, 14, 17),
        hwall(15, 0, 3),
        hwall(4, 9, 11),
        hwall(18, 10, 12),
        hwall(14, 5, 8),
        vwall(18, 14, 16),
        hwall(7, 0, 4),
    ]
    scenario = {
        "start": list(LONG_START),
        "goal": list(LONG_GOAL),
        # ~25-30 m of path: 1200 steps (120 s) leaves room for detours at well under 1 m/s.
        "max_steps": 1200,
        "boxes": {"count": 0},
    }
    return WorldSpec(
        "test2",
        "Test world II, 20 x 20 m: a field of 1 x 1 m blocks and short walls; fixed start near the "
        "lower-left corner, fixed goal near the upper-right one; no random boxes.",
        20, 20, obstacles, scenario,
    )


def test3_world() -> WorldSpec:
    obstacles = outer_walls(20, 20) + [
        # Staircase barrier from the left wall (y=14) to the bottom wall (x=14), separating the
        # start's side from the goal's.  Its inner corner at (10, 10) lies on the straight line
        # from start to goal: a corner trap.
        hwall(14, 0, 2.0),  # left of the left channel
        hwall(14, 3.0, 6.05),
        vwall(6, 10, 14),
        hwall(10, 5.95, 8),  # left of the middle door (x 8-9)
        hwall(10, 9, 10.05),
        vwall(10, 6, 10),
        hwall(6, 9.95, 14.05),
        vwall(14, 3.0, 6),  # above the right channel
        vwall(14, 0, 2.0),
        # Left route: a 1 m wide channel (x 2-3) from y=14 to y=17.
        rect(1.9, 14, 2.0, 17),
        rect(3.0, 14, 3.1, 17),
        # Right route: a 1 m wide channel (y 2-3) from x=14 to x=17.
        rect(14, 1.9, 17, 2.0),
        rect(14, 3.0, 17, 3.1),
        # Middle route: the 1 m door at x 8-9, then a 1 m channel up to y=12.
        rect(7.9, 10, 8.0, 12),
        rect(9.0, 10, 9.1, 12),
        # Pocket 1 on the start side: a U open at the bottom (y=5, x 4-7) that the straight
        # line to the goal enters; its right side stops the robot at (7, 7).
        vwall(4, 5, 8),
        hwall(8, 3.95, 7.05),
        vwall(7, 5, 8),
        # A dead-end channel through the barrier's lower arm: 1 m wide (y 7.5-8.5), closed at x=13.
        rect(10, 7.4, 13.05, 7.5),
        rect(10, 8.5, 13.05, 8.6),
        vwall(13, 7.4, 8.6),
        # Pocket 2 on the goal side: a U open at the bottom (y=13, x 12-15) on the straight line.
        vwall(12, 13, 16),
        hwall(16, 11.95, 15.05),
        vwall(15, 13, 16),
        # A few blocks on the goal side, and one on the start side.
        block(17, 9),
        block(9, 16),
        block(2, 9),
        # A pocket on the left route, open downwards, past the channel's exit.
        vwall(5, 17, 20),
        vwall(7, 17, 20),
    ]
    scenario = {
        "start": list(LONG_START),
        "goal": list(LONG_GOAL),
        # The shortest route is ~27 m, the others ~32 m; traps cost more: 1500 steps (150 s).
        "max_steps": 1500,
        "boxes": {"count": 0},
    }
    return WorldSpec(
        "test3",
        "Test world III, 20 x 20 m: a barrier with three ways through (1 m channels left and right, "
        "a 1 m door in the middle), pockets open towards the start and a dead-end channel; "
        "same start and goal as test2; no random boxes.",
        20, 20, obstacles, scenario,
    )


def test4_world() -> WorldSpec:
    spec = test1_world()
    spec.scenario["movers"] = {
        "count": 5, "shape": "mixed", "radius_range": [0.15, 0.3], "size_range": [0.3, 0.6],
        "speed_range": [0.2, 0.6], "motion": "mixed", "region": [0.5, 0.5, 9.5, 9.5],
    }
    return WorldSpec(
        "test4",
        "Test world IV, 10 x 10 m: test world I's layout, random start, goal and 5 boxes, and 5 moving "
        "obstacles (discs and boxes, 0.2-0.6 m/s; bouncing, patrolling or random-walking).",
        10, 10, spec.obstacles, spec.scenario,
    )


def crossing_world() -> WorldSpec:
    obstacles = outer_walls(12, 8) + [
        # Solid blocks leave a 2 m wide east-west corridor (y 3-5) and two 1.5 m wide north-south
        # crossings (x 3.5-5 and 7-8.5) from the bottom wall to the top wall.
        rect(0, 0, 3.5, 3), rect(5, 0, 7, 3), rect(8.5, 0, 12, 3),
        rect(0, 5, 3.5, 8), rect(5, 5, 7, 8), rect(8.5, 5, 12, 8),
    ]
    scenario = {
        "spawn_region": [0.6, 3.4, 1.6, 4.6],
        "goal_region": [10.4, 3.4, 11.4, 4.6],
        "min_goal_distance": 2.0,
        # ~10 m of corridor: 30 s leaves time to wait for the crossing traffic.
        "max_steps": 300,
        "boxes": {"count": 0},
        "movers": {
            "count": 5, "shape": "mixed", "radius_range": [0.15, 0.3], "size_range": [0.3, 0.5],
            "speed_range": [0.3, 0.7], "motion": "bounce", "region": [3.5, 0.15, 8.5, 7.85],
            # Up or down the crossings, within about 11 degrees of north or south.
            "heading_range": [1.37, 1.77],
        },
    }
    return WorldSpec(
        "crossing",
        "Crossing world, 12 x 8 m: a 2 m east-west corridor crossed by two 1.5 m north-south ones; 5 movers "
        "(0.3-0.7 m/s) bounce up and down the crossings; random start at the west end, goal at the east end.",
        12, 8, obstacles, scenario,
    )


def train_movers_world() -> WorldSpec:
    spec = train_world()
    spec.scenario["movers"] = {
        "count": 4, "shape": "mixed", "radius_range": [0.15, 0.3], "size_range": [0.3, 0.6],
        "speed_range": [0.1, 0.6], "motion": "mixed", "region": [0.5, 0.5, 9.5, 9.5],
    }
    return WorldSpec(
        "train_movers",
        "Training world with movers, 10 x 10 m: the training world, its random start, goal and 5 boxes, and "
        "4 moving obstacles (discs and boxes, 0.1-0.6 m/s; bouncing, patrolling or random-walking).",
        10, 10, spec.obstacles, spec.scenario, min_gap=spec.min_gap,
    )


REACTIVE_GAP = 0.3
"""Gap (m) that the movers of the ``_reactive`` worlds keep from the robot's footprint."""


def reactive(spec: WorldSpec) -> WorldSpec:
    """``spec`` with movers that see the robot and keep ``REACTIVE_GAP`` from it."""
    scenario = dict(spec.scenario, movers=dict(spec.scenario["movers"], robot_gap=REACTIVE_GAP))
    description = "%s Its movers see the robot and keep %.1f m from it." % (spec.description, REACTIVE_GAP)
    return WorldSpec(spec.name + "_reactive", description, spec.width, spec.height, spec.obstacles, scenario,
                     min_gap=spec.min_gap)


def test4_reactive_world() -> WorldSpec:
    return reactive(test4_world())


def crossing_reactive_world() -> WorldSpec:
    return reactive(crossing_world())


WORLDS = (train_world, test1_world, test2_world, test3_world, test4_world, crossing_world, train_movers_world,
          test4_reactive_world, crossing_reactive_world)


# ---------------------------------------------------------------------- design rule
def rect_distance(a: Rect, b: Rect) -> float:
    """Euclidean distance between two axis-aligned rectangles, m (0 when they touch or overlap)."""
    dx = max(a[0] - b[2], b[0] - a[2], 0.0)
    dy = max(a[1] - b[3], b[1] - a[3], 0.0)
    return float(np.hypot(dx, dy))


def _gap_box(a: Rect, b: Rect) -> Rect:
    """The rectangle spanning the gap between two rectangles (thin where they overlap or touch)."""
    def span(a0, a1, b0, b1):
        if a1 <= b0:
            return a1, b0
        if b1 <= a0:
            return b1, a0
        return max(a0, b0), min(a1, b1)

    (x0, x1), (y0, y1) = span(a[0], a[2], b[0], b[2]), span(a[1], a[3], b[1], b[3])
    return (x0, y0, x1, y1)


def narrow_gaps(spec: WorldSpec) -> List[Tuple[Rect, Rect, float]]:
    """Pairs of obstacles closer than ``spec.min_gap`` without touching: slits a robot could wedge in.

    A gap that a third obstacle closes (two walls meeting a common wall at a corner) is no slit.
    """
    eps = 1e-6
    found = []
    for i, a in enumerate(spec.obstacles):
        for j in range(i + 1, len(spec.obstacles)):
            b = spec.obstacles[j]
            gap = rect_distance(a, b)
            if not 1e-9 < gap < spec.min_gap - 1e-9:
                continue
            x0, y0, x1, y1 = _gap_box(a, b)
            closed = any(
                c[0] < x1 + eps and c[2] > x0 - eps and c[1] < y1 + eps and c[3] > y0 - eps
                and rect_distance(c, a) == 0.0 and rect_distance(c, b) == 0.0
                for k, c in enumerate(spec.obstacles) if k not in (i, j)
            )
            if not closed:
                found.append((a, b, gap))
    return found


# ---------------------------------------------------------------------- output
def rasterise(spec: WorldSpec) -> np.ndarray:
    """The map image, rows top-down (row 0 = highest y), 254 free and 0 occupied."""
    width_px = int(round(spec.width / RESOLUTION))
    height_px = int(round(spec.height / RESOLUTION))
    image = np.full((height_px, width_px), FREE_VALUE, dtype=np.uint8)
    for xmin, ymin, xmax, ymax in spec.obstacles:
        for value in (xmin, ymin, xmax, ymax):
            if abs(value / RESOLUTION - round(value / RESOLUTION)) > 1e-6:
                raise ValueError("%s: obstacle %r is not on the %.2f m raster"
                                 % (spec.name, (xmin, ymin, xmax, ymax), RESOLUTION))
        c0, c1 = int(round(xmin / RESOLUTION)), int(round(xmax / RESOLUTION))
        # Image rows count down from the top edge (y = height).
        r0, r1 = int(round((spec.height - ymax) / RESOLUTION)), int(round((spec.height - ymin) / RESOLUTION))
        image[max(r0, 0): max(r1, 0), max(c0, 0): max(c1, 0)] = OCCUPIED_VALUE
    return image


def pgm_bytes(image: np.ndarray) -> bytes:
    """An 8-bit binary PGM (P5) of ``image`` (rows top-down)."""
    height, width = image.shape
    return b"P5\n%d %d\n255\n" % (width, height) + np.ascontiguousarray(image, dtype=np.uint8).tobytes()


def _yaml_scalar(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_yaml_scalar(v) for v in value) + "]"
    if isinstance(value, str):
        return '"%s"' % value.replace("\\", "\\\\").replace('"', '\\"')
    return str(value)


def _yaml_mapping(mapping: Dict[str, Any], indent: int) -> List[str]:
    lines = []
    for key, value in mapping.items():
        if isinstance(value, dict):
            lines.append("%s%s:" % (" " * indent, key))
            lines.extend(_yaml_mapping(value, indent + 2))
        else:
            lines.append("%s%s: %s" % (" " * indent, key, _yaml_scalar(value)))
    return lines


def yaml_text(spec: WorldSpec) -> str:
    """The world YAML: map_server's keys, then ``name``, ``description`` and ``scenario``."""
    lines = [
        "# Generated by tools/make_worlds.py; edit that script, not this file.",
        "# map_server keys (map_server and rviz load this file unchanged):",
        "image: %s.pgm" % spec.name,
        "resolution: %s" % _yaml_scalar(RESOLUTION),
        "origin: [0.0, 0.0, 0.0]",
        "negate: 0",
        "occupied_thresh: 0.65",
        "free_thresh: 0.196",
        "",
        "name: %s" % spec.name,
        "description: %s" % _yaml_scalar(spec.description),
        "",
        "# Episode set-up (drl_nav.sim.scenario.Scenario); regions are [xmin, ymin, xmax, ymax] in m.",
        "scenario:",
    ]
    lines.extend(_yaml_mapping(spec.scenario, 2))
    return "\n".join(lines) + "\n"


def world_files(spec: WorldSpec) -> Dict[str, bytes]:
    """File name -> content for one world."""
    return {
        spec.name + ".pgm": pgm_bytes(rasterise(spec)),
        spec.name + ".yaml": yaml_text(spec).encode("utf-8"),
    }


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out-dir", default=os.path.join(REPO_ROOT, "worlds"),
                        help="where to write (default: worlds/)")
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if any file differs")
    args = parser.parse_args(argv)
    stale = []
    for make in WORLDS:
        spec = make()
        gaps = narrow_gaps(spec)
        if gaps:
            for a, b, gap in gaps:
                print("%s: gap of %.2f m between %r and %r (< %.2f m)" % (spec.name, gap, a, b, spec.min_gap),
                      file=sys.stderr)
            return 2
        for name, content in world_files(spec).items():
            path = os.path.join(args.out_dir, name)
            current = None
            if os.path.isfile(path):
                with open(path, "rb") as handle:
                    current = handle.read()
            if current == content:
                continue
            if args.check:
                stale.append(path)
                continue
            os.makedirs(args.out_dir, exist_ok=True)
            with open(path, "wb") as handle:
                handle.write(content)
            print("wrote %s" % path)
    if stale:
        print("out of date (run tools/make_worlds.py): %s" % ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
