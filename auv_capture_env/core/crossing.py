"""Moving obstacles aimed across the AUVs' legs (the crossing suite), and the patrol geometry behind them.

The paper's hard case (Section VI-A, Table 2) is a moving obstacle that
crosses an AUV's path when the AUV gets there. :func:`init_crossing_obstacles`
draws such obstacles from the env's seed (``moving_obstacles.crossing``);
:func:`patrol_through` is the closed form both it and the hand-laid paper
scenarios use: a patrol on a straight line through a point ``P`` that passes
``P`` at a given step. :func:`patrol_positions` evaluates a patrol at any
times in closed form (the triangle wave the stepper of
:mod:`~auv_capture_env.core.obstacles` follows step by step).

Everything is batch-first and vectorized; the only loop is the rejection
sampling over rounds (at most ``_MAX_ROUNDS``), as in the other generators.
A world whose obstacles find no solvable aim in those rounds is reported,
and :meth:`~auv_capture_env.core.step.Simulator.reset` draws its whole layout
again (some starts, targets and static layouts admit no solvable aim at all).
"""

from __future__ import annotations

import numpy as np

from auv_capture_env.core.collisions import chord_distances
from auv_capture_env.core.params import CrossingParams, EnvConfig
from auv_capture_env.core.random import RandomSource, rows_of
from auv_capture_env.core.state import MovingObstacleState

__all__ = [
    "crossing_velocity",
    "init_crossing_obstacles",
    "leg_keepout_points",
    "patrol_positions",
    "patrol_through",
    "schedule_contacts",
    "solving_leg_speeds",
]

_MAX_ROUNDS = 50
_SUBSTEPS = 4  # the solvability check samples every quarter step (a fast obstacle moves 15 per step)


