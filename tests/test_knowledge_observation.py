"""The observation options that carry the planners' knowledge (``config.observation``): layout, values, conformance."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import deep_equal, make_env, merge, random_policy, rollout
from pettingzoo.test import parallel_api_test, parallel_seed_test

from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.params import ConfigError
from auv_capture_env.env.knowledge import knowledge_observations
from auv_capture_env.vector.vector_env import AUVCaptureVectorEnv

KNOWN = {"observation": {"nearest_static": 3, "team_sightings": True}}
DIAG = math.hypot(300.0, 300.0)


def bare(**sections) -> dict:
    """Two AUVs placed by hand, no random obstacles, no current."""
    base = {
        "auv": {"count": 2, "starts": [[100.0, 150.0, 0.0], [200.0, 150.0, math.pi]]},
        "capture": {"num_points": 2},
        "static_obstacles": {"count": 0},
        "moving_obstacles": {"count": 0},
        "current": {"kind": "none"},
        "observation": {"nearest_static": 2, "team_sightings": True},
    }
    return merge(base, sections)


def field(env, obs: np.ndarray, name: str) -> np.ndarray:
    return obs[env.observation_spec.slices[name]]


def test_default_observation_has_no_knowledge_fields():
    env = make_env({})
    names = [f.name for f in env.observation_spec]
    assert "static_map" not in names and "team_sightings" not in names


def test_the_fields_are_appended_after_the_default_ones_with_their_sizes():
    plain, known = make_env({}), make_env(KNOWN)
    fields = [(f.name, f.size) for f in known.observation_spec]
    default = [(f.name, f.size) for f in plain.observation_spec]
    o = known.config.moving_obstacles.num_obstacles
    assert fields == [*default, ("static_map", 12), ("team_sightings", 4 * o)]


def test_knowledge_fields_leave_the_default_fields_rewards_and_infos_unchanged():
    cfg = {"max_steps": 40}
    with_known = rollout(make_env(KNOWN, cfg), random_policy(np.random.default_rng(2)), steps=40, seed=5)
    without = rollout(make_env(cfg), random_policy(np.random.default_rng(2)), steps=40, seed=5)
    d = make_env(cfg).observation_spec.size
    assert len(with_known) == len(without)
    for k, p in zip(with_known, without, strict=True):
        assert deep_equal({a: o[:d] for a, o in k.observations.items()}, p.observations)
        assert deep_equal(k.rewards, p.rewards) and deep_equal(k.infos, p.infos)


def test_parallel_api_and_seeding_with_knowledge_fields():
    parallel_api_test(make_env(KNOWN, {"max_steps": 60}), num_cycles=60)
    parallel_seed_test(lambda: make_env(KNOWN, {"max_steps": 30}))


def test_observations_stay_in_their_space_every_step():
    env = make_env(KNOWN, {"max_steps": 80})
    for record in rollout(env, random_policy(np.random.default_rng(7)), steps=80, seed=3):
        for agent, obs in record.observations.items():
            assert env.observation_space(agent).contains(obs), agent


def test_static_map_lists_the_nearest_circles_first_and_pads_the_rest():
    circles = [[100.0, 100.0, 5.0], [100.0, 180.0, 10.0]]  # gaps 45 and 20 from AUV 0 at (100, 150)
    env = make_env(bare(static_obstacles={"circles": circles}, observation={"nearest_static": 3}))
    obs, _ = env.reset(seed=0)
    own = field(env, obs["auv_0"], "static_map").reshape(3, 4)
    expected = np.array([[0.0, 30.0, 20.0, 10.0], [0.0, -50.0, 45.0, 5.0]]) / DIAG
    np.testing.assert_allclose(own[:2], expected, atol=1e-6)
    np.testing.assert_array_equal(own[2], [0.0, 0.0, 1.0, 0.0])  # only two circles: the third slot is empty
    other = field(env, obs["auv_1"], "static_map").reshape(3, 4)  # AUV 1 at (200, 150)
    np.testing.assert_allclose(other[0], np.array([-100.0, 30.0, math.hypot(100, 30) - 10, 10.0]) / DIAG, atol=1e-6)


def moving(x: float, y: float) -> dict:
    return {"motion": "linear", "position": [x, y], "speed": 0.0, "radius": 3.0}


def test_team_sightings_show_what_any_live_auv_sees_to_every_auv():
    # Obstacle 0 is ahead of AUV 0 (heading east); obstacle 1 is behind both AUVs' cones.
    env = make_env(bare(moving_obstacles={"obstacles": [moving(130.0, 150.0), moving(150.0, 250.0)]}))
    obs, _ = env.reset(seed=0)
    for agent, ox, oy in (("auv_0", 100.0, 150.0), ("auv_1", 200.0, 150.0)):
        slots = field(env, obs[agent], "team_sightings").reshape(2, 4)
        gap = math.hypot(130.0 - ox, 150.0 - oy) - 3.0
        np.testing.assert_allclose(slots[0], [1.0, (130.0 - ox) / DIAG, (150.0 - oy) / DIAG, gap / DIAG], atol=1e-6)
        np.testing.assert_array_equal(slots[1], [0.0, 0.0, 0.0, 1.0])


def test_a_wreck_sees_nothing():
    env = make_env(bare(moving_obstacles={"obstacles": [moving(130.0, 150.0)]}))
    env.reset(seed=0)
    state = env.world_state
    state.auvs.alive[0, 0] = False  # scrap AUV 0, the only one facing the obstacle
    slots = knowledge_observations(env.config, state)[0, :, -4:]
    np.testing.assert_array_equal(slots, [[0.0, 0.0, 0.0, 1.0]] * 2)


def test_vector_env_gives_the_parallel_env_observations_with_knowledge_fields():
    cfg = config_from_dict(merge(KNOWN, {"max_steps": 30}))
    vec = AUVCaptureVectorEnv(2, config=cfg)
    vobs, infos = vec.reset(seed=11)
    env = make_env(KNOWN, {"max_steps": 30})
    for w in range(2):  # each world replays in the parallel env from its episode seed
        obs, _ = env.reset(seed=int(infos["episode_seed"][w]))
        np.testing.assert_array_equal(np.stack([obs[a] for a in env.possible_agents]), vobs[w])


@pytest.mark.parametrize(
    ("key", "value"), [("nearest_static", -1), ("nearest_static", 65), ("nearest_static", 1.5), ("team_sightings", 2)]
)
def test_bad_observation_options_name_the_key(key, value):
    with pytest.raises(ConfigError, match=f"observation.{key}"):
        config_from_dict({"observation": {key: value}})
