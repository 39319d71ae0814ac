"""Scenario families: a base scenario with ranges drawn afresh for every episode (``configs/families/``).

A family file holds a ``description``, the ``base`` scenario (a shipped name
or a YAML path) and a ``family`` mapping of
:class:`~auv_capture_env.core.params.FamilyParams` (the ranges), e.g.::

    description: "random_easy with any current up to 2.5, 5-20 static, 1-4 moving obstacles of any motion"
    base: random_easy
    family:
      current_kinds: [none, uniform]
      current_magnitude: [0.0, 2.5]
      static_count: [5, 20]

The config of the episode with seed ``s`` is :func:`episode_config`
``(family, s)``: the base with each range drawn from
``np.random.default_rng([FAMILY_STREAM, s])``, a generator of its own, so
the episode's world (drawn from ``s`` by the env) and its conditions are
both fixed by the seed, and a training run's draws (:func:`draw_config` with
the run's generator) never coincide with a test seed's. What a family may
not draw: anything that changes the observation layout or the action space
(``auv.count``, the sonar beams, the observation options), so one policy
reads every member.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from auv_capture_env.core.coerce import build_dataclass
from auv_capture_env.core.params import ConfigError, EnvConfig, FamilyParams
from auv_capture_env.scenarios import ScenarioError, load_scenario
from auv_capture_env.scenarios.yaml_io import YAMLInputError, read_yaml_file

__all__ = [
    "FAMILY_STREAM",
    "Family",
    "draw_config",
    "episode_config",
    "list_families",
    "load_family",
    "with_overrides",
]

FAMILY_STREAM = 33_033
"""The first word of the seed sequence of :func:`episode_config`'s generator (kept apart from the env's own)."""


@dataclass(frozen=True)
class Family:
    """A loaded family: its name, the base scenario, the ranges and the base config.

    ``overrides`` (config sections, as ``--set`` gives them) apply on top of
    every member's draws; ``config`` includes them.
    """

    name: str
    base: str
    params: FamilyParams
    config: EnvConfig
    description: str = ""
    overrides: Mapping[str, Any] = field(default_factory=dict)


def with_overrides(family: Family, overrides: Mapping[str, Any]) -> Family:
    """``family`` with config sections merged over every member (e.g. ``max_steps``); validated.

    Raises:
        ScenarioError: The overrides make an invalid config, naming the key.
    """
    merged = _merge(family.overrides, overrides)
    return replace(family, overrides=merged, config=load_scenario(family.base, **merged))


def _merge(low: Mapping[str, Any], high: Mapping[str, Any]) -> dict[str, Any]:
    """``high`` over ``low``, section by section."""
    out = dict(low)
    for key, value in high.items():
        out[key] = (
            _merge(out[key], value) if isinstance(value, Mapping) and isinstance(out.get(key), Mapping) else value
        )
    return out


def _folder() -> Path:
    try:
        return Path(str(resources.files("auv_capture_env.configs"))) / "families"
    except ModuleNotFoundError:  # pragma: no cover - a source checkout used without installing
        return Path(__file__).resolve().parents[1] / "configs" / "families"


def list_families() -> dict[str, str]:
    """Shipped family names and their one-line descriptions."""
    folder = _folder()
    out = {}
    for path in sorted(folder.glob("*.yaml")) if folder.is_dir() else []:
        out[path.stem] = str(load_family(path).description)
    return out


def load_family(name_or_path: str | Path) -> Family:
    """Read and validate a family by shipped name or path.

    Raises:
        ScenarioError: Unknown name, unreadable file, or an invalid key (named with its dotted key).
    """
    path = Path(name_or_path)
    if path.suffix not in (".yaml", ".yml"):
        path = _folder() / f"{name_or_path}.yaml"
        if not path.is_file():
            raise ScenarioError(str(name_or_path), "", f"unknown family; shipped: {sorted(list_families())}")
    elif not path.is_file():
        raise ScenarioError(str(path), "", "no such file")
    source = str(path)
    try:
        data = read_yaml_file(path)
    except (OSError, YAMLInputError) as exc:
        raise ScenarioError(source, "", str(exc)) from None
    if not isinstance(data, dict):
        raise ScenarioError(source, "", "a family file is a mapping with base and family")
    unknown = sorted(set(data) - {"description", "base", "family"})
    if unknown:
        raise ScenarioError(source, unknown[0], "unknown key; valid keys: ['base', 'description', 'family']")
    if not isinstance(data.get("base"), str):
        raise ScenarioError(source, "base", "required: a scenario name or YAML path")
    if not isinstance(data.get("family", {}), dict):
        raise ScenarioError(source, "family", "must be a mapping of ranges")
    try:
        params = build_dataclass(FamilyParams, data.get("family") or {}, "family")
    except ConfigError as exc:
        raise ScenarioError(source, exc.key, exc.reason) from None
    base = str(data["base"])
    config = load_scenario(base)
    _check_base(source, params, config)
    family = Family(path.stem, base, params, config, str(data.get("description", "")))
    draw_config(family, np.random.default_rng(0))  # a family whose members cannot be built fails here, not in training
    return family


def _check_base(source: str, params: FamilyParams, config: EnvConfig) -> None:
    if config.static_obstacles.circles is not None and (params.static_count or params.static_radius_max):
        raise ScenarioError(source, "family.static_count", "the base scenario places its static obstacles by hand")
    moving = (params.moving_count, params.moving_motions, params.moving_speed_max, params.patrol_length_max)
    if config.moving_obstacles.obstacles is not None and any(v is not None for v in moving):
        raise ScenarioError(source, "family.moving_count", "the base scenario places its moving obstacles by hand")
    if config.current.kind not in ("none", "uniform") and (params.current_kinds or params.current_magnitude):
        raise ScenarioError(source, "family.current_kinds", f"the base's current is {config.current.kind!r}")


def _top(rng: np.random.Generator, low: float, span: tuple[float, float]) -> tuple[float, float]:
    """``(low, top)`` with ``top`` drawn in ``span`` (and at least ``low``)."""
    return (low, max(low, float(rng.uniform(*span))))


def _perimeter_starts(config: EnvConfig, rng: np.random.Generator) -> list[list[float]]:
    """One start per AUV at points drawn along the inset border, heading toward the workspace centre."""
    w, h = config.workspace.width, config.workspace.height
    inset = max(2 * config.auv.body_radius + 1.0, min(w, h) / 30)
    lw, lh = w - 2 * inset, h - 2 * inset
    out = []
    for s in rng.uniform(0.0, 2 * (lw + lh), config.auv.count):
        if s < lw:
            x, y = inset + s, inset
        elif s < lw + lh:
            x, y = w - inset, inset + s - lw
        elif s < 2 * lw + lh:
            x, y = w - inset - (s - lw - lh), h - inset
        else:
            x, y = inset, h - inset - (s - 2 * lw - lh)
        out.append([float(x), float(y), math.atan2(h / 2 - y, w / 2 - x)])
    return out


def draw_config(family: Family, rng: np.random.Generator) -> EnvConfig:
    """One member of ``family``: the base config with every range drawn from ``rng`` (always in the same order)."""
    p, base = family.params, family.config
    sections: dict[str, dict[str, Any]] = {}
    if p.current_kinds is not None or p.current_magnitude is not None or p.current_angle is not None:
        kinds = p.current_kinds or (base.current.kind,)
        kind = str(kinds[int(rng.integers(len(kinds)))])
        magnitude = float(rng.uniform(*p.current_magnitude)) if p.current_magnitude else base.current.magnitude
        angle = float(rng.uniform(*p.current_angle)) if p.current_angle else base.current.angle
        sections["current"] = {"kind": kind, "magnitude": magnitude, "angle": angle}
    static: dict[str, Any] = {}
    if p.static_count is not None:
        static["count"] = int(rng.integers(p.static_count[0], p.static_count[1] + 1))
    if p.static_radius_max is not None:
        static["radius_range"] = _top(rng, base.static_obstacles.radius_range[0], p.static_radius_max)
    if static:
        sections["static_obstacles"] = static
    moving: dict[str, Any] = {}
    mo = base.moving_obstacles
    count = mo.count
    if p.moving_count is not None:
        count = moving["count"] = int(rng.integers(p.moving_count[0], p.moving_count[1] + 1))
    if p.moving_motions is not None:
        moving["motion"] = [str(p.moving_motions[int(i)]) for i in rng.integers(len(p.moving_motions), size=count)]
    elif isinstance(mo.motion, tuple) and count != len(mo.motion):  # the base's forms, cycled to the new count
        moving["motion"] = [mo.motion[i % len(mo.motion)] for i in range(count)]
    if p.moving_speed_max is not None:
        moving["speed_range"] = _top(rng, mo.speed_range[0], p.moving_speed_max)
    if p.patrol_length_max is not None:
        moving["patrol_length_range"] = _top(rng, mo.patrol_length_range[0], p.patrol_length_max)
    if moving:
        sections["moving_obstacles"] = moving
    auv: dict[str, Any] = {}
    if p.start_jitter is not None:
        auv["start_jitter"] = float(rng.uniform(*p.start_jitter))
    if p.max_speed is not None:
        auv["max_speed"] = float(rng.uniform(*p.max_speed))
    if p.perimeter_starts > 0 and rng.random() < p.perimeter_starts:
        auv["starts"] = _perimeter_starts(base, rng)
    if auv:
        sections["auv"] = auv
    return load_scenario(family.base, **_merge(sections, family.overrides))


def episode_config(family: Family | list[Family], seed: int) -> EnvConfig:
    """The config of the family's episode with seed ``seed`` (the same for every policy and run).

    With several families, seed ``s`` plays a member of family ``s % len(family)``.
    """
    one = family[int(seed) % len(family)] if isinstance(family, list) else family
    return draw_config(one, np.random.default_rng([FAMILY_STREAM, int(seed)]))
