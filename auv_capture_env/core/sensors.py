"""What each AUV perceives: sonar ranges inside its field of view, and the current at its position.

The sonar casts ``num_beams`` rays spread evenly over ``[-half_angle,
half_angle]`` around the heading (a single beam looks straight ahead). Each
ray returns the distance to the first static obstacle, moving obstacle, other
AUV (live or wrecked) or wall it meets, capped at ``sonar_range``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from auv_capture_env.core import jit
from auv_capture_env.core.jit import kernel, prange
from auv_capture_env.core.params import SensorParams, WorkspaceParams
from auv_capture_env.core.random import RandomSource

__all__ = [
    "beam_angles",
    "circle_offsets",
    "cull_bounds",
    "cull_margin",
    "dense_pass",
    "in_field_of_view",
    "sonar_cull_bounds",
    "sonar_dense",
    "sonar_dense_numpy",
    "sonar_ranges",
]


def beam_angles(params: SensorParams) -> np.ndarray:
    """Beam directions relative to the heading ``(num_beams,)`` [rad]."""
    if params.num_beams == 1:
        return np.zeros(1)
    return np.linspace(-params.half_angle, params.half_angle, params.num_beams)


# Culling runs in float32 (half the memory traffic of the exact float64
# pass); a circle is dropped only if it misses the sonar's reach by more than
# this fraction of the workspace size, far above float32 rounding.
_CULL_MARGIN = 1e-4
# Up to this many (AUV, circle) pairs every pair is tested (the B = 1 env); culling pays off above it.
_DENSE_PAIRS = 2048


def dense_pass(num_pairs: int) -> bool:
    """Whether :func:`sonar_ranges` tests every one of ``num_pairs`` (AUV, circle) pairs rather than culling."""
    return num_pairs <= _DENSE_PAIRS


def circle_offsets(
    x: np.ndarray, y: np.ndarray, circle_x: np.ndarray, circle_y: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Offsets from every AUV to every circle centre, and their squared lengths.

    The sonar's dense pass and the next step's swept collision test (see
    :meth:`auv_capture_env.core.step.Simulator.step`) need the same pair
    geometry; computing it once serves both.

    Args:
        x: ``(B, N)`` AUV x.
        y: ``(B, N)`` AUV y.
        circle_x: ``(B, C)`` circle centre x.
        circle_y: ``(B, C)`` circle centre y.

    Returns:
        ``(gx, gy, d2)``, each ``(B, N, C)``: ``circle - AUV`` and ``gx^2 + gy^2``.
    """
    gx = circle_x[:, None, :] - x[:, :, None]
    gy = circle_y[:, None, :] - y[:, :, None]
    return gx, gy, gx * gx + gy * gy


def cull_margin(params: SensorParams, workspace: WorkspaceParams) -> float:
    """The slack added to every radius by :func:`sonar_cull_bounds` (far above float32 rounding)."""
    return _CULL_MARGIN * (workspace.width + workspace.height + params.sonar_range)


def sonar_cull_bounds(
    circle_r2: np.ndarray, params: SensorParams, workspace: WorkspaceParams
) -> tuple[np.ndarray, np.ndarray]:
    """Per-circle bounds for :func:`sonar_ranges`'s culling (cache them with ``circle_r2``).

    Args:
        circle_r2: Squared circle radii ``(B, C)`` or ``(B, N, C)``; ``-inf`` hides a circle.
        params: Sensor parameters.
        workspace: Workspace size (sets the culling margin).

    Returns:
        ``(reach2, side)`` float32, shaped like ``circle_r2``: a circle can be
        hit only where its squared centre distance is at most ``reach2`` and
        its centre lies less than ``side`` outside both edges of the field of
        view; hidden circles get ``-inf`` (never kept).
    """
    return cull_bounds(circle_r2, float(params.sonar_range), cull_margin(params, workspace))


