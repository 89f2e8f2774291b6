"""WorldMixEnv: a NavEnv whose episodes are played in worlds drawn from a distribution (a recipe's ``worlds:``).

The distribution lists world families (:mod:`drl_nav.sim.families`) with weights and parameter ranges, and
optionally map_server world files or folders of them.  Every ``episodes_per_world`` episodes (default: every
episode) a new world is drawn: its family by weight, its seed from :data:`TRAINING_SEEDS` (never a validation
seed).  A world whose resets find no reachable start and goal, or a seed that gives no acceptable world, is
drawn again, so the agent only ever meets solvable episodes.  Every family's ranges are checked against the
robot when the mix is built, so an impossible range stops training before its first episode.  The agent's
input is still the paper's 24-value state; no map reaches it.

A ``curriculum:`` in the section trains on easier mixes first (:mod:`drl_nav.env.curriculum`); a
WorldMixEnv plays the full mix unless :meth:`WorldMixEnv.set_stage` picks a stage.

Seeding: the mix owns one ``numpy.random.Generator``.  ``reset(seed)`` reseeds it, so the seed alone fixes the
world and the episode; ``reset()`` continues its stream.  Every step's info carries ``world_family`` and
``world`` (the world's name).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

from ..config import ConfigError, config_to_dict, suggest_key
from ..sim import ResetError, SimConfig, World
from ..sim.families import (
    TRAINING_SEEDS,
    FamilyConfig,
    WorldDrawError,
    family_config,
    family_names,
    generate_world,
)
from .action import ACTION_SIZE
from .config import EnvConfig
from .curriculum import CURRICULUM_KEYS, STAGE_KEYS, CurriculumConfig
from .global_path import GlobalPathConfig
from .nav_env import NavEnv
from .overrides import apply_overrides
from .state import state_size

MIX_KEYS = ("families", "paths", "paths_weight", "episodes_per_world", "curriculum")
"""Keys of a recipe's ``worlds:`` section."""
MAX_WORLD_DRAWS = 50
"""Worlds drawn for one reset before giving up (each rejected one had no solvable episode)."""


@dataclass(frozen=True)
class FamilyShare:
    """One family of the distribution: its name, its weight and its parameter ranges."""

    name: str
    weight: float = 1.0
    """Relative share of the worlds drawn from this family."""
    config: Optional[FamilyConfig] = None
    """The family's parameters (``None``: its defaults)."""


def _default_families() -> Tuple[FamilyShare, ...]:
    return tuple(FamilyShare(name, 1.0, family_config(name)) for name in family_names())


