"""Planner diagnostics as figures, from plain data (the renderer never imports a policy).

:func:`save_grid_series_plot` draws what the paper's Fig. 13 shows: the grid
densities ``lambda_hw``, ``lambda_lw`` and the steps ``tau``, ``kappa`` of
every AUV over the iterations, with the iterations where a dangerous moving
obstacle set ``v_b > 0`` shaded. Feed it
:meth:`auv_capture_env.policies.bnwn.BNWNPolicy.grid_series` (or any dict of
``(T, N)`` arrays with those keys and ``"t"``).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from auv_capture_env.core.files import atomic_path
from auv_capture_env.render.style import auv_colour

__all__ = ["save_grid_series_plot"]

_PANELS = (
    ("lambda_hw", "axial density $\\lambda_{hw}$"),
    ("lambda_lw", "lateral density $\\lambda_{lw}$"),
    ("tau", "axial step $\\tau$"),
    ("kappa", "lateral step $\\kappa$"),
)


def save_grid_series_plot(series: Mapping[str, np.ndarray], path: str | Path, title: str | None = None) -> Path:
    """Write a 2 x 2 PNG of the grid densities and steps over time.

    Args:
        series: ``"t"`` ``(T,)`` and ``"lambda_hw"``, ``"lambda_lw"``, ``"tau"``,
            ``"kappa"``, ``"v_b"``, each ``(T, N)`` (NaN where an AUV was inactive).
        path: Output ``.png``; parent folders are created.
        title: Figure title.

    Returns:
        The path written.

    Raises:
        ValueError: A missing key, mismatched shapes, or a path not ending in ``.png``.
    """
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ValueError(f"grid plot path must end in .png, got {str(path)!r}")
    missing = [k for k in ("t", "v_b", *(k for k, _ in _PANELS)) if k not in series]
    if missing:
        raise ValueError(f"grid series lacks {missing}")
    t = np.asarray(series["t"], float)
    arrays = {k: np.asarray(series[k], float) for k in ("v_b", *(k for k, _ in _PANELS))}
    for k, arr in arrays.items():
        if arr.ndim != 2 or arr.shape[0] != t.shape[0]:
            raise ValueError(f"grid series {k!r} must be (T, N) with T = {t.shape[0]}, got {arr.shape}")
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True, constrained_layout=True)
    danger = np.nan_to_num(arrays["v_b"], nan=0.0) > 0
    n = arrays["tau"].shape[1]
    for ax, (key, label) in zip(axes.ravel(), _PANELS, strict=True):
        for i in range(n):
            ax.plot(t, arrays[key][:, i], color=auv_colour(i), lw=1.4, label=f"AUV {i + 1}")
            hot = danger[:, i]
            if hot.any():
                ax.scatter(t[hot], arrays[key][hot, i], color=auv_colour(i), edgecolor="black", s=22, zorder=3)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if key in ("tau", "kappa"):
            # Steps stay at E1 = E2 = 5 in free motion: show them on a fixed scale, not zoomed on noise.
            top = float(np.nanmax(arrays[key], initial=0.0)) if np.isfinite(arrays[key]).any() else 0.0
            ax.set_ylim(0.0, max(10.0, top + 1.0))
    for ax in axes[1]:
        ax.set_xlabel("iteration (step)")
    axes[0, 0].legend(fontsize=8, ncol=2, title="black-edged: DJ dangerous", title_fontsize=8)
    fig.suptitle(title or "dynamic grid over time (cf. the paper's Fig. 13)")
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with atomic_path(path) as partial:
            fig.savefig(partial, dpi=110)
    finally:
        plt.close(fig)
    return path
