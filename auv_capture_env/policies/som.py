"""``som``: self-organizing-map task assignment and waypoint updates (the paper's Fig. 19 comparison).

The paper compares its BNWN planner with the SOM of its reference [13]
(Zhu & Yang style) and criticises the SOM for speed jumps (Fig. 19). This
is our reading of that SOM, run once per env step:

**Competition (task assignment).** The inputs are the K capture points,
rebuilt from the target position and ``config.capture`` (point k at
``target + r (cos a_k, sin a_k)``, ``a_k = angle_offset + 2 pi k / K``); the
neurons are the live AUVs, their weights the AUV positions. The distance
measure of AUV i to point k is

``D_ik = |p_k - q_i| + heading_weight * |wrap(bearing(q_i -> p_k) - psi_i)|``

(units; ``heading_weight`` is in units per radian, so a point behind the AUV
costs at most ``pi * heading_weight`` extra: a small penalty for the turn the
AUV must make). The inputs are presented nearest first: the pair (point,
free AUV) of least ``D`` wins, both leave the competition, and so on until
every point has a winner. "One target per AUV" makes the points distinct;
since the env requires at least K AUVs, every point gets one while at least
K AUVs live. Spare AUVs win nothing. This nearest-first presentation is
deterministic and keeps the assignment stable from step to step (a random
presentation order could swap winners on ties).

**Which point each AUV drives to.** The env counts a point as occupied only
by the AUV *the env* assigned to it (its own Hungarian assignment, exposed as
``view.point_x``/``view.point_y``), so an AUV that sits on a point the SOM
gave it but the env did not never completes the capture. Two modes:

* ``follow_env=True`` (default): the SOM competition runs every step, but
  each AUV drives to its env-assigned point; every (step, world, AUV) where
  the SOM's winner differs from the env's choice is counted in
  :attr:`SOMPolicy.disagreements`. Capture success is then comparable with
  the other policies, and the SOM's path shape (the weight update below)
  is what is being compared.
* ``follow_env=False``: each AUV drives to its SOM point (the pure SOM);
  where the two assignments differ the episode may time out uncaptured.

**Weight update (motion).** For every point k with driver j and every live
AUV i,

``w_i = q_i + sum_k eta(t) h_ijk(t) (p_k - q_i)``, with
``h = exp(-|q_i - q_j|^2 / sigma(t)^2)`` (``h = 1`` for the driver itself),

``eta(t) = max(eta_min, eta0 * eta_decay^t)`` and
``sigma(t) = max(sigma_min, sigma0 * sigma_decay^t)``, where ``t`` is the
env's step count of each world. ``w_i`` is the AUV's next waypoint, and the
commanded ground velocity is ``(w_i - q_i) / dt``: **not** limited to the
maximum speed by the SOM (the env's speed and turn limits clip it), which is
what produces the speed jumps, e.g. from full speed to ``eta * d`` when the
remaining distance ``d`` drops below ``max_speed / eta``.

**Obstacle avoidance.** The improved-APF repulsion of
:func:`~auv_capture_env.policies.apf.apf_forces` toward the driven point
(static obstacles, seen moving obstacles and teammates, through
:meth:`APFPolicy.forces <auv_capture_env.policies.apf.APFPolicy.forces>`) is
scaled by ``|w - q| / |p - q|`` (the ratio of the SOM step to the
attraction) and added to the step ``w - q``; the AUV heads along the sum at
the SOM step's speed. With no neighbour pull this is exactly the APF
direction. There are no escape kicks: the SOM may stall in an APF local
minimum. Finally the measured current is subtracted and
:func:`~auv_capture_env.policies.controller.velocity_to_action` maps the
command to the action mode. A live AUV without a point (a spare one) gets
only its neighbourhood pulls, which fade with ``sigma``: it then holds its
ground position against the current.

Everything is vectorized over worlds and AUVs; the competition loops K times
over ``(B, N, K)`` arrays.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from auv_capture_env.core.kinematics import wrap_angle
from auv_capture_env.core.params import ConfigError, EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.apf import APFPolicy
from auv_capture_env.policies.base import register_policy
from auv_capture_env.policies.controller import velocity_to_action

__all__ = ["SOMPolicy", "som_capture_points", "som_competition"]

_TINY = 1e-9


def som_capture_points(config: EnvConfig, target_x: np.ndarray, target_y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All K capture points ``(B, K)`` around targets ``(B,)``, rebuilt from ``config.capture``."""
    cap = config.capture
    angles = cap.angle_offset + 2.0 * np.pi * np.arange(cap.num_points) / cap.num_points
    return (
        np.asarray(target_x, dtype=float)[:, None] + cap.radius * np.cos(angles),
        np.asarray(target_y, dtype=float)[:, None] + cap.radius * np.sin(angles),
    )


