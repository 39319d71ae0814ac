"""Danger judgment (DJ) of moving obstacles (the algorithm box of Section IV-B).

Each AUV keeps, for every moving obstacle, the track of the points its sonar
saw inside its field of view (S-angle). DJ decides from such a track whether
the obstacle threatens the AUV's leg to its red node; the speed of a
dangerous obstacle becomes ``v_b`` of the dynamic grid.

The box, for a track of ``L >= 2`` points ``p_1 .. p_L`` (``L < 2``: safe):

1. Fit line A through the track (least squares: the principal axis); line B
   is the leg from the AUV to the red node ``ST``. ``JD`` is their
   intersection (parallel lines: safe).
2. ``D_d1 = |JD - AUV|``, ``D_d0 = |JD - ST|``, ``D_d00 = |AUV - ST|``,
   ``Time_1 = floor(D_d1 / s)`` with the AUV's step ``s``.
3. Per track point: ``D_d2`` to JD, ``D_d7`` to the AUV, ``D_d6`` to ST;
   ``d1 = argmin D_d2``; ``Time_2 = floor(D_d2[d1] / V_OB)`` with the
   obstacle speed ``V_OB = |p_L - p_{L-1}| / dt``;
   ``D_tance = D_d00 tan(S-angle)``.
4. Dangerous iff the obstacle closes on JD, ST and the AUV
   (``D_d2``, ``D_d6``, ``D_d7`` all shrink from ``p_{L-1}`` to ``p_L``)
   and ``D_d0 <= D_d00``, unless it is still far
   (``D_tance < D_d7[L]``) with arrival times more than 2 steps apart, or
   its track never came within ``sqrt(3 F^2)`` of JD.

Interpretations: ``F = 5`` (= E1), so ``sqrt(3 F^2) = sqrt(75) = D_max``
(``distance_threshold``); we also require ``D_d1 <= D_d00`` (JD on the leg,
not behind the AUV).

**Which distance the last test compares** (``reading``). Read literally
(``reading="literal"``), ``D_d2(d1)`` is the distance from JD of the track
point nearest to it: the newest point of an obstacle closing on JD. Since
``sqrt(3 F^2) = 8.66`` is less than one step of a fast obstacle, the box
then fires only when the obstacle is already within a step of the crossing
(in the re-laid ``paper_no_current``: one step before the contact of a
14.14-per-step obstacle, the step at which the AUV can no longer get out of
its way). Our default reading (``reading="arrival"``) asks the same question of
the time the AUV gets to JD instead of now: the obstacle is dangerous if it
will be within the threshold of JD while the AUV is, the AUV moving on at
``s`` per step (within the threshold of JD from ``(D_d1 - sqrt(3 F^2)) / s``
to ``(D_d1 + sqrt(3 F^2)) / s`` steps from now: ``Time_1`` unrounded, with
the threshold as its tolerance) and the obstacle at ``V_OB`` (likewise from
``D_d2(L)``). The box's own ingredients (JD, ``D_d1``, ``D_d2``,
``V_OB``, the threshold) are kept; only the moment at which the distance is
taken moves from "now" to "when the AUV arrives", so the verdict comes as
soon as the track has two points inside the S-angle (and a waiting AUV is
still warned until the obstacle has passed JD). The same reading drops the
box's demand that the obstacle close on ST (``D_d6`` shrinking): an obstacle
that crosses the leg from ahead, the only kind a forward-looking sonar sees
in time, moves away from ST as soon as it is nearer to the AUV than ST is,
so the literal test clears exactly those crossings (in the re-laid
``paper_no_current`` it clears AUV 4's); the window test already asks that
the obstacle reach JD while the AUV does. Tracks are kept per obstacle identity (the env's
obstacle index stands in for data association, which the paper does not
discuss) and dropped after ``max_gap`` unseen steps.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from auv_capture_env.core.views import TeamView
    from auv_capture_env.policies.bnwn.memory import PlannerMemory, PlannerSetup, Route

__all__ = ["Danger", "TrackBuffer", "danger_closest_approach", "danger_judgment", "judge"]


@dataclass(frozen=True)
class Danger:
    """DJ's verdict at one step (the DJ stage's part of the planner's decision)."""

    dangerous: np.ndarray  # (B, N, O) flag per tracked obstacle
    v_b: np.ndarray  # (B, N) speed of the fastest dangerous obstacle (0: none)


