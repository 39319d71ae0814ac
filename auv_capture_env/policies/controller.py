"""From a desired water-relative velocity to an action in any of the env's action modes.

Every scripted policy ends here, so that all of them respect the same speed
and turn limits and speak every action mode.
"""

from __future__ import annotations

import numpy as np

from auv_capture_env.core.kinematics import DISCRETE_SPEEDS, DISCRETE_TURNS, velocity_command_to_controls
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView

__all__ = ["ground_velocity_to_action", "velocity_to_action"]


def velocity_to_action(config: EnvConfig, heading: np.ndarray, vx: np.ndarray, vy: np.ndarray) -> np.ndarray:
    """Action that tracks the water-relative velocity ``(vx, vy)`` (each ``(B, N)``).

    Returns:
        ``(B, N, 2)`` float32 for ``speed_turn`` and ``velocity``, ``(B, N)``
        int64 (nearest speed level and turn) for ``discrete``.
    """
    vmax = config.auv.max_speed
    if config.action_mode == "velocity":
        scale = np.maximum(np.hypot(vx, vy) / vmax, 1.0)
        return np.stack([vx / vmax / scale, vy / vmax / scale], axis=-1).astype(np.float32)
    speed_fraction, turn_fraction = velocity_command_to_controls(heading, vx, vy, config.auv, config.dt)
    if config.action_mode == "speed_turn":
        return np.stack([2.0 * speed_fraction - 1.0, turn_fraction], axis=-1).astype(np.float32)
    s = np.abs(speed_fraction[..., None] - DISCRETE_SPEEDS).argmin(axis=-1)
    k = np.abs(turn_fraction[..., None] - DISCRETE_TURNS).argmin(axis=-1)
    return (s * len(DISCRETE_TURNS) + k).astype(np.int64)


def ground_velocity_to_action(
    config: EnvConfig, view: TeamView, vx: np.ndarray, vy: np.ndarray, compensate_current: bool = True
) -> np.ndarray:
    """Action for a desired ground velocity ``(vx, vy)`` (each ``(B, N)``).

    With ``compensate_current`` the measured current is subtracted, so the
    water-relative command makes the ground track follow ``(vx, vy)`` while
    the AUV can out-swim the current (a plain vector subtraction, not the
    paper's VVS). AUVs without a capture point hold still.
    """
    if compensate_current:
        vx = vx - view.current_u
        vy = vy - view.current_v
    vx = np.where(view.has_point, vx, 0.0)
    vy = np.where(view.has_point, vy, 0.0)
    return velocity_to_action(config, view.heading, vx, vy)
