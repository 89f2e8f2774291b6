"""The gazebo_env node: scan + odometry + contact + goal -> drl_nav/NavState, one per control period.

A thin node around :class:`drl_nav.ros.env_core.GazeboEnvCore`: callbacks convert messages to plain
data and feed the core under one lock; the core's outputs are published here; the main thread
makes the ``reset_world`` calls (never a callback, never per step).
"""
from __future__ import annotations

import queue
import sys
import threading
import time
from typing import Optional

import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from rospy.numpy_msg import numpy_msg
from sensor_msgs.msg import LaserScan
from visualization_msgs.msg import Marker

from ..config import ConfigError, build_config
from ..env import EnvConfig
from ..env.state import state_size
from ..sim import Pose2D, World, WorldFileError
from ..sim.scenario import Scenario
from . import conversions as conv
from .env_core import (
    EnvOutputs,
    EpisodeResultData,
    EpisodeStart,
    GazeboEnvConfig,
    GazeboEnvCore,
    NavStateData,
    WallThrottle,
)
from .env_msgs import (
    MapBounds,
    episode_result_msg,
    fill_nav_state,
    goal_marker_msg,
    map_bounds_msg,
    path_msg,
    ros_time,
    status_marker_msg,
)
from .env_sync import centre_float32_scan
from .params import private_params
from .readiness import ReadyWaiter, wait_until_subscribed
from .shared_limits import apply_limits, read_robot_limits
from .shutdown import quiet_at_shutdown, shutdown_when_launcher_exits

NAV_STATE_SIZE = 24
"""Length of NavState.state (a fixed-size float32 array in the message)."""

#: Wall seconds a wait must last before the status log mentions it.
STATUS_AFTER = 2.0
#: Wall seconds between the inputs' connections and the first reset.
PUBLISHER_SETTLE = 0.3


def resolve_max_steps(config: GazeboEnvConfig, env_config: EnvConfig) -> int:
    """``env.max_steps`` if set, else the world's ``scenario.max_steps``, else the scenario default."""
    if env_config.max_steps is not None:
        return env_config.max_steps
    if config.world:
        return World.load(config.world).scenario.max_steps
    return Scenario().max_steps


