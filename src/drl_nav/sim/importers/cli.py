"""``python -m drl_nav worlds import SOURCE --out DIR``: the CLI side of :func:`import_world`."""
from __future__ import annotations

import argparse
import sys
from typing import Any, Dict

from . import ImportConfig, import_world
from .sdf import WorldImportError
from .world_writer import ScenarioSpec


def import_from_cli(args: argparse.Namespace) -> int:
    """Run the import; a bad input prints one error line naming the file and returns 2.

    Flags left out (None) keep :class:`ImportConfig`'s and :class:`ScenarioSpec`'s defaults.
    """
    spec = ScenarioSpec(start=None if args.start is None else tuple(args.start),
                        goal=None if args.goal is None else tuple(args.goal), max_steps=args.max_steps)
    given: Dict[str, Any] = {key: getattr(args, key) for key in ("resolution", "margin")
                             if getattr(args, key) is not None}
    config = ImportConfig(model_paths=tuple(args.model_path), include_non_static=args.include_non_static,
                          scenario=spec, **given)
    try:
        result = import_world(args.source, args.out, config, name=args.name)
    except (WorldImportError, OSError, ValueError) as exc:
        print("worlds import: error: %s" % exc, file=sys.stderr)
        return 2
    for warning in result.warnings:
        print("worlds import: warning: %s" % warning, file=sys.stderr)
    print(result.summary)
    print("wrote %s and %s" % (result.yaml_path, result.image_path))
    return 0
