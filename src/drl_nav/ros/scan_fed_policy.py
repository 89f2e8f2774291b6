"""A baseline controller that reads the laser scan (DWA) behind agent_node's policy calls.

The learned agents act on the 24-value state of a ``NavState`` alone; DWA also needs the scan that state was
built from (``info['scan']`` in-process).  :class:`ScanFedPolicy` subscribes to ``scan``, keeps the last scans
by stamp, and hands the wrapped policy the scan whose stamp equals the state's (gazebo_env stamps a state with
its observation's stamp), waiting up to ``scan_wait`` s of wall time for it to arrive.
"""
from __future__ import annotations

import threading
from collections import OrderedDict
from typing import Any, Dict, List, Optional

import numpy as np
import rospy
from rospy.numpy_msg import numpy_msg
from sensor_msgs.msg import LaserScan

from . import conversions as conv
from .env_sync import centre_float32_scan

KEPT_SCANS = 50
"""Scans kept by stamp (about 1.7 s at the simulator's 30 Hz)."""
STOP_ACTION = np.array([-1.0, 0.0])
"""The action of v = 0, omega = 0 (when no scan is known at all)."""


class ScanFedPolicy:
    """Wraps a policy with ``reset()`` and ``act(obs, info)`` that needs ``info['scan']`` (a
    :class:`drl_nav.sim.types.Scan`); ``act(state, stamp_ns)`` finds the scan of that stamp."""

    attention = None
    """No attention weights to publish."""

    def __init__(self, policy: Any, scan_wait: float = 1.0, topic: str = "scan") -> None:
        self.policy = policy
        self.kind = policy.kind
        self.scan_wait = float(scan_wait)
        """Longest wall-clock wait for the scan of a state's stamp, s; then the nearest one is used."""
        self._scans: Dict[int, Any] = OrderedDict()
        self._arrived = threading.Condition()
        self.subscriber = rospy.Subscriber(topic, numpy_msg(LaserScan), self._on_scan, queue_size=10,
                                           tcp_nodelay=True)

    @property
    def subscribers(self) -> List[Any]:
        """Endpoints that must be connected before episodes start (see :func:`drl_nav.ros.readiness`)."""
        return [self.subscriber]

    def _on_scan(self, msg) -> None:
        scan = centre_float32_scan(conv.msg_to_scan(msg))  # as gazebo_env reads it, so the same beams
        with self._arrived:
            self._scans[msg.header.stamp.to_nsec()] = scan
            while len(self._scans) > KEPT_SCANS:
                self._scans.popitem(last=False)
            self._arrived.notify_all()

    def scan_at(self, stamp_ns: int) -> Optional[Any]:
        """The scan stamped ``stamp_ns`` (waiting up to ``scan_wait`` s), else the nearest kept one, else None."""
        with self._arrived:
            self._arrived.wait_for(lambda: stamp_ns in self._scans or rospy.is_shutdown(), timeout=self.scan_wait)
            if stamp_ns in self._scans:
                return self._scans[stamp_ns]
            if not self._scans:
                return None
            nearest = min(self._scans, key=lambda stamp: abs(stamp - stamp_ns))
        rospy.logwarn_throttle(5.0, "agent_node: no scan stamped %.3f s; using the one of %.3f s"
                               % (stamp_ns * 1e-9, nearest * 1e-9))
        return self._scans.get(nearest)

    def reset(self) -> None:
        self.policy.reset()

    def act(self, state: np.ndarray, stamp_ns: int) -> np.ndarray:
        """The wrapped policy's action for ``state`` and the scan of ``stamp_ns`` (stop when there is none)."""
        scan = self.scan_at(stamp_ns)
        if scan is None:
            rospy.logwarn_throttle(5.0, "agent_node: no scan received yet; stopping")
            return STOP_ACTION.copy()
        return self.policy.act(np.asarray(state), {"scan": scan})
