"""The usual SuperSuit routes to Stable-Baselines3 PPO, on ``auv_capture_v1`` unmodified (issues 15, 35).

``pettingzoo_env_to_vec_env_v1`` + ``concat_vec_envs_v1(base_class="stable_baselines3")``
works whenever no AUV leaves while others go on: with as many AUVs as capture
points (the default, 4 for 4) one collision ends the mission for every AUV,
so the set of agents is constant within an episode. With more AUVs than
points SuperSuit's ``MarkovVectorEnv`` refuses the env (agents leave), and
SuperSuit's usual answer is ``black_death_v3``: it keeps every agent, gives
the scrapped ones zero observations and rewards, and reports the end of the
episode one step after the env's (it needs every agent terminated *and*
truncated, ``supersuit/multiagent_wrappers/black_death.py`` line 43, which
only the ``all()`` over the empty step after the env's end gives). The
project's own ``AUVCaptureSB3VecEnv`` (``auv_capture_env.rl.vec_env``)
reports each AUV's end in its own step.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("torch")
ss = pytest.importorskip("supersuit")
sb3 = pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.utils import set_random_seed  # noqa: E402
from stable_baselines3.common.vec_env import VecMonitor  # noqa: E402

from auv_capture_env import auv_capture_v1  # noqa: E402

pytestmark = pytest.mark.supersuit

STEPS = 256


def supersuit_vec_env(num_vec_envs: int = 2, seed: int = 0, **kwargs):
    """SuperSuit's SB3 VecEnv of ``num_vec_envs`` worlds, their generators seeded ``seed``, ``seed + 1``, ...

    SuperSuit's SB3 wrapper cannot be seeded the SB3 way: ``venv.seed()`` (and
    ``venv.reset(seed=...)``, ``PPO(..., seed=...)``) raise ``AttributeError:
    'ConcatVecEnv' object has no attribute 'seed'``. Its inner ``ConcatVecEnv.reset(seed=...)`` seeds the
    worlds; SB3's later ``reset()`` without a seed continues their generators.
    """
    env = auv_capture_v1.parallel_env(**kwargs)
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    venv = ss.concat_vec_envs_v1(vec, num_vec_envs, num_cpus=0, base_class="stable_baselines3")
    venv.venv.reset(seed=seed)
    return venv


def test_supersuit_sb3_wrapper_cannot_be_seeded_the_sb3_way():
    """SuperSuit 3.11 with SB3 2.x: ``venv.seed()`` and so ``PPO(..., seed=...)`` raise; seed as above instead."""
    venv = supersuit_vec_env(1)
    with pytest.raises(AttributeError, match="seed"):
        venv.seed(0)
    with pytest.raises(AttributeError, match="seed"):
        PPO("MlpPolicy", venv, n_steps=32, seed=0, device="cpu")


def test_ppo_through_supersuit_default_config():
    """4 AUVs for 4 points: agents never leave mid-episode; PPO trains a few hundred steps across resets."""
    venv = VecMonitor(supersuit_vec_env(2, max_steps=50))
    assert venv.num_envs == 8  # 2 worlds x 4 AUVs, one SB3 slot per AUV
    set_random_seed(0)  # PPO(seed=0) would call venv.seed(), which SuperSuit's wrapper lacks
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, device="cpu", verbose=0)
    model.learn(total_timesteps=STEPS)
    assert model.num_timesteps >= STEPS
    # Episodes ended (collisions or the 50-step limit) and VecMonitor counted them.
    assert len(model.ep_info_buffer) > 0
    assert all(np.isfinite(ep["r"]) for ep in model.ep_info_buffer)
    venv.close()


def test_supersuit_vec_env_steps_and_ends_episodes():
    """The SB3 face's dones and terminal observations: every slot of a world ends together."""
    venv = supersuit_vec_env(1, seed=1, max_steps=30)
    obs = venv.reset()
    assert obs.shape == (4, 38)
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(120):
        actions = rng.uniform(-1, 1, (4, 2)).astype(np.float32)
        obs, rewards, dones, infos = venv.step(actions)
        assert obs.shape == (4, 38) and rewards.shape == (4,)
        assert dones.all() or not dones.any()  # no agent leaves alone when AUVs = points
        if dones.any():
            ends += 1
            assert all("terminal_observation" in info for info in infos)
            assert all(set(info) >= {"reward_parts", "collided", "occupied"} for info in infos)
    assert ends >= 4  # 30-step episodes at most
    venv.close()