@dataclass(frozen=True)
class WorldMixConfig:
    """A distribution of worlds (the ``worlds:`` section of a recipe)."""

    families: Tuple[FamilyShare, ...] = field(default_factory=_default_families)
    """The families drawn from, with weights (default: all five, weight 1 each, default ranges)."""
    paths: Tuple[str, ...] = ()
    """World YAMLs, shipped world names or folders (every ``*.yaml`` inside) drawn besides the families."""
    paths_weight: float = 0.0
    """Weight of all the ``paths`` worlds together, against the families' weights."""
    episodes_per_world: int = 1
    """Episodes played in a world before the next is drawn (1: a new world every episode)."""
    curriculum: Optional[CurriculumConfig] = None
    """Easier mixes to train on first (:mod:`drl_nav.env.curriculum`); ``None``: the full mix throughout."""

    def __post_init__(self) -> None:
        if isinstance(self.episodes_per_world, bool) or not isinstance(self.episodes_per_world, int):
            raise ConfigError("worlds.episodes_per_world must be an integer >= 1, got %r" % (self.episodes_per_world,))
        if self.episodes_per_world < 1:
            raise ConfigError("worlds.episodes_per_world must be >= 1")
        for share in self.families:
            _check_weight("worlds.families.%s.weight" % share.name, share.weight)
        _check_weight("worlds.paths_weight", self.paths_weight)
        if self.paths and self.paths_weight == 0.0:
            raise ConfigError("worlds.paths lists %d world(s) but worlds.paths_weight is 0, so none would ever be "
                              "drawn: set paths_weight > 0 (their share against the families' weights)"
                              % len(self.paths))
        if sum(f.weight for f in self.families) + (self.paths_weight if self.paths else 0.0) <= 0.0:
            raise ConfigError("worlds: at least one family or the paths need a positive weight")

    def validate(self, robot_radius: float) -> None:
        """Raise :class:`drl_nav.sim.families.FamilyConfigError` for a family whose ranges no world can satisfy
        for a robot of ``robot_radius`` m (a door narrower than it...), whatever its weight."""
        for share in self.families:
            (share.config or family_config(share.name)).validate(share.name, robot_radius)
        for stage in self.curriculum.stages if self.curriculum else ():
            stage.validate(robot_radius)

    @classmethod
    def from_yaml(cls, section: Optional[Mapping[str, Any]], source: str = "worlds") -> WorldMixConfig:
        """Build from a ``worlds:`` mapping; ``families`` maps a family name to ``{weight, <its ranges>}``."""
        section = dict(section or {})
        check_keys(source, section, MIX_KEYS)
        kwargs: Dict[str, Any] = {}
        if section.get("families") is not None:
            families = section["families"]
            if not isinstance(families, Mapping):
                raise ConfigError("%s.families must map a family name to {weight, <its ranges>}, got %r"
                                  % (source, families))
            shares = []
            for name, values in families.items():
                values = dict(values or {})
                weight = _weight("%s.families.%s.weight" % (source, name), values.pop("weight", 1.0))
                shares.append(FamilyShare(name, weight, family_config(name, values, "%s.families.%s" % (source, name))))
            kwargs["families"] = tuple(shares)
        paths = section.get("paths") or ()
        if not isinstance(paths, (str, list, tuple)):
            raise ConfigError("%s.paths must be a world or a list of worlds and folders, got %r" % (source, paths))
        kwargs["paths"] = (paths,) if isinstance(paths, str) else tuple(str(p) for p in paths)
        if "paths_weight" in section:
            kwargs["paths_weight"] = _weight("%s.paths_weight" % source, section["paths_weight"])
        if "episodes_per_world" in section:
            kwargs["episodes_per_world"] = section["episodes_per_world"]
        if section.get("curriculum") is not None:
            kwargs["curriculum"] = _curriculum_from_yaml(section, source)
        return cls(**kwargs)

    def to_dict(self) -> Dict[str, Any]:
        """The YAML view (a run's ``config.yaml``), from which :meth:`from_yaml` rebuilds the same config."""
        out: Dict[str, Any] = {
            "families": {f.name: dict(weight=f.weight, **config_to_dict(f.config or family_config(f.name)))
                         for f in self.families},
            "paths": list(self.paths), "paths_weight": self.paths_weight,
            "episodes_per_world": self.episodes_per_world}
        if self.curriculum is not None:  # absent otherwise, as in the configs of runs before curricula
            out["curriculum"] = {
                "advance_at": self.curriculum.advance_at, "patience": self.curriculum.patience,
                "stages": [{"families": stage.to_dict()["families"], "paths_weight": stage.paths_weight}
                           for stage in self.curriculum.stages]}
        return out

    def stage(self, index: int) -> WorldMixConfig:
        """The mix of curriculum stage ``index`` (the full mix at or after the last stage, or without one)."""
        if self.curriculum is None or index >= self.curriculum.final_stage:
            return self
        return self.curriculum.stages[index]


def _curriculum_from_yaml(section: Mapping[str, Any], source: str) -> CurriculumConfig:
    """``section['curriculum']`` with each stage's families laid over ``section['families']``."""
    values = section["curriculum"]
    where = "%s.curriculum" % source
    check_keys(where, values, CURRICULUM_KEYS)
    stages = values.get("stages")
    if not isinstance(stages, (list, tuple)) or not stages:
        raise ConfigError("%s.stages must list at least one stage (a mapping with families:), got %r"
                          % (where, stages))
    base = section.get("families")
    base = {name: {} for name in family_names()} if base is None else dict(base)
    mixes = []
    for i, stage in enumerate(stages):
        name = "%s.stages[%d]" % (where, i)
        check_keys(name, stage, STAGE_KEYS)
        changes = stage.get("families") or {}
        if not isinstance(changes, Mapping):
            raise ConfigError("%s.families must map a family of %s.families to its changed values, got %r"
                              % (name, source, changes))
        families = {family: dict(v or {}) for family, v in base.items()}
        for family, v in changes.items():
            if family not in families:
                raise ConfigError("%s.families: '%s' is not in %s.families (%s); a stage changes the mix's own "
                                  "families" % (name, family, source, ", ".join(families)))
            if not isinstance(v, Mapping):
                raise ConfigError("%s.families.%s must be a mapping of values, got %r" % (name, family, v))
            families[family].update(v)
        mix = {key: section[key] for key in ("paths", "paths_weight", "episodes_per_world") if key in section}
        mix["families"] = families
        if "paths_weight" in stage:
            mix["paths_weight"] = stage["paths_weight"]
            if mix["paths_weight"] == 0:  # a stage without the files (the files stay loaded for later stages)
                mix.pop("paths", None)
        mixes.append(WorldMixConfig.from_yaml(mix, name))
    kwargs = {key: values[key] for key in ("advance_at", "patience") if key in values}
    return CurriculumConfig(stages=tuple(mixes), **kwargs)


