"""Message <-> plain-data conversions; each is a field copy, no algorithm code."""
from __future__ import annotations

import math

import numpy as np
import rospy
from geometry_msgs.msg import Point, PoseStamped, Quaternion, TransformStamped
from geometry_msgs.msg import Pose2D as Pose2DMsg
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

from ..sim.occupancy import OccupancyGrid
from ..sim.types import Pose2D, Scan, Twist2D


def yaw_to_quaternion(yaw: float) -> Quaternion:
    return Quaternion(0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def quaternion_to_yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def scan_to_msg(scan: Scan, stamp: rospy.Time, frame_id: str) -> LaserScan:
    msg = LaserScan()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.angle_min = scan.angle_min
    msg.angle_max = scan.angle_max
    msg.angle_increment = scan.angle_increment
    msg.time_increment = scan.time_increment
    msg.scan_time = scan.scan_time
    msg.range_min = scan.range_min
    msg.range_max = scan.range_max
    msg.ranges = scan.ranges.tolist()
    return msg


def msg_to_scan(msg: LaserScan) -> Scan:
    return Scan(
        angle_min=msg.angle_min,
        angle_max=msg.angle_max,
        angle_increment=msg.angle_increment,
        range_min=msg.range_min,
        range_max=msg.range_max,
        ranges=np.asarray(msg.ranges, dtype=np.float32),
        time_increment=msg.time_increment,
        scan_time=msg.scan_time,
    )


def odometry_msg(pose: Pose2D, twist: Twist2D, stamp: rospy.Time, odom_frame: str, base_frame: str) -> Odometry:
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = odom_frame
    msg.child_frame_id = base_frame
    msg.pose.pose.position.x = pose.x
    msg.pose.pose.position.y = pose.y
    msg.pose.pose.orientation = yaw_to_quaternion(pose.yaw)
    msg.twist.twist.linear.x = twist.v
    msg.twist.twist.angular.z = twist.omega
    return msg


def odometry_to_pose_twist(msg: Odometry):
    """(Pose2D, Twist2D) of an ``nav_msgs/Odometry``: pose in its frame, twist in the child frame."""
    p = msg.pose.pose
    pose = Pose2D(p.position.x, p.position.y, quaternion_to_yaw(p.orientation))
    return pose, Twist2D(msg.twist.twist.linear.x, msg.twist.twist.angular.z)


def transform_msg(parent: str, child: str, pose: Pose2D, stamp: rospy.Time) -> TransformStamped:
    msg = TransformStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = parent
    msg.child_frame_id = child
    msg.transform.translation.x = pose.x
    msg.transform.translation.y = pose.y
    msg.transform.rotation = yaw_to_quaternion(pose.yaw)
    return msg


def occupancy_msg(grid: OccupancyGrid, stamp: rospy.Time, frame_id: str) -> OccupancyGridMsg:
    msg = OccupancyGridMsg()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.info.map_load_time = stamp
    msg.info.resolution = grid.resolution
    msg.info.width = grid.width
    msg.info.height = grid.height
    msg.info.origin.position.x = grid.origin[0]
    msg.info.origin.position.y = grid.origin[1]
    msg.info.origin.orientation = yaw_to_quaternion(grid.origin[2])
    msg.data = grid.values.ravel().tolist()  # row-major from the lowest row, as ROS expects
    return msg


def msg_to_occupancy(msg: OccupancyGridMsg) -> OccupancyGrid:
    """A ``nav_msgs/OccupancyGrid`` as the simulator's grid (row 0 at the lowest y, as ROS sends it)."""
    info = msg.info
    values = np.asarray(msg.data, dtype=np.int8).reshape(int(info.height), int(info.width))
    origin = (info.origin.position.x, info.origin.position.y, quaternion_to_yaw(info.origin.orientation))
    return OccupancyGrid(values, float(info.resolution), origin)


def goal_msg(goal, stamp: rospy.Time, frame_id: str) -> PoseStamped:
    msg = PoseStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.pose.position.x = goal[0]
    msg.pose.position.y = goal[1]
    msg.pose.orientation.w = 1.0
    return msg


def pose2d_msg(pose: Pose2D) -> Pose2DMsg:
    return Pose2DMsg(pose.x, pose.y, pose.yaw)


def point_msg(xy) -> Point:
    return Point(xy[0], xy[1], 0.0)
