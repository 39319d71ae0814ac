"""The single-agent Gymnasium views AUVCapture-v0 and AUVCaptureSingle-v0."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import gymnasium
import helpers
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import auv_capture_env  # noqa: F401 - registers the ids
from auv_capture_env import auv_capture_v1, make_policy
from auv_capture_env.rl.gym_envs import CentralizedAUVCaptureEnv, SingleAUVCaptureEnv

ROOT = Path(__file__).resolve().parents[1]
# More AUVs than capture points: an AUV can be scrapped while its world goes on.
CROWDED = {"auv": {"count": 6}, "capture": {"num_points": 4}, "static_obstacles": {"count": 12}, "max_steps": 80}


@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        ("AUVCapture-v0", {}),
        ("AUVCapture-v0", {"action_mode": "discrete"}),
        ("AUVCaptureSingle-v0", {}),
        ("AUVCaptureSingle-v0", {"others": "apf", "agent": 2, "action_mode": "velocity"}),
    ],
)
def test_gymnasium_and_sb3_env_checkers_pass(env_id, kwargs):
    env = gymnasium.make(env_id, **kwargs)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    sb3_checker.check_env(env.unwrapped, warn=True)
    env.close()


def test_make_after_import_does_not_import_torch():
    code = (
        "import sys, gymnasium, auv_capture_env\n"
        "env = gymnasium.make('AUVCapture-v0'); env.reset(seed=0); env.step(env.action_space.sample())\n"
        "env = gymnasium.make('AUVCaptureSingle-v0'); env.reset(seed=0)\n"
        "sys.exit(3 if 'torch' in sys.modules or 'stable_baselines3' in sys.modules else 0)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr


def test_centralized_view_matches_the_parallel_env():
    view = CentralizedAUVCaptureEnv(**CROWDED)
    par = auv_capture_v1.parallel_env(**CROWDED)
    rng = np.random.default_rng(3)
    flat, info = view.reset(seed=11)
    obs, _ = par.reset(seed=11)
    n, d = 6, par.observation_spec.size
    assert flat.shape == (n * d,) and info["alive"].all()
    last = {a: obs[a] for a in par.possible_agents}
    saw_scrapped = False
    for _ in range(80):
        action = rng.uniform(-1, 1, size=2 * n).astype(np.float32)
        flat, reward, terminated, truncated, info = view.step(action)
        live = list(par.agents)
        obs, rewards, _, truncs, _ = par.step(
            {a: action[2 * i : 2 * i + 2] for i, a in enumerate(par.possible_agents) if a in live}
        )
        last.update(obs)
        np.testing.assert_array_equal(flat, np.concatenate([last[a] for a in par.possible_agents]))
        assert reward == pytest.approx(sum(rewards.values()))
        np.testing.assert_array_equal(info["alive"], par.world_state.auvs.alive[0])
        saw_scrapped |= bool(par.agents) and len(par.agents) < n
        if not par.agents:
            assert truncated == any(truncs.values()) and terminated != truncated
            assert info["episode_metrics"] == par.episode_metrics
            break
        assert not terminated and not truncated
    assert saw_scrapped, "the episode should lose an AUV while its world goes on"


def test_single_view_drives_the_teammates_with_the_named_policy():
    view = SingleAUVCaptureEnv(agent=1, others="greedy", **helpers.OPEN_WATER)
    par = auv_capture_v1.parallel_env(**helpers.OPEN_WATER)
    greedy = make_policy("greedy")
    obs1, _ = view.reset(seed=5)
    obs, _ = par.reset(seed=5)
    greedy.reset(par.config, np.random.default_rng([5, 1]))
    np.testing.assert_array_equal(obs1, obs["auv_1"])
    for _ in range(200):
        mine = np.array([1.0, 0.3], dtype=np.float32)
        scripted = greedy.act(par.team_view())[0]
        live = list(par.agents)
        obs, rewards, terms, truncs, _ = par.step({a: mine if a == "auv_1" else scripted[int(a[-1])] for a in live})
        obs1, reward, terminated, truncated, info = view.step(mine)
        np.testing.assert_array_equal(obs1, obs["auv_1"])
        assert reward == rewards["auv_1"]
        if terminated or truncated:
            assert (terminated, truncated) == (terms["auv_1"], truncs["auv_1"])
            assert "episode_metrics" in info
            break


def test_single_view_finishes_the_teammates_episode_for_its_metrics():
    # The learner (AUV 0) turns hard into the wall; five teammates remain, so the world goes on without it.
    view = SingleAUVCaptureEnv(
        agent=0, others="greedy", auv={"count": 6}, capture={"num_points": 4}, **helpers.OPEN_WATER
    )
    view.reset(seed=0)
    for _ in range(200):
        _, _, terminated, truncated, info = view.step(np.array([1.0, 1.0], dtype=np.float32))
        if terminated or truncated:
            break
    assert terminated and not info["alive"][0]
    metrics = info["episode_metrics"]
    assert metrics["collisions"] >= 1
    assert metrics["success"], "greedy teammates in open water should still capture the target"


def test_views_refuse_the_grid_observation():
    with pytest.raises(ValueError, match="vector observation"):
        CentralizedAUVCaptureEnv(grid={"enabled": True})
    with pytest.raises(ValueError, match="AUV index"):
        SingleAUVCaptureEnv(agent=4)