def som_competition(
    x: np.ndarray,
    y: np.ndarray,
    heading: np.ndarray,
    alive: np.ndarray,
    point_x: np.ndarray,
    point_y: np.ndarray,
    heading_weight: float = 2.0,
) -> np.ndarray:
    """SOM winners: a distinct live AUV for each capture point, nearest first.

    Args:
        x: ``(B, N)`` AUV positions x (the neuron weights).
        y: ``(B, N)`` AUV positions y.
        heading: ``(B, N)`` AUV headings [rad].
        alive: ``(B, N)`` live AUVs; only they compete.
        point_x: ``(B, K)`` capture points x (the inputs).
        point_y: ``(B, K)`` capture points y.
        heading_weight: Penalty per radian of heading change toward the point
            [units/rad], added to the distance.

    Returns:
        ``(B, N)`` int64: the point each AUV won, ``-1`` for none. Every point
        has a distinct winner while at least K AUVs live.
    """
    b, n = x.shape
    k = point_x.shape[1]
    dx = point_x[:, None, :] - x[:, :, None]
    dy = point_y[:, None, :] - y[:, :, None]
    turn = np.abs(wrap_angle(np.arctan2(dy, dx) - heading[:, :, None]))
    cost = np.hypot(dx, dy) + heading_weight * turn  # (B, N, K)
    cost = np.where(alive[:, :, None], cost, np.inf)
    out = np.full((b, n), -1, dtype=np.int64)
    rows = np.arange(b)
    for _ in range(min(n, k)):
        flat = np.argmin(cost.reshape(b, n * k), axis=1)
        i, j = np.divmod(flat, k)
        ok = np.isfinite(cost[rows, i, j])
        out[rows[ok], i[ok]] = j[ok]
        # The winner and its input leave the competition.
        cost[rows[ok], i[ok], :] = np.inf
        cost[rows[ok], :, j[ok]] = np.inf
    return out


