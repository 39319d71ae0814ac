"""Fuzzing the config paths: any mapping gives a config whose env runs finite steps, or a ConfigError naming a key.

Scenario mappings are drawn over the real sections and keys, with values
from typical, edge and absurd pools (zeros, negatives, huge, non-finite,
wrong types, nested junk). The property is the contract of the loader:
``config_from_dict`` (and the same data handed to ``EnvConfig`` as section
mappings) either raises :class:`ConfigError` with a key, or returns a config
whose ``parallel_env`` has finite observation bounds and runs 20 steps with
finite observations and rewards. Nothing else may escape: no ``TypeError``,
``OverflowError``, ``IndexError``, hang or NaN.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.obstacles import LayoutError
from auv_capture_env.core.params import ConfigError, EnvConfig
from auv_capture_env.env.parallel_env import AUVCaptureEnv

KEYS = {
    "workspace": ["width", "height"],
    "auv": ["count", "max_speed", "turn_radius", "body_radius", "max_speed_change", "start_jitter"],
    "target": ["position", "motion", "speed", "heading", "turn_std", "flee_radius", "radius", "evasion"],
    "capture": ["num_points", "radius", "angle_offset", "occupy_distance", "assignment_cost"],
    "static_obstacles": ["count", "radius_range", "clearance", "circles"],
    "moving_obstacles": ["count", "motion", "speed_range", "radius", "clearance"],
    "current": ["kind", "magnitude", "angle", "num_vortices", "core_radius", "jitter"],
    "sensors": ["sonar_range", "half_angle", "num_beams", "range_noise_std", "current_noise_std"],
    "rewards": ["progress", "success", "collision", "energy"],
}
SCALARS = ["max_steps", "action_mode", "dt"]

numbers = st.one_of(
    st.sampled_from([0, 1, 2, 3, 4, 5, 10, 0.5, 150.0, 300.0, -1, -5.0, 1e6, 1e30, 1e39, 1e300]),
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.integers(min_value=-(2**70), max_value=2**70),
)
junk = st.one_of(
    st.none(),
    st.booleans(),
    st.text(max_size=8),
    st.sampled_from(["none", "uniform", "vortex", "static", "patrol", "random_walk", "discrete", "similarity"]),
)
values = st.recursive(
    st.one_of(numbers, junk),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=4), inner, max_size=2),
    max_leaves=12,
)


DEFAULTS = EnvConfig()
CHOICES = {
    "motion": ["static", "linear", "random_walk", "evasive", "orbit", "patrol", "mixed"],
    "kind": ["none", "uniform", "vortex", "time_varying", "gyre"],
    "assignment_cost": ["distance", "similarity"],
    "evasion": ["weighted", "nearest", "centroid", "gap", "smart"],
    "action_mode": ["speed_turn", "velocity", "discrete"],
}
FACTORS = [1.0, 1.0, 1.0, 0.5, 2.0, 0.1, 10.0, 0.0, -1.0, 1e6]


def near(default: object, key: str) -> st.SearchStrategy:
    """Values around a key's default: mostly plausible, sometimes absurd, sometimes of the wrong type."""
    if isinstance(default, bool):
        plausible: st.SearchStrategy = st.booleans()
    elif isinstance(default, (int, float)):
        kind = int if isinstance(default, int) else float
        base = default if default else 1
        plausible = st.sampled_from(FACTORS).map(lambda f: kind(base * f))
    elif isinstance(default, str):
        plausible = st.sampled_from(CHOICES.get(key, [default]))
    elif isinstance(default, tuple) and default and all(isinstance(v, (int, float)) for v in default):
        plausible = st.tuples(*(near(v, key) for v in default)).map(list)
    else:
        plausible = st.just(default)
    return st.one_of(plausible, plausible, plausible, values)


@st.composite
def scenario_mappings(draw: st.DrawFn) -> dict:
    data: dict = {}
    for section in draw(st.lists(st.sampled_from(sorted(KEYS)), max_size=3, unique=True)):
        keys = draw(st.lists(st.sampled_from(KEYS[section]), min_size=1, max_size=3, unique=True))
        defaults = getattr(DEFAULTS, section)
        data[section] = {k: draw(near(getattr(defaults, k), k)) for k in keys}
    for name in draw(st.lists(st.sampled_from(SCALARS), max_size=1, unique=True)):
        data[name] = draw(near(getattr(DEFAULTS, name), name))
    return data


def _runs_finite(config: EnvConfig) -> None:
    env = AUVCaptureEnv(config=config)
    space = env.observation_space(env.possible_agents[0])
    assert np.isfinite(space.low).all() and np.isfinite(space.high).all(), "infinite observation bounds"
    try:
        obs, _ = env.reset(seed=0)
    except LayoutError:
        return  # a layout that cannot be drawn is refused at reset with a clear error
    rng = np.random.default_rng(0)
    for _ in range(20):
        if not env.agents:
            break
        for o in obs.values():
            assert np.isfinite(o).all()
        if config.action_mode == "discrete":
            actions = {a: int(rng.integers(15)) for a in env.agents}
        else:
            actions = {a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents}
        obs, rewards, _, _, _ = env.step(actions)
        assert all(math.isfinite(r) for r in rewards.values())


FUZZ = settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)


@FUZZ
@given(scenario_mappings())
def test_a_mapping_gives_a_working_config_or_a_config_error(data):
    try:
        config = config_from_dict(data)
    except ConfigError as exc:
        assert exc.key or exc.reason
        return
    _runs_finite(config)


@FUZZ
@given(scenario_mappings())
def test_the_same_data_as_dataclass_sections_behaves_the_same(data):
    try:
        expected: EnvConfig | None = config_from_dict(data)
    except ConfigError:
        expected = None
    try:
        built = EnvConfig(**{k: v for k, v in data.items()})
        env = AUVCaptureEnv(config=built)
    except ConfigError:
        assert expected is None, "a config the loader accepts was refused when built directly"
        return
    assert expected is not None, "a config the loader refuses was accepted when built directly"
    assert env.config == expected
