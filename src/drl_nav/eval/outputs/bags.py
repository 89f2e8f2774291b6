"""ROS1 bags of test episodes, written with the ``rosbags`` library (no ROS runtime needed).

One bag per episode, readable by ROS's own ``rosbag`` API and ``rosbag play``: every connection
carries the ROS1 message definition and md5sum (``drl_nav/NavState`` is registered from
``msg/NavState.msg``, ``tf2_msgs/TFMessage`` from its one-line definition; rosbags' noetic store
lacks it).  Topics (names in :class:`BagConfig`), all stamped with the simulator's time counted
from the episode's reset, which is stamped one tick (as a fresh simulator's first reset), whatever
the env played before, so that a bag does not depend on ``--jobs`` or on the other agents:

* ``/map`` (nav_msgs/OccupancyGrid, the map with the episode's boxes) and ``/goal``
  (geometry_msgs/PoseStamped), once at the reset, latched;
* ``/scan`` (sensor_msgs/LaserScan, frame ``laser``), ``/odom`` (nav_msgs/Odometry, odom ->
  base_link, measured twist), ``/tf`` (tf2_msgs/TFMessage: map -> odom (identity: the simulator's
  odometry is exact), odom -> base_link, base_link -> laser (identity)) and ``/r1/nav_state``
  (drl_nav/NavState, ``episode``: the XXX of ``episode_XXX.bag``) after the reset and after every step;
* ``/r1/cmd_vel`` (geometry_msgs/Twist): each step's command (after clipping), stamped when it was given;
* in a world with movers, ``/movers`` (visualization_msgs/MarkerArray, as the world node draws them)
  and ``/movers/ground_truth`` (drl_nav/MoverArray) after the reset and after every step.

A bag is written as ``episode_XXX.bag.active`` (rosbag record's name for a bag being written) and
renamed to ``episode_XXX.bag`` once its episode has ended and the file is closed and indexed; an
episode cut short (Ctrl-C, an error) deletes its ``.active`` file.  So a file named ``episode_XXX.bag``
always holds one whole episode.

Each connection's definition is ROS's own text (``_full_text`` of the genpy message class, comments
included, what ``rosbag record`` writes) where ROS's Python messages are importable and their md5sum is
rosbags', so ``rosbag check`` finds nothing to migrate; without ROS it is rosbags' text of the type, which has
no comments: the md5sums are the same (what ``rosbag play``, rviz and ``rostopic`` go by), but ``rosbag
check``, comparing the text, then lists every type as a migration from and to the same md5sum (and exits 0).

``rosbags`` needs Python >= 3.10; it is imported only when a bag is written or read.
"""
from __future__ import annotations

import functools
import importlib
import math
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from ...env.tracker import OUTCOME_RUNNING
from ...package_files import candidate_dirs

NAV_STATE_TYPE = "drl_nav/msg/NavState"
TF_MESSAGE_TYPE = "tf2_msgs/msg/TFMessage"
TF_MESSAGE_DEFINITION = "geometry_msgs/TransformStamped[] transforms\n"
"""tf2_msgs/TFMessage.msg (md5 94810edda583a504dfda3829e70d7eec)."""
MOVER_TYPES = (("Mover.msg", "drl_nav/msg/Mover"), ("MoverArray.msg", "drl_nav/msg/MoverArray"))
"""drl_nav's mover messages, registered from msg/ beside NavState.msg."""
MARKER_ARRAY_TYPE = "visualization_msgs/msg/MarkerArray"
ACTIVE_SUFFIX = ".active"
"""Suffix of a bag while it is written (as rosbag record's ``.bag.active``)."""


