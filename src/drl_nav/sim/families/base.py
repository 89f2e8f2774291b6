"""What every world family shares: its typed ranges, a drawing surface in metres, the world it becomes.

A family draws one world from a seeded ``numpy.random.Generator``: a boolean grid of blocked cells
(row 0 = lowest y, as in :class:`drl_nav.sim.OccupancyGrid`) and a :class:`drl_nav.sim.Scenario` (random
start and goal over the whole map, a minimum start-goal distance that grows with the map, a step limit).
The result is a normal :class:`drl_nav.sim.World`, in memory, that :func:`write_world` turns into a
map_server world (YAML + PGM) which :meth:`drl_nav.sim.World.load` reads back unchanged.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, NamedTuple, Optional, Tuple

import cv2
import numpy as np

from ...config import ConfigError, config_to_dict
from ..geometry import inflate
from ..mover_config import MoversConfig
from ..occupancy import FREE, OCCUPIED, OccupancyGrid
from ..scenario import BoxesConfig, Scenario
from ..world import World

Range = Tuple[float, float]

FREE_PIXEL = 254
"""PGM value of a free cell (map_server reads it as p = 0.004 < free_thresh)."""
OCCUPIED_PIXEL = 0
"""PGM value of an occupied cell (p = 1 > occupied_thresh)."""
SIZE_LIMITS = (8.0, 20.0)
"""Smallest and largest side of a generated map, m: every ``size`` and ``size_range`` must lie inside."""


class FamilyConfigError(ConfigError):
    """A family's parameters cannot give a valid world (a range upside down, a door narrower than the robot)."""


def check_range(family: str, name: str, value: Range, low: float = 0.0, high: float = SIZE_LIMITS[1]) -> None:
    """Raise :class:`FamilyConfigError` unless ``value`` is ``[min, max]`` with ``low <= min <= max <= high``
    (NaN fails); ``high`` defaults to the largest map side, the bound of any length in a map."""
    if len(value) != 2 or not low <= value[0] <= value[1] <= high:
        raise FamilyConfigError("%s.%s must be [min, max] with %g <= min <= max <= %g, got %s"
                                % (family, name, low, high, list(value)))


def check_probability(family: str, name: str, value: float) -> None:
    """Raise :class:`FamilyConfigError` unless ``value`` lies in [0, 1] (NaN fails)."""
    if not 0.0 <= value <= 1.0:
        raise FamilyConfigError("%s.%s must be in [0, 1], got %s" % (family, name, value))


def check_passable(family: str, name: str, width: float, robot_radius: float, resolution: float) -> None:
    """Raise :class:`FamilyConfigError` when an opening ``width`` m wide cannot pass the robot's footprint."""
    need = passable_width(robot_radius, resolution)
    if width < need:
        raise FamilyConfigError(
            "%s.%s: %.2f m is narrower than the robot can pass (footprint %.2f m across plus a %.2f m margin "
            "each side: at least %.2f m); raise the lower end to >= %.2f m"
            % (family, name, width, 2 * robot_radius, resolution, need, need))


def check_size(family: str, size: Tuple[float, float]) -> None:
    """Raise :class:`FamilyConfigError` unless both sides of ``size`` (width, height, m) lie in SIZE_LIMITS."""
    low, high = SIZE_LIMITS
    if len(size) != 2 or not all(low <= float(side) <= high for side in size):  # NaN fails the comparison
        raise FamilyConfigError("%s: size %s m is outside %g-%g m (both sides)" % (family, list(size), low, high))


def passable_width(robot_radius: float, resolution: float) -> float:
    """Narrowest opening the footprint passes on the grid: its diameter plus one cell each side, m."""
    return 2.0 * robot_radius + 2.0 * resolution


