#!/usr/bin/env python3
"""Watches a running drl_nav launch (test.launch, robot.launch) from outside and prints what it saw as JSON.

    launch_probe.py watch SECONDS [--ns NS]...   record each namespace's odometry, NavStates and
                                                 EpisodeResults for SECONDS wall seconds, after the
                                                 first NavState of every namespace
    launch_probe.py goal X Y TOPIC SECONDS       after the first odometry, publish a PoseStamped goal
                                                 (X, Y) on TOPIC (stamped now), then record SECONDS
    launch_probe.py moved METRES STEPS           wait until the robot is METRES from where its episode
                                                 started, STEPS steps into it (its path is drawn)

Topics per namespace NS: NS/odom (or --odom), NS/r1/nav_state, NS/r1/episode_result; --clock also
records NS/clock (the sim clock of a run whose /clock is remapped into its namespace).
"""
import argparse
import json
import math
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock

from drl_nav.msg import EpisodeResult, NavState


class Watcher:
    def __init__(self, ns, odom_topic=None, clock=False):
        self.ns = ns.rstrip("/")
        self.odom, self.states, self.results, self.clock = [], [], [], []
        self.cond = threading.Condition()
        odom_topic = odom_topic or self.ns + "/odom"
        rospy.Subscriber(odom_topic, Odometry, self._on_odom, queue_size=100)
        rospy.Subscriber(self.ns + "/r1/nav_state", NavState, self._on_state, queue_size=100)
        rospy.Subscriber(self.ns + "/r1/episode_result", EpisodeResult, self._on_result, queue_size=100)
        if clock:
            rospy.Subscriber(self.ns + "/clock", Clock, self._on_clock, queue_size=100)

    def _append(self, records, record):
        with self.cond:
            records.append(record)
            self.cond.notify_all()

    def _on_odom(self, msg):
        pose, twist = msg.pose.pose.position, msg.twist.twist
        self._append(self.odom, [msg.header.stamp.to_sec(), pose.x, pose.y, twist.linear.x, twist.angular.z])

    def _on_state(self, msg):
        self._append(self.states, [msg.episode, msg.step, msg.outcome, msg.distance_to_goal,
                                   msg.header.stamp.to_sec()])

    def _on_result(self, msg):
        self._append(self.results, {"episode": msg.episode, "outcome": msg.outcome, "steps": msg.steps,
                                    "goal": [msg.goal.x, msg.goal.y]})

    def _on_clock(self, msg):
        self._append(self.clock, msg.clock.to_sec())

    def wait_for(self, predicate, timeout, what):
        with self.cond:
            if not self.cond.wait_for(predicate, timeout=timeout):
                raise SystemExit("%s: timed out waiting for %s; saw %d odometry, %d states"
                                 % (self.ns or "/", what, len(self.odom), len(self.states)))

    def moved(self, metres, steps):
        """Whether the current episode has lasted ``steps`` steps and gone ``metres`` from its start (m)."""
        if not self.states or self.states[-1][1] < steps or len(self.odom) < 2:
            return False
        episode_start = self.states[-1][4] - 0.1 * self.states[-1][1]  # control period 0.1 s
        poses = [o for o in self.odom if o[0] >= episode_start - 1e-6]
        if not poses:
            return False
        return math.hypot(poses[-1][1] - poses[0][1], poses[-1][2] - poses[0][2]) >= metres

    def report(self):
        with self.cond:
            return {"odom": self.odom, "states": self.states, "results": self.results, "clock": self.clock}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("mode", choices=["watch", "goal", "moved"])
    parser.add_argument("args", nargs="*")
    parser.add_argument("--ns", action="append", default=None)
    parser.add_argument("--odom", default=None)
    parser.add_argument("--clock", action="store_true")
    parser.add_argument("--timeout", type=float, default=60.0)
    options = parser.parse_args()
    rospy.init_node("launch_probe", anonymous=True)
    namespaces = options.ns or [""]
    watchers = [Watcher(ns, options.odom, options.clock) for ns in namespaces]
    if options.mode == "watch":
        seconds = float(options.args[0])
        for watcher in watchers:
            watcher.wait_for(lambda w=watcher: w.states, options.timeout, "a first NavState")
    elif options.mode == "moved":
        metres, steps = float(options.args[0]), int(options.args[1])
        watchers[0].wait_for(lambda: watchers[0].moved(metres, steps), options.timeout, "the robot to move")
        seconds = 0.0
    else:
        x, y, topic, seconds = float(options.args[0]), float(options.args[1]), options.args[2], float(options.args[3])
        watcher = watchers[0]
        goal_pub = rospy.Publisher(topic, PoseStamped, queue_size=1)
        watcher.wait_for(lambda: watcher.odom, options.timeout, "odometry")
        deadline = time.time() + 20
        while goal_pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.02)
        goal = PoseStamped()
        goal.header.stamp = rospy.Time.now()  # as rviz's 2D Nav Goal stamps it
        goal.header.frame_id = "map"
        goal.pose.position.x, goal.pose.position.y = x, y
        goal.pose.orientation.w = 1.0
        goal_pub.publish(goal)
        watcher.wait_for(lambda: watcher.states, options.timeout, "the episode toward the goal")
    time.sleep(seconds)
    print(json.dumps({w.ns or "/": w.report() for w in watchers}))


if __name__ == "__main__":
    main()
