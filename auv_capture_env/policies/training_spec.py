"""Whether an env's config is the one a trained policy was trained on, and a warning naming what differs.

A weight file's metadata (``metadata_json``, see
:mod:`auv_capture_env.policies.pretrained`) records the training scenario
(``scenario``) and its ``--set`` overrides (``scenario_overrides``,
``KEY=VALUE`` strings). A policy whose observation spec fits another config
still runs there, but on obstacles, currents or speeds it never saw; this
module rebuilds the training config from the metadata and names the dotted
keys whose values differ, for a :class:`TrainingSpecWarning` (a warning, not
an error: evaluating a policy off its training distribution is a legitimate
experiment).
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

from auv_capture_env.core.coerce import config_to_dict
from auv_capture_env.core.params import ConfigError, EnvConfig

__all__ = ["TrainingSpecWarning", "config_differences", "training_config", "warn_if_unlike_training"]

SHOWN = 6
"""Differences named in a warning; the rest are counted."""


class TrainingSpecWarning(UserWarning):
    """A trained policy runs on a config unlike the one it was trained on."""


def _flat(data: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"auv.count": 4, ...}`` from a nested config dict."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, Mapping):
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def _short(value: Any, width: int = 40) -> str:
    """``repr(value)``, cut to ``width`` characters."""
    text = repr(value)
    return text if len(text) <= width else text[: width - 3] + "..."


def config_differences(trained: EnvConfig, config: EnvConfig) -> list[str]:
    """One ``key: trained on X, this env Y`` line per dotted key whose value differs, in config order."""
    theirs, ours = _flat(config_to_dict(trained)), _flat(config_to_dict(config))
    return [
        f"{key}: trained on {_short(theirs.get(key))}, this env {_short(ours.get(key))}"
        for key in dict.fromkeys([*theirs, *ours])
        if theirs.get(key) != ours.get(key)
    ]


@functools.lru_cache(maxsize=16)
def _scenario_config(scenario: str, overrides: tuple[str, ...]) -> EnvConfig | None:
    """The config of ``scenario`` with ``KEY=VALUE`` overrides; ``None`` if it cannot be built here."""
    # Imported here: scenarios stand on core like the policies, and only this check needs them.
    from auv_capture_env.scenarios import ScenarioError, load_scenario
    from auv_capture_env.scenarios.yaml_io import YAMLInputError, parse_set_items

    try:
        return load_scenario(scenario, **parse_set_items(overrides))
    except (ScenarioError, ConfigError, YAMLInputError, AttributeError, TypeError, OSError):
        return None  # a scenario of another version or machine: nothing to compare with


def training_config(metadata: Mapping[str, Any]) -> EnvConfig | None:
    """The config a policy was trained on, from its metadata; ``None`` when the metadata does not say."""
    scenario = metadata.get("scenario")
    overrides = metadata.get("scenario_overrides") or []
    if not isinstance(scenario, str) or not isinstance(overrides, Sequence):
        return None
    return _scenario_config(scenario, tuple(str(o) for o in overrides))


def warn_if_unlike_training(name: str, metadata: Mapping[str, Any], config: EnvConfig) -> None:
    """Warn (:class:`TrainingSpecWarning`) when ``config`` differs from the training config in ``metadata``.

    The message names the training scenario and overrides, then the first
    :data:`SHOWN` differing keys with both values. Nothing happens when the
    configs are equal or the metadata names no scenario that can be loaded.
    """
    trained = training_config(metadata)
    if trained is None or trained == config:
        return
    diffs = config_differences(trained, config)
    if not diffs:
        return
    more = f"; and {len(diffs) - SHOWN} more" if len(diffs) > SHOWN else ""
    sets = "".join(f" --set {o}" for o in metadata.get("scenario_overrides") or [])
    warnings.warn(
        f"{name} was trained on scenario {metadata['scenario']!r}{sets}, and this env differs: "
        + "; ".join(diffs[:SHOWN])
        + more
        + " (it runs, but on conditions it was not trained for)",
        TrainingSpecWarning,
        stacklevel=3,
    )
