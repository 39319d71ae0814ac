"""Interception of a moving target: where an AUV should head for its capture point (our addition).

The paper's simulations use a static target; these helpers let a planner
aim at where its capture point *will be* instead of where it is.

What is assumed known: the target's position at every step (the
:class:`~auv_capture_env.core.views.TeamView` carries ``target_x`` and
``target_y``; the team shares it over the acoustic link), the capture
geometry (each capture point sits at a fixed offset from the target, so the
point moves with the target) and the AUV's own top speed. The target's
velocity is *not* given: it is estimated from the track of sightings kept
here, and the target is predicted to go on at that constant velocity.

* :class:`TargetTrack`: the last sightings of the target in B worlds and
  their constant-velocity estimate (mean velocity over the last ``window``
  steps).
* :func:`intercept_time`: the earliest time at which an AUV swimming
  straight at ``speed`` meets a point moving at constant velocity (the
  positive root of ``|D + v tau| = s tau``), capped at ``horizon``.
* :func:`predict_points`: every AUV's capture point after a given time,
  the target run straight on and reflected at the walls (as the env's
  constant-velocity target is), kept inside the workspace.
* :func:`segment_clear`: whether a straight move misses the static
  obstacles (the planner lands on a moving point only then).
* :func:`encircle_points`: the ring variant: the points pushed out along
  their directions from the target to the radius of the team's farthest AUV
  less a step, so that the team closes on the target together.

With a static target the estimated velocity is exactly zero and every
prediction is the capture point itself, bit for bit.
"""

from __future__ import annotations

import numpy as np

__all__ = ["TargetTrack", "encircle_points", "fold", "intercept_time", "predict_points", "segment_clear"]


