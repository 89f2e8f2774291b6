"""The simulator's movers as ROS messages: rviz markers and the ground-truth ``drl_nav/MoverArray``.

Field copies only; the movers themselves live in :mod:`drl_nav.sim.movers`.
"""
from __future__ import annotations

from typing import Sequence

import rospy
from geometry_msgs.msg import Pose2D as Pose2DMsg
from geometry_msgs.msg import Vector3
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from ..sim.mover_config import DISPLAY_RGBA, MoverState
from .conversions import yaw_to_quaternion

MARKER_NAMESPACE = "movers"
MARKER_HEIGHT = 0.5
"""Height of the drawn shapes, m (the simulator is 2D)."""


def mover_markers_msg(states: Sequence[MoverState], stamp: rospy.Time, frame_id: str,
                      clear_first: bool = False) -> MarkerArray:
    """One CYLINDER (disc) or CUBE (box) marker per mover, id = the mover's id.

    ``clear_first`` puts a DELETEALL marker in front (at a reset, so no marker of the last
    episode stays behind).
    """
    array = MarkerArray()
    if clear_first:
        clear = Marker()
        clear.header.stamp = stamp
        clear.header.frame_id = frame_id
        clear.ns = MARKER_NAMESPACE
        clear.action = Marker.DELETEALL
        array.markers.append(clear)
    for state in states:
        marker = Marker()
        marker.header.stamp = stamp
        marker.header.frame_id = frame_id
        marker.ns = MARKER_NAMESPACE
        marker.id = state.id
        disc = state.shape == "disc"
        marker.type = Marker.CYLINDER if disc else Marker.CUBE
        marker.action = Marker.ADD
        marker.pose.position.x = state.x
        marker.pose.position.y = state.y
        marker.pose.position.z = MARKER_HEIGHT / 2.0
        marker.pose.orientation = yaw_to_quaternion(0.0)  # boxes stay axis-aligned
        marker.scale.x = state.sx
        marker.scale.y = state.sy
        marker.scale.z = MARKER_HEIGHT
        marker.color = ColorRGBA(*DISPLAY_RGBA[state.shape])
        array.markers.append(marker)
    return array


def mover_array_msg(states: Sequence[MoverState], stamp: rospy.Time, frame_id: str):
    """``drl_nav/MoverArray``: every mover's id, shape, motion, pose (theta = heading), velocity and size."""
    from drl_nav.msg import Mover, MoverArray

    msg = MoverArray()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    for state in states:
        msg.movers.append(Mover(
            id=state.id, shape=state.shape, motion=state.motion,
            pose=Pose2DMsg(x=state.x, y=state.y, theta=state.heading),
            velocity=Vector3(x=state.vx, y=state.vy, z=0.0), size_x=state.sx, size_y=state.sy))
    return msg
