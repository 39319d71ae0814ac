"""The plan stage: where to aim, when to (re)plan the red-node chains, which node is current.

Three functions of the planner's state
(:class:`~auv_capture_env.policies.bnwn.memory.PlannerMemory`), called in
this order by :meth:`~auv_capture_env.policies.bnwn.policy.BNWNPolicy.act`:

* :func:`aim`: the goal each chain goes to (the capture point, or where it
  will be with ``intercept`` / ``encircle``) and the landing aim;
* :func:`plan`: (re)plan the chains that need it
  (:func:`~auv_capture_env.policies.bnwn.subtargets.plan_red_nodes`), or
  repair those whose moving goal stayed close;
* :func:`advance`: move on past the red nodes reached, watch for stalls,
  and return this step's :class:`~auv_capture_env.policies.bnwn.memory.Route`.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.bnwn.domains import divide_obstacles
from auv_capture_env.policies.bnwn.intercept import encircle_points, intercept_time, predict_points, segment_clear
from auv_capture_env.policies.bnwn.memory import PlannerMemory, PlannerSetup, Route
from auv_capture_env.policies.bnwn.subtargets import RedNodeChain, plan_red_nodes

__all__ = ["advance", "aim", "plan"]


def aim(
    setup: PlannerSetup, memory: PlannerMemory, view: TeamView, active: np.ndarray
) -> tuple[PlannerMemory, TeamView]:
    """Where to plan to and where to land, for a moving target (``intercept``, ``encircle``).

    Sets the memory's ``plan_goal`` ``(B, N, 2)``, the goal the chains go to
    (the capture point, or its prediction at the intercept time, or with
    ``encircle`` the ring around that), and returns the view whose capture
    points are where they will be after this step (the landing aim). With
    a static target (and no ``encircle``) both are the capture point and
    the view is returned as it is.
    """
    params = setup.params
    cfg = view.config
    goal_x, goal_y = view.point_x, view.point_y
    lead_x, lead_y = view.point_x, view.point_y
    moving_aim = False
    target_track, target_v = memory.target_track, memory.target_v
    if params.intercept or params.encircle:
        target_track = target_track.copy()
        target_track.update(view.t.astype(float), view.target_x, view.target_y)
        vx, vy, _ = target_track.velocity()
        target_v = np.stack([vx, vy], axis=-1)
        if params.intercept and (np.any(vx != 0.0) or np.any(vy != 0.0)):
            ws, tr, pr = cfg.workspace, cfg.target.radius, cfg.auv.body_radius + 0.5 * cfg.auv.turn_radius
            t_box = (tr, tr, ws.width - tr, ws.height - tr)
            p_box = (pr, pr, ws.width - pr, ws.height - pr)
            speed = params.intercept_speed * cfg.auv.max_speed
            tau = intercept_time(
                view.point_x - view.x,
                view.point_y - view.y,
                vx[:, None],
                vy[:, None],
                speed,
                params.intercept_horizon,
            )
            args = (view.point_x, view.point_y, view.target_x, view.target_y, vx, vy)
            goal_x, goal_y = predict_points(*args, tau, t_box, p_box)
            # Close in, pure pursuit: the AUV comes in from behind, heading the way its point moves.
            near = np.hypot(view.point_x - view.x, view.point_y - view.y) < params.intercept_near
            goal_x = np.where(near, view.point_x, goal_x)
            goal_y = np.where(near, view.point_y, goal_y)
            if params.land_ahead:
                lead_x, lead_y = predict_points(*args, np.full(tau.shape, cfg.dt), t_box, p_box)
            moving_aim = True
        if params.encircle:
            # The target's predicted position for each AUV: its predicted point less the point's offset.
            cx = goal_x - (view.point_x - view.target_x[:, None])
            cy = goal_y - (view.point_y - view.target_y[:, None])
            m, ws = setup.subtargets.wall_margin, cfg.workspace
            goal_x, goal_y = encircle_points(
                goal_x, goal_y, cx, cy, view.x, view.y, active, cfg.capture.radius, params.encircle_tighten,
                max_radius=params.encircle_radius, box=(m, m, ws.width - m, ws.height - m),
            )  # fmt: skip
    memory = dataclasses.replace(
        memory,
        plan_goal=np.stack([goal_x, goal_y], axis=-1),
        target_track=target_track,
        target_v=target_v,
        moving_aim=moving_aim,
    )
    if lead_x is view.point_x:
        return memory, view
    return memory, dataclasses.replace(view, point_x=lead_x, point_y=lead_y)


def _obstacles(setup: PlannerSetup, view: TeamView, b: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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
                np.full(int(holding.sum()), setup.params.teammate_radius),
            ]
        ),
    )


def _lead_in_node(
    setup: PlannerSetup, view: TeamView, goal: np.ndarray, arrive: np.ndarray, distance: float
) -> np.ndarray:
    """The point ``distance`` behind ``goal`` along the arrival direction ``arrive`` ``(2,)``, inside the walls."""
    u = arrive / max(float(np.hypot(*arrive)), 1e-12)
    ws, m = view.config.workspace, setup.subtargets.wall_margin
    return np.clip(goal - distance * u, [m, m], [ws.width - m, ws.height - m])


def _with_lead_in(
    setup: PlannerSetup,
    view: TeamView,
    chain: RedNodeChain,
    obstacles: tuple[np.ndarray, np.ndarray, np.ndarray],
    arrive: np.ndarray,
    distance: float,
) -> bool:
    """Insert a node ``distance`` before the goal of a fresh ``chain`` so that it arrives along ``arrive`` ``(2,)``.

    Only where both legs the node makes miss the obstacles, and where the
    chain does not already come in along that direction. Returns whether it
    was inserted (``chain`` is the stage's own, just planned).
    """
    ox, oy, orad = obstacles
    v = arrive
    if not np.hypot(*v) > 0:
        return False
    goal = chain.nodes[-1]
    before = chain.polyline[-2]
    leg = goal - before
    length = float(np.hypot(*leg))
    if length <= 1e-9 or float(leg @ v) >= 0.8 * length * float(np.hypot(*v)):
        return False  # already coming in from behind the point, along its motion
    node = _lead_in_node(setup, view, goal, v, distance)
    pts = np.stack([before, node])
    ends = np.stack([node, goal])
    clear = segment_clear(
        pts[None, :, 0], pts[None, :, 1], ends[None, :, 0], ends[None, :, 1],
        ox[None], oy[None], orad[None] + setup.subtargets.margin,
    )  # fmt: skip
    if not clear.all():
        return False
    chain.nodes = np.vstack([chain.nodes[:-1], node[None], goal[None]])
    return True


def plan(
    setup: PlannerSetup, memory: PlannerMemory, view: TeamView, active: np.ndarray
) -> tuple[PlannerMemory, np.ndarray]:
    """(Re)plan the chains that need it; returns the memory and the ``(B, N)`` mask of AUVs re-planned.

    A chain is planned at the first step, when the goal moves, and (at most
    every ``replan_interval`` steps) after VVS reported the current
    infeasible, when the AUV is more than ``replan_distance`` off its leg,
    or after ``stall_steps`` without progress. With ``intercept``, a goal
    that moved (the target did) but stays within ``repair_distance`` of the
    goal its chain was planned to is repaired instead: the chain's last node
    follows it, the rest of the chain and the stall watch stay.
    """
    params, sub = setup.params, setup.subtargets
    goal = memory.plan_goal
    moved_goal = ~np.all(np.isclose(goal, memory.goal_now, atol=1e-6), axis=-1)
    repair = np.zeros_like(moved_goal)
    offset_kept = memory.offset
    if params.intercept or params.encircle:
        offset = np.stack([view.point_x - view.target_x[:, None], view.point_y - view.target_y[:, None]], axis=-1)
        reassigned = ~np.all(np.isclose(offset, memory.offset, atol=1e-6), axis=-1)
        drift = np.hypot(*np.moveaxis(goal - memory.goal, -1, 0))
        repair = moved_goal & ~reassigned & (drift <= params.repair_distance)
        moved_goal &= ~repair
        offset_kept = np.where(active[..., None], offset, memory.offset)
    off_leg = off_leg_distance(memory, view) > params.replan_distance
    t = view.t[:, None].astype(np.int64)
    may_retry = t - memory.last_replan >= params.replan_interval
    stalled = memory.stall >= params.stall_steps
    need = active & (moved_goal | ((memory.infeasible | off_leg | stalled) & may_retry))
    chains = [list(row) for row in memory.chains]
    goal_now = memory.goal_now.copy()
    for b, i in zip(*np.nonzero(active & repair & ~need), strict=True):
        chain = chains[b][i]
        if chain is not None:
            nodes = chain.nodes.copy()
            nodes[-1] = goal[b, i]
            if memory.has_lead_in[b, i]:
                nodes[-2] = _lead_in_node(setup, view, goal[b, i], memory.target_v[b], params.lead_in)
            chains[b][i] = dataclasses.replace(chain, nodes=nodes)
            goal_now[b, i] = goal[b, i]
    stall = np.where(need, 0, memory.stall)
    has_lead_in = memory.has_lead_in.copy()
    red_index, best_dist = memory.red_index.copy(), memory.best_dist.copy()
    planned_goal, last_replan = memory.goal.copy(), memory.last_replan.copy()
    static_rho = memory.static_rho.copy()
    for b, i in zip(*np.nonzero(need), strict=True):
        ox, oy, orad = _obstacles(setup, view, b)
        start = np.array([view.x[b, i], view.y[b, i]])
        chain = plan_red_nodes(start, goal[b, i], ox, oy, orad, sub)
        has_lead_in[b, i] = False
        if memory.moving_aim and params.lead_in > 0:
            has_lead_in[b, i] = _with_lead_in(setup, view, chain, (ox, oy, orad), memory.target_v[b], params.lead_in)
        chains[b][i] = chain
        red_index[b, i] = 0
        best_dist[b, i] = np.inf
        planned_goal[b, i] = goal[b, i]
        goal_now[b, i] = goal[b, i]
        last_replan[b, i] = t[b, 0]
        m = view.static_x.shape[1]
        div = divide_obstacles(
            ox[:m],
            oy[:m],
            orad[:m],
            start,
            goal[b, i],
            sub.turn_radius,
            zeta_high=sub.zeta_high,
            zeta_mid=sub.zeta_mid,
            zeta_low=sub.zeta_low,
            margin=sub.margin,
        )
        keep_goal_out = 0.9 * np.hypot(ox[:m] - goal[b, i, 0], oy[:m] - goal[b, i, 1])
        static_rho[b, i] = np.maximum(np.minimum(div.influence_radius, keep_goal_out), orad[:m] + sub.margin)
    memory = dataclasses.replace(
        memory,
        chains=tuple(tuple(row) for row in chains),
        goal=planned_goal,
        goal_now=goal_now,
        offset=offset_kept,
        red_index=red_index,
        static_rho=static_rho,
        last_replan=last_replan,
        best_dist=best_dist,
        stall=stall,
        infeasible=memory.infeasible & ~need,
        has_lead_in=has_lead_in,
    )
    return memory, need


def off_leg_distance(memory: PlannerMemory, view: TeamView) -> np.ndarray:
    """Distance of every AUV from its current leg (0 without a chain)."""
    out = np.zeros(view.x.shape)
    for b, row in enumerate(memory.chains):
        for i, chain in enumerate(row):
            if chain is None or memory.red_index[b, i] < 0:
                continue
            w = memory.red_index[b, i]
            poly = chain.polyline
            p, q = poly[w], poly[w + 1]
            d = q - p
            L2 = float(d @ d)
            r = np.array([view.x[b, i], view.y[b, i]]) - p
            s = 0.0 if L2 <= 1e-12 else float(np.clip((r @ d) / L2, 0.0, 1.0))
            out[b, i] = float(np.hypot(*(r - s * d)))
    return out


def advance(
    setup: PlannerSetup, memory: PlannerMemory, view: TeamView, active: np.ndarray
) -> tuple[PlannerMemory, Route]:
    """Current red node of every AUV, moving on past the nodes already reached; the stall watch."""
    params = setup.params
    b_size, n = view.x.shape
    red = np.stack([view.x, view.y], axis=-1).astype(float)
    last_leg = np.zeros((b_size, n), bool)
    red_index, best_dist, stall = memory.red_index.copy(), memory.best_dist.copy(), memory.stall.copy()
    for b, i in zip(*np.nonzero(active), strict=True):
        chain = memory.chains[b][i]
        if chain is None:
            continue
        nodes = chain.nodes
        w = int(red_index[b, i])
        pos = np.array([view.x[b, i], view.y[b, i]])
        poly = chain.polyline
        while w < len(nodes) - 1:
            reached = np.hypot(*(nodes[w] - pos)) <= params.d_min
            # Pass-by rule (ours): a node the AUV has gone past along its leg counts as reached,
            # so that a vehicle with a turning radius never circles a node it missed by > D_min.
            leg = poly[w + 1] - poly[w]
            passed = float((pos - nodes[w]) @ leg) > 0.0
            if not (reached or passed):
                break
            w += 1
        if w != red_index[b, i]:
            best_dist[b, i] = np.inf
        red_index[b, i] = w
        red[b, i] = nodes[w]
        last_leg[b, i] = w == len(nodes) - 1
        # Stall watch (ours): no progress of 0.5 toward the red node for stall_steps steps
        # (a local minimum of eq. 7, or teammates in the way) triggers a re-plan.
        dist = float(np.hypot(*(nodes[w] - pos)))
        if dist < best_dist[b, i] - 0.5:
            best_dist[b, i] = dist
            stall[b, i] = 0
        elif dist > params.d_min:
            stall[b, i] += 1
    memory = dataclasses.replace(memory, red_index=red_index, best_dist=best_dist, stall=stall)
    route = Route(red[..., 0], red[..., 1], np.where(active, red_index, -1), last_leg)
    return memory, route
