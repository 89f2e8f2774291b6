"""The ``gazebo_env`` node's logic without ROS: observations in, states, episode results and resets out.

:class:`GazeboEnvCore` is fed plain data by the node's callbacks (stamps in integer ns) and calls
back an :class:`EnvOutputs` (the node, or a recorder in the unit tests).  Per step it calls the
same :class:`drl_nav.env.EpisodeTracker` as :class:`drl_nav.env.NavEnv`, so the transitions match.

Episodes.  An episode starts at one paired observation, which gives the step-0 state (reward 0,
outcome ``running``), and each later observation that passes the control-period gate is one step.
It starts either

* from a world reset (``auto_reset``): the core asks for ``reset_world`` with the next seed of its
  schedule, and the episode starts at the first observation stamped at or after the stamp the
  service returned (the world publishes that observation before it answers, so it is usually
  buffered already), toward the goal the service returned; or
* from a goal message (``goal``, ``move_base_simple/goal``): when no episode runs, at the latest
  observation (stamped no earlier than the goal); while one runs, at the next observation, so a
  lockstep world, which answers each command with exactly one observation, keeps exactly one
  command in flight.  A goal stamped at or before the current episode's start is the world's own
  announcement of that episode's goal (or an old latched one) and is ignored.

Seeds.  The n-th reset (n = 1, 2, ...) uses ``episode_seeds[n - 1]`` while the list lasts, else
``first_seed`` for the first reset, and -1 (continue the world's RNG stream) after that.  With
``first_seed`` = the world's ``seed``, the episodes over ROS are those of
``NavEnv(world, seed=seed)`` reset again and again; with ``episode_seeds`` [s1, s2, ...] they are
those of ``NavEnv.reset(seed=s1)``, ``NavEnv.reset(seed=s2)``...
"""
from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Deque, Dict, List, NamedTuple, Optional, Tuple

from ..config import build_config
from ..env import OUTCOME_RUNNING, EnvConfig, EpisodeTracker
from ..env.global_path import GlobalPath, GlobalPathConfig
from ..env.state import goal_distance_and_angle
from ..sim.config import SimConfig
from .env_sync import NS_PER_S, ControlPeriodGate, Observation, ScanMonitor, StampPairer, odometry_problem


