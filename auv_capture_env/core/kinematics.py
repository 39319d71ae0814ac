"""A turning-radius vehicle moving through a current.

Controls are two fractions per AUV: ``speed_fraction`` in ``[0, 1]`` of the
maximum water-relative speed, and ``turn_fraction`` in ``[-1, 1]`` of the
largest heading change the turning radius allows at that speed,
``speed * dt / R``. The ground velocity is the water-relative velocity plus
the current at the vehicle's position at the start of the step (explicit
Euler over one step).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from auv_capture_env.core.jit import kernel
from auv_capture_env.core.params import AUVParams

__all__ = [
    "DISCRETE_SPEEDS",
    "DISCRETE_TURNS",
    "propose_motion",
    "steer",
    "velocity_command_to_controls",
    "wrap_angle",
]

# The discrete action set: speed level (fraction of max_speed) x turn fraction.
DISCRETE_SPEEDS = np.array([0.0, 0.5, 1.0])
DISCRETE_TURNS = np.array([-1.0, -0.5, 0.0, 0.5, 1.0])


def wrap_angle(angle: np.ndarray) -> np.ndarray:
    """Wrap angles to ``[-pi, pi)``."""
    return (angle + np.pi) % (2 * np.pi) - np.pi


# The numpy reference of a compiled kernel (below): kept alike by design, checked by tests/test_jit.py.
def steer_numpy(
    heading: np.ndarray,
    speed: np.ndarray,
    alive: np.ndarray,
    speed_fraction: np.ndarray,
    turn_fraction: np.ndarray,
    max_speed: float,
    speed_change_limit: float,
    turn_per_speed: float,
) -> tuple[np.ndarray, np.ndarray]:
    """New heading and water-relative speed ``(B, N)`` within the limits (the numpy reference of :data:`steer`).

    The speed is ``speed_fraction`` (clipped to ``[0, 1]``) of ``max_speed``,
    kept within ``speed_change_limit`` of the old speed when that is not
    negative, and 0 for scrapped AUVs; the heading turns by ``turn_fraction``
    (clipped to ``[-1, 1]``) of ``speed * turn_per_speed`` (``dt / R``) and
    is wrapped to ``[-pi, pi)``.
    """
    # np.minimum/np.maximum instead of np.clip: same result, far less overhead on small arrays.
    new_speed = np.minimum(np.maximum(speed_fraction, 0.0), 1.0) * max_speed
    if speed_change_limit >= 0:
        new_speed = np.clip(new_speed, speed - speed_change_limit, speed + speed_change_limit)
    if not bool(np.logical_and.reduce(alive, axis=None)):
        new_speed *= alive
    max_turn = new_speed * turn_per_speed
    new_heading = wrap_angle(heading + np.minimum(np.maximum(turn_fraction, -1.0), 1.0) * max_turn)
    return new_heading, new_speed


def _steer_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`steer`, controls beyond their ranges included."""
    b, n = int(rng.integers(1, 4)), int(rng.integers(1, 7))
    return (
        rng.uniform(-np.pi, np.pi, (b, n)), rng.uniform(0, 5, (b, n)), rng.random((b, n)) < 0.8,
        rng.uniform(-0.5, 1.5, (b, n)), rng.uniform(-1.5, 1.5, (b, n)), float(rng.uniform(1, 10)),
        float(rng.choice([-1.0, 0.0, 0.5, 2.0])), float(1.0 / rng.uniform(2, 20)),
    )  # fmt: skip


