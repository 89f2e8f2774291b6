"""Read a Gazebo SDF world into 2D obstacle footprints (stdlib ``xml.etree``, no Gazebo needed).

What is drawn: every collision with ``box``, ``cylinder`` or ``sphere`` geometry of a static model,
its model, link and collision poses composed (nested models too, roll and pitch included: a tilted
shape's footprint is its projection).  ``<include>`` elements are resolved through the model path
(``model://name`` in ``model_paths``, ``$GAZEBO_MODEL_PATH``, ``~/.gazebo/models`` and the world's
folder); one that cannot be resolved gives one warning naming it and is skipped.  The ``<state>``
section (Gazebo's saved copy of the same poses), lights, the ground plane and non-static models are
left out; everything left out is counted in :class:`SdfObstacles` with the reason.

Poses follow SDF: ``x y z roll pitch yaw`` (rad, or degrees with ``degrees="true"``), rotation
``Rz(yaw) Ry(pitch) Rx(roll)``, each relative to its parent (``relative_to`` may name the model or one
of its links).
"""
from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from collections import Counter
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..occupancy import WorldFileError

SHAPES = ("box", "cylinder", "sphere")
"""Collision geometries that are drawn."""

BUILTIN_INCLUDES = {"model://ground_plane": ("ground plane (plane geometry)", "skipped"),
                    "model://sun": ("light", "ignored")}
"""Includes of Gazebo's own models that hold no obstacle: (what, the counter it goes to)."""


class WorldImportError(WorldFileError):
    """A world or map cannot be imported; the message names the file and the reason."""


@dataclass(frozen=True)
class Footprint:
    """One obstacle's outline on the ground plane: a disc or a convex polygon, with its height range."""

    name: str
    """``model::link::collision``."""
    shape: str
    """The SDF geometry it came from: box, cylinder or sphere."""
    z_range: Tuple[float, float]
    """Lowest and highest point, m."""
    centre: Tuple[float, float] = (0.0, 0.0)
    """Disc centre (x, y), m (discs only)."""
    radius: float = 0.0
    """Disc radius, m; 0 for a polygon."""
    vertices: Tuple[Tuple[float, float], ...] = ()
    """Convex polygon (x, y) vertices in order, m (polygons only)."""

    @property
    def is_disc(self) -> bool:
        return self.radius > 0.0

    def bounds(self) -> Tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax), m."""
        if self.is_disc:
            x, y = self.centre
            return (x - self.radius, y - self.radius, x + self.radius, y + self.radius)
        points = np.asarray(self.vertices)
        return (float(points[:, 0].min()), float(points[:, 1].min()),
                float(points[:, 0].max()), float(points[:, 1].max()))


@dataclass
class SdfObstacles:
    """What :func:`read_sdf_obstacles` found: the footprints to draw and what it left out, and why."""

    path: str
    footprints: List[Footprint] = field(default_factory=list)
    skipped: Counter = field(default_factory=Counter)
    """reason -> count of collisions or models left out."""
    ignored: Counter = field(default_factory=Counter)
    """World elements that hold no obstacles (lights, the ``<state>`` section) -> count."""
    warnings: List[str] = field(default_factory=list)
    """One line per include that could not be resolved."""
    models: int = 0
    """Models read (included ones too)."""

    def summary(self) -> str:
        """One line: how many obstacles of which shape were drawn, what was skipped and why."""
        shapes = Counter(f.shape for f in self.footprints)
        line = "%s: %d obstacles from %d models (%s)" % (
            os.path.basename(self.path), len(self.footprints), self.models,
            ", ".join("%d %s" % (n, s) for s, n in sorted(shapes.items())) or "none")
        skipped = ", ".join("%d %s" % (n, reason) for reason, n in sorted(self.skipped.items()))
        ignored = ", ".join("%d %s" % (n, what) for what, n in sorted(self.ignored.items()))
        return line + "; skipped: %s; ignored: %s" % (skipped or "nothing", ignored or "nothing")


Matrix = np.ndarray


def pose_matrix(values: Sequence[float]) -> Matrix:
    """4x4 transform of an SDF pose ``x y z roll pitch yaw`` (m, rad): rotation Rz(yaw) Ry(pitch) Rx(roll)."""
    x, y, z, roll, pitch, yaw = (list(values) + [0.0] * 6)[:6]
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    transform = np.eye(4)
    transform[:3, :3] = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                         [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                         [-sp, cp * sr, cp * cr]]
    transform[:3, 3] = [x, y, z]
    return transform


def _floats(text: Optional[str], source: str, count: int) -> List[float]:
    try:
        values = [float(v) for v in (text or "").split()]
    except ValueError as exc:
        raise WorldImportError("%s: malformed numbers '%s'" % (source, (text or "").strip())) from exc
    if len(values) != count:
        raise WorldImportError("%s: expected %d numbers, got '%s'" % (source, count, (text or "").strip()))
    return values


def _pose_of(element: ET.Element, source: str) -> Tuple[Matrix, str]:
    """(transform, relative_to) of ``element``'s ``<pose>`` child (identity and '' when it has none)."""
    pose = element.find("pose")
    if pose is None or not (pose.text or "").strip():
        return np.eye(4), ""
    values = _floats(pose.text, "%s <pose>" % source, 6)
    if pose.get("degrees", "false").strip().lower() in ("true", "1"):
        values = values[:3] + [math.radians(v) for v in values[3:]]
    relative_to = (pose.get("relative_to") or pose.get("frame") or "").strip()
    return pose_matrix(values), relative_to


