"""Obstacle domain division (Section III-A, Definitions 1-3, eq. 1-4).

The static obstacles are classified against the line ``L_as`` from an AUV
to its goal (its capture point, or the end of the current leg):

* **hazard coefficient** ``zeta_i`` (eq. 1), so that obstacle ``i``
  influences the disk of radius ``zeta_i R`` around its centre;
* **black** nodes: ``D_{p_i} < 2R`` (Definition 3), each seeding one domain;
* **gray** nodes: obstacles pulled into a domain by "proliferation" from its
  members, layer by layer;
* **green** nodes: everything else (harmless for this line).

Interpretations (the paper leaves these open; the choices are arguments):

* ``D_{p_i}`` ("similarity" to the line in the text, but every threshold is a
  multiple of R) is the distance from ``p_i`` to the *segment* A->T.
* ``D_{p_i*j}`` is the distance to the nearest other obstacle centre.
* Eq. 1 defines ``zeta >= 1`` for near obstacles and ``0 < zeta < 1`` for
  ``D >> 3R``; between 2R and 3R it is silent. We use ``zeta_high = 1.5``,
  ``zeta_low = 0.5`` and ``zeta_mid = 1`` for the gap. ``zeta R`` is never
  smaller than the obstacle's own radius plus ``margin``.
* Gray proliferation: obstacle ``i`` in layer ``Q_p = floor(D/R) - 1``
  (``D >= 2R``) joins the domain of member ``j`` if ``|p_i - p_j| <= 2R``,
  or if ``2 |sin angle(p_j -> p_i, ref)| <= 1 / (2 + 2 Q_p)`` where ``ref``
  is the unit normal of ``L_as`` pointing from the line to the domain's black
  node (the detour corridor; the paper's ``P_ij*`` is undefined). The
  angle rule alone has no reach, so it applies only to pairs whose
  threat disks (radius ``(zeta + 1) R``, Definition 4) overlap.

The boundary function of a domain side (eq. 2-4) is the cubic Hermite curve
through the members' lateral extremes ``p_k +- zeta_k R n``, ordered along
the line, with PCHIP derivatives (:class:`scipy.interpolate.PchipInterpolator`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from scipy.interpolate import PchipInterpolator

__all__ = ["BLACK", "GRAY", "GREEN", "DomainDivision", "boundary_function", "divide_obstacles", "segment_distance"]

GREEN, GRAY, BLACK = 0, 1, 2


def segment_distance(px: np.ndarray, py: np.ndarray, a: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Distance from points ``(px, py)`` to the segment ``a -> t`` (clamped projection)."""
    ux, uy = t[0] - a[0], t[1] - a[1]
    length2 = ux * ux + uy * uy
    if length2 <= 1e-18:
        return np.hypot(px - a[0], py - a[1])
    s = np.clip(((px - a[0]) * ux + (py - a[1]) * uy) / length2, 0.0, 1.0)
    return np.hypot(px - (a[0] + s * ux), py - (a[1] + s * uy))


@dataclass(frozen=True)
class DomainDivision:
    """The classification of M static obstacles against one line A -> T."""

    a: np.ndarray  # (2,) AUV end of the line
    t: np.ndarray  # (2,) goal end of the line
    x: np.ndarray  # (M,) obstacle centres
    y: np.ndarray  # (M,)
    radius: np.ndarray  # (M,) physical radii
    colour: np.ndarray  # (M,) GREEN / GRAY / BLACK
    zeta: np.ndarray  # (M,) hazard coefficient (eq. 1)
    line_distance: np.ndarray  # (M,) D_{p_i}: distance to the segment
    neighbour_distance: np.ndarray  # (M,) D_{p_i*j}: distance to the nearest other centre
    domain: np.ndarray  # (M,) index of the domain (= its black node), -1 for green
    parent: np.ndarray  # (M,) member that pulled a gray node in, -1 for black and green
    influence_radius: np.ndarray  # (M,) zeta_i R (Definition 1), at least radius + margin

    def domains(self) -> list[np.ndarray]:
        """Member indices of every domain, black node first, in order of the black nodes."""
        blacks = np.flatnonzero(self.colour == BLACK)
        return [np.concatenate([[b], np.flatnonzero((self.domain == b) & (self.colour == GRAY))]) for b in blacks]

    def side_of(self, index: int) -> float:
        """+1 if obstacle ``index`` lies left of A -> T, -1 if right (0 on the line)."""
        ux, uy = self.t - self.a
        return float(np.sign(ux * (self.y[index] - self.a[1]) - uy * (self.x[index] - self.a[0])))


