"""The Stage-like simulator: one differential-drive robot, a 2D laser, an occupancy map.

Pure numpy and OpenCV; no ROS.  The world node and the in-process ``NavEnv``
both drive this class, so both paths see identical physics.
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, replace
from typing import List, Optional, Tuple

import numpy as np

from ..config import UserError
from .config import SimConfig
from .geometry import disc_clearance, distance_to_blocked, inflate, rasterise_boxes, same_component
from .mover_config import MoverPlacementError, MoverState
from .mover_placement import place_movers
from .movers import MovingObstacles, StaticObstacles
from .occupancy import OCCUPIED, OccupancyGrid
from .raycast import RayCaster
from .types import Box, Pose2D, Scan, Twist2D
from .world import World


class ResetError(UserError, RuntimeError):
    """No valid start, goal and boxes could be drawn; the message names the world."""


@dataclass(frozen=True)
class Episode:
    """What a reset drew: start pose, goal point (m), the episode's boxes and its movers at the start."""

    start: Pose2D
    goal: Tuple[float, float]
    boxes: Tuple[Box, ...]
    seed: Optional[int]
    movers: Tuple[MoverState, ...] = ()


def wrap_angle(angle: float) -> float:
    """Wrap an angle to [-pi, pi), rad."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class Simulator:
    """Ticks a unicycle robot on a map and casts laser scans.

    ``rng`` is the simulator's own seeded generator: resets (start, goal, boxes)
    and sensor noise draw from it, so one seed gives one sequence of episodes.
    A scenario with movers gives them a generator of their own, spawned from the same
    seed, so that they leave that sequence unchanged.
    """

    def __init__(self, world: World, config: SimConfig = None, rng: np.random.Generator = None) -> None:
        self.world = world
        self.config = config or SimConfig()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        grid = world.grid
        self._static_blocked = grid.blocked.copy()
        self._origin_xy = (grid.origin[0], grid.origin[1])
        laser = self.config.laser
        half = math.radians(laser.fov_deg) / 2.0
        # A full ring must not put two beams at +-pi; a partial fan includes both ends.
        full_ring = laser.fov_deg >= 360.0
        self.beam_angles = np.linspace(-half, half, laser.beams, endpoint=not full_ring)
        self._caster = RayCaster(
            self._static_blocked, grid.resolution, self._origin_xy, self.beam_angles, laser.range_max
        )
        self.blocked = self._static_blocked
        self.episode: Optional[Episode] = None
        self.pose = Pose2D(0.0, 0.0, 0.0)
        self.twist = Twist2D(0.0, 0.0)
        self.command = Twist2D(0.0, 0.0)
        self.in_contact = False
        self.ticks = 0
        self.episode_count = 0
        self._check_fixed_points()
        self.movers: Optional[MovingObstacles] = None
        """The episode's moving obstacles; None in a world without them."""
        self._movers_rng: Optional[np.random.Generator] = None
        if self.world.scenario.movers.count > 0:
            self._movers_rng = np.random.default_rng(_first_child_seed(self.rng))

    # ------------------------------------------------------------------ episodes
    @property
    def time(self) -> float:
        """Sim time since construction, s."""
        return self.ticks * self.config.dt

    def reset(self, seed: Optional[int] = None) -> Episode:
        """Start a new episode: draw start, goal and boxes (from ``seed``, or the running stream)."""
        if seed is not None:
            self.rng = np.random.default_rng(seed)
            if self._movers_rng is not None:
                # The child a generator built from this seed spawns first: as at construction.
                self._movers_rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
        episode = self._draw_episode(seed)
        self.blocked = rasterise_boxes(self._static_blocked, self.world.grid.resolution, self._origin_xy, episode.boxes)
        self._caster.set_grid(self.blocked)
        self._set_near_field()
        if self._movers_rng is not None:
            self.movers = self._place_movers(episode)
            episode = replace(episode, movers=self.movers.states())
        self.episode = episode
        self.pose = episode.start
        self.twist = Twist2D(0.0, 0.0)
        self.command = Twist2D(0.0, 0.0)
        self.in_contact = False
        self.episode_count += 1
        # A reset takes one tick of sim time, so an episode's first scan has a stamp of its own.
        self.ticks += 1
        return episode

    def _draw_episode(self, seed: Optional[int]) -> Episode:
        scenario = self.world.scenario
        robot = self.config.robot
        res = self.world.grid.resolution
        need = robot.radius + self.config.spawn_margin
        width_m, height_m = self.world.grid.size_m
        whole = (self._origin_xy[0], self._origin_xy[1], self._origin_xy[0] + width_m, self._origin_xy[1] + height_m)
        for _ in range(self.config.max_reset_tries):
            if scenario.start is not None:
                start = Pose2D(*(float(v) for v in scenario.start))
            else:
                x, y = self._uniform(scenario.spawn_region or whole)
                start = Pose2D(x, y, float(self.rng.uniform(-math.pi, math.pi)))
            if scenario.goal is not None:
                goal = (float(scenario.goal[0]), float(scenario.goal[1]))
            else:
                goal = self._uniform(scenario.goal_region or whole)
            if scenario.start is None or scenario.goal is None:
                if math.hypot(goal[0] - start.x, goal[1] - start.y) < scenario.min_goal_distance:
                    continue
            if not self._is_clear(self._static_blocked, start.x, start.y, need):
                continue
            if not self._is_clear(self._static_blocked, goal[0], goal[1], need):
                continue
            boxes = self._draw_boxes(start, goal, whole)
            if boxes is None:
                continue
            blocked = rasterise_boxes(self._static_blocked, res, self._origin_xy, boxes)
            start_clear = self._is_clear(blocked, start.x, start.y, need)
            if not (start_clear and self._is_clear(blocked, goal[0], goal[1], need)):
                continue
            if self._reachable(blocked, start, goal):
                return Episode(start=start, goal=goal, boxes=tuple(boxes), seed=seed)
        raise ResetError(
            "world '%s' (%s): no valid, reachable start/goal/boxes in %d tries; check its scenario regions"
            % (self.world.name, self.world.path, self.config.max_reset_tries)
        )

    def _check_fixed_points(self) -> None:
        """Raise :class:`ResetError` naming the key when a fixed start or goal leaves the robot no room, or
        fixed ones with no boxes are not connected (no reset could ever succeed)."""
        scenario = self.world.scenario
        need = self.config.robot.radius + self.config.spawn_margin
        for key, point in (("start", scenario.start), ("goal", scenario.goal)):
            if point is not None and not self._is_clear(self._static_blocked, point[0], point[1], need):
                raise ResetError(
                    "world '%s' (%s): key 'scenario.%s': (%g, %g) is closer than %.2f m to a wall (robot radius "
                    "%.2f m + spawn margin %.2f m)" % (self.world.name, self.world.path, key, point[0], point[1],
                                                        need, self.config.robot.radius, self.config.spawn_margin))
        if scenario.start is not None and scenario.goal is not None and scenario.boxes.count == 0:
            if not self._reachable(self._static_blocked, Pose2D(*scenario.start), scenario.goal):
                raise ResetError(
                    "world '%s' (%s): key 'scenario.goal': (%g, %g) cannot be reached from scenario.start (%g, %g) "
                    "by a robot of radius %.2f m" % (self.world.name, self.world.path, scenario.goal[0],
                                                     scenario.goal[1], scenario.start[0], scenario.start[1],
                                                     self.config.robot.radius))

    def _uniform(self, region) -> Tuple[float, float]:
        return (float(self.rng.uniform(region[0], region[2])), float(self.rng.uniform(region[1], region[3])))

    def _draw_boxes(self, start: Pose2D, goal, whole) -> Optional[List[Box]]:
        spec = self.world.scenario.boxes
        keep_out = self.config.robot.radius + spec.clearance
        region = spec.region or whole
        boxes = []
        for _ in range(spec.count):
            for _attempt in range(50):
                sx = float(self.rng.uniform(*spec.size_range))
                sy = float(self.rng.uniform(*spec.size_range))
                cx, cy = self._uniform(region)
                box = Box(cx, cy, sx, sy)
                clear_of_start = _point_box_distance(start.x, start.y, box) >= keep_out
                if clear_of_start and _point_box_distance(goal[0], goal[1], box) >= keep_out:
                    boxes.append(box)
                    break
            else:
                return None
        return boxes

    def _is_clear(self, blocked: np.ndarray, x: float, y: float, radius: float) -> bool:
        grid = self.world.grid
        return disc_clearance(blocked, grid.resolution, self._origin_xy, x, y, radius + grid.resolution) > radius

    def _reachable(self, blocked: np.ndarray, start: Pose2D, goal) -> bool:
        grid = self.world.grid
        free = ~inflate(blocked, self.config.robot.radius / grid.resolution)
        return same_component(free, grid.world_to_cell(start.x, start.y), grid.world_to_cell(goal[0], goal[1]))

    def _place_movers(self, episode: Episode) -> MovingObstacles:
        spec = self.world.scenario.movers
        grid = self.world.grid
        width_m, height_m = grid.size_m
        region = spec.region or (self._origin_xy[0], self._origin_xy[1],
                                 self._origin_xy[0] + width_m, self._origin_xy[1] + height_m)
        keep = self.config.robot.radius + spec.clearance
        keep_out = np.array([[episode.start.x, episode.start.y, keep], [episode.goal[0], episode.goal[1], keep]])
        static = StaticObstacles(self.blocked, grid.resolution, self._origin_xy, self._clearance_lb)
        try:
            return place_movers(spec, self._movers_rng, static, region, keep_out, self.config.dt)
        except MoverPlacementError as exc:
            raise ResetError("world '%s' (%s): %s" % (self.world.name, self.world.path, exc)) from exc

    def _set_near_field(self) -> None:
        """Per-cell lower bound of the distance to any blocked square, m (fast no-contact test)."""
        dist = distance_to_blocked(self.blocked)
        self._clearance_lb = (dist - math.sqrt(2.0)) * self.world.grid.resolution

    # ------------------------------------------------------------------ motion
    def set_command(self, v: float, omega: float) -> Twist2D:
        """Set the velocity command (m/s, rad/s), clipped to the robot's limits; NaN/inf stops the robot."""
        robot = self.config.robot
        if not (math.isfinite(v) and math.isfinite(omega)):
            v, omega = 0.0, 0.0
        v = min(max(float(v), robot.v_min), robot.v_max)
        omega = min(max(float(omega), -robot.omega_max), robot.omega_max)
        self.command = Twist2D(v, omega)
        return self.command

    def tick(self) -> None:
        """Advance one tick (1 / sim_rate s): integrate the unicycle, stall on contact."""
        dt = self.config.dt
        robot = self.config.robot
        v, omega = self.command.v, self.command.omega
        if robot.accel_limits:
            dv = robot.max_lin_accel * dt
            dw = robot.max_ang_accel * dt
            v = min(max(v, self.twist.v - dv), self.twist.v + dv)
            omega = min(max(omega, self.twist.omega - dw), self.twist.omega + dw)
        x, y, yaw = self.pose.x, self.pose.y, self.pose.yaw
        # Exact integration of a constant (v, omega) over the tick: an arc, or a line.
        if abs(omega) > 1e-9:
            new_yaw = yaw + omega * dt
            nx = x + v / omega * (math.sin(new_yaw) - math.sin(yaw))
            ny = y - v / omega * (math.cos(new_yaw) - math.cos(yaw))
        else:
            new_yaw = yaw
            nx = x + v * dt * math.cos(yaw)
            ny = y + v * dt * math.sin(yaw)
        self.ticks += 1
        if self.footprint_collides(nx, ny):
            # Stall: the base does not enter the obstacle; the contact flag is raised.
            self.in_contact = True
            self.twist = Twist2D(0.0, 0.0)
        else:
            self.in_contact = False
            self.pose = Pose2D(nx, ny, wrap_angle(new_yaw))
            self.twist = Twist2D(v, omega)
        if self.movers is not None:
            # Movers move after the robot and stop short of it; one that runs into it is a contact too.
            if self.movers.step(self.pose.x, self.pose.y, robot.radius):
                self.in_contact = True

    def step_control(self, v: float, omega: float) -> bool:
        """Apply a command for one control period; True if the base touched an obstacle during it."""
        self.set_command(v, omega)
        touched = False
        for _ in range(self.config.ticks_per_control):
            self.tick()
            touched = touched or self.in_contact
        return touched

    def footprint_collides(self, x: float, y: float) -> bool:
        """Exact test: does the circular footprint at (x, y) overlap a blocked cell or a mover?"""
        if self.movers is not None and self.movers.overlaps_disc(x, y, self.config.robot.radius):
            return True
        return self._footprint_hits_grid(x, y)

    def _footprint_hits_grid(self, x: float, y: float) -> bool:
        grid = self.world.grid
        radius = self.config.robot.radius
        row, col = grid.world_to_cell(x, y)
        if 0 <= row < grid.height and 0 <= col < grid.width and self._clearance_lb[row, col] > radius:
            return False
        return disc_clearance(self.blocked, grid.resolution, self._origin_xy, x, y, radius + grid.resolution) < radius

    # ------------------------------------------------------------------ sensing
    def scan(self) -> Scan:
        """A laser scan at the current pose, REP 117 values for no return, dropouts and too-close returns."""
        laser = self.config.laser
        ranges = self._caster.cast(self.pose.x, self.pose.y, self.pose.yaw)
        if self.movers is not None:
            self._caster.cast_shapes(self.pose.x, self.pose.y, self.pose.yaw, self.movers.shapes, ranges)
        if laser.noise_std > 0.0:
            hit = np.isfinite(ranges)
            ranges[hit] += self.rng.normal(0.0, laser.noise_std, int(hit.sum()))
            ranges[ranges > laser.range_max] = np.inf
        ranges[ranges < laser.range_min] = -np.inf
        if laser.dropout > 0.0:
            ranges[self.rng.random(ranges.size) < laser.dropout] = np.nan
        increment = float(self.beam_angles[1] - self.beam_angles[0])
        return Scan(
            angle_min=float(self.beam_angles[0]),
            angle_max=float(self.beam_angles[-1]),
            angle_increment=increment,
            range_min=laser.range_min,
            range_max=laser.range_max,
            ranges=ranges.astype(np.float32),
            scan_time=self.config.dt,
        )

    def mover_states(self) -> Tuple[MoverState, ...]:
        """The movers now (map frame); empty in a world without them."""
        return () if self.movers is None else self.movers.states()

    def occupancy_with_boxes(self) -> OccupancyGrid:
        """The map with this episode's boxes drawn in (not the movers), as ROS ``OccupancyGrid`` values."""
        grid = self.world.grid
        values = grid.values.copy()
        values[self.blocked & (values == 0)] = OCCUPIED
        return OccupancyGrid(values, grid.resolution, grid.origin)

    def distance_to_goal(self) -> float:
        """Straight-line distance from the robot to the goal, m."""
        goal = self.episode.goal
        return math.hypot(goal[0] - self.pose.x, goal[1] - self.pose.y)


def _first_child_seed(rng: np.random.Generator) -> np.random.SeedSequence:
    """The seed of the movers' generator: the next child of the seed sequence behind ``rng``.

    numpy >= 1.25 names that sequence ``bit_generator.seed_seq``, older numpy (Python 3.8's,
    ROS Noetic's) only ``_seed_seq``; a generator built from a bare state has none, and then
    the child is derived from that state, so that the movers stay deterministic either way.
    """
    bit_generator = rng.bit_generator
    seed_seq = getattr(bit_generator, "seed_seq", None)
    if seed_seq is None:
        seed_seq = getattr(bit_generator, "_seed_seq", None)
    if isinstance(seed_seq, np.random.SeedSequence):
        return seed_seq.spawn(1)[0]
    digest = hashlib.sha256(repr(bit_generator.state).encode()).digest()
    return np.random.SeedSequence(int.from_bytes(digest[:16], "little"))


def _point_box_distance(x: float, y: float, box: Box) -> float:
    xmin, ymin, xmax, ymax = box.bounds()
    dx = max(xmin - x, 0.0, x - xmax)
    dy = max(ymin - y, 0.0, y - ymax)
    return math.hypot(dx, dy)