@dataclass(frozen=True)
class BagConfig:
    """Topic and frame names of the recorded bags (those of the world node and gazebo_env, robot 'r1')."""

    scan_topic: str = "/scan"
    """sensor_msgs/LaserScan."""
    odom_topic: str = "/odom"
    """nav_msgs/Odometry."""
    cmd_vel_topic: str = "/r1/cmd_vel"
    """geometry_msgs/Twist."""
    tf_topic: str = "/tf"
    """tf2_msgs/TFMessage."""
    nav_state_topic: str = "/r1/nav_state"
    """drl_nav/NavState."""
    goal_topic: str = "/goal"
    """geometry_msgs/PoseStamped, latched."""
    map_topic: str = "/map"
    """nav_msgs/OccupancyGrid, latched."""
    movers_topic: str = "/movers"
    """visualization_msgs/MarkerArray (worlds with movers)."""
    movers_truth_topic: str = "/movers/ground_truth"
    """drl_nav/MoverArray (worlds with movers)."""
    map_frame: str = "map"
    odom_frame: str = "odom"
    base_frame: str = "base_link"
    laser_frame: str = "laser"
    callerid: str = "/drl_nav_eval"
    """Publisher name stored in the connection headers."""


def nav_state_definition_path() -> str:
    """``msg/NavState.msg`` of the pip install, source tree or catkin install space (``$DRL_NAV_MSG_DIR`` overrides)."""
    candidates = [os.environ.get("DRL_NAV_MSG_DIR", "")] + candidate_dirs("msg")
    for folder in candidates:
        path = os.path.join(folder, "NavState.msg")
        if folder and os.path.isfile(path):
            return os.path.normpath(path)
    raise FileNotFoundError("NavState.msg not found in %s" % ", ".join(c for c in candidates if c))


