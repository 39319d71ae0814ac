"""The observation normalizer's variance floor: numpy and SB3 agree, and small changes move the action a little."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_capture_env import auv_capture_v1
from auv_capture_env.cli import parse_overrides
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.policies.pretrained import (
    DEFAULT_OBS_VAR_FLOOR,
    PRETRAINED_DIR,
    PretrainedPolicy,
    PretrainedWeights,
    load_weights,
    pretrained_names,
    save_weights,
)

# A quarter of the Box action's range [-1, 1]: the most one small change of one input may move an action component.
ACTION_BOUND = 0.5


def small_changes(config: EnvConfig, fields: list[tuple[str, int]]) -> np.ndarray:
    """Per observation input, the observed value of a small physical change (``nan`` for on/off flags).

    Half a unit of distance for positions and offsets, half a degree of
    heading, 0.01 units/step for speeds and velocities (the current of 0.01
    of issue 33), half a unit of sonar range, one step of the time left.
    """
    diagonal = math.hypot(config.workspace.width, config.workspace.height)
    speed = 0.01 / config.auv.max_speed
    per_field = {
        "position": [0.5 / config.workspace.width, 0.5 / config.workspace.height],
        "heading": [math.radians(0.5)] * 2,
        "speed": [speed],
        "ground_velocity": [speed] * 2,
        "current": [speed] * 2,
        "capture_point": [0.5 / diagonal] * 3,
        "target": [0.5 / diagonal] * 2 + [speed] * 2,
        # has a point, occupies it, fraction of points occupied: on/off; the time left moves by one step
        "status": [math.nan] * 3 + [1.0 / config.max_steps],
    }
    out: list[float] = []
    for name, size in fields:
        if name == "teammates":  # (dx, dy, alive) per other AUV; alive is a flag
            out += [0.5 / diagonal, 0.5 / diagonal, math.nan] * (size // 3)
        elif name == "sonar":
            out += [0.5 / config.sensors.sonar_range] * size
        else:
            assert name in per_field and len(per_field[name]) == size, name  # a new field needs its change here
            out += per_field[name]
    return np.asarray(out)


def _trajectory_observations(weights: PretrainedWeights, steps: int = 30) -> tuple[EnvConfig, np.ndarray]:
    """The observations ``(T * N, D)`` of the first ``steps`` steps of the file's policy on its training scenario."""
    overrides = parse_overrides(weights.metadata.get("scenario_overrides", []))
    env = auv_capture_v1.parallel_env(scenario=weights.metadata["scenario"], **overrides)
    policy = PretrainedPolicy(weights)
    observations, _ = env.reset(seed=5000)
    policy.reset(env.config, np.random.default_rng(0))
    policy.observe(observations)
    index = {a: i for i, a in enumerate(env.possible_agents)}
    seen = []
    for _ in range(steps):
        if not env.agents:
            break
        seen.append(np.stack([observations[a] for a in env.agents]))
        actions = policy.act(env.team_view())[0]
        observations, *_ = env.step({a: actions[index[a]] for a in env.agents})
        if env.agents:
            policy.observe(observations)
    env.close()
    return env.config, np.concatenate(seen).astype(np.float32)


def _largest_action_change(weights: PretrainedWeights, config: EnvConfig, obs: np.ndarray) -> tuple[float, str]:
    """The largest change of an action component when one input moves by its small change (either sign)."""

    def act(x: np.ndarray) -> np.ndarray:  # the same observation in every stacked frame
        return weights.actions(np.tile(x, (1, weights.frames)))

    names = [f"{name}[{i}]" for name, size in weights.obs_fields for i in range(size)]
    base = act(obs)
    worst, where = 0.0, ""
    for j, delta in enumerate(small_changes(config, weights.obs_fields)):
        if np.isnan(delta):
            continue
        for sign in (1.0, -1.0):
            moved = obs.copy()
            moved[:, j] += np.float32(sign * delta)
            change = float(np.abs(act(moved) - base).max())
            if change > worst:
                worst, where = change, names[j]
    return worst, where


@pytest.mark.parametrize("name", pretrained_names())
def test_small_physical_changes_move_every_shipped_action_a_little(name):
    weights = load_weights(PRETRAINED_DIR / f"{name}.npz")
    assert weights.config["action_mode"] != "discrete"  # the bound is for the Box action
    config, obs = _trajectory_observations(weights)
    worst, where = _largest_action_change(weights, config, obs)
    assert worst <= ACTION_BOUND, f"{name}: a small change of {where} moves the action by {worst:.3f}"


