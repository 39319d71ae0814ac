"""Geometry of a config before any episode: start poses, layout checks, reachability.

* :func:`start_poses`: the AUVs' start poses, given or default.
* :func:`check_layout`: the world must be usable: starts and capture points
  inside the workspace, a sensible occupy distance, hand-placed obstacles off
  the starts, the capture points and the target (a clear
  :class:`~auv_capture_env.core.coerce.ConfigError` naming the key otherwise).
* :func:`reachable`: whether each AUV can reach its capture point around the
  static obstacles (a flood fill of free space on an occupancy raster), used
  to reject unsolvable random layouts.
"""

from __future__ import annotations

import math

import numpy as np

from auv_capture_env.core.coerce import ConfigError
from auv_capture_env.core.params import EnvConfig

__all__ = ["MAX_RASTER_SIDE", "capture_point_positions", "check_layout", "reachable", "start_poses"]

MAX_RASTER_SIDE = 1024
"""Most cells along a side of the reachability raster (chosen: a few MB per world whatever the workspace)."""


def start_poses(config: EnvConfig) -> np.ndarray:
    """Start poses ``(N, 3)`` ``(x, y, heading)``: ``auv.starts``, or the default.

    The default puts AUVs near the corners first, facing the target, in the
    order of the paper's Table 3 chains (AUV 1 bottom-left, AUV 2 top-right,
    AUV 3 bottom-right, AUV 4 top-left), then spreads further AUVs evenly
    along the walls.
    """
    if config.auv.starts is not None:
        return np.asarray(config.auv.starts, dtype=np.float64)
    w, h = config.workspace.width, config.workspace.height
    n = config.auv.count
    inset = max(2 * config.auv.body_radius + 1.0, min(w, h) / 30)
    corners = [(inset, inset), (w - inset, h - inset), (w - inset, inset), (inset, h - inset)]
    if n <= 4:
        points = corners[:n]
    else:
        # Evenly along the inset rectangle's perimeter, starting at a corner.
        lw, lh = w - 2 * inset, h - 2 * inset
        perimeter = 2 * (lw + lh)
        points = []
        for s in np.arange(n) * perimeter / n:
            if s < lw:
                points.append((inset + s, inset))
            elif s < lw + lh:
                points.append((w - inset, inset + s - lw))
            elif s < 2 * lw + lh:
                points.append((w - inset - (s - lw - lh), h - inset))
            else:
                points.append((inset, h - inset - (s - 2 * lw - lh)))
    tx, ty = config.target.position or (w / 2, h / 2)
    return np.array([(x, y, math.atan2(ty - y, tx - x)) for x, y in points])


def capture_point_positions(config: EnvConfig) -> np.ndarray | None:
    """Capture points ``(K, 2)`` around the initial target, or ``None`` if the target position is random."""
    if config.target.position is None:
        return None
    tx, ty = config.target.position
    cap = config.capture
    angles = cap.angle_offset + 2 * np.pi * np.arange(cap.num_points) / cap.num_points
    return np.stack([tx + cap.radius * np.cos(angles), ty + cap.radius * np.sin(angles)], axis=1)


