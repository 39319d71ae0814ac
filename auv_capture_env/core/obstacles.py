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


@kernel(reference=_clear_of_numpy, example=_clear_example)
def clear_of(
    x: np.ndarray, y: np.ndarray, radius: np.ndarray, keep_x: np.ndarray, keep_y: np.ndarray, gap: float
) -> np.ndarray:
    """:func:`_clear_of_numpy`, which documents it, in one compiled pass (bit-identical)."""
    b, c = x.shape
    p = keep_x.shape[1]
    out = np.ones((b, c), dtype=np.bool_)
    for w in range(b):
        for j in range(c):
            bound = radius[w, j] + gap
            bound2 = bound * bound
            for k in range(p):
                dx = x[w, j] - keep_x[w, k]
                dy = y[w, j] - keep_y[w, k]
                if not dx * dx + dy * dy >= bound2:
                    out[w, j] = False
                    break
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


def _draw_moving_candidates(
    params: MovingObstacleParams,
    workspace: WorkspaceParams,
    keep_x: np.ndarray,
    keep_y: np.ndarray,
    rng: RandomSource,
) -> tuple[MovingObstacleState, np.ndarray]:
    """One round of rejection sampling: the first valid of a few candidates per obstacle, and which succeeded."""
    batch, count = keep_x.shape[0], params.count
    w, h, r = workspace.width, workspace.height, params.radius
    forms, has_orbit, has_patrol = _form_codes(params.forms)
    shape = (batch, count, _MOVING_CANDIDATES)
    # One draw for every parameter; each form then uses the rows it needs.
    # Drawn batch-first (world b's numbers in row b), then parameter-first.
    u = rng.random((batch, 8, *shape[1:])).transpose(1, 0, 2, 3)
    lo, hi = params.speed_range
    speed = lo + u[0] * (hi - lo)
    heading = (2.0 * u[1] - 1.0) * np.pi
    direction = np.where(u[2] < 0.5, -1.0, 1.0)
    lo, hi = params.orbit_radius_range
    orbit_radius = lo + u[3] * (hi - lo)
    # Orbit centres are drawn so that the whole orbit stays inside when it fits.
    margin = np.minimum(orbit_radius + r, min(w, h) / 2) if has_orbit else np.full(shape, min(r, min(w, h) / 2))
    ax = margin + u[4] * (w - 2 * margin)
    ay = margin + u[5] * (h - 2 * margin)
    x, y, phase = ax, ay, np.zeros(shape)
    ex, ey = ax, ay
    form = forms[None, :, None]
    if has_patrol:
        lo, hi = params.patrol_length_range
        length = lo + u[6] * (hi - lo)
        ex = np.clip(ax + length * np.cos(heading), r, w - r)
        ey = np.clip(ay + length * np.sin(heading), r, h - r)
        is_patrol = form == FORM_CODES["patrol"]
        fraction = u[7]
        x = np.where(is_patrol, ax + fraction * (ex - ax), x)
        y = np.where(is_patrol, ay + fraction * (ey - ay), y)
        phase = np.where(is_patrol, fraction, phase)
    if has_orbit:
        is_orbit = form == FORM_CODES["orbit"]
        angle = (2.0 * u[7] - 1.0) * np.pi
        x = np.where(is_orbit, ax + orbit_radius * np.cos(angle), x)
        y = np.where(is_orbit, ay + orbit_radius * np.sin(angle), y)
        phase = np.where(is_orbit, angle, phase)
    valid = (x >= r) & (x <= w - r) & (y >= r) & (y <= h - r)
    flat = (batch, count * _MOVING_CANDIDATES)
    radius = np.full(flat, float(r))
    valid &= clear_of(x.reshape(flat), y.reshape(flat), radius, keep_x, keep_y, float(params.clearance)).reshape(shape)
    pick = np.argmax(valid, axis=2)
    rows, cols = np.arange(batch)[:, None], np.arange(count)[None, :]

    def take(a: np.ndarray) -> np.ndarray:
        return a[rows, cols, pick]

    drawn = MovingObstacleState(
        x=take(x),
        y=take(y),
        vx=np.zeros((batch, count)),
        vy=np.zeros((batch, count)),
        radius=np.full((batch, count), float(r)),
        speed=take(speed),
        heading=take(heading),
        anchor_x=take(ax),
        anchor_y=take(ay),
        end_x=take(ex),
        end_y=take(ey),
        phase=take(phase),
        direction=take(direction),
        orbit_radius=take(orbit_radius),
    )
    return drawn, valid.any(axis=2)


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