def _is_true(element: ET.Element, tag: str, default: bool = False) -> bool:
    child = element.find(tag)
    if child is None or child.text is None:
        return default
    return child.text.strip().lower() in ("1", "true")


class _ModelPath:
    """Finds ``model://name`` (or a path) of an ``<include>`` on the model path; caches parsed models."""

    def __init__(self, world_dir: str, extra: Sequence[str]) -> None:
        env = [p for p in os.environ.get("GAZEBO_MODEL_PATH", "").split(os.pathsep) if p]
        home = os.path.join(os.path.expanduser("~"), ".gazebo", "models")
        self.dirs = [d for d in list(extra) + env + [home, world_dir, os.path.join(world_dir, "models")]
                     if os.path.isdir(d)]
        self.world_dir = world_dir

    def model_dir(self, uri: str) -> Optional[str]:
        uri = uri.strip()
        if uri.startswith("model://"):
            name = uri[len("model://"):].strip("/")
            for folder in self.dirs:
                candidate = os.path.join(folder, name)
                if os.path.isdir(candidate):
                    return candidate
            return None
        path = uri[len("file://"):] if uri.startswith("file://") else uri
        if not os.path.isabs(path):
            path = os.path.join(self.world_dir, path)
        return path if os.path.isdir(path) else None

    @staticmethod
    def model_file(folder: str) -> Optional[str]:
        config = os.path.join(folder, "model.config")
        names: List[str] = []
        if os.path.isfile(config):
            try:
                names = [(e.text or "").strip() for e in ET.parse(config).getroot().iter("sdf")]
            except ET.ParseError:
                names = []
        for name in [n for n in names if n] + ["model.sdf"]:
            candidate = os.path.join(folder, name)
            if os.path.isfile(candidate):
                return candidate
        return None


