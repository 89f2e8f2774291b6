#!/usr/bin/env python3
"""Subscribe (with the installed message types) to the topics of an episode bag; print what arrived as JSON.

    bag_listen.py N_NAV_STATES TIMEOUT_S

Exits once N nav states, the map and the goal have arrived, or after TIMEOUT_S wall seconds.  Typed
subscribers connect only when the publisher's md5sum matches, so arriving messages prove that the
bag's connection headers are right.  use_sim_time stays off.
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

from drl_nav.msg import NavState

TOPICS = {"/scan": LaserScan, "/odom": Odometry, "/r1/cmd_vel": Twist, "/tf": TFMessage, "/goal": PoseStamped,
          "/map": OccupancyGrid, "/r1/nav_state": NavState, "/clock": Clock}


def main():
    wanted, timeout = int(sys.argv[1]), float(sys.argv[2])
    rospy.init_node("bag_listener")
    counts = {topic: 0 for topic in TOPICS}
    nav_states, map_size, clock = [], [], []
    lock = threading.Lock()

    def callback(topic):
        def keep(msg):
            with lock:
                counts[topic] += 1
                if topic == "/r1/nav_state":
                    nav_states.append([msg.step, msg.outcome, msg.header.stamp.to_sec(), len(msg.state)])
                elif topic == "/map":
                    map_size.extend([msg.info.width, msg.info.height])
                elif topic == "/clock":
                    clock.append(msg.clock.to_sec())
        return keep

    for topic, kind in TOPICS.items():
        rospy.Subscriber(topic, kind, callback(topic), queue_size=1000)
    deadline = time.time() + timeout
    while time.time() < deadline and not rospy.is_shutdown():
        with lock:
            if counts["/r1/nav_state"] >= wanted and counts["/map"] and counts["/goal"]:
                break
        time.sleep(0.05)
    time.sleep(0.3)  # let the last cmd_vel and clock messages in
    with lock:
        print(json.dumps({"counts": counts, "nav_states": nav_states, "map": map_size,
                          "clock": [min(clock), max(clock)] if clock else [],
                          "use_sim_time": rospy.get_param("/use_sim_time", False)}))


if __name__ == "__main__":
    main()
