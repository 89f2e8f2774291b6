"""The ``office`` family: rows of rooms off corridors, one door each, some with a second door, furniture inside.

The map is drawn with its corridors along its longer side: one corridor, or several in parallel joined by a
cross corridor (the spine), each with a row of rooms on both sides.  A single corridor may also get a spine
to one edge (a T).  Rooms open onto their corridor by one door; some have a second door into the next room.
Furniture is boxes kept off the door approaches.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, NamedTuple, Tuple

import numpy as np

from .base import (
    Drawing,
    FamilyConfig,
    FamilyConfigError,
    Range,
    Sketch,
    check_passable,
    check_probability,
    check_range,
    draw,
    draw_int,
    make_scenario,
)

Rect = Tuple[float, float, float, float]
MAX_FURNITURE = 20
"""Most furniture boxes per room a range may ask for."""


@dataclass(frozen=True)
class OfficeConfig(FamilyConfig):
    """An office floor; one world draws one corridor width, and every room and door its own size."""

    corridor_width_range: Range = (1.2, 2.2)
    """Free width of the corridors, m."""
    room_width_range: Range = (2.5, 5.0)
    """Width of a room along its corridor, m."""
    room_depth_range: Range = (2.5, 5.0)
    """Depth of a room away from its corridor (aimed at: the rows fill the map), m."""
    door_width_range: Range = (0.8, 1.5)
    """Free width of a door, m."""
    second_door_probability: float = 0.3
    """Probability that a room has a second door into the next room of its row."""
    spine_probability: float = 0.5
    """Probability that a single-corridor floor gets a cross corridor to one edge (floors with several
    corridors always have one, which joins them)."""
    furniture_per_room_range: Range = (0, 3)
    """Boxes of furniture per room."""
    furniture_size_range: Range = (0.4, 1.2)
    """Side length of a furniture box, m."""
    wall_thickness: float = 0.12
    """Thickness of the walls, m."""
    steps_per_m: float = 30.0
    """Episode step limit per m of the map's half perimeter."""

    def validate(self, family: str, robot_radius: float) -> None:
        FamilyConfig.validate(self, family, robot_radius)
        for name in ("corridor_width_range", "room_width_range", "room_depth_range", "door_width_range",
                     "furniture_size_range"):
            check_range(family, name, getattr(self, name))
        check_range(family, "furniture_per_room_range", self.furniture_per_room_range, high=MAX_FURNITURE)
        check_passable(family, "door_width_range", self.door_width_range[0], robot_radius, self.resolution)
        check_passable(family, "corridor_width_range", self.corridor_width_range[0], robot_radius,
                       self.resolution)
        if self.room_width_range[0] < self.door_width_range[1] + 2 * self.wall_thickness + 0.2:
            raise FamilyConfigError("%s.room_width_range must start at >= the widest door plus its frame "
                                    "(%.2f m)" % (family, self.door_width_range[1] + 2 * self.wall_thickness + 0.2))
        for name in ("second_door_probability", "spine_probability"):
            check_probability(family, name, getattr(self, name))


class Room(NamedTuple):
    x0: float
    y0: float
    x1: float
    y1: float
    door_up: bool
    """True: the room's corridor is above it (its door is in its top wall)."""


