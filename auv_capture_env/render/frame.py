"""RGB frames of one world, drawn with matplotlib's Agg canvas (no window, no pyplot state).

:class:`FrameRenderer` turns a :class:`~auv_capture_env.core.state.WorldState`
into an ``(H, W, 3)`` uint8 image. The frame is wider than tall: the
workspace fills a square on the left; a legend and a zoom inset of the target
neighbourhood sit in a panel on the right, outside the workspace, so they
never hide the scene.

What a frame shows:

* the workspace (light blue) and the current as a light quiver field, with
  the current at each live AUV as a dark arrow from its centre (both on the
  same scale, so their lengths compare);
* static obstacles (grey discs) and a faint dashed ring at ``radius +
  influence_margin`` around each; the margin defaults to the AUVs' minimum
  turning radius ``auv.turn_radius`` (the paper's R, which is also its
  capture radius): roughly the room an AUV needs to swerve away;
* moving obstacles (orange discs) with their last ``trail_length``
  positions and an arrow along their direction of motion;
* the target (red star), the capture circle of radius ``capture.radius``,
  and the capture points (green squares, filled when occupied, hollow
  otherwise; the zoom inset also rings each point at the occupancy distance
  ``D_min``);
* every AUV as a dart along its heading, labelled with its agent id
  (``auv_0`` ...), its trajectory so far and its sonar cone (a translucent
  wedge of half-angle ``sensors.half_angle`` and radius
  ``sensors.sonar_range``); scrapped AUVs are grey with a black cross;
* the title: step ``t / max_steps``, occupied points ``k / K``, live AUVs,
  the current kind and the status (``running``, ``captured``, ``failed``:
  fewer live AUVs than points, ``time up``).

Trajectories and trails are kept by the renderer from the states it is
given (:meth:`FrameRenderer.render` or :meth:`FrameRenderer.record`), per
world; they restart when ``t`` is 0 or goes back (a new episode). Only the
states passed in are remembered: call :meth:`FrameRenderer.record` on steps
that are not drawn to keep a full trajectory.

Overlays
--------
``render(..., overlays=[...])`` draws extra plain data over the scene, in
both the main view and the zoom inset: the hook for planners. Their schema
and validation are in :mod:`auv_capture_env.render.overlays` (no
matplotlib); the colours and the layout in :mod:`auv_capture_env.render.style`;
the remembered trajectories in :mod:`auv_capture_env.render.history`. This
module does the drawing, importing matplotlib when a renderer is built.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from auv_capture_env.core.agents import agent_name
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.state import WorldState
from auv_capture_env.render import style
from auv_capture_env.render.history import TrajectoryHistory
from auv_capture_env.render.overlays import OVERLAY_KINDS, validate_overlays
from auv_capture_env.render.style import auv_colour

__all__ = ["OVERLAY_KINDS", "FrameRenderer", "auv_colour", "validate_overlays"]


class FrameRenderer:
    """Draws one world of a state as an RGB frame (see the module docstring for what it shows).

    Args:
        config: World configuration.
        size_px: Frame height in pixels (an odd value is rounded up: both
            sides are even, so frames encode as H.264 video); the width
            follows from the layout, about 1.5 times the height for a square
            workspace.
        influence_margin: Gap between a static obstacle and its faint
            influence ring; ``None`` for ``config.auv.turn_radius``.
        trail_length: Number of past positions drawn behind each moving
            obstacle (the current one included); ``None`` keeps them all.
        inset: Draw the zoom inset of the target neighbourhood (about
            ``3 * capture.radius`` around the target).
        legend: Draw the legend.

    Attributes:
        shape: ``(H, W, 3)`` of every frame.

    Raises:
        ValueError: A size below 64 pixels, a negative margin or a trail
            length below 1.
    """

    def __init__(
        self,
        config: EnvConfig,
        size_px: int = 600,
        *,
        influence_margin: float | None = None,
        trail_length: int | None = 8,
        inset: bool = True,
        legend: bool = True,
    ) -> None:
        try:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure
        except ImportError as exc:  # pragma: no cover - matplotlib is a core dependency
            raise ImportError("rendering needs matplotlib: pip install matplotlib") from exc
        if isinstance(size_px, bool) or not isinstance(size_px, (int, np.integer)) or size_px < 64:
            raise ValueError(f"size_px must be an int >= 64, got {size_px!r}")
        margin = config.auv.turn_radius if influence_margin is None else float(influence_margin)
        if not math.isfinite(margin) or margin < 0:
            raise ValueError(f"influence_margin must be finite and >= 0, got {influence_margin!r}")
        if trail_length is not None and trail_length < 1:
            raise ValueError(f"trail_length must be >= 1 or None, got {trail_length!r}")
        self.config = config
        self.influence_margin = margin
        self.trail_length = trail_length
        self.inset = inset
        self.legend = legend

        w, h = config.workspace.width, config.workspace.height
        self._main_w = float(np.clip(style.MAIN_HEIGHT * w / h, 0.45, 1.8))  # in frame heights
        panel = style.PANEL if (inset or legend) else 0.0
        height = int(size_px) + int(size_px) % 2
        width = round(height * (style.LEFT + self._main_w + (style.GAP + panel if panel else 0.0) + style.RIGHT))
        width += width % 2
        self.shape = (height, width, 3)
        # A figure 6 inches tall at every size: fonts and line widths scale with the frame.
        dpi = height / 6.0
        self._fig = Figure(figsize=((width + 0.25) / dpi, (height + 0.25) / dpi), dpi=dpi)
        self._canvas = FigureCanvasAgg(self._fig)
        self._history = TrajectoryHistory()
        self._axes: tuple[Any, Any] | None = None
        self._layout_key: tuple[Any, ...] | None = None
        self._layout_version = 0
        self._background: Any = None
        self._background_key: tuple[Any, ...] | None = None
        self._static: set[int] = set()
        self._title_text: Any = None

    # ------------------------------------------------------------ history
    def record(self, state: WorldState, world: int = 0) -> None:
        """Remember the positions of world ``world`` without drawing.

        A state at ``t == 0``, or with ``t`` below the last one seen, starts a
        new episode (the trajectories restart); a state at the same ``t`` as
        the last one replaces it.
        """
        self._history.record(state, world, self.trail_length)

    def trajectory(self, world: int = 0) -> np.ndarray:
        """AUV positions remembered for world ``world``: ``(T, N, 2)`` (``T = 0`` before any state)."""
        return self._history.trajectory(world)

    def moving_trail(self, world: int = 0) -> np.ndarray:
        """Moving obstacle positions remembered for world ``world``: ``(T, O, 2)``, ``T <= trail_length``."""
        return self._history.moving_trail(world)

    def reset(self) -> None:
        """Forget every trajectory and trail."""
        self._history.clear()

    # ------------------------------------------------------------- render
    def render(
        self,
        state: WorldState,
        world: int = 0,
        overlays: Sequence[Mapping[str, Any]] | None = None,
        title: str | None = None,
    ) -> np.ndarray:
        """Record world ``world`` of ``state`` and draw it.

        Args:
            state: The state (any batch size).
            world: Index of the world to draw.
            overlays: Extra plain data to draw (see :mod:`auv_capture_env.render.overlays`).
            title: An extra first line above the status title.

        Returns:
            The frame, ``(H, W, 3)`` uint8, ``H, W = self.shape[:2]``.

        Raises:
            ValueError: A malformed overlay (checked before anything is drawn).
            IndexError: ``world`` is not a world of ``state``.
        """
        from matplotlib.patches import Rectangle

        if not 0 <= world < state.t.shape[0]:
            raise IndexError(f"world {world} out of range for a batch of {state.t.shape[0]}")
        checked = validate_overlays(overlays)
        self.record(state, world)
        trajectory = self._history.trajectory(world)
        trail = self._history.moving_trail(world)

        cfg = self.config
        n_static, n_moving = state.static_obstacles.x.shape[1], state.moving_obstacles.x.shape[1]
        main_ax, inset_ax = self._layout(checked, n_static, n_moving)
        tx, ty = float(state.target.x[world]), float(state.target.y[world])
        half = 3.0 * cfg.capture.radius
        main_view = (0.0, cfg.workspace.width, 0.0, cfg.workspace.height)
        inset_view = (tx - half, tx + half, ty - half, ty + half)
        views = ((main_ax, main_view), (inset_ax, inset_view))

        # The background (legend, axes, ticks, static obstacles, a steady current) is drawn once and
        # blitted; only the moving parts are drawn on it each frame.
        s = state.static_obstacles
        key = (
            self._layout_version,
            inset_view,
            s.x[world].tobytes(),
            s.y[world].tobytes(),
            s.radius[world].tobytes(),
            tuple((k, v[world].tobytes()) for k, v in sorted(state.current_field.items())),
        )
        if key != self._background_key:
            for ax in (main_ax, inset_ax):
                if ax is not None:
                    for artist in [*ax.patches, *ax.lines, *ax.collections, *ax.texts]:
                        artist.remove()
            for ax, view in views:
                if ax is not None:
                    self._draw_static(ax, state, world, view)
            self._title_text.set_text("")
            spines = [sp for ax in (main_ax, inset_ax) if ax is not None for sp in ax.spines.values()]
            for spine in spines:  # drawn with the moving parts, in zorder, as a full draw would
                spine.set_visible(False)
            self._canvas.draw()
            for spine in spines:
                spine.set_visible(True)
            self._background = self._canvas.copy_from_bbox(self._fig.bbox)
            self._background_key = key
            self._static = {id(a) for ax in (main_ax, inset_ax) if ax is not None for a in ax.get_children()}
        else:
            for ax in (main_ax, inset_ax):
                if ax is not None:
                    for artist in [*ax.patches, *ax.lines, *ax.collections, *ax.texts]:
                        if id(artist) not in self._static:
                            artist.remove()
            self._canvas.restore_region(self._background)

        self._draw_scene(main_ax, state, world, trajectory, trail, checked, main_view, main=True)
        if inset_ax is not None:
            self._draw_scene(inset_ax, state, world, trajectory, trail, checked, inset_view, main=False)
            main_ax.add_artist(
                Rectangle(
                    (tx - half, ty - half),
                    2 * half,
                    2 * half,
                    fill=False,
                    ls="--",
                    lw=0.7,
                    edgecolor="#444444",
                    zorder=9,
                )
            )
        for ax in (main_ax, inset_ax):
            if ax is not None:
                moving = [a for a in ax.get_children() if id(a) not in self._static]
                moving += list(ax.spines.values())  # not in the background: they cover what passes under them
                for artist in sorted(moving, key=lambda a: a.get_zorder()):
                    ax.draw_artist(artist)
        self._title_text.set_text(self._title(state, world, title))
        self._fig.draw_artist(self._title_text)

        height, width = self.shape[:2]
        rgba = np.asarray(self._canvas.buffer_rgba())
        frame = rgba[:height, :width, :3]
        if frame.shape != self.shape:  # pragma: no cover - guards against rounding in the canvas size
            frame = np.pad(frame, ((0, height - frame.shape[0]), (0, width - frame.shape[1]), (0, 0)), mode="edge")
        return np.ascontiguousarray(frame)

    def close(self) -> None:
        """Drop the figure's contents and every trajectory (the renderer stays usable)."""
        self._fig.clear()
        self._axes = self._layout_key = self._background = self._background_key = None
        self._static = set()
        self._history.clear()

    # ------------------------------------------------------------ helpers
    def _layout(self, overlays: list[dict[str, Any]], n_static: int, n_moving: int) -> tuple[Any, Any]:
        """The main and inset axes, built anew only when the legend changes (or on the first frame)."""
        handles = self._legend_handles(overlays, n_static, n_moving) if self.legend else []
        key = tuple(
            (h.get_label(), str(h.get_color() if hasattr(h, "get_color") else h.get_facecolor())) for h in handles
        )
        if self._axes is not None and key == self._layout_key:
            return self._axes
        fig = self._fig
        fig.clear()
        height, width = self.shape[:2]
        fx = height / width  # one frame height as a fraction of the width
        main_ax = fig.add_axes((style.LEFT * fx, style.BOTTOM, self._main_w * fx, style.MAIN_HEIGHT))
        main_ax.set_xlim(0.0, self.config.workspace.width)
        main_ax.set_ylim(0.0, self.config.workspace.height)
        main_ax.set_aspect("equal", adjustable="box")
        main_ax.apply_aspect()
        top = main_ax.get_position()
        self._title_text = fig.text(top.x0, top.y1 + 0.012, "", ha="left", va="bottom", fontsize=8.5)
        panel_x = (style.LEFT + self._main_w + style.GAP) * fx
        legend_bottom = style.BOTTOM + style.MAIN_HEIGHT
        if handles:
            leg = fig.legend(
                handles=handles,
                loc="upper left",
                bbox_to_anchor=(panel_x, style.BOTTOM + style.MAIN_HEIGHT),
                fontsize=6.5,
                frameon=True,
                framealpha=1.0,
                borderaxespad=0.0,
                handlelength=1.8,
                labelspacing=0.45,
                ncols=2 if len(handles) > 18 else 1,
            )
            legend_bottom = leg.get_window_extent(self._canvas.get_renderer()).y0 / height
        inset_ax = None
        # Under the legend, as large as the panel allows (its title needs a little room above).
        side = min(style.PANEL - 0.02, legend_bottom - 0.055 - style.BOTTOM)
        if self.inset and side > 0.12:
            inset_ax = fig.add_axes((panel_x + 0.01 * fx, legend_bottom - 0.055 - side, side * fx, side))
            half = 3.0 * self.config.capture.radius
            inset_ax.set_title(f"target zoom (±3R = ±{half:g})", fontsize=6.5, pad=4)
            for spine in inset_ax.spines.values():
                spine.set_edgecolor("#444444")
        for ax, main in ((main_ax, True), (inset_ax, False)):
            if ax is not None:
                ax.set_aspect("equal", adjustable="box")
                ax.set_facecolor(style.WATER)
                ax.tick_params(labelsize=6.5 if main else 5.5, length=2, pad=1.5)
        self._axes = (main_ax, inset_ax)
        self._layout_key = key
        self._layout_version += 1
        return self._axes

    def _title(self, state: WorldState, world: int, extra: str | None) -> str:
        cfg = self.config
        cap, a = state.capture, state.auvs
        t = int(state.t[world])
        k, n_points = int(cap.occupied[world].sum()), cap.x.shape[1]
        live, n = int(a.alive[world].sum()), a.x.shape[1]
        if k == n_points:
            status = "captured"
        elif live < n_points:
            status = "failed"
        elif t >= cfg.max_steps:
            status = "time up"
        else:
            status = "running"
        line = (
            f"t = {t}/{cfg.max_steps}    occupied {k}/{n_points}    live AUVs {live}/{n}"
            f"    current: {cfg.current.kind}    [{status}]"
        )
        return f"{extra}\n{line}" if extra else line

    def _current_scale(self) -> float:
        """Quiver scale (current units per workspace unit of arrow) shared by the field and the AUV arrows."""
        from auv_capture_env.core.currents import max_current_speed

        vmax = max(max_current_speed(self.config.current), 1e-9)
        cell = max(self.config.workspace.width, self.config.workspace.height) / 13
        return vmax / (0.85 * cell)

    def _current(self, state: WorldState, world: int, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        from auv_capture_env.core.currents import current_velocity

        cfg = self.config
        u, v = current_velocity(
            cfg.current,
            cfg.workspace,
            {k: val[world : world + 1] for k, val in state.current_field.items()},
            np.asarray(x, dtype=np.float64).reshape(1, -1),
            np.asarray(y, dtype=np.float64).reshape(1, -1),
            state.t[world : world + 1],
        )
        return u[0], v[0]

    def _draw_static(self, ax: Any, state: WorldState, world: int, view: tuple[float, float, float, float]) -> None:
        """The parts that stay put during an episode: the view, a steady current field, static obstacles.

        Under a time-varying current the field arrows change every frame and must stay below the
        obstacles, so the main view then draws its obstacles with the moving parts instead.
        """
        x0, x1, y0, y1 = view
        if ax.get_xlim() != (x0, x1) or ax.get_ylim() != (y0, y1):
            ax.set_xlim(x0, x1)
            ax.set_ylim(y0, y1)
        main = self._axes is not None and ax is self._axes[0]
        steady = self.config.current.kind in style.STEADY_CURRENTS
        if main and steady and self.config.current.kind != "none":
            self._draw_current_field(ax, state, world)
        if steady or not main:
            self._draw_static_obstacles(ax, state, world)

    def _draw_static_obstacles(self, ax: Any, state: WorldState, world: int) -> None:
        from matplotlib.collections import PatchCollection
        from matplotlib.patches import Circle

        # Static obstacles and their influence rings.
        s = state.static_obstacles
        sx, sy, sr = s.x[world], s.y[world], s.radius[world]
        if sx.size:
            discs = [Circle((x, y), r) for x, y, r in zip(sx, sy, sr, strict=True)]
            ax.add_collection(PatchCollection(discs, facecolor=style.STATIC, edgecolor="none", zorder=2), autolim=False)
            rings = [Circle((x, y), r + self.influence_margin) for x, y, r in zip(sx, sy, sr, strict=True)]
            ax.add_collection(
                PatchCollection(
                    rings,
                    facecolor="none",
                    edgecolor=style.STATIC,
                    alpha=0.35,
                    linewidth=0.6,
                    linestyle=(0, (3, 2)),
                    zorder=2,
                ),
                autolim=False,
            )

    def _draw_current_field(self, ax: Any, state: WorldState, world: int) -> None:
        cfg = self.config
        w, h = cfg.workspace.width, cfg.workspace.height
        step = max(w, h) / 13
        gx, gy = np.meshgrid(np.arange(step / 2, w, step), np.arange(step / 2, h, step))
        u, v = self._current(state, world, gx, gy)
        ax.quiver(
            gx.ravel(),
            gy.ravel(),
            u,
            v,
            color=style.FIELD,
            angles="xy",
            scale_units="xy",
            scale=self._current_scale(),
            width=0.0028,
            headwidth=4,
            pivot="mid",
            zorder=1,
        )

    def _draw_scene(
        self,
        ax: Any,
        state: WorldState,
        world: int,
        trajectory: np.ndarray,
        trail: np.ndarray,
        overlays: list[dict[str, Any]],
        view: tuple[float, float, float, float],
        main: bool,
    ) -> None:
        """The parts that change every step (drawn over :meth:`_draw_static`), in drawing order."""
        cfg = self.config
        x0, x1 = view[:2]
        ax.apply_aspect()
        # Glyphs (darts, arrows) keep one size in pixels in every view: about 2.7 % of the frame height.
        glyph = 0.027 * self.shape[0] * (x1 - x0) / max(ax.bbox.width, 1.0)
        ms = 1.0 if main else 1.5  # marker scale
        scale = self._current_scale()
        if main and cfg.current.kind not in style.STEADY_CURRENTS:
            self._draw_current_field(ax, state, world)
            self._draw_static_obstacles(ax, state, world)
        self._draw_moving_obstacles(ax, state, world, trail, glyph, ms, main)
        target = self._draw_capture(ax, state, world, ms, main)
        self._draw_auvs(ax, state, world, trajectory, view, target, glyph, ms, scale, main)
        for ov in overlays:
            self._draw_overlay(ax, ov, main)

    def _draw_moving_obstacles(
        self, ax: Any, state: WorldState, world: int, trail: np.ndarray, glyph: float, ms: float, main: bool
    ) -> None:
        """Moving obstacles: trail, disc, arrow along the motion."""
        from matplotlib.patches import Circle, FancyArrowPatch

        m = state.moving_obstacles
        for j in range(m.x.shape[1]):
            if trail.shape[0] > 1:
                # A long (full-episode) trail is a faint line; dots mark the last few steps only.
                recent = trail[-style.TRAIL_DOTS - 1 : -1, j]
                ax.plot(
                    trail[:, j, 0],
                    trail[:, j, 1],
                    color=style.MOVING_EDGE,
                    lw=0.8 if main else 1.0,
                    zorder=2,
                    alpha=0.6 if trail.shape[0] <= style.TRAIL_DOTS + 1 else 0.35,
                )
                ax.scatter(
                    recent[:, 0],
                    recent[:, 1],
                    s=(4 if main else 7),
                    color=style.MOVING_EDGE,
                    alpha=np.linspace(0.15, 0.7, recent.shape[0]),
                    zorder=2,
                    linewidths=0,
                )
            x, y, r = float(m.x[world, j]), float(m.y[world, j]), float(m.radius[world, j])
            ax.add_artist(
                Circle((x, y), r, facecolor=style.MOVING, edgecolor=style.MOVING_EDGE, lw=0.8, alpha=0.9, zorder=3)
            )
            vx, vy = float(m.vx[world, j]), float(m.vy[world, j])
            if math.hypot(vx, vy) < 1e-9:
                vx, vy = math.cos(float(m.heading[world, j])), math.sin(float(m.heading[world, j]))
            norm = math.hypot(vx, vy)
            ux, uy = vx / norm, vy / norm
            tip = (x + ux * (r + 1.4 * glyph), y + uy * (r + 1.4 * glyph))
            ax.add_artist(
                FancyArrowPatch(
                    (x, y),
                    tip,
                    arrowstyle="-|>",
                    mutation_scale=7 * ms,
                    lw=1.0,
                    color=style.MOVING_EDGE,
                    zorder=4,
                    shrinkA=0,
                    shrinkB=0,
                )
            )

    def _draw_capture(self, ax: Any, state: WorldState, world: int, ms: float, main: bool) -> tuple[float, float]:
        """Target, capture circle and points; the target's position."""
        from matplotlib.patches import Circle

        cfg = self.config
        cap = state.capture
        tx, ty = float(state.target.x[world]), float(state.target.y[world])
        ax.add_artist(Circle((tx, ty), cfg.capture.radius, fill=False, ls=":", lw=0.8, color="#444444", zorder=3))
        for k in range(cap.x.shape[1]):
            px, py = float(cap.x[world, k]), float(cap.y[world, k])
            occupied = bool(cap.occupied[world, k])
            if not main:  # the occupancy disc of radius D_min, shaded once occupied
                ax.add_artist(
                    Circle(
                        (px, py),
                        cfg.capture.occupy_distance,
                        facecolor=style.CAPTURE,
                        alpha=0.25 if occupied else 0.0,
                        zorder=3,
                    )
                )
                ax.add_artist(
                    Circle(
                        (px, py),
                        cfg.capture.occupy_distance,
                        fill=False,
                        ls="--",
                        lw=0.6,
                        color=style.CAPTURE,
                        alpha=0.7,
                        zorder=3,
                    )
                )
            # Above the darts: an AUV sitting on its point must not hide it.
            ax.plot(
                px,
                py,
                marker="s",
                ms=(4.5 if main else 6),
                mew=1.1,
                color=style.CAPTURE if occupied else "white",
                mec=style.CAPTURE if main else "#1d6b1d",
                zorder=9,
                ls="none",
                alpha=0.95,
            )
        ax.plot(tx, ty, marker="*", ms=12 * ms, color=style.TARGET, mec="white", mew=0.6, zorder=6, ls="none")
        return tx, ty

    def _draw_auvs(
        self,
        ax: Any,
        state: WorldState,
        world: int,
        trajectory: np.ndarray,
        view: tuple[float, float, float, float],
        target: tuple[float, float],
        glyph: float,
        ms: float,
        scale: float,
        main: bool,
    ) -> None:
        """AUVs: sonar cone, trajectory, dart, current arrow, label."""
        from matplotlib.patches import Polygon, Wedge

        cfg = self.config
        x0, x1, y0, y1 = view
        a = state.auvs
        n = a.x.shape[1]
        ax_, ay_ = a.x[world], a.y[world]
        alive = a.alive[world]
        if main and cfg.current.kind != "none" and alive.any():
            u, v = self._current(state, world, ax_[alive], ay_[alive])
            ax.quiver(
                ax_[alive],
                ay_[alive],
                u,
                v,
                color=style.CURRENT_AT_AUV,
                angles="xy",
                scale_units="xy",
                scale=scale,
                width=0.004,
                headwidth=3.5,
                headlength=4,
                zorder=8,
            )
        half = math.degrees(cfg.sensors.half_angle)
        size = glyph if main else 1.1 * glyph
        labelled: list[tuple[float, float, int, bool]] = []
        for i in range(n):
            colour = style.auv_colour(i)
            x, y, psi = float(ax_[i]), float(ay_[i]), float(a.heading[world, i])
            is_alive = bool(alive[i])
            if main and is_alive:
                deg = math.degrees(psi)
                ax.add_artist(
                    Wedge(
                        (x, y),
                        cfg.sensors.sonar_range,
                        deg - half,
                        deg + half,
                        facecolor=colour,
                        alpha=0.08,
                        edgecolor="none",
                        zorder=2.2,
                    )
                )
                ax.add_artist(
                    Wedge(
                        (x, y),
                        cfg.sensors.sonar_range,
                        deg - half,
                        deg + half,
                        fill=False,
                        edgecolor=colour,
                        alpha=0.3,
                        lw=0.5,
                        zorder=2.2,
                    )
                )
            if trajectory.shape[0] > 1:
                ax.plot(
                    trajectory[:, i, 0],
                    trajectory[:, i, 1],
                    color=colour,
                    lw=1.1 if main else 1.4,
                    alpha=0.9 if is_alive else 0.55,
                    zorder=4,
                    solid_capstyle="round",
                )
            if main and trajectory.shape[0] > 1:  # where the AUV started
                start = trajectory[0, i]
                ax.plot(start[0], start[1], marker="o", ms=4, mfc="white", mec=colour, mew=1.1, zorder=4, ls="none")
            ux, uy = math.cos(psi), math.sin(psi)
            dart = [
                (x + size * ux, y + size * uy),
                (x - 0.6 * size * ux - 0.5 * size * uy, y - 0.6 * size * uy + 0.5 * size * ux),
                (x - 0.3 * size * ux, y - 0.3 * size * uy),
                (x - 0.6 * size * ux + 0.5 * size * uy, y - 0.6 * size * uy - 0.5 * size * ux),
            ]
            ax.add_artist(
                Polygon(
                    dart,
                    closed=True,
                    facecolor=colour if is_alive else style.SCRAPPED,
                    edgecolor="white",
                    lw=0.5,
                    zorder=8.5,
                )
            )
            if not is_alive:
                ax.plot(x, y, marker="x", ms=9 * ms, color="black", mew=1.8, zorder=9, ls="none")
            if x0 <= x <= x1 and y0 <= y <= y1:
                labelled.append((x, y, i, is_alive))
        self._label_auvs(ax, labelled, target, main)

    @staticmethod
    def _label_auvs(
        ax: Any,
        labelled: list[tuple[float, float, int, bool]],
        target: tuple[float, float],
        main: bool,
    ) -> None:
        """Write ``auv_i`` beside each AUV: away from the target and the axes edges, never on another label."""
        from matplotlib import patheffects

        halo = [patheffects.withStroke(linewidth=2.2, foreground="white")]
        fontsize = 6.5 if main else 6.0
        ax.apply_aspect()  # so that transData maps to the pixels the axes will have
        to_px = ax.transData.transform
        frame = ax.bbox
        pt = ax.figure.dpi / 72.0
        placed: list[tuple[float, float, float, float]] = []  # label boxes (left, bottom, right, top) in pixels
        for x, y, i, is_alive in labelled:
            text = agent_name(i) if is_alive else f"{agent_name(i)} (scrapped)"
            width, height = 0.58 * fontsize * len(text) * pt, 1.2 * fontsize * pt
            px, py = to_px((x, y))
            # Pushed away from the target, so AUVs around the capture circle get labels on their outside.
            dx, dy = x - target[0], y - target[1]
            d = math.hypot(dx, dy)
            ox, oy = (dx / d, dy / d) if d > 1e-9 else (0.7, 0.7)
            # Kept inside the axes.
            if ox > -0.3 and px + width + 12 * pt > frame.x1:
                ox = -max(abs(ox), 0.5)
            elif ox <= -0.3 and px - width - 12 * pt < frame.x0:
                ox = max(abs(ox), 0.5)
            if py + 2 * height > frame.y1:
                oy = -max(abs(oy), 0.5)
            elif py - 2 * height < frame.y0:
                oy = max(abs(oy), 0.5)
            ha = "left" if ox >= -0.3 else "right"
            va = "bottom" if oy >= 0 else "top"
            off_x, off_y = 9.0 * ox, 9.0 * oy
            for _ in range(12):  # step away, one line at a time, from labels already written
                left = px + off_x * pt - (width if ha == "right" else 0.0)
                bottom = py + off_y * pt - (height if va == "top" else 0.0)
                box = (left, bottom, left + width, bottom + height)
                if not any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3] for b in placed):
                    break
                off_y += (1.0 if oy >= 0 else -1.0) * 1.15 * fontsize
            placed.append(box)
            ax.annotate(
                text,
                (x, y),
                xytext=(off_x, off_y),
                textcoords="offset points",
                ha=ha,
                va=va,
                fontsize=fontsize,
                color=style.auv_colour(i) if is_alive else "black",
                path_effects=halo,
                zorder=10,
                clip_on=True,
            )

    def _draw_overlay(self, ax: Any, ov: dict[str, Any], main: bool) -> None:
        from matplotlib import patheffects
        from matplotlib.patches import Circle, Ellipse

        kind = ov["kind"]
        colour = ov.get("color")
        if colour is None:
            colour = style.auv_colour(ov["agent"]) if ov.get("agent") is not None else "black"
        alpha = ov.get("alpha")
        ls = ov.get("linestyle", "-")
        lw = ov.get("linewidth", 1.2)
        label = ov.get("label") if main else None
        if kind == "points":
            ax.plot(
                ov["xy"][:, 0],
                ov["xy"][:, 1],
                ls="none",
                marker=ov.get("marker", "o"),
                ms=4,
                color=colour,
                alpha=alpha,
                mew=lw,
                zorder=11,
                label=label,
            )
        elif kind == "polyline":
            ax.plot(
                ov["xy"][:, 0],
                ov["xy"][:, 1],
                ls=ls,
                marker=ov.get("marker", ""),
                ms=3,
                lw=lw,
                color=colour,
                alpha=alpha,
                zorder=11,
                label=label,
            )
        elif kind in ("ellipse", "circle"):
            fill = bool(ov.get("fill", False))
            common = {
                "facecolor": colour if fill else "none",
                "edgecolor": colour,
                "alpha": alpha,
                "ls": ls,
                "lw": lw,
                "zorder": 11,
                "label": label,
            }
            if kind == "ellipse":
                patch = Ellipse(
                    tuple(ov["center"]), ov["width"], ov["height"], angle=float(ov.get("angle_deg", 0.0)), **common
                )
            else:
                patch = Circle(tuple(ov["center"]), ov["radius"], **common)
            ax.add_artist(patch)
        else:  # text
            ax.text(
                ov["xy"][0],
                ov["xy"][1],
                ov["text"],
                color=colour,
                alpha=alpha,
                zorder=12,
                fontsize=ov.get("fontsize", 7 if main else 6),
                clip_on=True,
                path_effects=[patheffects.withStroke(linewidth=2, foreground="white")],
            )

    def _legend_handles(self, overlays: list[dict[str, Any]], n_static: int, n_moving: int) -> list[Any]:
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch

        cfg = self.config
        sensors = cfg.sensors
        handles: list[Any] = [
            Line2D([], [], color=style.auv_colour(0), marker=(3, 0, -90), ms=7, lw=1.1, label="AUV + trajectory"),
            Patch(
                facecolor=style.auv_colour(0),
                alpha=0.2,
                edgecolor=style.auv_colour(0),
                label=f"sonar cone ±{math.degrees(sensors.half_angle):.0f}°, {sensors.sonar_range:g}",
            ),
            Line2D(
                [], [], color="white", mec=style.auv_colour(0), mew=1.1, marker="o", ms=4, ls="none", label="AUV start"
            ),
            Line2D([], [], color=style.SCRAPPED, marker="X", mec="black", ms=7, ls="none", label="scrapped AUV"),
            Line2D([], [], color=style.TARGET, marker="*", ms=10, ls="none", label="target"),
            Line2D([], [], color=style.CAPTURE, marker="s", ms=5, ls="none", label="capture point, occupied"),
            Line2D(
                [],
                [],
                color="white",
                mec=style.CAPTURE,
                mew=1.2,
                marker="s",
                ms=5,
                ls="none",
                label="capture point, free",
            ),
            Line2D([], [], color="#444444", ls=":", lw=0.8, label=f"capture circle R = {cfg.capture.radius:g}"),
        ]
        if n_static:
            handles += [
                Line2D([], [], color=style.STATIC, marker="o", ms=7, ls="none", label="static obstacle"),
                Line2D(
                    [],
                    [],
                    color=style.STATIC,
                    alpha=0.5,
                    lw=0.6,
                    ls=(0, (3, 2)),
                    label=f"influence ring (+{self.influence_margin:g})",
                ),
            ]
        if n_moving:
            handles.append(
                Line2D(
                    [],
                    [],
                    color=style.MOVING_EDGE,
                    mfc=style.MOVING,
                    marker="o",
                    ms=7,
                    lw=0.9,
                    label="moving obstacle + trail",
                )
            )
        if cfg.current.kind != "none":
            handles += [
                Line2D([], [], color=style.FIELD, marker=r"$\rightarrow$", ms=10, ls="none", label="current field"),
                Line2D(
                    [],
                    [],
                    color=style.CURRENT_AT_AUV,
                    marker=r"$\rightarrow$",
                    ms=10,
                    ls="none",
                    label="current at AUV",
                ),
            ]
        seen: set[str] = set()
        for ov in overlays:
            label = ov.get("label")
            if not label or ov["kind"] == "text" or label in seen:
                continue
            seen.add(label)
            colour = ov.get("color") or (style.auv_colour(ov["agent"]) if ov.get("agent") is not None else "black")
            if ov["kind"] == "points":
                handles.append(Line2D([], [], color=colour, marker=ov.get("marker", "o"), ms=4, ls="none", label=label))
            else:
                handles.append(
                    Line2D(
                        [],
                        [],
                        color=colour,
                        ls=ov.get("linestyle", "-"),
                        lw=1.2,
                        marker=ov.get("marker", "") if ov["kind"] == "polyline" else "",
                        label=label,
                    )
                )
        return handles
