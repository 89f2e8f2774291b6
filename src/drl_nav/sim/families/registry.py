"""The world families by name, their configs from YAML, and :func:`generate_world`, the one way to draw a world.

Seeds: a world is a pure function of (family, seed, size, config).  Training draws its world seeds from
:data:`TRAINING_SEEDS` and the validation suite from :data:`VALIDATION_SEEDS`, two ranges that do not meet,
so no validation world is ever trained on.
"""
from __future__ import annotations

from typing import Any, Callable, Dict, Mapping, NamedTuple, Optional, Tuple

import numpy as np

from ...config import ConfigError, build_config, suggest_key
from ..config import RobotConfig
from .base import (
    Drawing,
    FamilyConfig,
    FamilyConfigError,
    GeneratedWorld,
    check_size,
    draw,
    finish_world,
    largest_free_region,
)
from .corridors import CorridorsConfig, draw_corridors
from .maze import MazeConfig, draw_maze
from .office import OfficeConfig, draw_office
from .open_space import OpenConfig, draw_open
from .pillars import PillarsConfig, draw_pillars

TRAINING_SEEDS = range(0, 1_000_000)
"""World seeds training may draw (:mod:`drl_nav.env.world_mix`)."""
VALIDATION_SEEDS = range(1_000_000_000, 1_001_000_000)
"""World seeds of the validation suite (:mod:`drl_nav.eval.suites.generalization`); disjoint from TRAINING_SEEDS."""
MAX_DRAWS = 20
"""Worlds drawn from one seed's stream before giving up (a draw whose free space is mostly closed pockets is
drawn again)."""


class WorldDrawError(FamilyConfigError):
    """Valid parameters, but this seed's stream gave no acceptable world in MAX_DRAWS draws (a world mix draws
    another seed; tighter ranges make it likelier)."""


class Family(NamedTuple):
    config: type
    draw: Callable[..., Drawing]
    summary: str


FAMILIES: Dict[str, Family] = {
    "office": Family(OfficeConfig, draw_office, "rooms off corridors, doors 0.8-1.5 m, furniture"),
    "corridors": Family(CorridorsConfig, draw_corridors, "junctions, bends, dead ends, pockets, 1.0-2.5 m wide"),
    "maze": Family(MazeConfig, draw_maze, "perfect and braided mazes, passages 1.2-2.5 m"),
    "pillars": Family(PillarsConfig, draw_pillars, "cylinder or box fields, some with BARN-like channels"),
    "open": Family(OpenConfig, draw_open, "a few walls and blocks, random boxes per episode (like train)"),
}
"""Every family by name."""


def family_names() -> Tuple[str, ...]:
    return tuple(FAMILIES)


def _family(name: str) -> Family:
    if name not in FAMILIES:
        raise ConfigError("unknown world family '%s'%s; families: %s"
                          % (name, suggest_key(name, list(FAMILIES)), ", ".join(FAMILIES)))
    return FAMILIES[name]


def family_config(name: str, values: Optional[Mapping[str, Any]] = None, source: str = None) -> FamilyConfig:
    """The typed config of family ``name`` from a YAML mapping (unknown keys are an error)."""
    return build_config(_family(name).config, values or {}, source=source or "worlds.families.%s" % name)


def generate_world(family: str, seed: int, size: Optional[Tuple[float, float]] = None,
                   config: Optional[FamilyConfig] = None, robot: Optional[RobotConfig] = None) -> GeneratedWorld:
    """Draw the world of ``family`` for ``seed``: deterministic, in memory (``.write(DIR)`` saves it).

    ``size`` (width, height) in m, each side in :data:`~drl_nav.sim.families.base.SIZE_LIMITS` (8-20 m), fixes
    the map's size (a family may round it down to its grid, never below 8 m); ``None`` draws both from the
    config's ``size_range``.  ``config`` defaults to the family's defaults, ``robot`` to the default robot,
    whose footprint every opening must pass (:class:`FamilyConfigError` otherwise).  :class:`WorldDrawError`
    when no acceptable world comes from this seed.
    """
    entry = _family(family)
    config = config if config is not None else entry.config()
    if not isinstance(config, entry.config):
        raise ConfigError("family '%s' takes a %s, got a %s" % (family, entry.config.__name__, type(config).__name__))
    radius = (robot or RobotConfig()).radius
    config.validate(family, radius)
    if size is not None:
        check_size(family, size)
    rng = np.random.default_rng([int(seed), _family_key(family)])
    best = None
    for _ in range(MAX_DRAWS):
        width, height = size if size is not None else (draw(rng, config.size_range), draw(rng, config.size_range))
        drawing = entry.draw(config, rng, float(width), float(height))
        space = largest_free_region(drawing.sketch.blocked, config.resolution, radius)
        # Drawn again: free space mostly in closed pockets, too little of it, or too small for the goal distance.
        if (space.reachable_share >= config.min_reachable_share and space.map_share >= config.min_free_share
                and space.extent >= 1.5 * drawing.scenario.min_goal_distance):
            best = drawing
            break
    if best is None:
        raise WorldDrawError("%s seed %d: no world in %d draws keeps %.0f %% of its free space in one region "
                             "covering %.0f %% of the map; loosen the family's ranges"
                             % (family, seed, MAX_DRAWS, 100 * config.min_reachable_share,
                                100 * config.min_free_share))
    params = dict(best.params, reachable_share=round(space.reachable_share, 3), free_share=round(space.map_share, 3))
    world = finish_world(family, int(seed), best.sketch, best.scenario)
    return GeneratedWorld(family=family, seed=int(seed), world=world, params=params, description=best.description,
                          config=config, size=None if size is None else (float(size[0]), float(size[1])))


def _family_key(name: str) -> int:
    """A stable number per family name, so that two families' worlds of one seed draw unrelated streams."""
    return int.from_bytes(name.encode("utf-8")[:8].ljust(8, b"\0"), "little")
