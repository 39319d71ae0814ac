"""The evasive target's flight rules (``target.evasion``) on hand-built states, and their invariants."""

from __future__ import annotations

import math

import hypothesis.extra.numpy as hnp
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.params import ConfigError, TargetParams, WorkspaceParams
from auv_capture_env.core.state import StaticObstacleState
from auv_capture_env.core.step import Simulator
from auv_capture_env.core.target import flee_direction

# A workspace so large that walls never steer a target near its centre.
BIG = WorkspaceParams(width=10_000.0, height=10_000.0)
CENTRE = 5_000.0


def _no_obstacles(b: int = 1) -> StaticObstacleState:
    return StaticObstacleState(x=np.zeros((b, 0)), y=np.zeros((b, 0)), radius=np.zeros((b, 0)))


def _flee(evasion, auvs, *, alive=None, x=CENTRE, y=CENTRE, flee_radius=60.0, workspace=BIG, obstacles=None):
    auvs = np.asarray(auvs, float)
    alive = np.ones(len(auvs), bool) if alive is None else np.asarray(alive)
    fx, fy, threatened = flee_direction(
        evasion,
        np.array([x]),
        np.array([y]),
        auvs[None, :, 0],
        auvs[None, :, 1],
        alive[None],
        flee_radius,
        workspace,
        _no_obstacles() if obstacles is None else obstacles,
        1.0,
    )
    return math.atan2(fy[0], fx[0]), bool(threatened[0])


def _angle(a: float, b: float) -> float:
    return abs(math.remainder(a - b, 2 * math.pi))


def _at(bearing_deg: float, distance: float) -> tuple[float, float]:
    a = math.radians(bearing_deg)
    return CENTRE + distance * math.cos(a), CENTRE + distance * math.sin(a)


def test_evasion_is_validated_like_the_other_fields():
    with pytest.raises(ConfigError, match=r"target\.evasion.*must be one of"):
        config_from_dict({"target": {"motion": "evasive", "evasion": "teleport"}})
    assert TargetParams().evasion == "weighted"  # the v0 rule stays the default
    assert config_from_dict({"target": {"motion": "evasive", "evasion": "gap"}}).target.evasion == "gap"


def test_nearest_flees_straight_away_from_the_nearest_auv():
    heading, threatened = _flee("nearest", [_at(180, 20), _at(90, 50)])
    assert threatened
    assert _angle(heading, 0.0) < 1e-9  # away from the one to the west, ignoring the farther one


def test_centroid_flees_away_from_the_centroid_of_the_near_auvs():
    # West and south at the same distance: centroid to the south-west, flee north-east.
    heading, _ = _flee("centroid", [_at(180, 20), _at(270, 20), _at(0, 500)])  # the far one is not near
    assert _angle(heading, math.pi / 4) < 1e-9


def test_gap_runs_for_the_largest_angular_gap():
    # Pursuers east, north and west: the south is open (a 180 degree gap).
    heading, _ = _flee("gap", [_at(0, 20), _at(90, 30), _at(180, 40)])
    assert _angle(heading, -math.pi / 2) < 1e-9
    # Bearings 10, 100 and 300 degrees: gaps 90, 200, 70; the bisector of the 200 one is 200 degrees.
    heading, _ = _flee("gap", [_at(10, 20), _at(100, 20), _at(300, 20)])
    assert _angle(heading, math.radians(200)) < 1e-9


def test_gap_with_one_pursuer_flees_straight_away_and_ignores_wrecks():
    heading, _ = _flee("gap", [_at(45, 20), _at(225, 20)], alive=[True, False])
    assert _angle(heading, math.radians(225)) < 1e-9


def test_no_live_auv_within_the_flee_radius_means_no_threat():
    for evasion in ("nearest", "centroid", "gap"):
        _, threatened = _flee(evasion, [_at(0, 70), _at(90, 20)], alive=[True, False])
        assert not threatened


def test_the_walls_turn_the_target_away():
    # Pinned against the west wall by an AUV to its east: flight straight into the wall is damped.
    ws = WorkspaceParams()
    fx, fy, _ = flee_direction(
        "nearest",
        np.array([5.0]),
        np.array([150.0]),
        np.array([[20.0]]),
        np.array([[150.0]]),
        np.ones((1, 1), bool),
        60.0,
        ws,
        _no_obstacles(),
    )
    assert -1.0 < fx[0] < 0.0 and fy[0] == 0.0


