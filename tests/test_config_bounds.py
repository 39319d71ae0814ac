"""Validation by physics: every length, speed, period and circulation has a floor and a ceiling.

Two properties over the bounded keys of :mod:`auv_capture_env.core.params`:
a value just outside its bound is refused with a :class:`ConfigError`
naming the dotted key and the bound; configs drawn with several keys at or
next to their bounds (both ends, subnormal values above a zero floor) give
an env whose declared observation bounds are finite and whose observations
and rewards stay finite and inside those bounds for a few steps.
"""

from __future__ import annotations

import dataclasses
import math
import typing

import numpy as np
import pytest
from gymnasium import spaces
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from auv_capture_env.core import params as P
from auv_capture_env.core.coerce import Bound
from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.obstacles import LayoutError
from auv_capture_env.core.params import ConfigError
from auv_capture_env.env.parallel_env import AUVCaptureEnv

# (dotted key, bound, extra sections that make the key matter). A pair key names a (low, high) range.
BOUNDED: list[tuple[str, Bound, dict]] = [
    ("workspace.width", P.LENGTH, {}),
    ("workspace.height", P.LENGTH, {}),
    ("auv.max_speed", P.SPEED, {}),
    ("auv.turn_radius", P.LENGTH, {}),
    ("auv.body_radius", P.LENGTH_OR_ZERO, {}),
    ("auv.max_speed_change", P.SPEED, {}),
    ("auv.start_jitter", P.LENGTH_OR_ZERO, {}),
    ("target.speed", P.SPEED_OR_ZERO, {"target": {"motion": "evasive"}}),
    ("target.flee_radius", P.LENGTH, {"target": {"motion": "evasive"}}),
    ("target.radius", P.LENGTH_OR_ZERO, {}),
    ("capture.radius", P.LENGTH, {}),
    ("capture.occupy_distance", P.LENGTH, {}),
    ("static_obstacles.radius_range", P.LENGTH, {}),
    ("static_obstacles.clearance", P.LENGTH_OR_ZERO, {}),
    ("moving_obstacles.speed_range", P.SPEED_OR_ZERO, {}),
    ("moving_obstacles.radius", P.LENGTH, {}),
    ("moving_obstacles.orbit_radius_range", P.LENGTH, {"moving_obstacles": {"motion": "orbit"}}),
    ("moving_obstacles.patrol_length_range", P.LENGTH_OR_ZERO, {"moving_obstacles": {"motion": "patrol"}}),
    ("moving_obstacles.clearance", P.LENGTH_OR_ZERO, {}),
    ("current.magnitude", P.SPEED_OR_ZERO, {}),
    ("current.circulation_range", P.CIRCULATION, {"current": {"kind": "vortex"}}),
    ("current.core_radius", P.LENGTH, {"current": {"kind": "vortex"}}),
    ("current.gyre_amplitude", P.SPEED_OR_ZERO, {"current": {"kind": "double_gyre"}}),
    ("current.gyre_period", P.PERIOD, {"current": {"kind": "double_gyre"}}),
    ("sensors.sonar_range", P.LENGTH, {}),
    ("sensors.half_angle", P.ANGLE, {}),
    ("sensors.range_noise_std", P.LENGTH_OR_ZERO, {}),
    ("sensors.current_noise_std", P.SPEED_OR_ZERO, {}),
    ("grid.cell_size", P.LENGTH, {"grid": {"enabled": True, "size": 3}}),
    ("dt", P.PERIOD, {}),
]
# Float keys that need no bound beyond finiteness: angles, weights, noise in radians, thresholds.
UNBOUNDED = {
    "auv.starts", "target.position", "target.heading", "target.turn_std", "capture.angle_offset",
    "static_obstacles.circles", "moving_obstacles.turn_std", "moving_obstacles.obstacles", "current.angle",
    "current.times", "current.magnitudes", "current.angles", "current.jitter", "current.gyre_epsilon",
    "turn_threshold_deg", "speed_jump_threshold",
}  # fmt: skip
PAIRS = {
    key for key, _, _ in BOUNDED if key.endswith(("radius_range", "speed_range", "length_range", "circulation_range"))
}


