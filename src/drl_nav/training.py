"""``python -m drl_nav train``: the default recipe, in-process on NavEnv (no ROS)."""
from __future__ import annotations

import csv
import os
import subprocess
from typing import Any, Dict, Mapping, Optional, Tuple

from .agents.config import AgentConfig, TrainerConfig
from .agents.trainer import TrainResult, train
from .config import ConfigError, UserError, build_config, config_to_dict, read_yaml_mapping, suggest_key
from .env import NavEnv
from .env.global_path import GlobalPathConfig

CONFIG_SECTIONS = ("agent", "trainer", "env", "worlds", "global_path")


def git_commit(path: Optional[str] = None) -> str:
    """The commit of the checkout holding ``path`` (default: this package), with ``-dirty`` for uncommitted
    changes to tracked files, or ``unknown``.

    Only read-only git commands run, with optional locks off, so that training never writes into the
    checkout (``git status`` would refresh ``.git/index`` under ``index.lock``).
    """
    here = path or os.path.dirname(os.path.abspath(__file__))
    env = dict(os.environ, GIT_OPTIONAL_LOCKS="0")
    try:
        commit = subprocess.run(["git", "--no-optional-locks", "rev-parse", "HEAD"], cwd=here, env=env,
                                capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "--no-optional-locks", "diff", "--quiet", "HEAD", "--"], cwd=here, env=env,
                               capture_output=True, text=True).returncode
        if dirty not in (0, 1):
            return commit
        return commit + ("-dirty" if dirty == 1 else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


RUN_FILES = ("log.csv", "config.yaml", os.path.join("checkpoints", "last.pt"), os.path.join("checkpoints", "best.pt"))
"""Files whose presence marks a directory as holding a training run."""


class RunExistsError(UserError, ValueError):
    """``train --out DIR`` on a directory that already holds a run, without ``--resume`` or ``--overwrite``."""


def prepare_run_dir(out: str, resume: bool, overwrite: bool) -> None:
    """Create ``out``; refuse one that holds a run unless resuming it or told to overwrite it (then the old
    run's files are deleted first, so no stale best.pt or log rows survive).  Resuming needs ``last.pt``: a
    folder with more trained epochs than a kill in the first one leaves, but no ``last.pt`` (a shipped or
    copied model, a run whose last.pt was deleted), is refused rather than trained afresh over."""
    if resume and overwrite:
        raise RunExistsError("--resume continues the run in %s and --overwrite deletes it: pass one of them" % out)
    found = [name for name in RUN_FILES if os.path.exists(os.path.join(out, name))]
    if found and not resume:
        if not overwrite:
            raise RunExistsError("%s already holds a training run (%s); pass --resume to continue it or "
                                 "--overwrite to replace it" % (out, ", ".join(found)))
        for name in found:
            os.remove(os.path.join(out, name))
    if resume and not os.path.exists(os.path.join(out, "checkpoints", "last.pt")):
        epochs = recorded_epochs(out)
        if epochs > 1:
            raise RunExistsError("%s holds %d trained epochs (%s) but no checkpoints/last.pt to resume from; "
                                 "pass --overwrite instead of --resume to train afresh in it, or --init-from %s "
                                 "with another --out to start from its networks"
                                 % (out, epochs, ", ".join(n for n in found if n != "config.yaml"), out))
    os.makedirs(out, exist_ok=True)


def recorded_epochs(out: str) -> int:
    """How many epochs ``out``'s log.csv and best.pt record (the larger; 0 for neither).  A kill in the first
    epoch, between best.pt and last.pt, leaves at most 1."""
    from .agents.checkpoint import load_checkpoint
    from .agents.runlog import read_log_csv
    from .checkpoint_paths import CheckpointError

    epochs = 0
    log = os.path.join(out, "log.csv")
    if os.path.isfile(log):
        try:
            epochs = len(read_log_csv(log))
        except (OSError, UnicodeDecodeError, csv.Error):  # not a log this code wrote
            epochs = 2
    best = os.path.join(out, "checkpoints", "best.pt")
    if os.path.isfile(best):
        try:
            epochs = max(epochs, int(load_checkpoint(best).get("extra", {}).get("epoch", 0)))
        except (CheckpointError, TypeError, ValueError):  # not this code's best.pt: someone else's model
            epochs = max(epochs, 2)
    return epochs


def load_recipe(config_path: Optional[str]) -> Dict[str, Dict[str, Any]]:
    """Sections of a recipe YAML (``agent:``, ``trainer:``, ``env:``, ``worlds:``, ``global_path:``), each a mapping
    or empty;
    an unknown section is an error that suggests the nearest one."""
    if not config_path:
        return {}
    data = read_yaml_mapping(config_path, kind="config file")
    for key, value in data.items():
        if key not in CONFIG_SECTIONS:
            raise ConfigError("%s: unknown section '%s'%s; valid sections: %s"
                              % (config_path, key, suggest_key(key, list(CONFIG_SECTIONS)),
                                 ", ".join(CONFIG_SECTIONS)))
        if value is not None and not isinstance(value, dict):
            raise ConfigError("%s: section '%s' must be a mapping of keys, got %s"
                              % (config_path, key, type(value).__name__))
    return data


def run_configs(recipe: Dict[str, Dict[str, Any]], agent: str, seed: Optional[int] = None,
                epochs: Optional[int] = None, epoch_steps: Optional[int] = None, progress: bool = True,
                init_from: Optional[str] = None) -> Tuple[AgentConfig, TrainerConfig]:
    """The agent and trainer configs of one run: the defaults, then the recipe's sections, then the flags that
    were given (``seed`` None: the recipe's ``trainer.seed``, else the default; ``progress`` False turns the
    recipe's off).  :class:`ConfigError` names the section and the field of a bad value, and a recipe whose
    ``agent.agent`` is not ``agent``."""
    named = (recipe.get("agent") or {}).get("agent")
    if named is not None and named != agent:
        raise ConfigError("the recipe's agent.agent is '%s' but --agent is %s; leave agent.agent out of the recipe "
                          "(--agent chooses the agent)" % (named, agent))
    agent_values = dict(recipe.get("agent") or {}, agent=agent)
    trainer_values = dict(recipe.get("trainer") or {})
    if seed is not None:
        trainer_values["seed"] = seed
    if not progress:
        trainer_values["progress"] = False
    if epochs is not None:
        trainer_values["epochs"] = epochs
    if epoch_steps is not None:
        trainer_values["steps_per_epoch"] = epoch_steps
    if init_from is not None:
        trainer_values["init_from"] = init_from
    return (build_config(AgentConfig, agent_values, source="agent"),
            build_config(TrainerConfig, trainer_values, source="trainer"))


def train_from_cli(agent: str, world: Optional[str], seed: Optional[int], out: str, epochs: Optional[int] = None,
                   epoch_steps: Optional[int] = None, resume: bool = False, config_path: Optional[str] = None,
                   progress: bool = True, overwrite: bool = False, init_from: Optional[str] = None) -> TrainResult:
    """Build the configs from the recipe defaults, a YAML and the flags, then train into ``out``
    (see :func:`prepare_run_dir` for a directory that already holds a run).  ``world``: a world, ``mix`` (the
    default mix), or None: the recipe's ``worlds:`` mix if it has one, else ``train``.  ``seed`` None: the
    recipe's ``trainer.seed``, else 0."""
    recipe = load_recipe(config_path)
    if world not in (None, "mix") and recipe.get("worlds") is not None:
        raise ConfigError("%s has a worlds: section, which trains over a world mix, so --world %s would be "
                          "ignored: leave --world out, or use a recipe without worlds:" % (config_path, world))
    agent_config, trainer_config = run_configs(recipe, agent, seed, epochs=epochs, epoch_steps=epoch_steps,
                                               progress=progress, init_from=init_from)
    seed = trainer_config.seed
    env_overrides = dict(recipe.get("env") or {})
    # A recipe's `global_path:` section (GlobalPathConfig fields) trains along a global route
    # (drl_nav.env.global_path): the state's goal components point at its waypoint.
    global_path = recipe_global_path(recipe)
    # A recipe's `worlds:` section (or --world mix) trains over a distribution of worlds (drl_nav.env.world_mix).
    worlds = recipe.get("worlds")
    mix = world == "mix" or worlds is not None
    world = world or "train"

    def make_env() -> NavEnv:
        if mix:
            from .env.world_mix import WorldMixEnv

            return WorldMixEnv.from_recipe(worlds, seed=seed, global_path=global_path, **env_overrides)
        return NavEnv.from_world(world, seed=seed, global_path=global_path, **env_overrides)

    probe = make_env()
    extra = {
        "world": "mix" if mix else world,
        "env": config_to_dict(probe.config),
        "sim": config_to_dict(probe.sim_config),
        "env_overrides": env_overrides,
        "commit": git_commit(),
    }
    if global_path is not None:  # absent otherwise, as in runs from before the section existed
        extra["global_path"] = config_to_dict(global_path)
    if mix:
        extra["worlds"] = probe.mix.to_dict()
    prepare_run_dir(out, resume, overwrite)
    return train(agent_config, trainer_config, make_env, out, resume=resume, extra_config=extra,
                 read_stored_config=read_stored_run_config)


def recipe_global_path(recipe: Mapping[str, Any]) -> Optional[GlobalPathConfig]:
    """The recipe's (or a run's stored) ``global_path`` section as a config; None when it has none."""
    values = recipe.get("global_path")
    if values is None:
        return None
    return build_config(GlobalPathConfig, values, source="global_path")


def read_stored_run_config(stored: Mapping[str, Any]) -> Dict[str, Any]:
    """A resumed checkpoint's ``env``, ``sim`` and ``worlds`` sections rebuilt through today's typed configs:
    a field added since takes its default (which keeps the old behaviour), so it is not a difference.  A
    section today's configs no longer accept is kept as stored, and the comparison names what differs."""
    from .env.config import EnvConfig
    from .env.world_mix import WorldMixConfig
    from .sim.config import SimConfig

    readers = {"env": lambda values: config_to_dict(build_config(EnvConfig, values, source="env")),
               "sim": lambda values: config_to_dict(build_config(SimConfig, values, source="sim")),
               "worlds": lambda values: WorldMixConfig.from_yaml(values).to_dict(),
               "global_path": lambda values: config_to_dict(build_config(GlobalPathConfig, values,
                                                                         source="global_path"))}
    out = dict(stored)
    for section, read in readers.items():
        if isinstance(out.get(section), Mapping):
            try:
                out[section] = read(out[section])
            except ConfigError:
                pass
    return out
