"""Properties of the simulation core: limits, swept collisions, walls, currents, capture, batching."""

from __future__ import annotations

import itertools
import math

import hypothesis.extra.numpy as hnp
import numpy as np
import pytest
from helpers import OPEN_WATER, angle_diff, make_env, merge, random_policy, slice_world
from hypothesis import assume, given
from hypothesis import strategies as st

from auv_capture_env.core import capture as capture_mod
from auv_capture_env.core.collisions import boundary_contact, first_contact
from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.currents import current_velocity, init_current_field, max_current_speed
from auv_capture_env.core.kinematics import propose_motion, wrap_angle
from auv_capture_env.core.params import AUVParams, CaptureParams, WorkspaceParams
from auv_capture_env.core.state import COLLISION_BOUNDARY, COLLISION_MOVING, COLLISION_STATIC
from auv_capture_env.core.step import Simulator
from auv_capture_env.env.infos import COLLISION_KINDS as KIND

B, N = 3, 4
finite = {"allow_nan": False, "allow_infinity": False}


def _arr(lo, hi, shape=(B, N)):
    return hnp.arrays(np.float64, shape, elements=st.floats(lo, hi, **finite))


# ------------------------------------------------------------------ kinematics
@given(
    heading=_arr(-10, 10),
    speed01=_arr(0, 1),
    alive=hnp.arrays(np.bool_, (B, N)),
    speed_fraction=_arr(-2, 3),
    turn_fraction=_arr(-3, 3),
    cu=_arr(-8, 8),
    cv=_arr(-8, 8),
    max_speed=st.floats(0.5, 12),
    turn_radius=st.floats(0.5, 40),
    dt=st.floats(0.1, 2.0),
    max_change=st.one_of(st.none(), st.floats(0.1, 5.0)),
)
def test_propose_motion_respects_speed_and_turn_limits(
    heading, speed01, alive, speed_fraction, turn_fraction, cu, cv, max_speed, turn_radius, dt, max_change
):
    params = AUVParams(max_speed=max_speed, turn_radius=turn_radius, max_speed_change=max_change)
    speed = speed01 * max_speed
    new_heading, new_speed, dx, dy, _ = propose_motion(
        heading, speed, alive, speed_fraction, turn_fraction, cu, cv, params, dt
    )
    assert new_heading.shape == new_speed.shape == dx.shape == dy.shape == (B, N)
    assert np.all(new_speed >= 0.0)
    assert np.all(new_speed <= max_speed * (1 + 1e-12))
    turn = np.abs(angle_diff(new_heading, heading))
    assert np.all(turn <= new_speed * dt / turn_radius + 1e-9)
    assert np.all((new_heading >= -np.pi) & (new_heading <= np.pi))
    # Water-relative displacement is the speed along the new heading.
    wx, wy = dx - cu * alive * dt, dy - cv * alive * dt
    np.testing.assert_allclose(np.hypot(wx, wy), new_speed * dt, rtol=1e-9, atol=1e-9)
    # Scrapped AUVs do not move at all.
    assert np.all(new_speed[~alive] == 0.0)
    assert np.all(dx[~alive] == 0.0) and np.all(dy[~alive] == 0.0)
    if max_change is None:
        np.testing.assert_allclose(new_speed, np.clip(speed_fraction, 0, 1) * max_speed * alive, rtol=1e-12)
        # A hard turn uses the whole limit (compared where the limit is below pi, so no wrap-around).
        full = alive & (np.abs(turn_fraction) >= 1) & (new_speed * dt / turn_radius < np.pi - 1e-6)
        np.testing.assert_allclose(turn[full], new_speed[full] * dt / turn_radius, rtol=1e-7, atol=1e-9)
    else:
        assert np.all(np.abs(new_speed - speed)[alive] <= max_change * dt + 1e-9)


@given(
    controls=st.lists(st.tuples(_arr(-1.5, 2.0), _arr(-2.0, 2.0)), min_size=1, max_size=6),
    magnitude=st.floats(0, 6),
    angle=st.floats(-math.pi, math.pi),
    seed=st.integers(0, 2**16),
)
def test_simulator_step_respects_speed_and_turn_limits(controls, magnitude, angle, seed):
    cfg = config_from_dict(merge(OPEN_WATER, {"current": {"kind": "uniform", "magnitude": magnitude, "angle": angle}}))
    sim = Simulator(cfg)
    rng = np.random.default_rng(seed)
    state = sim.reset(rng, B)
    vmax, dt, radius = cfg.auv.max_speed, cfg.dt, cfg.auv.turn_radius
    cu, cv = magnitude * math.cos(angle), magnitude * math.sin(angle)
    for speed_fraction, turn_fraction in controls:
        x0, y0, h0 = state.auvs.x.copy(), state.auvs.y.copy(), state.auvs.heading.copy()
        events = sim.step(state, speed_fraction, turn_fraction, rng)
        a = state.auvs
        assert np.all(a.speed <= vmax * (1 + 1e-12)) and np.all(a.speed >= 0)
        moved = a.alive  # alive after the step: not scrapped in it
        wx = (a.x - x0) - cu * dt
        wy = (a.y - y0) - cv * dt
        water = np.hypot(wx, wy)
        assert np.all(water[moved] <= vmax * dt + 1e-9)
        np.testing.assert_allclose(water[moved], a.speed[moved] * dt, rtol=1e-9, atol=1e-9)
        turn = np.abs(angle_diff(a.heading, h0))
        assert np.all(turn[moved] <= a.speed[moved] * dt / radius + 1e-9)
        assert events.collided.shape == (B, N)


# ------------------------------------------------------------ swept collisions
@given(
    fx=st.floats(-30, 30),
    fy=st.floats(-30, 30),
    dx=st.floats(-60, 60),
    dy=st.floats(-60, 60),
    r=st.floats(0.05, 10),
)
def test_first_contact_matches_a_dense_search(fx, fy, dx, dy, r):
    s = float(first_contact(np.array(fx), np.array(fy), np.array(dx), np.array(dy), np.array(r)))
    samples = np.linspace(0.0, 1.0, 4001)
    dist = np.hypot(fx + samples * dx, fy + samples * dy)
    start = math.hypot(fx, fy)
    assume(abs(start - r) > 1e-9 * r)  # touching to within rounding: either answer is right
    if start < r:
        assert s == 0.0
        return
    if s == math.inf:
        # No sample may be clearly inside.
        assert np.all(dist >= r * (1 - 1e-6))
    else:
        assert 0.0 <= s <= 1.0
        np.testing.assert_allclose(math.hypot(fx + s * dx, fy + s * dy), r, rtol=1e-6, atol=1e-9)
        # Nothing earlier is inside.
        assert np.all(dist[samples < s - 1e-6] >= r * (1 - 1e-6))
    if np.any(dist < r * (1 - 1e-6)):
        assert s < math.inf


