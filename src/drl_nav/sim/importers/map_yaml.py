"""Read a SLAM / ``map_saver`` map (map_server YAML + PGM or PNG) with map_server's exact rules.

Keys: ``image`` (relative to the YAML), ``resolution`` (m/cell), ``origin`` ([x, y, yaw] of the
lower-left pixel, m, rad), ``negate``, ``occupied_thresh``, ``free_thresh`` and ``mode``
(``trinary``, the default; ``scale``; ``raw``).  Per pixel, the colour channels are averaged (the
alpha channel too in trinary mode, as map_server does), inverted when ``negate`` is set, and
``p = (255 - average) / 255`` (a 16-bit PNG is read by its high byte, as map_server's SDL_image does):

* trinary: ``p > occupied_thresh`` -> 100, ``p < free_thresh`` -> 0, else -1 (unknown);
* scale: the same ends, else ``1 + 98 (p - free) / (occupied - free)``; a transparent pixel is -1;
* raw: the average itself is the value (0 free, 1-100 occupancy, anything else unknown).
"""
from __future__ import annotations

import os
from typing import Any, Dict, List, Tuple

import numpy as np

from ..occupancy import MAP_KEYS, OccupancyGrid, decode_map_image, read_map_pixels, read_yaml
from .sdf import WorldImportError

MODES = ("trinary", "scale", "raw")


def map_image_path(path: str, data: Dict[str, Any]) -> str:
    """The image file of the map ``path`` whose keys are ``data``: ``image``, relative to the YAML's folder."""
    image = str(data["image"])
    return image if os.path.isabs(image) else os.path.join(os.path.dirname(os.path.abspath(path)), image)


def read_map_server_map(path: str) -> Tuple[OccupancyGrid, Dict[str, Any], List[str]]:
    """(grid, the YAML's keys, warnings) of a map_server map; errors name the file and the key."""
    data = read_yaml(path)
    warnings = ["%s: key '%s' is not a map_server key; ignored" % (path, key)
                for key in data if key not in MAP_KEYS + ("scenario", "name", "description")]
    for key in ("image", "resolution", "origin"):
        if key not in data:
            raise WorldImportError("%s: not a map_server map: missing key '%s'" % (path, key))
    mode = str(data.get("mode", "trinary")).strip().lower()
    if mode not in MODES:
        raise WorldImportError("%s: key 'mode' must be one of %s, got '%s'" % (path, ", ".join(MODES), mode))
    try:
        resolution = float(data["resolution"])
        origin = [float(v) for v in data["origin"]]
        negate = bool(int(data.get("negate", 0)))
        occupied = float(data.get("occupied_thresh", 0.65))
        free = float(data.get("free_thresh", 0.196))
    except (TypeError, ValueError) as exc:
        raise WorldImportError("%s: malformed map key: %s" % (path, exc)) from exc
    if len(origin) != 3:
        raise WorldImportError("%s: key 'origin' must be [x, y, yaw]" % path)
    if abs(origin[2]) > 1e-9:
        raise WorldImportError("%s: key 'origin': a rotated map (yaw %g rad) is not supported" % (path, origin[2]))
    if resolution <= 0.0:
        raise WorldImportError("%s: key 'resolution' must be positive" % path)
    if not 0.0 <= free < occupied <= 1.0:
        raise WorldImportError("%s: need 0 <= free_thresh < occupied_thresh <= 1, got %g and %g"
                               % (path, free, occupied))
    image = str(data["image"])
    image_path = map_image_path(path, data)
    if not os.path.isfile(image_path):
        raise WorldImportError("%s: key 'image': image file '%s' not found" % (path, image))
    pixels = read_map_pixels(image_path)
    if pixels is None:
        raise WorldImportError("%s: key 'image': cannot read '%s' as an image" % (path, image))
    if pixels.dtype != np.uint8:
        raise WorldImportError("%s: key 'image': expected an 8- or 16-bit image, got %s" % (path, pixels.dtype))
    values = decode_map_image(pixels, mode, negate, occupied, free)
    grid = OccupancyGrid(values[::-1].copy(), resolution, (origin[0], origin[1], 0.0))  # row 0 = lowest y
    return grid, data, warnings
