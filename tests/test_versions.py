"""auv_capture_v1 against the deprecated v0: the same episodes, v0's infos kept; constructor aliases and checks."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from helpers import STOCHASTIC, deep_equal, merge, random_policy

from auv_capture_env import ConfigError, EnvConfig, auv_capture_v0, auv_capture_v1
from auv_capture_env.env.infos import COLLISION_KINDS, INFO_KEYS, REWARD_PARTS


def _rollout(module, config, seed: int, steps: int) -> list:
    """Observations, rewards and infos of a few episodes (v0 and v1 both accept this action stream)."""
    env = module.parallel_env(**config)
    act = random_policy(np.random.default_rng(seed))
    out = []
    _, infos = env.reset(seed=seed)
    out.append(infos)
    for _ in range(steps):
        if not env.agents:
            _, infos = env.reset()
            out.append(infos)
        obs, rewards, terms, truncs, infos = env.step(act(env, {}))
        out.append((obs, rewards, terms, truncs, infos, getattr(env, "episode_metrics", None)))
    return out


def test_v0_is_deprecated_and_keeps_its_infos():
    config = merge(STOCHASTIC, {"auv": {"count": 6}, "max_steps": 30})
    with pytest.warns(DeprecationWarning, match="auv_capture_v1"):
        old = _rollout(auv_capture_v0, config, seed=3, steps=80)
    new = _rollout(auv_capture_v1, config, seed=3, steps=80)
    assert len(old) == len(new)
    saw_metrics = saw_collision = False
    for o, n in zip(old, new, strict=True):
        if isinstance(n, dict):  # a reset
            assert o == {a: {"assigned_point": info["assigned_point"]} for a, info in n.items()}
            continue
        assert deep_equal(o[:4], n[:4])  # the same episode, bit for bit
        infos_old, infos_new, metrics = o[4], n[4], n[5]
        for agent, info in infos_new.items():
            assert tuple(info) == INFO_KEYS
            legacy = infos_old[agent]
            assert legacy["reward_parts"] == dict(zip(REWARD_PARTS, info["reward_parts"].tolist(), strict=True))
            assert legacy["collision_kind"] == COLLISION_KINDS[info["collision_kind"]]
            saw_collision |= info["collided"]
            if "episode_metrics" in legacy:
                assert legacy["episode_metrics"] == metrics
                saw_metrics = True
    assert saw_metrics and saw_collision


def test_v1_metadata_names_its_version():
    assert auv_capture_v1.parallel_env().metadata["name"] == "auv_capture_v1"
    with pytest.warns(DeprecationWarning):
        assert auv_capture_v0.parallel_env().metadata["name"] == "auv_capture_v0"


def test_max_cycles_is_an_alias_of_max_steps():
    assert auv_capture_v1.parallel_env(max_cycles=17).config.max_steps == 17
    assert auv_capture_v1.parallel_env(max_cycles=17, max_steps=17).config.max_steps == 17
    with pytest.raises(ConfigError, match="max_cycles"):
        auv_capture_v1.parallel_env(max_cycles=17, max_steps=18)


def test_a_hand_built_config_goes_through_the_layout_check():
    # A circle on auv_0's default start: config_from_dict refuses it, and so must a dataclass built by hand.
    base = EnvConfig()
    x, y = 20.0, 20.0
    starts = ((x, y, 0.0), (280.0, 20.0, 3.0), (20.0, 280.0, 0.0), (280.0, 280.0, 3.0))
    auv = dataclasses.replace(base.auv, starts=starts)
    statics = dataclasses.replace(base.static_obstacles, circles=((x, y, 5.0),))
    config = dataclasses.replace(base, auv=auv, static_obstacles=statics)
    with pytest.raises(ConfigError, match=r"static_obstacles\.circles\[0\]"):
        auv_capture_v1.parallel_env(config=config)
