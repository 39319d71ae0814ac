"""Patrols fitted to the sightings, and the pace stage: how much of the chosen step to take (ours).

The paper's planner takes the whole step to the chosen neuron (eq. 11-12);
its only way to slow down is DJ's ``v_b``, which shortens the grid's axial
step for a fast obstacle. Against a patrol that turns round just before the
AUV's leg this is too late: the obstacle is first seen going away, turns,
and is back across the leg in 1-4 steps (``random_patrol``).

* :func:`fit_patrols`: a line fitted to each obstacle's track (the
  principal axis, as DJ's line A), the obstacle's place on it, its speed
  along it and the extent of the line it has been seen on. A track of at
  least three sightings that stays within ``patrol_tolerance`` of its line
  and has moved at least a step along it is taken to be a patrol on that
  line (the confidence); the others keep the track stage's
  constant-velocity and turn-rate prediction.
* :func:`patrol_paths`: each fitted patrol over the next ``H`` steps, back
  and forth between the ends of what has been seen: an obstacle at the edge
  of its seen extent is predicted to turn round there (the return pass),
  the worst case of a patrol whose far end is unknown; one out of sight is
  followed at ``pace_ghosts`` phases over its stretched extent (it may be
  anywhere on its line).
* :func:`pace`: the fraction of this step's displacement to take, from
  ``pace_fractions`` (1 first). Where a fitted patrol's back-and-forth
  meets the AUV carried on along its whole step for ``H`` steps, the AUV
  takes the largest fraction at which, carried on at that pace, it keeps
  ``pace_margin`` off every fitted patrol and every obstacle as the track
  stage forecasts it, all tested per step on straight chords (the env's
  swept-contact rule). Where no patrol is in the way, or no fraction is
  clear, the step is left as the grid chose it (the grid's own avoidance
  then acts). 0 is holding station against the current (VVS).

The horizon ``H`` is set by the AUV's speed and turning radius: the steps it
needs to turn half a circle (``pi R / (v dt)``) plus two, 9 at the defaults
(R = 10, v = 5).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from auv_capture_env.core.collisions import chord_distances
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.bnwn.dj import TrackBuffer
from auv_capture_env.policies.bnwn.memory import Forecast, PlannerSetup

__all__ = ["PatrolFit", "fit_patrols", "pace", "pace_horizon", "patrol_paths"]


@dataclass(frozen=True)
class PatrolFit:
    """A line fitted to every track, each ``(B, N, O)``."""

    confident: np.ndarray  # bool: the track is taken to be a patrol on this line
    origin_x: np.ndarray  # the line's point (the track's mean)
    origin_y: np.ndarray
    axis_x: np.ndarray  # its unit direction
    axis_y: np.ndarray
    low: np.ndarray  # the seen extent along the axis
    high: np.ndarray
    now: np.ndarray  # the newest sighting's place along the axis
    direction: np.ndarray  # +1 / -1: moving up or down the axis at the newest sighting
    speed: np.ndarray  # mean speed along the axis [per unit time]
    t_last: np.ndarray  # time of the newest sighting


def pace_horizon(turn_radius: float, max_speed: float, dt: float) -> int:
    """Steps of the pace stage's prediction: a half turn at top speed, plus two."""
    return int(np.ceil(np.pi * turn_radius / max(max_speed * dt, 1e-9))) + 2


