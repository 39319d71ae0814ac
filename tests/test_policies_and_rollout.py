"""The floor policies through run_episode, and the episode metrics they report."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import OPEN_WATER, make_env, merge

from auv_capture_env import make_policy, policy_names, run_episode
from auv_capture_env.policies import Policy, velocity_to_action
from auv_capture_env.policies.simple import GreedyPolicy, RandomPolicy

MODES = ["speed_turn", "velocity", "discrete"]
METRIC_KEYS = {
    "success",
    "steps",
    "capture_time",
    "path_length",
    "path_length_per_auv",
    "energy",
    "energy_per_auv",
    "collisions",
    "collisions_by_kind",
    "auvs_lost",
}


def _check_metrics(m: dict, env) -> None:
    n = env.config.auv.count
    assert set(m) >= METRIC_KEYS
    assert {"seed", "policy", "return"} <= set(m)
    assert len(m["path_length_per_auv"]) == n and len(m["energy_per_auv"]) == n
    assert m["path_length"] == pytest.approx(sum(m["path_length_per_auv"]), rel=1e-12)
    assert m["energy"] == pytest.approx(sum(m["energy_per_auv"]), rel=1e-12)
    assert all(v >= 0 for v in m["path_length_per_auv"]) and all(v >= 0 for v in m["energy_per_auv"])
    assert m["collisions"] == sum(m["collisions_by_kind"].values())
    assert set(m["collisions_by_kind"]) == {"static_obstacle", "moving_obstacle", "auv", "boundary"}
    assert m["auvs_lost"] == m["collisions"]
    assert 1 <= m["steps"] <= env.config.max_steps
    if m["success"]:
        assert m["capture_time"] == m["steps"]
    else:
        assert m["capture_time"] is None
    assert math.isfinite(m["return"])


@pytest.mark.parametrize("mode", MODES)
def test_greedy_captures_in_open_water(mode):
    env = make_env(OPEN_WATER, {"action_mode": mode, "max_steps": 200})
    for seed in (0, 1):
        m = run_episode(env, make_policy("greedy"), seed=seed)
        _check_metrics(m, env)
        assert m["success"] is True, f"greedy failed in {mode} (seed {seed}): {m}"
        assert m["collisions"] == 0 and m["auvs_lost"] == 0
        assert m["policy"] == "greedy" and m["seed"] == seed
        # The success reward (10 to each of 4 AUVs) dominates the return.
        assert m["return"] > 30


@pytest.mark.parametrize("mode", MODES)
def test_greedy_with_current_compensation_captures_in_a_uniform_current(mode):
    env = make_env(
        OPEN_WATER, {"current": {"kind": "uniform", "magnitude": 2.0, "angle": math.pi / 6}, "action_mode": mode}
    )
    m = run_episode(env, make_policy("greedy", compensate_current=True), seed=3)
    _check_metrics(m, env)
    assert m["success"] is True, m


def test_current_compensation_changes_the_commands_only_when_there_is_current():
    for current, differ in (({"kind": "none"}, False), ({"kind": "uniform", "magnitude": 2.0}, True)):
        env = make_env(OPEN_WATER, {"current": current, "action_mode": "velocity"})
        env.reset(seed=0)
        view = env.team_view()
        with_comp, without = (
            make_policy("greedy", compensate_current=True),
            make_policy("greedy", compensate_current=False),
        )
        for p in (with_comp, without):
            p.reset(env.config, np.random.default_rng(0))
        a1, a2 = with_comp.act(view), without.act(view)
        assert (not np.allclose(a1, a2)) == differ
        if differ:
            # velocity mode: the command is (ground direction * speed - current) / max_speed, capped at norm 1.
            vmax = env.config.auv.max_speed
            gx, gy = view.point_x - view.x, view.point_y - view.y
            d = np.hypot(gx, gy)
            want_x = gx / d * vmax - view.current_u
            want_y = gy / d * vmax - view.current_v
            scale = np.maximum(np.hypot(want_x, want_y) / vmax, 1.0)
            np.testing.assert_allclose(a1[..., 0], want_x / vmax / scale, rtol=1e-5)
            np.testing.assert_allclose(a1[..., 1], want_y / vmax / scale, rtol=1e-5)


@pytest.mark.parametrize("mode", MODES)
def test_random_policy_runs_and_reports_consistent_metrics(mode):
    env = make_env(OPEN_WATER, {"action_mode": mode, "max_steps": 120})
    m = run_episode(env, make_policy("random"), seed=5)
    _check_metrics(m, env)
    assert m["policy"] == "random"
    # Same seed, same episode (wall-clock decision times aside).
    m2 = run_episode(env, make_policy("random"), seed=5)

    def untimed(metrics):
        return {k: v for k, v in metrics.items() if not k.startswith("decision_time")}

    assert untimed(m) == untimed(m2)


def test_run_episode_return_and_path_length_match_a_manual_rollout():
    cfg = merge(OPEN_WATER, {"current": {"kind": "uniform", "magnitude": 2.0}, "max_steps": 150})
    env = make_env(cfg)
    m = run_episode(env, make_policy("greedy"), seed=2)

    # Re-run by hand with the same seed and policy.
    env2 = make_env(cfg)
    policy = make_policy("greedy")
    env2.reset(seed=2)
    policy.reset(env2.config, np.random.default_rng([2, 1]))
    index = {a: i for i, a in enumerate(env2.possible_agents)}
    total, path = 0.0, np.zeros(env2.config.auv.count)
    energy = np.zeros(env2.config.auv.count)
    last = None
    while env2.agents:
        s = env2.world_state.auvs
        x0, y0 = s.x[0].copy(), s.y[0].copy()
        actions = policy.act(env2.team_view())[0]
        _, rewards, _, _, infos = env2.step({a: actions[index[a]] for a in env2.agents})
        total += sum(rewards.values())
        s = env2.world_state.auvs
        path += np.hypot(s.x[0] - x0, s.y[0] - y0)
        energy += s.speed[0] ** 3 * env2.config.dt
        last = infos
    assert m["return"] == pytest.approx(total, rel=1e-12)
    np.testing.assert_allclose(m["path_length_per_auv"], path, rtol=1e-9)
    assert m["success"] and m["collisions"] == 0
    np.testing.assert_allclose(m["energy_per_auv"], energy, rtol=1e-9)
    assert env2.episode_metrics["steps"] == m["steps"] and set(last) == set(env2.possible_agents)


def test_run_episode_with_frames():
    env = make_env(OPEN_WATER, {"max_steps": 3}, render_mode="rgb_array")
    m = run_episode(env, make_policy("random"), seed=0, render=True)
    assert len(m["frames"]) == m["steps"] + 1
    assert all(f.ndim == 3 and f.shape[2] == 3 and f.dtype == np.uint8 for f in m["frames"])


def test_unknown_policy_name_lists_the_available_ones():
    with pytest.raises(ValueError, match=r"unknown policy 'nope'; available: \[.*'greedy'.*'random'.*\]"):
        make_policy("nope")
    names = policy_names()
    assert {"greedy", "random"} <= set(names)
    assert all(isinstance(d, str) and d for d in names.values())


def test_policies_follow_the_protocol():
    for name in ("greedy", "random"):
        policy = make_policy(name)
        assert isinstance(policy, Policy)
        assert policy.name == name
    assert isinstance(make_policy("greedy"), GreedyPolicy)
    assert isinstance(make_policy("random"), RandomPolicy)


@pytest.mark.parametrize("mode", MODES)
def test_policy_actions_lie_in_the_action_space(mode):
    env = make_env({"action_mode": mode, "auv": {"count": 5}})
    env.reset(seed=1)
    for name in ("greedy", "random"):
        policy = make_policy(name)
        policy.reset(env.config, np.random.default_rng(0))
        actions = policy.act(env.team_view())
        assert actions.shape[:2] == (1, 5)
        for i, agent in enumerate(env.possible_agents):
            assert env.action_space(agent).contains(actions[0, i]), (name, mode, actions[0, i])


@pytest.mark.parametrize("mode", MODES)
def test_velocity_to_action_tracks_the_command(mode):
    # A command straight along the heading at full speed gives full speed and no turn.
    env = make_env({"action_mode": mode})
    cfg = env.config
    heading = np.array([[0.3]])
    v = cfg.auv.max_speed
    action = velocity_to_action(cfg, heading, v * np.cos(heading), v * np.sin(heading))
    if mode == "speed_turn":
        np.testing.assert_allclose(action[0, 0], [1.0, 0.0], atol=1e-6)
    elif mode == "velocity":
        np.testing.assert_allclose(action[0, 0], [math.cos(0.3), math.sin(0.3)], atol=1e-6)
    else:
        assert int(action[0, 0]) == 2 * 5 + 2  # full speed, straight
    # A command behind the AUV turns as hard as allowed, to the left for a target on the left.
    action = velocity_to_action(cfg, np.array([[0.0]]), np.array([[-0.1]]), np.array([[v]]))
    if mode == "speed_turn":
        assert action[0, 0, 1] == pytest.approx(1.0)
    elif mode == "discrete":
        assert int(action[0, 0]) % 5 == 4
