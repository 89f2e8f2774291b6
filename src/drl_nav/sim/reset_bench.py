"""How reliably the worlds reset: many seeded resets per world, counting the ones that fail.

``python -m drl_nav bench resets`` runs :func:`bench_resets` (10,000 resets per shipped world by
default) and prints one line per world; ``test/unit/test_reliability.py`` runs the same code at a size
that fits a unit test.  A reset fails when :meth:`Simulator.reset` raises (no valid, reachable start,
goal and boxes within ``SimConfig.max_reset_tries`` draws, or anything else).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence

from .config import SimConfig
from .simulator import Simulator
from .world import World, available_worlds

DEFAULT_RESETS = 10_000
"""Resets per world of the full-size figure (docs/reliability.md)."""
DEFAULT_FIRST_SEED = 5_000_000
"""Seed of the first reset: apart from training (0...), its evaluation (1e6, 2e6) and the test protocol (20000)."""


@dataclass(frozen=True)
class ResetFigures:
    """What :func:`bench_resets` measured in one world."""

    world: str
    resets: int
    failures: int
    seconds: float
    """Wall time of all resets, s."""
    first_failure: Optional[str] = None
    """The first failure: its seed and message."""

    @property
    def ms_per_reset(self) -> float:
        return 1000.0 * self.seconds / max(1, self.resets)

    def as_dict(self) -> Dict[str, object]:
        return {"world": self.world, "resets": self.resets, "failures": self.failures,
                "seconds": round(self.seconds, 3), "ms_per_reset": round(self.ms_per_reset, 3),
                "first_failure": self.first_failure}


def bench_world_resets(world: str, resets: int = DEFAULT_RESETS, first_seed: int = DEFAULT_FIRST_SEED,
                       config: SimConfig = None, max_seconds: Optional[float] = None) -> ResetFigures:
    """Reset ``world`` (a name or YAML path) with seeds ``first_seed``, ``first_seed + 1``, ... and count failures;
    stop after ``resets`` resets or, when given, once ``max_seconds`` have passed (s, wall time)."""
    sim = Simulator(World.load(world), config or SimConfig())
    failures = 0
    first_failure = None
    done = 0
    start = time.perf_counter()
    for seed in range(first_seed, first_seed + resets):
        if max_seconds is not None and done and time.perf_counter() - start > max_seconds:
            break
        done += 1
        try:
            sim.reset(seed)
        except Exception as error:  # every kind of failure counts; the first one is reported
            failures += 1
            if first_failure is None:
                first_failure = "seed %d: %s: %s" % (seed, type(error).__name__, error)
    return ResetFigures(sim.world.name, done, failures, time.perf_counter() - start, first_failure)


def bench_resets(worlds: Optional[Sequence[str]] = None, resets: int = DEFAULT_RESETS,
                 first_seed: int = DEFAULT_FIRST_SEED) -> List[ResetFigures]:
    """:func:`bench_world_resets` for each of ``worlds`` (default: every shipped world)."""
    return [bench_world_resets(name, resets, first_seed) for name in (worlds or available_worlds())]


def format_reset_figures(figures: Sequence[ResetFigures]) -> str:
    """One line per world, and the first failure of each world that had one."""
    lines = ["%-14s %8s %9s %12s" % ("world", "resets", "failures", "ms/reset")]
    for row in figures:
        lines.append("%-14s %8d %9d %12.2f" % (row.world, row.resets, row.failures, row.ms_per_reset))
        if row.first_failure:
            lines.append("  first failure: %s" % row.first_failure)
    return "\n".join(lines)
