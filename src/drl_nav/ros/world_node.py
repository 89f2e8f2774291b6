"""The world node: the Stage-like simulator behind ROS topics, in place of Gazebo."""
from __future__ import annotations

import math
import sys
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Dict

import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan

from ..config import ConfigError, build_config, require_ints
from ..sim import SimConfig, Simulator, World, WorldFileError
from ..sim.simulator import ResetError
from ..sim.types import Pose2D
from . import conversions as conv
from .mover_msgs import mover_array_msg, mover_markers_msg
from .params import read_config
from .shared_limits import apply_limits, read_robot_limits
from .shutdown import quiet_at_shutdown, shutdown_when_launcher_exits

MODES = ("realtime", "lockstep")


@dataclass
class WorldNodeConfig:
    """The world node's ``~params``."""

    world: str = "train"
    """A shipped world's name (train, test1, test2, test3) or a path to a world YAML."""
    mode: str = "realtime"
    """``realtime``: tick on a wall-clock timer; ``lockstep``: each command advances one control period."""
    real_time_factor: float = 1.0
    """Sim seconds per wall second in realtime mode; 0 = as fast as the agent answers: lockstep (each
    command advances one control period), so no control step goes unanswered."""
    seed: int = 0
    """Seed of the first episode; later resets continue the stream unless given a seed."""
    paused: bool = False
    """Start with the clock stopped until ``unpause_physics`` is called (as a paused Gazebo); gazebo_env
    calls it once its agent is ready. Lockstep: a command that comes while paused waits (the latest one)
    and is stepped at ``unpause_physics``."""
    watchdog_timeout: float = 0.5
    """Realtime mode: stop the robot when no command came for this long, s of sim time."""
    publish_clock: bool = True
    """Publish sim time on /clock (launch files set use_sim_time)."""
    publish_tf: bool = True
    """Broadcast map -> odom -> base_link -> laser."""
    map_frame: str = "map"
    odom_frame: str = "odom"
    base_frame: str = "base_link"
    laser_frame: str = "laser"
    log_episodes: bool = True
    """Log each reset (an episode's placement) at INFO; false: at DEBUG (training), except the start-up one."""
    sim: Dict[str, Any] = field(default_factory=dict)
    """Simulator overrides, keys of :class:`drl_nav.sim.SimConfig` (e.g. ``laser: {noise_std: 0.05}``)."""

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError("mode must be one of %s, got '%s'" % (", ".join(MODES), self.mode))
        if not self.real_time_factor >= 0:  # also refuses NaN
            raise ValueError("real_time_factor must be >= 0, got %r" % self.real_time_factor)
        if not self.watchdog_timeout > 0:  # 0 or less would stop the robot one tick after each command
            raise ValueError("watchdog_timeout must be > 0 s, got %r" % self.watchdog_timeout)
        require_ints(self, (("seed", 0),))

    @property
    def lockstep(self) -> bool:
        """Whether commands advance the world: lockstep mode, or realtime "as fast as possible" (factor 0)."""
        return self.mode == "lockstep" or self.real_time_factor == 0


