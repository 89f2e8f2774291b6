"""Plain data of the ``gazebo_env`` core -> its messages (NavState, EpisodeResult, rviz markers, path)."""
from __future__ import annotations

from typing import NamedTuple, Optional, Sequence, Tuple

import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from visualization_msgs.msg import Marker

from .conversions import point_msg, pose2d_msg, yaw_to_quaternion
from .env_core import EpisodeResultData, NavStateData
from .env_sync import NS_PER_S

STATUS_HEIGHT_M = 0.4
"""Height of the status text, m (rviz frames the view on the world: about 13 px high over 20 m, 25 px over 10 m)."""
STATUS_OFFSET_M = 0.8
"""How far north of the robot's centre the status text's centre sits, m (beyond the footprint and the two
lines' half height)."""
STATUS_CHAR_WIDTH = 0.6
"""Width of one character of rviz's text, as a fraction of the text's height (its font, measured on screen)."""


class MapBounds(NamedTuple):
    """The map's extent in its frame, m (an OccupancyGrid's origin and size, origin not rotated)."""

    x_min: float
    y_min: float
    x_max: float
    y_max: float


def map_bounds_msg(msg) -> MapBounds:
    """The extent of a ``nav_msgs/OccupancyGrid`` (its origin's yaw is taken as 0, as map_server writes it)."""
    info = msg.info
    x0, y0 = info.origin.position.x, info.origin.position.y
    return MapBounds(x0, y0, x0 + info.width * info.resolution, y0 + info.height * info.resolution)


def status_anchor(x: float, y: float, text: str, bounds: Optional[MapBounds]) -> Tuple[float, float]:
    """Centre of the status text: north of the robot at (x, y), shifted along x to stay inside the map and
    put south of the robot where the map's north edge leaves no room; (x, y + offset) without bounds."""
    anchor_y = y + STATUS_OFFSET_M
    if bounds is None:
        return x, anchor_y
    half_width = 0.5 * STATUS_CHAR_WIDTH * STATUS_HEIGHT_M * max(len(line) for line in text.splitlines())
    half_height = 0.5 * STATUS_HEIGHT_M * len(text.splitlines())
    if bounds.x_max - bounds.x_min <= 2.0 * half_width:
        anchor_x = 0.5 * (bounds.x_min + bounds.x_max)
    else:
        anchor_x = min(max(x, bounds.x_min + half_width), bounds.x_max - half_width)
    if anchor_y + half_height > bounds.y_max:
        anchor_y = y - STATUS_OFFSET_M
    return anchor_x, anchor_y


def ros_time(stamp_ns: int) -> rospy.Time:
    return rospy.Time(stamp_ns // NS_PER_S, stamp_ns % NS_PER_S)


def fill_nav_state(msg, data: NavStateData, frame_id: str):
    """Fill a ``drl_nav/NavState`` in place (one message object is reused for every step)."""
    msg.header.stamp = ros_time(data.stamp)
    msg.header.frame_id = frame_id
    msg.episode = data.episode
    msg.step = data.step
    msg.state = data.state  # float32[24]: serialised straight from the numpy array
    msg.reward = data.reward
    msg.terminated = data.terminated
    msg.truncated = data.truncated
    msg.outcome = data.outcome
    msg.distance_to_goal = data.distance_to_goal
    return msg


def episode_result_msg(cls, data: EpisodeResultData, frame_id: str):
    msg = cls()
    msg.header.stamp = ros_time(data.stamp)
    msg.header.frame_id = frame_id
    msg.episode = data.episode
    msg.outcome = data.outcome
    msg.steps = data.steps
    msg.episode_return = data.episode_return
    msg.path_length = data.path_length
    msg.sim_duration = data.sim_duration
    msg.start = pose2d_msg(data.start)
    msg.goal = point_msg(data.goal)
    msg.terminated = data.terminated
    msg.truncated = data.truncated
    msg.seed = data.seed
    return msg


def goal_marker_msg(goal: Tuple[float, float], stamp_ns: int, frame_id: str, radius: float) -> Marker:
    """A green disc of the goal tolerance (at least 0.1 m) at the goal."""
    marker = Marker()
    marker.header.stamp = ros_time(stamp_ns)
    marker.header.frame_id = frame_id
    marker.ns = "goal"
    marker.id = 0
    marker.type = Marker.CYLINDER
    marker.action = Marker.ADD
    marker.pose.position = point_msg(goal)
    marker.pose.orientation.w = 1.0
    diameter = 2.0 * max(radius, 0.1)
    marker.scale.x = marker.scale.y = diameter
    marker.scale.z = 0.05
    marker.color.r, marker.color.g, marker.color.b, marker.color.a = 0.1, 0.8, 0.2, 0.8
    return marker


def path_msg(poses: Sequence, stamps: Sequence[int], frame_id: str) -> Path:
    """The episode's path so far: ``poses`` (Pose2D) with their stamps (ns)."""
    path = Path()
    path.header.frame_id = frame_id
    if stamps:
        path.header.stamp = ros_time(stamps[-1])
    for pose, stamp in zip(poses, stamps):
        entry = PoseStamped()
        entry.header.stamp = ros_time(stamp)
        entry.header.frame_id = frame_id
        entry.pose.position.x = pose.x
        entry.pose.position.y = pose.y
        entry.pose.orientation = yaw_to_quaternion(pose.yaw)
        path.poses.append(entry)
    return path


def status_marker_msg(data: NavStateData, frame_id: str, bounds: Optional[MapBounds] = None) -> Marker:
    """Text just north of the robot (clear of it in the top-down view), two short lines: episode, step and
    outcome; measured v and omega, reward. With the map's ``bounds`` it stays inside the map
    (:func:`status_anchor`)."""
    marker = Marker()
    marker.header.stamp = ros_time(data.stamp)
    marker.header.frame_id = frame_id
    marker.ns = "status"
    marker.id = 0
    marker.type = Marker.TEXT_VIEW_FACING
    marker.action = Marker.ADD
    marker.text = "ep %d  step %d  %s\nv %.2f m/s  w %+.2f rad/s  r %+.2f" % (
        data.episode, data.step, data.outcome, data.twist.v, data.twist.omega, data.reward)
    marker.pose.position.x, marker.pose.position.y = status_anchor(data.pose.x, data.pose.y, marker.text, bounds)
    marker.pose.position.z = 0.6
    marker.pose.orientation.w = 1.0
    marker.scale.z = STATUS_HEIGHT_M
    marker.color.r = marker.color.g = marker.color.b = marker.color.a = 1.0
    return marker