@dataclass(frozen=True)
class FamilyConfig:
    """Parameters every family has; each family's config adds its own ranges (one world draws one value)."""

    size_range: Range = (8.0, 20.0)
    """Range of the map's width and, drawn apart, of its height, m (a family may round it down to its grid)."""
    resolution: float = 0.05
    """Map resolution, m/cell."""
    wall_thickness: float = 0.15
    """Thickness of walls, m (the map's border walls included)."""
    goal_distance_fraction: float = 0.35
    """Smallest straight-line start-goal distance as a fraction of the map's shorter side, m/m."""
    min_goal_distance: float = 2.0
    """Floor of that smallest start-goal distance, m."""
    steps_per_m: float = 20.0
    """Episode step limit per m of the map's half perimeter (width + height); 20 gives 400 steps at 10 x 10 m."""
    min_reachable_share: float = 0.6
    """Share of the free cells (inflated by the robot) that the largest connected region must hold, else the
    world is drawn again: starts and goals then rarely land in closed pockets."""
    min_free_share: float = 0.1
    """Share of the map where the footprint's centre may stand (in the largest region) below which the world is
    drawn again: random starts and goals must find free ground in a few tries."""
    movers: MoversConfig = field(default_factory=MoversConfig)
    """Moving obstacles of every episode (the scenario's ``movers:`` section, :mod:`drl_nav.sim.movers`); none by
    default."""

    def validate(self, family: str, robot_radius: float) -> None:
        """Raise :class:`FamilyConfigError` for parameters no world can satisfy (subclasses add theirs)."""
        low, high = SIZE_LIMITS
        if len(self.size_range) != 2 or not low <= self.size_range[0] <= self.size_range[1] <= high:
            raise FamilyConfigError("%s.size_range must lie in [%g, %g] m as [min, max] with min <= max, got %s"
                                    % (family, low, high, list(self.size_range)))
        if not 0.0 < self.resolution <= 0.2:
            raise FamilyConfigError("%s.resolution must be in (0, 0.2] m, got %g" % (family, self.resolution))
        if not 0.0 < self.wall_thickness <= 1.0:
            raise FamilyConfigError("%s.wall_thickness must be in (0, 1] m" % family)
        for name in ("min_reachable_share", "min_free_share", "goal_distance_fraction"):
            check_probability(family, name, getattr(self, name))
        if not 0.0 <= self.min_goal_distance <= high:
            raise FamilyConfigError("%s.min_goal_distance must be in [0, %g] m, got %s"
                                    % (family, high, self.min_goal_distance))
        if not 0.0 < self.steps_per_m < math.inf:
            raise FamilyConfigError("%s.steps_per_m must be positive and finite, got %s" % (family, self.steps_per_m))


def draw(rng: np.random.Generator, value: Range) -> float:
    """One value from a ``[min, max]`` range (uniform)."""
    return float(rng.uniform(value[0], value[1])) if value[1] > value[0] else float(value[0])


def draw_int(rng: np.random.Generator, value: Range) -> int:
    """One integer from ``[min, max]``, both included."""
    return int(rng.integers(int(round(value[0])), int(round(value[1])) + 1))


class Sketch:
    """A map being drawn, in metres: ``blocked[row, col]``, row 0 at the lowest y, origin at (0, 0)."""

    def __init__(self, width: float, height: float, resolution: float, solid: bool = False) -> None:
        self.resolution = resolution
        self.cols = int(round(width / resolution))
        self.rows = int(round(height / resolution))
        self.blocked = np.full((self.rows, self.cols), bool(solid))

    @property
    def width(self) -> float:
        return self.cols * self.resolution

    @property
    def height(self) -> float:
        return self.rows * self.resolution

    def _cells(self, xmin: float, ymin: float, xmax: float, ymax: float) -> Tuple[slice, slice]:
        res = self.resolution
        c0, c1 = max(int(round(xmin / res)), 0), min(int(round(xmax / res)), self.cols)
        r0, r1 = max(int(round(ymin / res)), 0), min(int(round(ymax / res)), self.rows)
        return slice(r0, max(r0, r1)), slice(c0, max(c0, c1))

    def solid(self, xmin: float, ymin: float, xmax: float, ymax: float) -> None:
        """Block the rectangle (m, snapped to the cell borders)."""
        rows, cols = self._cells(xmin, ymin, xmax, ymax)
        self.blocked[rows, cols] = True

    def carve(self, xmin: float, ymin: float, xmax: float, ymax: float) -> None:
        """Free the rectangle (m, snapped to the cell borders)."""
        rows, cols = self._cells(xmin, ymin, xmax, ymax)
        self.blocked[rows, cols] = False

    def disc(self, cx: float, cy: float, radius: float) -> None:
        """Block every cell whose centre lies within ``radius`` m of (cx, cy)."""
        res = self.resolution
        rows, cols = self._cells(cx - radius - res, cy - radius - res, cx + radius + res, cy + radius + res)
        yy, xx = np.mgrid[rows, cols]
        inside = (((xx + 0.5) * res - cx) ** 2 + ((yy + 0.5) * res - cy) ** 2) <= radius * radius
        self.blocked[rows, cols] |= inside

    def border(self, thickness: float) -> None:
        """The four outer walls, inside the map rectangle."""
        w, h = self.width, self.height
        self.solid(0.0, 0.0, w, thickness)
        self.solid(0.0, h - thickness, w, h)
        self.solid(0.0, 0.0, thickness, h)
        self.solid(w - thickness, 0.0, w, h)

    def transposed(self) -> Sketch:
        """The same drawing with x and y swapped (a family draws along x and turns tall maps)."""
        out = Sketch(self.height, self.width, self.resolution)
        out.blocked = np.ascontiguousarray(self.blocked.T)
        return out


