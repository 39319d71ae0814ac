"""The per-agent ``infos`` of the parallel env: fixed keys, numeric values, present from ``reset``.

Tensor libraries (TorchRL's ``PettingZooWrapper``, BenchMARL, AgileRL) build
their info spec from the infos of ``reset`` and then write every later info
into it, so an agent's info must hold the same keys at every call, each a
bool, an int, a float or a fixed-shape numeric array. That layout is written
here once:

=====================  =================  ==========================================================
key                    value              meaning
=====================  =================  ==========================================================
``reward_parts``       float64 ``(P,)``   the step's reward parts in :data:`REWARD_PARTS` order (zeros at reset)
``collided``           bool               scrapped in this step
``collision_kind``     int                code of this step's collision; names in :data:`COLLISION_KINDS`
``occupied``           bool               holds its assigned capture point
``assigned_point``     int                index of the assigned capture point, -1 for none
``distance_to_point``  float              distance to the assigned point (0 for none)
=====================  =================  ==========================================================

Episode and agent metrics are not infos (their values are dicts, present only
at the end): the env keeps them as attributes (``env.episode_metrics``,
``env.agent_metrics``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from auv_capture_env.core.state import COLLISION_KINDS
from auv_capture_env.env.rewards import REWARD_PARTS

__all__ = ["COLLISION_KINDS", "INFO_KEYS", "REWARD_PARTS", "agent_infos", "collision_kind_name"]

INFO_KEYS = ("reward_parts", "collided", "collision_kind", "occupied", "assigned_point", "distance_to_point")
"""The keys of every agent's info, at ``reset`` and at every step."""


def agent_infos(
    agents: list[str],
    index: dict[str, int],
    parts: np.ndarray | None,
    collided: list[bool],
    kinds: list[int],
    occupied: list[bool],
    assignment: list[int],
    distance: list[float],
) -> dict[str, dict[str, Any]]:
    """One info dict per agent in ``agents``, with the keys of :data:`INFO_KEYS`.

    Args:
        agents: The agents to describe (the ones the call returns).
        index: Agent name -> AUV index.
        parts: ``(N, P)`` float64 reward parts of the step, or ``None`` at reset (zeros).
        collided: Per AUV index, scrapped in this step.
        kinds: Per AUV index, collision kind code.
        occupied: Per AUV index, holds its point.
        assignment: Per AUV index, assigned point or -1.
        distance: Per AUV index, distance to the assigned point.
    """
    infos: dict[str, dict[str, Any]] = {}
    for agent in agents:  # at the API edge: one dict per agent
        i = index[agent]
        infos[agent] = {
            "reward_parts": np.zeros(len(REWARD_PARTS)) if parts is None else parts[i].copy(),
            "collided": collided[i],
            "collision_kind": kinds[i],
            "occupied": occupied[i],
            "assigned_point": assignment[i],
            "distance_to_point": distance[i],
        }
    return infos


def collision_kind_name(code: int) -> str:
    """The name of a ``collision_kind`` code (``0`` is ``"none"``).

    Raises:
        ValueError: A code with no name.
    """
    if not 0 <= int(code) < len(COLLISION_KINDS):
        raise ValueError(f"collision_kind code must be in 0..{len(COLLISION_KINDS) - 1}, got {code}")
    return COLLISION_KINDS[int(code)]
