"""What each AUV perceives: sonar ranges inside its field of view, and the current at its position.

The sonar casts ``num_beams`` rays spread evenly over ``[-half_angle,
half_angle]`` around the heading (a single beam looks straight ahead). Each
ray returns the distance to the first static obstacle, moving obstacle, other
AUV (live or wrecked) or wall it meets, capped at ``sonar_range``.
"""

from __future__ import annotations

import numpy as np

from auv_capture_env.core.params import SensorParams, WorkspaceParams
from auv_capture_env.core.random import RandomSource

__all__ = ["beam_angles", "in_field_of_view", "sonar_ranges"]


def beam_angles(params: SensorParams) -> np.ndarray:
    """Beam directions relative to the heading ``(num_beams,)`` [rad]."""
    if params.num_beams == 1:
        return np.zeros(1)
    return np.linspace(-params.half_angle, params.half_angle, params.num_beams)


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
) -> np.ndarray:
    """Sonar ranges of every AUV.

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

    Returns:
        ``(B, N, num_beams)`` ranges in ``[0, sonar_range]``.
    """
    angles = heading[:, :, None] + (beam_angles(params) if beams is None else beams)  # (B, N, R)
    ux, uy = np.cos(angles), np.sin(angles)
    gx = circle_x[:, None, :] - x[:, :, None]  # (B, N, C): AUV to circle centre
    gy = circle_y[:, None, :] - y[:, :, None]
    r2 = circle_r2 if circle_r2.ndim == 3 else circle_r2[:, None, :]
    c = gx * gx + gy * gy - r2  # +inf for hidden circles: never hit
    q = gx[:, :, None, :] * ux[..., None] + gy[:, :, None, :] * uy[..., None]  # (B, N, R, C) along the beam
    with np.errstate(invalid="ignore"):
        # Entry distance q - sqrt(q^2 - c). Writing q |q| for q^2 turns circles
        # behind the AUV (q < 0) into NaN, like misses; fmin skips every NaN.
        near = q - np.sqrt(q * np.abs(q) - c[:, :, None, :])
    ranges = np.fmin.reduce(near, axis=3) if near.shape[3] else np.full(angles.shape, np.nan)
    if alive is None or not alive.all():  # a wreck may rest against (inside) an obstacle
        ranges = np.where((c <= 0).any(axis=2)[..., None], 0.0, ranges)
    rng_max = params.sonar_range
    # Walls matter only for AUVs closer to one than the sonar range.
    if (
        x.min() < rng_max
        or y.min() < rng_max
        or x.max() > workspace.width - rng_max
        or y.max() > workspace.height - rng_max
    ):
        xx, yy = x[:, :, None], y[:, :, None]
        with np.errstate(divide="ignore"):
            tx = np.abs(np.where(ux >= 0, workspace.width - xx, xx) / ux)
            ty = np.abs(np.where(uy >= 0, workspace.height - yy, yy) / uy)
        ranges = np.fmin(np.fmin(ranges, tx), ty)
    ranges = np.maximum(np.fmin(ranges, rng_max), 0.0)
    if params.range_noise_std > 0:
        if rng is None:
            raise ValueError("sonar_ranges needs rng when range_noise_std > 0")
        ranges = np.clip(ranges + rng.normal(0.0, params.range_noise_std, ranges.shape), 0.0, params.sonar_range)
    return ranges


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