@given(
    length=st.floats(1.0, 50.0),
    offset=st.floats(-0.99, 0.99),
    r=st.floats(0.05, 2.0),
)
def test_first_contact_catches_a_segment_through_a_thin_obstacle(length, offset, r):
    # The segment starts and ends outside the circle but passes through it within one step.
    fx, fy = -length - r, offset * r
    d = 2 * (length + r)
    s = float(first_contact(np.array(fx), np.array(fy), np.array(d), np.array(0.0), np.array(r)))
    assert 0.0 < s < 0.5
    np.testing.assert_allclose(math.hypot(fx + s * d, fy), r, rtol=1e-6)


def test_first_contact_without_relative_motion_or_with_nan_radius():
    assert float(first_contact(np.array(5.0), np.array(0.0), np.array(0.0), np.array(0.0), np.array(1.0))) == math.inf
    assert float(first_contact(np.array(0.5), np.array(0.0), np.array(0.0), np.array(0.0), np.array(1.0))) == 0.0
    assert (
        float(first_contact(np.array(5.0), np.array(0.0), np.array(-10.0), np.array(0.0), np.array(np.nan))) == math.inf
    )


def _single_auv_env(circles, current, extra=None):
    return make_env(
        {
            "auv": {"count": 1, "starts": [[40.0, 150.0, 0.0]]},
            "capture": {"num_points": 1},
            "static_obstacles": {"circles": circles},
            "moving_obstacles": {"count": 0},
            "current": current,
            "max_steps": 500,
        },
        extra or {},
    )


@given(
    distance=st.floats(0.0, 80.0),
    offset=st.floats(-0.95, 0.95),
    r=st.floats(0.1, 3.0),
    magnitude=st.floats(0.0, 8.0),
)
def test_no_tunnelling_through_a_static_obstacle(distance, offset, r, magnitude):
    body = 0.5
    reach = r + body
    cx, cy = 40.0 + reach + 0.05 + distance, 150.0 + offset * reach
    env = _single_auv_env([[cx, cy, r]], {"kind": "uniform", "magnitude": magnitude, "angle": 0.0})
    env.reset(seed=0)
    kind = None
    for _ in range(60):
        _, _, term, _, infos = env.step({"auv_0": np.array([1.0, 0.0], np.float32)})
        a = env.world_state.auvs
        d = math.hypot(a.x[0, 0] - cx, a.y[0, 0] - cy)
        if a.alive[0, 0]:
            assert d > reach - 1e-9, "a live AUV ended a step inside an obstacle"
        else:
            kind = KIND[infos["auv_0"]["collision_kind"]]
            assert term["auv_0"]
            np.testing.assert_allclose(d, reach, rtol=1e-9, atol=1e-9)
            break
    assert kind == "static_obstacle"
    assert int(env.world_state.auvs.collision[0, 0]) == COLLISION_STATIC


def test_no_tunnelling_at_thirteen_units_per_step_through_a_thin_obstacle():
    # 5 (max speed) + 8 (current) = 13 units per step against an obstacle 1 unit wide.
    env = _single_auv_env([[58.0, 150.0, 0.25]], {"kind": "uniform", "magnitude": 8.0, "angle": 0.0})
    env.reset(seed=0)
    _, _, term, _, infos = env.step({"auv_0": np.array([1.0, 0.0], np.float32)})
    assert not term["auv_0"]  # 40 -> 53
    x_before = env.world_state.auvs.x[0, 0]
    assert x_before == pytest.approx(53.0)
    _, _, term, _, infos = env.step({"auv_0": np.array([1.0, 0.0], np.float32)})  # would end at 66
    assert term["auv_0"] and KIND[infos["auv_0"]["collision_kind"]] == "static_obstacle"
    assert env.world_state.auvs.x[0, 0] == pytest.approx(58.0 - 0.75)


def _moving_sim(speed, radius=2.0, starts=((150.0, 150.0, 0.0),)):
    cfg = config_from_dict(
        {
            "auv": {"count": len(starts), "starts": [list(s) for s in starts]},
            "capture": {"num_points": 1},
            "static_obstacles": {"circles": []},
            "moving_obstacles": {
                "count": 1,
                "motion": "linear",
                "speed_range": [speed, speed],
                "radius": radius,
                "clearance": 0.0,
            },
            "current": {"kind": "none"},
        }
    )
    sim = Simulator(cfg)
    state = sim.reset(np.random.default_rng(0), 1)
    return cfg, sim, state


def _place_obstacle(state, x, y, heading, speed):
    m = state.moving_obstacles
    m.x[...] = x
    m.y[...] = y
    m.heading[...] = heading
    m.speed[...] = speed


@given(speed=st.floats(8.0, 30.0), offset=st.floats(-0.95, 0.95), auv_speed=st.floats(0.0, 1.0))
def test_a_fast_moving_obstacle_crossing_the_path_hits(speed, offset, auv_speed):
    # The obstacle passes entirely over the AUV's position within one step.
    radius, body = 2.0, 0.5
    reach = radius + body
    assume(speed > 2 * reach + 1.0)
    _, sim, state = _moving_sim(speed, radius)
    # The AUV heads up (+y); the obstacle crosses from left to right, centred on the AUV's path.
    state.auvs.heading[...] = math.pi / 2
    _place_obstacle(state, 150.0 - speed / 2, 150.0 + offset * reach, 0.0, speed)
    events = sim.step(state, np.array([[auv_speed * 0.02]]), np.zeros((1, 1)), np.random.default_rng(1))
    assert bool(events.collided[0, 0])
    assert int(events.collision_kind[0, 0]) == COLLISION_MOVING
    assert int(state.auvs.collision[0, 0]) == COLLISION_MOVING
    assert not state.auvs.alive[0, 0]


