"""What the renderer remembers between frames: AUV trajectories and moving-obstacle trails, per world.

A :class:`TrajectoryHistory` keeps, for each world index, the positions of
the states it is given since that world's episode began; a state at ``t ==
0``, or with ``t`` below the last one seen (or another number of AUVs or
obstacles), starts a new episode. It holds numpy arrays only.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from auv_capture_env.core.state import WorldState

__all__ = ["TrajectoryHistory"]


@dataclass
class _History:
    """Positions remembered for one world since its episode began."""

    t: int
    auvs: list[np.ndarray] = field(default_factory=list)  # each (N, 2)
    moving: deque[np.ndarray] = field(default_factory=deque)  # each (O, 2)


class TrajectoryHistory:
    """AUV positions and moving-obstacle trails remembered per world (see the module docstring)."""

    def __init__(self) -> None:
        self._worlds: dict[int, _History] = {}

    def record(self, state: WorldState, world: int = 0, trail_length: int | None = None) -> None:
        """Remember the positions of world ``world`` of ``state``.

        A state at ``t == 0``, or with ``t`` below the last one seen, starts a
        new episode (the trajectories restart); a state at the same ``t`` as
        the last one replaces it. A new episode keeps the last ``trail_length``
        obstacle positions (``None``: all).
        """
        t = int(state.t[world])
        a, m = state.auvs, state.moving_obstacles
        hist = self._worlds.get(world)
        if (
            hist is None
            or t == 0
            or t < hist.t
            or (hist.auvs and hist.auvs[-1].shape[0] != a.x.shape[1])
            or (hist.moving and hist.moving[-1].shape[0] != m.x.shape[1])
        ):
            hist = _History(t=t, moving=deque(maxlen=trail_length))
            self._worlds[world] = hist
        elif t == hist.t and hist.auvs:
            hist.auvs.pop()
            hist.moving.pop()
        hist.t = t
        hist.auvs.append(np.stack([a.x[world], a.y[world]], axis=-1).astype(np.float64))
        hist.moving.append(np.stack([m.x[world], m.y[world]], axis=-1).astype(np.float64))

    def trajectory(self, world: int = 0) -> np.ndarray:
        """AUV positions remembered for world ``world``: ``(T, N, 2)`` (``T = 0`` before any state)."""
        hist = self._worlds.get(world)
        if hist is None or not hist.auvs:
            return np.zeros((0, 0, 2))
        return np.stack(hist.auvs)

    def moving_trail(self, world: int = 0) -> np.ndarray:
        """Moving obstacle positions remembered for world ``world``: ``(T, O, 2)``, at most ``trail_length`` of them."""
        hist = self._worlds.get(world)
        if hist is None or not hist.moving:
            return np.zeros((0, 0, 2))
        return np.stack(list(hist.moving))

    def clear(self) -> None:
        """Forget every trajectory and trail."""
        self._worlds.clear()
