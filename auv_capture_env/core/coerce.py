"""Plain data to config values and back: type checks by hint, dataclass building, error messages.

The machinery under the config dataclasses of
:mod:`auv_capture_env.core.params` (which call :func:`check_types` and
:func:`require` from their ``__post_init__``) and under
:func:`auv_capture_env.core.config.config_from_dict`:

* :class:`ConfigError`: a value is unknown, of the wrong type or out of
  range, with the dotted key;
* :func:`coerce_value`: check a value against a type hint (unions,
  literals, tuples, bool/int/float/str, nested dataclasses), turning lists
  into tuples and ints into floats;
* :func:`build_dataclass`: a config dataclass from a mapping, refusing
  unknown keys;
* :func:`config_to_dict`: the way back, a plain nested dict (lists for tuples).

It imports nothing else of the package and knows no particular config class.
"""

from __future__ import annotations

import dataclasses
import math
import reprlib
import types
import typing
from collections.abc import Mapping
from typing import Any, Literal, Union, get_args, get_origin

__all__ = [
    "FLOAT32_MAX",
    "MAX_LIST_ENTRIES",
    "Bound",
    "ConfigError",
    "build_dataclass",
    "check_types",
    "coerce_value",
    "config_to_dict",
    "require",
    "require_range",
    "require_within",
]


class ConfigError(ValueError):
    """A configuration value is unknown, of the wrong type or out of range.

    Attributes:
        key: Dotted path of the offending key, e.g. ``"auv.max_speed"``.
        reason: What is wrong with it.
    """

    def __init__(self, key: str, reason: str) -> None:
        self.key = key
        self.reason = reason
        super().__init__(f"{key}: {reason}" if key else reason)


FLOAT32_MAX = 3.4028234663852886e38
"""Largest finite float32: config numbers beyond it are refused (observations are float32)."""
MAX_LIST_ENTRIES = 4096
"""Longest list a config value may be, checked before its entries are (the sections bound each list further)."""


def check_types(section: Any) -> None:
    """Check every field of a config dataclass against its type hint, however the dataclass was built.

    :func:`~auv_capture_env.core.config.config_from_dict` coerces plain data before building; a dataclass
    built directly (``AUVParams(count=4.5)``) gets the same checks here, and
    the same normalization (lists become tuples, ints become floats).

    Raises:
        ConfigError: A field of the wrong type, named as the file loader names it.
    """
    hints = _field_hints(type(section))
    for f in dataclasses.fields(section):
        if f.init:
            value = getattr(section, f.name)
            coerced = coerce_value(value, hints[f.name], f.name)
            if coerced is not value:
                object.__setattr__(section, f.name, coerced)  # frozen: normalize in place, once, at construction


_HINTS: dict[type, dict[str, Any]] = {}


def _field_hints(cls: type) -> dict[str, Any]:
    """The resolved type hints of a config dataclass (resolved once per class)."""
    if cls not in _HINTS:
        _HINTS[cls] = typing.get_type_hints(cls)
    return _HINTS[cls]


def require(condition: bool, key: str, reason: str) -> None:
    """Raise :class:`ConfigError` ``(key, reason)`` unless ``condition`` holds."""
    if not condition:
        raise ConfigError(key, reason)


@dataclasses.dataclass(frozen=True)
class Bound:
    """A closed range ``[low, high]`` that a finite config number must lie in, with its unit.

    Attributes:
        low: Smallest value accepted.
        high: Largest value accepted.
        unit: What the number measures, for messages and the config reference (e.g. ``"units/step"``).
    """

    low: float
    high: float
    unit: str

    @property
    def rule(self) -> str:
        """The range as the config reference and error messages state it, e.g. ``must be in [0.001, 1e+06] units``."""
        return f"must be in [{self.low:g}, {self.high:g}] {self.unit}"

    def contains(self, value: float) -> bool:
        """Whether ``value`` is finite and inside the range."""
        return math.isfinite(value) and self.low <= value <= self.high


def require_within(value: float, key: str, bound: Bound) -> None:
    """Raise :class:`ConfigError` ``(key, ...)`` unless ``value`` is finite and inside ``bound``."""
    if not bound.contains(value):
        raise ConfigError(key, f"{bound.rule}, got {value:g}")


def require_range(pair: tuple[float, float], key: str, bound: Bound) -> None:
    """Raise :class:`ConfigError` unless both ends of ``(low, high)`` are inside ``bound`` and ``low <= high``."""
    require_within(pair[0], f"{key}[0]", bound)
    require_within(pair[1], f"{key}[1]", bound)
    require(pair[0] <= pair[1], key, f"needs low <= high, got {list(pair)}")


def _type_name(hint: Any) -> str:
    return getattr(hint, "__name__", None) or str(hint).replace("typing.", "")


