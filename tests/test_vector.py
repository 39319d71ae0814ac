"""The vectorized env: equal to B lone parallel envs step by step, autoreset, errors, spaces, Gymnasium face."""

from __future__ import annotations

import copy
import subprocess
import sys

import gymnasium
import numpy as np
import pytest
from gymnasium import spaces
from helpers import STOCHASTIC, deep_equal, make_env, merge

from auv_capture_env.core import jit
from auv_capture_env.core.random import BatchedGenerator
from auv_capture_env.env.actions import InvalidActionError
from auv_capture_env.vector import AUVCaptureGymVectorEnv, AUVCaptureVectorEnv
from auv_capture_env.vector.infos import final_metrics_of

# Every source of randomness the step draws from: random-walk obstacles and
# target, sonar range and current noise; 5 AUVs for 4 points, so a world goes
# on after losing one (dead slots, frozen rows, ignored actions).
SHORT = {"max_steps": 25}
CONFIGS = {
    "default": {},
    "stochastic": STOCHASTIC,
    "discrete": {"action_mode": "discrete", "max_steps": 10},
    "velocity": merge(STOCHASTIC, {"action_mode": "velocity"}),
}


def random_actions(venv: AUVCaptureVectorEnv, rng: np.random.Generator, alive: np.ndarray) -> np.ndarray:
    """Random valid actions; slots that are not live get garbage (NaN or out of range), which must be ignored."""
    b, n = venv.num_envs, venv.num_agents
    if isinstance(venv.single_action_space, spaces.Discrete):
        acts = rng.integers(0, venv.single_action_space.n, size=(b, n))
        acts[~alive] = -7
        return acts
    # A forward bias so that worlds also reach their points now and then.
    acts = rng.uniform(-1.0, 1.0, size=(b, n, 2)).astype(np.float32)
    acts[..., 0] = np.maximum(acts[..., 0], rng.uniform(-1, 1, size=(b, n))).astype(np.float32)
    acts[~alive] = np.nan
    return acts


def _compare_infos(vinfo: dict, b: int, i: int, info: dict) -> None:
    parts = [float(vinfo["reward_parts"][name][b, i]) for name in AUVCaptureVectorEnv.reward_part_names]
    assert parts == info["reward_parts"].tolist()
    assert bool(vinfo["collided"][b, i]) == info["collided"]
    assert int(vinfo["collision_kind"][b, i]) == info["collision_kind"]
    assert bool(vinfo["occupied"][b, i]) == info["occupied"]
    assert int(vinfo["assigned_point"][b, i]) == info["assigned_point"]
    assert float(vinfo["distance_to_point"][b, i]) == info["distance_to_point"]


