"""Geometry of moving sources and walls for the BNWN planner (our additions, see ``BNWNPolicy``).

Stateless functions on ``(B, N, ...)`` arrays: the swept closest approach of
an AUV's candidate step to moving sources over a short horizon, the mirror
of predicted obstacles at the walls, and whether a pose keeps a turning
circle inside the walls.
"""

from __future__ import annotations

import numpy as np

__all__ = ["reflect_at_walls", "swept_distances", "turn_circle_fits"]


def swept_distances(
    ax: np.ndarray,
    ay: np.ndarray,
    dt: float,
    step_x: np.ndarray,
    step_y: np.ndarray,
    qx: np.ndarray,
    qy: np.ndarray,
    qvx: np.ndarray,
    qvy: np.ndarray,
    q_turn: np.ndarray,
    q_horizon: np.ndarray,
    horizon: int,
    walls: tuple[np.ndarray, ...] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Closest approach of the AUV (along its step) to every moving source, over the horizon.

    Our addition (``BNWNPolicy(swept_moving=True)``): within each step both move in a
    straight line, so the smallest distance over the step is the closest
    point of approach of the relative motion clamped to the step. Sampled
    at the step ends instead, a source at 12-15 per step (more than twice
    its diameter) slips between two samples, and a candidate that crosses
    its path mid-step scores as clear.

    With ``walls = (lo_x, hi_x, lo_y, hi_y, mask)`` (each ``(B, N, S)``), the
    masked sources are mirrored at those bounds as they would bounce off
    the walls (``reflect_walls``).

    Returns:
        ``(distance over the horizon, distance over the first step)``, each ``(B, N, K, S)``.
    """
    cos_w, sin_w = np.cos(q_turn * dt), np.sin(q_turn * dt)
    ox, oy, vx, vy = qx, qy, qvx, qvy
    # Relative position (AUV minus source) at the start of the interval.
    rx = ax[..., None, None] - qx[..., None, :]
    ry = ay[..., None, None] - qy[..., None, :]
    zero = np.zeros((*step_x.shape, 1))
    dist = first = np.full(np.broadcast_shapes(rx.shape, (*step_x.shape, 1)), np.inf)
    for h in range(1, horizon + 1):
        if h > 1:
            vx, vy = vx * cos_w - vy * sin_w, vx * sin_w + vy * cos_w
        ox, oy = ox + dt * vx, oy + dt * vy
        if walls is not None:
            ox, vx = reflect_at_walls(ox, vx, walls[0], walls[1], walls[4])
            oy, vy = reflect_at_walls(oy, vy, walls[2], walls[3], walls[4])
        nx = ax[..., None, None] + h * step_x[..., None] + zero - ox[..., None, :]
        ny = ay[..., None, None] + h * step_y[..., None] + zero - oy[..., None, :]
        ux, uy = nx - rx, ny - ry
        with np.errstate(invalid="ignore", divide="ignore"):
            s = np.clip(-(rx * ux + ry * uy) / np.maximum(ux * ux + uy * uy, 1e-12), 0.0, 1.0)
        d = np.hypot(rx + s * ux, ry + s * uy)
        d = np.where(h <= q_horizon[..., None, :], d, np.nan)
        dist = np.fmin(dist, d)
        if h == 1:
            first = d
        rx, ry = nx, ny
    return dist, first


def reflect_at_walls(
    x: np.ndarray, v: np.ndarray, lo: np.ndarray | float, hi: np.ndarray | float, mask: np.ndarray | bool
) -> tuple[np.ndarray, np.ndarray]:
    """Mirror predicted positions that crossed a wall back inside, and reverse that velocity component."""
    out = np.asarray(mask) & ((x < lo) | (x > hi))
    if not out.any():
        return x, v
    return np.where(out, np.where(x < lo, 2.0 * lo - x, 2.0 * hi - x), x), np.where(out, -v, v)


def turn_circle_fits(
    x: np.ndarray, y: np.ndarray, heading: np.ndarray, radius: float, wall: float, width: float, height: float
) -> np.ndarray:
    """Whether the left or the right turning circle of a pose lies at least ``wall`` inside the workspace."""
    fits = np.zeros(np.shape(x), bool)
    lo_x, hi_x, lo_y, hi_y = wall + radius, width - wall - radius, wall + radius, height - wall - radius
    for side in (1.0, -1.0):
        cx = x - side * radius * np.sin(heading)
        cy = y + side * radius * np.cos(heading)
        fits |= (cx >= lo_x) & (cx <= hi_x) & (cy >= lo_y) & (cy <= hi_y)
    return fits
