"""sb3: policies, expert demonstrations and behaviour cloning."""

from __future__ import annotations

import gymnasium
import helpers
import numpy as np
import pytest

from auv_capture_env import auv_capture_v1, make_policy, run_episode
from auv_capture_env.policies.base import is_policy_name, policy_prefixes, register_policy_prefix
from auv_capture_env.rl.demos import Demos, collect_demos, load_demos, save_demos

SMALL = helpers.merge(helpers.SMALL, {"max_steps": 40})


def test_prefix_registry():
    assert "sb3" in policy_prefixes()
    assert is_policy_name("sb3:anything.zip") and is_policy_name("greedy")
    assert not is_policy_name("sb3:") and not is_policy_name("nope:x") and not is_policy_name("nope")
    with pytest.raises(ValueError, match="already registered"):
        register_policy_prefix("sb3", lambda path: None, "again")
    with pytest.raises(ValueError, match="nothing after"):
        make_policy("sb3:")


def test_collect_demos_schema_and_round_trip(tmp_path):
    demos = collect_demos("greedy", [3, 4], config=auv_capture_v1.parallel_env(**helpers.OPEN_WATER).config)
    t = len(demos)
    assert demos.observations.shape == (t, 38) and demos.observations.dtype == np.float32
    assert demos.actions.shape == (t, 2) and np.abs(demos.actions).max() <= 1.0
    for key in ("rewards", "dones", "truncations", "episode", "agent", "step"):
        assert getattr(demos, key).shape == (t,)
    assert demos.seeds.tolist() == [3, 4] and demos.episode_success.all()
    # Each episode starts with the observations of reset(seed) and ends with one done per AUV.
    env = auv_capture_v1.parallel_env(**helpers.OPEN_WATER)
    first, _ = env.reset(seed=4)
    rows = np.flatnonzero((demos.episode == 1) & (demos.step == 0))
    np.testing.assert_array_equal(demos.observations[rows], np.stack([first[f"auv_{i}"] for i in range(4)]))
    for e in range(2):
        assert demos.dones[demos.episode == e].sum() == 4
    assert demos.episode_return[0] == pytest.approx(demos.rewards[demos.episode == 0].sum(), rel=1e-5)
    path = save_demos(tmp_path / "d.npz", demos)
    back = load_demos(path)
    for key in Demos.__dataclass_fields__:
        a, b = getattr(demos, key), getattr(back, key)
        assert np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b, key
    assert back.config.auv.count == 4


def test_returns_to_go_per_auv_episode():
    z = np.zeros(5)
    demos = Demos(
        observations=np.zeros((5, 1), np.float32), actions=np.zeros((5, 2), np.float32),
        rewards=np.array([1.0, 10.0, 2.0, 20.0, 3.0], np.float32),
        dones=np.array([False, False, False, True, True]), truncations=z.astype(bool),
        episode=np.zeros(5, np.int32), agent=np.array([0, 1, 0, 1, 0], np.int32), step=np.array([0, 0, 1, 1, 2], np.int32),
        seeds=np.zeros(1, np.int64), episode_success=np.zeros(1, bool), episode_return=np.zeros(1),
        policy="x", scenario="x", config_yaml="{}",
    )  # fmt: skip
    np.testing.assert_allclose(demos.returns_to_go(0.5), [1 + 0.5 * (2 + 0.5 * 3), 10 + 0.5 * 20, 2 + 0.5 * 3, 20, 3])


@pytest.fixture(scope="module")
def ppo_model():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO

    import auv_capture_env  # noqa: F401 - registers the ids

    return PPO("MlpPolicy", gymnasium.make("AUVCaptureSingle-v0", **SMALL), seed=0, device="cpu")


def test_behaviour_cloning_lowers_the_loss_on_the_demos(ppo_model):
    from auv_capture_env.rl.bc import bc_loss, behaviour_cloning

    demos = collect_demos("greedy", [0, 1, 2], config=auv_capture_v1.parallel_env(**SMALL).config)
    before = bc_loss(ppo_model.policy, demos.observations, demos.actions)
    result = behaviour_cloning(ppo_model.policy, demos, epochs=15, batch_size=64, seed=0)
    assert result.nll_before == pytest.approx(before)
    assert result.nll_after < before - 0.5
    assert result.nll_after == pytest.approx(bc_loss(ppo_model.policy, demos.observations, demos.actions))
    # The cloned policy's mean action is closer to the expert's than before.
    mean, _ = ppo_model.predict(demos.observations, deterministic=True)
    assert np.mean(np.abs(mean - demos.actions)) < 0.5
    with pytest.raises(ValueError, match="shape"):
        behaviour_cloning(
            ppo_model.policy,
            collect_demos(
                "greedy", [0], config=auv_capture_v1.parallel_env(auv={"count": 3}, capture={"num_points": 3}).config
            ),
        )


def test_sb3_policy_acts_on_the_env_observations(ppo_model, tmp_path):
    path = tmp_path / "shared.zip"
    ppo_model.save(path)
    policy = make_policy(f"sb3:{path}")
    assert policy.name == f"sb3:{path}"
    env = auv_capture_v1.parallel_env(**SMALL)
    # The actions are the model's predictions on the observations run_episode passes.
    seen = []
    original = policy.act

    def spy(view):
        actions = original(view)
        seen.append((policy._obs.copy(), actions))
        return actions

    policy.act = spy
    result = run_episode(env, policy, seed=2)
    assert result["policy"] == f"sb3:{path}" and result["steps"] == len(seen)
    obs, _ = env.reset(seed=2)
    np.testing.assert_array_equal(seen[0][0][0], np.stack([obs[f"auv_{i}"] for i in range(4)]))
    for observations, actions in seen:
        expected, _ = ppo_model.predict(observations[0], deterministic=True)
        np.testing.assert_allclose(actions[0], np.clip(expected, -1, 1), rtol=1e-6)


def test_sb3_policy_centralized_model_and_mismatch(tmp_path):
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO

    from auv_capture_env.rl.sb3_policy import SB3Policy

    model = PPO("MlpPolicy", gymnasium.make("AUVCapture-v0", **SMALL), seed=0, device="cpu")
    model.save(tmp_path / "central")
    policy = make_policy(f"sb3:{tmp_path / 'central'}")  # the .zip suffix may be left out
    result = run_episode(auv_capture_v1.parallel_env(**SMALL), policy, seed=0)
    assert result["steps"] >= 1
    with pytest.raises(ValueError, match="trained on another config"):
        SB3Policy(model).reset(
            auv_capture_v1.parallel_env(auv={"count": 3}, capture={"num_points": 3}).config, np.random.default_rng(0)
        )
    with pytest.raises(FileNotFoundError):
        make_policy(f"sb3:{tmp_path / 'missing.zip'}")
    (tmp_path / "junk.zip").write_text("not a model")
    with pytest.raises(ValueError, match="not a Stable-Baselines3 model"):
        make_policy(f"sb3:{tmp_path / 'junk.zip'}")


def test_load_model_reads_the_algorithm(tmp_path):
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import SAC, TD3

    from auv_capture_env.rl.sb3_policy import load_model

    for algo in (SAC, TD3):
        algo("MlpPolicy", gymnasium.make("AUVCaptureSingle-v0", **SMALL), seed=0, device="cpu").save(
            tmp_path / algo.__name__
        )
        assert type(load_model(tmp_path / f"{algo.__name__}.zip")) is algo