class FreeSpace(NamedTuple):
    """The largest region where the footprint's centre may stand (8-connected, on the inflated map)."""

    reachable_share: float
    """Its share of all such cells."""
    map_share: float
    """Its share of the whole map."""
    extent: float
    """Diagonal of its bounding box, m."""


def largest_free_region(blocked: np.ndarray, resolution: float, robot_radius: float) -> FreeSpace:
    """Figures of the largest region the robot can drive in (see :class:`FreeSpace`)."""
    free = ~inflate(blocked, robot_radius / resolution)
    total = int(free.sum())
    if total == 0:
        return FreeSpace(0.0, 0.0, 0.0)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(free.astype(np.uint8), connectivity=8)
    if count <= 1:
        return FreeSpace(0.0, 0.0, 0.0)
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    area = int(stats[best, cv2.CC_STAT_AREA])
    extent = float(np.hypot(stats[best, cv2.CC_STAT_WIDTH], stats[best, cv2.CC_STAT_HEIGHT])) * resolution
    return FreeSpace(area / total, area / free.size, extent)


def reachable_share(blocked: np.ndarray, resolution: float, robot_radius: float) -> float:
    """Share of the cells where the footprint's centre may stand that the largest 8-connected region holds."""
    return largest_free_region(blocked, resolution, robot_radius).reachable_share


@dataclass
class GeneratedWorld:
    """One drawn world: the :class:`World` itself and how it was drawn."""

    family: str
    seed: int
    world: World
    params: Dict[str, Any] = field(default_factory=dict)
    """The values this world drew (sizes in m, counts), for its description and for tests."""
    description: str = ""
    """One line on what the world holds (its YAML's ``description``)."""
    config: Any = None
    """The family config it was drawn from."""
    size: Optional[Tuple[float, float]] = None
    """The (width, height) asked for, m; ``None``: drawn from the config's ``size_range``."""

    @property
    def name(self) -> str:
        return self.world.name

    def write(self, out_dir: str, name: str = None) -> str:
        """Write ``<name>.yaml`` + ``<name>.pgm`` into ``out_dir``; returns the YAML's path."""
        return write_world(self, out_dir, name)


def world_name(family: str, seed: int) -> str:
    """The name of the world ``family`` draws from ``seed`` (also its file name)."""
    return "%s_%d" % (family, seed)


def make_scenario(config: FamilyConfig, width: float, height: float, boxes: BoxesConfig = None) -> Scenario:
    """Random start and goal over the whole map, the family's goal distance, step limit and movers."""
    min_goal = max(config.min_goal_distance, config.goal_distance_fraction * min(width, height))
    return Scenario(min_goal_distance=round(min_goal, 2),
                    max_steps=int(math.ceil(config.steps_per_m * (width + height))),
                    boxes=boxes or BoxesConfig(), movers=config.movers)


class Drawing(NamedTuple):
    """What a family's draw function returns; the registry turns it into a :class:`GeneratedWorld`."""

    sketch: Sketch
    scenario: Scenario
    params: Dict[str, Any]
    description: str


