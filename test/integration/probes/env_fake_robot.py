#!/usr/bin/env python3
"""A fake real robot for gazebo_env: /scan and /odom on wall-clock stamps (odom 5 ms after each scan).

Waits 2.6 s (the env has no goal yet), sends a goal on /move_base_simple/goal, then drives +x at
0.5 m/s toward a wall at x = 4 m (every beam reads the distance to it) and feeds bad input on the
way: a scan of NaN only, a scan with 90 beams, an odometry message from the past, and an odometry
jump of 2 m.  Ends after the laser collision; prints the NavStates and EpisodeResults as JSON.
"""
import json
import math
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

from drl_nav.msg import EpisodeResult, NavState

RATE = 20.0  # Hz
GOAL_AT = 2.6  # s after start


def laser(stamp, beams, value):
    msg = LaserScan()
    msg.header.stamp = stamp
    msg.header.frame_id = "laser"
    msg.angle_min, msg.angle_max = -math.pi / 2, math.pi / 2
    msg.angle_increment = math.pi / (beams - 1)
    msg.range_min, msg.range_max = 0.05, 10.0
    msg.ranges = [value] * beams
    return msg


def odometry(stamp, x):
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = "odom"
    msg.child_frame_id = "base_link"
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, 1.0
    msg.pose.pose.orientation.w = 1.0
    msg.twist.twist.linear.x = 0.5
    return msg


def main():
    rospy.init_node("env_fake_robot")
    states, results = [], []
    lock = threading.Lock()

    def on_state(msg):
        with lock:
            states.append([msg.episode, msg.step, list(msg.state), msg.reward, msg.terminated, msg.truncated,
                           msg.outcome, msg.distance_to_goal, msg.header.stamp.to_sec()])

    def on_result(msg):
        with lock:
            results.append({"episode": msg.episode, "outcome": msg.outcome, "steps": msg.steps})

    rospy.Subscriber("/nav_state", NavState, on_state, queue_size=100)
    rospy.Subscriber("/episode_result", EpisodeResult, on_result, queue_size=100)
    scan_pub = rospy.Publisher("/scan", LaserScan, queue_size=10)
    odom_pub = rospy.Publisher("/odom", Odometry, queue_size=10)
    goal_pub = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1)
    deadline = time.time() + 20
    while min(p.get_num_connections() for p in (scan_pub, odom_pub, goal_pub)) == 0:
        if time.time() > deadline:
            raise SystemExit("gazebo_env never subscribed")
        time.sleep(0.05)
    start = time.time()
    goal_sent = None
    done = {}
    while not rospy.is_shutdown():
        now = time.time() - start
        if goal_sent is None and now >= GOAL_AT:
            goal = PoseStamped()
            goal.header.frame_id = "map"
            goal.header.stamp = rospy.Time.now()
            goal.pose.position.x, goal.pose.position.y = 1.0, 3.0
            goal.pose.orientation.w = 1.0
            goal_pub.publish(goal)
            goal_sent = now
        moving = 0.0 if goal_sent is None else now - goal_sent
        x = 1.0 + 0.5 * max(moving - 0.3, 0.0)
        stamp = rospy.Time.now()
        beams, value = 180, 4.0 - x
        if "nan" not in done and moving > 0.8:
            done["nan"] = True
            value = float("nan")
        elif "beams" not in done and moving > 1.3:
            done["beams"] = True
            beams = 90
        scan_pub.publish(laser(stamp, beams, value))
        time.sleep(0.005)
        reported = x + (2.0 if moving > 2.3 else 0.0)  # odometry jumps by 2 m and stays there
        odom_pub.publish(odometry(stamp + rospy.Duration(0.005), reported))
        if "stale" not in done and moving > 1.8:
            done["stale"] = True
            odom_pub.publish(odometry(stamp - rospy.Duration(1.0), reported))
        with lock:
            if results and results[-1]["outcome"] == "collision":
                break
        if now > 30:
            raise SystemExit("no collision after 30 s; states: %s" % [s[:2] + s[6:7] for s in states])
        time.sleep(max(0.0, 1.0 / RATE - 0.005))
    time.sleep(0.3)
    with lock:
        print(json.dumps({"states": states, "results": results}))


if __name__ == "__main__":
    main()