def run_against_parallel(cfg: dict, num_envs: int, seed: int, steps: int, action_seed: int = 0) -> dict[str, int]:
    """Step a vector env and ``num_envs`` parallel envs side by side; assert equality; count what happened."""
    venv = AUVCaptureVectorEnv(num_envs, **cfg)
    envs = [make_env(cfg) for _ in range(num_envs)]
    obs, vinfo = venv.reset(seed=seed)
    assert obs.shape == (num_envs, venv.num_agents, venv.observation_spec.size) and obs.dtype == np.float32
    last = {}
    for b, env in enumerate(envs):
        o, info = env.reset(seed=seed + b)
        assert int(vinfo["episode_seed"][b]) == seed + b
        for i, a in enumerate(env.possible_agents):
            np.testing.assert_array_equal(obs[b, i], o[a])
            assert info[a]["assigned_point"] == vinfo["assigned_point"][b, i]
            last[b, a] = o[a]
    rng = np.random.default_rng(action_seed)
    counts = {"episodes": 0, "successes": 0, "truncations": 0, "collisions": 0, "dead_slot_steps": 0}
    alive = vinfo["alive"]
    for _ in range(steps):
        actions = random_actions(venv, rng, alive)
        obs, rewards, terms, truncs, vinfo = venv.step(actions)
        assert rewards.dtype == np.float32 and terms.dtype == truncs.dtype == bool
        counts["dead_slot_steps"] += int((~vinfo["active"]).sum())
        for b, env in enumerate(envs):
            live = list(env.agents)
            assert [a for i, a in enumerate(env.possible_agents) if vinfo["active"][b, i]] == live
            o, r, te, tr, info = env.step({a: actions[b, env.possible_agents.index(a)] for a in live})
            done = bool(vinfo["episode_done"][b])
            assert done == (not env.agents)
            seen = vinfo["final_observation"] if done else obs
            for i, a in enumerate(env.possible_agents):
                if a in o:
                    np.testing.assert_array_equal(seen[b, i], o[a], err_msg=f"world {b} {a}")
                    assert rewards[b, i] == np.float32(r[a])
                    assert bool(terms[b, i]) == te[a] and bool(truncs[b, i]) == tr[a]
                    _compare_infos(vinfo, b, i, info[a])
                    last[b, a] = o[a]
                    counts["collisions"] += info[a]["collided"]
                else:  # scrapped before this step: frozen row, nothing reported
                    np.testing.assert_array_equal(seen[b, i], last[b, a])
                    assert rewards[b, i] == 0 and not terms[b, i] and not truncs[b, i]
            if done:
                metrics = envs[b].episode_metrics
                assert vinfo["_final_metrics"][b] and vinfo["_final_observation"][b]
                assert deep_equal(final_metrics_of(vinfo["final_metrics"], np.array([b]))[0], metrics)
                counts["episodes"] += 1
                counts["successes"] += metrics["success"]
                counts["truncations"] += bool(vinfo["episode_truncated"][b])
                k = int(vinfo["episode_index"][b])
                assert int(vinfo["episode_seed"][b]) == seed + b + k * num_envs
                assert int(vinfo["final_episode_seed"][b]) == seed + b + (k - 1) * num_envs
                o, _ = env.reset(seed=int(vinfo["episode_seed"][b]))
                for i, a in enumerate(env.possible_agents):
                    np.testing.assert_array_equal(obs[b, i], o[a], err_msg=f"world {b} {a} after reset")
                    last[b, a] = o[a]
                assert vinfo["alive"][b].all()
            else:
                assert not vinfo["_final_metrics"][b] and not vinfo["final_metrics"]["_steps"][b]
                assert [bool(v) for v in vinfo["alive"][b]] == [a in env.agents for a in env.possible_agents]
        alive = vinfo["alive"]
        np.testing.assert_array_equal(venv.state()[0], envs[0].state())
    return counts


@pytest.mark.parametrize("name", list(CONFIGS))
def test_vector_env_equals_parallel_envs_step_by_step(name):
    counts = run_against_parallel(merge(SHORT, CONFIGS[name]), num_envs=6, seed=11, steps=70)
    # The run covers what it is meant to: several episodes each, ended by collisions and by truncation.
    assert counts["episodes"] >= 12
    assert counts["collisions"] > 0 and counts["truncations"] > 0


def test_worlds_that_lose_an_auv_go_on_with_frozen_rows_and_ignored_actions():
    counts = run_against_parallel(merge(STOCHASTIC, {"max_steps": 40}), num_envs=8, seed=3, steps=60, action_seed=4)
    assert counts["dead_slot_steps"] > 0


def test_successes_match_too():
    # Open water, the target close to the starts: random forward actions succeed sometimes; a
    # tiny occupancy distance is not needed since the check compares whatever happens.
    cfg = {
        "static_obstacles": {"count": 0},
        "moving_obstacles": {"count": 0},
        "current": {"kind": "none"},
        "auv": {"count": 1, "starts": [[140.0, 150.0, 0.0]]},
        "capture": {"num_points": 1, "radius": 5.0, "occupy_distance": 6.0},
        "max_steps": 12,
    }
    counts = run_against_parallel(cfg, num_envs=4, seed=0, steps=40, action_seed=1)
    assert counts["successes"] > 0


def test_batch_of_one_and_seed_continuation():
    run_against_parallel(merge(STOCHASTIC, SHORT), num_envs=1, seed=5, steps=40)
    venv = AUVCaptureVectorEnv(3, **SHORT)
    venv.reset(seed=10)
    _, infos = venv.reset()  # next episode of every world
    assert infos["episode_index"].tolist() == [1, 1, 1]
    assert infos["episode_seed"].tolist() == [13, 14, 15]