def finish_world(family: str, seed: int, sketch: Sketch, scenario: Scenario) -> World:
    """The :class:`World` of a finished sketch (in memory; ``path`` names how it was drawn)."""
    values = np.where(sketch.blocked, OCCUPIED, FREE).astype(np.int8)
    grid = OccupancyGrid(values, sketch.resolution, (0.0, 0.0, 0.0))
    name = world_name(family, seed)
    map_yaml = {"image": name + ".pgm", "resolution": sketch.resolution, "origin": [0.0, 0.0, 0.0], "negate": 0,
                "occupied_thresh": 0.65, "free_thresh": 0.196}
    return World(name=name, path="<generated %s seed %d>" % (family, seed), grid=grid, scenario=scenario,
                 map_yaml=map_yaml)


def scenario_to_yaml(scenario: Scenario) -> Dict[str, Any]:
    """The ``scenario:`` section of a world YAML: the keys that differ from :class:`Scenario`'s defaults (and,
    inside a section, the keys that are not ``None``)."""
    def prune(value: Any) -> Any:
        if isinstance(value, dict):
            return {k: prune(v) for k, v in value.items() if v is not None}
        return value

    defaults = config_to_dict(Scenario())
    return {key: prune(value) for key, value in config_to_dict(scenario).items()
            if value != defaults.get(key) or key == "max_steps"}


def write_world(generated: GeneratedWorld, out_dir: str, name: str = None) -> str:
    """Write a generated world as a map_server world: ``<name>.pgm`` (P5) and ``<name>.yaml``; returns the YAML."""
    import yaml

    world = generated.world
    name = name or world.name
    os.makedirs(out_dir, exist_ok=True)
    image = np.where(world.grid.blocked, OCCUPIED_PIXEL, FREE_PIXEL).astype(np.uint8)[::-1]  # row 0 on top
    pgm = os.path.join(out_dir, name + ".pgm")
    if not cv2.imwrite(pgm, image):
        raise OSError("cannot write image '%s'" % pgm)
    data: Dict[str, Any] = dict(world.map_yaml, image=name + ".pgm")
    data["name"] = name
    data["description"] = generated.description or "%s world, seed %d" % (generated.family, generated.seed)
    data["scenario"] = scenario_to_yaml(world.scenario)
    header = ["# Generated by `%s`." % _command(generated),
              "# map_server keys first; `scenario:` is drl_nav's (map_server and rviz ignore it).",
              "# Drawn values: %s" % _flow(generated.params)]
    changed = _non_default(generated.config)
    if changed:
        header.insert(1, "# Family parameters (RECIPE's worlds.families.%s): %s" % (generated.family, _flow(changed)))
    path = os.path.join(out_dir, name + ".yaml")
    with open(path, "w") as handle:
        handle.write("\n".join(header) + "\n")
        yaml.safe_dump(data, handle, sort_keys=False, default_flow_style=None)
    return path


def _command(generated: GeneratedWorld) -> str:
    """The ``worlds generate`` command line that draws this world again."""
    words = ["python -m drl_nav worlds generate --family %s --seed %d" % (generated.family, generated.seed)]
    if generated.size is not None:
        words.append("--size %s %s" % tuple(_exact(side) for side in generated.size))
    if _non_default(generated.config):
        words.append("--config RECIPE")
    return " ".join(words)


def _exact(value: float) -> str:
    """``value`` in as few digits as give it back exactly (10.0 -> '10')."""
    short = "%g" % value
    return short if float(short) == value else repr(float(value))


def _non_default(config: Any) -> Dict[str, Any]:
    """The fields of a family config that differ from its defaults (``{}`` for none or no config)."""
    if config is None:
        return {}
    defaults = config_to_dict(type(config)())
    changed = {}
    for key, value in config_to_dict(config).items():
        default = defaults.get(key)
        if isinstance(value, dict) and isinstance(default, dict):  # a section (movers): its changed keys only
            value = {k: v for k, v in value.items() if v != default.get(k)}
            if value:
                changed[key] = value
        elif value != default:
            changed[key] = value
    return changed


def _flow(params: Dict[str, Any]) -> str:
    parts: List[str] = []
    for key, value in params.items():
        if isinstance(value, float):
            value = round(value, 3)
        elif isinstance(value, (list, tuple)):
            value = [round(v, 3) if isinstance(v, float) else v for v in value]
        parts.append("%s=%s" % (key, value))
    return ", ".join(parts)
