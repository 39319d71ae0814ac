"""The BNWN planner's state: what is fixed for an episode, and what it remembers from step to step.

:class:`PlannerSetup` holds what a policy's parameters and the env's
config fix for a whole episode; :class:`PlannerMemory` holds everything the
planner carries from one step to the next (the red-node chains and the place
on them, the stall and re-plan watch, the obstacle and target tracks, the
last DJ verdict). Each stage of
:meth:`~auv_capture_env.policies.bnwn.policy.BNWNPolicy.act` is a function
``(setup, memory, view, ...) -> (memory, part of the decision)`` that
returns a new memory through :func:`dataclasses.replace` and never writes
into the arrays or tracks of the memory it was given, so a memory can be
kept, compared or replayed.

The small frozen records of this module (:class:`Route`, :class:`Forecast`,
and :class:`~auv_capture_env.policies.bnwn.dj.Danger`) are the parts of one step's decision that later stages read.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.bnwn.dj import Danger, TrackBuffer
from auv_capture_env.policies.bnwn.dynamic_grid import GridParams
from auv_capture_env.policies.bnwn.intercept import TargetTrack
from auv_capture_env.policies.bnwn.params import BNWNParams
from auv_capture_env.policies.bnwn.subtargets import RedNodeChain, SubtargetParams

__all__ = ["Danger", "Forecast", "PlannerMemory", "PlannerSetup", "Route", "start_memory"]

Chains = tuple[tuple[RedNodeChain | None, ...], ...]


@dataclass(frozen=True)
class PlannerSetup:
    """What is fixed for an episode: the parameters, the dynamic grid's and the red-node recursion's."""

    params: BNWNParams
    grid: GridParams
    subtargets: SubtargetParams

    @classmethod
    def for_config(cls, params: BNWNParams, config: EnvConfig) -> PlannerSetup:
        """The setup of ``params`` in the env of ``config`` (walls, turning radius, body)."""
        ws = config.workspace
        subtargets = SubtargetParams(
            turn_radius=config.auv.turn_radius,
            bounds=(0.0, 0.0, ws.width, ws.height),
            margin=config.auv.body_radius + 1.0,
            wall_margin=config.auv.turn_radius,
            **params.subtarget_kwargs(),
        )
        return cls(params=params, grid=params.grid(), subtargets=subtargets)


@dataclass(frozen=True)
class PlannerMemory:
    """Everything the planner carries from one step to the next, for B worlds of N AUVs.

    Shapes use ``B`` worlds, ``N`` AUVs, ``M`` static and ``O`` moving obstacles.
    """

    chains: Chains  # [world][auv] the red-node chain (None: not planned yet)
    goal: np.ndarray  # (B, N, 2) the goal each chain was planned to
    goal_now: np.ndarray  # (B, N, 2) the goal the chain's last node is at now
    plan_goal: np.ndarray  # (B, N, 2) this step's goals (set by the plan stage's aim)
    offset: np.ndarray  # (B, N, 2) capture point minus target (encircling, intercept)
    red_index: np.ndarray  # (B, N) current node (-1: no chain)
    static_rho: np.ndarray  # (B, N, M) influence radii of the static obstacles from the last plan
    last_replan: np.ndarray  # (B, N) step of the last re-plan
    best_dist: np.ndarray  # (B, N) closest approach to the current node so far
    stall: np.ndarray  # (B, N) steps without progress toward it
    infeasible: np.ndarray  # (B, N) VVS reported the current infeasible last step
    has_lead_in: np.ndarray  # (B, N) the chain carries a lead-in node before its goal
    tracks: TrackBuffer  # sightings of every moving obstacle by every AUV
    seen_radius: np.ndarray  # (B, N, O) radius of each moving obstacle as last seen
    dangerous: np.ndarray  # (B, N, O) the last DJ flags
    target_track: TargetTrack  # the target's sightings (intercept, encircle)
    target_v: np.ndarray  # (B, 2) the target's estimated velocity
    moving_aim: bool  # this step's goals move (a moving target)
    waited: np.ndarray  # (B, N) steps waited in a row (intercept's max_wait)


@dataclass(frozen=True)
class Route:
    """Where each AUV is heading this step (the plan stage's part of the decision), each ``(B, N)``."""

    red_x: np.ndarray  # current red node
    red_y: np.ndarray
    red_index: np.ndarray  # its index in the chain (-1: inactive or no chain)
    last_leg: np.ndarray  # the red node is the chain's goal


@dataclass(frozen=True)
class Forecast:
    """The moving obstacles as each AUV knows them this step (the track stage's part), each ``(B, N, O)``.

    Positions as sighted (or dead-reckoned from the track just out of view),
    radius plus the AUV's body, velocity and turn rate from the track (zero
    without ``predict_moving``).
    """

    x: np.ndarray
    y: np.ndarray
    reach: np.ndarray  # obstacle radius + AUV body radius
    vx: np.ndarray
    vy: np.ndarray
    turn: np.ndarray  # turn rate [rad per unit time]


def start_memory(setup: PlannerSetup, view: TeamView) -> PlannerMemory:
    """The memory before an episode's first step: no chains, empty tracks."""
    b_size, n = view.x.shape
    o = view.moving_x.shape[-1]
    params = setup.params
    return PlannerMemory(
        chains=tuple((None,) * n for _ in range(b_size)),
        goal=np.full((b_size, n, 2), np.nan),
        goal_now=np.full((b_size, n, 2), np.nan),
        plan_goal=np.full((b_size, n, 2), np.nan),
        offset=np.full((b_size, n, 2), np.nan),
        red_index=np.full((b_size, n), -1, dtype=np.int64),
        static_rho=np.zeros((b_size, n, view.static_x.shape[1])),
        last_replan=np.full((b_size, n), -(10**9), dtype=np.int64),
        best_dist=np.full((b_size, n), np.inf),
        stall=np.zeros((b_size, n), dtype=np.int64),
        infeasible=np.zeros((b_size, n), bool),
        has_lead_in=np.zeros((b_size, n), bool),
        tracks=TrackBuffer(b_size, n, o, params.track_length, max_gap=params.track_memory),
        seen_radius=np.full(view.moving_r.shape, np.nan),
        dangerous=np.zeros((b_size, n, o), dtype=bool),
        target_track=TargetTrack(b_size, params.intercept_window),
        target_v=np.zeros((b_size, 2)),
        moving_aim=False,
        waited=np.zeros((b_size, n), dtype=np.int64),
    )
