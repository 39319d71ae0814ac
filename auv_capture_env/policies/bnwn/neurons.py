"""The grid stage: the dynamic grid's candidate neurons and what each would do for the AUV.

:func:`grid_stage` builds each AUV's ellipse and lattice toward its red node
(:mod:`~auv_capture_env.policies.bnwn.dynamic_grid`, with DJ's ``v_b``) and
measures, once per step, everything about the candidates that does not
depend on the teammates' announced steps: where each really takes the
turn-limited AUV, its distance to the red node and to the static obstacles,
whether it stays inside the walls (:class:`Candidates`). The scoring stage
reads them in both of its passes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.bnwn.command import velocity_for
from auv_capture_env.policies.bnwn.dj import Danger
from auv_capture_env.policies.bnwn.dynamic_grid import Ellipse, ellipse, neuron_lattice
from auv_capture_env.policies.bnwn.memory import PlannerMemory, PlannerSetup, Route
from auv_capture_env.policies.bnwn.motion import turn_circle_fits
from auv_capture_env.policies.bnwn.params import BNWNParams

__all__ = ["Candidates", "approach_distance", "grid_stage", "reach", "static_gaps"]


@dataclass(frozen=True)
class Candidates:
    """This step's candidate neurons and the facts both scoring passes share (``(B, N, K, ...)``)."""

    ellipse: Ellipse  # each AUV's boundary ellipse (eq. 16-25)
    x: np.ndarray  # (B, N, K) the neurons
    y: np.ndarray  # (B, N, K)
    hold: np.ndarray  # (K,) the centre neuron (waiting)
    reach_x: np.ndarray  # (B, N, K) where the AUV gets to by heading for the neuron
    reach_y: np.ndarray  # (B, N, K)
    inside: np.ndarray  # (B, N, K) inside the zoomed ellipse
    in_ws: np.ndarray  # (B, N, K) reach inside the workspace
    chi: np.ndarray  # (B, N, K) angle off the grid's axis
    d_ij: np.ndarray  # (B, N, K) distance to the red node (turn-limited on the final approach)
    turn: np.ndarray  # (B, N, K) heading change asked for
    gap_static: np.ndarray  # (B, N, K, M) to the static influence boundaries
    phys_static: np.ndarray  # (B, N, K, M) to the static surfaces


def grid_stage(
    setup: PlannerSetup, memory: PlannerMemory, view: TeamView, route: Route, danger: Danger, active: np.ndarray
) -> Candidates:
    """The ellipse toward the red node with steps ``tau, kappa`` from ``v_b``, its neurons, and their facts."""
    params, grid = setup.params, setup.grid
    cfg = view.config
    red_x, red_y = route.red_x, route.red_y
    ell = ellipse(view.x, view.y, red_x, red_y, danger.v_b, grid)
    nx, ny, lat_m, lat_n, inside = neuron_lattice(view.x, view.y, ell, grid)
    # Where each candidate can really take the AUV in one step (turn-limited), and beyond.
    reach_x, reach_y, reach_heading = reach(params, view, nx, ny)
    chi = np.abs(
        np.angle(np.exp(1j * (np.arctan2(ny - view.y[..., None], nx - view.x[..., None]) - ell.theta[..., None])))
    )
    chi = np.where(np.hypot(nx - view.x[..., None], ny - view.y[..., None]) > 1e-9, chi, np.pi)
    # Chasing a moving point, every node may end up beside or behind the AUV: rank neurons by the
    # turn-limited path (kinematic_approach) on every leg then, not only on the last one.
    approach_leg = route.last_leg | (active & memory.moving_aim)
    ws = cfg.workspace
    wall = cfg.auv.body_radius + 0.5
    in_ws = (reach_x >= wall) & (reach_x <= ws.width - wall) & (reach_y >= wall) & (reach_y <= ws.height - wall)
    if params.wall_guard:
        # Ours: a turn-limited AUV that faces a wall too closely can neither stop turning nor
        # turn away, and waits there for ever. Keep it where one of its two turning circles
        # still fits inside the walls, once it has got there (the starts near the corners
        # need not be such poses).
        big_r = cfg.auv.turn_radius
        safe_now = turn_circle_fits(view.x, view.y, view.heading, big_r, wall, ws.width, ws.height)
        safe_next = turn_circle_fits(reach_x, reach_y, reach_heading, big_r, wall, ws.width, ws.height)
        in_ws &= safe_next | ~safe_now[..., None]
    gap_static, phys_static = static_gaps(params, memory.static_rho, view, reach_x, reach_y)
    d_ij = np.hypot(reach_x - red_x[..., None], reach_y - red_y[..., None])
    if params.kinematic_approach:
        d_ij = approach_distance(view, reach_x, reach_y, reach_heading, red_x, red_y, d_ij, approach_leg)
    turn = np.abs(np.angle(np.exp(1j * (reach_heading - view.heading[..., None]))))
    hold = (lat_m == 0) & (lat_n == 0)
    return Candidates(
        ell, nx, ny, hold, reach_x, reach_y, inside, in_ws, chi, d_ij, turn, gap_static, phys_static
    )  # fmt: skip


