"""Building an :class:`~auv_capture_env.core.params.EnvConfig` from plain data, and back.

* :func:`config_from_dict`: nested mappings (keyword arguments, YAML) merged
  section by section, every value checked by its type hint and range, then
  the layout checked (:func:`~auv_capture_env.core.layout.check_layout`);
  a :class:`~auv_capture_env.core.coerce.ConfigError` names the dotted key
  of anything wrong.
* :func:`config_to_dict`: a config as a plain nested dict, e.g. for YAML.

It stands above :mod:`~auv_capture_env.core.params` (the dataclasses),
:mod:`~auv_capture_env.core.coerce` (the type checks) and
:mod:`~auv_capture_env.core.layout` (the layout checks), none of which
imports it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from auv_capture_env.core.coerce import ConfigError, build_dataclass, config_to_dict
from auv_capture_env.core.layout import check_layout
from auv_capture_env.core.params import EnvConfig

__all__ = ["config_from_dict", "config_to_dict"]


def config_from_dict(data: Mapping[str, Any] | None = None, **overrides: Any) -> EnvConfig:
    """Build a validated :class:`EnvConfig` from plain data.

    Sections are merged key by key: ``overrides`` win over ``data``, and a
    section given as a mapping only replaces the keys it names.

    Args:
        data: Nested mapping, e.g. ``{"auv": {"count": 6}, "max_steps": 300}``.
        **overrides: More top-level keys; sections may be mappings or
            section dataclasses.

    Returns:
        The frozen config.

    Raises:
        ConfigError: An unknown key, a wrong type or an out-of-range value,
            naming the dotted key.

    Example:
        >>> cfg = config_from_dict({"auv": {"count": 6}}, current={"kind": "none"})
        >>> cfg.auv.count, cfg.current.kind
        (6, 'none')
    """
    merged: dict[str, Any] = {}
    for source in (data or {}), overrides:
        if not isinstance(source, Mapping):
            raise ConfigError("", f"config must be a mapping, got {type(source).__name__}")
        for name, value in source.items():
            previous = merged.get(name)
            if dataclasses.is_dataclass(previous) and not isinstance(previous, type) and isinstance(value, Mapping):
                previous = config_to_dict(previous)
            if isinstance(previous, Mapping) and isinstance(value, Mapping):
                merged[name] = {**previous, **value}
            else:
                merged[name] = value
    config = build_dataclass(EnvConfig, merged, "")
    check_layout(config)
    return config
