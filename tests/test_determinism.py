"""Full-rollout determinism: same seed, same everything; different seeds, different worlds."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import STOCHASTIC, deep_equal, make_env, random_policy, records_equal, rollout

CONFIGS: dict[str, dict] = {
    "default": {},
    "discrete": {"action_mode": "discrete"},
    "velocity": {"action_mode": "velocity"},
    "all_random": STOCHASTIC,  # every source of randomness at once
    "evasive_piecewise": {
        "target": {"motion": "evasive", "speed": 2.0},
        "current": {"kind": "piecewise", "jitter": 0.4},
    },
}
STEPS = 300
MAX_STEPS = {"max_steps": 120}


def _run(cfg: dict, seed: int, action_seed: int):
    env = make_env(cfg, MAX_STEPS)
    records = rollout(env, random_policy(np.random.default_rng(action_seed)), STEPS, seed=seed)
    return env, records


@pytest.mark.parametrize("name", list(CONFIGS))
def test_same_seed_gives_identical_rollouts(name):
    env1, rec1 = _run(CONFIGS[name], seed=2024, action_seed=99)
    env2, rec2 = _run(CONFIGS[name], seed=2024, action_seed=99)
    assert len(rec1) == len(rec2)
    for t, (a, b) in enumerate(zip(rec1, rec2, strict=True)):
        assert a.kind == b.kind, f"record {t}: {a.kind} vs {b.kind}"
        assert set(a.observations) == set(b.observations)
        for agent in a.observations:
            assert np.array_equal(a.observations[agent], b.observations[agent]), f"record {t}, {agent}"
        assert a.rewards == b.rewards, f"record {t}"
        assert a.terminations == b.terminations, f"record {t}"
        assert a.truncations == b.truncations, f"record {t}"
        assert deep_equal(a.infos, b.infos), f"record {t}"
        assert records_equal(a, b)
    assert np.array_equal(env1.state(), env2.state())
    # The rollout is long enough to cover several episodes.
    assert sum(r.kind == "reset" for r in rec1) >= 2


@pytest.mark.parametrize("name", ["default", "all_random"])
def test_different_seeds_give_different_rollouts(name):
    _, rec1 = _run(CONFIGS[name], seed=1, action_seed=5)
    _, rec2 = _run(CONFIGS[name], seed=2, action_seed=5)
    differs = any(not records_equal(a, b) for a, b in zip(rec1, rec2, strict=False)) or len(rec1) != len(rec2)
    assert differs
    # The very first world already differs (random obstacle layouts).
    env1, env2 = make_env(CONFIGS[name]), make_env(CONFIGS[name])
    env1.reset(seed=1)
    env2.reset(seed=2)
    assert not np.array_equal(env1.state(), env2.state())


def test_different_action_streams_give_different_rollouts():
    _, rec1 = _run(CONFIGS["default"], seed=1, action_seed=5)
    _, rec2 = _run(CONFIGS["default"], seed=1, action_seed=6)
    assert records_equal(rec1[0], rec2[0])  # same reset
    assert not records_equal(rec1[1], rec2[1])


@pytest.mark.parametrize("name", list(CONFIGS))
def test_reset_with_the_same_seed_twice_repeats_the_first_observation(name):
    env = make_env(CONFIGS[name])
    obs1, infos1 = env.reset(seed=77)
    state1 = env.state()
    # Move the generator on, then reset with the same seed again.
    for _ in range(5):
        if env.agents:
            env.step({a: env.action_space(a).sample() for a in env.agents})
    obs2, infos2 = env.reset(seed=77)
    assert set(obs1) == set(obs2)
    for agent in obs1:
        assert np.array_equal(obs1[agent], obs2[agent])
    assert deep_equal(infos1, infos2)
    assert np.array_equal(state1, env.state())


def test_numpy_integer_seed_equals_python_int_seed():
    env1, env2 = make_env({}), make_env({})
    obs1, _ = env1.reset(seed=31)
    obs2, _ = env2.reset(seed=np.int64(31))
    assert all(np.array_equal(obs1[a], obs2[a]) for a in obs1)
    assert np.array_equal(env1.state(), env2.state())


@pytest.mark.parametrize("name", ["default", "all_random"])
def test_reset_without_seed_continues_the_stream(name):
    env = make_env(CONFIGS[name])
    env.reset(seed=8)
    first = env.state()
    env.reset()
    second = env.state()
    assert not np.array_equal(first, second), "reset() must not restart the seeded stream"
    env.reset()
    third = env.state()
    assert not np.array_equal(second, third)
    # ... and the continuation is itself reproducible.
    other = make_env(CONFIGS[name])
    other.reset(seed=8)
    assert np.array_equal(other.state(), first)
    other.reset()
    assert np.array_equal(other.state(), second)
    other.reset()
    assert np.array_equal(other.state(), third)


def test_returned_observations_are_not_mutated_by_later_steps(small_env):
    obs0, _ = small_env.reset(seed=3)
    snapshot0 = {a: o.copy() for a, o in obs0.items()}
    act = random_policy(np.random.default_rng(0))
    obs1, *_ = small_env.step(act(small_env, obs0))
    snapshot1 = {a: o.copy() for a, o in obs1.items()}
    for _ in range(3):
        if small_env.agents:
            small_env.step(act(small_env, {}))
    for a in obs0:
        assert np.array_equal(obs0[a], snapshot0[a])
    for a in obs1:
        assert np.array_equal(obs1[a], snapshot1[a])
