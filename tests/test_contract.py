"""The env contract written once (issue 35): both faces take their spaces, action rules and reset report from one place."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium import spaces

from auv_capture_env import auv_capture_v1
from auv_capture_env.env.actions import InvalidActionError
from auv_capture_env.env.contract import batched_space, reset_report
from auv_capture_env.vector import AUVCaptureVectorEnv

CONFIGS = [{}, {"action_mode": "discrete"}, {"grid": {"enabled": True}}, {"auv": {"count": 6}}]


@pytest.mark.parametrize("config", CONFIGS)
def test_the_vector_envs_spaces_are_the_parallel_envs_batched(config):
    env, venv = auv_capture_v1.parallel_env(**config), AUVCaptureVectorEnv(3, **config)
    agent = env.possible_agents[0]
    assert venv.single_observation_space == env.observation_space(agent)
    assert venv.single_action_space == env.action_space(agent)
    b, n = venv.num_envs, venv.num_agents
    assert venv.observation_space == batched_space(env.observation_space(agent), (b, n))
    assert venv.action_space == batched_space(env.action_space(agent), (b, n))
    if config.get("action_mode") == "discrete":
        assert venv.action_space == spaces.MultiDiscrete(np.full((b, n), 15))
    else:
        assert venv.action_space == spaces.Box(-1.0, 1.0, shape=(b, n, 2), dtype=np.float32)
    obs, _ = venv.reset(seed=0)
    assert venv.observation_space.contains(obs)


def test_both_faces_word_a_bad_value_alike_naming_their_slots():
    env, venv = auv_capture_v1.parallel_env(), AUVCaptureVectorEnv(2)
    env.reset(seed=0)
    venv.reset(seed=0)
    actions = np.zeros((2, 4, 2))
    actions[0, 2, 1] = np.inf
    with pytest.raises(InvalidActionError, match=r"^actions of \(world, agent\) \[\(0, 2\)\] contain NaN or inf$"):
        venv.step(actions)
    with pytest.raises(InvalidActionError, match=r"^actions of \['auv_2'\] contain NaN or inf$"):
        env.step({a: actions[0, i] for i, a in enumerate(env.agents)})

    env, venv = auv_capture_v1.parallel_env(action_mode="discrete"), AUVCaptureVectorEnv(2, action_mode="discrete")
    env.reset(seed=0)
    venv.reset(seed=0)
    discrete = np.zeros((2, 4), dtype=np.int64)
    discrete[1, 3] = 15
    with pytest.raises(
        InvalidActionError, match=r"^action of \(world, agent\) \[\(1, 3\)\] must be in 0\.\.14, got 15$"
    ):
        venv.step(discrete)
    with pytest.raises(InvalidActionError, match=r"^action of \['auv_3'\] must be in 0\.\.14, got 15$"):
        env.step({a: int(discrete[1, i]) for i, a in enumerate(env.agents)})


def test_both_faces_clip_and_ignore_the_departed_alike():
    """Out-of-range Box values are clipped the same way: the same world, step for step, in both faces."""
    cfg = {"auv": {"count": 6}, "max_steps": 30}
    env, venv = auv_capture_v1.parallel_env(**cfg), AUVCaptureVectorEnv(1, **cfg)
    obs, _ = env.reset(seed=4)
    vobs, _ = venv.reset(seed=4)
    rng = np.random.default_rng(0)
    while env.agents:
        actions = rng.uniform(-3, 3, (1, 6, 2))  # beyond [-1, 1]: clipped
        alive = [a for a in env.possible_agents if a in env.agents]
        obs, rewards, *_ = env.step({a: actions[0, env.possible_agents.index(a)] for a in alive})
        actions[0, [i for i, a in enumerate(env.possible_agents) if a not in alive]] = np.nan  # ignored there
        vobs, vrewards, *_ = venv.step(actions)
        if env.agents:
            for a in env.agents:
                np.testing.assert_array_equal(obs[a], vobs[0, env.possible_agents.index(a)])
        for a, r in rewards.items():
            assert np.float32(r) == vrewards[0, env.possible_agents.index(a)]


def test_both_faces_report_a_reset_from_one_function():
    env, venv = auv_capture_v1.parallel_env(), AUVCaptureVectorEnv(3)
    _, infos = env.reset(seed=7)
    _, vinfos = venv.reset(seed=7)
    report = reset_report(env.world_state, 0)
    for i, a in enumerate(env.possible_agents):
        assert infos[a]["occupied"] == report["occupied"][i]
        assert infos[a]["assigned_point"] == report["assigned_point"][i]
        assert infos[a]["distance_to_point"] == report["distance_to_point"][i]
    np.testing.assert_array_equal(vinfos["assigned_point"][0], report["assigned_point"])
