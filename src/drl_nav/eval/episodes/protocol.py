"""The test protocol of the paper (3.4): which episodes every agent meets in each test world.

* A *random* world (random start, goal or boxes, e.g. ``test1``): ``random_world_episodes``
  episodes; episode i is reset with seed ``seed + i``, so every agent meets exactly the same
  starts, goals and boxes.
* A *fixed* world (fixed start and goal, no boxes: ``test2``, ``test3``): one nominal noise-free
  episode (the paper's Tables 3 and 4), then ``fixed_world_repeats`` repeats with laser noise
  ``repeat_noise_std`` that differ only in the seed of the noise generator (seed ``seed + i``),
  to show the spread a deterministic policy has under sensor noise.

No exploration noise is added to any action.  Explicit ``noise_std`` / ``dropout`` replace the
protocol's sensor noise in *every* episode, the nominal one included.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional

from ...sim.world import World

DEFAULT_EVAL_SEED = 20_000
"""Seed of test episode 0 (episode i uses seed + i); apart from training (0) and its per-epoch evaluation (1e6)."""


@dataclass(frozen=True)
class ProtocolConfig:
    """How many episodes each kind of test world gets, and the noise of the fixed-world repeats."""

    random_world_episodes: int = 100
    """Episodes in a world with random start, goal or boxes (the paper's 100 in test world I)."""
    fixed_world_repeats: int = 20
    """Noisy repeats after the nominal episode in a world with fixed start and goal and no boxes."""
    repeat_noise_std: float = 0.02
    """Laser range noise of the fixed-world repeats, m (about a real 2D lidar's 1-3 cm)."""

    def __post_init__(self) -> None:
        if self.random_world_episodes < 1 or self.fixed_world_repeats < 0:
            raise ValueError("random_world_episodes must be >= 1 and fixed_world_repeats >= 0")
        if self.repeat_noise_std < 0.0:
            raise ValueError("repeat_noise_std must be >= 0")


@dataclass(frozen=True)
class EpisodeSpec:
    """One test episode: its index in the world's plan, reset seed and sensor noise."""

    index: int
    seed: int
    """Seed passed to ``NavEnv.reset``: it draws start, goal, boxes and the noise stream."""
    noise_std: float
    """Laser range noise, m."""
    dropout: float
    """Probability that a beam is dropped (NaN)."""
    nominal: bool
    """True for the noise-free reference episode of a fixed world (and every random-world episode)."""


def is_fixed_world(world: World) -> bool:
    """True when every reset of ``world`` gives the same episode (fixed start and goal, no boxes, no movers)."""
    scenario = world.scenario
    return (scenario.start is not None and scenario.goal is not None and scenario.boxes.count == 0
            and scenario.movers.count == 0)


def episode_plan(
    world: World,
    episodes: Optional[int] = None,
    seed: int = DEFAULT_EVAL_SEED,
    noise_std: Optional[float] = None,
    dropout: Optional[float] = None,
    config: ProtocolConfig = None,
) -> List[EpisodeSpec]:
    """The episodes of ``world`` under the protocol; identical for every agent given the same arguments.

    ``episodes`` is the total per world (``None``: the protocol's 100, or 1 + 20 in a fixed world,
    where the first one is the nominal episode).
    """
    config = config or ProtocolConfig()
    fixed = is_fixed_world(world)
    if episodes is None:
        episodes = 1 + config.fixed_world_repeats if fixed else config.random_world_episodes
    if episodes < 1:
        raise ValueError("episodes must be >= 1, got %d" % episodes)
    drop = 0.0 if dropout is None else float(dropout)
    plan = []
    for i in range(episodes):
        nominal = (i == 0) or not fixed
        if noise_std is not None:
            sigma = float(noise_std)
        else:
            sigma = 0.0 if nominal else config.repeat_noise_std
        plan.append(EpisodeSpec(index=i, seed=seed + i, noise_std=sigma, dropout=drop, nominal=nominal))
    return plan
