"""The shipped worlds, as rectangles in metres: what ``tools/make_worlds.py`` writes into ``worlds/``.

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
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Tuple

OUTER_WALL = 0.15
"""Thickness of the border walls, m (inside the map rectangle)."""
WALL = 0.1
"""Thickness of interior walls, m (centred on a 1 m grid line unless placed by ``rect``)."""

Rect = Tuple[float, float, float, float]  # xmin, ymin, xmax, ymax in m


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


def random_10x10_scenario() -> Dict[str, Any]:
    """The ``scenario:`` of the paper's 10 x 10 m worlds: random start and goal anywhere, 2 m apart at least,
    5 random boxes."""
    return {
        "spawn_region": [0.5, 0.5, 9.5, 9.5],
        "goal_region": [0.5, 0.5, 9.5, 9.5],
        "min_goal_distance": 2.0,
        # 30 s at 0.1 s per action: a 10 x 10 m crossing (<= ~14 m with detours) at >= 0.5 m/s fits.
        "max_steps": 300,
        "boxes": {"count": 5, "size_range": [0.3, 0.8], "region": [0.5, 0.5, 9.5, 9.5], "clearance": 0.5},
    }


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
    scenario = random_10x10_scenario()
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
    scenario = random_10x10_scenario()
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


def with_movers(base: WorldSpec, name: str, description: str, count: int, speed_range: List[float]) -> WorldSpec:
    """``base`` (layout, starts, goals, boxes) with ``count`` mixed movers anywhere inside its 10 x 10 m."""
    scenario = dict(base.scenario)
    scenario["movers"] = {
        "count": count, "shape": "mixed", "radius_range": [0.15, 0.3], "size_range": [0.3, 0.6],
        "speed_range": speed_range, "motion": "mixed", "region": [0.5, 0.5, 9.5, 9.5],
    }
    return WorldSpec(name, description, base.width, base.height, base.obstacles, scenario, min_gap=base.min_gap)


def test4_world() -> WorldSpec:
    return with_movers(
        test1_world(), "test4",
        "Test world IV, 10 x 10 m: test world I's layout, random start, goal and 5 boxes, and 5 moving "
        "obstacles (discs and boxes, 0.2-0.6 m/s; bouncing, patrolling or random-walking).",
        5, [0.2, 0.6])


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
    return with_movers(
        train_world(), "train_movers",
        "Training world with movers, 10 x 10 m: the training world, its random start, goal and 5 boxes, and "
        "4 moving obstacles (discs and boxes, 0.1-0.6 m/s; bouncing, patrolling or random-walking).",
        4, [0.1, 0.6])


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