def check_layout(config: EnvConfig) -> None:
    """Reject worlds that cannot be what their author meant, before any episode.

    * every start (with its jitter) and every capture point lies inside the
      workspace with room for the AUV's body;
    * the occupy distance is below half the spacing of the capture points (no
      AUV holds two at once) and below every start's distance to the points
      (no mission is won without moving);
    * hand-placed moving obstacles start and patrol inside the workspace;
    * no hand-placed obstacle (a moving one where it starts) covers a start,
      a capture point or the target.

    Raises:
        ConfigError: Naming the key (e.g. ``static_obstacles.circles[3]``)
            and what is wrong.
    """
    starts = start_poses(config)
    # A jittered start may lie anywhere in a square of half-side start_jitter.
    body = config.auv.body_radius + math.sqrt(2) * config.auv.start_jitter
    points = capture_point_positions(config)
    _check_inside(config, starts, points)
    checks: list[tuple[str, float, float, float]] = []
    if config.static_obstacles.circles is not None:
        checks += [
            (f"static_obstacles.circles[{i}]", x, y, r) for i, (x, y, r) in enumerate(config.static_obstacles.circles)
        ]
    if config.moving_obstacles.obstacles is not None:
        for i, spec in enumerate(config.moving_obstacles.obstacles):
            x, y = spec.position
            if spec.motion == "orbit":
                x, y = x + spec.orbit_radius * math.cos(spec.phase), y + spec.orbit_radius * math.sin(spec.phase)
            elif spec.motion == "patrol" and spec.end is not None:
                x, y = x + spec.phase * (spec.end[0] - x), y + spec.phase * (spec.end[1] - y)
            checks.append((f"moving_obstacles.obstacles[{i}]", x, y, spec.radius))
    for key, x, y, r in checks:
        for k, (sx, sy, _) in enumerate(starts):
            if math.hypot(sx - x, sy - y) < r + body:
                raise ConfigError(
                    key, f"circle at ({x:g}, {y:g}) radius {r:g} covers the start of auv_{k} ({sx:g}, {sy:g})"
                )
        if points is not None:
            for k, (px, py) in enumerate(points):
                if math.hypot(px - x, py - y) < r + config.auv.body_radius:
                    raise ConfigError(
                        key, f"circle at ({x:g}, {y:g}) radius {r:g} covers capture point {k} ({px:.4g}, {py:.4g})"
                    )
        if config.target.position is not None:
            tx, ty = config.target.position
            if math.hypot(tx - x, ty - y) < r:
                raise ConfigError(key, f"circle at ({x:g}, {y:g}) radius {r:g} covers the target ({tx:g}, {ty:g})")


def _check_inside(config: EnvConfig, starts: np.ndarray, points: np.ndarray | None) -> None:
    """Starts, capture points and hand-placed moving obstacles inside the workspace; a usable occupy distance."""
    w, h = config.workspace.width, config.workspace.height
    room = config.auv.body_radius
    for k, (x, y, _) in enumerate(starts):
        if not (room < x < w - room and room < y < h - room):
            raise ConfigError(
                "auv.body_radius" if config.auv.starts is None else f"auv.starts[{k}]",
                f"the start of auv_{k} at ({x:g}, {y:g}) with body radius {room:g} does not fit in the "
                f"{w:g} x {h:g} workspace (it lies outside, or within a body radius of a wall)",
            )
    # Jittered starts are clamped inside the walls; a jitter of a good part of the workspace would put
    # every AUV on a wall (chosen bound: a quarter of the shorter side).
    if config.auv.start_jitter > min(w, h) / 4:
        raise ConfigError(
            "auv.start_jitter", f"must be at most a quarter of the workspace's shorter side ({min(w, h) / 4:g})"
        )
    cap = config.capture
    if points is not None:
        body = config.auv.body_radius
        for k, (px, py) in enumerate(points):
            if not (body < px < w - body and body < py < h - body):
                raise ConfigError(
                    "capture.radius",
                    f"capture point {k} at ({px:.4g}, {py:.4g}) lies outside the {w:g} x {h:g} workspace "
                    "(a smaller capture.radius or a target further from the walls)",
                )
    if cap.num_points > 1:
        half_spacing = cap.radius * math.sin(math.pi / cap.num_points)
        if cap.occupy_distance >= half_spacing:
            raise ConfigError(
                "capture.occupy_distance",
                f"must be below half the spacing of the capture points ({half_spacing:.4g}), got {cap.occupy_distance:g}",
            )
    if points is not None:
        nearest = float(
            np.hypot(starts[:, None, 0] - points[None, :, 0], starts[:, None, 1] - points[None, :, 1]).min()
        )
        if cap.occupy_distance >= nearest:
            raise ConfigError(
                "capture.occupy_distance",
                f"must be below the distance from the nearest start to a capture point ({nearest:.4g}), "
                f"got {cap.occupy_distance:g}: the mission would be won without moving",
            )
    for i, spec in enumerate(config.moving_obstacles.obstacles or ()):
        for name, point in (("position", spec.position), ("end", spec.end)):
            if point is not None and not (0 <= point[0] <= w and 0 <= point[1] <= h):
                raise ConfigError(
                    f"moving_obstacles.obstacles[{i}].{name}", f"({point[0]:g}, {point[1]:g}) is outside the workspace"
                )


