"""Pictures of a simulator's world: map, boxes, movers, start, goal, robot, laser scan, a path.

OpenCV only (no matplotlib, no ROS).  Images are BGR ``uint8`` arrays with +y
up: the map's row 0 (lowest y) is drawn at the bottom.  Layout of the canvas,
in pixels: a title band on top, the map on the left, the legend on the right,
a scale bar under the map (see :func:`layout_for`).
"""
from __future__ import annotations

import math
import numbers
import os
from typing import NamedTuple, Optional, Sequence, Tuple

import cv2
import numpy as np

from ..config import ConfigError
from .config import SimConfig
from .mover_config import DISPLAY_RGBA, MoverState
from .occupancy import UNKNOWN
from .simulator import Simulator
from .types import Scan
from .world import World

# Colours, BGR.
FREE_COLOUR = (255, 255, 255)
GRID_COLOUR = (226, 226, 226)
WALL_COLOUR = (40, 40, 40)
UNKNOWN_COLOUR = (150, 150, 150)
BOX_COLOUR = (40, 110, 190)  # brown-orange: this episode's random boxes
START_COLOUR = (0, 160, 0)
GOAL_COLOUR = (0, 0, 230)
ROBOT_COLOUR = (200, 90, 20)
BEAM_COLOUR = (235, 225, 170)  # light cyan-blue
SCAN_COLOUR = (230, 200, 0)  # cyan-blue endpoints
PATH_COLOUR = (180, 0, 180)
TEXT_COLOUR = (20, 20, 20)
BACKGROUND_COLOUR = (245, 245, 245)

TITLE_PX = 34
"""Height of the title band, px."""
MARGIN_PX = 12
"""Gap around the map and the legend, px."""
SCALE_BAR_PX = 30
"""Height of the band under the map that holds the scale bar, px."""
LEGEND_WIDTH_PX = 170
"""Width of the legend panel, px."""
LEGEND_ROW_PX = 22
"""Height of one legend entry, px."""
LEGEND_ENTRIES = 10
"""Rows the legend always reserves (so the canvas size does not depend on what is drawn)."""
MAP_SIDE_PX = 800
"""Longer side of the map in px when no ``scale`` is given."""
_SHIFT = 4  # sub-pixel bits for OpenCV drawing
_FONT = cv2.FONT_HERSHEY_SIMPLEX


class Layout(NamedTuple):
    """Where things go on the canvas, px; ``scale`` is px per m."""

    scale: float
    map_left: int
    map_top: int
    map_width: int
    map_height: int
    width: int
    height: int


def layout_for(width_m: float, height_m: float, scale: Optional[float] = None) -> Layout:
    """Canvas layout for a ``width_m`` x ``height_m`` map at ``scale`` px/m (default: long side 800 px)."""
    if scale is None:
        scale = MAP_SIDE_PX / max(width_m, height_m)
    if scale <= 0:
        raise ValueError("scale must be positive (px per m)")
    map_width = int(round(width_m * scale))
    map_height = int(round(height_m * scale))
    legend_height = LEGEND_ENTRIES * LEGEND_ROW_PX + MARGIN_PX
    width = MARGIN_PX + map_width + MARGIN_PX + LEGEND_WIDTH_PX + MARGIN_PX
    height = TITLE_PX + max(map_height + SCALE_BAR_PX, legend_height) + MARGIN_PX
    return Layout(float(scale), MARGIN_PX, TITLE_PX, map_width, map_height, width, height)


class _Canvas:
    """Map-frame metres to canvas pixels, and drawing helpers in metres."""

    def __init__(self, image: np.ndarray, layout: Layout, origin_xy: Tuple[float, float], height_m: float):
        self.image = image
        self.layout = layout
        self.origin_xy = origin_xy
        self.height_m = height_m

    def px(self, x: float, y: float) -> Tuple[float, float]:
        """Canvas pixel (column, row), fractional, of map-frame point (x, y) m."""
        s = self.layout.scale
        col = self.layout.map_left + (x - self.origin_xy[0]) * s
        row = self.layout.map_top + (self.height_m - (y - self.origin_xy[1])) * s
        return col, row

    def fixed(self, x: float, y: float) -> Tuple[int, int]:
        col, row = self.px(x, y)
        return int(round(col * (1 << _SHIFT))), int(round(row * (1 << _SHIFT)))

    def circle(self, x, y, radius_m, colour, thickness=1, min_px=0.0) -> None:
        radius = max(radius_m * self.layout.scale, min_px)
        cv2.circle(self.image, self.fixed(x, y), int(round(radius * (1 << _SHIFT))), colour, thickness,
                   cv2.LINE_AA, _SHIFT)

    def line(self, a, b, colour, thickness=1) -> None:
        cv2.line(self.image, self.fixed(*a), self.fixed(*b), colour, thickness, cv2.LINE_AA, _SHIFT)

    def polyline(self, points, colour, thickness=1) -> None:
        pts = np.array([self.fixed(x, y) for x, y in points], dtype=np.int32).reshape(-1, 1, 2)
        cv2.polylines(self.image, [pts], False, colour, thickness, cv2.LINE_AA, _SHIFT)