@functools.lru_cache(maxsize=1)
def ros1_typestore() -> Any:
    """rosbags' ROS1 noetic type store with drl_nav/NavState and tf2_msgs/TFMessage added."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC)
    with open(nav_state_definition_path()) as handle:
        types = get_types_from_msg(handle.read(), NAV_STATE_TYPE)
    types.update(get_types_from_msg(TF_MESSAGE_DEFINITION, TF_MESSAGE_TYPE))
    folder = os.path.dirname(nav_state_definition_path())
    for name, msgtype in MOVER_TYPES:
        with open(os.path.join(folder, name)) as handle:
            types.update(get_types_from_msg(handle.read(), msgtype))
    store.register(types)
    return store


def message_definition(store: Any, msgtype: str) -> Tuple[str, str]:
    """(definition, md5sum) of a connection of ``msgtype`` (rosbags' name, ``pkg/msg/Name``): ROS's text where
    its genpy class is importable and agrees on the md5sum, else rosbags' (see the module docstring)."""
    text, digest = store.generate_msgdef(msgtype)
    ros = _genpy_definition(msgtype)
    return ros if ros is not None and ros[1] == digest else (text, digest)


@functools.lru_cache(maxsize=None)
def _genpy_definition(msgtype: str) -> Optional[Tuple[str, str]]:
    """``(_full_text, _md5sum)`` of ROS's Python message class for ``msgtype``, or None without it."""
    package, _, name = msgtype.partition("/msg/")
    try:
        module = importlib.import_module(package + ".msg")
        cls = getattr(module, name)
        return str(cls._full_text), str(cls._md5sum)
    except (ImportError, AttributeError):
        return None


def split_stamp(seconds: float) -> Tuple[int, int]:
    """(sec, nsec) of a time in s."""
    total = int(round(seconds * 1e9))
    return total // 1_000_000_000, total % 1_000_000_000


class _Messages:
    """Builds rosbags message objects from the env's plain data."""

    def __init__(self, store: Any, config: BagConfig) -> None:
        self.t = store.types
        self.config = config

    def time(self, seconds: float) -> Any:
        sec, nsec = split_stamp(seconds)
        return self.t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec)

    def header(self, seconds: float, frame: str) -> Any:
        return self.t["std_msgs/msg/Header"](seq=0, stamp=self.time(seconds), frame_id=frame)

    def vector(self, x: float = 0.0, y: float = 0.0, z: float = 0.0) -> Any:
        return self.t["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))

    def quaternion(self, yaw: float) -> Any:
        return self.t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))

    def pose(self, x: float, y: float, yaw: float) -> Any:
        point = self.t["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0)
        return self.t["geometry_msgs/msg/Pose"](position=point, orientation=self.quaternion(yaw))

    def scan(self, scan: Any, seconds: float) -> Any:
        return self.t["sensor_msgs/msg/LaserScan"](
            header=self.header(seconds, self.config.laser_frame), angle_min=float(scan.angle_min),
            angle_max=float(scan.angle_max), angle_increment=float(scan.angle_increment),
            time_increment=float(scan.time_increment), scan_time=float(scan.scan_time),
            range_min=float(scan.range_min), range_max=float(scan.range_max),
            ranges=np.asarray(scan.ranges, dtype=np.float32), intensities=np.zeros(0, dtype=np.float32))

    def odometry(self, pose: Any, twist: Any, seconds: float) -> Any:
        t = self.t
        twist_msg = t["geometry_msgs/msg/Twist"](linear=self.vector(twist.v), angular=self.vector(z=twist.omega))
        return t["nav_msgs/msg/Odometry"](
            header=self.header(seconds, self.config.odom_frame), child_frame_id=self.config.base_frame,
            pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=self.pose(pose.x, pose.y, pose.yaw),
                                                           covariance=np.zeros(36)),
            twist=t["geometry_msgs/msg/TwistWithCovariance"](twist=twist_msg, covariance=np.zeros(36)))

    def twist(self, v: float, omega: float) -> Any:
        return self.t["geometry_msgs/msg/Twist"](linear=self.vector(v), angular=self.vector(z=omega))

    def transform(self, parent: str, child: str, x: float, y: float, yaw: float, seconds: float) -> Any:
        transform = self.t["geometry_msgs/msg/Transform"](translation=self.vector(x, y), rotation=self.quaternion(yaw))
        return self.t["geometry_msgs/msg/TransformStamped"](
            header=self.header(seconds, parent), child_frame_id=child, transform=transform)

    def tf(self, pose: Any, seconds: float) -> Any:
        c = self.config
        return self.t[TF_MESSAGE_TYPE](transforms=[
            self.transform(c.map_frame, c.odom_frame, 0.0, 0.0, 0.0, seconds),
            self.transform(c.odom_frame, c.base_frame, pose.x, pose.y, pose.yaw, seconds),
            self.transform(c.base_frame, c.laser_frame, 0.0, 0.0, 0.0, seconds),
        ])

    def goal(self, goal: Tuple[float, float], seconds: float) -> Any:
        return self.t["geometry_msgs/msg/PoseStamped"](
            header=self.header(seconds, self.config.map_frame), pose=self.pose(goal[0], goal[1], 0.0))

    def occupancy(self, grid: Any, seconds: float) -> Any:
        info = self.t["nav_msgs/msg/MapMetaData"](
            map_load_time=self.time(seconds), resolution=float(grid.resolution), width=int(grid.width),
            height=int(grid.height), origin=self.pose(grid.origin[0], grid.origin[1], grid.origin[2]))
        # Row-major from the lowest row (row 0 = lowest y), as ROS expects.
        data = np.ascontiguousarray(grid.values, dtype=np.int8).ravel()
        return self.t["nav_msgs/msg/OccupancyGrid"](header=self.header(seconds, self.config.map_frame), info=info,
                                                    data=data)

    def mover_markers(self, states: Any, seconds: float) -> Any:
        """One CYLINDER (disc) or CUBE (box) marker per mover, as drl_nav.ros.mover_msgs draws them."""
        from ...sim.mover_config import DISPLAY_RGBA

        t = self.t
        markers = []
        for state in states:
            disc = state.shape == "disc"
            markers.append(t["visualization_msgs/msg/Marker"](
                header=self.header(seconds, self.config.map_frame), ns="movers", id=int(state.id),
                type=3 if disc else 1, action=0, pose=self.pose(state.x, state.y, 0.0),
                scale=self.vector(state.sx, state.sy, 0.5),
                color=t["std_msgs/msg/ColorRGBA"](*(float(v) for v in DISPLAY_RGBA[state.shape])),
                lifetime=t["builtin_interfaces/msg/Duration"](sec=0, nanosec=0), frame_locked=False, points=[],
                colors=[], text="", mesh_resource="", mesh_use_embedded_materials=False))
        for marker in markers:
            marker.pose.position.z = 0.25
        return t[MARKER_ARRAY_TYPE](markers=markers)

    def mover_array(self, states: Any, seconds: float) -> Any:
        """drl_nav/MoverArray: each mover's id, shape, motion, pose (theta = heading), velocity and size."""
        t = self.t
        movers = [t["drl_nav/msg/Mover"](
            id=int(s.id), shape=s.shape, motion=s.motion,
            pose=t["geometry_msgs/msg/Pose2D"](x=float(s.x), y=float(s.y), theta=float(s.heading)),
            velocity=self.vector(s.vx, s.vy), size_x=float(s.sx), size_y=float(s.sy)) for s in states]
        return t["drl_nav/msg/MoverArray"](header=self.header(seconds, self.config.map_frame), movers=movers)

    def nav_state(self, obs: np.ndarray, info: Dict[str, Any], reward: float, terminated: bool, truncated: bool,
                  seconds: float, episode: Optional[int] = None) -> Any:
        """``episode``: the NavState's episode number (None: the env's count, ``info['episode']``)."""
        state = np.asarray(obs, dtype=np.float32)
        if state.shape != (24,):
            raise ValueError("drl_nav/NavState holds a float32[24] state, got shape %s" % (state.shape,))
        number = info.get("episode", 0) if episode is None else episode
        return self.t[NAV_STATE_TYPE](
            header=self.header(seconds, self.config.map_frame), episode=int(number),
            step=int(info["step"]), state=state, reward=float(reward), terminated=bool(terminated),
            truncated=bool(truncated), outcome=str(info.get("outcome", OUTCOME_RUNNING)),
            distance_to_goal=float(info["distance_to_goal"]))