def crossing_velocity(
    bearing: np.ndarray, speed: np.ndarray, auv_speed: float | np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Obstacle velocity, in the leg's frame, that closes in on a moving AUV from ``bearing``.

    The AUV moves along its leg (unit ``u``) at ``auv_speed``; the obstacle,
    at ``speed``, is to meet it. Seen from the AUV, the obstacle then comes
    straight at it from the fixed bearing ``bearing`` off ``u`` (positive: to
    the left), so it stays in a sonar cone wider than ``|bearing|``.

    Args:
        bearing: Bearing [rad] of the obstacle seen from the AUV before contact.
        speed: Obstacle speed.
        auv_speed: AUV speed along the leg.

    Returns:
        ``(along, across, ok)``: the velocity components along ``u`` and along
        its left normal, and whether such a velocity exists (a slow obstacle
        cannot come in at a wide bearing on a faster AUV).
    """
    disc = speed * speed - (auv_speed * np.sin(bearing)) ** 2
    ok = disc >= 0
    closing = auv_speed * np.cos(bearing) + np.sqrt(np.maximum(disc, 0.0))  # relative speed
    ok &= closing > 1e-9
    return auv_speed - closing * np.cos(bearing), -closing * np.sin(bearing), ok


def _ray_to_box(
    px: np.ndarray, py: np.ndarray, dx: np.ndarray, dy: np.ndarray, lo: float, hi_x: float, hi_y: float
) -> np.ndarray:
    """Distance from ``P`` inside the box along the unit direction ``d`` to the box's edge."""
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(dx > 1e-12, (hi_x - px) / dx, np.where(dx < -1e-12, (lo - px) / dx, np.inf))
        ty = np.where(dy > 1e-12, (hi_y - py) / dy, np.where(dy < -1e-12, (lo - py) / dy, np.inf))
    return np.maximum(np.minimum(tx, ty), 0.0)


def patrol_through(
    px: np.ndarray,
    py: np.ndarray,
    hx: np.ndarray,
    hy: np.ndarray,
    speed: np.ndarray,
    contact_step: np.ndarray,
    half_length: float,
    radius: float,
    width: float,
    height: float,
) -> tuple[np.ndarray, ...]:
    """A patrol on the line through ``P`` with unit direction ``h`` that passes ``P`` at ``contact_step`` heading ``+h``.

    The segment reaches ``half_length`` either side of ``P``, cut where it
    would leave the workspace shrunk by ``radius``.

    Returns:
        ``(anchor_x, anchor_y, end_x, end_y, phase, direction)``: the patrol
        state at step 0, as :class:`~auv_capture_env.core.state.MovingObstacleState`
        and the ``patrol`` entries of a scenario file hold it (``direction``
        -1 is a scenario's ``clockwise: true``).
    """
    back = np.minimum(_ray_to_box(px, py, -hx, -hy, radius, width - radius, height - radius), half_length)
    ahead = np.minimum(_ray_to_box(px, py, hx, hy, radius, width - radius, height - radius), half_length)
    return _patrol_from(px, py, hx, hy, speed, contact_step, back, ahead)


def _patrol_from(
    px: np.ndarray,
    py: np.ndarray,
    hx: np.ndarray,
    hy: np.ndarray,
    speed: np.ndarray,
    contact_step: np.ndarray,
    back: np.ndarray,
    ahead: np.ndarray,
) -> tuple[np.ndarray, ...]:
    """The patrol from ``P - back h`` to ``P + ahead h`` that passes ``P`` at ``contact_step`` heading ``+h``."""
    length = np.maximum(back + ahead, 1e-9)
    # Unfolded arc position at step 0 (P is at arc `back` at the contact step), folded onto the segment.
    unfolded = np.mod(back - speed * contact_step, 2.0 * length)
    forward = unfolded <= length
    arc = np.where(forward, unfolded, 2.0 * length - unfolded)
    return (
        px - back * hx,
        py - back * hy,
        px + ahead * hx,
        py + ahead * hy,
        arc / length,
        np.where(forward, 1.0, -1.0),
    )


def patrol_positions(
    anchor_x: np.ndarray,
    anchor_y: np.ndarray,
    end_x: np.ndarray,
    end_y: np.ndarray,
    phase: np.ndarray,
    direction: np.ndarray,
    speed: np.ndarray,
    times: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Positions of patrols (shape ``S``) at ``times`` (shape ``(T,)``): ``S + (T,)`` each, in closed form."""
    length = np.maximum(np.hypot(end_x - anchor_x, end_y - anchor_y), 1e-9)[..., None]
    start = (phase * length[..., 0])[..., None]
    unfolded = np.where(direction[..., None] > 0, start, 2.0 * length - start)  # arc on the unfolded line
    arc = np.mod(unfolded + speed[..., None] * times, 2.0 * length)
    frac = np.where(arc <= length, arc, 2.0 * length - arc) / length
    return (
        anchor_x[..., None] + frac * (end_x - anchor_x)[..., None],
        anchor_y[..., None] + frac * (end_y - anchor_y)[..., None],
    )


def _legs(
    starts: np.ndarray, point_x: np.ndarray, point_y: np.ndarray, assignment: np.ndarray
) -> tuple[np.ndarray, ...]:
    """Every AUV's straight leg: start ``(B, N)`` x/y, unit direction and length."""
    sx, sy = starts[..., 0], starts[..., 1]
    k = np.maximum(assignment, 0)
    gx = np.take_along_axis(point_x, k, axis=1)
    gy = np.take_along_axis(point_y, k, axis=1)
    gx = np.where(assignment >= 0, gx, sx)
    gy = np.where(assignment >= 0, gy, sy)
    length = np.hypot(gx - sx, gy - sy)
    safe = np.maximum(length, 1e-9)
    return sx, sy, (gx - sx) / safe, (gy - sy) / safe, length


def _leg_speeds(
    vmax: float, ux: np.ndarray, uy: np.ndarray, current: tuple[np.ndarray, np.ndarray] | None
) -> tuple[np.ndarray, np.ndarray]:
    """Ground speed along each leg ``(B, N)`` and heading offset of an AUV holding it with VVS at top speed."""
    cu, cv = (np.zeros(ux.shape), np.zeros(ux.shape)) if current is None else current
    c_l, c_n = cu * ux + cv * uy, -cu * uy + cv * ux
    holds = np.abs(c_n) < vmax
    ground = np.where(holds, np.sqrt(np.maximum(vmax * vmax - c_n * c_n, 0.0)) + c_l, 0.0)
    holds &= ground > 0.2 * vmax
    ground = np.where(holds, ground, vmax)
    crab = np.where(holds, -np.arcsin(np.clip(c_n / vmax, -1.0, 1.0)), 0.0)
    return ground, crab


def solving_leg_speeds(
    config: EnvConfig,
    starts: np.ndarray,
    point_x: np.ndarray,
    point_y: np.ndarray,
    assignment: np.ndarray,
    moving: MovingObstacleState,
    current: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The largest fraction of ``crossing.slow_speeds`` that keeps each AUV clear under the slowing check.

    The arguments are those of :func:`init_crossing_obstacles`, with the
    obstacles it drew (``moving``); every AUV of a layout it accepted with
    ``crossing.slow_speeds`` has one. The schedule that replays it: swim the
    straight leg at that fraction of the ground speed, then hold the
    capture point.

    Returns:
        ``(fraction, ground)``, each ``(B, N)``: the fraction (NaN: none clear) and the
        full ground speed along the leg it multiplies.
    """
    cr = config.moving_obstacles.crossing
    sx, sy, ux, uy, length = _legs(starts, point_x, point_y, assignment)
    ground, _ = _leg_speeds(config.auv.max_speed, ux, uy, current)
    patrol = (moving.anchor_x, moving.anchor_y, moving.end_x, moving.end_y, moving.phase, moving.direction)
    contact = config.moving_obstacles.radius + config.auv.body_radius + cr.check_margin
    touch, holds_clear = schedule_contacts(config, (sx, sy, ux, uy, length, ground), patrol, moving.speed, contact)
    clear = ~touch.any(axis=-1) & np.asarray(holds_clear.all(axis=-1))[..., None]  # (B, N, F)
    fraction = np.where(clear, np.asarray(cr.slow_speeds, float), -np.inf).max(axis=-1, initial=-np.inf)
    return np.where(np.isfinite(fraction), fraction, np.nan), ground


def leg_keepout_points(
    config: EnvConfig, starts: np.ndarray, point_x: np.ndarray, point_y: np.ndarray, assignment: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Points every ``turn_radius`` along each AUV's straight leg, ``(B, N * S)`` each (static keep-out)."""
    sx, sy, ux, uy, length = _legs(starts, point_x, point_y, assignment)
    spacing = config.auv.turn_radius
    count = int(np.ceil(np.hypot(config.workspace.width, config.workspace.height) / spacing)) + 1
    s = np.minimum(np.arange(count) * spacing, length[..., None])  # (B, N, S), the last ones at the point
    b = starts.shape[0]
    return (sx[..., None] + s * ux[..., None]).reshape(b, -1), (sy[..., None] + s * uy[..., None]).reshape(b, -1)


def init_crossing_obstacles(
    config: EnvConfig,
    starts: np.ndarray,
    point_x: np.ndarray,
    point_y: np.ndarray,
    assignment: np.ndarray,
    rng: RandomSource,
    current: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[MovingObstacleState, np.ndarray]:
    """Patrols aimed across the AUVs' straight legs, each layout checked solvable by a waiting AUV.

    Obstacle ``k`` is aimed at AUV ``i = k mod N`` (see
    :class:`~auv_capture_env.core.params.CrossingParams`). In a current, the
    AUV is taken to hold its leg with VVS (eq. 28) at top speed against the
    current it meets at its start: its ground speed along the leg is then
    ``sqrt(v^2 - c_n^2) + c_l`` and its heading (the sonar's axis) is off the
    leg by ``-asin(c_n / v)``; the bearing is drawn relative to that heading.
    The check: every AUV swims its straight leg at that ground speed, except that it stops
    ``wait_lead`` steps of top speed short of the earliest contact aimed at it and resumes
    ``wait_lead`` steps after the latest one; then it holds its capture
    point. Sampled every quarter step until the last AUV arrives (and, for the
    holding AUVs, against the whole patrol segment), no obstacle may come
    within its radius plus the AUV's body plus ``check_margin`` of any AUV.
    Obstacles that fail draw again, for at most ``_MAX_ROUNDS`` rounds.

    Args:
        config: The world configuration (``moving_obstacles.crossing.enabled``).
        starts: ``(B, N, 3)`` start poses.
        point_x: ``(B, K)`` capture points x.
        point_y: ``(B, K)``.
        assignment: ``(B, N)`` capture point of each AUV (-1: none).
        rng: The env's generator.
        current: ``(B, N)`` current ``(u, v)`` at each start (``None``: still water).

    Returns:
        ``(B, O)`` patrol obstacles, and ``(B,)`` bool: the worlds in which no
        solvable aim was found (their obstacles are the last candidates
        drawn; the caller redraws those worlds' layouts).
    """
    mp, cr = config.moving_obstacles, config.moving_obstacles.crossing
    b, n, o = starts.shape[0], starts.shape[1], mp.count
    w, h, r = config.workspace.width, config.workspace.height, mp.radius
    vmax, body = config.auv.max_speed, config.auv.body_radius
    sx, sy, ux, uy, length = _legs(starts, point_x, point_y, assignment)
    aim = np.arange(o) % max(n, 1)
    ground, crab = _leg_speeds(vmax, ux, uy, current)
    # Rejection sampling: every round redraws the obstacles that fail a check (in the worlds that
    # still have one), keeping the others.
    cand = {k: np.zeros((b, o)) for k in ("t_c", "speed", "ax", "ay", "ex", "ey", "phase", "dir")}
    redraw = np.ones((b, o), dtype=bool)
    contact = mp.radius + body + cr.check_margin
    for _ in range(_MAX_ROUNDS):
        todo = np.flatnonzero(redraw.any(axis=1))
        if todo.size == 0 or o == 0:
            break
        m = todo.size
        u = rows_of(rng, todo).random((m, 5, o))
        t_c = cr.contact_steps[0] + u[:, 0] * (cr.contact_steps[1] - cr.contact_steps[0])
        speed = mp.speed_range[0] + u[:, 1] * (mp.speed_range[1] - mp.speed_range[0])
        bearing = cr.bearing_range[0] + u[:, 2] * (cr.bearing_range[1] - cr.bearing_range[0])
        bearing = np.where(u[:, 3] < 0.5, -bearing, bearing)
        lsx, lsy, lux, luy, llen, lg, lcrab = (a[todo][:, aim] for a in (sx, sy, ux, uy, length, ground, crab))
        dist = lg * t_c
        along, across, ok = crossing_velocity(bearing + lcrab, speed, lg)
        ok &= dist <= llen - 2.0 * config.capture.radius
        hx = (along * lux - across * luy) / np.maximum(speed, 1e-9)
        hy = (along * luy + across * lux) / np.maximum(speed, 1e-9)
        px, py = lsx + dist * lux, lsy + dist * luy
        if cr.patrol_length is None:
            patrol = patrol_through(px, py, hx, hy, speed, t_c, cr.half_length, r, w, h)
        else:
            patrol, fits = _short_patrol(cr, rows_of(rng, todo).random((m, 2, o)), px, py, hx, hy, speed, t_c, r, w, h)
            ok &= fits
        ok &= np.hypot(patrol[2] - patrol[0], patrol[3] - patrol[1]) > 2.0 * r
        new = redraw[todo]
        for key, val in zip(cand, (t_c, speed, *patrol), strict=True):
            cand[key][todo] = np.where(new, val, cand[key][todo])
        legs_todo = (sx[todo], sy[todo], ux[todo], uy[todo], length[todo], ground[todo])
        drawn = tuple(cand[k][todo] for k in ("ax", "ay", "ex", "ey", "phase", "dir"))
        if cr.slow_speeds:
            clear = _clear_when_slowed(config, legs_todo, drawn, cand["speed"][todo], contact)
        else:
            clear = _clear_of_waiting_auvs(
                config, legs_todo, aim, cand["t_c"][todo], drawn, cand["speed"][todo], contact
            )
        redraw[todo] = ~clear | (new & ~ok)
    unsolved = np.asarray(redraw.any(axis=1)) if o else np.zeros(b, dtype=bool)
    zeros = np.zeros((b, o))
    x0, y0 = patrol_positions(
        cand["ax"], cand["ay"], cand["ex"], cand["ey"], cand["phase"], cand["dir"], cand["speed"], np.zeros(1)
    )
    moving = MovingObstacleState(
        x=x0[..., 0],
        y=y0[..., 0],
        vx=zeros.copy(),
        vy=zeros.copy(),
        radius=np.full((b, o), float(r)),
        speed=cand["speed"],
        heading=zeros.copy(),
        anchor_x=cand["ax"],
        anchor_y=cand["ay"],
        end_x=cand["ex"],
        end_y=cand["ey"],
        phase=cand["phase"],
        direction=cand["dir"],
        orbit_radius=np.ones((b, o)),
    )
    return moving, unsolved


def _short_patrol(
    cr: CrossingParams,
    u: np.ndarray,
    px: np.ndarray,
    py: np.ndarray,
    hx: np.ndarray,
    hy: np.ndarray,
    speed: np.ndarray,
    t_c: np.ndarray,
    radius: float,
    width: float,
    height: float,
) -> tuple[tuple[np.ndarray, ...], np.ndarray]:
    """The patrol suite's segment through ``P``: a turn-round ``turn_steps`` before ``P``, ``patrol_length`` long.

    ``u`` ``(B, 2, O)`` are the uniform draws of the length and of the steps
    from the turn-round to ``P``. The segment starts at the turn-round,
    ``speed * turn_steps`` behind ``P``, and runs the drawn length from there,
    cut at the walls (shrunk by ``radius``). Returns the patrol (as
    :func:`patrol_through`) and whether it fits: the turn-round inside the
    walls, the segment reaching at least ``2 radius`` beyond ``P`` and, once
    cut, still at least the shortest ``patrol_length``.
    """
    lo, hi = cr.patrol_length if cr.patrol_length is not None else (0.0, 0.0)
    total = lo + u[:, 0] * (hi - lo)
    turn = cr.turn_steps[0] + u[:, 1] * (cr.turn_steps[1] - cr.turn_steps[0])
    back = speed * turn
    room_back = _ray_to_box(px, py, -hx, -hy, radius, width - radius, height - radius)
    room_ahead = _ray_to_box(px, py, hx, hy, radius, width - radius, height - radius)
    ahead = np.minimum(total - back, room_ahead)
    fits = (back <= room_back) & (ahead >= 2.0 * radius) & (back + ahead >= lo)
    return _patrol_from(px, py, hx, hy, speed, t_c, back, np.maximum(ahead, 0.0)), fits


def _clear_when_slowed(
    config: EnvConfig,
    legs: tuple[np.ndarray, ...],
    patrol: tuple[np.ndarray, ...],
    speed: np.ndarray,
    contact: float,
) -> np.ndarray:
    """``(B, O)``: the obstacles to keep, under the slowing check (``crossing.slow_speeds``).

    Each AUV swims its straight leg from the first step at a fraction ``f``
    of its ground speed ``vmax`` (as in :func:`_clear_of_waiting_auvs`), one
    of ``crossing.slow_speeds``, then holds its capture point. Every step is
    tested as the env tests contacts: both the AUV and the obstacle move on
    the straight chord between their positions at the step's ends, and
    their closest approach over the step must exceed ``contact``. Once at
    its point, the AUV must be clear of the obstacle's whole segment. An AUV
    for which no fraction is clear makes every obstacle that touches it at
    some fraction fail (those are drawn again); the other obstacles stay.
    """
    touch, holds_clear = schedule_contacts(config, legs, patrol, speed, contact)
    solvable = np.asarray((~touch.any(axis=-1)).any(axis=-1))  # (B, N): some fraction clear of every obstacle
    blames = (~solvable)[..., None] & touch.any(axis=2)  # (B, N, O)
    return np.asarray(~blames.any(axis=1) & holds_clear.all(axis=1))


def schedule_contacts(
    config: EnvConfig,
    legs: tuple[np.ndarray, ...],
    patrol: tuple[np.ndarray, ...],
    speed: np.ndarray,
    contact: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The slowing check's contacts (see :func:`_clear_when_slowed`).

    Args:
        config: The world configuration (``moving_obstacles.crossing.slow_speeds``, ``max_steps``).
        legs: ``(start x, start y, unit x, unit y, length, ground speed)`` of every AUV's leg, ``(B, N)`` each.
        patrol: ``(anchor_x, anchor_y, end_x, end_y, phase, direction)`` of every obstacle, ``(B, O)`` each.
        speed: ``(B, O)`` obstacle speeds.
        contact: The contact distance to keep (obstacle radius + body + margin).

    Returns:
        ``(touch, holds_clear)``: ``(B, N, F, O)`` whether obstacle ``o`` comes within
        ``contact`` of AUV ``n`` run at the ``f``-th fraction of ``slow_speeds``, and
        ``(B, N, O)`` whether AUV ``n``'s capture point keeps ``contact`` off obstacle ``o``'s segment.
    """
    sx, sy, ux, uy, length, vmax = legs  # (B, N)
    fractions = np.asarray(config.moving_obstacles.crossing.slow_speeds, float)  # (F,)
    arrive = float(np.max(length / np.maximum(vmax * fractions.min(), 1e-9), initial=0.0))
    horizon = int(min(np.ceil(arrive) + 1.0, float(config.max_steps)))
    times = np.arange(horizon + 1, dtype=float)  # (T,)
    arc = np.minimum((vmax[..., None, None] * fractions[:, None]) * times, length[..., None, None])  # (B, N, F, T)
    auv_x, auv_y = sx[..., None, None] + arc * ux[..., None, None], sy[..., None, None] + arc * uy[..., None, None]
    ax, ay, ex, ey, phase, direction = patrol
    ob_x, ob_y = patrol_positions(ax, ay, ex, ey, phase, direction, speed, times)  # (B, O, T)
    # Relative positions (AUV minus obstacle), (B, N, F, O, T), and the step-wise closest approach.
    rx = auv_x[:, :, :, None, :] - ob_x[:, None, None]
    ry = auv_y[:, :, :, None, :] - ob_y[:, None, None]
    touch = np.asarray((chord_distances(rx, ry) <= contact).any(axis=-1))  # (B, N, F, O)
    gx, gy = sx + length * ux, sy + length * uy
    sdx, sdy = (ex - ax)[:, None], (ey - ay)[:, None]
    seg2 = np.maximum(sdx * sdx + sdy * sdy, 1e-12)
    t = np.clip(((gx[..., None] - ax[:, None]) * sdx + (gy[..., None] - ay[:, None]) * sdy) / seg2, 0.0, 1.0)
    holds_clear = np.hypot(gx[..., None] - ax[:, None] - t * sdx, gy[..., None] - ay[:, None] - t * sdy) > contact
    return touch, np.asarray(holds_clear)


def _clear_of_waiting_auvs(
    config: EnvConfig,
    legs: tuple[np.ndarray, ...],
    aim: np.ndarray,
    t_c: np.ndarray,
    patrol: tuple[np.ndarray, ...],
    speed: np.ndarray,
    contact: float,
) -> np.ndarray:
    """``(B, O)``: each obstacle keeps clear of every waiting AUV of :func:`init_crossing_obstacles`."""
    sx, sy, ux, uy, length, vmax = legs  # (B, N); vmax: the ground speed along the leg
    n = sx.shape[1]
    lead = config.moving_obstacles.crossing.wait_lead
    mine = aim[None, None, :] == np.arange(n)[None, :, None]  # (1, N, O)
    first = np.where(mine, t_c[:, None, :], np.inf).min(axis=-1)  # (B, N)
    last = np.where(mine, t_c[:, None, :], -np.inf).max(axis=-1)
    # It stops wait_lead steps of top speed short of the contact point, whatever the current.
    ahead = lead * config.auv.max_speed / np.maximum(vmax, 1e-9)
    stop = np.where(np.isfinite(first), np.maximum(first - ahead, 0.0), np.inf)
    wait = np.where(np.isfinite(first), last + lead - stop, 0.0)
    horizon = float(np.max(np.where(np.isfinite(stop), stop, 0.0) + wait + length / vmax, initial=0.0)) + 1.0
    horizon = min(horizon, float(config.max_steps))
    times = np.arange(0.0, horizon + 1e-9, 1.0 / _SUBSTEPS)
    moved = vmax[..., None] * (
        np.minimum(times, stop[..., None]) + np.maximum(times - stop[..., None] - wait[..., None], 0.0)
    )
    arc = np.minimum(moved, length[..., None])  # (B, N, T)
    auv_x, auv_y = sx[..., None] + arc * ux[..., None], sy[..., None] + arc * uy[..., None]
    ax, ay, ex, ey, phase, direction = patrol
    ob_x, ob_y = patrol_positions(ax, ay, ex, ey, phase, direction, speed, times)  # (B, O, T)
    gap = np.hypot(auv_x[:, :, None, :] - ob_x[:, None], auv_y[:, :, None, :] - ob_y[:, None])
    clear = (gap > contact).all(axis=(1, 3))
    # Once there, each AUV holds its capture point for the rest of the episode: the whole patrol
    # segment must keep clear of it.
    gx, gy = sx + length * ux, sy + length * uy
    dx, dy = (ex - ax)[:, None], (ey - ay)[:, None]
    seg2 = np.maximum(dx * dx + dy * dy, 1e-12)
    t = np.clip(((gx[..., None] - ax[:, None]) * dx + (gy[..., None] - ay[:, None]) * dy) / seg2, 0.0, 1.0)
    hold_gap = np.hypot(gx[..., None] - ax[:, None] - t * dx, gy[..., None] - ay[:, None] - t * dy)
    return clear & (hold_gap > contact).all(axis=1)
