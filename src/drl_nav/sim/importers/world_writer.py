"""Write an imported grid as a drl_nav world: map_server YAML + trinary PGM + a ``scenario:`` section.

The PGM uses map_saver's values (254 free, 0 occupied, 205 unknown) with its thresholds, so
map_server, rviz and :meth:`drl_nav.sim.World.load` read the same cells.  The scenario is checked
before anything is written: a fixed start and goal must be clear and connected for the robot's
footprint, and a random one must give resets (the simulator's own clearance and reachability test).
"""
from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass
from typing import Any, Dict, Optional, Sequence, Tuple

import cv2
import numpy as np

from ..config import SimConfig
from ..geometry import coarsen_any, inflate
from ..occupancy import FREE, OCCUPIED, OccupancyGrid
from ..scenario import Region, Scenario
from ..shortest_path import distance_field
from ..simulator import ResetError, Simulator
from ..world import World
from .sdf import WorldImportError

PGM_FREE, PGM_OCCUPIED, PGM_UNKNOWN = 254, 0, 205
"""map_saver's pixel values."""
OCCUPIED_THRESH, FREE_THRESH = 0.65, 0.196
"""map_saver's thresholds, written into every imported YAML."""


@dataclass(frozen=True)
class ScenarioSpec:
    """How the scenario of an imported world is made."""

    start: Optional[Tuple[float, float, float]] = None
    """Fixed start pose (x, y, yaw), m, m, rad; ``None``: a random start in the free space each episode."""
    goal: Optional[Tuple[float, float]] = None
    """Fixed goal (x, y), m; ``None``: a random goal in the free space each episode."""
    max_steps: Optional[int] = None
    """Step limit; ``None``: ``steps_per_extent`` times the control steps at v_max of the free space's
    width + height (random start or goal), or of the footprint's shortest route from the fixed start to
    the fixed goal plus a half turn at omega_max."""
    steps_per_extent: float = 2.0
    """Factor of the default step limit (2: twice the tour, room for detours)."""
    min_goal_distance: float = 1.5
    """Smallest start-goal distance of random episodes, m."""
    check_resets: int = 5
    """Resets (seeds 0...) tried on a random scenario before writing it."""


def largest_free_region(grid: OccupancyGrid, robot_radius: float) -> Tuple[Region, float]:
    """(bounding box [xmin, ymin, xmax, ymax] in m, area in m^2) of the largest 8-connected area where
    the footprint's centre may stand; raises :class:`WorldImportError` when there is none."""
    free = ~inflate(grid.blocked, robot_radius / grid.resolution)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(free.astype(np.uint8), connectivity=8)
    if count <= 1:
        raise ValueError("no free space for a robot of radius %.2f m" % robot_radius)
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    left, top, width, height, area = (int(v) for v in stats[best][:5])
    x0, y0 = grid.cell_center(top, left)
    x1, y1 = grid.cell_center(top + height - 1, left + width - 1)
    half = grid.resolution / 2.0
    region = (round(x0 - half, 6), round(y0 - half, 6), round(x1 + half, 6), round(y1 + half, 6))
    return region, area * grid.resolution ** 2


ROUTE_GRID_SIDE = 400
"""Largest side (cells) of the grid :func:`route_length` measures on; a bigger map is coarsened to it."""


def route_length(grid: OccupancyGrid, start: Sequence[float], goal: Sequence[float], robot_radius: float) -> float:
    """Length of the footprint's shortest route from ``start`` to ``goal``, m (for a step limit): measured by
    :func:`drl_nav.sim.shortest_path.distance_field` on the map inflated by ``robot_radius`` and coarsened to
    at most ``ROUTE_GRID_SIDE`` cells a side (a coarse cell is free when any of its cells is, so a passage
    stays open).  The straight line when there is no route (the scenario check reports that)."""
    straight = math.hypot(goal[0] - start[0], goal[1] - start[1])
    free = ~inflate(grid.blocked, robot_radius / grid.resolution)
    factor = max(1, int(math.ceil(max(free.shape) / ROUTE_GRID_SIDE)))
    coarse = coarsen_any(free, factor, keep_edges=True)
    cell = grid.resolution * factor

    def cell_of(point: Sequence[float]) -> Tuple[int, int]:
        row, col = grid.world_to_cell(point[0], point[1])
        return row // factor, col // factor

    (r0, c0), (r1, c1) = cell_of(start), cell_of(goal)
    if not (0 <= r0 < coarse.shape[0] and 0 <= c0 < coarse.shape[1] and 0 <= r1 < coarse.shape[0]
            and 0 <= c1 < coarse.shape[1] and coarse[r0, c0] and coarse[r1, c1]):
        return straight
    length = float(distance_field(coarse, (r1, c1), cell)[r0, c0])
    return max(length, straight) if math.isfinite(length) else straight


