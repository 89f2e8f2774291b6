"""``python -m drl_nav train``: the default recipe, in-process on NavEnv (no ROS)."""
from __future__ import annotations

import os
import subprocess
from typing import Any, Dict, Optional

from .agents.config import AgentConfig, TrainerConfig
from .agents.trainer import TrainResult, train
from .config import build_config, config_to_dict
from .env import NavEnv
from .sim.occupancy import read_yaml

CONFIG_SECTIONS = ("agent", "trainer", "env")


def git_commit() -> str:
    """The checkout's commit (with ``-dirty`` for uncommitted changes), or ``unknown``."""
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True,
                                check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, check=True).stdout.strip()
        return commit + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def load_recipe(config_path: Optional[str]) -> Dict[str, Dict[str, Any]]:
    """Sections of a recipe YAML (``agent:``, ``trainer:``, ``env:``); unknown sections are an error."""
    if not config_path:
        return {}
    data = read_yaml(config_path)
    for key in data:
        if key not in CONFIG_SECTIONS:
            raise ValueError("%s: unknown section '%s'; valid sections: %s"
                             % (config_path, key, ", ".join(CONFIG_SECTIONS)))
    return data


def train_from_cli(agent: str, world: str, seed: int, out: str, epochs: Optional[int] = None,
                   epoch_steps: Optional[int] = None, resume: bool = False, config_path: Optional[str] = None,
                   progress: bool = True) -> TrainResult:
    """Build the configs from the recipe defaults, a YAML and the flags, then train into ``out``."""
    recipe = load_recipe(config_path)
    agent_values = dict(recipe.get("agent") or {}, agent=agent)
    trainer_values = dict(recipe.get("trainer") or {}, seed=seed, progress=progress)
    if epochs is not None:
        trainer_values["epochs"] = epochs
    if epoch_steps is not None:
        trainer_values["steps_per_epoch"] = epoch_steps
    agent_config = build_config(AgentConfig, agent_values, source="agent")
    trainer_config = build_config(TrainerConfig, trainer_values, source="trainer")
    env_overrides = dict(recipe.get("env") or {})

    def make_env() -> NavEnv:
        return NavEnv.from_world(world, seed=seed, **env_overrides)

    probe = make_env()
    extra = {
        "world": world,
        "env": config_to_dict(probe.config),
        "sim": config_to_dict(probe.sim_config),
        "env_overrides": env_overrides,
        "commit": git_commit(),
    }
    os.makedirs(out, exist_ok=True)
    return train(agent_config, trainer_config, make_env, out, resume=resume, extra_config=extra)
