"""pretrained:NAME and npz: policies: the weight-file format, the spec check, the shipped files."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from auv_capture_env import auv_capture_v1, make_policy
from auv_capture_env.cli import parse_overrides
from auv_capture_env.policies.base import is_policy_name, policy_names
from auv_capture_env.policies.pretrained import (
    PRETRAINED_DIR,
    PretrainedPolicy,
    PretrainedWeights,
    load_weights,
    pretrained_names,
    save_weights,
    spec_mismatches,
)
from auv_capture_env.scenarios import load_scenario


def _random_weights(config, rng: np.random.Generator, hidden: int = 8) -> PretrainedWeights:
    from auv_capture_env.env.observations import observation_layout
    from auv_capture_env.policies.pretrained import config_fields

    layout = observation_layout(config)
    d = layout.size
    return PretrainedWeights(
        weights=[rng.normal(size=(hidden, d)).astype(np.float32), rng.normal(size=(2, hidden)).astype(np.float32)],
        biases=[np.zeros(hidden, np.float32), np.zeros(2, np.float32)],
        activation="tanh",
        obs_fields=[(f.name, f.size) for f in layout],
        config=config_fields(config),
        obs_mean=np.zeros(d, np.float32),
        obs_var=np.ones(d, np.float32),
        metadata={"scenario": "random_easy", "seed": 0},
    )


def _run_steps(policy, env, seed: int, steps: int) -> None:
    observations, _ = env.reset(seed=seed)
    policy.reset(env.config, np.random.default_rng(seed))
    policy.observe(observations)
    index = {a: i for i, a in enumerate(env.possible_agents)}
    for _ in range(steps):
        if not env.agents:
            break
        actions = policy.act(env.team_view())[0]
        assert np.all(np.isfinite(actions)) and np.abs(actions).max() <= 1.0
        observations, *_ = env.step({a: actions[index[a]] for a in env.agents})
        if env.agents:
            policy.observe(observations)


def test_round_trip_and_forward(tmp_path):
    config = load_scenario("random_easy")
    w = _random_weights(config, np.random.default_rng(0))
    path = save_weights(tmp_path / "w.npz", w)
    back = load_weights(path)
    assert back.obs_fields == w.obs_fields and back.config == w.config and back.metadata == w.metadata
    obs = np.random.default_rng(1).normal(size=(5, w.obs_size)).astype(np.float32)
    expected = np.clip(np.tanh(obs @ w.weights[0].T) @ w.weights[1].T, -1, 1)
    np.testing.assert_allclose(back.actions(obs), expected, rtol=1e-5, atol=1e-6)
    with np.load(path, allow_pickle=False) as data:  # nothing in the file needs unpickling
        assert all(data[k].dtype != object for k in data.files)
    env = auv_capture_v1.parallel_env(scenario="random_easy")
    _run_steps(make_policy(f"npz:{path}"), env, seed=3, steps=5)
    assert is_policy_name(f"npz:{path}")


def test_spec_mismatch_is_a_clear_error(tmp_path):
    path = save_weights(tmp_path / "w.npz", _random_weights(load_scenario("random_easy"), np.random.default_rng(0)))
    policy = PretrainedPolicy(path)
    with pytest.raises(ValueError, match=r"sensors\.num_beams: the file has 9, the env 5"):
        policy.reset(load_scenario("random_easy", sensors={"num_beams": 5}), np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"auv\.count"):
        policy.reset(
            load_scenario("random_easy", auv={"count": 5}, capture={"num_points": 4}), np.random.default_rng(0)
        )
    with pytest.raises(ValueError, match="action_mode"):
        policy.reset(load_scenario("random_easy", action_mode="discrete"), np.random.default_rng(0))
    env = auv_capture_v1.parallel_env(scenario="random_easy", sensors={"num_beams": 5})
    lines = spec_mismatches(load_weights(path), env.config, env.observation_spec)
    assert any("observation field 'sonar': size 9 in the file, 5 in the env" in line for line in lines)


def test_bad_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_weights(tmp_path / "missing.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not a numpy"):
        load_weights(tmp_path / "junk.npz")
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(ValueError, match="missing"):
        load_weights(tmp_path / "other.npz")
    np.savez(tmp_path / "pickled.npz", format_version=np.array([{"x": 1}], dtype=object))
    with pytest.raises(ValueError):
        load_weights(tmp_path / "pickled.npz")


@pytest.mark.parametrize("name", pretrained_names())
def test_shipped_file_fits_its_env_and_runs(name):
    assert f"pretrained:{name}" in policy_names()
    weights = load_weights(PRETRAINED_DIR / f"{name}.npz")
    for key in ("recipe", "seed", "commit", "timesteps", "scenario"):
        assert key in weights.metadata, key
    overrides = parse_overrides(weights.metadata.get("scenario_overrides", []))
    env = auv_capture_v1.parallel_env(scenario=weights.metadata["scenario"], **overrides)
    assert spec_mismatches(weights, env.config, env.observation_spec) == []
    _run_steps(make_policy(f"pretrained:{name}"), env, seed=5000, steps=10)


def test_observation_options_are_part_of_the_spec(tmp_path):
    known = load_scenario("random_medium", observation={"nearest_static": 4, "team_sightings": True})
    weights = _random_weights(known, np.random.default_rng(0))
    weights.metadata["scenario_overrides"] = ["observation.nearest_static=4", "observation.team_sightings=true"]
    path = save_weights(tmp_path / "w.npz", weights)
    policy = PretrainedPolicy(path)
    policy.reset(known, np.random.default_rng(0))  # fits the config it was made for
    with pytest.raises(ValueError, match=r"observation\.nearest_static: the file has 4, the env 0.*--set observation"):
        policy.reset(load_scenario("random_medium"), np.random.default_rng(0))
    # A file written before the options existed has no such keys: its field list says what it read.
    old = _random_weights(load_scenario("random_medium"), np.random.default_rng(0))
    for key in ("observation.nearest_static", "observation.team_sightings"):
        del old.config[key]
    assert spec_mismatches(old, load_scenario("random_medium")) == []
    assert "observation.team_sightings: the file has False, the env True" in spec_mismatches(old, known)


def test_numpy_forward_equals_sb3_predict(tmp_path):
    pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from auv_capture_env.rl.export import export_policy
    from auv_capture_env.rl.vec_env import AUVCaptureSB3VecEnv

    venv = AUVCaptureSB3VecEnv(num_worlds=2, scenario="random_easy")
    env = VecNormalize(venv, norm_obs=True, norm_reward=True)
    model = PPO("MlpPolicy", env, n_steps=16, batch_size=32, n_epochs=1, seed=0, policy_kwargs={"net_arch": [16, 16]})
    model.learn(256)  # VecNormalize statistics move away from (0, 1)
    path = export_policy(model, tmp_path / "m.npz", venv.config, vec_normalize=env, metadata={"recipe": "test"})
    weights = load_weights(path)
    assert weights.metadata["recipe"] == "test" and weights.metadata["timesteps"] == model.num_timesteps
    rng = np.random.default_rng(0)
    raw = env.get_original_obs()
    obs = np.concatenate([raw, raw + rng.normal(scale=0.1, size=raw.shape).astype(np.float32)])
    expected, _ = model.predict(env.normalize_obs(obs), deterministic=True)
    np.testing.assert_allclose(weights.actions(obs), expected, rtol=1e-5, atol=1e-5)
    env.close()


@pytest.mark.parametrize("name", pretrained_names())
def test_shipped_file_is_listed_and_runs_from_the_cli(name, capsys):
    from auv_capture_env.cli import main

    assert main(["policies"]) == 0
    assert f"pretrained:{name}" in capsys.readouterr().out
    scenario = load_weights(PRETRAINED_DIR / f"{name}.npz").metadata["scenario"]
    assert main(["run", "--policy", f"pretrained:{name}", "--scenario", scenario, "--seed", "5000"]) == 0


def test_mappo_actor_exports_and_reads_only_the_own_observation(tmp_path):
    pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO

    from auv_capture_env.rl.export import export_policy
    from auv_capture_env.rl.mappo import CentralCriticPolicy, CentralStateVecEnv

    env = CentralStateVecEnv(num_worlds=2, scenario="random_easy")
    d, s = env.own_size, env.state_size
    obs = env.reset()
    assert obs.shape == (env.num_envs, d + s)
    np.testing.assert_array_equal(obs[:4, d:], np.repeat(env.vector_env.state()[:1], 4, axis=0))
    model = PPO(
        CentralCriticPolicy, env, n_steps=16, batch_size=32, n_epochs=1, seed=0,
        policy_kwargs={"net_arch": [16, 16], "actor_dim": d},
    )  # fmt: skip
    model.learn(128)
    path = export_policy(model, tmp_path / "mappo.npz", env.config, metadata={"recipe": "test"})
    weights = load_weights(path)
    assert weights.obs_size == d
    expected, _ = model.predict(obs, deterministic=True)
    np.testing.assert_allclose(weights.actions(obs[:, :d]), expected, rtol=1e-5, atol=1e-5)
    shuffled = obs.copy()
    shuffled[:, d:] = 0.0  # the actor does not read the state
    np.testing.assert_allclose(model.predict(shuffled, deterministic=True)[0], expected, rtol=1e-6, atol=1e-6)
    env.close()


def test_frame_stacked_actor_keeps_the_history_vecframestack_keeps(tmp_path):
    """Stepped side by side, the numpy policy's actions equal SB3's on VecFrameStack(VecNormalize(env))."""
    pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecFrameStack, VecNormalize

    from auv_capture_env.rl.export import export_policy
    from auv_capture_env.rl.vec_env import AUVCaptureSB3VecEnv

    venv = AUVCaptureSB3VecEnv(num_worlds=1, scenario="random_easy")
    norm = VecNormalize(venv, norm_obs=True, norm_reward=False)
    env = VecFrameStack(norm, n_stack=3)
    model = PPO("MlpPolicy", env, n_steps=16, batch_size=32, n_epochs=1, seed=0, policy_kwargs={"net_arch": [16]})
    model.learn(128)
    path = export_policy(model, tmp_path / "fs.npz", venv.config, vec_normalize=norm, frames=3)
    weights = load_weights(path)
    assert weights.frames == 3 and weights.input_size == 3 * weights.obs_size
    norm.training = False  # frozen statistics on both sides
    policy = PretrainedPolicy(weights)
    policy.reset(venv.config, np.random.default_rng(0))
    stacked = env.reset()
    n = venv.config.auv.count
    view = SimpleNamespace(x=np.zeros((1, n)))  # act() reads only the view's shape
    for _ in range(12):
        policy.observe(norm.get_original_obs().reshape(1, n, -1))
        ours = policy.act(view)  # type: ignore[arg-type]
        expected, _ = model.predict(stacked, deterministic=True)
        np.testing.assert_allclose(ours.reshape(expected.shape), expected, rtol=1e-5, atol=1e-5)
        stacked, _, dones, _ = env.step(expected)
        assert not dones.any()  # 12 steps stay inside the first episode
    env.close()