@dataclass
class GazeboEnvConfig:
    """The ``gazebo_env`` node's ``~params``."""

    world: str = ""
    """World (shipped name or YAML path) whose ``scenario.max_steps`` limits episodes when ``env.max_steps``
    is unset; empty: no world (a real robot), the scenario default applies."""
    auto_reset: bool = True
    """Call the world's ``reset_world`` service to start every episode; false on a real robot (goals
    then come from the ``goal`` / ``move_base_simple/goal`` topics)."""
    first_seed: int = -1
    """Seed of the first reset when ``episode_seeds`` is empty; -1 continues the world's RNG stream
    (env.launch passes its ``seed``, so the first episode is the world's seeded first episode)."""
    episode_seeds: List[int] = field(default_factory=list)
    """Seeds of the first resets, in order (evaluation); after the list, resets continue the stream (-1)."""
    max_episodes: int = 0
    """Stop resetting after this many finished episodes; 0: never stop."""
    wait_for_agent: bool = False
    """Hold the first reset until the agent announces on ``agent_ready`` that it can act, then call the
    world's ``unpause_physics`` (a paused world keeps its clock stopped until then); false: start as soon as
    the world's topics are connected (an agent started later misses the first steps)."""
    wait_for_subscribers: List[str] = field(default_factory=list)
    """Nodes (names relative to this node's namespace, e.g. ``recorder``) to wait for, with ``wait_for_agent``,
    until each is connected to every publisher of the topics it subscribes: a recorder then records the
    first episode whole. Waited for up to ``subscriber_timeout``."""
    subscriber_timeout: float = 15.0
    """Wall seconds to wait for ``wait_for_subscribers``; then the episodes start anyway (warned)."""
    use_contact: bool = True
    """Pair the ``contact`` topic into each step; false when there is none (then set
    ``env.laser_collision_range``)."""
    sync_tolerance: float = 0.0
    """Largest stamp difference of a paired scan and odometry, s; 0: equal stamps only (the simulator)."""
    control_period: float = SimConfig.control_period
    """Stamp time between two states, s (every 3rd scan of the 30 Hz realtime world); 0: every scan.
    The node takes it from ``robot_limits/control_period`` when that is set."""
    control_period_slack: float = 0.005
    """A scan counts as due from ``control_period`` minus this on, s (rounding, sensor jitter)."""
    max_odom_jump: float = 1.0
    """Largest believable move between two steps, m; a larger jump restarts the episode toward the
    same goal (warned); 0: no check."""
    reset_timeout: float = 5.0
    """Wall seconds to wait for a reset's first observation before resetting again with the same seed;
    0: wait forever."""
    map_frame: str = "map"
    """Frame of the goal marker, the path and NavState headers (odometry poses are taken as map poses)."""
    warn_period: float = 5.0
    """Wall seconds between two repeats of one warning."""
    viz_period: float = 0.2
    """Wall seconds between two updates of the path and the text marker (only while subscribed)."""
    text_marker: bool = True
    """Publish a text marker with episode, step, v and omega on ``status_marker``."""
    log_episodes: bool = True
    """Log each episode's start and end at INFO; false: at DEBUG (training: one line per epoch instead), which
    ``rosservice call /gazebo_env/set_logger_level rosout debug`` shows again."""
    env: Dict[str, Any] = field(default_factory=dict)
    """Overrides of :class:`drl_nav.env.EnvConfig` (``max_steps``, ``laser_collision_range``, ``reward``...)."""
    global_path: bool = False
    """Point the state's goal components at a waypoint on a global route over the ``map`` topic
    (:mod:`drl_nav.env.global_path`) instead of at the goal; the state stays the paper's 24 values."""
    global_path_config: Dict[str, Any] = field(default_factory=dict)
    """Overrides of :class:`drl_nav.env.global_path.GlobalPathConfig` (``lookahead``, ``obstacle_range``...)."""

    def __post_init__(self) -> None:
        for name in ("sync_tolerance", "control_period", "control_period_slack", "max_odom_jump",
                     "reset_timeout", "warn_period", "viz_period", "subscriber_timeout"):
            if getattr(self, name) < 0:
                raise ValueError("%s must be >= 0" % name)
        if self.max_episodes < 0:
            raise ValueError("max_episodes must be >= 0")
        seeds = self.episode_seeds
        self.episode_seeds = [int(seeds)] if isinstance(seeds, int) else [int(seed) for seed in seeds]
        self._planner = build_config(GlobalPathConfig, self.global_path_config, source="global_path_config")

    @property
    def planner(self) -> Optional[GlobalPathConfig]:
        """The global planner's config (``global_path_config`` checked and built once) with ``global_path``,
        else None."""
        return self._planner if self.global_path else None

    def seed_of_reset(self, n: int) -> int:
        """Seed of the n-th reset (1-based): ``episode_seeds``, else ``first_seed`` for the first, else -1."""
        if n <= len(self.episode_seeds):
            return self.episode_seeds[n - 1]
        if n == 1 and not self.episode_seeds:
            return int(self.first_seed)
        return -1


class NavStateData(NamedTuple):
    """One published state (fields of drl_nav/NavState, plus pose and twist for rviz)."""

    stamp: int
    episode: int
    step: int
    state: Any
    reward: float
    terminated: bool
    truncated: bool
    outcome: str
    distance_to_goal: float
    pose: Any
    twist: Any


class EpisodeResultData(NamedTuple):
    """One finished episode (fields of drl_nav/EpisodeResult)."""

    stamp: int
    episode: int
    outcome: str
    steps: int
    episode_return: float
    path_length: float
    sim_duration: float
    start: Any
    goal: Tuple[float, float]
    terminated: bool
    truncated: bool
    seed: int


class EpisodeStart(NamedTuple):
    """An episode began (for the goal marker and the path)."""

    stamp: int
    episode: int
    goal: Tuple[float, float]
    start: Any
    seed: int
    source: str
    """``reset`` (a world reset), ``goal`` (a goal message) or ``restart`` (after an odometry jump)."""


class EnvOutputs:
    """What the core calls back; the node publishes, the unit tests record."""

    def nav_state(self, data: NavStateData) -> None:
        raise NotImplementedError

    def episode_result(self, data: EpisodeResultData) -> None:
        raise NotImplementedError

    def episode_started(self, data: EpisodeStart) -> None:
        raise NotImplementedError

    def request_reset(self, seed: int) -> None:
        """Call ``reset_world`` with ``seed`` (retrying until it succeeds), then :meth:`GazeboEnvCore.on_reset`."""
        raise NotImplementedError

    def warn(self, key: str, message: str) -> None:
        """A suspect input; the node throttles repeats of one ``key``."""
        raise NotImplementedError

    def info(self, message: str) -> None:
        raise NotImplementedError


