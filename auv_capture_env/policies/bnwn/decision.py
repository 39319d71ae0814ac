"""What the BNWN planner decided at each step (:class:`Decision`), and its renderer overlays."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from auv_capture_env.policies.bnwn.subtargets import RedNodeChain

__all__ = ["Decision", "ellipse_overlays", "episode_overlays", "grid_series", "step_overlays"]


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


def chain_overlays(chains: Sequence[RedNodeChain | None]) -> list[dict[str, Any]]:
    """One world's red-node chains: each AUV's polyline from where it was planned, and its red nodes."""
    out: list[dict[str, Any]] = []
    for i, chain in enumerate(chains):
        if chain is None:
            continue
        out.append({"kind": "polyline", "xy": chain.polyline, "agent": i, "linestyle": "--", "alpha": 0.6})
        out.append(
            {
                "kind": "points",
                "xy": chain.nodes,
                "color": "red",
                "marker": "o",
                "label": "red nodes" if i == 0 else None,
            }
        )
    return out


def step_overlays(chains: Sequence[RedNodeChain | None], last: Decision | None) -> list[dict[str, Any]]:
    """World 0's chains, and the ellipse, candidate neurons and chosen neuron of the last step."""
    out = chain_overlays(chains)
    if last is not None:
        for k in np.flatnonzero(last.active[0]):
            out.extend(ellipse_overlays(last, 0, int(k), candidates=True))
    return out


def episode_overlays(
    chains: Sequence[RedNodeChain | None],
    last: Decision | None,
    history: list[Decision],
    beta: float,
    d_min: float,
    every: int = 6,
) -> list[dict[str, Any]]:
    """Overlays for a whole-episode figure like the paper's Fig. 12.

    The chains and red nodes as planned last, the candidate and chosen
    neurons of ``last`` (the last step), and the ellipse of every AUV every ``every`` steps of
    ``history`` (green in free motion, black while DJ reports a dangerous
    obstacle, as in the paper's figure), until the AUV is within ``d_min`` of
    its red node.
    """
    out = [ov for ov in step_overlays(chains, last) if ov["kind"] in ("polyline", "points")]
    for k, d in enumerate(history):
        for i in np.flatnonzero(d.active[0]):
            arrived = d.ellipse_axes[0, i, 0] - beta * d.tau[0, i] < d_min  # c_w < D_min
            if (k % every == 0 or d.v_b[0, i] > 0) and not arrived:
                out.extend(ellipse_overlays(d, 0, int(i), candidates=False))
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
