"""Action spaces and their decoding into the core's controls.

=========== =========================== ==========================================
mode        space                       meaning
=========== =========================== ==========================================
speed_turn  Box(-1, 1, (2,), float32)   ``a[0]``: speed, -1 = stop .. 1 = max_speed;
                                        ``a[1]``: turn, -1 = hardest right .. 1 =
                                        hardest left allowed by the turning radius
velocity    Box(-1, 1, (2,), float32)   water-relative velocity command
                                        ``a * max_speed`` (norm capped at
                                        max_speed); the heading turns toward it
                                        within the turn limit
discrete    Discrete(15)                ``speed = SPEEDS[a // 5]``,
                                        ``turn = TURNS[a % 5]`` (see below)
=========== =========================== ==========================================

Box actions outside ``[-1, 1]`` are clipped. Non-finite values, wrong shapes
and non-numeric dtypes raise :class:`InvalidActionError`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from gymnasium import spaces

from auv_capture_env.core.kinematics import DISCRETE_SPEEDS, DISCRETE_TURNS, velocity_command_to_controls
from auv_capture_env.core.params import EnvConfig

__all__ = ["DISCRETE_SPEEDS", "DISCRETE_TURNS", "ActionDecoder", "InvalidActionError"]


class InvalidActionError(ValueError):
    """An action is malformed (wrong shape, dtype or a non-finite value) or addressed to no live agent."""


def _check_box_action(agent: str, action: object) -> None:
    """Raise :class:`InvalidActionError` unless ``action`` is two real numbers."""
    try:
        arr = np.asarray(action)
    except ValueError:  # ragged nesting
        raise InvalidActionError(f"action for {agent!r} must be 2 real numbers, got {action!r}") from None
    if arr.shape != (2,):
        raise InvalidActionError(f"action for {agent!r} must have shape (2,), got shape {arr.shape}: {action!r}")
    if arr.dtype.kind not in "fiu":
        raise InvalidActionError(f"action for {agent!r} must be real numbers, got dtype {arr.dtype}: {action!r}")


class ActionDecoder:
    """Validates per-agent actions and turns them into ``(speed_fraction, turn_fraction)``.

    Args:
        config: World configuration (action mode and vehicle limits).
    """

    def __init__(self, config: EnvConfig) -> None:
        self.config = config
        self.mode = config.action_mode
        if self.mode == "discrete":
            self.space: spaces.Space = spaces.Discrete(len(DISCRETE_SPEEDS) * len(DISCRETE_TURNS))
        else:
            self.space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)

    def stack(self, agents: Sequence[str], actions: Sequence[object]) -> np.ndarray:
        """Validate and stack the actions of ``agents`` into ``(len(agents), 2)`` or ``(len(agents),)``."""
        if self.mode == "discrete":
            out = np.empty(len(agents), dtype=np.int64)
            n = self.space.n  # type: ignore[attr-defined]
            for i, (agent, a) in enumerate(zip(agents, actions, strict=True)):
                arr = np.asarray(a)
                if arr.shape not in ((), (1,)) or arr.dtype.kind not in "iu":
                    raise InvalidActionError(
                        f"action for {agent!r} must be an integer in 0..{n - 1} (Discrete({n})), got {a!r}"
                    )
                value = int(arr.reshape(()))
                if not 0 <= value < n:
                    raise InvalidActionError(f"action for {agent!r} must be in 0..{n - 1}, got {value}")
                out[i] = value
            return out
        for agent, a in zip(agents, actions, strict=True):
            # Arrays are checked as they are; lists and tuples as numpy reads
            # them, so [True, False] or ["1", "0"] are refused like their arrays.
            if isinstance(a, np.ndarray) and a.shape == (2,) and a.dtype.kind in "fiu":
                continue
            _check_box_action(agent, a)
        arr = np.asarray(actions, dtype=np.float64)
        if not np.logical_and.reduce(np.isfinite(arr), axis=None):
            bad = [agent for agent, row in zip(agents, arr, strict=True) if not np.isfinite(row).all()]
            raise InvalidActionError(f"actions for {bad} contain NaN or inf")
        np.minimum(arr, 1.0, out=arr)
        return np.maximum(arr, -1.0, out=arr)

    def to_controls(self, actions: np.ndarray, heading: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Decode stacked actions ``(B, N, 2)`` or ``(B, N)`` into controls ``(B, N)`` each."""
        if self.mode == "speed_turn":
            return (actions[..., 0] + 1.0) * 0.5, actions[..., 1]
        if self.mode == "velocity":
            vmax = self.config.auv.max_speed
            return velocity_command_to_controls(
                heading, actions[..., 0] * vmax, actions[..., 1] * vmax, self.config.auv, self.config.dt
            )
        n_turns = len(DISCRETE_TURNS)
        return DISCRETE_SPEEDS[actions // n_turns], DISCRETE_TURNS[actions % n_turns]
