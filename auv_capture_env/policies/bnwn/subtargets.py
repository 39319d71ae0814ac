"""Sub-target (red node) recursion (Section III-B, Definitions 4-5, eq. 5-6).

From an AUV to its capture point, the planner places red nodes just outside
the threat region of every obstacle domain that blocks the straight line, and
recurses on the legs until every leg is clear. The chain of red nodes (ending
at the capture point) is the skeleton the neural wave grid follows.

The paper finds a red node by a numerical tangent search (growing diffusion
circles from the AUV and the goal until their rays, turned by the diffusion
angle, meet: eq. 5). We use its closed form:

1. The first domain (along the line) whose threat region, the union of the
   disks of radius ``(zeta_k + 1) R`` (Definition 4) around its members,
   crosses the segment A->T. The domain is the one of Definition 3, closed
   under overlapping threat disks: the AUV cannot pass between two
   obstacles whose threat disks overlap (this closure is ours).
2. For each side: the ray from A tangent to the last threat disk on that
   side, and the same ray from T; the red node ``ST`` is where they meet. The
   side with the shorter detour ``|A ST| + |ST T|`` wins; constraint 4 of the
   paper (the normal of eq. 6 pointing up, i.e. a counter-clockwise turn)
   breaks an exact tie.
3. Eq. 5 by the distance ``D_TA`` between the two tangency points: below
   ``epsilon`` or below ``K R``, one node ``ST``; from ``K R`` on, two nodes,
   where the two rays cross the domain's supporting line parallel to A-T (a
   shorter path that still clears the domain: the paper's "T_n and A_n").
4. Constraints of the paper used as checks: the node lies inside the
   workspace, and the interior angle at ``ST`` is at least 90 degrees (the
   printed constraint 6, ``< 90``, would force sharp turns; we read it as
   garbled). A side inside the workspace is dropped only if it fails the
   workspace check; a sharp side is kept as a last resort when no side has a
   right or obtuse angle. If both sides fail, the threat radii shrink by
   ``delta_zeta R`` and the search is retried (eq. 5's
   ``zeta = zeta - delta zeta``), never below the obstacle's radius plus
   margin.
5. Recurse on A->ST and ST->T up to ``max_depth``. Two guards are ours: a
   detour longer than ``max_detour`` times its leg plus 4R is not taken
   (nearly parallel tangent rays meet far away), and a chain of more than
   ``max_nodes`` nodes is replaced by the straight line, leaving the
   obstacles to the grid's repulsion.

A or T inside a threat disk (a capture point near an obstacle, an AUV pushed
off its leg) would make the tangent undefined; there the disk's radius is
reduced to 98 % of that distance, never below the obstacle radius plus margin.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from auv_capture_env.policies.bnwn.domains import DomainDivision, divide_obstacles, segment_distance

__all__ = ["RedNodeChain", "SubtargetParams", "plan_red_nodes"]


@dataclass(frozen=True)
class SubtargetParams:
    """Parameters of the recursion (paper symbols in parentheses)."""

    turn_radius: float = 10.0  # R (paper: 10)
    zeta_high: float = 1.5  # hazard coefficient near the line (eq. 1: >= 1; chosen)
    zeta_mid: float = 1.0  # between 2R and 3R (eq. 1 is silent; chosen)
    zeta_low: float = 0.5  # far and isolated (eq. 1: in (0, 1); chosen)
    epsilon: float = 5.0  # discriminant factor epsilon (eq. 5: 0 <= epsilon < R; chosen 0.5 R)
    k_gain: float = 5.0  # effective distance gain K (eq. 5: K >= 5)
    delta_zeta: float = 0.1  # retry step of zeta (eq. 5's zeta +- delta zeta)
    max_retries: int = 5  # shrink attempts before giving up on a domain
    max_depth: int = 8  # recursion depth limit
    max_detour: float = 2.0  # a detour may be at most this times the leg plus 4 R (ours)
    max_nodes: int = 8  # a longer chain is given up for the straight line (ours)
    margin: float = 1.0  # threat radii never below obstacle radius + margin
    bounds: tuple[float, float, float, float] = (0.0, 0.0, 300.0, 300.0)  # workspace x0, y0, x1, y1
    wall_margin: float = 2.0  # a red node must be this far inside the workspace


@dataclass
class RedNodeChain:
    """Red nodes from a start to a goal (Definition 5), goal last."""

    start: np.ndarray  # (2,) where the plan starts
    nodes: np.ndarray  # (P, 2) red nodes, the goal last
    divisions: list[DomainDivision] = field(default_factory=list)  # the division of each blocked leg
    blocked: list[np.ndarray] = field(default_factory=list)  # obstacles detoured around at each split

    @property
    def polyline(self) -> np.ndarray:
        """``(P + 1, 2)``: the start, then every red node."""
        return np.vstack([self.start[None, :], self.nodes])

    @property
    def length(self) -> float:
        """Length of the polyline."""
        return float(np.hypot(*np.diff(self.polyline, axis=0).T).sum())


def _threat_radii(division: DomainDivision, a: np.ndarray, t: np.ndarray, params: SubtargetParams) -> np.ndarray:
    threat = division.influence_radius + params.turn_radius
    floor = division.radius + params.margin
    to_ends = 0.98 * np.minimum(
        np.hypot(division.x - a[0], division.y - a[1]), np.hypot(division.x - t[0], division.y - t[1])
    )
    return np.maximum(np.minimum(threat, to_ends), floor)


def _cluster(division: DomainDivision, first: int, threat: np.ndarray) -> np.ndarray:
    """Members of ``first``'s domain, closed under overlapping threat disks."""
    x, y = division.x, division.y
    pair = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
    linked = pair < threat[:, None] + threat[None, :]
    dom = division.domain
    if dom[first] >= 0:
        same = dom[:, None] == dom[None, :]
        linked |= same & (dom[:, None] >= 0)
    from scipy.sparse import csr_matrix  # here: scipy.sparse is slow to import and needed only when planning
    from scipy.sparse.csgraph import connected_components

    _, labels = connected_components(csr_matrix(linked), directed=False)
    return np.flatnonzero(labels == labels[first])


