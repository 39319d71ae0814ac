"""Grid A* search for the A* baseline: an occupancy raster of inflated circles, A*, path reduction.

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

The path follower that flies these paths is
:class:`~auv_capture_env.policies.astar.AStarPolicy`.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["AStarResult", "OccupancyGrid", "astar", "count_turns", "occupancy_grid", "path_corners"]

# Moves as (dx, dy) in cell units; the order is the tie-breaking move order.
_MOVES_4 = ((1, 0), (0, 1), (-1, 0), (0, -1))
_MOVES_8 = (*_MOVES_4, (1, 1), (-1, 1), (-1, -1), (1, -1))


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
            from scipy import ndimage  # here, not at the top: importing scipy.ndimage takes about 0.3 s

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
