"""Capture points around the target, their assignment to AUVs, and occupancy.

Point ``k`` of ``K`` sits at ``target + r_c (cos a_k, sin a_k)`` with
``a_k = angle_offset + 2 pi k / K``. AUVs are matched to points with the
Hungarian method (:func:`scipy.optimize.linear_sum_assignment`); with more
AUVs than points, the spare AUVs get no point (assignment ``-1``).

The assignment of a whole batch is one compiled pass (:data:`assign_batch`)
of the shortest augmenting path method that scipy implements, with scipy's
choices among equal matchings, so that every world gets the matching
``linear_sum_assignment`` returns (``tests/test_jit.py`` holds the kernel to
scipy on tie-heavy matrices) without a scipy call per world, and without
importing ``scipy.optimize`` (about 0.5 s) unless the kernels are off.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from auv_capture_env.core.jit import kernel
from auv_capture_env.core.params import CaptureParams

__all__ = ["assign_batch", "assign_points", "assignment_cost", "capture_points", "hold_points", "occupancy"]

_DEAD_COST = 1e9


@functools.lru_cache(maxsize=64)
def _point_offsets(params: CaptureParams) -> tuple[np.ndarray, np.ndarray]:
    """Offsets ``(K,)`` of the capture points from the target (read-only), once per parameter set."""
    angles = params.angle_offset + 2 * np.pi * np.arange(params.num_points) / params.num_points
    dx, dy = params.radius * np.cos(angles), params.radius * np.sin(angles)
    dx.flags.writeable = dy.flags.writeable = False
    return dx, dy


def capture_points(target_x: np.ndarray, target_y: np.ndarray, params: CaptureParams) -> tuple[np.ndarray, np.ndarray]:
    """Capture points ``(B, K)`` around targets ``(B,)``."""
    dx, dy = _point_offsets(params)
    return target_x[:, None] + dx, target_y[:, None] + dy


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
        cost: ``(B, N, K)`` assignment cost (finite).
        alive: ``(B, N)`` live AUVs; scrapped ones get no point.

    Returns:
        ``(B, N)`` point index per AUV, ``-1`` for none: per world, the
        matching :func:`scipy.optimize.linear_sum_assignment` returns.

    Raises:
        ValueError: A cost that is NaN or infinite.
    """
    if not np.isfinite(cost).all():
        raise ValueError("assignment costs must be finite")
    masked = np.where(alive[:, :, None], cost, _DEAD_COST)
    return np.where(alive, assign_batch(masked), -1)


def assign_batch_scipy(cost: np.ndarray) -> np.ndarray:
    """``linear_sum_assignment`` of each world's ``(N, K)`` matrix: ``(B, N)`` point per AUV, ``-1`` for none.

    The reference of :data:`assign_batch`; one scipy call per world.
    """
    from scipy.optimize import linear_sum_assignment  # here: importing scipy.optimize takes about 0.5 s

    out = np.full(cost.shape[:2], -1, dtype=np.int64)
    for b in range(cost.shape[0]):
        rows, cols = linear_sum_assignment(cost[b])
        out[b, rows] = cols
    return out


