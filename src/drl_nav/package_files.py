"""Where the files drl_nav ships beside its Python code are: worlds/, models/, msg/, config/ and data/.

One resolver for the three layouts the package runs from:

* a pip install: setup.py copies them into the package, as ``drl_nav/share/<name>/``;
* the source checkout, also behind the catkin devel space: ``<checkout>/<name>/``, beside ``src/``;
* a catkin install space: ``<prefix>/share/drl_nav/<name>/``.
"""
from __future__ import annotations

import os
from typing import List

SHIPPED_DIRS = ("worlds", "models", "msg", "config", "data")
"""The top-level directories of the checkout that a pip install carries as package data."""
PACKAGE_DATA_DIR = "share"
"""Subdirectory of the installed ``drl_nav`` package that holds them."""

_PACKAGE = os.path.dirname(os.path.abspath(__file__))


def candidate_dirs(name: str) -> List[str]:
    """Where the shipped directory ``name`` may be, in search order (existing or not)."""
    return [
        os.path.join(_PACKAGE, PACKAGE_DATA_DIR, name),  # pip install
        os.path.normpath(os.path.join(_PACKAGE, "..", "..", name)),  # source checkout / catkin devel space
        # <prefix>/lib/python3/dist-packages/drl_nav -> <prefix>/share/drl_nav
        os.path.normpath(os.path.join(_PACKAGE, "..", "..", "..", "..", "share", "drl_nav", name)),
    ]


def shipped_dir(name: str) -> str:
    """The first existing directory of :func:`candidate_dirs`, else the source checkout's (for messages)."""
    if name not in SHIPPED_DIRS:
        raise ValueError("%r is not one of the shipped directories %s" % (name, ", ".join(SHIPPED_DIRS)))
    candidates = candidate_dirs(name)
    for folder in candidates:
        if os.path.isdir(folder):
            return folder
    return candidates[1]