def fit_patrols(tracks: TrackBuffer, tolerance: float, need_turn: bool = False) -> PatrolFit:
    """Fit a patrol line to every track (see the module docstring); ``need_turn``: only tracks seen turning round."""
    px, py, pt = tracks.x, tracks.y, tracks.t
    valid = np.isfinite(px)
    count = valid.sum(axis=-1)
    n = np.maximum(count, 1)
    mx = np.where(valid, px, 0.0).sum(-1) / n
    my = np.where(valid, py, 0.0).sum(-1) / n
    cx = np.where(valid, px - mx[..., None], 0.0)
    cy = np.where(valid, py - my[..., None], 0.0)
    phi = 0.5 * np.arctan2(2.0 * (cx * cy).sum(-1), (cx * cx).sum(-1) - (cy * cy).sum(-1))
    ux, uy = np.cos(phi), np.sin(phi)
    s = cx * ux[..., None] + cy * uy[..., None]
    lateral = np.abs(-cx * uy[..., None] + cy * ux[..., None])
    worst = np.where(valid, lateral, 0.0).max(axis=-1)
    low = np.where(valid, s, np.inf).min(axis=-1)
    high = np.where(valid, s, -np.inf).max(axis=-1)
    pair = valid[..., 1:] & valid[..., :-1]
    gap_t = np.where(pair, np.maximum(pt[..., 1:] - pt[..., :-1], 1.0), 1.0)
    step_speed = np.where(pair, np.abs(np.diff(np.where(valid, s, 0.0), axis=-1)) / gap_t, 0.0)
    # The mean over consecutive sightings (a step with a turn-round in it reads a little slow).
    speed = step_speed.sum(axis=-1) / np.maximum(pair.sum(axis=-1), 1)
    last = s[..., -1]
    direction = np.where(last - s[..., -2] >= 0.0, 1.0, -1.0)
    confident = (count >= 3) & (worst <= tolerance) & (high - low >= speed) & (speed > 1e-6)
    if need_turn:
        # Only a track that has been seen turning round on its line (a step up it, a later step down).
        ds = np.where(pair, np.diff(np.where(valid, s, 0.0), axis=-1), 0.0)
        up = (ds > 0.5 * speed[..., None]).any(axis=-1)
        down = (ds < -0.5 * speed[..., None]).any(axis=-1)
        confident &= up & down
    return PatrolFit(confident, mx, my, ux, uy, low, high, last, direction, speed, pt[..., -1])


