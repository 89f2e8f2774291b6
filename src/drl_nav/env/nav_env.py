"""NavEnv: the simulator and the shared per-step logic behind a Gymnasium-style interface.

No gymnasium dependency: ``reset(seed) -> (obs, info)`` and
``step(action) -> (obs, reward, terminated, truncated, info)`` with the same meanings.
Observations are float32 vectors of :attr:`NavEnv.observation_size` (24) values in [0, 1];
actions are :attr:`NavEnv.action_size` (2) values in [-1, 1] (see
:func:`drl_nav.env.action_to_velocity`).
"""
from __future__ import annotations

from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

from ..config import ConfigError
from ..sim import SimConfig, Simulator, Twist2D, World
from .action import ACTION_SIZE, action_to_velocity
from .config import EnvConfig
from .global_path import GlobalPath, GlobalPathConfig
from .overrides import apply_overrides
from .state import state_size
from .tracker import OUTCOME_RUNNING, EpisodeFinishedError, EpisodeTracker, StepResult


class NavEnv:
    """One robot in one world; episodes are drawn by the world's scenario.

    Seeding: the simulator owns one ``numpy.random.Generator`` (starts, goals, boxes, laser noise
    and dropout), created from ``seed``.  ``reset(seed)`` reseeds it; ``reset()`` continues its
    stream, so an env built with seed S yields the same sequence of episodes every time.
    ``seed=None`` draws fresh OS entropy (not reproducible).
    """

    action_size = ACTION_SIZE

    def __init__(self, world: World, config: EnvConfig = None, sim_config: SimConfig = None,
                 seed: Optional[int] = 0, global_path: Optional[GlobalPathConfig] = None) -> None:
        self.world = world
        self.global_path_config = global_path
        """With a config, every episode's state points at a global route's waypoint on the world's static map
        (:mod:`drl_nav.env.global_path`) instead of at the goal; None: at the goal, as in the paper."""
        self.global_path: Optional[GlobalPath] = None
        """The current episode's route (with ``global_path_config``), else None."""
        self.config = config or EnvConfig()
        self.sim_config = sim_config or SimConfig()
        robot = self.sim_config.robot
        if self.config.v_max > robot.v_max or self.config.omega_max > robot.omega_max:
            raise ConfigError(
                "EnvConfig v_max/omega_max (%g m/s, %g rad/s) exceed the robot's limits (%g m/s, %g rad/s); "
                "pass v_max=/omega_max= to NavEnv.from_world to set both"
                % (self.config.v_max, self.config.omega_max, robot.v_max, robot.omega_max)
            )
        limit = self.config.max_steps
        self.max_steps = limit if limit is not None else world.scenario.max_steps
        self.simulator = Simulator(world, self.sim_config, np.random.default_rng(seed))
        self.tracker = EpisodeTracker(self.config, self.max_steps)
        self.observation_size = state_size(self.config)

    @classmethod
    def from_world(cls, world: Union[str, World], seed: Optional[int] = 0, config: EnvConfig = None,
                   sim_config: SimConfig = None, global_path: Optional[GlobalPathConfig] = None,
                   **overrides: Any) -> NavEnv:
        """An env on a shipped world's name or a world YAML path (or a loaded :class:`World`).

        ``overrides`` set fields of the env or simulator configs by name, e.g. ``max_steps=50``,
        ``goal_tolerance=0.2``, ``noise_std=0.05``, ``dropout=0.05`` (see
        :func:`drl_nav.env.overrides.apply_overrides`); an unknown key is an error.
        """
        loaded = world if isinstance(world, World) else World.load(world)
        env_config, sim = apply_overrides(config or EnvConfig(), sim_config or SimConfig(), overrides)
        return cls(loaded, env_config, sim, seed=seed, global_path=global_path)

    def reset(self, seed: Optional[int] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Start an episode (reseeding first if ``seed`` is given); returns the state and info."""
        episode = self.simulator.reset(seed)
        sim = self.simulator
        scan = sim.scan()
        waypoint = None
        if self.global_path_config is not None:
            self.global_path = GlobalPath.for_episode(
                self.world.grid, (episode.start.x, episode.start.y), episode.goal, self.sim_config.robot.radius,
                self.global_path_config)
            waypoint = self.global_path.guide
        state = self.tracker.reset(scan, sim.pose, sim.twist, episode.goal, waypoint)
        info = self._info(OUTCOME_RUNNING)
        info.update(start=episode.start, seed=seed, boxes=episode.boxes, action_valid=True,
                    velocity=Twist2D(0.0, 0.0), scan=scan)
        return state, info

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """Apply ``action`` (2 values in [-1, 1], clipped) for one control period (``SimConfig.control_period``)."""
        if self.tracker.done:
            raise EpisodeFinishedError(
                "episode is not running (outcome %s); call reset() first" % self.tracker.outcome
            )
        command = action_to_velocity(action, self.config)
        sim = self.simulator
        touched = sim.step_control(command.v, command.omega)
        scan = sim.scan()  # one scan per step: a second call would draw new sensor noise
        result = self.tracker.step(scan, sim.pose, sim.twist, touched)
        info = self._info(result.outcome, result)
        info.update(action_valid=command.valid, velocity=sim.command, scan=scan)
        return result.state, result.reward, result.terminated, result.truncated, info

    @property
    def episode(self):
        """The current :class:`drl_nav.sim.Episode` (start, goal, boxes), or None before a reset."""
        return self.simulator.episode

    def _info(self, outcome: str, result: StepResult = None) -> Dict[str, Any]:
        sim = self.simulator
        tracker = self.tracker
        info: Dict[str, Any] = {
            "outcome": outcome,
            "pose": sim.pose,
            "twist": sim.twist,
            "goal": tracker.goal,
            "step": tracker.steps,
            "path_length": tracker.path_length,
            "episode_return": tracker.episode_return,
            "episode": sim.episode_count,
            "sim_time": sim.time,
        }
        if result is not None:
            info.update(distance_to_goal=result.distance_to_goal, angle_to_goal=result.angle_to_goal,
                        min_sector_range=result.min_sector_range, collided=result.collided,
                        reached_goal=result.reached_goal)
        else:
            info["distance_to_goal"] = sim.distance_to_goal()
        return info
