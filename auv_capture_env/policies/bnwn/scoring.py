"""The score stage: eq. 7 over every source and eq. 15 over the candidates, with our waiting and escape rules.

The candidate neurons come from the grid stage
(:class:`~auv_capture_env.policies.bnwn.neurons.Candidates`). Here they are
measured against the moving sources (the forecast obstacles, the teammates
and the wrecks: swept or sampled over ``lookahead`` steps), given their
pheromone and ranked (:func:`score`, in two passes with ``share_intent``),
and the capture point itself is checked against the moving obstacles
(:func:`landing_threatened`, ``landing_clearance``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.bnwn.dynamic_grid import GridParams, pheromone_from_gaps, select_neuron
from auv_capture_env.policies.bnwn.memory import Forecast, PlannerMemory, PlannerSetup
from auv_capture_env.policies.bnwn.motion import swept_distances
from auv_capture_env.policies.bnwn.neurons import Candidates
from auv_capture_env.policies.bnwn.params import BNWNParams

__all__ = ["Choice", "landing_threatened", "moving_gaps", "score", "sources"]


@dataclass(frozen=True)
class Choice:
    """The score stage's part of the decision: eq. 7's ``X`` and the neuron chosen by eq. 15."""

    pheromone: np.ndarray  # (B, N, K) X of each candidate
    valid: np.ndarray  # (B, N, K) candidates that could be chosen
    chosen: np.ndarray  # (B, N) index of Z_n among the candidates
    any_valid: np.ndarray  # (B, N) some candidate could be chosen


def sources(params: BNWNParams, forecast: Forecast, dangerous: np.ndarray) -> Forecast:
    """The forecast obstacles that are eq. 7 sources: all, or with ``repel_moving="dangerous"`` those DJ flagged."""
    if params.repel_moving != "dangerous":
        return forecast
    # The paper's sources: only the moving obstacles DJ judged dangerous.
    return dataclasses.replace(
        forecast, x=np.where(dangerous, forecast.x, np.nan), y=np.where(dangerous, forecast.y, np.nan)
    )


def score(
    setup: PlannerSetup,
    memory: PlannerMemory,
    view: TeamView,
    cand: Candidates,
    obstacles: Forecast,
    landing: np.ndarray,
    active: np.ndarray,
) -> tuple[PlannerMemory, Choice]:
    """Eq. 7 and eq. 15 over the candidates, every AUV; ``obstacles`` are the moving sources (:func:`sources`).

    With ``share_intent`` (ours) teammates tell each other where they are
    about to go: a second pass re-decides knowing the choices of the
    teammates before each AUV in agent order, so two AUVs no longer dodge
    into the same spot (``landing`` AUVs announce their capture point).
    Chasing a moving point, an AUV that waited ``max_wait`` steps takes the
    best other neuron (:func:`_stop_waiting`).
    """
    params = setup.params
    n = view.x.shape[1]
    choice = _score_pass(params, setup.grid, memory.dangerous, view, cand, obstacles, None)
    if params.share_intent and n > 1:
        intent_x = np.take_along_axis(cand.reach_x, choice.chosen[..., None], axis=-1)[..., 0]
        intent_y = np.take_along_axis(cand.reach_y, choice.chosen[..., None], axis=-1)[..., 0]
        intent_x = np.where(landing, view.point_x, np.where(active, intent_x, view.x))
        intent_y = np.where(landing, view.point_y, np.where(active, intent_y, view.y))
        choice = _score_pass(params, setup.grid, memory.dangerous, view, cand, obstacles, (intent_x, intent_y))
    if memory.moving_aim:
        memory, chosen = _stop_waiting(params, memory, active, landing, cand.hold, choice)
        choice = dataclasses.replace(choice, chosen=chosen)
    return memory, choice


def _stop_waiting(
    params: BNWNParams,
    memory: PlannerMemory,
    active: np.ndarray,
    landing: np.ndarray,
    hold: np.ndarray,
    choice: Choice,
) -> tuple[PlannerMemory, np.ndarray]:
    """Chasing a moving point, an AUV that has waited ``max_wait`` steps takes the best other valid neuron.

    Teammates keeping pace with a moving point are moving sources, so the
    centre neuron (waiting) stays on offer near them; a turn-limited AUV
    that stops cannot turn, and one whose point has moved off beside or
    behind it would wait for ever. Waiting for an obstacle DJ flags, and
    landing, are left alone.
    """
    valid, chosen = choice.valid, choice.chosen
    hold = np.broadcast_to(hold, valid.shape)
    waits = np.take_along_axis(hold, chosen[..., None], axis=-1)[..., 0] & active & ~landing
    waited = np.where(waits, memory.waited + 1, 0)
    others = valid & ~hold
    swap = (waited > params.max_wait) & ~memory.dangerous.any(axis=-1) & others.any(axis=-1)
    best = np.argmax(np.where(others, choice.pheromone, -np.inf), axis=-1)
    waited = np.where(swap, 0, waited)
    return dataclasses.replace(memory, waited=waited), np.where(swap, best, chosen)


def _score_pass(
    params: BNWNParams,
    grid: GridParams,
    dangerous: np.ndarray,
    view: TeamView,
    cand: Candidates,
    obstacles: Forecast,
    intent: tuple[np.ndarray, np.ndarray] | None,
) -> Choice:
    """One pass of eq. 7 and eq. 15; ``intent`` the announced next positions of the teammates (``None``: first pass)."""
    hold = cand.hold
    gap_moving, phys_moving, mobile = moving_gaps(params, view, obstacles, cand.reach_x, cand.reach_y, intent)
    gap = np.concatenate([cand.gap_static, gap_moving], axis=-1)
    phys_gap = np.concatenate([cand.phys_static, phys_moving], axis=-1)
    x_val, pruned = pheromone_from_gaps(cand.d_ij, gap, grid)
    if params.turn_weight > 0:
        # Eq. 15 combines "min D_ij" with "min chi" (the neuron's angle off the grid's axis); we
        # weigh in the heading change the neuron asks for, so that near-ties do not make the AUV
        # weave step after step (which also sweeps its sonar cone off what it was tracking).
        x_val = x_val - params.turn_weight * cand.turn
    blocked = (np.where(np.isfinite(phys_gap), phys_gap, np.inf) <= 0.0).any(axis=-1)
    # The centre neuron (stay put) is for waiting out a moving obstacle or a moving teammate
    # only: with static obstacles (or teammates holding their points) alone, eq. 9's flat
    # repulsion band would otherwise make it a trap.
    mobile_gap = np.where(np.isfinite(gap_moving) & mobile, gap_moving, np.inf)
    moving_gap = mobile_gap.min(axis=-1, initial=np.inf)
    threatened = (np.where(hold, np.inf, moving_gap) < grid.d_max).any(axis=-1, keepdims=True)
    if not params.hold_on_threat:
        threatened = np.zeros_like(threatened)
    # DJ's danger offers the centre neuron (waiting) too: the paper's mechanism.
    threatened = threatened | np.asarray(dangerous.any(axis=-1))[..., None]
    valid = cand.inside & cand.in_ws & ~pruned & (~hold | threatened)
    # Escape (ours): when every neuron is inside some influence disk, eq. 7 cannot rank them
    # (all carry the same capped repulsion), and when a moving obstacle or teammate is about
    # to reach every allowed neuron, waiting or pressing on is worse than getting away; in
    # both cases take the neuron with the most clearance instead.
    best_moving = np.where(valid, moving_gap, -np.inf).max(axis=-1, keepdims=True)
    fallback = ~valid.any(axis=-1, keepdims=True) | (best_moving < 0.5 * grid.d_max)
    clearance = np.where(np.isfinite(gap), gap, np.inf).min(axis=-1, initial=np.inf)
    # Waiting stays reserved for moving threats here too: in a pocket of static influence
    # disks the centre often has the most clearance, and holding there would never end.
    escape_ok = cand.inside & cand.in_ws & ~blocked & (~hold | threatened)
    x_val = np.where(fallback, np.where(escape_ok, np.minimum(clearance, 1e6), -np.inf), x_val)
    valid = np.where(fallback, escape_ok, valid)
    chosen, any_valid = select_neuron(x_val, valid, cand.chi, cand.d_ij)
    return Choice(x_val, valid, chosen, any_valid)


def moving_gaps(
    params: BNWNParams,
    view: TeamView,
    obstacles: Forecast,
    reach_x: np.ndarray,
    reach_y: np.ndarray,
    intent: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Candidate-to-moving-source distances: ``(D_bj, to the surface, mobile)``, ``(B, N, K, O + N)``.

    Sources: the moving obstacles of ``obstacles`` (in view, or
    dead-reckoned), the live teammates and the wrecks. Moving sources are
    extrapolated at their velocity (a moving obstacle's from its track, a
    teammate's from its heading, speed and the current it measures, or its
    announced step with ``intent``), and so is the AUV along its step, over
    ``lookahead`` steps; the smallest gap counts. ``mobile`` marks the
    sources that move over ground (only these make waiting worthwhile).
    """
    cfg = view.config
    b_size, n = view.x.shape
    body = cfg.auv.body_radius
    # Moving sources: the obstacles (as forecast, computed once per step), live teammates and wrecks.
    mx, my, mr, mvx, mvy, m_turn = obstacles.x, obstacles.y, obstacles.reach, obstacles.vx, obstacles.vy, obstacles.turn
    tx = np.broadcast_to(view.x[:, None, :], (b_size, n, n)).copy()
    ty = np.broadcast_to(view.y[:, None, :], (b_size, n, n)).copy()
    eye = np.broadcast_to(np.eye(n, dtype=bool)[None], tx.shape)
    tx[eye] = np.nan
    ty[eye] = np.nan
    alive = view.alive[:, None, :]
    tvx = np.broadcast_to(
        np.where(view.alive, view.speed * np.cos(view.heading) + view.current_u, 0.0)[:, None, :], tx.shape
    )
    tvy = np.broadcast_to(
        np.where(view.alive, view.speed * np.sin(view.heading) + view.current_v, 0.0)[:, None, :], tx.shape
    )
    if intent is not None:
        # Teammates earlier in agent order move to where they said they would.
        before = np.broadcast_to(np.tril(np.ones((n, n), dtype=bool), k=-1)[None], tx.shape)
        ivx = np.broadcast_to(((intent[0] - view.x) / view.config.dt)[:, None, :], tx.shape)
        ivy = np.broadcast_to(((intent[1] - view.y) / view.config.dt)[:, None, :], tx.shape)
        tvx = np.where(before, ivx, tvx)
        tvy = np.where(before, ivy, tvy)
    qx = np.concatenate([mx, tx], axis=-1)
    qy = np.concatenate([my, ty], axis=-1)
    qvx = np.concatenate([mvx, tvx], axis=-1)
    qvy = np.concatenate([mvy, tvy], axis=-1)
    q_turn = np.concatenate([m_turn, np.zeros(tx.shape)], axis=-1)
    # Teammates steer themselves too: extrapolated over teammate_lookahead steps only.
    q_horizon = np.concatenate(
        [np.full(mx.shape, params.lookahead), np.full(tx.shape, params.teammate_lookahead)], axis=-1
    )
    q_rho = np.concatenate(
        [
            mr + params.moving_margin,
            np.broadcast_to(np.where(alive, params.teammate_radius, 2 * body + 1.0), tx.shape),
        ],
        axis=-1,
    )
    q_phys = np.concatenate([mr, np.full(tx.shape, 2 * body)], axis=-1)
    step_x = reach_x - view.x[..., None]
    step_y = reach_y - view.y[..., None]
    dt = cfg.dt
    horizon = params.lookahead if params.predict_moving else 1
    if params.swept_moving:
        walls = None
        if params.reflect_walls:
            ws = cfg.workspace
            q_r = q_phys - body  # the obstacles' radii (teammates are not reflected)
            is_obstacle = np.concatenate([np.ones(mx.shape, bool), np.zeros(tx.shape, bool)], axis=-1)
            walls = (q_r, ws.width - q_r, q_r, ws.height - q_r, is_obstacle)
        dist, phys_moving = swept_distances(
            view.x, view.y, dt, step_x, step_y, qx, qy, qvx, qvy, q_turn, q_horizon, horizon, walls
        )
        phys_moving = phys_moving - q_phys[..., None, :]
    else:
        # Sampled at the step ends, plus half a step in first: two paths that cross mid-step
        # meet there, not at the step's end.
        half = np.hypot(
            view.x[..., None, None] + 0.5 * step_x[..., None] - (qx + 0.5 * dt * qvx)[..., None, :],
            view.y[..., None, None] + 0.5 * step_y[..., None] - (qy + 0.5 * dt * qvy)[..., None, :],
        )
        dist = half
        ox, oy = qx, qy
        cos_w, sin_w = np.cos(q_turn * dt), np.sin(q_turn * dt)
        vx, vy = qvx, qvy
        for h in range(1, horizon + 1):
            px = view.x[..., None, None] + h * step_x[..., None]
            py = view.y[..., None, None] + h * step_y[..., None]
            if h > 1:
                vx, vy = vx * cos_w - vy * sin_w, vx * sin_w + vy * cos_w
            ox, oy = ox + dt * vx, oy + dt * vy
            d = np.hypot(px - ox[..., None, :], py - oy[..., None, :])
            d = np.where(h <= q_horizon[..., None, :], d, np.nan)
            dist = np.fmin(dist, d)
            if h == 1:
                phys_moving = np.fmin(d, half) - q_phys[..., None, :]
    # A teammate holding its point does not move over ground.
    mobile = np.concatenate([np.ones(mx.shape, bool), np.hypot(tvx, tvy) > 0.5 * cfg.dt], axis=-1)[..., None, :]
    return dist - q_rho[..., None, :], phys_moving, mobile


def landing_threatened(params: BNWNParams, view: TeamView, obstacles: Forecast) -> np.ndarray:
    """``(B, N)``: a moving obstacle is predicted within ``landing_clearance`` of the capture point."""
    _, phys, _ = moving_gaps(params, view, obstacles, view.point_x[..., None], view.point_y[..., None])
    m = obstacles.x.shape[-1]  # the moving obstacles come first among the sources
    gap = np.where(np.isfinite(phys[..., 0, :m]), phys[..., 0, :m], np.inf)
    return gap.min(axis=-1, initial=np.inf) < params.landing_clearance
