"""The paper's method as a policy: BNWN path planning, DJ, dynamic grid and VVS.

Per AUV and step (everything from what that AUV may know, a
:class:`~auv_capture_env.core.views.TeamView`), as stages that are
functions of the planner's state
(:class:`~auv_capture_env.policies.bnwn.memory.PlannerMemory`; each returns
the next memory and its part of the decision):

1. **Plan** (at the first step, when the capture point changes, after VVS
   reports an infeasible current, when the AUV is pushed more than
   ``replan_distance`` off its leg, or when it stalls): the red-node chain
   from the AUV to its capture point around the static map, the wrecks and
   the teammates already holding their points
   (:mod:`~auv_capture_env.policies.bnwn.subtargets`), then **advance** to
   the next red node once within ``d_min`` of the current one, or once past
   it along the leg (both in :mod:`~auv_capture_env.policies.bnwn.chains`).
2. **Track**: the sightings of the moving obstacles, and each obstacle as
   forecast from them (:mod:`~auv_capture_env.policies.bnwn.tracking`).
3. **DJ**: the fastest dangerous obstacle sets ``v_b``
   (:mod:`~auv_capture_env.policies.bnwn.dj`).
4. **Dynamic grid**: steps ``tau, kappa``, the ellipse toward the red node,
   the candidate neurons and where each takes the AUV
   (:mod:`~auv_capture_env.policies.bnwn.neurons` on
   :mod:`~auv_capture_env.policies.bnwn.dynamic_grid`).
5. **Score**: eq. 7 over the static obstacles, the moving obstacles and
   the teammates; ``Z_n`` by eq. 15
   (:mod:`~auv_capture_env.policies.bnwn.scoring`).
6. **Command**: the step ``y (Z_n - R_o)`` of eq. 11-12 (or the landing on
   the capture point) and VVS (:mod:`~auv_capture_env.policies.vvs`): the
   water-relative velocity whose sum with the measured current follows the
   step (:mod:`~auv_capture_env.policies.bnwn.command`); the turn-limited
   controller turns it into the env's action.

Choices where the paper is silent (all fields of
:class:`~auv_capture_env.policies.bnwn.params.BNWNParams`, passed by name):

* The static obstacles enter eq. 7 whether black, gray or green
  (``repel_green=True``): a green node only matters once the AUV has been
  pushed off its leg, where ignoring it would be unsafe. The influence radius
  ``zeta R`` of each obstacle comes from the division against the line from
  the AUV to its capture point at planning time, reduced (never below the
  radius plus margin) so that the capture point stays outside it.
* **The step is the chosen neuron** (eq. 11-12): the AUV swims
  ``y (Z_n - R_o)`` in one iteration, so the grid's axial step ``tau`` and
  lateral step ``kappa`` set how far and how fast it goes, within the env's
  top speed and turn limit (``tau = 6.41`` for a slow obstacle is swum at
  ``max_speed``). DJ's verdict sets ``v_b``: for a fast obstacle
  (``v_b > v_e``) the forward neurons come closer (the AUV slows down) and
  the lateral ones move out (it sidesteps); for a slow one the opposite.
* **Waiting** (the centre neuron, holding station against the current) is
  a candidate whenever DJ flags an obstacle (the paper's mechanism), and,
  with ``hold_on_threat`` (ours), also whenever a source that moves over
  ground is predicted within ``D_max`` of some neuron.
* DJ is read from the algorithm box with the reading ``dj_reading``
  (:mod:`~auv_capture_env.policies.bnwn.dj`): ``"arrival"`` (default) takes
  the box's last distance test at the AUV's arrival at the crossing, which
  flags a fast obstacle as soon as two sightings are in; ``"literal"`` takes
  it now, which fires about a step before the contact.
* Moving obstacles enter eq. 7 as sources: with ``repel_moving="all"``
  (ours, default) every moving obstacle in view (or dead-reckoned),
  with ``"dangerous"`` (the paper: "detected dynamic obstacles" judged by DJ)
  only those DJ flags; influence radius ``radius + moving_margin``.
  With ``predict_moving`` they are extrapolated over ``lookahead`` steps
  (plus half a step) at the constant speed and turn rate of their last
  three sightings, and an obstacle that left the sonar cone is dead-reckoned
  for ``track_memory`` steps.
* Teammates are sources with influence radius ``teammate_radius`` (small,
  so that AUVs on neighbouring capture points, ``R sqrt(2)`` apart, do not
  push each other off), extrapolated at their ground velocity; with
  ``share_intent`` each AUV also knows the next step of the teammates before
  it in agent order (a second scoring pass).
* With ``share_sightings`` (ours) the AUVs pool what their sonars see: a
  moving obstacle any live teammate sees is known to all of them (tracked,
  predicted and a source), so one coming from behind, outside an AUV's own
  forward cone, is no longer a surprise. The paper's AUVs share target and
  point information; sharing obstacle sightings is our assumption.
* Neurons are scored where the AUV would really get to: the commanded
  water velocity (VVS or not) turned at most ``speed dt / R``, plus the
  current; static obstacles are measured ``static_lookahead`` steps along.
* The centre neuron (wait, holding station against the current) is allowed
  only while something that moves over ground is near; when every neuron is
  threatened, the one with the most clearance is taken (escape).
* On the final approach (``kinematic_approach``), neurons are ranked by the
  turn-limited path length to the capture point, not the straight distance.
* The env caps the swimming speed at ``max_speed`` (5 by default), so grid
  steps beyond it (``tau = 6.41`` for a slow obstacle) are swum at
  ``max_speed``; the planner re-plans from the position actually reached at
  every step, which is how the grid is anchored at ``A_n``.
* On the last leg, once the capture point is within one step and the turn
  limit allows it, the AUV lands on it and then holds it against the current
  with the exact form of VVS (``vvs.exact_velocity``): eq. 28's fixed speed
  cannot stop on a point.
* With ``use_vvs=False`` the AUV swims along the step ignoring the current
  (the paper's "without VVS" runs of Fig. 14-15).
* **A moving target** (ours; the paper's target is static), with
  ``intercept``: the chain is planned to where the AUV's capture point will
  be when the AUV can get there, predicted at constant velocity from the
  target's track (:mod:`~auv_capture_env.policies.bnwn.intercept`, which says
  what is assumed known), and the landing aims at where the point will be
  after this step. While that prediction stays within ``repair_distance`` of
  the goal the chain was planned to, only the chain's last node (the goal)
  follows it; the chain is re-planned beyond that, or when the AUV gets
  another point, and stall detection runs on as before. With ``encircle``
  the goals are pushed out onto a ring around the predicted target that
  tightens at the pace of the team's farthest AUV (see
  :func:`~auv_capture_env.policies.bnwn.intercept.encircle_points`). With a
  static target the prediction is the capture point itself and nothing
  changes.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.base import register_policy
from auv_capture_env.policies.bnwn.chains import advance, aim, plan
from auv_capture_env.policies.bnwn.command import command, displacement, landing
from auv_capture_env.policies.bnwn.decision import Decision, episode_overlays, grid_series, step_overlays
from auv_capture_env.policies.bnwn.dj import judge
from auv_capture_env.policies.bnwn.memory import PlannerMemory, PlannerSetup, start_memory
from auv_capture_env.policies.bnwn.neurons import grid_stage
from auv_capture_env.policies.bnwn.pace import pace
from auv_capture_env.policies.bnwn.params import PAPER_AVOIDANCE, BNWNParams
from auv_capture_env.policies.bnwn.scoring import landing_threatened, score, sources
from auv_capture_env.policies.bnwn.subtargets import RedNodeChain
from auv_capture_env.policies.bnwn.tracking import track
from auv_capture_env.policies.controller import velocity_to_action

__all__ = ["VARIANTS", "BNWNPolicy", "Decision", "team_sightings"]


def team_sightings(view: TeamView) -> TeamView:
    """``view`` with every live AUV knowing the moving obstacles that any live AUV sees.

    The view's ``moving_x/y/r`` ``(B, N, O)`` are NaN where an AUV does not see
    an obstacle; here each obstacle seen by someone in a world is given, to
    every live AUV of that world, as the first seer (in agent order) sees it.
    """
    seen = np.isfinite(view.moving_x) & view.alive[..., None]
    known = seen.any(axis=1, keepdims=True)  # (B, 1, O)
    first = np.argmax(seen, axis=1)[:, None, :]  # (B, 1, O)
    share = known & view.alive[..., None]

    def pooled(a: np.ndarray) -> np.ndarray:
        return np.where(share, np.take_along_axis(a, first, axis=1), np.nan)

    return dataclasses.replace(
        view, moving_x=pooled(view.moving_x), moving_y=pooled(view.moving_y), moving_r=pooled(view.moving_r)
    )


class BNWNPolicy:
    """Bionic neural wave network planner with DJ and VVS (the paper's method).

    Args:
        params: The planner's parameters (:class:`~auv_capture_env.policies.bnwn.params.BNWNParams`,
            whose docstring lists them with their paper symbols); default: the defaults.
        record: Keep every step's :class:`Decision` of world 0 in :attr:`history`.
        **overrides: Any field of ``BNWNParams`` by name, applied on top of ``params``
            (``make_policy("bnwn", use_dj=False)``).

    Attributes:
        setup: What the parameters and the env's config fix for the episode
            (:class:`~auv_capture_env.policies.bnwn.memory.PlannerSetup`).
        memory: The planner's state after the last step (``None`` before the first).
    """

    name = "bnwn"

    def __init__(self, params: BNWNParams | None = None, *, record: bool = True, **overrides: Any) -> None:
        self.params = BNWNParams.from_kwargs(params, **overrides)
        self.grid = self.params.grid()
        self.record = record
        self._config: EnvConfig | None = None
        self.setup: PlannerSetup | None = None
        self.memory: PlannerMemory | None = None
        self.history: list[Decision] = []
        self.last: Decision | None = None

    @property
    def chains(self) -> tuple[tuple[RedNodeChain | None, ...], ...]:
        """Every AUV's red-node chain ``[world][auv]`` (empty before the first step)."""
        return () if self.memory is None else self.memory.chains

    # ------------------------------------------------------------------ protocol
    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:  # noqa: ARG002 - deterministic
        """Forget the last episode's plans and tracks."""
        self._config = config
        self.setup = PlannerSetup.for_config(self.params, config)
        self.memory = None
        self.history = []
        self.last = None

    def act(self, view: TeamView) -> np.ndarray:
        """Actions of every AUV: the stages of the method (see the module docstring) over :attr:`memory`."""
        cfg = view.config
        if self.setup is None or self._config is not cfg:
            self.reset(cfg, np.random.default_rng(0))
        assert self.setup is not None
        setup = self.setup
        memory = start_memory(setup, view) if self.memory is None else self.memory
        active = view.alive & view.has_point
        # 1. Plan: where to aim, the red-node chains, the current red node.
        memory, view = aim(setup, memory, view, active)
        if self.params.share_sightings:
            view = team_sightings(view)
        memory, replanned = plan(setup, memory, view, active)
        memory, route = advance(setup, memory, view, active)
        # 2. Track the moving obstacles; 3. DJ on their tracks.
        memory, forecast = track(setup, memory, view)
        memory, danger = judge(setup, memory, view, route, active)
        obstacles = sources(self.params, forecast, danger.dangerous)
        # 4. The dynamic grid's candidate neurons.
        cand = grid_stage(setup, memory, view, route, danger, active)
        # 5. Score them (landing on the capture point where the turn limit lets the AUV do it).
        threatened = landing_threatened(self.params, view, obstacles) if self.params.landing_clearance > 0 else None
        land = landing(self.params, memory, view, route, threatened)
        memory, choice = score(setup, memory, view, cand, obstacles, land.landing, active)
        # 6. Command: the step to the chosen neuron (or the landing), at the pace the patrols allow
        # (ours, with ``pace``), with VVS.
        disp_x, disp_y = displacement(view, cand, choice, land)
        if self.params.pace:
            fraction = np.where(land.landing, 1.0, pace(setup, view, memory.tracks, forecast, disp_x, disp_y, active))
            disp_x, disp_y = fraction * disp_x, fraction * disp_y
        memory, cmd = command(setup, memory, view, (disp_x, disp_y), land, active)
        self.memory = memory
        ell = cand.ellipse
        decision = Decision(
            t=view.t.copy(),
            red_x=route.red_x,
            red_y=route.red_y,
            red_index=route.red_index,
            v_b=danger.v_b,
            dangerous=danger.dangerous,
            tau=ell.tau,
            kappa=ell.kappa,
            lambda_hw=ell.lambda_hw,
            lambda_lw=ell.lambda_lw,
            ellipse_center=np.stack([ell.center_x, ell.center_y], axis=-1),
            ellipse_axes=np.stack([ell.a, ell.b], axis=-1),
            ellipse_angle=ell.theta,
            neurons=np.stack([cand.x, cand.y], axis=-1),
            valid=choice.valid,
            pheromone=choice.pheromone,
            chosen=choice.chosen,
            waypoint=np.stack([view.x + cmd.disp_x, view.y + cmd.disp_y], axis=-1),
            vvs_feasible=cmd.feasible | ~active,
            replanned=replanned,
            active=active,
        )
        self.last = decision
        if self.record:
            self.history.append(decision)
        return velocity_to_action(cfg, view.heading, cmd.vx, cmd.vy)

    # ------------------------------------------------------------------ outputs
    def planned_paths(self) -> list[list[np.ndarray | None]]:
        """Every AUV's current chain ``[world][auv]`` as a polyline from where it was planned."""
        return [[None if c is None else c.polyline for c in row] for row in self.chains]

    def overlays(self) -> list[dict[str, Any]]:
        """World 0's chains, ellipses, candidate neurons and chosen waypoints (renderer overlays)."""
        if self.memory is None:
            return []
        return step_overlays(list(self.chains[0]), self.last)

    def figure_overlays(self, every: int = 6) -> list[dict[str, Any]]:
        """Overlays for a whole-episode figure like the paper's Fig. 12 (see :func:`episode_overlays`)."""
        if self.memory is None:
            return []
        return episode_overlays(list(self.chains[0]), self.last, self.history, self.grid.beta, self.params.d_min, every)

    def grid_series(self) -> dict[str, np.ndarray]:
        """World 0's grid quantities over the episode, each ``(T, N)`` (NaN where inactive): Fig. 13's data."""
        return grid_series(self.history, self.grid.beta)


