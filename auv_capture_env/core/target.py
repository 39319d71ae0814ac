"""Target motion models.

=================  ============================================================
motion             behaviour
=================  ============================================================
static             stays at its position (the paper's setting)
constant_velocity  straight line at ``speed``, reflected at walls and obstacles
random_walk        heading perturbed by ``turn_std`` each step, reflected
evasive            flees the live AUVs within ``flee_radius`` at up to ``speed``
=================  ============================================================

The evasive target moves only while some live AUV is within ``flee_radius``
(otherwise it stays put) and then moves ``speed * dt`` per step in a direction
set by ``target.evasion`` (our rules; the paper's target is static):

=========  ====================================================================
evasion    flight direction
=========  ====================================================================
weighted   away from the sum of ``(target - auv) / |target - auv|^2`` over the
           AUVs within ``flee_radius``, plus a wall repulsion growing linearly
           inside ``flee_radius`` of a wall (the rule since v0, the default)
nearest    straight away from the nearest live AUV
centroid   away from the centroid of the live AUVs within ``flee_radius``
           (away from the nearest one if the centroid is on the target)
gap        toward the bisector of the largest angular gap between the
           bearings, seen from the target, of every live AUV (with one AUV:
           straight away from it); the smarter evader, which runs for the
           escape direction the pursuers have left open
=========  ====================================================================

For ``nearest``, ``centroid`` and ``gap`` that unit direction ``u`` is then
steered (:func:`flee_direction`): each wall within ``flee_radius / 2`` adds
its inward normal weighted by ``1 - distance / (flee_radius / 2)``, and each
static obstacle whose surface is within ``flee_radius / 4`` and that ``u``
heads toward takes off the part of ``u`` pointing at its centre, weighted
the same way, so that the target slides along it instead of ramming it.

Every model keeps the target inside the workspace and out of the static
obstacles (inflated by the target's radius): a move that would end inside one
is pushed back onto its boundary and the heading is mirrored about the
boundary normal; a target wedged where no push frees it stays where it was. The
target does not interact with moving obstacles.
"""

from __future__ import annotations

import numpy as np

from auv_capture_env.core.params import TargetParams, WorkspaceParams
from auv_capture_env.core.random import RandomSource
from auv_capture_env.core.state import StaticObstacleState, TargetState

__all__ = ["advance_target", "flee_direction", "init_target"]


def init_target(params: TargetParams, workspace: WorkspaceParams, rng: RandomSource, batch_size: int) -> TargetState:
    """Initial target state of B worlds."""
    if params.position is None:
        x = rng.uniform(0.25, 0.75, size=batch_size) * workspace.width
        y = rng.uniform(0.25, 0.75, size=batch_size) * workspace.height
    else:
        x = np.full(batch_size, float(params.position[0]))
        y = np.full(batch_size, float(params.position[1]))
    heading = (
        rng.uniform(-np.pi, np.pi, size=batch_size)
        if params.heading is None
        else np.full(batch_size, float(params.heading))
    )
    return TargetState(
        x=x, y=y, heading=heading, vx=np.zeros(batch_size), vy=np.zeros(batch_size), distance=np.zeros(batch_size)
    )


