"""Trajectories drawn on the map (the paper's Figs 14-21), with OpenCV.

Same conventions as :mod:`drl_nav.sim.render`: BGR images, +y up (the map's row 0 at the bottom),
walls, boxes and the 1 m grid in its colours.  Around the map: a title, metre ticks on both axes
with their labels, and a legend.  Start: teal ring with a heading tick; goal: red ring of the goal
tolerance; a collision: a black X where the robot stopped; a timeout: a square in the path's colour.
Moving obstacles: each one's track over the episode, faded, and its outline where the episode ended.
"""
from __future__ import annotations

import math
from typing import List, NamedTuple, Optional, Sequence, Tuple

import cv2
import numpy as np

from ...sim import render
from ...sim.geometry import rasterise_boxes
from ...sim.occupancy import UNKNOWN
from ...sim.world import World
from ..episodes.records import EpisodeRecord

START_COLOUR = (140, 140, 0)  # teal: the agents' colours include green
COLLISION_COLOUR = (0, 0, 0)
TITLE_PX = 40
"""Height of the title band, px."""
AXIS_LEFT_PX = 64
"""Band left of the map for the y ticks and label, px."""
AXIS_BOTTOM_PX = 50
"""Band under the map for the x ticks and label, px."""
RIGHT_PX = 12
LEGEND_WIDTH_PX = 340
"""Width of the legend panel, px."""
LEGEND_ROW_PX = 24
MAP_SIDE_PX = 640
"""Longer side of the map, px."""
TICK_STEPS_M = (1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0)
"""Spacings of the labelled axis ticks, m: the first at least :data:`MIN_TICK_GAP_PX` apart is used."""
MIN_TICK_GAP_PX = 56
"""Least distance between two labelled ticks, px (room for a label such as '-15')."""
MIN_GRID_GAP_PX = 8
"""Least distance between two lines of the 1 m grid, px; on a larger map the grid follows the ticks."""
MOVER_TRACK_OPACITY = 0.35
"""Opacity of the movers' tracks over the map (the robot's paths are drawn opaque on top)."""
_FONT = cv2.FONT_HERSHEY_SIMPLEX
_SHIFT = 4


class PathStyle(NamedTuple):
    """One path to draw: its legend label, BGR colour and episode."""

    label: str
    colour: Tuple[int, int, int]
    record: EpisodeRecord


