"""``python -m drl_nav.ros.constant_agent``: answers every NavState with one fixed action and times the loop.

The trivial agent of ``python -m drl_nav bench ros``: it measures what the ROS plumbing (world node,
gazebo_env, a roscore, this node) costs per control step, with no network in the loop.
"""
from __future__ import annotations

import argparse
import json
import sys
import threading
import time
from typing import List, Optional

import numpy as np
import rospy
from geometry_msgs.msg import Twist

from ..env import EnvConfig, action_to_velocity


class ConstantAgent:
    """Publishes one cmd_vel per running NavState until ``steps`` transitions were seen."""

    def __init__(self, steps: int, action, prefix: str) -> None:
        from drl_nav.msg import NavState

        command = action_to_velocity(action, EnvConfig())
        self.twist = Twist()
        self.twist.linear.x, self.twist.angular.z = command.v, command.omega
        self.steps = int(steps)
        self.transitions = 0
        self.episodes = 0
        self.times: List[float] = []
        self.first_state_time = 0.0
        self.done = threading.Event()
        self.cmd_pub = rospy.Publisher(prefix + "/cmd_vel", Twist, queue_size=1, tcp_nodelay=True)
        self.state_sub = rospy.Subscriber(prefix + "/nav_state", NavState, self._on_state, queue_size=1,
                                          tcp_nodelay=True)

    def _on_state(self, msg) -> None:
        if self.done.is_set():
            return
        if not self.times:
            self.first_state_time = time.time()
        self.times.append(time.perf_counter())
        if msg.step == 0:
            self.episodes += 1
        else:
            self.transitions += 1
            if self.transitions >= self.steps:
                self.done.set()
                return
        if msg.terminated or msg.truncated:
            return  # gazebo_env resets the world and publishes the next episode's step 0
        while self.cmd_pub.get_num_connections() == 0 and not rospy.is_shutdown():
            time.sleep(0.01)  # a command sent before the world listens would be lost, and lockstep would stall
        self.cmd_pub.publish(self.twist)

    def figures(self) -> dict:
        gaps = np.diff(np.asarray(self.times)) * 1e3 if len(self.times) > 1 else np.zeros(1)
        seconds = self.times[-1] - self.times[0] if len(self.times) > 1 else 0.0
        return {
            "steps": self.transitions,
            "episodes": self.episodes,
            "seconds": seconds,
            "steps_per_s": (len(self.times) - 1) / seconds if seconds > 0 else 0.0,
            "transitions_per_s": self.transitions / seconds if seconds > 0 else 0.0,
            "step_ms_median": float(np.median(gaps)),
            "step_ms_p99": float(np.percentile(gaps, 99)),
            "first_state_time": self.first_state_time,
        }


def main(argv: Optional[List[str]] = None) -> None:
    """Run the constant agent; print its figures as one JSON line (and write them to ``--out``).

    Subscribes <prefix>/nav_state (drl_nav/NavState); publishes <prefix>/cmd_vel (geometry_msgs/Twist,
    the action mapped by drl_nav.env.action_to_velocity), one per state that is neither terminated nor
    truncated. Arguments: --steps (transitions to time, 2000), --action A0 A1 (in [-1, 1], 0 0 =
    0.5 m/s straight), --prefix (namespace of the two topics, /r1), --timeout (wall s, 300), --out (JSON file).
    steps_per_s counts every NavState (step 0 of each episode included); transitions_per_s only steps >= 1.
    """
    parser = argparse.ArgumentParser(prog="python -m drl_nav.ros.constant_agent", description=__doc__)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--action", type=float, nargs=2, default=[0.0, 0.0])
    parser.add_argument("--prefix", default="/r1")
    parser.add_argument("--timeout", type=float, default=300.0)
    parser.add_argument("--out", default=None)
    args = parser.parse_args(argv if argv is not None else rospy.myargv()[1:])
    rospy.init_node("constant_agent", anonymous=True, disable_signals=True)
    agent = ConstantAgent(args.steps, args.action, args.prefix)
    finished = agent.done.wait(timeout=args.timeout)
    figures = agent.figures()
    figures["finished"] = bool(finished)
    line = json.dumps(figures, sort_keys=True)
    if args.out:
        with open(args.out, "w") as handle:
            handle.write(line + "\n")
    print(line)
    rospy.signal_shutdown("done")
    sys.exit(0 if finished else 1)


if __name__ == "__main__":
    main()