def check_keys(where: str, values: Any, keys: Tuple[str, ...]) -> None:
    """Raise :class:`ConfigError` unless ``values`` is a mapping whose keys are all in ``keys``."""
    if not isinstance(values, Mapping):
        raise ConfigError("%s must be a mapping with keys among %s, got %r" % (where, ", ".join(keys), values))
    for key in values:
        if key not in keys:
            raise ConfigError("%s: unknown key '%s'%s; valid keys: %s"
                              % (where, key, suggest_key(key, list(keys)), ", ".join(keys)))


def _weight(name: str, value: Any) -> float:
    """A YAML weight as a float (:class:`ConfigError` for anything but a finite number >= 0)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError("%s must be a finite number >= 0, got %r" % (name, value))
    _check_weight(name, float(value))
    return float(value)


def _check_weight(name: str, value: float) -> None:
    if not (math.isfinite(value) and value >= 0.0):  # NaN or inf would make the draw's probabilities NaN
        raise ConfigError("%s must be a finite number >= 0, got %r" % (name, value))


def world_files(paths: Tuple[str, ...]) -> List[Tuple[str, World]]:
    """(group, world) of every listed world: a folder's YAMLs are grouped under the folder's name."""
    out: List[Tuple[str, World]] = []
    for path in paths:
        if os.path.isdir(path):
            names = sorted(n for n in os.listdir(path) if n.endswith((".yaml", ".yml")))
            if not names:
                raise ConfigError("worlds.paths: folder '%s' holds no world YAML" % path)
            group = os.path.basename(os.path.normpath(path))
            out += [(group, World.load(os.path.join(path, n))) for n in names]
        else:
            world = World.load(path)
            out.append((world.name, world))
    return out


class WorldMixEnv:
    """NavEnv's interface (reset, step, simulator, world, episode) over a distribution of worlds."""

    action_size = ACTION_SIZE

    def __init__(self, mix: WorldMixConfig = None, config: EnvConfig = None, sim_config: SimConfig = None,
                 seed: Optional[int] = 0, global_path: Optional[GlobalPathConfig] = None) -> None:
        self.mix = mix or WorldMixConfig()
        self.global_path_config = global_path
        """Every world's episodes steer the state at a waypoint on a global route (:class:`NavEnv`'s
        ``global_path``); None: at the goal."""
        self.config = config or EnvConfig()
        self.sim_config = sim_config or SimConfig()
        self.observation_size = state_size(self.config)
        self.mix.validate(self.sim_config.robot.radius)
        self.rng = np.random.default_rng(seed)
        self._files = world_files(self.mix.paths)
        stages = [self.mix] + list(self.mix.curriculum.stages if self.mix.curriculum else ())
        drawn = {f.name for stage in stages for f in stage.families if f.weight > 0}
        clash = sorted({group for group, _ in self._files} & drawn)
        if clash:
            raise ConfigError("worlds.paths: '%s' is named like a family of the mix, so log.csv would count its "
                              "episodes in that family's success column; rename the folder or world"
                              % "', '".join(clash))
        self._file_envs: Dict[str, NavEnv] = {}
        self.stage = self.mix.curriculum.final_stage if self.mix.curriculum else 0
        """Curriculum stage whose mix is drawn from (the full mix unless :meth:`set_stage` says otherwise)."""
        self.active = self.mix
        """The mix of that stage."""
        self._probabilities = self._draw_probabilities(self.active)
        self._env: NavEnv = None  # type: ignore[assignment]
        self._left = 0
        self.world_family: Optional[str] = None
        """Family (or folder / file name) of the current world."""
        self.worlds_drawn = 0
        """Worlds drawn so far (rejected ones included)."""
        # A first world at once, so that the simulator can be inspected before the first reset.
        for _ in range(MAX_WORLD_DRAWS):
            if self._draw_world():
                break
        else:
            raise ResetError("world mix: %d draws in a row gave no world; check the families' ranges"
                             % MAX_WORLD_DRAWS)

    def set_stage(self, index: int) -> None:
        """Draw the next worlds from curriculum stage ``index`` (:meth:`WorldMixConfig.stage`); the current world
        plays its remaining episodes first unless the next reset is seeded."""
        self.stage, self.active = int(index), self.mix.stage(int(index))
        self._probabilities = self._draw_probabilities(self.active)

    def _draw_probabilities(self, mix: WorldMixConfig) -> np.ndarray:
        """Probability of each family of ``mix``, then of each world file (their shares of ``paths_weight``)."""
        weights = [f.weight for f in mix.families]
        if self._files:
            share = mix.paths_weight if mix.paths else 0.0
            weights += [share / len(self._files)] * len(self._files)
        return np.asarray(weights, dtype=np.float64) / float(np.sum(weights))

    @classmethod
    def from_recipe(cls, section: Optional[Mapping[str, Any]], seed: Optional[int] = 0, config: EnvConfig = None,
                    sim_config: SimConfig = None, global_path: Optional[GlobalPathConfig] = None,
                    **overrides: Any) -> WorldMixEnv:
        """A mix from a recipe's ``worlds:`` mapping, with NavEnv's keyword ``overrides`` (``max_steps=``...)."""
        env_config, sim = apply_overrides(config or EnvConfig(), sim_config or SimConfig(), overrides)
        return cls(WorldMixConfig.from_yaml(section), env_config, sim, seed=seed, global_path=global_path)

    # ------------------------------------------------------------------------------------------------ episodes
    def reset(self, seed: Optional[int] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Start an episode, in a newly drawn world when the last one has had its episodes."""
        if seed is not None:
            self.rng = np.random.default_rng(seed)
            self._left = 0
        for _ in range(MAX_WORLD_DRAWS):
            if self._left <= 0:
                if not self._draw_world():  # this seed gave no acceptable world: another one
                    continue
                self._left = self.mix.episodes_per_world
            episode_seed = int(self.rng.integers(0, 2 ** 31))
            try:
                obs, info = self._env.reset(seed=episode_seed)
            except ResetError:  # no solvable episode in this world: never hand it to the agent
                self._left = 0
                continue
            self._left -= 1
            info.update(world_family=self.world_family, world=self._env.world.name, episode_seed=episode_seed)
            return obs, info
        raise ResetError("world mix: %d worlds in a row had no solvable episode or could not be drawn; check the "
                         "families' ranges" % MAX_WORLD_DRAWS)

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        obs, reward, terminated, truncated, info = self._env.step(action)
        info.update(world_family=self.world_family, world=self._env.world.name)
        return obs, reward, terminated, truncated, info

    def _draw_world(self) -> bool:
        """Draw the next world; False (the current world kept) when its seed gave no acceptable world."""
        index = int(self.rng.choice(len(self._probabilities), p=self._probabilities))
        self.worlds_drawn += 1
        families = self.active.families
        if index < len(families):
            share = families[index]
            seed = int(self.rng.integers(TRAINING_SEEDS.start, TRAINING_SEEDS.stop))
            try:
                generated = generate_world(share.name, seed, config=share.config, robot=self.sim_config.robot)
            except WorldDrawError:
                return False
            self._env = NavEnv(generated.world, self.config, self.sim_config, seed=seed,
                               global_path=self.global_path_config)
            self.world_family = share.name
            return True
        group, world = self._files[index - len(families)]
        if world.path not in self._file_envs:
            self._file_envs[world.path] = NavEnv(world, self.config, self.sim_config, seed=0,
                                                 global_path=self.global_path_config)
        self._env = self._file_envs[world.path]
        self.world_family = group
        return True

    # ------------------------------------------------------------------------------------------ NavEnv's view
    @property
    def env(self) -> NavEnv:
        """The NavEnv of the current world."""
        return self._env

    @property
    def simulator(self):
        return self.env.simulator

    @property
    def world(self) -> World:
        return self.env.world

    @property
    def episode(self):
        return self.env.episode

    @property
    def max_steps(self) -> int:
        return self.env.max_steps