class TargetTrack:
    """The target's last sightings in B worlds and its constant-velocity estimate.

    Args:
        batch_size: Number of worlds B.
        window: Steps over which the velocity is averaged (1: the last two sightings only).
    """

    def __init__(self, batch_size: int, window: int = 2) -> None:
        if window < 1:
            raise ValueError(f"window must be >= 1, got {window}")
        self.window = window
        self.t = np.full((batch_size, window + 1), np.nan)
        self.x = np.full((batch_size, window + 1), np.nan)
        self.y = np.full((batch_size, window + 1), np.nan)

    def copy(self) -> TargetTrack:
        """An independent copy (the planner's stages update a copy, never the memory they were given)."""
        out = TargetTrack.__new__(TargetTrack)
        out.window, out.t, out.x, out.y = self.window, self.t.copy(), self.x.copy(), self.y.copy()
        return out

    def update(self, t: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
        """Record the sightings ``(B,)`` of step ``t`` (a repeated step replaces nothing)."""
        new = ~(t == self.t[:, -1])
        for arr, value in ((self.t, t), (self.x, x), (self.y, y)):
            arr[new] = np.concatenate([arr[new, 1:], np.asarray(value, float)[new, None]], axis=1)

    def velocity(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(vx, vy, known)``, each ``(B,)``: mean velocity over the sightings held (0 where fewer than two)."""
        first = np.argmax(np.isfinite(self.t), axis=1)  # oldest sighting held
        rows = np.arange(self.t.shape[0])
        span = self.t[:, -1] - self.t[rows, first]
        known = np.isfinite(span) & (span > 0)
        safe = np.where(known, span, 1.0)
        vx = np.where(known, (self.x[:, -1] - self.x[rows, first]) / safe, 0.0)
        vy = np.where(known, (self.y[:, -1] - self.y[rows, first]) / safe, 0.0)
        return vx, vy, known


def intercept_time(
    dx: np.ndarray, dy: np.ndarray, vx: np.ndarray, vy: np.ndarray, speed: float, horizon: float
) -> np.ndarray:
    """Earliest ``tau >= 0`` with ``|(dx, dy) + (vx, vy) tau| = speed tau``, capped at ``horizon``.

    ``(dx, dy)`` is the point relative to the AUV now, ``(vx, vy)`` its
    velocity. Where the point outruns the AUV (no root) the horizon is
    returned: the AUV then heads for where the point will be then.
    """
    a = speed * speed - (vx * vx + vy * vy)
    b = dx * vx + dy * vy
    c = dx * dx + dy * dy
    disc = b * b + a * c
    # Every branch is computed for every AUV; those that do not apply may divide by ~0 or overflow
    # (a denormal b), and their inf or NaN is dropped below.
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        # a > 0 (the AUV is faster): one positive root. a <= 0: a root only when the point comes closer.
        # (>= 0 in exact arithmetic; the clamp guards an AUV already on the point against rounding)
        tau_fast = np.maximum((b + np.sqrt(np.maximum(disc, 0.0))) / np.where(a > 0, a, 1.0), 0.0)
        tau_slow = np.where(
            (b < 0) & (disc >= 0) & (a < 0), (b + np.sqrt(np.maximum(disc, 0.0))) / np.where(a < 0, a, -1.0), np.inf
        )
        tau_lin = np.where(b < 0, -c / (2 * np.where(b < 0, b, -1.0)), np.inf)  # a == 0
    tau = np.where(a > 0, tau_fast, np.where(a < 0, tau_slow, tau_lin))
    tau = np.where(np.isfinite(tau) & (tau >= 0), tau, horizon)
    return np.minimum(tau, horizon)


def fold(u: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """``u`` reflected into ``[lo, hi]`` as often as needed (a straight run bouncing off two walls)."""
    span = hi - lo
    if span <= 0:
        return np.full(np.shape(u), lo)
    m = np.mod(u - lo, 2 * span)
    return lo + np.where(m <= span, m, 2 * span - m)


def predict_points(
    point_x: np.ndarray,
    point_y: np.ndarray,
    target_x: np.ndarray,
    target_y: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    tau: np.ndarray,
    target_bounds: tuple[float, float, float, float],
    point_bounds: tuple[float, float, float, float],
) -> tuple[np.ndarray, np.ndarray]:
    """Each AUV's capture point after ``tau`` steps of the target at constant velocity: ``(x, y)``, ``(B, N)``.

    The target is run straight on for ``tau`` and reflected at the walls
    (``target_bounds``, the box its centre stays in), the point keeps its
    offset from the target and is clipped into ``point_bounds``. Where the
    velocity is zero the prediction is the point itself, bit for bit.

    Args:
        point_x: ``(B, N)`` each AUV's capture point now.
        point_y: ``(B, N)``.
        target_x: ``(B,)`` the target now.
        target_y: ``(B,)``.
        vx: ``(B,)`` estimated target velocity.
        vy: ``(B,)``.
        tau: ``(B, N)`` (or scalar) prediction time [steps].
        target_bounds: ``(x0, y0, x1, y1)`` for the target's centre.
        point_bounds: ``(x0, y0, x1, y1)`` for the predicted points.
    """
    vx, vy = vx[:, None], vy[:, None]
    tx, ty = target_x[:, None], target_y[:, None]
    fx = fold(tx + vx * tau, target_bounds[0], target_bounds[2])
    fy = fold(ty + vy * tau, target_bounds[1], target_bounds[3])
    px = np.clip(fx + (point_x - tx), point_bounds[0], point_bounds[2])
    py = np.clip(fy + (point_y - ty), point_bounds[1], point_bounds[3])
    moving = (vx != 0.0) | (vy != 0.0)
    return np.where(moving, px, point_x), np.where(moving, py, point_y)


def segment_clear(
    x0: np.ndarray,
    y0: np.ndarray,
    x1: np.ndarray,
    y1: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    radius: np.ndarray,
) -> np.ndarray:
    """Whether the segments ``(B, N)`` from ``(x0, y0)`` to ``(x1, y1)`` miss every circle ``(B, M)``."""
    if cx.shape[-1] == 0:
        return np.ones(np.shape(x0), bool)
    dx, dy = (x1 - x0)[..., None], (y1 - y0)[..., None]
    rx, ry = cx[:, None, :] - x0[..., None], cy[:, None, :] - y0[..., None]
    s = np.clip((rx * dx + ry * dy) / np.maximum(dx * dx + dy * dy, 1e-12), 0.0, 1.0)
    gap = np.hypot(rx - s * dx, ry - s * dy) - radius[:, None, :]
    return (gap > 0).all(axis=-1)


def encircle_points(
    goal_x: np.ndarray,
    goal_y: np.ndarray,
    centre_x: np.ndarray,
    centre_y: np.ndarray,
    auv_x: np.ndarray,
    auv_y: np.ndarray,
    active: np.ndarray,
    capture_radius: float,
    tighten: float,
    max_radius: float = np.inf,
    box: tuple[float, float, float, float] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Goals on a shared ring around the (predicted) target that tightens as the team closes in.

    Each active AUV's goal is moved out along the direction from
    ``centre`` (the target's predicted position) to its capture point, to the
    ring radius ``max(capture_radius, d_far - tighten)`` where ``d_far`` is
    the distance to the centre of the team's farthest active AUV, and at
    most ``max_radius``: the AUVs that arrive first wait on the ring at
    their own bearings (the escape directions stay covered) and the ring
    closes at the pace of the last. Without the cap a team still far away
    puts the ring, and so the goals, outside the workspace.

    Args:
        goal_x: ``(B, N)`` capture points (predicted) of every AUV.
        goal_y: ``(B, N)``.
        centre_x: ``(B, N)`` the target position each goal is relative to.
        centre_y: ``(B, N)``.
        auv_x: ``(B, N)`` AUV positions.
        auv_y: ``(B, N)``.
        active: ``(B, N)`` AUVs with a capture point.
        capture_radius: The capture points' radius ``r_c``.
        tighten: How far inside the farthest AUV the ring is drawn.
        max_radius: The widest ring.
        box: ``(x_min, y_min, x_max, y_max)``: goals moved out onto the ring are kept inside
            it (the capture points themselves are left where they are).
    """
    ox, oy = goal_x - centre_x, goal_y - centre_y
    norm = np.maximum(np.hypot(ox, oy), 1e-12)
    dist = np.where(active, np.hypot(auv_x - centre_x, auv_y - centre_y), -np.inf)
    ring = np.clip(dist.max(axis=1, keepdims=True) - tighten, capture_radius, max(max_radius, capture_radius))
    scale = np.where(active, ring / norm, 1.0)
    x, y = centre_x + ox * scale, centre_y + oy * scale
    if box is not None:
        widened = active & (ring > capture_radius + 1e-9)
        x = np.where(widened, np.clip(x, box[0], box[2]), x)
        y = np.where(widened, np.clip(y, box[1], box[3]), y)
    return x, y
