"""Swept contact resolution of one step: which AUVs touch what, when within the step, and of what kind.

Every AUV's segment of the step is tested against every circle of its world
(static obstacles, moving obstacles in relative motion, the other AUVs in
relative motion, wrecks included), columns in that order:

* :func:`swept_contacts`: culled; a float32 pass keeps the pairs that can
  touch within the step, the exact float64 test runs on those (large B);
* :func:`swept_contacts_dense`: every pair, from the sonar's offsets (the
  B = 1 env); the same values;
* :func:`resolve_contacts`: in the worlds with a contact, the kind of each
  AUV's first contact (wall, static, moving, AUV) and the fraction of its step
  flown, with :func:`settle_pairs` redoing the AUV-AUV tests against the
  shortened tracks of AUVs that stop early.

Both contact passes also lower each live AUV's clearance record (its
smallest surface gap to an obstacle) in place. The walls are
:func:`~auv_capture_env.core.collisions.boundary_contact`'s test; the
compiled one-pass kernel is :data:`swept_dense` (numpy reference
:func:`swept_dense_numpy`).
The functions hold no state: the per-config and per-episode arrays (contact
distances, column kinds) come in as arguments.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from auv_capture_env.core.collisions import boundary_contact, first_contact, first_contact_offsets
from auv_capture_env.core.jit import kernel, prange
from auv_capture_env.core.sensors import circle_offsets
from auv_capture_env.core.state import COLLISION_AUV, COLLISION_BOUNDARY, COLLISION_MOVING, COLLISION_STATIC

__all__ = [
    "column_kinds",
    "cull_margin",
    "pair_reach",
    "resolve_contacts",
    "resolve_contacts_kernel",
    "settle_pairs",
    "swept_contacts",
    "swept_contacts_dense",
    "swept_dense",
    "swept_dense_numpy",
]


def pair_reach(count: int, body_radius: float) -> np.ndarray:
    """Contact distance ``(N, N)`` of AUV pairs, NaN on the diagonal.

    NaN makes every test of an AUV against itself false, so it never
    "touches" itself.
    """
    reach = np.full((count, count), 2 * body_radius)
    np.fill_diagonal(reach, np.nan)
    return reach


def column_kinds(num_static: int, num_moving: int, num_auvs: int) -> np.ndarray:
    """Collision kind code ``(C,)`` of each circle column: static obstacles, moving obstacles, AUVs."""
    return np.array(
        [COLLISION_STATIC] * num_static + [COLLISION_MOVING] * num_moving + [COLLISION_AUV] * num_auvs, np.int8
    )


def cull_margin(width: float, height: float) -> float:
    """Slack of the float32 culling of :func:`swept_contacts` in a ``width`` x ``height`` workspace.

    Float32 culling keeps every pair within this distance of touching; it is
    far above float32 rounding of workspace coordinates.
    """
    return 1e-4 * (width + height) + 1e-6


def swept_contacts(
    alive0: np.ndarray,
    x0: np.ndarray,
    y0: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    circle_x: np.ndarray,
    circle_y: np.ndarray,
    circle_dx: np.ndarray,
    circle_dy: np.ndarray,
    reach: np.ndarray,
    reach32: np.ndarray,
    num_obstacle_columns: int,
    margin: float,
    min_clearance: np.ndarray,
) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """Earliest contact ``(B, N)`` of each live AUV with any circle; updates ``min_clearance`` in place.

    A float32 pass over every (AUV, circle) pair keeps the pairs close
    enough to touch within the step (centre distance at most the contact
    distance plus both displacements, plus a margin far above float32
    rounding); the exact float64 swept test runs on those only. Pairs
    left out cannot touch, so the result is that of testing all pairs.
    The clearance metric is handled the same way: float32 gaps find the
    AUVs whose record may drop and their nearest obstacles, whose exact
    gaps are then computed.

    Args:
        alive0: ``(B, N)`` AUVs alive at the start of the step.
        x0: ``(B, N)`` AUV x at the start of the step.
        y0: ``(B, N)`` AUV y at the start of the step.
        dx: ``(B, N)`` intended x displacement of each AUV over the step.
        dy: ``(B, N)`` the same in y.
        circle_x: ``(B, C)`` circle centres x at the start of the step.
        circle_y: ``(B, C)`` the same in y.
        circle_dx: ``(B, C)`` circle displacements x over the step.
        circle_dy: ``(B, C)`` the same in y.
        reach: Contact distances ``(B, N, C)`` of every AUV to every circle.
        reach32: The same in float32, for the culling pass.
        num_obstacle_columns: Circles that are obstacles (the first
            columns; the AUVs follow), for the clearance metric.
        margin: Slack of the float32 culling (:func:`cull_margin`).
        min_clearance: ``(B, N)`` clearance records, lowered in place.

    Returns:
        ``(s, (flat, s_kept))``: the earliest contact fraction per AUV
        (``inf``: none) and the kept pairs (flat ``(B, N, C)`` indices) with
        their contact fractions, for :func:`resolve_contacts`.
    """
    b, n = x0.shape
    num_circles = circle_x.shape[1]
    fx = x0.astype(np.float32)[:, :, None] - circle_x.astype(np.float32)[:, None, :]  # (B, N, C)
    fy = y0.astype(np.float32)[:, :, None] - circle_y.astype(np.float32)[:, None, :]
    np.multiply(fx, fx, out=fx)
    np.multiply(fy, fy, out=fy)
    gap = np.sqrt(np.add(fx, fy, out=fx), out=fx)
    np.subtract(gap, reach32, out=gap)  # surface gap, NaN for an AUV and itself
    m_o = num_obstacle_columns
    if m_o:
        # Clearance: only AUVs whose float32 gap may beat their record need the exact one.
        gmin = np.minimum.reduce(gap[:, :, :m_o], axis=2)
        check = alive0 & (gmin - margin <= min_clearance)
        if check.any():
            near = check[:, :, None] & (gap[:, :, :m_o] <= (gmin + 2 * margin)[:, :, None])
            k_auv, k_col = np.nonzero(near.reshape(b * n, m_o))
            k_world = k_auv // n
            exact = (
                np.hypot(
                    x0.reshape(-1)[k_auv] - circle_x[k_world, k_col],
                    y0.reshape(-1)[k_auv] - circle_y[k_world, k_col],
                )
                - reach.reshape(b * n, num_circles)[k_auv, k_col]
            )
            best = np.full(b * n, np.inf)
            np.minimum.at(best, k_auv, exact)
            np.minimum(min_clearance, best.reshape(b, n), out=min_clearance)
    step = np.hypot(dx, dy)
    step_c = np.hypot(circle_dx, circle_dy)
    limit = (step + margin).astype(np.float32)[:, :, None] + step_c.astype(np.float32)[:, None, :]
    keep = gap <= limit
    keep &= alive0[:, :, None]
    flat = np.flatnonzero(keep)
    auv, col = np.divmod(flat, num_circles)
    world = auv // n
    s_kept = first_contact(
        x0.reshape(-1)[auv] - circle_x[world, col],
        y0.reshape(-1)[auv] - circle_y[world, col],
        dx.reshape(-1)[auv] - circle_dx[world, col],
        dy.reshape(-1)[auv] - circle_dy[world, col],
        reach.reshape(-1)[flat],
    )
    s = np.full(b * n, np.inf)
    np.minimum.at(s, auv, s_kept)
    return s.reshape(b, n), (flat, s_kept)


def swept_contacts_dense(
    alive0: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    offsets: tuple[np.ndarray, np.ndarray, np.ndarray],
    circle_dx: np.ndarray,
    circle_dy: np.ndarray,
    reach: np.ndarray,
    reach2: np.ndarray,
    num_obstacle_columns: int,
    min_clearance: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`swept_contacts` testing every pair: cheaper than culling for a few worlds, same values.

    ``offsets`` are the ``(circle - AUV, squared distance)`` of every pair
    (:func:`~auv_capture_env.core.sensors.circle_offsets`); ``reach2`` is
    ``reach`` squared.

    Returns:
        ``(s, s_all)``: the earliest contact fraction per AUV (``inf``:
        none) and the contact fractions of every pair, flat (the kept
        pairs of :func:`swept_contacts` are then all pairs).
    """
    gx, gy, d2 = offsets
    s_all = first_contact_offsets(
        gx, gy, dx[:, :, None] - circle_dx[:, None, :], dy[:, :, None] - circle_dy[:, None, :], d2 - reach2
    )
    m_o = num_obstacle_columns
    if m_o:
        gap = np.hypot(gx[:, :, :m_o], gy[:, :, :m_o]) - reach[:, :, :m_o]
        np.minimum(min_clearance, np.where(alive0, np.minimum.reduce(gap, axis=2), np.inf), out=min_clearance)
    s_all = np.where(alive0[:, :, None], s_all, np.inf)
    return np.minimum.reduce(s_all, axis=2, initial=np.inf), s_all.reshape(-1)