def make_scenario(grid: OccupancyGrid, spec: ScenarioSpec, sim_config: SimConfig, source: str,
                  check: bool = True) -> Scenario:
    """The scenario of an imported grid, checked unless ``check`` is False (see the module docstring)."""
    region: Optional[Region] = None
    if spec.start is None or spec.goal is None:
        try:
            region, _ = largest_free_region(grid, sim_config.robot.radius)
        except ValueError as exc:
            raise WorldImportError("%s: %s" % (source, exc)) from exc
    if spec.max_steps is not None:
        max_steps = int(spec.max_steps)
    else:
        robot, period = sim_config.robot, sim_config.control_period
        if region is None:  # the route, and a half turn in case the goal lies behind the start's heading
            route = route_length(grid, spec.start, spec.goal, robot.radius)
            steps = route / (robot.v_max * period) + math.pi / (robot.omega_max * period)
        else:
            steps = ((region[2] - region[0]) + (region[3] - region[1])) / (robot.v_max * period)
        max_steps = max(int(math.ceil(spec.steps_per_extent * steps)), 1)
    try:
        scenario = Scenario(
            start=None if spec.start is None else tuple(float(v) for v in spec.start),
            goal=None if spec.goal is None else tuple(float(v) for v in spec.goal),
            spawn_region=region if spec.start is None else None, goal_region=region if spec.goal is None else None,
            min_goal_distance=spec.min_goal_distance, max_steps=max_steps)
    except ValueError as exc:
        raise WorldImportError("%s: %s" % (source, exc)) from exc
    if check:
        check_scenario(grid, scenario, sim_config, source, spec.check_resets)
    return scenario


def check_scenario(grid: OccupancyGrid, scenario: Scenario, sim_config: SimConfig, source: str,
                   resets: int = 5) -> None:
    """Reset the simulator on ``grid`` with ``scenario`` (once when start and goal are fixed, else ``resets``
    times); :class:`WorldImportError` when a start or goal is blocked or the goal is out of reach."""
    world = World(name=os.path.splitext(os.path.basename(source))[0], path=source, grid=grid, scenario=scenario,
                  map_yaml={})
    fixed = scenario.start is not None and scenario.goal is not None
    config = dataclasses.replace(sim_config, max_reset_tries=1) if fixed else sim_config
    try:
        simulator = Simulator(world, config)
        for seed in range(1 if fixed else max(resets, 1)):
            simulator.reset(seed)
    except ResetError as exc:
        radius = sim_config.robot.radius
        if fixed:
            raise WorldImportError(
                "%s: start %s and goal %s: one of them is inside or too close to an obstacle, or the goal "
                "cannot be reached, for a robot of radius %.2f m (%s)" % (
                    source, list(scenario.start), list(scenario.goal), radius, exc)) from exc
        raise WorldImportError("%s: no random start and goal with a free path between them for a robot of "
                               "radius %.2f m (%s)" % (source, radius, exc)) from exc


def grid_to_pgm_pixels(grid: OccupancyGrid) -> np.ndarray:
    """8-bit image rows top-down: 254 free, 0 occupied, 205 anything else (unknown, scale values)."""
    pixels = np.full(grid.values.shape, PGM_UNKNOWN, dtype=np.uint8)
    pixels[grid.values == FREE] = PGM_FREE
    pixels[grid.values == OCCUPIED] = PGM_OCCUPIED
    return pixels[::-1].copy()


def _flow_list(values: Sequence[float]) -> str:
    return "[%s]" % ", ".join(repr(round(float(v), 6)) for v in values)


def scenario_lines(scenario: Scenario) -> list:
    """The ``scenario:`` section as YAML lines (only keys that differ from the defaults, plus max_steps)."""
    lines = ["scenario:"]
    for key in ("start", "goal", "spawn_region", "goal_region"):
        value = getattr(scenario, key)
        if value is not None:
            lines.append("  %s: %s" % (key, _flow_list(value)))
    if scenario.start is None or scenario.goal is None:
        lines.append("  min_goal_distance: %g" % scenario.min_goal_distance)
    lines.append("  max_steps: %d" % scenario.max_steps)
    lines += ["  boxes:", "    count: 0"]
    return lines


def write_world(out_dir: str, name: str, grid: OccupancyGrid, scenario: Scenario, description: str,
                header: Sequence[str] = ()) -> Tuple[str, str]:
    """Write ``out_dir/name.yaml`` and ``out_dir/name.pgm``; returns both paths."""
    os.makedirs(out_dir, exist_ok=True)
    yaml_path = os.path.join(out_dir, name + ".yaml")
    image_path = os.path.join(out_dir, name + ".pgm")
    tmp_image = image_path + ".tmp.pgm"
    if not cv2.imwrite(tmp_image, grid_to_pgm_pixels(grid)):
        raise WorldImportError("%s: cannot write the image" % image_path)
    os.replace(tmp_image, image_path)
    origin = (grid.origin[0], grid.origin[1], 0.0)
    lines = ["# %s" % line for line in header] + [
        "image: %s" % os.path.basename(image_path),
        "resolution: %g" % grid.resolution,
        "origin: %s" % _flow_list(origin),
        "negate: 0",
        "occupied_thresh: %g" % OCCUPIED_THRESH,
        "free_thresh: %g" % FREE_THRESH,
        "",
        "name: %s" % name,
        "description: %s" % _quote(description),
        "",
    ] + scenario_lines(scenario)
    tmp_yaml = yaml_path + ".tmp"
    with open(tmp_yaml, "w") as handle:
        handle.write("\n".join(lines) + "\n")
    os.replace(tmp_yaml, yaml_path)
    return yaml_path, image_path


def _quote(text: str) -> str:
    return '"%s"' % text.replace("\\", "\\\\").replace('"', '\\"')


def scenario_dict(scenario: Scenario) -> Dict[str, Any]:
    """The scenario as plain data (for summaries)."""
    return {k: getattr(scenario, k) for k in ("start", "goal", "spawn_region", "goal_region", "max_steps")}