class SOMPolicy:
    """Self-organizing-map assignment and waypoint updates (see the module docstring).

    Args:
        eta0: Initial learning rate (the fraction of the way to the point in
            one step).
        eta_decay: Factor per env step of the learning rate.
        eta_min: Floor of the learning rate (keeps the AUVs moving).
        sigma0: Initial neighbourhood width [units].
        sigma_decay: Factor per env step of the neighbourhood width.
        sigma_min: Floor of the neighbourhood width [units].
        heading_weight: Heading-change penalty of the competition [units/rad].
        follow_env: Drive each AUV to the env's assigned point (default) rather
            than its SOM point; disagreements are counted either way.
        avoid_obstacles: Add the scaled APF repulsion.
        repulsion_gain: Gain ``eta`` of the APF repulsion.
        compensate_current: Subtract the measured current from the command.

    Attributes:
        disagreements: Number of (step, world, AUV) where the SOM winner
            differs from the env's assignment, since :meth:`reset`.
        last_assignment: The SOM assignment ``(B, N)`` of the last step.
    """

    name = "som"

    def __init__(
        self,
        eta0: float = 0.9,
        eta_decay: float = 0.99,
        eta_min: float = 0.3,
        sigma0: float = 20.0,
        sigma_decay: float = 0.9,
        sigma_min: float = 0.5,
        heading_weight: float = 2.0,
        follow_env: bool = True,
        avoid_obstacles: bool = True,
        repulsion_gain: float = 1.0,
        compensate_current: bool = True,
    ) -> None:
        for name, value, ok, rule in (
            ("eta_min", eta_min, 0.0 < eta_min <= eta0, f"in (0, eta0 = {eta0!r}]"),
            ("eta0", eta0, 0.0 < eta0 <= 1.0, "in (0, 1]"),
            ("sigma_min", sigma_min, 0.0 < sigma_min <= sigma0, f"in (0, sigma0 = {sigma0!r}]"),
            ("eta_decay", eta_decay, 0.0 < eta_decay <= 1.0, "in (0, 1]"),
            ("sigma_decay", sigma_decay, 0.0 < sigma_decay <= 1.0, "in (0, 1]"),
            ("heading_weight", heading_weight, heading_weight >= 0, ">= 0"),
        ):
            if not ok:
                raise ConfigError(name, f"must be {rule}, got {value!r}")
        self.eta0 = float(eta0)
        self.eta_decay = float(eta_decay)
        self.eta_min = float(eta_min)
        self.sigma0 = float(sigma0)
        self.sigma_decay = float(sigma_decay)
        self.sigma_min = float(sigma_min)
        self.heading_weight = float(heading_weight)
        self.follow_env = follow_env
        self.avoid_obstacles = avoid_obstacles
        self.compensate_current = compensate_current
        self._apf = APFPolicy(eta=repulsion_gain, escape=False, compensate_current=False)
        self._config: EnvConfig | None = None
        self.disagreements = 0
        self.last_assignment = np.zeros((0, 0), dtype=np.int64)

    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:
        """Start an episode of ``config`` (the SOM is deterministic; ``rng`` is not drawn from)."""
        self._config = config
        self._apf.reset(config, rng.spawn(1)[0])  # a child stream: the tie sides are unused (no kicks)
        self.disagreements = 0
        self.last_assignment = np.zeros((0, 0), dtype=np.int64)

    def eta(self, t: np.ndarray | float) -> np.ndarray:
        """Learning rate after ``t`` steps."""
        return np.maximum(self.eta_min, self.eta0 * self.eta_decay ** np.asarray(t, dtype=float))

    def sigma(self, t: np.ndarray | float) -> np.ndarray:
        """Neighbourhood width after ``t`` steps [units]."""
        return np.maximum(self.sigma_min, self.sigma0 * self.sigma_decay ** np.asarray(t, dtype=float))

    def assign(self, view: TeamView) -> np.ndarray:
        """The SOM assignment ``(B, N)`` of ``view`` (point index, ``-1`` for none)."""
        cfg = self._config or view.config
        px, py = som_capture_points(cfg, view.target_x, view.target_y)
        return som_competition(view.x, view.y, view.heading, view.alive, px, py, self.heading_weight)

    @staticmethod
    def env_assignment(view: TeamView, point_x: np.ndarray, point_y: np.ndarray) -> np.ndarray:
        """The env's assignment ``(B, N)`` as indices into the rebuilt points (nearest point to ``view.point_*``)."""
        d = np.hypot(point_x[:, None, :] - view.point_x[..., None], point_y[:, None, :] - view.point_y[..., None])
        return np.where(view.has_point, np.argmin(d, axis=-1), -1)

    def act(self, view: TeamView) -> np.ndarray:
        """Actions ``(B, N, ...)`` for every AUV."""
        cfg = self._config or view.config
        b = view.x.shape[0]
        px, py = som_capture_points(cfg, view.target_x, view.target_y)
        som = som_competition(view.x, view.y, view.heading, view.alive, px, py, self.heading_weight)
        env = self.env_assignment(view, px, py)
        self.disagreements += int(np.count_nonzero((som != env) & view.alive))
        self.last_assignment = som
        drive = env if self.follow_env else som
        has = (drive >= 0) & view.alive
        rows = np.arange(b)[:, None]
        gx = np.where(has, px[rows, np.maximum(drive, 0)], view.x)  # (B, N) driven point
        gy = np.where(has, py[rows, np.maximum(drive, 0)], view.y)

        # Weight update: the driver (h = 1) and its neighbours move toward each input.
        t = np.asarray(view.t, dtype=float)
        eta = self.eta(t)[:, None, None]
        sigma = self.sigma(t)[:, None, None]
        # onehot[b, j, k]: AUV j drives to point k.
        onehot = has[:, :, None] & (drive[:, :, None] == np.arange(px.shape[1]))
        d2 = (view.x[:, :, None] - view.x[:, None, :]) ** 2 + (view.y[:, :, None] - view.y[:, None, :]) ** 2
        h_auv = np.exp(-d2 / sigma**2)  # (B, i, j); h = 1 on the diagonal
        h = np.einsum("bij,bjk->bik", h_auv, onehot.astype(float))  # (B, i, k)
        h = np.where(view.alive[:, :, None], h, 0.0)
        ex = px[:, None, :] - view.x[:, :, None]
        ey = py[:, None, :] - view.y[:, :, None]
        sx = np.add.reduce(eta * h * ex, axis=-1)  # step w - q, (B, N)
        sy = np.add.reduce(eta * h * ey, axis=-1)

        if self.avoid_obstacles:
            f = self._apf.forces(dataclasses.replace(view, point_x=gx, point_y=gy))
            scale = np.hypot(sx, sy) / np.maximum(np.hypot(f.att_x, f.att_y), _TINY)
            ux, uy = sx + scale * (f.fx - f.att_x), sy + scale * (f.fy - f.att_y)
            norm = np.hypot(ux, uy)
            inv = np.where(norm > _TINY, np.hypot(sx, sy) / np.maximum(norm, _TINY), 0.0)
            sx, sy = ux * inv, uy * inv

        vx, vy = sx / cfg.dt, sy / cfg.dt  # not limited to max_speed here: the env's limits clip it
        if self.compensate_current:
            vx = vx - view.current_u
            vy = vy - view.current_v
        vx = np.where(view.alive, vx, 0.0)
        vy = np.where(view.alive, vy, 0.0)
        return velocity_to_action(cfg, view.heading, vx, vy)


register_policy(
    "som", SOMPolicy, "self-organizing-map assignment and waypoint updates (the paper's Fig. 19 comparison)"
)