# Kernel/reference pair with steer_numpy: alike by design (AGENTS.md, "Kernels mirror numpy");
# tests/test_jit.py checks steer against it bit for bit.
@kernel(reference=steer_numpy, example=_steer_example)
def steer(
    heading: np.ndarray,
    speed: np.ndarray,
    alive: np.ndarray,
    speed_fraction: np.ndarray,
    turn_fraction: np.ndarray,
    max_speed: float,
    speed_change_limit: float,
    turn_per_speed: float,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`steer_numpy`, which documents it, in one compiled pass (bit-identical)."""
    b, n = heading.shape
    new_heading = np.empty((b, n))
    new_speed = np.empty((b, n))
    two_pi = 2 * np.pi
    # np.maximum(a, b) is a when a >= b, np.minimum(a, b) a when a <= b (signed zeros included).
    for w in range(b):
        for i in range(n):
            f = speed_fraction[w, i]
            f = f if f >= 0.0 else 0.0
            v = (f if f <= 1.0 else 1.0) * max_speed
            if speed_change_limit >= 0:
                lo, hi = speed[w, i] - speed_change_limit, speed[w, i] + speed_change_limit
                v = v if v >= lo else lo
                v = v if v <= hi else hi
            if not alive[w, i]:
                v = v * 0.0
            f = turn_fraction[w, i]
            f = f if f >= -1.0 else -1.0
            turn = (f if f <= 1.0 else 1.0) * (v * turn_per_speed)
            new_speed[w, i] = v
            new_heading[w, i] = (heading[w, i] + turn + np.pi) % two_pi - np.pi
    return new_heading, new_speed


def propose_motion(
    heading: np.ndarray,
    speed: np.ndarray,
    alive: np.ndarray,
    speed_fraction: np.ndarray,
    turn_fraction: np.ndarray,
    current_u: np.ndarray,
    current_v: np.ndarray,
    params: AUVParams,
    dt: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """Apply the controls within the speed and turn limits.

    Args:
        heading: ``(B, N)`` heading before the step [rad].
        speed: ``(B, N)`` water-relative speed before the step.
        alive: ``(B, N)`` live AUVs; scrapped ones do not move.
        speed_fraction: ``(B, N)`` in ``[0, 1]`` (clipped here).
        turn_fraction: ``(B, N)`` in ``[-1, 1]`` (clipped here).
        current_u: ``(B, N)`` current x at each AUV.
        current_v: ``(B, N)`` current y at each AUV.
        params: Vehicle limits.
        dt: Time step.

    Returns:
        ``(new_heading, new_speed, dx, dy, (cos, sin))``: the ground
        displacement of the step, zero for scrapped AUVs, and the cosine and
        sine of ``new_heading`` (the step's sensing reuses them).
    """
    limit = -1.0 if params.max_speed_change is None else float(params.max_speed_change * dt)
    new_heading, new_speed = steer(
        heading, speed, alive, speed_fraction, turn_fraction, float(params.max_speed), limit,
        float(dt / params.turn_radius),
    )  # fmt: skip
    if not bool(np.logical_and.reduce(alive, axis=None)):
        current_u, current_v = current_u * alive, current_v * alive  # wrecks do not drift
    cos_h, sin_h = np.cos(new_heading), np.sin(new_heading)
    dx = new_speed * cos_h + current_u
    dy = new_speed * sin_h + current_v
    if dt != 1.0:  # the paper's iteration is dt = 1; skip two multiplications then
        dx *= dt
        dy *= dt
    return new_heading, new_speed, dx, dy, (cos_h, sin_h)


def velocity_command_to_controls(
    heading: np.ndarray, vx: np.ndarray, vy: np.ndarray, params: AUVParams, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """Controls that follow a water-relative velocity command as closely as the limits allow.

    The speed is the command's norm (capped at ``max_speed``); the heading
    turns toward the command's direction by at most the turning-radius limit.

    Args:
        heading: ``(B, N)`` current heading [rad].
        vx: ``(B, N)`` commanded water-relative velocity x.
        vy: ``(B, N)`` commanded water-relative velocity y.
        params: Vehicle limits.
        dt: Time step.

    Returns:
        ``(speed_fraction, turn_fraction)``.
    """
    norm = np.hypot(vx, vy)
    speed_fraction = np.minimum(norm / params.max_speed, 1.0)
    max_turn = speed_fraction * params.max_speed * dt / params.turn_radius
    error = wrap_angle(np.arctan2(vy, vx) - heading)
    with np.errstate(divide="ignore", invalid="ignore"):
        turn_fraction = np.where(max_turn > 0, np.clip(error / max_turn, -1.0, 1.0), 0.0)
    return speed_fraction, turn_fraction
