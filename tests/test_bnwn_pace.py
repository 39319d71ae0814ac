"""The patrol fit, its back-and-forth forecast and the pace stage of the BNWN planner (ours)."""

from __future__ import annotations

import numpy as np
import pytest

from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.bnwn import BNWNParams
from auv_capture_env.policies.bnwn.dj import TrackBuffer
from auv_capture_env.policies.bnwn.memory import Forecast, PlannerSetup
from auv_capture_env.policies.bnwn.pace import fit_patrols, pace, pace_horizon, patrol_paths
from auv_capture_env.scenarios import load_scenario


def _track(points: list[tuple[float, float]], length: int = 10) -> TrackBuffer:
    buf = TrackBuffer(1, 1, 1, length=length, max_gap=8)
    for t, (x, y) in enumerate(points):
        buf.update(np.array([float(t)]), np.array([[[x]]]), np.array([[[y]]]))
    return buf


def test_a_patrol_track_is_fitted_to_its_line_speed_and_seen_extent() -> None:
    # Along y = 50 at 8 per step: out to x = 132, back to 100 (a turn-round at 132).
    xs = [100.0, 108.0, 116.0, 124.0, 132.0, 124.0, 116.0, 108.0]
    fit = fit_patrols(_track([(x, 50.0) for x in xs]), tolerance=1.0)
    assert fit.confident[0, 0, 0]
    assert fit.speed[0, 0, 0] == pytest.approx(8.0)
    assert fit.high[0, 0, 0] - fit.low[0, 0, 0] == pytest.approx(32.0)
    place = fit.origin_x + fit.now * fit.axis_x
    assert place[0, 0, 0] == pytest.approx(108.0)
    # It is moving toward smaller x now.
    assert fit.direction[0, 0, 0] * fit.axis_x[0, 0, 0] < 0


def test_a_curved_or_short_track_is_not_a_patrol() -> None:
    angles = np.linspace(0.0, 1.5, 8)
    circle = [(100.0 + 30.0 * np.cos(a), 100.0 + 30.0 * np.sin(a)) for a in angles]
    assert not fit_patrols(_track(circle), tolerance=1.0).confident[0, 0, 0]
    assert not fit_patrols(_track([(0.0, 0.0), (5.0, 0.0)]), tolerance=1.0).confident[0, 0, 0]


def test_a_patrol_at_the_edge_of_what_was_seen_is_forecast_to_come_back() -> None:
    # Seen going +x from 100 to 124 at 8 per step: at the edge of its seen extent, it turns there.
    fit = fit_patrols(_track([(100.0, 50.0), (108.0, 50.0), (116.0, 50.0), (124.0, 50.0)]), tolerance=1.0)
    x, y = patrol_paths(fit, np.array([3.0]), horizon=4)
    np.testing.assert_allclose(x[0, 0, 0], [124.0, 116.0, 108.0, 100.0, 108.0])
    np.testing.assert_allclose(y[0, 0, 0], 50.0)
    # Out of sight two steps later, it may have gone on 16 past the edge: followed at several phases.
    x, _ = patrol_paths(fit, np.array([5.0]), horizon=2, ghosts=4)
    assert np.isfinite(x[0, 0]).all() and x[0, 0].max() == pytest.approx(140.0)


def _view(x: float, y: float, t: float) -> TeamView:
    from auv_capture_env import auv_capture_v1

    env = auv_capture_v1.parallel_env(config=load_scenario("random_crossing", moving_obstacles={"count": 1}))
    env.reset(seed=0)
    import dataclasses

    view = env.unwrapped.team_view()
    one = np.zeros((1, 1))
    return dataclasses.replace(
        view, x=one + x, y=one + y, heading=one, alive=np.ones((1, 1), bool), t=np.array([int(t)]),
        point_x=one + 200.0, point_y=one + y, current_u=one, current_v=one,
    )  # fmt: skip


