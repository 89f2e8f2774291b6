"""Where an SDF ``<include>`` finds its model: Gazebo's model path (``model://name``) or a folder.

The path: the folders given (``--model-path``), ``$GAZEBO_MODEL_PATH``, ``~/.gazebo/models``, the
world's folder and its ``models/`` folder; a model folder's ``model.config`` names its SDF file.
"""
from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from typing import List, Optional, Sequence


class ModelPath:
    """Finds the model an ``<include>``'s URI names: ``model://name`` on the model path, or a folder."""

    def __init__(self, world_dir: str, extra: Sequence[str]) -> None:
        env = [p for p in os.environ.get("GAZEBO_MODEL_PATH", "").split(os.pathsep) if p]
        home = os.path.join(os.path.expanduser("~"), ".gazebo", "models")
        self.dirs = [d for d in list(extra) + env + [home, world_dir, os.path.join(world_dir, "models")]
                     if os.path.isdir(d)]
        """The folders searched for ``model://name``, in order (those that exist)."""
        self.world_dir = world_dir

    def load(self, uri: str) -> Optional[ET.Element]:
        """The ``<model>`` element of ``uri`` (parsed afresh), or None when it cannot be found or read."""
        folder = self.model_dir(uri) if uri else None
        model_file = self.model_file(folder) if folder else None
        if model_file is None:
            return None
        try:
            root = ET.parse(model_file).getroot()
        except ET.ParseError:
            return None
        return root if root.tag == "model" else root.find("model")

    def model_dir(self, uri: str) -> Optional[str]:
        """The model folder of ``uri``: ``model://name`` on the path, ``file://`` or a path (world-relative)."""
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
        """The SDF file of a model folder: the one its ``model.config`` names, else ``model.sdf``."""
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
