"""Read a Gazebo SDF world into 2D obstacle footprints (stdlib ``xml.etree``, no Gazebo needed).

What is drawn: every collision with ``box``, ``cylinder`` or ``sphere`` geometry of a static model,
its model, link and collision poses composed (nested models too, roll and pitch included: a tilted
shape's footprint is its projection).  ``<include>`` elements are resolved through the model path
(``model://name`` in ``model_paths``, ``$GAZEBO_MODEL_PATH``, ``~/.gazebo/models`` and the world's
folder); one that cannot be resolved gives one warning naming it and is skipped.  The world's first
``<state>`` section is applied as Gazebo classic applies it when it loads the world: its model and
link poses (world frame) win over the models' ``<pose>``, its insertions are drawn and its deletions
are not.  Lights, the ground plane and non-static models are left out; everything left out is counted
in :class:`SdfObstacles` with the reason.

Poses and ``relative_to`` frames follow SDF 1.4-1.9 (:mod:`.sdf_frames`).
"""
from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from collections import Counter
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .errors import WorldImportError
from .sdf_frames import FrameScope, Matrix, SavedState, floats, pose_matrix, read_pose, read_state
from .sdf_includes import ModelPath

SHAPES = ("box", "cylinder", "sphere")
"""Collision geometries that are drawn."""

BUILTIN_INCLUDES = {"model://ground_plane": ("ground plane (plane geometry)", "skipped"),
                    "model://sun": ("light", "ignored")}
"""Includes of Gazebo's own models that hold no obstacle: (what, the counter it goes to)."""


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
    """World elements that hold no obstacles (lights) -> count."""
    warnings: List[str] = field(default_factory=list)
    """One line per include that could not be resolved, per unknown ``relative_to`` frame, and one when
    the ``<state>`` section moves models away from their ``<pose>``."""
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


def _is_true(element: ET.Element, tag: str, default: bool = False) -> bool:
    child = element.find(tag)
    if child is None or child.text is None:
        return default
    return child.text.strip().lower() in ("1", "true")


class _Model:
    """One model of the world, read but not yet drawn: its pose in its parent's scope and its own frames."""

    def __init__(self, element: ET.Element, name: str, pose: Matrix, relative_to: str, static: Optional[bool],
                 scope: FrameScope, models: List[_Model]) -> None:
        self.element = element
        self.name = name
        self.pose = pose
        self.relative_to = relative_to
        self.static = static
        """An ``<include>``'s ``<static>``; None: the model's own."""
        self.scope = scope
        self.models = models
        """Nested and included models."""