def render_world(
    sim: Simulator,
    scan: Optional[Scan] = None,
    path: Optional[Sequence[Tuple[float, float]]] = None,
    scale: Optional[float] = None,
    goal_tolerance: float = 0.1,
    title: Optional[str] = None,
) -> np.ndarray:
    """Draw the simulator's current episode as a BGR image.

    ``scan`` (taken at the robot's current pose) adds beams and endpoints; ``inf``,
    ``-inf`` and ``nan`` ranges are skipped.  ``path`` is a sequence of map-frame
    (x, y) points, m.  ``scale`` is px per m (default: the map's long side is 800 px).
    ``goal_tolerance`` is the radius of the ring drawn round the goal, m (pass the
    env's goal tolerance).  The title defaults to the world name, size and seed.
    """
    grid = sim.world.grid
    width_m, height_m = grid.size_m
    layout = layout_for(width_m, height_m, scale)
    image = np.full((layout.height, layout.width, 3), BACKGROUND_COLOUR, dtype=np.uint8)
    canvas = _Canvas(image, layout, (grid.origin[0], grid.origin[1]), height_m)

    _draw_map(canvas, sim)
    if sim.movers is not None:
        _draw_movers(canvas, sim.movers.states())
    episode = sim.episode
    if path is not None and len(path) >= 2:
        canvas.polyline(path, PATH_COLOUR, 2)
    if scan is not None:
        _draw_scan(canvas, sim, scan)
    if episode is not None:
        radius = sim.config.robot.radius
        start = episode.start
        canvas.circle(start.x, start.y, radius, START_COLOUR, 2)
        heading = (start.x + radius * math.cos(start.yaw), start.y + radius * math.sin(start.yaw))
        canvas.line((start.x, start.y), heading, START_COLOUR, 2)
        gx, gy = episode.goal
        canvas.line((gx - 0.3, gy), (gx + 0.3, gy), GOAL_COLOUR, 1)
        canvas.line((gx, gy - 0.3), (gx, gy + 0.3), GOAL_COLOUR, 1)
        canvas.circle(gx, gy, goal_tolerance, GOAL_COLOUR, 1, min_px=4.0)
        canvas.circle(gx, gy, 0.5 * goal_tolerance, GOAL_COLOUR, -1, min_px=2.5)
        _draw_robot(canvas, sim)
    _draw_title(image, layout, title if title is not None else _default_title(sim))
    _draw_scale_bar(image, layout, width_m)
    _draw_legend(image, layout, goal_tolerance)
    return image


def save_world_png(world_name_or_path: str, out_path: str, seed: int = 0, config: SimConfig = None,
                   scale: Optional[float] = None) -> str:
    """Load a world, reset it with ``seed``, take one scan and write the picture to ``out_path`` (PNG).

    Returns ``out_path``.  A negative or non-integer ``seed``, or an ``out_path`` that is not a ``.png`` in an
    existing folder, raises :class:`drl_nav.config.ConfigError` before anything is drawn.
    """
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ConfigError("seed: expected an integer >= 0 (numpy seeds are non-negative), got %r" % (seed,))
    folder = os.path.dirname(os.path.abspath(out_path))
    if not out_path.lower().endswith(".png"):
        raise ConfigError("out: expected a .png file name, got '%s'" % out_path)
    if not os.path.isdir(folder):
        raise ConfigError("out: folder %s does not exist" % folder)
    world = World.load(world_name_or_path)
    sim = Simulator(world, config or SimConfig(), np.random.default_rng(seed))
    sim.reset(seed)
    image = render_world(sim, scan=sim.scan(), scale=scale)
    if not cv2.imwrite(out_path, image):
        raise ConfigError("out: cannot write image '%s'" % out_path)
    return out_path


