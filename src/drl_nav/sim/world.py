"""A world: a map_server map plus the scenario keys that set up its episodes."""
from __future__ import annotations

import difflib
import os
from dataclasses import dataclass
from typing import Any, Dict, List

from ..config import ConfigError, build_config, suggest_key
from ..package_files import shipped_dir
from .occupancy import MAP_KEYS, OccupancyGrid, WorldFileError, load_map, read_yaml
from .scenario import Scenario

WORLD_KEYS = MAP_KEYS + ("scenario", "name", "description")


def worlds_dir() -> str:
    """The directory of the worlds shipped with drl_nav (``$DRL_NAV_WORLDS`` overrides it)."""
    env = os.environ.get("DRL_NAV_WORLDS")
    if env:
        return env
    return shipped_dir("worlds")  # pip install, source tree / catkin devel space, or catkin install space


def available_worlds() -> List[str]:
    """Names of the shipped worlds (YAML files in :func:`worlds_dir`)."""
    folder = worlds_dir()
    if not os.path.isdir(folder):
        return []
    return sorted(name[:-5] for name in os.listdir(folder) if name.endswith(".yaml"))


def resolve_world_path(name_or_path: str) -> str:
    """A shipped world's name (``train``, ``test1``...) or a path to any world YAML, as a path."""
    if os.path.sep in name_or_path or name_or_path.endswith((".yaml", ".yml")):
        return os.path.abspath(name_or_path)
    path = os.path.join(worlds_dir(), name_or_path + ".yaml")
    if not os.path.isfile(path):
        from .families.registry import family_names  # imported here: the families import this module

        names, families = available_worlds(), list(family_names())
        if name_or_path in families:
            raise WorldFileError(
                "'%s' is a world family, not a world: write one with `python -m drl_nav worlds generate --family %s "
                "--seed S --out DIR` and pass its YAML (training over the family: a recipe's worlds section, "
                "docs/generalist.md); shipped worlds: %s" % (name_or_path, name_or_path, ", ".join(names)))
        close = difflib.get_close_matches(name_or_path, names + families, n=1, cutoff=0.5)
        if name_or_path == "mix":
            raise WorldFileError(
                "'mix' is not a world but the in-process trainer's world distribution (`python -m drl_nav train "
                "--world mix`, or a recipe's worlds section, docs/generalist.md); a world node, and so train.launch, "
                "runs one world: name one of the shipped worlds (%s) or a world YAML" % ", ".join(names))
        hint = suggest_key(name_or_path, names)
        if close and close[0] in families:
            hint = (" (did you mean the world family '%s'? `python -m drl_nav worlds generate --family %s` writes one)"
                    % (close[0], close[0]))
        raise WorldFileError("unknown world '%s'%s; shipped worlds: %s" % (name_or_path, hint, ", ".join(names)))
    return path


@dataclass
class World:
    """A static map and its scenario; ``path`` is the YAML it came from."""

    name: str
    path: str
    grid: OccupancyGrid
    scenario: Scenario
    map_yaml: Dict[str, Any]

    @classmethod
    def load(cls, name_or_path: str) -> World:
        """Load a shipped world by name or any world YAML by path."""
        path = resolve_world_path(name_or_path)
        data = read_yaml(path)
        for key in data:
            if key not in WORLD_KEYS:
                raise WorldFileError(
                    "%s: unknown key '%s'%s; valid keys: %s"
                    % (path, key, suggest_key(key, list(WORLD_KEYS)), ", ".join(WORLD_KEYS))
                )
        grid = load_map(path, data)
        section = data.get("scenario")
        if section is not None and not isinstance(section, dict):
            raise WorldFileError("%s: key 'scenario': expected a mapping of scenario keys, got %r" % (path, section))
        try:
            scenario = build_config(Scenario, section or {}, source=path, key_prefix="scenario.")
        except ConfigError as exc:
            raise WorldFileError(str(exc)) from exc
        check_scenario_fits_map(path, scenario, grid)
        for key in ("name", "description"):
            if key in data and not isinstance(data[key], str):
                raise WorldFileError("%s: key '%s': expected a string, got %r" % (path, key, data[key]))
        name = data.get("name") or os.path.splitext(os.path.basename(path))[0]
        map_yaml = {key: data[key] for key in MAP_KEYS if key in data}
        return cls(name=name, path=path, grid=grid, scenario=scenario, map_yaml=map_yaml)


MAX_BOX_COVER = 0.5
"""Largest share of the box region that ``boxes.count`` boxes of the smallest size may cover together."""


def check_scenario_fits_map(path: str, scenario: Scenario, grid: OccupancyGrid) -> None:
    """Raise :class:`WorldFileError`, naming the key, where the scenario cannot fit the map: a fixed start or
    goal outside the map or inside a wall (an occupied or unknown cell), a region that misses the map, or
    more boxes than the box region holds."""
    width_m, height_m = grid.size_m
    x0, y0 = grid.origin[0], grid.origin[1]
    bounds = (x0, y0, x0 + width_m, y0 + height_m)
    for key, point in (("start", scenario.start), ("goal", scenario.goal)):
        if point is None:
            continue
        x, y = point[0], point[1]
        if not (bounds[0] < x < bounds[2] and bounds[1] < y < bounds[3]):
            raise WorldFileError("%s: key 'scenario.%s': (%g, %g) is outside the map (x %g..%g m, y %g..%g m)"
                                 % (path, key, x, y, bounds[0], bounds[2], bounds[1], bounds[3]))
        if grid.blocked[grid.world_to_cell(x, y)]:
            raise WorldFileError("%s: key 'scenario.%s': (%g, %g) is inside a wall (an occupied or unknown cell "
                                 "of the map)" % (path, key, x, y))
    for key, region in (("spawn_region", scenario.spawn_region), ("goal_region", scenario.goal_region),
                        ("boxes.region", scenario.boxes.region), ("movers.region", scenario.movers.region)):
        if region is not None and not (region[0] < bounds[2] and region[2] > bounds[0]
                                       and region[1] < bounds[3] and region[3] > bounds[1]):
            raise WorldFileError("%s: key 'scenario.%s': %s lies outside the map (x %g..%g m, y %g..%g m)"
                                 % (path, key, list(region), bounds[0], bounds[2], bounds[1], bounds[3]))
    box_region = scenario.boxes.region or bounds
    area = (min(box_region[2], bounds[2]) - max(box_region[0], bounds[0])) * (
        min(box_region[3], bounds[3]) - max(box_region[1], bounds[1]))
    smallest = scenario.boxes.size_range[0] ** 2
    if scenario.boxes.count * smallest > MAX_BOX_COVER * area:
        limit = int(MAX_BOX_COVER * area / smallest)
        raise WorldFileError("%s: key 'scenario.boxes.count': expected at most %d boxes of %g m in a %g m^2 box "
                             "region (they may cover at most %d %% of it), got %d"
                             % (path, limit, scenario.boxes.size_range[0], area, 100 * MAX_BOX_COVER,
                                scenario.boxes.count))
