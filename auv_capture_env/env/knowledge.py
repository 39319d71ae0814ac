"""Observation fields that carry what the scripted planners know (``config.observation``), batched over worlds.

The scripted policies read a :class:`~auv_capture_env.core.views.TeamView`:
besides what the vector observation holds, it has the static obstacle map
(known beforehand, as in the paper) and the moving obstacles inside each
AUV's sonar field of view, which ``bnwn`` pools over the team
(``share_sightings``). These fields give a learned policy the same knowledge,
appended after the default fields (our addition; both are off by default).

``static_map`` (``4 K`` values, ``K = observation.nearest_static``): the K
static obstacles of the map with the smallest surface distance to the AUV,
nearest first (ties in obstacle order), each as

| value | meaning |
|---|---|
| dx, dy | centre minus own position, world frame, / workspace diagonal |
| gap | distance from own position to the circle's edge (0 if inside), / diagonal |
| radius | radius / diagonal |

A map with fewer than K obstacles pads the rest with ``(0, 0, 1, 0)``: far
and empty.

``team_sightings`` (``4 O`` values, one slot per moving obstacle in obstacle
order, so a slot keeps its obstacle from step to step and stacked frames show
its motion): ``(seen, dx, dy, gap)`` with ``seen = 1`` where any live AUV's
sonar field of view (range and S-angle, the rule of
:func:`~auv_capture_env.core.sensors.in_field_of_view`) covers the obstacle
this step, and ``(0, 0, 0, 1)`` where none does. Offsets and gaps are scaled
as in ``static_map``. The obstacle's velocity is not given: the sonar measures
ranges, and a policy that wants motion stacks frames or keeps memory, as
``bnwn`` keeps tracks.
"""

from __future__ import annotations

import math

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.sensors import in_field_of_view
from auv_capture_env.core.state import WorldState
from auv_capture_env.env.vector_layout import Field

__all__ = ["knowledge_fields", "knowledge_observations"]

_PER_ITEM = 4


def knowledge_fields(config: EnvConfig) -> list[Field]:
    """The optional fields ``config.observation`` adds to the layout (empty by default)."""
    p, fields = config.observation, []
    if p.nearest_static:
        fields.append(
            Field("static_map", _PER_ITEM * p.nearest_static, -1.0, 1.0,
                  "K nearest static obstacles of the known map: (dx, dy, gap, radius) / diagonal")
        )  # fmt: skip
    if p.team_sightings:
        fields.append(
            Field("team_sightings", _PER_ITEM * config.moving_obstacles.num_obstacles, -1.0, 1.0,
                  "per moving obstacle: (seen by a live AUV, dx, dy, gap / diagonal)")
        )  # fmt: skip
    return fields


def knowledge_observations(config: EnvConfig, state: WorldState) -> np.ndarray | None:
    """The values of :func:`knowledge_fields` for every AUV, ``(B, N, E)`` float32, or ``None`` when there are none."""
    p = config.observation
    if not (p.nearest_static or p.team_sightings):
        return None
    a = state.auvs
    b, n = a.x.shape
    inv_d = 1.0 / math.hypot(config.workspace.width, config.workspace.height)
    parts = []
    if p.nearest_static:
        parts.append(_static_map(state, p.nearest_static, inv_d).reshape(b, n, -1))
    if p.team_sightings:
        parts.append(_team_sightings(config, state, inv_d).reshape(b, n, -1))
    out = np.concatenate(parts, axis=-1)
    return np.clip(out, -1.0, 1.0).astype(np.float32)


def _offsets(ox: np.ndarray, oy: np.ndarray, orad: np.ndarray, state: WorldState) -> tuple[np.ndarray, ...]:
    """``dx, dy, gap`` ``(B, N, P)`` from every AUV to circles ``(B, P)``."""
    a = state.auvs
    dx = ox[:, None, :] - a.x[:, :, None]
    dy = oy[:, None, :] - a.y[:, :, None]
    gap = np.maximum(np.hypot(dx, dy) - orad[:, None, :], 0.0)
    return dx, dy, gap


def _static_map(state: WorldState, k: int, inv_d: float) -> np.ndarray:
    """``(B, N, K, 4)``: the K nearest static circles, padded with ``(0, 0, 1, 0)``."""
    s = state.static_obstacles
    b, n = state.auvs.x.shape
    out = np.zeros((b, n, k, _PER_ITEM))
    out[..., 2] = 1.0
    m = s.x.shape[1]
    if m == 0:
        return out
    dx, dy, gap = _offsets(s.x, s.y, s.radius, state)
    take = min(k, m)
    order = np.argsort(gap, axis=2, kind="stable")[..., :take]
    radius = np.broadcast_to(s.radius[:, None, :], gap.shape)
    values = np.stack([dx, dy, gap, radius], axis=-1) * inv_d  # (B, N, M, 4)
    out[:, :, :take] = np.take_along_axis(values, order[..., None], axis=2)
    return out


def _team_sightings(config: EnvConfig, state: WorldState, inv_d: float) -> np.ndarray:
    """``(B, N, O, 4)``: per moving obstacle ``(seen, dx, dy, gap)``, ``(0, 0, 0, 1)`` where no live AUV sees it."""
    a, mob = state.auvs, state.moving_obstacles
    seen = in_field_of_view(a.x, a.y, a.heading, mob.x, mob.y, mob.radius, config.sensors) & a.alive[..., None]
    team = seen.any(axis=1)[:, None, :]  # (B, 1, O)
    dx, dy, gap = _offsets(mob.x, mob.y, mob.radius, state)
    values = np.stack([np.ones_like(gap), dx * inv_d, dy * inv_d, gap * inv_d], axis=-1)
    unseen = np.array([0.0, 0.0, 0.0, 1.0])
    return np.where(team[..., None], values, unseen)
