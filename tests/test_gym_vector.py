"""Gymnasium's vector conventions: make_vec in each mode, next-step autoreset, and Gymnasium's own wrappers."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from helpers import STOCHASTIC, deep_equal, merge

import auv_capture_env  # noqa: F401 - registers the ids
from auv_capture_env.vector import AUVCaptureVectorEnv
from auv_capture_env.vector.gym import AUVCaptureGymVectorEnv
from auv_capture_env.vector.infos import final_metrics_of

SHORT = merge(STOCHASTIC, {"max_steps": 15})


def _episodes(venv: AUVCaptureVectorEnv, steps: int, seed: int) -> dict[int, list]:
    """Per episode seed: the observations, rewards and final metrics of that episode, in order."""
    obs, infos = venv.reset(seed=seed)
    records: dict[int, list] = {s: [obs[b].copy()] for b, s in enumerate(infos["episode_seed"].tolist())}
    running = infos["episode_seed"].copy()
    t = np.zeros(venv.num_envs, dtype=np.int64)  # step within each world's episode
    fresh = np.zeros(venv.num_envs, dtype=bool)
    for _ in range(steps):
        # The actions of an episode depend on its seed and step only, not on how many steps the run took.
        actions = np.stack(
            [
                np.random.default_rng([int(s), int(k)]).uniform(-1, 1, (venv.num_agents, 2))
                for s, k in zip(running, t, strict=True)
            ]
        ).astype(np.float32)
        obs, rewards, _, _, infos = venv.step(actions)
        t += 1
        for b in range(venv.num_envs):
            if infos.get("autoreset", fresh)[b]:  # next_step: this step restarted world b
                assert not rewards[b].any() and not infos["active"][b].any()
                running[b], t[b] = infos["episode_seed"][b], 0
                records[int(running[b])] = [obs[b].copy()]
                continue
            ended = infos["episode_done"][b]
            last = infos["final_observation"][b] if ended else obs[b]
            records[int(running[b])] += [rewards[b].copy(), last.copy()]
            if ended:
                records[int(running[b])].append(final_metrics_of(infos["final_metrics"], np.array([b]))[0])
                if venv.autoreset_mode == "same_step":
                    running[b], t[b] = infos["episode_seed"][b], 0
                    records[int(running[b])] = [obs[b].copy()]
    return records


def test_next_step_autoreset_runs_the_same_episodes_as_same_step():
    same = _episodes(AUVCaptureVectorEnv(3, **SHORT), steps=50, seed=7)
    nxt = _episodes(AUVCaptureVectorEnv(3, autoreset_mode="next_step", **SHORT), steps=50, seed=7)
    # Episodes that ended in both runs (next_step spends one extra step per reset).
    finished = [s for s in nxt if s in same and isinstance(nxt[s][-1], dict) and isinstance(same[s][-1], dict)]
    assert len(finished) >= 6
    for s in finished:
        assert deep_equal(nxt[s], same[s]), f"episode seed {s} differs"


def test_next_step_returns_the_last_observation_then_restarts():
    venv = AUVCaptureVectorEnv(2, autoreset_mode=AutoresetMode.NEXT_STEP, **merge(SHORT, {"max_steps": 3}))
    assert venv.autoreset_mode == "next_step"
    venv.reset(seed=0)
    actions = np.zeros((2, venv.num_agents, 2), np.float32)
    for _ in range(2):
        venv.step(actions)
    obs, _, _, truncs, infos = venv.step(actions)
    assert infos["episode_done"].all() and truncs.all()
    np.testing.assert_array_equal(obs, infos["final_observation"])
    assert not infos["autoreset"].any()
    obs, rewards, terms, truncs, infos = venv.step(np.full((2, venv.num_agents, 2), np.nan, np.float32))
    assert infos["autoreset"].all() and not rewards.any() and not terms.any() and not truncs.any()
    np.testing.assert_array_equal(infos["episode_seed"], [2, 3])  # the next episodes, seeds s + b + B
    fresh = AUVCaptureVectorEnv(2, **merge(SHORT, {"max_steps": 3}))
    first, _ = fresh.reset(seed=2)
    np.testing.assert_array_equal(obs, first)


def test_an_unknown_autoreset_mode_is_refused():
    with pytest.raises(ValueError, match="autoreset_mode"):
        AUVCaptureVectorEnv(2, autoreset_mode="sometimes")


@pytest.mark.parametrize("mode", ["vector_entry_point", "sync"])
def test_make_vec_gives_the_single_env_spaces(mode):
    envs = gymnasium.make_vec("AUVCapture-v0", num_envs=3, vectorization_mode=mode, max_steps=10)
    single = gymnasium.make("AUVCapture-v0", max_steps=10)
    assert envs.single_observation_space == single.observation_space
    assert envs.single_action_space == single.action_space
    obs, _ = envs.reset(seed=0)
    assert envs.observation_space.contains(obs)
    envs.action_space.seed(0)
    ended = 0
    for _ in range(25):
        obs, reward, term, trunc, _ = envs.step(envs.action_space.sample())
        assert envs.observation_space.contains(obs) and reward.shape == (3,)
        ended += int((term | trunc).sum())
    assert ended >= 3
    if mode == "vector_entry_point":
        assert isinstance(envs, AUVCaptureGymVectorEnv) and envs.autoreset_mode == AutoresetMode.NEXT_STEP
    envs.close()
    single.close()


def test_the_vector_entry_point_matches_the_single_env_episode_by_episode():
    envs = gymnasium.make_vec(
        "AUVCapture-v0", num_envs=2, vectorization_mode="vector_entry_point", autoreset_mode="same_step", max_steps=12
    )
    single = gymnasium.make("AUVCapture-v0", max_steps=12)
    obs, _ = envs.reset(seed=4)
    lone, _ = single.reset(seed=5)  # world 1 runs the episode of seed 4 + 1
    np.testing.assert_array_equal(obs[1], lone)
    rng = np.random.default_rng(0)
    for _ in range(12):
        actions = rng.uniform(-1, 1, envs.action_space.shape).astype(np.float32)
        obs, reward, term, trunc, infos = envs.step(actions)
        lone, lone_reward, lone_term, lone_trunc, lone_info = single.step(actions[1])
        assert reward[1] == pytest.approx(lone_reward, rel=1e-6) and (term[1], trunc[1]) == (lone_term, lone_trunc)
        if term[1] or trunc[1]:
            np.testing.assert_array_equal(infos["final_obs"][1], lone)
            assert infos["final_info"]["episode_metrics"]["steps"][1] == lone_info["episode_metrics"]["steps"]
            break
        np.testing.assert_array_equal(obs[1], lone)
    else:
        pytest.fail("the episode should have ended within max_steps")


def test_the_vector_entry_point_refuses_a_render_mode():
    with pytest.raises(ValueError, match="render"):
        gymnasium.make_vec(
            "AUVCapture-v0", num_envs=2, vectorization_mode="vector_entry_point", render_mode="rgb_array"
        )


def test_gymnasium_observation_wrappers_accept_next_step_autoreset():
    from gymnasium.wrappers.vector import DictInfoToList, FlattenObservation, NormalizeObservation

    envs = gymnasium.make_vec(
        "AUVCapture-v0", num_envs=3, vectorization_mode="vector_entry_point", autoreset_mode="next_step", max_steps=8
    )
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    wrapped = DictInfoToList(FlattenObservation(NormalizeObservation(envs)))
    obs, infos = wrapped.reset(seed=0)
    assert isinstance(infos, list) and len(infos) == 3
    wrapped.action_space.seed(0)
    saw_metrics = False
    for _ in range(20):
        obs, _, term, trunc, infos = wrapped.step(wrapped.action_space.sample())
        assert obs.shape == (3, envs.single_observation_space.shape[0]) and np.isfinite(obs).all()
        for b in np.flatnonzero(term | trunc):
            assert infos[b]["episode_metrics"]["steps"] > 0
            saw_metrics = True
    assert saw_metrics
    wrapped.close()


def test_same_step_is_refused_by_gymnasiums_observation_normalizer():
    # Documents why next_step exists: Gymnasium's observation wrappers require it.
    from gymnasium.wrappers.vector import NormalizeObservation

    envs = gymnasium.make_vec(
        "AUVCapture-v0", num_envs=2, vectorization_mode="vector_entry_point", autoreset_mode="same_step"
    )
    with pytest.raises(AssertionError):
        NormalizeObservation(envs)


def test_make_vec_with_gymnasiums_defaults_takes_its_vector_wrappers_unmodified():
    # The usual lines of a Gymnasium user: make_vec without an autoreset mode, then its wrappers.
    from gymnasium.wrappers.vector import (
        ClipReward,
        DictInfoToList,
        NormalizeObservation,
        NormalizeReward,
        RecordEpisodeStatistics,
    )

    envs = gymnasium.make_vec("AUVCapture-v0", num_envs=4, vectorization_mode="vector_entry_point", max_steps=10)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    wrapped = DictInfoToList(
        RecordEpisodeStatistics(ClipReward(NormalizeReward(NormalizeObservation(envs)), -10.0, 10.0))
    )
    obs, infos = wrapped.reset(seed=0)
    assert obs.shape == (4, *envs.single_observation_space.shape) and len(infos) == 4
    assert infos[0]["episode_seed"] == 0 and infos[3]["alive"].all()
    wrapped.action_space.seed(1)
    episodes = 0
    for _ in range(24):
        obs, reward, term, trunc, infos = wrapped.step(wrapped.action_space.sample())
        assert np.isfinite(obs).all() and np.all(np.abs(reward) <= 10.0)
        for b in np.flatnonzero(term | trunc):
            assert infos[b]["episode"]["l"] == infos[b]["episode_metrics"]["steps"]  # Gymnasium's and ours agree
            assert set(infos[b]["episode_metrics"]) >= {"success", "turns_by_threshold", "collisions_by_kind"}
            episodes += 1
    assert episodes >= 4
    wrapped.close()


def _check_layout(infos: dict, every: np.ndarray, ended: np.ndarray, final: bool = False) -> None:
    """Every key has a (B,) bool mask beside it, nested dicts alike; the final_* masks are the ended worlds."""
    for key, value in infos.items():
        if key.startswith("_"):
            continue
        mask = infos[f"_{key}"]
        assert mask.dtype == bool and mask.shape == every.shape and not mask.flags.writeable, key
        is_final = final or key.startswith("final_")
        np.testing.assert_array_equal(mask, ended if is_final else every, err_msg=key)
        if isinstance(value, dict):
            _check_layout(value, every, ended, is_final)
        else:
            assert len(value) == len(every), key


def test_vector_infos_follow_gymnasiums_vector_layout():
    venv = AUVCaptureVectorEnv(4, **merge(SHORT, {"max_steps": 5}))
    every = np.ones(4, dtype=bool)
    _, infos = venv.reset(seed=0)
    _check_layout(infos, every, every)
    assert venv.metadata["name"] == "auv_capture_vector_v2"
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(12):
        *_, infos = venv.step(rng.uniform(-1, 1, (4, venv.num_agents, 2)))
        done = infos["episode_done"]
        _check_layout(infos, every, done)
        rows = np.flatnonzero(done)
        for b, metrics in zip(rows, final_metrics_of(infos["final_metrics"], rows), strict=True):
            assert metrics["steps"] == infos["final_metrics"]["steps"][b] > 0
            assert (metrics["capture_time"] is None) == (infos["final_metrics"]["capture_time"][b] == -1)
        ended += len(rows)
    assert ended >= 4
