"""Rewards as named parts, batched over worlds.

Each part is a ``(B, N)`` array; the reward is ``sum(weight[p] * part[p])``
with weights from :class:`~auv_capture_env.core.params.RewardParams`. Parts
are zero for AUVs that were already scrapped before the step.

========  ==============================================================
part      value per step
========  ==============================================================
progress  (distance to the assigned point before - after) / max_speed;
          0 when the AUV has no point or its point was reassigned
occupy    1 while the AUV occupies its point
success   1 to every live AUV in the step the mission succeeds
collision -1 in the step the AUV is scrapped
energy    -(speed / max_speed)^3
time      -1
========  ==============================================================
"""

from __future__ import annotations

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.state import WorldState
from auv_capture_env.core.step import StepEvents

__all__ = ["REWARD_PARTS", "reward_parts", "reward_weights", "total_reward"]

REWARD_PARTS = ("progress", "occupy", "success", "collision", "energy", "time")


def reward_parts(
    config: EnvConfig,
    state: WorldState,
    events: StepEvents,
    alive_before: np.ndarray,
    assignment_before: np.ndarray,
) -> dict[str, np.ndarray]:
    """The reward parts of one step.

    Args:
        config: World configuration.
        state: State after the step.
        events: The step's events.
        alive_before: ``(B, N)`` live AUVs before the step.
        assignment_before: ``(B, N)`` assignment before the step.

    Returns:
        ``{part: (B, N) float64}`` in :data:`REWARD_PARTS` order.
    """
    vmax = config.auv.max_speed
    same_point = (assignment_before == state.capture.assignment) & (assignment_before >= 0)
    live = alive_before.astype(np.float64)
    progress = np.where(same_point, (events.distance_before - events.distance_after) / vmax, 0.0) * live
    return {
        "progress": progress,
        "occupy": events.auv_occupies.astype(np.float64),
        "success": (events.success[:, None] & state.auvs.alive).astype(np.float64),
        "collision": -events.collided.astype(np.float64),
        "energy": -((state.auvs.speed / vmax) ** 3) * live,
        "time": -live,
    }


def reward_weights(config: EnvConfig) -> np.ndarray:
    """Weights ``(P,)`` in :data:`REWARD_PARTS` order."""
    return np.array([getattr(config.rewards, name) for name in REWARD_PARTS])


def total_reward(config: EnvConfig, parts: dict[str, np.ndarray]) -> np.ndarray:
    """Weighted sum ``(B, N)`` of the parts."""
    w = config.rewards
    return sum(getattr(w, name) * parts[name] for name in REWARD_PARTS)  # type: ignore[return-value]
