"""Bring your own world: Gazebo SDF worlds and SLAM maps into drl_nav worlds.

``python -m drl_nav worlds import SOURCE --out DIR`` calls :func:`import_world`:

* ``SOURCE.world`` / ``.sdf`` (Gazebo SDF): the static box, cylinder and sphere collisions are drawn
  into a map_server raster (:mod:`.sdf`, :mod:`.raster`);
* ``SOURCE.yaml`` (a SLAM / map_saver map): read with map_server's rules (:mod:`.map_yaml`).

Either way the result is ``DIR/<name>.yaml`` + ``DIR/<name>.pgm`` with a checked ``scenario:``
(:mod:`.world_writer`), which :meth:`drl_nav.sim.World.load`, map_server and rviz read.
"""
from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

from ..config import SimConfig
from ..world import World
from .map_yaml import map_image_path, read_map_server_map
from .raster import rasterise_footprints
from .sdf import SdfObstacles, WorldImportError, read_sdf_obstacles
from .world_writer import ScenarioSpec, make_scenario, write_world

MAP_SUFFIXES = (".yaml", ".yml")


@dataclass(frozen=True)
class ImportConfig:
    """How a world is imported (the ``worlds import`` flags)."""

    resolution: float = 0.05
    """Cell size of an SDF world's raster, m (a SLAM map keeps its own)."""
    margin: float = 1.0
    """Free space around an SDF world's obstacles, start and goal, m (beyond it the map ends: a wall)."""
    height_band: Tuple[float, float] = (0.05, 2.0)
    """An SDF shape is drawn when its height range overlaps this band, m (what a ground robot meets)."""
    include_non_static: bool = False
    """Also draw SDF models that are not ``<static>`` (by default they are skipped, with a count)."""
    model_paths: Tuple[str, ...] = ()
    """Folders searched first for ``<include>`` URIs (then ``$GAZEBO_MODEL_PATH``, ``~/.gazebo/models``)."""
    scenario: ScenarioSpec = field(default_factory=ScenarioSpec)
    sim: SimConfig = field(default_factory=SimConfig)
    """The robot the scenario is made and checked for (footprint radius, v_max, control period)."""
    check: bool = True
    """Check that the scenario gives resets (start and goal clear and connected) before writing."""


@dataclass
class ImportResult:
    """What an import wrote and found."""

    yaml_path: str
    image_path: str
    world: World
    """The written world, loaded back with :meth:`World.load`."""
    summary: str
    """One line: what was drawn, skipped and why."""
    warnings: List[str] = field(default_factory=list)


def file_sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def import_world(source: str, out_dir: str, config: ImportConfig = None, name: Optional[str] = None) -> ImportResult:
    """Import an SDF world or a map_server YAML (chosen by the suffix) into ``out_dir``."""
    if source.lower().endswith(MAP_SUFFIXES):
        return import_map_yaml(source, out_dir, config, name)
    return import_sdf_world(source, out_dir, config, name)


def import_sdf_world(source: str, out_dir: str, config: ImportConfig = None, name: Optional[str] = None,
                     data: Optional[bytes] = None) -> ImportResult:
    """Rasterise the SDF world ``source`` (or ``data``, its bytes) into ``out_dir/<name>.yaml`` + ``.pgm``."""
    config = config or ImportConfig()
    name = name or os.path.splitext(os.path.basename(source))[0]
    refuse_overwriting_inputs(source, out_dir, name, [source])
    if data is None:
        if not os.path.isfile(source):
            raise WorldImportError("%s: file not found" % source)
        with open(source, "rb") as handle:
            data = handle.read()
    obstacles = read_sdf_obstacles(source, text=data, model_paths=config.model_paths,
                                   include_non_static=config.include_non_static, height_band=config.height_band)
    if not obstacles.footprints:
        raise WorldImportError("%s: no obstacles to draw (%s)" % (source, obstacles.summary()))
    spec = config.scenario
    points = [tuple(p[:2]) for p in (spec.start, spec.goal) if p is not None]
    grid = rasterise_footprints(obstacles.footprints, config.resolution, config.margin, points, source)
    description = "Imported from the Gazebo world %s: %d obstacles" % (os.path.basename(source),
                                                                      len(obstacles.footprints))
    return _finish(source, data, out_dir, name, grid, config, description, obstacles.summary(), obstacles.warnings,
                   obstacles)


def import_map_yaml(source: str, out_dir: str, config: ImportConfig = None, name: Optional[str] = None) -> ImportResult:
    """Re-write the map_server map ``source`` as a drl_nav world with a scenario in ``out_dir``."""
    config = config or ImportConfig()
    grid, keys, warnings = read_map_server_map(source)
    name = name or os.path.splitext(os.path.basename(source))[0]
    refuse_overwriting_inputs(source, out_dir, name, [source, map_image_path(source, keys)])
    with open(source, "rb") as handle:
        data = handle.read()
    free = int((grid.values == 0).sum())
    summary = "%s: %d x %d cells at %g m, %d free, %d occupied, %d unknown" % (
        os.path.basename(source), grid.width, grid.height, grid.resolution, free,
        int((grid.values == 100).sum()), int(grid.values.size - free - (grid.values == 100).sum()))
    description = "Imported from the map %s" % os.path.basename(source)
    return _finish(source, data, out_dir, name, grid, config, description, summary, warnings)


def refuse_overwriting_inputs(source: str, out_dir: str, name: str, inputs: Sequence[str]) -> None:
    """:class:`WorldImportError` when ``out_dir/name.yaml`` or ``.pgm`` is one of the import's ``inputs``
    (``worlds import maps/lab.yaml --out maps/`` would replace the map it reads with its trinary copy)."""
    inputs_real = {os.path.realpath(p) for p in inputs}
    for suffix in (".yaml", ".pgm"):
        output = os.path.join(out_dir, name + suffix)
        if os.path.realpath(output) in inputs_real:
            raise WorldImportError("%s: writing %s would overwrite the import's own input; choose another --out "
                                   "or --name" % (source, output))


def _finish(source: str, data: bytes, out_dir: str, name: str, grid, config: ImportConfig, description: str,
            summary: str, warnings: Sequence[str], obstacles: Optional[SdfObstacles] = None) -> ImportResult:
    scenario = make_scenario(grid, config.scenario, config.sim, source, check=config.check)
    header = ["Imported by `python -m drl_nav worlds import` from %s (sha256 %s)."
              % (os.path.basename(source), file_sha256(data)[:16]),
              "Unknown cells count as obstacles in the simulator; edit the scenario freely."]
    yaml_path, image_path = write_world(out_dir, name, grid, scenario, description, header)
    world = World.load(yaml_path)
    where = scenario.start if scenario.start is not None else "random"
    summary += "; scenario: start %s, goal %s, max_steps %d" % (
        list(where) if where != "random" else where,
        list(scenario.goal) if scenario.goal is not None else "random", scenario.max_steps)
    return ImportResult(yaml_path, image_path, world, summary, list(warnings))


__all__ = ["ImportConfig", "ImportResult", "ScenarioSpec", "WorldImportError", "import_map_yaml",
           "import_sdf_world", "import_world"]
