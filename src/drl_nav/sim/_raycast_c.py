"""ctypes loader of ``libdrl_nav_raycast.so``, the compiled fast paths of :class:`RayCaster`, of the movers and
of :func:`drl_nav.sim.shortest_path.distance_field`.

The library is built from ``raycast.c`` and ``shortest_path.c`` by ``make setup`` (catkin) into the devel
space's ``lib/``.
It is looked for, in order:

1. the path in ``DRL_NAV_RAYCAST_LIB``;
2. ``<prefix>/lib/`` for each prefix of ``CMAKE_PREFIX_PATH`` and each directory of
   ``LD_LIBRARY_PATH`` (a sourced devel or install space sets both);
3. the devel space ``.catkin_ws/devel/lib/`` of this checkout;
4. this module's directory, where ``pip install .`` builds it (setup.py).

Without it (e.g. the core run straight from ``src/``) :func:`cast_function` returns None and the
numpy path is used.  ``DRL_NAV_PURE_PYTHON=1`` forces the numpy path.
"""
from __future__ import annotations

import ctypes
import logging
import os
from pathlib import Path
from typing import Callable, List, Optional

import numpy as np
from numpy.ctypeslib import ndpointer

LIBRARY_NAME = "libdrl_nav_raycast.so"
LIBRARY_ENV = "DRL_NAV_RAYCAST_LIB"
PURE_PYTHON_ENV = "DRL_NAV_PURE_PYTHON"
MOVERS_ABI = 2
"""``drl_nav_movers_abi()`` of a library whose movers functions take the arguments given here."""

# src/drl_nav/sim/_raycast_c.py -> the checkout holding .catkin_ws/
_CHECKOUT = Path(__file__).resolve().parents[3]

_log = logging.getLogger(__name__)
_loaded: List[Optional[Callable]] = []  # memo: [the C function or None], filled on first use
_loaded_shapes: List[Optional[Callable]] = [None]  # drl_nav_cast_shapes of the library _load found, if any
_loaded_movers: List[Optional[Callable]] = [None]  # (movers_step, movers_steer, movers_overlap_disc), if any
_loaded_distance_field: List[Optional[Callable]] = [None]  # drl_nav_distance_field, if any


def candidate_paths() -> List[str]:
    """Where the library may be, in search order (existing or not)."""
    paths = []
    explicit = os.environ.get(LIBRARY_ENV)
    if explicit:
        paths.append(explicit)
    for prefix in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep):
        if prefix:
            paths.append(os.path.join(prefix, "lib", LIBRARY_NAME))
    for directory in os.environ.get("LD_LIBRARY_PATH", "").split(os.pathsep):
        if directory:
            paths.append(os.path.join(directory, LIBRARY_NAME))
    paths.append(str(_CHECKOUT / ".catkin_ws" / "devel" / "lib" / LIBRARY_NAME))
    paths.append(str(Path(__file__).resolve().parent / LIBRARY_NAME))  # pip install: built beside this module
    return paths


def _load() -> Optional[Callable]:
    for path in candidate_paths():
        if not os.path.isfile(path):
            continue
        try:
            library = ctypes.CDLL(path)
        except OSError as error:
            _log.debug("cannot load %s: %s", path, error)
            continue
        function = library.drl_nav_cast
        grid = ndpointer(np.uint8, ndim=2, flags="C_CONTIGUOUS")
        vector = ndpointer(np.float64, ndim=1, flags="C_CONTIGUOUS")
        out = ndpointer(np.float64, ndim=1, flags=("C_CONTIGUOUS", "WRITEABLE"))
        d, i = ctypes.c_double, ctypes.c_int
        # blocked, height, width, ox, oy, cos_heading, sin_heading, beam_cos, beam_sin, n,
        # t_max, resolution, max_range, out
        function.argtypes = [grid, i, i, d, d, d, d, vector, vector, i, d, d, d, out]
        function.restype = ctypes.c_int
        _loaded_shapes[0] = _shapes_function(library)
        _loaded_movers[0] = _movers_function(library)
        _loaded_distance_field[0] = _distance_field_function(library)
        _log.debug("ray casting with %s", path)
        return function
    _log.debug("%s not found; ray casting with numpy", LIBRARY_NAME)
    return None


