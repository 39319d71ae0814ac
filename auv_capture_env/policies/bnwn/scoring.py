"""Scoring the candidate neurons: where each would take the AUV, eq. 7 over every source, eq. 15, VVS.

:class:`NeuronScoring` is the part of :class:`~auv_capture_env.policies.bnwn.policy.BNWNPolicy`
that turns the dynamic grid's candidate neurons into one chosen neuron per
AUV and the water velocity that follows it: the turn-limited reach of each
candidate, its distances to the static obstacles, the moving obstacles
(tracked, predicted, swept) and the teammates, the pheromone with our
escape and waiting rules, and VVS.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.bnwn.dj import TrackBuffer
from auv_capture_env.policies.bnwn.dynamic_grid import GridParams, pheromone_from_gaps, select_neuron
from auv_capture_env.policies.bnwn.motion import reflect_at_walls, swept_distances, turn_circle_fits
from auv_capture_env.policies.bnwn.params import BNWNParams
from auv_capture_env.policies.vvs import VVSResult, exact_velocity, synthesize

__all__ = ["NeuronScoring"]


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


class NeuronScoring:
    """Candidate-neuron scoring and the velocity command (a mixin of the policy)."""

    params: BNWNParams
    grid: GridParams
    _static_rho: np.ndarray  # (B, N, M) influence radii of the static obstacles from the last plan
    _dangerous: np.ndarray  # (B, N, O) this step's DJ flags
    _tracks: TrackBuffer | None
    _seen_radius: np.ndarray  # (B, N, O) last seen radius of each moving obstacle
    _obstacle_sources: tuple[tuple[int, int], tuple[np.ndarray, ...]] | None  # this step's sources, cached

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

    def _landing_threatened(self, view: TeamView) -> np.ndarray:
        """``(B, N)``: a moving obstacle is predicted within ``landing_clearance`` of the capture point."""
        _, phys, _ = self._moving_gaps(view, view.point_x[..., None], view.point_y[..., None])
        assert self._obstacle_sources is not None
        m = self._obstacle_sources[1][0].shape[-1]  # the moving obstacles come first among the sources
        gap = np.where(np.isfinite(phys[..., 0, :m]), phys[..., 0, :m], np.inf)
        return gap.min(axis=-1, initial=np.inf) < self.params.landing_clearance
