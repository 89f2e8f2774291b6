"""``python -m drl_nav bench sim``: simulator ticks per second (a benchmark, not a timed test).

One tick is 1/30 s of simulation with a fresh scan, for one robot in a 10x10 m
world with 8 box obstacles, driving a constant v = 0.5 m/s, omega = 0.5 rad/s.
A second case adds moving obstacles (discs and boxes, mixed motion models,
0.1-1.0 m/s) to the same world, measured in the same run.
"""
from __future__ import annotations

import os
import tempfile
import time
from typing import Dict, Tuple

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

BENCH_MOVERS_YAML = """  movers:
    {count: %d, shape: mixed, motion: mixed, speed_range: [0.1, 1.0], region: [1.0, 1.0, 9.0, 9.0]}
"""


def bench_world(folder: str, movers: int = 0) -> World:
    """A 10x10 m walled world with 8 random boxes (and ``movers`` movers) per episode, written into ``folder``."""
    import cv2

    image = np.full((200, 200), 254, dtype=np.uint8)
    image[:3, :] = image[-3:, :] = 0
    image[:, :3] = image[:, -3:] = 0
    cv2.imwrite(os.path.join(folder, "bench.pgm"), image)
    path = os.path.join(folder, "bench.yaml")
    with open(path, "w") as handle:
        handle.write(BENCH_WORLD_YAML + (BENCH_MOVERS_YAML % movers if movers else ""))
    return World.load(path)


def bench_sim(beams: int = 180, seconds: float = 3.0, seed: int = 0, movers: int = 10) -> Dict[str, float]:
    """Measure simulator ticks per second with a fresh scan every tick, without and with ``movers`` movers."""
    config = SimConfig()
    config = replace_config(config, laser=replace_config(LaserConfig(), beams=beams))
    with tempfile.TemporaryDirectory() as folder:
        static_world = bench_world(folder)
        moving_world = bench_world(folder, movers) if movers else None
    ticks, elapsed, resets, backend = _ticks_per_second(static_world, config, seed, seconds)
    figures = {
        "ticks_per_s": ticks / elapsed,
        "beams": beams,
        "ticks": ticks,
        "seconds": elapsed,
        "resets": resets,
        "real_time_factor_at_30hz": ticks / elapsed / config.sim_rate,
        "backend": backend,
    }
    if moving_world is not None:
        ticks_m, elapsed_m, resets_m, _ = _ticks_per_second(moving_world, config, seed, seconds)
        figures.update({
            "movers": movers,
            "ticks_per_s_with_movers": ticks_m / elapsed_m,
            "resets_with_movers": resets_m,
            "with_movers_vs_static": (ticks_m / elapsed_m) / figures["ticks_per_s"],
        })
    return figures


def _ticks_per_second(world: World, config: SimConfig, seed: int, seconds: float) -> Tuple[int, float, int, str]:
    """(ticks, s, resets, ray-casting backend) of driving in circles for ``seconds``, resetting on contact."""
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
    return ticks, now - start, resets, sim._caster.backend
