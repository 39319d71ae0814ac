"""The optional egocentric grid observation: API conformance, spaces, geometry and bounds."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from gymnasium import spaces
from helpers import deep_equal, make_env, merge, random_policy, rollout
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test

from auv_capture_env import auv_capture_v1
from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.currents import current_velocity
from auv_capture_env.core.params import ConfigError
from auv_capture_env.core.step import Simulator
from auv_capture_env.env.grid import GRID_CHANNELS, GridBuilder

GRID = {"grid": {"enabled": True}}
SHORT = {"max_steps": 40}
CH = {name: i for i, name in enumerate(GRID_CHANNELS)}

# PettingZoo's checks recommend plain Box observations and warn on dicts; that is expected here.
pytestmark = pytest.mark.filterwarnings(
    "ignore:Observation is not a NumPy array:UserWarning",
    "ignore:Observation space for each agent probably should be:UserWarning",
)

API_CONFIGS: dict[str, dict] = {
    "heading_up": {},
    "world_aligned_discrete": {"grid": {"heading_up": False, "size": 7, "cell_size": 8.0}, "action_mode": "discrete"},
    "six_auvs_noise_vortex": {
        "auv": {"count": 6},
        "current": {"kind": "vortex"},
        "sensors": {"current_noise_std": 0.5, "range_noise_std": 2.0},
        "grid": {"size": 15, "cell_size": 3.0},
    },
    "one_auv_gyre": {"auv": {"count": 1}, "capture": {"num_points": 1}, "current": {"kind": "double_gyre"}},
}


def grid_env(*configs: dict):
    return make_env(GRID, *configs)


# A bare world to place things by hand: no random obstacles, no current.
def bare(**sections) -> dict:
    base = {
        "auv": {"count": 1, "starts": [[100.0, 150.0, 0.0]]},
        "capture": {"num_points": 1},
        "static_obstacles": {"count": 0},
        "moving_obstacles": {"count": 0},
        "current": {"kind": "none"},
        "grid": {"enabled": True, "size": 11, "cell_size": 5.0},
    }
    return merge(base, sections)


def first_grid(env, agent: str = "auv_0") -> np.ndarray:
    obs, _ = env.reset(seed=0)
    return obs[agent]["grid"]


def marked(channel: np.ndarray) -> set[tuple[int, int]]:
    return {(int(r), int(c)) for r, c in np.argwhere(channel > 0.5)}


# ------------------------------------------------------------------ PettingZoo API
@pytest.mark.parametrize("name", list(API_CONFIGS))
def test_parallel_api_with_grid(name):
    # parallel_api_test passes reset options ({"options": 1}); the env ignores them.
    parallel_api_test(auv_capture_v1.parallel_env(**merge(GRID, API_CONFIGS[name], SHORT)), num_cycles=120)


@pytest.mark.parametrize("name", list(API_CONFIGS))
def test_aec_api_with_grid(name):
    api_test(auv_capture_v1.env(**merge(GRID, API_CONFIGS[name], SHORT)), num_cycles=60)


@pytest.mark.parametrize("name", ["heading_up", "six_auvs_noise_vortex"])
def test_parallel_seed_test_with_grid(name):
    cfg = merge(GRID, API_CONFIGS[name], SHORT)
    parallel_seed_test(lambda: auv_capture_v1.parallel_env(**cfg), num_cycles=50)


# ------------------------------------------------------------------ spaces
def test_grid_space_is_a_dict_of_the_vector_box_and_the_grid_box():
    plain, env = make_env({}), grid_env()
    space = env.observation_space("auv_0")
    assert isinstance(space, spaces.Dict) and set(space.spaces) == {"vector", "grid"}
    assert space["vector"] == plain.observation_space("auv_0")
    grid = space["grid"]
    assert isinstance(grid, spaces.Box) and grid.dtype == np.float32
    assert grid.shape == (len(GRID_CHANNELS), 11, 11)
    assert np.isfinite(grid.low).all() and np.isfinite(grid.high).all()
    assert env.grid_channels == GRID_CHANNELS and len(env.grid_channels) == grid.shape[0]
    # The current channels share the vector's current bound, the others are in [0, 1].
    cur = plain.observation_spec["current"]
    for c in (CH["current_u"], CH["current_v"]):
        assert np.all(grid.low[c] == plain.observation_space("auv_0").low[cur][0])
        assert np.all(grid.high[c] == plain.observation_space("auv_0").high[cur][0])
    for c in (CH["static_obstacles"], CH["moving_obstacles"], CH["teammates"], CH["capture_point"], CH["outside"]):
        assert np.all(grid.low[c] == 0.0) and np.all(grid.high[c] == 1.0)
    # observation_spec stays the vector layout.
    assert env.observation_spec.size == plain.observation_spec.size == space["vector"].shape[0]


def test_grid_spaces_are_the_same_object_every_call():
    env = grid_env()
    before = {a: env.observation_space(a) for a in env.possible_agents}
    assert len({id(s) for s in before.values()}) == 1  # one object shared by all agents
    env.reset(seed=0)
    env.step({a: env.action_space(a).sample() for a in env.agents})
    env.reset(seed=1)
    assert all(env.observation_space(a) is before[a] for a in env.possible_agents)


def test_disabled_grid_keeps_the_plain_box_observation():
    env = make_env({})
    assert isinstance(env.observation_space("auv_0"), spaces.Box)
    assert env.grid_channels == ()
    obs, _ = env.reset(seed=0)
    assert isinstance(obs["auv_0"], np.ndarray)


@pytest.mark.parametrize("name", list(API_CONFIGS))
def test_grid_observations_lie_in_their_space_every_step(name):
    env = grid_env(API_CONFIGS[name], SHORT)
    records = rollout(env, random_policy(np.random.default_rng(3)), steps=80, seed=5)
    checked = 0
    for rec in records:
        for agent, obs in rec.observations.items():
            space = env.observation_space(agent)
            assert set(obs) == {"vector", "grid"}
            g = obs["grid"]
            assert g.shape == space["grid"].shape and g.dtype == np.float32
            assert obs["vector"].shape == space["vector"].shape and obs["vector"].dtype == np.float32
            assert np.isfinite(g).all()
            assert space.contains(obs), f"{name}: observation of {agent} outside its space"
            checked += 1
    assert checked > 80


# ------------------------------------------------------------------ determinism and unchanged dynamics
def test_grids_are_equal_for_equal_seeds():
    cfg = merge(API_CONFIGS["six_auvs_noise_vortex"], SHORT)
    runs = [rollout(grid_env(cfg), random_policy(np.random.default_rng(8)), steps=50, seed=21) for _ in range(2)]
    for r1, r2 in zip(*runs, strict=True):
        assert deep_equal(r1.observations, r2.observations)
    other = rollout(grid_env(cfg), random_policy(np.random.default_rng(8)), steps=5, seed=22)
    assert not np.array_equal(other[0].observations["auv_0"]["grid"], runs[0][0].observations["auv_0"]["grid"])


@pytest.mark.parametrize("name", ["heading_up", "six_auvs_noise_vortex"])
def test_grid_changes_no_vector_reward_or_info(name):
    cfg = merge(API_CONFIGS[name], SHORT)
    with_grid = rollout(grid_env(cfg), random_policy(np.random.default_rng(4)), steps=60, seed=9)
    without = rollout(make_env(cfg), random_policy(np.random.default_rng(4)), steps=60, seed=9)
    assert len(with_grid) == len(without)
    for g, p in zip(with_grid, without, strict=True):
        assert deep_equal({a: o["vector"] for a, o in g.observations.items()}, p.observations)
        assert deep_equal(g.rewards, p.rewards)
        assert deep_equal(g.terminations, p.terminations) and deep_equal(g.truncations, p.truncations)
        assert deep_equal(g.infos, p.infos)


# ------------------------------------------------------------------ hand-built geometry
def test_static_obstacle_straight_ahead_fills_the_cells_ahead_heading_up():
    heading = 0.7
    ox, oy = 100.0 + 20.0 * math.cos(heading), 150.0 + 20.0 * math.sin(heading)
    env = make_env(bare(auv={"starts": [[100.0, 150.0, heading]]}, static_obstacles={"circles": [[ox, oy, 3.0]]}))
    g = first_grid(env)
    cells = marked(g[CH["static_obstacles"]])
    h = 5
    assert (h - 4, h) in cells  # 20 ahead = 4 cells up, centre column
    assert all(r < h for r, _ in cells), "an obstacle ahead must only mark rows ahead of the AUV"
    assert all(abs(c - h) <= 1 for _, c in cells)
    assert cells == {(r, 2 * h - c) for r, c in cells}, "an obstacle on the heading line is left-right symmetric"
    assert not g[CH["moving_obstacles"]].any()


def test_obstacle_on_the_left_shows_on_the_left_heading_up():
    # Heading east: north is on the AUV's left, i.e. the low columns.
    env = make_env(bare(static_obstacles={"circles": [[100.0, 170.0, 2.0]]}))
    cells = marked(first_grid(env)[CH["static_obstacles"]])
    assert (5, 1) in cells and all(c < 5 for _, c in cells) and all(abs(r - 5) <= 1 for r, _ in cells)


@pytest.mark.parametrize("heading", [0.0, 1.0, -2.5])
def test_world_aligned_grid_puts_obstacles_in_their_world_direction(heading):
    circles = [[120.0, 150.0, 2.0], [100.0, 170.0, 2.0]]  # east of the AUV, north of it
    env = make_env(
        bare(
            auv={"starts": [[100.0, 150.0, heading]]}, static_obstacles={"circles": circles}, grid={"heading_up": False}
        )
    )
    cells = marked(first_grid(env)[CH["static_obstacles"]])
    h = 5
    east = {(r, c) for r, c in cells if c > h + 1}
    north = {(r, c) for r, c in cells if r < h - 1}
    assert (h, h + 4) in east and all(abs(r - h) <= 1 for r, _ in east)
    assert (h - 4, h) in north and all(abs(c - h) <= 1 for _, c in north)
    assert cells == east | north


def test_moving_obstacle_appears_in_its_own_channel():
    spec = {"motion": "linear", "position": [100.0, 135.0], "speed": 0.0, "radius": 3.0}
    env = make_env(bare(moving_obstacles={"obstacles": [spec]}, grid={"heading_up": False}))
    g = first_grid(env)
    assert (8, 5) in marked(g[CH["moving_obstacles"]])  # 15 south = 3 cells down
    assert not g[CH["static_obstacles"]].any()


@pytest.mark.parametrize("heading_up", [True, False])
def test_capture_point_channel_marks_the_cell_of_the_assigned_point(heading_up):
    # One point at target + (10, 0) = (160, 150); the AUV heads north from (135, 150),
    # so the point lies 25 to its right (east): column 5 + 5 = 10, centre row.
    env = make_env(
        bare(
            auv={"starts": [[135.0, 150.0, math.pi / 2]]},
            target={"position": [150.0, 150.0]},
            grid={"heading_up": heading_up},
        )
    )
    g = first_grid(env)
    assert env.world_state.capture.x[0, 0] == pytest.approx(160.0)
    assert marked(g[CH["capture_point"]]) == {(5, 10)}


def test_capture_point_off_the_grid_or_unassigned_marks_nothing():
    env = make_env(bare(target={"position": [250.0, 150.0]}))  # 160 ahead: beyond the 27.5 reach
    assert not first_grid(env)[CH["capture_point"]].any()
    # Three AUVs, one point: two AUVs have no point.
    starts = [[100.0, 150.0, 0.0], [120.0, 180.0, 0.0], [120.0, 120.0, 0.0]]
    env = make_env(bare(auv={"count": 3, "starts": starts}, target={"position": [115.0, 150.0]}))
    obs, _ = env.reset(seed=0)
    assignment = env.world_state.capture.assignment[0]
    for i, agent in enumerate(env.agents):
        assert obs[agent]["grid"][CH["capture_point"]].any() == (assignment[i] >= 0)


def test_teammates_channel_marks_other_live_auvs_only():
    starts = [[100.0, 150.0, 0.0], [110.0, 150.0, 0.0], [100.0, 135.0, 0.0], [250.0, 250.0, 0.0]]
    env = make_env(bare(auv={"count": 4, "starts": starts}, grid={"heading_up": False}))
    obs, _ = env.reset(seed=0)
    # auv_0 sees auv_1 two cells east and auv_2 three cells south; auv_3 is off the grid; itself not.
    assert marked(obs["auv_0"]["grid"][CH["teammates"]]) == {(5, 7), (8, 5)}
    # A scrapped AUV leaves the teammates channel; its wreck shows as a static obstacle.
    builder = GridBuilder(env.config)
    state = env.world_state.copy()
    state.auvs.alive = np.array([[True, False, True, True]])
    cu, cv = np.zeros((1, 4)), np.zeros((1, 4))
    g = builder.grids(state, cu, cv)[0, 0]
    assert marked(g[CH["teammates"]]) == {(8, 5)}
    assert marked(g[CH["static_obstacles"]]) == {(5, 7)}  # body radius 0.5 + half a cell diagonal < one cell


@pytest.mark.parametrize("heading_up", [True, False])
def test_outside_channel_marks_the_cells_beyond_a_wall(heading_up):
    # 7 units from the west wall, heading east: west is behind (heading-up) or on the left (world-aligned).
    env = make_env(bare(auv={"starts": [[7.0, 150.0, 0.0]]}, grid={"heading_up": heading_up}))
    g = first_grid(env)[CH["outside"]]
    beyond = [i for i in range(11) if 7.0 + (i - 5) * 5.0 < 0.0]  # columns 0..3 west of the wall
    expected = np.zeros((11, 11), np.float32)
    if heading_up:
        expected[[10 - i for i in beyond], :] = 1.0  # behind: the bottom rows
    else:
        expected[:, beyond] = 1.0
    np.testing.assert_array_equal(g, expected)


def test_outside_channel_is_empty_in_the_middle_of_the_workspace():
    assert not first_grid(make_env(bare(auv={"starts": [[150.0, 150.0, 0.3]]})))[CH["outside"]].any()


@pytest.mark.parametrize("heading_up", [True, False])
def test_current_channels_hold_a_uniform_current_everywhere(heading_up):
    current = {"kind": "uniform", "magnitude": 3.0, "angle": -1.0}
    env = make_env(bare(current=current, grid={"heading_up": heading_up}, auv={"starts": [[100.0, 150.0, 0.4]]}))
    env.reset(seed=0)
    for _ in range(3):
        obs, *_ = env.step({"auv_0": np.array([1.0, 0.5], np.float32)})
    g = obs["auv_0"]["grid"]
    vmax = env.config.auv.max_speed
    np.testing.assert_allclose(g[CH["current_u"]], 3.0 * math.cos(-1.0) / vmax, rtol=1e-6)
    np.testing.assert_allclose(g[CH["current_v"]], 3.0 * math.sin(-1.0) / vmax, rtol=1e-6)


def test_current_channels_are_zero_without_a_current():
    g = first_grid(make_env(bare()))
    assert not g[CH["current_u"]].any() and not g[CH["current_v"]].any()


@pytest.mark.parametrize("heading_up", [True, False])
def test_current_channels_sample_the_field_at_the_cell_centres(heading_up):
    cfg = {"current": {"kind": "vortex", "num_vortices": 4}, "grid": {"heading_up": heading_up, "size": 9}}
    env = grid_env(cfg)
    obs, _ = env.reset(seed=3)
    s, c = env.world_state, env.config
    for i, agent in enumerate(env.agents):
        psi = s.auvs.heading[0, i] if heading_up else math.pi / 2
        steps = np.arange(9) - 4
        ahead, right = -steps[:, None] * 5.0, steps[None, :] * 5.0
        x = s.auvs.x[0, i] + ahead * math.cos(psi) + right * math.sin(psi)
        y = s.auvs.y[0, i] + ahead * math.sin(psi) - right * math.cos(psi)
        u, v = current_velocity(c.current, c.workspace, s.current_field, x.reshape(1, -1), y.reshape(1, -1), s.t)
        g = obs[agent]["grid"]
        bound = env.observation_space(agent)["grid"].high[CH["current_u"], 0, 0]
        np.testing.assert_allclose(
            g[CH["current_u"]], np.clip(u / c.auv.max_speed, -bound, bound).reshape(9, 9), rtol=1e-5, atol=1e-6
        )
        np.testing.assert_allclose(
            g[CH["current_v"]], np.clip(v / c.auv.max_speed, -bound, bound).reshape(9, 9), rtol=1e-5, atol=1e-6
        )
        # The centre cell is the AUV's own reading, as in the vector.
        vec = obs[agent]["vector"][env.observation_spec["current"]]
        np.testing.assert_allclose(g[CH["current_u"] : CH["current_v"] + 1, 4, 4], vec, rtol=1e-6)


def test_noisy_current_grid_centre_equals_the_vector_reading():
    env = grid_env({"current": {"kind": "double_gyre"}, "sensors": {"current_noise_std": 0.3}})
    obs, _ = env.reset(seed=1)
    for _ in range(3):
        obs, *_ = env.step({a: env.action_space(a).sample() for a in env.agents})
    h = env.config.grid.size // 2
    for o in obs.values():
        vec = o["vector"][env.observation_spec["current"]]
        np.testing.assert_allclose(o["grid"][CH["current_u"] : CH["current_v"] + 1, h, h], vec, rtol=1e-5, atol=1e-6)


# ------------------------------------------------------------------ against a dense reference, and bounds
def reference_grids(cfg, state) -> np.ndarray:
    """The documented rules, computed densely cell by cell (slow, obvious)."""
    g, a = cfg.grid, state.auvs
    k, half, cs = g.size, g.size // 2, g.cell_size
    b, n = a.x.shape
    psi = a.heading if g.heading_up else np.full(a.x.shape, math.pi / 2)
    steps = np.arange(k) - half
    ahead = (-steps * cs)[:, None]
    right = (steps * cs)[None, :]
    fx, fy = np.cos(psi)[..., None, None], np.sin(psi)[..., None, None]
    cx = a.x[..., None, None] + ahead * fx + right * fy  # (B, N, k, k)
    cy = a.y[..., None, None] + ahead * fy - right * fx
    inflate = cs * math.sqrt(0.5)
    out = np.zeros((b, n, 7, k, k))

    def covered(ox, oy, r):  # (B, Q) circles -> (B, N, k, k)
        d = np.hypot(cx[..., None] - ox[:, None, None, None, :], cy[..., None] - oy[:, None, None, None, :])
        return (d <= r[:, None, None, None, :] + inflate).any(axis=-1)

    s, m = state.static_obstacles, state.moving_obstacles
    wreck_r = np.where(a.alive, -np.inf, cfg.auv.body_radius)
    out[:, :, 0] = covered(np.c_[s.x, a.x], np.c_[s.y, a.y], np.c_[s.radius, wreck_r])
    out[:, :, 1] = covered(m.x, m.y, m.radius)
    for bi in range(b):
        for i in range(n):

            def mark(ch, px, py, bi=bi, i=i):
                dx, dy = px - a.x[bi, i], py - a.y[bi, i]
                f = dx * math.cos(psi[bi, i]) + dy * math.sin(psi[bi, i])
                r_ = dx * math.sin(psi[bi, i]) - dy * math.cos(psi[bi, i])
                row, col = math.floor(half + 0.5 - f / cs), math.floor(r_ / cs + half + 0.5)
                if 0 <= row < k and 0 <= col < k:
                    out[bi, i, ch, row, col] = 1.0

            for j in range(n):
                if j != i and a.alive[bi, j]:
                    mark(2, a.x[bi, j], a.y[bi, j])
            p = state.capture.assignment[bi, i]
            if p >= 0:
                mark(3, state.capture.x[bi, p], state.capture.y[bi, p])
    u, v = current_velocity(
        cfg.current, cfg.workspace, state.current_field, cx.reshape(b, -1), cy.reshape(b, -1), state.t
    )
    out[:, :, 4] = (u / cfg.auv.max_speed).reshape(b, n, k, k)
    out[:, :, 5] = (v / cfg.auv.max_speed).reshape(b, n, k, k)
    w, h = cfg.workspace.width, cfg.workspace.height
    out[:, :, 6] = (cx < 0) | (cx > w) | (cy < 0) | (cy > h)
    return out


configs = st.fixed_dictionaries(
    {
        "count": st.integers(1, 5),
        "points": st.integers(1, 5),
        "spread": st.floats(5.0, 60.0),
        "static": st.integers(0, 25),
        "moving": st.integers(0, 5),
        "radius_hi": st.floats(2.0, 25.0),
        "current": st.sampled_from(["none", "uniform", "piecewise", "vortex", "double_gyre"]),
        "noise": st.sampled_from([0.0, 0.0, 0.4]),
        "size": st.sampled_from([3, 5, 9, 11, 21]),
        "cell": st.floats(0.5, 30.0),
        "heading_up": st.booleans(),
        "steps": st.integers(0, 8),
        "seed": st.integers(0, 2**16),
    }
)


def build_world(p):
    rng = np.random.default_rng(p["seed"])
    n = p["count"]
    starts = [[150.0 + rng.uniform(-p["spread"], p["spread"]), 150.0 + rng.uniform(-p["spread"], p["spread"]),
               rng.uniform(-3, 3)] for _ in range(n)]  # fmt: skip
    build = functools.partial(
        config_from_dict,
        auv={"count": n, "starts": [[float(v) for v in s] for s in starts], "body_radius": 1.0},
        capture={"num_points": min(p["points"], n)},
        static_obstacles={"count": p["static"], "radius_range": [1.0, p["radius_hi"]], "clearance": 0.0},
        moving_obstacles={"count": p["moving"], "clearance": 0.0},
        current={"kind": p["current"]},
        sensors={"current_noise_std": p["noise"]},
        grid={"enabled": True, "size": p["size"], "cell_size": p["cell"], "heading_up": p["heading_up"]},
    )
    try:
        cfg = build()
    except ConfigError as exc:  # a start drawn within the occupy distance of a capture point: no world to draw
        assume(exc.key != "capture.occupy_distance")
        raise
    sim, b = Simulator(cfg), 2
    state = sim.reset(rng, b)
    for _ in range(p["steps"]):
        sim.step(state, rng.uniform(0, 1, (b, n)), rng.uniform(-1, 1, (b, n)), rng)
    state.auvs.alive = state.auvs.alive & (rng.random((b, n)) < 0.8)  # some wrecks
    u, v = sim.current_at(state, state.auvs.x, state.auvs.y)
    if p["noise"]:
        u, v = u + rng.normal(0, p["noise"], u.shape), v + rng.normal(0, p["noise"], v.shape)
    return cfg, state, u, v


@settings(max_examples=25)
@given(configs)
def test_grids_are_finite_and_inside_their_bounds(p):
    cfg, state, u, v = build_world(p)
    builder = GridBuilder(cfg)
    g = builder.grids(state, u, v)
    b, n = state.auvs.x.shape
    assert g.shape == (b, n, len(GRID_CHANNELS), cfg.grid.size, cfg.grid.size) and g.dtype == np.float32
    assert np.isfinite(g).all()
    assert (g >= builder.low).all() and (g <= builder.high).all()
    binary = [CH[c] for c in ("static_obstacles", "moving_obstacles", "teammates", "capture_point", "outside")]
    assert np.isin(g[:, :, binary], (0.0, 1.0)).all()


@settings(max_examples=25)
@given(configs)
def test_grids_match_a_dense_reference(p):
    p = {**p, "noise": 0.0}
    cfg, state, u, v = build_world(p)
    builder = GridBuilder(cfg)
    got = builder.grids(state, u, v)
    ref = reference_grids(cfg, state)
    bound = builder.high[CH["current_u"], 0, 0]
    for c in ("static_obstacles", "moving_obstacles", "teammates", "capture_point", "outside"):
        np.testing.assert_array_equal(got[:, :, CH[c]], ref[:, :, CH[c]], err_msg=c)
    np.testing.assert_allclose(got[:, :, 4:6], np.clip(ref[:, :, 4:6], -bound, bound), rtol=1e-5, atol=1e-6)
