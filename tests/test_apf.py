"""The ``apf`` policy: forces on hand-built maps, escape from a local minimum, end-to-end runs, batching."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from helpers import SMALL, make_env

from auv_capture_env import auv_capture_v1, make_policy, policy_names, run_episode
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.apf import APFPolicy, apf_forces
from auv_capture_env.render.overlays import validate_overlays

# One AUV at (50, 150) facing +x, its capture point (140, 150), and one obstacle
# centred on the line between them: the symmetric on-axis local minimum.
SYMMETRIC = {
    "auv": {"count": 1, "starts": [[50.0, 150.0, 0.0]]},
    "target": {"position": [150.0, 150.0], "motion": "static"},
    "capture": {"num_points": 1, "angle_offset": math.pi},
    "static_obstacles": {"circles": [[95.0, 150.0, 10.0]]},
    "moving_obstacles": {"count": 0},
    "current": {"kind": "none"},
    "max_steps": 60,
}


def _forces_one(q, goal, circles, **kw):
    """Forces on one AUV (B = N = 1) from circles ``(x, y, reach)``."""
    c = np.asarray(circles, dtype=float).reshape(1, 1, -1, 3)
    f = apf_forces(
        np.array([[q[0]]]),
        np.array([[q[1]]]),
        np.array([[goal[0]]]),
        np.array([[goal[1]]]),
        c[..., 0],
        c[..., 1],
        c[..., 2],
        kw.pop("rho0", 10.0),
        **kw,
    )
    return np.array([f.fx[0, 0], f.fy[0, 0]])


def test_apf_is_registered():
    assert "apf" in policy_names()
    assert isinstance(make_policy("apf"), APFPolicy)
    reactive = make_policy("apf-reactive")
    assert isinstance(reactive, APFPolicy) and not reactive.anticipate and reactive.name == "apf-reactive"
    assert make_policy("apf").anticipate


def test_repulsion_pushes_away_from_an_obstacle_next_to_the_auv():
    # Obstacle just west of the AUV (surface distance 1.5), goal far north.
    q, goal, obstacle = (50.0, 50.0), (50.0, 150.0), (45.0, 50.0, 3.5)
    pure = _forces_one(q, goal, [obstacle], k_att=1e-12)
    # Away from the obstacle (F_rep1); F_rep2 only adds a smaller pull along AUV -> goal.
    assert pure[0] > 10 * abs(pure[1]) and pure[1] > 0
    total = _forces_one(q, goal, [obstacle])
    assert total[0] > 0  # pushed east, away from the obstacle
    assert total[1] > 0  # still pulled toward the goal
    # Beyond the influence distance the obstacle does nothing.
    far = _forces_one(q, goal, [(30.0, 50.0, 3.5)])
    np.testing.assert_allclose(far, [0.0, 100.0])


def test_goal_distance_scaling_keeps_a_goal_next_to_an_obstacle_reachable():
    # The obstacle's surface lies 2.5 beyond the goal, inside the influence distance.
    goal, obstacle = (140.0, 150.0), (146.0, 150.0, 3.5)
    np.testing.assert_array_equal(_forces_one(goal, goal, [obstacle]), [0.0, 0.0])
    for x in np.linspace(125.0, 139.9, 30):
        f = _forces_one((x, 150.0), goal, [obstacle])
        assert f[0] > 0, f"force at x={x} points away from the goal: {f}"
        assert abs(f[1]) < 1e-12
    # Off the axis too, the force has a component toward the goal.
    for q in ((138.0, 152.0), (139.0, 148.5), (141.0, 153.0)):
        f = _forces_one(q, goal, [obstacle])
        assert float(np.dot(f, np.subtract(goal, q))) > 0


def _waypoint_run(policy: APFPolicy, steps: int) -> np.ndarray:
    """The paper's waypoint iteration ``q <- q + s F / |F|`` (no turning limit), through ``act``."""
    env = make_env(SYMMETRIC, {"action_mode": "velocity"})
    env.reset(seed=0)
    policy.reset(env.config, np.random.default_rng(0))
    view = env.team_view()
    vmax = env.config.auv.max_speed
    path = [(view.x[0, 0], view.y[0, 0])]
    for _ in range(steps):
        a = policy.act(view).astype(float) * vmax
        x, y = view.x + a[..., 0], view.y + a[..., 1]
        view = dataclasses.replace(view, x=x, y=y, heading=np.arctan2(a[..., 1], a[..., 0]))
        path.append((x[0, 0], y[0, 0]))
    return np.array(path)


