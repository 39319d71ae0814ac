"""Interception of a moving target (policies/bnwn/intercept.py) and its use in BNWN (issue 18)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from auv_capture_env import auv_capture_v1
from auv_capture_env.policies import make_policy
from auv_capture_env.policies.bnwn.intercept import (
    TargetTrack,
    encircle_points,
    fold,
    intercept_time,
    predict_points,
    segment_clear,
)

BOX = (0.0, 0.0, 300.0, 300.0)


def test_the_track_estimates_a_constant_velocity_from_the_last_sightings():
    track = TargetTrack(2, window=2)
    vx, vy, known = track.velocity()
    assert not known.any() and (vx == 0).all() and (vy == 0).all()
    for t in range(4):
        track.update(np.array([t, t]), np.array([10.0 + 2 * t, 5.0]), np.array([3.0, 7.0 - 0.5 * t]))
    track.update(np.array([3, 3]), np.array([99.0, 99.0]), np.array([99.0, 99.0]))  # a repeated step is ignored
    vx, vy, known = track.velocity()
    assert known.all()
    np.testing.assert_allclose(vx, [2.0, 0.0])
    np.testing.assert_allclose(vy, [0.0, -0.5])


def test_a_static_target_is_predicted_where_its_point_is_bit_for_bit():
    rng = np.random.default_rng(0)
    px, py = rng.uniform(0, 300, (3, 4)), rng.uniform(0, 300, (3, 4))
    zero = np.zeros(3)
    gx, gy = predict_points(px, py, rng.uniform(0, 300, 3), rng.uniform(0, 300, 3), zero, zero, 17.0, BOX, BOX)
    assert np.array_equal(gx, px) and np.array_equal(gy, py)


def test_intercept_time_of_a_head_on_and_a_receding_point():
    # Point 30 ahead coming at 1 per step, AUV at 5: they meet after 30 / 6 = 5 steps.
    tau = intercept_time(np.array([30.0]), np.array([0.0]), np.array([-1.0]), np.array([0.0]), 5.0, 100.0)
    assert tau[0] == pytest.approx(5.0)
    # Point 30 ahead running away at 1: 30 / 4 = 7.5 steps.
    tau = intercept_time(np.array([30.0]), np.array([0.0]), np.array([1.0]), np.array([0.0]), 5.0, 100.0)
    assert tau[0] == pytest.approx(7.5)
    # A point that outruns the AUV: the horizon.
    tau = intercept_time(np.array([30.0]), np.array([0.0]), np.array([6.0]), np.array([0.0]), 5.0, 40.0)
    assert tau[0] == 40.0


@settings(max_examples=200, deadline=None)
@given(
    dx=st.floats(-200, 200),
    dy=st.floats(-200, 200),
    vx=st.floats(-3.5, 3.5),
    vy=st.floats(-3.5, 3.5),
)
@example(dx=1.0, dy=0.0, vx=-5e-324, vy=0.0)  # a denormal speed once overflowed the unused a == 0 branch
def test_the_auv_swimming_straight_meets_the_point_at_the_intercept_time(dx, dy, vx, vy):
    speed = 5.0
    tau = float(intercept_time(np.array([dx]), np.array([dy]), np.array([vx]), np.array([vy]), speed, 1e6)[0])
    assert tau >= 0.0
    meet = math.hypot(dx + vx * tau, dy + vy * tau)
    assert meet == pytest.approx(speed * tau, rel=1e-6, abs=1e-6)


def test_the_prediction_bounces_off_the_walls_like_the_target():
    assert fold(np.array([310.0]), 0.0, 300.0)[0] == pytest.approx(290.0)
    assert fold(np.array([-20.0]), 0.0, 300.0)[0] == pytest.approx(20.0)
    assert fold(np.array([650.0]), 0.0, 300.0)[0] == pytest.approx(50.0)
    # Target at x = 280 moving +x at 2 for 15 steps: 310 -> reflected to 290 (box 0..300); point 10 west of it.
    gx, gy = predict_points(
        np.array([[270.0]]), np.array([[150.0]]), np.array([280.0]), np.array([150.0]),
        np.array([2.0]), np.array([0.0]), np.array([[15.0]]), BOX, BOX,
    )  # fmt: skip
    assert gx[0, 0] == pytest.approx(280.0) and gy[0, 0] == pytest.approx(150.0)


def test_the_ring_tightens_at_the_pace_of_the_farthest_auv():
    # Points at radius 10 east and west of a target at the origin; AUVs 60 and 100 away.
    gx, gy = np.array([[10.0, -10.0]]), np.array([[0.0, 0.0]])
    cx = cy = np.zeros((1, 2))
    ax, ay = np.array([[60.0, -100.0]]), np.zeros((1, 2))
    rx, ry = encircle_points(gx, gy, cx, cy, ax, ay, np.ones((1, 2), bool), 10.0, 15.0)
    np.testing.assert_allclose(rx, [[85.0, -85.0]])
    np.testing.assert_allclose(ry, [[0.0, 0.0]])
    # Once everyone is close, the ring is the capture circle itself.
    rx, _ = encircle_points(gx, gy, cx, cy, np.array([[12.0, -20.0]]), ay, np.ones((1, 2), bool), 10.0, 15.0)
    np.testing.assert_allclose(rx, [[10.0, -10.0]])
    # A team still far away does not push the ring past its widest radius.
    rx, _ = encircle_points(gx, gy, cx, cy, ax, ay, np.ones((1, 2), bool), 10.0, 15.0, max_radius=40.0)
    np.testing.assert_allclose(rx, [[40.0, -40.0]])
    # Ring goals stay inside the box; the capture points themselves are not moved.
    box = (-50.0, -50.0, 50.0, 50.0)
    rx, _ = encircle_points(gx, gy, cx, cy, ax, ay, np.ones((1, 2), bool), 10.0, 15.0, box=box)
    np.testing.assert_allclose(rx, [[50.0, -50.0]])
    rx, _ = encircle_points(gx, gy, cx, cy, ax, ay, np.ones((1, 2), bool), 10.0, 15.0, box=(-5.0, -5.0, 5.0, 5.0))
    np.testing.assert_allclose(rx, [[5.0, -5.0]])
    near = np.array([[12.0, -20.0]])
    rx, _ = encircle_points(gx, gy, cx, cy, near, ay, np.ones((1, 2), bool), 10.0, 15.0, box=(-5.0, -5.0, 5.0, 5.0))
    np.testing.assert_allclose(rx, [[10.0, -10.0]])


def test_segment_clear():
    cx, cy, r = np.array([[50.0]]), np.array([[0.0]]), np.array([[5.0]])
    hit = segment_clear(np.array([[0.0]]), np.array([[0.0]]), np.array([[100.0]]), np.array([[0.0]]), cx, cy, r)
    miss = segment_clear(np.array([[0.0]]), np.array([[10.0]]), np.array([[100.0]]), np.array([[10.0]]), cx, cy, r)
    assert not hit[0, 0] and miss[0, 0]


def _actions(policy_name, scenario, steps, seed=0, **kwargs):
    env = auv_capture_v1.parallel_env(scenario=scenario)
    env.reset(seed=seed)
    policy = make_policy(policy_name, **kwargs)
    policy.reset(env.config, np.random.default_rng(0))
    index = {a: i for i, a in enumerate(env.possible_agents)}
    out = []
    for _ in range(steps):
        if not env.agents:
            break
        actions = policy.act(env.team_view())[0]
        out.append(actions.copy())
        env.step({a: actions[index[a]] for a in env.agents})
    return np.array(out), policy


def test_interception_changes_nothing_with_a_static_target():
    plain, _ = _actions("bnwn", "paper_no_current", 40, record=False)
    intercepting, _ = _actions("bnwn-intercept", "paper_no_current", 40, record=False)
    assert np.array_equal(plain, intercepting)


def test_a_moving_target_repairs_the_chain_instead_of_rebuilding_it_every_step():
    steps = 40
    _, chase = _actions("bnwn", "pursuit_constant", steps)
    _, intercept = _actions("bnwn-intercept", "pursuit_constant", steps)
    chase_replans = sum(int(d.replanned[0].sum()) for d in chase.history)
    intercept_replans = sum(int(d.replanned[0].sum()) for d in intercept.history)
    n = len(intercept.history) * 4
    assert chase_replans == len(chase.history) * 4  # the point moves every step: a full re-plan each time
    assert intercept_replans < 0.5 * n
    # The chains still end where the AUVs aim.
    for i, chain in enumerate(intercept.chains[0]):
        assert chain is not None and intercept.memory is not None
        np.testing.assert_allclose(chain.nodes[-1], intercept.memory.goal_now[0, i])


def test_constructor_arguments_are_checked():
    for bad in (
        {"intercept_speed": 0.0},
        {"repair_distance": -1.0},
        {"encircle_tighten": 0.0},
        {"encircle_radius": 0.0},
        {"max_wait": 0},
    ):
        with pytest.raises(ValueError):
            make_policy("bnwn-intercept", **bad)


def test_landing_is_given_up_when_a_moving_obstacle_comes_near_the_point():
    import dataclasses

    env = auv_capture_v1.parallel_env(scenario="paper_no_current")
    env.reset(seed=0)
    view = env.unwrapped.team_view()
    px, py = float(view.point_x[0, 0]), float(view.point_y[0, 0])
    x, y = view.x.copy(), view.y.copy()
    x[0, 0], y[0, 0] = px, py  # AUV 0 holds its capture point
    mx = np.full(view.moving_x.shape, np.nan)
    my, mr = mx.copy(), mx.copy()
    lands = {}
    for distance in (12.0, 40.0):
        mx[0, 0, 0], my[0, 0, 0], mr[0, 0, 0] = px + distance, py, 5.0  # seen once: extrapolated as standing
        hand_built = dataclasses.replace(view, x=x, y=y, moving_x=mx, moving_y=my, moving_r=mr)
        for clearance in (0.0, 8.0):
            policy = make_policy("bnwn", landing_clearance=clearance, share_sightings=False)
            policy.act(hand_built)
            lands[distance, clearance] = bool(np.allclose(policy.last.waypoint[0, 0], [px, py]))
    # 12 - 5 = 7 to the surface: inside a clearance of 8, so the AUV lets the grid choose.
    assert lands == {(12.0, 0.0): True, (12.0, 8.0): False, (40.0, 0.0): True, (40.0, 8.0): True}
    with pytest.raises(ValueError, match="landing_clearance"):
        make_policy("bnwn", landing_clearance=-1.0)
