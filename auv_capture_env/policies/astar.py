"""Grid A* baseline (paper Section VI-D, Table 4) with waypoint following.

The workspace is rasterized into square cells; a cell is blocked when its
centre lies within ``radius + inflation`` of a static obstacle's centre (the
obstacles "inflated by the influence margin"), or outside the workspace (a
blocked border). A* searches that raster and the cell path is reduced to its
corners, which the AUV then follows.

Search rules (all deterministic):

* ``connectivity=4``: moves E, N, W, S (this order), cost one cell; the
  heuristic is the Manhattan distance. The paper's A* path (299.20 long from a
  corner to (140, 150), straight line 205.18) is about the Manhattan length,
  which points to a 4-connected grid, hence the default.
* ``connectivity=8``: moves E, N, W, S, NE, NW, SW, SE, diagonal cost
  ``sqrt(2)`` cells; a diagonal move may not cut the corner of a blocked cell
  (both orthogonal neighbours must be free); octile heuristic.
* ``turn_penalty > 0`` ("improved A*"): the state is (cell, direction of the
  last move) and every change of direction adds ``turn_penalty`` cells to the
  cost; the first move is free. The heuristic ignores turns (still admissible).
* Ties: the open list is a :mod:`heapq` binary heap keyed
  ``(f, -g, counter)``: lowest ``f`` first, then the highest ``g`` (the node
  deepest along its path), then first pushed (the counter grows with each push,
  so the fixed move order above decides the rest).

g-costs, parents and closed flags are numpy arrays indexed by the flat state
index; the inner loop allocates nothing but heap tuples.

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

import heapq
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.base import register_policy
from auv_capture_env.policies.controller import compensate, velocity_to_action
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

# Moves as (dx, dy) in cell units; the order is the tie-breaking move order.
_MOVES_4 = ((1, 0), (0, 1), (-1, 0), (0, -1))
_MOVES_8 = (*_MOVES_4, (1, 1), (-1, 1), (-1, -1), (1, -1))
_DEFAULT_CONFIG = EnvConfig()


@dataclass(frozen=True)
class OccupancyGrid:
    """A raster of the workspace: ``blocked[iy, ix]`` for cell centres ``((ix + .5) c, (iy + .5) c)``.

    Attributes:
        blocked: ``(ny, nx)`` bool, True where the cell centre is inside an inflated obstacle.
        cell: Cell size [units].
        width: Workspace width [units].
        height: Workspace height [units].
    """

    blocked: np.ndarray
    cell: float
    width: float
    height: float
    _nearest: list[np.ndarray] = field(default_factory=list, repr=False, compare=False)

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``."""
        return self.blocked.shape  # type: ignore[return-value]

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """The ``(iy, ix)`` of the cell holding the point ``(x, y)`` (clipped to the grid)."""
        ny, nx = self.shape
        ix = min(max(math.floor(x / self.cell), 0), nx - 1)
        iy = min(max(math.floor(y / self.cell), 0), ny - 1)
        return iy, ix

    def centers(self, cells: np.ndarray) -> np.ndarray:
        """World coordinates ``(K, 2)`` ``(x, y)`` of the centres of ``cells`` ``(K, 2)`` ``(iy, ix)``."""
        cells = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
        return np.stack([(cells[:, 1] + 0.5) * self.cell, (cells[:, 0] + 0.5) * self.cell], axis=1)

    def nearest_free(self, iy: int, ix: int) -> tuple[int, int] | None:
        """The cell itself if free, else the nearest free cell (Euclidean), or ``None`` if all are blocked."""
        if not self.blocked[iy, ix]:
            return iy, ix
        if self.blocked.all():
            return None
        if not self._nearest:
            _, idx = ndimage.distance_transform_edt(self.blocked, return_indices=True)
            self._nearest.append(idx)
        idx = self._nearest[0]
        return int(idx[0, iy, ix]), int(idx[1, iy, ix])

    def with_circles(self, x: np.ndarray, y: np.ndarray, r: np.ndarray) -> OccupancyGrid:
        """A copy with the circles ``(x, y, r)`` (already inflated) blocked too."""
        blocked = self.blocked.copy()
        _rasterize(blocked, self.cell, x, y, r)
        return OccupancyGrid(blocked, self.cell, self.width, self.height)


