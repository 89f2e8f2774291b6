"""Thin rospy nodes around the drl_nav core. The only package that imports rospy."""
from __future__ import annotations

import os
from typing import Optional, Sequence

#: The process that started this one, read when a node's executable first imports this package: before rospy
#: and torch load, which take seconds in which a launcher stopped by Ctrl-C may already have exited.
#: See :func:`drl_nav.ros.shutdown.shutdown_when_launcher_exits`.
STARTED_BY = os.getppid()


def launcher_pid(argv: Sequence[str]) -> Optional[int]:
    """The pid of the roslaunch that started this process, or None when no launcher is to be watched.

    Only a process started by roslaunch is watched (roslaunch passes it ``__log:=``): one started by ``rosrun``
    may be detached on purpose, and one whose parent is PID 1 (a container's launcher, or already orphaned) has
    nothing to watch.
    """
    if STARTED_BY <= 1 or not any(arg.startswith("__log:=") for arg in argv):
        return None
    return STARTED_BY
