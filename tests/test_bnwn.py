"""BNWN parts on hand-built cases, formula checks against Table 2, the live Table 2 run, and the policy in the env."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_capture_env import auv_capture_v1
from auv_capture_env.core.params import ConfigError
from auv_capture_env.policies import make_policy
from auv_capture_env.policies.bnwn import BNWNParams, BNWNPolicy
from auv_capture_env.policies.bnwn.dj import TrackBuffer, danger_closest_approach, danger_judgment
from auv_capture_env.policies.bnwn.domains import BLACK, GRAY, GREEN, boundary_function, divide_obstacles
from auv_capture_env.policies.bnwn.dynamic_grid import (
    GridParams,
    attraction_factor,
    ellipse,
    grid_steps,
    neuron_lattice,
    pheromone,
    repulsion_factor,
    select_neuron,
)
from auv_capture_env.policies.bnwn.params import PAPER_AVOIDANCE
from auv_capture_env.policies.bnwn.subtargets import SubtargetParams, plan_red_nodes
from auv_capture_env.policies.vvs import along_heading, exact_velocity, synthesize
from auv_capture_env.rollout import run_episode
from auv_capture_env.scenarios import load_scenario

# Successes of 20 (seeds 0-19) the crossing paper scenarios must keep (see the mission test).
MISSION_BAR = {"paper_no_current": 17, "paper_static_current": 17, "paper_dynamic_current": 17}

# ------------------------------------------------ Table 2: formula checks
# These feed Definition 9 and eq. 22-25 with inputs back-solved from Table 2's
# rows and check that the formulas give the printed numbers: checks of our
# reading of the formulas, not a reproduction (that is the live run below,
# test_live_table2_rows_from_a_run_of_the_planner).


@given(st.floats(0.0, 19.0))
def test_formula_check_steps_sum_to_ten_with_equal_learning_rates(v_b):
    tau, kappa, _ = grid_steps(np.array(v_b), GridParams(psi1=0.2, psi2=0.2))
    assert float(tau + kappa) == pytest.approx(10.0)


def test_formula_check_steps_for_the_fast_and_slow_obstacle():
    params = GridParams(psi2=0.2)
    tau, kappa, fast = grid_steps(np.array([14.14, 7.07, 0.0]), params)
    np.testing.assert_allclose(tau, [2.17, 6.41, 5.0], atol=0.01)
    np.testing.assert_allclose(kappa, [7.83, 3.59, 5.0], atol=0.01)
    assert fast.tolist() == [True, False, False]


def _densities(distance, v_b, params):
    e = ellipse(np.array(0.0), np.array(0.0), np.asarray(distance, float), np.array(0.0), np.array(v_b), params)
    return float(e.lambda_hw), float(e.lambda_lw)


def test_formula_check_auv4_rows_from_back_solved_distances():
    # AUV 4, iterations 13-16: tau = 6.41, the AUV advances one axial step per iteration.
    params = GridParams(psi2=0.2)
    d0 = (7.13 - params.beta) * 2 * 6.414  # the distance implied by the first row
    rows = [(7.13, 8.84), (6.63, 8.47), (6.12, 8.09), (5.63, 7.68)]
    for k, (hw, lw) in enumerate(rows):
        got = _densities(d0 - k * 6.414, 7.07, params)
        assert got == pytest.approx((hw, lw), abs=0.02)


def test_formula_check_auv1_rows_with_the_table2_fit_rule():
    params = GridParams(psi2=0.2, fast_lateral_rule="table2_fit")
    d0 = (10.86 - params.beta) * 2 * 2.172
    for k, (hw, lw) in enumerate([(10.86, 4.73), (10.36, 4.59), (9.86, 4.46)]):
        assert _densities(d0 - k * 2.172, 14.14, params) == pytest.approx((hw, lw), abs=0.02)
    # The default rule keeps b_w = sqrt(a^2 - c^2): an ellipse, which these rows are not.
    assert _densities(d0, 14.14, GridParams(psi2=0.2))[1] < 2.0


@given(st.floats(20.0, 250.0), st.floats(1.0, 10.0))
def test_free_motion_density_falls_half_per_step(distance, tau_like):
    params = GridParams(e1=tau_like)
    hw0, _ = _densities(distance, 0.0, params)
    hw1, _ = _densities(distance - tau_like, 0.0, params)
    assert hw0 - hw1 == pytest.approx(0.5)


def test_lattice_is_the_three_by_three_neighbourhood_inside_the_ellipse():
    params = GridParams()
    e = ellipse(np.array([0.0]), np.array([0.0]), np.array([40.0]), np.array([0.0]), np.array([0.0]), params)
    x, y, m, n, inside = neuron_lattice(np.array([0.0]), np.array([0.0]), e, params)
    assert x.shape == (1, 9)
    assert sorted(zip(m.tolist(), n.tolist(), strict=True)) == [(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)]
    ahead = (m == 1) & (n == 0)
    assert x[0, ahead][0] == pytest.approx(5.0) and y[0, ahead][0] == pytest.approx(0.0)
    assert inside.all()


# ---------------------------------------------------------------- pheromone


def test_attraction_and_repulsion_factors_match_eq_8_and_9():
    assert attraction_factor(np.array(0.0)) == pytest.approx(0.25)
    assert attraction_factor(np.array(50.0)) == pytest.approx(1 / 3)
    d = np.array([0.5, 2.0])
    np.testing.assert_allclose(repulsion_factor(d), np.exp(d) * (2 - np.exp(-d)) / (1 + np.exp(-d)))


def test_pheromone_prefers_the_neuron_nearest_the_red_node_and_avoids_obstacles():
    params = GridParams()
    nx = np.array([[5.0, 0.0, 3.5]])
    ny = np.array([[0.0, 0.0, 3.5]])
    red = (np.array([50.0]), np.array([0.0]))
    free, pruned = pheromone(nx, ny, *red, np.zeros((1, 0)), np.zeros((1, 0)), np.zeros((1, 0)), params)
    assert free.argmax() == 0 and not pruned.any()
    # An obstacle whose influence disk covers the first neuron: pruned; the repulsion lowers its neighbour.
    src = (np.array([[6.0]]), np.array([[0.0]]), np.array([[2.0]]))
    x, pruned = pheromone(nx, ny, *red, *src, params)
    assert pruned[0].tolist() == [True, False, False]
    assert x[0, 2] < free[0, 2]


def test_select_neuron_breaks_ties_by_angle_then_distance():
    x = np.array([[1.0, 1.0, 1.0, 0.5]])
    valid = np.array([[True, True, True, True]])
    chi = np.array([[0.3, 0.1, 0.1, 0.0]])
    d = np.array([[5.0, 6.0, 4.0, 1.0]])
    idx, ok = select_neuron(x, valid, chi, d)
    assert idx.tolist() == [2] and ok.all()
    idx, ok = select_neuron(x, np.zeros_like(valid), chi, d)
    assert not ok.any()


# ---------------------------------------------------------------- domains


def test_domain_division_colours_on_a_hand_built_map():
    # Line from (0, 0) to (200, 0): one obstacle on it, one 15 beside it (joins by distance <= 2R),
    # one far away.
    x, y, r = np.array([100.0, 100.0, 100.0]), np.array([5.0, 20.0, 120.0]), np.array([5.0, 5.0, 5.0])
    div = divide_obstacles(x, y, r, np.array([0.0, 0.0]), np.array([200.0, 0.0]), 10.0)
    assert div.colour.tolist() == [BLACK, GRAY, GREEN]
    assert div.domain.tolist() == [0, 0, -1] and div.parent.tolist() == [-1, 0, -1]
    assert div.zeta.tolist() == [1.5, 1.5, 0.6]  # zeta_low = 0.5, raised so zeta R >= radius + margin
    assert [d.tolist() for d in div.domains()] == [[0, 1]]
    curve = boundary_function(div, div.domains()[0], side=1.0)
    assert curve is None  # both members at the same along-line position
    x2 = np.array([80.0, 110.0])
    div2 = divide_obstacles(
        x2, np.array([5.0, 8.0]), np.array([4.0, 4.0]), np.array([0.0, 0.0]), np.array([200.0, 0.0])
    )
    curve = boundary_function(div2, np.array([0, 1]), side=1.0)
    assert curve is not None
    assert float(curve(80.0)) == pytest.approx(5.0 + div2.influence_radius[0])
    assert float(curve(110.0)) == pytest.approx(8.0 + div2.influence_radius[1])


# ---------------------------------------------------------------- red nodes


def _clear(chain, x, y, threat):
    poly = chain.polyline
    for p, q in itertools.pairwise(poly):
        t = np.linspace(0, 1, 200)[:, None]
        pts = p + t * (q - p)
        d = np.hypot(pts[:, :1] - x[None, :], pts[:, 1:] - y[None, :])
        assert (d >= threat - 1e-3).all()


def test_red_node_chain_goes_around_one_obstacle_and_ends_at_the_goal():
    params = SubtargetParams()
    x, y, r = np.array([100.0]), np.array([102.0]), np.array([6.0])
    chain = plan_red_nodes(np.array([20.0, 100.0]), np.array([180.0, 100.0]), x, y, r, params)
    assert len(chain.nodes) == 2
    np.testing.assert_allclose(chain.nodes[-1], [180.0, 100.0])
    assert chain.nodes[0][1] < 100.0  # the obstacle leans left: detour on the right
    _clear(chain, x, y, (1.5 + 1.0) * 10.0)


def test_symmetric_obstacle_turns_counter_clockwise_and_free_line_is_direct():
    params = SubtargetParams()
    chain = plan_red_nodes(
        np.array([20.0, 100.0]), np.array([180.0, 100.0]), np.array([100.0]), np.array([100.0]), np.array([5.0]), params
    )
    assert chain.nodes[0][1] > 100.0  # constraint 4: the counter-clockwise side wins a tie
    free = plan_red_nodes(
        np.array([20.0, 100.0]), np.array([180.0, 100.0]), np.array([100.0]), np.array([200.0]), np.array([5.0]), params
    )
    assert len(free.nodes) == 1


def test_long_domain_gives_two_red_nodes():
    # A row of obstacles along the line: the tangency points are more than K R apart (eq. 5, third case).
    x = np.arange(70.0, 131.0, 15.0)
    chain = plan_red_nodes(
        np.array([10.0, 100.0]), np.array([190.0, 100.0]), x, np.full(x.size, 98.0), np.full(x.size, 5.0)
    )
    assert len(chain.nodes) == 3
    assert chain.nodes[0][1] == pytest.approx(chain.nodes[1][1])  # both on the supporting line
    _clear(chain, x, np.full(x.size, 98.0), 24.9)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(60, 240), st.floats(60, 240), st.floats(3, 10)), min_size=1, max_size=8))
def test_chain_always_ends_at_the_goal_inside_the_workspace(obstacles):
    arr = np.array(obstacles)
    chain = plan_red_nodes(np.array([10.0, 10.0]), np.array([290.0, 290.0]), arr[:, 0], arr[:, 1], arr[:, 2])
    np.testing.assert_allclose(chain.nodes[-1], [290.0, 290.0])
    assert ((chain.nodes >= 0) & (chain.nodes <= 300)).all()
    assert len(chain.nodes) <= SubtargetParams().max_nodes


# ---------------------------------------------------------------- DJ


def _track(points):
    buf = TrackBuffer(1, 1, 1, length=10)
    for k, (px, py) in enumerate(points):
        buf.update(np.array([float(k)]), np.array([[[px]]]), np.array([[[py]]]))
    return buf


def _dj(points, auv=(0.0, 0.0), red=(60.0, 0.0), reading="arrival"):
    flag, speed = danger_judgment(
        _track(points),
        np.array([[auv[0]]]),
        np.array([[auv[1]]]),
        np.array([[red[0]]]),
        np.array([[red[1]]]),
        5.0,
        reading=reading,
    )
    return bool(flag[0, 0, 0]), float(speed[0, 0, 0])


def test_dj_literal_flags_an_obstacle_about_to_cross_the_leg():
    # Coming down toward (37, 0) on the leg, closing on the AUV, the red node and the crossing,
    # and already within sqrt(75) of the crossing.
    track = [(45.0, 20.0), (44.0, 16.0), (43.0, 12.0), (42.0, 8.0), (41.0, 4.0)]
    flag, speed = _dj(track, reading="literal")
    assert flag and speed == pytest.approx(np.hypot(1.0, 4.0))
    # The same track two points earlier is still more than sqrt(75) from the crossing: not yet.
    assert not _dj(track[:3], reading="literal")[0]
    # Between the AUV and the red node but heading for the AUV only (away from the red node): safe.
    assert not _dj([(45.0, 2.0), (40.0, 2.0), (35.0, 2.0)], reading="literal")[0]


def test_dj_arrival_reading_fires_as_soon_as_a_fast_crossing_is_tracked():
    # A 14.14-per-step obstacle crossing the leg at (20, 0) at 135 degrees, from ahead, reaching
    # the crossing when an AUV at 5 per step from the origin does (iteration 4).
    v = 14.14 * np.array([np.cos(0.75 * np.pi), -np.sin(0.75 * np.pi)])
    track = [tuple(np.array([20.0, 0.0]) - (4 - k) * v) for k in range(2)]  # iterations 0 and 1
    auv = (5.0, 0.0)  # at iteration 1
    assert _dj(track, auv=auv)[0]  # two sightings, three iterations before the contact
    assert not _dj(track, auv=auv, reading="literal")[0]  # still 28 from the crossing
    # The literal box waits for a sighting within sqrt(75) of the crossing: this obstacle's last one
    # before the contact is 14.14 from it, so the literal reading never warns this AUV in time.
    for k in (2, 3, 4):
        seen = [tuple(np.array([20.0, 0.0]) - (4 - j) * v) for j in range(k)]
        assert not _dj(seen, auv=(5.0 * (k - 1), 0.0), reading="literal")[0]
        assert _dj(seen, auv=(5.0 * (k - 1), 0.0))[0]
    # An AUV that waits far enough back is clear: the obstacle passes JD before it could get there.
    assert not _dj(track, auv=(-40.0, 0.0))[0]
    # The arrival reading keeps the box's other tests: a receding track stays safe.
    assert not _dj(track[::-1], auv=auv)[0]


def test_dj_arrival_reading_flags_a_crossing_that_moves_away_from_the_red_node():
    # From ahead, already nearer than the red node and moving back across the leg: the literal
    # box clears it (it does not close on ST); the arrival reading does not.
    track = [(25.0, 15.0), (22.0, 10.0)]  # 5.8 per step toward (16, 0)
    assert _dj(track, auv=(5.0, 0.0), red=(30.0, 0.0))[0]
    assert not _dj(track, auv=(5.0, 0.0), red=(30.0, 0.0), reading="literal")[0]


def test_dj_ignores_short_receding_and_parallel_tracks():
    assert not _dj([(25.0, 10.0)])[0]  # fewer than 2 points
    assert not _dj([(23.5, 8.0), (25.0, 12.0), (27.5, 18.0)])[0]  # moving away
    assert not _dj([(10.0, 30.0), (20.0, 30.0), (30.0, 30.0)])[0]  # parallel to the leg


def test_closest_approach_rule_flags_a_head_on_obstacle_the_paper_rule_misses():
    head_on = [(60.0, 1.0), (55.0, 1.0), (50.0, 1.0)]  # coming down the leg toward the AUV
    assert not _dj(head_on, red=(80.0, 0.0))[0]
    assert not _dj(head_on, red=(80.0, 0.0), reading="literal")[0]
    flag, speed = danger_closest_approach(
        _track(head_on), np.array([[0.0]]), np.array([[0.0]]), np.array([[80.0]]), np.array([[0.0]]), 5.0
    )
    assert bool(flag[0, 0, 0]) and float(speed[0, 0, 0]) == pytest.approx(5.0)
    away = [(50.0, 30.0), (55.0, 35.0), (60.0, 40.0)]  # off to the side and leaving
    flag, _ = danger_closest_approach(
        _track(away), np.array([[0.0]]), np.array([[0.0]]), np.array([[80.0]]), np.array([[0.0]]), 5.0
    )
    assert not bool(flag[0, 0, 0])


# ---------------------------------------------------------------- VVS


def test_vvs_feasible_cross_current_keeps_the_line():
    r = synthesize(np.array(1.0), np.array(0.0), 5.0, np.array(0.0), np.array(2.0))
    assert bool(r.feasible)
    assert float(np.hypot(r.vx, r.vy)) == pytest.approx(5.0)
    assert float(r.vy + 2.0) == pytest.approx(0.0)  # no cross-track ground motion
    assert float(r.ground_speed) == pytest.approx(np.sqrt(21.0))


def test_vvs_infeasible_cross_current_is_flagged_with_the_best_heading():
    r = synthesize(np.array(1.0), np.array(0.0), 2.0, np.array(0.0), np.array(3.0))
    assert not bool(r.feasible)
    ground = np.array([float(r.vx), float(r.vy) + 3.0])
    # The ground direction closest to +x reachable with |V_a| = 2 against a cross-current of 3.
    best = np.arccos(np.sqrt(1 - (2.0 / 3.0) ** 2))
    assert np.arctan2(ground[1], ground[0]) == pytest.approx(np.pi / 2 - np.arcsin(2 / 3) if best else 0.0, abs=1e-9)
    assert float(np.hypot(r.vx, r.vy)) == pytest.approx(2.0)


def test_vvs_head_current_and_the_paper_static_case():
    head = synthesize(np.array(1.0), np.array(0.0), 3.0, np.array(-4.0), np.array(0.0))
    assert not bool(head.feasible) and float(head.ground_speed) < 0
    cu, cv = 2 * np.cos(np.pi / 6), 2 * np.sin(np.pi / 6)
    against = synthesize(np.array(-cu), np.array(-cv), 2.17, np.array(cu), np.array(cv))
    assert bool(against.feasible) and float(against.ground_speed) == pytest.approx(0.17)
    for angle in np.linspace(-np.pi, np.pi, 13):
        assert bool(synthesize(np.cos(angle), np.sin(angle), 5.0, np.array(cu), np.array(cv)).feasible)


def test_exact_velocity_lands_on_the_waypoint():
    r = exact_velocity(np.array(3.0), np.array(-1.0), np.array(1.0), np.array(0.5), 5.0)
    assert bool(r.feasible)
    assert float(r.vx + 1.0) == pytest.approx(3.0) and float(r.vy + 0.5) == pytest.approx(-1.0)


def test_along_heading_keeps_the_part_the_heading_can_swim():
    vx, vy = along_heading(np.array([3.0, 3.0, 3.0, 0.0]), np.array([0.0, 0.0, 0.0, 0.0]),
                           np.array([0.0, np.pi / 3, np.pi, 1.0]))  # fmt: skip
    # Aligned: unchanged; 60 degrees off: half the speed, same direction; facing away or no command: 0.
    assert vx.tolist() == pytest.approx([3.0, 1.5, 0.0, 0.0]) and vy.tolist() == pytest.approx([0.0] * 4)


def _hold(cut: bool, current: float, steps: int = 12) -> float:
    """Distance from its point of an AUV that holds it with the exact form, arriving facing away from the current."""
    from auv_capture_env.core.kinematics import propose_motion, velocity_command_to_controls

    auv = load_scenario("random_easy").auv
    cu, cv = np.full((1, 1), current * np.cos(np.pi / 6)), np.full((1, 1), current * np.sin(np.pi / 6))
    x, y = np.zeros((1, 1)), np.zeros((1, 1))
    heading, speed, alive = np.full((1, 1), np.pi / 6), np.zeros((1, 1)), np.ones((1, 1), bool)
    for _ in range(steps):
        land = exact_velocity(-x, -y, cu, cv, auv.max_speed)
        vx, vy = along_heading(land.vx, land.vy, heading) if cut else (land.vx, land.vy)
        f_speed, f_turn = velocity_command_to_controls(heading, vx, vy, auv, 1.0)
        heading, speed, dx, dy, _ = propose_motion(heading, speed, alive, f_speed, f_turn, cu, cv, auv, 1.0)
        x, y = x + dx, y + dy
    return float(np.hypot(x, y)[0, 0])


def test_hold_along_heading_keeps_station_under_a_weak_current():
    # Issue 32: the exact hold asks for -V_c, which the AUV swims along its heading, downstream;
    # the distance then doubles every step and leaves the occupy distance (3) within 12 steps.
    occupy = load_scenario("random_easy").capture.occupy_distance
    assert _hold(False, 0.0) == 0.0
    assert _hold(False, 0.01) > occupy
    # Cut to the heading, it stops and drifts with the current: 0.01 per step.
    assert _hold(True, 0.01) == pytest.approx(0.12, abs=1e-6)
    assert _hold(True, 0.0) == 0.0
    assert BNWNParams().hold_along_heading == 1.5 and make_policy("bnwn-paper").params.hold_along_heading == 0.0
    with pytest.raises(ConfigError, match="hold_along_heading"):
        BNWNParams(hold_along_heading=-1.0)


# ---------------------------------------------------------------- the policy


def test_bnwn_is_registered_and_rejects_bad_arguments():
    assert isinstance(make_policy("bnwn"), BNWNPolicy)
    assert make_policy("bnwn-novvs").params.use_vvs is False
    paper = make_policy("bnwn-paper")
    assert paper.name == "bnwn-paper"
    assert {k: getattr(paper.params, k) for k in PAPER_AVOIDANCE} == dict(PAPER_AVOIDANCE)
    assert make_policy("bnwn-paper", predict_moving=True).params.predict_moving is True
    for bad in (
        {"vvs_mode": "magic"},
        {"psi1": 1.5},
        {"d_min": 0.0},
        {"lookahead": 0},
        {"fast_lateral_rule": "x"},
        {"dj_rule": "x"},
        {"turn_weight": -1.0},
    ):
        with pytest.raises(ValueError):
            BNWNPolicy(**bad)
    with pytest.raises(TypeError, match="use_dk"):
        BNWNPolicy(use_dk=False)


def test_bnwn_takes_a_params_object_with_overrides():
    params = BNWNParams(use_dj=False, lookahead=4)
    policy = BNWNPolicy(params, turn_weight=1.0)
    assert policy.params == BNWNParams(use_dj=False, lookahead=4, turn_weight=1.0)
    assert params.turn_weight == BNWNParams().turn_weight  # the given object is not changed
    with pytest.raises(ValueError, match="teammate_lookahead"):
        BNWNPolicy(params, teammate_lookahead=5)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_paper_comparison_chain_is_table3_auv1_chain(seed):
    # The scenario's obstacles were placed so that this chain is Table 3's AUV-1 chain.
    env = auv_capture_v1.parallel_env(scenario="paper_comparison")
    env.reset(seed=seed)
    policy = make_policy("bnwn")
    policy.reset(env.config, np.random.default_rng(0))
    policy.act(env.team_view())
    nodes = policy.chains[0][0].nodes
    table3 = np.array([[12.69, 35.82], [32.69, 55.82], [67.69, 101.82], [140.0, 150.0]])
    assert nodes.shape == table3.shape
    assert np.hypot(*(nodes - table3).T).max() < 1.5


@pytest.mark.slow
def test_paper_comparison_path_is_near_straight_with_few_turns():
    env = auv_capture_v1.parallel_env(config=load_scenario("paper_comparison"))
    policy = make_policy("bnwn")
    m = run_episode(env, policy, seed=0)
    assert m["success"]
    start = np.array(env.config.auv.starts[0][:2])
    straight = float(np.hypot(*(np.array([140.0, 150.0]) - start)))
    assert m["path_length"] / straight < 1.03  # Table 4: 1.011
    assert m["turns_per_auv"][0] <= 4  # Table 4: 3


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["paper_no_current", "paper_static_current", "paper_dynamic_current"])
def test_paper_chains_end_at_the_capture_points(scenario):
    env = auv_capture_v1.parallel_env(config=load_scenario(scenario))
    env.reset(seed=0)
    policy = make_policy("bnwn")
    policy.reset(env.config, np.random.default_rng(0))
    policy.act(env.team_view())
    view = env.team_view()
    for i, chain in enumerate(policy.chains[0]):
        np.testing.assert_allclose(chain.nodes[-1], [view.point_x[0, i], view.point_y[0, i]])
        assert 2 <= len(chain.nodes) <= 4  # Table 3: 3 or 4 nodes
        straight = float(np.hypot(*(chain.nodes[-1] - chain.start)))
        assert chain.length / straight < 1.1


@pytest.mark.slow
def test_free_motion_density_is_linear_and_changes_when_an_obstacle_comes():
    cfg = {
        "auv": {"count": 1, "starts": [[20, 150, 0.0]]},
        "capture": {"num_points": 1, "angle_offset": np.pi},
        "static_obstacles": {"circles": []},
        "moving_obstacles": {"obstacles": []},
        "current": {"kind": "none"},
    }
    env = auv_capture_v1.parallel_env(**cfg)
    policy = make_policy("bnwn")
    run_episode(env, policy, seed=0)
    s = policy.grid_series()
    free = np.isfinite(s["lambda_hw"][:, 0]) & (s["tau"][:, 0] == 5.0)
    hw = s["lambda_hw"][free, 0]
    steps = np.diff(hw)[:15]
    np.testing.assert_allclose(steps, -0.5, atol=0.05)  # one lattice column per step
    dist = s["distance"][free, 0]
    slope, intercept = np.polyfit(dist, hw, 1)
    assert slope == pytest.approx(1 / (2 * 5.0)) and intercept == pytest.approx(2.0)

    # An obstacle crossing the leg from ahead at 135 degrees (inside the sonar cone) that reaches
    # (100, 150) when the AUV does (iteration 16): DJ fires.
    start = [100 + 16 * 6.0 * np.sqrt(0.5), 150 + 16 * 6.0 * np.sqrt(0.5)]
    cfg["moving_obstacles"] = {
        "obstacles": [{"motion": "linear", "position": start, "heading": -0.75 * np.pi, "speed": 6.0, "radius": 3}]
    }
    env = auv_capture_v1.parallel_env(**cfg)
    policy = make_policy("bnwn")
    m = run_episode(env, policy, seed=0)
    s = policy.grid_series()
    assert (np.nan_to_num(s["v_b"]) > 0).any()
    assert (np.abs(np.nan_to_num(s["tau"], nan=5.0) - 5.0) > 0.1).any()
    assert m["collisions"] == 0


@pytest.mark.slow
def test_vvs_keeps_the_auv_nearer_its_plan_under_a_static_current():
    # On the layout without crossings: dodging Table 2's crossers moves the AUVs off their plans
    # for reasons VVS has nothing to do with (and bnwn-novvs often loses an AUV to them early).
    cfg = load_scenario("paper_static_current_beside")
    deviations = {}
    for name in ("bnwn", "bnwn-novvs"):
        env = auv_capture_v1.parallel_env(config=cfg)
        m = run_episode(env, make_policy(name), seed=1)
        deviations[name] = np.nanmean([v for v in m["cross_track_mean_per_auv"] if v is not None])
    assert deviations["bnwn-novvs"] > 1.5 * deviations["bnwn"]


def test_overlays_and_series_are_plain_data_the_renderer_accepts():
    from auv_capture_env.render.frame import validate_overlays

    env = auv_capture_v1.parallel_env(config=load_scenario("paper_no_current"))
    policy = make_policy("bnwn")
    env.reset(seed=3)
    policy.reset(env.config, np.random.default_rng(0))
    for _ in range(3):
        actions = policy.act(env.team_view())[0]
        env.step({a: actions[i] for i, a in enumerate(env.possible_agents) if a in env.agents})
    assert validate_overlays(policy.overlays())
    assert validate_overlays(policy.figure_overlays())
    series = policy.grid_series()
    assert series["tau"].shape == (3, 4)
    d = policy.last.world(0)
    assert d["neurons"].shape == (4, 9, 2) and d["chosen"].shape == (4,)


@pytest.mark.slow
@pytest.mark.parametrize(
    "scenario", ["paper_no_current_beside", "paper_static_current_beside", "paper_dynamic_current_beside"]
)
def test_missions_on_the_beside_layouts(scenario):
    # The earlier paper layouts (patrols beside the legs): every capture point occupied with no
    # collision, for every seed of a fixed set of 20, on each of the three.
    env = auv_capture_v1.parallel_env(config=load_scenario(scenario))
    policy = make_policy("bnwn")
    results = [run_episode(env, policy, seed) for seed in range(20)]
    failed = [(seed, m["collisions_by_kind"], m["steps"]) for seed, m in enumerate(results) if not m["success"]]
    assert not failed
    assert all(m["collisions"] == 0 for m in results)


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["paper_no_current", "paper_static_current", "paper_dynamic_current"])
def test_missions_on_the_crossing_paper_scenarios(scenario):
    # The re-laid paper scenarios (Table 2's crossers): measured 18/20, 19/20 and 20/20 on seeds
    # 0-19 when they were laid (issue 13's goal is 95 of 100; see docs/results.md for the 100-seed
    # figures). The bar guards against regressions, it is not the goal.
    env = auv_capture_v1.parallel_env(config=load_scenario(scenario))
    policy = make_policy("bnwn")
    results = [run_episode(env, policy, seed) for seed in range(20)]
    assert sum(m["success"] for m in results) >= MISSION_BAR[scenario]


# ------------------------------------------------------ Table 2: live run


def _history_rows(policy, auv):
    """(t, v_b, tau, kappa, lambda_hw, lambda_lw, a_w, b_w, c_w, position, waypoint) of the steps DJ fired."""
    rows = []
    for d in policy.history:
        if d.v_b[0, auv] > 0 and d.active[0, auv]:
            red = np.array([d.red_x[0, auv], d.red_y[0, auv]])
            pos = 2.0 * d.ellipse_center[0, auv] - red  # the foci are the AUV and the red node
            c_w = 0.5 * float(np.hypot(*(red - pos)))
            rows.append(
                (
                    int(d.t[0]),
                    float(d.v_b[0, auv]),
                    float(d.tau[0, auv]),
                    float(d.kappa[0, auv]),
                    float(d.lambda_hw[0, auv]),
                    float(d.lambda_lw[0, auv]),
                    float(d.ellipse_axes[0, auv, 0]),
                    float(d.ellipse_axes[0, auv, 1]),
                    c_w,
                    pos,
                    d.waypoint[0, auv],
                    float(d.ellipse_angle[0, auv]),
                )
            )
    return rows


@pytest.mark.slow
def test_live_table2_rows_from_a_run_of_the_planner():
    """Table 2 read off BNWN's recorded decisions on the re-laid paper_no_current (psi2 = 0.2, Table 2's).

    DJ fires for AUV 1 (the 14.14-per-step crosser) around iterations 18-21
    and for AUV 4 (7.07 per step) around 13-16; while it does, the steps and
    densities are Definition 9's and eq. 22-24's for the measured v_b: the
    fast rows shorten the axial step below E1 and widen the lateral one, the
    slow rows the opposite, and the AUV's step is the one to the neuron it
    chose (it never advances more than tau along the grid's axis).
    """
    env = auv_capture_v1.parallel_env(config=load_scenario("paper_no_current"))
    policy = make_policy("bnwn", psi2=0.2)
    run_episode(env, policy, seed=0)
    grid = policy.grid
    e1, e2, beta = grid.e1, grid.e2, grid.beta
    fast, slow = _history_rows(policy, 0), _history_rows(policy, 3)
    assert fast and slow
    assert all(15 <= r[0] <= 25 for r in fast) and any(18 <= r[0] <= 21 for r in fast)
    assert all(10 <= r[0] <= 18 for r in slow) and any(13 <= r[0] <= 16 for r in slow)
    for rows, sign in ((fast, -1.0), (slow, +1.0)):
        for _t, v_b, tau, kappa, hw, lw, a_w, b_w, c_w, pos, waypoint, theta in rows:
            assert (v_b > grid.v_e) == (sign < 0)
            # Definition 9 for the measured v_b, with its sign convention
            assert tau == pytest.approx(e1 + sign * grid.psi1 * v_b)
            assert kappa == pytest.approx(e2 - sign * grid.psi2 * v_b)
            assert (tau < e1 and kappa > e2) if sign < 0 else (tau > e1 and kappa < e2)
            # eq. 23-24 and Definition 8: a_w = c_w + beta tau, lambda_hw = a_w / tau, lambda_lw = b_w / kappa
            assert a_w == pytest.approx(c_w + beta * tau, abs=1e-6)
            assert hw == pytest.approx(a_w / tau) and lw == pytest.approx(b_w / kappa)
            # the waypoint is a neuron of this grid: the AUV goes no further than tau along the axis
            step = waypoint - pos
            assert step @ np.array([np.cos(theta), np.sin(theta)]) <= tau + 1e-6
    # The paper's rows: tau = 2.17, kappa = 7.83 for v_b = 14.14; tau = 6.41, kappa = 3.59 for 7.07.
    assert fast[0][2] == pytest.approx(2.17, abs=0.01) and fast[0][3] == pytest.approx(7.83, abs=0.01)
    assert slow[0][2] == pytest.approx(6.41, abs=0.01) and slow[0][3] == pytest.approx(3.59, abs=0.01)
    # Fig. 13 from the same run: lambda_hw is linear in the distance in free motion
    # (beta + D / (2 E1)) and leaves that line while DJ fires.
    s = policy.grid_series()
    for auv, rows in ((0, fast), (3, slow)):
        times = [r[0] for r in rows]
        k = np.isin(s["t"], times)
        free_line = beta + s["distance"][k, auv] / (2.0 * e1)
        off = s["lambda_hw"][k, auv] - free_line
        assert (off > 0.5).all() if auv == 0 else (off < -0.5).all()
        free = np.isfinite(s["lambda_hw"][:, auv]) & (s["tau"][:, auv] == e1)
        np.testing.assert_allclose(s["lambda_hw"][free, auv], beta + s["distance"][free, auv] / (2.0 * e1), atol=1e-9)


# ------------------------------------------------------ our geometry fixes (hand-built)


def _one_auv_view(x, y, heading, moving_xy=None, moving_r=5.0, t=0, config=None):
    """A one-world, one-AUV TeamView with one moving obstacle (seen at ``moving_xy`` or unseen)."""
    from auv_capture_env.core.views import TeamView

    cfg = config if config is not None else load_scenario("random_crossing")
    nan = np.nan
    mx, my = (nan, nan) if moving_xy is None else moving_xy
    return TeamView(
        config=cfg,
        t=np.array([t]),
        x=np.array([[x]]),
        y=np.array([[y]]),
        heading=np.array([[heading]]),
        speed=np.array([[5.0]]),
        alive=np.array([[True]]),
        current_u=np.zeros((1, 1)),
        current_v=np.zeros((1, 1)),
        has_point=np.array([[True]]),
        point_x=np.array([[x + 100.0]]),
        point_y=np.array([[y]]),
        target_x=np.array([x + 100.0]),
        target_y=np.array([y + 10.0]),
        static_x=np.zeros((1, 0)),
        static_y=np.zeros((1, 0)),
        static_r=np.zeros((1, 0)),
        sonar=np.full((1, 1, cfg.sensors.num_beams), cfg.sensors.sonar_range),
        moving_x=np.array([[[mx]]]),
        moving_y=np.array([[[my]]]),
        moving_r=np.array([[[nan if moving_xy is None else moving_r]]]),
    )


def test_swept_distance_catches_a_fast_source_crossing_mid_step():
    # The AUV at the origin steps 5 along +x; a source at 14 per step crosses that step's
    # middle, from (2.5, -7) to (2.5, 7). Sampled at the step ends it is 7.4 away; swept, 0.
    from auv_capture_env.policies.bnwn.motion import swept_distances

    args = dict(
        ax=np.array([[0.0]]),
        ay=np.array([[100.0]]),
        dt=1.0,
        step_x=np.array([[[5.0]]]),
        step_y=np.array([[[0.0]]]),
        qx=np.array([[[2.5]]]),
        qy=np.array([[[100.0 - 7.0]]]),
        qvx=np.array([[[0.0]]]),
        qvy=np.array([[[14.0]]]),
        q_turn=np.zeros((1, 1, 1)),
        q_horizon=np.array([[[3]]]),
    )
    dist, first = swept_distances(**args, horizon=3)
    assert first[0, 0, 0, 0] == pytest.approx(0.0, abs=1e-9)
    assert dist[0, 0, 0, 0] == pytest.approx(0.0, abs=1e-9)
    # A source that stays 7 off the AUV's line: the closest approach is 7, whenever it comes.
    args["qvy"] = np.array([[[0.0]]])
    args["qvx"] = np.array([[[-3.0]]])
    args["qx"] = np.array([[[20.0]]])
    dist, _ = swept_distances(**args, horizon=3)
    assert dist[0, 0, 0, 0] == pytest.approx(7.0)


@given(st.floats(-np.pi, np.pi), st.floats(0.0, 300.0), st.floats(0.0, 300.0))
def test_turn_circle_fits_means_a_whole_circle_inside_the_walls(heading, x, y):
    from auv_capture_env.policies.bnwn.motion import turn_circle_fits

    fits = bool(turn_circle_fits(np.array(x), np.array(y), np.array(heading), 10.0, 1.5, 300.0, 300.0))
    angles = np.linspace(0.0, 2.0 * np.pi, 64)
    whole = False
    for side in (1.0, -1.0):
        cx, cy = x - side * 10.0 * np.sin(heading), y + side * 10.0 * np.cos(heading)
        px, py = cx + 10.0 * np.cos(angles), cy + 10.0 * np.sin(angles)
        whole |= bool(((px >= 1.5 - 1e-9) & (px <= 298.5 + 1e-9) & (py >= 1.5 - 1e-9) & (py <= 298.5 + 1e-9)).all())
    if fits:  # a circle said to fit lies inside the walls at every sampled point
        assert whole


def test_an_obstacle_out_of_view_keeps_its_sighted_radius():
    # Seen at t = 0 and 1 moving +x at 10 per step, radius 7; unseen at t = 2 with nothing
    # else in view: dead-reckoned to x = 30 with radius 7 (it used to get radius 0).
    policy = BNWNPolicy(record=False)
    cfg = load_scenario("random_crossing")
    for t, seen in ((0, (10.0, 120.0)), (1, (20.0, 120.0)), (2, None)):
        view = _one_auv_view(0.0, 100.0, 0.0, moving_xy=seen, moving_r=7.0, t=t, config=cfg)
        policy.act(view)
    from auv_capture_env.policies.bnwn.tracking import forecast

    assert policy.setup is not None and policy.memory is not None
    seen = forecast(policy.setup, policy.memory, view)
    body = cfg.auv.body_radius
    assert seen.x[0, 0, 0] == pytest.approx(30.0) and seen.y[0, 0, 0] == pytest.approx(120.0)
    assert seen.reach[0, 0, 0] == pytest.approx(7.0 + body)


def test_wall_guard_keeps_the_auv_off_a_dead_end_at_the_wall():
    # Heading straight at the right wall, 14 from it: without the guard the straight-on
    # neuron is offered although no turning circle clears the wall from there; with it,
    # every offered neuron leaves one inside.
    from auv_capture_env.policies.bnwn.motion import turn_circle_fits
    from auv_capture_env.policies.bnwn.neurons import reach

    cfg = load_scenario("random_crossing")
    ws = cfg.workspace
    wall = cfg.auv.body_radius + 0.5
    for guard in (True, False):
        policy = BNWNPolicy(record=True, wall_guard=guard)
        view = _one_auv_view(ws.width - 14.0, 150.0, 0.0, config=cfg)
        policy.act(view)
        d = policy.last
        assert d is not None
        nx, ny = d.neurons[0, 0, :, 0], d.neurons[0, 0, :, 1]
        reach_x, reach_y, reach_h = reach(policy.params, view, nx[None, None], ny[None, None])
        ok = turn_circle_fits(reach_x, reach_y, reach_h, cfg.auv.turn_radius, wall, ws.width, ws.height)[0, 0]
        offered = d.valid[0, 0]
        assert offered.any()
        assert ok[offered].all() if guard else not ok[offered].all()


def test_team_sightings_pool_what_any_live_auv_sees():
    import dataclasses

    from auv_capture_env.policies.bnwn.policy import team_sightings

    env = auv_capture_v1.parallel_env(scenario="paper_no_current")
    env.reset(seed=0)
    view = env.unwrapped.team_view()
    b, n, o = view.moving_x.shape
    mx = np.full((b, n, o), np.nan)
    my, mr = mx.copy(), mx.copy()
    mx[0, 1, 0], my[0, 1, 0], mr[0, 1, 0] = 40.0, 50.0, 5.0  # only AUV 1 sees obstacle 0
    alive = view.alive.copy()
    alive[0, 3] = False  # a wreck knows nothing
    pooled = team_sightings(dataclasses.replace(view, moving_x=mx, moving_y=my, moving_r=mr, alive=alive))
    np.testing.assert_array_equal(pooled.moving_x[0, :, 0], [40.0, 40.0, 40.0, np.nan])
    np.testing.assert_array_equal(pooled.moving_y[0, :, 0], [50.0, 50.0, 50.0, np.nan])
    np.testing.assert_array_equal(pooled.moving_r[0, :, 0], [5.0, 5.0, 5.0, np.nan])
    assert np.isnan(pooled.moving_x[0, :, 1:]).all()  # what nobody sees stays unknown
    # An obstacle seen only by the wreck is not passed on.
    mx[0, :, :] = np.nan
    mx[0, 3, 1] = 10.0
    pooled = team_sightings(dataclasses.replace(view, moving_x=mx, alive=alive))
    assert np.isnan(pooled.moving_x).all()


def _memory_arrays(memory):
    import dataclasses

    out = {}
    for f in dataclasses.fields(memory):
        value = getattr(memory, f.name)
        if isinstance(value, np.ndarray):
            out[f.name] = value.copy()
    for name in ("x", "y", "t"):
        out[f"tracks.{name}"] = getattr(memory.tracks, name).copy()
    out["chains"] = [[None if c is None else c.nodes.copy() for c in row] for row in memory.chains]
    return out


def test_a_step_leaves_the_memory_it_was_given_as_it_was():
    # The stages return a new memory and never write into the old one: a memory kept from
    # step k still holds step k's state after step k + 1 (chains, tracks and every array).
    env = auv_capture_v1.parallel_env(scenario="random_crossing")
    env.reset(seed=3)
    policy = BNWNPolicy(record=False, intercept=True)
    kept = None
    for _ in range(12):
        policy.act(env.unwrapped.team_view())
        if kept is not None:
            before, snapshot = kept
            after = _memory_arrays(before)
            for key, value in snapshot.items():
                if key == "chains":
                    for row_a, row_b in zip(value, after[key], strict=True):
                        for a, b in zip(row_a, row_b, strict=True):
                            assert (a is None) == (b is None)
                            if a is not None:
                                np.testing.assert_array_equal(a, b)
                else:
                    np.testing.assert_array_equal(value, after[key], err_msg=key)
        assert policy.memory is not None
        kept = (policy.memory, _memory_arrays(policy.memory))
        env.step({a: np.zeros(2) for a in env.agents})
    assert kept[0] is policy.memory and policy.memory.tracks.count().sum() > 0  # it did see something


def test_the_variant_table_is_what_the_registry_makes():
    from auv_capture_env.policies.bnwn.policy import VARIANTS

    for name, (fields, _) in VARIANTS.items():
        policy = make_policy(name, record=False)
        assert policy.name == name
        for key, value in fields.items():
            assert getattr(policy.params, key) == value, (name, key)
    # A caller's keyword argument goes on top of the variant's own fields.
    assert make_policy("bnwn-paper", predict_moving=True).params.predict_moving
