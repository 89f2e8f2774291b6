"""Pairing scan, odometry and contact messages by stamp, for the ``gazebo_env`` node; imports no rospy.

Stamps are integer nanoseconds (``rospy.Time.to_nsec()``), so equal stamps compare exactly.

* :class:`StampPairer` turns three message streams into complete observations: a scan and an
  odometry message whose stamps are equal (``tolerance`` 0, the simulator) or nearest within
  ``tolerance`` (a real robot), plus the contact flags reported since the previous observation.
  It only moves forward in time: once an observation at stamp T is out, any scan, odometry or
  contact message stamped at or before it is stale and dropped, so messages that arrive out of
  order never produce a state from a mismatched scan and odometry.
* :class:`ControlPeriodGate` passes one observation per control period of stamp time (every 3rd
  scan of the 30 Hz realtime world at 0.1 s) and ORs the contact flags of those it holds back,
  so a touch between two states is never lost.
* :class:`ScanMonitor` and :func:`odometry_problem` say which messages are suspect (no finite
  range, a changed beam count, a geometry the sectors cannot use, a non-finite pose).
"""
from __future__ import annotations

import bisect
import math
from collections import Counter
from typing import Any, List, NamedTuple, Optional, Tuple

import numpy as np

from ..env.sectors import ScanGeometryError, sector_layout

NS_PER_S = 1_000_000_000

FLOAT32_ANGLE_SLACK = 1e-6
"""rad: how far LaserScan's float32 angle fields may sit from the values the sender meant."""


def seconds_to_ns(seconds: float) -> int:
    return int(round(float(seconds) * NS_PER_S))


class Observation(NamedTuple):
    """One complete observation: a scan and the odometry paired with it (stamps in ns)."""

    stamp: int
    """The scan's stamp, ns."""
    scan: Any
    """LaserScan-shaped plain data (:class:`drl_nav.sim.Scan`)."""
    pose: Any
    """Pose2D from odometry (x, y in m, yaw in rad)."""
    twist: Any
    """Twist2D from odometry (v in m/s, omega in rad/s)."""
    contact: bool
    """Any contact reported after the previous observation, up to this one (False without contact)."""
    odom_stamp: int
    """The paired odometry message's stamp, ns (equal to ``stamp`` in the simulator)."""


class _Stream:
    """Messages of one topic not yet used, sorted by stamp (a newer duplicate stamp replaces the older)."""

    def __init__(self, capacity: int) -> None:
        self.stamps: List[int] = []
        self.items: List[Any] = []
        self.capacity = capacity

    def insert(self, stamp: int, item: Any) -> int:
        """Insert; returns how many old entries were pushed out of the buffer."""
        i = bisect.bisect_left(self.stamps, stamp)
        if i < len(self.stamps) and self.stamps[i] == stamp:
            self.items[i] = item
            return 0
        self.stamps.insert(i, stamp)
        self.items.insert(i, item)
        overflow = len(self.stamps) - self.capacity
        if overflow > 0:
            self.drop_first(overflow)
            return overflow
        return 0

    def drop_first(self, count: int) -> None:
        del self.stamps[:count]
        del self.items[:count]

    def __len__(self) -> int:
        return len(self.stamps)


