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

from collections.abc import Callable, Sequence
from typing import Any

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
    """Checks a face's actions, clips them and turns them into ``(speed_fraction, turn_fraction)``.

    Both faces end in :meth:`check_values`, which holds the value rules once:
    a discrete action in ``0..n-1``, a Box action finite and clipped to
    ``[-1, 1]``, the slots that are not active zeroed. Before it,
    :meth:`from_agents` (the parallel env's dict, agent by agent) and
    :meth:`from_array` (the vector env's array) check only what their input
    form adds: each agent's shape and dtype, or the array's.

    Args:
        config: World configuration (action mode and vehicle limits).
    """

    def __init__(self, config: EnvConfig) -> None:
        self.config = config
        self.mode = config.action_mode
        self.num_agents = config.auv.count
        if self.mode == "discrete":
            self.space: spaces.Space = spaces.Discrete(len(DISCRETE_SPEEDS) * len(DISCRETE_TURNS))
            self.num_discrete = int(self.space.n)  # type: ignore[attr-defined]
        else:
            self.space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
            self.num_discrete = 0

    def from_agents(self, agents: Sequence[str], actions: Sequence[object], active: np.ndarray) -> np.ndarray:
        """The actions of ``agents`` (the live ones, in slot order) as one checked world ``(1, N, 2)`` or ``(1, N)``.

        Args:
            agents: The live agents, whose slots are ``active``'s true entries in order.
            actions: Their actions, in the same order.
            active: ``(1, N)`` live slots.
        """
        if self.mode == "discrete":
            stacked = np.empty(len(agents), dtype=np.int64)
            n = self.num_discrete
            for i, (agent, a) in enumerate(zip(agents, actions, strict=True)):
                arr = np.asarray(a)
                if arr.shape not in ((), (1,)) or arr.dtype.kind not in "iu":
                    raise InvalidActionError(
                        f"action for {agent!r} must be an integer in 0..{n - 1} (Discrete({n})), got {a!r}"
                    )
                stacked[i] = int(arr.reshape(()))
        else:
            for agent, a in zip(agents, actions, strict=True):
                # Arrays are checked as they are; lists and tuples as numpy reads
                # them, so [True, False] or ["1", "0"] are refused like their arrays.
                if isinstance(a, np.ndarray) and a.shape == (2,) and a.dtype.kind in "fiu":
                    continue
                _check_box_action(agent, a)
            stacked = np.asarray(actions, dtype=np.float64)
        all_active = len(agents) == active.shape[1]
        if all_active:
            full = stacked[None]
        else:
            full = np.zeros((1, *active.shape[1:], *stacked.shape[1:]), dtype=stacked.dtype)
            full[active] = stacked

        def slots(bad: np.ndarray) -> str:
            return str([a for a, hit in zip(agents, bad[active].tolist(), strict=True) if hit])

        return self.check_values(full, active, all_active, slots)

    def from_array(self, actions: Any, active: np.ndarray, all_active: bool) -> np.ndarray:
        """The vector env's actions ``(B, N, 2)`` or ``(B, N)`` (``active``'s shape), checked."""
        b, n = active.shape
        shape = (b, n) if self.num_discrete else (b, n, 2)
        try:
            arr = np.asarray(actions)
        except ValueError:  # ragged nesting
            raise InvalidActionError(f"actions must be an array of shape {shape}") from None
        if self.num_discrete and (arr.shape != shape or arr.dtype.kind not in "iu"):
            raise InvalidActionError(
                f"actions must be integers of shape {shape} (Discrete({self.num_discrete}) per agent), "
                f"got dtype {arr.dtype} shape {arr.shape}"
            )
        if not self.num_discrete and (arr.shape != shape or arr.dtype.kind not in "fiu"):
            raise InvalidActionError(
                f"actions must be real numbers of shape {shape}, got dtype {arr.dtype} shape {arr.shape}"
            )

        def slots(bad: np.ndarray, limit: int = 8) -> str:
            return f"(world, agent) {[(int(w), int(a)) for w, a in np.argwhere(bad)[:limit]]}"

        return self.check_values(arr, active, all_active, slots)

    def check_values(
        self, actions: np.ndarray, active: np.ndarray, all_active: bool, slots: Callable[[np.ndarray], str]
    ) -> np.ndarray:
        """The value rules of every face, on actions of a checked shape and dtype.

        Args:
            actions: ``(B, N, 2)`` real or ``(B, N)`` integer actions.
            active: ``(B, N)`` slots the step acts on; the others are ignored, whatever they hold.
            all_active: Whether every slot is active (skips the zeroing).
            slots: Names the slots of a ``(B, N)`` mask, for the error message.

        Returns:
            A new array: ``(B, N, 2)`` float64 clipped to ``[-1, 1]``, or
            ``(B, N)`` int64; zero in the slots that are not active.

        Raises:
            InvalidActionError: A discrete action out of range, or NaN or inf,
                in an active slot (the message names the slots).
        """
        if self.num_discrete:
            bad = np.asarray(((actions < 0) | (actions >= self.num_discrete)) & active)
            if bad.any():
                values = actions[bad].tolist()
                got = values[0] if len(values) == 1 else values
                raise InvalidActionError(f"action of {slots(bad)} must be in 0..{self.num_discrete - 1}, got {got}")
            out = actions.astype(np.int64)
            if not all_active:
                out[~active] = 0
            return out
        out = np.array(actions, dtype=np.float64)  # a copy: clipped and zeroed in place
        if not all_active:
            out[~active] = 0.0
        if not np.logical_and.reduce(np.isfinite(out), axis=None):
            raise InvalidActionError(
                f"actions of {slots(np.asarray(~np.isfinite(out).all(axis=2)))} contain NaN or inf"
            )
        np.minimum(out, 1.0, out=out)
        return np.maximum(out, -1.0, out=out)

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
