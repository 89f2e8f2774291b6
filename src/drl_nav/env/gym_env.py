"""NavEnv as a Gymnasium environment, registered as ``drl_nav/Nav-v0`` (one world) and ``drl_nav/NavMix-v0``
(a new world every episode, drawn from the world families as the generalist track trains).

Importing this module needs the ``gymnasium`` package and registers the ids, so that::

    import gymnasium
    import drl_nav.env.gym_env  # noqa: F401  (registers drl_nav/Nav-v0 and drl_nav/NavMix-v0)

    env = gymnasium.make("drl_nav/Nav-v0", world="test1")
    mix = gymnasium.make("drl_nav/NavMix-v0")  # the generalist recipe's worlds (config/generalist.yaml)

or, in one line, ``gymnasium.make("drl_nav.env.gym_env:drl_nav/Nav-v0", world="test1")`` (Gymnasium
imports the module before the id).  The rest of drl_nav never imports gymnasium: it is an optional
dependency (``pip install .[gym]``), listed in requirements.txt for the development venv.

Spaces: observations are ``Box(0, 1, (24,), float32)`` (the paper's state, see
:mod:`drl_nav.env.state`), actions ``Box(-1, 1, (2,), float32)`` mapped to v in [0, v_max] m/s and
omega in [-omega_max, omega_max] rad/s (see :func:`drl_nav.env.action_to_velocity`).  Episodes end
as NavEnv's do: ``terminated`` on goal or collision, ``truncated`` at the world's step limit (no
TimeLimit wrapper is added).

Rendering: ``render_mode="rgb_array"`` makes ``render()`` return the current step as an RGB ``uint8`` image
(:func:`drl_nav.sim.render.render_world`: the map, this episode's boxes and movers, start, goal, the robot, the
latest laser scan and the path driven so far), e.g. for ``gymnasium.wrappers.RecordVideo``; ``render_fps`` is
one frame per control period.  Rendering draws no random numbers: a rendered episode is the same episode.
"""
from __future__ import annotations

import os
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import gymnasium
import numpy as np
from gymnasium import spaces

from ..sim import SimConfig
from .config import EnvConfig
from .nav_env import NavEnv
from .world_mix import WorldMixEnv

ENV_ID = "drl_nav/Nav-v0"
"""The Gymnasium id of :class:`GymNavEnv`."""
MIX_ENV_ID = "drl_nav/NavMix-v0"
"""The Gymnasium id of :class:`GymWorldMixEnv`."""
RENDER_MODES = ("rgb_array",)
"""The render modes of both environments."""
DEFAULT_MIX_RECIPE = "generalist"
"""The shipped recipe (``config/<name>.yaml``) whose ``worlds:`` section ``drl_nav/NavMix-v0`` draws from."""


