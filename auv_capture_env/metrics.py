"""Episode metrics shared by the env's ``infos``, the command line and scripts.

All figures are read from the world state, so every policy is measured the
same way. Units: path length and distance in workspace units, energy as the
sum of ``speed^3 * dt`` (propulsion power against the water, quadratic-drag
model, unit drag coefficient), time in steps.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from auv_capture_env.core.state import COLLISION_KINDS, WorldState
from auv_capture_env.core.step import TURN_SENSITIVITY_DEG

__all__ = [
    "agent_metrics",
    "distance_to_polyline",
    "episode_metrics",
    "episode_metrics_columns",
    "episode_metrics_from_columns",
    "episode_metrics_rows",
]


def distance_to_polyline(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance of each point ``(P, 2)`` to a polyline ``(V, 2)`` (its nearest segment).

    A single vertex is treated as a point. Used for the cross-track deviation
    of planners that expose their planned path.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    line = np.asarray(polyline, dtype=np.float64).reshape(-1, 2)
    if len(line) == 1:
        return np.hypot(*(pts - line[0]).T)
    a, b = line[:-1], line[1:]  # (S, 2) segment ends
    ab = b - a
    length2 = np.maximum((ab * ab).sum(axis=1), 1e-12)
    t = np.clip(((pts[:, None, :] - a) * ab).sum(axis=2) / length2, 0.0, 1.0)  # (P, S)
    nearest = a + t[..., None] * ab
    return np.hypot(*(pts[:, None, :] - nearest).transpose(2, 0, 1)).min(axis=1)


def _finite_or_none(value: float) -> float | None:
    """JSON-friendly: ``None`` for "no obstacle ever seen" (infinite clearance)."""
    return float(value) if np.isfinite(value) else None


def agent_metrics(state: WorldState, world: int, agent: int) -> dict[str, Any]:
    """Metrics of one AUV so far.

    Returns:
        ``path_length``, ``turns`` (runs of same-direction steps turning more
        than ``turn_threshold_deg``), ``speed_jumps`` (steps whose speed changed by
        more than ``speed_jump_threshold``), ``min_clearance``, ``energy``, ``collided`` and ``collision_kind`` (one of
        ``none``, ``static_obstacle``, ``moving_obstacle``, ``auv``,
        ``boundary``), and ``occupied`` (holding its point now).
    """
    a = state.auvs
    k = int(state.capture.assignment[world, agent])
    occupied = bool(k >= 0 and state.capture.occupied[world, k])
    code = int(a.collision[world, agent])
    return {
        "path_length": float(a.distance[world, agent]),
        "turns": int(a.turns[world, agent]),
        "speed_jumps": int(a.speed_jumps[world, agent]),
        "min_clearance": _finite_or_none(a.min_clearance[world, agent]),
        "energy": float(a.energy[world, agent]),
        "collided": code != 0,
        "collision_kind": COLLISION_KINDS[code],
        "occupied": occupied,
    }


def episode_metrics(state: WorldState, world: int, success: bool, capture_time: int | None) -> dict[str, Any]:
    """Team metrics of one world's episode.

    Args:
        state: World state at the episode's end.
        world: Index of the world in the batch.
        success: Whether every capture point was occupied at once.
        capture_time: Step of success, or ``None``.

    Returns:
        ``success``, ``steps``, ``capture_time``, ``path_length`` (sum over
        AUVs) and ``path_length_per_auv``, ``turns_per_auv`` and
        ``turns_by_threshold`` (turn counts at 1, 2, 5, 10 and 20 degrees, for
        the sensitivity of the turn metric), ``speed_jumps_per_auv``,
        ``min_clearance_per_auv`` (smallest surface gap to a static or moving
        obstacle at any step's start; ``None`` without obstacles), ``energy`` and ``energy_per_auv``,
        ``collisions`` (count) and ``collisions_by_kind``, ``auvs_lost``;
        for a moving target: ``point_held_steps`` (per capture point, the
        number of steps at whose end it was occupied), ``point_first_held``
        (per point, the first step at whose end it was occupied, ``None`` if
        never; ``capture_time`` is the first step at which all were held at
        once) and ``target_path_length`` (0 for a static target).
    """
    return episode_metrics_rows(state, np.array([world]), np.array([success]), [capture_time])[0]


_KIND_NAMES = COLLISION_KINDS[1:]
_KIND_CODES = np.arange(1, len(COLLISION_KINDS))
_THRESHOLD_NAMES = tuple(f"{deg:g}deg" for deg in TURN_SENSITIVITY_DEG)


def episode_metrics_columns(
    state: WorldState, worlds: np.ndarray, success: np.ndarray, capture_time: np.ndarray
) -> dict[str, Any]:
    """The :func:`episode_metrics` of several worlds as arrays, one row per world of ``worlds``.

    The keys are those of :func:`episode_metrics`; each value is an array
    whose first axis runs over ``worlds`` (``(W,)`` for a team figure,
    ``(W, N)`` per AUV, ``(W, K)`` per capture point), and the two nested
    dicts (``turns_by_threshold``, ``collisions_by_kind``) hold such arrays.
    Where the dict says ``None``, the arrays hold ``-1`` (``capture_time``,
    ``point_first_held``) or ``inf`` (``min_clearance_per_auv``).
    :func:`episode_metrics_from_columns` turns them into the dicts.

    Args:
        state: World state at the episodes' end.
        worlds: Indices of the worlds in the batch.
        success: Per world, whether every capture point was occupied at once.
        capture_time: Per world, the step of success, or -1.

    Raises:
        ValueError: ``success`` or ``capture_time`` has not one value per world.
    """
    a = state.auvs
    worlds = np.asarray(worlds, dtype=np.int64)
    count = len(worlds)
    if len(capture_time) != count or len(success) != count:
        raise ValueError(f"{count} worlds but {len(success)} successes and {len(capture_time)} capture times")
    codes = a.collision[worlds]
    distance, energy = a.distance[worlds], a.energy[worlds]
    by_kind = (codes[:, :, None] == _KIND_CODES).sum(axis=1)  # (W, kinds): one comparison for all kinds
    by_threshold = a.turns_by_threshold[worlds]
    return {
        "success": np.asarray(success, dtype=bool),
        "steps": state.t[worlds],
        "capture_time": np.asarray(capture_time, dtype=np.int64),
        "path_length": distance.sum(axis=1),
        "path_length_per_auv": distance,
        "turns_per_auv": a.turns[worlds],
        "turns_by_threshold": {name: by_threshold[:, :, i] for i, name in enumerate(_THRESHOLD_NAMES)},
        "speed_jumps_per_auv": a.speed_jumps[worlds],
        "min_clearance_per_auv": a.min_clearance[worlds],
        "energy": energy.sum(axis=1),
        "energy_per_auv": energy,
        "collisions": by_kind.sum(axis=1),
        "collisions_by_kind": {name: by_kind[:, i] for i, name in enumerate(_KIND_NAMES)},
        "auvs_lost": (~a.alive[worlds]).sum(axis=1),
        "point_held_steps": state.capture.held_steps[worlds],
        "point_first_held": state.capture.first_held[worlds],
        "target_path_length": state.target.distance[worlds],
    }


def episode_metrics_from_columns(columns: dict[str, Any]) -> list[dict[str, Any]]:
    """The :func:`episode_metrics` dicts of the rows of :func:`episode_metrics_columns`, in order.

    Args:
        columns: The arrays of :func:`episode_metrics_columns` (or the same
            rows of them).
    """
    # None for "no obstacle ever seen" (infinite clearance, as JSON has no inf) and "never held".
    raw_clearance, raw_first_held = columns["min_clearance_per_auv"], columns["point_first_held"]
    clearance = raw_clearance.astype(object)
    clearance[~np.isfinite(raw_clearance)] = None
    first_held = raw_first_held.astype(object)
    first_held[raw_first_held < 0] = None
    thresholds, kinds = _THRESHOLD_NAMES, _KIND_NAMES
    by_threshold = np.stack([columns["turns_by_threshold"][name] for name in thresholds], axis=1)
    by_kind = np.stack([columns["collisions_by_kind"][name] for name in kinds], axis=1)
    # Whole columns as Python lists (one tolist each), then one dict display per world: a vector
    # env of 1,024 worlds ends about 80 episodes a step under random actions, building the dicts
    # is most of this function's cost, and a display is the cheapest way to build a dict with
    # fixed keys.
    return [
        {
            "success": ok,
            "steps": steps,
            "capture_time": None if t < 0 else t,
            "path_length": path,
            "path_length_per_auv": path_per_auv,
            "turns_per_auv": turns,
            "turns_by_threshold": dict(zip(thresholds, by_thr, strict=True)),
            "speed_jumps_per_auv": jumps,
            "min_clearance_per_auv": min_clearance,
            "energy": energy_sum,
            "energy_per_auv": energy_per_auv,
            "collisions": collisions,
            "collisions_by_kind": dict(zip(kinds, kind_counts, strict=True)),
            "auvs_lost": lost,
            "point_held_steps": held,
            "point_first_held": first,
            "target_path_length": target_path,
        }
        for (
            ok, steps, t, path, path_per_auv, turns, by_thr, jumps, min_clearance,
            energy_sum, energy_per_auv, collisions, kind_counts, lost, held, first, target_path,
        ) in zip(
            columns["success"].tolist(),
            columns["steps"].tolist(),
            columns["capture_time"].tolist(),
            columns["path_length"].tolist(),
            columns["path_length_per_auv"].tolist(),
            columns["turns_per_auv"].tolist(),
            by_threshold.tolist(),
            columns["speed_jumps_per_auv"].tolist(),
            clearance.tolist(),
            columns["energy"].tolist(),
            columns["energy_per_auv"].tolist(),
            columns["collisions"].tolist(),
            by_kind.tolist(),
            columns["auvs_lost"].tolist(),
            columns["point_held_steps"].tolist(),
            first_held.tolist(),
            columns["target_path_length"].tolist(),
            strict=True,
        )
    ]  # fmt: skip


def episode_metrics_rows(
    state: WorldState, worlds: np.ndarray, success: np.ndarray, capture_time: list[int | None]
) -> list[dict[str, Any]]:
    """:func:`episode_metrics` of several worlds at once (array reads batched), in the order of ``worlds``.

    Args:
        state: World state at the episodes' end.
        worlds: Indices of the worlds in the batch.
        success: Per world, whether every capture point was occupied at once.
        capture_time: Per world, the step of success, or ``None``.
    """
    times = np.array([-1 if t is None else int(t) for t in capture_time], dtype=np.int64)
    return episode_metrics_from_columns(episode_metrics_columns(state, worlds, success, times))
