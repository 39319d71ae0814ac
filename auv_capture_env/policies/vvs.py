"""Velocity vector synthesis (VVS, Section V of the paper): current compensation.

Given the direction a planner wants the AUV to move over ground, the speed it
wants to swim at and the current it measures at its own position, VVS picks
the water-relative velocity whose sum with the current points along the
planned direction (eq. 26-28 in 2-D, where the elevation angle of eq. 26 is
zero). Everything here works on arrays of any shape, one entry per AUV.

Closed form (our reading of eq. 28). With the unit direction ``d``, its left
normal ``n``, the current's along-track part ``c_l = V_c . d`` and cross-track
part ``c_n = V_c . n`` and the swimming speed ``s``:

* the line can be held iff ``|c_n| <= s`` (row 1: the AUV's cross-track
  component cancels the current's) **and** ``sqrt(s^2 - c_n^2) + c_l > 0``
  (row 3: the resultant moves forward);
* then ``V_a = sqrt(s^2 - c_n^2) d - c_n n`` and the ground speed along ``d``
  is ``sqrt(s^2 - c_n^2) + c_l``.

When the line cannot be held (a cross-current stronger than the AUV, or a
head current it cannot beat), no heading keeps the AUV on the line; the
paper does not say what to do. We return the best effort and a
``feasible=False`` flag (the BNWN planner re-plans on it):

* ``|c_n| > s``: the reachable ground velocities form the circle of radius
  ``s`` around ``V_c``; the direction in it closest to ``d`` is tangent to
  that circle, and the AUV swims perpendicular to it, toward ``d``'s side;
* otherwise (a head current it cannot beat), ``V_a = s d - c_n n`` rescaled
  to speed ``s``: it still cancels the drift and loses the least ground.

:func:`exact_velocity` is the alternative "landing" form (not in the paper):
the water velocity that makes the next ground displacement exactly the
planned one, ``V_a = (Z - R_o) / dt - V_c``, feasible while its norm is
within the AUV's top speed. BNWN uses it to stop on and hold a capture point,
which the fixed-speed form of eq. 28 cannot do. :func:`along_heading` limits
such a command to what a turn-limited AUV can swim this step (not in the
paper either): the exact form alone asks for the full needed speed whatever
the heading, so an AUV facing away from its point swims away from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["VVSResult", "along_heading", "exact_velocity", "synthesize"]


@dataclass(frozen=True)
class VVSResult:
    """Water-relative velocity commands and whether the planned line can be held."""

    vx: np.ndarray  # (...) water-relative velocity x to command
    vy: np.ndarray  # (...)
    feasible: np.ndarray  # (...) bool: the ground track follows the planned direction
    ground_speed: np.ndarray  # (...) resulting ground speed along the planned direction (may be <= 0 when infeasible)


def synthesize(
    dir_x: np.ndarray,
    dir_y: np.ndarray,
    speed: np.ndarray | float,
    current_u: np.ndarray,
    current_v: np.ndarray,
) -> VVSResult:
    """Heading of eq. 28: swim at ``speed`` so that the ground track follows ``(dir_x, dir_y)``.

    Args:
        dir_x: Planned ground direction x (need not be unit; zero vectors give a zero command).
        dir_y: Planned ground direction y.
        speed: Swimming speed ``|V_a|`` (>= 0), scalar or per entry.
        current_u: Current measured at the AUV, x.
        current_v: Current measured at the AUV, y.

    Returns:
        The commands and the feasibility flags, broadcast to a common shape.
    """
    dir_x, dir_y, s, cu, cv = np.broadcast_arrays(
        np.asarray(dir_x, float), np.asarray(dir_y, float), np.asarray(speed, float), current_u, current_v
    )
    norm = np.hypot(dir_x, dir_y)
    moving = norm > 1e-12
    safe = np.where(moving, norm, 1.0)
    dx, dy = dir_x / safe, dir_y / safe
    nx, ny = -dy, dx
    c_l = cu * dx + cv * dy
    c_n = cu * nx + cv * ny
    holds_line = np.abs(c_n) <= s
    along = np.sqrt(np.maximum(s * s - c_n * c_n, 0.0))
    feasible = holds_line & (along + c_l > 0.0)

    # Feasible (and the head-current best effort): cancel the cross-track drift, swim the rest along d.
    vx = along * dx - c_n * nx
    vy = along * dy - c_n * ny

    # Cross-current stronger than the AUV: the ground direction closest to d is tangent to the
    # circle of radius s around V_c; swim perpendicular to that tangent direction.
    c_abs = np.hypot(cu, cv)
    ratio = np.clip(s / np.maximum(c_abs, 1e-12), 0.0, 1.0)
    phi_c = np.arctan2(cv, cu)
    half = np.arcsin(ratio)
    wanted = np.arctan2(dy, dx)
    cand = np.stack([phi_c + half, phi_c - half])
    err = np.abs(np.angle(np.exp(1j * (cand - wanted))))
    best = np.where(err[0] <= err[1], cand[0], cand[1])
    # V_a is perpendicular to the tangent ground direction, on the side that turns toward it.
    side = np.where(err[0] <= err[1], 1.0, -1.0)
    va_angle = best + side * np.pi / 2.0
    cross_vx = s * np.cos(va_angle)
    cross_vy = s * np.sin(va_angle)
    vx = np.where(holds_line, vx, cross_vx)
    vy = np.where(holds_line, vy, cross_vy)

    vx = np.where(moving, vx, 0.0)
    vy = np.where(moving, vy, 0.0)
    ground = (vx + cu) * dx + (vy + cv) * dy
    return VVSResult(vx=vx, vy=vy, feasible=feasible & moving, ground_speed=np.where(moving, ground, 0.0))


def exact_velocity(
    disp_x: np.ndarray,
    disp_y: np.ndarray,
    current_u: np.ndarray,
    current_v: np.ndarray,
    max_speed: float,
    dt: float = 1.0,
) -> VVSResult:
    """Water velocity that lands exactly on ``R_o + disp`` after one step of ``dt``.

    Feasible where the needed speed is at most ``max_speed``; elsewhere the
    command is the needed velocity scaled down to ``max_speed`` (its direction kept).

    Args:
        disp_x: Wanted ground displacement x over the step.
        disp_y: Wanted ground displacement y.
        current_u: Current x.
        current_v: Current y.
        max_speed: Top water-relative speed.
        dt: Step length.

    Returns:
        The commands; ``ground_speed`` is the resulting ground speed along the displacement.
    """
    vx = np.asarray(disp_x, float) / dt - current_u
    vy = np.asarray(disp_y, float) / dt - current_v
    need = np.hypot(vx, vy)
    feasible = need <= max_speed + 1e-9
    scale = np.where(feasible, 1.0, max_speed / np.maximum(need, 1e-12))
    vx, vy = vx * scale, vy * scale
    norm = np.hypot(disp_x, disp_y)
    safe = np.where(norm > 1e-12, norm, 1.0)
    ground = ((vx + current_u) * disp_x + (vy + current_v) * disp_y) / safe
    return VVSResult(vx=vx, vy=vy, feasible=feasible, ground_speed=ground)


def along_heading(vx: np.ndarray, vy: np.ndarray, heading: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A water velocity command cut to the part that the AUV's present heading can swim.

    The speed becomes the command's component along the heading, ``max(0, V_a . h)``
    (the speed ``s >= 0`` that brings ``s h`` closest to ``V_a``), and the
    direction is kept, so the AUV still turns toward it. Facing more than 90
    degrees away from the command, the AUV stops and drifts instead of swimming
    the wrong way at the full needed speed (which, on a hold, doubles the
    distance to the point every step).

    Args:
        vx: Commanded water velocity x.
        vy: Commanded water velocity y.
        heading: The AUV's heading [rad].

    Returns:
        The scaled command ``(vx, vy)``.
    """
    vx, vy = np.asarray(vx, float), np.asarray(vy, float)
    norm = np.hypot(vx, vy)
    along = vx * np.cos(heading) + vy * np.sin(heading)
    scale = np.where(norm > 1e-12, np.maximum(along, 0.0) / np.maximum(norm, 1e-12), 0.0)
    return vx * scale, vy * scale
