"""The parameter-sharing SB3 VecEnv adapter, the ghost-slot mask and the SuperSuit route."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.vec_env import VecCheckNan

from auv_capture_env import auv_capture_v1
from auv_capture_env.rl.buffers import GhostMaskCallback, MaskedRolloutBuffer
from auv_capture_env.rl.vec_env import AUVCaptureSB3VecEnv
from auv_capture_env.vector import AUVCaptureVectorEnv

# More AUVs than capture points: AUVs are scrapped while their world goes on (ghost slots).
CROWDED = {"auv": {"count": 6}, "capture": {"num_points": 4}, "static_obstacles": {"count": 12}, "max_steps": 60}


def random_actions(venv, rng):
    return rng.uniform(-1, 1, size=(venv.num_envs, 2)).astype(np.float32)


def test_sb3_vecenv_contract_and_ghost_slots():
    venv = AUVCaptureSB3VecEnv(num_worlds=3, **CROWDED)
    assert venv.num_envs == 18 and venv.num_worlds == 3 and venv.num_agents == 6
    venv.seed(4)
    obs = venv.reset()
    space = venv.observation_space
    assert obs.shape == (18, *space.shape) and obs.dtype == np.float32
    rng = np.random.default_rng(0)
    returns = np.zeros(18)
    lengths = np.zeros(18, dtype=int)
    ghost = np.zeros(18, dtype=bool)
    counts = {"scrapped": 0, "ghost_steps": 0, "ghost_ends": 0, "episodes": 0, "metrics": 0}
    for _ in range(200):
        before = obs
        obs, rewards, dones, infos = venv.step(random_actions(venv, rng))
        assert obs.shape == before.shape and obs.dtype == np.float32
        assert rewards.shape == (18,) and rewards.dtype == np.float32 and dones.dtype == bool and len(infos) == 18
        assert all(space.contains(row) for row in obs)
        for k, info in enumerate(infos):
            assert info.get("ghost", False) == ghost[k]
            if ghost[k]:  # a scrapped AUV's slot: reward 0, observation frozen, no episode record
                counts["ghost_steps"] += 1
                assert rewards[k] == 0.0 and "episode" not in info
                if not dones[k]:
                    np.testing.assert_array_equal(obs[k], before[k])
            else:
                returns[k] += rewards[k]
                lengths[k] += 1
            if dones[k]:
                assert space.contains(info["terminal_observation"]) and "TimeLimit.truncated" in info
                assert info["world"] == k // 6 and info["auv"] == k % 6
                if ghost[k]:
                    counts["ghost_ends"] += 1
                    np.testing.assert_array_equal(info["terminal_observation"], before[k])
                    assert not info["TimeLimit.truncated"]
                    ghost[k] = False
                else:
                    counts["episodes"] += 1
                    assert info["episode"]["r"] == pytest.approx(returns[k], rel=1e-5, abs=1e-4)
                    assert info["episode"]["l"] == lengths[k]
                    if info["TimeLimit.truncated"]:
                        assert lengths[k] == CROWDED["max_steps"]
                    if "episode_metrics" not in infos[6 * (k // 6)]:  # scrapped while the world goes on
                        counts["scrapped"] += 1
                        ghost[k] = True
                        np.testing.assert_array_equal(info["terminal_observation"], obs[k])
                    returns[k], lengths[k] = 0.0, 0
                if k % 6 == 0 and "episode_metrics" in info:
                    counts["metrics"] += 1
                    assert info["is_success"] == info["episode_metrics"]["success"]
        np.testing.assert_array_equal(venv.ghost_mask, ghost)
    assert counts["scrapped"] > 0 and counts["ghost_steps"] > 0 and counts["ghost_ends"] > 0
    assert counts["metrics"] > 0 and counts["episodes"] > counts["scrapped"]


def test_slots_are_the_vector_env_rows():
    adapter = AUVCaptureSB3VecEnv(num_worlds=2, **CROWDED)
    vector = AUVCaptureVectorEnv(2, **CROWDED)
    adapter.seed(9)
    obs = adapter.reset()
    vobs, _ = vector.reset(seed=9)
    np.testing.assert_array_equal(obs, vobs.reshape(12, -1))
    rng = np.random.default_rng(1)
    for _ in range(100):
        actions = random_actions(adapter, rng)
        obs, rewards, _, _ = adapter.step(actions)
        vobs, vrewards, _, _, vinfo = vector.step(actions.reshape(2, 6, 2))
        np.testing.assert_array_equal(obs, vobs.reshape(12, -1))  # frozen rows are the vector env's too
        active = vinfo["active"].reshape(-1)
        np.testing.assert_array_equal(rewards[active], vrewards.reshape(-1)[active])


def test_same_seed_same_experience():
    def run():
        venv = AUVCaptureSB3VecEnv(num_worlds=2, **CROWDED)
        venv.seed(3)
        out = [venv.reset()]
        rng = np.random.default_rng(2)
        for _ in range(30):
            out.append(venv.step(random_actions(venv, rng))[0])
        return np.stack(out)

    np.testing.assert_array_equal(run(), run())


class _RecordGhosts(BaseCallback):
    """Keeps every step's ghost flags and the buffer's mask at the end of the first rollout."""

    def __init__(self):
        super().__init__()
        self.flags, self.active = [], None

    def _on_step(self):
        if self.active is None:
            self.flags.append([info.get("ghost", False) for info in self.locals["infos"]])
        return True

    def _on_rollout_end(self):
        if self.active is None:
            self.active = self.model.rollout_buffer.active.copy()


def test_masked_buffer_keeps_ghosts_out_of_the_minibatches():
    venv = VecCheckNan(AUVCaptureSB3VecEnv(num_worlds=2, **CROWDED), raise_exception=True)
    model = PPO(
        "MlpPolicy", venv, n_steps=64, batch_size=96, n_epochs=1, seed=0, device="cpu",
        rollout_buffer_class=MaskedRolloutBuffer, rollout_buffer_kwargs={"seed": 0},
    )  # fmt: skip
    record = _RecordGhosts()
    model.learn(64 * 12, callback=CallbackList([GhostMaskCallback(), record]))
    flags = np.array(record.flags)
    assert flags.any(), "the rollout should contain ghost slots"
    np.testing.assert_array_equal(record.active, ~flags)
    buffer = model.rollout_buffer
    served = sum(len(batch.advantages) for batch in buffer.get(96))
    assert served == buffer.num_active < buffer.active.size
    assert len(model.ep_info_buffer) > 0  # the adapter's own episode records reach SB3's logger


def test_adapter_refuses_conflicting_arguments():
    with pytest.raises(ValueError, match="not both"):
        AUVCaptureSB3VecEnv(vector_env=AUVCaptureVectorEnv(1), max_steps=10)


def test_supersuit_route_works_without_mid_episode_removal():
    ss = pytest.importorskip("supersuit")
    venv = ss.concat_vec_envs_v1(
        ss.pettingzoo_env_to_vec_env_v1(auv_capture_v1.parallel_env(max_steps=40)),
        2,
        num_cpus=0,
        base_class="stable_baselines3",
    )
    model = PPO(
        "MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, device="cpu"
    )  # no seed=: the wrapper lacks seed()
    model.learn(256)
    assert model.num_timesteps >= 256


def test_supersuit_route_fails_when_auvs_leave_mid_episode():
    # What docs/training.md ("Adapters") says: SuperSuit's converter needs every agent present at every step.
    ss = pytest.importorskip("supersuit")
    venv = ss.pettingzoo_env_to_vec_env_v1(auv_capture_v1.parallel_env(**CROWDED))
    venv.reset(seed=0)
    rng = np.random.default_rng(0)
    with pytest.raises(AssertionError, match=r"agent death|varying numbers"):
        for _ in range(500):
            venv.step(rng.uniform(-1, 1, size=(6, 2)).astype(np.float32))