class _Reader:
    def __init__(self, result: SdfObstacles, model_path: _ModelPath, include_non_static: bool,
                 height_band: Tuple[float, float]) -> None:
        self.result = result
        self.model_path = model_path
        self.include_non_static = include_non_static
        self.height_band = height_band
        self._warned: set = set()

    def model(self, element: ET.Element, parent: Matrix, static: Optional[bool], prefix: str = "",
              pose_override: Optional[Matrix] = None) -> None:
        name = prefix + element.get("name", "?")
        source = "%s: model '%s'" % (self.result.path, name)
        self.result.models += 1
        local = pose_override if pose_override is not None else _pose_of(element, source)[0]
        model_T = parent @ local
        is_static = _is_true(element, "static") if static is None else static
        links: Dict[str, Matrix] = {}
        for link in element.findall("link"):
            link_local, relative_to = _pose_of(link, "%s link '%s'" % (source, link.get("name", "?")))
            links[link.get("name", "")] = self._relative(links, relative_to, name, source) @ link_local
        for link in element.findall("link"):
            link_T = model_T @ links[link.get("name", "")]
            for collision in link.findall("collision"):
                label = "%s::%s::%s" % (name, link.get("name", "?"), collision.get("name", "?"))
                col_local, relative_to = _pose_of(collision, "%s collision '%s'" % (source, label))
                if relative_to and relative_to != link.get("name"):
                    col_T = model_T @ self._relative(links, relative_to, name, source) @ col_local
                else:
                    col_T = link_T @ col_local
                self.collision(collision, col_T, label, is_static)
        for child in element.findall("model"):
            self.model(child, model_T, True if is_static else None, prefix=name + "::")
        for include in element.findall("include"):
            self.include(include, model_T, prefix=name + "::")

    def _relative(self, links: Dict[str, Matrix], relative_to: str, model_name: str, source: str) -> Matrix:
        """Model-frame transform of the frame a pose is ``relative_to`` ('' or the model: identity)."""
        if not relative_to or relative_to in ("__model__", model_name, model_name.split("::")[-1]):
            return np.eye(4)
        if relative_to in links:
            return links[relative_to]
        key = ("relative_to", source, relative_to)
        if key not in self._warned:
            self._warned.add(key)
            self.result.warnings.append("%s: pose relative_to '%s' is not the model or one of its links; "
                                        "read as relative to the model" % (source, relative_to))
        return np.eye(4)

    def collision(self, collision: ET.Element, transform: Matrix, label: str, static: bool) -> None:
        geometry = collision.find("geometry")
        kinds = [child.tag for child in geometry] if geometry is not None else []
        kind = kinds[0] if kinds else "no geometry"
        if kind == "plane":
            self.result.skipped["ground plane (plane geometry)"] += 1
            return
        if not static and not self.include_non_static:
            self.result.skipped["collision of a non-static model"] += 1
            return
        if kind not in SHAPES:
            self.result.skipped["%s geometry (drawn: box, cylinder, sphere)" % kind] += 1
            return
        footprint = footprint_of(kind, geometry.find(kind), transform, label, "%s: %s" % (self.result.path, label))
        low, high = self.height_band
        if footprint.z_range[1] < low or footprint.z_range[0] > high:
            self.result.skipped["outside the height band %.2f-%.2f m" % (low, high)] += 1
            return
        self.result.footprints.append(footprint)

    def include(self, include: ET.Element, parent: Matrix, prefix: str = "") -> None:
        uri = (include.findtext("uri") or "").strip()
        if uri.rstrip("/") in BUILTIN_INCLUDES:  # Gazebo's own ground plane and sun, not on a model path
            what, counter = BUILTIN_INCLUDES[uri.rstrip("/")]
            getattr(self.result, counter)[what] += 1
            return
        source = "%s: include '%s'" % (self.result.path, uri)
        folder = self.model_path.model_dir(uri) if uri else None
        model_file = self.model_path.model_file(folder) if folder else None
        model = None
        if model_file is not None:
            try:
                root = ET.parse(model_file).getroot()
                model = root if root.tag == "model" else root.find("model")
            except ET.ParseError:
                model = None
        if model is None:
            self.result.skipped["include not found"] += 1
            if uri not in self._warned:
                self._warned.add(uri)
                self.result.warnings.append("%s: cannot resolve include '%s' (not on the model path: %s); skipped"
                                            % (self.result.path, uri or "<no uri>",
                                               os.pathsep.join(self.model_path.dirs) or "empty"))
            return
        if include.find("name") is not None:
            model.set("name", (include.findtext("name") or "").strip())
        static = _is_true(include, "static") if include.find("static") is not None else None
        override = _pose_of(include, source)[0] if include.find("pose") is not None else None
        self.model(model, parent, static, prefix=prefix, pose_override=override)


