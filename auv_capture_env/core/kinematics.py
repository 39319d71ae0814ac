"""A turning-radius vehicle moving through a current.

Controls are two fractions per AUV: ``speed_fraction`` in ``[0, 1]`` of the
maximum water-relative speed, and ``turn_fraction`` in ``[-1, 1]`` of the
largest heading change the turning radius allows at that speed,
``speed * dt / R``. The ground velocity is the water-relative velocity plus
the current at the vehicle's position at the start of the step (explicit
Euler over one step).
"""

from __future__ import annotations

import numpy as np

from auv_capture_env.core.params import AUVParams

__all__ = [
    "DISCRETE_SPEEDS",
    "DISCRETE_TURNS",
    "propose_motion",
    "velocity_command_to_controls",
    "wrap_angle",
]

# The discrete action set: speed level (fraction of max_speed) x turn fraction.
DISCRETE_SPEEDS = np.array([0.0, 0.5, 1.0])
DISCRETE_TURNS = np.array([-1.0, -0.5, 0.0, 0.5, 1.0])


def wrap_angle(angle: np.ndarray) -> np.ndarray:
    """Wrap angles to ``[-pi, pi)``."""
    return (angle + np.pi) % (2 * np.pi) - np.pi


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
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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
        ``(new_heading, new_speed, dx, dy)``: the ground displacement of the
        step, zero for scrapped AUVs.
    """
    # np.minimum/np.maximum instead of np.clip: same result, far less overhead on small arrays.
    new_speed = np.minimum(np.maximum(speed_fraction, 0.0), 1.0) * params.max_speed
    if params.max_speed_change is not None:
        limit = params.max_speed_change * dt
        new_speed = np.clip(new_speed, speed - limit, speed + limit)
    all_alive = bool(np.logical_and.reduce(alive, axis=None))
    if not all_alive:
        new_speed *= alive
        current_u, current_v = current_u * alive, current_v * alive  # wrecks do not drift
    max_turn = new_speed * (dt / params.turn_radius)
    new_heading = wrap_angle(heading + np.minimum(np.maximum(turn_fraction, -1.0), 1.0) * max_turn)
    dx = new_speed * np.cos(new_heading) + current_u
    dy = new_speed * np.sin(new_heading) + current_v
    if dt != 1.0:  # the paper's iteration is dt = 1; skip two multiplications then
        dx *= dt
        dy *= dt
    return new_heading, new_speed, dx, dy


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