class EpisodeBagWriter:
    """Writes one episode: :meth:`start` after the reset, :meth:`step` after every step, then :meth:`close`.

    The bag is written to ``path + ".active"``; :meth:`close` renames it to ``path`` if the episode
    ended (a terminated or truncated step was written) and deletes it otherwise.  An existing file
    at ``path`` (an earlier run's) is removed at the start.
    """

    def __init__(self, path: str, config: BagConfig = None, episode: Optional[int] = None) -> None:
        from rosbags.rosbag1 import Writer

        self.path = path
        self.episode = episode
        """NavState's episode number (the episode's index in its plan); None: the env's own count."""
        self.active_path = path + ACTIVE_SUFFIX
        self.config = config or BagConfig()
        self.store = ros1_typestore()
        self.messages = _Messages(self.store, self.config)
        self.complete = False
        """Whether the episode's last step (terminated or truncated) has been written."""
        folder = os.path.dirname(os.path.abspath(path))
        os.makedirs(folder, exist_ok=True)
        for stale in (path, self.active_path):
            if os.path.exists(stale):
                os.remove(stale)
        self.writer = Writer(self.active_path)
        self.writer.open()
        self._connections: Dict[str, Any] = {}
        self.counts: Dict[str, int] = {}
        self._clock_offset = 0.0
        """Simulator time (s) before this episode's reset tick, taken off every stamp."""

    def _write(self, topic: str, msgtype: str, message: Any, seconds: float, latching: bool = False) -> None:
        connection = self._connections.get(topic)
        if connection is None:
            msgdef, md5sum = message_definition(self.store, msgtype)
            connection = self.writer.add_connection(topic, msgtype, msgdef=msgdef, md5sum=md5sum,
                                                    callerid=self.config.callerid, latching=1 if latching else None)
            self._connections[topic] = connection
        stamp_ns = int(round(seconds * 1e9))
        self.writer.write(connection, stamp_ns, self.store.serialize_ros1(message, msgtype))
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def start(self, env: Any, obs: np.ndarray, info: Dict[str, Any]) -> None:
        """The reset: map, goal, and the first scan, odometry, tf and nav state."""
        c, m = self.config, self.messages
        # The env's clock runs on over every episode it has played (other agents', other chunks under --jobs):
        # stamp from this reset on, as a fresh simulator's first reset (one tick), so a bag is the same however
        # the episodes were scheduled, and the bags of one episode by two agents line up.
        self._clock_offset = env.simulator.time - env.simulator.config.dt
        now = self._episode_time(env.simulator.time)
        self._write(c.map_topic, "nav_msgs/msg/OccupancyGrid", m.occupancy(env.simulator.occupancy_with_boxes(), now),
                    now, latching=True)
        self._write(c.goal_topic, "geometry_msgs/msg/PoseStamped", m.goal(info["goal"], now), now, latching=True)
        self._observation(env, obs, info, 0.0, False, False, now)

    def step(self, env: Any, command_time: float, obs: np.ndarray, reward: float, terminated: bool,
             truncated: bool, info: Dict[str, Any]) -> None:
        """One step: the command given at ``command_time`` (s), then what the robot saw after it."""
        command = info["velocity"]
        self._write(self.config.cmd_vel_topic, "geometry_msgs/msg/Twist", self.messages.twist(command.v, command.omega),
                    self._episode_time(command_time))
        self._observation(env, obs, info, reward, terminated, truncated, self._episode_time(env.simulator.time))
        if terminated or truncated:
            self.complete = True

    def _episode_time(self, sim_time: float) -> float:
        """The bag's stamp of simulator time ``sim_time``, s (see :meth:`start`)."""
        return sim_time - self._clock_offset

    def _observation(self, env: Any, obs: np.ndarray, info: Dict[str, Any], reward: float, terminated: bool,
                     truncated: bool, now: float) -> None:
        c, m = self.config, self.messages
        scan = info.get("scan")
        if scan is None:
            raise KeyError("EpisodeBagWriter needs info['scan'] (see drl_nav.eval.episodes.runner.ScanTap)")
        pose = info["pose"]
        self._write(c.tf_topic, TF_MESSAGE_TYPE, m.tf(pose, now), now)
        self._write(c.scan_topic, "sensor_msgs/msg/LaserScan", m.scan(scan, now), now)
        self._write(c.odom_topic, "nav_msgs/msg/Odometry", m.odometry(pose, info["twist"], now), now)
        state = m.nav_state(obs, info, reward, terminated, truncated, now, self.episode)
        self._write(c.nav_state_topic, NAV_STATE_TYPE, state, now)
        movers = env.simulator.mover_states()
        if movers:
            self._write(c.movers_topic, MARKER_ARRAY_TYPE, m.mover_markers(movers, now), now)
            self._write(c.movers_truth_topic, "drl_nav/msg/MoverArray", m.mover_array(movers, now), now)

    def close(self) -> None:
        """Close the bag: a complete episode gets its final name, an incomplete one is deleted.

        Also the way to abandon a bag (call it before the episode's end); closing twice does nothing.
        """
        if self.writer is None:
            return
        writer, self.writer = self.writer, None
        try:
            writer.close()  # writes the index: only then is the bag whole
        except BaseException:
            _remove(self.active_path)
            raise
        if self.complete:
            os.replace(self.active_path, self.path)
        else:
            _remove(self.active_path)


