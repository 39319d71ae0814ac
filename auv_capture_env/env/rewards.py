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

from typing import Any

import numpy as np

from auv_capture_env.core.jit import kernel
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.state import WorldState
from auv_capture_env.core.step import StepEvents

__all__ = [
    "REWARD_PARTS",
    "parts_as_dict",
    "reward_parts",
    "reward_weights",
    "step_rewards",
    "total_reward",
    "weighted_sum",
]

REWARD_PARTS = ("progress", "occupy", "success", "collision", "energy", "time")
_NUM_PARTS = len(REWARD_PARTS)


def reward_parts(
    config: EnvConfig,
    state: WorldState,
    events: StepEvents,
    alive_before: np.ndarray,
    assignment_before: np.ndarray,
) -> np.ndarray:
    """The reward parts of one step.

    Args:
        config: World configuration.
        state: State after the step.
        events: The step's events.
        alive_before: ``(B, N)`` live AUVs before the step.
        assignment_before: ``(B, N)`` assignment before the step.

    Returns:
        ``(P, B, N)`` float64, parts in :data:`REWARD_PARTS` order (see
        :func:`parts_as_dict` for a named view).
    """
    return step_rewards(reward_weights(config), config, state, events, alive_before, assignment_before)[0]


def step_rewards(
    weights: np.ndarray,
    config: EnvConfig,
    state: WorldState,
    events: StepEvents,
    alive_before: np.ndarray,
    assignment_before: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The reward parts of one step and their :func:`weighted_sum` with ``weights``, in one pass.

    Returns:
        ``(parts, rewards)``: ``(P, B, N)`` as :func:`reward_parts` and ``(B, N)`` float64.
    """
    return reward_parts_kernel(
        alive_before, assignment_before, state.capture.assignment, events.distance_before,
        events.distance_after, events.auv_occupies, events.success, state.auvs.alive, events.collided,
        state.auvs.speed, 1.0 / config.auv.max_speed, weights,
    )  # fmt: skip


# The numpy reference of a compiled kernel (below): kept alike by design, checked by tests/test_jit.py.
def reward_parts_numpy(
    alive_before: np.ndarray,
    assignment_before: np.ndarray,
    assignment: np.ndarray,
    distance_before: np.ndarray,
    distance_after: np.ndarray,
    occupies: np.ndarray,
    success: np.ndarray,
    alive: np.ndarray,
    collided: np.ndarray,
    speed: np.ndarray,
    inv_max_speed: float,
    weights: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The ``(P, B, N)`` parts of :func:`reward_parts` from the arrays they read, and their weighted sum (the numpy reference)."""
    b, n = alive_before.shape
    out = np.empty((_NUM_PARTS, b, n))
    live = alive_before
    same_point = (assignment_before == assignment) & (assignment_before >= 0) & live
    np.multiply(distance_before - distance_after, same_point * inv_max_speed, out=out[0])
    out[1] = occupies
    np.logical_and(success[:, None], alive, out=out[2], casting="unsafe")
    # 0 - x rather than -x: no negative zeros in the reported parts.
    np.subtract(0.0, collided, out=out[3])
    s = speed * inv_max_speed
    np.subtract(0.0, s * s * s * live, out=out[4])
    np.subtract(0.0, live, out=out[5])
    return out, weighted_sum(weights, out)


def _reward_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`reward_parts_kernel`."""
    b, n = int(rng.integers(1, 5)), int(rng.integers(1, 9))
    flags = [rng.random((b, n)) < 0.5 for _ in range(4)]
    weights = np.where(rng.random(_NUM_PARTS) < 0.2, 0.0, rng.normal(0.0, 10.0, _NUM_PARTS))
    return (
        flags[0], rng.integers(-1, 4, (b, n)), rng.integers(-1, 4, (b, n)), rng.uniform(0, 200, (b, n)),
        rng.uniform(0, 200, (b, n)), flags[1], rng.random(b) < 0.3, flags[2], flags[3], rng.uniform(0, 5, (b, n)),
        float(1.0 / rng.uniform(1, 10)), weights,
    )  # fmt: skip


# Kernel/reference pair with reward_parts_numpy: alike by design (AGENTS.md, "Kernels mirror numpy");
# tests/test_jit.py checks reward_parts_kernel against it bit for bit.
@kernel(reference=reward_parts_numpy, example=_reward_example)
def reward_parts_kernel(
    alive_before: np.ndarray,
    assignment_before: np.ndarray,
    assignment: np.ndarray,
    distance_before: np.ndarray,
    distance_after: np.ndarray,
    occupies: np.ndarray,
    success: np.ndarray,
    alive: np.ndarray,
    collided: np.ndarray,
    speed: np.ndarray,
    inv_max_speed: float,
    weights: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`reward_parts_numpy` in one compiled pass: the same operations in the same order (bit-identical)."""
    b, n = alive_before.shape
    out = np.empty((_NUM_PARTS, b, n))
    total = np.empty((b, n))
    for w in range(b):
        for i in range(n):
            live = alive_before[w, i]
            same = assignment_before[w, i] == assignment[w, i] and assignment_before[w, i] >= 0 and live
            out[0, w, i] = (distance_before[w, i] - distance_after[w, i]) * ((1.0 if same else 0.0) * inv_max_speed)
            out[1, w, i] = 1.0 if occupies[w, i] else 0.0
            out[2, w, i] = 1.0 if success[w] and alive[w, i] else 0.0
            out[3, w, i] = 0.0 - (1.0 if collided[w, i] else 0.0)
            s = speed[w, i] * inv_max_speed
            out[4, w, i] = 0.0 - s * s * s * (1.0 if live else 0.0)
            out[5, w, i] = 0.0 - (1.0 if live else 0.0)
            # weighted_sum's order: w0 * p0, then + w_p * p_p part by part.
            acc = weights[0] * out[0, w, i]
            for p in range(1, _NUM_PARTS):
                acc += weights[p] * out[p, w, i]
            total[w, i] = acc
    return out, total


def parts_as_dict(parts: np.ndarray) -> dict[str, np.ndarray]:
    """Named views ``{part: (B, N)}`` of a ``(P, B, N)`` parts array."""
    return dict(zip(REWARD_PARTS, parts, strict=True))


def reward_weights(config: EnvConfig) -> np.ndarray:
    """Weights ``(P,)`` in :data:`REWARD_PARTS` order."""
    return np.array([getattr(config.rewards, name) for name in REWARD_PARTS])


def total_reward(config: EnvConfig, parts: np.ndarray) -> np.ndarray:
    """Weighted sum ``(B, N)`` of ``(P, B, N)`` parts."""
    return weighted_sum(reward_weights(config), parts)


def weighted_sum(weights: np.ndarray, parts: np.ndarray) -> np.ndarray:
    """``sum(weights[p] * parts[p])`` over the first axis, added in part order.

    Element by element in a fixed order (not a BLAS product, whose summation
    order depends on the array sizes), so a world's reward is the same in a
    batch of any size.
    """
    out = weights[0] * parts[0]
    for w, part in zip(weights[1:], parts[1:], strict=True):
        out += w * part
    return out
