"""Stage 1 of ``python -m drl_nav demo``: a headless world over real ROS, summarised.

Starts a private roscore, roslaunches ``world.launch`` headless, drives the robot
for a few seconds, prints what was published on each topic, and saves a PNG of
the world with the last scan received over ROS.
"""
from __future__ import annotations

import os
import threading
import time
from collections import defaultdict
from typing import Dict

import cv2
import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan

from ..sim import Simulator, World
from ..sim.render import render_world
from ..sim.types import Pose2D
from . import conversions as conv
from .launcher import PrivateRosMaster

TOPICS = (
    ("/scan", LaserScan), ("/odom", Odometry), ("/map", OccupancyGridMsg), ("/goal", PoseStamped), ("/clock", Clock),
)


def run_world_demo(out_dir: str, world: str = "train", seconds: float = 4.0, seed: int = 0) -> Dict[str, dict]:
    """Run the world node headless for ``seconds`` of wall time; return per-topic figures."""
    from drl_nav.msg import Contact

    os.makedirs(out_dir, exist_ok=True)
    with PrivateRosMaster() as master:
        master.launch("world.launch", {"world": world, "mode": "realtime", "seed": seed})
        rospy.init_node("drl_nav_demo", anonymous=True, disable_signals=True)
        counts: Dict[str, int] = defaultdict(int)
        first: Dict[str, float] = {}
        last: Dict[str, object] = {}
        lock = threading.Lock()

        def recorder(topic):
            def callback(msg):
                with lock:
                    counts[topic] += 1
                    first.setdefault(topic, time.monotonic())
                    last[topic] = msg
            return callback

        for topic, kind in TOPICS + (("/contact", Contact),):
            rospy.Subscriber(topic, kind, recorder(topic), queue_size=50)
        cmd = rospy.Publisher("r1/cmd_vel", Twist, queue_size=1)
        deadline = time.monotonic() + 30
        while "/scan" not in counts and time.monotonic() < deadline:
            time.sleep(0.05)
        if "/scan" not in counts:
            raise RuntimeError("world node published nothing; its log:\n" + master.log("world")[-3000:])
        start = time.monotonic()
        twist = Twist()
        twist.linear.x, twist.angular.z = 0.4, 0.3
        while time.monotonic() - start < seconds:
            cmd.publish(twist)
            time.sleep(0.1)
        with lock:
            figures = {}
            for topic, _ in TOPICS + (("/contact", None),):
                elapsed = max(time.monotonic() - first.get(topic, time.monotonic()), 1e-6)
                figures[topic] = {"messages": counts[topic], "rate_hz": counts[topic] / elapsed}
            scan_msg, odom_msg = last["/scan"], last["/odom"]
        figures["/scan"]["beams"] = len(scan_msg.ranges)
        ranges = np.asarray(scan_msg.ranges)
        figures["/scan"]["closest_m"] = round(float(np.min(ranges[np.isfinite(ranges)], initial=np.inf)), 3)
        pose, twist_now = conv.odometry_to_pose_twist(odom_msg)
        figures["/odom"]["pose"] = [round(pose.x, 3), round(pose.y, 3), round(pose.yaw, 3)]
        figures["/odom"]["v_w"] = [round(twist_now.v, 3), round(twist_now.omega, 3)]
        png = os.path.join(out_dir, "world_%s.png" % world)
        save_ros_view(world, seed, pose, conv.msg_to_scan(scan_msg), png)
        figures["png"] = png
        rospy.signal_shutdown("demo done")
    return figures


def save_ros_view(world: str, seed: int, pose: Pose2D, scan, png: str) -> None:
    """Draw the world as the node set it up (same seed), the robot at ``pose`` and the scan from ROS."""
    sim = Simulator(World.load(world))
    sim.reset(seed)
    sim.pose = pose
    image = render_world(sim, scan=scan, title="%s over ROS: robot and /scan after the demo drive" % world)
    cv2.imwrite(png, image)


def print_figures(figures: Dict[str, dict]) -> None:
    print("What the world node published (headless roslaunch, realtime mode):")
    for topic, values in figures.items():
        if topic == "png":
            continue
        extra = "  ".join("%s=%s" % (k, v) for k, v in values.items() if k not in ("messages", "rate_hz"))
        print("  %-9s %5d msgs  %6.1f Hz  %s" % (topic, values["messages"], values["rate_hz"], extra))
    print("World with its scan: %s" % figures["png"])
