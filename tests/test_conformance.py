"""PettingZoo API conformance, spaces, layouts and rendering on many configs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from gymnasium import spaces
from helpers import make_env, merge, random_policy, rollout
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, render_test, seed_test

from auv_capture_env import auv_capture_v1
from auv_capture_env.env.parallel_env import AUVCaptureEnv

CONFIGS: dict[str, dict] = {
    "default": {},
    "velocity": {"action_mode": "velocity"},
    "discrete": {"action_mode": "discrete"},
    "one_auv": {"auv": {"count": 1}, "capture": {"num_points": 1}},
    "six_auvs": {"auv": {"count": 6}, "capture": {"num_points": 4}},
    "six_auvs_six_points": {"auv": {"count": 6}, "capture": {"num_points": 6}},
    "current_none": {"current": {"kind": "none"}},
    "current_uniform": {"current": {"kind": "uniform", "magnitude": 3.0, "angle": -1.0}},
    "current_piecewise": {"current": {"kind": "piecewise", "jitter": 0.3, "update_interval": 2}},
    "current_vortex": {"current": {"kind": "vortex", "num_vortices": 5}},
    "current_double_gyre": {"current": {"kind": "double_gyre", "gyre_period": 20.0}},
    "moving_orbit": {"moving_obstacles": {"motion": "orbit", "speed_range": [10.0, 14.0]}},
    "moving_patrol": {"moving_obstacles": {"motion": "patrol"}},
    "moving_random_walk": {"moving_obstacles": {"motion": "random_walk", "turn_std": 0.8}},
    "moving_per_obstacle": {"moving_obstacles": {"count": 4, "motion": ["linear", "orbit", "patrol", "random_walk"]}},
    "target_constant_velocity": {"target": {"motion": "constant_velocity", "speed": 2.0}},
    "target_random_walk": {"target": {"motion": "random_walk", "speed": 1.5}},
    "target_evasive": {"target": {"motion": "evasive", "speed": 3.0}},
    "sensor_noise": {"sensors": {"range_noise_std": 3.0, "current_noise_std": 0.5, "num_beams": 5}},
    "jitter_random_target": {"auv": {"start_jitter": 6.0}, "target": {"position": None}},
}
# Short episodes so that every api test sees resets, terminations and truncations.
SHORT = {"max_steps": 40}


@pytest.mark.parametrize("name", list(CONFIGS))
def test_parallel_api(name):
    # parallel_api_test starts with reset(seed=0, options={"options": 1}): options must be accepted.
    parallel_api_test(auv_capture_v1.parallel_env(**merge(CONFIGS[name], SHORT)), num_cycles=120)


@pytest.mark.parametrize("name", list(CONFIGS))
def test_aec_api(name):
    api_test(auv_capture_v1.env(**merge(CONFIGS[name], SHORT)), num_cycles=60)


@pytest.mark.parametrize("name", ["default", "discrete", "sensor_noise", "moving_random_walk", "target_evasive"])
def test_parallel_seed_test(name):
    cfg = merge(CONFIGS[name], SHORT)
    parallel_seed_test(lambda: auv_capture_v1.parallel_env(**cfg), num_cycles=50)


@pytest.mark.parametrize("name", ["default", "velocity", "current_vortex"])
def test_aec_seed_test(name):
    cfg = merge(CONFIGS[name], SHORT)
    seed_test(lambda: auv_capture_v1.env(**cfg), num_cycles=50)


def test_aec_factories_build_aec_envs():
    from pettingzoo import AECEnv

    for factory in (auv_capture_v1.env, auv_capture_v1.raw_env):
        env = factory(max_steps=10)
        assert isinstance(env, AECEnv)
        env.reset(seed=3)
        assert env.agents == ["auv_0", "auv_1", "auv_2", "auv_3"]
    assert isinstance(auv_capture_v1.parallel_env(), AUVCaptureEnv)


# ------------------------------------------------------------------ rendering
def test_render_test_of_pettingzoo():
    def factory(render_mode=None):
        return auv_capture_v1.env(render_mode=render_mode, max_steps=20)

    render_test(factory)


def test_render_rgb_array_frames():
    env = make_env(CONFIGS["current_vortex"], render_mode="rgb_array")
    env.reset(seed=5)
    first = env.render()
    assert isinstance(first, np.ndarray)
    assert first.ndim == 3 and first.shape[2] == 3 and first.dtype == np.uint8
    assert first.shape[0] > 50 and first.shape[1] > 50
    assert first.std() > 1.0, "a frame must not be a constant colour"
    for _ in range(5):
        env.step({a: np.array([1.0, 0.3], np.float32) for a in env.agents})
    later = env.render()
    assert later.shape == first.shape and later.dtype == np.uint8
    assert not np.array_equal(first, later), "the frame must change when the AUVs move"
    env.close()


def test_render_none_mode_returns_none():
    env = make_env({})
    assert env.render() is None
    env.reset(seed=0)
    assert env.render() is None


def test_render_rejects_unknown_mode():
    with pytest.raises(ValueError, match="render_mode"):
        auv_capture_v1.parallel_env(render_mode="ansi")


def test_render_human_mode_shows_frames_without_returning_them(monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    env = make_env({}, render_mode="human")
    env.reset(seed=0)
    assert env.render() is None
    env.step({a: np.array([1.0, 0.0], np.float32) for a in env.agents})
    assert env.render() is None
    env.close()
    env.close()  # closing twice is fine


def test_render_overlays_are_drawn_and_validated():
    env = make_env({}, render_mode="rgb_array")
    env.reset(seed=0)
    plain = env.render()
    env.set_render_overlays([{"kind": "polyline", "xy": [[20, 20], [280, 280]], "color": "magenta"}])
    assert not np.array_equal(plain, env.render())
    with pytest.raises(ValueError, match="kind"):
        env.set_render_overlays([{"kind": "hexagon"}])


def test_render_before_reset_raises():
    env = make_env({}, render_mode="rgb_array")
    with pytest.raises(RuntimeError, match="before reset"):
        env.render()


# --------------------------------------------------------------------- spaces
@pytest.mark.parametrize("name", ["default", "discrete", "one_auv", "six_auvs"])
def test_spaces_are_the_same_object_every_call(name):
    env = make_env(CONFIGS[name])
    for agent in env.possible_agents:
        assert env.observation_space(agent) is env.observation_space(agent)
        assert env.action_space(agent) is env.action_space(agent)
    env.reset(seed=0)
    before = {a: (env.observation_space(a), env.action_space(a)) for a in env.possible_agents}
    env.step({a: env.action_space(a).sample() for a in env.agents})
    env.reset(seed=1)
    for agent in env.possible_agents:
        assert env.observation_space(agent) is before[agent][0]
        assert env.action_space(agent) is before[agent][1]


@pytest.mark.parametrize(
    ("mode", "expected"),
    [("speed_turn", spaces.Box), ("velocity", spaces.Box), ("discrete", spaces.Discrete)],
)
def test_action_space_kinds(mode, expected):
    env = make_env({"action_mode": mode})
    space = env.action_space("auv_0")
    assert isinstance(space, expected)
    if expected is spaces.Box:
        assert space.shape == (2,) and space.dtype == np.float32
        assert np.all(space.low == -1.0) and np.all(space.high == 1.0)
    else:
        assert space.n == 15


@pytest.mark.parametrize("name", list(CONFIGS))
def test_observations_and_state_lie_in_their_spaces_every_step(name):
    env = make_env(CONFIGS[name], SHORT)
    records = rollout(env, random_policy(np.random.default_rng(7)), steps=90, seed=11)
    state_space = env.state_space
    n_checked = 0
    for rec in records:
        for agent, obs in rec.observations.items():
            space = env.observation_space(agent)
            assert obs.shape == space.shape and obs.dtype == np.float32
            assert np.isfinite(obs).all()
            assert space.contains(obs), f"{name}: observation of {agent} outside its space"
            n_checked += 1
    # state() after the last step (and after a fresh reset)
    for seed in (None, 3):
        if seed is not None:
            env.reset(seed=seed)
        st = env.state()
        assert st.shape == state_space.shape and st.dtype == np.float32
        assert np.isfinite(st).all()
        assert state_space.contains(st)
    assert n_checked > 90


@pytest.mark.parametrize("name", ["default", "six_auvs", "moving_per_obstacle", "current_double_gyre"])
def test_state_lies_in_state_space_every_step(name):
    env = make_env(CONFIGS[name], SHORT)
    act = random_policy(np.random.default_rng(2))
    env.reset(seed=4)
    for _ in range(60):
        if not env.agents:
            env.reset()
        st = env.state()
        assert st.shape == env.state_space.shape
        assert env.state_space.contains(st)
        env.step(act(env, {}))


@pytest.mark.parametrize("name", ["default", "one_auv", "six_auvs", "sensor_noise"])
def test_observation_spec_covers_the_vector_exactly(name):
    env = make_env(CONFIGS[name])
    obs, _ = env.reset(seed=0)
    for spec, space, vector in (
        (env.observation_spec, env.observation_space("auv_0"), obs["auv_0"]),
        (env.state_spec, env.state_space, env.state()),
    ):
        stops = 0
        covered = np.zeros(space.shape[0], dtype=int)
        for field in spec:
            sl = spec[field.name]
            assert sl.start == stops, f"{field.name} does not start where the previous field ended"
            assert sl.stop - sl.start == field.size
            covered[sl] += 1
            stops = sl.stop
            assert np.all(space.low[sl] == np.float32(field.low))
            assert np.all(space.high[sl] == np.float32(field.high))
        assert stops == len(spec) == space.shape[0] == vector.shape[0]
        assert np.all(covered == 1)
        parts = spec.unflatten(vector)
        assert list(parts) == [f.name for f in spec]
        assert np.array_equal(np.concatenate(list(parts.values())), vector)
    n = env.config.auv.count
    assert env.observation_spec["teammates"].stop - env.observation_spec["teammates"].start == 3 * (n - 1)
    assert env.observation_spec["sonar"].stop - env.observation_spec["sonar"].start == env.config.sensors.num_beams


def test_default_observation_size_follows_the_documented_table():
    # 2 + 2 + 1 + 2 + 2 + 3 + 4 + 3 (N - 1) + num_beams + 4 with N = 4, 9 beams: D = 38.
    env = auv_capture_v1.parallel_env()
    assert env.observation_space("auv_0").shape == (38,)


def test_observation_spec_fields_hold_what_they_name():
    env = make_env(CONFIGS["current_uniform"], {"auv": {"start_jitter": 4.0}, "static_obstacles": {"count": 0}})
    obs, _ = env.reset(seed=9)
    for _ in range(4):
        obs, *_ = env.step({a: np.array([0.5, 0.5], np.float32) for a in env.agents})
    assert env.agents == env.possible_agents
    cfg, spec, s = env.config, env.observation_spec, env.world_state
    w, h = cfg.workspace.width, cfg.workspace.height
    diag = math.hypot(w, h)
    for i, agent in enumerate(env.agents):
        o = spec.unflatten(obs[agent])
        x, y, psi = s.auvs.x[0, i], s.auvs.y[0, i], s.auvs.heading[0, i]
        np.testing.assert_allclose(o["position"], [x / w, y / h], rtol=1e-6)
        np.testing.assert_allclose(o["heading"], [math.cos(psi), math.sin(psi)], atol=1e-6)
        np.testing.assert_allclose(o["speed"], [s.auvs.speed[0, i] / cfg.auv.max_speed], rtol=1e-6)
        u = cfg.current.magnitude * math.cos(cfg.current.angle) / cfg.auv.max_speed
        v = cfg.current.magnitude * math.sin(cfg.current.angle) / cfg.auv.max_speed
        np.testing.assert_allclose(o["current"], [u, v], rtol=1e-6)
        tx, ty = s.target.x[0], s.target.y[0]
        np.testing.assert_allclose(o["target"][:2], [(tx - x) / diag, (ty - y) / diag], rtol=1e-5, atol=1e-7)
        np.testing.assert_allclose(o["status"][3], 1.0 - 4 / cfg.max_steps, rtol=1e-6)
        assert o["status"][0] == 1.0  # every AUV has a point (N == K)
        k = int(s.capture.assignment[0, i])
        px, py = s.capture.x[0, k], s.capture.y[0, k]
        np.testing.assert_allclose(
            o["capture_point"], [(px - x) / diag, (py - y) / diag, math.hypot(px - x, py - y) / diag], rtol=1e-5
        )
        others = [j for j in range(cfg.auv.count) if j != i]
        mates = o["teammates"].reshape(-1, 3)
        for row, j in zip(mates, others, strict=True):
            np.testing.assert_allclose(
                row, [(s.auvs.x[0, j] - x) / diag, (s.auvs.y[0, j] - y) / diag, 1.0], rtol=1e-5, atol=1e-7
            )


def test_state_spec_fields_hold_what_they_name():
    env = make_env(CONFIGS["moving_per_obstacle"], {"static_obstacles": {"count": 5}})
    env.reset(seed=2)
    for _ in range(3):
        env.step({a: np.array([0.2, 0.0], np.float32) for a in env.agents})
    cfg, s = env.config, env.world_state
    parts = env.state_spec.unflatten(env.state())
    w, h, diag, vmax = 300.0, 300.0, math.hypot(300.0, 300.0), cfg.auv.max_speed
    np.testing.assert_allclose(parts["auv_position"].reshape(-1, 2), np.c_[s.auvs.x[0] / w, s.auvs.y[0] / h], rtol=1e-6)
    np.testing.assert_array_equal(parts["auv_alive"], s.auvs.alive[0].astype(np.float32))
    np.testing.assert_allclose(
        parts["capture_points"].reshape(-1, 2), np.c_[s.capture.x[0] / w, s.capture.y[0] / h], rtol=1e-6
    )
    so = s.static_obstacles
    np.testing.assert_allclose(
        parts["static_obstacles"].reshape(-1, 3), np.c_[so.x[0] / w, so.y[0] / h, so.radius[0] / diag], rtol=1e-6
    )
    mo = s.moving_obstacles
    np.testing.assert_allclose(
        parts["moving_obstacles"].reshape(-1, 5),
        np.c_[mo.x[0] / w, mo.y[0] / h, mo.vx[0] / vmax, mo.vy[0] / vmax, mo.radius[0] / diag],
        rtol=1e-5,
        atol=1e-7,
    )
    assert parts["time_left"][0] == pytest.approx(1 - 3 / cfg.max_steps)


def test_sonar_beams_run_from_right_to_left():
    # An obstacle on the AUV's right (heading +x: right is -y) is seen by beam 0.
    env = make_env(
        {
            "auv": {"count": 1, "starts": [[100.0, 150.0, 0.0]]},
            "capture": {"num_points": 1},
            "static_obstacles": {"circles": [[100.0, 130.0, 5.0]]},
            "moving_obstacles": {"count": 0},
            "current": {"kind": "none"},
            "sensors": {"half_angle": math.pi / 2, "num_beams": 3, "sonar_range": 60.0},
        }
    )
    obs, _ = env.reset(seed=0)
    sonar = obs["auv_0"][env.observation_spec["sonar"]] * 60.0
    np.testing.assert_allclose(sonar, [15.0, 60.0, 60.0], atol=1e-4)


def test_importing_the_package_imports_neither_torch_nor_matplotlib():
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    code = (
        "import sys, auv_capture_env; from auv_capture_env import auv_capture_v1; "
        "auv_capture_v1.parallel_env().reset(seed=0); "
        "bad = [m for m in ('torch', 'matplotlib') if m in sys.modules]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=120, check=False
    )
    assert out.returncode == 0, out.stdout + out.stderr


def _max_cycles_module(**config):
    """A stand-in for the ``auv_capture_v1`` module whose ``parallel_env`` and ``env`` build ``config``."""
    import functools
    import types

    return types.SimpleNamespace(
        parallel_env=functools.partial(auv_capture_v1.parallel_env, **config),
        env=functools.partial(auv_capture_v1.env, **config),
    )


@pytest.mark.slow
def test_pettingzoo_max_cycles_test_300_of_300():
    """PettingZoo's max_cycles_test, unmodified and unseeded (OS entropy), 300 times: it passes every time.

    The test needs an episode of ``max_cycles=4`` to last 4 steps under random
    actions. On the default config that fails in about 6% of runs (18 of 300
    here; two episodes a run), and not by chance of the test: static
    obstacles keep only ``static_obstacles.clearance`` = 8 from the starts,
    an AUV covers up to ``max_speed + current`` = 7 a step, and with as many
    AUVs as capture points its collision ends the mission for every AUV in
    step 2 or 3 (see the next test). The layouts here keep every obstacle out
    of reach for 3 steps: 3 steps of the AUV (static) or of the AUV and the
    fastest moving obstacle (moving), plus the AUV's body radius; the
    corner starts are 10 from the walls, out of reach as well.
    """
    from pettingzoo.test import max_cycles_test

    cfg = auv_capture_v1.parallel_env().config
    step = cfg.auv.max_speed + cfg.current.magnitude
    static_reach = 3 * step + cfg.auv.body_radius
    moving_reach = 3 * (step + cfg.moving_obstacles.speed_range[1]) + cfg.auv.body_radius
    module = _max_cycles_module(
        static_obstacles={"clearance": math.ceil(static_reach)},
        moving_obstacles={"clearance": math.ceil(moving_reach)},
    )
    for _ in range(300):
        max_cycles_test(module)


def test_default_layouts_can_end_within_four_steps():
    """Why the default config fails max_cycles_test now and then: a static obstacle 2 steps from a start."""
    ended_early = []
    for seed in range(40):
        env = auv_capture_v1.parallel_env(max_cycles=4)
        env.reset(seed=seed)
        actions = np.random.default_rng(seed)
        steps = 0
        while env.agents and steps < 4:
            _, _, terms, truncs, infos = env.step({a: actions.uniform(-1, 1, 2) for a in env.agents})
            steps += 1
        if not env.agents and steps < 4:
            kinds = {int(info["collision_kind"]) for info in infos.values() if info["collided"]}
            ended_early.append((seed, steps, kinds))
            assert all(terms.values()) and not any(truncs.values())  # the mission failed: every AUV terminates
    assert ended_early, "some of 40 default layouts end before step 4 under random actions"
    assert all(kinds == {1} for _, _, kinds in ended_early), ended_early  # 1 = static_obstacle
