"""``bag_recorder``: ``rosbag record`` of a run's topics under their resolved names, with no shell in between.

rosbag record stores each topic under the name it was given, so relative names (``scan``) end up in
the bag as written instead of as ``/scan``; and a launch file that creates the output folder through
a shell (``mkdir -p``) runs whatever the folder argument contains.  This wrapper reads its private
parameters from the master (it is not a rospy node: it becomes the rosbag process), resolves every
topic with the node's namespace and remappings as rospy would, creates the folder with
``os.makedirs``, and then execs ``rosbag record`` with an argument vector (no shell).

Once it is rosbag, it cannot watch its roslaunch as the rospy nodes do (:mod:`drl_nav.ros.shutdown`): a
roslaunch killed outright would leave it recording forever into a ``.bag.active``.  So before the exec it
asks Linux for a SIGINT when its parent exits (``PR_SET_PDEATHSIG``, kept across exec); rosbag then
closes the bag as after Ctrl-C.
"""
from __future__ import annotations

import ctypes
import os
import signal
import sys
from typing import Dict, List, Optional, Sequence

from . import launcher_pid

PR_SET_PDEATHSIG = 1
"""prctl(2) option: the signal this process gets when its parent exits (Linux)."""

DEFAULT_TOPICS = ["scan", "odom", "r1/cmd_vel", "/tf", "/tf_static", "r1/nav_state", "r1/episode_result",
                  "goal", "map", "/clock", "movers", "movers/ground_truth"]
"""Topics of test.launch's recording, before resolution."""


def node_name(argv: Sequence[str]) -> str:
    """The node's full name from ``__name:=`` and the namespace (``__ns:=`` / ROS_NAMESPACE)."""
    import rosgraph.names

    name = "bag_recorder"
    for arg in argv:
        if arg.startswith("__name:="):
            name = arg.split(":=", 1)[1]
    return rosgraph.names.ns_join(rosgraph.names.get_ros_namespace(argv=list(argv)), name)


def resolve_topics(topics: Sequence[str], caller_id: str, argv: Sequence[str]) -> List[str]:
    """Each topic as rospy would resolve it in node ``caller_id``: namespace, then the remappings in argv."""
    import rosgraph.names

    remaps: Dict[str, str] = {}
    for source, target in rosgraph.names.load_mappings(list(argv)).items():
        if source.startswith("__"):  # __name, __log, __ns: special keys, not remappings
            continue
        remaps[rosgraph.names.resolve_name(source, caller_id)] = rosgraph.names.resolve_name(target, caller_id)
    resolved = []
    for topic in topics:
        name = rosgraph.names.resolve_name(topic, caller_id)
        resolved.append(remaps.get(name, name))
    return resolved


def rosbag_command(bag_dir: str, prefix: str, topics: Sequence[str], argv: Sequence[str]) -> List[str]:
    """The ``rosbag record`` argument vector: ``-o BAG_DIR/PREFIX``, the topics, and roslaunch's ``__`` args."""
    special = [arg for arg in argv if arg.startswith("__") and ":=" in arg]
    return ["rosbag", "record", "-o", os.path.join(bag_dir, prefix)] + list(topics) + special


def interrupt_when_launcher_exits(argv: Sequence[str]) -> bool:
    """Have the kernel send this process SIGINT once the roslaunch that started it exits; survives ``exec``.

    Only under roslaunch (see :func:`drl_nav.ros.launcher_pid`) and on Linux; returns whether it was set. A
    launcher that exited before the request took effect is caught by a look at the parent afterwards: then
    nothing is recorded.
    """
    launcher = launcher_pid(argv)
    if launcher is None or not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGINT), 0, 0, 0) != 0:
            return False
    except (OSError, AttributeError):
        return False
    if os.getppid() != launcher:
        print("bag_recorder: its roslaunch (pid %d) has exited; not recording" % launcher, flush=True)
        sys.exit(0)
    return True


def main(argv: Optional[List[str]] = None) -> None:
    """Exec ``rosbag record`` on the resolved topics into ``~bag_dir``.

    Params: ~bag_dir (str, "drl_nav_bags"; created if missing; a relative path is relative to the working
      directory, ROS_HOME under roslaunch), ~prefix (str, "run": bags are <prefix>_<date>.bag),
      ~topics (list of str, test.launch's topics: scan, odom, r1/cmd_vel, /tf, /tf_static, r1/nav_state,
      r1/episode_result, goal, map, /clock, movers, movers/ground_truth), resolved in this node's namespace
      and remappings.
    Under roslaunch it stops (SIGINT, the bag closed) when its roslaunch exits, even one killed outright.
    """
    import rosgraph
    import rosgraph.names

    argv = list(sys.argv if argv is None else argv)
    caller_id = node_name(argv)
    master = rosgraph.Master(caller_id)

    def param(key: str, default):
        name = rosgraph.names.ns_join(caller_id, key)
        return master.getParam(name) if master.hasParam(name) else default

    try:
        bag_dir = os.path.expanduser(str(param("bag_dir", "drl_nav_bags")))
        prefix = str(param("prefix", "run"))
        topics = param("topics", DEFAULT_TOPICS)
        if not isinstance(topics, list) or not topics or not all(isinstance(t, str) for t in topics):
            raise ValueError("~topics must be a non-empty list of topic names, got %r" % (topics,))
        os.makedirs(bag_dir, exist_ok=True)
    except (OSError, ValueError, rosgraph.MasterException) as exc:
        print("[FATAL] bag_recorder: %s" % exc, file=sys.stderr)
        sys.exit(1)
    command = rosbag_command(bag_dir, prefix, resolve_topics(topics, caller_id, argv), argv)
    print("bag_recorder: %s" % " ".join(command[:4] + command[4:4 + len(topics)]), flush=True)
    interrupt_when_launcher_exits(argv)
    os.execvp(command[0], command)
