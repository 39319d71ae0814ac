"""What the BNWN planner decided at each step (:class:`Decision`), and its renderer overlays."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Decision", "ellipse_overlays", "grid_series"]


@dataclass(frozen=True)
class Decision:
    """What BNWN thought at one step, every array ``(B, N, ...)`` (one row per AUV)."""

    t: np.ndarray  # (B,) step
    red_x: np.ndarray  # (B, N) current red node
    red_y: np.ndarray  # (B, N)
    red_index: np.ndarray  # (B, N) index of the red node in the chain (-1: no chain)
    v_b: np.ndarray  # (B, N) speed of the dangerous obstacle fed to the grid (0: none)
    dangerous: np.ndarray  # (B, N, O) DJ flag of each tracked moving obstacle
    tau: np.ndarray  # (B, N) axial step
    kappa: np.ndarray  # (B, N) lateral step
    lambda_hw: np.ndarray  # (B, N) axial density a_w / tau
    lambda_lw: np.ndarray  # (B, N) lateral density b_w / kappa
    ellipse_center: np.ndarray  # (B, N, 2)
    ellipse_axes: np.ndarray  # (B, N, 2) semi-axes (a_w, b_w)
    ellipse_angle: np.ndarray  # (B, N) theta_w [rad]
    neurons: np.ndarray  # (B, N, K, 2) candidate neurons
    valid: np.ndarray  # (B, N, K) candidates that could be chosen
    pheromone: np.ndarray  # (B, N, K) X of each candidate
    chosen: np.ndarray  # (B, N) index of Z_n among the candidates
    waypoint: np.ndarray  # (B, N, 2) the step's target R_o + y (Z_n - R_o)
    vvs_feasible: np.ndarray  # (B, N) the current lets the AUV hold the planned direction
    replanned: np.ndarray  # (B, N) the chain was (re)planned this step
    active: np.ndarray  # (B, N) alive with a capture point

    def world(self, b: int) -> dict[str, np.ndarray]:
        """The arrays of world ``b`` as a dict (plain data)."""
        return {k: (v[b] if k != "t" else v[b : b + 1]) for k, v in self.__dict__.items()}


def ellipse_overlays(d: Decision, b: int, i: int, candidates: bool) -> list[dict[str, Any]]:
    """Renderer overlays of AUV ``i``'s grid boundary in world ``b`` (black while DJ flags), with its candidates."""
    danger = bool(d.v_b[b, i] > 0)
    colour = "black" if danger else "green"
    out: list[dict[str, Any]] = [
        {
            "kind": "ellipse",
            "center": d.ellipse_center[b, i],
            "width": 2.0 * float(d.ellipse_axes[b, i, 0]),
            "height": 2.0 * float(d.ellipse_axes[b, i, 1]),
            "angle_deg": float(np.degrees(d.ellipse_angle[b, i])),
            "color": colour,
            "alpha": 0.7,
            "linewidth": 0.8,
            "label": "boundary (DJ: dangerous)" if danger else "boundary (free motion)",
        }
    ]
    if candidates:
        pts = d.neurons[b, i][d.valid[b, i]]
        if len(pts):
            out.append(
                {
                    "kind": "points",
                    "xy": pts,
                    "color": "grey",
                    "marker": ".",
                    "alpha": 0.8,
                    "label": "candidate neurons",
                }
            )
        out.append(
            {
                "kind": "points",
                "xy": d.neurons[b, i, d.chosen[b, i]][None, :],
                "color": colour,
                "marker": "x",
                "label": "chosen neuron",
            }
        )
    return out


def grid_series(history: list[Decision], beta: float) -> dict[str, np.ndarray]:
    """World 0's grid quantities over ``history``, each ``(T, N)`` (NaN where inactive): Fig. 13's data.

    ``distance`` is the AUV's distance to its red node, ``2 (a_w - beta tau)``.
    """
    keys = ("tau", "kappa", "lambda_hw", "lambda_lw", "v_b")
    if not history:
        return {k: np.zeros((0, 0)) for k in ("t", *keys)}
    series = {k: np.stack([np.where(d.active[0], getattr(d, k)[0], np.nan) for d in history]) for k in keys}
    series["t"] = np.array([int(d.t[0]) for d in history])
    series["distance"] = np.stack(
        [np.where(d.active[0], 2.0 * d.ellipse_axes[0, :, 0] - 2.0 * beta * d.tau[0], np.nan) for d in history]
    )
    return series