def cull_bounds(circle_r2: np.ndarray, sonar_range: float, margin: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`sonar_cull_bounds` from the sonar's range and the :func:`cull_margin` themselves."""
    hidden = ~(circle_r2 >= 0)
    r = np.sqrt(np.where(hidden, 0.0, circle_r2)) + margin
    reach2 = np.where(hidden, -np.inf, (r + sonar_range) ** 2).astype(np.float32)
    side = np.where(hidden, -np.inf, r).astype(np.float32)
    return reach2, side


def _per_auv(values: np.ndarray, shape: tuple[int, int, int]) -> np.ndarray:
    """``values`` ``(B, C)`` or ``(B, N, C)`` as ``(B, N, C)`` (a view; no call when it already is, as the env's are)."""
    if values.shape == shape:
        return values
    return np.broadcast_to(values if values.ndim == 3 else values[:, None, :], shape)


def sonar_ranges(
    x: np.ndarray,
    y: np.ndarray,
    heading: np.ndarray,
    circle_x: np.ndarray,
    circle_y: np.ndarray,
    circle_r2: np.ndarray,
    params: SensorParams,
    workspace: WorkspaceParams,
    rng: RandomSource | None = None,
    beams: np.ndarray | None = None,
    alive: np.ndarray | None = None,
    cull: tuple[np.ndarray, np.ndarray] | None = None,
    *,
    beam_trig: tuple[np.ndarray, np.ndarray] | None = None,
    heading_trig: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """Sonar ranges of every AUV.

    Each ray's range is the nearest entry into a circle along it, found in
    two passes: a float32 pass over every (AUV, circle) pair keeps the
    circles within ``sonar_range`` of the AUV and not wholly outside its
    field of view (a handful of the tens of circles), then the exact float64
    ray tests run on those pairs only. The culled circles could only give
    ranges beyond ``sonar_range``, which is the cap, so the result is the one
    of testing every circle.

    Args:
        x: ``(B, N)`` AUV x.
        y: ``(B, N)`` AUV y.
        heading: ``(B, N)`` AUV heading.
        circle_x: ``(B, C)`` x of every circle the sonar can see.
        circle_y: ``(B, C)`` circle y.
        circle_r2: Squared circle radii, ``(B, C)``, or ``(B, N, C)`` to give
            each AUV its own: ``-inf`` hides a circle from that AUV (its own
            body, when the AUVs are among the circles).
        params: Sensor parameters.
        workspace: Workspace size (walls are seen too).
        rng: Generator for range noise; required when ``range_noise_std > 0``.
        beams: Precomputed :func:`beam_angles` (saves recomputing them each step).
        alive: ``(B, N)`` live AUVs; when all are alive, the test for a ray
            starting inside a circle (possible only for wrecks) is skipped.
        cull: Precomputed :func:`sonar_cull_bounds` of ``circle_r2``.
        beam_trig: Precomputed ``(cos, sin)`` of ``beams``.
        heading_trig: Precomputed ``(cos, sin)`` of ``heading``, ``(B, N)`` each.

    Returns:
        ``(B, N, num_beams)`` ranges in ``[0, sonar_range]``.
    """
    b, n = x.shape
    beams = beam_angles(params) if beams is None else beams
    num_beams, num_circles = beams.shape[0], circle_x.shape[1]
    # Beam directions by rotating the heading: two sin/cos per AUV instead of per beam.
    ch, sh = (np.cos(heading), np.sin(heading)) if heading_trig is None else heading_trig
    cb, sb = (np.cos(beams), np.sin(beams)) if beam_trig is None else beam_trig
    if cull is None:
        cull = sonar_cull_bounds(circle_r2, params, workspace)
    check_inside = alive is None or not np.logical_and.reduce(alive, axis=None)  # a wreck may rest against an obstacle
    size = float(params.sonar_range), float(workspace.width), float(workspace.height)
    if jit.ENABLED or dense_pass(b * n * num_circles):
        # Compiled, or few pairs: testing all of them costs less than culling (same values either way).
        shape = (b, n, num_circles)
        ranges = sonar_dense(
            x, y, ch, sh, cb, sb, circle_x, circle_y, _per_auv(circle_r2, shape), _per_auv(cull[0], shape),
            check_inside, *size,
        )  # fmt: skip
        return _add_range_noise(ranges, params, rng)
    ch, sh = ch[:, :, None], sh[:, :, None]
    ux, uy = ch * cb - sh * sb, sh * cb + ch * sb  # (B, N, R)
    ranges, inside = _circle_ranges(x, y, ch, sh, ux, uy, circle_x, circle_y, circle_r2, params, workspace, cull)
    if check_inside:
        ranges[inside] = 0.0
    ranges = _walls_and_cap(ranges.reshape(b, n, num_beams), x, y, ux, uy, *size)
    return _add_range_noise(ranges, params, rng)


def _walls_and_cap(
    ranges: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    ux: np.ndarray,
    uy: np.ndarray,
    sonar_range: float,
    width: float,
    height: float,
) -> np.ndarray:
    """``ranges`` ``(B, N, R)`` (NaN: no circle hit) shortened by the walls and capped to ``[0, sonar_range]``."""
    # Walls matter only for AUVs closer to one than the sonar range.
    if x.size <= 16:  # a few AUVs (the B = 1 env): Python's min and max beat four numpy reductions
        xs, ys = x.ravel().tolist(), y.ravel().tolist()
        lo_x, lo_y, hi_x, hi_y = min(xs), min(ys), max(xs), max(ys)
    else:
        lo_x, lo_y, hi_x, hi_y = x.min(), y.min(), x.max(), y.max()
    if lo_x < sonar_range or lo_y < sonar_range or hi_x > width - sonar_range or hi_y > height - sonar_range:
        xx, yy = x[:, :, None], y[:, :, None]
        with np.errstate(divide="ignore"):
            tx = np.abs(np.where(ux >= 0, width - xx, xx) / ux)
            ty = np.abs(np.where(uy >= 0, height - yy, yy) / uy)
        ranges = np.fmin(np.fmin(ranges, tx), ty)
    return np.maximum(np.fmin(ranges, sonar_range), 0.0)


# The numpy reference of a compiled kernel (below): kept alike by design, checked by tests/test_jit.py.
def sonar_dense_numpy(
    x: np.ndarray,
    y: np.ndarray,
    ch: np.ndarray,
    sh: np.ndarray,
    cb: np.ndarray,
    sb: np.ndarray,
    circle_x: np.ndarray,
    circle_y: np.ndarray,
    circle_r2: np.ndarray,
    reach2: np.ndarray,  # noqa: ARG001 - the kernel's culling bound; this pass tests every pair
    check_inside: bool,
    sonar_range: float,
    width: float,
    height: float,
) -> np.ndarray:
    """Ranges ``(B, N, R)`` of every ray against every circle and the walls, capped to ``[0, sonar_range]``.

    The numpy reference of :data:`sonar_dense`, which takes the arguments of
    :func:`sonar_ranges` after it has prepared them: ``(cos, sin)`` of the
    headings ``(B, N)`` and of the beams ``(R,)``, ``circle_r2`` and its
    culling bound ``reach2`` ``(B, N, C)`` (which only saves the kernel work:
    this pass tests every pair), and ``check_inside``: a wreck may rest inside
    a circle, and its rays then return 0.
    """
    chx, shx = ch[:, :, None], sh[:, :, None]
    ux, uy = chx * cb - shx * sb, shx * cb + chx * sb  # (B, N, R)
    gx, gy, d2 = circle_offsets(x, y, circle_x, circle_y)  # (B, N, C)
    c = d2 - circle_r2  # +inf for hidden circles: never hit
    q = gx[:, :, None, :] * ux[..., None]  # (B, N, R, C) along the beam
    q += gy[:, :, None, :] * uy[..., None]
    root = q * np.abs(q)
    root -= c[:, :, None, :]
    with np.errstate(invalid="ignore"):
        np.sqrt(root, out=root)
    near = np.subtract(q, root, out=q)
    ranges = np.fmin.reduce(near, axis=3) if circle_x.shape[1] else np.full(ux.shape, np.nan)
    if check_inside:
        ranges = np.where((c <= 0).any(axis=2)[..., None], 0.0, ranges)
    return _walls_and_cap(ranges, x, y, ux, uy, sonar_range, width, height)


def _sonar_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`sonar_dense`: AUVs near walls, circles on top of some AUVs, hidden circles."""
    b, n, circles, beams = (
        int(rng.integers(1, 3)),
        int(rng.integers(1, 9)),
        int(rng.integers(0, 41)),
        int(rng.integers(1, 18)),
    )
    lo, hi = (0.0, 300.0) if rng.random() < 0.5 else (70.0, 230.0)
    x, y = rng.uniform(lo, hi, (2, b, n))
    heading = rng.uniform(-np.pi, np.pi, (b, n))
    cx, cy = rng.uniform(0, 300, (2, b, circles))
    on = min(n, circles)
    cx[:, :on] = x[:, :on] + rng.uniform(-3, 3, (b, on))  # wrecks resting against obstacles
    r2 = np.broadcast_to(rng.uniform(1, 12, (b, 1, circles)) ** 2, (b, n, circles)).copy()
    if circles:
        r2[0, rng.integers(0, n), rng.integers(0, circles)] = -np.inf
    params = SensorParams(num_beams=beams, sonar_range=float(rng.uniform(10, 120)))
    workspace = WorkspaceParams()
    angles = beam_angles(params)
    reach2 = sonar_cull_bounds(r2, params, workspace)[0]
    return (
        x, y, np.cos(heading), np.sin(heading), np.cos(angles), np.sin(angles), cx, cy, r2, reach2,
        bool(rng.random() < 0.5), params.sonar_range, workspace.width, workspace.height,
    )  # fmt: skip


# Kernel/reference pair with sonar_dense_numpy: alike by design (AGENTS.md, "Kernels mirror numpy");
# tests/test_jit.py checks sonar_dense against it bit for bit.
@kernel(reference=sonar_dense_numpy, example=_sonar_example, parallel=True)
def sonar_dense(
    x: np.ndarray,
    y: np.ndarray,
    ch: np.ndarray,
    sh: np.ndarray,
    cb: np.ndarray,
    sb: np.ndarray,
    circle_x: np.ndarray,
    circle_y: np.ndarray,
    circle_r2: np.ndarray,
    reach2: np.ndarray,
    check_inside: bool,
    sonar_range: float,
    width: float,
    height: float,
) -> np.ndarray:
    """Ranges ``(B, N, R)`` of every ray against every circle and the walls, capped to ``[0, sonar_range]``.

    The arithmetic of :func:`sonar_dense_numpy` (which documents the
    arguments) in one compiled pass; circles beyond ``reach2`` are skipped,
    as they could only give ranges the cap replaces.
    """
    b, n = x.shape
    num_beams = cb.shape[0]
    num_circles = circle_x.shape[1]
    out = np.empty((b, n, num_beams))
    near_wall = (sonar_range, width - sonar_range, height - sonar_range)
    # The circles in reach of the current AUV, as positions in circle order, and its beams'
    # directions and nearest hits (rows per world, so that worlds on different threads do not
    # share one).
    scratch_gx = np.empty((b, num_circles))
    scratch_gy = np.empty((b, num_circles))
    scratch_c = np.empty((b, num_circles))
    scratch_beams = np.empty((b, 3, num_beams))
    for w in prange(b):
        gx, gy, c = scratch_gx[w], scratch_gy[w], scratch_c[w]
        ux, uy, best = scratch_beams[w, 0], scratch_beams[w, 1], scratch_beams[w, 2]
        for i in range(n):
            xi, yi = x[w, i], y[w, i]
            inside = False
            kept = 0
            for j in range(num_circles):
                ox = circle_x[w, j] - xi
                oy = circle_y[w, j] - yi
                d2 = ox * ox + oy * oy
                cj = d2 - circle_r2[w, i, j]
                if cj <= 0:
                    inside = True
                # A circle out of reach (or hidden: reach2 = -inf) can only give a
                # range the cap replaces by sonar_range: skip it.
                elif d2 > reach2[w, i, j]:
                    continue
                gx[kept], gy[kept], c[kept] = ox, oy, cj
                kept += 1
            for k in range(num_beams):
                ux[k] = ch[w, i] * cb[k] - sh[w, i] * sb[k]
                uy[k] = sh[w, i] * cb[k] + ch[w, i] * sb[k]
                best[k] = math.inf
            # Circles outside, beams inside: the beam loop has no branch the compiler cannot
            # turn into a select, so it vectorizes; each beam still takes its circles in order.
            for j in range(kept):
                gxj, gyj, cj = gx[j], gy[j], c[j]
                for k in range(num_beams):
                    q = gxj * ux[k] + gyj * uy[k]
                    root = q * abs(q) - cj
                    near = q - math.sqrt(root)  # NaN for a negative root: a miss, never chosen
                    if root >= 0 and near < best[k]:
                        best[k] = near
            walls = xi < near_wall[0] or yi < near_wall[0] or xi > near_wall[1] or yi > near_wall[2]
            for k in range(num_beams):
                value = best[k]
                if check_inside and inside:
                    value = 0.0
                if walls:
                    tx = abs(((width - xi) if ux[k] >= 0 else xi) / ux[k])
                    ty = abs(((height - yi) if uy[k] >= 0 else yi) / uy[k])
                    if tx < value:
                        value = tx
                    if ty < value:
                        value = ty
                if value > sonar_range:
                    value = sonar_range
                out[w, i, k] = value if value >= 0.0 else 0.0  # np.maximum keeps -0.0
    return out


def _add_range_noise(ranges: np.ndarray, params: SensorParams, rng: RandomSource | None) -> np.ndarray:
    if params.range_noise_std > 0:
        if rng is None:
            raise ValueError("sonar_ranges needs rng when range_noise_std > 0")
        ranges = np.clip(ranges + rng.normal(0.0, params.range_noise_std, ranges.shape), 0.0, params.sonar_range)
    return ranges


def _circle_ranges(
    x: np.ndarray,
    y: np.ndarray,
    ch: np.ndarray,
    sh: np.ndarray,
    ux: np.ndarray,
    uy: np.ndarray,
    circle_x: np.ndarray,
    circle_y: np.ndarray,
    circle_r2: np.ndarray,
    params: SensorParams,
    workspace: WorkspaceParams,
    cull: tuple[np.ndarray, np.ndarray] | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Nearest circle entry ``(B * N, R)`` along each ray (NaN: none), and which AUVs sit inside a circle."""
    b, n = x.shape
    num_circles, num_beams = circle_x.shape[1], ux.shape[2]
    reach2, side = sonar_cull_bounds(circle_r2, params, workspace) if cull is None else cull
    if reach2.ndim == 2:
        reach2 = reach2[:, None, :]
    # Dense float32 pass: circles within reach of each AUV.
    x32, y32 = x.astype(np.float32)[:, :, None], y.astype(np.float32)[:, :, None]
    gx = circle_x.astype(np.float32)[:, None, :] - x32  # (B, N, C) AUV to circle centre
    gy = circle_y.astype(np.float32)[:, None, :] - y32
    np.multiply(gx, gx, out=gx)
    np.multiply(gy, gy, out=gy)
    keep = np.add(gx, gy, out=gx) <= reach2
    flat = np.flatnonzero(keep)
    auv, col = np.divmod(flat, num_circles)  # AUV-major: each AUV's kept circles are consecutive
    world = auv // n
    px = circle_x[world, col] - x.reshape(-1)[auv]  # exact float64 offsets of the kept pairs
    py = circle_y[world, col] - y.reshape(-1)[auv]
    a = params.half_angle
    if a <= np.pi / 2:  # a convex field of view: drop circles wholly beyond either of its edges
        ca, sa = math.cos(a), math.sin(a)
        hc, hs = ch.reshape(-1)[auv], sh.reshape(-1)[auv]
        rx, ry = hc * ca + hs * sa, hs * ca - hc * sa  # edge at heading - a
        lx, ly = hc * ca - hs * sa, hs * ca + hc * sa  # edge at heading + a
        edge = side[world, col] if side.ndim == 2 else side.reshape(b * n, num_circles)[auv, col]
        seen = (rx * py - ry * px >= -edge) & (px * ly - py * lx >= -edge)
        auv, col, world, px, py = auv[seen], col[seen], world[seen], px[seen], py[seen]
    # The exact float64 ray tests of the kept pairs (the same operations as testing every pair).
    r2 = circle_r2[world, col] if circle_r2.ndim == 2 else circle_r2.reshape(b * n, num_circles)[auv, col]
    c = px * px + py * py - r2
    q = px[:, None] * ux.reshape(b * n, num_beams)[auv] + py[:, None] * uy.reshape(b * n, num_beams)[auv]
    with np.errstate(invalid="ignore"):
        # Entry distance q - sqrt(q^2 - c). Writing q |q| for q^2 turns circles
        # behind the AUV (q < 0) into NaN, like misses; fmin skips every NaN.
        near = q - np.sqrt(q * np.abs(q) - c[:, None])
    # Minimum per AUV over its kept circles: the k-th circle of every AUV in
    # one whole-array pass per k (a handful), as per-segment reductions are slow.
    counts = np.bincount(auv, minlength=b * n)
    rank = np.arange(auv.size) - (np.cumsum(counts) - counts)[auv]
    ranges = np.full((b * n, num_beams), np.nan)
    for k in range(int(counts.max()) if auv.size else 0):
        sel = rank == k
        rows = auv[sel]
        ranges[rows] = near[sel] if k == 0 else np.fmin(ranges[rows], near[sel])
    inside = np.zeros(b * n, dtype=bool)
    inside[auv[c <= 0]] = True
    return ranges, inside


def in_field_of_view(
    x: np.ndarray,
    y: np.ndarray,
    heading: np.ndarray,
    px: np.ndarray,
    py: np.ndarray,
    pr: np.ndarray | float,
    params: SensorParams,
) -> np.ndarray:
    """Which points each AUV can see: within range (of the body's edge) and inside the S-angle cone.

    Args:
        x: ``(B, N)`` AUV x.
        y: ``(B, N)`` AUV y.
        heading: ``(B, N)`` heading.
        px: ``(B, P)`` x of the things to test.
        py: ``(B, P)`` y.
        pr: ``(B, P)`` radius (or a scalar) of those things.
        params: Sensor parameters.

    Returns:
        ``(B, N, P)`` bool.
    """
    dx = px[:, None, :] - x[:, :, None]
    dy = py[:, None, :] - y[:, :, None]
    dist = np.hypot(dx, dy)
    bearing = np.arctan2(dy, dx) - heading[:, :, None]
    bearing = (bearing + np.pi) % (2 * np.pi) - np.pi
    radius = np.asarray(pr)
    if radius.ndim == 2:
        radius = radius[:, None, :]
    return (dist - radius <= params.sonar_range) & (np.abs(bearing) <= params.half_angle)