def _shapes_function(library: ctypes.CDLL) -> Optional[Callable]:
    """``drl_nav_cast_shapes`` of ``library``, or None in a library built before it existed."""
    try:
        function = library.drl_nav_cast_shapes
    except AttributeError:
        _log.debug("%s has no drl_nav_cast_shapes (rebuild it); movers are cast with numpy", LIBRARY_NAME)
        return None
    p, d, i = ctypes.c_void_p, ctypes.c_double, ctypes.c_int
    # x, y, cos_heading, sin_heading, beam_cos, beam_sin, n, shapes, n_shapes, max_range, ranges; the
    # arrays as addresses (float64, C order: RayCaster.cast_shapes checks), which saves ndpointer's checks
    function.argtypes = [d, d, d, d, p, p, i, p, i, d, p]
    function.restype = None
    return function


def _movers_function(library: ctypes.CDLL) -> Optional[tuple]:
    """``drl_nav_movers_step``, ``_steer`` and ``_overlap_disc`` of ``library`` (arrays passed as
    addresses), or None in a library built before them."""
    try:
        step, steer, overlap, abi = (library.drl_nav_movers_step, library.drl_nav_movers_steer,
                                     library.drl_nav_movers_overlap_disc, library.drl_nav_movers_abi)
    except AttributeError:
        abi = None
    if abi is None or abi() != MOVERS_ABI:
        _log.debug("%s has older movers functions (rebuild it); movers move with numpy", LIBRARY_NAME)
        return None
    p, d, i = ctypes.c_void_p, ctypes.c_double, ctypes.c_int
    # shapes, velocity, n, discs, m, region, blocked, clearance_lb, height, width, res, gox, goy, dt,
    # was_blocked, work, robot_x, robot_y, robot_radius, robot_seen
    step.argtypes = [p, p, i, p, i, p, p, p, i, i, d, d, d, d, p, p, d, d, d, i]
    step.restype = ctypes.c_int
    # shapes, velocity, targets, speed, turn_rate, heading, patrol_lo, patrol_hi, walk_lo, walk_hi, noise,
    # params, dt, arrived
    steer.argtypes = [p, p, p, p, p, p, i, i, i, i, p, p, d, p]
    steer.restype = ctypes.c_int
    overlap.argtypes = [p, i, d, d, d]  # shapes, n, x, y, radius
    overlap.restype = ctypes.c_int
    return step, steer, overlap


def _distance_field_function(library: ctypes.CDLL) -> Optional[Callable]:
    """``drl_nav_distance_field`` of ``library`` (arrays passed as addresses), or None in a library built
    before it existed."""
    try:
        function = library.drl_nav_distance_field
    except AttributeError:
        _log.debug("%s has no drl_nav_distance_field (rebuild it); distance fields with numpy", LIBRARY_NAME)
        return None
    p, i = ctypes.c_void_p, ctypes.c_int
    function.argtypes = [p, p, i, i, i, p]  # straight, diagonal, height, width, goal index, dist
    function.restype = ctypes.c_int
    return function


def cast_function() -> Optional[Callable]:
    """``drl_nav_cast`` of the library (see raycast.c), or None: not found, or numpy forced."""
    if os.environ.get(PURE_PYTHON_ENV) == "1":
        return None
    if not _loaded:
        _loaded.append(_load())
    return _loaded[0]


def cast_shapes_function() -> Optional[Callable]:
    """``drl_nav_cast_shapes`` of the library (see raycast.c), or None: not found, too old, or numpy forced."""
    if cast_function() is None:
        return None
    return _loaded_shapes[0]


def movers_functions() -> Optional[tuple]:
    """``(drl_nav_movers_step, drl_nav_movers_steer, drl_nav_movers_overlap_disc)`` of the library (see
    raycast.c), or None: not found, too old, or numpy forced."""
    if cast_function() is None:
        return None
    return _loaded_movers[0]


def distance_field_function() -> Optional[Callable]:
    """``drl_nav_distance_field`` of the library (see shortest_path.c), or None: not found, too old, or numpy
    forced."""
    if cast_function() is None:
        return None
    return _loaded_distance_field[0]
