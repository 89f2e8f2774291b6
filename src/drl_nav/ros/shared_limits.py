"""Limits that every node of one robot must agree on, read from one parameter of the parent namespace.

The world node clips commands to v_max / omega_max and advances one control period per lockstep
command; gazebo_env normalises the state's velocities by them and publishes one state per control
period; agent_node maps actions to velocities with them.  ``robot_limits`` (a relative name, so each
namespaced run has its own: ``/robot_limits``, ``/run_a/robot_limits``) holds them once, for all
three::

    robot_limits: {v_max: 0.5, omega_max: 1.0, control_period: 0.1}

A key left out keeps the configs' default (``drl_nav.sim.RobotConfig``, ``SimConfig.control_period``),
which every node shares by construction.  A node's own setting (``~env/v_max``, ``~sim/robot/v_max``,
``~control_period``...) that disagrees with ``robot_limits`` is an error naming both.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Dict, Optional

import rospy

from ..config import ConfigError, build_config

SHARED_PARAM = "robot_limits"
"""Name of the shared parameter, relative to the node's namespace."""


@dataclass
class RobotLimits:
    """The ``robot_limits`` parameter; None: not set (each node keeps its config's default)."""

    v_max: Optional[float] = None
    """Largest forward speed, m/s (the speed of action a0 = +1)."""
    omega_max: Optional[float] = None
    """Largest turn rate, rad/s (the turn rate of action a1 = +-1)."""
    control_period: Optional[float] = None
    """Time between two control steps, s (sim time)."""

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if value is not None and not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError("%s must be a finite number > 0, got %r" % (f.name, value))


def read_robot_limits() -> RobotLimits:
    """The shared limits of this node's namespace (all None when the parameter is not set)."""
    name = rospy.resolve_name(SHARED_PARAM)
    values = rospy.get_param(name, {}) if rospy.has_param(name) else {}
    if not isinstance(values, dict):
        raise ConfigError("%s must be a mapping {v_max, omega_max, control_period}, got %r" % (name, values))
    return build_config(RobotLimits, values, source=name)


def apply_limits(limits: RobotLimits, own: Dict[str, Any], keys: Dict[str, str], node: str,
                 prefix: str = "") -> Dict[str, Any]:
    """``own`` (a node's overrides, a nested dict) with the shared limits written in.

    ``keys`` maps a limit (``v_max``) to its place in ``own`` (``robot/v_max``); ``prefix`` is where ``own``
    sits among the node's parameters (``sim/``), for messages.  A value the node sets itself that differs
    from the shared one raises :class:`ConfigError` naming both; an equal one is fine.
    """
    merged = _copy(own)
    shared_name = rospy.resolve_name(SHARED_PARAM)
    for limit, path in keys.items():
        shared = getattr(limits, limit)
        if shared is None:
            continue
        parts = path.split("/")
        section = merged
        for part in parts[:-1]:
            section = section.setdefault(part, {})
            if not isinstance(section, dict):
                raise ConfigError("%s: ~%s%s must be a mapping" % (node, prefix, "/".join(parts[:-1])))
        mine = section.get(parts[-1])
        if mine is not None and not math.isclose(float(mine), float(shared), rel_tol=1e-9, abs_tol=1e-12):
            raise ConfigError("%s: ~%s%s is %r but %s/%s is %r; the nodes of one robot share one value: set it "
                              "only in %s" % (node, prefix, path, mine, shared_name, limit, shared, shared_name))
        section[parts[-1]] = float(shared)
    return merged


def _copy(values: Dict[str, Any]) -> Dict[str, Any]:
    return {k: _copy(v) if isinstance(v, dict) else v for k, v in values.items()}
