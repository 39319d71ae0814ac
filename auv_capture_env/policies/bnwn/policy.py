"""The paper's method as a policy: BNWN path planning, DJ, dynamic grid and VVS.

Per AUV and step (everything from what that AUV may know, a
:class:`~auv_capture_env.core.views.TeamView`):

1. **Plan** (at the first step, when the capture point changes, after VVS
   reports an infeasible current, when the AUV is pushed more than
   ``replan_distance`` off its leg, or when it stalls): the red-node chain
   from the AUV to its capture point around the static map, the wrecks and
   the teammates already holding their points
   (:mod:`~auv_capture_env.policies.bnwn.subtargets`).
2. **Advance** to the next red node once within ``d_min`` of the current
   one, or once past it along the leg.
3. **DJ**: tracks of the moving obstacles the sonar saw; the fastest
   dangerous one sets ``v_b`` (:mod:`~auv_capture_env.policies.bnwn.dj`).
4. **Dynamic grid**: steps ``tau, kappa``, the ellipse toward the red node,
   the candidate neurons (:mod:`~auv_capture_env.policies.bnwn.dynamic_grid`).
5. **Pheromone and waypoint**: eq. 7 over the static obstacles, the moving
   obstacles and the teammates; ``Z_n`` by eq. 15; the step
   ``y (Z_n - R_o)`` of eq. 11-12.
6. **VVS** (:mod:`~auv_capture_env.policies.vvs`): the water-relative
   velocity whose sum with the measured current follows the step; the
   turn-limited controller turns it into the env's action.

Choices where the paper is silent (all arguments):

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
from dataclasses import dataclass
from typing import Any

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.base import register_policy
from auv_capture_env.policies.bnwn.decision import Decision, episode_overlays, grid_series, step_overlays
from auv_capture_env.policies.bnwn.dj import TrackBuffer, danger_closest_approach, danger_judgment
from auv_capture_env.policies.bnwn.domains import divide_obstacles
from auv_capture_env.policies.bnwn.dynamic_grid import (
    ellipse,
    neighbourhood_gain,
    neuron_lattice,
    pheromone_from_gaps,
    select_neuron,
)
from auv_capture_env.policies.bnwn.intercept import (
    TargetTrack,
    encircle_points,
    intercept_time,
    predict_points,
    segment_clear,
)
from auv_capture_env.policies.bnwn.motion import reflect_at_walls, swept_distances, turn_circle_fits
from auv_capture_env.policies.bnwn.params import BNWNParams
from auv_capture_env.policies.bnwn.subtargets import RedNodeChain, SubtargetParams, plan_red_nodes
from auv_capture_env.policies.controller import velocity_to_action
from auv_capture_env.policies.vvs import VVSResult, exact_velocity, synthesize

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


@dataclass(frozen=True)
class _Candidates:
    """Per-step facts about every candidate neuron that both scoring passes share (``(B, N, K, ...)``)."""

    reach_x: np.ndarray  # (B, N, K) where the AUV gets to by heading for the neuron
    reach_y: np.ndarray  # (B, N, K)
    inside: np.ndarray  # (B, N, K) inside the zoomed ellipse
    in_ws: np.ndarray  # (B, N, K) reach inside the workspace
    chi: np.ndarray  # (B, N, K) angle off the grid's axis
    d_ij: np.ndarray  # (B, N, K) distance to the red node (turn-limited on the final approach)
    turn: np.ndarray  # (B, N, K) heading change asked for
    gap_static: np.ndarray  # (B, N, K, M) to the static influence boundaries
    phys_static: np.ndarray  # (B, N, K, M) to the static surfaces


class BNWNPolicy:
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
        self._subtarget_kwargs = self.params.subtarget_kwargs()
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
            **self._subtarget_kwargs,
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
    def _candidates(
        self,
        view: TeamView,
        reach_x: np.ndarray,
        reach_y: np.ndarray,
        reach_heading: np.ndarray,
        red_x: np.ndarray,
        red_y: np.ndarray,
        inside: np.ndarray,
        chi: np.ndarray,
        last_leg: np.ndarray,
    ) -> _Candidates:
        """What does not depend on the teammates' announced steps, computed once per step for both passes."""
        cfg = view.config
        ws = cfg.workspace
        wall = cfg.auv.body_radius + 0.5
        in_ws = (reach_x >= wall) & (reach_x <= ws.width - wall) & (reach_y >= wall) & (reach_y <= ws.height - wall)
        if self.params.wall_guard:
            # Ours: a turn-limited AUV that faces a wall too closely can neither stop turning nor
            # turn away, and waits there for ever. Keep it where one of its two turning circles
            # still fits inside the walls, once it has got there (the starts near the corners
            # need not be such poses).
            big_r = cfg.auv.turn_radius
            safe_now = turn_circle_fits(view.x, view.y, view.heading, big_r, wall, ws.width, ws.height)
            safe_next = turn_circle_fits(reach_x, reach_y, reach_heading, big_r, wall, ws.width, ws.height)
            in_ws &= safe_next | ~safe_now[..., None]
        gap_static, phys_static = self._static_gaps(view, reach_x, reach_y)
        d_ij = np.hypot(reach_x - red_x[..., None], reach_y - red_y[..., None])
        if self.params.kinematic_approach:
            d_ij = self._approach_distance(view, reach_x, reach_y, reach_heading, red_x, red_y, d_ij, last_leg)
        turn = np.abs(np.angle(np.exp(1j * (reach_heading - view.heading[..., None]))))
        return _Candidates(reach_x, reach_y, inside, in_ws, chi, d_ij, turn, gap_static, phys_static)

    def _score(
        self, view: TeamView, cand: _Candidates, hold: np.ndarray, intent: tuple[np.ndarray, np.ndarray] | None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Eq. 7 and eq. 15 over the candidates: ``(X, valid, chosen, any_valid)``.

        ``hold`` marks the centre neuron; ``intent`` the announced next
        positions of the teammates (``None`` in the first pass).
        """
        gap_moving, phys_moving, mobile = self._moving_gaps(view, cand.reach_x, cand.reach_y, intent)
        gap = np.concatenate([cand.gap_static, gap_moving], axis=-1)
        phys_gap = np.concatenate([cand.phys_static, phys_moving], axis=-1)
        x_val, pruned = pheromone_from_gaps(cand.d_ij, gap, self.grid)
        if self.params.turn_weight > 0:
            # Eq. 15 combines "min D_ij" with "min chi" (the neuron's angle off the grid's axis); we
            # weigh in the heading change the neuron asks for, so that near-ties do not make the AUV
            # weave step after step (which also sweeps its sonar cone off what it was tracking).
            x_val = x_val - self.params.turn_weight * cand.turn
        blocked = (np.where(np.isfinite(phys_gap), phys_gap, np.inf) <= 0.0).any(axis=-1)
        # The centre neuron (stay put) is for waiting out a moving obstacle or a moving teammate
        # only: with static obstacles (or teammates holding their points) alone, eq. 9's flat
        # repulsion band would otherwise make it a trap.
        mobile_gap = np.where(np.isfinite(gap_moving) & mobile, gap_moving, np.inf)
        moving_gap = mobile_gap.min(axis=-1, initial=np.inf)
        threatened = (np.where(hold, np.inf, moving_gap) < self.grid.d_max).any(axis=-1, keepdims=True)
        if not self.params.hold_on_threat:
            threatened = np.zeros_like(threatened)
        # DJ's danger offers the centre neuron (waiting) too: the paper's mechanism.
        threatened = threatened | np.asarray(self._dangerous.any(axis=-1))[..., None]
        valid = cand.inside & cand.in_ws & ~pruned & (~hold | threatened)
        # Escape (ours): when every neuron is inside some influence disk, eq. 7 cannot rank them
        # (all carry the same capped repulsion), and when a moving obstacle or teammate is about
        # to reach every allowed neuron, waiting or pressing on is worse than getting away; in
        # both cases take the neuron with the most clearance instead.
        best_moving = np.where(valid, moving_gap, -np.inf).max(axis=-1, keepdims=True)
        fallback = ~valid.any(axis=-1, keepdims=True) | (best_moving < 0.5 * self.grid.d_max)
        clearance = np.where(np.isfinite(gap), gap, np.inf).min(axis=-1, initial=np.inf)
        # Waiting stays reserved for moving threats here too: in a pocket of static influence
        # disks the centre often has the most clearance, and holding there would never end.
        escape_ok = cand.inside & cand.in_ws & ~blocked & (~hold | threatened)
        x_val = np.where(fallback, np.where(escape_ok, np.minimum(clearance, 1e6), -np.inf), x_val)
        valid = np.where(fallback, escape_ok, valid)
        chosen, any_valid = select_neuron(x_val, valid, cand.chi, cand.d_ij)
        return x_val, valid, chosen, any_valid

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

    def _obstacles(self, view: TeamView, b: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The static map of world ``b``, then the wrecks, then the teammates holding their points.

        A teammate that occupies its capture point stays there, so a chain
        planned while it does goes around it (radius ``teammate_radius``).
        """
        cfg = view.config
        dead = ~view.alive[b]
        holding = view.alive[b] & view.has_point[b]
        holding &= np.hypot(view.x[b] - view.point_x[b], view.y[b] - view.point_y[b]) <= cfg.capture.occupy_distance
        return (
            np.concatenate([view.static_x[b], view.x[b, dead], view.x[b, holding]]),
            np.concatenate([view.static_y[b], view.y[b, dead], view.y[b, holding]]),
            np.concatenate(
                [
                    view.static_r[b],
                    np.full(int(dead.sum()), cfg.auv.body_radius),
                    np.full(int(holding.sum()), self.params.teammate_radius),
                ]
            ),
        )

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

    def _landing_threatened(self, view: TeamView) -> np.ndarray:
        """``(B, N)``: a moving obstacle is predicted within ``landing_clearance`` of the capture point."""
        _, phys, _ = self._moving_gaps(view, view.point_x[..., None], view.point_y[..., None])
        assert self._obstacle_sources is not None
        m = self._obstacle_sources[1][0].shape[-1]  # the moving obstacles come first among the sources
        gap = np.where(np.isfinite(phys[..., 0, :m]), phys[..., 0, :m], np.inf)
        return gap.min(axis=-1, initial=np.inf) < self.params.landing_clearance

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

    def _lead_in_node(self, view: TeamView, b: int, goal: np.ndarray) -> np.ndarray:
        """The point ``lead_in`` behind ``goal`` along world ``b``'s target velocity, inside the walls."""
        v = self._target_v[b]
        u = v / max(float(np.hypot(*v)), 1e-12)
        ws, m = view.config.workspace, self.subtargets.wall_margin
        return np.clip(goal - self.params.lead_in * u, [m, m], [ws.width - m, ws.height - m])

    def _add_lead_in(
        self, view: TeamView, b: int, i: int, chain: RedNodeChain, ox: np.ndarray, oy: np.ndarray, orad: np.ndarray
    ) -> None:
        """Insert the lead-in node before the goal of a fresh chain where both legs it makes miss the obstacles."""
        if not np.hypot(*self._target_v[b]) > 0:
            return
        goal = chain.nodes[-1]
        before = chain.polyline[-2]
        leg = goal - before
        length = float(np.hypot(*leg))
        v = self._target_v[b]
        if length <= 1e-9 or float(leg @ v) >= 0.8 * length * float(np.hypot(*v)):
            return  # already coming in from behind the point, along its motion
        node = self._lead_in_node(view, b, goal)
        pts = np.stack([before, node])
        ends = np.stack([node, goal])
        clear = segment_clear(
            pts[None, :, 0], pts[None, :, 1], ends[None, :, 0], ends[None, :, 1],
            ox[None], oy[None], orad[None] + self.subtargets.margin,
        )  # fmt: skip
        if clear.all():
            chain.nodes = np.vstack([chain.nodes[:-1], node[None], goal[None]])
            self._has_lead_in[b, i] = True

    def _plan(self, view: TeamView, active: np.ndarray) -> np.ndarray:
        """(Re)plan the chains that need it; returns the ``(B, N)`` mask of AUVs re-planned.

        With ``intercept``, a goal that moved (the target did) but stays within
        ``repair_distance`` of the goal its chain was planned to is repaired
        instead: the chain's last node follows it, the rest of the chain and
        the stall watch stay.
        """
        goal = self._plan_goal
        moved_goal = ~np.all(np.isclose(goal, self._goal_now, atol=1e-6), axis=-1)
        repair = np.zeros_like(moved_goal)
        if self.params.intercept or self.params.encircle:
            offset = np.stack([view.point_x - view.target_x[:, None], view.point_y - view.target_y[:, None]], axis=-1)
            reassigned = ~np.all(np.isclose(offset, self._offset, atol=1e-6), axis=-1)
            drift = np.hypot(*np.moveaxis(goal - self._goal, -1, 0))
            repair = moved_goal & ~reassigned & (drift <= self.params.repair_distance)
            moved_goal &= ~repair
            self._offset = np.where(active[..., None], offset, self._offset)
        off_leg = self._off_leg(view) > self.params.replan_distance
        t = view.t[:, None].astype(np.int64)
        may_retry = t - self._last_replan >= self.params.replan_interval
        stalled = self._stall >= self.params.stall_steps
        need = active & (moved_goal | ((self._infeasible | off_leg | stalled) & may_retry))
        for b, i in zip(*np.nonzero(active & repair & ~need), strict=True):
            chain = self.chains[b][i]
            if chain is not None:
                chain.nodes[-1] = goal[b, i]
                if self._has_lead_in[b, i]:
                    chain.nodes[-2] = self._lead_in_node(view, b, goal[b, i])
                self._goal_now[b, i] = goal[b, i]
        self._stall[need] = 0
        for b, i in zip(*np.nonzero(need), strict=True):
            ox, oy, orad = self._obstacles(view, b)
            start = np.array([view.x[b, i], view.y[b, i]])
            chain = plan_red_nodes(start, goal[b, i], ox, oy, orad, self.subtargets)
            self._has_lead_in[b, i] = False
            if self._moving_aim and self.params.lead_in > 0:
                self._add_lead_in(view, b, i, chain, ox, oy, orad)
            self.chains[b][i] = chain
            self._red_index[b, i] = 0
            self._best_dist[b, i] = np.inf
            self._goal[b, i] = goal[b, i]
            self._goal_now[b, i] = goal[b, i]
            self._last_replan[b, i] = t[b, 0]
            m = view.static_x.shape[1]
            div = divide_obstacles(
                ox[:m],
                oy[:m],
                orad[:m],
                start,
                goal[b, i],
                self.subtargets.turn_radius,
                zeta_high=self.subtargets.zeta_high,
                zeta_mid=self.subtargets.zeta_mid,
                zeta_low=self.subtargets.zeta_low,
                margin=self.subtargets.margin,
            )
            keep_goal_out = 0.9 * np.hypot(ox[:m] - goal[b, i, 0], oy[:m] - goal[b, i, 1])
            self._static_rho[b, i] = np.maximum(
                np.minimum(div.influence_radius, keep_goal_out), orad[:m] + self.subtargets.margin
            )
        self._infeasible &= ~need
        return need

    def _off_leg(self, view: TeamView) -> np.ndarray:
        """Distance of every AUV from its current leg (0 without a chain)."""
        out = np.zeros(view.x.shape)
        for b, row in enumerate(self.chains):
            for i, chain in enumerate(row):
                if chain is None or self._red_index[b, i] < 0:
                    continue
                w = self._red_index[b, i]
                poly = chain.polyline
                p, q = poly[w], poly[w + 1]
                d = q - p
                L2 = float(d @ d)
                r = np.array([view.x[b, i], view.y[b, i]]) - p
                s = 0.0 if L2 <= 1e-12 else float(np.clip((r @ d) / L2, 0.0, 1.0))
                out[b, i] = float(np.hypot(*(r - s * d)))
        return out

    def _advance(self, view: TeamView, active: np.ndarray) -> tuple[np.ndarray, ...]:
        """Current red node of every AUV, moving on past the nodes already reached."""
        b_size, n = view.x.shape
        red = np.stack([view.x, view.y], axis=-1).astype(float)
        last_leg = np.zeros((b_size, n), bool)
        for b, i in zip(*np.nonzero(active), strict=True):
            chain = self.chains[b][i]
            if chain is None:
                continue
            nodes = chain.nodes
            w = int(self._red_index[b, i])
            pos = np.array([view.x[b, i], view.y[b, i]])
            poly = chain.polyline
            while w < len(nodes) - 1:
                reached = np.hypot(*(nodes[w] - pos)) <= self.params.d_min
                # Pass-by rule (ours): a node the AUV has gone past along its leg counts as reached,
                # so that a vehicle with a turning radius never circles a node it missed by > D_min.
                leg = poly[w + 1] - poly[w]
                passed = float((pos - nodes[w]) @ leg) > 0.0
                if not (reached or passed):
                    break
                w += 1
            if w != self._red_index[b, i]:
                self._best_dist[b, i] = np.inf
            self._red_index[b, i] = w
            red[b, i] = nodes[w]
            last_leg[b, i] = w == len(nodes) - 1
            # Stall watch (ours): no progress of 0.5 toward the red node for stall_steps steps
            # (a local minimum of eq. 7, or teammates in the way) triggers a re-plan.
            dist = float(np.hypot(*(nodes[w] - pos)))
            if dist < self._best_dist[b, i] - 0.5:
                self._best_dist[b, i] = dist
                self._stall[b, i] = 0
            elif dist > self.params.d_min:
                self._stall[b, i] += 1
        return red[..., 0], red[..., 1], np.where(active, self._red_index, -1), last_leg

    def _reach(self, view: TeamView, nx: np.ndarray, ny: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ground position after one step toward each candidate, and the heading there (``(B, N, K)`` each).

        Our addition: the paper's lattice assumes the AUV can move to any
        neighbour; a vehicle with a turning radius in a current cannot, so
        every candidate is scored where the AUV would actually get to: the
        water velocity it would command for that candidate (VVS or not, as
        configured), its heading turned at most ``speed dt / R``, plus the
        measured current.
        """
        cfg = view.config
        dx, dy = nx - view.x[..., None], ny - view.y[..., None]
        cu, cv = view.current_u[..., None], view.current_v[..., None]
        vx, vy, _ = self._velocity_for(cfg, dx, dy, cu, cv)
        speed = np.minimum(np.hypot(vx, vy), cfg.auv.max_speed)
        max_turn = speed * cfg.dt / cfg.auv.turn_radius
        error = np.angle(np.exp(1j * (np.arctan2(vy, vx) - view.heading[..., None])))
        heading = view.heading[..., None] + np.clip(error, -max_turn, max_turn)
        return (
            view.x[..., None] + (speed * np.cos(heading) + cu) * cfg.dt,
            view.y[..., None] + (speed * np.sin(heading) + cv) * cfg.dt,
            heading,
        )

    def _approach_distance(
        self,
        view: TeamView,
        reach_x: np.ndarray,
        reach_y: np.ndarray,
        heading: np.ndarray,
        red_x: np.ndarray,
        red_y: np.ndarray,
        d_ij: np.ndarray,
        last_leg: np.ndarray,
    ) -> np.ndarray:
        """``D_ij`` on the final approach, counted along the path a turn-limited AUV must fly.

        Our addition. Near its capture point (within ``4 R`` on the last leg)
        an AUV pointing the wrong way cannot reach it by turning on the spot:
        the straight-line distance of eq. 7 then ranks best the neurons that
        circle the point forever. Here a neuron's distance is the straight
        distance plus the arc ``R |bearing error|`` needed to face the point
        from the pose the AUV would have there, plus a full loop ``2 pi R``
        when the point lies inside that pose's turning circle.
        """
        big_r = view.config.auv.turn_radius
        gx, gy = red_x[..., None] - reach_x, red_y[..., None] - reach_y
        bearing = np.angle(np.exp(1j * (np.arctan2(gy, gx) - heading)))
        side = np.where(bearing >= 0, 1.0, -1.0)
        cx = reach_x - side * big_r * np.sin(heading)
        cy = reach_y + side * big_r * np.cos(heading)
        inside = np.hypot(red_x[..., None] - cx, red_y[..., None] - cy) < big_r
        cost = d_ij + big_r * np.abs(bearing) + np.where(inside, 2.0 * np.pi * big_r, 0.0)
        near = last_leg[..., None] & (np.hypot(red_x - view.x, red_y - view.y)[..., None] < 4.0 * big_r)
        return np.where(near, cost, d_ij)

    def _static_gaps(self, view: TeamView, reach_x: np.ndarray, reach_y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Candidate-to-static-obstacle distances: to the influence boundary (``D_bj``) and to the surface.

        Both ``(B, N, K, M)``; the influence radius comes from the
        planning-time division. The AUV is carried on along its step for
        ``static_lookahead`` steps and the smallest distance counts.
        """
        cfg = view.config
        b_size, n = view.x.shape
        body = cfg.auv.body_radius
        m = view.static_x.shape[1]
        rho_static = (
            self._static_rho if self.params.repel_green else np.where(self._static_rho > 0, self._static_rho, np.nan)
        )
        sx = np.broadcast_to(view.static_x[:, None, :], (b_size, n, m))
        sy = np.broadcast_to(view.static_y[:, None, :], (b_size, n, m))
        centre = np.hypot(reach_x[..., None] - sx[..., None, :], reach_y[..., None] - sy[..., None, :])
        phys_static = centre - (view.static_r[:, None, None, :] + body)
        # The AUV carried on along the step for static_lookahead steps (a hold the turn limit
        # cannot keep drifts with the current; a step toward an obstacle keeps closing on it).
        for h in range(2, self.params.static_lookahead + 1):
            fx = view.x[..., None] + h * (reach_x - view.x[..., None])
            fy = view.y[..., None] + h * (reach_y - view.y[..., None])
            centre = np.fmin(centre, np.hypot(fx[..., None] - sx[..., None, :], fy[..., None] - sy[..., None, :]))
        return centre - rho_static[..., None, :], phys_static

    def _moving_obstacle_sources(self, view: TeamView) -> tuple[np.ndarray, ...]:
        """The moving obstacles as eq. 7 sources: ``(x, y, radius + body, vx, vy, turn rate)``, each ``(B, N, O)``.

        Positions as sighted (or dead-reckoned from the track when just out of
        view), velocities and turn rates from the track with ``predict_moving``;
        with ``repel_moving="dangerous"`` only the obstacles DJ flagged.
        """
        body = view.config.auv.body_radius
        mx, my, mr = view.moving_x, view.moving_y, view.moving_r + body
        mvx = np.zeros_like(mx)
        mvy = np.zeros_like(my)
        m_turn = np.zeros_like(mx)
        if self.params.predict_moving and self._tracks is not None:
            # Constant speed and turn rate from the last three sightings (a circling obstacle is
            # predicted on its circle, a straight one on its line).
            tr = self._tracks
            mvx, mvy, dt1, known1 = tr.velocity()
            v0x, v0y, _, known0 = tr.velocity(lag=1)
            turn = np.angle(np.exp(1j * (np.arctan2(mvy, mvx) - np.arctan2(v0y, v0x)))) / dt1
            m_turn = np.where(known1 & known0 & (np.hypot(v0x, v0y) > 1e-6), turn, 0.0)
            # An obstacle that slipped out of the cone a step or two ago is still there: dead-reckon
            # it from its track (kept for tracks.max_gap steps).
            age = view.t[:, None, None] - tr.t[..., -1]
            lost = ~np.isfinite(mx) & np.isfinite(tr.x[..., -1]) & (age >= 1)
            if lost.any():
                ex, ey, evx, evy = tr.x[..., -1].copy(), tr.y[..., -1].copy(), mvx.copy(), mvy.copy()
                cw, sw = np.cos(m_turn), np.sin(m_turn)
                ws = view.config.workspace
                r = np.where(np.isfinite(self._seen_radius), self._seen_radius, 0.0)
                for k in range(1, tr.max_gap + 1):
                    step_k = lost & (age >= k)
                    ex = np.where(step_k, ex + evx, ex)
                    ey = np.where(step_k, ey + evy, ey)
                    if self.params.reflect_walls:
                        ex, evx = reflect_at_walls(ex, evx, r, ws.width - r, step_k)
                        ey, evy = reflect_at_walls(ey, evy, r, ws.height - r, step_k)
                    evx, evy = (
                        np.where(step_k, evx * cw - evy * sw, evx),
                        np.where(step_k, evx * sw + evy * cw, evy),
                    )
                mx = np.where(lost, ex, mx)
                my = np.where(lost, ey, my)
                mvx = np.where(lost, evx, mvx)
                mvy = np.where(lost, evy, mvy)
                mr = np.where(lost, self._seen_radius + body, mr)
        if self.params.repel_moving == "dangerous":
            # The paper's sources: only the moving obstacles DJ judged dangerous.
            mx = np.where(self._dangerous, mx, np.nan)
            my = np.where(self._dangerous, my, np.nan)
        return mx, my, mr, mvx, mvy, m_turn

    def _moving_gaps(
        self,
        view: TeamView,
        reach_x: np.ndarray,
        reach_y: np.ndarray,
        intent: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Candidate-to-moving-source distances: ``(D_bj, to the surface, mobile)``, ``(B, N, K, O + N)``.

        Sources: the moving obstacles in view (or dead-reckoned), the live
        teammates and the wrecks. Moving sources are extrapolated at their
        velocity (a moving obstacle's from its track, a teammate's from its
        heading, speed and the current it measures, or its announced step
        with ``intent``), and so is the AUV along its step, over
        ``lookahead`` steps; the smallest gap counts. ``mobile`` marks the
        sources that move over ground (only these make waiting worthwhile).
        """
        cfg = view.config
        b_size, n = view.x.shape
        body = cfg.auv.body_radius
        # Moving sources: obstacles in view (their part is the same in both scoring passes of a
        # step, so it is computed once), live teammates and wrecks.
        key = (id(view), int(view.t[0]))
        cached = self._obstacle_sources
        if cached is None or cached[0] != key:
            cached = self._obstacle_sources = (key, self._moving_obstacle_sources(view))
        mx, my, mr, mvx, mvy, m_turn = cached[1]
        tx = np.broadcast_to(view.x[:, None, :], (b_size, n, n)).copy()
        ty = np.broadcast_to(view.y[:, None, :], (b_size, n, n)).copy()
        eye = np.broadcast_to(np.eye(n, dtype=bool)[None], tx.shape)
        tx[eye] = np.nan
        ty[eye] = np.nan
        alive = view.alive[:, None, :]
        tvx = np.broadcast_to(
            np.where(view.alive, view.speed * np.cos(view.heading) + view.current_u, 0.0)[:, None, :], tx.shape
        )
        tvy = np.broadcast_to(
            np.where(view.alive, view.speed * np.sin(view.heading) + view.current_v, 0.0)[:, None, :], tx.shape
        )
        if intent is not None:
            # Teammates earlier in agent order move to where they said they would.
            before = np.broadcast_to(np.tril(np.ones((n, n), dtype=bool), k=-1)[None], tx.shape)
            ivx = np.broadcast_to(((intent[0] - view.x) / view.config.dt)[:, None, :], tx.shape)
            ivy = np.broadcast_to(((intent[1] - view.y) / view.config.dt)[:, None, :], tx.shape)
            tvx = np.where(before, ivx, tvx)
            tvy = np.where(before, ivy, tvy)
        qx = np.concatenate([mx, tx], axis=-1)
        qy = np.concatenate([my, ty], axis=-1)
        qvx = np.concatenate([mvx, tvx], axis=-1)
        qvy = np.concatenate([mvy, tvy], axis=-1)
        q_turn = np.concatenate([m_turn, np.zeros(tx.shape)], axis=-1)
        # Teammates steer themselves too: extrapolated over teammate_lookahead steps only.
        q_horizon = np.concatenate(
            [np.full(mx.shape, self.params.lookahead), np.full(tx.shape, self.params.teammate_lookahead)], axis=-1
        )
        q_rho = np.concatenate(
            [
                mr + self.params.moving_margin,
                np.broadcast_to(np.where(alive, self.params.teammate_radius, 2 * body + 1.0), tx.shape),
            ],
            axis=-1,
        )
        q_phys = np.concatenate([mr, np.full(tx.shape, 2 * body)], axis=-1)
        step_x = reach_x - view.x[..., None]
        step_y = reach_y - view.y[..., None]
        dt = cfg.dt
        horizon = self.params.lookahead if self.params.predict_moving else 1
        if self.params.swept_moving:
            walls = None
            if self.params.reflect_walls:
                ws = cfg.workspace
                q_r = q_phys - body  # the obstacles' radii (teammates are not reflected)
                is_obstacle = np.concatenate([np.ones(mx.shape, bool), np.zeros(tx.shape, bool)], axis=-1)
                walls = (q_r, ws.width - q_r, q_r, ws.height - q_r, is_obstacle)
            dist, phys_moving = swept_distances(
                view.x, view.y, dt, step_x, step_y, qx, qy, qvx, qvy, q_turn, q_horizon, horizon, walls
            )
            phys_moving = phys_moving - q_phys[..., None, :]
        else:
            # Sampled at the step ends, plus half a step in first: two paths that cross mid-step
            # meet there, not at the step's end.
            half = np.hypot(
                view.x[..., None, None] + 0.5 * step_x[..., None] - (qx + 0.5 * dt * qvx)[..., None, :],
                view.y[..., None, None] + 0.5 * step_y[..., None] - (qy + 0.5 * dt * qvy)[..., None, :],
            )
            dist = half
            ox, oy = qx, qy
            cos_w, sin_w = np.cos(q_turn * dt), np.sin(q_turn * dt)
            vx, vy = qvx, qvy
            for h in range(1, horizon + 1):
                px = view.x[..., None, None] + h * step_x[..., None]
                py = view.y[..., None, None] + h * step_y[..., None]
                if h > 1:
                    vx, vy = vx * cos_w - vy * sin_w, vx * sin_w + vy * cos_w
                ox, oy = ox + dt * vx, oy + dt * vy
                d = np.hypot(px - ox[..., None, :], py - oy[..., None, :])
                d = np.where(h <= q_horizon[..., None, :], d, np.nan)
                dist = np.fmin(dist, d)
                if h == 1:
                    phys_moving = np.fmin(d, half) - q_phys[..., None, :]
        # A teammate holding its point does not move over ground.
        mobile = np.concatenate([np.ones(mx.shape, bool), np.hypot(tvx, tvy) > 0.5 * cfg.dt], axis=-1)[..., None, :]
        return dist - q_rho[..., None, :], phys_moving, mobile

    def _velocity_for(
        self, cfg: EnvConfig, disp_x: np.ndarray, disp_y: np.ndarray, cu: np.ndarray, cv: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Water-relative velocity that carries out the planned displacement, and the VVS feasibility flags."""
        vmax = cfg.auv.max_speed
        length = np.hypot(disp_x, disp_y)
        speed = np.minimum(length / cfg.dt, vmax)
        if not self.params.use_vvs:
            scale = np.where(length > 1e-12, speed / np.maximum(length, 1e-12), 0.0)
            return disp_x * scale, disp_y * scale, np.ones(np.shape(disp_x), bool)
        exact = exact_velocity(disp_x, disp_y, cu, cv, vmax, cfg.dt)
        if self.params.vvs_mode == "exact":
            return exact.vx, exact.vy, exact.feasible
        heading = synthesize(disp_x, disp_y, speed, cu, cv)
        # The exact form where the heading form cannot hold the line but the top speed can, and
        # for the centre neuron: waiting means holding station against the current, not drifting.
        rescue = ~heading.feasible & exact.feasible | (length <= 1e-12)
        vx = np.where(rescue, exact.vx, heading.vx)
        vy = np.where(rescue, exact.vy, heading.vy)
        return vx, vy, heading.feasible | rescue | (length <= 1e-12)

    def _velocity(
        self, view: TeamView, disp_x: np.ndarray, disp_y: np.ndarray, landing: np.ndarray, land: VVSResult
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Commands for the chosen displacement; landing AUVs use ``land``, the exact form (when VVS is on)."""
        vx, vy, feasible = self._velocity_for(view.config, disp_x, disp_y, view.current_u, view.current_v)
        if not self.params.use_vvs:
            return vx, vy, feasible
        return (
            np.where(landing, land.vx, vx),
            np.where(landing, land.vy, vy),
            np.where(landing, land.feasible, feasible),
        )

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
        return episode_overlays(self.chains[0], self.history, self.grid.beta, self.params.d_min, every)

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
