"""Target motion models.

=================  ============================================================
motion             behaviour
=================  ============================================================
static             stays at its position (the paper's setting)
constant_velocity  straight line at ``speed``, reflected at walls and obstacles
random_walk        heading perturbed by ``turn_std`` each step, reflected
evasive            flees the live AUVs within ``flee_radius`` at up to ``speed``
=================  ============================================================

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

__all__ = ["advance_target", "init_target"]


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
    return TargetState(x=x, y=y, heading=heading, vx=np.zeros(batch_size), vy=np.zeros(batch_size))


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
