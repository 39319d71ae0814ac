"""The per-AUV records a step updates after its motion: pose, speed, turn and speed-jump counts, distance.

:data:`advance_records` is one compiled pass over the AUVs
(:func:`advance_records_numpy` is its reference, the numpy code it
replaced). Step 6 of :mod:`~auv_capture_env.core.step`: the AUVs move by
their (contact-clipped) displacement; a turn is a run of consecutive steps
turning the same way by more than the threshold, so a corner flown over
several steps counts once (all thresholds at once: column 0 is the config's
``turn_threshold_deg``, then :data:`~auv_capture_env.core.step.TURN_SENSITIVITY_DEG`);
a speed jump is a step whose speed changed by more than
``speed_jump_threshold``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from auv_capture_env.core.jit import kernel, prange
from auv_capture_env.core.kinematics import wrap_angle

__all__ = ["advance_records", "advance_records_numpy"]


# The numpy reference of a compiled kernel (below): kept alike by design, checked by tests/test_jit.py.
def advance_records_numpy(
    x0: np.ndarray,
    y0: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    old_heading: np.ndarray,
    heading: np.ndarray,
    old_speed: np.ndarray,
    speed: np.ndarray,
    old_sign: np.ndarray,
    turns: np.ndarray,
    turns_by_threshold: np.ndarray,
    speed_jumps: np.ndarray,
    distance: np.ndarray,
    thresholds: np.ndarray,
    speed_jump_threshold: float,
    dt: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """New positions, turn signs and ground velocity; the counters and ``distance`` are added to in place.

    Args:
        x0: ``(B, N)`` positions x before the step.
        y0: ``(B, N)`` positions y before the step.
        dx: ``(B, N)`` the step's ground displacement x.
        dy: ``(B, N)`` the step's ground displacement y.
        old_heading: ``(B, N)`` heading before the step.
        heading: ``(B, N)`` heading after it.
        old_speed: ``(B, N)`` speed before the step.
        speed: ``(B, N)`` speed after it.
        old_sign: ``(B, N, T)`` int8 last step's turn direction per threshold.
        turns: ``(B, N)`` int64 turns at ``thresholds[0]`` (added to).
        turns_by_threshold: ``(B, N, T - 1)`` int64 turns at the others (added to).
        speed_jumps: ``(B, N)`` int64 (added to).
        distance: ``(B, N)`` ground distance travelled (added to).
        thresholds: ``(T,)`` turn thresholds [rad].
        speed_jump_threshold: Speed change that counts as a jump.
        dt: Time step.

    Returns:
        ``(x, y, sign, ground_vx, ground_vy)``, new arrays.
    """
    x = x0 + dx
    y = y0 + dy
    dpsi = wrap_angle(heading - old_heading)[..., None]
    sign = np.subtract(dpsi > thresholds, dpsi < -thresholds, dtype=np.int8)
    new_turn = (sign != 0) & (sign != old_sign)
    turns += new_turn[..., 0]
    turns_by_threshold += new_turn[..., 1:]
    speed_jumps += np.abs(speed - old_speed) > speed_jump_threshold
    # x / 1.0 is x: skip the division at the paper's dt = 1.
    ground_vx = dx / dt if dt != 1.0 else dx.copy()
    ground_vy = dy / dt if dt != 1.0 else dy.copy()
    distance += np.hypot(dx, dy)
    return x, y, sign, ground_vx, ground_vy


def _records_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`advance_records`: turns near the thresholds, speeds near the jump threshold."""
    b, n, t = int(rng.integers(1, 4)), int(rng.integers(1, 7)), int(rng.integers(1, 7))
    thresholds = np.sort(rng.uniform(0.0, 0.5, t))
    old_heading = rng.uniform(-np.pi, np.pi, (b, n))
    turn = rng.choice(np.concatenate([thresholds, -thresholds, rng.uniform(-0.6, 0.6, 8)]), (b, n))
    old_speed = rng.uniform(0, 5, (b, n))
    jump = float(rng.uniform(0.1, 2.0))
    speed = np.maximum(old_speed + rng.choice([jump, -jump, 0.0, 0.3], (b, n)), 0.0)
    return (
        rng.uniform(0, 300, (b, n)), rng.uniform(0, 300, (b, n)), rng.normal(0, 3, (b, n)), rng.normal(0, 3, (b, n)),
        old_heading, wrap_angle(old_heading + turn), old_speed, speed,
        rng.integers(-1, 2, (b, n, t)).astype(np.int8), rng.integers(0, 9, (b, n)), rng.integers(0, 9, (b, n, t - 1)),
        rng.integers(0, 9, (b, n)), rng.uniform(0, 500, (b, n)), thresholds, jump, float(rng.choice([1.0, 0.5, 0.1])),
    )  # fmt: skip


# Kernel/reference pair with advance_records_numpy: alike by design (AGENTS.md, "Kernels mirror numpy");
# tests/test_jit.py checks advance_records against it bit for bit.
@kernel(reference=advance_records_numpy, example=_records_example, parallel=True)
def advance_records(
    x0: np.ndarray,
    y0: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    old_heading: np.ndarray,
    heading: np.ndarray,
    old_speed: np.ndarray,
    speed: np.ndarray,
    old_sign: np.ndarray,
    turns: np.ndarray,
    turns_by_threshold: np.ndarray,
    speed_jumps: np.ndarray,
    distance: np.ndarray,
    thresholds: np.ndarray,
    speed_jump_threshold: float,
    dt: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`advance_records_numpy`, which documents it, in one compiled pass (bit-identical)."""
    b, n = x0.shape
    t = thresholds.shape[0]
    x = np.empty((b, n))
    y = np.empty((b, n))
    sign = np.empty((b, n, t), dtype=np.int8)
    ground_vx = np.empty((b, n))
    ground_vy = np.empty((b, n))
    two_pi = 2 * np.pi
    for w in prange(b):
        for i in range(n):
            x[w, i] = x0[w, i] + dx[w, i]
            y[w, i] = y0[w, i] + dy[w, i]
            dpsi = (heading[w, i] - old_heading[w, i] + np.pi) % two_pi - np.pi
            for k in range(t):
                s = (1 if dpsi > thresholds[k] else 0) - (1 if dpsi < -thresholds[k] else 0)
                sign[w, i, k] = s
                if s != 0 and s != old_sign[w, i, k]:
                    if k == 0:
                        turns[w, i] += 1
                    else:
                        turns_by_threshold[w, i, k - 1] += 1
            if abs(speed[w, i] - old_speed[w, i]) > speed_jump_threshold:
                speed_jumps[w, i] += 1
            ground_vx[w, i] = dx[w, i] / dt if dt != 1.0 else dx[w, i]
            ground_vy[w, i] = dy[w, i] / dt if dt != 1.0 else dy[w, i]
            distance[w, i] += math.hypot(dx[w, i], dy[w, i])
    return x, y, sign, ground_vx, ground_vy
