"""``python -m drl_nav bench sim``: simulator ticks per second (a benchmark, not a timed test).

One tick is 1/30 s of simulation with a fresh scan, for one robot in a 10x10 m
world with 8 box obstacles, driving a constant v = 0.5 m/s, omega = 0.5 rad/s.
A second case adds moving obstacles (discs and boxes, mixed motion models,
0.1-1.0 m/s) to the same world and episode, measured in the same run.  There the
robot keeps to its circle through contacts (a mover that runs into it turns
back; one in its way stalls it a moment), so both cases tick the same scene.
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
    """Measure simulator ticks per second with a fresh scan every tick, without and with ``movers`` movers.

    The two cases run in alternating blocks of 100 ticks, ``seconds`` each in all, so that both meet
    the same load of the machine.
    """
    config = SimConfig()
    config = replace_config(config, laser=replace_config(LaserConfig(), beams=beams))
    with tempfile.TemporaryDirectory() as folder:
        cases = [_Case(bench_world(folder), config, seed, reset_on_contact=True)]
        if movers:
            cases.append(_Case(bench_world(folder, movers), config, seed, reset_on_contact=False))
    deadline = time.perf_counter() + seconds * len(cases)
    while time.perf_counter() < deadline:
        for case in cases:
            case.run_block()
    static = cases[0]
    figures = {
        "ticks_per_s": static.ticks / static.seconds,
        "beams": beams,
        "ticks": static.ticks,
        "seconds": static.seconds,
        "resets": static.contacts,
        "real_time_factor_at_30hz": static.ticks / static.seconds / config.sim_rate,
        "backend": static.sim._caster.backend,
    }
    if movers:
        moving = cases[1]
        figures.update({
            "movers": movers,
            "ticks_per_s_with_movers": moving.ticks / moving.seconds,
            "contact_ticks_with_movers": moving.contacts,
            "with_movers_vs_static": (moving.ticks / moving.seconds) / figures["ticks_per_s"],
        })
    return figures


class _Case:
    """One simulator driving in circles (v = 0.5 m/s, omega = 0.5 rad/s), timed in blocks of ticks."""

    def __init__(self, world: World, config: SimConfig, seed: int, reset_on_contact: bool) -> None:
        self.sim = Simulator(world, config, np.random.default_rng(seed))
        self.sim.reset(seed)
        self.sim.set_command(0.5, 0.5)
        self.reset_on_contact = reset_on_contact
        self.ticks = 0
        self.seconds = 0.0
        self.contacts = 0
        """Ticks in contact (each one resets the episode when ``reset_on_contact``)."""
        for _ in range(200):  # warm-up
            self.sim.tick()
            self.sim.scan()

    def run_block(self, ticks: int = 100) -> None:
        sim = self.sim
        start = time.perf_counter()
        for _ in range(ticks):
            sim.tick()
            sim.scan()
            if sim.in_contact:
                self.contacts += 1
                if self.reset_on_contact:
                    sim.reset()
                    sim.set_command(0.5, 0.5)
        self.seconds += time.perf_counter() - start
        self.ticks += ticks