# ---------------------------------------------------------------------- parts
def _draw_map(canvas: _Canvas, sim: Simulator) -> None:
    layout = canvas.layout
    grid = sim.world.grid
    static = grid.blocked
    boxes = sim.blocked & ~static
    # Free background with the 1 m grid, then obstacles over it.
    top, left = layout.map_top, layout.map_left
    region = canvas.image[top: top + layout.map_height, left: left + layout.map_width]
    region[:] = FREE_COLOUR
    width_m, height_m = grid.size_m
    for k in range(int(math.floor(width_m)) + 1):
        x = grid.origin[0] + k
        canvas.line((x, grid.origin[1]), (x, grid.origin[1] + height_m), GRID_COLOUR, 1)
    for k in range(int(math.floor(height_m)) + 1):
        y = grid.origin[1] + k
        canvas.line((grid.origin[0], y), (grid.origin[0] + width_m, y), GRID_COLOUR, 1)
    masks = (
        (grid.values == UNKNOWN, UNKNOWN_COLOUR),
        (static & (grid.values != UNKNOWN), WALL_COLOUR),
        (boxes, BOX_COLOUR),
    )
    for mask, colour in masks:
        if not mask.any():
            continue
        # Flip rows: grid row 0 is the lowest y, the image's row 0 is its top.
        big = cv2.resize(mask[::-1].astype(np.uint8), (layout.map_width, layout.map_height),
                         interpolation=cv2.INTER_NEAREST).astype(bool)
        region[big] = colour
    cv2.rectangle(canvas.image, (left - 1, top - 1), (left + layout.map_width, top + layout.map_height),
                  TEXT_COLOUR, 1)


def mover_colour(shape: str) -> Tuple[int, int, int]:
    """BGR colour of a mover shape (:data:`drl_nav.sim.mover_config.DISPLAY_RGBA`)."""
    r, g, b = DISPLAY_RGBA[shape][:3]
    return int(round(255 * b)), int(round(255 * g)), int(round(255 * r))


def _draw_movers(canvas: _Canvas, movers: Sequence[MoverState]) -> None:
    """Each mover filled in its shape's colour, with an arrow of where it moves in the next second."""
    for mover in movers:
        colour = mover_colour(mover.shape)
        if mover.shape == "disc":
            canvas.circle(mover.x, mover.y, mover.sx / 2.0, colour, -1)
        else:
            hx, hy = mover.sx / 2.0, mover.sy / 2.0
            corners = np.array([canvas.px(mover.x + dx, mover.y + dy)
                                for dx, dy in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))])
            cv2.fillPoly(canvas.image, [np.round(corners * (1 << _SHIFT)).astype(np.int32)], colour,
                         cv2.LINE_AA, _SHIFT)
        if mover.vx or mover.vy:
            tip = canvas.fixed(mover.x + mover.vx, mover.y + mover.vy)
            cv2.arrowedLine(canvas.image, canvas.fixed(mover.x, mover.y), tip, TEXT_COLOUR, 1, cv2.LINE_AA,
                            _SHIFT, 0.25)


def _draw_scan(canvas: _Canvas, sim: Simulator, scan: Scan) -> None:
    pose = sim.pose
    ranges = np.asarray(scan.ranges, dtype=np.float64)
    angles = pose.yaw + scan.angle_min + scan.angle_increment * np.arange(ranges.size)
    valid = np.isfinite(ranges)
    xs = pose.x + ranges[valid] * np.cos(angles[valid])
    ys = pose.y + ranges[valid] * np.sin(angles[valid])
    for x, y in zip(xs, ys):
        canvas.line((pose.x, pose.y), (x, y), BEAM_COLOUR, 1)
    for x, y in zip(xs, ys):
        col, row = canvas.px(x, y)
        cv2.circle(canvas.image, (int(round(col)), int(round(row))), 2, SCAN_COLOUR, -1, cv2.LINE_8)


def _draw_robot(canvas: _Canvas, sim: Simulator) -> None:
    pose = sim.pose
    radius = sim.config.robot.radius
    # A translucent disc: blend a filled copy of the patch round the robot back into the image.
    col, row = canvas.px(pose.x, pose.y)
    reach = int(math.ceil(radius * canvas.layout.scale)) + 2
    height, width = canvas.image.shape[:2]
    r0, r1 = max(int(row) - reach, 0), min(int(row) + reach + 1, height)
    c0, c1 = max(int(col) - reach, 0), min(int(col) + reach + 1, width)
    if r0 < r1 and c0 < c1:
        patch = canvas.image[r0:r1, c0:c1]
        filled = patch.copy()
        centre = (int(round((col - c0) * (1 << _SHIFT))), int(round((row - r0) * (1 << _SHIFT))))
        cv2.circle(filled, centre, int(round(radius * canvas.layout.scale * (1 << _SHIFT))), ROBOT_COLOUR, -1,
                   cv2.LINE_AA, _SHIFT)
        cv2.addWeighted(filled, 0.35, patch, 0.65, 0.0, dst=patch)
    canvas.circle(pose.x, pose.y, radius, ROBOT_COLOUR, 1)
    tip = (pose.x + radius * math.cos(pose.yaw), pose.y + radius * math.sin(pose.yaw))
    canvas.line((pose.x, pose.y), tip, ROBOT_COLOUR, 2)


