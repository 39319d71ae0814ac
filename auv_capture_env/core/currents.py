"""Ocean current fields, vectorized over query points and worlds.

One interface for every model::

    field = init_current_field(params, workspace, rng, batch_size)
    u, v = current_velocity(params, workspace, field, x, y, t)

``x`` and ``y`` are ``(B, P)`` query points, ``t`` is ``(B,)`` (steps), and
``field`` holds the per-world parameters the model drew at reset (vortex
positions, amplitude jitter). All randomness comes from the generator passed
to :func:`init_current_field`.
"""

from __future__ import annotations

import math

import numpy as np

from auv_capture_env.core.params import CurrentParams, WorkspaceParams
from auv_capture_env.core.random import RandomSource

__all__ = ["current_velocity", "init_current_field", "max_current_speed"]


def init_current_field(
    params: CurrentParams, workspace: WorkspaceParams, rng: RandomSource, batch_size: int
) -> dict[str, np.ndarray]:
    """Draw the per-world parameters of the current model.

    Args:
        params: The current model.
        workspace: Workspace size (vortex centres are drawn inside it).
        rng: The env's generator.
        batch_size: Number of worlds B.

    Returns:
        Arrays keyed by name; empty for the deterministic models.
    """
    if params.kind == "piecewise":
        scale = 1.0 + rng.uniform(-params.jitter, params.jitter, size=batch_size) if params.jitter else None
        return {"amplitude_scale": np.ones(batch_size) if scale is None else scale}
    if params.kind == "vortex":
        shape = (batch_size, params.num_vortices)
        lo, hi = params.circulation_range
        sign = np.where(rng.random(shape) < 0.5, -1.0, 1.0)
        return {
            "x": rng.uniform(0.0, workspace.width, size=shape),
            "y": rng.uniform(0.0, workspace.height, size=shape),
            "circulation": sign * rng.uniform(lo, hi, size=shape),
        }
    return {}


def _piecewise_amplitude_angle(
    params: CurrentParams, field: dict[str, np.ndarray], t: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    # The paper updates the current once per `update_interval` waypoint steps,
    # so the value is sampled at the start of each hold period.
    held = np.floor_divide(t, params.update_interval) * params.update_interval
    amplitude = np.interp(held, params.times, params.magnitudes) * field["amplitude_scale"]
    angle = np.interp(held, params.times, params.angles)
    return amplitude, angle


def current_velocity(
    params: CurrentParams,
    workspace: WorkspaceParams,
    field: dict[str, np.ndarray],
    x: np.ndarray,
    y: np.ndarray,
    t: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Current velocity at query points.

    Args:
        params: The current model.
        workspace: Workspace size.
        field: Per-world parameters from :func:`init_current_field`.
        x: ``(B, P)`` query x.
        y: ``(B, P)`` query y.
        t: ``(B,)`` time [steps].

    Returns:
        ``(u, v)``, each ``(B, P)`` [units/step].
    """
    kind = params.kind
    if kind == "none":
        return np.zeros(x.shape), np.zeros(y.shape)
    if kind == "uniform":
        return (
            np.full(x.shape, params.magnitude * math.cos(params.angle)),
            np.full(y.shape, params.magnitude * math.sin(params.angle)),
        )
    if kind == "piecewise":
        amplitude, angle = _piecewise_amplitude_angle(params, field, t)
        u = (amplitude * np.cos(angle))[:, None]
        v = (amplitude * np.sin(angle))[:, None]
        return np.broadcast_to(u, x.shape).copy(), np.broadcast_to(v, y.shape).copy()
    if kind == "vortex":
        dx = x[:, :, None] - field["x"][:, None, :]  # (B, P, V)
        dy = y[:, :, None] - field["y"][:, None, :]
        r2 = np.maximum(dx * dx + dy * dy, 1e-12)
        # Lamb-Oseen: u_theta = Gamma / (2 pi r) * (1 - exp(-r^2 / r0^2)).
        factor = field["circulation"][:, None, :] / (2 * math.pi) * (-np.expm1(-r2 / params.core_radius**2)) / r2
        u = (-factor * dy).sum(axis=2) + params.magnitude * math.cos(params.angle)
        v = (factor * dx).sum(axis=2) + params.magnitude * math.sin(params.angle)
        return u, v
    if kind == "double_gyre":
        # Shadden et al.'s double gyre on [0, 2] x [0, 1], stretched over the
        # workspace; gyre_amplitude is the peak speed (pi * A in their terms).
        omega = 2 * math.pi / params.gyre_period
        s = (params.gyre_epsilon * np.sin(omega * t))[:, None]
        gx = 2.0 * x / workspace.width
        gy = y / workspace.height
        f = s * gx * gx + (1 - 2 * s) * gx
        dfdx = 2 * s * gx + (1 - 2 * s)
        u = -params.gyre_amplitude * np.sin(math.pi * f) * np.cos(math.pi * gy)
        v = params.gyre_amplitude * np.cos(math.pi * f) * np.sin(math.pi * gy) * dfdx
        return u, v
    raise ValueError(f"unknown current kind {kind!r}")  # pragma: no cover - params validates kind


def max_current_speed(params: CurrentParams) -> float:
    """An upper bound of the current speed anywhere, for normalizing observations."""
    if params.kind == "none":
        return 0.0
    if params.kind == "uniform":
        return params.magnitude
    if params.kind == "piecewise":
        return max(params.magnitudes) * (1 + params.jitter)
    if params.kind == "vortex":
        # Peak of one Lamb-Oseen vortex is about 0.638 Gamma / (2 pi r0).
        peak = 0.64 * params.circulation_range[1] / (2 * math.pi * params.core_radius)
        return params.magnitude + params.num_vortices * peak
    # Double gyre: |df/dx| <= 1 + 2 epsilon on the domain.
    return params.gyre_amplitude * (1 + 2 * params.gyre_epsilon)
