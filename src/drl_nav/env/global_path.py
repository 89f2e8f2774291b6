"""A global path on the static map, and the waypoint on it that the state's goal components point at.

This is how a map-less local policy is deployed in a mapped building, as ``move_base`` pairs a global planner
with a local one: a planner that knows the map (a map_server or SLAM map) finds a route to the goal, and the
policy is steered to a point ``lookahead`` m along that route instead of to the goal itself.  The policy's
input stays the paper's 24 values: the goal distance and angle are those of the waypoint, which is the goal
itself once the route is shorter than ``lookahead``.  The episode still ends at the real goal.

The route keeps away from walls where it can: moves near an obstacle cost more (a costmap's inflation), up
to ``clearance`` m from it.  Obstacles that are not on the map (boxes, movers, a door closed since the map was
made) enter through the laser, as in a costmap's obstacle layer: every scan marks its returns within
``obstacle_range`` as obstacles and clears the cells its beams pass through, and the route is planned again
when a new mark blocks it (at once) or when the marks have changed at all (at most every ``replan_period``
scans).  A route that the marks close completely falls back to the map alone.

Without a map (``use_map`` false) the planner starts from free ground around the start and the goal and
learns every wall from the laser's marks, as ``move_base`` does with an empty costmap in an unknown building:
the route runs straight at the goal until walls are seen, then around them, and the marks it keeps are the
robot's memory of where it has been.  Nothing but the robot's own scans, poses and goal enters it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, List, Optional, Sequence, Tuple

import numpy as np

from ..sim.geometry import coarsen_any, distance_to_blocked, grid_cell, inflate, nearest_cell
from ..sim.shortest_path import distance_field

_NEIGHBOURS = [(dr, dc, math.hypot(dr, dc)) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]


@dataclass(frozen=True)
class GlobalPathConfig:
    """The global planner behind the waypoint (see the module docstring)."""

    lookahead: float = 2.0
    """Distance along the route from the robot to the waypoint, m."""
    cell: float = 0.1
    """Side of the planner's grid cells, m (the map is coarsened to it, narrow openings kept open)."""
    max_cells: int = 100_000
    """Largest planner grid, in cells: a larger map (over 31 x 31 m at 0.1 m) is planned on coarser cells, since a
    plan's time grows with the grid (some 3 ms at 200 x 200 cells, 6 ms at 316 x 316, 20 ms at 500 x 500 with the
    compiled distance field, five to seven times that with numpy alone, on a busy 2-core machine, for a route
    round two walls).  A cell never grows beyond the robot's
    radius plus one map cell, so that no wall, however thin, drops out of the coarser grid; the largest maps may
    then exceed this."""
    clearance: float = 0.6
    """Moves closer than this to an obstacle's edge (beyond the robot's radius) cost more, m; 0: shortest route."""
    clearance_cost: float = 3.0
    """Extra cost of a move that touches the inflated obstacles, as a multiple of its length; falls linearly to
    0 at ``clearance``."""
    obstacle_range: float = 4.0
    """Laser returns up to this far mark obstacles, and beams clear the cells they cross up to it, m; 0: the
    planner uses the map alone."""
    route_distance: bool = False
    """The state's goal distance is the route's remaining length, its bearing the waypoint's (the point handed
    to the state lies that far along the waypoint's bearing); false: the waypoint's own distance and bearing."""
    replan_period: int = 10
    """Scans between replans when the marks changed but the route is not blocked (a blocked route replans at
    once)."""
    line_of_sight: bool = False
    """The waypoint is the farthest route point within ``lookahead`` that the robot's footprint reaches in a straight
    line over the planner's grid, so that it never lies across a corner; false: the point ``lookahead`` along."""
    use_map: bool = True
    """Plan on the world's map (a map_server or SLAM map); false: on free ground that only the laser's marks
    block (see the module docstring)."""
    unknown_margin: float = 8.0
    """Without a map: how far the planner's free ground reaches beyond the box around the start and the goal,
    m."""

    def __post_init__(self) -> None:
        for name in ("replan_period", "max_cells"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or int(value) != value or value < 1:
                raise ValueError("%s must be an integer >= 1, got %r" % (name, value))
        if not self.use_map and self.obstacle_range <= 0.0:
            raise ValueError("use_map false needs obstacle_range > 0: the laser's marks are all the planner knows")
        for name in ("lookahead", "cell", "unknown_margin"):
            if not 0.0 < getattr(self, name) < math.inf:
                raise ValueError("%s must be positive and finite, got %r" % (name, getattr(self, name)))
        for name in ("clearance", "clearance_cost", "obstacle_range"):
            if not 0.0 <= getattr(self, name) < math.inf:
                raise ValueError("%s must be >= 0 and finite, got %r" % (name, getattr(self, name)))


class GlobalPath:
    """The route from anywhere on one map to one goal, and its waypoint (see the module docstring).

    ``blocked``: the map's blocked cells (row 0 at the lowest y), ``resolution`` m/cell, ``origin_xy`` the
    lower-left corner of cell (0, 0).  A plan is a distance field to the goal; a waypoint follows it downhill
    from the robot's cell.  :meth:`guide` plans again as the laser's marks require.
    """

    def __init__(self, blocked: np.ndarray, resolution: float, origin_xy: Sequence[float],
                 goal_xy: Sequence[float], robot_radius: float, config: Optional[GlobalPathConfig] = None) -> None:
        self.config = config or GlobalPathConfig()
        factor = max(1, int(round(self.config.cell / resolution)))
        cells = blocked.shape[0] * blocked.shape[1]
        # A coarse cell is free when any of its map cells is.  Every blocked map cell blocks a band 2 radii plus
        # one cell wide, which holds a whole coarse cell only up to this factor.
        keeps_walls = max(factor, int(robot_radius / resolution) + 1)
        factor = max(factor, min(int(math.ceil(math.sqrt(cells / self.config.max_cells))), keeps_walls))
        self.cell = resolution * factor
        self.origin = (float(origin_xy[0]), float(origin_xy[1]))
        self.goal = (float(goal_xy[0]), float(goal_xy[1]))
        self._radius_cells = robot_radius / self.cell
        self._near_mapped = inflate(coarsen_any(blocked, factor, keep_edges=True), 1.5)
        """Cells within one cell of the map's obstacles, on the planner's grid: returns there are the map's own
        (a return off the wall's far edge would thicken the wall, and could close a narrow door)."""
        self._map_free = coarsen_any(~inflate(blocked, robot_radius / resolution), factor, keep_edges=True)
        """Where the robot's centre may stand on the map alone (narrow openings kept open)."""
        self._goal_rc = self.cell_of(*self.goal, shape=self._map_free.shape)
        self.marked = np.zeros_like(self._map_free)
        """Obstacles the laser has seen that are not on the map (see the module docstring)."""
        self._marked_inflated = np.zeros_like(self._map_free)
        self._planned_marks = self.marked.copy()
        self._scans_since_plan = 0
        self.replans = 0
        """How many times the route was planned again after the first plan."""
        self._plan(self._map_free, first=True)

    def _plan(self, free: np.ndarray, first: bool = False) -> bool:
        """Plan on ``free``; false (keeping the last plan) when the goal there has no route at all."""
        free = free.copy()
        free[self._goal_rc] = True
        weights = None
        if self.config.clearance > 0.0 and self.config.clearance_cost > 0.0:
            # Distance (m) from each cell to the inflated obstacles: 0 on them, growing into the free space.
            gap = distance_to_blocked(~free) * self.cell
            weights = 1.0 + self.config.clearance_cost * np.clip(1.0 - gap / self.config.clearance, 0.0, 1.0)
        field = distance_field(free, self._goal_rc, self.cell, weights)
        routed = np.isfinite(field)
        if not first and routed.sum() <= 1:
            return False
        nearest = None
        if routed.any() and not routed.all():
            # A robot standing where its centre may not (against a wall) starts from the nearest routed cell.
            nearest = nearest_cell(routed)
        self.field, self._nearest, self._free = field, nearest, free
        self.reachable = bool(routed.sum() > 1)
        """False when the goal's cell has no free neighbour on this map: every waypoint is then the goal."""
        return True

    @classmethod
    def on_grid(cls, grid, goal_xy: Sequence[float], robot_radius: float,
                config: Optional[GlobalPathConfig] = None) -> GlobalPath:
        """The route on a :class:`drl_nav.sim.occupancy.OccupancyGrid` (unknown cells count as blocked)."""
        return cls(grid.blocked, grid.resolution, grid.origin[:2], goal_xy, robot_radius, config)

    @classmethod
    def unknown(cls, start_xy: Sequence[float], goal_xy: Sequence[float], robot_radius: float,
                config: Optional[GlobalPathConfig] = None) -> GlobalPath:
        """The route with no map (``use_map`` false): free ground over the box around ``start_xy`` and
        ``goal_xy`` grown by ``unknown_margin``, on the planner's cells."""
        config = config or GlobalPathConfig(use_map=False)
        margin = config.unknown_margin
        low = (min(start_xy[0], goal_xy[0]) - margin, min(start_xy[1], goal_xy[1]) - margin)
        size = (abs(start_xy[0] - goal_xy[0]) + 2.0 * margin, abs(start_xy[1] - goal_xy[1]) + 2.0 * margin)
        shape = (int(math.ceil(size[1] / config.cell)), int(math.ceil(size[0] / config.cell)))
        return cls(np.zeros(shape, dtype=bool), config.cell, low, goal_xy, robot_radius, config)

    @classmethod
    def for_episode(cls, grid, start_xy: Sequence[float], goal_xy: Sequence[float], robot_radius: float,
                    config: GlobalPathConfig) -> GlobalPath:
        """The route of one episode: on ``grid`` (an OccupancyGrid) with ``use_map``, else :meth:`unknown`."""
        if config.use_map:
            return cls.on_grid(grid, goal_xy, robot_radius, config)
        return cls.unknown(start_xy, goal_xy, robot_radius, config)

    def marks_grid(self):
        """The laser's marks as a :class:`drl_nav.sim.occupancy.OccupancyGrid` on the planner's cells (100
        marked, 0 not), for display."""
        from ..sim.occupancy import OccupancyGrid

        values = np.where(self.marked, 100, 0).astype(np.int8)
        return OccupancyGrid(values, self.cell, (self.origin[0], self.origin[1], 0.0))

    def cell_of(self, x: float, y: float, shape=None) -> Tuple[int, int]:
        """(row, col) of the planner cell holding (x, y), clamped onto the grid."""
        return grid_cell(x, y, self.origin, self.cell, shape if shape is not None else self.field.shape)

    def _centre(self, row: int, col: int) -> Tuple[float, float]:
        return self.origin[0] + (col + 0.5) * self.cell, self.origin[1] + (row + 0.5) * self.cell

    def route(self, x: float, y: float, length: float = math.inf) -> List[Tuple[float, float]]:
        """Points (m) of the route from (x, y) towards the goal, up to ``length`` m along it; it ends at the goal
        when the goal is closer.  Just [(x, y), goal] when the map has no route."""
        points = [(float(x), float(y))]
        row, col = self.cell_of(x, y)
        if not self.reachable:
            return points + [self.goal]
        if not math.isfinite(self.field[row, col]):
            row, col = np.unravel_index(int(self._nearest[row, col]), self.field.shape)
        travelled = 0.0
        height, width = self.field.shape
        while (row, col) != self._goal_rc:
            here = self.field[row, col]
            best = None
            for dr, dc, _ in _NEIGHBOURS:
                r, c = row + dr, col + dc
                if 0 <= r < height and 0 <= c < width and self.field[r, c] < here:
                    if best is None or self.field[r, c] < self.field[best]:
                        best = (r, c)
            if best is None:  # a local minimum cannot occur in a distance field; stop rather than loop
                break
            row, col = best
            point = self._centre(row, col)
            travelled += math.hypot(point[0] - points[-1][0], point[1] - points[-1][1])
            if travelled >= length:
                points.append(point)
                return points
            points.append(point)
        points.append(self.goal)
        return points

    def waypoint(self, x: float, y: float) -> Tuple[float, float]:
        """The point ``lookahead`` m along the route from (x, y), or the goal when it is closer (with
        ``line_of_sight``, the farthest route point up to there in a straight line from (x, y))."""
        points = self.route(x, y, self.config.lookahead)
        if not self.config.line_of_sight or len(points) <= 2:
            return points[-1]
        for point in reversed(points[2:]):
            if self._in_line(x, y, point):
                return point
        return points[1]

    def _in_line(self, x: float, y: float, point: Tuple[float, float]) -> bool:
        """Whether the straight line from (x, y) to ``point`` stays on free cells of the last plan's grid (the
        robot's own cell and its neighbours aside, since a robot beside a wall stands on blocked cells)."""
        length = math.hypot(point[0] - x, point[1] - y)
        along = np.arange(1.5 * self.cell, length, 0.5 * self.cell) / max(length, 1e-9)
        if along.size == 0:
            return True
        rows = ((y + along * (point[1] - y) - self.origin[1]) // self.cell).astype(np.int64)
        cols = ((x + along * (point[0] - x) - self.origin[0]) // self.cell).astype(np.int64)
        height, width = self._free.shape
        inside = (rows >= 0) & (rows < height) & (cols >= 0) & (cols < width)
        return bool(inside.all() and self._free[rows, cols].all())

    def guide(self, pose: Any, scan: Any) -> Tuple[float, float]:
        """The waypoint for the robot at ``pose`` (x, y, yaw) after ``scan`` (LaserScan-shaped, taken at the
        pose) has updated the marks (see the module docstring): the :data:`drl_nav.env.tracker.Waypoint` of an
        episode."""
        x, y = float(pose.x), float(pose.y)
        if self.config.obstacle_range > 0.0 and scan is not None:
            self.observe(x, y, float(pose.yaw), scan)
        if not self.config.route_distance:
            return self.waypoint(x, y)
        route = self.route(x, y)
        waypoint = self.waypoint(x, y)
        length = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(route, route[1:]))
        ahead = math.hypot(waypoint[0] - x, waypoint[1] - y)
        if ahead <= 0.0:
            return waypoint
        return x + (waypoint[0] - x) * length / ahead, y + (waypoint[1] - y) * length / ahead

    def observe(self, x: float, y: float, yaw: float, scan: Any) -> None:
        """Mark and clear with one scan taken at (x, y, yaw), and plan again if that is due."""
        ranges = np.asarray(scan.ranges, dtype=np.float64)
        reach_max = min(self.config.obstacle_range, float(scan.range_max))
        angles = float(scan.angle_min) + float(scan.angle_increment) * np.arange(ranges.size) + yaw
        valid = np.isfinite(ranges) & (ranges >= float(getattr(scan, "range_min", 0.0)))
        # +inf (no return) clears the whole beam; NaN (dropped) and -inf (too close) clear nothing.
        reach = np.where(valid, np.minimum(ranges, reach_max), np.where(ranges == np.inf, reach_max, 0.0))
        height, width = self.marked.shape
        steps = np.arange(0.5, reach_max / (0.5 * self.cell)) * (0.5 * self.cell)
        along = steps[None, :] < (reach[:, None] - self.cell)
        cos, sin = np.cos(angles)[:, None], np.sin(angles)[:, None]
        rows = np.floor((y + steps[None, :] * sin - self.origin[1]) / self.cell).astype(np.int64)
        cols = np.floor((x + steps[None, :] * cos - self.origin[0]) / self.cell).astype(np.int64)
        inside = along & (rows >= 0) & (rows < height) & (cols >= 0) & (cols < width)
        before = self.marked.copy()
        self.marked[rows[inside], cols[inside]] = False
        hit = valid & (ranges <= reach_max)
        hit_rows = np.floor((y + ranges[hit] * np.sin(angles[hit]) - self.origin[1]) / self.cell).astype(np.int64)
        hit_cols = np.floor((x + ranges[hit] * np.cos(angles[hit]) - self.origin[0]) / self.cell).astype(np.int64)
        keep = (hit_rows >= 0) & (hit_rows < height) & (hit_cols >= 0) & (hit_cols < width)
        hit_rows, hit_cols = hit_rows[keep], hit_cols[keep]
        off_map = ~self._near_mapped[hit_rows, hit_cols]
        self.marked[hit_rows[off_map], hit_cols[off_map]] = True
        self._scans_since_plan += 1
        changed = self.marked != before
        if changed.any():
            if before.any() and self.marked.any():
                _reinflate_around(self.marked, self._marked_inflated, changed, self._radius_cells)
            else:
                self._marked_inflated = _inflate_cells(self.marked, self._radius_cells)
        if np.array_equal(self.marked, self._planned_marks):
            return
        blocked_ahead = any(self._marked_inflated[self.cell_of(px, py)]
                            for px, py in self.route(x, y, 2.0 * self.config.lookahead)[1:])
        if blocked_ahead or self._scans_since_plan >= self.config.replan_period:
            self._scans_since_plan = 0
            self._planned_marks = self.marked.copy()
            self.replans += 1
            if not self._plan(self._map_free & ~self._marked_inflated):
                self._plan(self._map_free, first=True)


def _inflate_cells(marked: np.ndarray, radius_cells: float) -> np.ndarray:
    """``marked`` grown by the robot's radius, in cells (none when nothing is marked)."""
    if not marked.any():
        return np.zeros_like(marked)
    return inflate(marked, radius_cells)


def _reinflate_around(marked: np.ndarray, inflated: np.ndarray, changed: np.ndarray, radius_cells: float) -> None:
    """Bring ``inflated`` (``_inflate_cells`` of the marks before) up to date with ``marked`` where the marks
    ``changed``, in place: only cells within the radius of a change can change, and their nearest marks (or
    the grid's edge, which :func:`inflate` counts as blocked) lie within that radius again, so one window of
    twice the radius round the changes gives exactly what inflating the whole grid would."""
    margin = int(math.ceil(radius_cells + 0.5)) + 1
    rows, cols = np.flatnonzero(changed.any(axis=1)), np.flatnonzero(changed.any(axis=0))
    height, width = marked.shape
    # Cells that may change: [r0, r1) x [c0, c1); the window that decides them: [w0, w1) x [v0, v1).
    r0, r1 = max(rows[0] - margin, 0), min(rows[-1] + 1 + margin, height)
    c0, c1 = max(cols[0] - margin, 0), min(cols[-1] + 1 + margin, width)
    w0, w1, v0, v1 = max(r0 - margin, 0), min(r1 + margin, height), max(c0 - margin, 0), min(c1 + margin, width)
    # The window with a ring round it: blocked where the ring is beyond the grid, free where the grid goes on.
    window = np.zeros((w1 - w0 + 2, v1 - v0 + 2), dtype=bool)
    window[1:-1, 1:-1] = marked[w0:w1, v0:v1]
    window[0, :], window[-1, :] = w0 == 0, w1 == height
    window[:, 0] |= v0 == 0
    window[:, -1] |= v1 == width
    grown = inflate(window, radius_cells)[1:-1, 1:-1]
    inflated[r0:r1, c0:c1] = grown[r0 - w0:r1 - w0, c0 - v0:c1 - v0]