def _tangent_angle(origin: np.ndarray, axis: np.ndarray, normal: np.ndarray, px, py, radius) -> tuple[float, int]:
    """Largest angle from ``axis`` toward ``normal`` of the rays from ``origin`` tangent to the disks."""
    rx, ry = px - origin[0], py - origin[1]
    dist = np.hypot(rx, ry)
    theta = np.arctan2(rx * normal[0] + ry * normal[1], rx * axis[0] + ry * axis[1])
    half = np.arcsin(np.clip(radius / np.maximum(dist, 1e-12), 0.0, 1.0))
    angle = theta + half
    k = int(np.argmax(angle))
    return float(angle[k]), k


def _inside(p: np.ndarray, params: SubtargetParams) -> bool:
    x0, y0, x1, y1 = params.bounds
    m = params.wall_margin
    return bool(x0 + m <= p[0] <= x1 - m and y0 + m <= p[1] <= y1 - m)


def _detour(
    a: np.ndarray,
    t: np.ndarray,
    px: np.ndarray,
    py: np.ndarray,
    radius: np.ndarray,
    params: SubtargetParams,
) -> list[np.ndarray] | None:
    """The red node(s) around the disks ``(px, py, radius)`` from the best side, or ``None``."""
    u = t - a
    length = float(np.hypot(*u))
    u = u / length
    best: tuple[tuple[bool, float], list[np.ndarray]] | None = None
    for side in (1.0, -1.0):  # counter-clockwise first: it wins exact ties (constraint 4)
        n = np.array([-u[1], u[0]]) * side
        phi_a, ka = _tangent_angle(a, u, n, px, py, radius)
        phi_t, kt = _tangent_angle(t, -u, n, px, py, radius)
        if phi_a <= 0 or phi_t <= 0 or phi_a + phi_t >= np.pi - 1e-9:
            continue
        dir_a = np.cos(phi_a) * u + np.sin(phi_a) * n
        dir_t = -np.cos(phi_t) * u + np.sin(phi_t) * n
        along_a = length * np.sin(phi_t) / np.sin(phi_a + phi_t)
        st = a + along_a * dir_a
        touch_a = a + float((np.array([px[ka], py[ka]]) - a) @ dir_a) * dir_a
        touch_t = t + float((np.array([px[kt], py[kt]]) - t) @ dir_t) * dir_t
        d_ta = float(np.hypot(*(touch_a - touch_t)))
        nodes = [st]
        if d_ta >= params.k_gain * params.turn_radius:
            # Eq. 5, D_TA >= K R: two nodes on the domain's supporting line parallel to A-T.
            h = float(np.max((px - a[0]) * n[0] + (py - a[1]) * n[1] + radius))
            first = a + dir_a * h / float(dir_a @ n)
            second = t + dir_t * h / float(dir_t @ n)
            if float((second - first) @ u) > 0:
                nodes = [first, second]
        if not all(_inside(p, params) for p in nodes):
            continue
        corners = [a, *nodes, t]
        sharp = False
        for prev, here, nxt in zip(corners[:-2], corners[1:-1], corners[2:], strict=True):
            v1, v2 = prev - here, nxt - here
            if float(v1 @ v2) > 1e-9 * float(np.hypot(*v1) * np.hypot(*v2)):
                sharp = True  # interior angle below 90 degrees
        total = float(np.hypot(*np.diff(np.vstack(corners), axis=0).T).sum())
        if total > params.max_detour * length + 4.0 * params.turn_radius:
            continue  # a far-flung node from near-parallel rays: not a detour worth taking
        # Non-sharp detours first; a sharp one only when no side gives another (e.g. a goal
        # tucked between obstacles, where every way in turns by more than 90 degrees).
        key = (sharp, total)
        if best is None or key < best[0]:
            best = (key, nodes)
    return None if best is None else best[1]


def plan_red_nodes(
    start: np.ndarray,
    goal: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    radius: np.ndarray,
    params: SubtargetParams | None = None,
) -> RedNodeChain:
    """The red-node chain from ``start`` to ``goal`` around static obstacles.

    Args:
        start: ``(2,)`` the AUV's position.
        goal: ``(2,)`` its capture point.
        x: ``(M,)`` obstacle centres x (the static map, plus wrecks if wanted).
        y: ``(M,)`` obstacle centres y.
        radius: ``(M,)`` obstacle radii.
        params: Recursion parameters.

    Returns:
        The chain; its last node is ``goal``.
    """
    params = params or SubtargetParams()
    start, goal = np.asarray(start, float).copy(), np.asarray(goal, float).copy()
    x, y, radius = (np.asarray(v, float).reshape(-1) for v in (x, y, radius))
    chain = RedNodeChain(start=start, nodes=np.empty((0, 2)))

    def legs(a: np.ndarray, t: np.ndarray, depth: int) -> list[np.ndarray]:
        if x.size == 0 or depth >= params.max_depth or np.hypot(*(t - a)) < 1e-6:
            return [t]
        division = divide_obstacles(
            x,
            y,
            radius,
            a,
            t,
            params.turn_radius,
            zeta_high=params.zeta_high,
            zeta_mid=params.zeta_mid,
            zeta_low=params.zeta_low,
            margin=params.margin,
        )
        threat = _threat_radii(division, a, t, params)
        hit = segment_distance(x, y, a, t) < threat - 1e-6
        if not hit.any():
            return [t]
        u = (t - a) / np.hypot(*(t - a))
        along = (x - a[0]) * u[0] + (y - a[1]) * u[1]
        first = int(np.flatnonzero(hit)[np.argmin(along[hit])])
        members = _cluster(division, first, threat)
        floor = radius[members] + params.margin
        nodes = None
        scale = 0.0
        for _ in range(params.max_retries + 1):
            r = np.maximum(threat[members] - scale * params.turn_radius, floor)
            nodes = _detour(a, t, x[members], y[members], r, params)
            if nodes is not None:
                break
            scale += params.delta_zeta
        if nodes is None:
            return [t]  # no valid detour: leave this domain to the local grid's repulsion
        chain.divisions.append(division)
        chain.blocked.append(members)
        corners = [a, *nodes, t]
        out: list[np.ndarray] = []
        for p, q in itertools.pairwise(corners):
            out.extend(legs(p, q, depth + 1))
        return out

    nodes = legs(start, goal, 0)
    if len(nodes) > params.max_nodes:
        # The recursion wandered (crowded map, detours around detours): leave it to the grid.
        nodes = [goal]
    chain.nodes = np.vstack(nodes)
    return chain
