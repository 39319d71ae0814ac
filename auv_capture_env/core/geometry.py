"""What stays fixed within an episode and the step and the sonar read every step: :class:`EpisodeGeometry`.

The radii of the obstacles and the AUVs' bodies do not change during an
episode, so the distances at which an AUV touches each circle and the
squared radii its sonar sees are built once, at reset, by
:func:`episode_geometry`, and passed explicitly to
:meth:`~auv_capture_env.core.step.Simulator.step` and the sonar. Nothing is
cached on the simulator or the observation builder: a step is a function of
the state, the geometry, the actions and the random source. A batch that
restarts some of its worlds writes their new geometry into those rows
(``put_rows``, shared with the world state's dataclasses), as it does their
state.

Circle columns are, in order: the static obstacles (M), the moving obstacles
(O), the AUVs (N), as in the step's swept test and in the sonar.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auv_capture_env.core.contacts import pair_reach
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.sensors import sonar_cull_bounds
from auv_capture_env.core.state import WorldState, _ArrayState

__all__ = ["EpisodeGeometry", "contact_reach", "episode_geometry", "sonar_radii2"]


@dataclass
class EpisodeGeometry(_ArrayState):
    """Per-episode arrays of ``B`` worlds, ``C = M + O + N`` circle columns.

    Attributes:
        reach: ``(B, N, C)`` centre distance at which each AUV touches each
            circle (radius plus body radius; for the AUVs, twice the body
            radius, and NaN on the AUV's own column, so it never touches itself).
        reach2: ``reach`` squared.
        reach32: ``reach`` as float32 (the culling pass of the swept test).
        sonar_r2: ``(B, N, C)`` squared radii of the circles each AUV's sonar
            sees; ``-inf`` hides the AUV's own body.
        sonar_reach2: ``(B, N, C)`` float32 culling bound of the sonar
            (:func:`~auv_capture_env.core.sensors.sonar_cull_bounds`).
        sonar_side: ``(B, N, C)`` float32 culling bound of the sonar's field of view.
    """

    reach: np.ndarray
    reach2: np.ndarray
    reach32: np.ndarray
    sonar_r2: np.ndarray
    sonar_reach2: np.ndarray
    sonar_side: np.ndarray

    @property
    def sonar_cull(self) -> tuple[np.ndarray, np.ndarray]:
        """``(sonar_reach2, sonar_side)``, the ``cull`` argument of :func:`~auv_capture_env.core.sensors.sonar_ranges`."""
        return self.sonar_reach2, self.sonar_side


def contact_reach(config: EnvConfig, state: WorldState) -> np.ndarray:
    """Contact distances ``(B, N, C)`` of every AUV to every circle of ``state``."""
    sob, mob = state.static_obstacles, state.moving_obstacles
    body = config.auv.body_radius
    b, n = state.auvs.x.shape
    m, o = sob.radius.shape[1], mob.radius.shape[1]
    # Filled by broadcasting assignments (no broadcast_to and concatenate: this runs at every reset).
    reach = np.empty((b, n, m + o + n))
    reach[:, :, :m] = (sob.radius + body)[:, None, :]
    reach[:, :, m : m + o] = (mob.radius + body)[:, None, :]
    reach[:, :, m + o :] = pair_reach(n, body)
    return reach


def sonar_radii2(config: EnvConfig, state: WorldState) -> np.ndarray:
    """Squared radii ``(B, N, C)`` of the circles each AUV's sonar sees, its own body hidden (``-inf``)."""
    a, s, m = state.auvs, state.static_obstacles, state.moving_obstacles
    b, n = a.x.shape
    body = np.full((b, n), config.auv.body_radius)
    r = np.concatenate([s.radius, m.radius, body], axis=1)
    r2 = np.repeat((r * r)[:, None, :], n, axis=1)
    own = s.radius.shape[1] + m.radius.shape[1] + np.arange(n)
    r2[:, np.arange(n), own] = -np.inf
    return r2


def episode_geometry(config: EnvConfig, state: WorldState) -> EpisodeGeometry:
    """The :class:`EpisodeGeometry` of the worlds of ``state`` (at any step of their episodes)."""
    reach = contact_reach(config, state)
    sonar_r2 = sonar_radii2(config, state)
    sonar_reach2, sonar_side = sonar_cull_bounds(sonar_r2, config.sensors, config.workspace)
    return EpisodeGeometry(
        reach=reach,
        reach2=reach * reach,
        reach32=reach.astype(np.float32),
        sonar_r2=sonar_r2,
        sonar_reach2=sonar_reach2,
        sonar_side=sonar_side,
    )