_SHOWN = reprlib.Repr()
_SHOWN.maxlevel, _SHOWN.maxlist, _SHOWN.maxtuple, _SHOWN.maxdict = 2, 4, 4, 4
_SHOWN.maxstring, _SHOWN.maxother, _SHOWN.maxlong = 60, 60, 40


def _shown(value: Any) -> str:
    """A bounded ``repr`` for error messages: a deeply nested or huge value costs a few dozen characters."""
    return _SHOWN.repr(value)


def coerce_value(value: Any, hint: Any, key: str) -> Any:
    """Check ``value`` against the type ``hint`` and convert lists to tuples."""
    origin = get_origin(hint)
    if origin in (Union, types.UnionType):
        options = get_args(hint)
        if value is None:
            require(type(None) in options, key, "must not be null")
            return None
        errors: list[ConfigError] = []
        for option in options:
            if option is type(None):
                continue
            try:
                return coerce_value(value, option, key)
            except ConfigError as exc:
                errors.append(exc)
        if len(errors) == 1:  # one real type (an optional field): keep its precise key, e.g. "starts[0]"
            raise errors[0]
        raise ConfigError(key, " or ".join(e.reason for e in errors))
    if origin is Literal:
        choices = get_args(hint)
        require(value in choices, key, f"must be one of {list(choices)}, got {_shown(value)}")
        return value
    if origin is tuple:
        require(isinstance(value, (list, tuple)), key, f"must be a list, got {type(value).__name__} {_shown(value)}")
        args = get_args(hint)
        if len(args) == 2 and args[1] is Ellipsis:
            require(len(value) <= MAX_LIST_ENTRIES, key, f"at most {MAX_LIST_ENTRIES} entries, got {len(value)}")
            return tuple(coerce_value(v, args[0], f"{key}[{i}]") for i, v in enumerate(value))
        require(len(value) == len(args), key, f"must have {len(args)} entries, got {len(value)}")
        return tuple(coerce_value(v, a, f"{key}[{i}]") for i, (v, a) in enumerate(zip(value, args, strict=True)))
    if hint is bool:
        require(isinstance(value, bool), key, f"must be true or false, got {_shown(value)}")
        return value
    if hint is int:
        require(isinstance(value, int) and not isinstance(value, bool), key, f"must be an integer, got {_shown(value)}")
        return int(value)
    if hint is float:
        require(
            isinstance(value, (int, float)) and not isinstance(value, bool),
            key,
            f"must be a number, got {_shown(value)}",
        )
        try:
            number = float(value)
        except OverflowError:  # an int beyond float64
            raise ConfigError(key, f"must be at most {FLOAT32_MAX:.4g} in magnitude, got {_shown(value)}") from None
        # Observations are float32: a value whose float32 image is infinite would make their bounds infinite.
        require(
            not math.isfinite(number) or abs(number) <= FLOAT32_MAX,
            key,
            f"must be at most {FLOAT32_MAX:.4g} in magnitude (float32), got {number:g}",
        )
        return number
    if hint is str:
        require(isinstance(value, str), key, f"must be a string, got {_shown(value)}")
        return value
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        if isinstance(value, hint):
            return value
        require(isinstance(value, Mapping), key, f"must be a mapping of {_type_name(hint)} fields")
        return build_dataclass(hint, value, key)
    raise ConfigError(key, f"unsupported type {_type_name(hint)}")  # pragma: no cover - a bug in a hint


def build_dataclass(cls: type, data: Mapping[str, Any], prefix: str) -> Any:
    """Build the config dataclass ``cls`` from ``data``, each value checked by :func:`coerce_value`.

    Args:
        cls: A config dataclass.
        data: Its fields by name; keys it does not know are refused.
        prefix: Dotted key of the section (``""`` at the top level), put in
            front of the keys in error messages.

    Raises:
        ConfigError: An unknown key or a wrong value, with the dotted key.
    """
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls) if f.init]
    for name in data:
        if name not in names:
            raise ConfigError(f"{prefix}.{name}" if prefix else str(name), f"unknown key; valid keys: {names}")
    kwargs = {}
    for name, value in data.items():
        key = f"{prefix}.{name}" if prefix else name
        kwargs[name] = coerce_value(value, hints[name], key)
    try:
        return cls(**kwargs)
    except ConfigError as exc:
        if prefix and not exc.key.startswith(prefix) and not exc.key.startswith(("auv.", "static_", "moving_")):
            raise ConfigError(f"{prefix}.{exc.key}", exc.reason) from None
        raise


def config_to_dict(config: Any) -> dict[str, Any]:
    """Plain nested dict (lists for tuples) of a config, e.g. for YAML or logs."""

    def plain(value: Any) -> Any:
        if isinstance(value, (tuple, list)):
            return [plain(v) for v in value]
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            return config_to_dict(value)  # e.g. hand-placed moving obstacles inside a tuple
        return value

    out: dict[str, Any] = {}
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        out[f.name] = config_to_dict(value) if dataclasses.is_dataclass(value) else plain(value)
    return out
