"""A world: a map_server map plus the scenario keys that set up its episodes."""
from __future__ import annotations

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
        names = available_worlds()
        raise WorldFileError(
            "unknown world '%s'%s; shipped worlds: %s"
            % (name_or_path, suggest_key(name_or_path, names), ", ".join(names))
        )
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
        try:
            scenario = build_config(Scenario, data.get("scenario") or {}, source="%s: scenario" % path)
        except ConfigError as exc:
            raise WorldFileError(str(exc)) from exc
        name = str(data.get("name") or os.path.splitext(os.path.basename(path))[0])
        map_yaml = {key: data[key] for key in MAP_KEYS if key in data}
        return cls(name=name, path=path, grid=grid, scenario=scenario, map_yaml=map_yaml)
