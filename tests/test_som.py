"""The ``som`` policy: the SOM competition, the decay schedules, determinism and end-to-end runs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import OPEN_WATER, SMALL, make_env

from auv_capture_env import auv_capture_v1, make_policy, policy_names, run_episode
from auv_capture_env.policies.som import SOMPolicy, som_capture_points, som_competition


def _one(values) -> np.ndarray:
    return np.asarray(values, dtype=float)[None]


def test_som_is_registered():
    assert "som" in policy_names()
    assert isinstance(make_policy("som"), SOMPolicy)


def test_hand_built_competition_gives_the_nearest_free_auv():
    # Points at the four compass positions around (0, 0); AUV 0 is nearest to both the east and the
    # north point, the east one being closer: it wins east, and north goes to the next nearest free AUV.
    px, py = _one([10.0, 0.0, -10.0, 0.0]), _one([0.0, 10.0, 0.0, -10.0])
    x, y = _one([14.0, 6.0, -30.0, 0.0]), _one([3.0, 30.0, 0.0, -50.0])
    heading = np.zeros((1, 4))
    alive = np.ones((1, 4), dtype=bool)
    out = som_competition(x, y, heading, alive, px, py, heading_weight=0.0)
    np.testing.assert_array_equal(out, [[0, 1, 2, 3]])
    # A scrapped AUV competes for nothing: three live AUVs keep their points and east is left over.
    alive[0, 0] = False
    out = som_competition(x, y, heading, alive, px, py, heading_weight=0.0)
    np.testing.assert_array_equal(out, [[-1, 1, 2, 3]])
    # Without AUV 1, north is left over (AUV 0 already holds east); without AUV 0 and with AUV 1
    # moved next to east, AUV 1 takes east and north is left over.
    alive[0, 0] = True
    alive[0, 1] = False
    out = som_competition(x, y, heading, alive, px, py, heading_weight=0.0)
    np.testing.assert_array_equal(out, [[0, -1, 2, 3]])
    alive[0, 0], alive[0, 1] = False, True
    x[0, 1], y[0, 1] = 12.0, 1.0
    out = som_competition(x, y, heading, alive, px, py, heading_weight=0.0)
    np.testing.assert_array_equal(out, [[-1, 0, 2, 3]])


def test_heading_penalty_breaks_a_distance_tie():
    # Two AUVs at the same distance from one point: the one already facing it wins.
    px, py = _one([0.0]), _one([0.0])
    x, y = _one([-10.0, 10.0]), _one([0.0, 0.0])
    alive = np.ones((1, 2), dtype=bool)
    facing_second = _one([math.pi / 2, math.pi])  # AUV 1 faces the point, AUV 0 looks away by 90 degrees
    np.testing.assert_array_equal(som_competition(x, y, facing_second, alive, px, py), [[-1, 0]])
    facing_first = _one([0.0, 0.0])
    np.testing.assert_array_equal(som_competition(x, y, facing_first, alive, px, py), [[0, -1]])


def test_random_competitions_give_every_point_a_distinct_auv():
    rng = np.random.default_rng(12345)
    for _ in range(200):
        b = int(rng.integers(1, 4))
        k = int(rng.integers(1, 7))
        n = int(rng.integers(k, 10))
        x, y = rng.uniform(0, 300, (b, n)), rng.uniform(0, 300, (b, n))
        heading = rng.uniform(-math.pi, math.pi, (b, n))
        px, py = rng.uniform(0, 300, (b, k)), rng.uniform(0, 300, (b, k))
        alive = rng.random((b, n)) < 0.8
        out = som_competition(x, y, heading, alive, px, py, heading_weight=float(rng.uniform(0, 5)))
        for w in range(b):
            won = out[w][out[w] >= 0]
            assert len(set(won.tolist())) == len(won), out[w]  # at most one point per AUV, no point twice
            assert np.all(out[w][~alive[w]] == -1)
            assert len(won) == min(k, int(alive[w].sum()))  # every point is taken while enough AUVs live


def test_rebuilt_capture_points_match_the_env():
    env = make_env(SMALL, {"capture": {"num_points": 3, "angle_offset": 0.4, "radius": 12.0}})
    env.reset(seed=1)
    state = env.world_state
    px, py = som_capture_points(env.config, state.target.x, state.target.y)
    np.testing.assert_allclose(px, state.capture.x)
    np.testing.assert_allclose(py, state.capture.y)
    # And the env's own assignment is recovered from the view.
    view = env.team_view()
    np.testing.assert_array_equal(SOMPolicy.env_assignment(view, px, py), state.capture.assignment)


def test_learning_rate_and_neighbourhood_decay_to_their_floors():
    p = SOMPolicy(eta0=0.8, eta_decay=0.9, eta_min=0.2, sigma0=20.0, sigma_decay=0.5, sigma_min=1.0)
    t = np.arange(60)
    eta, sigma = p.eta(t), p.sigma(t)
    assert eta[0] == pytest.approx(0.8) and sigma[0] == pytest.approx(20.0)
    assert eta[1] == pytest.approx(0.72) and sigma[1] == pytest.approx(10.0)
    assert np.all(np.diff(eta) <= 0) and np.all(np.diff(sigma) <= 0)
    assert eta[-1] == pytest.approx(0.2) and sigma[-1] == pytest.approx(1.0)
    with pytest.raises(ValueError):
        SOMPolicy(eta0=1.5)
    with pytest.raises(ValueError):
        SOMPolicy(sigma0=0.1, sigma_min=1.0)


def test_equal_seeds_give_equal_episodes():
    env = make_env(SMALL)
    state = np.random.get_state()  # noqa: NPY002 - checks that the global generator is left alone
    runs = [run_episode(env, make_policy("som"), seed=s, keep_states=True) for s in (5, 5)]
    after = np.random.get_state()  # noqa: NPY002
    assert state[0] == after[0] and np.array_equal(state[1], after[1]) and state[2:] == after[2:]
    a, b = runs
    assert len(a["states"]) == len(b["states"])
    for sa, sb in zip(a["states"], b["states"], strict=True):
        np.testing.assert_array_equal(sa.auvs.x, sb.auvs.x)
        np.testing.assert_array_equal(sa.auvs.y, sb.auvs.y)
        np.testing.assert_array_equal(sa.auvs.speed, sb.auvs.speed)


def test_som_captures_in_open_water_and_its_step_is_not_speed_limited():
    env = auv_capture_v1.parallel_env(**OPEN_WATER)
    policy = SOMPolicy()
    m = run_episode(env, policy, seed=0, keep_states=True)
    assert m["success"] is True and m["collisions"] == 0, m
    assert policy.disagreements == 0  # nearest-first SOM and the env's Hungarian agree here
    # The SOM's unlimited step: cruising at full speed, then a jump down on arrival (the Fig. 19 effect).
    speed = np.array([s.auvs.speed[0] for s in m["states"]])
    vmax = env.config.auv.max_speed
    assert np.all(speed[1:10] == pytest.approx(vmax))
    assert np.max(-np.diff(speed[1:], axis=0)) > 1.0


def test_pure_som_drives_to_its_own_points_in_every_action_mode():
    for mode in ("speed_turn", "velocity", "discrete"):
        env = auv_capture_v1.parallel_env(**OPEN_WATER, action_mode=mode)
        m = run_episode(env, SOMPolicy(follow_env=False), seed=0)
        assert m["success"] is True, (mode, m)


def test_som_runs_to_the_end_on_paper_comparison():
    env = auv_capture_v1.parallel_env(scenario="paper_comparison")
    m = run_episode(env, make_policy("som"), seed=0)
    assert m["steps"] <= env.config.max_steps
    assert m["policy"] == "som"