def test_supersuit_refuses_agents_that_leave():
    """6 AUVs for 4 points: the first collision leaves 5 AUVs going on; MarkovVectorEnv refuses it."""
    venv = supersuit_vec_env(1, auv={"count": 6}, max_steps=200)
    venv.reset()
    rng = np.random.default_rng(0)
    with pytest.raises(AssertionError, match="does not support environments with varying numbers of active agents"):
        for _ in range(200):
            venv.step(rng.uniform(-1, 1, (6, 2)).astype(np.float32))


def test_black_death_v3_ends_the_episode_one_step_after_the_env():
    """SuperSuit 3.11's black_death_v3 with 6 AUVs for 4 points: scrapped AUVs go on as zeros, the end comes a step late.

    Its ``env_is_done = (terminations & truncations).all()`` is never true on a
    step of the env (no agent is both terminated and truncated), so it hides
    every end, the scrapped AUV's own included; once the env's episode has
    ended it calls ``env.step({})``, which returns empty dicts, and the
    ``all()`` over no agent ends the wrapper's episode: every agent is then
    terminated and truncated, with a zero observation and reward 0.
    """
    env = ss.black_death_v3(auv_capture_v1.parallel_env(auv={"count": 6}, max_steps=200))
    env.reset(seed=0)
    inner = env.unwrapped
    rng = np.random.default_rng(0)
    saw_leave = False
    for _ in range(200):
        actions = {a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents}
        _, _, terms, truncs, _ = env.step(actions)
        assert not any(terms.values()) and not any(truncs.values())
        assert env.agents == env.possible_agents
        saw_leave |= 0 < len(inner.agents) < len(inner.possible_agents)
        if not inner.agents:
            break
    else:
        pytest.fail("the env's episode should end within 200 steps")
    assert saw_leave and inner.episode_metrics is not None
    obs, rewards, terms, truncs, _ = env.step({a: np.zeros(2, np.float32) for a in env.agents})
    assert all(terms.values()) and all(truncs.values()) and set(terms) == set(env.possible_agents)
    assert all(not o.any() for o in obs.values()) and not any(rewards.values())
    assert env.agents == []
    obs, _ = env.reset(seed=1)
    assert set(obs) == set(env.possible_agents) == set(inner.agents)


def test_black_death_v3_reports_truncation_one_step_late():
    """Truncation at max_steps: the wrapper reports it on the step after the env's last (4 AUVs, open water, at rest)."""
    env = ss.black_death_v3(
        auv_capture_v1.parallel_env(
            max_steps=10, static_obstacles={"count": 0}, moving_obstacles={"count": 0}, current={"kind": "none"}
        )
    )
    env.reset(seed=0)
    for _ in range(10):
        _, _, terms, truncs, _ = env.step({a: np.array([-1.0, 0.0], np.float32) for a in env.agents})
        assert not any(terms.values()) and not any(truncs.values())
    assert env.unwrapped.agents == []  # the env truncated every AUV at step 10
    _, _, terms, truncs, _ = env.step({a: np.array([-1.0, 0.0], np.float32) for a in env.agents})
    assert all(truncs.values()) and len(truncs) == 4


def test_ppo_through_supersuit_black_death_six_auvs_four_points():
    """The SuperSuit route for more AUVs than points: black_death_v3, its vec env, SB3 PPO across episode ends."""
    env = ss.black_death_v3(auv_capture_v1.parallel_env(auv={"count": 6}, max_steps=40))
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    venv = ss.concat_vec_envs_v1(vec, 2, num_cpus=0, base_class="stable_baselines3")
    venv.venv.reset(seed=0)
    venv = VecMonitor(venv)
    assert venv.num_envs == 12  # 2 worlds x 6 AUVs
    set_random_seed(0)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, device="cpu", verbose=0)
    model.learn(total_timesteps=3 * STEPS)  # 64 steps per world: past the 40-step limit at least once
    assert model.num_timesteps >= 3 * STEPS
    assert len(model.ep_info_buffer) > 0
    assert all(np.isfinite(ep["r"]) for ep in model.ep_info_buffer)
    venv.close()


def test_project_sb3_vec_env_handles_agents_that_leave():
    """What to use instead with more AUVs than points: the project's AUVCaptureSB3VecEnv, PPO a few hundred steps."""
    from auv_capture_env.rl.vec_env import AUVCaptureSB3VecEnv

    venv = AUVCaptureSB3VecEnv(num_worlds=2, auv={"count": 6}, max_steps=60)
    assert venv.num_envs == 12
    venv.seed(0)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu", verbose=0)
    model.learn(total_timesteps=STEPS)
    assert model.num_timesteps >= STEPS
    assert len(model.ep_info_buffer) > 0
    venv.close()
