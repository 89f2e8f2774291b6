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

import math
import os
from dataclasses import dataclass, field
from typing import Any, Dict, Optional, Tuple

import cv2
import numpy as np

from ..config import ConfigError, read_yaml_mapping

MAP_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")

FREE = 0
OCCUPIED = 100
UNKNOWN = -1


class WorldFileError(ConfigError):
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


def decode_map_image(pixels: np.ndarray, mode: str, negate: bool, occupied_thresh: float,
                     free_thresh: float) -> np.ndarray:
    """ROS OccupancyGrid values (int8, rows top-down as in the image) of an 8-bit image under map_server's
    ``mode`` (``trinary``, ``scale`` or ``raw``).

    Per pixel the colour channels are averaged (the alpha channel too in trinary mode, as map_server's
    image loader does), inverted when ``negate`` is set, and ``p = (255 - average) / 255``: ``p >
    occupied_thresh`` is 100, ``p < free_thresh`` is 0, the rest -1 (trinary) or ``1 + 98 (p - free) /
    (occupied - free)`` (scale; a transparent pixel is -1); in raw mode the average itself is the value."""
    pixels = np.asarray(pixels)
    channels = 1 if pixels.ndim == 2 else pixels.shape[2]
    has_alpha = channels in (2, 4)
    if pixels.ndim == 2:
        average = pixels.astype(np.float64)
    elif mode == "trinary" or not has_alpha:
        average = pixels.astype(np.float64).mean(axis=2)
    else:
        average = pixels[:, :, :-1].astype(np.float64).mean(axis=2)
    if negate:
        average = 255.0 - average
    if mode == "raw":
        raw = np.rint(average).astype(np.int32)
        return np.where(raw == 0, FREE, np.where(raw <= 100, raw, UNKNOWN)).astype(np.int8)
    p = (255.0 - average) / 255.0
    values = np.full(p.shape, UNKNOWN, dtype=np.int8)
    if mode == "scale":
        ratio = (p - free_thresh) / (occupied_thresh - free_thresh)
        scaled = np.clip(np.rint(1.0 + 98.0 * ratio), 1, 99).astype(np.int8)
        transparent = pixels[:, :, -1] == 0 if has_alpha else np.zeros(p.shape, dtype=bool)
        values = np.where(transparent, UNKNOWN, scaled).astype(np.int8)
    values[p > occupied_thresh] = OCCUPIED
    values[p < free_thresh] = FREE
    return values


def occupancy_from_image(
    pixels: np.ndarray, negate: bool, occupied_thresh: float, free_thresh: float
) -> np.ndarray:
    """map_server's trinary rule on an image (rows top-down); returns int8 values, rows top-down."""
    return decode_map_image(pixels, "trinary", negate, occupied_thresh, free_thresh)


def read_map_pixels(image_path: str) -> Optional[np.ndarray]:
    """The image's pixels as map_server's loader sees them: 8-bit, the high byte of a 16-bit PNG (as SDL_image
    keeps it); None where the file cannot be read as an image.  Other depths are returned unchanged."""
    pixels = cv2.imread(image_path, cv2.IMREAD_UNCHANGED)
    if pixels is not None and pixels.dtype == np.uint16:
        pixels = (pixels >> 8).astype(np.uint8)
    return pixels


def read_yaml(path: str) -> Dict[str, Any]:
    """Parse a world YAML file into a dict, with errors that name the file ("world file not found: PATH")."""
    try:
        return read_yaml_mapping(path, kind="world file")
    except ConfigError as exc:
        raise WorldFileError(str(exc)) from exc


def load_map(path: str, data: Dict[str, Any] = None) -> OccupancyGrid:
    """Load a map_server YAML (and its image) into an :class:`OccupancyGrid`."""
    if data is None:
        data = read_yaml(path)
    for key in ("image", "resolution", "origin"):
        if key not in data:
            raise WorldFileError("%s: missing required key '%s'" % (path, key))
    image = data["image"]
    if not isinstance(image, str) or not image:
        raise WorldFileError("%s: key 'image': expected an image file name, got %r" % (path, image))
    resolution = _map_number(path, data, "resolution")
    if resolution <= 0:
        raise WorldFileError("%s: key 'resolution': expected a positive number (m per cell), got %r"
                             % (path, data["resolution"]))
    origin_value = data["origin"]
    if not isinstance(origin_value, (list, tuple)) or len(origin_value) != 3:
        raise WorldFileError("%s: key 'origin': expected [x, y, yaw] (m, m, rad), got %r" % (path, origin_value))
    origin = tuple(_finite(path, "origin[%d]" % i, v) for i, v in enumerate(origin_value))
    if abs(origin[2]) > 1e-9:
        raise WorldFileError("%s: key 'origin': expected yaw 0 (rotated maps are not supported), got %r"
                             % (path, origin_value[2]))
    negate_value = data.get("negate", 0)
    if negate_value not in (0, 1):  # True and False compare equal to 1 and 0
        raise WorldFileError("%s: key 'negate': expected 0 or 1, got %r" % (path, negate_value))
    negate = bool(negate_value)
    occupied = _map_number(path, data, "occupied_thresh", 0.65)
    free = _map_number(path, data, "free_thresh", 0.196)
    if not 0.0 <= free <= occupied <= 1.0:
        raise WorldFileError("%s: keys 'free_thresh' and 'occupied_thresh': expected 0 <= free_thresh <= "
                             "occupied_thresh <= 1, got %r and %r" % (path, free, occupied))
    mode = data.get("mode", "trinary")
    if mode != "trinary":
        raise WorldFileError("%s: key 'mode': expected trinary (the simulator reads maps in map_server's trinary "
                             "mode), got %r" % (path, mode))
    image_path = image if os.path.isabs(image) else os.path.join(os.path.dirname(os.path.abspath(path)), image)
    pixels = read_map_pixels(image_path)
    if pixels is None:
        raise WorldFileError("%s: key 'image': cannot read image '%s'" % (path, image))
    if pixels.dtype != np.uint8:
        raise WorldFileError("%s: key 'image': expected an 8- or 16-bit image, got %s" % (path, pixels.dtype))
    values = occupancy_from_image(pixels, negate, occupied, free)
    return OccupancyGrid(values[::-1].copy(), resolution, origin)  # flip: row 0 = lowest y


def _map_number(path: str, data: Dict[str, Any], key: str, default: float = None) -> float:
    """``data[key]`` (or ``default``) as a finite float; :class:`WorldFileError` names the file and key."""
    return _finite(path, key, data.get(key, default))


def _finite(path: str, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise WorldFileError("%s: key '%s': expected a finite number, got %r" % (path, key, value))
    return float(value)