class WorldNode:
    """Wires a :class:`Simulator` to topics and the reset service; no physics lives here."""

    def __init__(self, config: WorldNodeConfig, world: World, sim_config: SimConfig) -> None:
        from std_srvs.srv import Empty

        from drl_nav.msg import Contact
        from drl_nav.srv import ResetWorld

        self.config = config
        self.sim = Simulator(world, sim_config)
        self._lock = threading.Lock()
        self._last_command_time = 0.0
        self._held_command = None
        """Lockstep: the latest (v, omega) that came while paused, stepped at unpause_physics."""
        self._running = threading.Event()
        if not config.paused:
            self._running.set()
        self._contact_cls = Contact
        self.scan_pub = rospy.Publisher("scan", LaserScan, queue_size=10)
        self.odom_pub = rospy.Publisher("odom", Odometry, queue_size=10)
        self.contact_pub = rospy.Publisher("contact", Contact, queue_size=10)
        self.map_pub = rospy.Publisher("map", OccupancyGridMsg, queue_size=1, latch=True)
        self.goal_pub = rospy.Publisher("goal", PoseStamped, queue_size=1, latch=True)
        self.movers_pub = self.movers_truth_pub = None
        if world.scenario.movers.count > 0:
            from visualization_msgs.msg import MarkerArray

            from drl_nav.msg import MoverArray

            self.movers_pub = rospy.Publisher("movers", MarkerArray, queue_size=10)
            self.movers_truth_pub = rospy.Publisher("movers/ground_truth", MoverArray, queue_size=10)
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10) if config.publish_clock else None
        self.tf = tf2_ros.TransformBroadcaster() if config.publish_tf else None
        if config.publish_tf:
            self._static_tf = tf2_ros.StaticTransformBroadcaster()
            zero = Pose2D(0.0, 0.0, 0.0)
            now = rospy.Time(0)
            self._static_tf.sendTransform([
                conv.transform_msg(config.map_frame, config.odom_frame, zero, now),
                conv.transform_msg(config.base_frame, config.laser_frame, zero, now),
            ])
        self._reset(config.seed)
        self.reset_srv = rospy.Service("reset_world", ResetWorld, self._on_reset)
        self.pause_srvs = [rospy.Service("pause_physics", Empty, self._on_pause),
                           rospy.Service("unpause_physics", Empty, self._on_unpause)]
        self.cmd_sub = rospy.Subscriber("cmd_vel", Twist, self._on_cmd_vel, queue_size=10, tcp_nodelay=True)

    # ----------------------------------------------------------------- callbacks
    def _on_cmd_vel(self, msg: Twist) -> None:
        v, omega = msg.linear.x, msg.angular.z
        if not (math.isfinite(v) and math.isfinite(omega)):
            rospy.logwarn_throttle(2.0, "world_node: ignoring non-finite cmd_vel (v=%s, w=%s); stopping" % (v, omega))
            v, omega = 0.0, 0.0
        with self._lock:
            self._last_command_time = self.sim.time
            if not self.config.lockstep:
                self.sim.set_command(v, omega)
            elif not self._running.is_set():
                self._held_command = (v, omega)  # paused: no step until unpause_physics, as in a paused Gazebo
            else:
                self._step_lockstep(v, omega)

    def _step_lockstep(self, v: float, omega: float) -> None:
        """One control period of (v, omega), then its observation (under the lock)."""
        touched = self.sim.step_control(v, omega)
        with quiet_at_shutdown():
            self._publish_state(touched)

    def _on_reset(self, req):
        from drl_nav.srv import ResetWorldResponse

        try:
            with self._lock:
                self._held_command = None  # a command of the last episode's robot
                episode = self._reset(req.seed if req.seed >= 0 else None)
                stamp = rospy.Time.from_sec(self.sim.time)
        except ResetError as exc:
            return ResetWorldResponse(success=False, message=str(exc))
        return ResetWorldResponse(
            start=conv.pose2d_msg(episode.start), goal=conv.point_msg(episode.goal),
            episode=self.sim.episode_count, stamp=stamp, success=True, message="",
        )

    def _on_pause(self, req):
        from std_srvs.srv import EmptyResponse

        with self._lock:
            if self._running.is_set():
                self._running.clear()
                rospy.loginfo("world_node: paused at %.3f s" % self.sim.time)
        return EmptyResponse()

    def _on_unpause(self, req):
        from std_srvs.srv import EmptyResponse

        with self._lock:
            if not self._running.is_set():
                rospy.loginfo("world_node: unpaused at %.3f s" % self.sim.time)
                self._running.set()
            held, self._held_command = self._held_command, None
            if held is not None:
                self._step_lockstep(*held)
        return EmptyResponse()

    # ----------------------------------------------------------------- publishing
    def _reset(self, seed):
        episode = self.sim.reset(seed)
        stamp = rospy.Time.from_sec(self.sim.time)
        self._last_command_time = self.sim.time
        self._publish_clock(stamp)
        self.map_pub.publish(conv.occupancy_msg(self.sim.occupancy_with_boxes(), stamp, self.config.map_frame))
        self.goal_pub.publish(conv.goal_msg(episode.goal, stamp, self.config.map_frame))
        self._publish_state(False, stamp)
        # The world counts its placements (the start-up one is 1); gazebo_env numbers the episodes it runs.
        log = rospy.loginfo if self.config.log_episodes or self.sim.episode_count == 1 else rospy.logdebug
        log("world_node: reset %d%s in '%s' (seed %s): start (%.2f, %.2f, %.2f), goal (%.2f, %.2f)" % (
            self.sim.episode_count, " (start-up)" if self.sim.episode_count == 1 else "", self.sim.world.name,
            seed, episode.start.x, episode.start.y, episode.start.yaw, episode.goal[0], episode.goal[1]))
        return episode

    def _publish_clock(self, stamp) -> None:
        if self.clock_pub is not None:
            self.clock_pub.publish(Clock(clock=stamp))

    def _publish_state(self, touched: bool, stamp=None) -> None:
        """Publish clock, scan, odom, contact and tf, all stamped with the current sim time."""
        cfg = self.config
        sim = self.sim
        stamp_is_reset = stamp is not None  # _reset passes its stamp
        if stamp is None:
            stamp = rospy.Time.from_sec(sim.time)
            self._publish_clock(stamp)
        if self.tf is not None:
            self.tf.sendTransform(conv.transform_msg(cfg.odom_frame, cfg.base_frame, sim.pose, stamp))
        self.odom_pub.publish(conv.odometry_msg(sim.pose, sim.twist, stamp, cfg.odom_frame, cfg.base_frame))
        contact = self._contact_cls()
        contact.header.stamp = stamp
        contact.header.frame_id = cfg.base_frame
        contact.in_contact = bool(touched)
        self.contact_pub.publish(contact)
        self.scan_pub.publish(conv.scan_to_msg(sim.scan(), stamp, cfg.laser_frame))
        if self.movers_pub is not None:
            states = sim.mover_states()
            self.movers_pub.publish(mover_markers_msg(states, stamp, cfg.map_frame, clear_first=stamp_is_reset))
            self.movers_truth_pub.publish(mover_array_msg(states, stamp, cfg.map_frame))

    # ----------------------------------------------------------------- realtime loop
    def spin(self) -> None:
        if self.config.lockstep:
            if self.config.mode == "realtime":
                rospy.loginfo("world_node: real_time_factor 0: running in lockstep (each cmd_vel advances one "
                              "control period), so the world never runs ahead of the agent")
            rospy.spin()
            return
        period = self.sim.config.dt / self.config.real_time_factor
        if self.config.paused:
            rospy.loginfo("world_node: paused at %.3f s until %s is called"
                          % (self.sim.time, rospy.resolve_name("unpause_physics")))
        next_tick = time.monotonic()
        while not rospy.is_shutdown():
            if not self._running.is_set():
                self._running.wait(0.1)
                next_tick = time.monotonic()
                continue
            with self._lock:
                if self.sim.time - self._last_command_time > self.config.watchdog_timeout:
                    self.sim.set_command(0.0, 0.0)  # command watchdog
                self.sim.tick()
                with quiet_at_shutdown():
                    self._publish_state(self.sim.in_contact)
            next_tick += period
            delay = next_tick - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            else:
                next_tick = time.monotonic()  # running late: do not try to catch up in a burst


