"""The paper's method as a policy: BNWN path planning, DJ, dynamic grid and VVS.

Per AUV and step (everything from what that AUV may know, a
:class:`~auv_capture_env.core.views.TeamView`):

1. **Plan** (at the first step, when the capture point changes, after VVS
   reports an infeasible current, when the AUV is pushed more than
   ``replan_distance`` off its leg, or when it stalls): the red-node chain
   from the AUV to its capture point around the static map, the wrecks and
   the teammates already holding their points
   (:mod:`~auv_capture_env.policies.bnwn.subtargets`; kept and followed by
   :mod:`~auv_capture_env.policies.bnwn.chains`).
2. **Advance** to the next red node once within ``d_min`` of the current
   one, or once past it along the leg.
3. **DJ**: tracks of the moving obstacles the sonar saw; the fastest
   dangerous one sets ``v_b`` (:mod:`~auv_capture_env.policies.bnwn.dj`).
4. **Dynamic grid**: steps ``tau, kappa``, the ellipse toward the red node,
   the candidate neurons (:mod:`~auv_capture_env.policies.bnwn.dynamic_grid`).
5. **Pheromone and waypoint**: eq. 7 over the static obstacles, the moving
   obstacles and the teammates; ``Z_n`` by eq. 15; the step
   ``y (Z_n - R_o)`` of eq. 11-12
   (:mod:`~auv_capture_env.policies.bnwn.scoring`).
6. **VVS** (:mod:`~auv_capture_env.policies.vvs`): the water-relative
   velocity whose sum with the measured current follows the step; the
   turn-limited controller turns it into the env's action.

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
from typing import Any

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.base import register_policy
from auv_capture_env.policies.bnwn.chains import ChainFollowing
from auv_capture_env.policies.bnwn.decision import Decision, episode_overlays, grid_series, step_overlays
from auv_capture_env.policies.bnwn.dj import TrackBuffer, danger_closest_approach, danger_judgment
from auv_capture_env.policies.bnwn.dynamic_grid import (
    ellipse,
    neighbourhood_gain,
    neuron_lattice,
)
from auv_capture_env.policies.bnwn.intercept import (
    TargetTrack,
    encircle_points,
    intercept_time,
    predict_points,
    segment_clear,
)
from auv_capture_env.policies.bnwn.params import PAPER_AVOIDANCE, BNWNParams
from auv_capture_env.policies.bnwn.scoring import NeuronScoring
from auv_capture_env.policies.bnwn.subtargets import RedNodeChain, SubtargetParams
from auv_capture_env.policies.controller import velocity_to_action
from auv_capture_env.policies.vvs import exact_velocity

__all__ = ["BNWNPolicy", "Decision", "team_sightings"]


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


class BNWNPolicy(ChainFollowing, NeuronScoring):
    """Bionic neural wave network planner with DJ and VVS (the paper's method).

    Args:
        params: The planner's parameters (:class:`~auv_capture_env.policies.bnwn.params.BNWNParams`,
            whose docstring lists them with their paper symbols); default: the defaults.
        record: Keep every step's :class:`Decision` of world 0 in :attr:`history`.
        **overrides: Any field of ``BNWNParams`` by name, applied on top of ``params``
            (``make_policy("bnwn", use_dj=False)``).
    """

    name = "bnwn"

    def __init__(self, params: BNWNParams | None = None, *, record: bool = True, **overrides: Any) -> None:
        self.params = BNWNParams.from_kwargs(params, **overrides)
        self.grid = self.params.grid()
        self.record = record
        self._config: EnvConfig | None = None
        self.chains: list[list[RedNodeChain | None]] = []
        self.history: list[Decision] = []
        self.last: Decision | None = None
        self._obstacle_sources: tuple[tuple[int, int], tuple[np.ndarray, ...]] | None = None

    # ------------------------------------------------------------------ protocol
    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:  # noqa: ARG002 - deterministic
        """Forget the last episode's plans and tracks."""
        self._config = config
        ws = config.workspace
        self.subtargets = SubtargetParams(
            turn_radius=config.auv.turn_radius,
            bounds=(0.0, 0.0, ws.width, ws.height),
            margin=config.auv.body_radius + 1.0,
            wall_margin=config.auv.turn_radius,
            **self.params.subtarget_kwargs(),
        )
        self.chains = []
        self.history = []
        self.last = None
        self._tracks: TrackBuffer | None = None
        self._seen_radius: np.ndarray = np.zeros((0, 0, 0))

    def act(self, view: TeamView) -> np.ndarray:
        """Actions of every AUV (see the module docstring for the steps)."""
        cfg = view.config
        if self._config is None or self._config is not cfg:
            self.reset(cfg, np.random.default_rng(0))
        n = view.x.shape[1]
        if not self.chains:
            self._start(view)
        active = view.alive & view.has_point
        view = self._aim(view, active)
        if self.params.share_sightings:
            view = team_sightings(view)
        replanned = self._plan(view, active)
        red_x, red_y, red_index, last_leg = self._advance(view, active)

        # DJ on the tracks of moving obstacles in view.
        assert self._tracks is not None
        self._tracks.update(view.t.astype(float), view.moving_x, view.moving_y)
        self._seen_radius = np.where(np.isfinite(view.moving_r), view.moving_r, self._seen_radius)
        self._obstacle_sources = None  # recomputed from the updated tracks
        s_angle = cfg.sensors.half_angle if self.params.s_angle is None else self.params.s_angle
        if self.params.dj_rule == "paper":
            dangerous, v_ob = danger_judgment(
                self._tracks,
                view.x,
                view.y,
                red_x,
                red_y,
                self.grid.e1,
                s_angle,
                self.grid.d_max,
                self.params.dj_reading,
            )
        else:
            dangerous, v_ob = danger_closest_approach(
                self._tracks, view.x, view.y, red_x, red_y, self.grid.e1, distance_threshold=self.grid.d_max
            )
        if not self.params.use_dj:
            dangerous = np.zeros_like(dangerous)
        dangerous &= active[..., None]
        v_b = np.where(dangerous, v_ob, 0.0).max(axis=-1, initial=0.0)
        self._dangerous = dangerous

        # Dynamic grid and candidate neurons.
        ell = ellipse(view.x, view.y, red_x, red_y, v_b, self.grid)
        nx, ny, lat_m, lat_n, inside = neuron_lattice(view.x, view.y, ell, self.grid)
        # Where each candidate can really take the AUV in one step (turn-limited), and beyond.
        reach_x, reach_y, reach_heading = self._reach(view, nx, ny)
        chi = np.abs(
            np.angle(np.exp(1j * (np.arctan2(ny - view.y[..., None], nx - view.x[..., None]) - ell.theta[..., None])))
        )
        chi = np.where(np.hypot(nx - view.x[..., None], ny - view.y[..., None]) > 1e-9, chi, np.pi)
        # Chasing a moving point, every node may end up beside or behind the AUV: rank neurons by the
        # turn-limited path (kinematic_approach) on every leg then, not only on the last one.
        approach_leg = last_leg | (active & self._moving_aim)
        cand = self._candidates(view, reach_x, reach_y, reach_heading, red_x, red_y, inside, chi, approach_leg)
        hold = (lat_m == 0) & (lat_n == 0)
        # Landing on the capture point with the exact displacement, where the turn limit lets the
        # AUV do it this step (otherwise the grid brings it round), and holding it once there.
        gx, gy = view.point_x - view.x, view.point_y - view.y
        dist_goal = np.hypot(gx, gy)
        land = exact_velocity(gx, gy, view.current_u, view.current_v, cfg.auv.max_speed, cfg.dt)
        need_speed = np.hypot(land.vx, land.vy)
        need_turn = np.abs(np.angle(np.exp(1j * (np.arctan2(land.vy, land.vx) - view.heading))))
        turnable = need_turn <= need_speed * cfg.dt / cfg.auv.turn_radius + 0.05
        holding = dist_goal <= cfg.capture.occupy_distance
        landing = last_leg & ((land.feasible & turnable & (dist_goal <= cfg.auv.max_speed * cfg.dt)) | holding)
        if self._moving_aim:
            # A moving point (intercept): land on it only along a move that misses the static obstacles.
            body = cfg.auv.body_radius
            landing &= segment_clear(
                view.x, view.y, view.point_x, view.point_y, view.static_x, view.static_y, view.static_r + body
            )
        if self.params.landing_clearance > 0:
            landing &= ~self._landing_threatened(view)
        scored = self._score(view, cand, hold, None)
        if self.params.share_intent and n > 1:
            # Intention sharing (ours): teammates tell each other where they are about to go; an
            # AUV re-decides knowing the choices of the teammates before it in agent order, so
            # two AUVs no longer dodge into the same spot.
            intent_x = np.take_along_axis(reach_x, scored[2][..., None], axis=-1)[..., 0]
            intent_y = np.take_along_axis(reach_y, scored[2][..., None], axis=-1)[..., 0]
            intent_x = np.where(landing, view.point_x, np.where(active, intent_x, view.x))
            intent_y = np.where(landing, view.point_y, np.where(active, intent_y, view.y))
            scored = self._score(view, cand, hold, (intent_x, intent_y))
        x_val, valid, chosen, any_valid = scored
        if self._moving_aim:
            chosen = self._stop_waiting(active, landing, hold, x_val, valid, chosen)
        zx = np.take_along_axis(nx, chosen[..., None], axis=-1)[..., 0]
        zy = np.take_along_axis(ny, chosen[..., None], axis=-1)[..., 0]
        gain = neighbourhood_gain(ell.lambda_hw, ell.lambda_lw)
        disp_x = np.where(any_valid, gain * (zx - view.x), 0.0)
        disp_y = np.where(any_valid, gain * (zy - view.y), 0.0)

        disp_x = np.where(landing, view.point_x - view.x, disp_x)
        disp_y = np.where(landing, view.point_y - view.y, disp_y)

        vx, vy, feasible = self._velocity(view, disp_x, disp_y, landing, land)
        vx = np.where(active, vx, 0.0)
        vy = np.where(active, vy, 0.0)
        self._infeasible = active & ~feasible & ~landing
        decision = Decision(
            t=view.t.copy(),
            red_x=red_x,
            red_y=red_y,
            red_index=red_index,
            v_b=v_b,
            dangerous=dangerous,
            tau=ell.tau,
            kappa=ell.kappa,
            lambda_hw=ell.lambda_hw,
            lambda_lw=ell.lambda_lw,
            ellipse_center=np.stack([ell.center_x, ell.center_y], axis=-1),
            ellipse_axes=np.stack([ell.a, ell.b], axis=-1),
            ellipse_angle=ell.theta,
            neurons=np.stack([nx, ny], axis=-1),
            valid=valid,
            pheromone=x_val,
            chosen=chosen,
            waypoint=np.stack([view.x + disp_x, view.y + disp_y], axis=-1),
            vvs_feasible=feasible | ~active,
            replanned=replanned,
            active=active,
        )
        self.last = decision
        if self.record:
            self.history.append(decision)
        return velocity_to_action(cfg, view.heading, vx, vy)

    # ------------------------------------------------------------------ parts
    def _start(self, view: TeamView) -> None:
        b_size, n = view.x.shape
        self.chains = [[None] * n for _ in range(b_size)]
        self._goal = np.full((b_size, n, 2), np.nan)
        self._red_index = np.full((b_size, n), -1, dtype=np.int64)
        self._static_rho = np.zeros((b_size, n, view.static_x.shape[1]))
        self._last_replan = np.full((b_size, n), -(10**9), dtype=np.int64)
        self._best_dist = np.full((b_size, n), np.inf)
        self._stall = np.zeros((b_size, n), dtype=np.int64)
        self._infeasible = np.zeros((b_size, n), bool)
        self._tracks = TrackBuffer(
            b_size, n, view.moving_x.shape[-1], self.params.track_length, max_gap=self.params.track_memory
        )
        # The radius of every moving obstacle as last seen, for the ones dead-reckoned out of view.
        self._seen_radius = np.full(view.moving_r.shape, np.nan)
        self._dangerous = np.zeros((b_size, n, view.moving_x.shape[-1]), dtype=bool)
        self._obstacle_sources = None
        self._target_track = TargetTrack(b_size, self.params.intercept_window)
        self._plan_goal = np.full((b_size, n, 2), np.nan)
        self._goal_now = np.full((b_size, n, 2), np.nan)
        self._offset = np.full((b_size, n, 2), np.nan)
        self._has_lead_in = np.zeros((b_size, n), bool)
        self._waited = np.zeros((b_size, n), dtype=np.int64)
        self._target_v = np.zeros((b_size, 2))
        self._moving_aim: bool = False

    def _aim(self, view: TeamView, active: np.ndarray) -> TeamView:
        """Where to plan to and where to land, for a moving target (``intercept``, ``encircle``).

        Sets :attr:`_plan_goal` ``(B, N, 2)``, the goal the chains go to (the
        capture point, or its prediction at the intercept time, or with
        ``encircle`` the ring around that), and returns the view whose capture
        points are where they will be after this step (the landing aim). With
        a static target (and no ``encircle``) both are the capture point and
        the view is returned as it is.
        """
        cfg = view.config
        goal_x, goal_y = view.point_x, view.point_y
        lead_x, lead_y = view.point_x, view.point_y
        self._moving_aim = False
        if self.params.intercept or self.params.encircle:
            self._target_track.update(view.t.astype(float), view.target_x, view.target_y)
            vx, vy, _ = self._target_track.velocity()
            self._target_v = np.stack([vx, vy], axis=-1)
            if self.params.intercept and (np.any(vx != 0.0) or np.any(vy != 0.0)):
                ws, tr, pr = cfg.workspace, cfg.target.radius, cfg.auv.body_radius + 0.5 * cfg.auv.turn_radius
                t_box = (tr, tr, ws.width - tr, ws.height - tr)
                p_box = (pr, pr, ws.width - pr, ws.height - pr)
                speed = self.params.intercept_speed * cfg.auv.max_speed
                tau = intercept_time(
                    view.point_x - view.x,
                    view.point_y - view.y,
                    vx[:, None],
                    vy[:, None],
                    speed,
                    self.params.intercept_horizon,
                )
                args = (view.point_x, view.point_y, view.target_x, view.target_y, vx, vy)
                goal_x, goal_y = predict_points(*args, tau, t_box, p_box)
                # Close in, pure pursuit: the AUV comes in from behind, heading the way its point moves.
                near = np.hypot(view.point_x - view.x, view.point_y - view.y) < self.params.intercept_near
                goal_x = np.where(near, view.point_x, goal_x)
                goal_y = np.where(near, view.point_y, goal_y)
                if self.params.land_ahead:
                    lead_x, lead_y = predict_points(*args, np.full(tau.shape, cfg.dt), t_box, p_box)
                self._moving_aim = True
            if self.params.encircle:
                # The target's predicted position for each AUV: its predicted point less the point's offset.
                cx = goal_x - (view.point_x - view.target_x[:, None])
                cy = goal_y - (view.point_y - view.target_y[:, None])
                m, ws = self.subtargets.wall_margin, cfg.workspace
                goal_x, goal_y = encircle_points(
                    goal_x, goal_y, cx, cy, view.x, view.y, active, cfg.capture.radius, self.params.encircle_tighten,
                    max_radius=self.params.encircle_radius, box=(m, m, ws.width - m, ws.height - m),
                )  # fmt: skip
        self._plan_goal = np.stack([goal_x, goal_y], axis=-1)
        if lead_x is view.point_x:
            return view
        return dataclasses.replace(view, point_x=lead_x, point_y=lead_y)

    def _stop_waiting(
        self,
        active: np.ndarray,
        landing: np.ndarray,
        hold: np.ndarray,
        x_val: np.ndarray,
        valid: np.ndarray,
        chosen: np.ndarray,
    ) -> np.ndarray:
        """Chasing a moving point, an AUV that has waited ``max_wait`` steps takes the best other valid neuron.

        Teammates keeping pace with a moving point are moving sources, so the
        centre neuron (waiting) stays on offer near them; a turn-limited AUV
        that stops cannot turn, and one whose point has moved off beside or
        behind it would wait for ever. Waiting for an obstacle DJ flags, and
        landing, are left alone.
        """
        hold = np.broadcast_to(hold, valid.shape)
        waits = np.take_along_axis(hold, chosen[..., None], axis=-1)[..., 0] & active & ~landing
        self._waited = np.where(waits, self._waited + 1, 0)
        others = valid & ~hold
        swap = (self._waited > self.params.max_wait) & ~self._dangerous.any(axis=-1) & others.any(axis=-1)
        best = np.argmax(np.where(others, x_val, -np.inf), axis=-1)
        self._waited = np.where(swap, 0, self._waited)
        return np.where(swap, best, chosen)

    # ------------------------------------------------------------------ outputs
    def planned_paths(self) -> list[list[np.ndarray | None]]:
        """Every AUV's current chain ``[world][auv]`` as a polyline from where it was planned."""
        return [[None if c is None else c.polyline for c in row] for row in self.chains]

    def overlays(self) -> list[dict[str, Any]]:
        """World 0's chains, ellipses, candidate neurons and chosen waypoints (renderer overlays)."""
        if not self.chains:
            return []
        return step_overlays(self.chains[0], self.last)

    def figure_overlays(self, every: int = 6) -> list[dict[str, Any]]:
        """Overlays for a whole-episode figure like the paper's Fig. 12 (see :func:`episode_overlays`)."""
        if not self.chains:
            return []
        return episode_overlays(self.chains[0], self.last, self.history, self.grid.beta, self.params.d_min, every)

    def grid_series(self) -> dict[str, np.ndarray]:
        """World 0's grid quantities over the episode, each ``(T, N)`` (NaN where inactive): Fig. 13's data."""
        return grid_series(self.history, self.grid.beta)