class _Reader:
    def __init__(self, result: SdfObstacles, model_path: ModelPath, include_non_static: bool,
                 height_band: Tuple[float, float]) -> None:
        self.result = result
        self.model_path = model_path
        self.include_non_static = include_non_static
        self.height_band = height_band
        self._warned: set = set()

    # ------------------------------------------------------------------ reading models and their frames
    def world(self, container: ET.Element) -> None:
        """Draw every model of ``container`` (a ``<world>``, or an ``<sdf>`` holding models), with the
        world's first ``<state>`` applied as Gazebo applies it: its insertions, deletions and poses."""
        path = self.result.path
        saved, inserted, deleted = read_state(container, path)
        scope = FrameScope("%s: world" % path, self.result.warnings, ("world",))
        models = []
        for element in list(container) + inserted:
            if element.tag == "frame":
                self._add_frame(scope, element, "%s: world" % path)
                continue
            model = self.read_model(element, "") if element.tag in ("model", "include") else None
            if model is None:
                if element.tag == "light":
                    self.result.ignored["light"] += 1
                elif element.tag in ("actor", "population"):
                    self.result.skipped["<%s> (not drawn)" % element.tag] += 1
                continue
            if model.name in deleted:
                self.result.skipped["deleted by the <state> section"] += 1
                continue
            scope.add(model.name, model.pose, model.relative_to, model.scope)
            models.append(model)
        moved = []
        for model in models:
            transform = scope.resolve(model.name)
            state = saved.get(model.name)
            if state is not None and state.pose is not None:
                if float(np.abs(state.pose - transform).max()) > 1e-6:
                    moved.append(model.name)
                transform = state.pose
            self.draw(model, transform, False, "", state)
        if moved:
            self.result.warnings.append(
                "%s: the <state> section places %d models elsewhere than their <pose> (%s); drawn where the "
                "state puts them, as Gazebo does" % (path, len(moved), ", ".join("'%s'" % n for n in moved[:3])
                                                     + (", ..." if len(moved) > 3 else "")))

    def read_model(self, element: ET.Element, prefix: str) -> Optional[_Model]:
        """A ``<model>`` (or the model an ``<include>`` names, None when it has none) with its frames read."""
        static: Optional[bool] = None
        if element.tag == "include":
            included = self._included(element)
            if included is None:
                return None
            model, name = included
            static = _is_true(element, "static") if element.find("static") is not None else None
            where = "%s: include '%s'" % (self.result.path, element.findtext("uri", "").strip())
            # The include's own pose places the model; without one, the model file's pose does (in the parent).
            pose, relative_to = read_pose(element if element.find("pose") is not None else model, where)
            if element.find("pose") is None:
                relative_to = ""
        else:
            model, name = element, element.get("name", "?")
            pose, relative_to = read_pose(model, "%s: model '%s'" % (self.result.path, prefix + name))
        label = prefix + name
        source = "%s: model '%s'" % (self.result.path, label)
        scope = FrameScope(source, self.result.warnings, ("__model__", name))
        for link in model.findall("link"):
            link_pose, link_relative_to = read_pose(link, "%s link '%s'" % (source, link.get("name", "?")))
            scope.add(link.get("name", ""), link_pose, link_relative_to)
        for frame in model.findall("frame"):
            self._add_frame(scope, frame, source)
        children = [self.read_model(child, label + "::") for child in model if child.tag in ("model", "include")]
        children = [child for child in children if child is not None]
        for child in children:
            scope.add(child.name, child.pose, child.relative_to, child.scope)
        return _Model(model, name, pose, relative_to, static, scope, children)

    @staticmethod
    def _add_frame(scope: FrameScope, frame: ET.Element, source: str) -> None:
        """An explicit ``<frame>``: its pose is relative to its ``attached_to`` unless it says otherwise."""
        pose, relative_to = read_pose(frame, "%s frame '%s'" % (source, frame.get("name", "?")))
        scope.add(frame.get("name", ""), pose, relative_to or (frame.get("attached_to") or "").strip())

    def _included(self, include: ET.Element) -> Optional[Tuple[ET.Element, str]]:
        """(the ``<model>`` element, its name) of an ``<include>``; None, counted and warned once, when the URI
        is Gazebo's ground plane or sun or cannot be resolved."""
        uri = (include.findtext("uri") or "").strip()
        if uri.rstrip("/") in BUILTIN_INCLUDES:  # Gazebo's own ground plane and sun, not on a model path
            what, counter = BUILTIN_INCLUDES[uri.rstrip("/")]
            getattr(self.result, counter)[what] += 1
            return None
        model = self.model_path.load(uri)
        if model is None:
            self.result.skipped["include not found"] += 1
            if uri not in self._warned:
                self._warned.add(uri)
                self.result.warnings.append("%s: cannot resolve include '%s' (not on the model path: %s); skipped"
                                            % (self.result.path, uri or "<no uri>",
                                               os.pathsep.join(self.model_path.dirs) or "empty"))
            return None
        name = (include.findtext("name") or "").strip() or model.get("name", "?")
        return model, name

    # ------------------------------------------------------------------ drawing
    def draw(self, model: _Model, transform: Matrix, parent_static: bool, prefix: str,
             state: Optional[SavedState]) -> None:
        """Draw ``model`` at ``transform`` (world frame); ``state``: its saved state, whose link poses win."""
        self.result.models += 1
        label = prefix + model.name
        own_static = _is_true(model.element, "static") if model.static is None else model.static
        is_static = parent_static or own_static
        links = state.links if state is not None else {}

        def frame_transform(name: str) -> Matrix:
            return links[name] if name in links else transform @ model.scope.resolve(name)

        for link in model.element.findall("link"):
            link_name = link.get("name", "")
            link_transform = frame_transform(link_name)
            for collision in link.findall("collision"):
                name = "%s::%s::%s" % (label, link.get("name", "?"), collision.get("name", "?"))
                local, relative_to = read_pose(collision, "%s: model '%s' collision '%s'"
                                               % (self.result.path, label, name))
                if relative_to and relative_to != link_name:
                    self.collision(collision, frame_transform(relative_to) @ local, name, is_static)
                else:
                    self.collision(collision, link_transform @ local, name, is_static)
        for child in model.models:
            child_state = state.models.get(child.name) if state is not None else None
            if child_state is not None and child_state.pose is not None:
                child_transform = child_state.pose
            else:
                child_transform = transform @ model.scope.resolve(child.name)
            self.draw(child, child_transform, is_static, label + "::", child_state)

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


def footprint_of(kind: str, shape: ET.Element, transform: Matrix, label: str, source: str) -> Footprint:
    """The ground footprint of one box / cylinder / sphere placed by ``transform`` (4x4, world frame)."""
    rotation, origin = transform[:3, :3], transform[:3, 3]
    upright = abs(rotation[2, 2]) > 1.0 - 1e-9
    if kind == "sphere":
        radius = floats(shape.findtext("radius"), "%s <sphere><radius>" % source, 1)[0]
        return Footprint(label, kind, (origin[2] - radius, origin[2] + radius), (origin[0], origin[1]), radius)
    if kind == "cylinder":
        radius = floats(shape.findtext("radius"), "%s <cylinder><radius>" % source, 1)[0]
        length = floats(shape.findtext("length"), "%s <cylinder><length>" % source, 1)[0]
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
        size = floats(shape.findtext("size"), "%s <box><size>" % source, 3)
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
    reader = _Reader(result, ModelPath(os.path.dirname(os.path.abspath(path)), model_paths),
                     include_non_static, height_band)
    reader.world(container)
    return result


__all__ = ["Footprint", "SdfObstacles", "WorldImportError", "convex_hull", "footprint_of", "pose_matrix",
           "read_sdf_obstacles"]