def _rasterize(blocked: np.ndarray, cell: float, x: np.ndarray, y: np.ndarray, r: np.ndarray) -> None:
    """Block, in place, every cell whose centre lies within distance ``r`` of ``(x, y)``.

    One vectorized disc test per circle, on the circle's bounding box only.
    """
    ny, nx = blocked.shape
    for cx, cy, cr in zip(np.ravel(x), np.ravel(y), np.ravel(r), strict=True):
        if not (math.isfinite(cx) and math.isfinite(cy) and math.isfinite(cr)) or cr <= 0:
            continue
        i0 = max(math.floor((cx - cr) / cell - 0.5), 0)
        i1 = min(math.ceil((cx + cr) / cell - 0.5) + 1, nx)
        j0 = max(math.floor((cy - cr) / cell - 0.5), 0)
        j1 = min(math.ceil((cy + cr) / cell - 0.5) + 1, ny)
        if i0 >= i1 or j0 >= j1:
            continue
        px = (np.arange(i0, i1) + 0.5) * cell - cx
        py = (np.arange(j0, j1) + 0.5) * cell - cy
        blocked[j0:j1, i0:i1] |= py[:, None] ** 2 + px[None, :] ** 2 <= cr * cr


def occupancy_grid(
    width: float,
    height: float,
    cell: float,
    obstacle_x: np.ndarray,
    obstacle_y: np.ndarray,
    obstacle_r: np.ndarray,
    inflation: float,
    wall_margin: float = 0.0,
) -> OccupancyGrid:
    """Rasterize circular obstacles inflated by ``inflation`` on ``[0, width] x [0, height]``.

    Args:
        width: Workspace width.
        height: Workspace height.
        cell: Cell size.
        obstacle_x: ``(M,)`` centres x (non-finite entries are skipped).
        obstacle_y: ``(M,)`` centres y.
        obstacle_r: ``(M,)`` radii.
        inflation: Added to every radius.
        wall_margin: Cells whose centre lies closer than this to a wall are
            blocked too (touching a wall scraps an AUV).

    Returns:
        The grid, ``ceil(height / cell)`` by ``ceil(width / cell)`` cells.
    """
    if not (cell > 0 and math.isfinite(cell)):
        raise ValueError(f"cell size must be positive and finite, got {cell}")
    nx, ny = max(math.ceil(width / cell), 1), max(math.ceil(height / cell), 1)
    blocked = np.zeros((ny, nx), dtype=bool)
    _rasterize(blocked, cell, obstacle_x, obstacle_y, np.asarray(obstacle_r, dtype=np.float64) + inflation)
    if wall_margin > 0:
        cx = (np.arange(nx) + 0.5) * cell
        cy = (np.arange(ny) + 0.5) * cell
        blocked[:, (cx < wall_margin) | (cx > width - wall_margin)] = True
        blocked[(cy < wall_margin) | (cy > height - wall_margin), :] = True
    return OccupancyGrid(blocked, float(cell), float(width), float(height))


@dataclass(frozen=True)
class AStarResult:
    """A found path.

    Attributes:
        cells: ``(K, 2)`` int ``(iy, ix)`` from start to goal.
        cost: Its search cost in cells (length plus turn penalties).
        length: Its geometric length in cells.
        expanded: Number of states expanded.
    """

    cells: np.ndarray
    cost: float
    length: float
    expanded: int