class _CoreEnv(gymnasium.Env):
    """Gymnasium's interface over a NavEnv-like core (``reset(seed)``, ``step(action)``, the spaces' sizes)."""

    metadata: Dict[str, Any] = {"render_modes": list(RENDER_MODES), "render_fps": 10}

    def __init__(self, core: Union[NavEnv, WorldMixEnv], render_mode: Optional[str]) -> None:
        self._core = core
        self.render_mode = render_mode
        self.metadata = dict(self.metadata, render_fps=1.0 / core.simulator.config.control_period)
        self.observation_space = spaces.Box(0.0, 1.0, shape=(core.observation_size,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(core.action_size,), dtype=np.float32)
        self._scan = None
        self._path: List[Tuple[float, float]] = []

    def reset(self, *, seed: Optional[int] = None,
              options: Optional[Dict[str, Any]] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        observation, info = self._core.reset(seed)
        self._path = []
        self._remember(info)
        return observation, _plain_info(info)

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        observation, reward, terminated, truncated, info = self._core.step(action)
        self._remember(info)
        return observation, float(reward), bool(terminated), bool(truncated), _plain_info(info)

    def render(self) -> Optional[np.ndarray]:
        """The current step as an RGB image (``render_mode="rgb_array"``; None without a render mode)."""
        if self.render_mode is None:
            return None
        if not self._path:
            raise RuntimeError("render() before the first reset(): there is no episode to draw yet")
        from ..sim.render import render_world

        image = render_world(self._core.simulator, scan=self._scan, path=self._path,
                             goal_tolerance=self._core.config.goal_tolerance)
        return np.ascontiguousarray(image[:, :, ::-1])  # OpenCV's BGR -> RGB

    def _remember(self, info: Mapping[str, Any]) -> None:
        """The scan and pose of the step just taken, for render()."""
        if self.render_mode is None:
            return
        self._scan = info.get("scan")
        pose = info["pose"]
        self._path.append((float(pose.x), float(pose.y)))


def _check_render_mode(env_id: str, render_mode: Optional[str]) -> None:
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError("%s renders only %s (got render_mode=%r)" % (env_id, ", ".join(RENDER_MODES), render_mode))


class GymNavEnv(_CoreEnv):
    """One robot in one world (``world``: a shipped world's name or a world YAML path).

    ``config`` / ``sim_config`` and keyword ``overrides`` (``max_steps=50``, ``noise_std=0.05``...)
    are those of :meth:`NavEnv.from_world`.  Seeding follows Gymnasium: ``reset(seed=s)`` reseeds the
    simulator's generator (starts, goals, boxes, laser noise), ``reset()`` continues its stream, and
    an env never seeded draws OS entropy.  ``info`` holds NavEnv's keys (``outcome``, ``pose``,
    ``goal``, ``distance_to_goal``...) with the raw scan as the array ``scan_ranges`` (m), less the
    simulator's life-long counters (``episode``, ``sim_time``): a seeded reset replays the same infos.
    """

    def __init__(self, world: str = "train", config: Optional[EnvConfig] = None,
                 sim_config: Optional[SimConfig] = None, render_mode: Optional[str] = None,
                 **overrides: Any) -> None:
        _check_render_mode(ENV_ID, render_mode)
        self.nav = NavEnv.from_world(world, seed=None, config=config, sim_config=sim_config, **overrides)
        super().__init__(self.nav, render_mode)


class GymWorldMixEnv(_CoreEnv):
    """A robot in a new world every episode (``WorldMixEnv``): the families' generated worlds and any world files.

    ``worlds``: a recipe's ``worlds:`` section as a mapping (see :class:`drl_nav.env.world_mix.WorldMixConfig`),
    a recipe YAML path or a shipped recipe's name whose ``worlds:`` section is used; default: the generalist
    recipe's. ``config`` / ``sim_config`` / ``overrides`` as for :class:`GymNavEnv`. Seeding as Gymnasium's:
    ``reset(seed=s)`` draws the same worlds and episodes again, ``reset()`` continues, never seeded draws OS
    entropy. The spaces are :class:`GymNavEnv`'s, whatever the world; ``info`` adds ``world_family``, ``world``
    and (at reset) ``episode_seed``. Generated worlds come from the training seeds, never the validation suite's.
    """

    def __init__(self, worlds: Union[None, str, Mapping[str, Any]] = None, config: Optional[EnvConfig] = None,
                 sim_config: Optional[SimConfig] = None, render_mode: Optional[str] = None,
                 **overrides: Any) -> None:
        _check_render_mode(MIX_ENV_ID, render_mode)
        self.mix = WorldMixEnv.from_recipe(_worlds_section(worlds), seed=None, config=config, sim_config=sim_config,
                                           **overrides)
        super().__init__(self.mix, render_mode)


def _worlds_section(worlds: Union[None, str, Mapping[str, Any]]) -> Mapping[str, Any]:
    """The ``worlds:`` mapping that ``worlds`` names (see :class:`GymWorldMixEnv`)."""
    if isinstance(worlds, Mapping):
        return worlds
    from ..config import ConfigError, read_yaml_mapping
    from ..package_files import shipped_dir

    name = DEFAULT_MIX_RECIPE if worlds is None else str(worlds)
    path = name if os.path.isfile(name) else os.path.join(shipped_dir("config"), name + ".yaml")
    recipe = read_yaml_mapping(path, kind="config file")
    if not isinstance(recipe.get("worlds"), Mapping):
        raise ConfigError("%s: no worlds: section to draw worlds from" % path)
    return recipe["worlds"]


_LIFELONG_KEYS = ("episode", "sim_time")


def _plain_info(info: Dict[str, Any]) -> Dict[str, Any]:
    """NavEnv's info with the Scan object replaced by its ranges and without the life-long counters."""
    plain = {key: value for key, value in info.items() if key not in _LIFELONG_KEYS}
    scan = plain.pop("scan", None)
    if scan is not None:
        plain["scan_ranges"] = np.array(scan.ranges, dtype=np.float64)
    return plain


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="drl_nav.env.gym_env:GymNavEnv")
if MIX_ENV_ID not in gymnasium.registry:
    gymnasium.register(id=MIX_ENV_ID, entry_point="drl_nav.env.gym_env:GymWorldMixEnv")
