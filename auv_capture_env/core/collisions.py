"""Swept collision tests: the whole segment travelled in a step is checked.

Every test solves ``|f + s d| = r`` for the earliest ``s`` in ``[0, 1]``,
where ``f`` is the offset between the two bodies at the start of the step and
``d`` the change of that offset over the step (relative motion). A body
that starts in contact hits at ``s = 0``. Because the motion is treated as
continuous, no speed (vehicle plus current, or a fast obstacle) lets an AUV
pass through an obstacle between two steps.
"""

from __future__ import annotations

import numpy as np

__all__ = ["boundary_contact", "chord_distances", "first_contact", "first_contact_offsets"]

NO_HIT = np.inf


def first_contact(fx: np.ndarray, fy: np.ndarray, dx: np.ndarray, dy: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Earliest fraction of the step at which two moving circles touch.

    Args:
        fx: Relative offset x at the start (any broadcastable shape).
        fy: Relative offset y at the start.
        dx: Change of the relative offset x over the step.
        dy: Change of the relative offset y over the step.
        r: Sum of the two radii.

    Returns:
        Contact fraction in ``[0, 1]``, or ``inf`` where they do not touch.
    """
    a = dx * dx + dy * dy
    b = fx * dx + fy * dy
    c = fx * fx + fy * fy - r * r
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (-b - np.sqrt(b * b - a * c)) / a
    # No real root (no touch) or no relative motion gives NaN, which fails both
    # comparisons; NaN radii (pairs to skip) fail them as well.
    s = np.where((s >= 0) & (s <= 1), s, NO_HIT)
    # Already touching at the start of the step.
    return np.where(c <= 0, 0.0, s)


def first_contact_offsets(gx: np.ndarray, gy: np.ndarray, dx: np.ndarray, dy: np.ndarray, c: np.ndarray) -> np.ndarray:
    """:func:`first_contact` from the offset toward the other body, with ``c`` given.

    The same values as ``first_contact(-gx, -gy, dx, dy, r)`` (negating an
    offset negates ``f . d`` exactly and leaves the squares unchanged), for
    callers that already have the offsets and squared distances (the sonar's,
    see :func:`auv_capture_env.core.sensors.circle_offsets`).

    Args:
        gx: Offset x from the first body to the other at the start (``-fx``).
        gy: Offset y (``-fy``).
        dx: Change of the relative offset ``f`` x over the step.
        dy: Change of ``f`` y over the step.
        c: ``gx^2 + gy^2 - r^2``: negative when already touching.

    Returns:
        Contact fraction in ``[0, 1]``, or ``inf`` where they do not touch.
    """
    a = dx * dx
    a += dy * dy
    b = gx * dx
    b += gy * dy  # -(f . d)
    root = b * b
    root -= a * c
    with np.errstate(divide="ignore", invalid="ignore"):
        np.sqrt(root, out=root)
        s = np.subtract(b, root, out=b)
        s /= a
    # As in first_contact: NaN (no touch, no motion, NaN radius) fails both comparisons.
    s = np.where((s >= 0) & (s <= 1), s, NO_HIT)
    return np.where(c <= 0, 0.0, s)


def boundary_contact(
    x0: np.ndarray,
    y0: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    width: float,
    height: float,
    margin: float,
) -> np.ndarray:
    """Earliest fraction of the step at which a body leaves the workspace.

    Args:
        x0: Start x.
        y0: Start y.
        dx: Displacement x over the step.
        dy: Displacement y over the step.
        width: Workspace width.
        height: Workspace height.
        margin: Body radius (the body touches a wall at this distance).

    Returns:
        Contact fraction in ``[0, 1]``, or ``inf``.
    """
    lo_x, hi_x, lo_y, hi_y = margin, width - margin, margin, height - margin
    x1, y1 = x0 + dx, y0 + dy
    # The workspace is convex: a segment that starts inside leaves it only if it ends outside.
    leaves = (x1 < lo_x) | (x1 > hi_x) | (y1 < lo_y) | (y1 > hi_y)
    if not np.logical_or.reduce(leaves, axis=None):
        return np.full(x0.shape, NO_HIT)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        sx = np.where(dx < 0, (lo_x - x0) / dx, np.where(dx > 0, (hi_x - x0) / dx, NO_HIT))
        sy = np.where(dy < 0, (lo_y - y0) / dy, np.where(dy > 0, (hi_y - y0) / dy, NO_HIT))
    s = np.maximum(np.minimum(sx, sy), 0.0)
    return np.where(leaves, np.minimum(s, 1.0), NO_HIT)


def chord_distances(rx: np.ndarray, ry: np.ndarray) -> np.ndarray:
    """Per step, the closest approach of two bodies that each move on the chord between their step-end positions.

    Args:
        rx: ``(..., T)`` x of the relative position (one body minus the other)
            at the ends of ``T - 1`` steps; NaN where a position is unknown.
        ry: ``(..., T)`` its y.

    Returns:
        ``(..., T - 1)`` the smallest distance within each step (the env's
        swept-contact rule: on straight chords, the relative motion is the
        chord of the relative positions); NaN where an end is NaN.
    """
    r0x, r0y, dx, dy = rx[..., :-1], ry[..., :-1], np.diff(rx, axis=-1), np.diff(ry, axis=-1)
    with np.errstate(invalid="ignore"):
        s = np.clip(-(r0x * dx + r0y * dy) / np.maximum(dx * dx + dy * dy, 1e-12), 0.0, 1.0)
    return np.hypot(r0x + s * dx, r0y + s * dy)