def astar(
    blocked: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    connectivity: int = 4,
    turn_penalty: float = 0.0,
) -> AStarResult | None:
    """A* from ``start`` to ``goal`` (``(iy, ix)`` cells) on the free cells of ``blocked``.

    Start and goal must be free; see the module docstring for moves, costs,
    heuristics and the tie-breaking rule.

    Args:
        blocked: ``(ny, nx)`` bool occupancy.
        start: Start cell ``(iy, ix)``.
        goal: Goal cell ``(iy, ix)``.
        connectivity: 4 or 8.
        turn_penalty: Cost of each change of direction [cells]; ``> 0``
            searches the (cell, direction) state space.

    Returns:
        The path, or ``None`` when the goal cannot be reached (or an end is blocked).
    """
    if connectivity not in (4, 8):
        raise ValueError(f"connectivity must be 4 or 8, got {connectivity}")
    if not (turn_penalty >= 0 and math.isfinite(turn_penalty)):
        raise ValueError(f"turn_penalty must be >= 0, got {turn_penalty}")
    ny, nx = blocked.shape
    for name, (iy, ix) in (("start", start), ("goal", goal)):
        if not (0 <= iy < ny and 0 <= ix < nx):
            raise ValueError(f"{name} cell {(iy, ix)} is outside the {ny} x {nx} grid")
    if blocked[start] or blocked[goal]:
        return None

    # Padded raster with a blocked border: neighbours never leave the array.
    w = nx + 2
    pad = np.ones((ny + 2, w), dtype=bool)
    pad[1:-1, 1:-1] = blocked
    free = (~pad).ravel().tolist()  # Python list: fast scalar reads in the loop
    moves = _MOVES_4 if connectivity == 4 else _MOVES_8
    offsets = [dx + dy * w for dx, dy in moves]
    costs = [math.sqrt(2.0) if dx and dy else 1.0 for dx, dy in moves]
    side_x = [dx if dx and dy else 0 for dx, dy in moves]  # orthogonal neighbours of a diagonal move
    side_y = [dy * w if dx and dy else 0 for dx, dy in moves]
    diagonal = [bool(dx and dy) for dx, dy in moves]
    nmoves = len(moves)

    # Heuristic over the whole padded grid, vectorized.
    gy, gx = goal[0] + 1, goal[1] + 1
    ddx = np.abs(np.arange(w) - gx)[None, :]
    ddy = np.abs(np.arange(ny + 2) - gy)[:, None]
    if connectivity == 4:
        h_grid = (ddx + ddy).astype(np.float64)
    else:
        h_grid = (np.maximum(ddx, ddy) + (math.sqrt(2.0) - 1.0) * np.minimum(ddx, ddy)).astype(np.float64)
    h = h_grid.ravel().tolist()

    turning = turn_penalty > 0
    ndir = nmoves if turning else 1
    nstates = pad.size * ndir
    g = np.full(nstates, np.inf)
    parent = np.full(nstates, -1, dtype=np.int64)
    closed = np.zeros(nstates, dtype=bool)

    s_cell = (start[0] + 1) * w + start[1] + 1
    goal_cell = gy * w + gx
    heap: list[tuple[float, float, int, int]] = []
    counter = 0
    for d in range(ndir):  # every direction of the start, at no cost (the first move is free)
        s = s_cell * ndir + d
        g[s] = 0.0
        heap.append((h[s_cell], -0.0, counter, s))
        counter += 1
    heapq.heapify(heap)
    pop, push = heapq.heappop, heapq.heappush
    expanded = 0
    found = -1
    while heap:
        _, neg_g, _, s = pop(heap)
        if closed[s]:
            continue
        closed[s] = True
        expanded += 1
        c = s // ndir
        if c == goal_cell:
            found = s
            break
        d_prev = s - c * ndir
        g_s = -neg_g
        for k in range(nmoves):
            c2 = c + offsets[k]
            if not free[c2]:
                continue
            if diagonal[k] and not (free[c + side_x[k]] and free[c + side_y[k]]):
                continue
            if turning:
                s2 = c2 * ndir + k
                g2 = g_s + costs[k] + (turn_penalty if k != d_prev else 0.0)
            else:
                s2 = c2
                g2 = g_s + costs[k]
            if closed[s2] or g2 >= g[s2]:
                continue
            g[s2] = g2
            parent[s2] = s
            push(heap, (g2 + h[c2], -g2, counter, s2))
            counter += 1
    if found < 0:
        return None
    chain = []
    s = found
    while s >= 0:
        chain.append(s // ndir)
        s = int(parent[s])
    flat = np.array(chain[::-1], dtype=np.int64)
    cells = np.stack([flat // w - 1, flat % w - 1], axis=1)
    steps = np.diff(cells, axis=0)
    length = float(np.hypot(steps[:, 0], steps[:, 1]).sum()) if len(steps) else 0.0
    return AStarResult(cells=cells, cost=float(g[found]), length=length, expanded=expanded)


def path_corners(cells: np.ndarray) -> np.ndarray:
    """The first cell, every cell where the move direction changes, and the last cell."""
    cells = np.asarray(cells).reshape(-1, 2)
    if len(cells) <= 2:
        return cells.copy()
    steps = np.diff(cells, axis=0)
    change = np.any(steps[1:] != steps[:-1], axis=1)
    keep = np.concatenate([[True], change, [True]])
    return cells[keep]


def count_turns(cells: np.ndarray) -> int:
    """Number of moves whose direction differs from the previous move's (Section (h)'s turn count)."""
    cells = np.asarray(cells).reshape(-1, 2)
    if len(cells) < 3:
        return 0
    steps = np.diff(cells, axis=0)
    return int(np.any(steps[1:] != steps[:-1], axis=1).sum())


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
            raise ValueError(f"connectivity must be 4 or 8, got {connectivity}")
        if not (cell_size > 0 and math.isfinite(cell_size)):
            raise ValueError(f"cell_size must be positive and finite, got {cell_size}")
        if turn_penalty < 0:
            raise ValueError(f"turn_penalty must be >= 0, got {turn_penalty}")
        if safety_margin is not None and not safety_margin >= 0:
            raise ValueError(f"safety_margin must be >= 0 or None, got {safety_margin}")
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
