"""A classical baseline: the dynamic window approach (Fox, Burgard and Thrun 1997), on the agents' inputs.

It sees what the agents see and no map: the laser scan of the current step (``info['scan']``, the
very scan the env turned into the state) and, from the state vector, the goal's distance and angle
and the measured (v, omega).

Each step it

1. picks a *heading target*: the goal's direction if a corridor as wide as the robot (plus
   ``corridor_margin``) is free of scan points towards it for ``lookahead`` m (or up to the goal),
   else the free corridor it chose on the last step, else the free one closest to the goal's
   direction.  This keeps a purely reactive DWA from stalling in front of an obstacle that sits
   between it and the goal, or swinging between two gaps;
2. samples (v, omega) inside the robot's limits and the window its accelerations reach in one
   control period, and rolls each pair out as an arc for ``horizon`` s;
3. drops arcs that come closer than ``safety_margin`` to a scan point (unless they keep the
   current clearance: turning on the spot is always allowed for a circular base) and scores the rest::

    score = heading_weight * (1 - |target bearing error at the arc's end| / pi)
          + progress_weight * (closest approach to the target gained along the arc) / (v_max * horizon)
          + clearance_weight * min(clearance, clearance_cap) / clearance_cap
          + velocity_weight * v / v_max

The best pair is returned as an action in [-1, 1]^2, the inverse of
:func:`drl_nav.env.action_to_velocity`.  When no corridor is free within the laser's view it turns
on the spot (towards the last chosen corridor or the goal's side, then always the same way) until
one opens.  The defaults were tuned on the ``train`` world only (84 % of 50 episodes reach the goal).
"""
from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import Any, Mapping, Optional, Tuple

import numpy as np

from ..env.config import EnvConfig
from ..env.state import ANGLE, ANGULAR_VELOCITY, DISTANCE, LINEAR_VELOCITY
from ..sim.config import RobotConfig, SimConfig


@dataclass(frozen=True)
class DWAConfig:
    """Sampling, rollout and scoring of the dynamic window planner (defaults tuned on ``train``)."""

    horizon: float = 1.5
    """Length of each rolled-out arc, s."""
    rollout_dt: float = 0.1
    """Time between the checked points of an arc, s."""
    v_samples: int = 7
    """Linear velocities sampled across the window."""
    omega_samples: int = 15
    """Angular velocities sampled across the window."""
    control_period: float = SimConfig.control_period
    """Time one command lasts, s: the window is what the accelerations reach in it."""
    max_lin_accel: float = 3.0
    """Linear acceleration the window allows, m/s^2."""
    max_ang_accel: float = 6.0
    """Angular acceleration the window allows, rad/s^2."""
    robot_radius: float = RobotConfig.radius
    """Footprint radius used to turn point distances into clearances, m."""
    safety_margin: float = 0.1
    """Smallest clearance an arc may reach, m (unless it keeps the current clearance)."""
    clearance_cap: float = 1.0
    """Clearance above which the clearance term no longer grows, m."""
    lookahead: float = 2.0
    """Length of the corridor that must be free for a heading target, m."""
    corridor_margin: float = 0.1
    """Extra half-width of that corridor beyond the footprint radius, m."""
    direction_step_deg: float = 2.0
    """Spacing of the candidate heading directions inside the laser's field of view, degrees."""
    heading_weight: float = 1.0
    """Weight of facing the heading target at the arc's end."""
    progress_weight: float = 1.0
    """Weight of the distance to the heading target gained along the arc."""
    clearance_weight: float = 0.3
    """Weight of the arc's clearance."""
    velocity_weight: float = 0.2
    """Weight of the forward speed."""
    target_reached_distance: float = EnvConfig.goal_tolerance
    """An arc that passes this close to the heading target gets the full heading score, m."""

    def __post_init__(self) -> None:
        for name, value in dataclasses.asdict(self).items():
            if isinstance(value, bool) or not math.isfinite(value):
                raise ValueError("DWAConfig.%s must be a finite number, got %r" % (name, value))
        for name in ("horizon", "rollout_dt", "control_period", "lookahead", "max_lin_accel", "max_ang_accel",
                     "clearance_cap", "direction_step_deg"):
            if not getattr(self, name) > 0:
                raise ValueError("DWAConfig.%s must be positive, got %r" % (name, getattr(self, name)))
        for name in ("robot_radius", "safety_margin", "corridor_margin", "target_reached_distance"):
            if getattr(self, name) < 0:
                raise ValueError("DWAConfig.%s must be >= 0, got %r" % (name, getattr(self, name)))
        if round(self.horizon / self.rollout_dt) < 1:
            raise ValueError("DWAConfig.horizon (%r s) must be at least about one rollout_dt (%r s)"
                             % (self.horizon, self.rollout_dt))
        for name in ("v_samples", "omega_samples"):
            value = getattr(self, name)
            if not isinstance(value, numbers.Integral) or value < 2:
                raise ValueError("DWAConfig.%s must be an integer >= 2, got %r" % (name, value))


