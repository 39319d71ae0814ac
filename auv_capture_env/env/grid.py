"""Egocentric raster ("grid") observation of every AUV, batched over worlds (numpy only).

Each AUV sees a ``k x k`` raster of square cells of side ``cell_size``
centred on itself (``k`` is odd: the AUV sits in the centre cell
``(k // 2, k // 2)``). Grids come as one float32 array ``(B, N, C, k, k)``,
channels first, as CNN policies expect.

Orientation. Rows run from far to near along the grid's "up" axis and
columns from left to right, as an image is drawn (row 0 is the top row):

* ``heading_up=True`` (egocentric, the default): "up" is the AUV's heading.
  Row 0 is the row farthest ahead, row ``k - 1`` the one farthest behind;
  column 0 is farthest to the AUV's left (port), column ``k - 1`` farthest to
  its right (starboard). Cell ``(r, c)`` is centred ``(k // 2 - r) *
  cell_size`` ahead of the AUV and ``(c - k // 2) * cell_size`` to its right.
* ``heading_up=False`` (world-aligned): "up" is world +y (north) and
  "right" is world +x (east): the same as ``heading_up`` for an AUV heading
  pi/2. Cell ``(r, c)`` is centred at world offset ``((c - k // 2) *
  cell_size, (k // 2 - r) * cell_size)``.

Channels:

| Index | Name | Range | Meaning |
|---|---|---|---|
| 0 | static_obstacles | {0, 1} | 1 where the cell centre lies inside a static circle, or the wreck of a scrapped AUV (a circle of ``auv.body_radius``), inflated by half a cell diagonal |
| 1 | moving_obstacles | {0, 1} | the same rule for the moving obstacles |
| 2 | teammates | {0, 1} | 1 at the cells containing another live AUV |
| 3 | capture_point | {0, 1} | 1 at the cell containing the AUV's assigned capture point; all 0 when it has none or the point is off the grid |
| 4 | current_u | [-c, c] | current x component / ``max_speed`` at the cell centre (world frame) |
| 5 | current_v | [-c, c] | current y component / ``max_speed`` at the cell centre (world frame) |
| 6 | outside | {0, 1} | 1 where the cell centre lies outside the workspace (beyond a wall) |

``c`` is the bound of the vector observation's ``current`` field (at least
1, see :mod:`auv_capture_env.env.observations`); values beyond it are
clipped.

The obstacle rule is conservative: inflating each circle by half a cell
diagonal marks every cell the circle touches (and a few more near the rim),
so an empty obstacle cell is always free water. A cell "contains" a point
when the point lies within half a cell of its centre along both grid axes.

The current channels hold the model field
(:func:`~auv_capture_env.core.currents.current_velocity`, evaluated at every
cell centre of every AUV in one call) in world axes (u east, v north), also
when the grid turns with the heading. When the current sensor is noisy, each
AUV's grid is shifted by its own sensor error (the measured minus the true
current at its position), so the centre cell always equals the vector
observation's ``current`` reading.

Cost: only the (AUV, circle) pairs whose circle can reach the AUV's grid are
kept; each covers one run of cells (its chord) on each grid row, and the
cells of all runs, like the teammate and capture-point cells, are set with
one scatter into the output. The work grows with the number of circles near
each AUV and the cells they cover, not with ``circles * k * k``; nothing
loops over worlds, agents, obstacles or cells.
"""

from __future__ import annotations

import math

import numpy as np

from auv_capture_env.core.currents import current_velocity
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.state import WorldState
from auv_capture_env.env.observations import observation_layout

__all__ = ["GRID_CHANNELS", "GridBuilder"]

GRID_CHANNELS: tuple[str, ...] = (
    "static_obstacles",
    "moving_obstacles",
    "teammates",
    "capture_point",
    "current_u",
    "current_v",
    "outside",
)
_RASTER_CHANNELS = 4  # channels 0..3 come from the interval raster
_CURRENT_U = GRID_CHANNELS.index("current_u")
_OUTSIDE = GRID_CHANNELS.index("outside")


