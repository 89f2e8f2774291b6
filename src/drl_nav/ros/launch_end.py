"""Ending a launch when its work is done, the way Ctrl-C ends it, so a normal end reads as one.

roslaunch has no call that ends a launch.  A ``required`` node that exits makes it print the red
"REQUIRED process [...] has died!" even for exit status 0, which reads as a crash.  So the node whose
work is done (agent_node after its episodes or its training) logs one "finished" line and sends SIGINT
to the roslaunch that started it: roslaunch then stops every node, this one included, as on Ctrl-C, and
exits 0.  ``required="true"`` stays on the nodes, so a node that fails still ends the launch.

A node whose work Ctrl-C cut short logs one ``who: interrupted: what`` warning instead; roslaunch exits 0 either
way, so ``python -m drl_nav.ros.run_launch`` reads that line to exit 130, as an interrupted in-process command.
"""
from __future__ import annotations

import os
import signal
import threading

import rospy

FALLBACK_S = 20.0
"""Wall seconds to wait for roslaunch to stop this node before it shuts down by itself."""
EXIT_INTERRUPTED = 130
"""Exit status of a node interrupted before its work was done (128 + SIGINT, as ``python -m drl_nav``)."""


def is_roslaunch(pid: int) -> bool:
    """Whether process ``pid`` runs roslaunch (read from Linux /proc; False where it cannot be read)."""
    try:
        with open("/proc/%d/cmdline" % pid, "rb") as handle:
            argv = handle.read().split(b"\0")
    except OSError:
        return False
    return any(os.path.basename(arg.decode(errors="replace")) == "roslaunch" for arg in argv[:2])


def end_launch(who: str, reason: str) -> None:
    """Log ``who: finished: reason``, then end the launch that started this node (or only this node).

    Started by roslaunch: SIGINT to it (it stops every node, as on Ctrl-C); this node shuts down by itself
    only if roslaunch has not stopped it within :data:`FALLBACK_S`.  Started otherwise (rosrun): shut down.
    """
    rospy.loginfo("%s: finished: %s" % (who, reason))
    parent = os.getppid()
    if parent > 1 and is_roslaunch(parent):
        os.kill(parent, signal.SIGINT)
        timer = threading.Timer(FALLBACK_S, rospy.signal_shutdown, args=(reason,))
        timer.daemon = True
        timer.start()
    else:
        rospy.signal_shutdown(reason)


def log_interrupted(who: str, what: str) -> None:
    """Log ``who: interrupted: what`` (a warning): the line that tells an interrupted launch from a finished one."""
    rospy.logwarn("%s: interrupted: %s" % (who, what))
