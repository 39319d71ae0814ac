"""From a desired water-relative velocity to an action in any of the env's action modes.

Every scripted policy ends here, so that all of them respect the same speed
and turn limits and speak every action mode.
"""

from __future__ import annotations

import numpy as np

from auv_capture_env.core.kinematics import DISCRETE_SPEEDS, DISCRETE_TURNS, velocity_command_to_controls
from auv_capture_env.core.params import ConfigError, EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.vvs import synthesize

__all__ = ["compensate", "ground_velocity_to_action", "velocity_to_action"]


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


def compensate(
    config: EnvConfig, view: TeamView, vx: np.ndarray, vy: np.ndarray, mode: bool | str = True
) -> tuple[np.ndarray, np.ndarray]:
    """Water-relative velocity that makes the ground velocity follow ``(vx, vy)`` under the measured current.

    Args:
        config: The env's config (top speed).
        view: The AUVs' knowledge (their measured current).
        vx: ``(B, N)`` desired ground velocity x.
        vy: ``(B, N)`` desired ground velocity y.
        mode: ``"subtract"`` (or ``True``): ``v - V_c``, a plain vector difference,
            exact while the AUV can out-swim the current; ``"vvs"``: the paper's
            velocity vector synthesis (:func:`auv_capture_env.policies.vvs.synthesize`):
            swim at the desired speed with the heading that keeps the ground
            track on the desired direction; ``"none"`` (or ``False``): ignore the current.

    Returns:
        The water-relative velocity ``(vx, vy)``.
    """
    if isinstance(mode, bool):
        mode = "subtract" if mode else "none"
    if mode == "none":
        return vx, vy
    if mode == "subtract":
        return vx - view.current_u, vy - view.current_v
    if mode == "vvs":
        speed = np.minimum(np.hypot(vx, vy), config.auv.max_speed)
        result = synthesize(vx, vy, speed, view.current_u, view.current_v)
        return result.vx, result.vy
    raise ConfigError("compensate_current", f"must be 'none', 'subtract', 'vvs' or a bool, got {mode!r}")


def ground_velocity_to_action(
    config: EnvConfig, view: TeamView, vx: np.ndarray, vy: np.ndarray, compensate_current: bool | str = True
) -> np.ndarray:
    """Action for a desired ground velocity ``(vx, vy)`` (each ``(B, N)``).

    ``compensate_current`` is a mode of :func:`compensate` (``True`` =
    ``"subtract"``, ``False`` = ``"none"``, or ``"vvs"``). AUVs without a
    capture point hold still.
    """
    vx, vy = compensate(config, view, vx, vy, compensate_current)
    vx = np.where(view.has_point, vx, 0.0)
    vy = np.where(view.has_point, vy, 0.0)
    return velocity_to_action(config, view.heading, vx, vy)