def load_world_and_sim_config(config: WorldNodeConfig):
    """The world and the simulator config a :class:`WorldNodeConfig` names; errors name the file and key."""
    world = World.load(config.world)
    sim = apply_limits(read_robot_limits(), config.sim, {"v_max": "robot/v_max", "omega_max": "robot/omega_max",
                                                         "control_period": "control_period"}, rospy.get_name(),
                       prefix="sim/")
    sim_config = build_config(SimConfig, sim, source="%s ~sim" % rospy.get_name())
    return world, sim_config


def main() -> None:
    """Run the world node.

    Publishes (relative names, remap in launch):
      scan (sensor_msgs/LaserScan, frame ``~laser_frame``), odom (nav_msgs/Odometry; twist = the robot's
      actual v, m/s, and omega, rad/s), contact (drl_nav/Contact), map (nav_msgs/OccupancyGrid, latched,
      with the episode's boxes, not the movers), goal (geometry_msgs/PoseStamped, latched), /clock (sim time),
      in a world with movers: movers (visualization_msgs/MarkerArray, map frame, one marker per mover)
      and movers/ground_truth (drl_nav/MoverArray: pose, velocity m/s and size m of each), every tick,
      tf map -> odom -> base_link -> laser.
    Subscribes:
      cmd_vel (geometry_msgs/Twist; world.launch remaps it to ROBOT/cmd_vel, /r1/cmd_vel by default): linear.x
        m/s clipped to [0, v_max], angular.z rad/s clipped to [-omega_max, omega_max] (robot_limits).
    Services:
      reset_world (drl_nav/ResetWorld): new episode, optional seed; returns start, goal, episode, stamp.
      pause_physics, unpause_physics (std_srvs/Empty): stop and restart the clock, as Gazebo's (lockstep:
        a command that comes while paused is stepped at unpause_physics).
    Params (see WorldNodeConfig): ~world (str, "train"), ~mode (realtime|lockstep, "realtime"),
      ~real_time_factor (float, 1.0; 0 = lockstep: as fast as the agent answers), ~seed (int, 0),
      ~paused (bool, false; start paused until unpause_physics), ~watchdog_timeout (s, 0.5),
      ~publish_clock (bool, true), ~publish_tf (bool, true), ~map_frame/~odom_frame/~base_frame/~laser_frame,
      ~log_episodes (bool, true: each reset at INFO; false: at DEBUG),
      ~sim (dict of SimConfig overrides, e.g. {laser: {noise_std: 0.05, beams: 360}}).
      robot_limits (parent namespace, see drl_nav.ros.shared_limits): v_max, omega_max and control_period
      shared with gazebo_env and agent_node; they set ~sim/robot/v_max, ~sim/robot/omega_max and
      ~sim/control_period, and a different value of those here is an error.
    """
    rospy.init_node("world_node")
    shutdown_when_launcher_exits()
    try:
        config = read_config(WorldNodeConfig)
        world, sim_config = load_world_and_sim_config(config)
        node = WorldNode(config, world, sim_config)
    except (WorldFileError, ConfigError, ResetError, ValueError) as exc:
        rospy.logfatal("world_node: %s" % exc)
        sys.exit(1)
    node.spin()
