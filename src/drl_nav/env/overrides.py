"""Flat keyword overrides (``max_steps=50``, ``noise_std=0.05``) routed to the env and simulator configs."""
from __future__ import annotations

import dataclasses
from typing import Any, Dict, List, Mapping, Tuple

from ..config import ConfigError, replace_config, suggest_key
from ..sim.config import SimConfig
from .config import EnvConfig


def _leaf_fields(config: Any) -> List[str]:
    fields = dataclasses.fields(config)
    return [f.name for f in fields if not dataclasses.is_dataclass(getattr(config, f.name))]


def override_keys(env_config: EnvConfig, sim_config: SimConfig) -> List[str]:
    """Every key :func:`apply_overrides` accepts, sorted."""
    sections = (env_config, env_config.reward, sim_config, sim_config.robot, sim_config.laser)
    return sorted({name for section in sections for name in _leaf_fields(section)})


def apply_overrides(
    env_config: EnvConfig, sim_config: SimConfig, overrides: Mapping[str, Any]
) -> Tuple[EnvConfig, SimConfig]:
    """Copies of both configs with ``overrides`` applied to every section that has the key.

    The sections are ``EnvConfig``, its ``reward``, ``SimConfig``, its ``robot`` and ``laser``.
    A key found in two (``v_max``, ``omega_max``: the env's action scale and the robot's limit)
    sets both, so that they stay equal.  An unknown key raises :class:`drl_nav.config.ConfigError`
    naming the nearest valid key.
    """
    sections: Dict[str, Any] = {
        "env": env_config, "reward": env_config.reward,
        "sim": sim_config, "robot": sim_config.robot, "laser": sim_config.laser,
    }
    routed: Dict[str, Dict[str, Any]] = {name: {} for name in sections}
    for key, value in overrides.items():
        targets = [name for name, section in sections.items() if key in _leaf_fields(section)]
        if not targets:
            valid = override_keys(env_config, sim_config)
            raise ConfigError("NavEnv override: unknown key '%s'%s; valid keys: %s"
                              % (key, suggest_key(key, valid), ", ".join(valid)))
        for name in targets:
            routed[name][key] = value
    reward = replace_config(env_config.reward, **routed["reward"])
    robot = replace_config(sim_config.robot, **routed["robot"])
    laser = replace_config(sim_config.laser, **routed["laser"])
    env = dataclasses.replace(replace_config(env_config, **routed["env"]), reward=reward)
    sim = dataclasses.replace(replace_config(sim_config, **routed["sim"]), robot=robot, laser=laser)
    return env, sim
