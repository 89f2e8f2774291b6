"""The agent's "ready" handshake: no episode (and no realtime world time) before the agent can act.

A paused Gazebo waits for its client; here the world node starts paused (``~paused``) and gazebo_env
(``~wait_for_agent``) holds the first reset until the agent node announces, on the latched topic
``agent_ready`` (``/r1/agent_ready`` with robot:=r1), that its policy is loaded and warmed up and that
its command, state and result topics are connected.  gazebo_env then calls the world's
``unpause_physics`` and resets: episode 1 runs exactly as every later episode.  A recorder
(``~wait_for_subscribers``) is waited for too, until it is connected to every publisher of the topics
it records.
"""
from __future__ import annotations

import threading
import time
from typing import Callable, List, Optional, Sequence

import rospy
from std_msgs.msg import String

AGENT_READY_TOPIC = "agent_ready"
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
    next_log = time.monotonic() + 1.0  # connections usually take a few ms: say nothing about those
    while not rospy.is_shutdown():
        missing = [e.resolved_name for e in endpoints if e.get_num_connections() == 0]
        if not missing:
            return True
        if time.monotonic() >= next_log:
            next_log = time.monotonic() + LOG_PERIOD
            rospy.loginfo("%s: waiting for peers of %s" % (who, ", ".join(missing)))
        time.sleep(POLL_PERIOD)
    return False


_ANNOUNCERS: List[rospy.Publisher] = []
"""The latched ready publishers, kept for the node's lifetime."""


def announce_ready(endpoints: Sequence, who: str, description: str) -> bool:
    """Once every endpoint is connected, publish ``description`` on the latched ``agent_ready``.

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


def missing_connections(node: str) -> List[str]:
    """``topic <- publisher`` links that node ``node`` (a full name) subscribes to but has not connected yet.

    Read from the master (who publishes what ``node`` subscribes) and from ``node``'s own bus info (its
    inbound connections, by publisher URI), so it holds for any ROS node, rosbag record included.
    An unknown node has every link missing: ``["node /x not running"]``.
    """
    import xmlrpc.client

    import rosgraph

    master = rosgraph.Master(rospy.get_name())
    try:
        uri = master.lookupNode(node)
    except rosgraph.MasterError:
        return ["node %s not running" % node]
    publishers, subscribers, _ = master.getSystemState()
    topics = [topic for topic, nodes in subscribers if node in nodes]
    try:
        _, _, bus = xmlrpc.client.ServerProxy(uri).getBusInfo(rospy.get_name())
    except (OSError, xmlrpc.client.Error) as exc:
        return ["bus info of %s: %s" % (node, exc)]
    connected = {(link[4], link[1]) for link in bus if link[2] == "i" and link[5]}
    missing = []
    for topic, nodes in publishers:
        if topic not in topics:
            continue
        for publisher in nodes:
            if publisher == node:
                continue
            try:
                publisher_uri = master.lookupNode(publisher)
            except rosgraph.MasterError:
                continue  # gone since the state was read
            if (topic, publisher_uri) not in connected:
                missing.append("%s <- %s" % (topic, publisher))
    return missing


def wait_until_subscribed(nodes: Sequence[str], timeout: float, log: Callable[[str], None]) -> bool:
    """Block until every node in ``nodes`` (full names) is connected to every publisher of its topics.

    Used for a recorder: the first episode starts only once it would record every message. Gives up
    after ``timeout`` wall seconds (returns False, after one ``log`` line naming what is missing).
    """
    deadline = time.monotonic() + timeout
    while not rospy.is_shutdown():
        missing = [link for node in nodes for link in missing_connections(node)]
        if not missing:
            return True
        if time.monotonic() > deadline:
            log("starting although not every subscriber is connected after %.0f s: %s"
                % (timeout, ", ".join(missing)))
            return False
        time.sleep(POLL_PERIOD * 2)
    return False
