"""Moving obstacles ("movers"): discs and axis-aligned boxes that move tick by tick.

Each mover has one motion model:

* ``bounce``: constant velocity; it reflects off walls, boxes, the edge of its region, the
  keep-out discs around the robot's start and the goal, other movers and the robot;
* ``patrol``: it drives at constant speed between waypoints, back and forth or round a loop;
  blocked, it turns back along its route;
* ``random_walk``: its speed and turn rate take bounded random steps every tick; blocked, it
  reflects like ``bounce``.

A mover never overlaps a wall, a box, another mover, the robot or a keep-out disc: a move that
would is not made (the mover waits that tick and turns).  Movers are blind to the robot by default:
one that runs into it stops against it, and that is a contact.  With ``robot_gap`` they see it and keep
clear: a move that would come within the gap of its footprint and closer to it is not made either.

Shapes are "rounded boxes" (centre, half sizes ``hx``, ``hy`` and a radius ``r``): a disc has
``hx = hy = 0``, a box ``r = 0``.  Boxes stay axis-aligned.  Every draw comes from the movers' own
seeded generator, so they leave the simulator's stream (starts, goals, boxes, sensor noise) untouched.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np

from ._raycast_c import movers_functions
from .geometry import rounded_box_hits_grid
from .mover_config import _PATROL, _WALK, MOTIONS, MoversConfig, MoverState, Region


@dataclass
class StaticObstacles:
    """What movers must keep out of: the episode's blocked grid and its per-cell clearance bound."""

    blocked: np.ndarray
    """``blocked[row, col]``, row 0 = lowest y; walls and the episode's boxes."""
    resolution: float
    """m per cell."""
    origin_xy: Tuple[float, float]
    """Map-frame position of the grid's lower-left corner, m."""
    clearance_lb: np.ndarray
    """Per cell, a lower bound of the distance from any point of it to a blocked square, m."""

    def hits(self, cx: float, cy: float, hx: float, hy: float, radius: float) -> bool:
        """Does the rounded box overlap a blocked square (see :func:`rounded_box_hits_grid`)?"""
        return rounded_box_hits_grid(self.blocked, self.resolution, self.origin_xy, cx, cy, hx, hy, radius)

    def maybe_hit(self, xy: np.ndarray, reach: np.ndarray) -> np.ndarray:
        """Per point, False where nothing blocked lies within ``reach`` m (a fast, conservative test)."""
        res = self.resolution
        col = np.floor((xy[:, 0] - self.origin_xy[0]) / res).astype(np.intp)
        row = np.floor((xy[:, 1] - self.origin_xy[1]) / res).astype(np.intp)
        height, width = self.clearance_lb.shape
        inside = (col >= 0) & (col < width) & (row >= 0) & (row < height)
        bound = np.full(xy.shape[0], -np.inf)
        bound[inside] = self.clearance_lb[row[inside], col[inside]]
        return bound <= reach


def _pair_hits(xy: np.ndarray, half: np.ndarray, radius: np.ndarray, other_xy: np.ndarray, other_half: np.ndarray,
               other_radius: np.ndarray, gap: float = 0.0) -> np.ndarray:
    """(m, k) overlaps of m rounded boxes with k others, closer than ``gap`` m (touching counts)."""
    dx = np.maximum(np.abs(xy[:, None, 0] - other_xy[None, :, 0]) - (half[:, None, 0] + other_half[None, :, 0]), 0.0)
    dy = np.maximum(np.abs(xy[:, None, 1] - other_xy[None, :, 1]) - (half[:, None, 1] + other_half[None, :, 1]), 0.0)
    d2 = dx * dx + dy * dy
    reach = radius[:, None] + other_radius[None, :] + gap
    return (d2 < reach * reach) | (d2 == 0.0)