def reachable(
    config: EnvConfig,
    obstacle_x: np.ndarray,
    obstacle_y: np.ndarray,
    obstacle_r: np.ndarray,
    start_x: np.ndarray,
    start_y: np.ndarray,
    goal_x: np.ndarray,
    goal_y: np.ndarray,
    cell: float = 2.0,
) -> np.ndarray:
    """Whether every start can reach every goal of its world around the static obstacles.

    Free space is rasterized at ``cell`` resolution with obstacles inflated by
    the AUV body radius plus half a cell, and labelled into connected regions
    (:func:`scipy.ndimage.label`, 8-connectivity); a world is solvable when
    every start and goal lies in one region. The target's capture points all
    surround it, so all goals must share the starts' region.

    Args:
        config: World configuration (workspace size, body radius).
        obstacle_x: ``(B, M)`` static obstacle x.
        obstacle_y: ``(B, M)`` static obstacle y.
        obstacle_r: ``(B, M)`` radii.
        start_x: ``(B, N)`` start x.
        start_y: ``(B, N)`` start y.
        goal_x: ``(B, K)`` capture point x.
        goal_y: ``(B, K)`` capture point y.
        cell: Raster resolution [units]; coarsened so that no side has more than
            :data:`MAX_RASTER_SIDE` cells.

    Returns:
        ``(B,)`` bool.
    """
    from scipy import ndimage  # here, not at the top: importing scipy.ndimage takes about 0.3 s

    w, h = config.workspace.width, config.workspace.height
    # Bounded memory: at most MAX_RASTER_SIDE cells a side, coarser cells for a large workspace.
    cell = max(cell, max(w, h) / MAX_RASTER_SIDE)
    nx, ny = max(math.ceil(w / cell), 1), max(math.ceil(h / cell), 1)
    cx = (np.arange(nx) + 0.5) * (w / nx)
    cy = (np.arange(ny) + 0.5) * (h / ny)
    inflate = obstacle_r + config.auv.body_radius + 0.5 * cell
    out = np.ones(obstacle_x.shape[0], dtype=bool)
    structure = np.ones((3, 3), dtype=bool)

    def index(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ix = np.clip((x / (w / nx)).astype(np.int64), 0, nx - 1)
        iy = np.clip((y / (h / ny)).astype(np.int64), 0, ny - 1)
        return iy, ix

    for b in range(obstacle_x.shape[0]):  # at reset only; scipy labels one raster per call
        dy2 = (cy[None, :] - obstacle_y[b][:, None]) ** 2  # (M, ny)
        dx2 = (cx[None, :] - obstacle_x[b][:, None]) ** 2  # (M, nx)
        reach2 = (inflate[b] ** 2)[:, None, None]
        # Raster rows in chunks of at most about 4M obstacle-cell pairs (one chunk at the default sizes).
        rows = max(1, 4_000_000 // max(1, dy2.shape[0] * nx))
        blocked = np.empty((ny, nx), dtype=bool)
        for top in range(0, ny, rows):
            part = slice(top, top + rows)
            blocked[part] = (dy2[:, part, None] + dx2[:, None, :] <= reach2).any(axis=0)
        labels, _ = ndimage.label(~blocked, structure=structure)
        sy, sx = index(start_x[b], start_y[b])
        gy, gx = index(goal_x[b], goal_y[b])
        ids = np.concatenate([labels[sy, sx], labels[gy, gx]])
        out[b] = bool(ids[0] != 0 and np.all(ids == ids[0]))
    return out
