"""Typed configuration helpers shared by every component.

Each component owns one ``@dataclass`` config whose field defaults are the
paper's values, written once.  ``build_config`` turns a plain mapping (a YAML
section or ROS ``~params``) into that dataclass and rejects unknown keys with a
suggestion of the nearest valid one, the way ir-sim does, and values that do
not match the field's type annotation (an integer, a finite number, true or
false, a string, a list of so many numbers, a section), naming the key.
"""
from __future__ import annotations

import collections.abc
import dataclasses
import difflib
import math
import numbers
import os
import typing
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple, Type, TypeVar

T = TypeVar("T")


class UserError(Exception):
    """Base of the errors caused by what a user gave (a file, a key, a value, a flag), not by a bug.

    The command line prints their message in one line, without a traceback (see :mod:`drl_nav.cli`).
    """


class ConfigError(UserError, ValueError):
    """A configuration key or value is invalid; the message names the source and the key."""


def _field_names(cls: type) -> list:
    return [f.name for f in dataclasses.fields(cls)]


def suggest_key(key: str, valid: list) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest valid key, or an empty string."""
    close = difflib.get_close_matches(str(key), valid, n=1, cutoff=0.5)
    return " (did you mean '%s'?)" % close[0] if close else ""


def read_yaml_mapping(path: str, kind: str = "config file") -> Dict[str, Any]:
    """Parse a YAML file whose top level is a mapping; :class:`ConfigError` names ``kind`` and the file
    when it is missing ("config file not found: PATH"), not YAML, or not a mapping."""
    import yaml

    if not os.path.isfile(path):
        raise ConfigError("%s not found: %s" % (kind, path))
    try:
        with open(path) as handle:
            data = yaml.safe_load(handle)
    except yaml.YAMLError as exc:
        raise ConfigError("%s: not valid YAML: %s" % (path, exc)) from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError("%s: cannot read the %s: %s" % (path, kind, exc)) from exc
    if not isinstance(data, dict):
        raise ConfigError("%s: expected a mapping of keys at the top level, got %s" % (path, _describe(data)))
    return data


def build_config(cls: Type[T], values: Mapping[str, Any] = None, source: str = "config", key_prefix: str = "") -> T:
    """Build ``cls`` from ``values``; an unknown key or a value of the wrong type raises :class:`ConfigError`.

    Every value is checked against its field's annotation: ``int`` takes integers only (not 2.5, not
    true), ``float`` any finite number, ``bool`` true or false, ``str`` a string, ``Tuple[float, float]``
    a list of exactly two numbers (``Tuple[int, ...]`` of any length), ``Optional[X]`` also null, and a
    nested config a mapping of its own keys.  YAML lists become tuples, so configs stay hashable and
    comparable, and integers given for float fields become floats.  Messages name the key as
    ``key_prefix`` + its name (nested sections add theirs: ``scenario.boxes.count``).
    """
    if values is None:
        values = {}
    if not isinstance(values, Mapping):
        where = "%s: key '%s'" % (source, key_prefix[:-1]) if key_prefix else source
        raise ConfigError("%s: expected a mapping of keys, got %s" % (where, _describe(values)))
    values = dict(values)
    valid = _field_names(cls)
    for key in values:
        if key not in valid:
            raise ConfigError(
                "%s: unknown key '%s%s'%s; valid keys: %s"
                % (source, key_prefix, key, suggest_key(key, valid), ", ".join(valid))
            )
    hints = _type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    kwargs: Dict[str, Any] = {}
    for key, value in values.items():
        if hints is not None and key in hints:
            value = _check_value(value, hints[key], source, key_prefix + key)
        else:
            value = _convert_untyped(value, fields[key], source, key_prefix + key)
        kwargs[key] = value
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        section = " (section '%s')" % key_prefix[:-1] if key_prefix else ""
        raise ConfigError("%s%s: %s" % (source, section, exc)) from exc


def _type_hints(cls: type) -> Optional[Dict[str, Any]]:
    """The resolved field annotations of ``cls``, or None where they cannot be resolved (no check then)."""
    try:
        return typing.get_type_hints(cls)
    except Exception:  # an annotation naming something only imported for type checkers
        return None


class _Mismatch(Exception):
    """A value does not match an annotation; ``expected`` says what would have."""

    def __init__(self, expected: str) -> None:
        super().__init__(expected)
        self.expected = expected


def _check_value(value: Any, annotation: Any, source: str, key: str) -> Any:
    try:
        return _conform(value, annotation, source, key)
    except _Mismatch as exc:
        raise ConfigError("%s: key '%s': expected %s, got %s" % (source, key, exc.expected, _describe(value))) from None


def _conform(value: Any, annotation: Any, source: str, key: str) -> Any:
    """``value`` converted to ``annotation`` (lists to tuples, ints to floats), or :class:`_Mismatch`."""
    if annotation is Any:
        return value
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Union:
        options = [a for a in args if a is not type(None)]
        if value is None and len(options) < len(args):
            return None
        for option in options:
            try:
                return _conform(value, option, source, key)
            except _Mismatch:
                continue
        expected = " or ".join(_expected(o) for o in options)
        raise _Mismatch(expected + (" or null" if len(options) < len(args) else ""))
    if origin in (tuple, list):
        if not isinstance(value, (list, tuple)):
            raise _Mismatch(_expected(annotation))
        if origin is tuple and not (len(args) == 2 and args[1] is Ellipsis):
            if args and len(value) != len(args):
                raise _Mismatch(_expected(annotation))
            item_types = list(args) or [Any] * len(value)
        else:
            item_types = [args[0] if args else Any] * len(value)
        try:
            items = [_conform(v, t, source, key) for v, t in zip(value, item_types)]
        except _Mismatch:
            raise _Mismatch(_expected(annotation)) from None
        return tuple(items) if origin is tuple else items
    if origin in (dict, collections.abc.Mapping) or annotation is dict:
        if not isinstance(value, Mapping):
            raise _Mismatch("a mapping of keys")
        return dict(value)
    if annotation is bool:
        if isinstance(value, bool):
            return value
        raise _Mismatch("true or false")
    if annotation is int:
        if isinstance(value, numbers.Integral) and not isinstance(value, bool):
            return int(value)
        raise _Mismatch("an integer")
    if annotation is float:
        if isinstance(value, numbers.Real) and not isinstance(value, bool):
            if not math.isfinite(float(value)):
                raise _Mismatch("a finite number")
            return float(value)
        raise _Mismatch("a number")
    if annotation is str:
        if isinstance(value, str):
            return value
        raise _Mismatch("a string")
    if isinstance(annotation, type) and dataclasses.is_dataclass(annotation):
        if isinstance(value, annotation):
            return value
        if isinstance(value, Mapping):
            return build_config(annotation, value, source=source, key_prefix=key + ".")
        raise _Mismatch("a section (a mapping of %s keys)" % annotation.__name__)
    if isinstance(annotation, type) and not isinstance(value, annotation):
        raise _Mismatch(_expected(annotation))
    return value


def _expected(annotation: Any) -> str:
    """What a value of ``annotation`` looks like, in words ("a list of 2 numbers")."""
    names = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}
    if annotation in names:
        return names[annotation]
    origin = typing.get_origin(annotation)
    args: Tuple[Any, ...] = typing.get_args(annotation)
    if origin in (tuple, list):
        if origin is tuple and args and not (len(args) == 2 and args[1] is Ellipsis):
            kinds = set(args)
            item = _plural(args[0]) if len(kinds) == 1 else "values"
            return "a list of %d %s" % (len(args), item)
        return "a list of %s" % (_plural(args[0]) if args else "values")
    if isinstance(annotation, type) and dataclasses.is_dataclass(annotation):
        return "a section (a mapping of %s keys)" % annotation.__name__
    return getattr(annotation, "__name__", str(annotation))


def _plural(annotation: Any) -> str:
    return {bool: "booleans", int: "integers", float: "numbers", str: "strings"}.get(annotation, "values")


def _describe(value: Any) -> str:
    """A short, readable rendering of a value for error messages (its YAML-ish spelling and type)."""
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    if isinstance(value, bool):
        return "%s (true or false)" % ("true" if value else "false")
    if value is None:
        return "null"
    kind = {str: "a string", int: "an integer", float: "a number", list: "a list", tuple: "a list",
            dict: "a mapping"}.get(type(value), type(value).__name__)
    return "%s (%s)" % (text, kind)


def _convert_untyped(value: Any, field: dataclasses.Field, source: str, key: str) -> Any:
    """The conversions of a field whose annotation cannot be resolved: from the type of its default."""
    default = field.default_factory() if _has_factory(field) else field.default
    if dataclasses.is_dataclass(default) and isinstance(value, Mapping):
        return build_config(type(default), value, source=source, key_prefix=key + ".")
    if isinstance(value, list) and not isinstance(default, list):
        return tuple(tuple(v) if isinstance(v, list) else v for v in value)
    if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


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


def require_ints(config: Any, minimums: Sequence[Tuple[str, int]]) -> None:
    """Raise ``ValueError`` unless each named field of ``config`` is an integer (not a bool) >= its minimum."""
    for name, minimum in minimums:
        value = getattr(config, name)
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            raise ValueError("%s must be an integer >= %d, got %r" % (name, minimum, value))


def replace_config(config: T, **overrides: Any) -> T:
    """Copy of ``config`` with ``overrides`` applied, validated like :func:`build_config`."""
    merged = config_to_dict(config)
    merged.update(overrides)
    return build_config(type(config), merged, source=type(config).__name__)