class StampPairer:
    """Pairs scans with odometry by stamp and attaches the contact flags since the last observation.

    ``tolerance`` (s): 0 pairs only equal stamps (the simulator stamps scan, odometry and contact of
    one step alike); > 0 pairs a scan with the nearest odometry within that distance in time, once
    an odometry message at or after the scan has arrived (so no later one can be nearer).
    ``use_contact``: an observation also waits until the contact stream has reached its stamp;
    without it (a real robot has no contact topic) contact is always False.

    ``add_scan``, ``add_odom`` and ``add_contact`` return the observations they completed, oldest
    first. :attr:`dropped` counts what was thrown away, by reason.
    """

    def __init__(self, tolerance: float = 0.0, use_contact: bool = True, capacity: int = 64) -> None:
        if tolerance < 0:
            raise ValueError("tolerance must be >= 0 s")
        self.tolerance = seconds_to_ns(tolerance)
        self.use_contact = bool(use_contact)
        self._scans = _Stream(capacity)
        self._odoms = _Stream(capacity)
        self._contacts = _Stream(capacity)
        self._last_scan: Optional[int] = None
        self._last_odom: Optional[int] = None
        self._contact_floor: Optional[int] = None
        self.dropped: Counter = Counter()
        """Messages thrown away: ``stale_scan`` (etc.: at or before the last observation),
        ``unpaired_scan`` (no odometry within the tolerance, or a newer observation came first),
        ``overflow_odom`` (etc.: the buffer was full)."""

    @property
    def last_stamp(self) -> Optional[int]:
        """Stamp of the last observation returned, ns (None before the first)."""
        return self._last_scan

    def add_scan(self, stamp: int, scan: Any) -> List[Observation]:
        if self._last_scan is not None and stamp <= self._last_scan:
            self.dropped["stale_scan"] += 1
            return []
        self.dropped["overflow_scan"] += self._scans.insert(stamp, scan)
        return self._collect()

    def add_odom(self, stamp: int, pose: Any, twist: Any) -> List[Observation]:
        if self._last_odom is not None and stamp <= self._last_odom:
            self.dropped["stale_odom"] += 1
            return []
        self.dropped["overflow_odom"] += self._odoms.insert(stamp, (pose, twist))
        return self._collect()

    def add_contact(self, stamp: int, in_contact: bool) -> List[Observation]:
        if not self.use_contact:
            return []
        if self._contact_floor is not None and stamp <= self._contact_floor:
            self.dropped["stale_contact"] += 1
            return []
        self.dropped["overflow_contact"] += self._contacts.insert(stamp, bool(in_contact))
        return self._collect()

    # ------------------------------------------------------------------ matching
    def _collect(self) -> List[Observation]:
        out = []
        while True:
            observation = self._next_observation()
            if observation is None:
                return out
            out.append(observation)

    def _next_observation(self) -> Optional[Observation]:
        """The oldest scan that can be completed now; older pending scans are given up."""
        for i, stamp in enumerate(self._scans.stamps):
            j = self._odom_for(stamp)
            if j is None or not self._contacts_reached(stamp):
                continue
            return self._emit(i, j)
        return None

    def _odom_for(self, stamp: int) -> Optional[int]:
        """Index of the odometry to pair with a scan at ``stamp``, or None (none yet, or none near)."""
        stamps = self._odoms.stamps
        k = bisect.bisect_left(stamps, stamp)  # first odometry at or after the scan
        if k < len(stamps) and stamps[k] == stamp:
            return k
        if self.tolerance == 0 or k == len(stamps):
            return None  # a later odometry may still come (nearer, or equal)
        best = k
        if k > 0 and stamp - stamps[k - 1] <= stamps[k] - stamp:
            best = k - 1
        return best if abs(stamps[best] - stamp) <= self.tolerance else None

    def _contacts_reached(self, stamp: int) -> bool:
        if not self.use_contact:
            return True
        stamps = self._contacts.stamps
        return bool(stamps) and stamps[-1] >= stamp - self.tolerance

    def _emit(self, i: int, j: int) -> Observation:
        stamp = self._scans.stamps[i]
        scan = self._scans.items[i]
        odom_stamp = self._odoms.stamps[j]
        pose, twist = self._odoms.items[j]
        self.dropped["unpaired_scan"] += i  # older scans that never found their odometry
        self._scans.drop_first(i + 1)
        self._odoms.drop_first(j + 1)
        self._last_scan = stamp
        self._last_odom = odom_stamp
        contact = False
        if self.use_contact:
            ceiling = stamp + self.tolerance
            n = bisect.bisect_right(self._contacts.stamps, ceiling)
            contact = any(self._contacts.items[:n])
            self._contacts.drop_first(n)
            self._contact_floor = ceiling
        return Observation(stamp, scan, pose, twist, contact, odom_stamp)