def footprint_of(kind: str, shape: ET.Element, transform: Matrix, label: str, source: str) -> Footprint:
    """The ground footprint of one box / cylinder / sphere placed by ``transform`` (4x4, world frame)."""
    rotation, origin = transform[:3, :3], transform[:3, 3]
    upright = abs(rotation[2, 2]) > 1.0 - 1e-9
    if kind == "sphere":
        radius = _floats(shape.findtext("radius"), "%s <sphere><radius>" % source, 1)[0]
        return Footprint(label, kind, (origin[2] - radius, origin[2] + radius), (origin[0], origin[1]), radius)
    if kind == "cylinder":
        radius = _floats(shape.findtext("radius"), "%s <cylinder><radius>" % source, 1)[0]
        length = _floats(shape.findtext("length"), "%s <cylinder><length>" % source, 1)[0]
        z_half = abs(rotation[2, 2]) * length / 2.0 + math.hypot(rotation[2, 0], rotation[2, 1]) * radius
        z_range = (origin[2] - z_half, origin[2] + z_half)
        if upright:
            return Footprint(label, kind, z_range, (origin[0], origin[1]), radius)
        # A tilted cylinder: the hull of its two end circles, sampled on a polygon that contains them.
        angles = np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False)
        ring = radius / math.cos(math.pi / 24)
        circle = np.stack([ring * np.cos(angles), ring * np.sin(angles), np.zeros_like(angles)], axis=1)
        local = np.vstack([circle + [0.0, 0.0, length / 2.0], circle - [0.0, 0.0, length / 2.0]])
    else:
        size = _floats(shape.findtext("size"), "%s <box><size>" % source, 3)
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
        local = signs * np.asarray(size) / 2.0
    points = local @ rotation.T + origin
    z_range = (float(points[:, 2].min()), float(points[:, 2].max()))
    return Footprint(label, kind, z_range, vertices=convex_hull(points[:, :2]))


def convex_hull(points: np.ndarray) -> Tuple[Tuple[float, float], ...]:
    """Counter-clockwise convex hull of (N, 2) points (Andrew's monotone chain), duplicates dropped."""
    unique = sorted(set((round(float(x), 12), round(float(y), 12)) for x, y in points))
    if len(unique) <= 2:
        return tuple(unique)

    def cross(o, a, b) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: List[Tuple[float, float]] = []
    for p in unique:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: List[Tuple[float, float]] = []
    for p in reversed(unique):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return tuple(lower[:-1] + upper[:-1])


def read_sdf_obstacles(path: str, text: Optional[str] = None, model_paths: Sequence[str] = (),
                       include_non_static: bool = False,
                       height_band: Tuple[float, float] = (0.05, 2.0)) -> SdfObstacles:
    """The obstacle footprints of the SDF world in ``path`` (or of ``text``, named ``path``).

    ``model_paths`` are searched first for ``<include>`` URIs; ``include_non_static`` also draws
    models that are not ``<static>``; a shape is drawn when its height range overlaps ``height_band``
    (m), the part of the world a ground robot's body and laser meet.
    """
    if text is None:
        if not os.path.isfile(path):
            raise WorldImportError("%s: file not found" % path)
        with open(path, "rb") as handle:
            data = handle.read()
    else:
        data = text.encode() if isinstance(text, str) else text
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise WorldImportError("%s: not an SDF world (not well-formed XML: %s)" % (path, exc)) from exc
    if root.tag != "sdf":
        raise WorldImportError("%s: not an SDF world (the root element is <%s>, not <sdf>)" % (path, root.tag))
    worlds = root.findall("world")
    container = worlds[0] if worlds else root
    result = SdfObstacles(path=path)
    if len(worlds) > 1:
        result.warnings.append("%s: %d <world> elements; only the first is read" % (path, len(worlds)))
    reader = _Reader(result, _ModelPath(os.path.dirname(os.path.abspath(path)), model_paths),
                     include_non_static, height_band)
    for element in container:
        if element.tag == "model":
            reader.model(element, np.eye(4), None)
        elif element.tag == "include":
            reader.include(element, np.eye(4))
        elif element.tag == "state":
            result.ignored["<state> section (saved poses)"] += 1
        elif element.tag == "light":
            result.ignored["light"] += 1
        elif element.tag in ("actor", "population"):
            result.skipped["<%s> (not drawn)" % element.tag] += 1
    return result
