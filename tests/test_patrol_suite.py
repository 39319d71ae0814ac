"""The patrol suite: short patrols that turn round just before the AUVs' legs, checked solvable by slowing."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from auv_capture_env.core.crossing import patrol_positions, solving_leg_speeds
from auv_capture_env.core.params import ConfigError, CrossingParams
from auv_capture_env.env.parallel_env import AUVCaptureEnv
from auv_capture_env.scenarios import load_scenario

PATROL_SUITE = ("random_patrol", "random_patrol_static_current", "random_patrol_dynamic_current")


def _layout(env: AUVCaptureEnv) -> tuple[np.ndarray, ...]:
    st, view = env.world_state, env.team_view()
    starts = np.stack([st.auvs.x, st.auvs.y, st.auvs.heading], axis=-1)
    return starts, st.capture.x, st.capture.y, st.capture.assignment, st.moving_obstacles, view


@pytest.mark.parametrize("name", PATROL_SUITE)
def test_each_patrol_is_short_and_turns_round_just_before_it_meets_its_auv(name: str) -> None:
    env = AUVCaptureEnv(scenario=name)
    cfg = env.config
    cr = cfg.moving_obstacles.crossing
    assert cr.patrol_length is not None
    for seed in range(4):
        env.reset(seed=seed)
        starts, px, py, assignment, mob, view = _layout(env)
        length = np.hypot(mob.end_x - mob.anchor_x, mob.end_y - mob.anchor_y)[0]
        assert ((length >= cr.patrol_length[0] - 1e-9) & (length <= cr.patrol_length[1] + 1e-9)).all()
        assert ((mob.speed[0] >= 5.0) & (mob.speed[0] <= 15.0)).all()
        times = np.arange(0.0, 40.0, 0.01)
        ox, oy = patrol_positions(mob.anchor_x, mob.anchor_y, mob.end_x, mob.end_y, mob.phase, mob.direction,
                                  mob.speed, times)  # fmt: skip
        _, ground = solving_leg_speeds(cfg, starts, px, py, assignment, mob, (view.current_u, view.current_v))
        for k in range(mob.x.shape[1]):
            i = k % cfg.auv.count
            gx, gy = px[0, assignment[0, i]], py[0, assignment[0, i]]
            u = np.array([gx - starts[0, i, 0], gy - starts[0, i, 1]])
            u /= np.hypot(*u)
            ax = starts[0, i, 0] + ground[0, i] * times * u[0]
            ay = starts[0, i, 1] + ground[0, i] * times * u[1]
            gap = np.hypot(ox[0, k] - ax, oy[0, k] - ay)
            meet = int(np.argmin(gap))
            assert gap[meet] < 0.2  # aimed: an AUV that does not slow down meets it on its leg
            # ... on its way from its turn-round at the anchor, reached 1-4 steps before.
            from_anchor = np.hypot(ox[0, k, meet] - mob.anchor_x[0, k], oy[0, k, meet] - mob.anchor_y[0, k])
            turn = from_anchor / mob.speed[0, k]
            assert cr.turn_steps[0] - 0.05 <= turn <= cr.turn_steps[1] + 0.05
            # At that time it is at the anchor, an end of its segment: it turns round there.
            at = meet - round(100 * turn)
            if at >= 0:
                end_gap = np.hypot(ox[0, k, at] - mob.anchor_x[0, k], oy[0, k, at] - mob.anchor_y[0, k])
                assert end_gap < 0.02 * mob.speed[0, k]


def _brute_force_clear(env: AUVCaptureEnv, fraction: np.ndarray, ground: np.ndarray) -> np.ndarray:
    """Each AUV run straight at ``fraction * ground``, sampled 50 times a step on the env's chords: clear?"""
    cfg = env.config
    starts, px, py, assignment, mob, _ = _layout(env)
    contact = cfg.moving_obstacles.radius + cfg.auv.body_radius + cfg.moving_obstacles.crossing.check_margin
    steps = np.arange(0.0, cfg.max_steps + 1.0)
    ox, oy = patrol_positions(mob.anchor_x, mob.anchor_y, mob.end_x, mob.end_y, mob.phase, mob.direction,
                              mob.speed, steps)  # fmt: skip
    sub = np.linspace(0.0, 1.0, 51)[:-1]
    # The env's obstacle within a step: the chord between its positions at the step's ends.
    cx = (ox[0, :, :-1, None] + sub * np.diff(ox[0], axis=-1)[..., None]).reshape(ox.shape[1], -1)
    cy = (oy[0, :, :-1, None] + sub * np.diff(oy[0], axis=-1)[..., None]).reshape(oy.shape[1], -1)
    t = (steps[:-1, None] + sub).reshape(-1)
    out = np.zeros(cfg.auv.count, bool)
    for i in range(cfg.auv.count):
        gx, gy = px[0, assignment[0, i]], py[0, assignment[0, i]]
        leg = np.hypot(gx - starts[0, i, 0], gy - starts[0, i, 1])
        s = np.minimum(fraction[0, i] * ground[0, i] * t, leg) / leg
        ax = starts[0, i, 0] + s * (gx - starts[0, i, 0])
        ay = starts[0, i, 1] + s * (gy - starts[0, i, 1])
        out[i] = np.hypot(cx - ax, cy - ay).min() > contact - 1e-3
    return out


@pytest.mark.parametrize("name", PATROL_SUITE)
def test_every_layout_is_solvable_by_slowing_and_not_at_full_speed(name: str) -> None:
    env = AUVCaptureEnv(scenario=name)
    for seed in range(3):
        env.reset(seed=seed)
        starts, px, py, assignment, mob, view = _layout(env)
        fraction, ground = solving_leg_speeds(
            env.config, starts, px, py, assignment, mob, (view.current_u, view.current_v)
        )
        assert np.isfinite(fraction).all()
        assert set(fraction[0]) <= set(env.config.moving_obstacles.crossing.slow_speeds)
        assert _brute_force_clear(env, fraction, ground).all()
        # The obstacles are aimed: not one AUV gets through at full speed.
        assert not _brute_force_clear(env, np.ones_like(fraction), ground).any()


def test_the_patrol_suite_is_seeded() -> None:
    env = AUVCaptureEnv(scenario="random_patrol")
    env.reset(seed=11)
    a = env.world_state.moving_obstacles.copy()
    env.reset(seed=11)
    np.testing.assert_array_equal(a.anchor_x, env.world_state.moving_obstacles.anchor_x)
    env.reset(seed=12)
    assert not np.allclose(a.anchor_x, env.world_state.moving_obstacles.anchor_x)


def test_an_unsolvable_rule_is_reported_not_shipped() -> None:
    """Only full speed allowed: every aimed layout fails the check, and reset says so."""
    cfg = load_scenario("random_patrol")
    cr = dataclasses.replace(cfg.moving_obstacles.crossing, slow_speeds=(1.0,))
    cfg = dataclasses.replace(cfg, moving_obstacles=dataclasses.replace(cfg.moving_obstacles, crossing=cr))
    with pytest.raises(RuntimeError, match="crossing obstacles"):
        AUVCaptureEnv(config=cfg).reset(seed=0)


@pytest.mark.parametrize(
    ("key", "value"),
    [("patrol_length", (0.0, 50.0)), ("patrol_length", (60.0, 50.0)), ("turn_steps", (0.0, 2.0)),
     ("slow_speeds", (1.0, 0.0)), ("slow_speeds", (1.5,))],
)  # fmt: skip
def test_patrol_settings_are_validated(key: str, value: tuple[float, ...]) -> None:
    with pytest.raises(ConfigError, match=key):
        CrossingParams(**{key: value})
