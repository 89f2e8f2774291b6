"""``python -m drl_nav worlds generate``: write generated worlds as map_server worlds."""
from __future__ import annotations

from typing import List, Optional, Sequence

from ...config import read_yaml_mapping
from .registry import family_config, generate_world


def recipe_family_values(config_path: Optional[str], family: str) -> dict:
    """The ``worlds.families.<family>`` ranges of a recipe YAML (its ``weight`` left out), or ``{}``."""
    if not config_path:
        return {}
    section = (read_yaml_mapping(config_path, kind="config file").get("worlds") or {}).get("families") or {}
    values = dict(section.get(family) or {})
    values.pop("weight", None)
    return values


def generate_from_cli(family: str, seed: int, out: str, size: Optional[Sequence[float]] = None, count: int = 1,
                      config_path: Optional[str] = None) -> List[str]:
    """Write worlds ``seed`` .. ``seed + count - 1`` of ``family`` into ``out``; returns their YAML paths."""
    if count < 1:
        raise ValueError("count must be >= 1")
    config = family_config(family, recipe_family_values(config_path, family))
    fixed = (float(size[0]), float(size[1])) if size else None
    return [generate_world(family, s, size=fixed, config=config).write(out) for s in range(seed, seed + count)]