class GridBuilder:
    """Builds the egocentric grids ``(B, N, C, k, k)`` float32 of every AUV.

    Args:
        config: The world configuration; its ``grid`` section sets the size,
            cell size and orientation (``grid.enabled`` is not read here).

    Attributes:
        channels: Channel names, in channel order.
        shape: ``(C, k, k)``, the shape of one AUV's grid.
        low: Lower bounds ``(C, k, k)`` float32 of one AUV's grid.
        high: Upper bounds ``(C, k, k)`` float32 of one AUV's grid.
    """

    def __init__(self, config: EnvConfig) -> None:
        self.config = config
        g = config.grid
        k = g.size
        self._k, self._half, self._cell = k, k // 2, g.cell_size
        self._heading_up = g.heading_up
        self.channels = GRID_CHANNELS
        self.shape: tuple[int, int, int] = (len(GRID_CHANNELS), k, k)
        # The same bound as the vector observation's current field.
        bound = next(f.high for f in observation_layout(config) if f.name == "current")
        self._bound = bound
        low = np.zeros(self.shape, np.float32)
        high = np.ones(self.shape, np.float32)
        low[_CURRENT_U : _CURRENT_U + 2] = -bound
        high[_CURRENT_U : _CURRENT_U + 2] = bound
        self.low, self.high = low, high
        # Cell-centre offsets, once: distance ahead of each row and to the
        # right of each column (the grid's own axes), shape (k,).
        steps = np.arange(k, dtype=np.float64) - self._half
        self._ahead = -steps * g.cell_size  # row r: (half - r) * cell
        self._right = steps * g.cell_size  # column c: (c - half) * cell
        # World-aligned grids: the world offsets of every cell centre, (k, k).
        self._world_dx = np.broadcast_to(self._right[None, :], (k, k)).copy()
        self._world_dy = np.broadcast_to(self._ahead[:, None], (k, k)).copy()
        # Circles are inflated by half a cell diagonal; a wreck is a circle of the AUV's body radius.
        self._inflate = g.cell_size * math.sqrt(0.5)
        self._wreck_r = config.auv.body_radius + self._inflate
        self._noisy_current = config.sensors.current_noise_std > 0
        self._current_kind = config.current.kind
        self._inv_speed = 1.0 / config.auv.max_speed
        self._centre = self._half * k + self._half  # flat index of the centre cell
        # Objects of the raster, per world: M static circles, N AUVs (wrecks and
        # teammates), O moving circles, K capture points; the first M + N + O
        # are circles.
        m, n, o = config.static_obstacles.num_obstacles, config.auv.count, config.moving_obstacles.num_obstacles
        kp = config.capture.num_points
        self._n_circles = m + n + o
        # Channel of every circle: static and wrecks 0, moving 1.
        self._circle_channel = np.concatenate([np.zeros(m + n, np.int64), np.ones(o, np.int64)])
        self._row_ids = np.arange(k, dtype=np.float64)
        # Points: the N AUVs (teammates, channel 2), then the K capture points (channel 3).
        self._point_cols = np.concatenate([np.arange(m, m + n), np.arange(m + n + o, m + n + o + kp)])
        # First row of each point's channel map (channel * k).
        self._point_rows = np.concatenate([np.full(n, 2 * k, np.int64), np.full(kp, 3 * k, np.int64)])
        self._point_ids = np.arange(kp)
        self._not_self = ~np.eye(n, dtype=bool)  # AUV i draws every AUV but itself
        self._ahead_cells = self._ahead / g.cell_size  # row centre lines [cells ahead]
        self._cell_cache: dict[int, np.ndarray] = {}

    # ------------------------------------------------------------------ API
    def grids(self, state: WorldState, current_u: np.ndarray, current_v: np.ndarray) -> np.ndarray:
        """Grids of every AUV of every world.

        Args:
            state: World state of B worlds.
            current_u: ``(B, N)`` current x measured by each AUV at its own
                position (the vector observation's input; with a noise-free
                sensor, the true current).
            current_v: ``(B, N)`` current y measured likewise.

        Returns:
            ``(B, N, C, k, k)`` float32, every value inside ``[low, high]``.
        """
        a = state.auvs
        b, n = a.x.shape
        k = self._k
        out = np.empty((b, n, len(GRID_CHANNELS), k, k), dtype=np.float32)
        if self._heading_up:
            cos, sin = np.cos(a.heading), np.sin(a.heading)
        else:
            cos, sin = None, None
        self._raster(state, cos, sin, out)
        cx, cy = self._cell_centres(a.x, a.y, cos, sin)
        self._current_channels(state, cx, cy, current_u, current_v, out)
        w, h = self.config.workspace.width, self.config.workspace.height
        out[:, :, _OUTSIDE] = (cx < 0.0) | (cx > w) | (cy < 0.0) | (cy > h)
        return out

    # ------------------------------------------------------------ geometry
    def _cell_centres(
        self, x: np.ndarray, y: np.ndarray, cos: np.ndarray | None, sin: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """World coordinates ``(B, N, k, k)`` of every cell centre of every AUV."""
        if cos is None or sin is None:
            return x[..., None, None] + self._world_dx, y[..., None, None] + self._world_dy
        # Heading (cos, sin), right-hand side (sin, -cos): offset = ahead * heading + right * side.
        ahead, right = self._ahead, self._right
        cx = x[..., None, None] + (cos[..., None] * ahead)[..., :, None] + (sin[..., None] * right)[..., None, :]
        cy = y[..., None, None] + (sin[..., None] * ahead)[..., :, None] - (cos[..., None] * right)[..., None, :]
        return cx, cy

    def _to_grid_axes(
        self, dx: np.ndarray, dy: np.ndarray, cos: np.ndarray | None, sin: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """World offsets ``(B, N, Q)`` from each AUV to (distance ahead, distance right) on its grid."""
        if cos is None or sin is None:
            return dy, dx
        c, s = cos[..., None], sin[..., None]
        return dx * c + dy * s, dx * s - dy * c

    # -------------------------------------------------------------- raster
    def _raster(self, state: WorldState, cos: np.ndarray | None, sin: np.ndarray | None, out: np.ndarray) -> None:
        """Write channels 0..3 of ``out`` ``(B, N, C, k, k)``: 1 on covered cells, 0 elsewhere.

        Every object of a world goes through one offset and rotation: the
        static circles, the AUVs (wrecks for channel 0, teammates for channel
        2), the moving circles and the capture points (channel 3). Only the
        (AUV, circle) pairs whose circle can reach the AUV's grid go on; each
        covers one run of cells (its chord) per grid row, and every cell of
        every run, like every point's cell, is set with one scatter into the
        flat output. The work grows with the covered cells, not the grid area.
        """
        a, s, m, cap = state.auvs, state.static_obstacles, state.moving_obstacles, state.capture
        b, n = a.x.shape
        k, half, inv_cell = self._k, self._half, 1.0 / self._cell
        nc = self._n_circles
        ox = np.concatenate([s.x, a.x, m.x, cap.x], axis=1)  # (B, Q + K)
        oy = np.concatenate([s.y, a.y, m.y, cap.y], axis=1)
        ahead, right = self._to_grid_axes(ox[:, None, :] - a.x[..., None], oy[:, None, :] - a.y[..., None], cos, sin)
        ahead *= inv_cell  # in cells from here on
        right *= inv_cell
        # Flat index of cell (r, c) of channel ch of AUV (world, i): (((world * N + i) * C + ch) * k + r) * k + c.
        maps = len(GRID_CHANNELS)

        # --- circles: static obstacles and wrecks (channel 0), moving obstacles (channel 1)
        radius = np.concatenate(
            [s.radius + self._inflate, np.where(a.alive, -np.inf, self._wreck_r), m.radius + self._inflate], axis=1
        )
        radius *= inv_cell  # (B, Q) [cells]; a live AUV is no circle (-inf reaches nothing)
        reach = (radius + half)[:, None, :]
        near = (np.abs(ahead[..., :nc]) <= reach) & (np.abs(right[..., :nc]) <= reach)  # (B, N, Q)
        wb, wi, wq = np.nonzero(near)
        r_n = radius[wb, wq]
        d = self._ahead_cells - ahead[wb, wi, wq][:, None]  # (P, k): row centre line minus circle centre
        w2 = (r_n * r_n)[:, None] - d * d  # squared half-chord [cells^2]
        chord = np.sqrt(np.maximum(w2, 0.0))
        u = (right[wb, wi, wq] + half)[:, None]  # column of the circle centre
        lo = np.maximum(np.ceil(u - chord), 0.0)
        hi = np.minimum(np.floor(u + chord), k - 1.0)
        on = (w2 >= 0.0) & (lo <= hi)
        row0 = ((((wb * n + wi) * maps + self._circle_channel[wq]) * k)[:, None] + self._row_ids) * k  # (P, k)
        first = (row0 + lo)[on].astype(np.int64)  # first cell of each run
        length = (hi - lo)[on].astype(np.int64) + 1
        # Cells of every run: first + 0, 1, ..., length - 1, without a loop over runs.
        ends = np.cumsum(length)
        cells = np.repeat(first - (ends - length), length) + np.arange(ends[-1] if ends.size else 0)

        # --- points: other live AUVs (channel 2), the assigned capture point (channel 3)
        cols = self._point_cols
        pr = np.floor(0.5 - ahead[..., cols])  # (B, N, N + K) row offset from the centre row (ahead is up)
        pc = np.floor(right[..., cols] + 0.5)  # column offset from the centre column
        shown = np.concatenate(
            [a.alive[:, None, :] & self._not_self, cap.assignment[..., None] == self._point_ids], axis=2
        )
        p_on = shown & (np.maximum(np.abs(pr), np.abs(pc)) <= half)
        points = (pr * k + pc + self._point_cells(b))[p_on].astype(np.int64)

        out[:, :, :_RASTER_CHANNELS] = 0.0
        flat = out.reshape(-1)  # a view: out is contiguous
        flat[cells] = 1.0
        flat[points] = 1.0

    def _point_cells(self, b: int) -> np.ndarray:
        """Flat output index ``(B, N, N + K)`` of the centre cell of every point's channel, as exact floats.

        Built once per batch size.
        """
        cells = self._cell_cache.get(b)
        if cells is None:
            k, n, half = self._k, self.config.auv.count, self._half
            first = (np.arange(b * n, dtype=np.float64) * (len(GRID_CHANNELS) * k * k)).reshape(b, n, 1)
            cells = first + (self._point_rows + half) * k + half
            self._cell_cache[b] = cells
        return cells

    # ------------------------------------------------------------- current
    def _current_channels(
        self,
        state: WorldState,
        cx: np.ndarray,
        cy: np.ndarray,
        current_u: np.ndarray,
        current_v: np.ndarray,
        out: np.ndarray,
    ) -> None:
        """Write channels 4 and 5: the current at every cell centre / max_speed, clipped."""
        b, n, k = cx.shape[0], cx.shape[1], self._k
        if self._current_kind == "none" and not self._noisy_current:
            out[:, :, _CURRENT_U : _CURRENT_U + 2] = 0.0
            return
        cfg = self.config
        u, v = current_velocity(
            cfg.current, cfg.workspace, state.current_field, cx.reshape(b, -1), cy.reshape(b, -1), state.t
        )
        u = u.reshape(b, n, k * k)
        v = v.reshape(b, n, k * k)
        if self._noisy_current:
            # The AUV's sensor error, measured minus true at its own position (the centre cell).
            u = u + (current_u - u[..., self._centre])[..., None]
            v = v + (current_v - v[..., self._centre])[..., None]
        cur = out.reshape(b, n, out.shape[2], k * k)[:, :, _CURRENT_U : _CURRENT_U + 2]  # a view of out
        np.multiply(u, self._inv_speed, out=cur[:, :, 0])
        np.multiply(v, self._inv_speed, out=cur[:, :, 1])
        np.minimum(cur, self._bound, out=cur)
        np.maximum(cur, -self._bound, out=cur)