@given(
    speed=st.floats(0.0, 25.0),
    heading=st.floats(-math.pi, math.pi),
    ox=st.floats(90.0, 210.0),
    oy=st.floats(90.0, 210.0),
    controls=st.lists(st.tuples(st.floats(0, 1), st.floats(-1, 1)), min_size=1, max_size=8),
)
def test_no_live_auv_ends_a_step_inside_a_moving_obstacle(speed, heading, ox, oy, controls):
    radius, body = 4.0, 0.5
    reach = radius + body
    assume(math.hypot(ox - 150.0, oy - 150.0) > reach + 0.01)
    _, sim, state = _moving_sim(speed, radius)
    _place_obstacle(state, ox, oy, heading, speed)
    rng = np.random.default_rng(0)
    for sf, tf in controls:
        x0, y0 = state.auvs.x.copy(), state.auvs.y.copy()
        mx0, my0 = state.moving_obstacles.x.copy(), state.moving_obstacles.y.copy()
        was_alive = bool(state.auvs.alive[0, 0])
        events = sim.step(state, np.array([[sf]]), np.array([[tf]]), rng)
        a, m = state.auvs, state.moving_obstacles
        d_end = math.hypot(a.x[0, 0] - m.x[0, 0], a.y[0, 0] - m.y[0, 0])
        if a.alive[0, 0]:
            assert d_end > reach - 1e-9
            # The relative motion along the step never came inside either.
            s = np.linspace(0, 1, 2001)
            rx = (x0[0, 0] - mx0[0, 0]) + s * ((a.x[0, 0] - x0[0, 0]) - (m.x[0, 0] - mx0[0, 0]))
            ry = (y0[0, 0] - my0[0, 0]) + s * ((a.y[0, 0] - y0[0, 0]) - (m.y[0, 0] - my0[0, 0]))
            assert np.all(np.hypot(rx, ry) >= reach * (1 - 1e-6))
        elif was_alive:
            assert bool(events.collided[0, 0])
            assert int(events.collision_kind[0, 0]) in (COLLISION_MOVING, COLLISION_BOUNDARY)


def test_no_live_auv_ends_a_step_overlapping_a_fresh_wreck():
    # Regression: pairs used to be tested along both full intended tracks, so a teammate could
    # end the step inside an AUV that had stopped early on an obstacle.
    # auv_0 hits the static obstacle at s = 0.4 and stops at x = 102; auv_1 crosses x = 101.8
    # upward and, tested against auv_0's unclipped path, is never found in contact.
    env = make_env(
        {
            "auv": {"count": 2, "starts": [[100.0, 150.0, 0.0], [101.8, 145.5, math.pi / 2]]},
            "capture": {"num_points": 1},
            "static_obstacles": {"circles": [[103.5, 150.0, 1.0]]},
            "moving_obstacles": {"count": 0},
            "current": {"kind": "none"},
            "max_steps": 50,
        }
    )
    env.reset(seed=0)
    _, _, _, _, infos = env.step({a: np.array([1.0, 0.0], np.float32) for a in env.agents})
    assert KIND[infos["auv_0"]["collision_kind"]] == "static_obstacle"
    a = env.world_state.auvs
    gap = math.hypot(a.x[0, 0] - a.x[0, 1], a.y[0, 0] - a.y[0, 1])
    assert not a.alive[0, 1] or gap >= 2 * env.config.auv.body_radius - 1e-9


def test_energy_of_the_collision_step_counts_up_to_contact():
    # Regression: the energy of a collision step up to the contact used to be dropped.
    # Step 1: 100 -> 105 at full speed (energy 125). Step 2 hits the circle (reach 3.5) at x = 106.5,
    # 0.3 of the way: 125 * 0.3 more.
    env = make_env(
        {
            "auv": {"count": 1, "starts": [[100.0, 150.0, 0.0]]},
            "capture": {"num_points": 1},
            "static_obstacles": {"circles": [[110.0, 150.0, 3.0]]},
            "moving_obstacles": {"count": 0},
            "current": {"kind": "none"},
        }
    )
    env.reset(seed=0)
    env.step({"auv_0": np.array([1.0, 0.0], np.float32)})
    assert env.world_state.auvs.energy[0, 0] == pytest.approx(125.0)
    _, _, term, _, _ = env.step({"auv_0": np.array([1.0, 0.0], np.float32)})
    assert term["auv_0"]
    assert env.agent_metrics["auv_0"]["path_length"] == pytest.approx(6.5)
    assert env.agent_metrics["auv_0"]["energy"] == pytest.approx(125.0 + 125.0 * 0.3)


CROWDED = {
    "workspace": {"width": 120.0, "height": 120.0},
    "auv": {"count": 8, "body_radius": 1.5},
    "capture": {"num_points": 2},
    "target": {"position": [60.0, 60.0]},
    "static_obstacles": {"count": 6, "radius_range": [3.0, 8.0], "clearance": 3.0},
    "moving_obstacles": {
        "count": 3,
        "speed_range": [3.0, 12.0],
        "clearance": 10.0,
        "radius": 3.0,
        "motion": ["linear", "orbit", "random_walk"],
        "orbit_radius_range": [5.0, 20.0],
    },
    "max_steps": 60,
}


@given(seed=st.integers(0, 2**16), magnitude=st.floats(0.0, 4.0), angle=st.floats(-math.pi, math.pi))
def test_no_overlap_and_contacts_at_the_touching_distance_in_a_crowd(seed, magnitude, angle):
    # 8 AUVs, wrecks, static and moving obstacles in a small box: after every step no live AUV
    # overlaps anything, and an AUV scrapped on a static obstacle or a teammate rests touching it.
    env = make_env(CROWDED, {"current": {"kind": "uniform", "magnitude": magnitude, "angle": angle}})
    act = random_policy(np.random.default_rng(seed))
    env.reset(seed=seed)
    body = env.config.auv.body_radius
    while env.agents:
        _, _, _, _, infos = env.step(act(env, {}))
        s = env.world_state
        x, y, alive = s.auvs.x[0], s.auvs.y[0], s.auvs.alive[0]
        pair = np.hypot(x[:, None] - x[None], y[:, None] - y[None]) + np.eye(len(x)) * 1e9
        assert np.all(pair[alive] >= 2 * body - 1e-9)
        so, mo = s.static_obstacles, s.moving_obstacles
        gap_static = np.hypot(x[:, None] - so.x[0], y[:, None] - so.y[0]) - so.radius[0] - body
        gap_moving = np.hypot(x[:, None] - mo.x[0], y[:, None] - mo.y[0]) - mo.radius[0] - body
        assert np.all(gap_static[alive] >= -1e-9)
        assert np.all(gap_moving[alive] >= -1e-9)
        for agent, info in infos.items():
            i = env.possible_agents.index(agent)
            if KIND[info["collision_kind"]] == "auv":
                assert abs(pair[i].min() - 2 * body) < 1e-6
            elif KIND[info["collision_kind"]] == "static_obstacle":
                assert abs(gap_static[i].min()) < 1e-6