def _push_out_of_obstacles(
    x: np.ndarray, y: np.ndarray, heading: np.ndarray, obstacles: StaticObstacleState, radius: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if obstacles.x.shape[1] == 0:
        return x, y, heading
    dx = x[:, None] - obstacles.x
    dy = y[:, None] - obstacles.y
    dist = np.maximum(np.hypot(dx, dy), 1e-9)
    depth = obstacles.radius + radius - dist  # (B, M), > 0 inside
    deepest = np.argmax(depth, axis=1)
    rows = np.arange(x.shape[0])
    inside = depth[rows, deepest] > 0
    if not inside.any():
        return x, y, heading
    nx = dx[rows, deepest] / dist[rows, deepest]
    ny = dy[rows, deepest] / dist[rows, deepest]
    push = np.where(inside, depth[rows, deepest], 0.0)
    # Mirror the heading about the boundary tangent so that motion leaves the obstacle.
    hx, hy = np.cos(heading), np.sin(heading)
    dot = hx * nx + hy * ny
    mirrored = np.arctan2(hy - 2 * dot * ny, hx - 2 * dot * nx)
    heading = np.where(inside & (dot < 0), mirrored, heading)
    return x + push * nx, y + push * ny, heading


def _inside_any(x: np.ndarray, y: np.ndarray, obstacles: StaticObstacleState, radius: float) -> np.ndarray:
    if obstacles.x.shape[1] == 0:
        return np.zeros(x.shape, dtype=bool)
    d = np.hypot(x[:, None] - obstacles.x, y[:, None] - obstacles.y)
    return (d < obstacles.radius + radius - 1e-9).any(axis=1)


def advance_target(
    target: TargetState,
    params: TargetParams,
    workspace: WorkspaceParams,
    obstacles: StaticObstacleState,
    auv_x: np.ndarray,
    auv_y: np.ndarray,
    auv_alive: np.ndarray,
    rng: RandomSource,
    dt: float,
) -> None:
    """Advance the target of every world by one step, in place.

    Args:
        target: Target state (updated in place).
        params: Target parameters.
        workspace: Workspace size.
        obstacles: Static obstacles the target keeps out of.
        auv_x: ``(B, N)`` AUV x (the evasive target flees them).
        auv_y: ``(B, N)`` AUV y.
        auv_alive: ``(B, N)`` live AUVs.
        rng: The env's generator.
        dt: Time step.
    """
    if params.motion == "static":
        return
    x0, y0 = target.x.copy(), target.y.copy()
    heading = target.heading
    step = np.full_like(x0, params.speed * dt)
    if params.motion == "random_walk":
        heading = heading + rng.normal(0.0, params.turn_std, size=heading.shape)
    elif params.motion == "evasive" and params.evasion != "weighted":
        fx, fy, threatened = flee_direction(
            params.evasion, x0, y0, auv_x, auv_y, auv_alive, params.flee_radius, workspace, obstacles, params.radius
        )
        heading = np.where(threatened, np.arctan2(fy, fx), heading)
        step = np.where(threatened, step, 0.0)
    elif params.motion == "evasive":
        dx = x0[:, None] - auv_x
        dy = y0[:, None] - auv_y
        d2 = np.maximum(dx * dx + dy * dy, 1e-9)
        near = auv_alive & (d2 < params.flee_radius**2)
        # Flee the inverse-square-weighted sum of the threats; walls repel too so
        # that the target does not pin itself into a corner.
        fx = (np.where(near, dx / d2, 0.0)).sum(axis=1)
        fy = (np.where(near, dy / d2, 0.0)).sum(axis=1)
        margin = params.flee_radius
        fx += np.maximum(margin - x0, 0) / margin**2 - np.maximum(x0 - (workspace.width - margin), 0) / margin**2
        fy += np.maximum(margin - y0, 0) / margin**2 - np.maximum(y0 - (workspace.height - margin), 0) / margin**2
        threatened = near.any(axis=1)
        heading = np.where(threatened, np.arctan2(fy, fx), heading)
        step = np.where(threatened, step, 0.0)
    x = x0 + step * np.cos(heading)
    y = y0 + step * np.sin(heading)
    r = params.radius
    lo_x, hi_x, lo_y, hi_y = r, workspace.width - r, r, workspace.height - r
    heading = np.where((x < lo_x) | (x > hi_x), np.pi - heading, heading)
    heading = np.where((y < lo_y) | (y > hi_y), -heading, heading)
    for _ in range(4):  # overlapping obstacles can need more than one push
        x = np.clip(x, lo_x, hi_x)
        y = np.clip(y, lo_y, hi_y)
        x, y, heading = _push_out_of_obstacles(x, y, heading, obstacles, r)
    # Wedged between obstacles and walls: stay put (the old position was valid).
    bad = _inside_any(x, y, obstacles, r) | (x < lo_x) | (x > hi_x) | (y < lo_y) | (y > hi_y)
    target.x[...] = np.where(bad, x0, x)
    target.y[...] = np.where(bad, y0, y)
    target.heading[...] = (heading + np.pi) % (2 * np.pi) - np.pi
    target.vx[...] = (target.x - x0) / dt
    target.vy[...] = (target.y - y0) / dt
    target.distance += np.hypot(target.x - x0, target.y - y0)


def flee_direction(
    evasion: str,
    x: np.ndarray,
    y: np.ndarray,
    auv_x: np.ndarray,
    auv_y: np.ndarray,
    auv_alive: np.ndarray,
    flee_radius: float,
    workspace: WorkspaceParams,
    obstacles: StaticObstacleState,
    radius: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Flight direction of an evasive target under the ``nearest``, ``centroid`` or ``gap`` rule.

    The rules are in the module docstring (``weighted`` is computed in
    :func:`advance_target` itself and is not handled here).

    Args:
        evasion: ``nearest``, ``centroid`` or ``gap``.
        x: ``(B,)`` target x.
        y: ``(B,)`` target y.
        auv_x: ``(B, N)`` AUV x.
        auv_y: ``(B, N)`` AUV y.
        auv_alive: ``(B, N)`` live AUVs (the wrecks are not pursuers).
        flee_radius: The target flees while some live AUV is closer than this.
        workspace: Workspace size (walls).
        obstacles: Static obstacles ``(B, M)`` to steer clear of.
        radius: The target's body radius (obstacle surfaces are measured from it).

    Returns:
        ``(fx, fy, threatened)``, each ``(B,)``: the direction (not normalised
        after steering; only its angle matters) and whether any live AUV is
        within ``flee_radius`` (the target moves only then).
    """
    if evasion not in ("nearest", "centroid", "gap"):
        raise ValueError(f"evasion must be 'nearest', 'centroid' or 'gap' here, got {evasion!r}")
    dx = x[:, None] - auv_x  # from each AUV to the target
    dy = y[:, None] - auv_y
    d2 = dx * dx + dy * dy
    near = auv_alive & (d2 < flee_radius**2)
    threatened = near.any(axis=1)
    rows = np.arange(x.shape[0])
    nearest = np.argmin(np.where(auv_alive, d2, np.inf), axis=1)
    ux, uy = dx[rows, nearest], dy[rows, nearest]
    if evasion == "centroid":
        count = np.maximum(near.sum(axis=1), 1)
        cx = np.where(near, auv_x, 0.0).sum(axis=1) / count
        cy = np.where(near, auv_y, 0.0).sum(axis=1) / count
        away_x, away_y = x - cx, y - cy
        usable = np.hypot(away_x, away_y) > 1e-9
        ux, uy = np.where(usable, away_x, ux), np.where(usable, away_y, uy)
    elif evasion == "gap":
        bearing = np.where(auv_alive, np.arctan2(-dy, -dx), np.inf)  # of each AUV, seen from the target
        ordered = np.sort(bearing, axis=1)
        count = auv_alive.sum(axis=1)
        n = ordered.shape[1]
        j = np.arange(n)[None, :]
        following = np.where(j + 1 < count[:, None], np.minimum(j + 1, n - 1), 0)
        nxt = np.take_along_axis(ordered, following, axis=1)
        nxt = np.where(j + 1 < count[:, None], nxt, nxt + 2 * np.pi)
        gap = np.where(j < count[:, None], nxt - np.where(np.isfinite(ordered), ordered, 0.0), -np.inf)
        best = np.argmax(gap, axis=1)
        has_any = count > 0
        mid = np.where(has_any, ordered[rows, best], 0.0) + 0.5 * np.where(has_any, gap[rows, best], 0.0)
        ux = np.where(has_any, np.cos(mid), ux)
        uy = np.where(has_any, np.sin(mid), uy)
    norm = np.maximum(np.hypot(ux, uy), 1e-12)
    ux, uy = ux / norm, uy / norm
    # Walls: inward normals, weighted linearly inside half the flee radius.
    margin = 0.5 * flee_radius
    fx = ux + np.clip(1.0 - x / margin, 0.0, 1.0) - np.clip(1.0 - (workspace.width - x) / margin, 0.0, 1.0)
    fy = uy + np.clip(1.0 - y / margin, 0.0, 1.0) - np.clip(1.0 - (workspace.height - y) / margin, 0.0, 1.0)
    if obstacles.x.shape[1]:
        ox, oy = obstacles.x - x[:, None], obstacles.y - y[:, None]  # toward each centre
        dist = np.maximum(np.hypot(ox, oy), 1e-9)
        nx, ny = ox / dist, oy / dist
        surface = dist - obstacles.radius - radius
        weight = np.clip(1.0 - surface / (0.25 * flee_radius), 0.0, 1.0)
        toward = np.maximum(ux[:, None] * nx + uy[:, None] * ny, 0.0)
        fx = fx - (weight * toward * nx).sum(axis=1)
        fy = fy - (weight * toward * ny).sum(axis=1)
    return fx, fy, threatened
