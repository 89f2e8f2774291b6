"""Typed configuration helpers shared by every component.

Each component owns one ``@dataclass`` config whose field defaults are the
paper's values, written once.  ``build_config`` turns a plain mapping (a YAML
section or ROS ``~params``) into that dataclass and rejects unknown keys with a
suggestion of the nearest valid one, the way ir-sim does.
"""
from __future__ import annotations

import dataclasses
import difflib
from typing import Any, Dict, Mapping, Type, TypeVar

T = TypeVar("T")


class ConfigError(ValueError):
    """A configuration key or value is invalid; the message names the source and the key."""


def _field_names(cls: type) -> list:
    return [f.name for f in dataclasses.fields(cls)]


def suggest_key(key: str, valid: list) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest valid key, or an empty string."""
    close = difflib.get_close_matches(key, valid, n=1, cutoff=0.5)
    return " (did you mean '%s'?)" % close[0] if close else ""


def build_config(cls: Type[T], values: Mapping[str, Any] = None, source: str = "config") -> T:
    """Build ``cls`` from ``values``; unknown keys raise :class:`ConfigError`.

    Nested dataclass fields accept nested mappings.  Tuples given as YAML lists
    are converted back to tuples so configs stay hashable and comparable.
    """
    values = dict(values or {})
    valid = _field_names(cls)
    for key in values:
        if key not in valid:
            raise ConfigError(
                "%s: unknown key '%s'%s; valid keys: %s"
                % (source, key, suggest_key(key, valid), ", ".join(valid))
            )
    kwargs: Dict[str, Any] = {}
    hints = {f.name: f for f in dataclasses.fields(cls)}
    for key, value in values.items():
        default = getattr(cls, key, None) if not _has_factory(hints[key]) else hints[key].default_factory()
        if dataclasses.is_dataclass(default) and isinstance(value, Mapping):
            value = build_config(type(default), value, source="%s.%s" % (source, key))
        elif isinstance(value, list) and not isinstance(default, list):
            value = tuple(tuple(v) if isinstance(v, list) else v for v in value)
        elif isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        kwargs[key] = value
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ConfigError("%s: %s" % (source, exc)) from exc


def _has_factory(field: dataclasses.Field) -> bool:
    return field.default_factory is not dataclasses.MISSING  # type: ignore[misc]


def config_to_dict(config: Any) -> Dict[str, Any]:
    """Plain-dict view of a config (tuples become lists), for YAML dumps and run directories."""
    def convert(value: Any) -> Any:
        if dataclasses.is_dataclass(value):
            return {f.name: convert(getattr(value, f.name)) for f in dataclasses.fields(value)}
        if isinstance(value, (tuple, list)):
            return [convert(v) for v in value]
        return value

    return convert(config)


def replace_config(config: T, **overrides: Any) -> T:
    """Copy of ``config`` with ``overrides`` applied, validated like :func:`build_config`."""
    merged = config_to_dict(config)
    merged.update(overrides)
    return build_config(type(config), merged, source=type(config).__name__)
