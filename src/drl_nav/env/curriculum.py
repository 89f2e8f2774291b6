"""A curriculum over a world mix: easier mixes first, the next one once training succeeds often enough.

A recipe's ``worlds:`` section may hold a ``curriculum:`` mapping::

    worlds:
      families: {office: {weight: 2}, maze: {}}       # the full distribution: the last stage
      curriculum:
        advance_at: 0.7       # an epoch's train_success_rate that counts towards the next stage
        patience: 2           # consecutive such epochs of a stage before the next stage
        stages:               # easier mixes, in order; each changes families of worlds.families
          - families: {office: {size_range: [8, 12], door_width_range: [1.2, 1.5]}, maze: {weight: 0}}
          - families: {office: {size_range: [8, 16]}}

Stage ``k`` (0-based) is ``worlds.families`` with stage ``k``'s values laid over each family's (its weight
too); the stage after the last listed one is the full mix.  Training starts in stage 0 and, at the end of each
epoch, moves on when the last ``patience`` epochs of the current stage all reached ``advance_at`` training
success (the episodes played with exploration noise, in the stage's worlds).  Stages never go back.  The stage
an epoch trained in is ``log.csv``'s ``curriculum_stage`` column, from which a resumed run finds its stage
again.  Evaluation and selection episodes are always played on the full mix, so best.pt and the success
columns compare across stages.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Iterable, Tuple

from ..config import ConfigError

if TYPE_CHECKING:  # pragma: no cover
    from .world_mix import WorldMixConfig

CURRICULUM_KEYS = ("advance_at", "patience", "stages")
"""Keys of ``worlds.curriculum``."""
STAGE_KEYS = ("families", "paths_weight")
"""Keys of one stage: what a stage may change of the mix."""
STAGE_COLUMN = "curriculum_stage"
"""log.csv column: the stage an epoch trained in (the number of listed stages for the full mix)."""


@dataclass(frozen=True)
class CurriculumConfig:
    """Stages of easier world mixes before the full one (see the module docstring)."""

    stages: Tuple[WorldMixConfig, ...]
    """The easier mixes, in order (each a whole mix: ``worlds.families`` with the stage's values laid over)."""
    advance_at: float = 0.7
    """Training success rate of an epoch, in [0, 1], that counts towards moving to the next stage."""
    patience: int = 2
    """Consecutive epochs of a stage at or above ``advance_at`` before the next stage starts."""

    def __post_init__(self) -> None:
        if not self.stages:
            raise ConfigError("worlds.curriculum.stages must list at least one stage")
        if isinstance(self.advance_at, bool) or not isinstance(self.advance_at, (int, float)) \
                or not 0.0 <= self.advance_at <= 1.0:
            raise ConfigError("worlds.curriculum.advance_at must be a success rate in [0, 1], got %r"
                              % (self.advance_at,))
        if isinstance(self.patience, bool) or not isinstance(self.patience, int) or self.patience < 1:
            raise ConfigError("worlds.curriculum.patience must be an integer >= 1, got %r" % (self.patience,))

    @property
    def final_stage(self) -> int:
        """The index of the full mix (after the listed stages)."""
        return len(self.stages)


def next_stage(history: Iterable[Tuple[Any, Any]], curriculum: CurriculumConfig) -> int:
    """The stage the next epoch trains in, from ``(curriculum_stage, train_success_rate)`` of every epoch so
    far, in order (a missing or empty success, an epoch without a finished episode, counts as below)."""
    stage, streak = 0, 0
    for trained_in, success in history:
        if int(trained_in) != stage:  # epochs of an earlier stage (a resumed run's rows agree with this walk)
            stage, streak = int(trained_in), 0
        rate = _rate(success)
        streak = streak + 1 if rate >= curriculum.advance_at else 0
        if streak >= curriculum.patience and stage < curriculum.final_stage:
            stage, streak = stage + 1, 0
    return stage


def _rate(value: Any) -> float:
    try:
        rate = float(value)
    except (TypeError, ValueError):
        return -math.inf
    return rate if math.isfinite(rate) else -math.inf
