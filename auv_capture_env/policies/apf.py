"""``apf``: the improved artificial potential field baseline of the paper's comparisons.

Every AUV is pulled toward its assigned capture point and pushed away from
the static obstacles, the moving obstacles it sees and the other AUVs, with
the Ge-Cui goal-distance-scaled repulsion (our reading of the paper's
improved APF, ref. [27], which it does not specify):

* attraction ``F_att = k_att (q_g - q)``;
* per obstacle with surface distance ``rho = |q - c| - r - body < rho0``:
  ``F_rep1 = eta (1/rho - 1/rho0) rho_g^n / rho^2`` along the unit vector
  obstacle -> AUV, and ``F_rep2 = (n/2) eta (1/rho - 1/rho0)^2 rho_g^(n-1)``
  along AUV -> goal, where ``rho_g = |q_g - q|``. With ``n = 2`` both vanish
  at the goal, so a goal next to an obstacle stays reachable.

The AUV heads along ``F / |F|`` at ``min(max_speed, rho_g)`` (the paper's step
``s = 5`` that lands on the point), with the measured current subtracted as
in :class:`~auv_capture_env.policies.simple.GreedyPolicy`, through
:func:`~auv_capture_env.policies.controller.velocity_to_action`.

Escape from local minima (our variant; the paper's ref. [27] does not say
which it uses): an AUV is *stalled* when ``|F|`` is tiny compared with its
attraction, or when its distance to the goal has not improved by
``progress_tol`` for ``stall_steps`` steps. A stalled AUV gets a tangential
kick for ``kick_steps`` steps: a push perpendicular to the normal of its
nearest obstacle, of ``kick_gain`` times the attraction. The side is the one
the goal already lies on (the sign of the cross product of the normal and
the goal direction), so that the kick goes round the obstacle the short way;
in an exactly symmetric setting it is a per-AUV side drawn once per episode
from the policy's generator (never the global one). The side is kept for the
whole kick.

Everything is vectorized over worlds, AUVs and obstacles: the obstacles of
every kind are stacked into one ``(B, N, K)`` set of circles.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from auv_capture_env.core.params import ConfigError, EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.base import register_policy
from auv_capture_env.policies.controller import ground_velocity_to_action
from auv_capture_env.policies.wrappers import VVSWrapper

__all__ = ["APFForces", "APFPolicy", "apf_forces"]

_TINY = 1e-9


@dataclass(frozen=True)
class APFForces:
    """Forces on every AUV of B worlds, each array ``(B, N)``.

    Attributes:
        fx: Total force x (attraction plus every repulsion).
        fy: Total force y.
        att_x: Attraction x.
        att_y: Attraction y.
        normal_x: Unit vector from the nearest obstacle to the AUV, x (0 where
            there is no obstacle at all).
        normal_y: Same, y.
        nearest: Surface distance to the nearest obstacle (``inf`` if none).
        nearest_reach: Contact distance of the nearest obstacle (0 if none).
    """

    fx: np.ndarray
    fy: np.ndarray
    att_x: np.ndarray
    att_y: np.ndarray
    normal_x: np.ndarray
    normal_y: np.ndarray
    nearest: np.ndarray
    nearest_reach: np.ndarray


def apf_forces(
    x: np.ndarray,
    y: np.ndarray,
    goal_x: np.ndarray,
    goal_y: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    reach: np.ndarray,
    rho0: np.ndarray | float,
    k_att: float = 1.0,
    eta: float = 1.0,
    n: float = 2.0,
    rho_min: float = 1e-3,
) -> APFForces:
    """Improved-APF forces on points ``(x, y)`` from circles, vectorized.

    Args:
        x: ``(B, N)`` AUV positions x.
        y: ``(B, N)`` AUV positions y.
        goal_x: ``(B, N)`` goals x.
        goal_y: ``(B, N)`` goals y.
        cx: ``(B, N, K)`` circle centres x; ``NaN`` marks an absent circle.
        cy: ``(B, N, K)`` circle centres y.
        reach: ``(B, N, K)`` contact distance of each circle (its radius plus
            the AUV's body radius), so that ``rho = |q - c| - reach``.
        rho0: Influence distance, a scalar or broadcastable to ``(B, N, K)``.
        k_att: Attraction gain.
        eta: Repulsion gain.
        n: Exponent of the goal-distance factor (``n = 2`` in the paper).
        rho_min: Surface distances are clamped to at least this (inside or
            touching a circle the repulsion stays finite).

    Returns:
        The forces and the normal of the nearest circle.
    """
    gx, gy = goal_x - x, goal_y - y
    rho_g = np.hypot(gx, gy)
    inv_g = 1.0 / np.maximum(rho_g, _TINY)
    ugx, ugy = gx * inv_g, gy * inv_g
    att_x, att_y = k_att * gx, k_att * gy

    present = np.isfinite(cx) & np.isfinite(cy) & np.isfinite(reach)
    dx = np.where(present, x[..., None] - np.where(present, cx, 0.0), 0.0)
    dy = np.where(present, y[..., None] - np.where(present, cy, 0.0), 0.0)
    dist = np.hypot(dx, dy)
    inv_d = np.where(dist > _TINY, 1.0 / np.maximum(dist, _TINY), 0.0)
    nx, ny = dx * inv_d, dy * inv_d  # obstacle -> AUV
    rho_raw = np.where(present, dist - np.where(present, reach, 0.0), np.inf)
    rho = np.maximum(rho_raw, rho_min)
    rho0 = np.broadcast_to(np.asarray(rho0, dtype=float), rho.shape)
    active = present & (rho < rho0)
    excess = np.where(active, 1.0 / rho - 1.0 / rho0, 0.0)  # (B, N, K), 0 outside the influence
    rg = rho_g[..., None]
    rep1 = eta * excess * rg**n / rho**2
    rep2 = 0.5 * n * eta * excess**2 * rg ** (n - 1.0)
    rep1_x = np.add.reduce(rep1 * nx, axis=-1)
    rep1_y = np.add.reduce(rep1 * ny, axis=-1)
    rep2_sum = np.add.reduce(rep2, axis=-1)
    fx = att_x + rep1_x + rep2_sum * ugx
    fy = att_y + rep1_y + rep2_sum * ugy

    if rho.shape[-1]:
        k = np.argmin(rho_raw, axis=-1)[..., None]
        nearest = np.take_along_axis(rho_raw, k, axis=-1)[..., 0]
        normal_x = np.take_along_axis(nx, k, axis=-1)[..., 0]
        normal_y = np.take_along_axis(ny, k, axis=-1)[..., 0]
        nearest_reach = np.where(np.isfinite(nearest), np.take_along_axis(reach, k, axis=-1)[..., 0], 0.0)
    else:
        nearest = np.full(x.shape, np.inf)
        normal_x = np.zeros(x.shape)
        normal_y = np.zeros(x.shape)
        nearest_reach = np.zeros(x.shape)
    return APFForces(fx, fy, att_x, att_y, normal_x, normal_y, nearest, nearest_reach)


class APFPolicy:
    """Improved artificial potential field with escape kicks (see the module docstring).

    Args:
        k_att: Attraction gain (default 1).
        eta: Repulsion gain (default 1: with ``n = 2`` the repulsion is
            comparable with the attraction a few units from an obstacle at
            any goal distance, since both scale with ``rho_g``).
        n: Exponent of the goal-distance factor (paper: 2; ``n > 1`` keeps
            the repulsion zero at the goal).
        rho0: Influence distance of static obstacles, or ``None`` for the
            turning radius R (paper: ``rho0 = R = 10``).
        rho0_moving: Influence distance of seen moving obstacles, or ``None``
            for ``2 R`` (they may move faster than the AUVs).
        rho0_team: Influence distance of the other AUVs (live ones and
            wrecks, which stay collision circles), or ``None`` for ``R / 2``;
            their contact distance is twice the body radius.
        compensate_current: Current compensation: ``True``/``"subtract"``, ``"vvs"`` or
            ``False``/``"none"`` (see :func:`~auv_capture_env.policies.controller.compensate`).
        escape: Use the escape kicks (off: plain improved APF, which may
            stall in a local minimum).
        stall_force: A net force below this fraction of the attraction
            counts as a stall (the ``|F| < eps`` test, made scale-free).
        stall_steps: Steps without progress that count as a stall (k = 5).
        progress_tol: Least decrease of the best distance to the goal that
            counts as progress [units].
        kick_steps: Length of one tangential kick [steps].
        kick_gain: Size of the kick relative to the attraction.
        goal_tolerance: No kicks within this distance of the goal, or
            ``None`` for the capture's occupy distance ``D_min``.
        anticipate: Also kick when the nearest obstacle blocks the straight
            line to the goal within ``block_distance`` (the head-on approach
            into an on-axis local minimum, which a turning-radius vehicle
            can no longer leave once it is at the equilibrium).
        block_distance: Surface distance of that test, or ``None`` for the
            static influence distance ``rho0``.
    """

    name = "apf"

    def __init__(
        self,
        k_att: float = 1.0,
        eta: float = 1.0,
        n: float = 2.0,
        rho0: float | None = None,
        rho0_moving: float | None = None,
        rho0_team: float | None = None,
        compensate_current: bool | str = True,
        escape: bool = True,
        stall_force: float = 0.05,
        stall_steps: int = 5,
        progress_tol: float = 0.5,
        kick_steps: int = 3,
        kick_gain: float = 1.5,
        goal_tolerance: float | None = None,
        anticipate: bool = True,
        block_distance: float | None = None,
    ) -> None:
        for name, value, ok, rule in (
            ("k_att", k_att, k_att > 0, "> 0"),
            ("eta", eta, eta >= 0, ">= 0"),
            ("stall_steps", stall_steps, stall_steps >= 1, ">= 1"),
            ("kick_steps", kick_steps, kick_steps >= 1, ">= 1"),
        ):
            if not ok:
                raise ConfigError(name, f"must be {rule}, got {value!r}")
        self.k_att = float(k_att)
        self.eta = float(eta)
        self.n = float(n)
        self.rho0 = rho0
        self.rho0_moving = rho0_moving
        self.rho0_team = rho0_team
        self.compensate_current = compensate_current
        self.escape = escape
        self.stall_force = float(stall_force)
        self.stall_steps = int(stall_steps)
        self.progress_tol = float(progress_tol)
        self.kick_steps = int(kick_steps)
        self.kick_gain = float(kick_gain)
        self.goal_tolerance = goal_tolerance
        self.anticipate = anticipate
        self.block_distance = block_distance
        self._config: EnvConfig | None = None
        self._tie_side = np.ones(1)
        self._shape: tuple[int, ...] | None = None
        self._best = np.zeros((0, 0))
        self._since = np.zeros((0, 0), dtype=np.int64)
        self._kick_left = np.zeros((0, 0), dtype=np.int64)
        self._kick_side = np.zeros((0, 0))
        self._last: tuple[np.ndarray, ...] | None = None

    # ------------------------------------------------------------------ #

    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:
        """Start an episode of ``config``; the tie-break sides come from ``rng``."""
        self._config = config
        self._tie_side = np.where(rng.random(config.auv.count) < 0.5, -1.0, 1.0)
        self._shape = None
        self._last = None

    def _influences(self, cfg: EnvConfig) -> tuple[float, float, float]:
        r = cfg.auv.turn_radius
        return (
            r if self.rho0 is None else float(self.rho0),
            2.0 * r if self.rho0_moving is None else float(self.rho0_moving),
            0.5 * r if self.rho0_team is None else float(self.rho0_team),
        )

    def forces(self, view: TeamView) -> APFForces:
        """The APF forces on every AUV of ``view`` (no escape kick)."""
        cfg = self._config or view.config
        b, n = view.x.shape
        body = cfg.auv.body_radius
        rho0_s, rho0_m, rho0_t = self._influences(cfg)
        m = view.static_x.shape[1]
        o = view.moving_x.shape[2]
        # Other AUVs as circles, without oneself.
        eye = np.eye(n, dtype=bool)[None]
        tx = np.where(eye, np.nan, np.broadcast_to(view.x[:, None, :], (b, n, n)))
        ty = np.where(eye, np.nan, np.broadcast_to(view.y[:, None, :], (b, n, n)))
        cx = np.concatenate([np.broadcast_to(view.static_x[:, None, :], (b, n, m)), view.moving_x, tx], axis=2)
        cy = np.concatenate([np.broadcast_to(view.static_y[:, None, :], (b, n, m)), view.moving_y, ty], axis=2)
        reach = np.concatenate(
            [
                np.broadcast_to(view.static_r[:, None, :], (b, n, m)) + body,
                view.moving_r + body,
                np.full((b, n, n), 2.0 * body),
            ],
            axis=2,
        )
        rho0 = np.concatenate([np.full(m, rho0_s), np.full(o, rho0_m), np.full(n, rho0_t)])
        return apf_forces(view.x, view.y, view.point_x, view.point_y, cx, cy, reach, rho0, self.k_att, self.eta, self.n)

    def desired_ground_velocity(self, view: TeamView) -> tuple[np.ndarray, np.ndarray]:
        """The potential field's ground velocity for every AUV (``(B, N)`` each), before current compensation."""
        cfg = self._config or view.config
        shape = view.x.shape
        gx, gy = view.point_x - view.x, view.point_y - view.y
        rho_g = np.hypot(gx, gy)
        if self._shape != shape:
            self._shape = shape
            self._best = rho_g.copy()
            self._since = np.zeros(shape, dtype=np.int64)
            self._kick_left = np.zeros(shape, dtype=np.int64)
            self._kick_side = np.zeros(shape)
        f = self.forces(view)
        fx, fy = f.fx, f.fy
        tol = cfg.capture.occupy_distance if self.goal_tolerance is None else float(self.goal_tolerance)
        block = self._influences(cfg)[0] if self.block_distance is None else float(self.block_distance)

        if self.escape:
            improved = rho_g < self._best - self.progress_tol
            self._best = np.where(improved, rho_g, self._best)
            self._since = np.where(improved, 0, self._since + 1)
            att = np.hypot(f.att_x, f.att_y)
            weak = np.hypot(fx, fy) < self.stall_force * att
            eligible = view.has_point & view.alive & (rho_g > tol) & np.isfinite(f.nearest)
            # Head-on: the straight line to the goal runs into the nearest obstacle, close ahead. Plain APF
            # then only brakes along that line into the on-axis equilibrium; kicking now leaves room to turn.
            ahead = -(f.normal_x * gx + f.normal_y * gy)  # > 0: the obstacle is on the goal's side
            centre = f.nearest + f.nearest_reach  # distance to the obstacle's centre
            lateral = np.abs(f.normal_x * gy - f.normal_y * gx) * centre / np.maximum(rho_g, _TINY)
            blocked = (
                self.anticipate & (f.nearest < block) & (ahead > 0) & (lateral < f.nearest_reach) & (rho_g > centre)
            )
            start = eligible & (self._kick_left == 0) & (weak | blocked | (self._since >= self.stall_steps))
            # The side the goal lies on, seen from the obstacle normal; ties use the episode's drawn side.
            cross = f.normal_x * gy - f.normal_y * gx
            tie = np.abs(cross) <= 1e-6 * np.maximum(rho_g, 1.0)
            side = np.where(tie, self._tie_side[None, : shape[1]], np.sign(cross))
            self._kick_side = np.where(start, side, self._kick_side)
            self._kick_left = np.where(start, self.kick_steps, self._kick_left)
            self._since = np.where(start, 0, self._since)
            kicking = eligible & (self._kick_left > 0)
            # Tangent: the normal turned by +-90 degrees.
            tx, ty = -f.normal_y * self._kick_side, f.normal_x * self._kick_side
            fx = np.where(kicking, fx + self.kick_gain * att * tx, fx)
            fy = np.where(kicking, fy + self.kick_gain * att * ty, fy)
            self._kick_left = np.maximum(self._kick_left - 1, 0)

        norm = np.hypot(fx, fy)
        inv = np.where(norm > _TINY, 1.0 / np.maximum(norm, _TINY), 0.0)
        speed = np.minimum(cfg.auv.max_speed, rho_g)
        vx, vy = fx * inv * speed, fy * inv * speed
        self._last = (view.x[0].copy(), view.y[0].copy(), (fx * inv)[0], (fy * inv)[0], view.alive[0].copy())
        return vx, vy

    def act(self, view: TeamView) -> np.ndarray:
        """Actions ``(B, N, ...)`` for every AUV."""
        cfg = self._config or view.config
        return ground_velocity_to_action(cfg, view, *self.desired_ground_velocity(view), self.compensate_current)

    def overlays(self) -> list[dict[str, Any]]:
        """The last force direction of every live AUV of world 0, as short polylines (world units)."""
        if self._last is None:
            return []
        x, y, ux, uy, alive = self._last
        out: list[dict[str, Any]] = []
        for i in np.flatnonzero(alive):
            xy = np.array([[x[i], y[i]], [x[i] + 10.0 * ux[i], y[i] + 10.0 * uy[i]]])
            out.append({"kind": "polyline", "xy": xy, "agent": int(i), "label": "APF force" if i == 0 else None})
        return out


register_policy("apf", APFPolicy, "improved artificial potential field (goal-distance-scaled repulsion, escape kicks)")


def _apf_reactive(**kwargs: Any) -> APFPolicy:
    policy = APFPolicy(**{"anticipate": False, **kwargs})
    policy.name = "apf-reactive"
    return policy


register_policy("apf-reactive", _apf_reactive, "improved APF that kicks only once stalled (no head-on anticipation)")


register_policy(
    "apf+vvs", lambda **kw: VVSWrapper(APFPolicy(**kw)), "improved APF with the paper's VVS current compensation"
)
