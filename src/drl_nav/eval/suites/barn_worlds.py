"""The BARN worlds as drl_nav worlds: read the tarball or folder, import each SDF world into a cache.

The source is ``barn_static_250.tar.xz`` (shipped in ``data/barn/``) or a folder holding
``worlds/world_N.world`` and ``path_files/path_N.npy`` (or both kinds of file side by side).  Each
world is rasterised once per content and import settings: the raster lands in
``<cache>/barn/<sha256 of world + settings>/barn_N.yaml``, so a second run imports nothing
(:func:`cache_dir`: ``$DRL_NAV_CACHE``, else ``$XDG_CACHE_HOME/drl_nav``, else ``~/.cache/drl_nav``).
"""
from __future__ import annotations

import hashlib
import io
import json
import os
import re
import shutil
import tarfile
import tempfile
from dataclasses import dataclass
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from ...package_files import shipped_dir
from ...sim.config import SimConfig
from ...sim.importers import ImportConfig, import_sdf_world
from ...sim.importers.sdf import WorldImportError
from ...sim.importers.world_writer import ScenarioSpec
from .barn_protocol import BarnProtocol, reference_path_length

IMPORT_VERSION = 1
"""Bump when the importer's output changes, so cached rasters are rebuilt."""

_WORLD_NAME = re.compile(r"(?:^|/)world_(\d+)\.world$")
_PATH_NAME = re.compile(r"(?:^|/)path_(\d+)\.npy$")


@dataclass(frozen=True)
class BarnWorld:
    """One imported BARN world."""

    index: int
    """The world's BARN index (world_N)."""
    path: str
    """The cached world YAML."""
    reference_length: float
    """Length of start -> reference path -> goal, m (T_opt = this / v_max)."""


def default_barn_source() -> str:
    """The BARN tarball shipped with drl_nav (``data/barn/barn_static_250.tar.xz``)."""
    return os.path.join(os.path.realpath(shipped_dir("data")), "barn", "barn_static_250.tar.xz")


def cache_dir() -> str:
    """drl_nav's user cache: ``$DRL_NAV_CACHE``, ``$XDG_CACHE_HOME/drl_nav`` or ``~/.cache/drl_nav``."""
    if os.environ.get("DRL_NAV_CACHE"):
        return os.environ["DRL_NAV_CACHE"]
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "drl_nav")


def read_barn_source(source: str) -> Tuple[Dict[int, bytes], Dict[int, np.ndarray]]:
    """({index: world file bytes}, {index: reference path cells}) of a tarball or folder."""
    worlds: Dict[int, bytes] = {}
    paths: Dict[int, np.ndarray] = {}
    if not os.path.exists(source):
        raise WorldImportError("%s: BARN data not found (a folder or barn_static_250.tar.xz)" % source)
    for name, read in _members(source):
        world = _WORLD_NAME.search(name)
        path = _PATH_NAME.search(name)
        if world:
            worlds[int(world.group(1))] = read()
        elif path:
            paths[int(path.group(1))] = np.load(io.BytesIO(read()), allow_pickle=False)
    if not worlds:
        raise WorldImportError("%s: no world_N.world files in it" % source)
    missing = sorted(set(worlds) - set(paths))
    if missing:
        raise WorldImportError("%s: no reference path (path_N.npy) for worlds %s" % (source, missing[:10]))
    return worlds, paths


def _members(source: str) -> Iterator[Tuple[str, object]]:
    if os.path.isdir(source):
        for folder, _, files in os.walk(source):
            for file_name in sorted(files):
                full = os.path.join(folder, file_name)
                yield full.replace(os.sep, "/"), (lambda p=full: open(p, "rb").read())
        return
    try:
        archive = tarfile.open(source)
    except (tarfile.TarError, OSError) as exc:
        raise WorldImportError("%s: not a folder or a readable tar archive (%s)" % (source, exc)) from exc
    with archive:
        for member in archive:
            if member.isfile():
                handle = archive.extractfile(member)
                data = handle.read() if handle is not None else b""
                yield member.name, (lambda d=data: d)


def barn_import_config(protocol: BarnProtocol, resolution: float = 0.05, sim: SimConfig = None) -> ImportConfig:
    """The import settings of a BARN world: the protocol's start, goal and step limit, its map margin."""
    sim = sim or SimConfig()
    spec = ScenarioSpec(start=tuple(protocol.start), goal=tuple(protocol.goal),
                        max_steps=protocol.max_steps(sim.control_period))
    return ImportConfig(resolution=resolution, margin=protocol.map_margin, scenario=spec, sim=sim, check=False)


def load_barn_worlds(source: Optional[str] = None, indices: Optional[Sequence[int]] = None,
                     protocol: BarnProtocol = None, resolution: float = 0.05,
                     cache: Optional[str] = None) -> List[BarnWorld]:
    """Import (or find in the cache) the BARN worlds of ``source`` (default: the shipped tarball).

    ``indices`` selects worlds (default: all in the source), in ascending order.
    """
    protocol = protocol or BarnProtocol()
    source = source or default_barn_source()
    worlds, paths = read_barn_source(source)
    chosen = sorted(worlds) if indices is None else sorted(int(i) for i in indices)
    unknown = [i for i in chosen if i not in worlds]
    if unknown:
        raise WorldImportError("%s: no world_N.world for N in %s" % (source, unknown[:10]))
    config = barn_import_config(protocol, resolution)
    settings = json.dumps({"version": IMPORT_VERSION, "resolution": resolution, "margin": protocol.map_margin,
                           "start": list(protocol.start), "goal": list(protocol.goal),
                           "max_steps": config.scenario.max_steps}, sort_keys=True).encode()
    root = os.path.join(cache or cache_dir(), "barn")
    result = []
    for index in chosen:
        name = "barn_%d" % index
        key = hashlib.sha256(worlds[index] + settings).hexdigest()[:24]
        folder = os.path.join(root, key)
        yaml_path = os.path.join(folder, name + ".yaml")
        if not os.path.isfile(yaml_path):
            _import_into(folder, worlds[index], "%s:world_%d.world" % (source, index), name, config)
        result.append(BarnWorld(index, yaml_path, reference_path_length(paths[index], protocol)))
    return result


def _import_into(folder: str, data: bytes, source: str, name: str, config: ImportConfig) -> None:
    """Import into a fresh temporary folder beside ``folder`` and rename it: a reader never sees half a world."""
    parent = os.path.dirname(folder)
    os.makedirs(parent, exist_ok=True)
    staging = tempfile.mkdtemp(prefix=".import-", dir=parent)
    try:
        import_sdf_world(source, staging, config, name=name, data=data)
        try:
            os.rename(staging, folder)
        except OSError:  # another process got there first, with the same content
            if not os.path.isdir(folder):
                raise
    finally:
        if os.path.isdir(staging):
            shutil.rmtree(staging, ignore_errors=True)