def test_same_seed_same_rollout_and_different_seeds_differ():
    def rollout(seed):
        venv = AUVCaptureVectorEnv(4, **merge(STOCHASTIC, SHORT))
        obs, infos = venv.reset(seed=seed)
        rng = np.random.default_rng(0)
        out = [obs]
        for _ in range(30):
            obs, rew, *_rest, infos = venv.step(random_actions(venv, rng, infos["alive"]))
            out += [obs, rew]
        return out

    a, b, c = rollout(1), rollout(1), rollout(2)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not np.array_equal(a[0], c[0])


def test_unseeded_reset_draws_a_seed():
    venv = AUVCaptureVectorEnv(2)
    _, infos = venv.reset()
    s = int(infos["episode_seed"][0])
    assert infos["episode_seed"].tolist() == [s, s + 1]


# ------------------------------------------------------------------ errors
@pytest.mark.parametrize("mode", ["speed_turn", "discrete"])
def test_bad_actions_raise_invalid_action_error(mode):
    venv = AUVCaptureVectorEnv(3, action_mode=mode)
    venv.reset(seed=0)
    n = venv.num_agents
    if mode == "discrete":
        good = np.zeros((3, n), dtype=np.int64)
        bad = [np.zeros((3, n + 1), dtype=np.int64), good.astype(np.float64), np.full((3, n), 15), good - 1]
    else:
        good = np.zeros((3, n, 2), dtype=np.float32)
        nan = good.copy()
        nan[1, 2, 0] = np.nan
        inf = good.copy()
        inf[0, 0, 1] = np.inf
        bad = [good[:2], good[..., :1], good.astype(bool), np.full((3, n, 2), "1"), nan, inf, [[1, 2], [3]]]
    for actions in bad:
        with pytest.raises(InvalidActionError):
            venv.step(actions)
    venv.step(good)  # the env is still usable


def test_nan_error_names_the_slot_and_matches_parallel_env():
    venv = AUVCaptureVectorEnv(2)
    venv.reset(seed=0)
    actions = np.zeros((2, 4, 2))
    actions[1, 3, 1] = np.nan
    with pytest.raises(InvalidActionError, match=r"\(1, 3\)"):
        venv.step(actions)
    env = make_env({})
    env.reset(seed=1)
    with pytest.raises(InvalidActionError):
        env.step({a: actions[1, i] for i, a in enumerate(env.possible_agents)})


