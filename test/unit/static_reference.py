"""A recorded run of the static simulator, to show that a world without movers runs bit for bit as before.

``python test/unit/static_reference.py`` rewrites ``test/data/static_reference_test1.json`` (do that
only on purpose: the file is the record of how the simulator behaved before movers existed).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
from typing import Any, Dict

import numpy as np

REFERENCE_PATH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data",
                              "static_reference_test1.json")
TICKS_PER_EPISODE = 150


def record_static_run() -> Dict[str, Any]:
    """Three test1 episodes (two seeded resets, one continuing the stream) with laser noise and dropout."""
    from drl_nav.sim import LaserConfig, SimConfig, Simulator, World

    config = SimConfig(laser=LaserConfig(noise_std=0.02, dropout=0.01))
    sim = Simulator(World.load("test1"), config, np.random.default_rng(7))
    episodes = []
    for seed in (11, None, 12):
        episode = sim.reset(seed)
        poses, scan_hashes, range_sums, contacts = [], [], [], []
        for k in range(TICKS_PER_EPISODE):
            sim.set_command(0.8, math.sin(k / 12.0))
            sim.tick()
            scan = sim.scan()
            ranges = np.asarray(scan.ranges, dtype=np.float32)
            poses.append([sim.pose.x, sim.pose.y, sim.pose.yaw])
            scan_hashes.append(hashlib.sha256(ranges.tobytes()).hexdigest()[:16])
            finite = ranges[np.isfinite(ranges)]
            range_sums.append(float(finite.astype(np.float64).sum()))
            contacts.append(bool(sim.in_contact))
        episodes.append({
            "seed": seed, "start": [episode.start.x, episode.start.y, episode.start.yaw], "goal": list(episode.goal),
            "boxes": [[b.cx, b.cy, b.sx, b.sy] for b in episode.boxes], "poses": poses,
            "scan_sha256_16": scan_hashes, "finite_range_sums": range_sums, "contacts": contacts,
        })
    return {"world": "test1", "rng_seed": 7, "ticks_per_episode": TICKS_PER_EPISODE, "episodes": episodes}


if __name__ == "__main__":
    with open(REFERENCE_PATH, "w") as handle:
        json.dump(record_static_run(), handle)
    print("wrote %s" % REFERENCE_PATH)