def test_an_obstacle_ahead_makes_the_target_slide_along_it():
    # Fleeing east from an AUV to the west, an obstacle just ahead and a little north.
    obstacles = StaticObstacleState(
        x=np.array([[CENTRE + 8.0]]), y=np.array([[CENTRE + 3.0]]), radius=np.array([[5.0]])
    )
    heading, _ = _flee("nearest", [_at(180, 20)], obstacles=obstacles)
    free, _ = _flee("nearest", [_at(180, 20)])
    to_centre = math.atan2(3.0, 8.0)
    assert _angle(heading, to_centre) > _angle(free, to_centre)  # turned away from the obstacle
    assert heading < 0.0  # it goes round on the far (south) side
    # An obstacle behind the target does not steer it.
    behind = StaticObstacleState(x=np.array([[CENTRE - 3.0]]), y=np.array([[CENTRE - 8.0]]), radius=np.array([[5.0]]))
    heading, _ = _flee("nearest", [_at(270, 20)], obstacles=behind)
    assert _angle(heading, math.pi / 2) < 1e-9


auv_offsets = hnp.arrays(np.float64, (5, 2), elements=st.floats(-80.0, 80.0, allow_nan=False))


@settings(max_examples=200, deadline=None)
@given(offsets=auv_offsets, alive=hnp.arrays(np.bool_, (5,)))
def test_gap_heading_is_as_far_from_every_pursuer_as_the_largest_gap_allows(offsets, alive):
    assume(alive.any())
    assume(np.all(np.hypot(offsets[:, 0], offsets[:, 1]) > 1e-3))
    auvs = CENTRE + offsets
    heading, threatened = _flee("gap", auvs, alive=alive)
    d = np.hypot(offsets[alive, 0], offsets[alive, 1])
    assert threatened == bool((d < 60.0).any())
    bearings = np.sort(np.arctan2(offsets[alive, 1], offsets[alive, 0]))
    gaps = np.diff(np.concatenate([bearings, bearings[:1] + 2 * np.pi]))
    clearance = min(_angle(heading, b) for b in bearings)
    assert clearance == pytest.approx(gaps.max() / 2, abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(offsets=auv_offsets, alive=hnp.arrays(np.bool_, (5,)))
def test_nearest_heading_is_opposite_the_nearest_live_auv(offsets, alive):
    assume(alive.any())
    d = np.where(alive, np.hypot(offsets[:, 0], offsets[:, 1]), np.inf)
    assume(d.min() > 1e-3)
    nearest = int(np.argmin(d))
    heading, _ = _flee("nearest", CENTRE + offsets, alive=alive)
    assert _angle(heading, math.atan2(-offsets[nearest, 1], -offsets[nearest, 0])) < 1e-9


@pytest.mark.parametrize("evasion", ["nearest", "centroid", "gap"])
def test_the_evaders_stay_inside_and_out_of_lone_obstacles(evasion):
    cfg = config_from_dict(
        {
            "static_obstacles": {"count": 6, "radius_range": [4.0, 8.0], "clearance": 12.0},
            "target": {"motion": "evasive", "evasion": evasion, "speed": 2.0, "position": None, "flee_radius": 400.0},
            "moving_obstacles": {"count": 0},
        }
    )
    sim = Simulator(cfg)
    rng = np.random.default_rng(3)
    state = sim.reset(rng, 10)
    r = cfg.target.radius
    moved = np.zeros(10)
    for _ in range(120):
        x0, y0 = state.target.x.copy(), state.target.y.copy()
        sim.step(state, np.zeros((10, 4)), np.zeros((10, 4)), rng)
        tx, ty = state.target.x, state.target.y
        assert np.all((tx >= r) & (tx <= 300 - r) & (ty >= r) & (ty <= 300 - r))
        moved += np.hypot(tx - x0, ty - y0)
        s = state.static_obstacles
        pair = np.hypot(s.x[:, :, None] - s.x[:, None, :], s.y[:, :, None] - s.y[:, None, :])
        lone = (pair < s.radius[:, :, None] + s.radius[:, None, :] + 2 * r + 1e-9).sum(axis=2) == 1
        gap = np.hypot(tx[:, None] - s.x, ty[:, None] - s.y) - s.radius - r
        assert np.all(gap[lone] >= -1e-9)
    assert np.all(moved > 0)  # every target fled (the AUVs sit at their starts, within the flee radius)