class GazeboEnvNode(EnvOutputs):
    """Topics and the reset service around a :class:`GazeboEnvCore`."""

    def __init__(self, config: GazeboEnvConfig, env_config: EnvConfig, max_steps: int) -> None:
        from drl_nav.msg import Contact, EpisodeResult, NavState
        from drl_nav.srv import ResetWorld

        self.config = config
        self.env_config = env_config
        self._lock = threading.Lock()
        self._throttle = WallThrottle(config.warn_period)
        self._resets: queue.Queue = queue.Queue()
        self._nav_state = NavState()
        self._result_cls = EpisodeResult
        self._path_poses: list = []
        self._path_stamps: list = []
        self._last_viz = 0.0
        self._waiting: Optional[str] = None
        self._waiting_since = 0.0
        self._reset_answered = 0.0
        self._map_bounds: Optional[MapBounds] = None
        # Latched: an agent that connects late still gets the state it has to answer (lockstep).
        self.state_pub = rospy.Publisher("nav_state", NavState, queue_size=1, latch=True)
        self.result_pub = rospy.Publisher("episode_result", EpisodeResult, queue_size=10)
        self.goal_marker_pub = rospy.Publisher("goal_marker", Marker, queue_size=1, latch=True)
        self.path_pub = rospy.Publisher("path", Path, queue_size=1, latch=True)
        self.status_pub = rospy.Publisher("status_marker", Marker, queue_size=1)
        self._reset_type = ResetWorld
        self._reset_proxy = None
        self.core = GazeboEnvCore(config, env_config, max_steps, self)
        subscribe = dict(queue_size=10, tcp_nodelay=True)
        self._inputs = [
            rospy.Subscriber("scan", numpy_msg(LaserScan), self._on_scan, **subscribe),
            rospy.Subscriber("odom", numpy_msg(Odometry), self._on_odom, **subscribe),
        ]
        if config.use_contact:
            self._inputs.append(rospy.Subscriber("contact", Contact, self._on_contact, **subscribe))
        self._agent = ReadyWaiter("agent_ready") if config.wait_for_agent and config.auto_reset else None
        self._goal_subs = [
            rospy.Subscriber("goal", PoseStamped, self._on_goal, queue_size=5),
            rospy.Subscriber("move_base_simple/goal", PoseStamped, self._on_goal, queue_size=5),
        ]
        self.plan_pub = rospy.Publisher("global_plan", Path, queue_size=1, latch=True) if config.global_path else None
        self.marks_pub = (rospy.Publisher("global_marks", OccupancyGrid, queue_size=1, latch=True)
                          if config.global_path else None)
        self._marks_shown = None
        """(route, replans) of the marks last published: they are sent again only after a replan."""
        if config.text_marker or config.global_path:
            self._map_sub = rospy.Subscriber("map", OccupancyGrid, self._on_map, queue_size=1)
        with self._lock:
            self.core.start()

    # ----------------------------------------------------------------- callbacks
    def _on_map(self, msg) -> None:
        self._map_bounds = map_bounds_msg(msg)
        if self.config.global_path:
            try:
                grid = conv.msg_to_occupancy(msg)
            except (WorldFileError, ValueError) as exc:
                self.warn("bad_map", "global_path: cannot plan on the map: %s" % exc)
                return
            with self._lock:
                self.core.on_map(grid)

    def _on_scan(self, msg) -> None:
        scan = centre_float32_scan(conv.msg_to_scan(msg))
        with self._lock:
            with quiet_at_shutdown():
                self.core.on_scan(msg.header.stamp.to_nsec(), scan)

    def _on_odom(self, msg) -> None:
        pose, twist = conv.odometry_to_pose_twist(msg)
        with self._lock:
            with quiet_at_shutdown():
                self.core.on_odom(msg.header.stamp.to_nsec(), pose, twist)

    def _on_contact(self, msg) -> None:
        with self._lock:
            with quiet_at_shutdown():
                self.core.on_contact(msg.header.stamp.to_nsec(), msg.in_contact)

    def _on_goal(self, msg: PoseStamped) -> None:
        with self._lock:
            with quiet_at_shutdown():
                self.core.on_goal(msg.header.stamp.to_nsec(), (msg.pose.position.x, msg.pose.position.y))

    # ----------------------------------------------------------------- core outputs (called under the lock)
    def nav_state(self, data: NavStateData) -> None:
        self.state_pub.publish(fill_nav_state(self._nav_state, data, self.config.map_frame))
        self._path_poses.append(data.pose)
        self._path_stamps.append(data.stamp)
        now = time.monotonic()
        ends = data.step == 0 or data.outcome != "running"
        if ends or now - self._last_viz >= self.config.viz_period:
            self._last_viz = now
            self._publish_viz(data, always=ends)

    def episode_result(self, data: EpisodeResultData) -> None:
        self.result_pub.publish(episode_result_msg(self._result_cls, data, self.config.map_frame))
        self._log_episode("gazebo_env: episode %d: %s after %d steps, return %.2f, path %.2f m, %.1f s (seed %d)" % (
            data.episode, data.outcome, data.steps, data.episode_return, data.path_length, data.sim_duration,
            data.seed))

    def episode_started(self, data: EpisodeStart) -> None:
        del self._path_poses[:], self._path_stamps[:]
        tolerance = self.env_config.goal_tolerance
        self.goal_marker_pub.publish(goal_marker_msg(data.goal, data.stamp, self.config.map_frame, tolerance))
        self._log_episode("gazebo_env: episode %d (%s, seed %d): start (%.2f, %.2f, %.2f), goal (%.2f, %.2f)" % (
            data.episode, data.source, data.seed, data.start.x, data.start.y, data.start.yaw, data.goal[0],
            data.goal[1]))

    def _log_episode(self, line: str) -> None:
        """An episode's start or end line: INFO, or DEBUG without ``~log_episodes``."""
        (rospy.loginfo if self.config.log_episodes else rospy.logdebug)(line)

    def request_reset(self, seed: int) -> None:
        self._resets.put(seed)

    def warn(self, key: str, message: str) -> None:
        if self._throttle.allow(key):
            rospy.logwarn("gazebo_env: %s" % message)

    def info(self, message: str) -> None:
        rospy.loginfo("gazebo_env: %s" % message)

    def _publish_viz(self, data: NavStateData, always: bool) -> None:
        """Path and text marker; mid-episode only while someone listens (the path grows with each step)."""
        frame = self.config.map_frame
        if always or self.path_pub.get_num_connections() > 0:
            self.path_pub.publish(path_msg(self._path_poses, self._path_stamps, frame))
        route = self.core.route
        if route is not None and (always or self.plan_pub.get_num_connections() > 0):
            points = route.route(data.pose.x, data.pose.y)
            self.plan_pub.publish(path_msg([Pose2D(x, y, 0.0) for x, y in points], [data.stamp] * len(points),
                                           frame))
        if route is not None and (route, route.replans) != self._marks_shown and (
                always or self.marks_pub.get_num_connections() > 0):
            self._marks_shown = (route, route.replans)
            self.marks_pub.publish(conv.occupancy_msg(route.marks_grid(), ros_time(data.stamp), frame))
        if self.config.text_marker and self.status_pub.get_num_connections() > 0:
            self.status_pub.publish(status_marker_msg(data, frame, self._map_bounds))

    # ----------------------------------------------------------------- main thread: resets, status
    def spin(self) -> None:
        if self.config.auto_reset:
            self._wait_for_publishers()
        if self._agent is not None:
            if not self._agent.wait(self.info):
                return
            self.info("agent ready (%s)" % self._agent.description)
            nodes = [rospy.resolve_name(name) for name in self.config.wait_for_subscribers]
            if nodes and wait_until_subscribed(nodes, self.config.subscriber_timeout, self.info):
                self.info("%s connected to every publisher" % ", ".join(nodes))
            self.info("starting the episodes")
            self._unpause_world()
        while not rospy.is_shutdown():
            try:
                seed = self._resets.get(timeout=0.5)
            except queue.Empty:
                self._check_reset_observation()
                self._log_status()
                continue
            self._reset_world(seed)

    def _wait_for_publishers(self) -> None:
        """Before the first reset: its observation is published once, so the inputs must be connected."""
        while not rospy.is_shutdown():
            missing = [sub.resolved_name for sub in self._inputs if sub.get_num_connections() == 0]
            if not missing:
                break
            self.warn("inputs", "waiting for publishers of %s" % ", ".join(missing))
            time.sleep(0.05)
        # The publisher side registers a connection just after the subscriber side does.
        time.sleep(PUBLISHER_SETTLE)

    def _unpause_world(self) -> None:
        """Start the world's clock (a world started with ``~paused``; a running one ignores the call)."""
        from std_srvs.srv import Empty

        name = rospy.resolve_name("unpause_physics")
        try:
            rospy.wait_for_service(name, timeout=self.config.warn_period or 5.0)
            rospy.ServiceProxy(name, Empty)()
        except (rospy.ROSException, rospy.ServiceException) as exc:
            self.warn("unpause", "could not call %s (%s); a paused world stays paused" % (name, exc))

    def _check_reset_observation(self) -> None:
        if not self.config.reset_timeout:
            return
        with self._lock:
            if not self.core.awaits_reset_observation:
                return
            if time.monotonic() - self._reset_answered < self.config.reset_timeout:
                return
            self.core.reset_observation_lost()

    def _reset_world(self, seed: int) -> None:
        """Call ``reset_world`` until it succeeds, then hand its answer to the core."""
        while not rospy.is_shutdown():
            if self._reset_proxy is None:
                try:
                    rospy.wait_for_service("reset_world", timeout=self.config.warn_period or 5.0)
                except rospy.ROSException:
                    self.warn("reset_wait", "waiting for the %s service" % rospy.resolve_name("reset_world"))
                    continue
                self._reset_proxy = rospy.ServiceProxy("reset_world", self._reset_type, persistent=True)
            try:
                response = self._reset_proxy(seed=seed)
            except (rospy.ServiceException, rospy.ROSException, OSError) as exc:
                self.warn("reset_call", "reset_world (seed %d) failed: %s; retrying" % (seed, exc))
                self._reset_proxy.close()
                self._reset_proxy = None
                time.sleep(0.5)
                continue
            if not response.success:
                self.warn("reset_call", "reset_world (seed %d) refused: %s; retrying" % (seed, response.message))
                time.sleep(1.0)
                continue
            with self._lock:
                self._reset_answered = time.monotonic()
                self.core.on_reset(response.stamp.to_nsec(), (response.goal.x, response.goal.y))
            return

    def _log_status(self) -> None:
        with self._lock:
            waiting = self.core.waiting_for
        now = time.monotonic()
        if waiting != self._waiting:
            self._waiting, self._waiting_since = waiting, now
        elif waiting is not None and now - self._waiting_since >= STATUS_AFTER and self._throttle.allow("status"):
            hint = ""
            if waiting.startswith("waiting for a goal"):
                hint = ": publish a geometry_msgs/PoseStamped on %s or %s" % (
                    rospy.resolve_name("goal"), rospy.resolve_name("move_base_simple/goal"))
            rospy.loginfo("gazebo_env: %s%s" % (waiting, hint))