class MapFigure:
    """A map with axes in metres; draw on it in map-frame metres."""

    def __init__(self, world: World, record: EpisodeRecord, title: str, goal_tolerance: float = 0.1,
                 robot_radius: float = 0.25) -> None:
        grid = world.grid
        self.grid = grid
        self.width_m, self.height_m = grid.size_m
        self.scale = MAP_SIDE_PX / max(self.width_m, self.height_m)
        self.map_w = int(round(self.width_m * self.scale))
        self.map_h = int(round(self.height_m * self.scale))
        self.left, self.top = AXIS_LEFT_PX, TITLE_PX
        width = AXIS_LEFT_PX + self.map_w + RIGHT_PX + LEGEND_WIDTH_PX + RIGHT_PX
        height = TITLE_PX + self.map_h + AXIS_BOTTOM_PX
        self.image = np.full((height, width, 3), render.BACKGROUND_COLOUR, dtype=np.uint8)
        self.legend: List[Tuple[str, str, Tuple[int, int, int]]] = []
        self.goal_tolerance = goal_tolerance
        self.robot_radius = robot_radius
        self._draw_map(world, record)
        self._draw_axes()
        cv2.putText(self.image, title, (self.left, TITLE_PX - 14), _FONT, 0.6, render.TEXT_COLOUR, 1, cv2.LINE_AA)

    # ------------------------------------------------------------------ metres -> pixels
    def px(self, x: float, y: float) -> Tuple[float, float]:
        """Canvas (column, row), fractional, of map-frame (x, y) m."""
        col = self.left + (x - self.grid.origin[0]) * self.scale
        row = self.top + (self.height_m - (y - self.grid.origin[1])) * self.scale
        return col, row

    def _fixed(self, x: float, y: float) -> Tuple[int, int]:
        col, row = self.px(x, y)
        return int(round(col * (1 << _SHIFT))), int(round(row * (1 << _SHIFT)))

    # ------------------------------------------------------------------ parts
    def _draw_map(self, world: World, record: EpisodeRecord) -> None:
        grid = self.grid
        static = grid.blocked
        blocked = rasterise_boxes(static, grid.resolution, (grid.origin[0], grid.origin[1]), record.boxes)
        region = self.image[self.top: self.top + self.map_h, self.left: self.left + self.map_w]
        region[:] = render.FREE_COLOUR
        x0, y0 = grid.origin[0], grid.origin[1]
        spacing = 1.0 if self.scale >= MIN_GRID_GAP_PX else tick_step(self.scale)
        for x in round_values(x0, x0 + self.width_m, spacing):
            self.line((x, y0), (x, y0 + self.height_m), render.GRID_COLOUR, 1)
        for y in round_values(y0, y0 + self.height_m, spacing):
            self.line((x0, y), (x0 + self.width_m, y), render.GRID_COLOUR, 1)
        masks = ((grid.values == UNKNOWN, render.UNKNOWN_COLOUR),
                 (static & (grid.values != UNKNOWN), render.WALL_COLOUR),
                 (blocked & ~static, render.BOX_COLOUR))
        for mask, colour in masks:
            if mask.any():
                big = cv2.resize(mask[::-1].astype(np.uint8), (self.map_w, self.map_h),
                                 interpolation=cv2.INTER_NEAREST).astype(bool)
                region[big] = colour
        cv2.rectangle(self.image, (self.left - 1, self.top - 1), (self.left + self.map_w, self.top + self.map_h),
                      render.TEXT_COLOUR, 1)
        self.legend.append(("wall", "fill", render.WALL_COLOUR))
        if record.boxes:
            self.legend.append(("random box", "fill", render.BOX_COLOUR))

    def _draw_axes(self) -> None:
        step = tick_step(self.scale)
        origin = self.grid.origin
        bottom = self.top + self.map_h
        for x in round_values(origin[0], origin[0] + self.width_m, step):
            col = int(round(self.px(x, origin[1])[0]))
            cv2.line(self.image, (col, bottom), (col, bottom + 5), render.TEXT_COLOUR, 1)
            text = "%g" % x
            (tw, _), _ = cv2.getTextSize(text, _FONT, 0.45, 1)
            cv2.putText(self.image, text, (col - tw // 2, bottom + 20), _FONT, 0.45, render.TEXT_COLOUR, 1, cv2.LINE_AA)
        for y in round_values(origin[1], origin[1] + self.height_m, step):
            row = int(round(self.px(origin[0], y)[1]))
            cv2.line(self.image, (self.left - 6, row), (self.left - 1, row), render.TEXT_COLOUR, 1)
            text = "%g" % y
            (tw, th), _ = cv2.getTextSize(text, _FONT, 0.45, 1)
            cv2.putText(self.image, text, (self.left - 10 - tw, row + th // 2), _FONT, 0.45, render.TEXT_COLOUR, 1,
                        cv2.LINE_AA)
        label = "x (m)"
        (tw, _), _ = cv2.getTextSize(label, _FONT, 0.55, 1)
        cv2.putText(self.image, label, (self.left + self.map_w // 2 - tw // 2, bottom + 42), _FONT, 0.55,
                    render.TEXT_COLOUR, 1, cv2.LINE_AA)
        # The y label runs upwards: draw it on a strip, then rotate the strip by 90 degrees.
        (tw, th), _ = cv2.getTextSize("y (m)", _FONT, 0.55, 1)
        strip = np.full((th + 8, tw + 4, 3), render.BACKGROUND_COLOUR, dtype=np.uint8)
        cv2.putText(strip, "y (m)", (2, th + 2), _FONT, 0.55, render.TEXT_COLOUR, 1, cv2.LINE_AA)
        strip = cv2.rotate(strip, cv2.ROTATE_90_COUNTERCLOCKWISE)
        r0 = self.top + self.map_h // 2 - strip.shape[0] // 2
        self.image[r0: r0 + strip.shape[0], 4: 4 + strip.shape[1]] = strip

    # ------------------------------------------------------------------ drawing, in metres
    def line(self, a, b, colour, thickness=1) -> None:
        cv2.line(self.image, self._fixed(*a), self._fixed(*b), colour, thickness, cv2.LINE_AA, _SHIFT)

    def circle(self, x, y, radius_m, colour, thickness=1, min_px=0.0) -> None:
        radius = max(radius_m * self.scale, min_px)
        cv2.circle(self.image, self._fixed(x, y), int(round(radius * (1 << _SHIFT))), colour, thickness,
                   cv2.LINE_AA, _SHIFT)

    def path(self, xs: Sequence[float], ys: Sequence[float], colour, thickness=2) -> None:
        if len(xs) < 2:
            return
        pts = np.array([self._fixed(x, y) for x, y in zip(xs, ys)], dtype=np.int32).reshape(-1, 1, 2)
        cv2.polylines(self.image, [pts], False, colour, thickness, cv2.LINE_AA, _SHIFT)

    def cross(self, x: float, y: float, colour, size_px: int = 9, thickness: int = 3) -> None:
        col, row = (int(round(v)) for v in self.px(x, y))
        cv2.line(self.image, (col - size_px, row - size_px), (col + size_px, row + size_px), colour, thickness,
                 cv2.LINE_AA)
        cv2.line(self.image, (col - size_px, row + size_px), (col + size_px, row - size_px), colour, thickness,
                 cv2.LINE_AA)

    def square(self, x: float, y: float, colour, size_px: int = 7) -> None:
        col, row = (int(round(v)) for v in self.px(x, y))
        cv2.rectangle(self.image, (col - size_px, row - size_px), (col + size_px, row + size_px), colour, 2)

    def start_and_goal(self, record: EpisodeRecord) -> None:
        sx, sy, syaw = record.start
        r = self.robot_radius
        self.circle(sx, sy, r, START_COLOUR, 2)
        self.line((sx, sy), (sx + r * math.cos(syaw), sy + r * math.sin(syaw)), START_COLOUR, 2)
        gx, gy = record.goal
        self.circle(gx, gy, self.goal_tolerance, render.GOAL_COLOUR, 2, min_px=6.0)
        self.circle(gx, gy, 0.5 * self.goal_tolerance, render.GOAL_COLOUR, -1, min_px=3.0)
        self.legend.append(("start (footprint)", "ring", START_COLOUR))
        self.legend.append(("goal (%.2g m ring)" % self.goal_tolerance, "disc", render.GOAL_COLOUR))

    def mover_tracks(self, record: EpisodeRecord) -> None:
        """Each mover's track over the episode, faded, and its outline where the episode ended."""
        tracks = record.mover_xy
        if tracks is None or not record.movers:
            return
        overlay = self.image.copy()
        canvas, self.image = self.image, overlay
        shapes = set()
        for k, mover in enumerate(record.movers):
            colour = render.mover_colour(mover.shape)
            self.path(tracks[:, k, 0], tracks[:, k, 1], colour, 3)
            shapes.add(mover.shape)
        self.image = cv2.addWeighted(overlay, MOVER_TRACK_OPACITY, canvas, 1.0 - MOVER_TRACK_OPACITY, 0.0)
        for k, mover in enumerate(record.movers):
            colour = render.mover_colour(mover.shape)
            x, y = tracks[-1, k]
            if mover.shape == "disc":
                self.circle(x, y, mover.sx / 2.0, colour, 2)
            else:
                corners = [(x - mover.sx / 2, y - mover.sy / 2), (x + mover.sx / 2, y - mover.sy / 2),
                           (x + mover.sx / 2, y + mover.sy / 2), (x - mover.sx / 2, y + mover.sy / 2)]
                for a, b in zip(corners, corners[1:] + corners[:1]):
                    self.line(a, b, colour, 2)
        for shape in sorted(shapes):
            self.legend.append(("moving %s (track, end)" % shape, "line", render.mover_colour(shape)))

    def episode_paths(self, styles: Sequence[PathStyle]) -> None:
        """Each episode's path in its colour, then its end marker (collision X, timeout square)."""
        for style in styles:
            self.path(style.record.xs, style.record.ys, style.colour, 2)
            self.legend.append((style.label, "line", style.colour))
        collided = timed_out = False
        for style in styles:
            fx, fy = style.record.final_xy
            if style.record.collision:
                self.cross(fx, fy, COLLISION_COLOUR)
                collided = True
            elif style.record.timeout:
                self.square(fx, fy, style.colour)
                timed_out = True
        if collided:
            self.legend.append(("collision", "cross", COLLISION_COLOUR))
        if timed_out:
            self.legend.append(("timeout (end)", "square", render.TEXT_COLOUR))

    def draw_legend(self) -> None:
        """The legend right of the map; the canvas grows downwards where a flat map leaves it too little room."""
        left = self.left + self.map_w + RIGHT_PX
        needed = self.top + 24 + len(self.legend) * LEGEND_ROW_PX + RIGHT_PX
        if needed > self.image.shape[0]:
            extra = np.full((needed - self.image.shape[0],) + self.image.shape[1:], render.BACKGROUND_COLOUR,
                            dtype=np.uint8)
            self.image = np.vstack([self.image, extra])
        cv2.putText(self.image, "legend", (left + 2, self.top + 14), _FONT, 0.5, render.TEXT_COLOUR, 1, cv2.LINE_AA)
        for k, (label, kind, colour) in enumerate(self.legend):
            cy = self.top + 24 + k * LEGEND_ROW_PX + LEGEND_ROW_PX // 2
            cx = left + 12
            if kind == "fill":
                cv2.rectangle(self.image, (cx - 7, cy - 7), (cx + 7, cy + 7), colour, -1)
            elif kind == "ring":
                cv2.circle(self.image, (cx, cy), 7, colour, 2, cv2.LINE_AA)
            elif kind == "disc":
                cv2.circle(self.image, (cx, cy), 7, colour, 2, cv2.LINE_AA)
                cv2.circle(self.image, (cx, cy), 3, colour, -1, cv2.LINE_AA)
            elif kind == "cross":
                cv2.line(self.image, (cx - 6, cy - 6), (cx + 6, cy + 6), colour, 3, cv2.LINE_AA)
                cv2.line(self.image, (cx - 6, cy + 6), (cx + 6, cy - 6), colour, 3, cv2.LINE_AA)
            elif kind == "square":
                cv2.rectangle(self.image, (cx - 6, cy - 6), (cx + 6, cy + 6), colour, 2)
            else:
                cv2.line(self.image, (cx - 10, cy), (cx + 10, cy), colour, 3, cv2.LINE_AA)
            cv2.putText(self.image, label, (cx + 18, cy + 5), _FONT, 0.45, render.TEXT_COLOUR, 1, cv2.LINE_AA)


def tick_step(scale: float) -> float:
    """Spacing of the labelled ticks, m, on a map drawn at ``scale`` px/m (see :data:`TICK_STEPS_M`)."""
    return next((step for step in TICK_STEPS_M if step * scale >= MIN_TICK_GAP_PX), TICK_STEPS_M[-1])


def round_values(low: float, high: float, step: float) -> List[float]:
    """The multiples of ``step`` in [low, high] (m): ticks and grid lines at round metres, whatever the origin."""
    first, last = int(math.ceil(low / step - 1e-9)), int(math.floor(high / step + 1e-9))
    return [round(k * step, 9) + 0.0 for k in range(first, last + 1)]


def episode_caption(record: EpisodeRecord) -> str:
    """'goal in 153 steps, 21.3 m' / 'collision after 12 steps' / 'timeout (300 steps)'."""
    if record.success:
        return "goal in %d steps, %.1f m" % (record.steps, record.path_length)
    if record.collision:
        return "collision after %d steps" % record.steps
    return "timeout (%d steps)" % record.steps


def draw_episode_figure(world: World, styles: Sequence[PathStyle], title: str, goal_tolerance: float = 0.1,
                        robot_radius: float = 0.25) -> np.ndarray:
    """One episode's map (from the first style's record) with every style's path; returns the BGR image."""
    if not styles:
        raise ValueError("nothing to draw")
    figure = MapFigure(world, styles[0].record, title, goal_tolerance, robot_radius)
    figure.mover_tracks(styles[0].record)
    figure.start_and_goal(styles[0].record)
    figure.episode_paths(styles)
    figure.draw_legend()
    return figure.image


def tile_images(images: Sequence[np.ndarray], columns: int = 2) -> np.ndarray:
    """Images in a grid, row by row, each in a cell of the largest one's size (top left); the rest is
    background (panels differ in height where one legend has more rows)."""
    height = max(image.shape[0] for image in images)
    width = max(image.shape[1] for image in images)
    rows = int(math.ceil(len(images) / float(columns)))
    canvas = np.full((rows * height, columns * width, 3), render.BACKGROUND_COLOUR, dtype=np.uint8)
    for k, image in enumerate(images):
        r, c = divmod(k, columns)
        canvas[r * height: r * height + image.shape[0], c * width: c * width + image.shape[1]] = image
    return canvas


def save_png(image: np.ndarray, path: str) -> str:
    if not cv2.imwrite(path, image):
        raise OSError("cannot write image '%s'" % path)
    return path


def agent_world_figure(world: World, records: Sequence[EpisodeRecord], label: str, colour, max_panels: int = 4,
                       goal_tolerance: float = 0.1, robot_radius: float = 0.25) -> Optional[np.ndarray]:
    """One agent in one world: the nominal episode, or the first ``max_panels`` episodes tiled (random worlds)."""
    ordered = sorted(records, key=lambda r: r.index)
    if not ordered:
        return None
    fixed = any(not r.nominal for r in ordered)
    shown = ordered[:1] if fixed else ordered[:max_panels]
    panels = []
    for record in shown:
        what = "nominal episode" if fixed else "episode %d (seed %d)" % (record.index, record.seed)
        title = "%s in %s, %s: %s" % (label, world.name, what, episode_caption(record))
        style = PathStyle("%s path" % label, colour, record)
        panels.append(draw_episode_figure(world, [style], title, goal_tolerance, robot_radius))
    return panels[0] if len(panels) == 1 else tile_images(panels, columns=2)
