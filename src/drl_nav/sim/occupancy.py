"""Occupancy grids loaded by map_server's exact rules.

A world is ``<name>.yaml`` + an image, the format that map_server and rviz read
unchanged.  The conventions pinned here (and by a test on an asymmetric image):

* the image path is relative to the YAML file;
* a pixel's occupancy is ``p = (255 - value) / 255`` (or ``value / 255`` when
  ``negate`` is set), averaged over the colour channels as map_server does;
* ``p > occupied_thresh`` is occupied, ``p < free_thresh`` is free, anything in
  between is unknown;
* ``origin`` is the map-frame pose of the lower-left pixel, and image rows are
  flipped, so ``grid[0]`` is the bottom row of the image (lowest y).

For simulation, unknown cells count as obstacles: a robot cannot drive into
space nobody has mapped.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Dict, Tuple

import cv2
import numpy as np

MAP_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")

FREE = 0
OCCUPIED = 100
UNKNOWN = -1


class WorldFileError(ValueError):
    """A world file is missing or malformed; the message names the file and the key."""


@dataclass
class OccupancyGrid:
    """A 2D grid in the map frame.  ``values[row, col]``: row 0 is the lowest y.

    ``values`` holds ROS ``OccupancyGrid`` semantics: 0 free, 100 occupied, -1 unknown.
    ``resolution`` is m/cell and ``origin`` the (x, y, yaw) of cell (0, 0)'s lower-left corner.
    """

    values: np.ndarray
    resolution: float
    origin: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    blocked: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.values = np.ascontiguousarray(self.values, dtype=np.int8)
        if abs(self.origin[2]) > 1e-9:
            raise WorldFileError("map origin yaw must be 0 (rotated maps are not supported)")
        self.blocked = self.values != FREE

    @property
    def height(self) -> int:
        return int(self.values.shape[0])

    @property
    def width(self) -> int:
        return int(self.values.shape[1])

    @property
    def size_m(self) -> Tuple[float, float]:
        """(width, height) in m."""
        return (self.width * self.resolution, self.height * self.resolution)

    def world_to_cell(self, x: float, y: float) -> Tuple[int, int]:
        """(row, col) of the cell containing map-frame point (x, y) in m."""
        col = int(np.floor((x - self.origin[0]) / self.resolution))
        row = int(np.floor((y - self.origin[1]) / self.resolution))
        return row, col

    def cell_center(self, row: int, col: int) -> Tuple[float, float]:
        """Map-frame (x, y) in m of the centre of cell (row, col)."""
        return (
            self.origin[0] + (col + 0.5) * self.resolution,
            self.origin[1] + (row + 0.5) * self.resolution,
        )

    def copy(self) -> OccupancyGrid:
        return OccupancyGrid(self.values.copy(), self.resolution, self.origin)


def occupancy_from_image(
    pixels: np.ndarray, negate: bool, occupied_thresh: float, free_thresh: float
) -> np.ndarray:
    """map_server's trinary rule on an image (rows top-down); returns int8 values, rows top-down."""
    pixels = np.asarray(pixels, dtype=np.float64)
    if pixels.ndim == 3:
        pixels = pixels.mean(axis=2)
    p = pixels / 255.0 if negate else (255.0 - pixels) / 255.0
    values = np.full(p.shape, UNKNOWN, dtype=np.int8)
    values[p > occupied_thresh] = OCCUPIED
    values[p < free_thresh] = FREE
    return values


def read_yaml(path: str) -> Dict[str, Any]:
    """Parse a YAML file into a dict, with errors that name the file."""
    import yaml

    if not os.path.isfile(path):
        raise WorldFileError("%s: world file not found" % path)
    try:
        with open(path) as handle:
            data = yaml.safe_load(handle)
    except yaml.YAMLError as exc:
        raise WorldFileError("%s: not valid YAML: %s" % (path, exc)) from exc
    if not isinstance(data, dict):
        raise WorldFileError("%s: expected a mapping at the top level" % path)
    return data


def load_map(path: str, data: Dict[str, Any] = None) -> OccupancyGrid:
    """Load a map_server YAML (and its image) into an :class:`OccupancyGrid`."""
    if data is None:
        data = read_yaml(path)
    for key in ("image", "resolution", "origin"):
        if key not in data:
            raise WorldFileError("%s: missing required key '%s'" % (path, key))
    image_path = data["image"]
    if not os.path.isabs(image_path):
        image_path = os.path.join(os.path.dirname(os.path.abspath(path)), image_path)
    pixels = cv2.imread(image_path, cv2.IMREAD_UNCHANGED)
    if pixels is None:
        raise WorldFileError("%s: key 'image': cannot read image '%s'" % (path, data["image"]))
    if pixels.ndim == 3 and pixels.shape[2] == 4:  # map_server ignores alpha in trinary mode
        pixels = pixels[:, :, :3]
    if pixels.dtype != np.uint8:
        raise WorldFileError("%s: key 'image': expected an 8-bit image, got %s" % (path, pixels.dtype))
    try:
        resolution = float(data["resolution"])
        origin = tuple(float(v) for v in data["origin"])
        negate = bool(int(data.get("negate", 0)))
        occupied = float(data.get("occupied_thresh", 0.65))
        free = float(data.get("free_thresh", 0.196))
    except (TypeError, ValueError) as exc:
        raise WorldFileError("%s: malformed map key: %s" % (path, exc)) from exc
    if len(origin) != 3:
        raise WorldFileError("%s: key 'origin' must be [x, y, yaw]" % path)
    if resolution <= 0:
        raise WorldFileError("%s: key 'resolution' must be positive" % path)
    values = occupancy_from_image(pixels, negate, occupied, free)
    return OccupancyGrid(values[::-1].copy(), resolution, origin)  # flip: row 0 = lowest y
