"""Capture points around the target, their assignment to AUVs, and occupancy.

Point ``k`` of ``K`` sits at ``target + r_c (cos a_k, sin a_k)`` with
``a_k = angle_offset + 2 pi k / K``. AUVs are matched to points with the
Hungarian method (:func:`scipy.optimize.linear_sum_assignment`); with more
AUVs than points, the spare AUVs get no point (assignment ``-1``).
"""

from __future__ import annotations

import numpy as np

from auv_capture_env.core.params import CaptureParams

__all__ = ["assign_points", "assignment_cost", "capture_points", "occupancy"]

_DEAD_COST = 1e9


def capture_points(target_x: np.ndarray, target_y: np.ndarray, params: CaptureParams) -> tuple[np.ndarray, np.ndarray]:
    """Capture points ``(B, K)`` around targets ``(B,)``."""
    angles = params.angle_offset + 2 * np.pi * np.arange(params.num_points) / params.num_points
    return (
        target_x[:, None] + params.radius * np.cos(angles),
        target_y[:, None] + params.radius * np.sin(angles),
    )


def assignment_cost(
    auv_x: np.ndarray,
    auv_y: np.ndarray,
    point_x: np.ndarray,
    point_y: np.ndarray,
    target_x: np.ndarray,
    target_y: np.ndarray,
    kind: str,
) -> np.ndarray:
    """Cost ``(B, N, K)`` of giving point k to AUV i.

    ``euclidean`` is the distance; ``similarity`` is ``1 - cos`` of the angle
    at the target between the AUV and the point (the paper matches "according
    to the similarity" without a formula; this reading is ours).
    """
    dx = point_x[:, None, :] - auv_x[:, :, None]
    dy = point_y[:, None, :] - auv_y[:, :, None]
    if kind == "euclidean":
        return np.hypot(dx, dy)
    ax = (auv_x - target_x[:, None])[:, :, None]
    ay = (auv_y - target_y[:, None])[:, :, None]
    px = (point_x - target_x[:, None])[:, None, :]
    py = (point_y - target_y[:, None])[:, None, :]
    norm = np.maximum(np.hypot(ax, ay) * np.hypot(px, py), 1e-12)
    return 1.0 - (ax * px + ay * py) / norm


def assign_points(cost: np.ndarray, alive: np.ndarray) -> np.ndarray:
    """Hungarian assignment of points to live AUVs.

    Args:
        cost: ``(B, N, K)`` assignment cost.
        alive: ``(B, N)`` live AUVs; scrapped ones get no point.

    Returns:
        ``(B, N)`` point index per AUV, ``-1`` for none.
    """
    from scipy.optimize import linear_sum_assignment  # here: importing scipy.optimize takes about 0.5 s

    batch, n, _ = cost.shape
    out = np.full((batch, n), -1, dtype=np.int64)
    masked = np.where(alive[:, :, None], cost, _DEAD_COST)
    # scipy solves one matrix per call; this loop runs at reset and when an
    # assigned AUV is scrapped (or every step if asked), not per agent.
    for b in range(batch):
        rows, cols = linear_sum_assignment(masked[b])
        out[b, rows] = cols
    return np.where(alive, out, -1)


def occupancy(
    auv_x: np.ndarray,
    auv_y: np.ndarray,
    alive: np.ndarray,
    assignment: np.ndarray,
    point_x: np.ndarray,
    point_y: np.ndarray,
    occupy_distance: float,
    *,
    rows: np.ndarray | None = None,
    points: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Which points are occupied.

    Args:
        auv_x: ``(B, N)`` AUV x.
        auv_y: ``(B, N)`` AUV y.
        alive: ``(B, N)`` live AUVs.
        assignment: ``(B, N)`` point index per AUV, ``-1`` for none.
        point_x: ``(B, K)`` capture point x.
        point_y: ``(B, K)`` capture point y.
        occupy_distance: An AUV this close to its point occupies it.
        rows: ``np.arange(B)[:, None]``, if the caller keeps it (saves building it each step).
        points: ``np.arange(K)``, likewise.

    Returns:
        ``(point_occupied (B, K), auv_occupies (B, N), distance (B, N))``,
        where ``distance`` is each AUV's distance to its assigned point
        (``0`` for AUVs with none).
    """
    has = assignment >= 0
    if rows is None:
        rows = np.arange(assignment.shape[0])[:, None]
    # -1 (no point) indexes the last point; those entries are masked by `has`.
    px = point_x[rows, assignment]
    py = point_y[rows, assignment]
    distance = np.hypot(px - auv_x, py - auv_y)
    distance *= has
    auv_occupies = alive & has & (distance <= occupy_distance)
    onehot = assignment[:, :, None] == (np.arange(point_x.shape[1]) if points is None else points)
    onehot &= auv_occupies[:, :, None]
    return np.logical_or.reduce(onehot, axis=1), auv_occupies, distance
