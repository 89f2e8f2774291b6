"""``python -m drl_nav bench sim``: simulator ticks per second (a benchmark, not a timed test).

One tick is 1/30 s of simulation with a fresh scan, for one robot in a 10x10 m
world with 8 box obstacles, driving a constant v = 0.5 m/s, omega = 0.5 rad/s.
"""
from __future__ import annotations

import os
import tempfile
import time
from typing import Dict

import numpy as np

from ..config import replace_config
from .config import LaserConfig, SimConfig
from .simulator import Simulator
from .world import World

BENCH_WORLD_YAML = """image: bench.pgm
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
scenario:
  spawn_region: [1.0, 1.0, 9.0, 9.0]
  goal_region: [1.0, 1.0, 9.0, 9.0]
  boxes: {count: 8, size_range: [0.4, 0.9], clearance: 0.6}
"""


def bench_world(folder: str) -> World:
    """A 10x10 m walled world with 8 random boxes per episode, written into ``folder``."""
    import cv2

    image = np.full((200, 200), 254, dtype=np.uint8)
    image[:3, :] = image[-3:, :] = 0
    image[:, :3] = image[:, -3:] = 0
    cv2.imwrite(os.path.join(folder, "bench.pgm"), image)
    path = os.path.join(folder, "bench.yaml")
    with open(path, "w") as handle:
        handle.write(BENCH_WORLD_YAML)
    return World.load(path)


def bench_sim(beams: int = 180, seconds: float = 3.0, seed: int = 0) -> Dict[str, float]:
    """Measure simulator ticks per second with a fresh scan every tick."""
    with tempfile.TemporaryDirectory() as folder:
        world = bench_world(folder)
    config = SimConfig()
    config = replace_config(config, laser=replace_config(LaserConfig(), beams=beams))
    sim = Simulator(world, config, np.random.default_rng(seed))
    sim.reset(seed)
    sim.set_command(0.5, 0.5)
    ticks = 0
    resets = 0
    for _ in range(200):  # warm-up
        sim.tick()
        sim.scan()
    start = time.perf_counter()
    deadline = start + seconds
    while True:
        for _ in range(100):
            sim.tick()
            sim.scan()
            if sim.in_contact:
                sim.reset()
                sim.set_command(0.5, 0.5)
                resets += 1
        ticks += 100
        now = time.perf_counter()
        if now >= deadline:
            break
    elapsed = now - start
    return {
        "ticks_per_s": ticks / elapsed,
        "beams": beams,
        "ticks": ticks,
        "seconds": elapsed,
        "resets": resets,
        "real_time_factor_at_30hz": ticks / elapsed / config.sim_rate,
        "backend": sim._caster.backend,
    }
