"""Run test episodes in-process (NavEnv) and turn each into an :class:`EpisodeRecord`."""
from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import numpy as np

from ...env.global_path import GlobalPathConfig
from ...env.nav_env import NavEnv
from ...env.recovery import RecoveryConfig, StuckRecovery
from ...sim.shortest_path import shortest_path_length
from ...sim.types import Scan
from ...sim.world import World
from ..metrics.clearance import min_footprint_clearance
from .protocol import EpisodeSpec
from .records import EpisodeRecord


class ScanTap:
    """Wraps a simulator's ``scan()`` to keep the scan the env last read.

    A second ``scan()`` call would cast again and, with sensor noise, draw new noise from the
    simulator's generator, changing the rest of the episode; the tap hands policies and bags the
    very scan the state was built from, and leaves the random stream untouched.
    """

    def __init__(self, scan_method: Any) -> None:
        self._scan = scan_method
        self.last: Optional[Scan] = None

    def __call__(self) -> Scan:
        self.last = self._scan()
        return self.last

    @classmethod
    def attach(cls, simulator: Any) -> ScanTap:
        """The tap on ``simulator`` (installed on first use)."""
        current = simulator.scan
        if isinstance(current, ScanTap):
            return current
        tap = cls(current)
        simulator.scan = tap
        return tap


class ShortestPaths:
    """Shortest-path lengths (m) of one world's episodes, cached by start, goal and boxes."""

    def __init__(self, world: World, robot_radius: float, goal_tolerance: float) -> None:
        self.world = world
        self.robot_radius = robot_radius
        self.goal_tolerance = goal_tolerance
        self._cache: Dict[Tuple, float] = {}

    def length(self, env: NavEnv) -> float:
        episode = env.episode
        key = (episode.start.x, episode.start.y, episode.goal, episode.boxes)
        if key not in self._cache:
            self._cache[key] = shortest_path_length(
                env.simulator.blocked, self.world.grid, self.robot_radius,
                (episode.start.x, episode.start.y), episode.goal, self.goal_tolerance)
        return self._cache[key]


def guided(global_path: Optional[GlobalPathConfig]) -> Dict[str, Any]:
    """The :class:`WorldEnvs` overrides that steer every episode along a global route on the world's map
    (:mod:`drl_nav.env.global_path`); none without a config."""
    return {} if global_path is None else {"global_path": global_path}


class WorldEnvs:
    """One NavEnv per sensor-noise setting of one world, built on first use."""

    def __init__(self, world: World, max_steps: Optional[int] = None,
                 overrides: Optional[Dict[str, Any]] = None) -> None:
        self.world = world
        self.max_steps = max_steps
        self.overrides = dict(overrides or {})
        """Further NavEnv overrides of every env (e.g. ``radius``: the robot's footprint, m)."""
        self._envs: Dict[Tuple[float, float], NavEnv] = {}
        probe = self.get(0.0, 0.0)
        self.shortest_paths = ShortestPaths(world, probe.sim_config.robot.radius, probe.config.goal_tolerance)

    def get(self, noise_std: float, dropout: float) -> NavEnv:
        key = (float(noise_std), float(dropout))
        if key not in self._envs:
            overrides: Dict[str, Any] = dict(self.overrides, noise_std=key[0], dropout=key[1])
            if self.max_steps is not None:
                overrides["max_steps"] = self.max_steps
            self._envs[key] = NavEnv.from_world(self.world, seed=0, **overrides)
        return self._envs[key]


def run_episode(envs: WorldEnvs, policy: Any, spec: EpisodeSpec, bag_path: Optional[str] = None,
                recovery: Optional[RecoveryConfig] = None) -> EpisodeRecord:
    """Play one episode of ``spec`` with ``policy`` (no exploration noise); optionally record a rosbag.

    With ``recovery``, a :class:`StuckRecovery` turns a stuck robot towards the goal (the policy still sees
    every state).

    The policy's info dict carries ``scan``, the scan of that step (see :class:`ScanTap`).
    """
    env = envs.get(spec.noise_std, spec.dropout)
    tap = ScanTap.attach(env.simulator)
    obs, info = env.reset(seed=spec.seed)
    info.setdefault("scan", tap.last)
    policy.reset()
    rescue = None if recovery is None else StuckRecovery(recovery, env.config)
    bag = None
    if bag_path is not None:
        from ..outputs.bags import EpisodeBagWriter  # rosbags is needed only when recording

        bag = EpisodeBagWriter(bag_path, episode=spec.index)  # not the env's count, which depends on scheduling
        bag.start(env, obs, info)
    xs, ys, omegas = [info["pose"].x], [info["pose"].y], []
    movers = env.simulator.movers
    mover_xy = None if movers is None else [movers.positions]
    try:
        while True:
            action = policy.act(obs, info)
            if rescue is not None:
                action = rescue.filter(obs, action)
            command_time = env.simulator.time
            obs, reward, terminated, truncated, info = env.step(action)
            info.setdefault("scan", tap.last)
            xs.append(info["pose"].x)
            ys.append(info["pose"].y)
            omegas.append(abs(info["velocity"].omega))
            if mover_xy is not None:
                mover_xy.append(movers.positions)
            if bag is not None:
                bag.step(env, command_time, obs, reward, terminated, truncated, info)
            if terminated or truncated:
                break
    finally:
        if bag is not None:
            bag.close()
    episode = env.episode
    xs_a, ys_a = np.asarray(xs), np.asarray(ys)
    return EpisodeRecord(
        agent=policy.name, world=envs.world.name, index=spec.index, seed=spec.seed, nominal=spec.nominal,
        noise_std=spec.noise_std, dropout=spec.dropout, outcome=info["outcome"], steps=int(info["step"]),
        episode_return=float(info["episode_return"]), path_length=float(info["path_length"]),
        shortest_path_length=envs.shortest_paths.length(env),
        mean_abs_omega=float(np.mean(omegas)) if omegas else 0.0,
        min_clearance=min_footprint_clearance(env.simulator.blocked, envs.world.grid,
                                              env.sim_config.robot.radius, xs_a, ys_a),
        start=(episode.start.x, episode.start.y, episode.start.yaw), goal=tuple(episode.goal),
        xs=xs_a, ys=ys_a, boxes=tuple(episode.boxes), bag=bag_path,
        movers=tuple(episode.movers), mover_xy=None if mover_xy is None else np.asarray(mover_xy),
        recoveries=0 if rescue is None else rescue.recoveries,
    )