def _assign_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random cost matrices for :data:`assign_batch`: a few repeated values (tied matchings), dead rows at 1e9."""
    b, n, k = int(rng.integers(1, 6)), int(rng.integers(1, 8)), int(rng.integers(1, 7))
    if rng.random() < 0.5:
        cost = rng.choice(np.array([0.0, 1.0, 2.5, 7.0]), size=(b, n, k))
    else:
        cost = rng.uniform(0, 300, (b, n, k))
    dead = rng.random((b, n)) < 0.2
    return (np.where(dead[:, :, None], _DEAD_COST, cost),)


def _shortest_augmenting_path(cost: np.ndarray) -> np.ndarray:
    """Optimal column of each row of ``cost`` ``(R, C)`` with ``R <= C`` (Crouse's shortest augmenting path).

    Rows are matched in order; each search keeps the unvisited columns in a
    list that starts in reverse column order and loses its chosen entry by a
    swap with the last, and among columns equally close it takes one still
    free. These are the choices of scipy's implementation (D. F. Crouse, "On
    implementing 2D rectangular assignment algorithms", IEEE TAES 52(4),
    2016), so ties are broken as ``linear_sum_assignment`` (scipy 1.10-1.17)
    breaks them.
    """
    nr, nc = cost.shape
    u = np.zeros(nr)
    v = np.zeros(nc)
    shortest = np.empty(nc)
    path = np.full(nc, -1, dtype=np.int64)
    col4row = np.full(nr, -1, dtype=np.int64)
    row4col = np.full(nc, -1, dtype=np.int64)
    seen_rows = np.zeros(nr, dtype=np.bool_)
    seen_cols = np.zeros(nc, dtype=np.bool_)
    remaining = np.empty(nc, dtype=np.int64)
    for current in range(nr):
        for it in range(nc):
            remaining[it] = nc - 1 - it
            shortest[it] = math.inf
            seen_cols[it] = False
        for r in range(nr):
            seen_rows[r] = False
        num_remaining = nc
        min_val = 0.0
        i = current
        sink = -1
        while sink == -1:
            index = -1
            lowest = math.inf
            seen_rows[i] = True
            for it in range(num_remaining):
                j = remaining[it]
                reduced = min_val + cost[i, j] - u[i] - v[j]
                if reduced < shortest[j]:
                    path[j] = i
                    shortest[j] = reduced
                if shortest[j] < lowest or (shortest[j] == lowest and row4col[j] == -1):
                    lowest = shortest[j]
                    index = it
            min_val = lowest
            j = remaining[index]
            if row4col[j] == -1:
                sink = j
            else:
                i = row4col[j]
            seen_cols[j] = True
            num_remaining -= 1
            remaining[index] = remaining[num_remaining]
        u[current] += min_val
        for r in range(nr):
            if seen_rows[r] and r != current:
                u[r] += min_val - shortest[col4row[r]]
        for c in range(nc):
            if seen_cols[c]:
                v[c] -= min_val - shortest[c]
        j = sink
        while True:
            i = path[j]
            row4col[j] = i
            j, col4row[i] = col4row[i], j
            if i == current:
                break
    return col4row


@kernel(reference=assign_batch_scipy, example=_assign_example, helpers=(_shortest_augmenting_path,))
def assign_batch(cost: np.ndarray) -> np.ndarray:
    """:func:`assign_batch_scipy` for all worlds in one compiled pass (finite costs).

    A world's matrix with more rows (AUVs) than columns (points) is
    transposed first, as scipy does. Newer scipy sources shift each matrix by
    its smallest entry before the search (1.17.1, which this kernel was
    checked against, does not), which can choose differently between
    matchings equal to rounding; this kernel does not shift, so the
    assignment does not depend on the installed scipy.
    """
    b, n, k = cost.shape
    out = np.full((b, n), -1, dtype=np.int64)
    for w in range(b):
        if n == 0 or k == 0:
            continue
        if k < n:  # rows are the points, columns the AUVs
            auv_of_point = _shortest_augmenting_path(np.ascontiguousarray(cost[w].T))
            for j in range(k):
                out[w, auv_of_point[j]] = j
        else:
            point_of_auv = _shortest_augmenting_path(cost[w])
            for i in range(n):
                out[w, i] = point_of_auv[i]
    return out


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


# The numpy reference of a compiled kernel (below): kept alike by design, checked by tests/test_jit.py.
def hold_points_numpy(
    auv_x: np.ndarray,
    auv_y: np.ndarray,
    alive: np.ndarray,
    assignment: np.ndarray,
    point_x: np.ndarray,
    point_y: np.ndarray,
    occupy_distance: float,
    held_steps: np.ndarray,
    first_held: np.ndarray,
    t: np.ndarray,
    failed: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The end of a step's capture logic: :func:`occupancy`, the time and the points' records.

    Advances ``t`` ``(B,)`` by one and adds the occupied points to
    ``held_steps`` ``(B, K)``, both in place.

    Args:
        auv_x: ``(B, N)`` AUV x after the step.
        auv_y: ``(B, N)`` AUV y after the step.
        alive: ``(B, N)`` live AUVs.
        assignment: ``(B, N)`` point index per AUV, ``-1`` for none.
        point_x: ``(B, K)`` capture point x.
        point_y: ``(B, K)`` capture point y.
        occupy_distance: An AUV this close to its point occupies it.
        held_steps: ``(B, K)`` int64 steps at whose end each point was occupied.
        first_held: ``(B, K)`` int64 first such step, ``-1`` for never.
        t: ``(B,)`` int64 step count before this step.
        failed: ``(B,)`` fewer live AUVs than points.

    Returns:
        ``(point_occupied, auv_occupies, distance, first_held, success)``:
        :func:`occupancy`'s three, the new ``first_held`` (a new array) and
        ``(B,)`` every point occupied in a world that has not failed.
    """
    point_occupied, auv_occupies, distance = occupancy(
        auv_x, auv_y, alive, assignment, point_x, point_y, occupy_distance
    )
    t += 1
    held_steps += point_occupied
    first_held = np.where((first_held < 0) & point_occupied, t[:, None], first_held)
    success = np.logical_and.reduce(point_occupied, axis=1) & ~failed
    return point_occupied, auv_occupies, distance, first_held, success


