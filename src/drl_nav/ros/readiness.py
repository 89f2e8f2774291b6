"""The agent's "ready" handshake: no episode (and no realtime world time) before the agent can act.

A paused Gazebo waits for its client; here the world node starts paused (``~paused``) and gazebo_env
(``~wait_for_agent``) holds the first reset until the agent node announces, on the latched topic
``r1/agent_ready``, that its policy is loaded and warmed up and that its command, state and result
topics are connected.  gazebo_env then calls the world's ``unpause_physics`` and resets: episode 1
runs exactly as every later episode.
"""
from __future__ import annotations

import threading
import time
from typing import Callable, List, Optional, Sequence

import rospy
from std_msgs.msg import String

AGENT_READY_TOPIC = "r1/agent_ready"
"""The agent's latched std_msgs/String (its description), published once it can answer every state."""
POLL_PERIOD = 0.05
"""Wall seconds between two checks of a connection count."""
LOG_PERIOD = 5.0
"""Wall seconds between two repeats of a "waiting for" line."""


def wait_for_connections(endpoints: Sequence, who: str) -> bool:
    """Block (wall clock) until every publisher and subscriber in ``endpoints`` has a peer.

    Returns False when the node shuts down first.  In lockstep sim time stands still, so only wall
    time can tell how long this takes.
    """
    while not rospy.is_shutdown():
        missing = [e.resolved_name for e in endpoints if e.get_num_connections() == 0]
        if not missing:
            return True
        rospy.loginfo_throttle(LOG_PERIOD, "%s: waiting for peers of %s" % (who, ", ".join(missing)))
        time.sleep(POLL_PERIOD)
    return False


_ANNOUNCERS: List[rospy.Publisher] = []
"""The latched ready publishers, kept for the node's lifetime."""


def announce_ready(endpoints: Sequence, who: str, description: str) -> bool:
    """Once every endpoint is connected, publish ``description`` on the latched ``r1/agent_ready``.

    Returns False (nothing published) when the node shuts down first.
    """
    if not wait_for_connections(endpoints, who):
        return False
    publisher = rospy.Publisher(AGENT_READY_TOPIC, String, queue_size=1, latch=True)
    _ANNOUNCERS.append(publisher)
    publisher.publish(String(data=description))
    rospy.loginfo("%s: ready (%s)" % (who, description))
    return True


class ReadyWaiter:
    """The environment side: subscribes ``agent_ready`` (a relative name; env.launch remaps it)."""

    def __init__(self, topic: str = "agent_ready") -> None:
        self._ready = threading.Event()
        self.description: Optional[str] = None
        self.subscriber = rospy.Subscriber(topic, String, self._on_ready, queue_size=1)

    def _on_ready(self, msg) -> None:
        self.description = msg.data
        self._ready.set()

    def wait(self, log: Callable[[str], None]) -> bool:
        """Block until the agent is ready (True) or the node shuts down (False); ``log`` every 5 s."""
        last_log = time.monotonic()
        while not rospy.is_shutdown():
            if self._ready.wait(POLL_PERIOD * 4):
                return True
            if time.monotonic() - last_log >= LOG_PERIOD:
                last_log = time.monotonic()
                log("waiting for the agent to be ready (%s)" % self.subscriber.resolved_name)
        return False