# ------------------------------------------------------------------- the walls
@given(seed=st.integers(0, 2**16), angle=st.floats(-math.pi, math.pi), magnitude=st.floats(0.0, 7.0))
def test_no_live_auv_ever_outside_the_workspace(seed, angle, magnitude):
    env = make_env(
        OPEN_WATER, {"current": {"kind": "uniform", "magnitude": magnitude, "angle": angle}}, {"max_steps": 40}
    )
    act = random_policy(np.random.default_rng(seed))
    env.reset(seed=seed)
    w, h = env.config.workspace.width, env.config.workspace.height
    body = env.config.auv.body_radius
    while env.agents:
        _, _, _, _, infos = env.step(act(env, {}))
        a = env.world_state.auvs
        x, y, alive = a.x[0], a.y[0], a.alive[0]
        assert np.all((x[alive] >= body) & (x[alive] <= w - body))
        assert np.all((y[alive] >= body) & (y[alive] <= h - body))
        # Wrecks rest on the wall at most.
        assert np.all((x >= body - 1e-9) & (x <= w - body + 1e-9) & (y >= body - 1e-9) & (y <= h - body + 1e-9))
        for agent, info in infos.items():
            if KIND[info["collision_kind"]] == "boundary":
                i = env.possible_agents.index(agent)
                on_wall = min(x[i] - body, w - body - x[i], y[i] - body, h - body - y[i])
                assert abs(on_wall) < 1e-9


def test_driving_into_the_wall_is_a_boundary_collision():
    env = make_env(
        OPEN_WATER,
        {"auv": {"count": 1, "starts": [[290.0, 150.0, 0.0]]}, "capture": {"num_points": 1}},
    )
    env.reset(seed=0)
    _, _, term, _, infos = env.step({"auv_0": np.array([1.0, 0.0], np.float32)})
    assert not term["auv_0"]
    _, _, term, _, infos = env.step({"auv_0": np.array([1.0, 0.0], np.float32)})
    assert term["auv_0"] and KIND[infos["auv_0"]["collision_kind"]] == "boundary"
    assert env.world_state.auvs.x[0, 0] == pytest.approx(300.0 - 0.5)


_disp = st.floats(-400, 400)  # subnormal displacements included


@given(x0=st.floats(1, 299), y0=st.floats(1, 299), dx=_disp, dy=_disp)
def test_boundary_contact_is_the_first_wall_crossing(x0, y0, dx, dy):
    w = h = 300.0
    margin = 1.0
    s = float(boundary_contact(np.array([x0]), np.array([y0]), np.array([dx]), np.array([dy]), w, h, margin)[0])
    x1, y1 = x0 + dx, y0 + dy
    ends_inside = margin <= x1 <= w - margin and margin <= y1 <= h - margin
    if ends_inside:
        assert s == math.inf
        return
    assert 0.0 <= s <= 1.0
    px, py = x0 + s * dx, y0 + s * dy
    assert margin - 1e-6 <= px <= w - margin + 1e-6
    assert margin - 1e-6 <= py <= h - margin + 1e-6
    on_edge = min(abs(px - margin), abs(px - (w - margin)), abs(py - margin), abs(py - (h - margin)))
    assert on_edge < 1e-6


def test_boundary_contact_with_a_tiny_displacement_does_not_warn():
    # Regression: overflow in the divisions used to raise a RuntimeWarning.
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        s = boundary_contact(
            np.array([15.0]), np.array([10.0]), np.array([-20.0]), np.array([1e-312]), 300.0, 300.0, 0.5
        )
    assert float(s[0]) == pytest.approx((15.0 - 0.5) / 20.0)


def test_boundary_contact_of_a_leaving_segment_with_a_small_component():
    s = boundary_contact(np.array([15.0]), np.array([10.0]), np.array([-20.0]), np.array([1e-12]), 300.0, 300.0, 0.5)
    assert float(s[0]) == pytest.approx((15.0 - 0.5) / 20.0)


# -------------------------------------------------------------------- currents
KINDS = ["none", "uniform", "piecewise", "vortex", "double_gyre"]


