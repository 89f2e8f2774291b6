#!/usr/bin/env python3
"""A test client of world_node: drives it and prints what it saw as one JSON line.

    world_probe.py lockstep N      send N commands, one at a time, and record each reply
    world_probe.py realtime SECS   listen for SECS wall seconds
    world_probe.py held SECS       (a paused lockstep world) send one command, listen for SECS wall seconds,
                                   then call unpause_physics and wait for the command's reply
"""
import json
import sys
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import OccupancyGrid, Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from tf2_msgs.msg import TFMessage

from drl_nav.msg import Contact


def main():
    mode, amount = sys.argv[1], float(sys.argv[2])
    rospy.init_node("world_probe", anonymous=True)
    seen = {"scan": [], "odom": [], "contact": [], "clock": [], "tf": [], "map": [], "goal": []}
    cond = threading.Condition()

    def keep(name, fields):
        def callback(msg):
            with cond:
                seen[name].append(fields(msg))
                cond.notify_all()
        return callback

    def stamp(msg):
        return msg.header.stamp.to_sec()

    rospy.Subscriber("/scan", LaserScan, keep("scan", lambda m: [stamp(m), m.header.frame_id, len(m.ranges),
                                                                   m.angle_min, m.angle_max, m.range_max]))
    rospy.Subscriber("/odom", Odometry, keep("odom", lambda m: [stamp(m), m.header.frame_id, m.child_frame_id,
                                                                m.pose.pose.position.x, m.pose.pose.position.y,
                                                                m.twist.twist.linear.x, m.twist.twist.angular.z]))
    rospy.Subscriber("/contact", Contact, keep("contact", lambda m: [stamp(m), m.in_contact]))
    rospy.Subscriber("/clock", Clock, keep("clock", lambda m: m.clock.to_sec()))
    rospy.Subscriber("/tf", TFMessage, keep("tf", lambda m: [[t.header.frame_id, t.child_frame_id]
                                                               for t in m.transforms]))
    rospy.Subscriber("/map", OccupancyGrid, keep("map", lambda m: [m.info.width, m.info.height, m.info.resolution,
                                                                   sum(1 for v in m.data if v == 100)]))
    rospy.Subscriber("/goal", PoseStamped, keep("goal", lambda m: [m.header.frame_id, m.pose.position.x]))
    cmd = rospy.Publisher("/r1/cmd_vel", Twist, queue_size=10)
    deadline = time.time() + 20
    while cmd.get_num_connections() == 0 or not seen["map"]:
        if time.time() > deadline:
            raise SystemExit("world_node never connected")
        time.sleep(0.05)
    if mode == "lockstep":
        replies = []
        for i in range(int(amount)):
            before = len(seen["scan"])
            twist = Twist()
            twist.linear.x, twist.angular.z = (float("nan"), 0.0) if i == 2 else (2.0, 0.3)  # NaN, out of range
            cmd.publish(twist)
            def replied(before=before):
                return len(seen["scan"]) > before and len(seen["odom"]) > before

            with cond:
                if not cond.wait_for(replied, timeout=5):
                    raise SystemExit("no reply to command %d" % i)
            replies.append(seen["scan"][-1][0])
        seen["replies"] = replies
        time.sleep(0.3)
    elif mode == "held":
        from std_srvs.srv import Empty

        before = len(seen["scan"])
        twist = Twist()
        twist.linear.x = 0.5
        cmd.publish(twist)
        time.sleep(amount)
        seen["while_paused"] = seen["scan"][before:]
        rospy.ServiceProxy("/unpause_physics", Empty)()
        with cond:
            if not cond.wait_for(lambda: len(seen["scan"]) > before, timeout=5):
                raise SystemExit("no reply to the held command after unpause_physics")
        time.sleep(0.3)
    else:
        start = time.time()
        time.sleep(amount)
        seen["wall_seconds"] = time.time() - start
    print(json.dumps(seen))


if __name__ == "__main__":
    main()