def test_pace_slows_for_a_patrol_that_will_come_back_across_the_path() -> None:
    # The AUV at (90, 20) heading +y at 5 per step toward y = 50 in 6 steps; a patrol on y = 50
    # seen going +x from 76 to 100: it is forecast back across x = 90 when the AUV gets there.
    params = BNWNParams(pace=True)
    cfg = load_scenario("random_crossing", moving_obstacles={"count": 1})
    setup = PlannerSetup.for_config(params, cfg)
    tracks = _track([(76.0, 50.0), (84.0, 50.0), (92.0, 50.0), (100.0, 50.0)])
    view = _view(90.0, 20.0, 3.0)
    nothing = np.full((1, 1, 1), np.nan)
    seen = Forecast(np.full((1, 1, 1), 100.0), np.full((1, 1, 1), 50.0), np.full((1, 1, 1), 6.0),
                    np.full((1, 1, 1), 8.0), np.zeros((1, 1, 1)), np.zeros((1, 1, 1)))  # fmt: skip
    active = np.ones((1, 1), bool)
    slowed = pace(setup, view, tracks, seen, np.zeros((1, 1)), np.full((1, 1), 5.0), active)
    assert slowed[0, 0] < 1.0
    # Nothing known: the whole step.
    unknown = Forecast(nothing, nothing, nothing, nothing, nothing, nothing)
    empty = TrackBuffer(1, 1, 1, length=10)
    assert pace(setup, view, empty, unknown, np.zeros((1, 1)), np.full((1, 1), 5.0), active)[0, 0] == 1.0
    # Heading away from it: the whole step.
    away = pace(setup, view, tracks, seen, np.zeros((1, 1)), np.full((1, 1), -5.0), active)
    assert away[0, 0] == 1.0


def test_the_pace_horizon_is_a_half_turn_plus_two_steps() -> None:
    assert pace_horizon(10.0, 5.0, 1.0) == 9  # ceil(pi * 10 / 5) + 2: at least 8 at the defaults
    assert pace_horizon(20.0, 5.0, 1.0) == 15


@pytest.mark.parametrize("fractions", [(0.5, 0.25), (1.0, 1.0), (1.0, 0.5, 0.75), (1.0, -0.5), ()])
def test_pace_fractions_are_checked(fractions: tuple[float, ...]) -> None:
    with pytest.raises(ValueError, match="pace_fractions"):
        BNWNParams(pace_fractions=fractions)


def test_pace_turnable_drops_a_pace_the_turn_limited_auv_cannot_swim() -> None:
    # The same patrol ahead, now in a current of 2 toward -x with the AUV heading +y: holding
    # (or a slow step) needs water velocity toward +x, a quarter turn away; with pace_turnable
    # none of the slower paces can be swum this step, so the grid's whole step stands.
    import dataclasses

    cfg = load_scenario("random_crossing", moving_obstacles={"count": 1})
    tracks = _track([(76.0, 50.0), (84.0, 50.0), (92.0, 50.0), (100.0, 50.0)])
    view = dataclasses.replace(_view(90.0, 20.0, 3.0), heading=np.full((1, 1), np.pi / 2))
    view = dataclasses.replace(view, current_u=np.full((1, 1), -2.0))
    seen = Forecast(np.full((1, 1, 1), 100.0), np.full((1, 1, 1), 50.0), np.full((1, 1, 1), 6.0),
                    np.full((1, 1, 1), 8.0), np.zeros((1, 1, 1)), np.zeros((1, 1, 1)))  # fmt: skip
    active = np.ones((1, 1), bool)
    step = (np.zeros((1, 1)), np.full((1, 1), 5.0))
    free = pace(PlannerSetup.for_config(BNWNParams(pace=True), cfg), view, tracks, seen, *step, active)
    strict = pace(
        PlannerSetup.for_config(BNWNParams(pace=True, pace_turnable=True), cfg), view, tracks, seen, *step, active
    )
    assert free[0, 0] < 1.0
    assert strict[0, 0] == 1.0
