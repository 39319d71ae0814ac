"""Elliptic boundary, dynamic grid and neural wave pheromone (Section IV, eq. 7-25).

Every function works on arrays with any leading shape (one entry per AUV,
e.g. ``(B, N)``), so a whole team is planned in one call.

**Steps** (Definition 9, eq. 21): with the speed ``v_b`` of a dangerous
moving obstacle (0 when there is none), ``f = 0`` if ``v_b > v_e`` and 1
otherwise, and

    tau   = E1 + (-1)^(f+1) psi1 v_b      (step along the line to the red node)
    kappa = E2 + (-1)^f     psi2 v_b      (step across it)

so a fast obstacle shortens the axial step and widens the lateral one, a slow
one the opposite (the text's reading; eq. 24-25 print the opposite signs and
contradict Table 2). Table 1 prints ``T1 = T2 = 30`` for the bounds
``T1 < tau, kappa < T2``, which no step satisfies; we clamp to
``[step_min, step_max] = [1, 30]``.

**Ellipse** (Definitions 8, eq. 16-23): foci at the AUV ``A_n`` and the red
node ``ST_w``, ``c_w = |A_n ST_w| / 2``, rotation ``theta_w`` = direction
A->ST, semi-major axis ``a_w = c_w + beta tau`` (eq. 23 with ``beta = 2``:
the value that reproduces Table 2 exactly; the text's ``beta >= 3`` does
not), semi-minor axis ``b_w = sqrt(a_w^2 - c_w^2)`` (eq. 22's first branch;
its second branch ``b_w = c_w`` makes ``b > a`` impossible to match in Table
2). Densities ``lambda_hw = a_w / tau`` and ``lambda_lw = b_w / kappa``.
For fast obstacles Table 2's AUV-1 rows fit ``b_w = c_w + 2 kappa + tau``
instead; ``fast_lateral_rule="table2_fit"`` switches to it.

**Neurons**: the lattice ``A_n + m tau u + n kappa v`` (``u`` along
``theta_w``, ``v`` across), kept where it lies inside the ellipse scaled by
``epsilon_1`` (eq. 15). The neighbourhood constraint of eq. 13 (with
``D_rt = c_w``, the only reading that keeps the root real) bounds
``|m tau| < 2 sqrt(mu) tau`` and ``|n kappa| < 2 sqrt(mu) kappa``: for
``mu = 1`` the 3 x 3 neighbourhood, which is what makes the AUV advance one
lattice column (``tau``) per iteration as Table 2's ``lambda_hw`` shows.

**Pheromone** (eq. 7-9) of a neuron j:

    X = E_a - alpha(D_ij) D_ij + sum_b [D_bj < D_max] (1/D_bj - 1/D_max) d(D_bj) / D_bj^2 E_b

with ``alpha(D) = 1 / (3 + exp(-D))`` (eq. 8), the literal repulsion factor
``d(D) = e^D (2 - e^-D) / (1 + e^-D)`` (eq. 9), ``D_ij`` the distance to the
red node and ``D_bj`` the distance from the neuron to the *influence
boundary* of source b (``|N_j - p_b| - rho_b``): with the centre distance
and ``D_max = sqrt(75) < R`` the repulsion would act only inside obstacles.
``dD/dN`` of eq. 7 is the norm of a distance gradient, 1. Neurons inside an
influence disk are pruned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auv_capture_env.core.params import ConfigError

__all__ = [
    "Ellipse",
    "GridParams",
    "attraction_factor",
    "ellipse",
    "grid_steps",
    "neighbourhood_gain",
    "neuron_lattice",
    "pheromone",
    "pheromone_from_gaps",
    "repulsion_factor",
    "select_neuron",
]


@dataclass(frozen=True)
class GridParams:
    """Table 1's grid parameters (paper values; OCR fixes from the implementation notes)."""

    e1: float = 5.0  # E1, initial axial step
    e2: float = 5.0  # E2, initial lateral step
    psi1: float = 0.2  # psi1, axial step learning rate
    psi2: float = 0.1  # psi2 (Table 1); 0.2 reproduces Table 2's tau + kappa = 10
    v_e: float = 8.0  # velocity threat boundary v_e
    step_min: float = 1.0  # lower clamp of tau and kappa (Table 1's T1 = 30 is unusable)
    step_max: float = 30.0  # upper clamp (T2)
    beta: float = 2.0  # a_w - c_w = beta tau (fits Table 2; the text says beta >= 3)
    epsilon1: float = 1.0  # zoom of the ellipse for candidate neurons (eq. 15)
    mu: float = 1.0  # dimension control coefficient of eq. 13
    fast_lateral_rule: str = "ellipse"  # or "table2_fit": b_w = c_w + 2 kappa + tau when v_b > v_e
    e_a: float = 20.0  # E_a, pheromone of the red node
    e_b: float = -20.0  # E_b, pheromone of black/gray nodes and other sources
    d_max: float = float(np.sqrt(75.0))  # D_max, reach of local repulsion

    def __post_init__(self) -> None:
        checks = {
            "e1": self.e1 > 0,
            "e2": self.e2 > 0,
            "psi1": 0 <= self.psi1 < 1,
            "psi2": 0 <= self.psi2 < 1,
            "v_e": self.v_e > 0,
            "step_min": 0 < self.step_min <= self.step_max,
            "beta": self.beta > 0,
            "epsilon1": self.epsilon1 > 0,
            "mu": self.mu > 0,
            "fast_lateral_rule": self.fast_lateral_rule in ("ellipse", "table2_fit"),
            "d_max": self.d_max > 0,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise ConfigError(bad[0], f"invalid BNWN grid parameter (all invalid: {bad}): {self}")


@dataclass(frozen=True)
class Ellipse:
    """The boundary function of each AUV (leading shape ``S``)."""

    center_x: np.ndarray  # S
    center_y: np.ndarray  # S
    theta: np.ndarray  # S, rotation theta_w [rad]
    c: np.ndarray  # S, half focal distance c_w
    a: np.ndarray  # S, semi-major axis a_w
    b: np.ndarray  # S, semi-minor axis b_w
    tau: np.ndarray  # S, axial step
    kappa: np.ndarray  # S, lateral step
    lambda_hw: np.ndarray  # S, axial density a_w / tau
    lambda_lw: np.ndarray  # S, lateral density b_w / kappa
    fast: np.ndarray  # S bool, f = 0 (v_b > v_e)

    def contains(self, x: np.ndarray, y: np.ndarray, zoom: float = 1.0) -> np.ndarray:
        """Whether points ``(x, y)`` (shape ``S + (K,)``) lie inside the ellipse scaled by ``zoom``."""
        dx, dy = x - self.center_x[..., None], y - self.center_y[..., None]
        cos, sin = np.cos(self.theta)[..., None], np.sin(self.theta)[..., None]
        along = dx * cos + dy * sin
        across = -dx * sin + dy * cos
        a, b = zoom * self.a[..., None], zoom * np.maximum(self.b, 1e-9)[..., None]
        return (along / a) ** 2 + (across / b) ** 2 <= 1.0 + 1e-9


def grid_steps(v_b: np.ndarray, params: GridParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(tau, kappa, fast)`` from the dangerous obstacle speed ``v_b`` (Definition 9, eq. 21)."""
    v_b = np.asarray(v_b, float)
    fast = v_b > params.v_e
    sign_tau = np.where(fast, -1.0, 1.0)  # (-1)^(f+1): f = 0 -> -1, f = 1 -> +1
    tau = params.e1 + sign_tau * params.psi1 * v_b
    kappa = params.e2 - sign_tau * params.psi2 * v_b
    return (
        np.clip(tau, params.step_min, params.step_max),
        np.clip(kappa, params.step_min, params.step_max),
        fast,
    )


def ellipse(
    ax: np.ndarray, ay: np.ndarray, sx: np.ndarray, sy: np.ndarray, v_b: np.ndarray, params: GridParams
) -> Ellipse:
    """The boundary ellipse between AUVs ``(ax, ay)`` and their red nodes ``(sx, sy)`` (eq. 16-25)."""
    tau, kappa, fast = grid_steps(v_b, params)
    c = 0.5 * np.hypot(sx - ax, sy - ay)
    a = c + params.beta * tau
    b = np.sqrt(np.maximum(a * a - c * c, 0.0))
    if params.fast_lateral_rule == "table2_fit":
        b = np.where(fast, c + 2.0 * kappa + tau, b)
    return Ellipse(
        center_x=0.5 * (ax + sx),
        center_y=0.5 * (ay + sy),
        theta=np.arctan2(sy - ay, sx - ax),
        c=c,
        a=a,
        b=b,
        tau=tau,
        kappa=kappa,
        lambda_hw=a / tau,
        lambda_lw=b / kappa,
        fast=fast,
    )


def _offsets(mu: float) -> tuple[np.ndarray, np.ndarray]:
    reach = int(np.ceil(2.0 * np.sqrt(mu))) - 1  # largest |m| with |m| < 2 sqrt(mu)
    steps = np.arange(-reach, reach + 1, dtype=float)
    m, n = np.meshgrid(steps, steps, indexing="ij")
    return m.ravel(), n.ravel()


def neuron_lattice(ax: np.ndarray, ay: np.ndarray, ell: Ellipse, params: GridParams) -> tuple[np.ndarray, ...]:
    """Candidate neurons of every AUV: the lattice neighbourhood inside the zoomed ellipse.

    Returns:
        ``(x, y, m, n, inside)``: positions ``S + (K,)``, lattice indices ``(K,)`` and the
        inside-ellipse mask ``S + (K,)``, with ``K = (2 reach + 1)^2`` (9 for ``mu = 1``).
    """
    m, n = _offsets(params.mu)
    cos, sin = np.cos(ell.theta)[..., None], np.sin(ell.theta)[..., None]
    da = m * ell.tau[..., None]
    dl = n * ell.kappa[..., None]
    x = ax[..., None] + da * cos - dl * sin
    y = ay[..., None] + da * sin + dl * cos
    return x, y, m, n, ell.contains(x, y, params.epsilon1)


def attraction_factor(d: np.ndarray) -> np.ndarray:
    """Eq. 8: ``alpha(D) = 1 / (3 + exp(-D))``, in (1/4, 1/3)."""
    return 1.0 / (3.0 + np.exp(-d))


def repulsion_factor(d: np.ndarray) -> np.ndarray:
    """Eq. 9 read literally: ``|e^D (2 - e^-D) / (1 + e^-D)|``."""
    e = np.exp(-d)
    return np.abs((2.0 - e) / (e * (1.0 + e)))


def pheromone(
    nx: np.ndarray,
    ny: np.ndarray,
    red_x: np.ndarray,
    red_y: np.ndarray,
    src_x: np.ndarray,
    src_y: np.ndarray,
    src_rho: np.ndarray,
    params: GridParams,
) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 7 for every candidate neuron, and which neurons are pruned.

    Args:
        nx: ``S + (K,)`` neuron positions x.
        ny: ``S + (K,)``.
        red_x: ``S`` red node of each AUV, x.
        red_y: ``S``.
        src_x: ``S + (Q,)`` repulsive sources (obstacles, teammates), NaN for none.
        src_y: ``S + (Q,)``.
        src_rho: ``S + (Q,)`` influence radius of each source.
        params: Grid parameters (``e_a``, ``e_b``, ``d_max``).

    Returns:
        ``(X, pruned)``, both ``S + (K,)``.
    """
    d_ij = np.hypot(nx - red_x[..., None], ny - red_y[..., None])
    centre = np.hypot(nx[..., :, None] - src_x[..., None, :], ny[..., :, None] - src_y[..., None, :])
    return pheromone_from_gaps(d_ij, centre - src_rho[..., None, :], params)


def pheromone_from_gaps(d_ij: np.ndarray, gap: np.ndarray, params: GridParams) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 7 from the distances already measured.

    Args:
        d_ij: ``S + (K,)`` neuron-to-red-node distances.
        gap: ``S + (K, Q)`` neuron-to-influence-boundary distances ``D_bj`` (NaN: no source).
        params: Grid parameters.

    Returns:
        ``(X, pruned)``, both ``S + (K,)``; pruned neurons lie inside an influence disk.
    """
    x = params.e_a - attraction_factor(d_ij) * d_ij
    if gap.shape[-1] == 0:
        return x, np.zeros(x.shape, bool)
    gap = np.where(np.isfinite(gap), gap, np.inf)
    pruned = np.asarray((gap <= 0.0).any(axis=-1))
    d_bj = np.maximum(gap, 1e-3)
    near = d_bj < params.d_max
    safe = np.where(near, d_bj, params.d_max)
    term = np.where(near, (1.0 / safe - 1.0 / params.d_max) * repulsion_factor(safe) / safe**2 * params.e_b, 0.0)
    return x + term.sum(axis=-1), pruned


def neighbourhood_gain(lambda_hw: np.ndarray, lambda_lw: np.ndarray) -> np.ndarray:
    """Eq. 12: ``y = 1 / (1 + exp(-sqrt(lambda_hw^2 + lambda_lw^2)))``, the step fraction toward ``Z_n``."""
    return 1.0 / (1.0 + np.exp(-np.hypot(lambda_hw, lambda_lw)))


def select_neuron(x: np.ndarray, valid: np.ndarray, chi: np.ndarray, d_ij: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 15: the valid neuron with the most pheromone; ties by smallest ``chi``, then smallest ``D_ij``.

    Args:
        x: ``S + (K,)`` pheromone.
        valid: ``S + (K,)`` candidates (inside the ellipse and workspace, unpruned).
        chi: ``S + (K,)`` angle between the neuron's direction and ``theta_w``.
        d_ij: ``S + (K,)`` distance to the red node.

    Returns:
        ``(index, any_valid)``, both ``S``; where no neuron is valid the index is 0.
    """
    # Lexicographic argmax: pheromone rounded to 1e-9 so float noise does not break ties.
    key = np.where(valid, np.round(x, 9), -np.inf)
    top = key.max(axis=-1, keepdims=True)
    tied = valid & (key >= top)
    chi_key = np.where(tied, np.round(chi, 9), np.inf)
    tied &= chi_key <= chi_key.min(axis=-1, keepdims=True)
    d_key = np.where(tied, d_ij, np.inf)
    return np.asarray(d_key.argmin(axis=-1)), np.asarray(valid.any(axis=-1))
