"""Named evaluation suites: ``python -m drl_nav evaluate --model M --suite NAME``.

A suite is a fixed set of worlds with its own protocol and score (``barn``: the BARN benchmark, see
:mod:`drl_nav.eval.suites.barn`).  Each one is a function of :class:`SuiteOptions` that writes its outputs
into ``options.out`` and returns its summary (a JSON-able dict).  To add one::

    from drl_nav.eval.suites.registry import SuiteOptions, register_suite

    def run_my_suite(options: SuiteOptions) -> dict:
        ...

    register_suite("my_suite", run_my_suite, "one line for --help")

A module that registers suites is imported by :func:`get_suite` through :data:`SUITE_MODULES`, so the
CLI needs no edit when a suite is added; the suite's module (and torch) is imported only when it runs.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Tuple

from ...config import ConfigError, suggest_key
from ...env.global_path import GlobalPathConfig
from ...env.recovery import RecoveryConfig


@dataclass(frozen=True)
class SuiteOptions:
    """What ``evaluate --suite`` passes to a suite (the CLI's flags; each suite reads those it needs)."""

    models: Tuple[str, ...]
    """Model directories, checkpoints, or 'dwa' (as ``evaluate --model``)."""
    out: str
    """Output directory."""
    runs: Optional[int] = None
    """Runs per world; ``None``: the suite's default."""
    seed: int = 20_000
    """Reset seed of run 0 (run i uses seed + i): the sensor-noise stream."""
    noise_std: Optional[float] = None
    """Laser range noise of every run, m; ``None``: the suite's protocol."""
    footprint_radius: Optional[float] = None
    """Robot footprint radius, m; ``None``: the robot's own (``RobotConfig.radius``)."""
    data: Optional[str] = None
    """The suite's worlds (BARN: a folder or the tarball); ``None``: the data shipped with drl_nav."""
    baseline: bool = True
    """Add the DWA baseline when it is not among ``models``."""
    jobs: int = 0
    """Worker processes (0: one per CPU core)."""
    max_steps: Optional[int] = None
    """Override the suite's step limit (for quick runs)."""
    progress: bool = True
    """Progress lines on stderr."""
    global_path: Optional[GlobalPathConfig] = None
    """Steer every agent along a global route on each world's map (:mod:`drl_nav.env.global_path`); None: to the
    goal, as the paper's protocol does."""
    recovery: Optional[RecoveryConfig] = None
    """Turn a stuck learned agent towards the goal (:mod:`drl_nav.env.recovery`); None: never."""
    extra: Dict[str, Any] = field(default_factory=dict)
    """Suite-specific settings a caller passes through (keys the suite documents)."""


SuiteRunner = Callable[[SuiteOptions], Dict[str, Any]]


@dataclass(frozen=True)
class Suite:
    """A registered suite: its name, the function that runs it and a line for ``--help``."""

    name: str
    run: SuiteRunner
    description: str = ""


_SUITES: Dict[str, Suite] = {}

SUITE_MODULES: List[str] = ["drl_nav.eval.suites.barn", "drl_nav.eval.suites.generalization"]
"""Modules that register suites when imported (append yours here)."""


def register_suite(name: str, run: SuiteRunner, description: str = "") -> Suite:
    """Register ``run`` as suite ``name`` (a second registration of one name replaces the first)."""
    suite = Suite(name=name, run=run, description=description)
    _SUITES[name] = suite
    return suite


def _import_suite_modules() -> None:
    for module in SUITE_MODULES:
        importlib.import_module(module)


def suite_names() -> List[str]:
    """Names of every registered suite, sorted."""
    _import_suite_modules()
    return sorted(_SUITES)


def get_suite(name: str) -> Suite:
    """The suite called ``name``; an unknown name raises ValueError listing the valid ones."""
    _import_suite_modules()
    if name not in _SUITES:
        names = sorted(_SUITES)
        raise ValueError("unknown suite '%s'%s; suites: %s" % (name, suggest_key(name, names), ", ".join(names)))
    return _SUITES[name]


def run_suite(name: str, options: SuiteOptions) -> Dict[str, Any]:
    """Run suite ``name`` with ``options``; returns its summary."""
    return get_suite(name).run(options)


def global_path_from_cli(args: Any) -> Optional[GlobalPathConfig]:
    """``evaluate --global-path [map|scan] [--lookahead M]`` as a config; None without ``--global-path``."""
    lookahead = getattr(args, "lookahead", None)
    if not getattr(args, "global_path", False):
        if lookahead is not None:
            raise ConfigError("--lookahead sets the waypoint of --global-path; give --global-path too")
        return None
    values = {"use_map": args.global_path != "scan"}
    if lookahead is not None:
        values["lookahead"] = float(lookahead)
    return GlobalPathConfig(**values)


def recovery_from_cli(args: Any) -> Optional[RecoveryConfig]:
    """``evaluate --recovery`` as a config (its defaults); None without it."""
    return RecoveryConfig() if getattr(args, "recovery", False) else None


def suite_from_cli(args: Any) -> int:
    """``evaluate --suite NAME``: the evaluate flags as :class:`SuiteOptions`; an unknown suite or bad
    data prints one error line and returns 2."""
    import sys

    from ...sim.occupancy import WorldFileError

    models = tuple(m for group in args.model for m in group.split(",") if m)
    options = SuiteOptions(models=models, out=args.out, runs=args.runs, seed=args.seed, noise_std=args.noise_std,
                           footprint_radius=args.footprint_radius, data=args.barn, baseline=not args.no_baseline,
                           jobs=args.jobs, progress=not args.no_progress,
                           global_path=global_path_from_cli(args), recovery=recovery_from_cli(args),
                           extra={"worlds": getattr(args, "barn_worlds", None)})
    try:
        suite = get_suite(args.suite)
        suite.run(options)
    except (ValueError, WorldFileError, FileNotFoundError) as exc:
        print("evaluate --suite %s: error: %s" % (args.suite, exc), file=sys.stderr)
        return 2
    print("Suite %s: tables and runs in %s" % (args.suite, args.out))
    return 0
