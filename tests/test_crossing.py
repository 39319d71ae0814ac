"""The crossing suite: patrols aimed across the AUVs' legs, their closed form and the solvability check."""

from __future__ import annotations

import numpy as np
import pytest

from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.crossing import crossing_velocity, patrol_positions, patrol_through
from auv_capture_env.core.obstacles import MovingObstacleStepper
from auv_capture_env.core.params import ConfigError, MovingObstacleParams, WorkspaceParams
from auv_capture_env.env.parallel_env import AUVCaptureEnv
from auv_capture_env.scenarios import load_scenario

CROSSING_SUITES = ("random_crossing", "random_crossing_static_current", "random_crossing_dynamic_current")


def test_patrol_through_passes_the_point_at_the_contact_step() -> None:
    px, py = np.array([120.0, 40.0]), np.array([80.0, 200.0])
    hx, hy = np.array([0.6, -1.0]), np.array([-0.8, 0.0])
    speed, t_c = np.array([14.14, 3.0]), np.array([20.0, 9.5])
    patrol = patrol_through(px, py, hx, hy, speed, t_c, 100.0, 5.0, 300.0, 300.0)
    x, y = patrol_positions(*patrol, speed, np.array([t_c[0], t_c[1]]))
    assert np.hypot(x[0, 0] - px[0], y[0, 0] - py[0]) < 1e-9
    assert np.hypot(x[1, 1] - px[1], y[1, 1] - py[1]) < 1e-9
    # heading +h there: a moment later it is further along h
    x2, y2 = patrol_positions(*patrol, speed, t_c + 0.1)
    assert (x2.diagonal() - px) * hx + (y2.diagonal() - py) * hy == pytest.approx(0.1 * speed)


def test_closed_form_patrol_matches_the_stepper() -> None:
    env = AUVCaptureEnv(scenario="random_crossing")
    env.reset(seed=4)
    mob = env.world_state.moving_obstacles.copy()
    stepper = MovingObstacleStepper(env.config.moving_obstacles, env.config.workspace)
    closed = patrol_positions(mob.anchor_x, mob.anchor_y, mob.end_x, mob.end_y, mob.phase, mob.direction, mob.speed,
                              np.arange(1.0, 61.0))  # fmt: skip
    rng = np.random.default_rng(0)
    for t in range(60):
        stepper(mob, rng, 1.0)
        np.testing.assert_allclose(mob.x, closed[0][..., t], atol=1e-6)
        np.testing.assert_allclose(mob.y, closed[1][..., t], atol=1e-6)


def test_crossing_velocity_comes_in_from_the_bearing() -> None:
    bearing, speed = np.array([0.0, 0.5, -0.7, 0.3]), np.array([14.0, 7.0, 15.0, 3.0])
    along, across, ok = crossing_velocity(bearing, speed, 5.0)
    assert ok.all()
    np.testing.assert_allclose(np.hypot(along, across), speed)
    rel_along, rel_across = 5.0 - along, -across  # the AUV's velocity minus the obstacle's
    np.testing.assert_allclose(np.arctan2(rel_across, rel_along), bearing, atol=1e-12)
    # a slow obstacle cannot come in from a wide bearing on a faster AUV
    assert not crossing_velocity(np.array([0.7]), np.array([3.0]), 5.0)[2][0]


@pytest.mark.parametrize("name", CROSSING_SUITES)
def test_every_obstacle_meets_its_auv_on_the_straight_leg(name: str) -> None:
    env = AUVCaptureEnv(scenario=name)
    cfg = env.config
    for seed in range(5):
        env.reset(seed=seed)
        st = env.world_state
        mob, auvs, cap = st.moving_obstacles, st.auvs, st.capture
        speeds = mob.speed[0]
        assert ((speeds >= 3.0) & (speeds <= 15.0)).all()
        times = np.arange(0.0, 40.0, 0.01)
        ox, oy = patrol_positions(mob.anchor_x, mob.anchor_y, mob.end_x, mob.end_y, mob.phase, mob.direction,
                                  mob.speed, times)  # fmt: skip
        view = env.team_view()
        for k in range(mob.x.shape[1]):
            i = k % cfg.auv.count
            gx, gy = cap.x[0, cap.assignment[0, i]], cap.y[0, cap.assignment[0, i]]
            u = np.array([gx - auvs.x[0, i], gy - auvs.y[0, i]])
            u /= np.hypot(*u)
            # ground speed along the leg of an AUV holding it with VVS at top speed
            c = np.array([view.current_u[0, i], view.current_v[0, i]])
            c_l, c_n = c @ u, c @ np.array([-u[1], u[0]])
            g = np.sqrt(cfg.auv.max_speed**2 - c_n**2) + c_l
            ax = auvs.x[0, i] + g * times * u[0]
            ay = auvs.y[0, i] + g * times * u[1]
            # aimed: a straight AUV at top speed meets it (to the sampling resolution)
            assert np.hypot(ox[0, k] - ax, oy[0, k] - ay).min() < 0.2


def test_crossing_layouts_are_seeded_and_vary() -> None:
    env = AUVCaptureEnv(scenario="random_crossing")
    env.reset(seed=7)
    a = env.world_state.moving_obstacles.copy()
    env.reset(seed=7)
    b = env.world_state.moving_obstacles
    np.testing.assert_array_equal(a.x, b.x)
    env.reset(seed=8)
    assert not np.allclose(a.x, env.world_state.moving_obstacles.x)