register_policy(
    "bnwn", BNWNPolicy, "the paper's method: BNWN red-node chains + dynamic grid + DJ + VVS current compensation"
)


def _bnwn_without_vvs(**kwargs: Any) -> BNWNPolicy:
    policy = BNWNPolicy(use_vvs=False, **kwargs)
    policy.name = "bnwn-novvs"
    return policy


register_policy(
    "bnwn-novvs", _bnwn_without_vvs, "BNWN without VVS: the current is not compensated (Fig. 14's comparison)"
)


def _bnwn_paper_avoidance(**kwargs: Any) -> BNWNPolicy:
    policy = BNWNPolicy(**{**PAPER_AVOIDANCE, **kwargs})
    policy.name = "bnwn-paper"
    return policy


register_policy(
    "bnwn-paper",
    _bnwn_paper_avoidance,
    "BNWN avoiding moving obstacles by the paper's mechanism alone (DJ-flagged sources as sighted; our extras off)",
)


def _bnwn_intercept(**kwargs: Any) -> BNWNPolicy:
    policy = BNWNPolicy(intercept=True, **kwargs)
    policy.name = "bnwn-intercept"
    return policy


register_policy(
    "bnwn-intercept",
    _bnwn_intercept,
    "BNWN with interception: plans to where the capture point will be (constant-velocity target prediction)",
)


def _bnwn_encircle(**kwargs: Any) -> BNWNPolicy:
    policy = BNWNPolicy(intercept=True, encircle=True, **kwargs)
    policy.name = "bnwn-encircle"
    return policy


register_policy(
    "bnwn-encircle",
    _bnwn_encircle,
    "BNWN with interception and encirclement: the team closes a ring around the predicted target together",
)