def test_misuse_errors():
    with pytest.raises(ValueError):
        AUVCaptureVectorEnv(0)
    venv = AUVCaptureVectorEnv(2)
    with pytest.raises(RuntimeError):
        venv.step(np.zeros((2, 4, 2)))
    with pytest.raises(TypeError):
        venv.reset(seed=1.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        venv.reset(seed=-1)


def test_grid_observations_equal_the_parallel_envs_through_restarts():
    # One transition under both faces: the vector env has the grid observation too, world b
    # equal to a parallel env seeded seed + b (then its next episode's seed), step by step.
    cfg = merge(SHORT, {"grid": {"enabled": True}, "max_steps": 12})
    venv = AUVCaptureVectorEnv(3, **cfg)
    assert isinstance(venv.single_observation_space, spaces.Dict)
    envs = [make_env(cfg) for _ in range(3)]
    obs, vinfo = venv.reset(seed=5)
    assert venv.observation_space.contains(obs)
    for b, env in enumerate(envs):
        o, _ = env.reset(seed=5 + b)
        for i, a in enumerate(env.possible_agents):
            np.testing.assert_array_equal(obs["grid"][b, i], o[a]["grid"])
            np.testing.assert_array_equal(obs["vector"][b, i], o[a]["vector"])
    rng = np.random.default_rng(0)
    restarts = 0
    for _ in range(30):
        actions = random_actions(venv, rng, vinfo["alive"])
        obs, _, _, _, vinfo = venv.step(actions)
        for b, env in enumerate(envs):
            o, *_ = env.step({a: actions[b, env.possible_agents.index(a)] for a in env.agents})
            if vinfo["episode_done"][b]:
                final = vinfo["final_observation"]
                for i, a in enumerate(env.possible_agents):
                    if a in o:
                        np.testing.assert_array_equal(final["grid"][b, i], o[a]["grid"])
                o, _ = env.reset(seed=int(vinfo["episode_seed"][b]))
                restarts += 1
            for i, a in enumerate(env.possible_agents):
                if a in o:
                    np.testing.assert_array_equal(obs["grid"][b, i], o[a]["grid"], err_msg=f"world {b} {a}")
    assert restarts >= 3
    with pytest.raises(ValueError, match="vector observation only"):
        AUVCaptureGymVectorEnv(venv)


def test_scenario_and_config_arguments():
    venv = AUVCaptureVectorEnv(2, scenario="paper_static_current", max_steps=30)
    assert venv.config.max_steps == 30
    env = make_env({})
    assert AUVCaptureVectorEnv(2, env.config).config == env.config
    with pytest.raises(ValueError):
        AUVCaptureVectorEnv(2, config={}, scenario="paper_default")


# ------------------------------------------------------------------ spaces
@pytest.mark.parametrize("mode", ["speed_turn", "velocity", "discrete"])
def test_spaces(mode):
    venv = AUVCaptureVectorEnv(5, action_mode=mode)
    env = make_env({"action_mode": mode})
    n, d = venv.num_agents, venv.observation_spec.size
    assert venv.possible_agents == env.possible_agents and n == 4
    assert venv.single_observation_space == env.observation_space("auv_0")
    assert venv.single_action_space == env.action_space("auv_0")
    assert venv.observation_space.shape == (5, n, d)
    obs, _ = venv.reset(seed=0)
    assert venv.observation_space.contains(obs)
    rng = np.random.default_rng(0)
    for _ in range(20):
        venv.action_space.seed(int(rng.integers(1 << 30)))
        obs, *_ = venv.step(venv.action_space.sample())
        assert venv.observation_space.contains(obs)
    assert venv.action_space.shape == ((5, n) if mode == "discrete" else (5, n, 2))


def test_returned_arrays_are_the_callers():
    venv = AUVCaptureVectorEnv(2, **STOCHASTIC)
    obs, _ = venv.reset(seed=0)
    obs[:] = 0.0  # must not leak into the env (frozen rows come from its own copy)
    env = make_env(STOCHASTIC)
    env.reset(seed=0)
    obs2, *_ = venv.step(np.zeros((2, 5, 2)))
    o2, *_ = env.step({a: np.zeros(2) for a in env.agents})
    np.testing.assert_array_equal(obs2[0, 0], o2["auv_0"])


def test_state_memory_is_reported():
    venv = AUVCaptureVectorEnv(8)
    venv.reset(seed=0)
    per_world = venv.state_nbytes() / 8
    assert 500 < per_world < 20_000


# ---------------------------------------------------------- random streams
@pytest.fixture(params=["state array", "generators"])
def stream_mode(request, monkeypatch):
    """Both ways a BatchedGenerator draws: the compiled state array, and the generators with a buffer."""
    if request.param == "generators":
        monkeypatch.setattr(jit, "ENABLED", False)
    elif not jit.ENABLED:
        pytest.skip("numba missing or AUV_CAPTURE_JIT=0")
    return request.param


def test_batched_generator_rows_equal_lone_generators(stream_mode):
    seeds = [3, 4, 5]
    gens = BatchedGenerator([np.random.default_rng(s) for s in seeds], buffer_size=7)
    assert gens.uses_state_array == (stream_mode == "state array")
    lone = [np.random.default_rng(s) for s in seeds]
    u = gens.uniform(2.0, 5.0, size=(3, 4))
    r = gens.random((3, 2, 2))
    for b, g in enumerate(lone):
        np.testing.assert_array_equal(u[b], g.uniform(2.0, 5.0, size=(1, 4))[0])
        np.testing.assert_array_equal(r[b], g.random((2, 2)))
    # Normals (through the buffer: several refills, calls of different sizes) equal direct draws.
    for size in (1, 3, 5, 2, 6, 4):
        z = gens.normal(0.0, 0.3, size=(3, size))
        for b, g in enumerate(lone):
            np.testing.assert_array_equal(z[b], g.normal(0.0, 0.3, size=size))
    if stream_mode == "generators":
        with pytest.raises(RuntimeError):
            gens.uniform(size=(3,))  # numbers are buffered ahead: a uniform draw now would be out of order
    else:  # nothing is drawn ahead: a uniform draw continues every stream
        u = gens.uniform(size=(3,))
        np.testing.assert_array_equal(u, [g.uniform() for g in lone])
        for g, mine in zip(lone, gens.generators, strict=True):
            assert mine.bit_generator.state == g.bit_generator.state
    with pytest.raises(ValueError):
        gens.normal(size=(2, 3))


def test_batched_generator_without_plain_pcg64_draws_from_the_generators():
    odd = np.random.default_rng(1)
    odd.integers(0, 5, dtype=np.uint32)  # a buffered 32-bit half: not four words
    for generators in ([np.random.Generator(np.random.SFC64(0))], [odd]):
        gens = BatchedGenerator(generators, buffer_size=3)
        assert not gens.uses_state_array
        lone = copy.deepcopy(generators[0])
        np.testing.assert_array_equal(gens.random((1, 4))[0], lone.random(4))


def test_batched_generator_reseeded_rows_continue_their_new_streams(stream_mode):
    gens = BatchedGenerator([np.random.default_rng(s) for s in (0, 1)], buffer_size=5)
    gens.normal(size=(2, 2))
    gens.set_generators([1], [np.random.default_rng(9)])
    lone = np.random.default_rng(9)
    np.testing.assert_array_equal(gens.take([1]).random((1, 3))[0], lone.random(3))
    gens.refill_rows([1])
    for _ in range(4):
        np.testing.assert_array_equal(gens.normal(size=(2, 3))[1], lone.normal(size=3))


# --------------------------------------------------------- Gymnasium face
def test_gymnasium_vector_face():
    genv = AUVCaptureVectorEnv(3, **SHORT).as_gymnasium_vector()
    assert isinstance(genv, gymnasium.vector.VectorEnv) and isinstance(genv, AUVCaptureGymVectorEnv)
    assert genv.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.SAME_STEP
    assert genv.autoreset_mode == gymnasium.vector.AutoresetMode.SAME_STEP  # TorchRL's GymWrapper reads this
    assert genv.single_observation_space.shape == (4, genv.env.observation_spec.size)
    assert genv.single_action_space.shape == (4, 2)
    assert genv.observation_space == gymnasium.vector.utils.batch_space(genv.single_observation_space, 3)
    obs, _ = genv.reset(seed=0)
    assert genv.observation_space.contains(obs)
    genv.action_space.seed(0)
    ended = 0
    for _ in range(60):
        obs, reward, term, trunc, infos = genv.step(genv.action_space.sample())
        assert genv.observation_space.contains(obs)
        assert reward.shape == (3,) and reward.dtype == np.float64
        np.testing.assert_allclose(reward, infos["agent_rewards"].sum(axis=1), rtol=1e-6)
        done = term | trunc
        # As Gymnasium's own vector envs: the final keys only in steps where a world ended.
        assert ("final_obs" in infos) == bool(done.any()) == ("final_info" in infos)
        if done.any():
            np.testing.assert_array_equal(done, infos["_final_obs"])
            metrics = infos["final_info"]["episode_metrics"]
            np.testing.assert_array_equal(metrics["_steps"], done)
            for b in np.flatnonzero(done):
                assert infos["final_obs"][b].shape == obs.shape[1:]
                assert metrics["steps"][b] > 0 and isinstance(metrics["success"][b], np.bool_)
        ended += int(done.sum())
    assert ended >= 3
    genv.close()
    with pytest.raises(TypeError):
        genv.reset(seed=[0, 1, 2])  # type: ignore[arg-type]


def test_gymnasium_vector_wrappers_run():
    from gymnasium.wrappers.vector import ClipAction, DictInfoToList, RecordEpisodeStatistics

    genv = RecordEpisodeStatistics(ClipAction(AUVCaptureVectorEnv(2, **SHORT).as_gymnasium_vector()))
    genv.reset(seed=1)
    for _ in range(40):
        genv.step(genv.action_space.sample() * 3)
    assert len(genv.return_queue) > 0
    listed = DictInfoToList(AUVCaptureVectorEnv(2, action_mode="discrete").as_gymnasium_vector())
    _, infos = listed.reset(seed=0)
    assert isinstance(infos, list) and len(infos) == 2


def test_importing_the_vector_env_imports_no_torch():
    code = "import sys, auv_capture_env.vector; assert 'torch' not in sys.modules and 'matplotlib' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.skipif(jit.max_threads() < 2, reason="numba has a single thread here")
def test_threads_reach_the_vector_env_through_make_vec():
    genv = gymnasium.make_vec("AUVCapture-v0", num_envs=3, vectorization_mode="vector_entry_point", threads=2)
    assert genv.unwrapped.env.threads == 2


def test_importing_the_package_imports_no_numba():
    # numba loads at the first kernel call (core/jit.py), not at import: importing stays cheap.
    code = "import sys, auv_capture_env, auv_capture_env.vector; assert 'numba' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


# ------------------------------------------- culled and dense paths agree
def test_culled_sonar_equals_testing_every_circle(monkeypatch):
    from auv_capture_env.core import sensors
    from auv_capture_env.core.params import SensorParams, WorkspaceParams

    ws = WorkspaceParams()
    for seed in range(40):
        rng = np.random.default_rng(seed)
        params = SensorParams(
            num_beams=int(rng.integers(1, 12)),
            half_angle=float(rng.choice([0.3, np.pi / 4, 1.5, 2.5])),
            sonar_range=float(rng.uniform(10, 120)),
        )
        b, n, m = int(rng.integers(1, 6)), int(rng.integers(1, 5)), int(rng.integers(0, 30))
        x, y, h = rng.uniform(0, 300, (b, n)), rng.uniform(0, 300, (b, n)), rng.uniform(-4, 4, (b, n))
        cx = np.concatenate([rng.uniform(0, 300, (b, m)), x], axis=1)
        cy = np.concatenate([rng.uniform(0, 300, (b, m)), y], axis=1)
        cr = np.concatenate([rng.uniform(1, 15, (b, m)), np.full((b, n), 0.5)], axis=1)
        r2 = np.repeat((cr * cr)[:, None, :], n, axis=1)
        r2[:, np.arange(n), np.arange(n) + m] = -np.inf
        if seed % 2:
            r2, cx, cy = (cr * cr)[:, :m], cx[:, :m], cy[:, :m]
        alive = rng.random((b, n)) < 0.7
        monkeypatch.setattr(sensors, "_DENSE_PAIRS", 10**9)
        dense = sensors.sonar_ranges(x, y, h, cx, cy, r2, params, ws, alive=alive)
        monkeypatch.setattr(sensors, "_DENSE_PAIRS", 0)
        culled = sensors.sonar_ranges(x, y, h, cx, cy, r2, params, ws, alive=alive)
        np.testing.assert_array_equal(culled, dense)


def test_culled_collisions_equal_testing_every_pair(monkeypatch):
    from auv_capture_env.core import step as step_mod

    def run(limit):
        monkeypatch.setattr(step_mod, "_DENSE_PAIRS", limit)
        venv = AUVCaptureVectorEnv(12, **merge(STOCHASTIC, {"max_steps": 30}))
        obs, infos = venv.reset(seed=4)
        rng = np.random.default_rng(2)
        out = [obs]
        for _ in range(40):
            obs, rew, term, trunc, infos = venv.step(random_actions(venv, rng, infos["alive"]))
            out += [obs, rew, term, trunc, infos["collision_kind"], venv.world_state.auvs.min_clearance.copy()]
        return out

    dense, culled = run(10**9), run(0)
    assert all(np.array_equal(a, b) for a, b in zip(dense, culled, strict=True))
