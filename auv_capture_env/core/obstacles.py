"""Static and moving circular obstacles.

Moving obstacles have four motion forms, stepped together with one vectorized
update per form (the loop is over at most four forms, never over obstacles):

=============  ===========================================================
form           motion
=============  ===========================================================
linear         straight line at constant speed, reflected at the walls
orbit          circle of ``orbit_radius`` around ``anchor``, sense ``direction``
patrol         back and forth on the segment ``anchor`` -> ``end``
random_walk    heading perturbed by Gaussian noise each step, reflected at walls
=============  ===========================================================

Moving obstacles pass over static ones (they model vessels, fish schools or
drifting debris above or beside fixed structures), and they are not steered
away from AUVs: avoiding them is the AUVs' task.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

import numpy as np

from auv_capture_env.core.jit import kernel
from auv_capture_env.core.params import MovingObstacleParams, StaticObstacleParams, WorkspaceParams
from auv_capture_env.core.random import RandomSource, rows_of
from auv_capture_env.core.state import MovingObstacleState, StaticObstacleState

__all__ = [
    "FORM_CODES",
    "LayoutError",
    "MovingObstacleStepper",
    "generate_static_obstacles",
    "init_moving_obstacles",
]


class LayoutError(RuntimeError):
    """No layout of the requested obstacles could be drawn for a world (raised at reset).

    The message says which parameters to relax.
    """


FORM_CODES = {"linear": 0, "orbit": 1, "patrol": 2, "random_walk": 3}
_CANDIDATES = 64
_MOVING_CANDIDATES = 8
_MAX_ROUNDS = 50


def _clear_of_numpy(
    x: np.ndarray, y: np.ndarray, radius: np.ndarray, keep_x: np.ndarray, keep_y: np.ndarray, gap: float
) -> np.ndarray:
    """Mask of candidates ``(B, C)`` (radii ``(B, C)``) at least ``gap`` from every keep-out point ``(B, P)``.

    The numpy reference of :data:`clear_of`.
    """
    if keep_x.shape[1] == 0:
        return np.ones(x.shape, dtype=bool)
    dx = x[:, :, None] - keep_x[:, None, :]
    dy = y[:, :, None] - keep_y[:, None, :]
    # Squared distances against the squared bound: no hypot, the slowest part of a reset.
    bound = radius + gap
    return np.logical_and.reduce(dx * dx + dy * dy >= (bound * bound)[..., None], axis=2)


def _clear_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`clear_of`: candidates near the keep-out points, on the bound included."""
    b, c, p = int(rng.integers(1, 4)), int(rng.integers(1, 70)), int(rng.integers(0, 12))
    keep_x, keep_y = rng.uniform(0, 100, (2, b, p))
    x, y = rng.uniform(0, 100, (2, b, c))
    radius = rng.uniform(2, 10, (b, c))
    gap = float(rng.uniform(0, 10))
    if p:  # one candidate exactly on the bound of a keep-out point
        x[:, 0], y[:, 0] = keep_x[:, 0] + radius[:, 0] + gap, keep_y[:, 0]
    return x, y, radius, keep_x, keep_y, gap


def _clear_point(x: float, y: float, keep_x: np.ndarray, keep_y: np.ndarray, w: int, bound2: float) -> bool:
    """Whether ``(x, y)`` of world ``w`` is at least ``sqrt(bound2)`` from its every keep-out point (the kernels' test)."""
    for k in range(keep_x.shape[1]):
        dx = x - keep_x[w, k]
        dy = y - keep_y[w, k]
        if not dx * dx + dy * dy >= bound2:
            return False
    return True


@kernel(reference=_clear_of_numpy, example=_clear_example, helpers=(_clear_point,))
def clear_of(
    x: np.ndarray, y: np.ndarray, radius: np.ndarray, keep_x: np.ndarray, keep_y: np.ndarray, gap: float
) -> np.ndarray:
    """:func:`_clear_of_numpy`, which documents it, in one compiled pass (bit-identical)."""
    b, c = x.shape
    out = np.empty((b, c), dtype=np.bool_)
    for w in range(b):
        for j in range(c):
            bound = radius[w, j] + gap
            out[w, j] = _clear_point(x[w, j], y[w, j], keep_x, keep_y, w, bound * bound)
    return out