def test_head_on_only_is_not_solvable_by_waiting() -> None:
    """The solvability check works: an obstacle coming straight down the leg cannot be waited out."""
    data = {"moving_obstacles": {"crossing": {"enabled": True, "bearing_range": [0.0, 0.0]}}}
    cfg = load_scenario("random_crossing", **data)
    env = AUVCaptureEnv(config=cfg)
    with pytest.raises(RuntimeError, match="crossing obstacles"):
        env.reset(seed=0)


# Seed 440 of random_crossing draws a start, target and static layout for which no aim of the
# obstacles passes the solvability check; before the whole layout was redrawn, reset raised.
_UNSOLVABLE_FIRST_LAYOUT = 440


def test_a_layout_with_no_solvable_aim_is_drawn_again() -> None:
    from auv_capture_env.core.step import Simulator

    cfg = load_scenario("random_crossing")
    first, unsolved = Simulator(cfg)._draw_worlds(np.random.default_rng(_UNSOLVABLE_FIRST_LAYOUT), 1)
    assert unsolved.all(), "the seed no longer draws an unsolvable first layout; pick another"
    env = AUVCaptureEnv(config=cfg)
    env.reset(seed=_UNSOLVABLE_FIRST_LAYOUT)
    st = env.world_state
    assert not np.array_equal(st.target.x, first.target.x)  # a new layout, not the failed one
    assert np.isfinite(st.moving_obstacles.x).all()


def test_vector_worlds_redraw_alone_and_replay_in_the_parallel_env() -> None:
    """The redraw uses the world's own stream: the batch's other worlds are untouched and each world replays."""
    from auv_capture_env.vector import AUVCaptureVectorEnv

    cfg = load_scenario("random_crossing")
    seeds = [_UNSOLVABLE_FIRST_LAYOUT - 1, _UNSOLVABLE_FIRST_LAYOUT, _UNSOLVABLE_FIRST_LAYOUT + 1]
    venv = AUVCaptureVectorEnv(len(seeds), config=cfg)
    venv.reset(seed=seeds[0])
    env = AUVCaptureEnv(config=cfg)
    for b, seed in enumerate(seeds):
        env.reset(seed=seed)
        for name in ("x", "y", "speed", "anchor_x", "end_y", "phase"):
            np.testing.assert_array_equal(
                getattr(env.world_state.moving_obstacles, name)[0], getattr(venv.world_state.moving_obstacles, name)[b]
            )
        np.testing.assert_array_equal(env.world_state.static_obstacles.x[0], venv.world_state.static_obstacles.x[b])
    # The same world met at a restart (world 0's second episode of a 2-world batch from seed - 2).
    venv = AUVCaptureVectorEnv(2, config=cfg)
    venv.reset(seed=_UNSOLVABLE_FIRST_LAYOUT - 2)
    rng = np.random.default_rng(0)
    for _ in range(300):
        infos = venv.step(rng.uniform(-1, 1, (2, 4, 2)))[4]
        if infos["episode_seed"][0] == _UNSOLVABLE_FIRST_LAYOUT:
            break
    assert infos["episode_seed"][0] == _UNSOLVABLE_FIRST_LAYOUT
    env.reset(seed=_UNSOLVABLE_FIRST_LAYOUT)
    np.testing.assert_array_equal(env.world_state.moving_obstacles.phase[0], venv.world_state.moving_obstacles.phase[0])
    np.testing.assert_array_equal(env.world_state.static_obstacles.y[0], venv.world_state.static_obstacles.y[0])


def test_static_obstacles_keep_off_the_straight_legs() -> None:
    env = AUVCaptureEnv(scenario="random_crossing")
    cfg = env.config
    for seed in range(3):
        env.reset(seed=seed)
        st = env.world_state
        s, a, cap = st.static_obstacles, st.auvs, st.capture
        for i in range(cfg.auv.count):
            g = np.array([cap.x[0, cap.assignment[0, i]], cap.y[0, cap.assignment[0, i]]])
            p = np.array([a.x[0, i], a.y[0, i]])
            d = g - p
            t = np.clip(((np.stack([s.x[0], s.y[0]], 1) - p) @ d) / (d @ d), 0, 1)
            gap = np.hypot(s.x[0] - p[0] - t * d[0], s.y[0] - p[1] - t * d[1]) - s.radius[0]
            assert gap.min() > cfg.auv.body_radius


def test_crossing_config_is_validated_with_dotted_keys() -> None:
    with pytest.raises(ConfigError) as exc:
        config_from_dict({"moving_obstacles": {"motion": "linear", "crossing": {"enabled": True}}})
    assert exc.value.key == "moving_obstacles.crossing.enabled"
    with pytest.raises(ConfigError) as exc:
        config_from_dict({"moving_obstacles": {"motion": "patrol", "crossing": {"contact_steps": [9.0, 3.0]}}})
    assert exc.value.key == "moving_obstacles.crossing.contact_steps"
    # off by default: the other suites draw as before
    assert not MovingObstacleParams().crossing.enabled
    assert WorkspaceParams().width == 300.0


@pytest.mark.parametrize("name", CROSSING_SUITES)
def test_vector_env_worlds_draw_the_layouts_of_lone_envs(name: str) -> None:
    from auv_capture_env.vector import AUVCaptureVectorEnv

    venv = AUVCaptureVectorEnv(4, scenario=name)
    venv.reset(seed=20)
    batch = venv.world_state
    env = AUVCaptureEnv(scenario=name)
    for b in range(4):
        env.reset(seed=20 + b)
        lone = env.world_state
        for field in ("x", "y", "speed", "phase", "direction", "end_x", "end_y"):
            np.testing.assert_array_equal(
                getattr(batch.moving_obstacles, field)[b], getattr(lone.moving_obstacles, field)[0]
            )
        np.testing.assert_array_equal(batch.static_obstacles.x[b], lone.static_obstacles.x[0])