def patrol_paths(fit: PatrolFit, t_now: np.ndarray, horizon: int, ghosts: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Positions ``(B, N, O * ghosts, H + 1)`` of every fitted patrol from now (``t_now`` ``(B,)``) over ``horizon`` steps.

    Back and forth at the fitted speed between the ends of the seen extent
    (a triangle wave on the unfolded line), from the newest sighting carried
    on to now. An obstacle out of sight since its newest sighting may have
    gone on past the end it was heading for and be anywhere on its line:
    its extent is stretched by the distance it could have gone since, and
    it is followed at ``ghosts`` phases spread over its period. NaN where the
    fit is not confident (and for the extra phases of obstacles in sight).
    """
    age = np.where(np.isfinite(fit.t_last), t_now[:, None, None] - fit.t_last, 0.0)
    lost = age >= 1.0
    stretch = np.where(lost, fit.speed * age, 0.0)
    low = np.where(lost & (fit.direction < 0), fit.low - stretch, fit.low)
    high = np.where(lost & (fit.direction > 0), fit.high + stretch, fit.high)
    length = np.maximum(high - low, 1e-9)
    start = np.clip(fit.now - low, 0.0, length)
    unfolded = np.where(fit.direction > 0, start, 2.0 * length - start)
    phase = np.arange(ghosts, dtype=float) / ghosts  # (G,)
    shift = phase * 2.0 * length[..., None]  # (B, N, O, G)
    times = age[..., None] + np.arange(horizon + 1, dtype=float)  # (B, N, O, H + 1)
    arc = np.mod(
        (unfolded[..., None] + shift)[..., None] + (fit.speed[..., None] * times)[..., None, :],
        2.0 * length[..., None, None],
    )  # (B, N, O, G, H + 1)
    span = length[..., None, None]
    with np.errstate(invalid="ignore"):  # tracks without sightings: NaN, dropped below
        along = low[..., None, None] + np.where(arc <= span, arc, 2.0 * span - arc)
        x = fit.origin_x[..., None, None] + along * fit.axis_x[..., None, None]
        y = fit.origin_y[..., None, None] + along * fit.axis_y[..., None, None]
    keep = fit.confident[..., None, None] & ((phase == 0.0)[:, None] | lost[..., None, None])
    b, n, o = fit.confident.shape
    shape = (b, n, o * ghosts, horizon + 1)
    return np.where(keep, x, np.nan).reshape(shape), np.where(keep, y, np.nan).reshape(shape)


def _forecast_paths(forecast: Forecast, dt: float, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """The track stage's forecast (constant velocity and turn rate) over ``horizon`` steps, ``(B, N, O, H + 1)``."""
    xs, ys = [forecast.x], [forecast.y]
    x, y, vx, vy = forecast.x, forecast.y, forecast.vx, forecast.vy
    cw, sw = np.cos(forecast.turn * dt), np.sin(forecast.turn * dt)
    for h in range(1, horizon + 1):
        if h > 1:
            vx, vy = vx * cw - vy * sw, vx * sw + vy * cw
        x, y = x + dt * vx, y + dt * vy
        xs.append(x)
        ys.append(y)
    return np.stack(xs, axis=-1), np.stack(ys, axis=-1)


def _closest_approach(ax: np.ndarray, ay: np.ndarray, ox: np.ndarray, oy: np.ndarray) -> np.ndarray:
    """Smallest distance between AUV paths ``(..., F, H + 1)`` and obstacle paths ``(..., O, H + 1)``, step by step.

    Within each step both move on the chord between their positions at the
    step's ends (the env's swept-contact rule). Returns ``(..., F, O)``.
    """
    rx = ax[..., :, None, :] - ox[..., None, :, :]
    ry = ay[..., :, None, :] - oy[..., None, :, :]
    return np.fmin.reduce(chord_distances(rx, ry), axis=-1)


def pace(
    setup: PlannerSetup,
    view: TeamView,
    tracks: TrackBuffer,
    forecast: Forecast,
    disp_x: np.ndarray,
    disp_y: np.ndarray,
    active: np.ndarray,
) -> np.ndarray:
    """``(B, N)``: the fraction of the step ``(disp_x, disp_y)`` each AUV takes (see the module docstring)."""
    params = setup.params
    cfg = view.config
    horizon = pace_horizon(cfg.auv.turn_radius, cfg.auv.max_speed, cfg.dt)
    fractions = np.asarray(params.pace_fractions, float)  # (F,)
    fit = fit_patrols(tracks, params.patrol_tolerance, params.patrol_needs_turn)
    if params.pace_receding:
        # The return pass matters for a patrol going away from the AUV (the forecast already
        # brings one coming at it): keep the fit of those, and of those out of sight.
        rel_x = fit.origin_x + fit.now * fit.axis_x - view.x[..., None]
        rel_y = fit.origin_y + fit.now * fit.axis_y - view.y[..., None]
        receding = fit.direction * (rel_x * fit.axis_x + rel_y * fit.axis_y) > 0.0
        lost = view.t[:, None, None] - fit.t_last >= 1.0
        fit = dataclasses.replace(fit, confident=fit.confident & (receding | lost))
    px, py = patrol_paths(fit, view.t.astype(float), horizon, params.pace_ghosts)
    reach = np.repeat(forecast.reach, params.pace_ghosts, axis=-1) + params.pace_margin  # (B, N, G O)
    if params.pace_forecast:
        fx, fy = _forecast_paths(forecast, cfg.dt, horizon)
        px = np.concatenate([px, fx], axis=2)  # (B, N, (G + 1) O, H + 1)
        py = np.concatenate([py, fy], axis=2)
        reach = np.concatenate([reach, forecast.reach + params.pace_margin], axis=-1)
    ox, oy = px, py
    h = np.arange(horizon + 1, dtype=float)
    ax = view.x[..., None, None] + fractions[:, None] * disp_x[..., None, None] * h  # (B, N, F, H + 1)
    ay = view.y[..., None, None] + fractions[:, None] * disp_y[..., None, None] * h
    gap = _closest_approach(ax, ay, ox, oy) - reach[..., None, :]  # (B, N, F, (G + 1) O)
    touch = np.where(np.isfinite(gap), gap <= 0.0, False)
    clear = ~touch.any(axis=-1)  # (B, N, F)
    if params.pace_turnable:
        # Only a pace the turn-limited AUV can swim in the current: the water velocity it needs
        # must lie within this step's turn of its heading (holding still water needs none).
        cu, cv = view.current_u[..., None], view.current_v[..., None]
        wx = fractions * disp_x[..., None] / cfg.dt - cu
        wy = fractions * disp_y[..., None] / cfg.dt - cv
        speed = np.hypot(wx, wy)
        error = np.abs(np.angle(np.exp(1j * (np.arctan2(wy, wx) - view.heading[..., None]))))
        can = (speed <= 1e-6) | ((error <= speed * cfg.dt / cfg.auv.turn_radius + 0.05) & (speed <= cfg.auv.max_speed))
        clear &= can | (fractions == 1.0)
    first = np.argmax(clear, axis=-1)
    chosen = np.where(clear.any(axis=-1), fractions[first], 1.0)
    if params.pace_patrol_only:
        # Only a patrol's return pass makes the AUV slow down; the forecast (the grid's own
        # sources) then only limits how much.
        patrols = px.shape[2] - (forecast.x.shape[-1] if params.pace_forecast else 0)
        chosen = np.where(touch[..., 0, :patrols].any(axis=-1), chosen, 1.0)
    return np.where(active, chosen, 1.0)