class MovingObstacles:
    """The movers of one episode and one tick of their motion.

    ``shapes`` is an ``(n, 5)`` float64 array of rows ``cx, cy, hx, hy, r`` (m, map frame), the
    layout the ray caster reads; ``velocity`` is ``(n, 2)``, m/s.
    """

    def __init__(self, config: MoversConfig, rng: np.random.Generator, static: StaticObstacles, region: Region,
                 keep_out: np.ndarray, dt: float, shapes: np.ndarray, velocity: np.ndarray, motions: np.ndarray,
                 routes: Sequence[Optional[np.ndarray]]) -> None:
        self.config = config
        self.rng = rng
        self.static = static
        self.region = tuple(float(v) for v in region)
        self.dt = float(dt)
        self.shapes = np.ascontiguousarray(shapes, dtype=np.float64)
        self.velocity = np.asarray(velocity, dtype=np.float64).copy()
        self.motions = np.asarray(motions, dtype=np.intp)
        self.routes = list(routes)
        n = self.shapes.shape[0]
        self.count = n
        self._half = self.shapes[:, 2:4]
        self._radius = self.shapes[:, 4]
        self._reach = np.hypot(self._half[:, 0], self._half[:, 1]) + self._radius
        self._speed = np.hypot(self.velocity[:, 0], self.velocity[:, 1])
        self._heading = np.arctan2(self.velocity[:, 1], self.velocity[:, 0])
        self._turn_rate = np.zeros(n)
        # Keep-out discs (x, y, radius) plus a last row for the robot, filled in every tick.
        self._discs = np.vstack([np.asarray(keep_out, dtype=np.float64).reshape(-1, 3), np.zeros((1, 3))])
        self._disc_half = np.zeros((self._discs.shape[0], 2))
        if (np.diff(self.motions) < 0).any():
            raise ValueError("movers must be ordered by motion model (bounce, patrol, random walk)")
        # Movers come grouped by motion model, so each group is a slice (views, not copies).
        self._patrol = slice(int((self.motions < _PATROL).sum()), int((self.motions <= _PATROL).sum()))
        self._walkers = slice(self._patrol.stop, n)
        self._sqrt_dt = math.sqrt(self.dt)
        self._target_index = np.ones(n, dtype=np.intp)
        self._direction = np.ones(n, dtype=np.intp)
        self._targets = np.full((n, 2), np.nan)
        for k in range(self._patrol.start, self._patrol.stop):
            self._targets[k] = self.routes[k][1]
        self._all = np.arange(n)
        self._none_arrived = np.zeros(0, dtype=np.intp)
        self._step_max = float(config.speed_range[1]) * self.dt
        self._robot_xy: Optional[Tuple[float, float]] = None
        self._robot_seen = int(config.robot_gap is not None)
        # Lower bounds of the gaps (m) that let a tick skip the collision tests (see step).
        self._static_slack = np.full(n, -np.inf)
        self._dynamic_slack = -np.inf
        compiled = movers_functions()
        self._step_c = self._steer_c = self._overlap_c = None
        if compiled is not None:
            self._step_c, self._steer_c, self._overlap_c = compiled
            self._bind_compiled_step()

    # ------------------------------------------------------------------ queries
    @property
    def positions(self) -> np.ndarray:
        """``(n, 2)`` centres, m (a copy)."""
        return self.shapes[:, :2].copy()

    def overlaps_disc(self, x: float, y: float, radius: float) -> bool:
        """Does a disc of ``radius`` m at (x, y) overlap a mover?"""
        if self._overlap_c is not None:
            return bool(self._overlap_c(self._c_shapes_address, self.count, x, y, radius))
        dx = np.maximum(np.abs(self.shapes[:, 0] - x) - self._half[:, 0], 0.0)
        dy = np.maximum(np.abs(self.shapes[:, 1] - y) - self._half[:, 1], 0.0)
        reach = self._radius + radius
        return bool((dx * dx + dy * dy < reach * reach).any())

    def states(self) -> Tuple[MoverState, ...]:
        """Every mover's state now."""
        out = []
        for k in range(self.count):
            cx, cy, hx, hy, r = (float(v) for v in self.shapes[k])
            disc = r > 0.0
            out.append(MoverState(
                id=k, shape="disc" if disc else "box", motion=MOTIONS[self.motions[k]], x=cx, y=cy,
                vx=float(self.velocity[k, 0]), vy=float(self.velocity[k, 1]),
                sx=2.0 * r if disc else 2.0 * hx, sy=2.0 * r if disc else 2.0 * hy))
        return tuple(out)

    def set_mover(self, k: int, x: float, y: float, vx: float, vy: float) -> None:
        """Put mover ``k`` at (x, y) m moving at (vx, vy) m/s (a scripted scene; no overlap test)."""
        self.shapes[k, 0], self.shapes[k, 1] = x, y
        self.velocity[k] = (vx, vy)
        self._speed[k] = math.hypot(vx, vy)
        self._heading[k] = math.atan2(vy, vx)
        # A scripted speed may pass speed_range: the gap bounds of step must allow for its tick.
        self._step_max = max(self._step_max, float(self._speed[k]) * self.dt)
        self._static_slack[:] = -np.inf  # the gap bounds no longer hold
        self._dynamic_slack = -np.inf

    # ------------------------------------------------------------------ motion
    def step(self, robot_x: float, robot_y: float, robot_radius: float) -> bool:
        """Advance every mover one tick; True when one of them ran into the robot (never with
        ``robot_gap``: movers that see the robot keep that gap from its footprint instead).

        Exact collision tests run only where the gap bounds kept from earlier ticks do not rule a
        contact out (:meth:`_static_slack_of`, :meth:`_refresh_dynamic_slack`); skipping them
        changes nothing but the time taken.
        """
        gap = self.config.robot_gap
        if gap is None:
            return self._step(robot_x, robot_y, robot_radius)
        # The robot's disc grows by the gap; a move into it is made only if it takes the mover farther away.
        self._step(robot_x, robot_y, robot_radius + gap)
        return False

    def _step(self, robot_x: float, robot_y: float, robot_radius: float) -> bool:
        """:meth:`step` with the robot as a disc of ``robot_radius`` m at (robot_x, robot_y)."""
        if self._step_c is not None:
            return self._step_compiled(robot_x, robot_y, robot_radius)
        previous = self._robot_xy
        robot_step = math.inf if previous is None else math.hypot(robot_x - previous[0], robot_y - previous[1])
        self._robot_xy = (robot_x, robot_y)
        self._discs[-1] = (robot_x, robot_y, robot_radius)
        arrived = self._steer()
        current = self.shapes[:, :2]
        steps = self.velocity * self.dt
        lengths = np.hypot(steps[:, 0], steps[:, 1])
        need = 2.0 * self._step_max + robot_step + 1e-9
        check_pairs = not need < self._dynamic_slack
        risky = lengths >= self._static_slack
        if not check_pairs and not risky.any():
            current += steps
            self._static_slack -= lengths
            self._dynamic_slack -= need
            self._advance_routes(arrived)
            return False
        proposed = current + steps
        robot_hit = False
        if check_pairs:
            blocked, hits = self._conflicts(self._all, proposed, np.vstack([current, proposed]), static=False)
            robot_hit = bool(hits.any())
        else:
            blocked = np.zeros(self.count, dtype=bool)
        for k in np.flatnonzero(risky & ~blocked):
            if self._static_conflict(k, proposed[k, 0], proposed[k, 1]):
                blocked[k] = True
        free = ~blocked
        current[free] = proposed[free]
        self._static_slack[free] -= lengths[free]
        self._advance_routes(arrived[free[arrived]])
        if blocked.any():
            self._turn(np.flatnonzero(blocked))
        for k in np.flatnonzero(risky | blocked):
            self._static_slack[k] = self._static_slack_of(k)
        if check_pairs:
            self._refresh_dynamic_slack(robot_x, robot_y, robot_radius)
        else:
            self._dynamic_slack -= need
        return robot_hit

    def _bind_compiled_step(self) -> None:
        """Keep the arrays ``drl_nav_movers_step`` works on, and their addresses (they stay in place)."""
        static = self.static
        self._c_blocked = np.ascontiguousarray(static.blocked, dtype=np.uint8)
        self._c_clearance = np.ascontiguousarray(static.clearance_lb, dtype=np.float64)
        self._c_region = np.array(self.region, dtype=np.float64)
        self._c_was_blocked = np.zeros(self.count, dtype=np.uint8)
        self._c_arrived = np.zeros(self.count, dtype=np.uint8)
        self._c_work = np.zeros(4 * self.count)
        walkers = self._walkers.stop - self._walkers.start
        self._c_noise = np.zeros((2, walkers))
        cfg = self.config
        self._c_params = np.array([cfg.turn_noise, cfg.speed_noise, cfg.turn_rate_max, cfg.speed_range[0],
                                   cfg.speed_range[1], self._sqrt_dt], dtype=np.float64)
        self.velocity = np.ascontiguousarray(self.velocity)
        height, width = self._c_blocked.shape
        self._c_steer_args = (
            self.shapes.ctypes.data, self.velocity.ctypes.data, self._targets.ctypes.data, self._speed.ctypes.data,
            self._turn_rate.ctypes.data, self._heading.ctypes.data, self._patrol.start, self._patrol.stop,
            self._walkers.start, self._walkers.stop, self._c_noise.ctypes.data, self._c_params.ctypes.data, self.dt,
            self._c_arrived.ctypes.data)
        self._c_has_walkers = walkers > 0
        self._c_steers = walkers > 0 or self._patrol.stop > self._patrol.start
        self._c_shapes_address = self.shapes.ctypes.data
        self._c_args = (
            self.shapes.ctypes.data, self.velocity.ctypes.data, self.count, self._discs.ctypes.data,
            self._discs.shape[0], self._c_region.ctypes.data, self._c_blocked.ctypes.data,
            self._c_clearance.ctypes.data, height, width, float(static.resolution), float(static.origin_xy[0]),
            float(static.origin_xy[1]), self.dt, self._c_was_blocked.ctypes.data, self._c_work.ctypes.data)

    def _step_compiled(self, robot_x: float, robot_y: float, robot_radius: float) -> bool:
        """:meth:`step` in raycast.c: the same decisions as the numpy path, bit for bit."""
        if self._c_has_walkers:
            self.rng.standard_normal(out=self._c_noise)
        any_arrived = self._c_steers and self._steer_c(*self._c_steer_args)
        result = self._step_c(*self._c_args, robot_x, robot_y, robot_radius, self._robot_seen)
        if any_arrived:
            self._advance_routes(np.flatnonzero(self._c_arrived & (self._c_was_blocked == 0)))
        if result > 1:  # some were blocked
            self._turn_along_route(np.flatnonzero(self._c_was_blocked))
        return bool(result & 1)

    def _static_conflict(self, k: int, x: float, y: float) -> bool:
        """Would mover ``k`` at (x, y) leave its region or overlap a keep-out disc, a wall or a box?"""
        # The same operations as _conflicts and raycast.c's mover_conflict, so all decide alike.
        hx, hy, r = float(self.shapes[k, 2]), float(self.shapes[k, 3]), float(self.shapes[k, 4])
        ext_x, ext_y = hx + r, hy + r
        xmin, ymin, xmax, ymax = self.region
        if x - ext_x < xmin or x + ext_x > xmax or y - ext_y < ymin or y + ext_y > ymax:
            return True
        for cx, cy, radius in self._discs[:-1]:
            dx = max(abs(x - cx) - hx, 0.0)
            dy = max(abs(y - cy) - hy, 0.0)
            d2 = dx * dx + dy * dy
            reach = r + radius
            if d2 < reach * reach or d2 == 0.0:
                return True
        static = self.static
        res = static.resolution
        row = int(math.floor((y - static.origin_xy[1]) / res))
        col = int(math.floor((x - static.origin_xy[0]) / res))
        height, width = static.clearance_lb.shape
        if 0 <= row < height and 0 <= col < width and static.clearance_lb[row, col] > self._reach[k]:
            return False
        return static.hits(x, y, hx, hy, r)

    def _static_slack_of(self, k: int) -> float:
        """A lower bound of mover ``k``'s gap to the map, its region's edge and the keep-out discs, m."""
        x, y = float(self.shapes[k, 0]), float(self.shapes[k, 1])
        ext_x = float(self.shapes[k, 2] + self.shapes[k, 4])
        ext_y = float(self.shapes[k, 3] + self.shapes[k, 4])
        reach = float(self._reach[k])
        static = self.static
        res = static.resolution
        row = int(math.floor((y - static.origin_xy[1]) / res))
        col = int(math.floor((x - static.origin_xy[0]) / res))
        height, width = static.clearance_lb.shape
        if not (0 <= row < height and 0 <= col < width):
            return -math.inf
        xmin, ymin, xmax, ymax = self.region
        slack = min(float(static.clearance_lb[row, col]) - reach,
                    x - ext_x - xmin, xmax - x - ext_x, y - ext_y - ymin, ymax - y - ext_y)
        for cx, cy, radius in self._discs[:-1]:
            slack = min(slack, math.hypot(x - cx, y - cy) - radius - reach)
        return slack

    def _refresh_dynamic_slack(self, robot_x: float, robot_y: float, robot_radius: float) -> None:
        """A lower bound of the smallest gap between two movers or a mover and the robot, m (bounding circles)."""
        xy = self.shapes[:, :2]
        reach = self._reach
        dynamic = float((np.hypot(xy[:, 0] - robot_x, xy[:, 1] - robot_y) - reach).min()) - robot_radius
        if self.count > 1:
            pair = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
            pair -= reach[:, None] + reach[None, :]
            np.fill_diagonal(pair, np.inf)
            dynamic = min(dynamic, float(pair.min()))
        self._dynamic_slack = dynamic

    def _steer(self) -> np.ndarray:
        """Set this tick's velocity of patrol and random-walk movers (bounce keeps its own); returns
        the patrol movers whose move lands on their waypoint (see :meth:`_advance_routes`)."""
        dt = self.dt
        p = self._patrol
        arrived = self._none_arrived
        if p.stop > p.start:
            delta = self._targets[p] - self.shapes[p, :2]
            dist = np.hypot(delta[:, 0], delta[:, 1])
            speed = self._speed[p]
            arrive = dist <= speed * dt
            if arrive.any():
                # Land on the waypoint this tick; once landed, aim at the next one (step).
                scale = np.where(arrive, 1.0 / dt, speed / np.maximum(dist, 1e-12))
                self.velocity[p] = delta * scale[:, None]
                arrived = np.flatnonzero(arrive) + p.start
            else:
                self.velocity[p] = delta * (speed / dist)[:, None]
        w = self._walkers
        if w.stop > w.start:
            cfg = self.config
            noise = self.rng.standard_normal((2, w.stop - w.start))
            noise *= self._sqrt_dt
            turn = self._turn_rate[w]
            turn += cfg.turn_noise * noise[0]
            np.clip(turn, -cfg.turn_rate_max, cfg.turn_rate_max, out=turn)
            heading = self._heading[w]
            heading += turn * dt
            speed = self._speed[w]
            speed += cfg.speed_noise * noise[1]
            np.clip(speed, cfg.speed_range[0], cfg.speed_range[1], out=speed)
            # math.cos and math.sin are the C library's, as in raycast.c (numpy's may round differently).
            for k in range(w.start, w.stop):
                self.velocity[k, 0] = self._speed[k] * math.cos(self._heading[k])
                self.velocity[k, 1] = self._speed[k] * math.sin(self._heading[k])
        return arrived

    def _advance_routes(self, movers: np.ndarray) -> None:
        """Aim the patrol ``movers`` that landed on their waypoint this tick at the next one.

        Only once the landing move is made: one blocked on the way in turns back along its route
        (:meth:`_turn_along_route`) instead of waiting before the waypoint for as long as it is blocked.
        """
        for k in movers:
            self._advance_route(k, self._direction[k])

    def _advance_route(self, k: int, direction: int) -> None:
        """Aim mover ``k`` at the next waypoint of its route, going ``direction`` (+1 or -1)."""
        route = self.routes[k]
        points = route.shape[0]
        index = self._target_index[k] + direction
        if self.config.patrol_loop:
            index %= points
        elif not 0 <= index < points:
            direction = -direction
            index = self._target_index[k] + direction
        self._target_index[k] = index
        self._direction[k] = direction
        self._targets[k] = route[index]

    def _turn(self, movers: np.ndarray) -> None:
        """Blocked movers in turn (each sees the moves decided before it) slide along the one free axis,
        if there is one, and reflect the blocked velocity components (both when only the diagonal move
        is blocked); then patrol movers turn back along their route."""
        dt = self.dt
        current = self.shapes[:, :2]
        for k in movers:
            one = np.array([k])
            only_x = current[one].copy()
            only_x[0, 0] += self.velocity[k, 0] * dt
            only_y = current[one].copy()
            only_y[0, 1] += self.velocity[k, 1] * dt
            blocked_x = bool(self._conflicts(one, only_x, current)[0][0])
            blocked_y = bool(self._conflicts(one, only_y, current)[0][0])
            if blocked_x and not blocked_y:
                current[k, 1] = only_y[0, 1]
            elif blocked_y and not blocked_x:
                current[k, 0] = only_x[0, 0]
            neither = not (blocked_x or blocked_y)
            if blocked_x or neither:
                self.velocity[k, 0] = -self.velocity[k, 0]
            if blocked_y or neither:
                self.velocity[k, 1] = -self.velocity[k, 1]
        self._turn_along_route(movers)

    def _turn_along_route(self, movers: np.ndarray) -> None:
        """After the reflection: patrol movers turn back along their route, walkers take the new heading."""
        for k in movers:
            if self.motions[k] == _PATROL:
                # Back to the waypoint it came from, and on along the route the other way.
                self._target_index[k] -= self._direction[k]
                if self.config.patrol_loop:
                    self._target_index[k] %= self.routes[k].shape[0]
                self._direction[k] = -self._direction[k]
                self._targets[k] = self.routes[k][self._target_index[k]]
            elif self.motions[k] == _WALK:
                self._heading[k] = math.atan2(self.velocity[k, 1], self.velocity[k, 0])

    def _closer_to_robot(self, movers: np.ndarray, xy: np.ndarray) -> np.ndarray:
        """Per mover: is its box nearer the robot's centre at ``xy`` than where it is now?"""
        # The same operations as raycast.c's box_point_d2.
        robot = self._discs[-1]
        half = self._half[movers]

        def d2(at: np.ndarray) -> np.ndarray:
            dx = np.maximum(np.abs(at[:, 0] - robot[0]) - half[:, 0], 0.0)
            dy = np.maximum(np.abs(at[:, 1] - robot[1]) - half[:, 1], 0.0)
            return dx * dx + dy * dy

        return d2(xy) < d2(self.shapes[movers, :2])

    def _conflicts(self, movers: np.ndarray, xy: np.ndarray, others: np.ndarray,
                   static: bool = True) -> Tuple[np.ndarray, np.ndarray]:
        """Per mover at ``xy``: does it overlap the robot or another mover at ``others`` (rows ``j``
        and ``j + n`` are mover ``j``), or (``static``) leave its region or overlap a keep-out disc,
        a wall or a box?  Also returns the overlaps with the robot alone."""
        half = self._half[movers]
        radius = self._radius[movers]
        discs = self._discs if static else self._discs[-1:]
        hits = _pair_hits(xy, half, radius, discs[:, :2], self._disc_half[: discs.shape[0]], discs[:, 2])
        if self._robot_seen:
            hits[:, -1] &= self._closer_to_robot(movers, xy)
        robot_hit = hits[:, -1]
        bad = hits.any(axis=1)
        repeat = others.shape[0] // self.count
        pairs = _pair_hits(xy, half, radius, others, np.tile(self._half, (repeat, 1)), np.tile(self._radius, repeat))
        rows = np.arange(movers.size)
        for r in range(repeat):
            pairs[rows, movers + r * self.count] = False  # not with itself
        bad |= pairs.any(axis=1)
        if static:
            ext_x = half[:, 0] + radius
            ext_y = half[:, 1] + radius
            xmin, ymin, xmax, ymax = self.region
            bad |= (xy[:, 0] - ext_x < xmin) | (xy[:, 0] + ext_x > xmax) | (xy[:, 1] - ext_y < ymin) | (
                xy[:, 1] + ext_y > ymax)
            for j in np.flatnonzero(~bad & self.static.maybe_hit(xy, self._reach[movers])):
                if self.static.hits(xy[j, 0], xy[j, 1], half[j, 0], half[j, 1], radius[j]):
                    bad[j] = True
        return bad, robot_hit