@given(
    kind=st.sampled_from(KINDS),
    seed=st.integers(0, 2**20),
    x=_arr(0, 300, (2, 7)),
    y=_arr(0, 300, (2, 7)),
    t=hnp.arrays(np.int64, (2,), elements=st.integers(0, 100_000)),
    magnitude=st.floats(0, 5),
    num_vortices=st.integers(0, 12),
    core_radius=st.floats(0.1, 60),
    jitter=st.floats(0, 0.9),
    epsilon=st.floats(0, 2),
)
def test_current_fields_are_finite_and_within_their_bound(
    kind, seed, x, y, t, magnitude, num_vortices, core_radius, jitter, epsilon
):
    cfg = config_from_dict(
        {
            "current": {
                "kind": kind,
                "magnitude": magnitude,
                "num_vortices": num_vortices,
                "core_radius": core_radius,
                "jitter": jitter,
                "gyre_epsilon": epsilon,
            }
        }
    )
    params, ws = cfg.current, cfg.workspace
    field = init_current_field(params, ws, np.random.default_rng(seed), 2)
    u, v = current_velocity(params, ws, field, x, y, t)
    assert u.shape == v.shape == (2, 7)
    assert np.isfinite(u).all() and np.isfinite(v).all()
    assert np.all(np.hypot(u, v) <= max_current_speed(params) * (1 + 1e-9) + 1e-12)
    if kind == "none":
        assert not u.any() and not v.any()
    if kind == "uniform":
        np.testing.assert_allclose(u, magnitude * math.cos(params.angle))
        np.testing.assert_allclose(v, magnitude * math.sin(params.angle))
    if kind == "piecewise":
        held = (t // params.update_interval) * params.update_interval
        amp = np.interp(held, params.times, params.magnitudes) * field["amplitude_scale"]
        ang = np.interp(held, params.times, params.angles)
        np.testing.assert_allclose(u, np.broadcast_to((amp * np.cos(ang))[:, None], u.shape))
        np.testing.assert_allclose(v, np.broadcast_to((amp * np.sin(ang))[:, None], v.shape))
        assert np.all(np.abs(field["amplitude_scale"] - 1) <= jitter)


def test_current_fields_depend_only_on_the_generator():
    cfg = config_from_dict({"current": {"kind": "vortex", "num_vortices": 4}})
    f1 = init_current_field(cfg.current, cfg.workspace, np.random.default_rng(3), 2)
    f2 = init_current_field(cfg.current, cfg.workspace, np.random.default_rng(3), 2)
    f3 = init_current_field(cfg.current, cfg.workspace, np.random.default_rng(4), 2)
    assert all(np.array_equal(f1[k], f2[k]) for k in f1)
    assert not all(np.array_equal(f1[k], f3[k]) for k in f1)
    assert np.all((f1["x"] >= 0) & (f1["x"] <= 300) & (f1["y"] >= 0) & (f1["y"] <= 300))
    assert np.all((np.abs(f1["circulation"]) >= 200) & (np.abs(f1["circulation"]) <= 400))


# --------------------------------------------------------------------- capture
@given(
    k=st.integers(1, 16),
    radius=st.floats(0.5, 50),
    offset=st.floats(-10, 10),
    tx=_arr(0, 300, (3,)),
    ty=_arr(0, 300, (3,)),
)
def test_capture_points_are_evenly_spaced_on_the_capture_circle(k, radius, offset, tx, ty):
    params = CaptureParams(num_points=k, radius=radius, angle_offset=offset)
    px, py = capture_mod.capture_points(tx, ty, params)
    assert px.shape == py.shape == (3, k)
    np.testing.assert_allclose(np.hypot(px - tx[:, None], py - ty[:, None]), radius, rtol=1e-9)
    angles = np.arctan2(py - ty[:, None], px - tx[:, None])
    np.testing.assert_allclose(angle_diff(angles[:, 0], offset), 0.0, atol=1e-9)
    steps = angle_diff(np.roll(angles, -1, axis=1), angles)
    if k > 2:
        np.testing.assert_allclose(steps, 2 * np.pi / k, atol=1e-7)
    elif k == 2:
        np.testing.assert_allclose(np.abs(steps), np.pi, atol=1e-7)


def _brute_force_cost(cost: np.ndarray, alive: np.ndarray) -> float:
    n, k = cost.shape
    best = math.inf
    live = [i for i in range(n) if alive[i]]
    m = min(len(live), k)
    for rows in itertools.combinations(live, m):
        for cols in itertools.permutations(range(k), m):
            best = min(best, sum(cost[r, c] for r, c in zip(rows, cols, strict=True)))
    return best if m else 0.0


@given(
    n=st.integers(1, 5),
    data=st.data(),
)
def test_assign_points_matches_brute_force_for_equal_counts(n, data):
    ax = data.draw(_arr(0, 300, (1, n)))
    ay = data.draw(_arr(0, 300, (1, n)))
    tx = data.draw(_arr(30, 270, (1,)))
    ty = data.draw(_arr(30, 270, (1,)))
    params = CaptureParams(num_points=n, radius=10.0)
    px, py = capture_mod.capture_points(tx, ty, params)
    cost = capture_mod.assignment_cost(ax, ay, px, py, tx, ty, "euclidean")
    np.testing.assert_allclose(cost[0], np.hypot(px[0][None, :] - ax[0][:, None], py[0][None, :] - ay[0][:, None]))
    alive = np.ones((1, n), dtype=bool)
    assignment = capture_mod.assign_points(cost, alive)
    assert sorted(assignment[0].tolist()) == list(range(n))  # a permutation
    total = sum(cost[0, i, assignment[0, i]] for i in range(n))
    assert total == pytest.approx(_brute_force_cost(cost[0], alive[0]), rel=1e-9, abs=1e-9)


@given(n=st.integers(1, 6), k=st.integers(1, 5), data=st.data())
def test_assign_points_gives_dead_and_spare_auvs_no_point(n, k, data):
    cost = data.draw(_arr(0, 100, (1, n, k)))
    alive = data.draw(hnp.arrays(np.bool_, (1, n)))
    assignment = capture_mod.assign_points(cost, alive)
    assert assignment.shape == (1, n) and assignment.dtype == np.int64
    assert np.all(assignment[~alive] == -1)
    given_points = assignment[assignment >= 0]
    assert len(set(given_points.tolist())) == len(given_points)  # no point twice
    assert len(given_points) == min(int(alive.sum()), k)
    total = sum(cost[0, i, assignment[0, i]] for i in range(n) if assignment[0, i] >= 0)
    # Dead AUVs cost 1e9 inside the solver, so its sums carry ~1e-7 rounding.
    assert total == pytest.approx(_brute_force_cost(cost[0], alive[0]), rel=1e-9, abs=1e-5)


@given(
    n=st.integers(1, 7),
    k=st.integers(1, 6),
    worlds=st.integers(1, 6),
    data=st.data(),
)
def test_batched_assignment_is_scipys_world_by_world(n, k, worlds, data):
    # Costs from a few values, so that tied matchings (which scipy breaks its own way) are common.
    from scipy.optimize import linear_sum_assignment

    values = st.sampled_from([0.0, 1.0, 2.5, 7.0]) | st.floats(0, 100, **finite)
    cost = data.draw(hnp.arrays(np.float64, (worlds, n, k), elements=values))
    alive = data.draw(hnp.arrays(np.bool_, (worlds, n)))
    got = capture_mod.assign_points(cost, alive)
    masked = np.where(alive[:, :, None], cost, 1e9)
    for b in range(worlds):
        expected = np.full(n, -1)
        rows, cols = linear_sum_assignment(masked[b])
        expected[rows] = cols
        assert got[b].tolist() == np.where(alive[b], expected, -1).tolist()


@given(data=st.data(), occupy=st.floats(0.5, 10))
def test_occupancy_is_exactly_within_occupy_distance(data, occupy):
    n, k = 5, 4
    px = data.draw(_arr(0, 300, (2, k)))
    py = data.draw(_arr(0, 300, (2, k)))
    assignment = np.array([[0, 1, 2, 3, -1], [3, -1, 1, 0, 2]], dtype=np.int64)
    alive = data.draw(hnp.arrays(np.bool_, (2, n)))
    # AUVs at random offsets from their points, some inside, some outside.
    offsets = data.draw(_arr(0, 2.5 * occupy, (2, n)))
    angles = data.draw(_arr(-math.pi, math.pi, (2, n)))
    safe = np.where(assignment >= 0, assignment, 0)
    rows = np.arange(2)[:, None]
    ax = px[rows, safe] + offsets * np.cos(angles)
    ay = py[rows, safe] + offsets * np.sin(angles)
    point_occupied, auv_occupies, distance = capture_mod.occupancy(ax, ay, alive, assignment, px, py, occupy)
    true_distance = np.where(assignment >= 0, np.hypot(ax - px[rows, safe], ay - py[rows, safe]), 0.0)
    np.testing.assert_allclose(distance, true_distance, rtol=1e-9, atol=1e-9)
    expected = alive & (assignment >= 0) & (true_distance <= occupy)
    near_edge = np.abs(true_distance - occupy) < 1e-9
    assert np.array_equal(auv_occupies[~near_edge], expected[~near_edge])
    for b in range(2):
        for p in range(k):
            holders = [i for i in range(n) if assignment[b, i] == p]
            assert point_occupied[b, p] == any(auv_occupies[b, i] for i in holders)


def test_dead_auvs_get_no_point_and_spare_auvs_take_over():
    tx, ty = np.array([150.0]), np.array([150.0])
    params = CaptureParams(num_points=2)
    px, py = capture_mod.capture_points(tx, ty, params)  # (160, 150), (140, 150)
    ax = np.array([[170.0, 130.0, 171.0]])
    ay = np.array([[150.0, 150.0, 150.0]])
    cost = capture_mod.assignment_cost(ax, ay, px, py, tx, ty, "euclidean")
    assert capture_mod.assign_points(cost, np.array([[True, True, True]])).tolist() == [[0, 1, -1]]
    assert capture_mod.assign_points(cost, np.array([[False, True, True]])).tolist() == [[-1, 1, 0]]


@pytest.mark.parametrize("kind", ["euclidean", "similarity"])
def test_the_papers_assignment_example(kind):
    # Target (150, 150), capture radius 10, AUVs 1-4 as in the notes.
    tx, ty = np.array([150.0]), np.array([150.0])
    params = CaptureParams(num_points=4, radius=10.0, assignment_cost=kind)
    px, py = capture_mod.capture_points(tx, ty, params)
    ax = np.array([[12.69, 277.31, 276.82, 46.82]])
    ay = np.array([[35.82, 263.18, 47.31, 277.31]])
    cost = capture_mod.assignment_cost(ax, ay, px, py, tx, ty, kind)
    assignment = capture_mod.assign_points(cost, np.ones((1, 4), dtype=bool))
    got = [(round(float(px[0, k]), 9), round(float(py[0, k]), 9)) for k in assignment[0]]
    assert got == [(140.0, 150.0), (160.0, 150.0), (150.0, 140.0), (150.0, 160.0)]


@pytest.mark.parametrize("kind", ["euclidean", "similarity"])
def test_the_papers_assignment_example_through_the_env(kind):
    env = make_env(
        OPEN_WATER,
        {
            "auv": {"starts": [[12.69, 35.82, 0.0], [277.31, 263.18, 0.0], [276.82, 47.31, 0.0], [46.82, 277.31, 0.0]]},
            "capture": {"assignment_cost": kind},
        },
    )
    _, infos = env.reset(seed=0)
    cap = env.world_state.capture
    points = [
        (round(float(cap.x[0, infos[a]["assigned_point"]]), 9), round(float(cap.y[0, infos[a]["assigned_point"]]), 9))
        for a in env.agents
    ]
    assert points == [(140.0, 150.0), (160.0, 150.0), (150.0, 140.0), (150.0, 160.0)]


def test_similarity_cost_is_one_minus_cosine():
    tx, ty = np.array([0.0]), np.array([0.0])
    px, py = np.array([[10.0, 0.0]]), np.array([[0.0, 10.0]])
    ax, ay = np.array([[5.0, -3.0]]), np.array([[5.0, 0.0]])
    cost = capture_mod.assignment_cost(ax, ay, px, py, tx, ty, "similarity")
    np.testing.assert_allclose(
        cost[0], [[1 - math.cos(math.pi / 4), 1 - math.cos(math.pi / 4)], [2.0, 1.0]], atol=1e-12
    )


# --------------------------------------------------------- observations, NaN
ROLLOUT_CONFIGS = {
    "default": {},
    "discrete_vortex": {"action_mode": "discrete", "current": {"kind": "vortex", "core_radius": 2.0}},
    "velocity_gyre": {"action_mode": "velocity", "current": {"kind": "double_gyre", "gyre_epsilon": 1.5}},
    "noisy_six": {
        "auv": {"count": 6},
        "sensors": {"range_noise_std": 5.0, "current_noise_std": 2.0},
        "target": {"motion": "evasive", "speed": 6.0},
    },
    "fast_mixed": {
        "moving_obstacles": {"count": 3, "motion": ["orbit", "patrol", "random_walk"], "speed_range": [12.0, 20.0]},
        "target": {"motion": "constant_velocity", "speed": 4.0},
    },
}


@given(name=st.sampled_from(sorted(ROLLOUT_CONFIGS)), seed=st.integers(0, 2**16))
def test_observations_are_finite_and_inside_their_space_in_random_rollouts(name, seed):
    env = make_env(ROLLOUT_CONFIGS[name], {"max_steps": 40})
    act = random_policy(np.random.default_rng(seed + 1))
    obs, _ = env.reset(seed=seed)
    for _ in range(40):
        if not env.agents:
            obs, _ = env.reset()
        for agent, o in obs.items():
            assert np.isfinite(o).all()
            assert env.observation_space(agent).contains(o)
        obs, rewards, *_ = env.step(act(env, obs))
        assert all(math.isfinite(r) for r in rewards.values())
        st_ = env.state()
        assert np.isfinite(st_).all() and env.state_space.contains(st_)


# --------------------------------------------------------------- batch-first
def _deterministic_config(**extra):
    return config_from_dict(
        merge(
            {
                "current": {"kind": "none"},
                "moving_obstacles": {"count": 2, "motion": "linear", "speed_range": [0.0, 0.0]},
                "static_obstacles": {"count": 8},
                "target": {"motion": "static"},
                "auv": {"count": 4, "start_jitter": 3.0},
            },
            extra,
        )
    )


def test_batched_state_and_events_have_batch_first_shapes():
    cfg = config_from_dict({"auv": {"count": 5}, "capture": {"num_points": 3}, "moving_obstacles": {"count": 2}})
    sim = Simulator(cfg)
    b, n, k, m, o = 5, 5, 3, cfg.static_obstacles.num_obstacles, 2
    state = sim.reset(np.random.default_rng(0), b)
    a = state.auvs
    for name in ("x", "y", "heading", "speed", "ground_vx", "ground_vy", "alive", "collision", "energy", "distance"):
        assert getattr(a, name).shape == (b, n), name
    for name in ("x", "y", "occupied"):
        assert getattr(state.capture, name).shape == (b, k), name
    for name in ("assignment", "auv_occupies", "distance"):
        assert getattr(state.capture, name).shape == (b, n), name
    assert state.static_obstacles.x.shape == (b, m)
    assert state.moving_obstacles.x.shape == (b, o)
    assert state.target.x.shape == (b,) and state.t.shape == (b,)
    assert state.batch_size == b
    rng = np.random.default_rng(1)
    events = sim.step(state, rng.uniform(0, 1, (b, n)), rng.uniform(-1, 1, (b, n)), rng)
    for name in ("collided", "collision_kind", "distance_before", "distance_after", "auv_occupies"):
        assert getattr(events, name).shape == (b, n), name
    assert events.point_occupied.shape == (b, k)
    assert events.success.shape == (b,) and events.failed.shape == (b,)
    assert np.all(state.t == 1)
    u, v = sim.current_at(state, a.x, a.y)
    assert u.shape == v.shape == (b, n)


@given(seed=st.integers(0, 2**16), steps=st.integers(1, 12))
def test_a_worlds_trajectory_does_not_depend_on_other_worlds(seed, steps):
    cfg = _deterministic_config()
    sim = Simulator(cfg)
    rng = np.random.default_rng(seed)
    state = sim.reset(rng, 5)
    other = state.copy()
    controls = [(rng.uniform(0, 1, (5, 4)), rng.uniform(-1, 1, (5, 4))) for _ in range(steps)]
    for sf, tf in controls:
        sim.step(state, sf, tf, np.random.default_rng(0))
        # Same controls for worlds 1..4, different ones for world 0.
        sf2, tf2 = sf.copy(), tf.copy()
        sf2[0], tf2[0] = 1.0 - sf[0], -tf[0]
        sim.step(other, sf2, tf2, np.random.default_rng(1))
    for name in ("x", "y", "heading", "speed", "alive", "collision", "energy", "distance"):
        assert np.array_equal(getattr(state.auvs, name)[1:], getattr(other.auvs, name)[1:]), name
    assert np.array_equal(state.capture.assignment[1:], other.capture.assignment[1:])
    assert np.array_equal(state.capture.occupied[1:], other.capture.occupied[1:])


@given(seed=st.integers(0, 2**16), steps=st.integers(1, 15))
def test_batched_step_equals_stepping_each_world_alone(seed, steps):
    cfg = _deterministic_config(capture={"reassign_every_step": True})
    sim = Simulator(cfg)
    rng = np.random.default_rng(seed)
    batch = sim.reset(rng, 5)
    singles = [slice_world(batch, b) for b in range(5)]
    single_sims = [Simulator(cfg) for _ in range(5)]
    for _ in range(steps):
        sf, tf = rng.uniform(0, 1, (5, 4)), rng.uniform(-1, 1, (5, 4))
        events = sim.step(batch, sf, tf, np.random.default_rng(0))
        for b in range(5):
            ev = single_sims[b].step(singles[b], sf[b : b + 1], tf[b : b + 1], np.random.default_rng(0))
            for name in ("collided", "collision_kind", "auv_occupies", "point_occupied", "success", "failed"):
                assert np.array_equal(getattr(events, name)[b : b + 1], getattr(ev, name)), name
            # Floats to within rounding: vectorized sin/cos may differ by an ulp with the array length.
            np.testing.assert_allclose(events.distance_after[b : b + 1], ev.distance_after, rtol=1e-10, atol=1e-10)
    for b in range(5):
        for name in ("alive", "collision"):
            np.testing.assert_array_equal(getattr(batch.auvs, name)[b : b + 1], getattr(singles[b].auvs, name), name)
        for name in ("x", "y", "heading", "speed", "energy", "distance", "ground_vx"):
            np.testing.assert_allclose(
                getattr(batch.auvs, name)[b : b + 1],
                getattr(singles[b].auvs, name),
                rtol=1e-10,
                atol=1e-10,
                err_msg=name,
            )
        np.testing.assert_array_equal(batch.capture.assignment[b : b + 1], singles[b].capture.assignment)
        np.testing.assert_array_equal(batch.t[b : b + 1], singles[b].t)


def test_reset_of_a_batch_draws_different_worlds():
    sim = Simulator(config_from_dict({}))
    state = sim.reset(np.random.default_rng(0), 3)
    assert not np.array_equal(state.static_obstacles.x[0], state.static_obstacles.x[1])
    # Static obstacles keep their clearance from the starts and the capture points.
    cfg = sim.config
    s = state.static_obstacles
    for pts_x, pts_y in ((state.auvs.x, state.auvs.y), (state.capture.x, state.capture.y)):
        d = np.hypot(pts_x[:, :, None] - s.x[:, None, :], pts_y[:, :, None] - s.y[:, None, :]) - s.radius[:, None, :]
        assert np.all(d >= cfg.static_obstacles.clearance - 1e-9)
    assert np.all((s.x - s.radius >= 0) & (s.x + s.radius <= 300) & (s.y - s.radius >= 0) & (s.y + s.radius <= 300))


def test_wrap_angle_range():
    a = np.linspace(-20, 20, 1001)
    w = wrap_angle(a)
    assert np.all((w >= -np.pi) & (w < np.pi))
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-12)


