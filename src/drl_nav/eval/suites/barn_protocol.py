"""The BARN benchmark's protocol and score (Perille et al. 2020; the BARN Challenge's ``run.py``).

* Start pose (-2.25, 3.0), yaw pi/2; goal (-2.25, 13.0), 10 m ahead, beyond the obstacle channel.
* A run succeeds when the robot comes within 1 m of the goal, fails on a collision, times out at 100 s.
* ``T_opt`` = length of start -> reference path -> goal, over ``v_max`` (the challenge's Jackal: 2 m/s).
* Score of a run: ``success * T_opt / clip(T, 2 T_opt, 8 T_opt)``, 0.5 at best; the benchmark's figure is
  the mean over worlds and runs.

The reference paths (``path_files/path_N.npy``) are (column, row) cells of the world's 0.15 m lattice;
:func:`lattice_to_world` is the challenge's own conversion.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Sequence, Tuple

import numpy as np


@dataclass(frozen=True)
class BarnProtocol:
    """The BARN Challenge's episode set-up, success test, time limit and score constants."""

    start: Tuple[float, float, float] = (-2.25, 3.0, math.pi / 2)
    """Start pose (x, y, yaw) in the world frame, m, m, rad."""
    goal: Tuple[float, float] = (-2.25, 13.0)
    """Goal point (x, y), m."""
    success_radius: float = 1.0
    """A run succeeds when the robot's centre comes this close to the goal, m."""
    time_limit: float = 100.0
    """A run that has not succeeded or collided by then times out, s."""
    challenge_v_max: float = 2.0
    """The Jackal's top speed that the challenge's T_opt divides by, m/s."""
    time_clip: Tuple[float, float] = (2.0, 8.0)
    """The run's time is clipped to [a T_opt, b T_opt] in the score (some versions of the challenge's
    ``run.py`` use a = 4, which halves the best score to 0.25)."""
    lattice_spacing: float = 0.15
    """Cell size of the obstacle lattice and the reference paths, m."""
    lattice_offset: Tuple[float, float] = (-4.575, 5.075)
    """World (x, y) of lattice cell (0, 0) in the reference paths, m (the challenge's ``-0.075 - 4.5``
    and ``0.075 + 5``)."""
    map_margin: float = 2.0
    """Free space the imported raster keeps around the obstacles, start and goal, m."""

    def max_steps(self, control_period: float) -> int:
        """The time limit in control steps of ``control_period`` s (1000 at 0.1 s)."""
        return int(round(self.time_limit / control_period))


BARN_INDICES = tuple(i for i in range(300) if i % 6 != 0)
"""The 250 world indices shipped with drl_nav (1-299 except the multiples of 6, which the challenge
holds back as its test set, as ros_jackal does)."""


def barn_split(indices: Sequence[int] = BARN_INDICES) -> Tuple[List[int], List[int]]:
    """(train, validation) world indices: validation is every index divisible by 5 (50 of the 250).

    The worlds' indices follow no single difficulty order, but a stride split keeps both parts spread
    over the whole index range, so neither is a block of similar worlds.
    """
    ordered = sorted(int(i) for i in indices)
    return [i for i in ordered if i % 5 != 0], [i for i in ordered if i % 5 == 0]


def lattice_to_world(cells: np.ndarray, protocol: BarnProtocol = None) -> np.ndarray:
    """(N, 2) reference-path cells (column, row) -> (N, 2) world points (x, y), m."""
    protocol = protocol or BarnProtocol()
    cells = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
    offset = np.asarray(protocol.lattice_offset, dtype=np.float64)
    return cells * protocol.lattice_spacing + offset


def reference_path_length(cells: np.ndarray, protocol: BarnProtocol = None) -> float:
    """Length of start -> the reference path's points -> goal, m (the challenge's ``path_length``)."""
    protocol = protocol or BarnProtocol()
    points = np.vstack([np.asarray(protocol.start[:2], dtype=np.float64), lattice_to_world(cells, protocol),
                        np.asarray(protocol.goal, dtype=np.float64)])
    return float(np.sum(np.hypot(*np.diff(points, axis=0).T)))


def barn_score(success: bool, time_s: float, optimal_time_s: float,
               time_clip: Tuple[float, float] = BarnProtocol.time_clip) -> float:
    """One run's score: ``success * T_opt / clip(T, 2 T_opt, 8 T_opt)`` (0 on failure, 0.5 at best);
    ``time_clip`` replaces the (2, 8)."""
    if not success:
        return 0.0
    if not optimal_time_s > 0.0:
        raise ValueError("optimal time must be positive, got %r" % optimal_time_s)
    low, high = time_clip
    return float(optimal_time_s / np.clip(time_s, low * optimal_time_s, high * optimal_time_s))


def first_arrival_step(xs: np.ndarray, ys: np.ndarray, goal: Sequence[float], radius: float) -> int:
    """Index of the first pose within ``radius`` m of ``goal`` (pose 0 is the start), or -1 if none."""
    near = np.hypot(np.asarray(xs) - goal[0], np.asarray(ys) - goal[1]) <= radius
    hits = np.flatnonzero(near)
    return int(hits[0]) if hits.size else -1
