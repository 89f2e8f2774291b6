"""SDF poses and frames: what a ``<pose>`` says, and the ``relative_to`` frames of one scope.

A pose is ``x y z roll pitch yaw`` (m; rad, or degrees with ``degrees="true"``; rotation
``Rz(yaw) Ry(pitch) Rx(roll)``) or, with ``rotation_format="quat_xyzw"`` (SDF 1.9), ``x y z qx qy qz qw``.

A scope is a world or one model.  A pose's ``relative_to`` names a frame of the same scope: a link, a
``<frame>``, a nested or included model, or the scope itself (``__model__``, the model's name, ``world``);
SDF 1.8's ``nested::frame`` reaches into a nested model.  Without it, a pose is relative to the scope (a
``<frame>``'s to its ``attached_to``).  Frames may be named before they are declared; a cycle is an error.
The ``frame`` attribute of SDF 1.5 and 1.6 is read like ``relative_to``.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Dict, List, Optional, Sequence, Set, Tuple

import numpy as np

from .errors import WorldImportError

Matrix = np.ndarray

IDENTITY = np.eye(4)
"""The pose of a frame in itself (read-only: shared by every pose that is left out)."""
IDENTITY.flags.writeable = False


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


def quaternion_matrix(values: Sequence[float], source: str) -> Matrix:
    """4x4 transform of ``x y z qx qy qz qw`` (m; the quaternion is normalised, as sdformat does)."""
    x, y, z, qx, qy, qz, qw = values
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if norm < 1e-12:
        raise WorldImportError("%s: the quaternion %s is zero" % (source, " ".join("%g" % v for v in values[3:])))
    qx, qy, qz, qw = qx / norm, qy / norm, qz / norm, qw / norm
    transform = np.eye(4)
    transform[:3, :3] = [[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                         [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                         [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]]
    transform[:3, 3] = [x, y, z]
    return transform


def floats(text: Optional[str], source: str, count: int) -> List[float]:
    """Exactly ``count`` numbers from ``text``; :class:`WorldImportError` names ``source`` otherwise."""
    try:
        values = [float(v) for v in (text or "").split()]
    except ValueError as exc:
        raise WorldImportError("%s: malformed numbers '%s'" % (source, (text or "").strip())) from exc
    if len(values) != count:
        raise WorldImportError("%s: expected %d numbers, got '%s'" % (source, count, (text or "").strip()))
    return values


def read_pose(element: ET.Element, source: str) -> Tuple[Matrix, str]:
    """(transform, relative_to) of ``element``'s ``<pose>`` child (identity and '' when it has none)."""
    pose = element.find("pose")
    if pose is None:
        return IDENTITY, ""
    relative_to = (pose.get("relative_to") or pose.get("frame") or "").strip()
    if not (pose.text or "").strip():
        return IDENTITY, relative_to
    where = "%s <pose>" % source
    rotation_format = pose.get("rotation_format", "euler_rpy").strip().lower()
    if rotation_format == "quat_xyzw":
        values = floats(pose.text, where + " (x y z and a quaternion qx qy qz qw)", 7)
        return quaternion_matrix(values, where), relative_to
    if rotation_format != "euler_rpy":
        raise WorldImportError("%s: rotation_format must be euler_rpy or quat_xyzw, got '%s'"
                               % (where, rotation_format))
    values = floats(pose.text, where, 6)
    if pose.get("degrees", "false").strip().lower() in ("true", "1"):
        values = values[:3] + [math.radians(v) for v in values[3:]]
    return pose_matrix(values), relative_to


class FrameScope:
    """The frames of one scope (see the module docstring) and their poses in the scope's own frame."""

    def __init__(self, source: str, warnings: List[str], aliases: Sequence[str]) -> None:
        self.source = source
        """Names the scope in messages, e.g. ``world.sdf: model 'shelf'``."""
        self.warnings = warnings
        self.aliases = set(aliases) | {""}
        """Names of the scope's own frame (the identity)."""
        self._poses: Dict[str, Tuple[Matrix, str]] = {}
        self._nested: Dict[str, FrameScope] = {}
        self._resolved: Dict[str, Matrix] = {}
        self._active: Set[str] = set()

    def add(self, name: str, transform: Matrix, relative_to: str, nested: Optional[FrameScope] = None) -> None:
        """Declare frame ``name`` at ``transform`` relative to frame ``relative_to`` ('' : the scope)."""
        self._poses[name] = (transform, relative_to)
        if nested is not None:
            self._nested[name] = nested

    def resolve(self, name: str) -> Matrix:
        """Pose of frame ``name`` in the scope's frame; an unknown name gives one warning and the identity."""
        chain: List[str] = []
        current = name
        while current not in self.aliases and current not in self._resolved and current in self._poses:
            if current in chain or current in self._active:
                raise WorldImportError("%s: pose relative_to cycle: %s" % (
                    self.source, " -> ".join(chain + [current])))
            chain.append(current)
            current = self._poses[current][1]
        if current in self.aliases:
            base = IDENTITY
        elif current in self._resolved:
            base = self._resolved[current]
        else:
            self._active.update(chain)
            try:
                base = self._resolved[current] = self._outside(current)
            finally:
                self._active.difference_update(chain)
        for frame in reversed(chain):
            base = base @ self._poses[frame][0]
            self._resolved[frame] = base
        return base

    def _outside(self, name: str) -> Matrix:
        head, _, rest = name.partition("::")
        if rest and head in self._nested:
            return self.resolve(head) @ self._nested[head].resolve(rest)
        self.warnings.append("%s: pose relative_to '%s' names no frame of its scope; read as relative to the %s"
                             % (self.source, name, "world" if "world" in self.aliases else "model"))
        return IDENTITY


class SavedState:
    """One model's entry in a world's ``<state>`` section: its world pose and its links' (Gazebo's saved state)."""

    def __init__(self, element: ET.Element, source: str) -> None:
        name = element.get("name", "")
        where = "%s: <state> of model '%s'" % (source, name)
        self.pose: Optional[Matrix] = read_pose(element, where)[0] if element.find("pose") is not None else None
        """The model's world pose, or None when the state gives none."""
        self.links: Dict[str, Matrix] = {
            link.get("name", ""): read_pose(link, "%s link '%s'" % (where, link.get("name")))[0]
            for link in element.findall("link") if link.find("pose") is not None}
        """Link name -> world pose."""
        self.models: Dict[str, SavedState] = {
            model.get("name", ""): SavedState(model, source) for model in element.findall("model")}
        """Nested model name -> its state."""


def read_state(world: ET.Element, source: str) -> Tuple[Dict[str, SavedState], List[ET.Element], Set[str]]:
    """(model name -> saved state, inserted ``<model>`` elements, deleted model names) of the world's first
    ``<state>``, which Gazebo applies when it loads the world (empty when there is none)."""
    state = world.find("state")
    if state is None:
        return {}, [], set()
    models = {m.get("name", ""): SavedState(m, source) for m in state.findall("model")}
    inserted = [m for block in state.findall("insertions") for m in block.findall("model")]
    deleted = {(n.text or "").strip() for block in state.findall("deletions") for n in block.findall("name")}
    return models, inserted, deleted