def _first_valid_numpy(valid: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the first ``count`` valid candidates of each world (then the invalid ones, in order), and which worlds have enough.

    The numpy reference of :data:`first_valid`.
    """
    order = np.argsort(~valid, axis=1, kind="stable")[:, :count]
    enough = valid.sum(axis=1) >= count
    return order, enough


def _valid_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`first_valid`."""
    b, c = int(rng.integers(1, 5)), int(rng.integers(1, 70))
    return rng.random((b, c)) < rng.uniform(0.05, 0.95), int(rng.integers(1, c + 1))


@kernel(reference=_first_valid_numpy, example=_valid_example)
def first_valid(valid: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_first_valid_numpy`, which documents it, in one compiled pass (the same indices)."""
    b, c = valid.shape
    order = np.empty((b, count), dtype=np.int64)
    enough = np.empty(b, dtype=np.bool_)
    for w in range(b):
        k = 0
        for j in range(c):  # the valid candidates in order, then the others (a stable sort of ~valid)
            if valid[w, j] and k < count:
                order[w, k] = j
                k += 1
        enough[w] = k >= count
        for j in range(c):
            if k >= count:
                break
            if not valid[w, j]:
                order[w, k] = j
                k += 1
    return order, enough


def generate_static_obstacles(
    params: StaticObstacleParams,
    workspace: WorkspaceParams,
    keep_x: np.ndarray,
    keep_y: np.ndarray,
    rng: RandomSource,
) -> StaticObstacleState:
    """Static obstacles: the explicit circles, or a seeded random layout.

    Random obstacles lie inside the workspace and keep ``params.clearance``
    from every keep-out point (AUV starts, capture points, the target).

    Args:
        params: Obstacle parameters.
        workspace: Workspace size.
        keep_x: ``(B, P)`` keep-out points x.
        keep_y: ``(B, P)`` keep-out points y.
        rng: The env's generator.

    Returns:
        ``(B, M)`` obstacles.

    Raises:
        LayoutError: No layout with the requested clearance was found.
    """
    batch = keep_x.shape[0]
    if params.circles is not None:
        c = np.asarray(params.circles, dtype=np.float64).reshape(-1, 3)
        tile = np.broadcast_to(c, (batch, *c.shape))
        return StaticObstacleState(x=tile[..., 0].copy(), y=tile[..., 1].copy(), radius=tile[..., 2].copy())
    m = params.count
    out_x = np.zeros((batch, m))
    out_y = np.zeros((batch, m))
    out_r = np.zeros((batch, m))
    todo = np.arange(batch)
    lo, hi = params.radius_range
    for _ in range(_MAX_ROUNDS):
        if todo.size == 0 or m == 0:
            break
        shape = (todo.size, max(_CANDIDATES, 4 * m))
        sub = rows_of(rng, todo)  # only the worlds still without a layout draw again
        r = sub.uniform(lo, hi, size=shape)
        x = r + sub.random(shape) * np.maximum(workspace.width - 2 * r, 0.0)
        y = r + sub.random(shape) * np.maximum(workspace.height - 2 * r, 0.0)
        valid = clear_of(x, y, r, keep_x[todo], keep_y[todo], float(params.clearance))
        order, enough = first_valid(valid, m)
        done = todo[enough]
        rows = np.arange(order.shape[0])[:, None]
        out_x[done] = x[rows, order][enough]
        out_y[done] = y[rows, order][enough]
        out_r[done] = r[rows, order][enough]
        todo = todo[~enough]
    else:
        if todo.size:
            raise LayoutError(
                f"could not place {m} static obstacles with clearance {params.clearance}: "
                "lower static_obstacles.count, radius_range or clearance"
            )
    return StaticObstacleState(x=out_x, y=out_y, radius=out_r)


def init_moving_obstacles(
    params: MovingObstacleParams,
    workspace: WorkspaceParams,
    keep_x: np.ndarray,
    keep_y: np.ndarray,
    rng: RandomSource,
) -> MovingObstacleState:
    """Draw moving obstacles, each starting ``params.clearance`` away from the keep-out points.

    Args:
        params: Moving obstacle parameters.
        workspace: Workspace size.
        keep_x: ``(B, P)`` keep-out points x.
        keep_y: ``(B, P)`` keep-out points y.
        rng: The env's generator.

    Returns:
        ``(B, O)`` obstacles.
    """
    batch, count = keep_x.shape[0], params.count
    if params.obstacles is not None:
        return _placed_moving_obstacles(params, batch)
    state, valid = _draw_moving_candidates(params, workspace, keep_x, keep_y, rng)
    missing = ~valid
    for _ in range(_MAX_ROUNDS - 1):
        todo = np.flatnonzero(missing.any(axis=1))
        if todo.size == 0:
            return state
        # Only the worlds still missing an obstacle draw again, so that each
        # world's draws do not depend on the other worlds of the batch.
        drawn, valid = _draw_moving_candidates(params, workspace, keep_x[todo], keep_y[todo], rows_of(rng, todo))
        take = missing[todo] & valid
        for f in dataclasses.fields(drawn):
            mine = getattr(state, f.name)
            mine[todo] = np.where(take, getattr(drawn, f.name), mine[todo])
        missing[todo] &= ~valid
    if not missing.any():
        return state
    raise LayoutError(
        f"could not place {count} moving obstacles with clearance {params.clearance}: "
        "lower moving_obstacles.clearance or radius"
    )


def _placed_moving_obstacles(params: MovingObstacleParams, batch: int) -> MovingObstacleState:
    """The hand-placed obstacles of ``params.obstacles``, the same in every world."""
    specs = params.obstacles or ()
    count = len(specs)

    def column(values: list[float]) -> np.ndarray:
        return np.broadcast_to(np.asarray(values, dtype=np.float64), (batch, count)).copy()

    px = [s.position[0] for s in specs]
    py = [s.position[1] for s in specs]
    ex = [(s.end or s.position)[0] for s in specs]
    ey = [(s.end or s.position)[1] for s in specs]
    sense = [-1.0 if s.clockwise else 1.0 for s in specs]
    x, y = [], []
    for s, ax, ay, bx, by in zip(specs, px, py, ex, ey, strict=True):  # once per episode, not per step
        if s.motion == "orbit":
            x.append(ax + s.orbit_radius * np.cos(s.phase))
            y.append(ay + s.orbit_radius * np.sin(s.phase))
        elif s.motion == "patrol":
            x.append(ax + s.phase * (bx - ax))
            y.append(ay + s.phase * (by - ay))
        else:
            x.append(ax)
            y.append(ay)
    return MovingObstacleState(
        x=column(x),
        y=column(y),
        vx=np.zeros((batch, count)),
        vy=np.zeros((batch, count)),
        radius=column([s.radius for s in specs]),
        speed=column([s.speed for s in specs]),
        heading=column([s.heading for s in specs]),
        anchor_x=column(px),
        anchor_y=column(py),
        end_x=column(ex),
        end_y=column(ey),
        phase=column([s.phase for s in specs]),
        direction=column(sense),
        orbit_radius=column([s.orbit_radius for s in specs]),
    )


@functools.lru_cache(maxsize=64)
def _form_codes(forms: tuple[str, ...]) -> tuple[np.ndarray, bool, bool]:
    """Form codes ``(O,)`` (read-only) and whether any orbits or patrols, once per form tuple rather than per reset."""
    codes = np.array([FORM_CODES[f] for f in forms], dtype=np.int64)
    codes.flags.writeable = False
    return codes, "orbit" in forms, "patrol" in forms


_CANDIDATE_FIELDS = (
    "x", "y", "speed", "heading", "anchor_x", "anchor_y", "end_x", "end_y", "phase", "direction", "orbit_radius",
)  # fmt: skip


def _candidate_trig(u: np.ndarray, has_orbit: bool, has_patrol: bool) -> tuple[np.ndarray, ...]:
    """``(cos_h, sin_h, cos_a, sin_a)`` of :func:`moving_candidates_numpy` from its draws ``u``.

    The sines and cosines are taken in numpy (the kernel does no
    trigonometry): of the heading for patrol ends, of the start angle for
    orbits; empty where no obstacle needs them.
    """
    none = np.empty((0, 0, 0))
    heading = (2.0 * u[1] - 1.0) * np.pi if has_patrol else none
    angle = (2.0 * u[7] - 1.0) * np.pi if has_orbit else none
    return np.cos(heading), np.sin(heading), np.cos(angle), np.sin(angle)


def _draw_moving_candidates(
    params: MovingObstacleParams,
    workspace: WorkspaceParams,
    keep_x: np.ndarray,
    keep_y: np.ndarray,
    rng: RandomSource,
) -> tuple[MovingObstacleState, np.ndarray]:
    """One round of rejection sampling: the first valid of a few candidates per obstacle, and which succeeded."""
    batch, count = keep_x.shape[0], params.count
    forms, has_orbit, has_patrol = _form_codes(params.forms)
    # One draw for every parameter; each form then uses the rows it needs.
    # Drawn batch-first (world b's numbers in row b), then parameter-first.
    u = np.ascontiguousarray(rng.random((batch, 8, count, _MOVING_CANDIDATES)).transpose(1, 0, 2, 3))
    w, h = float(workspace.width), float(workspace.height)
    fields, valid = moving_candidates(
        u, *_candidate_trig(u, has_orbit, has_patrol), forms, has_orbit, has_patrol, *map(float, (*params.speed_range, *params.orbit_radius_range, *params.patrol_length_range)),
        w, h, float(params.radius), keep_x, keep_y, float(params.clearance),
    )  # fmt: skip
    values = dict(zip(_CANDIDATE_FIELDS, fields, strict=True))
    drawn = MovingObstacleState(
        vx=np.zeros((batch, count)),
        vy=np.zeros((batch, count)),
        radius=np.full((batch, count), float(params.radius)),
        **values,
    )
    return drawn, valid


def moving_candidates_numpy(
    u: np.ndarray, cos_h: np.ndarray, sin_h: np.ndarray, cos_a: np.ndarray, sin_a: np.ndarray, forms: np.ndarray,
    has_orbit: bool, has_patrol: bool, speed_lo: float, speed_hi: float, orbit_lo: float, orbit_hi: float,
    patrol_lo: float, patrol_hi: float, w: float, h: float, r: float, keep_x: np.ndarray, keep_y: np.ndarray,
    clearance: float,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The candidates of one round and the first valid one per obstacle (the numpy reference of :data:`moving_candidates`).

    Args:
        u: ``(8, B, O, C)`` uniform numbers: speed, heading, direction, orbit
            radius, anchor x, anchor y, patrol length, patrol fraction or orbit angle.
        cos_h: ``(B, O, C)`` cosine of the heading ``(2 u[1] - 1) pi``; empty without patrols.
        sin_h: Its sine.
        cos_a: Cosine of the orbit angle ``(2 u[7] - 1) pi``; empty without orbits.
        sin_a: Its sine.
        forms: ``(O,)`` form codes (:data:`FORM_CODES`).
        has_orbit: Some obstacle orbits.
        has_patrol: Some obstacle patrols.
        speed_lo: Lowest speed.
        speed_hi: Highest speed.
        orbit_lo: Smallest orbit radius.
        orbit_hi: Largest orbit radius.
        patrol_lo: Shortest patrol.
        patrol_hi: Longest patrol.
        w: Workspace width.
        h: Workspace height.
        r: The obstacles' radius.
        keep_x: ``(B, P)`` keep-out points x.
        keep_y: ``(B, P)`` keep-out points y.
        clearance: Gap kept from the keep-out points.

    Returns:
        ``(fields, valid)``: ``(11, B, O)`` the picked candidate's
        :data:`_CANDIDATE_FIELDS` (the first valid one, else the first) and
        ``(B, O)`` whether any candidate was valid.
    """
    shape = u.shape[1:]
    batch, count = shape[0], shape[1]
    speed = speed_lo + u[0] * (speed_hi - speed_lo)
    heading = (2.0 * u[1] - 1.0) * np.pi
    direction = np.where(u[2] < 0.5, -1.0, 1.0)
    orbit_radius = orbit_lo + u[3] * (orbit_hi - orbit_lo)
    # Orbit centres are drawn so that the whole orbit stays inside when it fits.
    margin = np.minimum(orbit_radius + r, min(w, h) / 2) if has_orbit else np.full(shape, min(r, min(w, h) / 2))
    ax = margin + u[4] * (w - 2 * margin)
    ay = margin + u[5] * (h - 2 * margin)
    x, y, phase = ax, ay, np.zeros(shape)
    ex, ey = ax, ay
    form = forms[None, :, None]
    if has_patrol:
        length = patrol_lo + u[6] * (patrol_hi - patrol_lo)
        ex = np.clip(ax + length * cos_h, r, w - r)
        ey = np.clip(ay + length * sin_h, r, h - r)
        is_patrol = form == FORM_CODES["patrol"]
        fraction = u[7]
        x = np.where(is_patrol, ax + fraction * (ex - ax), x)
        y = np.where(is_patrol, ay + fraction * (ey - ay), y)
        phase = np.where(is_patrol, fraction, phase)
    if has_orbit:
        is_orbit = form == FORM_CODES["orbit"]
        angle = (2.0 * u[7] - 1.0) * np.pi
        x = np.where(is_orbit, ax + orbit_radius * cos_a, x)
        y = np.where(is_orbit, ay + orbit_radius * sin_a, y)
        phase = np.where(is_orbit, angle, phase)
    valid = (x >= r) & (x <= w - r) & (y >= r) & (y <= h - r)
    flat = (batch, count * shape[2])
    radius = np.full(flat, r)
    valid &= _clear_of_numpy(x.reshape(flat), y.reshape(flat), radius, keep_x, keep_y, clearance).reshape(shape)
    pick = np.argmax(valid, axis=2)
    rows, cols = np.arange(batch)[:, None], np.arange(count)[None, :]
    every = (x, y, speed, heading, ax, ay, ex, ey, phase, direction, orbit_radius)
    return np.stack([a[rows, cols, pick] for a in every]), valid.any(axis=2)


def _candidates_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`moving_candidates`: mixed forms in a small box, keep-out points among them."""
    b, o, c, p = int(rng.integers(1, 4)), int(rng.integers(1, 6)), int(rng.integers(1, 9)), int(rng.integers(0, 8))
    u = rng.random((8, b, o, c))
    forms = rng.integers(0, 4, o)
    has_orbit, has_patrol = bool((forms == FORM_CODES["orbit"]).any()), bool((forms == FORM_CODES["patrol"]).any())
    w, h = float(rng.uniform(40, 120)), float(rng.uniform(40, 120))
    return (
        u, *_candidate_trig(u, has_orbit, has_patrol), forms, has_orbit, has_patrol,
        1.0, 6.0, 5.0, 40.0, 10.0, 80.0, w, h, float(rng.uniform(1, 8)),
        rng.uniform(0, w, (b, p)), rng.uniform(0, h, (b, p)), float(rng.uniform(0, 15)),
    )  # fmt: skip


@kernel(reference=moving_candidates_numpy, example=_candidates_example, helpers=(_clear_point,))
def moving_candidates(
    u: np.ndarray, cos_h: np.ndarray, sin_h: np.ndarray, cos_a: np.ndarray, sin_a: np.ndarray, forms: np.ndarray,
    has_orbit: bool, has_patrol: bool, speed_lo: float, speed_hi: float, orbit_lo: float, orbit_hi: float,
    patrol_lo: float, patrol_hi: float, w: float, h: float, r: float, keep_x: np.ndarray, keep_y: np.ndarray,
    clearance: float,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`moving_candidates_numpy`, which documents it, in one compiled pass (bit-identical)."""
    _, batch, count, num = u.shape
    fields = np.empty((11, batch, count))
    valid_any = np.zeros((batch, count), dtype=np.bool_)
    half = min(w, h) / 2
    fixed_margin = min(r, half)
    bound = r + clearance
    bound2 = bound * bound
    hi_x, hi_y = w - r, h - r
    value = np.empty(11)
    for b in range(batch):
        for o in range(count):
            for c in range(num):
                speed = speed_lo + u[0, b, o, c] * (speed_hi - speed_lo)
                heading = (2.0 * u[1, b, o, c] - 1.0) * np.pi
                direction = -1.0 if u[2, b, o, c] < 0.5 else 1.0
                orbit_radius = orbit_lo + u[3, b, o, c] * (orbit_hi - orbit_lo)
                margin = fixed_margin
                if has_orbit:
                    margin = orbit_radius + r
                    margin = margin if margin <= half else half
                ax = margin + u[4, b, o, c] * (w - 2 * margin)
                ay = margin + u[5, b, o, c] * (h - 2 * margin)
                x, y, phase, ex, ey = ax, ay, 0.0, ax, ay
                if has_patrol:
                    length = patrol_lo + u[6, b, o, c] * (patrol_hi - patrol_lo)
                    ex = ax + length * cos_h[b, o, c]
                    ex = ex if ex > r else r  # np.clip: max then min
                    ex = ex if ex < hi_x else hi_x
                    ey = ay + length * sin_h[b, o, c]
                    ey = ey if ey > r else r
                    ey = ey if ey < hi_y else hi_y
                    if forms[o] == 2:  # patrol
                        fraction = u[7, b, o, c]
                        x, y, phase = ax + fraction * (ex - ax), ay + fraction * (ey - ay), fraction
                if has_orbit and forms[o] == 1:  # orbit
                    x = ax + orbit_radius * cos_a[b, o, c]
                    y = ay + orbit_radius * sin_a[b, o, c]
                    phase = (2.0 * u[7, b, o, c] - 1.0) * np.pi
                ok = x >= r and x <= hi_x and y >= r and y <= hi_y and _clear_point(x, y, keep_x, keep_y, b, bound2)
                if c == 0 or ok:
                    value[0], value[1], value[2], value[3] = x, y, speed, heading
                    value[4], value[5], value[6], value[7] = ax, ay, ex, ey
                    value[8], value[9], value[10] = phase, direction, orbit_radius
                if ok:
                    valid_any[b, o] = True
                    break
            for k in range(11):
                fields[k, b, o] = value[k]
    return fields, valid_any


def _reflect_in_box(
    x: np.ndarray,
    y: np.ndarray,
    heading: np.ndarray,
    lo_x: float | np.ndarray,
    hi_x: float | np.ndarray,
    lo_y: float | np.ndarray,
    hi_y: float | np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mirror positions that left the box back inside and flip the heading component (the numpy reference of :data:`reflect_in_box`)."""
    over_x = (x < lo_x) | (x > hi_x)
    over_y = (y < lo_y) | (y > hi_y)
    if not np.logical_or.reduce(over_x | over_y, axis=None):
        return x, y, heading
    x = np.where(x < lo_x, 2 * lo_x - x, np.where(x > hi_x, 2 * hi_x - x, x))
    y = np.where(y < lo_y, 2 * lo_y - y, np.where(y > hi_y, 2 * hi_y - y, y))
    heading = np.where(over_x, np.pi - heading, heading)
    heading = np.where(over_y, -heading, heading)
    # A step longer than the box could still be outside after one mirror.
    return np.clip(x, lo_x, hi_x), np.clip(y, lo_y, hi_y), heading


def _reflect_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`reflect_in_box`: points inside, just outside and far outside the box."""
    b, n = int(rng.integers(1, 4)), int(rng.integers(1, 7))
    lo, hi = float(rng.uniform(0, 10)), float(rng.uniform(50, 300))
    x, y = rng.uniform(lo - 2 * hi, 3 * hi, (2, b, n))
    inside = rng.random((b, n)) < 0.5
    x = np.where(inside, rng.uniform(lo, hi, (b, n)), x)
    return x, y, rng.uniform(-np.pi, np.pi, (b, n)), lo, hi, lo, float(rng.uniform(50, 300))


@kernel(reference=_reflect_in_box, example=_reflect_example)
def reflect_in_box(
    x: np.ndarray,
    y: np.ndarray,
    heading: np.ndarray,
    lo_x: float,
    hi_x: float,
    lo_y: float,
    hi_y: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_reflect_in_box` with scalar bounds in one compiled pass (bit-identical; new arrays)."""
    b, n = x.shape
    out_x = np.empty((b, n))
    out_y = np.empty((b, n))
    out_h = np.empty((b, n))
    for w in range(b):
        for i in range(n):
            xi, yi, h = x[w, i], y[w, i], heading[w, i]
            over_x = xi < lo_x or xi > hi_x
            over_y = yi < lo_y or yi > hi_y
            if over_x:
                xi = 2 * lo_x - xi if xi < lo_x else 2 * hi_x - xi
                h = np.pi - h
            if over_y:
                yi = 2 * lo_y - yi if yi < lo_y else 2 * hi_y - yi
                h = -h
            if over_x or over_y:  # np.clip after the mirror: max(x, lo) then min(., hi), as numpy's clip loop
                xi = xi if xi > lo_x else lo_x
                xi = xi if xi < hi_x else hi_x
                yi = yi if yi > lo_y else lo_y
                yi = yi if yi < hi_y else hi_y
            out_x[w, i], out_y[w, i], out_h[w, i] = xi, yi, h
    return out_x, out_y, out_h


class MovingObstacleStepper:
    """Advances moving obstacles; built once per config so the per-form index sets are precomputed.

    Args:
        params: Moving obstacle parameters.
        workspace: Workspace size.
    """

    def __init__(self, params: MovingObstacleParams, workspace: WorkspaceParams) -> None:
        forms = np.array([FORM_CODES[f] for f in params.forms], dtype=np.int64)
        self._groups: list[tuple[int, slice | np.ndarray]] = []
        for code in np.unique(forms):
            index = np.flatnonzero(forms == code)
            self._groups.append((int(code), slice(None) if index.size == forms.size else index))
        self._turn_std = params.turn_std
        self._workspace = workspace
        self._per_obstacle_radius = params.obstacles is not None
        r = params.radius
        self._box = (r, workspace.width - r, r, workspace.height - r)

    def __call__(self, obs: MovingObstacleState, rng: RandomSource, dt: float) -> None:
        """Advance every moving obstacle by one step, in place."""
        old_x, old_y = obs.x, obs.y
        if len(self._groups) > 1:
            obs.x, obs.y = old_x.copy(), old_y.copy()
        for code, idx in self._groups:
            speed = obs.speed[:, idx]
            if code in (FORM_CODES["linear"], FORM_CODES["random_walk"]):
                heading = old_heading = obs.heading[:, idx]
                if code == FORM_CODES["random_walk"] and self._turn_std > 0:
                    heading = heading + rng.normal(0.0, self._turn_std, size=heading.shape)
                step = speed * dt if dt != 1.0 else speed  # x * 1.0 is x: skip it at the paper's dt = 1
                x = obs.x[:, idx] + step * np.cos(heading)
                y = obs.y[:, idx] + step * np.sin(heading)
                if self._per_obstacle_radius:  # hand-placed obstacles have their own radii
                    r = obs.radius[:, idx]
                    x, y, heading = _reflect_in_box(
                        x, y, heading, r, self._workspace.width - r, r, self._workspace.height - r
                    )
                else:
                    x, y, heading = reflect_in_box(x, y, heading, *self._box)
                if heading is not old_heading:  # neither turned nor reflected: nothing to write back
                    obs.heading[:, idx] = heading
            elif code == FORM_CODES["orbit"]:
                rho = obs.orbit_radius[:, idx]
                phase = obs.phase[:, idx] + obs.direction[:, idx] * speed * dt / rho
                obs.phase[:, idx] = phase
                x = obs.anchor_x[:, idx] + rho * np.cos(phase)
                y = obs.anchor_y[:, idx] + rho * np.sin(phase)
            else:  # patrol
                ax, ay = obs.anchor_x[:, idx], obs.anchor_y[:, idx]
                ex, ey = obs.end_x[:, idx], obs.end_y[:, idx]
                length = np.maximum(np.hypot(ex - ax, ey - ay), 1e-9)
                phase = obs.phase[:, idx] + obs.direction[:, idx] * speed * dt / length
                direction = np.where(phase > 1, -1.0, np.where(phase < 0, 1.0, obs.direction[:, idx]))
                phase = np.where(phase > 1, 2 - phase, np.where(phase < 0, -phase, phase))
                phase = np.clip(phase, 0.0, 1.0)
                obs.phase[:, idx] = phase
                obs.direction[:, idx] = direction
                x = ax + phase * (ex - ax)
                y = ay + phase * (ey - ay)
            if isinstance(idx, slice):  # one form for all: rebind instead of copying in
                obs.x, obs.y = x, y
            else:
                obs.x[:, idx] = x
                obs.y[:, idx] = y
        obs.vx = obs.x - old_x
        obs.vy = obs.y - old_y
        if dt != 1.0:
            obs.vx /= dt
            obs.vy /= dt