def load_config():
    """The node's config, its EnvConfig and the step limit, from ``~params``; errors name the key."""
    shared = {"control_period": "control_period", "v_max": "env/v_max", "omega_max": "env/omega_max"}
    values = apply_limits(read_robot_limits(), private_params(), shared, rospy.get_name())
    config = build_config(GazeboEnvConfig, values, source="%s ~params" % rospy.get_name())
    env_config = build_config(EnvConfig, config.env, source="%s ~env" % rospy.get_name())
    if state_size(env_config) != NAV_STATE_SIZE:
        raise ConfigError("%s ~env: n_sectors must be %d (NavState.state holds %d values), got %d"
                          % (rospy.get_name(), NAV_STATE_SIZE - 4, NAV_STATE_SIZE, env_config.n_sectors))
    return config, env_config, resolve_max_steps(config, env_config)


def main() -> None:
    """Run the gazebo_env node (the RL environment over ROS).

    Subscribes (relative names, remap in launch):
      scan (sensor_msgs/LaserScan), odom (nav_msgs/Odometry: pose taken as the map-frame pose, m and rad;
      twist = measured v, m/s, and omega, rad/s), contact (drl_nav/Contact; only with ~use_contact),
      goal and move_base_simple/goal (geometry_msgs/PoseStamped, m, map frame; a new goal starts a new
      episode toward it; the world's own goal announcement of a reset is recognised by its stamp).
      Scan, odometry and contact are paired by stamp (equal, or within ~sync_tolerance), moving only
      forward in time; one state is published per ~control_period of stamp time, with contact = any
      contact since the previous state.
      agent_ready (std_msgs/String, latched; only with ~wait_for_agent): the agent can act; the first
      reset waits for it.
      map (nav_msgs/OccupancyGrid, latched; optional, only with ~text_marker or ~global_path): keeps the
      status text inside the map; with ~global_path, the map the global route is planned on.
    Publishes:
      nav_state (drl_nav/NavState, latched): step 0 (reward 0, outcome running) at each episode start,
        then one per control period. An agent answers each state that is neither terminated nor
        truncated with one r1/cmd_vel; after a final state the next episode's step 0 follows.
      episode_result (drl_nav/EpisodeResult): once per finished episode.
      goal_marker (visualization_msgs/Marker, latched, ~map_frame), path (nav_msgs/Path, ~map_frame),
      status_marker (visualization_msgs/Marker, text with v and omega; with ~text_marker),
      global_plan (nav_msgs/Path, latched, ~map_frame; with ~global_path): the route from the robot to the goal.
    Services called:
      reset_world (drl_nav/ResetWorld), with ~auto_reset, once per episode, with the seed schedule
      ~episode_seeds, then ~first_seed for the first reset, then -1 (continue the world's RNG stream).
      unpause_physics (std_srvs/Empty), once, when the agent is ready (~wait_for_agent).
    Params (see GazeboEnvConfig; defaults in config/env.yaml):
      ~world (str, ""; its scenario.max_steps is the step limit unless ~env/max_steps is set),
      ~auto_reset (bool, true), ~first_seed (int, -1), ~episode_seeds (list of int, []),
      ~max_episodes (int, 0 = unlimited), ~wait_for_agent (bool, false), ~wait_for_subscribers (list of node
      names, [], e.g. [recorder]), ~subscriber_timeout (wall s, 15.0), ~use_contact (bool, true),
      ~sync_tolerance (s, 0.0 = equal stamps),
      ~control_period (s, 0.1; 0 = every scan), ~control_period_slack (s, 0.005), ~max_odom_jump (m, 1.0;
      0 = off), ~reset_timeout (wall s, 5.0; 0 = wait forever), ~map_frame (str, "map"), ~warn_period (wall s, 5.0),
      ~viz_period (wall s, 0.2), ~text_marker (bool, true), ~log_episodes (bool, true: each episode's start
      and end at INFO; false: at DEBUG), ~env (dict of drl_nav.env.EnvConfig fields:
      max_steps, goal_tolerance (m), laser_collision_range (m; set it on a robot without a contact sensor),
      sector_fov_deg, reward...), ~global_path (bool, false: steer the state at a waypoint on a route over
      the map instead of at the goal, drl_nav.env.global_path), ~global_path_config (dict of GlobalPathConfig
      fields: lookahead (m), obstacle_range (m)...).
    robot_limits (parent namespace, see drl_nav.ros.shared_limits): v_max, omega_max and control_period shared
      with world_node and agent_node; they set ~env/v_max, ~env/omega_max and ~control_period (a different
      value of those here is an error).
    A real robot: ~auto_reset false, ~use_contact false, ~env/laser_collision_range e.g. 0.3,
      ~sync_tolerance e.g. 0.05, remap scan/odom to the robot's topics, goals from rviz's 2D Nav Goal.
    """
    rospy.init_node("gazebo_env")
    shutdown_when_launcher_exits()
    try:
        config, env_config, max_steps = load_config()
        node = GazeboEnvNode(config, env_config, max_steps)
    except (ConfigError, WorldFileError, ValueError) as exc:
        rospy.logfatal("gazebo_env: %s" % exc)
        sys.exit(1)
    node.spin()
