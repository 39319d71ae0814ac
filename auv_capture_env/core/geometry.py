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

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from auv_capture_env.core.contacts import pair_reach
from auv_capture_env.core.jit import kernel
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.sensors import cull_bounds, cull_margin
from auv_capture_env.core.state import WorldState, _ArrayState

__all__ = ["EpisodeGeometry", "episode_geometry", "geometry_arrays"]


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


def _contact_reach(static_r: np.ndarray, moving_r: np.ndarray, body: float, n: int) -> np.ndarray:
    b, m, o = static_r.shape[0], static_r.shape[1], moving_r.shape[1]
    # Filled by broadcasting assignments (no broadcast_to and concatenate: this runs at every reset).
    reach = np.empty((b, n, m + o + n))
    reach[:, :, :m] = (static_r + body)[:, None, :]
    reach[:, :, m : m + o] = (moving_r + body)[:, None, :]
    reach[:, :, m + o :] = pair_reach(n, body)
    return reach


def _sonar_radii2(static_r: np.ndarray, moving_r: np.ndarray, body: float, n: int) -> np.ndarray:
    b, m, o = static_r.shape[0], static_r.shape[1], moving_r.shape[1]
    r = np.concatenate([static_r, moving_r, np.full((b, n), body)], axis=1)
    r2 = np.repeat((r * r)[:, None, :], n, axis=1)
    r2[:, np.arange(n), m + o + np.arange(n)] = -np.inf
    return r2


def geometry_arrays_numpy(
    static_r: np.ndarray, moving_r: np.ndarray, body: float, n: int, sonar_range: float, margin: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The arrays of :class:`EpisodeGeometry`, in its field order (the numpy reference of :data:`geometry_arrays`).

    Args:
        static_r: ``(B, M)`` static obstacle radii.
        moving_r: ``(B, O)`` moving obstacle radii.
        body: AUV body radius.
        n: Number of AUVs N.
        sonar_range: The sonar's range.
        margin: The culling slack, :func:`~auv_capture_env.core.sensors.cull_margin`.
    """
    reach = _contact_reach(static_r, moving_r, body, n)
    sonar_r2 = _sonar_radii2(static_r, moving_r, body, n)
    sonar_reach2, sonar_side = cull_bounds(sonar_r2, sonar_range, margin)
    return reach, reach * reach, reach.astype(np.float32), sonar_r2, sonar_reach2, sonar_side


def _geometry_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`geometry_arrays`."""
    b, m, o, n = int(rng.integers(1, 4)), int(rng.integers(0, 21)), int(rng.integers(0, 6)), int(rng.integers(1, 7))
    return (
        rng.uniform(2, 12, (b, m)), rng.uniform(2, 12, (b, o)), float(rng.uniform(0.5, 3)), n,
        float(rng.uniform(10, 120)), float(rng.uniform(0, 0.1)),
    )  # fmt: skip


@kernel(reference=geometry_arrays_numpy, example=_geometry_example)
def geometry_arrays(
    static_r: np.ndarray, moving_r: np.ndarray, body: float, n: int, sonar_range: float, margin: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`geometry_arrays_numpy`, which documents it, in one compiled pass (bit-identical)."""
    b, m, o = static_r.shape[0], static_r.shape[1], moving_r.shape[1]
    c = m + o + n
    reach = np.empty((b, n, c))
    reach2 = np.empty((b, n, c))
    reach32 = np.empty((b, n, c), dtype=np.float32)
    sonar_r2 = np.empty((b, n, c))
    sonar_reach2 = np.empty((b, n, c), dtype=np.float32)
    sonar_side = np.empty((b, n, c), dtype=np.float32)
    for w in range(b):
        for i in range(n):
            for j in range(c):
                if j < m:
                    radius = static_r[w, j]
                    touch = radius + body
                elif j < m + o:
                    radius = moving_r[w, j - m]
                    touch = radius + body
                else:
                    radius = body
                    touch = math.nan if j - m - o == i else 2 * body  # pair_reach
                reach[w, i, j] = touch
                reach2[w, i, j] = touch * touch
                reach32[w, i, j] = np.float32(touch)
                r2 = -math.inf if j - m - o == i else radius * radius
                sonar_r2[w, i, j] = r2
                if r2 >= 0:
                    r = math.sqrt(r2) + margin
                    v = r + sonar_range
                    sonar_reach2[w, i, j] = np.float32(v * v)
                    sonar_side[w, i, j] = np.float32(r)
                else:
                    sonar_reach2[w, i, j] = -np.inf
                    sonar_side[w, i, j] = -np.inf
    return reach, reach2, reach32, sonar_r2, sonar_reach2, sonar_side


def episode_geometry(config: EnvConfig, state: WorldState) -> EpisodeGeometry:
    """The :class:`EpisodeGeometry` of the worlds of ``state`` (at any step of their episodes)."""
    sensors, workspace = config.sensors, config.workspace
    arrays = geometry_arrays(
        state.static_obstacles.radius, state.moving_obstacles.radius, float(config.auv.body_radius),
        config.auv.count, float(sensors.sonar_range), cull_margin(sensors, workspace),
    )  # fmt: skip
    return EpisodeGeometry(*arrays)
