"""What each AUV is allowed to know, as arrays for B worlds: the input of scripted policies.

An AUV knows its own state and its teammates' states (shared over the
acoustic link), the static obstacle map (known beforehand, as in the paper),
the current measured at its own position, its sonar ranges, its assigned
capture point and the target's position. Moving obstacles appear only where
its sonar field of view covers them this step (``NaN`` elsewhere): a policy
that wants tracks keeps them itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.sensors import in_field_of_view
from auv_capture_env.core.state import WorldState

__all__ = ["TeamView", "build_team_view"]


@dataclass(frozen=True)
class TeamView:
    """The knowledge of every AUV in B worlds."""

    config: EnvConfig
    t: np.ndarray  # (B,) steps taken
    x: np.ndarray  # (B, N) every AUV's position (own and teammates')
    y: np.ndarray  # (B, N)
    heading: np.ndarray  # (B, N)
    speed: np.ndarray  # (B, N)
    alive: np.ndarray  # (B, N)
    current_u: np.ndarray  # (B, N) current measured by each AUV at its position
    current_v: np.ndarray  # (B, N)
    has_point: np.ndarray  # (B, N) bool
    point_x: np.ndarray  # (B, N) assigned capture point (own position where none)
    point_y: np.ndarray  # (B, N)
    target_x: np.ndarray  # (B,)
    target_y: np.ndarray  # (B,)
    static_x: np.ndarray  # (B, M) the static obstacle map
    static_y: np.ndarray  # (B, M)
    static_r: np.ndarray  # (B, M)
    sonar: np.ndarray  # (B, N, beams) ranges [units]
    moving_x: np.ndarray  # (B, N, O) moving obstacles seen by each AUV, NaN if unseen
    moving_y: np.ndarray  # (B, N, O)
    moving_r: np.ndarray  # (B, N, O)


def build_team_view(
    config: EnvConfig,
    state: WorldState,
    current_u: np.ndarray,
    current_v: np.ndarray,
    sonar: np.ndarray,
) -> TeamView:
    """Assemble the view from a state and the sensor readings of the same step."""
    a, cap, mob = state.auvs, state.capture, state.moving_obstacles
    has = (cap.assignment >= 0) & a.alive
    k = np.where(has, cap.assignment, 0)
    px = np.where(has, np.take_along_axis(cap.x, k, axis=1), a.x)
    py = np.where(has, np.take_along_axis(cap.y, k, axis=1), a.y)
    seen = in_field_of_view(a.x, a.y, a.heading, mob.x, mob.y, mob.radius, config.sensors) & a.alive[..., None]
    nan = np.nan
    return TeamView(
        config=config,
        t=state.t.copy(),
        x=a.x.copy(),
        y=a.y.copy(),
        heading=a.heading.copy(),
        speed=a.speed.copy(),
        alive=a.alive.copy(),
        current_u=np.array(current_u, copy=True),
        current_v=np.array(current_v, copy=True),
        has_point=has,
        point_x=px,
        point_y=py,
        target_x=state.target.x.copy(),
        target_y=state.target.y.copy(),
        static_x=state.static_obstacles.x.copy(),
        static_y=state.static_obstacles.y.copy(),
        static_r=state.static_obstacles.radius.copy(),
        sonar=np.array(sonar, copy=True),
        moving_x=np.where(seen, mob.x[:, None, :], nan),
        moving_y=np.where(seen, mob.y[:, None, :], nan),
        moving_r=np.where(seen, mob.radius[:, None, :], nan),
    )
