#!/usr/bin/env python3
"""Floods a running world_node + gazebo_env with bad input for SECONDS wall seconds; prints counts as JSON.

    flood_probe.py SECONDS

Sent round-robin, as fast as rospy publishes: r1/cmd_vel Twists with NaN, +-inf and +-1e308 speeds;
scans with NaN / inf ranges, no beams, 20,000 beams, a zero or NaN angle increment and NaN range_max;
odometry with NaN and inf poses; goals with NaN and inf coordinates.
"""
import json
import math
import sys
import time

import rospy
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

BAD = [math.nan, math.inf, -math.inf, 1e308, -1e308]


def twists():
    for v in BAD:
        for w in BAD + [0.5]:
            msg = Twist()
            msg.linear.x, msg.angular.z = v, w
            yield msg


def scans(stamp):
    shapes = [(360, math.nan, math.pi / 359), (360, math.inf, math.pi / 359), (0, 1.0, math.pi / 359),
              (20000, 1.0, math.pi / 19999), (360, 1.0, 0.0), (360, 1.0, math.nan)]
    for beams, value, increment in shapes:
        msg = LaserScan()
        msg.header.stamp = stamp
        msg.header.frame_id = "laser"
        msg.angle_min = -math.pi / 2
        msg.angle_increment = increment
        msg.angle_max = msg.angle_min + increment * max(beams - 1, 0) if math.isfinite(increment) else math.nan
        msg.range_max = 10.0 if beams != 20000 else math.nan
        msg.ranges = [value] * beams
        yield msg


def odometries(stamp):
    for value in BAD:
        msg = Odometry()
        msg.header.stamp = stamp
        msg.pose.pose.position.x = value
        msg.pose.pose.orientation.w = value
        yield msg


def goals(stamp):
    for value in BAD[:3]:
        msg = PoseStamped()
        msg.header.stamp = stamp
        msg.pose.position.x = value
        msg.pose.position.y = 1.0
        yield msg


def main():
    seconds = float(sys.argv[1])
    rospy.init_node("flood_probe", anonymous=True)
    cmd = rospy.Publisher("/r1/cmd_vel", Twist, queue_size=100)
    scan = rospy.Publisher("/scan", LaserScan, queue_size=100)
    odom = rospy.Publisher("/odom", Odometry, queue_size=100)
    goal = rospy.Publisher("/goal", PoseStamped, queue_size=100)
    deadline = time.monotonic() + 5.0
    while cmd.get_num_connections() == 0 or scan.get_num_connections() == 0 or odom.get_num_connections() == 0:
        if time.monotonic() > deadline:
            raise SystemExit("the nodes did not connect to the flood")
        time.sleep(0.05)
    sent = {"cmd_vel": 0, "scan": 0, "odom": 0, "goal": 0}
    end = time.monotonic() + seconds
    while time.monotonic() < end and not rospy.is_shutdown():
        stamp = rospy.Time.now()
        for msg in twists():
            cmd.publish(msg)
            sent["cmd_vel"] += 1
        for msg in scans(stamp):
            scan.publish(msg)
            sent["scan"] += 1
        for msg in odometries(stamp):
            odom.publish(msg)
            sent["odom"] += 1
        for msg in goals(stamp):
            goal.publish(msg)
            sent["goal"] += 1
    print(json.dumps(sent))


if __name__ == "__main__":
    main()