def divide_obstacles(
    x: np.ndarray,
    y: np.ndarray,
    radius: np.ndarray,
    a: np.ndarray,
    t: np.ndarray,
    turn_radius: float = 10.0,
    *,
    zeta_high: float = 1.5,
    zeta_mid: float = 1.0,
    zeta_low: float = 0.5,
    margin: float = 1.0,
) -> DomainDivision:
    """Classify static obstacles against the segment ``a -> t`` (Definitions 1-3).

    Args:
        x: ``(M,)`` obstacle centres x.
        y: ``(M,)`` obstacle centres y.
        radius: ``(M,)`` obstacle radii.
        a: ``(2,)`` the AUV's position.
        t: ``(2,)`` its goal.
        turn_radius: R (paper: 10).
        zeta_high: Hazard coefficient of near or crowded obstacles (eq. 1: >= 1).
        zeta_mid: Coefficient between 2R and 3R, where eq. 1 is silent.
        zeta_low: Coefficient of far, isolated obstacles (eq. 1: in (0, 1)).
        margin: ``zeta R`` is at least ``radius + margin``.

    Returns:
        The division.
    """
    x, y, radius = (np.asarray(v, float).reshape(-1) for v in (x, y, radius))
    a, t = np.asarray(a, float), np.asarray(t, float)
    m = x.size
    big_r = float(turn_radius)
    d_line = segment_distance(x, y, a, t)
    if m > 1:
        pair = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
        np.fill_diagonal(pair, np.inf)
        d_neigh = pair.min(axis=1)
    else:
        pair = np.full((m, m), np.inf)
        d_neigh = np.full(m, np.inf)
    high = (d_line < 2 * big_r) | (d_neigh <= 2 * big_r)
    low = (d_line > 3 * big_r) & (d_neigh > 2 * big_r)
    zeta = np.where(high, zeta_high, np.where(low, zeta_low, zeta_mid))
    zeta = np.maximum(zeta, (radius + margin) / big_r)
    influence = zeta * big_r
    threat = influence + big_r  # Definition 4: (zeta + 1) R

    colour = np.full(m, GREEN, dtype=np.int8)
    domain = np.full(m, -1, dtype=np.int64)
    parent = np.full(m, -1, dtype=np.int64)
    black = d_line < 2 * big_r
    colour[black] = BLACK
    domain[black] = np.flatnonzero(black)

    ux, uy = t - a
    length = np.hypot(ux, uy)
    ux, uy = (ux / length, uy / length) if length > 1e-12 else (1.0, 0.0)
    left = ux * (y - a[1]) - uy * (x - a[0])
    layer = np.floor(d_line / big_r) - 1.0
    overlap = pair <= threat[:, None] + threat[None, :]
    # Breadth-first proliferation from every black node, nearest domains first.
    for seed in np.flatnonzero(black)[np.argsort(d_line[black], kind="stable")]:
        side = 1.0 if left[seed] >= 0 else -1.0
        ref = np.array([-uy * side, ux * side])
        frontier = [int(seed)]
        while frontier:
            j = frontier.pop(0)
            free = (colour == GREEN) & (d_line >= 2 * big_r)
            if not free.any():
                break
            dx, dy = x - x[j], y - y[j]
            dist = np.hypot(dx, dy)
            with np.errstate(invalid="ignore", divide="ignore"):
                sin = np.abs(dx * ref[1] - dy * ref[0]) / dist
            angle_rule = (2.0 * sin <= 1.0 / (2.0 + 2.0 * np.maximum(layer, 1.0))) & overlap[j]
            joins = free & ((pair[j] <= 2 * big_r) | angle_rule)
            for i in np.flatnonzero(joins):
                colour[i] = GRAY
                domain[i] = seed
                parent[i] = j
                frontier.append(int(i))
    return DomainDivision(
        a=a,
        t=t,
        x=x,
        y=y,
        radius=radius,
        colour=colour,
        zeta=zeta,
        line_distance=d_line,
        neighbour_distance=d_neigh,
        domain=domain,
        parent=parent,
        influence_radius=influence,
    )


def boundary_function(division: DomainDivision, members: np.ndarray, side: float) -> PchipInterpolator | None:
    """The cubic Hermite boundary of one side of a domain (eq. 2-4).

    The curve gives the lateral offset from ``L_as`` (positive to its left)
    as a function of the along-line coordinate, through the members'
    extreme points ``p_k + side * zeta_k R n``, with PCHIP derivatives.

    Args:
        division: A division from :func:`divide_obstacles`.
        members: Indices of the domain's members.
        side: +1 for the left side of A -> T, -1 for the right.

    Returns:
        The interpolator, or ``None`` for a domain of fewer than two distinct along-line positions.
    """
    a, t = division.a, division.t
    ux, uy = t - a
    length = np.hypot(ux, uy)
    ux, uy = (ux / length, uy / length) if length > 1e-12 else (1.0, 0.0)
    rel_x, rel_y = division.x[members] - a[0], division.y[members] - a[1]
    along = rel_x * ux + rel_y * uy
    lateral = -rel_x * uy + rel_y * ux + side * division.influence_radius[members]
    order = np.argsort(along, kind="stable")
    along, lateral = along[order], lateral[order]
    keep = np.concatenate([[True], np.diff(along) > 1e-9])
    if keep.sum() < 2:
        return None
    from scipy.interpolate import PchipInterpolator  # here: importing scipy.interpolate takes about 0.4 s

    return PchipInterpolator(along[keep], lateral[keep], extrapolate=False)
