"""How a node ends: Ctrl-C while a callback may still be publishing, and a launcher that exits first."""
from __future__ import annotations

import os
import sys
import threading
import time
from contextlib import contextmanager
from typing import Iterator, List, Optional

import rospy
from rospy.core import is_shutdown_requested

from . import launcher_pid

#: Seconds between two looks at the node's parent process.
LAUNCHER_POLL_S = 0.5


@contextmanager
def quiet_at_shutdown() -> Iterator[None]:
    """Run a callback's publishing; a ``ROSException`` raised because shutdown closed the topic ends it silently
    (rospy would log it as a "bad callback" traceback), any other is raised."""
    try:
        yield
    except rospy.ROSException:
        if not is_shutdown_requested():
            raise


def shutdown_when_launcher_exits(argv: Optional[List[str]] = None) -> Optional[threading.Thread]:
    """Shut this node down once the roslaunch that started it has exited.

    roslaunch stops its nodes when it ends, but not one it was still starting when Ctrl-C came, nor any when it is
    killed; such a node would wait forever for topics and a master that are gone. Only a node started by roslaunch
    is watched (see :func:`drl_nav.ros.launcher_pid`). Returns the watching thread, or None.
    """
    launcher = launcher_pid(sys.argv if argv is None else argv)
    if launcher is None:
        return None

    def watch() -> None:
        while not is_shutdown_requested():
            if os.getppid() != launcher:
                rospy.logwarn("%s: its roslaunch (pid %d) has exited; shutting down" % (rospy.get_name(), launcher))
                rospy.signal_shutdown("roslaunch exited")
                return
            time.sleep(LAUNCHER_POLL_S)

    thread = threading.Thread(target=watch, name="launcher_watch", daemon=True)
    thread.start()
    return thread
