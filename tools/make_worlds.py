#!/usr/bin/env python3
"""Generate the shipped worlds: ``worlds/<name>.pgm`` + ``worlds/<name>.yaml``.

Usage::

    python tools/make_worlds.py              # (re)write worlds/
    python tools/make_worlds.py --check      # exit 1 if worlds/ differs from what this script writes
    python tools/make_worlds.py --out-dir D  # write elsewhere

The output is deterministic (no randomness, fixed file formats), so the files
in ``worlds/`` are exactly what this script writes and ``--check`` can guard
them.

The worlds themselves are defined in ``tools/shipped_worlds.py``.

Images follow map_server's conventions: 8-bit binary PGM (P5), 254 = free,
0 = occupied, ``negate: 0``, thresholds 0.65 / 0.196, origin at the lower-left
pixel.  Obstacles are axis-aligned rectangles in metres, on multiples of the
0.05 m resolution, so rasterising them is exact.
"""
from __future__ import annotations

import argparse
import os
import sys
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
from shipped_worlds import WORLDS, Rect, WorldSpec

RESOLUTION = 0.05
"""Map resolution, m/pixel."""
FREE_VALUE = 254
OCCUPIED_VALUE = 0

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


# ---------------------------------------------------------------------- design rule
def rect_distance(a: Rect, b: Rect) -> float:
    """Euclidean distance between two axis-aligned rectangles, m (0 when they touch or overlap)."""
    dx = max(a[0] - b[2], b[0] - a[2], 0.0)
    dy = max(a[1] - b[3], b[1] - a[3], 0.0)
    return float(np.hypot(dx, dy))


def _gap_box(a: Rect, b: Rect) -> Rect:
    """The rectangle spanning the gap between two rectangles (thin where they overlap or touch)."""
    def span(a0, a1, b0, b1):
        if a1 <= b0:
            return a1, b0
        if b1 <= a0:
            return b1, a0
        return max(a0, b0), min(a1, b1)

    (x0, x1), (y0, y1) = span(a[0], a[2], b[0], b[2]), span(a[1], a[3], b[1], b[3])
    return (x0, y0, x1, y1)


def narrow_gaps(spec: WorldSpec) -> List[Tuple[Rect, Rect, float]]:
    """Pairs of obstacles closer than ``spec.min_gap`` without touching: slits a robot could wedge in.

    A gap that a third obstacle closes (two walls meeting a common wall at a corner) is no slit.
    """
    eps = 1e-6
    found = []
    for i, a in enumerate(spec.obstacles):
        for j in range(i + 1, len(spec.obstacles)):
            b = spec.obstacles[j]
            gap = rect_distance(a, b)
            if not 1e-9 < gap < spec.min_gap - 1e-9:
                continue
            x0, y0, x1, y1 = _gap_box(a, b)
            closed = any(
                c[0] < x1 + eps and c[2] > x0 - eps and c[1] < y1 + eps and c[3] > y0 - eps
                and rect_distance(c, a) == 0.0 and rect_distance(c, b) == 0.0
                for k, c in enumerate(spec.obstacles) if k not in (i, j)
            )
            if not closed:
                found.append((a, b, gap))
    return found


# ---------------------------------------------------------------------- output
def rasterise(spec: WorldSpec) -> np.ndarray:
    """The map image, rows top-down (row 0 = highest y), 254 free and 0 occupied."""
    width_px = int(round(spec.width / RESOLUTION))
    height_px = int(round(spec.height / RESOLUTION))
    image = np.full((height_px, width_px), FREE_VALUE, dtype=np.uint8)
    for xmin, ymin, xmax, ymax in spec.obstacles:
        for value in (xmin, ymin, xmax, ymax):
            if abs(value / RESOLUTION - round(value / RESOLUTION)) > 1e-6:
                raise ValueError("%s: obstacle %r is not on the %.2f m raster"
                                 % (spec.name, (xmin, ymin, xmax, ymax), RESOLUTION))
        c0, c1 = int(round(xmin / RESOLUTION)), int(round(xmax / RESOLUTION))
        # Image rows count down from the top edge (y = height).
        r0, r1 = int(round((spec.height - ymax) / RESOLUTION)), int(round((spec.height - ymin) / RESOLUTION))
        image[max(r0, 0): max(r1, 0), max(c0, 0): max(c1, 0)] = OCCUPIED_VALUE
    return image


def pgm_bytes(image: np.ndarray) -> bytes:
    """An 8-bit binary PGM (P5) of ``image`` (rows top-down)."""
    height, width = image.shape
    return b"P5\n%d %d\n255\n" % (width, height) + np.ascontiguousarray(image, dtype=np.uint8).tobytes()


def _yaml_scalar(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_yaml_scalar(v) for v in value) + "]"
    if isinstance(value, str):
        return '"%s"' % value.replace("\\", "\\\\").replace('"', '\\"')
    return str(value)


def _yaml_mapping(mapping: Dict[str, Any], indent: int) -> List[str]:
    lines = []
    for key, value in mapping.items():
        if isinstance(value, dict):
            lines.append("%s%s:" % (" " * indent, key))
            lines.extend(_yaml_mapping(value, indent + 2))
        else:
            lines.append("%s%s: %s" % (" " * indent, key, _yaml_scalar(value)))
    return lines


def yaml_text(spec: WorldSpec) -> str:
    """The world YAML: map_server's keys, then ``name``, ``description`` and ``scenario``."""
    lines = [
        "# Generated by tools/make_worlds.py from tools/shipped_worlds.py; edit those, not this file.",
        "# map_server keys (map_server and rviz load this file unchanged):",
        "image: %s.pgm" % spec.name,
        "resolution: %s" % _yaml_scalar(RESOLUTION),
        "origin: [0.0, 0.0, 0.0]",
        "negate: 0",
        "occupied_thresh: 0.65",
        "free_thresh: 0.196",
        "",
        "name: %s" % spec.name,
        "description: %s" % _yaml_scalar(spec.description),
        "",
        "# Episode set-up (drl_nav.sim.scenario.Scenario); regions are [xmin, ymin, xmax, ymax] in m.",
        "scenario:",
    ]
    lines.extend(_yaml_mapping(spec.scenario, 2))
    return "\n".join(lines) + "\n"


def world_files(spec: WorldSpec) -> Dict[str, bytes]:
    """File name -> content for one world."""
    return {
        spec.name + ".pgm": pgm_bytes(rasterise(spec)),
        spec.name + ".yaml": yaml_text(spec).encode("utf-8"),
    }


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out-dir", default=os.path.join(REPO_ROOT, "worlds"),
                        help="where to write (default: worlds/)")
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if any file differs")
    args = parser.parse_args(argv)
    stale = []
    for make in WORLDS:
        spec = make()
        gaps = narrow_gaps(spec)
        if gaps:
            for a, b, gap in gaps:
                print("%s: gap of %.2f m between %r and %r (< %.2f m)" % (spec.name, gap, a, b, spec.min_gap),
                      file=sys.stderr)
            return 2
        for name, content in world_files(spec).items():
            path = os.path.join(args.out_dir, name)
            current = None
            if os.path.isfile(path):
                with open(path, "rb") as handle:
                    current = handle.read()
            if current == content:
                continue
            if args.check:
                stale.append(path)
                continue
            os.makedirs(args.out_dir, exist_ok=True)
            with open(path, "wb") as handle:
                handle.write(content)
            print("wrote %s" % path)
    if stale:
        print("out of date (run tools/make_worlds.py): %s" % ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