def judge(
    setup: PlannerSetup, memory: PlannerMemory, view: TeamView, route: Route, active: np.ndarray
) -> tuple[PlannerMemory, Danger]:
    """The DJ stage: judge every tracked obstacle against each AUV's leg to its red node.

    ``dj_rule="paper"`` runs the algorithm box (:func:`danger_judgment`, read
    as ``dj_reading``), ``"closest_approach"`` ours; ``use_dj=False`` flags
    nothing. The fastest dangerous obstacle's speed is ``v_b``.
    """
    params, grid = setup.params, setup.grid
    s_angle = view.config.sensors.half_angle if params.s_angle is None else params.s_angle
    if params.dj_rule == "paper":
        dangerous, v_ob = danger_judgment(
            memory.tracks, view.x, view.y, route.red_x, route.red_y, grid.e1, s_angle, grid.d_max, params.dj_reading
        )
    else:
        dangerous, v_ob = danger_closest_approach(
            memory.tracks, view.x, view.y, route.red_x, route.red_y, grid.e1, distance_threshold=grid.d_max
        )
    if not params.use_dj:
        dangerous = np.zeros_like(dangerous)
    dangerous &= active[..., None]
    v_b = np.where(dangerous, v_ob, 0.0).max(axis=-1, initial=0.0)
    return dataclasses.replace(memory, dangerous=dangerous), Danger(dangerous, v_b)