def test_workspace_params_reject_nonpositive_sizes():
    from auv_capture_env.core.params import ConfigError

    with pytest.raises(ConfigError):
        WorkspaceParams(width=0.0)


# ---------------------------------------------------------------- the target
@pytest.mark.parametrize("motion", ["constant_velocity", "random_walk", "evasive"])
def test_the_target_stays_inside_the_workspace_and_out_of_a_lone_obstacle(motion):
    # One obstacle at a time: the push-out keeps the target clear of it.
    cfg = config_from_dict(
        {
            "static_obstacles": {"count": 4, "radius_range": [4.0, 8.0], "clearance": 12.0},
            "target": {"motion": motion, "speed": 4.0, "turn_std": 1.0, "position": None, "flee_radius": 400.0},
            "moving_obstacles": {"count": 0},
        }
    )
    sim = Simulator(cfg)
    rng = np.random.default_rng(5)
    state = sim.reset(rng, 20)
    r = cfg.target.radius
    moved = np.zeros(20)
    for _ in range(150):
        x0 = state.target.x.copy()
        sim.step(state, np.zeros((20, 4)), np.zeros((20, 4)), rng)
        moved += np.abs(state.target.x - x0)
        tx, ty = state.target.x, state.target.y
        assert np.all((tx >= r) & (tx <= 300 - r) & (ty >= r) & (ty <= 300 - r))
        s = state.static_obstacles
        gap = np.hypot(tx[:, None] - s.x, ty[:, None] - s.y) - s.radius - r
        # Obstacles that overlap another are the known failure below; count only lone ones.
        pair = np.hypot(s.x[:, :, None] - s.x[:, None, :], s.y[:, :, None] - s.y[:, None, :])
        overlaps = (pair < s.radius[:, :, None] + s.radius[:, None, :] + 2 * r + 1e-9).sum(axis=2) > 1
        assert np.all(gap[~overlaps] >= -1e-9)
        assert np.isfinite(state.target.vx).all() and np.isfinite(state.target.heading).all()
    assert np.all(moved > 0)  # every target did move


