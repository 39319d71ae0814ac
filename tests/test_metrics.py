"""Metrics on hand-made trajectories: turns (and their sensitivity), speed jumps, clearance, decision time."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_capture_env import auv_capture_v1, make_policy, run_episode
from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.step import TURN_SENSITIVITY_DEG, Simulator
from auv_capture_env.metrics import episode_metrics

OPEN = {"static_obstacles": {"count": 0}, "moving_obstacles": {"count": 0}, "current": {"kind": "none"}}


def _drive(cfg, controls):
    """Step one world through (speed_fraction, turn_fraction) pairs for AUV 0 (others stay still)."""
    sim = Simulator(cfg)
    rng = np.random.default_rng(0)
    state = sim.reset(rng, 1)
    n = cfg.auv.count
    for speed, turn in controls:
        sf = np.zeros((1, n))
        tf = np.zeros((1, n))
        sf[0, 0], tf[0, 0] = speed, turn
        sim.step(state, sf, tf, rng)
    return state


def test_a_square_path_has_three_turns():
    # Four straight legs joined by hard turns: speed 5, R = 10 -> 0.5 rad per step,
    # so each 90-degree corner takes pi/2 / 0.5 = 3.14 -> 4 turning steps.
    cfg = config_from_dict(auv={"count": 1, "starts": [[50, 50, 0.0]]}, capture={"num_points": 1}, **OPEN)
    straight = [(1.0, 0.0)] * 6
    corner = [(1.0, 1.0)] * 3 + [(1.0, (math.pi / 2 - 1.5) / 0.5)]
    state = _drive(cfg, straight + corner + straight + corner + straight + corner + straight)
    heading = state.auvs.heading[0, 0]
    assert math.isclose(abs(heading), math.pi / 2, abs_tol=1e-9)  # three left corners: 0 -> 3 pi / 2
    # Each corner takes 4 turning steps; consecutive same-way steps are one turn.
    assert state.auvs.turns[0, 0] == 3


def test_a_zigzag_counts_every_change_of_direction():
    cfg = config_from_dict(auv={"count": 1, "starts": [[50, 150, 0.0]]}, capture={"num_points": 1}, **OPEN)
    state = _drive(cfg, [(1.0, 0.5), (1.0, 0.5), (1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (1.0, 0.0), (1.0, 0.5)])
    assert state.auvs.turns[0, 0] == 4  # left, right, left, (straight), left


def test_turn_threshold_and_sensitivity_counts():
    cfg = config_from_dict(auv={"count": 1, "starts": [[150, 100, 0.0]]}, capture={"num_points": 1}, **OPEN)
    # Heading changes of 3 degrees for 4 steps, then 15 degrees for 2 steps.
    small, big = math.radians(3) / 0.5, math.radians(15) / 0.5
    state = _drive(cfg, [(1.0, small)] * 4 + [(1.0, big)] * 2)
    assert state.auvs.turns[0, 0] == 1  # the two 15-degree steps form one turn above 5 degrees
    counts = dict(zip(TURN_SENSITIVITY_DEG, state.auvs.turns_by_threshold[0, 0], strict=True))
    assert counts == {1.0: 1, 2.0: 1, 5.0: 1, 10.0: 1, 20.0: 0}  # one continuous left turn above 1 and 2 degrees


def test_speed_jumps_count_changes_above_the_threshold():
    cfg = config_from_dict(auv={"count": 1, "starts": [[50, 150, 0.0]]}, capture={"num_points": 1}, **OPEN)
    # speeds 5, 5, 4.5, 2, 2, 5: jumps > 1.0 at 0->5, 4.5->2 and 2->5.
    state = _drive(cfg, [(1.0, 0), (1.0, 0), (0.9, 0), (0.4, 0), (0.4, 0), (1.0, 0)])
    assert state.auvs.speed_jumps[0, 0] == 3


def test_min_clearance_is_the_closest_surface_gap():
    cfg = config_from_dict(
        auv={"count": 1, "starts": [[50, 150, 0.0]]},
        capture={"num_points": 1},
        static_obstacles={"circles": [[100, 160, 5]]},
        moving_obstacles={"count": 0},
        current={"kind": "none"},
    )
    state = _drive(cfg, [(1.0, 0.0)] * 15)  # passes (100, 150) at step 10, 10 below the centre
    body = cfg.auv.body_radius
    assert math.isclose(state.auvs.min_clearance[0, 0], 10 - 5 - body, abs_tol=1e-9)
    m = episode_metrics(state, 0, False, None)
    assert math.isclose(m["min_clearance_per_auv"][0], 10 - 5 - body, abs_tol=1e-9)


def test_no_obstacles_gives_no_clearance_and_json_friendly_none():
    cfg = config_from_dict(auv={"count": 1}, capture={"num_points": 1}, **OPEN)
    state = _drive(cfg, [(1.0, 0.0)] * 3)
    assert episode_metrics(state, 0, False, None)["min_clearance_per_auv"] == [None]


@pytest.mark.parametrize("policy", ["greedy", "apf"])
def test_decision_time_is_reported(policy):
    env = auv_capture_v1.parallel_env(**OPEN, max_steps=30)
    result = run_episode(env, make_policy(policy), seed=0)
    assert 0 < result["decision_time_ms_mean"] <= result["decision_time_ms_max"]


def test_distance_to_polyline_on_a_hand_made_path():
    from auv_capture_env.metrics import distance_to_polyline

    path = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    points = np.array([[5.0, 3.0], [12.0, 5.0], [-4.0, 3.0], [10.0, 0.0]])
    assert np.allclose(distance_to_polyline(points, path), [3.0, 2.0, 5.0, 0.0])
    assert np.allclose(distance_to_polyline(points[:1], path[:1]), [math.hypot(5, 3)])


def test_cross_track_deviation_of_a_planner_and_none_without_a_plan():
    env = auv_capture_v1.parallel_env(scenario="paper_comparison")
    result = run_episode(env, make_policy("astar"), seed=0)
    mean, peak = result["cross_track_mean_per_auv"][0], result["cross_track_max_per_auv"][0]
    assert 0.0 <= mean <= peak < 15.0  # it follows its own path, within about a turning radius
    greedy = run_episode(env, make_policy("greedy"), seed=0)
    assert greedy["cross_track_mean_per_auv"] == [None]


# ---------------------------------------------------------------- moving targets (issue 18)
def test_the_target_path_and_the_time_each_point_was_held():
    # One AUV parked 5 east of the only capture point (angle 0, radius 10) of a target that moves
    # east at 0.5 per step: the point passes under the AUV.
    cfg = config_from_dict(
        auv={"count": 1, "starts": [[165.0, 150.0, 0.0]]},
        capture={"num_points": 1, "occupy_distance": 3.0},
        target={"position": [150.0, 150.0], "motion": "constant_velocity", "heading": 0.0, "speed": 0.5},
        **OPEN,
    )
    state = _drive(cfg, [(0.0, 0.0)] * 30)
    m = episode_metrics(state, 0, False, None)
    assert m["target_path_length"] == pytest.approx(15.0)
    # Point 0 at x = 160 + 0.5 t; the AUV at 165 holds it while |165 - 160 - 0.5 t| <= 3: t = 4 .. 16.
    assert m["point_first_held"] == [4]
    assert m["point_held_steps"] == [13]


def test_a_static_target_has_no_path_and_a_never_held_point_is_none():
    cfg = config_from_dict(
        auv={"count": 2, "starts": [[50.0, 50.0, 0.0], [250.0, 50.0, 0.0]]}, capture={"num_points": 2}, **OPEN
    )
    m = episode_metrics(_drive(cfg, [(0.5, 0.0)] * 5), 0, False, None)
    assert m["target_path_length"] == 0.0
    assert m["point_held_steps"] == [0, 0] and m["point_first_held"] == [None, None]
