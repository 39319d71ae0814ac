"""Malformed actions, seeds, options and configs fail loudly, naming the problem."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import OPEN_WATER, make_env, merge, random_policy

from auv_capture_env import InvalidActionError, auv_capture_v1
from auv_capture_env.core.config import config_from_dict, config_to_dict
from auv_capture_env.core.params import (
    AUVParams,
    CaptureParams,
    ConfigError,
    EnvConfig,
    StaticObstacleParams,
)
from auv_capture_env.core.step import Simulator
from auv_capture_env.env.infos import COLLISION_KINDS
from auv_capture_env.env.parallel_env import AUVCaptureEnv
from auv_capture_env.vector import AUVCaptureVectorEnv

GOOD = np.array([0.5, 0.0], dtype=np.float32)


@pytest.fixture
def env():
    e = make_env({"max_steps": 30})
    e.reset(seed=0)
    return e


@pytest.fixture
def discrete_env():
    e = make_env({"action_mode": "discrete", "max_steps": 30})
    e.reset(seed=0)
    return e


def _with(env, agent, action):
    actions = {a: GOOD for a in env.agents}
    actions[agent] = action
    return actions


# ------------------------------------------------------------------- actions
@pytest.mark.parametrize(
    "bad",
    [
        np.array([np.nan, 0.0], np.float32),
        np.array([0.0, np.inf], np.float32),
        np.array([-np.inf, 0.0]),
        [float("nan"), 0.5],
    ],
)
def test_non_finite_box_action_raises(env, bad):
    with pytest.raises(InvalidActionError, match=r"auv_2.*NaN or inf"):
        env.step(_with(env, "auv_2", bad))


@pytest.mark.parametrize(
    ("bad", "pattern"),
    [
        (np.zeros(3, np.float32), r"auv_1.*shape \(2,\).*\(3,\)"),
        (np.zeros((2, 2), np.float32), r"auv_1.*shape \(2,\).*\(2, 2\)"),
        (np.zeros((1, 2), np.float32), r"auv_1.*shape \(2,\)"),
        (np.float32(0.5), r"auv_1.*shape \(2,\).*\(\)"),
        ([0.1, 0.2, 0.3], r"auv_1.*shape \(2,\)"),
        ([0.1, [0.2]], r"auv_1.*2 real numbers"),
        (None, r"auv_1.*shape \(2,\)"),
    ],
)
def test_wrongly_shaped_box_action_raises(env, bad, pattern):
    with pytest.raises(InvalidActionError, match=pattern):
        env.step(_with(env, "auv_1", bad))


@pytest.mark.parametrize(
    ("bad", "dtype"),
    [
        (np.array(["a", "b"]), "<U1"),
        (np.array([0.1, 0.2], dtype=object), "object"),
        (np.array([0.1 + 1j, 0.2]), "complex128"),
        (np.array([True, False]), "bool"),
    ],
)
def test_non_real_dtype_box_action_raises(env, bad, dtype):
    with pytest.raises(InvalidActionError, match=rf"auv_0.*real number.*{dtype}"):
        env.step(_with(env, "auv_0", bad))


@pytest.mark.parametrize("bad", ["ab", [1 + 2j, 0.0], {"speed": 1.0}])
def test_non_numeric_box_action_object_raises(env, bad):
    with pytest.raises(InvalidActionError, match=r"auv_3"):
        env.step(_with(env, "auv_3", bad))


def test_list_of_bools_as_box_action_raises(env):
    # Regression: a plain list of bools used to be accepted as [1.0, 0.0].
    with pytest.raises(InvalidActionError, match="auv_0"):
        env.step(_with(env, "auv_0", [True, False]))


def test_list_of_numeric_strings_as_box_action_raises(env):
    # Regression: np.asarray(..., float64) parses numeric strings, so ["1", "0"] used to be accepted.
    with pytest.raises(InvalidActionError, match="auv_0"):
        env.step(_with(env, "auv_0", ["1", "0"]))


@pytest.mark.parametrize(
    ("bad", "pattern"),
    [
        (1.5, r"auv_0.*integer in 0\.\.14"),
        (np.float64(2.0), r"auv_0.*integer in 0\.\.14"),
        (True, r"auv_0.*integer in 0\.\.14"),
        ("3", r"auv_0.*integer in 0\.\.14"),
        (np.array([1, 2]), r"auv_0.*integer in 0\.\.14"),
        (15, r"auv_0.*0\.\.14, got 15"),
        (-1, r"auv_0.*0\.\.14, got -1"),
        (np.int64(100), r"auv_0.*0\.\.14, got 100"),
    ],
)
def test_bad_discrete_action_raises(discrete_env, bad, pattern):
    actions = {a: 7 for a in discrete_env.agents}
    actions["auv_0"] = bad
    with pytest.raises(InvalidActionError, match=pattern):
        discrete_env.step(actions)


@pytest.mark.parametrize("good", [0, 14, np.int64(3), np.array(4), np.array([5]), np.uint8(2)])
def test_good_discrete_actions_are_accepted(discrete_env, good):
    actions = {a: 7 for a in discrete_env.agents}
    actions["auv_0"] = good
    discrete_env.step(actions)


@pytest.mark.parametrize("agent", ["auv_9", "foo"])
def test_action_for_unknown_agent_raises(env, agent):
    actions = {a: GOOD for a in env.agents}
    actions[agent] = GOOD
    with pytest.raises(InvalidActionError, match=rf"unknown agents \['{agent}'\]"):
        env.step(actions)


def test_action_for_unknown_agent_instead_of_a_live_one_raises(env):
    actions = {a: GOOD for a in env.agents}
    del actions["auv_3"]
    actions["auv_9"] = GOOD
    with pytest.raises(InvalidActionError, match=r"unknown agents \['auv_9'\]"):
        env.step(actions)


def test_missing_action_for_live_agent_raises(env):
    actions = {a: GOOD for a in env.agents}
    del actions["auv_1"]
    with pytest.raises(InvalidActionError, match=r"missing actions for live agents \['auv_1'\]"):
        env.step(actions)
    with pytest.raises(InvalidActionError, match=r"missing actions .*'auv_0', 'auv_1', 'auv_2', 'auv_3'"):
        env.step({})


@pytest.mark.parametrize("bad", [[GOOD] * 4, (GOOD,) * 4, GOOD, None, "auv_0"])
def test_non_dict_actions_raise(env, bad):
    with pytest.raises(InvalidActionError, match="dict"):
        env.step(bad)


def _env_with_doomed_auv():
    # auv_0 starts right next to a static obstacle, facing it; with 2 capture
    # points for 4 AUVs the others carry on after it is scrapped.
    return make_env(
        OPEN_WATER,
        {
            "auv": {
                "count": 4,
                "starts": [[100.0, 100.0, 0.0], [20.0, 280.0, 0.0], [280.0, 20.0, math.pi], [280.0, 280.0, math.pi]],
            },
            "capture": {"num_points": 2},
            "static_obstacles": {"circles": [[103.0, 100.0, 2.0]]},
            "max_steps": 50,
        },
    )


def test_actions_for_a_departed_agent_are_ignored():
    env = _env_with_doomed_auv()
    env.reset(seed=0)
    stop = np.array([-1.0, 0.0], np.float32)
    actions = {a: stop for a in env.agents}
    actions["auv_0"] = np.array([1.0, 0.0], np.float32)
    _, _, term, _, infos = env.step(actions)
    assert term == {"auv_0": True, "auv_1": False, "auv_2": False, "auv_3": False}
    assert COLLISION_KINDS[infos["auv_0"]["collision_kind"]] == "static_obstacle"
    assert env.agents == ["auv_1", "auv_2", "auv_3"]
    # As PettingZoo's converters do (and TorchRL and AgileRL rely on): the action for auv_0 is ignored.
    wreck = env.world_state.copy()
    obs, _, _, _, infos = env.step(
        {a: np.array([1.0, 0.5], np.float32) if a == "auv_0" else stop for a in env.possible_agents}
    )
    assert set(obs) == set(infos) == {"auv_1", "auv_2", "auv_3"}
    assert env.world_state.auvs.x[0, 0] == wreck.auvs.x[0, 0] and env.world_state.auvs.y[0, 0] == wreck.auvs.y[0, 0]
    # A missing live agent is still an error, even beside an ignored departed one, and changes nothing.
    t_before = int(env.world_state.t[0])
    with pytest.raises(InvalidActionError, match=r"missing actions for live agents \['auv_3'\]"):
        env.step({a: stop for a in ["auv_0", "auv_1", "auv_2"]})
    assert int(env.world_state.t[0]) == t_before
    env.step({a: stop for a in env.agents})
    assert int(env.world_state.t[0]) == t_before + 1


def test_an_invalid_action_does_not_advance_the_world(env):
    before = env.world_state.copy()
    with pytest.raises(InvalidActionError):
        env.step(_with(env, "auv_2", np.array([np.nan, 0.0])))
    after = env.world_state
    assert int(after.t[0]) == int(before.t[0])
    assert np.array_equal(after.auvs.x, before.auvs.x) and np.array_equal(after.auvs.y, before.auvs.y)


def test_step_before_reset_raises():
    env = make_env({})
    with pytest.raises(RuntimeError, match=r"before reset"):
        env.step({a: GOOD for a in env.possible_agents})
    with pytest.raises(RuntimeError, match=r"before reset"):
        env.state()
    with pytest.raises(RuntimeError, match=r"before reset"):
        env.team_view()


def test_step_after_the_episode_ended_raises_unless_empty():
    env = make_env(OPEN_WATER, {"max_steps": 2})
    env.reset(seed=0)
    env.step({a: GOOD for a in env.agents})
    _, _, _, trunc, _ = env.step({a: GOOD for a in env.agents})
    assert all(trunc.values()) and env.agents == []
    with pytest.raises(RuntimeError, match=r"after the episode ended"):
        env.step({a: GOOD for a in env.possible_agents})
    with pytest.raises(RuntimeError, match=r"after the episode ended"):
        env.step({"auv_0": GOOD})
    metrics, world_t = env.episode_metrics, int(env.world_state.t[0])
    # With no agent left, the empty step is PettingZoo's no-op (SuperSuit's black_death_v3 sends it).
    assert env.step({}) == ({}, {}, {}, {}, {})
    assert env.episode_metrics is metrics and int(env.world_state.t[0]) == world_t and env.agents == []


# ------------------------------------------------------------- seeds, options
@pytest.mark.parametrize(
    ("seed", "error", "pattern"),
    [
        ("abc", TypeError, r"seed must be an int or None, got str 'abc'"),
        (1.5, TypeError, r"seed must be an int or None, got float 1\.5"),
        (True, TypeError, r"seed must be an int or None, got bool True"),
        ([1], TypeError, r"seed must be an int or None"),
        (-1, ValueError, r"seed must be non-negative, got -1"),
        (2**62, ValueError, r"seed must be at most 2\*\*62 - 1"),
        (2**64 + 1, ValueError, r"seed must be at most 2\*\*62 - 1"),
    ],
)
def test_bad_seed_raises(seed, error, pattern):
    env = make_env({})
    with pytest.raises(error, match=pattern):
        env.reset(seed=seed)
    assert env.agents == []  # nothing started
    venv = AUVCaptureVectorEnv(2)
    with pytest.raises(error, match=pattern):
        venv.reset(seed=seed)


def test_the_largest_seed_works_in_both_envs():
    from auv_capture_env.env.parallel_env import MAX_SEED

    make_env({}).reset(seed=MAX_SEED)
    venv = AUVCaptureVectorEnv(2, max_steps=2)
    _, infos = venv.reset(seed=MAX_SEED - 1)
    assert infos["episode_seed"].tolist() == [MAX_SEED - 1, MAX_SEED]
    for _ in range(2):
        _, _, _, _, infos = venv.step(np.zeros((2, venv.num_agents, 2), np.float32))
    assert infos["episode_seed"].tolist() == [0, 1]  # past MAX_SEED, episode seeds wrap around (mod 2**62)


def test_vector_episode_seeds_from_the_largest_seed_always_replay_in_the_parallel_env():
    from auv_capture_env.env.parallel_env import MAX_SEED

    venv = AUVCaptureVectorEnv(4, max_steps=2)
    _, infos = venv.reset(seed=MAX_SEED)
    seen = [infos["episode_seed"].copy()]
    obs = []
    for _ in range(6):  # three autoresets of every world
        o, _, _, _, infos = venv.step(np.zeros((4, venv.num_agents, 2), np.float32))
        seen.append(infos["episode_seed"].copy())
        obs.append(o)
    assert seen[0].tolist() == [MAX_SEED, 0, 1, 2]
    assert seen[-1].tolist() == [11, 12, 13, 14]
    lone = make_env({"max_steps": 2})
    for b, s in enumerate(seen[-1]):  # each world's episode replays alone from its reported seed
        first, _ = lone.reset(seed=int(s))
        assert np.array_equal(first["auv_0"], obs[-1][b, 0])


def test_reset_options_are_accepted_and_ignored_but_must_be_a_mapping():
    # PettingZoo's api tests pass reset(options={"options": 1}); the env has no
    # options, so any mapping is accepted and has no effect.
    env, plain = make_env({}), make_env({})
    obs, _ = env.reset(seed=0, options={"x": 1})
    ref, _ = plain.reset(seed=0)
    assert all(np.array_equal(obs[a], ref[a]) for a in ref)
    assert np.array_equal(env.state(), plain.state())
    env.reset(seed=0, options={})
    env.reset(seed=0, options=None)
    for bad in (5, "x", [("x", 1)]):
        with pytest.raises(TypeError, match=r"options must be a dict or None"):
            env.reset(seed=0, options=bad)


# ------------------------------------------------------------ clipping of Box
@pytest.mark.parametrize("mode", ["speed_turn", "velocity"])
def test_out_of_range_box_actions_behave_like_the_clipped_ones(mode):
    cfg = {"action_mode": mode, "max_steps": 25}
    env_big, env_clip = make_env(cfg), make_env(cfg)
    env_big.reset(seed=4)
    env_clip.reset(seed=4)
    rng = np.random.default_rng(0)
    for _ in range(25):
        if not env_big.agents:
            break
        raw = {a: rng.uniform(-8, 8, 2).astype(np.float32) for a in env_big.agents}
        raw["auv_0"] = np.array([5.0, -7.0], np.float32)
        clipped = {a: np.clip(v, -1, 1) for a, v in raw.items()}
        out_big = env_big.step(raw)
        out_clip = env_clip.step(clipped)
        for a in out_big[0]:
            assert np.array_equal(out_big[0][a], out_clip[0][a])
        assert out_big[1] == out_clip[1] and out_big[2] == out_clip[2] and out_big[3] == out_clip[3]
        assert env_big.agents == env_clip.agents
    # The caller's arrays are not clipped in place.
    a = np.array([5.0, -7.0], np.float32)
    env = make_env(cfg)
    env.reset(seed=0)
    env.step({agent: a for agent in env.agents})
    assert a.tolist() == [5.0, -7.0]


def test_never_a_nan_in_observations_or_rewards_during_random_rollouts():
    for cfg in (
        {},
        {"action_mode": "discrete", "current": {"kind": "double_gyre"}},
        {"auv": {"count": 6}, "current": {"kind": "vortex"}, "sensors": {"range_noise_std": 4.0}},
    ):
        env = make_env(cfg, {"max_steps": 50})
        act = random_policy(np.random.default_rng(3))
        obs, _ = env.reset(seed=1)
        for _ in range(150):
            if not env.agents:
                obs, _ = env.reset()
            assert all(np.isfinite(o).all() for o in obs.values())
            obs, rewards, _, _, infos = env.step(act(env, obs))
            assert all(math.isfinite(r) for r in rewards.values())
            for info in infos.values():
                assert np.isfinite(info["reward_parts"]).all()
                assert math.isfinite(info["distance_to_point"])


# -------------------------------------------------------------------- configs
@pytest.mark.parametrize(
    ("kwargs", "key", "pattern"),
    [
        ({"foo": 1}, "foo", "unknown key"),
        ({"auv": {"speed": 3.0}}, "auv.speed", "unknown key"),
        ({"current": {"strength": 3.0}}, "current.strength", "unknown key"),
        ({"auv": {"count": 2.5}}, "auv.count", "must be an integer, got 2.5"),
        ({"auv": {"count": "4"}}, "auv.count", "must be an integer, got '4'"),
        ({"auv": {"count": True}}, "auv.count", "must be an integer, got True"),
        ({"auv": {"count": 0}}, "auv.count", r"1\.\.16, got 0"),
        ({"auv": {"count": 17}}, "auv.count", r"1\.\.16, got 17"),
        ({"auv": {"max_speed": -1.0}}, "auv.max_speed", r"must be in \[0.001"),
        ({"auv": {"max_speed": float("nan")}}, "auv.max_speed", r"must be in \[0.001, 1e\+06\] units/step"),
        ({"auv": {"max_speed": "fast"}}, "auv.max_speed", "must be a number"),
        ({"sensors": {"half_angle": 4.0}}, "sensors.half_angle", r"must be in \[0.001, 3.14159\] rad"),
        ({"sensors": {"num_beams": 0}}, "sensors.num_beams", r"1\.\.256"),
        ({"auv": {"count": 3}}, "auv.count", "at least as many AUVs as capture points"),
        ({"auv": {"count": 6}, "capture": {"num_points": 7}}, "auv.count", r"capture points \(7\)"),
        ({"auv": {"count": 2, "starts": [[10, 10, 0]]}, "capture": {"num_points": 2}}, "auv.starts", "one"),
        (
            {"auv": {"count": 1, "starts": [[10, float("inf"), 0]]}, "capture": {"num_points": 1}},
            "auv.starts[0]",
            "finite",
        ),
        ({"static_obstacles": {"radius_range": [1, "a"]}}, "static_obstacles.radius_range[1]", "must be a number"),
        ({"current": {"times": [0, "x", 2, 3]}}, "current.times[1]", "must be a number"),
        ({"auv": {"count": 1, "starts": [[400, 10, 0]]}, "capture": {"num_points": 1}}, "auv.starts[0]", "outside"),
        ({"auv": {"count": 1, "starts": [[0.2, 10, 0]]}, "capture": {"num_points": 1}}, "auv.starts[0]", "outside"),
        ({"auv": {"starts": "corners"}}, "auv.starts", "must be a list"),
        ({"current": {"times": [0, 30, 20, 90]}}, "current.times", "strictly increasing"),
        ({"current": {"times": [0, 30], "magnitudes": [1, 2, 3]}}, "current.magnitudes", "equal lengths"),
        ({"current": {"kind": "tornado"}}, "current.kind", "must be one of"),
        ({"action_mode": "joystick"}, "action_mode", "must be one of"),
        ({"max_steps": 0}, "max_steps", r"1\.\.1000000"),
        ({"max_steps": True}, "max_steps", "must be an integer"),
        ({"moving_obstacles": {"count": 2, "motion": ["orbit"]}}, "moving_obstacles.motion", "one form per"),
        ({"moving_obstacles": {"motion": "teleport"}}, "moving_obstacles.motion", "must be one of"),
        ({"static_obstacles": {"circles": [[10, 10, -1]]}}, "static_obstacles.circles[0][2]", r"must be in \[0.001"),
        ({"target": {"position": [500, 10]}}, "target.position", "outside"),
        ({"capture": {"reassign_every_step": 1}}, "capture.reassign_every_step", "true or false"),
        ({"auv": 5}, "auv", "must be a mapping"),
    ],
)
def test_config_errors_name_the_key(kwargs, key, pattern):
    with pytest.raises(ConfigError, match=pattern) as info:
        config_from_dict(kwargs)
    assert info.value.key == key
    assert key in str(info.value)
    # The env factory raises the same error and never yields an env.
    env = None
    with pytest.raises(ConfigError) as info2:
        env = auv_capture_v1.parallel_env(**kwargs)
    assert env is None
    assert info2.value.key == key
    with pytest.raises(ConfigError):
        auv_capture_v1.env(**kwargs)
    with pytest.raises(ConfigError):
        AUVCaptureEnv(config=kwargs)


@pytest.mark.parametrize(
    ("kwargs", "key"),
    [
        ({"auv": {"count": 1, "starts": [[10, 10]]}, "capture": {"num_points": 1}}, "auv.starts[0]"),
        (
            {"auv": {"count": 2, "starts": [[10, 10, 0], [20, "a", 0]]}, "capture": {"num_points": 2}},
            "auv.starts[1][1]",
        ),
        ({"static_obstacles": {"circles": [[1, 2, 3], [1, 2]]}}, "static_obstacles.circles[1]"),
        ({"target": {"position": [1, "a"]}}, "target.position[1]"),
        ({"auv": {"max_speed_change": "a"}}, "auv.max_speed_change"),
    ],
)
def test_config_errors_inside_optional_fields_name_the_entry(kwargs, key):
    # Regression: errors inside optional (X | None) fields used to lose the entry index
    # ("auv.starts" instead of "auv.starts[0]") while plain lists kept it.
    with pytest.raises(ConfigError) as info:
        config_from_dict(kwargs)
    assert info.value.key == key


def test_config_error_is_a_value_error_with_reason():
    with pytest.raises(ValueError, match=r"auv\.count") as info:
        config_from_dict({"auv": {"count": 17}})
    assert isinstance(info.value, ConfigError)
    assert info.value.reason.startswith("must be in 1..16")


def test_config_must_be_a_mapping():
    with pytest.raises(ConfigError, match="mapping"):
        config_from_dict(5)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="mapping"):
        AUVCaptureEnv(config=[("auv", {"count": 4})])  # type: ignore[arg-type]


def test_keyword_sections_merge_over_a_config():
    base = config_from_dict({"auv": {"count": 6, "max_speed": 4.0}, "max_steps": 77})
    env = auv_capture_v1.parallel_env(config=base, auv={"count": 5})
    assert env.config.auv.count == 5 and env.config.auv.max_speed == 4.0 and env.config.max_steps == 77
    assert env.possible_agents == [f"auv_{i}" for i in range(5)]
    env = auv_capture_v1.parallel_env(config={"auv": {"count": 6}}, auv={"max_speed": 3.0})
    assert env.config.auv.count == 6 and env.config.auv.max_speed == 3.0
    with pytest.raises(ConfigError) as info:
        auv_capture_v1.parallel_env(config=base, auv={"count": 99})
    assert info.value.key == "auv.count"


def test_config_round_trips_through_plain_data():
    cfg = config_from_dict(
        merge(
            OPEN_WATER,
            {
                "auv": {"count": 3, "starts": [[10, 10, 0.5], [20, 30, 1.0], [40, 50, -2.0]], "max_speed_change": 1.5},
                "capture": {"num_points": 2, "assignment_cost": "similarity"},
                "moving_obstacles": {"count": 2, "motion": ["orbit", "patrol"]},
                "target": {"position": None, "motion": "evasive"},
                "static_obstacles": {"circles": [[100, 100, 5]]},
            },
        )
    )
    assert isinstance(cfg, EnvConfig)
    assert config_from_dict(config_to_dict(cfg)) == cfg
    assert cfg.auv.starts == ((10.0, 10.0, 0.5), (20.0, 30.0, 1.0), (40.0, 50.0, -2.0))
    assert cfg.moving_obstacles.forms == ("orbit", "patrol")
    with pytest.raises(Exception):  # noqa: B017 - frozen dataclass
        cfg.auv.count = 4  # type: ignore[misc]


def test_mapping_override_merges_into_a_dataclass_section():
    from auv_capture_env.core.params import AUVParams

    cfg = config_from_dict({"auv": AUVParams(count=6)}, auv={"max_speed": 3.0})
    assert cfg.auv.max_speed == 3.0
    assert cfg.auv.count == 6


def test_dataclass_sections_are_accepted_whole():
    from auv_capture_env.core.params import AUVParams, CurrentParams

    cfg = config_from_dict({"auv": {"count": 6}}, auv=AUVParams(max_speed=3.0), current=CurrentParams(kind="none"))
    assert cfg.auv == AUVParams(max_speed=3.0)  # a dataclass replaces the whole section
    assert cfg.current.kind == "none"


def test_an_impossible_obstacle_layout_fails_at_reset_with_a_clear_error():
    # No point of the workspace is 400 away from every start and capture point.
    env = make_env({"static_obstacles": {"count": 3, "clearance": 400.0}})
    with pytest.raises(RuntimeError, match=r"could not place 3 static obstacles with clearance 400"):
        env.reset(seed=0)
    env = make_env({"moving_obstacles": {"radius": 200.0}})
    with pytest.raises(RuntimeError, match=r"could not place 4 moving obstacles"):
        env.reset(seed=0)


@pytest.mark.parametrize(
    ("build", "pattern"),
    [
        (lambda: AUVParams(count=4.5), r"count: must be an integer, got 4\.5"),
        (lambda: AUVParams(count=True), r"count: must be an integer, got True"),
        (lambda: EnvConfig(action_mode="joystick"), r"action_mode: must be one of"),
        (lambda: EnvConfig(auv={"count": 6.5}), r"count: must be an integer"),
        (lambda: StaticObstacleParams(circles=[[1, 2]]), r"circles\[0\]: must have 3 entries"),
    ],
)
def test_a_config_built_directly_is_type_checked(build, pattern):
    # The same checks as for a file, at construction, not at the first step.
    with pytest.raises(ConfigError, match=pattern):
        build()


def test_a_config_built_directly_is_normalized_as_a_file_would_be():
    section = StaticObstacleParams(circles=[[100, 100, 5]])
    assert section.circles == ((100.0, 100.0, 5.0),) and hash(section)
    assert type(AUVParams(max_speed=5).max_speed) is float
    assert EnvConfig(auv={"count": 6}).auv == AUVParams(count=6)  # a section as a mapping, as in a file
    assert EnvConfig(auv=AUVParams(count=6), capture=CaptureParams(num_points=4)) == config_from_dict(
        {"auv": {"count": 6}, "capture": {"num_points": 4}}
    )


@pytest.mark.parametrize(
    ("sections", "key", "reason"),
    [
        ({"auv": {"body_radius": 200.0}}, "auv.body_radius", "does not fit"),
        ({"capture": {"radius": 1000.0}}, "capture.radius", "outside"),
        ({"target": {"position": [1.0, 1.0]}}, "capture.radius", "outside"),
        ({"capture": {"occupy_distance": 1.0e6}}, "capture.occupy_distance", "half the spacing"),
        ({"capture": {"num_points": 1, "occupy_distance": 1.0e6}}, "capture.occupy_distance", "without moving"),
        ({"auv": {"start_jitter": 1.0e6}}, "auv.start_jitter", "quarter"),
        (
            {"moving_obstacles": {"obstacles": [{"motion": "linear", "position": [-50.0, 100.0]}]}},
            "moving_obstacles.obstacles[0].position",
            "outside",
        ),
        (
            {"moving_obstacles": {"obstacles": [{"motion": "linear", "position": [160.0, 150.0], "speed": 0.0}]}},
            "moving_obstacles.obstacles[0]",
            "covers capture point",
        ),
        ({"static_obstacles": {"circles": [[150.0, 150.0, 4.0]]}}, "static_obstacles.circles[0]", "covers the target"),
    ],
)
def test_a_world_that_cannot_be_meant_is_refused_however_it_is_built(sections, key, reason):
    with pytest.raises(ConfigError, match=reason) as from_dict:
        config_from_dict(sections)
    assert from_dict.value.key == key
    with pytest.raises(ConfigError, match=reason):  # the same check for a config handed over as a dataclass
        AUVCaptureEnv(config=EnvConfig(**sections))  # sections given as mappings are coerced at construction
    with pytest.raises(ConfigError, match=reason):  # and for the core's own simulator: no way around it
        Simulator(EnvConfig(**sections))


def test_hand_given_starts_outside_the_workspace_are_refused_by_the_layout_check_alone():
    """One check of "starts inside the workspace": the dataclass builds, the layout check refuses it."""
    config = EnvConfig(auv={"count": 1, "starts": [[400.0, 10.0, 0.0]]}, capture={"num_points": 1})
    with pytest.raises(ConfigError, match=r"auv\.starts\[0\].*does not fit") as caught:
        Simulator(config)
    assert caught.value.key == "auv.starts[0]"


def test_reachability_on_a_huge_workspace_uses_bounded_memory():
    # The raster is coarsened to MAX_RASTER_SIDE cells a side (it was a MemoryError at 2-unit cells).
    from auv_capture_env.core.layout import MAX_RASTER_SIDE

    env = auv_capture_v1.parallel_env(
        workspace={"width": 1.0e5, "height": 1.0e5}, static_obstacles={"count": 30, "ensure_reachable": True}
    )
    env.reset(seed=0)
    assert MAX_RASTER_SIDE == 1024