def test_the_target_is_kept_out_of_overlapping_obstacles():
    # Regression: the target used to be pushed out of the deepest obstacle only, into the other one.
    env = make_env(
        OPEN_WATER,
        {
            "static_obstacles": {"circles": [[150.0, 150.0, 10.0], [165.0, 150.0, 10.0]]},
            "target": {
                "position": [157.5, 175.0],
                "motion": "constant_velocity",
                "heading": -math.pi / 2,
                "speed": 23.0,
            },
        },
    )
    env.reset(seed=0)
    env.step({a: np.array([-1.0, 0.0], np.float32) for a in env.agents})
    t = env.world_state.target
    for cx in (150.0, 165.0):
        assert math.hypot(t.x[0] - cx, t.y[0] - 150.0) >= 10.0 + env.config.target.radius - 1e-9


# ------------------------------------------------------------------- sensors
@given(seed=st.integers(0, 2**20))
def test_sonar_ranges_match_ray_marching(seed):
    from auv_capture_env.core.params import SensorParams
    from auv_capture_env.core.sensors import beam_angles, sonar_ranges

    rng = np.random.default_rng(seed)
    params, ws = SensorParams(num_beams=5, half_angle=1.0, sonar_range=80.0), WorkspaceParams()
    n, m = 2, 6
    x, y = rng.uniform(5, 295, (1, n)), rng.uniform(5, 295, (1, n))
    heading = rng.uniform(-4, 4, (1, n))
    cx = np.concatenate([rng.uniform(0, 300, (1, m)), x], axis=1)
    cy = np.concatenate([rng.uniform(0, 300, (1, m)), y], axis=1)
    cr = np.concatenate([rng.uniform(1, 15, (1, m)), np.full((1, n), 0.5)], axis=1)
    clear = np.hypot(x[0][:, None] - cx[0, :m], y[0][:, None] - cy[0, :m]) > cr[0, :m]
    assume(clear.all())
    r2 = np.repeat((cr * cr)[:, None, :], n, axis=1)
    r2[0, np.arange(n), np.arange(n) + m] = -np.inf  # each AUV's own body is hidden from its sonar
    ranges = sonar_ranges(x, y, heading, cx, cy, r2, params, ws)
    assert ranges.shape == (1, n, 5)
    t = np.linspace(0, 80, 16001)
    for i in range(n):
        for k, a in enumerate(beam_angles(params)):
            px, py = x[0, i] + t * math.cos(heading[0, i] + a), y[0, i] + t * math.sin(heading[0, i] + a)
            hit = (px < 0) | (px > 300) | (py < 0) | (py > 300)
            for c in range(m + n):
                if c != m + i:
                    hit |= np.hypot(px - cx[0, c], py - cy[0, c]) <= cr[0, c]
            expected = t[np.argmax(hit)] if hit.any() else 80.0
            assert abs(ranges[0, i, k] - expected) <= 0.01