# Phases of the core.
WAIT_RESET = "waiting for the reset_world answer"
WAIT_START = "waiting for the episode's first observation"
RUNNING = "running"
IDLE = "waiting for a goal"


class WallThrottle:
    """Lets one message per key through every ``period`` wall seconds (sim time may stand still)."""

    def __init__(self, period: float) -> None:
        self.period = float(period)
        self._last: Dict[str, float] = {}

    def allow(self, key: str) -> bool:
        now = time.monotonic()
        last = self._last.get(key)
        if last is not None and now - last < self.period:
            return False
        self._last[key] = now
        return True


class GazeboEnvCore:
    """Sync, episode sequencing and stepping of the ``gazebo_env`` node (see the module docstring)."""

    def __init__(self, config: GazeboEnvConfig, env_config: EnvConfig, max_steps: int,
                 outputs: EnvOutputs) -> None:
        self.config = config
        self.env_config = env_config
        self.outputs = outputs
        self.tracker = EpisodeTracker(env_config, max_steps)
        self.pairer = StampPairer(config.sync_tolerance, config.use_contact)
        self.gate = ControlPeriodGate(config.control_period, config.control_period_slack)
        fov = None if env_config.sector_fov_deg is None else math.radians(env_config.sector_fov_deg)
        self.scans = ScanMonitor(env_config.n_sectors, fov)
        self.tolerance = self.pairer.tolerance
        self.recent: Deque[Observation] = deque(maxlen=32)
        """The latest observations, to start an episode from one that came before its trigger."""
        self.phase = WAIT_RESET if config.auto_reset else IDLE
        self.episode = 0
        self.resets_requested = 0
        self.episodes_finished = 0
        self._reset_seed = -1
        self._start_after: Optional[int] = None
        self._start_goal: Optional[Tuple[float, float]] = None
        self._start_seed = -1
        self._start_source = "reset"
        self._pending_goal: Optional[Tuple[int, Tuple[float, float]]] = None
        self._held_goals: List[Tuple[int, Tuple[float, float]]] = []
        self._episode_start: Optional[int] = None
        self._episode_seed = -1
        self._start_pose: Any = None
        self._last_pose: Any = None
        self._last_state_stamp: Optional[int] = None
        self._dropped_seen = 0
        self.planner = config.planner
        """The global planner's config with ``config.global_path``, else None."""
        self.robot_radius = SimConfig().robot.radius
        """The footprint the global route is planned for, m."""
        self.map_grid: Any = None
        """The latest map (:meth:`on_map`), or None."""
        self.route: Optional[GlobalPath] = None
        """The running episode's global route (with ``global_path``), else None."""

    # ------------------------------------------------------------------ lifecycle
    def start(self) -> None:
        """Ask for the first reset (``auto_reset``); otherwise wait for a goal."""
        if self.config.auto_reset:
            self._request_reset()
        else:
            self.phase = IDLE

    @property
    def awaits_reset_observation(self) -> bool:
        """A reset was answered but its first observation has not come (yet)."""
        return self.phase == WAIT_START and self._start_source == "reset"

    def reset_observation_lost(self) -> None:
        """The reset's first observation never came (e.g. it was published before a connection was up):
        reset again with the same seed (a seed of -1 then draws the next episode of the stream)."""
        if not self.awaits_reset_observation:
            return
        self.outputs.warn("reset_lost", "no observation stamped %.3f s came after reset_world (seed %d); "
                          "resetting again" % (self._start_after / NS_PER_S, self._reset_seed))
        self.phase = WAIT_RESET
        self.outputs.request_reset(self._reset_seed)

    @property
    def waiting_for(self) -> Optional[str]:
        """What the core waits for, for the node's throttled status log; None while running."""
        if self.phase == RUNNING:
            return None
        if self.phase == IDLE and self._finished_all():
            return None
        if self.pairer.last_stamp is None:
            topics = "scan, odom and contact" if self.config.use_contact else "scan and odom"
            return "%s (no paired observation yet: %s with equal stamps)" % (self.phase, topics)
        return self.phase

    # ------------------------------------------------------------------ inputs
    def on_scan(self, stamp: int, scan: Any) -> None:
        usable, problems = self.scans.check(scan)
        for key, message in problems:
            self.outputs.warn(key, message)
        if usable:
            self._feed(self.pairer.add_scan(stamp, scan))

    def on_odom(self, stamp: int, pose: Any, twist: Any) -> None:
        problem = odometry_problem(pose, twist)
        if problem is not None:
            self.outputs.warn("odom_not_finite", problem)
            return
        self._feed(self.pairer.add_odom(stamp, pose, twist))

    def on_contact(self, stamp: int, in_contact: bool) -> None:
        self._feed(self.pairer.add_contact(stamp, in_contact))

    def on_goal(self, stamp: int, goal: Tuple[float, float]) -> None:
        """A goal message (x, y in m); ``stamp`` 0: unstamped (as ``rostopic pub`` sends)."""
        if not all(math.isfinite(float(v)) for v in goal):
            self.outputs.warn("goal_not_finite", "ignoring a goal with non-finite coordinates %r" % (goal,))
            return
        goal = (float(goal[0]), float(goal[1]))
        if self.phase == WAIT_RESET or (self.phase == WAIT_START and self._start_source == "reset"):
            self._held_goals.append((stamp, goal))  # decided once the reset's episode has started
            return
        if stamp != 0 and self._episode_start is not None and stamp <= self._episode_start:
            return  # the world announcing the goal of the episode that already started, or an old latched goal
        if self.phase == RUNNING:
            self.outputs.info("new goal (%.2f, %.2f): episode %d ends unfinished; the next observation starts "
                              "episode %d" % (goal[0], goal[1], self.episode, self.episode + 1))
            self._pending_goal = (stamp, goal)
            return
        self._expect_start(stamp, goal, seed=-1, source="goal")
        for observation in reversed(self.recent):
            if self._starts_episode(observation):
                self._start(observation)
                return

    def on_reset(self, stamp: int, goal: Tuple[float, float]) -> None:
        """``reset_world`` answered: its episode's first observation is stamped ``stamp``, toward ``goal``."""
        if self.phase != WAIT_RESET:
            self.outputs.warn("reset_unexpected", "ignoring a reset_world answer that was not asked for")
            return
        self._expect_start(stamp, goal, seed=self._reset_seed, source="reset")
        buffered = list(self.recent)
        for i, observation in enumerate(buffered):
            if self._starts_episode(observation):
                self._start(observation)
                for later in buffered[i + 1:]:
                    self._observe_running(later)
                break
        if self.phase == RUNNING:
            self._release_held_goals()

    # ------------------------------------------------------------------ observations
    def _feed(self, observations: List[Observation]) -> None:
        dropped = sum(self.pairer.dropped.values())
        if dropped > self._dropped_seen:
            self._dropped_seen = dropped
            counts = ", ".join("%s %d" % item for item in sorted(self.pairer.dropped.items()) if item[1])
            self.outputs.warn("sync_dropped", "dropped stale or unpaired messages (so far: %s)" % counts)
        for observation in observations:
            self.recent.append(observation)
            if self.phase == RUNNING:
                self._observe_running(observation)
            elif self.phase == WAIT_START and self._starts_episode(observation):
                self._start(observation)
                self._release_held_goals()

    def _observe_running(self, observation: Observation) -> None:
        if self._pending_goal is not None:
            stamp, goal = self._pending_goal
            if stamp == 0 or observation.stamp >= stamp - self.tolerance:
                self._pending_goal = None
                self._expect_start(stamp, goal, seed=-1, source="goal")
                self._start(observation)
                return
        due = self.gate.offer(observation)
        if due is not None:
            self._step(due)

    def _step(self, observation: Observation) -> None:
        pose = observation.pose
        jump = math.hypot(pose.x - self._last_pose.x, pose.y - self._last_pose.y)
        if 0.0 < self.config.max_odom_jump < jump:
            self.outputs.warn("odom_jump", "odometry jumped %.2f m in one step (> max_odom_jump %.2f m); episode %d "
                              "restarts toward the same goal" % (jump, self.config.max_odom_jump, self.episode))
            self._expect_start(0, self.tracker.goal, seed=-1, source="restart")
            self._start(observation)
            return
        result = self.tracker.step(observation.scan, pose, observation.twist, observation.contact)
        self._last_pose = pose
        self._last_state_stamp = observation.stamp
        self.outputs.nav_state(NavStateData(
            observation.stamp, self.episode, result.step, result.state, result.reward, result.terminated,
            result.truncated, result.outcome, result.distance_to_goal, pose, observation.twist,
        ))
        if result.outcome == OUTCOME_RUNNING:
            return
        self.episodes_finished += 1
        self.outputs.episode_result(EpisodeResultData(
            stamp=observation.stamp, episode=self.episode, outcome=result.outcome, steps=result.step,
            episode_return=result.episode_return, path_length=result.path_length,
            sim_duration=(observation.stamp - self._episode_start) / NS_PER_S, start=self._start_pose,
            goal=self.tracker.goal, terminated=result.terminated, truncated=result.truncated,
            seed=self._episode_seed,
        ))
        if self.config.auto_reset and not self._finished_all():
            self._request_reset()
        else:
            self.phase = IDLE
            if self._finished_all():
                self.outputs.info("finished %d episodes (max_episodes); no more resets" % self.episodes_finished)

    # ------------------------------------------------------------------ episode starts
    def _expect_start(self, stamp: int, goal, seed: int, source: str) -> None:
        self.phase = WAIT_START
        self._start_after = stamp
        self._start_goal = (float(goal[0]), float(goal[1]))
        self._start_seed = seed
        self._start_source = source

    def _starts_episode(self, observation: Observation) -> bool:
        after = self._start_after
        return not after or observation.stamp >= after - self.tolerance

    def _start(self, observation: Observation) -> None:
        goal = self._start_goal
        self.route = self._plan_route(observation.pose, goal)
        try:
            state = self.tracker.reset(observation.scan, observation.pose, observation.twist, goal,
                                       None if self.route is None else self.route.guide)
        except ValueError as exc:  # ScanGeometryError, non-finite pose: cannot happen after the checks
            self.outputs.warn("start_failed", "cannot start an episode from the observation at %.3f s: %s"
                              % (observation.stamp / NS_PER_S, exc))
            return
        self.episode += 1
        self.phase = RUNNING
        self._pending_goal = None
        self._episode_start = observation.stamp
        self._episode_seed = self._start_seed
        self._start_pose = observation.pose
        self._last_pose = observation.pose
        self._last_state_stamp = observation.stamp
        self.gate.restart(observation.stamp)
        self.outputs.episode_started(EpisodeStart(
            observation.stamp, self.episode, goal, observation.pose, self._start_seed, self._start_source))
        distance, _ = goal_distance_and_angle(observation.pose, goal)
        self.outputs.nav_state(NavStateData(
            observation.stamp, self.episode, 0, state, 0.0, False, False, OUTCOME_RUNNING, distance,
            observation.pose, observation.twist,
        ))

    def on_map(self, grid: Any) -> None:
        """The static map (a :class:`drl_nav.sim.occupancy.OccupancyGrid`) for ``global_path``'s planner. A
        running episode plans its route again on it (a SLAM node sends its map every few seconds), and so does
        every later episode.  Without ``use_map`` the planner ignores it."""
        self.map_grid = grid
        if self.route is not None and self.phase == RUNNING and self.planner.use_map:
            self.route = GlobalPath.on_grid(grid, self.route.goal, self.robot_radius, self.planner)
            self.tracker.waypoint = self.route.guide

    def _plan_route(self, pose: Any, goal: Tuple[float, float]) -> Optional[GlobalPath]:
        planner = self.planner
        if planner is None:
            return None
        if planner.use_map and self.map_grid is None:
            self.outputs.warn("no_map", "global_path: no map received yet; this episode steers straight at the goal")
            return None
        return GlobalPath.for_episode(self.map_grid, (pose.x, pose.y), goal, self.robot_radius, planner)

    def _release_held_goals(self) -> None:
        held, self._held_goals = self._held_goals, []
        for stamp, goal in held:
            self.on_goal(stamp, goal)

    def _request_reset(self) -> None:
        self.resets_requested += 1
        self._reset_seed = self.config.seed_of_reset(self.resets_requested)
        self.phase = WAIT_RESET
        self.outputs.request_reset(self._reset_seed)

    def _finished_all(self) -> bool:
        limit = self.config.max_episodes
        return limit > 0 and self.episodes_finished >= limit