def test_plain_apf_stalls_in_the_symmetric_local_minimum():
    path = _waypoint_run(APFPolicy(escape=False), 80)
    np.testing.assert_array_equal(path[:, 1], 150.0)  # never leaves the axis
    tail = path[-20:, 0]
    # Stuck in front of the obstacle, hopping about the on-axis equilibrium (s = 5 overshoots it).
    assert np.all(tail <= 95.0 - 10.0 + 1e-9)
    assert np.ptp(tail) <= 5.0 + 1e-9
    assert np.hypot(*(path[-1] - (140.0, 150.0))) > 40


def test_apf_escapes_the_symmetric_local_minimum_and_reaches_the_goal():
    path = _waypoint_run(APFPolicy(), 60)
    dist_goal = np.hypot(path[:, 0] - 140.0, path[:, 1] - 150.0)
    assert dist_goal.min() < 3.0, f"closest approach {dist_goal.min():.2f}"
    dist_obstacle = np.hypot(path[:, 0] - 95.0, path[:, 1] - 150.0)
    assert dist_obstacle.min() > 10.5
    # And in the env, with the turning radius, in every action mode.
    for mode in ("speed_turn", "velocity", "discrete"):
        env = make_env(SYMMETRIC, {"action_mode": mode})
        m = run_episode(env, make_policy("apf"), seed=0)
        assert m["success"] and m["collisions"] == 0, (mode, m)
        assert m["steps"] <= 40


def test_apf_uses_only_its_own_generator():
    env = make_env(SYMMETRIC)
    state = np.random.get_state()  # noqa: NPY002 - checks that the global generator is left alone
    runs = [run_episode(env, make_policy("apf"), seed=s, keep_states=True) for s in (3, 3, 4)]
    after = np.random.get_state()  # noqa: NPY002
    assert state[0] == after[0] and np.array_equal(state[1], after[1]) and state[2:] == after[2:]
    a, b = ([(s.auvs.x.copy(), s.auvs.y.copy()) for s in r["states"]] for r in runs[:2])
    assert len(a) == len(b)
    for (xa, ya), (xb, yb) in zip(a, b, strict=True):
        np.testing.assert_array_equal(xa, xb)
        np.testing.assert_array_equal(ya, yb)
    # The tie-break side is drawn from the policy's generator: opposite draws go round opposite sides.
    sides = set()
    for seed in range(8):
        p = APFPolicy()
        p.reset(env.config, np.random.default_rng(seed))
        sides.add(float(p._tie_side[0]))
    assert sides == {-1.0, 1.0}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_apf_captures_on_paper_comparison_without_collision(seed):
    env = auv_capture_v1.parallel_env(scenario="paper_comparison")
    m = run_episode(env, make_policy("apf"), seed=seed)
    assert m["success"] is True and m["collisions"] == 0, m
    # Table 4's straight line is about 204 long; the APF detour stays within 15 %.
    assert 200.0 < m["path_length"] < 235.0


def _stack(views: list[TeamView]) -> TeamView:
    fields = {
        f.name: np.concatenate([getattr(v, f.name) for v in views], axis=0)
        for f in dataclasses.fields(TeamView)
        if f.name != "config"
    }
    return TeamView(config=views[0].config, **fields)


def test_three_worlds_give_the_same_actions_as_one_world_each():
    envs = [make_env(SMALL, {"static_obstacles": {"count": 12}, "max_steps": 40}) for _ in range(3)]
    for seed, env in enumerate(envs):
        env.reset(seed=seed)
    cfg = envs[0].config
    singles = [APFPolicy() for _ in envs]
    for p in singles:
        p.reset(cfg, np.random.default_rng(7))
    batched = APFPolicy()
    batched.reset(cfg, np.random.default_rng(7))
    for _ in range(25):
        if not all(env.agents for env in envs):
            break
        views = [env.team_view() for env in envs]
        together = batched.act(_stack(views))
        assert together.shape == (3, cfg.auv.count, 2)
        for w, (env, view, p) in enumerate(zip(envs, views, singles, strict=True)):
            alone = p.act(view)
            np.testing.assert_array_equal(together[w], alone[0])
            index = {a: i for i, a in enumerate(env.possible_agents)}
            env.step({a: alone[0, index[a]] for a in env.agents})


def test_overlays_are_valid_render_overlays():
    env = make_env(SMALL)
    env.reset(seed=0)
    policy = make_policy("apf")
    assert policy.overlays() == []
    policy.reset(env.config, np.random.default_rng(0))
    policy.act(env.team_view())
    overlays = policy.overlays()
    assert len(overlays) == env.config.auv.count
    validate_overlays(overlays)
    first = overlays[0]
    assert first["label"] == "APF force" and all(o["label"] is None for o in overlays[1:])
    length = np.hypot(*(first["xy"][1] - first["xy"][0]))
    assert length == pytest.approx(10.0)