def resolve_contacts(
    alive0: np.ndarray,
    x0: np.ndarray,
    y0: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    s_circles: np.ndarray,
    s_wall: np.ndarray,
    s_first: np.ndarray,
    collided: np.ndarray,
    flat: np.ndarray,
    s_kept: np.ndarray,
    num_circles: int,
    column_kind: np.ndarray,
    pair_reach: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Kinds and stopping fractions of this step's contacts, worked out in the worlds that have one.

    The numpy reference of :data:`resolve_contacts_kernel`, which the step calls.

    Args:
        alive0: ``(B, N)`` AUVs alive at the start of the step.
        x0: ``(B, N)`` AUV x at the start of the step.
        y0: ``(B, N)`` AUV y at the start of the step.
        dx: ``(B, N)`` intended x displacement of each AUV over the step.
        dy: ``(B, N)`` the same in y.
        s_circles: Earliest contact fractions ``(B, N)`` with a circle.
        s_wall: Earliest contact fractions ``(B, N)`` with the walls.
        s_first: The smaller of the two.
        collided: ``(B, N)`` live AUVs with a contact within the step.
        flat: Flat indices ``b * N * C + i * C + j`` of the pairs kept by
            :func:`swept_contacts` (or every pair), ascending (the compiled
            version relies on it).
        s_kept: Their contact fractions.
        num_circles: Circles C per world.
        column_kind: Collision kind code of each circle column ``(C,)``.
        pair_reach: AUV-AUV contact distances ``(N, N)`` (:func:`pair_reach`).

    Returns:
        ``(collided, collision_kind, frac)``, each ``(B, N)``: who is
        scrapped, by what, and the fraction of its step flown.
    """
    b, n = collided.shape
    rows = np.flatnonzero(np.logical_or.reduce(collided, axis=1))
    local = np.full(b, -1, dtype=np.int64)
    local[rows] = np.arange(rows.size)
    world = flat // (n * num_circles)
    mine = local[world] >= 0
    # The dense contact fractions of those worlds (pairs not kept cannot touch).
    s_all = np.full((rows.size, n, num_circles), np.inf)
    s_all.reshape(rows.size, -1)[local[world[mine]], flat[mine] % (n * num_circles)] = s_kept[mine]
    sub_collided = collided[rows]
    column = s_all.argmin(axis=2) if num_circles else np.zeros(sub_collided.shape, dtype=np.int64)
    sub_wall = s_wall[rows]
    kind = np.where(sub_wall < s_circles[rows], COLLISION_BOUNDARY, column_kind[column])
    sub_frac = np.where(sub_collided, s_first[rows], 1.0)
    if n > 1:
        sub_collided, kind, sub_frac = settle_pairs(
            alive0[rows], x0[rows], y0[rows], dx[rows], dy[rows], s_all, sub_wall, sub_collided, kind, sub_frac,
            column_kind, pair_reach,
        )  # fmt: skip
    collided = collided.copy()
    collided[rows] = sub_collided
    collision_kind = np.zeros((b, n), dtype=np.int8)
    collision_kind[rows] = np.where(sub_collided, kind, 0)
    frac = np.ones((b, n))
    frac[rows] = sub_frac
    return collided, collision_kind, frac


def settle_pairs(
    alive0: np.ndarray,
    x0: np.ndarray,
    y0: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    s_all: np.ndarray,
    s_wall: np.ndarray,
    collided: np.ndarray,
    kind: np.ndarray,
    frac: np.ndarray,
    column_kind: np.ndarray,
    pair_reach: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Redo the AUV-AUV tests once some AUVs stop early in the step.

    The first pass tests pairs along both full intended segments; an AUV
    that hit something at fraction s stops there, so its teammates must be
    tested against its shortened track instead (which also catches a
    teammate running into the new wreck). Iterated until no contact
    changes; runs only in steps with a collision.
    """
    n = pair_reach.shape[0]
    m_o = s_all.shape[2] - n
    s_circle = np.minimum.reduce(s_all[:, :, :m_o], axis=2, initial=np.inf)
    s_obstacles = np.minimum(s_circle, s_wall)
    if m_o:
        circle_kind = column_kind[s_all[:, :, :m_o].argmin(axis=2)]
    else:
        circle_kind = np.full(s_wall.shape, COLLISION_BOUNDARY, dtype=np.int8)
    obstacle_kind = np.where(s_wall <= s_circle, COLLISION_BOUNDARY, circle_kind)
    fx = x0[:, :, None] - x0[:, None, :]  # (B, N, N): i minus j
    fy = y0[:, :, None] - y0[:, None, :]
    rdx = dx[:, :, None] - dx[:, None, :]
    rdy = dy[:, :, None] - dy[:, None, :]
    reach = pair_reach
    for _ in range(n + 1):
        # Two phases per pair: both move until j stops at fraction s_j, then
        # j is a wreck at rest while i goes on.
        sj = frac[:, None, :]
        s1 = first_contact(fx, fy, rdx, rdy, reach)
        s1 = np.where(s1 <= sj, s1, np.inf)
        rest = 1.0 - sj
        s2 = first_contact(fx + sj * rdx, fy + sj * rdy, dx[:, :, None] * rest, dy[:, :, None] * rest, reach)
        hit2 = np.isfinite(s2)
        s2 = np.where(hit2, sj + np.where(hit2, s2, 0.0) * rest, np.inf)
        s_pair = np.minimum.reduce(np.minimum(s1, s2), axis=2, initial=np.inf)
        s_first = np.minimum(s_obstacles, s_pair)
        new_collided = alive0 & (s_first <= 1.0)
        new_kind = np.where(s_pair < s_obstacles, COLLISION_AUV, obstacle_kind)
        new_frac = np.where(new_collided, s_first, 1.0)
        if np.array_equal(new_collided, collided) and np.array_equal(new_frac, frac):
            break
        collided, kind, frac = new_collided, new_kind, new_frac
    return collided, kind, frac


def _pair_contact(fx: float, fy: float, dx: float, dy: float, r: float) -> float:
    """:func:`~auv_capture_env.core.collisions.first_contact` of one pair (scalars), the same operations."""
    a = dx * dx + dy * dy
    b = fx * dx + fy * dy
    c = fx * fx + fy * fy - r * r
    if c <= 0:
        return 0.0
    s = (-b - math.sqrt(b * b - a * c)) / a if a != 0 else math.nan
    return s if 0 <= s <= 1 else math.inf


def _resolve_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`resolve_contacts_kernel`: crowded worlds where AUVs hit each other and obstacles."""
    b, n, m = int(rng.integers(1, 5)), int(rng.integers(1, 7)), int(rng.integers(0, 6))
    x0, y0 = rng.uniform(20, 60, (2, b, n))
    dx, dy = rng.normal(0, 12, (2, b, n))
    x0[0, 0], dx[0, 0] = 6.0, -12.0  # at least one contact (the wall), as when the step calls it
    ox, oy = rng.uniform(0, 80, (2, b, m))
    half = m // 2  # the first half static, the others moving
    body = float(rng.uniform(0.5, 4))
    reach = np.concatenate(
        [
            np.broadcast_to(rng.uniform(2, 10, (b, 1, m)) + body, (b, n, m)),
            np.broadcast_to(pair_reach(n, body), (b, n, n)),
        ],
        axis=2,
    )
    alive = rng.random((b, n)) < 0.85
    alive[0, 0] = True
    moved_x, moved_y = ox[:, half:] + rng.normal(0, 6, (b, m - half)), oy[:, half:] + rng.normal(0, 6, (b, m - half))
    s_all, s_circles, s_wall, s_first, collided = swept_dense_numpy(
        x0, y0, dx, dy, ox[:, :half], oy[:, :half], ox[:, half:], oy[:, half:], moved_x, moved_y,
        reach, reach * reach, alive, np.full((b, n), np.inf), 80.0, 80.0, body,
    )  # fmt: skip
    kinds = column_kinds(half, m - half, n)
    return (
        alive, x0, y0, dx, dy, s_circles, s_wall, s_first, collided, np.arange(s_all.size), s_all.reshape(-1),
        m + n, kinds, pair_reach(n, body),
    )  # fmt: skip


@kernel(reference=resolve_contacts, example=_resolve_example, helpers=(_pair_contact,))
def resolve_contacts_kernel(
    alive0: np.ndarray,
    x0: np.ndarray,
    y0: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    s_circles: np.ndarray,
    s_wall: np.ndarray,
    s_first: np.ndarray,
    collided: np.ndarray,
    flat: np.ndarray,
    s_kept: np.ndarray,
    num_circles: int,
    column_kind: np.ndarray,
    pair_reach: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`resolve_contacts` and :func:`settle_pairs` in one compiled pass (bit-identical).

    As in the reference, the AUV-AUV iteration runs over all worlds with a
    contact together and stops when none of them changes.
    """
    b, n = collided.shape
    c = num_circles
    m_o = c - n
    out_collided = collided.copy()
    out_kind = np.zeros((b, n), dtype=np.int8)
    out_frac = np.ones((b, n))
    rows = np.empty(b, dtype=np.int64)
    local = np.full(b, -1, dtype=np.int64)
    r = 0
    for w in range(b):
        for i in range(n):
            if collided[w, i]:
                local[w] = r
                rows[r] = w
                r += 1
                break
    s_all = np.full((r, n, c), np.inf)
    per_world = n * c
    for k in range(r):  # each world's kept pairs are one run of the ascending flat indices
        start = rows[k] * per_world
        p = np.searchsorted(flat, start)
        while p < flat.shape[0] and flat[p] < start + per_world:
            rest = flat[p] - start
            s_all[k, rest // c, rest % c] = s_kept[p]
            p += 1
    sub_collided = np.empty((r, n), dtype=np.bool_)
    kind = np.empty((r, n), dtype=np.int8)
    frac = np.empty((r, n))
    for k in range(r):
        w = rows[k]
        for i in range(n):
            column = 0  # argmin: the first smallest
            for j in range(1, c):
                if s_all[k, i, j] < s_all[k, i, column]:
                    column = j
            kind[k, i] = COLLISION_BOUNDARY if s_wall[w, i] < s_circles[w, i] else column_kind[column]
            sub_collided[k, i] = collided[w, i]
            frac[k, i] = s_first[w, i] if collided[w, i] else 1.0
    if n > 1 and r > 0:
        s_obstacles = np.empty((r, n))
        obstacle_kind = np.empty((r, n), dtype=np.int8)
        for k in range(r):
            w = rows[k]
            for i in range(n):
                s_circle = math.inf
                column = 0
                for j in range(m_o):
                    v = s_all[k, i, j]
                    if v < s_circle:
                        s_circle = v
                    if v < s_all[k, i, column]:
                        column = j
                circle_kind = column_kind[column] if m_o else COLLISION_BOUNDARY
                s_obstacles[k, i] = s_circle if s_circle <= s_wall[w, i] else s_wall[w, i]
                obstacle_kind[k, i] = COLLISION_BOUNDARY if s_wall[w, i] <= s_circle else circle_kind
        new_collided = np.empty((r, n), dtype=np.bool_)
        new_kind = np.empty((r, n), dtype=np.int8)
        new_frac = np.empty((r, n))
        for _ in range(n + 1):
            same = True
            for k in range(r):
                w = rows[k]
                for i in range(n):
                    s_pair = math.inf
                    for j in range(n):
                        sj = frac[k, j]
                        fx, fy = x0[w, i] - x0[w, j], y0[w, i] - y0[w, j]
                        rdx, rdy = dx[w, i] - dx[w, j], dy[w, i] - dy[w, j]
                        reach = pair_reach[i, j]
                        s1 = _pair_contact(fx, fy, rdx, rdy, reach)
                        if not s1 <= sj:
                            s1 = math.inf
                        rest = 1.0 - sj
                        s2 = _pair_contact(fx + sj * rdx, fy + sj * rdy, dx[w, i] * rest, dy[w, i] * rest, reach)
                        s2 = sj + s2 * rest if math.isfinite(s2) else math.inf
                        s12 = s1 if s1 <= s2 else s2
                        if s12 < s_pair:
                            s_pair = s12
                    so = s_obstacles[k, i]
                    first = so if so <= s_pair else s_pair
                    hit = alive0[w, i] and first <= 1.0
                    new_collided[k, i] = hit
                    new_kind[k, i] = COLLISION_AUV if s_pair < so else obstacle_kind[k, i]
                    new_frac[k, i] = first if hit else 1.0
                    if hit != sub_collided[k, i] or new_frac[k, i] != frac[k, i]:
                        same = False
            if same:
                break
            sub_collided[:, :] = new_collided
            kind[:, :] = new_kind
            frac[:, :] = new_frac
    for k in range(r):
        w = rows[k]
        for i in range(n):
            out_collided[w, i] = sub_collided[k, i]
            out_kind[w, i] = kind[k, i] if sub_collided[k, i] else 0
            out_frac[w, i] = frac[k, i]
    return out_collided, out_kind, out_frac


# The numpy reference of a compiled kernel (below): kept alike by design, checked by tests/test_jit.py.
def swept_dense_numpy(
    x0: np.ndarray,
    y0: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    static_x: np.ndarray,
    static_y: np.ndarray,
    moving_x0: np.ndarray,
    moving_y0: np.ndarray,
    moving_x1: np.ndarray,
    moving_y1: np.ndarray,
    reach: np.ndarray,
    reach2: np.ndarray,
    alive: np.ndarray,
    min_clearance: np.ndarray,
    width: float,
    height: float,
    body_radius: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The swept test of a step on every pair: contact fractions and who collides.

    The numpy reference of :data:`swept_dense`. The circles are the static
    obstacles ``(B, M)``, the moving ones from ``moving_x0`` to ``moving_x1``
    ``(B, O)`` (relative motion) and the AUVs themselves, columns in that
    order; :func:`swept_contacts_dense` on every pair and
    :func:`~auv_capture_env.core.collisions.boundary_contact`;
    ``min_clearance`` is lowered in place.

    Returns:
        ``(s_all, s_circles, s_wall, s_first, collided)``: every pair
        ``(B, N, C)``, the earliest circle contact and the wall contact
        ``(B, N)``, the earlier of the two, and the live AUVs whose first
        contact falls within the step.
    """
    zeros = np.zeros(static_x.shape)
    circle_x = np.concatenate([static_x, moving_x0, x0], axis=1)
    circle_y = np.concatenate([static_y, moving_y0, y0], axis=1)
    circle_dx = np.concatenate([zeros, moving_x1 - moving_x0, dx], axis=1)
    circle_dy = np.concatenate([zeros, moving_y1 - moving_y0, dy], axis=1)
    offsets = circle_offsets(x0, y0, circle_x, circle_y)
    num_obstacle_columns = static_x.shape[1] + moving_x0.shape[1]
    s_min, s_all = swept_contacts_dense(
        alive, dx, dy, offsets, circle_dx, circle_dy, reach, reach2, num_obstacle_columns, min_clearance
    )
    s_wall = boundary_contact(x0, y0, dx, dy, width, height, body_radius)
    s_first = np.minimum(s_min, s_wall)
    return s_all.reshape(reach.shape), s_min, s_wall, s_first, alive & (s_first <= 1.0)


def _swept_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`swept_dense`: large steps that may leave the walls, obstacles on some AUVs."""
    b, n, m, o = int(rng.integers(1, 4)), int(rng.integers(1, 9)), int(rng.integers(0, 26)), int(rng.integers(0, 6))
    x0, y0 = rng.uniform(0, 300, (2, b, n))
    dx, dy = rng.normal(0, 15, (2, b, n))
    sx, sy = rng.uniform(0, 300, (2, b, m))
    mx0, my0 = rng.uniform(0, 300, (2, b, o))
    if m:
        sx[:, 0], sy[:, 0] = x0[:, 0] + rng.normal(0, 4, b), y0[:, 0] + rng.normal(0, 4, b)
    if o:
        mx0[:, 0], my0[:, 0] = x0[:, 0] + rng.normal(0, 6, b), y0[:, 0] + rng.normal(0, 6, b)
    radius = rng.uniform(2, 15, (b, 1, m + o)) + 1.0
    reach = np.concatenate(
        [np.broadcast_to(radius, (b, n, m + o)), np.broadcast_to(pair_reach(n, 1.0), (b, n, n))], axis=2
    )
    clearance = np.where(rng.random((b, n)) < 0.5, np.inf, rng.uniform(0, 60, (b, n)))
    return (
        x0, y0, dx, dy, sx, sy, mx0, my0, mx0 + rng.normal(0, 10, (b, o)), my0 + rng.normal(0, 10, (b, o)),
        reach, reach * reach, rng.random((b, n)) < 0.8, clearance, 300.0, 300.0, 1.0,
    )  # fmt: skip


def _wall_contact(
    x0: float, y0: float, dx: float, dy: float, lo_x: float, hi_x: float, lo_y: float, hi_y: float
) -> float:
    x1, y1 = x0 + dx, y0 + dy
    if not (x1 < lo_x or x1 > hi_x or y1 < lo_y or y1 > hi_y):
        return math.inf
    sx = (lo_x - x0) / dx if dx < 0 else ((hi_x - x0) / dx if dx > 0 else math.inf)
    sy = (lo_y - y0) / dy if dy < 0 else ((hi_y - y0) / dy if dy > 0 else math.inf)
    s = sx if sx <= sy else sy
    s = s if s >= 0.0 else 0.0
    return s if s <= 1.0 else 1.0


def _swept_pair(gx: float, gy: float, rdx: float, rdy: float, reach2: float) -> float:
    """Contact fraction of one pair (offset ``g``, relative motion ``rd``): ``first_contact_offsets``'s arithmetic.

    Branch-free apart from the final choice (the square root of a negative
    discriminant is NaN and is never chosen), so that the compiled loops
    over the columns vectorize.
    """
    c = (gx * gx + gy * gy) - reach2
    a = rdx * rdx + rdy * rdy
    bb = gx * rdx + gy * rdy
    root = bb * bb - a * c
    t = (bb - math.sqrt(root)) / a
    s = t if root >= 0 and a > 0 and t >= 0 and t <= 1 else math.inf
    return 0.0 if c <= 0 else s


# Kernel/reference pair with swept_dense_numpy: alike by design (AGENTS.md, "Kernels mirror numpy");
# tests/test_jit.py checks swept_dense against it bit for bit.
@kernel(reference=swept_dense_numpy, example=_swept_example, helpers=(_wall_contact, _swept_pair), parallel=True)
def swept_dense(
    x0: np.ndarray,
    y0: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    static_x: np.ndarray,
    static_y: np.ndarray,
    moving_x0: np.ndarray,
    moving_y0: np.ndarray,
    moving_x1: np.ndarray,
    moving_y1: np.ndarray,
    reach: np.ndarray,
    reach2: np.ndarray,
    alive: np.ndarray,
    min_clearance: np.ndarray,
    width: float,
    height: float,
    body_radius: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The swept test of a step on every (AUV, circle) pair and the walls, in one compiled pass.

    :func:`swept_dense_numpy`'s arithmetic (it documents the arguments and
    results): :func:`~auv_capture_env.core.collisions.first_contact_offsets`
    on every pair, then the clearance update of :func:`swept_contacts_dense`
    (``min_clearance`` is lowered in place to the surface gap of each live
    AUV to its nearest obstacle); dead AUVs get ``inf``. The walls are
    :func:`~auv_capture_env.core.collisions.boundary_contact`'s test.

    Each AUV's pairs run as three loops without branches between them
    (static, moving, AUV columns), which the compiler vectorizes. The
    clearance record takes ``np.hypot``'s value: the loops also keep
    ``sqrt(d2) - reach``, within rounding of it, and only the columns within
    ``margin`` (far above that rounding) of the least of those get the exact
    ``hypot``, so the least exact gap is always among them.
    """
    b, n = x0.shape
    m, o = static_x.shape[1], moving_x0.shape[1]
    num_obstacle_columns = m + o
    num_circles = m + o + n
    s_all = np.empty((b, n, num_circles))
    s_min = np.empty((b, n))
    s_wall = np.empty((b, n))
    s_first = np.empty((b, n))
    collided = np.zeros((b, n), dtype=np.bool_)
    lo_x, hi_x, lo_y, hi_y = body_radius, width - body_radius, body_radius, height - body_radius
    margin = 1e-9 * (width + height)
    rough_gaps = np.empty((b, num_obstacle_columns))  # a row per world: worlds may run on different threads
    for w in prange(b):
        rough = rough_gaps[w]
        for i in range(n):
            xi, yi, dxi, dyi = x0[w, i], y0[w, i], dx[w, i], dy[w, i]
            wall = _wall_contact(xi, yi, dxi, dyi, lo_x, hi_x, lo_y, hi_y)
            s_wall[w, i] = wall
            row, touch2, touch = s_all[w, i], reach2[w, i], reach[w, i]
            if not alive[w, i]:
                for j in range(num_circles):
                    row[j] = math.inf
                s_min[w, i] = math.inf
                s_first[w, i] = wall
                continue
            for j in range(m):  # static: no motion
                gx, gy = static_x[w, j] - xi, static_y[w, j] - yi
                row[j] = _swept_pair(gx, gy, dxi, dyi, touch2[j])
                rough[j] = math.sqrt(gx * gx + gy * gy) - touch[j]
            for k in range(o):  # moving: relative to its chord of the step
                cx, cy = moving_x0[w, k], moving_y0[w, k]
                gx, gy = cx - xi, cy - yi
                rdx, rdy = dxi - (moving_x1[w, k] - cx), dyi - (moving_y1[w, k] - cy)
                row[m + k] = _swept_pair(gx, gy, rdx, rdy, touch2[m + k])
                rough[m + k] = math.sqrt(gx * gx + gy * gy) - touch[m + k]
            for k in range(n):  # the AUVs (wrecks have no displacement)
                gx, gy = x0[w, k] - xi, y0[w, k] - yi
                row[num_obstacle_columns + k] = _swept_pair(
                    gx, gy, dxi - dx[w, k], dyi - dy[w, k], touch2[num_obstacle_columns + k]
                )
            first = math.inf
            for j in range(num_circles):
                if row[j] < first:
                    first = row[j]
            least = math.inf
            for j in range(num_obstacle_columns):
                if rough[j] < least:
                    least = rough[j]
            gap_min = math.inf
            for j in range(num_obstacle_columns):
                if rough[j] <= least + margin:
                    if j < m:
                        gap = math.hypot(static_x[w, j] - xi, static_y[w, j] - yi) - touch[j]
                    else:
                        gap = math.hypot(moving_x0[w, j - m] - xi, moving_y0[w, j - m] - yi) - touch[j]
                    if gap < gap_min:
                        gap_min = gap
            s_min[w, i] = first
            earliest = first if first <= wall else wall
            s_first[w, i] = earliest
            collided[w, i] = earliest <= 1.0
            if gap_min < min_clearance[w, i]:
                min_clearance[w, i] = gap_min
    return s_all, s_min, s_wall, s_first, collided