def reach(
    params: BNWNParams, view: TeamView, nx: np.ndarray, ny: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ground position after one step toward each candidate, and the heading there (``(B, N, K)`` each).

    Our addition: the paper's lattice assumes the AUV can move to any
    neighbour; a vehicle with a turning radius in a current cannot, so
    every candidate is scored where the AUV would actually get to: the
    water velocity it would command for that candidate (VVS or not, as
    configured), its heading turned at most ``speed dt / R``, plus the
    measured current.
    """
    cfg = view.config
    dx, dy = nx - view.x[..., None], ny - view.y[..., None]
    cu, cv = view.current_u[..., None], view.current_v[..., None]
    vx, vy, _ = velocity_for(params, cfg, dx, dy, cu, cv)
    speed = np.minimum(np.hypot(vx, vy), cfg.auv.max_speed)
    max_turn = speed * cfg.dt / cfg.auv.turn_radius
    error = np.angle(np.exp(1j * (np.arctan2(vy, vx) - view.heading[..., None])))
    heading = view.heading[..., None] + np.clip(error, -max_turn, max_turn)
    return (
        view.x[..., None] + (speed * np.cos(heading) + cu) * cfg.dt,
        view.y[..., None] + (speed * np.sin(heading) + cv) * cfg.dt,
        heading,
    )


def approach_distance(
    view: TeamView,
    reach_x: np.ndarray,
    reach_y: np.ndarray,
    heading: np.ndarray,
    red_x: np.ndarray,
    red_y: np.ndarray,
    d_ij: np.ndarray,
    last_leg: np.ndarray,
) -> np.ndarray:
    """``D_ij`` on the final approach, counted along the path a turn-limited AUV must fly.

    Our addition. Near its capture point (within ``4 R`` on the last leg)
    an AUV pointing the wrong way cannot reach it by turning on the spot:
    the straight-line distance of eq. 7 then ranks best the neurons that
    circle the point forever. Here a neuron's distance is the straight
    distance plus the arc ``R |bearing error|`` needed to face the point
    from the pose the AUV would have there, plus a full loop ``2 pi R``
    when the point lies inside that pose's turning circle.
    """
    big_r = view.config.auv.turn_radius
    gx, gy = red_x[..., None] - reach_x, red_y[..., None] - reach_y
    bearing = np.angle(np.exp(1j * (np.arctan2(gy, gx) - heading)))
    side = np.where(bearing >= 0, 1.0, -1.0)
    cx = reach_x - side * big_r * np.sin(heading)
    cy = reach_y + side * big_r * np.cos(heading)
    inside = np.hypot(red_x[..., None] - cx, red_y[..., None] - cy) < big_r
    cost = d_ij + big_r * np.abs(bearing) + np.where(inside, 2.0 * np.pi * big_r, 0.0)
    near = last_leg[..., None] & (np.hypot(red_x - view.x, red_y - view.y)[..., None] < 4.0 * big_r)
    return np.where(near, cost, d_ij)


def static_gaps(
    params: BNWNParams, static_rho: np.ndarray, view: TeamView, reach_x: np.ndarray, reach_y: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Candidate-to-static-obstacle distances: to the influence boundary (``D_bj``) and to the surface.

    Both ``(B, N, K, M)``; the influence radius ``static_rho`` ``(B, N, M)``
    comes from the planning-time division. The AUV is carried on along its
    step for ``static_lookahead`` steps and the smallest distance counts.
    """
    cfg = view.config
    b_size, n = view.x.shape
    body = cfg.auv.body_radius
    m = view.static_x.shape[1]
    rho_static = static_rho if params.repel_green else np.where(static_rho > 0, static_rho, np.nan)
    sx = np.broadcast_to(view.static_x[:, None, :], (b_size, n, m))
    sy = np.broadcast_to(view.static_y[:, None, :], (b_size, n, m))
    centre = np.hypot(reach_x[..., None] - sx[..., None, :], reach_y[..., None] - sy[..., None, :])
    phys_static = centre - (view.static_r[:, None, None, :] + body)
    # The AUV carried on along the step for static_lookahead steps (a hold the turn limit
    # cannot keep drifts with the current; a step toward an obstacle keeps closing on it).
    for h in range(2, params.static_lookahead + 1):
        fx = view.x[..., None] + h * (reach_x - view.x[..., None])
        fy = view.y[..., None] + h * (reach_y - view.y[..., None])
        centre = np.fmin(centre, np.hypot(fx[..., None] - sx[..., None, :], fy[..., None] - sy[..., None, :]))
    return centre - rho_static[..., None, :], phys_static
