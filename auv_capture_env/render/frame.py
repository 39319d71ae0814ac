"""RGB frames of one world, drawn with matplotlib's Agg canvas (no window, no pyplot state)."""

from __future__ import annotations

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.state import WorldState

__all__ = ["FrameRenderer"]

_AUV_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2")


class FrameRenderer:
    """Draws the workspace, obstacles, current, target, capture points and AUVs with their trails.

    Args:
        config: World configuration.
        size_px: Width and height of the frame in pixels.
    """

    def __init__(self, config: EnvConfig, size_px: int = 600) -> None:
        try:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure
        except ImportError as exc:  # pragma: no cover - matplotlib is a core dependency
            raise ImportError("rendering needs matplotlib: pip install matplotlib") from exc
        self.config = config
        dpi = 100
        self._fig = Figure(figsize=(size_px / dpi, size_px / dpi), dpi=dpi)
        self._canvas = FigureCanvasAgg(self._fig)
        self._trails: list[list[tuple[float, float]]] = []
        self._last_t = -1

    def render(self, state: WorldState, world: int = 0) -> np.ndarray:
        """Frame ``(H, W, 3)`` uint8 of world ``world``."""
        from matplotlib.patches import Circle, Polygon

        from auv_capture_env.core.currents import current_velocity

        cfg = self.config
        w, h = cfg.workspace.width, cfg.workspace.height
        a = state.auvs
        t = int(state.t[world])
        if t <= self._last_t or not self._trails:
            self._trails = [[] for _ in range(a.x.shape[1])]
        self._last_t = t
        for i, trail in enumerate(self._trails):
            trail.append((float(a.x[world, i]), float(a.y[world, i])))

        fig = self._fig
        fig.clear()
        ax = fig.add_axes((0.08, 0.07, 0.9, 0.86))
        ax.set_xlim(0, w)
        ax.set_ylim(0, h)
        ax.set_aspect("equal")
        ax.set_facecolor("#eef5fb")
        ax.tick_params(labelsize=7)

        if cfg.current.kind != "none":
            gx, gy = np.meshgrid(np.linspace(w / 20, w - w / 20, 10), np.linspace(h / 20, h - h / 20, 10))
            u, v = current_velocity(
                cfg.current,
                cfg.workspace,
                {k: val[world : world + 1] for k, val in state.current_field.items()},
                gx.reshape(1, -1),
                gy.reshape(1, -1),
                state.t[world : world + 1],
            )
            ax.quiver(gx.ravel(), gy.ravel(), u[0], v[0], color="#9bb7d4", width=0.003, zorder=1)

        s = state.static_obstacles
        for x, y, r in zip(s.x[world], s.y[world], s.radius[world], strict=True):
            ax.add_patch(Circle((x, y), r, color="#555555", zorder=2))
        m = state.moving_obstacles
        for x, y, r, vx, vy in zip(m.x[world], m.y[world], m.radius[world], m.vx[world], m.vy[world], strict=True):
            ax.add_patch(Circle((x, y), r, color="#e69500", alpha=0.85, zorder=2))
            # Arrow: where the obstacle will be in 3 steps.
            ax.arrow(x, y, 3 * vx, 3 * vy, color="#a86d00", width=0.6, zorder=3, length_includes_head=True)

        cap = state.capture
        ax.add_patch(Circle((state.target.x[world], state.target.y[world]), cfg.capture.radius, fill=False,
                            ls=":", color="#444444", zorder=3))  # fmt: skip
        for k, (x, y) in enumerate(zip(cap.x[world], cap.y[world], strict=True)):
            occupied = bool(cap.occupied[world, k])
            ax.plot(x, y, marker="s", ms=6, color="#2ca02c" if occupied else "none", mec="#2ca02c", zorder=4)
        ax.plot(state.target.x[world], state.target.y[world], marker="*", ms=14, color="#c00000", zorder=5)

        for i, trail in enumerate(self._trails):
            colour = _AUV_COLOURS[i % len(_AUV_COLOURS)]
            tr = np.array(trail)
            ax.plot(tr[:, 0], tr[:, 1], color=colour, lw=1.2, zorder=4)
            x, y, psi = a.x[world, i], a.y[world, i], a.heading[world, i]
            alive = bool(a.alive[world, i])
            # A dart pointing along the heading, sized to the workspace.
            size = 0.028 * max(w, h)
            ux, uy = np.cos(psi), np.sin(psi)
            dart = [
                (x + size * ux, y + size * uy),
                (x - 0.6 * size * ux - 0.5 * size * uy, y - 0.6 * size * uy + 0.5 * size * ux),
                (x - 0.6 * size * ux + 0.5 * size * uy, y - 0.6 * size * uy - 0.5 * size * ux),
            ]
            ax.add_patch(Polygon(dart, closed=True, color=colour if alive else "#333333", zorder=6))
            if not alive:
                ax.plot(x, y, marker="x", ms=12, color="black", mew=2, zorder=7)
            ax.annotate(f"auv_{i}", (x, y), xytext=(5, 5), textcoords="offset points", fontsize=7, color=colour)
        n_occ = int(cap.occupied[world].sum())
        ax.set_title(
            f"t = {t}   occupied {n_occ}/{cap.x.shape[1]}   live AUVs {int(a.alive[world].sum())}/{a.x.shape[1]}"
            f"   current: {cfg.current.kind}",
            fontsize=9,
        )
        self._canvas.draw()
        rgba = np.asarray(self._canvas.buffer_rgba())
        return rgba[..., :3].copy()

    def close(self) -> None:
        """Drop the figure."""
        self._fig.clear()