def test_without_the_floor_a_constant_input_saturates():
    """The same check fails on plain ``VecNormalize`` statistics: what the floor is for."""
    weights = load_weights(PRETRAINED_DIR / "ippo_random_easy.npz")
    config, obs = _trajectory_observations(weights)
    worst, where = _largest_action_change(dataclasses.replace(weights, obs_var_floor=0.0), config, obs)
    assert worst > 1.0, (worst, where)
    # The inputs that are constant on random_easy (no current, a static target) are where it blows up.
    assert where.split("[")[0] in ("current", "target", "teammates", "status"), where


def test_floor_is_stored_and_files_without_it_get_the_default(tmp_path):
    weights = load_weights(PRETRAINED_DIR / "ippo_random_easy.npz")
    assert (
        load_weights(save_weights(tmp_path / "zero.npz", dataclasses.replace(weights, obs_var_floor=0.0))).obs_var_floor
        == 0.0
    )
    path = save_weights(tmp_path / "f.npz", dataclasses.replace(weights, obs_var_floor=0.25))
    assert load_weights(path).obs_var_floor == 0.25
    with np.load(path, allow_pickle=False) as data:
        old = {k: data[k] for k in data.files if k != "obs_var_floor"}
    np.savez(tmp_path / "old.npz", **old)  # a file written before the member existed
    assert load_weights(tmp_path / "old.npz").obs_var_floor == DEFAULT_OBS_VAR_FLOOR
    with pytest.raises(ValueError, match="obs_var_floor"):
        save_weights(tmp_path / "bad.npz", dataclasses.replace(weights, obs_var_floor=-1.0))


def test_floor_changes_nothing_at_the_training_mean():
    """Where every input sits at its training mean, the floor leaves the network's input at 0."""
    weights = load_weights(PRETRAINED_DIR / "ippo_random_easy.npz")
    assert weights.obs_mean is not None
    plain = dataclasses.replace(weights, obs_var_floor=0.0)
    np.testing.assert_array_equal(weights.normalize(weights.obs_mean), plain.normalize(weights.obs_mean))
    # An input that varied in training (well above the floor) is normalized as before.
    assert weights.obs_var is not None
    varied = np.flatnonzero(weights.obs_var > 10 * DEFAULT_OBS_VAR_FLOOR)
    x = weights.obs_mean + np.float32(0.05)
    np.testing.assert_array_equal(weights.normalize(x)[varied], plain.normalize(x)[varied])


def test_floored_vecnormalize_trains_what_the_numpy_forward_pass_reads(tmp_path):
    pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from auv_capture_env.rl.export import export_policy
    from auv_capture_env.rl.normalize import FlooredVecNormalize
    from auv_capture_env.rl.vec_env import AUVCaptureSB3VecEnv

    venv = AUVCaptureSB3VecEnv(num_worlds=2, scenario="random_easy")
    env = FlooredVecNormalize(venv, var_floor=0.01, norm_obs=True, norm_reward=True)
    model = PPO("MlpPolicy", env, n_steps=16, batch_size=32, n_epochs=1, seed=0, policy_kwargs={"net_arch": [16]})
    model.learn(256)
    raw = env.get_original_obs()
    constant = env.obs_rms.var < 1e-6  # the current and the static target's velocity on random_easy
    assert constant.any()
    moved = raw.copy()
    moved[:, constant] += np.float32(0.002)
    normalized = env.normalize_obs(moved)
    assert np.abs(normalized[:, constant] - env.normalize_obs(raw)[:, constant]).max() < 0.021
    np.testing.assert_allclose(env.unnormalize_obs(normalized), moved, rtol=1e-5, atol=1e-5)
    path = export_policy(model, tmp_path / "m.npz", venv.config, vec_normalize=env)
    weights = load_weights(path)
    assert weights.obs_var_floor == 0.01
    expected, _ = model.predict(normalized, deterministic=True)
    np.testing.assert_allclose(weights.actions(moved), expected, rtol=1e-5, atol=1e-5)
    # A plain VecNormalize is recorded with floor 0, as it normalized.
    plain = VecNormalize(venv, norm_obs=True)
    assert load_weights(export_policy(model, tmp_path / "p.npz", venv.config, vec_normalize=plain)).obs_var_floor == 0
    with pytest.raises(ValueError, match="var_floor"):
        FlooredVecNormalize(venv, var_floor=-1.0)
    env.close()
