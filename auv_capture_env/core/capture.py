"""Capture points around the target, their assignment to AUVs, and occupancy.

Point ``k`` of ``K`` sits at ``target + r_c (cos a_k, sin a_k)`` with
``a_k = angle_offset + 2 pi k / K``. AUVs are matched to points with the
Hungarian method (:func:`scipy.optimize.linear_sum_assignment`); with more
AUVs than points, the spare AUVs get no point (assignment ``-1``).

Small problems (the paper's 4 AUVs and 4 points, up to
:data:`EXHAUSTIVE_LIMIT` candidate matchings) are solved for the whole batch
at once by comparing every matching's total cost; only worlds whose best two
matchings tie (within rounding) go to scipy, so the assignment is the one
``linear_sum_assignment`` gives, world by world, and ``scipy.optimize`` (about
0.5 s to import) is imported only when a world needs it. Tied matrices repeat
(fixed symmetric starts give the same one at every reset), so scipy's answer
to each is remembered by the matrix's value.
"""

from __future__ import annotations

import itertools
import math
from functools import lru_cache
from typing import Any

import numpy as np

from auv_capture_env.core.jit import kernel
from auv_capture_env.core.params import CaptureParams

__all__ = ["EXHAUSTIVE_LIMIT", "assign_points", "assignment_cost", "capture_points", "occupancy", "occupancy_kernel"]

_DEAD_COST = 1e9
EXHAUSTIVE_LIMIT = 720
"""Most candidate matchings (``N! / (N - K)!`` for N AUVs and K points) solved by exhaustive comparison."""
# Totals this close (relative) count as a tie and go to scipy, whose choice among equals is its own.
_TIE_TOLERANCE = 1e-9
_CHUNK_ELEMENTS = 1 << 20  # cost gathers of at most this many numbers at a time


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
        ``(B, N)`` point index per AUV, ``-1`` for none: per world, the
        matching :func:`scipy.optimize.linear_sum_assignment` returns.
    """
    batch, n, k = cost.shape
    out = np.full((batch, n), -1, dtype=np.int64)
    masked = np.where(alive[:, :, None], cost, _DEAD_COST)
    if batch and n and k:
        left = _assign_exhaustive(masked, out) if _matchings(n, k) is not None else np.arange(batch)
        for b in left.tolist():
            out[b] = _scipy_assignment(masked[b])
    return np.where(alive, out, -1)


_SOLVED: dict[bytes, np.ndarray] = {}
_SOLVED_LIMIT = 256


def _scipy_assignment(cost: np.ndarray) -> np.ndarray:
    """``linear_sum_assignment`` of one ``(N, K)`` matrix as a point per row (``-1`` for none), remembered by value.

    Ties are frequent and repeat: a layout with fixed symmetric starts (the
    paper's) gives the same tied matrix at every reset, so its answer is kept
    (a pure function of the matrix's bytes, the last ``_SOLVED_LIMIT``).
    """
    key = cost.tobytes() + repr(cost.shape).encode()
    found = _SOLVED.get(key)
    if found is None:
        from scipy.optimize import linear_sum_assignment  # here: importing scipy.optimize takes about 0.5 s

        rows, cols = linear_sum_assignment(cost)
        found = np.full(cost.shape[0], -1, dtype=np.int64)
        found[rows] = cols
        if len(_SOLVED) >= _SOLVED_LIMIT:
            del _SOLVED[next(iter(_SOLVED))]
        _SOLVED[key] = found
    return found


@lru_cache(maxsize=16)
def _matchings(n: int, k: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Every matching of ``min(n, k)`` AUV-point pairs, as ``(auv, point)`` index arrays ``(M, min(n, k))``.

    ``None`` when there are more than :data:`EXHAUSTIVE_LIMIT`.
    """
    m = min(n, k)
    if math.perm(max(n, k), m) > EXHAUSTIVE_LIMIT:
        return None
    if n >= k:  # each point gets a distinct AUV
        auv = np.array(list(itertools.permutations(range(n), k)), dtype=np.int64).reshape(-1, k)
        point = np.broadcast_to(np.arange(k), auv.shape).copy()
    else:  # each AUV gets a distinct point
        point = np.array(list(itertools.permutations(range(k), n)), dtype=np.int64).reshape(-1, n)
        auv = np.broadcast_to(np.arange(n), point.shape).copy()
    return auv, point


def _assign_exhaustive(cost: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Fills ``out`` with the cheapest matching of each world of ``cost`` ``(B, N, K)``; returns the tied worlds.

    The worlds returned (whose two cheapest matchings are within
    ``_TIE_TOLERANCE``) are left for scipy to decide.
    """
    batch, n, k = cost.shape
    found = _matchings(n, k)
    assert found is not None
    auv, point = found
    num, width = auv.shape
    flat = cost.reshape(batch, n * k)
    index = auv * k + point  # (M, m) into a world's flattened cost
    chunk = max(1, _CHUNK_ELEMENTS // (num * width))
    tied: list[np.ndarray] = []
    for start in range(0, batch, chunk):
        part = flat[start : start + chunk]
        totals = part[:, index].sum(axis=2)  # (b, M)
        best = np.argmin(totals, axis=1)
        if num > 1:
            two = np.partition(totals, 1, axis=1)[:, :2]
            close = two[:, 1] - two[:, 0] <= _TIE_TOLERANCE * np.maximum(1.0, np.abs(two[:, 0]))
            tied.append(start + np.flatnonzero(close))
        rows = np.arange(start, start + len(part))[:, None]
        out[rows, auv[best]] = point[best]
    return np.concatenate(tied) if tied else np.zeros(0, dtype=np.int64)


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


def _occupancy_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :func:`occupancy`: AUVs near their points, some occupying them, some dead."""
    b, n, points = int(rng.integers(1, 4)), int(rng.integers(1, 9)), int(rng.integers(1, 9))
    px, py = rng.uniform(0, 50, (2, b, points))
    assignment = rng.integers(-1, points, (b, n))
    ax = np.take_along_axis(px, np.maximum(assignment, 0), axis=1) + rng.normal(0, 3, (b, n))
    ay = np.take_along_axis(py, np.maximum(assignment, 0), axis=1) + rng.normal(0, 3, (b, n))
    return ax, ay, rng.random((b, n)) < 0.8, assignment, px, py, float(rng.uniform(0.5, 5))


@kernel(reference=occupancy, example=_occupancy_example)
def occupancy_kernel(
    auv_x: np.ndarray,
    auv_y: np.ndarray,
    alive: np.ndarray,
    assignment: np.ndarray,
    point_x: np.ndarray,
    point_y: np.ndarray,
    occupy_distance: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`occupancy`, which documents it, in one compiled pass."""
    b, n = auv_x.shape
    num_points = point_x.shape[1]
    point_occupied = np.zeros((b, num_points), dtype=np.bool_)
    auv_occupies = np.zeros((b, n), dtype=np.bool_)
    distance = np.zeros((b, n))
    for w in range(b):
        for i in range(n):
            k = assignment[w, i]
            if k < 0:
                continue
            d = math.hypot(point_x[w, k] - auv_x[w, i], point_y[w, k] - auv_y[w, i])
            distance[w, i] = d
            if alive[w, i] and d <= occupy_distance:
                auv_occupies[w, i] = True
                point_occupied[w, k] = True
    return point_occupied, auv_occupies, distance
