"""Ctrl-C closes a node's topics while one of its callbacks may still be publishing."""
from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

import rospy
from rospy.core import is_shutdown_requested


@contextmanager
def quiet_at_shutdown() -> Iterator[None]:
    """Run a callback's publishing; a ``ROSException`` raised because shutdown closed the topic ends it silently
    (rospy would log it as a "bad callback" traceback), any other is raised."""
    try:
        yield
    except rospy.ROSException:
        if not is_shutdown_requested():
            raise
