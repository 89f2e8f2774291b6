#!/usr/bin/env python3
"""A test agent for gazebo_env: answers NavStates with scripted actions and prints what it saw as JSON.

    env_probe.py script SPEC.json   answer each running state of SPEC's first `episodes` episodes with
                                    SPEC's action for (episode, step), then listen SPEC's `after` s
    env_probe.py listen SECONDS     record states for SECONDS wall seconds, answering each running
                                    state with SPEC-less constant --action
    env_probe.py goal X Y TOPIC     after the first state, publish a PoseStamped goal (X, Y) on TOPIC,
                                    wait, answer the state, and record what follows

--prefix (default /r1) names the namespace of nav_state, episode_result and cmd_vel.
"""
import argparse
import json
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped, Twist

from drl_nav.env import EnvConfig, action_to_velocity
from drl_nav.msg import EpisodeResult, NavState


class Probe:
    def __init__(self, prefix, actions=None):
        self.actions = actions  # callable (episode, step) -> action, or None: do not answer
        self.states = []
        self.results = []
        self.cond = threading.Condition()
        self.cmd = rospy.Publisher(prefix + "/cmd_vel", Twist, queue_size=10)
        self._config = EnvConfig()
        rospy.Subscriber(prefix + "/episode_result", EpisodeResult, self._on_result, queue_size=100)
        rospy.Subscriber(prefix + "/nav_state", NavState, self._on_state, queue_size=100, tcp_nodelay=True)

    def wait_connected(self, timeout=20.0):
        deadline = time.time() + timeout
        while self.cmd.get_num_connections() == 0:
            if time.time() > deadline:
                raise SystemExit("nobody subscribes %s" % self.cmd.resolved_name)
            time.sleep(0.02)

    def send(self, action):
        command = action_to_velocity(action, self._config)
        twist = Twist()
        twist.linear.x, twist.angular.z = command.v, command.omega
        self.cmd.publish(twist)

    def _on_state(self, msg):
        record = [msg.episode, msg.step, list(msg.state), msg.reward, msg.terminated, msg.truncated, msg.outcome,
                  msg.distance_to_goal, msg.header.stamp.to_sec(), time.time()]
        with self.cond:
            self.states.append(record)
            self.cond.notify_all()
        if self.actions is None or msg.terminated or msg.truncated:
            return
        action = self.actions(msg.episode, msg.step)
        if action is not None:
            self.wait_connected()
            self.send(action)

    def _on_result(self, msg):
        record = {"episode": msg.episode, "outcome": msg.outcome, "steps": msg.steps,
                  "episode_return": msg.episode_return, "path_length": msg.path_length,
                  "sim_duration": msg.sim_duration, "start": [msg.start.x, msg.start.y, msg.start.theta],
                  "goal": [msg.goal.x, msg.goal.y], "terminated": msg.terminated, "truncated": msg.truncated,
                  "seed": msg.seed}
        with self.cond:
            self.results.append(record)
            self.cond.notify_all()

    def wait_for(self, predicate, timeout, what):
        with self.cond:
            if not self.cond.wait_for(predicate, timeout=timeout):
                raise SystemExit("timed out waiting for %s; saw %d states, %d results"
                                 % (what, len(self.states), len(self.results)))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("mode", choices=["script", "listen", "goal"])
    parser.add_argument("args", nargs="*")
    parser.add_argument("--prefix", default="/r1")
    parser.add_argument("--action", type=float, nargs=2, default=None)
    parser.add_argument("--timeout", type=float, default=60.0)
    options = parser.parse_args()
    rospy.init_node("env_probe", anonymous=True)
    if options.mode == "script":
        with open(options.args[0]) as handle:
            spec = json.load(handle)
        scripts = spec["actions"]

        def actions(episode, step):
            if episode > spec["episodes"]:
                return None  # leave the next episode at step 0
            script = scripts[min(episode, len(scripts)) - 1]
            return script[min(step, len(script) - 1)]

        probe = Probe(options.prefix, actions)
        probe.wait_for(lambda: len(probe.results) >= spec["episodes"], options.timeout, "the episodes")
        time.sleep(spec.get("after", 0.5))
    elif options.mode == "listen":
        action = options.action
        probe = Probe(options.prefix, (lambda episode, step: action) if action else None)
        probe.wait_for(lambda: probe.states, options.timeout, "a first state")
        time.sleep(float(options.args[0]))
    else:
        x, y, topic = float(options.args[0]), float(options.args[1]), options.args[2]
        probe = Probe(options.prefix, None)
        goal_pub = rospy.Publisher(topic, PoseStamped, queue_size=1)
        probe.wait_for(lambda: probe.states, options.timeout, "a first state")
        deadline = time.time() + 20
        while goal_pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.02)
        goal = PoseStamped()
        goal.header.frame_id = "map"  # stamp 0, as rostopic pub and many tools send it
        goal.pose.position.x, goal.pose.position.y = x, y
        goal.pose.orientation.w = 1.0
        goal_pub.publish(goal)
        time.sleep(1.0)  # the goal must be in before the command: lockstep answers with the next state
        probe.wait_connected()
        seen = len(probe.states)
        probe.send([-1.0, 0.0])  # v 0: the robot stays where it is
        probe.wait_for(lambda: len(probe.states) > seen, options.timeout, "the state after the goal")
        time.sleep(0.3)
    with probe.cond:
        print(json.dumps({"states": probe.states, "results": probe.results}))


if __name__ == "__main__":
    main()