def _float_keys(cls: type, prefix: str = "") -> list[str]:
    """Every key of a config section whose type holds a float (nested sections walked)."""
    keys = []
    for f in dataclasses.fields(cls):
        hint = typing.get_type_hints(cls)[f.name]
        if dataclasses.is_dataclass(hint):
            keys += _float_keys(hint, f"{prefix}{f.name}.")
        elif "float" in str(hint):
            keys.append(prefix + f.name)
    return keys


def test_every_float_key_is_bounded_or_named_as_free_of_a_bound():
    bounded = {key for key, _, _ in BOUNDED}
    keys = {k for k in _float_keys(P.EnvConfig) if not k.startswith(("rewards.", "moving_obstacles.crossing."))}
    assert keys - bounded - UNBOUNDED == set(), "a new float key needs a bound (or a reason it needs none)"


def _nest(key: str, value: object, extra: dict) -> dict:
    data = {section: dict(values) for section, values in extra.items()}
    if "." not in key:
        data[key] = value
        return data
    section, name = key.split(".")
    data.setdefault(section, {})[name] = [value, value] if key in PAIRS else value
    return data


@pytest.mark.parametrize(("key", "bound", "extra"), BOUNDED, ids=[b[0] for b in BOUNDED])
def test_a_value_just_outside_a_bound_is_refused_with_the_key_and_the_bound(key, bound, extra):
    below = -5e-324 if bound.low == 0 else bound.low * (1 - 1e-9)
    for value in (below, bound.high * (1 + 1e-9), math.nan):
        with pytest.raises(ConfigError, match=r"must be in \[") as info:
            config_from_dict(_nest(key, value, extra))
        assert info.value.key.startswith(key), info.value.key
        assert f"{bound.low:g}" in str(info.value) and f"{bound.high:g}" in str(info.value)


def _near(bound: Bound) -> st.SearchStrategy[float]:
    """Values at either end of a bound, just inside it, and subnormal above a zero floor."""
    low = bound.low if bound.low > 0 else 5e-324
    return st.sampled_from([bound.low, low, low * 1.5, math.nextafter(bound.high, 0.0), bound.high])


@st.composite
def near_bound_configs(draw: st.DrawFn) -> dict:
    chosen = draw(st.lists(st.sampled_from(BOUNDED), min_size=1, max_size=3, unique_by=lambda b: b[0]))
    data: dict = {"max_steps": 6}
    for key, bound, extra in chosen:
        for section, values in _nest(key, draw(_near(bound)), extra).items():
            if isinstance(values, dict):
                data.setdefault(section, {}).update(values)
            else:
                data[section] = values
    return data


def _boxes(space: spaces.Space) -> list[spaces.Box]:
    return list(space.spaces.values()) if isinstance(space, spaces.Dict) else [space]  # type: ignore[list-item]


def _inside(space: spaces.Space, obs: object) -> bool:
    if isinstance(space, spaces.Dict):
        return all(_inside(space[k], obs[k]) for k in space.spaces)  # type: ignore[index]
    return bool(np.isfinite(obs).all() and space.contains(obs))


@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(near_bound_configs())
def test_configs_at_their_bounds_keep_observations_finite_and_inside_finite_spaces(data):
    try:
        config = config_from_dict(data)
    except ConfigError as exc:
        # Only the layout checks may refuse a world of in-bound values (a capture circle outside a tiny workspace).
        assert "must be in [" not in exc.reason, exc
        return
    env = AUVCaptureEnv(config=config)
    space = env.observation_space(env.possible_agents[0])
    for box in _boxes(space):
        assert np.isfinite(box.low).all() and np.isfinite(box.high).all(), "infinite observation bounds"
    try:
        obs, _ = env.reset(seed=0)
    except LayoutError:
        return
    rng = np.random.default_rng(0)
    while True:
        for agent, o in obs.items():
            assert _inside(space, o), f"{agent}: an observation outside its declared space"
        if not env.agents:
            break
        obs, rewards, _, _, _ = env.step({a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents})
        assert all(math.isfinite(r) for r in rewards.values())


def test_a_hand_placed_circle_states_the_length_bound():
    for radius in (1e-4, 2e7):
        with pytest.raises(ConfigError) as info:
            config_from_dict({"static_obstacles": {"circles": [[150.0, 50.0, radius]]}})
        assert info.value.key == "static_obstacles.circles[0][2]"
        assert f"radius {P.LENGTH.rule}" in str(info.value)  # the message's literal is the bound's rule