# The registered variants: name -> (the BNWNParams fields it sets, its description).
VARIANTS: Mapping[str, tuple[Mapping[str, Any], str]] = MappingProxyType(
    {
        "bnwn": ({}, "the paper's method: BNWN red-node chains + dynamic grid + DJ + VVS current compensation"),
        "bnwn-novvs": (
            {"use_vvs": False},
            "BNWN without VVS: the current is not compensated (Fig. 14's comparison)",
        ),
        "bnwn-paper": (
            PAPER_AVOIDANCE,
            "BNWN avoiding moving obstacles by the paper's mechanism alone "
            "(DJ-flagged sources as sighted; our extras off)",
        ),
        "bnwn-intercept": (
            {"intercept": True},
            "BNWN with interception: plans to where the capture point will be (constant-velocity target prediction)",
        ),
        "bnwn-encircle": (
            {"intercept": True, "encircle": True},
            "BNWN with interception and encirclement: the team closes a ring around the predicted target together",
        ),
    }
)


def _variant_factory(name: str, fields: Mapping[str, Any]) -> Any:
    """The factory of variant ``name``: ``BNWNPolicy`` with ``fields`` under the caller's keyword arguments."""

    def make(**kwargs: Any) -> BNWNPolicy:
        policy = BNWNPolicy(**{**fields, **kwargs})
        policy.name = name
        return policy

    return make


register_policy("bnwn", BNWNPolicy, VARIANTS["bnwn"][1])
for _name, (_fields, _description) in VARIANTS.items():
    if _name != "bnwn":
        register_policy(_name, _variant_factory(_name, _fields), _description)