def scan_points(scan: Any) -> np.ndarray:
    """(M, 2) scan returns in the robot frame, m (laser at the centre, x forward, y left).

    REP 117: ``+inf`` (nothing in range) and ``nan`` (dropped beam) give no point; ``-inf``
    (closer than ``range_min``) is placed at ``range_min``.  Finite values outside
    [``range_min``, ``range_max``] are invalid by LaserScan's definition (older drivers send 0 for
    "no reading") and give no point either, as :func:`drl_nav.env.sectors.clean_ranges` ignores them.
    """
    ranges = np.asarray(scan.ranges, dtype=np.float64)
    range_min = float(getattr(scan, "range_min", 0.0))
    angles = scan.angle_min + scan.angle_increment * np.arange(ranges.size)
    ranges = np.where(np.isneginf(ranges), range_min, ranges)
    with np.errstate(invalid="ignore"):
        keep = np.isfinite(ranges) & (ranges >= range_min) & (ranges <= float(scan.range_max))
    r, a = ranges[keep], angles[keep]
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


def rollout_arcs(v: np.ndarray, omega: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(S, K, 3) poses (x, y, yaw) at ``times`` of arcs from the origin at constant (v, omega) each."""
    v = v[:, None]
    w = omega[:, None]
    t = times[None, :]
    yaw = w * t
    straight = np.abs(w) < 1e-6
    safe_w = np.where(straight, 1.0, w)
    x = np.where(straight, v * t, v / safe_w * np.sin(yaw))
    y = np.where(straight, 0.0, v / safe_w * (1.0 - np.cos(yaw)))
    return np.stack([x, y, yaw], axis=2)


def free_corridors(points: np.ndarray, directions: np.ndarray, length: float, half_width: float) -> np.ndarray:
    """(N,) True where the corridor of ``half_width`` m from the origin along a direction is free for ``length`` m.

    A scan point blocks a corridor when it lies ahead of the origin, at most ``length`` + ``half_width``
    along it and less than ``half_width`` to its side.
    """
    if points.shape[0] == 0:
        return np.ones(directions.shape[0], dtype=bool)
    ux, uy = np.cos(directions)[:, None], np.sin(directions)[:, None]
    along = ux * points[None, :, 0] + uy * points[None, :, 1]
    side = np.abs(ux * points[None, :, 1] - uy * points[None, :, 0])
    blocking = (along > 0.0) & (along < length + half_width) & (side < half_width)
    return ~blocking.any(axis=1)


class DWAPolicy:
    """The dynamic window planner behind the :class:`~drl_nav.eval.episodes.policies.Policy` protocol."""

    kind = "dwa"

    def __init__(self, config: DWAConfig = None, env_config: EnvConfig = None, name: str = "dwa") -> None:
        self.config = config or DWAConfig()
        self.env_config = env_config or EnvConfig()
        self.name = name
        c = self.config
        self._times = np.arange(1, int(round(c.horizon / c.rollout_dt)) + 1) * c.rollout_dt
        self.last_choice: Optional[np.ndarray] = None
        """(v, omega) of the last action, m/s and rad/s."""
        self.last_target: Optional[float] = None
        """Bearing of the last heading target, rad (None: no corridor was free)."""
        self._turn_sign = 0.0
        self._target_offset: Optional[float] = None

    def reset(self) -> None:
        self.last_choice = None
        self.last_target = None
        self._turn_sign = 0.0
        self._target_offset = None

    def act(self, obs: np.ndarray, info: Mapping[str, Any]) -> np.ndarray:
        scan = info.get("scan")
        if scan is None:
            raise KeyError("DWAPolicy needs info['scan'] (run it through drl_nav.eval.episodes.runner.run_episode)")
        # A LaserScan may sweep clockwise (negative increment, angle_min > angle_max).
        fov = (min(scan.angle_min, scan.angle_max), max(scan.angle_min, scan.angle_max))
        v, omega = self.plan(obs, scan_points(scan), fov)
        self.last_choice = np.array([v, omega])
        return self.velocity_to_action(v, omega)

    def velocity_to_action(self, v: float, omega: float) -> np.ndarray:
        """Inverse of ``action_to_velocity``: a0 = 2 v / v_max - 1, a1 = omega / omega_max."""
        e = self.env_config
        return np.clip(np.array([2.0 * v / e.v_max - 1.0, omega / e.omega_max]), -1.0, 1.0)

    def heading_target(self, obstacles: np.ndarray, distance: float, bearing: float,
                       fov: Tuple[float, float]) -> Optional[float]:
        """Bearing (rad) of the corridor to head for, or None when none is free.

        The goal's own corridor when it is free; else the free corridor nearest the one chosen on the
        last step (carried over as an offset from the goal's bearing, which turns with the robot), so
        that the robot does not swing between two gaps; else the free corridor nearest the goal's bearing.
        """
        c = self.config
        step = math.radians(c.direction_step_deg)
        directions = np.arange(fov[0], fov[1] + 1e-9, step)
        goal_in_view = fov[0] <= bearing <= fov[1]
        if goal_in_view:
            directions = np.append(directions, bearing)
        length = min(c.lookahead, distance)
        free = free_corridors(obstacles, directions, length, c.robot_radius + c.corridor_margin)
        if goal_in_view and free[-1]:
            self._target_offset = 0.0
            return bearing
        if not free.any():
            return None  # the last choice stays remembered: the robot turns back towards it
        candidates = directions[free]
        chosen = None
        if self._target_offset is not None and self._target_offset != 0.0:
            previous = bearing + self._target_offset
            nearest = candidates[np.argmin(np.abs(candidates - previous))]
            if abs(nearest - previous) <= 1.5 * step:
                chosen = float(nearest)
        if chosen is None:
            chosen = float(candidates[np.argmin(np.abs(candidates - bearing))])
        self._target_offset = chosen - bearing
        return chosen

    def plan(self, obs: np.ndarray, obstacles: np.ndarray,
             fov: Tuple[float, float] = (-math.pi / 2, math.pi / 2)) -> Tuple[float, float]:
        """The best (v, omega), m/s and rad/s, for state ``obs``, scan points (robot frame, m) and laser FOV (rad)."""
        c, e = self.config, self.env_config
        obs = np.asarray(obs, dtype=np.float64)
        distance = float(obs[DISTANCE]) * e.goal_distance_scale
        bearing = float(obs[ANGLE]) * 2.0 * math.pi - math.pi
        v_now = float(obs[LINEAR_VELOCITY]) * e.v_max
        omega_now = (2.0 * float(obs[ANGULAR_VELOCITY]) - 1.0) * e.omega_max

        target_bearing = self.heading_target(obstacles, distance, bearing, fov)
        self.last_target = target_bearing
        if target_bearing is None:
            # Nothing free in view: turn on the spot until a corridor opens, towards the last chosen
            # corridor (else the goal's side) and then always the same way, so as not to swing back and forth.
            if self._turn_sign == 0.0:
                remembered = bearing if self._target_offset is None else bearing + self._target_offset
                self._turn_sign = 1.0 if remembered >= 0.0 else -1.0
            return 0.0, self._turn_sign * e.omega_max
        self._turn_sign = 0.0
        reach = min(c.lookahead, distance)
        target = np.array([reach * math.cos(target_bearing), reach * math.sin(target_bearing)])

        # The dynamic window: velocities reachable within one control period, inside the limits.
        dv, dw = c.max_lin_accel * c.control_period, c.max_ang_accel * c.control_period
        # No slowing down for the goal: the env's goal test checks the whole path of each step.
        v_lo, v_hi = max(0.0, v_now - dv), min(e.v_max, v_now + dv)
        w_lo, w_hi = max(-e.omega_max, omega_now - dw), min(e.omega_max, omega_now + dw)
        vs, ws = np.meshgrid(np.linspace(v_lo, v_hi, c.v_samples), np.linspace(w_lo, w_hi, c.omega_samples))
        vs, ws = vs.ravel(), ws.ravel()

        arcs = rollout_arcs(vs, ws, self._times)
        clearance = self._arc_clearance(arcs, obstacles)
        current = self._point_clearance(obstacles)
        admissible = (clearance >= c.safety_margin) | (clearance >= current - 1e-6)
        if not admissible.any():
            return 0.0, math.copysign(e.omega_max, target_bearing)

        end = arcs[:, -1, :]
        to_target = np.arctan2(target[1] - end[:, 1], target[0] - end[:, 0]) - end[:, 2]
        heading = 1.0 - np.abs((to_target + np.pi) % (2.0 * np.pi) - np.pi) / np.pi
        # Progress is the closest approach along the arc, so that passing through the target is not penalised.
        closest = np.hypot(target[0] - arcs[:, :, 0], target[1] - arcs[:, :, 1]).min(axis=1)
        closest = np.minimum(closest, reach)
        heading[closest <= c.target_reached_distance] = 1.0
        progress = (reach - closest) / (e.v_max * c.horizon)
        clear_term = np.clip(clearance, 0.0, c.clearance_cap) / c.clearance_cap
        score = (c.heading_weight * heading + c.progress_weight * progress
                 + c.clearance_weight * clear_term + c.velocity_weight * vs / e.v_max)
        score[~admissible] = -np.inf
        best = int(np.argmax(score))
        return float(vs[best]), float(ws[best])

    def _arc_clearance(self, arcs: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
        """(S,) smallest footprint clearance along each arc, m (``inf`` with no scan points)."""
        c = self.config
        if obstacles.shape[0] == 0:
            return np.full(arcs.shape[0], np.inf)
        reach = self.env_config.v_max * c.horizon + c.robot_radius + c.clearance_cap
        near = obstacles[np.hypot(obstacles[:, 0], obstacles[:, 1]) <= reach]
        if near.shape[0] == 0:
            # Every point is farther than any arc can bring the footprint within clearance_cap of.
            return np.full(arcs.shape[0], c.clearance_cap)
        points = arcs[:, :, :2].reshape(-1, 2)
        # Squared distances of every arc point to every scan point, |p|^2 + |o|^2 - 2 p.o, as one matrix product.
        squared = (points * points).sum(axis=1)[:, None] + (near * near).sum(axis=1)[None, :] - 2.0 * points @ near.T
        nearest = np.sqrt(np.maximum(squared.min(axis=1), 0.0)).reshape(arcs.shape[0], arcs.shape[1])
        along = nearest.min(axis=1) - c.robot_radius
        return np.minimum(along, self._point_clearance(near))

    def _point_clearance(self, obstacles: np.ndarray) -> float:
        """Footprint clearance at the current position, m."""
        if obstacles.shape[0] == 0:
            return math.inf
        return float(np.hypot(obstacles[:, 0], obstacles[:, 1]).min()) - self.config.robot_radius
