"""Shared helpers of the test suite (importable from every test module)."""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from gymnasium import spaces

from auv_capture_env import auv_capture_v1
from auv_capture_env.core.state import WorldState
from auv_capture_env.env.parallel_env import AUVCaptureEnv

# No obstacles and no current: the open-water setting of the policy tests.
OPEN_WATER: dict[str, Any] = {
    "static_obstacles": {"count": 0},
    "moving_obstacles": {"count": 0},
    "current": {"kind": "none"},
}

# Every source of randomness at once: jittered starts, a random-walk target,
# random-walk obstacles, vortex positions, sensor noise.
STOCHASTIC: dict[str, Any] = {
    "auv": {"count": 5, "start_jitter": 5.0},
    "target": {"position": None, "motion": "random_walk"},
    "moving_obstacles": {"count": 3, "motion": ["random_walk", "orbit", "patrol"]},
    "current": {"kind": "vortex"},
    "sensors": {"range_noise_std": 2.0, "current_noise_std": 0.3},
}

# A small, fast config with a bit of everything.
SMALL: dict[str, Any] = {
    "auv": {"count": 4},
    "static_obstacles": {"count": 6},
    "moving_obstacles": {"count": 2},
    "max_steps": 60,
}


def merge(*configs: Mapping[str, Any]) -> dict[str, Any]:
    """Merge config mappings section by section (later ones win)."""
    out: dict[str, Any] = {}
    for cfg in configs:
        for key, value in cfg.items():
            if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
                out[key] = {**out[key], **value}
            else:
                out[key] = copy.deepcopy(value)
    return out


def make_env(*configs: Mapping[str, Any], render_mode: str | None = None) -> AUVCaptureEnv:
    """A parallel env of the merged configs."""
    return auv_capture_v1.parallel_env(render_mode=render_mode, **merge(*configs))


def sample_action(space: spaces.Space, rng: np.random.Generator) -> Any:
    """A uniformly random action of ``space`` drawn from ``rng`` (never the space's own generator)."""
    if isinstance(space, spaces.Discrete):
        return int(space.start + rng.integers(space.n))
    assert isinstance(space, spaces.Box)
    return rng.uniform(space.low, space.high).astype(space.dtype)


def random_policy(rng: np.random.Generator) -> Callable[[AUVCaptureEnv, dict], dict]:
    """A policy function ``(env, observations) -> actions`` drawing from ``rng``."""

    def act(env: AUVCaptureEnv, observations: dict) -> dict:
        return {a: sample_action(env.action_space(a), rng) for a in env.agents}

    return act


def constant_policy(action: Any) -> Callable[[AUVCaptureEnv, dict], dict]:
    """Every live agent takes ``action``."""

    def act(env: AUVCaptureEnv, observations: dict) -> dict:
        return {a: action for a in env.agents}

    return act


@dataclasses.dataclass
class StepRecord:
    """What one step (or a reset, with ``kind == 'reset'``) returned."""

    kind: str
    observations: dict
    rewards: dict
    terminations: dict
    truncations: dict
    infos: dict
    actions: dict


def rollout(
    env: AUVCaptureEnv,
    policy_fn: Callable[[AUVCaptureEnv, dict], dict],
    steps: int,
    seed: int | None = None,
    reset_seed_each_episode: bool = False,
) -> list[StepRecord]:
    """Run ``steps`` steps; reset (without a seed, unless asked) whenever an episode ends.

    The first record is the reset from ``reset(seed=seed)``; every later reset
    is recorded too, with ``kind == "reset"``.
    """
    obs, infos = env.reset(seed=seed)
    records = [StepRecord("reset", obs, {}, {}, {}, infos, {})]
    for _ in range(steps):
        if not env.agents:
            obs, infos = env.reset(seed=seed if reset_seed_each_episode else None)
            records.append(StepRecord("reset", obs, {}, {}, {}, infos, {}))
        actions = policy_fn(env, obs)
        obs, rew, term, trunc, infos = env.step(actions)
        records.append(StepRecord("step", obs, rew, term, trunc, infos, actions))
    return records


def deep_equal(a: Any, b: Any) -> bool:
    """Exact structural equality of nested dicts / lists / arrays / floats (NaN equals NaN)."""
    if isinstance(a, Mapping) or isinstance(b, Mapping):
        if not (isinstance(a, Mapping) and isinstance(b, Mapping)) or set(a) != set(b):
            return False
        return all(deep_equal(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a_arr, b_arr = np.asarray(a), np.asarray(b)
        return (
            a_arr.shape == b_arr.shape and a_arr.dtype == b_arr.dtype and np.array_equal(a_arr, b_arr, equal_nan=True)
        )
    if isinstance(a, (list, tuple)) or isinstance(b, (list, tuple)):
        if not (isinstance(a, (list, tuple)) and isinstance(b, (list, tuple))) or len(a) != len(b):
            return False
        return all(deep_equal(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b


def records_equal(r1: StepRecord, r2: StepRecord) -> bool:
    """Two step records are identical in every returned value."""
    return (
        r1.kind == r2.kind
        and deep_equal(r1.observations, r2.observations)
        and deep_equal(r1.rewards, r2.rewards)
        and deep_equal(r1.terminations, r2.terminations)
        and deep_equal(r1.truncations, r2.truncations)
        and deep_equal(r1.infos, r2.infos)
    )


def slice_world(state: WorldState, b: int) -> WorldState:
    """A B = 1 deep copy of world ``b`` of a batched state."""

    def cut(obj: Any) -> Any:
        if isinstance(obj, np.ndarray):
            return obj[b : b + 1].copy()
        if isinstance(obj, dict):
            return {k: cut(v) for k, v in obj.items()}
        if dataclasses.is_dataclass(obj):
            return type(obj)(**{f.name: cut(getattr(obj, f.name)) for f in dataclasses.fields(obj)})
        raise TypeError(type(obj))

    return cut(state)


def angle_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest signed difference ``a - b`` of angles."""
    return (np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi
