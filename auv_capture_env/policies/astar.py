"""Grid A* baseline (paper Section VI-D, Table 4) with waypoint following.

The grid and the search (rasterizing the static obstacles, inflated by the
influence margin; A* with its move order, costs, heuristics and ties; the
reduction of a cell path to its corners) are in
:mod:`auv_capture_env.policies.grid_astar`; this module is the policy that
plans with them and follows the result.

Path following: one plan per AUV, made at its first :meth:`AStarPolicy.act`
(from its position to its assigned capture point). The AUV steers at a
"carrot" ``carrot`` units along the path ahead of its projection on the
current leg (pure pursuit, which pulls it back onto the path after the wide
turns its turning radius forces, and flies a staircase of one-cell legs as
the line it approximates), at full speed, and moves on to the next leg once within
``switch_radius`` of the corner, past it, or within a lead distance
``corner_lead * turn_radius * tan(turn / 2)`` of it. On the last leg the speed
is capped by the distance to the capture point, so that the AUV lands on it;
a capture point inside the turning circle is first run away from (straight
ahead) instead of orbited. The measured current is subtracted from the
command (as :class:`~auv_capture_env.policies.simple.GreedyPolicy`). The last
waypoint is always the live capture point.

Re-planning: when the assigned point moves more than ``goal_shift`` from the
planned goal (a new assignment, a moving target), and when a moving obstacle
seen this step (finite ``view.moving_*`` entries) comes within
``radius + inflation`` of the path ahead (up to ``lookahead`` units along it);
that re-plan adds the seen obstacle as one more circle, inflated by
``inflation + moving_margin``. At most one such re-plan per ``replan_cooldown``
steps per AUV; when it finds no path the AUV keeps its current path. An AUV
whose static map has no path at all falls back to greedy (recorded in
:attr:`AStarPolicy.unreachable`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auv_capture_env.core.params import ConfigError, EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.base import register_policy
from auv_capture_env.policies.controller import compensate, velocity_to_action
from auv_capture_env.policies.grid_astar import (
    AStarResult,
    OccupancyGrid,
    astar,
    count_turns,
    occupancy_grid,
    path_corners,
)
from auv_capture_env.policies.wrappers import VVSWrapper

__all__ = [
    "AStarPolicy",
    "AStarResult",
    "OccupancyGrid",
    "astar",
    "count_turns",
    "occupancy_grid",
    "path_corners",
]

_DEFAULT_CONFIG = EnvConfig()


@dataclass
class _Track:
    """The plan one AUV follows."""

    waypoints: np.ndarray  # (K, 2) world coordinates, the position at planning time first
    goal: tuple[float, float]  # the capture point it was planned for
    k: int = 1  # index of the waypoint being approached
    greedy: bool = False  # no path on the static map: go straight
    escaping: bool = False  # running out of the turning circle before the final turn-in
    last_replan: int = -(10**9)
    cells: np.ndarray | None = None  # the cell path (for statistics)


class AStarPolicy:
    """Grid A* to each AUV's assigned capture point, then waypoint following.

    Args:
        cell_size: Raster cell size [units]. 1.0 is the paper's 300 x 300
            unit-cell grid; one plan there takes a few tens of milliseconds.
        inflation: Margin added to every static obstacle's radius, or ``None``
            for the AUV body radius plus ``safety_margin``.
        safety_margin: Clearance beyond the body radius used when
            ``inflation`` is ``None``, or ``None`` for the turning radius R
            (chosen: the AUV swings up to about R wide of a 90-degree grid
            corner). Over 100 seeds each, R = 10 against the earlier 7.0 gave
            success 100% vs 92% on ``paper_comparison``, 16% vs 3% on
            ``paper_static_current``, 6% vs 1% on ``paper_dynamic_current``,
            18% vs 15% on ``random_medium``, 73% vs 77% on ``random_easy`` and
            5% vs 8% on ``paper_no_current``; margins of 3 and 5 gave static
            hits on ``paper_no_current``.
        wall_clearance: Cells closer than body radius plus this to a wall are
            blocked (chosen 2.5: touching a wall scraps the AUV, and paths
            that hug the border leave no room for a current or a turn).
        connectivity: 4 (default, the paper's A*) or 8.
        turn_penalty: Cost per change of direction [cells]; ``> 0`` is the
            improved A* on (cell, direction) states.
        switch_radius: Move on to the next waypoint within this distance [units].
        carrot: The AUV steers at the point this far ahead of its projection
            on the current leg (pure pursuit), which pulls it back onto the
            leg after a wide turn [units].
        corner_lead: Start a turn of angle ``theta`` this fraction of
            ``turn_radius * tan(theta / 2)`` before the corner (1 would fly
            the arc tangent to both legs, cutting the corner; 0 turns at the
            corner and swings wide). Chosen 0.5: half of each.
        lookahead: How far along the remaining path a seen moving obstacle
            triggers a re-plan [units].
        moving_margin: Extra inflation of a seen moving obstacle in a re-plan
            (it moves meanwhile) [units].
        replan_cooldown: Fewest steps between two moving-obstacle re-plans of one AUV.
        goal_shift: Re-plan when the assigned point moves farther than this
            from the planned goal [units].
        compensate_current: Current compensation: ``True``/``"subtract"``, ``"vvs"`` or
            ``False``/``"none"`` (see :func:`~auv_capture_env.policies.controller.compensate`).

    Attributes:
        paths: ``paths[b][i]``: AUV ``i``'s waypoints ``(K, 2)`` in world ``b``
            (its position at planning time first, the capture point last), or
            ``None`` before its first plan.
        unreachable: ``(B, N)`` bool, AUVs without a path on the static map
            (they go greedy).
        plans: Number of A* searches run this episode.
    """

    name = "astar"

    def __init__(
        self,
        cell_size: float = 1.0,
        inflation: float | None = None,
        safety_margin: float | None = None,
        wall_clearance: float = 2.5,
        connectivity: int = 4,
        turn_penalty: float = 0.0,
        switch_radius: float = 1.5,
        carrot: float = 5.0,
        corner_lead: float = 0.5,
        lookahead: float = 40.0,
        moving_margin: float = 3.0,
        replan_cooldown: int = 3,
        goal_shift: float = 3.0,
        compensate_current: bool | str = True,
    ) -> None:
        if connectivity not in (4, 8):
            raise ConfigError("connectivity", f"must be 4 or 8, got {connectivity!r}")
        if not (cell_size > 0 and math.isfinite(cell_size)):
            raise ConfigError("cell_size", f"must be positive and finite, got {cell_size!r}")
        if turn_penalty < 0:
            raise ConfigError("turn_penalty", f"must be >= 0, got {turn_penalty!r}")
        if safety_margin is not None and not safety_margin >= 0:
            raise ConfigError("safety_margin", f"must be >= 0 or None, got {safety_margin!r}")
        self.cell_size = float(cell_size)
        self.inflation = inflation
        self.safety_margin = None if safety_margin is None else float(safety_margin)
        self.wall_clearance = float(wall_clearance)
        self.connectivity = int(connectivity)
        self.turn_penalty = float(turn_penalty)
        self.switch_radius = float(switch_radius)
        self.carrot = float(carrot)
        self.corner_lead = float(corner_lead)
        self.lookahead = float(lookahead)
        self.moving_margin = float(moving_margin)
        self.replan_cooldown = int(replan_cooldown)
        self.goal_shift = float(goal_shift)
        self.compensate_current = compensate_current
        self._config: EnvConfig | None = None
        self._grids: dict[int, OccupancyGrid] = {}
        self._tracks: list[list[_Track | None]] = []
        self.paths: list[list[np.ndarray | None]] = []
        self.unreachable = np.zeros((0, 0), dtype=bool)
        self.plans = 0

    # ------------------------------------------------------------------ protocol
    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:  # noqa: ARG002 - deterministic
        """Forget every plan; the next :meth:`act` plans afresh."""
        self._config = config
        self._grids = {}
        self._tracks = []
        self.paths = []
        self.unreachable = np.zeros((0, 0), dtype=bool)
        self.plans = 0

    def desired_ground_velocity(self, view: TeamView) -> tuple[np.ndarray, np.ndarray]:
        """Ground velocity along the planned path for every AUV (``(B, N)`` each), before current compensation."""
        cfg = self._config or view.config
        b_count, n_count = view.x.shape
        if len(self._tracks) != b_count or (self._tracks and len(self._tracks[0]) != n_count):
            self._tracks = [[None] * n_count for _ in range(b_count)]
            self.paths = [[None] * n_count for _ in range(b_count)]
            self.unreachable = np.zeros((b_count, n_count), dtype=bool)
            self._grids = {}
        vmax = cfg.auv.max_speed
        vx = np.zeros((b_count, n_count))
        vy = np.zeros((b_count, n_count))
        for b in range(b_count):
            for i in range(n_count):
                if not (view.alive[b, i] and view.has_point[b, i]):
                    continue
                track = self._update_track(view, b, i)
                px, py = float(view.x[b, i]), float(view.y[b, i])
                gx, gy = float(view.point_x[b, i]), float(view.point_y[b, i])
                if track.greedy:
                    tx, ty = gx, gy
                    final = True
                else:
                    tx, ty = self._carrot(track, px, py)
                    final = track.k == len(track.waypoints) - 1
                speed = min(vmax, math.hypot(gx - px, gy - py)) if final else vmax
                if final and self._escape_turn_circle(cfg, track, float(view.heading[b, i]), px, py, gx, gy):
                    hd = float(view.heading[b, i])
                    tx, ty, speed = px + math.cos(hd), py + math.sin(hd), vmax
                dx, dy = tx - px, ty - py
                dist = math.hypot(dx, dy)
                if dist > 1e-9:
                    vx[b, i], vy[b, i] = dx / dist * speed, dy / dist * speed
        return vx, vy

    def act(self, view: TeamView) -> np.ndarray:
        """Actions ``(B, N, ...)`` for every AUV."""
        cfg = self._config or view.config
        vx, vy = self.desired_ground_velocity(view)
        if self.compensate_current:
            live = view.alive & view.has_point
            vx, vy = compensate(cfg, view, vx, vy, self.compensate_current)
            vx = np.where(live, vx, 0.0)
            vy = np.where(live, vy, 0.0)
        return velocity_to_action(cfg, view.heading, vx, vy)

    def planned_paths(self) -> list[list[np.ndarray | None]]:
        """The current plan of every AUV, ``[world][auv]``: ``(P, 2)`` waypoints or ``None`` (for cross-track metrics)."""
        return self.paths

    def overlays(self) -> list[dict[str, object]]:
        """The planned paths of world 0 as dashed polylines (the renderer's overlay format)."""
        if not self.paths:
            return []
        return [
            {
                "kind": "polyline",
                "xy": np.array(path),
                "agent": i,
                "linestyle": "--",
                "label": "A* path" if i == 0 else None,
            }
            for i, path in enumerate(self.paths[0])
            if path is not None and len(path) >= 2
        ]

    # ------------------------------------------------------------------ planning
    def _inflation(self, cfg: EnvConfig) -> float:
        if self.inflation is not None:
            return self.inflation
        margin = cfg.auv.turn_radius if self.safety_margin is None else self.safety_margin
        return cfg.auv.body_radius + margin

    def _static_grid(self, view: TeamView, b: int) -> OccupancyGrid:
        grid = self._grids.get(b)
        if grid is None:
            cfg = view.config
            grid = occupancy_grid(
                cfg.workspace.width,
                cfg.workspace.height,
                self.cell_size,
                view.static_x[b],
                view.static_y[b],
                view.static_r[b],
                self._inflation(cfg),
                wall_margin=cfg.auv.body_radius + self.wall_clearance,
            )
            self._grids[b] = grid
        return grid

    def plan(
        self, grid: OccupancyGrid, start: tuple[float, float], goal: tuple[float, float]
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Waypoints ``(K, 2)`` and the cell path from ``start`` to ``goal`` on ``grid``, or ``None``.

        A start or goal inside an inflated obstacle is first moved to the
        nearest free cell (its centre becomes a waypoint). The waypoints are
        ``start``, the centres of the path's corner cells, and ``goal``.
        """
        self.plans += 1
        s_raw = grid.cell_of(*start)
        g_raw = grid.cell_of(*goal)
        s = grid.nearest_free(*s_raw)
        g = grid.nearest_free(*g_raw)
        if s is None or g is None:
            return None
        result = astar(grid.blocked, s, g, self.connectivity, self.turn_penalty)
        if result is None:
            return None
        corners = grid.centers(path_corners(result.cells))
        inner = corners
        if s == s_raw:
            inner = inner[1:]
        if g == g_raw:
            inner = inner[:-1]
        waypoints = np.vstack([np.array([start]), inner.reshape(-1, 2), np.array([goal])])
        return waypoints, result.cells

    def _new_track(self, view: TeamView, b: int, i: int, extra: tuple[float, float, float] | None = None) -> _Track:
        grid = self._static_grid(view, b)
        if extra is not None:
            grid = grid.with_circles(np.array([extra[0]]), np.array([extra[1]]), np.array([extra[2]]))
        start = (float(view.x[b, i]), float(view.y[b, i]))
        goal = (float(view.point_x[b, i]), float(view.point_y[b, i]))
        found = self.plan(grid, start, goal)
        step = int(view.t[b])
        if found is None:
            return _Track(waypoints=np.array([start, goal]), goal=goal, greedy=True, last_replan=step)
        waypoints, cells = found
        return _Track(waypoints=waypoints, goal=goal, last_replan=step, cells=cells)

    def _update_track(self, view: TeamView, b: int, i: int) -> _Track:
        track = self._tracks[b][i]
        goal = (float(view.point_x[b, i]), float(view.point_y[b, i]))
        if track is None or math.hypot(goal[0] - track.goal[0], goal[1] - track.goal[1]) > self.goal_shift:
            track = self._new_track(view, b, i)
            self._install(b, i, track)
            self.unreachable[b, i] = track.greedy
        if track.greedy:
            return track
        track.waypoints[-1] = goal  # follow the live capture point
        self._advance(track, float(view.x[b, i]), float(view.y[b, i]))
        blocker = self._blocking_obstacle(view, b, i, track)
        if blocker is not None and int(view.t[b]) - track.last_replan >= self.replan_cooldown:
            replanned = self._new_track(view, b, i, extra=blocker)
            track.last_replan = int(view.t[b])
            if not replanned.greedy:  # no detour around it: keep the current path
                replanned.goal = track.goal
                track = replanned
                self._install(b, i, track)
                self._advance(track, float(view.x[b, i]), float(view.y[b, i]))
        return track

    def _install(self, b: int, i: int, track: _Track) -> None:
        self._tracks[b][i] = track
        self.paths[b][i] = track.waypoints

    def _advance(self, track: _Track, x: float, y: float) -> None:
        """Move on past every waypoint that is reached, passed, or close enough to start the turn."""
        wp = track.waypoints
        radius = (self._config or _DEFAULT_CONFIG).auv.turn_radius
        while track.k < len(wp) - 1:
            ax, ay = wp[track.k - 1]
            tx, ty = wp[track.k]
            nx, ny = wp[track.k + 1]
            leg = math.hypot(tx - ax, ty - ay)
            nxt = math.hypot(nx - tx, ny - ty)
            if leg < 1e-9:
                track.k += 1
                continue
            along = ((x - ax) * (tx - ax) + (y - ay) * (ty - ay)) / leg
            lead = 0.0
            if self.corner_lead > 0 and nxt > 1e-9:
                cos_turn = ((tx - ax) * (nx - tx) + (ty - ay) * (ny - ty)) / (leg * nxt)
                turn = math.acos(min(max(cos_turn, -1.0), 1.0))
                lead = min(self.corner_lead * radius * math.tan(min(turn, 2.0) / 2.0), 0.5 * leg, 0.5 * nxt)
            close = math.hypot(tx - x, ty - y) <= self.switch_radius
            if not (close or along >= leg - lead):
                break
            track.k += 1

    @staticmethod
    def _escape_turn_circle(
        cfg: EnvConfig, track: _Track, heading: float, x: float, y: float, gx: float, gy: float
    ) -> bool:
        """Whether to run straight on because the goal ``(gx, gy)`` is (or was just) inside the turning circle.

        A point inside a minimum-radius turning circle cannot be reached by
        turning toward it (the AUV would orbit it). The AUV runs straight on
        (``track.escaping``) from when the point is inside ``0.95 R`` of the
        centre of the turning circle on its side until it is ``1.5 R`` away
        from it (hysteresis, so that the discrete turns do not fall back into
        an orbit), then turns in.
        """
        r = cfg.auv.turn_radius
        hx, hy = math.cos(heading), math.sin(heading)
        side = 1.0 if hx * (gy - y) - hy * (gx - x) >= 0 else -1.0  # goal left (+1) or right (-1)
        cx, cy = x - side * r * hy, y + side * r * hx
        gap = math.hypot(gx - cx, gy - cy)
        if math.hypot(gx - x, gy - y) <= cfg.capture.occupy_distance or gap > 1.5 * r:
            track.escaping = False
        elif gap < 0.95 * r:
            track.escaping = True
        return track.escaping

    def _carrot(self, track: _Track, x: float, y: float) -> tuple[float, float]:
        """The point ``carrot`` units along the path ahead of the AUV's projection on its current leg.

        The distance is measured along the path, across the following
        waypoints (at most to the last one), so that a staircase of one-cell
        legs (a 4-connected path along an inflated obstacle) is followed as
        the line it approximates rather than stair by stair: a turn-limited
        AUV cannot fly one-unit stairs, and a carrot clipped at each stair's
        end lies beside it, which makes the AUV circle.
        """
        wp = track.waypoints
        ax, ay = wp[track.k - 1]
        tx, ty = wp[track.k]
        leg = math.hypot(tx - ax, ty - ay)
        along = 0.0 if leg < 1e-9 else ((x - ax) * (tx - ax) + (y - ay) * (ty - ay)) / leg
        ahead = min(max(along, 0.0), leg) + self.carrot
        for j in range(track.k, len(wp)):
            ax, ay = wp[j - 1]
            tx, ty = wp[j]
            leg = math.hypot(tx - ax, ty - ay)
            if ahead <= leg:
                f = ahead / leg
                return float(ax + f * (tx - ax)), float(ay + f * (ty - ay))
            ahead -= leg
        return float(wp[-1][0]), float(wp[-1][1])

    def _blocking_obstacle(self, view: TeamView, b: int, i: int, track: _Track) -> tuple[float, float, float] | None:
        """The nearest seen moving obstacle that comes within its inflated radius of the path ahead, if any."""
        mx, my, mr = view.moving_x[b, i], view.moving_y[b, i], view.moving_r[b, i]
        seen = np.isfinite(mx) & np.isfinite(my) & np.isfinite(mr)
        if not seen.any():
            return None
        mx, my, mr = mx[seen], my[seen], mr[seen]
        pos = np.array([[view.x[b, i], view.y[b, i]]])
        pts = np.vstack([pos, track.waypoints[track.k :]])
        seg = np.diff(pts, axis=0)
        seg_len = np.hypot(seg[:, 0], seg[:, 1])
        before = np.concatenate([[0.0], np.cumsum(seg_len)[:-1]])
        keep = before < self.lookahead
        a, seg, seg_len = pts[:-1][keep], seg[keep], seg_len[keep]
        if len(a) == 0:
            return None
        # Distance from every obstacle (O) to every segment (S): (O, S).
        t = (
            (mx[:, None] - a[None, :, 0]) * seg[None, :, 0] + (my[:, None] - a[None, :, 1]) * seg[None, :, 1]
        ) / np.maximum(seg_len**2, 1e-12)[None, :]
        t = np.clip(t, 0.0, 1.0)
        cx = a[None, :, 0] + t * seg[None, :, 0]
        cy = a[None, :, 1] + t * seg[None, :, 1]
        dist = np.hypot(mx[:, None] - cx, my[:, None] - cy).min(axis=1)
        infl = self._inflation(view.config)
        hit = dist < mr + infl
        if not hit.any():
            return None
        j = int(np.argmin(np.where(hit, dist, np.inf)))
        return float(mx[j]), float(my[j]), float(mr[j] + infl + self.moving_margin)


register_policy("astar", AStarPolicy, "grid A* (4-connected, improved turn penalty optional) with path following")


register_policy(
    "astar+vvs", lambda **kw: VVSWrapper(AStarPolicy(**kw)), "grid A* with the paper's VVS current compensation"
)