class TrackBuffer:
    """The last ``length`` sightings of every moving obstacle by every AUV, for B worlds.

    Arrays ``x, y, t`` have shape ``(B, N, O, length)``, oldest first, NaN where empty.
    """

    def __init__(self, batch: int, agents: int, obstacles: int, length: int = 10, max_gap: int = 3) -> None:
        if length < 2:
            raise ValueError(f"track length must be >= 2, got {length}")
        shape = (batch, agents, obstacles, length)
        self.x = np.full(shape, np.nan)
        self.y = np.full(shape, np.nan)
        self.t = np.full(shape, np.nan)
        self.max_gap = max_gap

    def copy(self) -> TrackBuffer:
        """An independent copy (the planner's stages update a copy, never the memory they were given)."""
        out = TrackBuffer.__new__(TrackBuffer)
        out.x, out.y, out.t, out.max_gap = self.x.copy(), self.y.copy(), self.t.copy(), self.max_gap
        return out

    def update(self, t: np.ndarray, seen_x: np.ndarray, seen_y: np.ndarray) -> None:
        """Append this step's sightings (``(B, N, O)``, NaN where unseen) at times ``t`` ``(B,)``."""
        seen = np.isfinite(seen_x)
        last_t = self.t[..., -1]
        stale = np.isfinite(last_t) & (t[:, None, None] - last_t > self.max_gap)
        for arr in (self.x, self.y, self.t):
            arr[stale] = np.nan
        if not seen.any():
            return
        # Shift the tracks that got a new point, then write it at the end.
        for arr, new in ((self.x, seen_x), (self.y, seen_y), (self.t, np.broadcast_to(t[:, None, None], seen.shape))):
            shifted = np.concatenate([arr[..., 1:], new[..., None]], axis=-1)
            arr[seen] = shifted[seen]

    def count(self) -> np.ndarray:
        """Points per track ``(B, N, O)``."""
        return np.isfinite(self.x).sum(axis=-1)

    def velocity(self, lag: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Velocity between two consecutive sightings, ``lag`` sightings back from the newest.

        Returns:
            ``(vx, vy, dt, known)``, each ``(B, N, O)``: the velocity (0 where
            unknown), the time between the two sightings (at least 1) and
            whether the track has both points.
        """
        a, b = -1 - lag, -2 - lag
        known = np.isfinite(self.x[..., a]) & np.isfinite(self.x[..., b])
        dt = np.maximum(self.t[..., a] - self.t[..., b], 1.0)
        vx = np.where(known, (self.x[..., a] - self.x[..., b]) / dt, 0.0)
        vy = np.where(known, (self.y[..., a] - self.y[..., b]) / dt, 0.0)
        return vx, vy, np.where(known, dt, 1.0), known


def danger_judgment(
    tracks: TrackBuffer,
    ax: np.ndarray,
    ay: np.ndarray,
    sx: np.ndarray,
    sy: np.ndarray,
    step: np.ndarray | float,
    s_angle: float = np.pi / 4,
    distance_threshold: float = float(np.sqrt(75.0)),
    reading: str = "arrival",
) -> tuple[np.ndarray, np.ndarray]:
    """DJ for every track of every AUV.

    Args:
        tracks: The sightings.
        ax: ``(B, N)`` AUV positions x.
        ay: ``(B, N)``.
        sx: ``(B, N)`` red nodes x.
        sy: ``(B, N)``.
        step: The AUV's step ``s`` per iteration (scalar or ``(B, N)``).
        s_angle: Sensor half-angle (paper: pi/4).
        distance_threshold: ``sqrt(3 F^2)``.
        reading: ``"arrival"`` (ours: the obstacle's distance from JD when the AUV
            gets there) or ``"literal"`` (the box: the nearest track point's); see
            the module docstring.

    Returns:
        ``(dangerous, speed)``, both ``(B, N, O)``: the flag and the obstacle speed ``V_OB``.

    Raises:
        ValueError: An unknown ``reading``.
    """
    if reading not in ("arrival", "literal"):
        raise ValueError(f"DJ reading must be 'arrival' or 'literal', got {reading!r}")
    px, py = tracks.x, tracks.y
    valid = np.isfinite(px)
    count = valid.sum(axis=-1)
    vox, voy, _, enough = tracks.velocity()  # tracks are right-aligned: >= 2 points <=> the last two
    v_ob = np.hypot(vox, voy)

    # Principal axis of each track (least-squares line through its points).
    w = valid.astype(float)
    n = np.maximum(count, 1)
    mx = np.where(valid, px, 0.0).sum(-1) / n
    my = np.where(valid, py, 0.0).sum(-1) / n
    cx = np.where(valid, px - mx[..., None], 0.0)
    cy = np.where(valid, py - my[..., None], 0.0)
    sxx, syy, sxy = (cx * cx * w).sum(-1), (cy * cy * w).sum(-1), (cx * cy * w).sum(-1)
    phi = 0.5 * np.arctan2(2.0 * sxy, sxx - syy)
    dxo, dyo = np.cos(phi), np.sin(phi)

    # Line B: AUV -> red node. Intersection with line A (mean + s * dir).
    bx, by = (sx - ax)[..., None], (sy - ay)[..., None]
    d00 = np.hypot(bx, by)
    denom = dxo * by - dyo * bx
    parallel = np.abs(denom) < 1e-9 * np.maximum(d00, 1e-9)
    rx, ry = mx - ax[..., None], my - ay[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        s_b = (rx * dyo - ry * dxo) / -denom  # parameter along B
    s_b = np.where(parallel, np.nan, s_b)
    jx = ax[..., None] + s_b * bx
    jy = ay[..., None] + s_b * by
    d1 = np.hypot(jx - ax[..., None], jy - ay[..., None])
    d0 = np.hypot(jx - sx[..., None], jy - sy[..., None])
    step_len = np.broadcast_to(np.asarray(step, float), ax.shape)
    time_1 = np.floor(d1 / np.maximum(step_len, 1e-9)[..., None])

    d2 = np.hypot(px - jx[..., None], py - jy[..., None])
    d7 = np.hypot(px - ax[..., None, None], py - ay[..., None, None])
    d6 = np.hypot(px - sx[..., None, None], py - sy[..., None, None])
    d2_min = np.where(valid, d2, np.inf).min(axis=-1)
    time_2 = np.floor(d2_min / np.maximum(v_ob, 1e-9))
    d_tance = d00 * np.tan(s_angle)

    closing = (d2[..., -1] < d2[..., -2]) & (d7[..., -2] > d7[..., -1])
    if reading == "literal":
        closing &= d6[..., -2] > d6[..., -1]
    ahead = (d0 <= d00) & (d1 <= d00)
    candidate = enough & ~parallel & closing & ahead
    far_and_late = (d_tance < d7[..., -1]) & (np.abs(time_2 - time_1) > 2)
    if reading == "literal":
        never_close = d2_min > distance_threshold
    else:
        # Within the threshold of JD at the same time: the AUV (at s per step from now) during
        # [(D_d1 - F') / s, (D_d1 + F') / s], the obstacle (at V_OB) during
        # [(D_d2(L) - F') / V_OB, (D_d2(L) + F') / V_OB], with F' = sqrt(3 F^2).
        s_now = np.maximum(step_len, 1e-9)[..., None]
        v_now = np.maximum(v_ob, 1e-9)
        with np.errstate(invalid="ignore"):
            auv_in, auv_out = (d1 - distance_threshold) / s_now, (d1 + distance_threshold) / s_now
            ob_in, ob_out = (d2[..., -1] - distance_threshold) / v_now, (d2[..., -1] + distance_threshold) / v_now
            never_close = ~((auv_in <= ob_out) & (ob_in <= auv_out))
    dangerous = candidate & ~far_and_late & ~never_close
    return dangerous, v_ob


def danger_closest_approach(
    tracks: TrackBuffer,
    ax: np.ndarray,
    ay: np.ndarray,
    sx: np.ndarray,
    sy: np.ndarray,
    step: np.ndarray | float,
    horizon: float = 10.0,
    distance_threshold: float = float(np.sqrt(75.0)),
) -> tuple[np.ndarray, np.ndarray]:
    """An alternative to the paper's DJ (ours): the closest point of approach.

    The AUV is assumed to move along its leg to the red node at ``step`` per
    iteration, the obstacle at the velocity of its last two sightings; the
    obstacle is dangerous if, within ``horizon`` iterations, the two come
    closer than ``distance_threshold`` (the paper's ``sqrt(3 F^2)``). Unlike
    the paper's rule it also flags obstacles coming head-on or from behind
    along the leg, whose track never crosses it.

    Args:
        tracks: The sightings.
        ax: ``(B, N)`` AUV positions x.
        ay: ``(B, N)``.
        sx: ``(B, N)`` red nodes x.
        sy: ``(B, N)``.
        step: The AUV's step per iteration.
        horizon: Look-ahead in iterations.
        distance_threshold: Danger distance.

    Returns:
        ``(dangerous, speed)``, both ``(B, N, O)``.
    """
    px, py = tracks.x, tracks.y
    vox, voy, _, enough = tracks.velocity()
    lx, ly = (sx - ax)[..., None], (sy - ay)[..., None]
    length = np.maximum(np.hypot(lx, ly), 1e-9)
    step_len = np.broadcast_to(np.asarray(step, float), ax.shape)[..., None]
    vax, vay = lx / length * step_len, ly / length * step_len
    # Relative position and velocity of the obstacle seen from the AUV.
    rx = np.where(enough, px[..., -1], 0.0) - ax[..., None]
    ry = np.where(enough, py[..., -1], 0.0) - ay[..., None]
    wx, wy = vox - vax, voy - vay
    w2 = wx * wx + wy * wy
    t_cpa = np.clip(-(rx * wx + ry * wy) / np.maximum(w2, 1e-12), 0.0, horizon)
    d_cpa = np.hypot(rx + t_cpa * wx, ry + t_cpa * wy)
    dangerous = enough & (d_cpa < distance_threshold)
    return dangerous, np.hypot(vox, voy)
