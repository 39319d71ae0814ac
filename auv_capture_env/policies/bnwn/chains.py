"""Following the red-node chains: when to (re)plan, which node is current, stall and off-leg watch.

:class:`ChainFollowing` is the part of :class:`~auv_capture_env.policies.bnwn.policy.BNWNPolicy`
that keeps each AUV's chain of red nodes
(:func:`~auv_capture_env.policies.bnwn.subtargets.plan_red_nodes`) and
its place on it; the policy's ``act`` calls :meth:`ChainFollowing._plan`
then :meth:`ChainFollowing._advance` every step. Its state is created by the
policy's ``_start`` at the first step of an episode.
"""

from __future__ import annotations

import numpy as np

from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.bnwn.domains import divide_obstacles
from auv_capture_env.policies.bnwn.intercept import segment_clear
from auv_capture_env.policies.bnwn.params import BNWNParams
from auv_capture_env.policies.bnwn.subtargets import RedNodeChain, SubtargetParams, plan_red_nodes

__all__ = ["ChainFollowing"]


class ChainFollowing:
    """Red-node chains per world and AUV, and the bookkeeping of following them (a mixin of the policy)."""

    params: BNWNParams
    subtargets: SubtargetParams
    chains: list[list[RedNodeChain | None]]
    _goal: np.ndarray  # (B, N, 2) the goal each chain was planned to
    _goal_now: np.ndarray  # (B, N, 2) the goal the chain's last node is at now
    _plan_goal: np.ndarray  # (B, N, 2) this step's goals (set by the policy's ``_aim``)
    _offset: np.ndarray  # (B, N, 2) goal minus predicted target (encircling)
    _red_index: np.ndarray  # (B, N) current node (-1: no chain)
    _static_rho: np.ndarray  # (B, N, M) influence radii of the static obstacles from the last plan
    _last_replan: np.ndarray  # (B, N) step of the last infeasibility re-plan
    _best_dist: np.ndarray  # (B, N) closest approach to the current node so far
    _stall: np.ndarray  # (B, N) steps without progress toward it
    _infeasible: np.ndarray  # (B, N) VVS reported the current infeasible last step
    _has_lead_in: np.ndarray  # (B, N) the chain carries a lead-in node before its goal
    _target_v: np.ndarray  # (B, 2) the target's estimated velocity
    _moving_aim: bool  # this step's goals move (a moving target)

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