def remove_active_bags(folder: str) -> List[str]:
    """Delete every ``*.bag.active`` under ``folder`` (bags of episodes cut short); returns their paths."""
    removed = []
    for root, _, files in os.walk(folder):
        for name in files:
            if name.endswith(".bag" + ACTIVE_SUFFIX):
                _remove(os.path.join(root, name))
                removed.append(os.path.join(root, name))
    return removed


def _remove(path: str) -> None:
    try:
        os.remove(path)
    except FileNotFoundError:
        pass


def read_bag_summary(path: str) -> Dict[str, Any]:
    """Topics (type, md5sum, message count) and time range (s) of a ROS1 bag, read with rosbags."""
    from rosbags.rosbag1 import Reader

    with Reader(path) as reader:
        topics = {}
        for connection in reader.connections:
            entry = topics.setdefault(connection.topic, {"type": connection.msgtype, "md5sum": connection.digest,
                                                         "count": 0})
            entry["count"] += connection.msgcount
        return {"topics": topics, "start": reader.start_time * 1e-9, "end": reader.end_time * 1e-9,
                "message_count": reader.message_count}


def read_bag_messages(path: str, topic: str) -> list:
    """Every message on ``topic`` as (time in s, deserialised rosbags object), in time order."""
    from rosbags.rosbag1 import Reader

    store = ros1_typestore()
    out = []
    with Reader(path) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        for connection, stamp, raw in reader.messages(connections=connections):
            out.append((stamp * 1e-9, store.deserialize_ros1(raw, connection.msgtype)))
    return out


def bag_path(out: str, agent: str, world: str, index: int) -> str:
    """``OUT/bags/<agent>/<world>/episode_XXX.bag``."""
    return os.path.join(out, "bags", agent, world, "episode_%03d.bag" % index)
