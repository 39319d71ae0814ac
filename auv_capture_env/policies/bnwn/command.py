"""The command stage: the step to the chosen neuron (eq. 11-12) or the landing, and VVS (Section V).

:func:`velocity_for` is the water velocity that carries out a ground
displacement in one step (VVS or not, ``vvs_mode``); the grid stage uses it
too, to score each candidate neuron where the AUV would really get to.
:func:`command` turns this step's choice into the water velocity of every
AUV and records in the memory where VVS found the current infeasible (a
re-plan trigger of the next step).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.bnwn.dynamic_grid import neighbourhood_gain
from auv_capture_env.policies.bnwn.intercept import segment_clear
from auv_capture_env.policies.bnwn.params import BNWNParams
from auv_capture_env.policies.vvs import VVSResult, along_heading, exact_velocity, synthesize

if TYPE_CHECKING:
    from auv_capture_env.policies.bnwn.memory import PlannerMemory, PlannerSetup, Route
    from auv_capture_env.policies.bnwn.neurons import Candidates
    from auv_capture_env.policies.bnwn.scoring import Choice

__all__ = ["Command", "Landing", "command", "displacement", "landing", "velocity_for"]


@dataclass(frozen=True)
class Command:
    """The command stage's part of the decision, each ``(B, N)``."""

    disp_x: np.ndarray  # the planned ground displacement of this step
    disp_y: np.ndarray
    vx: np.ndarray  # the water-relative velocity commanded (0 for inactive AUVs)
    vy: np.ndarray
    feasible: np.ndarray  # VVS can hold the planned direction


def velocity_for(
    params: BNWNParams, cfg: EnvConfig, disp_x: np.ndarray, disp_y: np.ndarray, cu: np.ndarray, cv: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Water-relative velocity that carries out the planned displacement, and the VVS feasibility flags."""
    vmax = cfg.auv.max_speed
    length = np.hypot(disp_x, disp_y)
    speed = np.minimum(length / cfg.dt, vmax)
    if not params.use_vvs:
        scale = np.where(length > 1e-12, speed / np.maximum(length, 1e-12), 0.0)
        return disp_x * scale, disp_y * scale, np.ones(np.shape(disp_x), bool)
    exact = exact_velocity(disp_x, disp_y, cu, cv, vmax, cfg.dt)
    if params.vvs_mode == "exact":
        return exact.vx, exact.vy, exact.feasible
    heading = synthesize(disp_x, disp_y, speed, cu, cv)
    # The exact form where the heading form cannot hold the line but the top speed can, and
    # for the centre neuron: waiting means holding station against the current, not drifting.
    rescue = ~heading.feasible & exact.feasible | (length <= 1e-12)
    vx = np.where(rescue, exact.vx, heading.vx)
    vy = np.where(rescue, exact.vy, heading.vy)
    return vx, vy, heading.feasible | rescue | (length <= 1e-12)


@dataclass(frozen=True)
class Landing:
    """Which AUVs land on (or hold) their capture point this step, and the exact VVS command for it."""

    landing: np.ndarray  # (B, N)
    land: VVSResult  # exact_velocity onto the capture point, (B, N) each


def landing(
    params: BNWNParams, memory: PlannerMemory, view: TeamView, route: Route, threatened: np.ndarray | None
) -> Landing:
    """Land on the capture point with the exact displacement where the turn limit lets the AUV do it this step.

    Only on the last leg; an AUV already on its point holds it. With a moving
    point (intercept) only along a move that misses the static obstacles;
    ``threatened`` (``landing_clearance``) marks the AUVs that give it up
    for a moving obstacle predicted there. With ``hold_along_heading`` the
    command is cut to what the heading can swim (:func:`along_heading`)
    where the current is slower than that bound.
    """
    cfg = view.config
    gx, gy = view.point_x - view.x, view.point_y - view.y
    dist_goal = np.hypot(gx, gy)
    land = exact_velocity(gx, gy, view.current_u, view.current_v, cfg.auv.max_speed, cfg.dt)
    need_speed = np.hypot(land.vx, land.vy)
    need_turn = np.abs(np.angle(np.exp(1j * (np.arctan2(land.vy, land.vx) - view.heading))))
    turnable = need_turn <= need_speed * cfg.dt / cfg.auv.turn_radius + 0.05
    holding = dist_goal <= cfg.capture.occupy_distance
    lands = route.last_leg & ((land.feasible & turnable & (dist_goal <= cfg.auv.max_speed * cfg.dt)) | holding)
    if memory.moving_aim:
        # A moving point (intercept): land on it only along a move that misses the static obstacles.
        body = cfg.auv.body_radius
        lands &= segment_clear(
            view.x, view.y, view.point_x, view.point_y, view.static_x, view.static_y, view.static_r + body
        )
    if threatened is not None:
        lands &= ~threatened
    if params.hold_along_heading > 0:
        cut = np.hypot(view.current_u, view.current_v) < params.hold_along_heading
        vx, vy = along_heading(land.vx, land.vy, view.heading)
        land = dataclasses.replace(land, vx=np.where(cut, vx, land.vx), vy=np.where(cut, vy, land.vy))
    return Landing(lands, land)


def displacement(view: TeamView, cand: Candidates, choice: Choice, land: Landing) -> tuple[np.ndarray, np.ndarray]:
    """The step ``y (Z_n - R_o)`` to the chosen neuron (eq. 11-12), or onto the capture point when landing."""
    zx = np.take_along_axis(cand.x, choice.chosen[..., None], axis=-1)[..., 0]
    zy = np.take_along_axis(cand.y, choice.chosen[..., None], axis=-1)[..., 0]
    gain = neighbourhood_gain(cand.ellipse.lambda_hw, cand.ellipse.lambda_lw)
    disp_x = np.where(choice.any_valid, gain * (zx - view.x), 0.0)
    disp_y = np.where(choice.any_valid, gain * (zy - view.y), 0.0)
    disp_x = np.where(land.landing, view.point_x - view.x, disp_x)
    disp_y = np.where(land.landing, view.point_y - view.y, disp_y)
    return disp_x, disp_y


def command(
    setup: PlannerSetup,
    memory: PlannerMemory,
    view: TeamView,
    disp: tuple[np.ndarray, np.ndarray],
    land: Landing,
    active: np.ndarray,
) -> tuple[PlannerMemory, Command]:
    """The water velocity that swims the displacement ``disp`` (VVS), the exact form for landing AUVs."""
    params = setup.params
    disp_x, disp_y = disp
    vx, vy, feasible = velocity_for(params, view.config, disp_x, disp_y, view.current_u, view.current_v)
    if params.use_vvs:
        # Landing AUVs use the exact form.
        vx = np.where(land.landing, land.land.vx, vx)
        vy = np.where(land.landing, land.land.vy, vy)
        feasible = np.where(land.landing, land.land.feasible, feasible)
    vx = np.where(active, vx, 0.0)
    vy = np.where(active, vy, 0.0)
    memory = dataclasses.replace(memory, infeasible=active & ~feasible & ~land.landing)
    return memory, Command(disp_x, disp_y, vx, vy, feasible)