def _hold_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`hold_points`: AUVs near their points, some occupying them, some dead."""
    b, n, points = int(rng.integers(1, 4)), int(rng.integers(1, 9)), int(rng.integers(1, 9))
    px, py = rng.uniform(0, 50, (2, b, points))
    assignment = rng.integers(-1, points, (b, n))
    ax = np.take_along_axis(px, np.maximum(assignment, 0), axis=1) + rng.normal(0, 3, (b, n))
    ay = np.take_along_axis(py, np.maximum(assignment, 0), axis=1) + rng.normal(0, 3, (b, n))
    return (
        ax, ay, rng.random((b, n)) < 0.8, assignment, px, py, float(rng.uniform(0.5, 5)),
        rng.integers(0, 40, (b, points)), rng.integers(-1, 30, (b, points)), rng.integers(0, 200, b),
        rng.random(b) < 0.3,
    )  # fmt: skip


# Kernel/reference pair with hold_points_numpy: alike by design (AGENTS.md, "Kernels mirror numpy");
# tests/test_jit.py checks hold_points against it bit for bit.
@kernel(reference=hold_points_numpy, example=_hold_example)
def hold_points(
    auv_x: np.ndarray,
    auv_y: np.ndarray,
    alive: np.ndarray,
    assignment: np.ndarray,
    point_x: np.ndarray,
    point_y: np.ndarray,
    occupy_distance: float,
    held_steps: np.ndarray,
    first_held: np.ndarray,
    t: np.ndarray,
    failed: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`hold_points_numpy`, which documents it, in one compiled pass (bit-identical)."""
    b, n = auv_x.shape
    num_points = point_x.shape[1]
    point_occupied = np.zeros((b, num_points), dtype=np.bool_)
    auv_occupies = np.zeros((b, n), dtype=np.bool_)
    distance = np.zeros((b, n))
    first = np.empty((b, num_points), dtype=np.int64)
    success = np.empty(b, dtype=np.bool_)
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
        t[w] += 1
        every = True
        for p in range(num_points):
            held = point_occupied[w, p]
            if held:
                held_steps[w, p] += 1
            first[w, p] = t[w] if held and first_held[w, p] < 0 else first_held[w, p]
            every = every and held
        success[w] = every and not failed[w]
    return point_occupied, auv_occupies, distance, first, success