def draw_office(config: OfficeConfig, rng: np.random.Generator, width: float, height: float) -> Drawing:
    tall = height > width
    sketch = Sketch(height, width, config.resolution) if tall else Sketch(width, height, config.resolution)
    long_side, short_side = sketch.width, sketch.height
    t = config.wall_thickness
    corridor = draw(rng, config.corridor_width_range)
    nominal = float(np.mean(config.room_depth_range))
    count = max(1, int(round(short_side / (corridor + 2 * nominal))))
    depth = (short_side - count * corridor) / (2 * count)
    while count > 1 and depth < config.room_depth_range[0]:
        count -= 1
        depth = (short_side - count * corridor) / (2 * count)
    band = corridor + 2 * depth
    corridors = [(k * band + depth, k * band + depth + corridor) for k in range(count)]
    spine = None  # (x0, x1, y0, y1) of the cross corridor
    if count > 1 or rng.random() < config.spine_probability:
        x0 = float(rng.uniform(0.25 * long_side, 0.75 * long_side - corridor))
        if count > 1:
            spine = (x0, x0 + corridor, corridors[0][0], corridors[-1][1])
        elif rng.random() < 0.5:
            spine = (x0, x0 + corridor, 0.0, corridors[0][1])
        else:
            spine = (x0, x0 + corridor, corridors[0][0], short_side)
    rooms: List[Room] = []
    for k in range(count):
        base = k * band
        for y0, y1, up in ((base, base + depth, True), (base + depth + corridor, base + band, False)):
            crossed = spine is not None and spine[2] < y1 - 1e-6 and spine[3] > y0 + 1e-6
            spans = [(0.0, spine[0]), (spine[1], long_side)] if crossed else [(0.0, long_side)]
            for a, b in spans:
                for r0, r1 in _partition(a, b, config.room_width_range, rng):
                    rooms.append(Room(r0, y0, r1, y1, up))
    for room in rooms:
        for rect in _walls(room, t):
            sketch.solid(*rect)
    sketch.border(t)
    keep_out: List[Rect] = []
    doors: List[float] = []
    second_doors = 0
    for i, room in enumerate(rooms):
        dw = min(draw(rng, config.door_width_range), room.x1 - room.x0 - 2 * t - 0.2)
        dc = float(rng.uniform(room.x0 + t + dw / 2 + 0.1, room.x1 - t - dw / 2 - 0.1))
        wall_y = room.y1 if room.door_up else room.y0
        sketch.carve(dc - dw / 2, wall_y - t, dc + dw / 2, wall_y + t)
        keep_out.append((dc - dw / 2 - 0.3, wall_y - 1.2, dc + dw / 2 + 0.3, wall_y + 1.2))
        doors.append(dw)
        neighbour = rooms[i + 1] if i + 1 < len(rooms) else None
        if (neighbour is not None and abs(neighbour.x0 - room.x1) < 1e-6 and neighbour.y0 == room.y0
                and rng.random() < config.second_door_probability):
            dw2 = min(draw(rng, config.door_width_range), room.y1 - room.y0 - 2 * t - 0.2)
            if dw2 >= config.door_width_range[0]:
                dc2 = float(rng.uniform(room.y0 + t + dw2 / 2 + 0.1, room.y1 - t - dw2 / 2 - 0.1))
                sketch.carve(room.x1 - t, dc2 - dw2 / 2, room.x1 + t, dc2 + dw2 / 2)
                keep_out.append((room.x1 - 1.2, dc2 - dw2 / 2 - 0.3, room.x1 + 1.2, dc2 + dw2 / 2 + 0.3))
                doors.append(dw2)
                second_doors += 1
    furniture = 0
    for room in rooms:
        placed: List[Rect] = []
        for _ in range(draw_int(rng, config.furniture_per_room_range)):
            for _attempt in range(20):
                sx, sy = draw(rng, config.furniture_size_range), draw(rng, config.furniture_size_range)
                lo_x, hi_x = room.x0 + t / 2 + sx / 2, room.x1 - t / 2 - sx / 2
                lo_y, hi_y = room.y0 + t / 2 + sy / 2, room.y1 - t / 2 - sy / 2
                if hi_x <= lo_x or hi_y <= lo_y:
                    continue
                cx, cy = float(rng.uniform(lo_x, hi_x)), float(rng.uniform(lo_y, hi_y))
                box = (cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2)
                if any(_overlap(box, k, 0.0) for k in keep_out) or any(_overlap(box, p, 0.7) for p in placed):
                    continue
                placed.append(box)
                sketch.solid(*box)
                furniture += 1
                break
    if tall:
        sketch = sketch.transposed()
    w, h = sketch.width, sketch.height
    params = {"width": w, "height": h, "corridors": count, "corridor_width": corridor, "room_depth": depth,
              "rooms": len(rooms), "spine": spine is not None, "door_widths": [round(d, 3) for d in doors],
              "second_doors": second_doors, "furniture": furniture}
    text = ("office world, %.1f x %.1f m: %d corridor(s) %.2f m wide%s, %d rooms, doors %.2f-%.2f m, %d second "
            "doors, %d furniture boxes" % (w, h, count, corridor, " and a cross corridor" if spine else "",
                                           len(rooms), min(doors), max(doors), second_doors, furniture))
    return Drawing(sketch, make_scenario(config, w, h), params, text)


def _partition(a: float, b: float, widths: Tuple[float, float], rng: np.random.Generator) -> List[Tuple[float, float]]:
    """Cut [a, b] into rooms of drawn widths; a remainder narrower than the smallest width joins the last room."""
    cuts = [a]
    while b - cuts[-1] >= widths[0]:
        step = draw(rng, widths)
        if b - (cuts[-1] + step) < widths[0]:
            break
        cuts.append(cuts[-1] + step)
    if b - cuts[-1] < widths[0] and len(cuts) > 1:
        cuts.pop()
    cuts.append(b)
    return list(zip(cuts[:-1], cuts[1:])) if b - a >= widths[0] else []


def _walls(room: Room, t: float) -> List[Rect]:
    h = t / 2
    return [(room.x0 - h, room.y0 - h, room.x1 + h, room.y0 + h), (room.x0 - h, room.y1 - h, room.x1 + h, room.y1 + h),
            (room.x0 - h, room.y0 - h, room.x0 + h, room.y1 + h), (room.x1 - h, room.y0 - h, room.x1 + h, room.y1 + h)]


def _overlap(a: Rect, b: Rect, gap: float) -> bool:
    """True when rectangles ``a`` and ``b`` are closer than ``gap`` m (or overlap)."""
    dx = max(b[0] - a[2], a[0] - b[2], 0.0)
    dy = max(b[1] - a[3], a[1] - b[3], 0.0)
    return dx * dx + dy * dy < gap * gap or (dx == 0.0 and dy == 0.0)