def _default_title(sim: Simulator) -> str:
    width_m, height_m = sim.world.grid.size_m
    max_steps = sim.world.scenario.max_steps
    text = "%s  %.0f x %.0f m  max %d steps" % (sim.world.name, width_m, height_m, max_steps)
    if sim.episode is not None and sim.episode.seed is not None:
        text += "  seed %d" % sim.episode.seed
    return text


def _draw_title(image: np.ndarray, layout: Layout, text: str) -> None:
    cv2.putText(image, text, (layout.map_left, TITLE_PX - 10), _FONT, 0.65, TEXT_COLOUR, 1, cv2.LINE_AA)


def _nice_length(target_m: float) -> float:
    """The largest of 1, 2, 5 x 10^k m not above ``target_m``."""
    exponent = math.floor(math.log10(target_m))
    for mantissa in (5.0, 2.0, 1.0):
        value = mantissa * 10.0 ** exponent
        if value <= target_m:
            return value
    return 10.0 ** exponent


def _draw_scale_bar(image: np.ndarray, layout: Layout, width_m: float) -> None:
    length_m = _nice_length(width_m / 4.0)
    length_px = int(round(length_m * layout.scale))
    x0 = layout.map_left
    y = layout.map_top + layout.map_height + SCALE_BAR_PX // 2 + 2
    cv2.rectangle(image, (x0, y - 3), (x0 + length_px, y + 3), TEXT_COLOUR, -1)
    # A tick at each end, and at every metre when the bar is a few metres long.
    step_m = 1.0 if 1.0 < length_m <= 10.0 else length_m
    for k in range(int(round(length_m / step_m)) + 1):
        tick_x = x0 + int(round(k * step_m * layout.scale))
        cv2.line(image, (tick_x, y - 8), (tick_x, y + 3), TEXT_COLOUR, 1)
    label = ("%g m" % length_m) + "  (grid: 1 m)"
    cv2.putText(image, label, (x0 + length_px + 10, y + 5), _FONT, 0.5, TEXT_COLOUR, 1, cv2.LINE_AA)


def _draw_legend(image: np.ndarray, layout: Layout, goal_tolerance: float) -> None:
    left = layout.map_left + layout.map_width + MARGIN_PX
    top = layout.map_top
    entries = (
        ("wall", "fill", WALL_COLOUR),
        ("random box", "fill", BOX_COLOUR),
        ("moving disc (1 s arrow)", "disc_fill", mover_colour("disc")),
        ("moving box", "fill", mover_colour("box")),
        ("start", "ring", START_COLOUR),
        ("goal (%.2g m ring)" % goal_tolerance, "disc", GOAL_COLOUR),
        ("robot", "ring", ROBOT_COLOUR),
        ("laser beam", "line", BEAM_COLOUR),
        ("laser return", "dot", SCAN_COLOUR),
        ("path", "line", PATH_COLOUR),
    )
    for k, (label, kind, colour) in enumerate(entries[:LEGEND_ENTRIES]):
        cy = top + k * LEGEND_ROW_PX + LEGEND_ROW_PX // 2
        cx = left + 10
        if kind == "fill":
            cv2.rectangle(image, (cx - 7, cy - 7), (cx + 7, cy + 7), colour, -1)
        elif kind == "disc_fill":
            cv2.circle(image, (cx, cy), 7, colour, -1, cv2.LINE_AA)
        elif kind == "ring":
            cv2.circle(image, (cx, cy), 7, colour, 2, cv2.LINE_AA)
        elif kind == "disc":
            cv2.circle(image, (cx, cy), 7, colour, 1, cv2.LINE_AA)
            cv2.circle(image, (cx, cy), 4, colour, -1, cv2.LINE_AA)
        elif kind == "line":
            cv2.line(image, (cx - 8, cy), (cx + 8, cy), colour, 2, cv2.LINE_AA)
        else:
            cv2.circle(image, (cx, cy), 3, colour, -1, cv2.LINE_8)
        cv2.putText(image, label, (cx + 16, cy + 5), _FONT, 0.45, TEXT_COLOUR, 1, cv2.LINE_AA)