class ControlPeriodGate:
    """Passes the first observation at least one control period (of stamp time) after the last one passed.

    ``period`` 0 passes every observation.  ``slack`` (s) absorbs rounding and sensor jitter: an
    observation counts as due from ``period - slack`` on.  The contact flags of the observations
    held back are ORed into the next one that passes ("any contact since the last state").
    """

    def __init__(self, period: float = 0.1, slack: float = 0.005) -> None:
        if period < 0 or slack < 0:
            raise ValueError("period and slack must be >= 0 s")
        self.period = seconds_to_ns(period)
        self.slack = seconds_to_ns(slack)
        self._last: Optional[int] = None
        self._contact = False

    def restart(self, stamp: int) -> None:
        """A state was published at ``stamp`` (an episode start): count the next period from it."""
        self._last = stamp
        self._contact = False

    def offer(self, observation: Observation) -> Optional[Observation]:
        """The observation to step with (its contact: any since the last one passed), or None: not due."""
        self._contact = self._contact or observation.contact
        if self._last is not None and observation.stamp - self._last < self.period - self.slack:
            return None
        passed = observation._replace(contact=self._contact)
        self._last = observation.stamp
        self._contact = False
        return passed


class ScanMonitor:
    """Checks each scan before it is paired: which ones are suspect, which ones cannot be used.

    ``check`` returns ``(usable, problems)``, problems as ``(key, message)`` for throttled warnings.
    Usable but suspect: no finite range at all (all NaN/inf read ``range_max``: nothing seen), or a
    beam count that differs from the previous scan (the sectors are recomputed for it).  Unusable:
    a geometry the sectors cannot be binned from (too few beams, a non-finite or zero increment, a
    field of view narrower than the sectors'); such a scan is never paired.
    """

    def __init__(self, n_sectors: int, sector_fov: Optional[float] = None) -> None:
        self.n_sectors = int(n_sectors)
        self.sector_fov = None if sector_fov is None else float(sector_fov)
        self.beams: Optional[int] = None

    def check(self, scan: Any) -> Tuple[bool, List[Tuple[str, str]]]:
        problems: List[Tuple[str, str]] = []
        ranges = np.asarray(scan.ranges)
        beams = int(ranges.size)
        try:
            sector_layout(float(scan.angle_min), float(scan.angle_increment), beams, self.n_sectors,
                          self.sector_fov)
        except ScanGeometryError as exc:
            return False, [("scan_geometry", "dropping a scan the sectors cannot use: %s" % exc)]
        if not (math.isfinite(float(scan.range_max)) and float(scan.range_max) > 0.0):
            return False, [("scan_geometry", "dropping a scan with range_max %r" % scan.range_max)]
        if self.beams is not None and beams != self.beams:
            problems.append(("scan_beams", "scan beam count changed from %d to %d; sectors are recomputed"
                             % (self.beams, beams)))
        self.beams = beams
        if not np.isfinite(ranges).any():
            problems.append(("scan_no_finite", "scan has no finite range (all NaN/inf); it reads as free space"))
        return True, problems


def centre_float32_scan(scan: Any) -> Any:
    """Give a scan centred on the heading up to float32 rounding exactly centred angle limits (in place).

    LaserScan carries ``angle_min`` and ``angle_increment`` as float32 (about 1e-7 rad of rounding),
    while the sector binning places the FOV edges at +-(beams - 1) * increment / 2 with a 1e-9 rad
    tolerance, so the first beam of a centred scan can fall just outside the rightmost sector and
    the state then differs from NavEnv's, which bins the same scan in float64.  A scan whose
    ``angle_min`` is within :data:`FLOAT32_ANGLE_SLACK` of -(beams - 1) * increment / 2 gets exactly
    that value (and ``angle_max`` its opposite); any other scan is left alone.
    """
    beams = len(scan.ranges)
    half = float(scan.angle_increment) * (beams - 1) / 2.0
    if beams >= 2 and math.isfinite(half) and abs(float(scan.angle_min) + half) < FLOAT32_ANGLE_SLACK:
        scan.angle_min = -half
        scan.angle_max = half
    return scan


def odometry_problem(pose: Any, twist: Any) -> Optional[str]:
    """Why an odometry message cannot be used (a non-finite pose or twist), or None."""
    values = (pose.x, pose.y, pose.yaw, twist.v, twist.omega)
    if all(math.isfinite(float(v)) for v in values):
        return None
    return "dropping odometry with a non-finite pose or twist: pose (%r, %r, %r), twist (%r, %r)" % values