def test_team_view_shows_moving_obstacles_only_inside_the_field_of_view():
    cfg = config_from_dict(
        {
            "auv": {"count": 1, "starts": [[150.0, 150.0, 0.0]]},
            "capture": {"num_points": 1},
            "static_obstacles": {"circles": []},
            "moving_obstacles": {"count": 2, "speed_range": [0.0, 0.0], "clearance": 0.0},
            "current": {"kind": "none"},
        }
    )
    from auv_capture_env.core.views import build_team_view

    sim = Simulator(cfg)
    state = sim.reset(np.random.default_rng(0), 1)
    state.moving_obstacles.x[...] = [[180.0, 120.0]]  # ahead, behind
    state.moving_obstacles.y[...] = [[150.0, 150.0]]
    view = build_team_view(cfg, state, np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1, 9)))
    assert view.moving_x[0, 0, 0] == 180.0 and view.moving_y[0, 0, 0] == 150.0
    assert np.isnan(view.moving_x[0, 0, 1]) and np.isnan(view.moving_r[0, 0, 1])
    assert view.has_point[0, 0] and view.point_x[0, 0] == pytest.approx(160.0)


@pytest.mark.parametrize("n", [1, 2, 4, 5, 9, 16])
def test_default_starts_are_distinct_inside_and_face_the_target(n):
    from auv_capture_env.core.step import default_starts

    cfg = config_from_dict({"auv": {"count": n}, "capture": {"num_points": 1}})
    starts = default_starts(cfg)
    assert starts.shape == (n, 3)
    x, y, h = starts.T
    body = cfg.auv.body_radius
    assert np.all((x > body) & (x < 300 - body) & (y > body) & (y < 300 - body))
    d = np.hypot(x[:, None] - x[None], y[:, None] - y[None]) + np.eye(n) * 1e9
    assert np.all(d > 2 * body)
    np.testing.assert_allclose(angle_diff(h, np.arctan2(150 - y, 150 - x)), 0.0, atol=1e-12)


@pytest.mark.parametrize("dt", [0.5, 1.0, 2.0])
def test_time_step_scales_the_motion(dt):
    env = make_env(
        OPEN_WATER,
        {
            "auv": {"count": 1, "starts": [[50.0, 150.0, 0.0]], "max_speed_change": 2.0},
            "capture": {"num_points": 1},
            "current": {"kind": "uniform", "magnitude": 1.0, "angle": math.pi / 2},
            "dt": dt,
        },
    )
    env.reset(seed=0)
    a = env.world_state.auvs
    for k in range(1, 4):
        x0, y0 = a.x[0, 0], a.y[0, 0]
        env.step({"auv_0": np.array([1.0, 0.0], np.float32)})
        a = env.world_state.auvs
        speed = min(5.0, 2.0 * dt * k)  # ramps up by max_speed_change * dt per step
        assert a.speed[0, 0] == pytest.approx(speed)
        assert a.x[0, 0] - x0 == pytest.approx(speed * dt)
        assert a.y[0, 0] - y0 == pytest.approx(1.0 * dt)
