"""Per-agent observations and the global state, batched over worlds.

Normalization: positions by the workspace size, relative offsets by the
workspace diagonal, speeds by ``auv.max_speed``, sonar ranges by
``sensors.sonar_range``. Teammates are listed in agent order (skipping
oneself), in the world frame. Measured values that noise could push past the
declared bounds are clipped to them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from auv_capture_env.core.currents import max_current_speed
from auv_capture_env.core.geometry import EpisodeGeometry, episode_geometry
from auv_capture_env.core.jit import kernel, prange
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.random import RandomSource
from auv_capture_env.core.sensors import beam_angles, sonar_ranges
from auv_capture_env.core.state import WorldState
from auv_capture_env.env.knowledge import knowledge_fields, knowledge_observations
from auv_capture_env.env.vector_layout import Field, VectorLayout

__all__ = ["ObservationBuilder", "observation_layout", "state_layout"]


def _current_bound(config: EnvConfig) -> float:
    c = max_current_speed(config.current) + 4 * config.sensors.current_noise_std
    return max(1.0, c / config.auv.max_speed)


def observation_layout(config: EnvConfig) -> VectorLayout:
    """The observation layout of one agent for ``config``."""
    n = config.auv.count
    cb = _current_bound(config)
    ground = (config.auv.max_speed + max_current_speed(config.current)) / config.auv.max_speed
    tb = max(1.0, config.target.speed / config.auv.max_speed)
    return VectorLayout(
        [
            Field("position", 2, 0.0, 1.0, "own (x / width, y / height)"),
            Field("heading", 2, -1.0, 1.0, "own (cos, sin) of heading"),
            Field("speed", 1, 0.0, 1.0, "own water-relative speed / max_speed"),
            Field("ground_velocity", 2, -ground, ground, "own ground velocity of the last step / max_speed"),
            Field("current", 2, -cb, cb, "current measured at own position / max_speed"),
            Field("capture_point", 3, -1.0, 1.0, "assigned point (dx, dy, distance) / diagonal; zeros if none"),
            Field("target", 4, -tb, tb, "target (dx, dy) / diagonal, target velocity / max_speed"),
            Field("teammates", 3 * (n - 1), -1.0, 1.0, "per other AUV in agent order: (dx, dy) / diagonal, alive"),
            Field(
                "sonar",
                config.sensors.num_beams,
                0.0,
                1.0,
                "sonar ranges / sonar_range, beams from right to left of the heading",
            ),
            Field("status", 4, 0.0, 1.0, "has a point, occupies it, fraction of points occupied, time left"),
            *knowledge_fields(config),
        ]
    )


def state_layout(config: EnvConfig) -> VectorLayout:
    """The global state layout (for centralized critics) for ``config``."""
    n, k = config.auv.count, config.capture.num_points
    m, o = config.static_obstacles.num_obstacles, config.moving_obstacles.num_obstacles
    cb = _current_bound(config)
    vb = max(1.0, max(config.moving_obstacles.speed_range[1], config.target.speed) / config.auv.max_speed)
    big = 1.0 + max(config.static_obstacles.radius_range[1], 1.0)
    return VectorLayout(
        [
            Field("auv_position", 2 * n, 0.0, 1.0, "per AUV (x / width, y / height)"),
            Field("auv_heading", 2 * n, -1.0, 1.0, "per AUV (cos, sin)"),
            Field("auv_speed", n, 0.0, 1.0, "per AUV speed / max_speed"),
            Field("auv_alive", n, 0.0, 1.0, "per AUV 1 if not scrapped"),
            Field("auv_current", 2 * n, -cb, cb, "true current at each AUV / max_speed"),
            Field("target", 4, -vb, vb, "target (x / width, y / height, vx, vy / max_speed)"),
            Field("capture_points", 2 * k, -1.0, 2.0, "per point (x / width, y / height)"),
            Field("occupied", k, 0.0, 1.0, "per point 1 if occupied"),
            Field("static_obstacles", 3 * m, -big, big, "per obstacle (x / width, y / height, radius / diagonal)"),
            Field("moving_obstacles", 5 * o, -vb, vb, "per obstacle (x / width, y / height, vx, vy / max_speed, radius / diagonal)"),
            Field("time_left", 1, 0.0, 1.0, "1 - t / max_steps"),
        ]
    )  # fmt: skip


# The numpy reference of a compiled kernel (below): kept alike by design, checked by tests/test_jit.py.
def observation_vectors_numpy(
    x: np.ndarray, y: np.ndarray, cos_h: np.ndarray, sin_h: np.ndarray, speed: np.ndarray,
    ground_vx: np.ndarray, ground_vy: np.ndarray, current_u: np.ndarray, current_v: np.ndarray,
    point_x: np.ndarray, point_y: np.ndarray, assignment: np.ndarray, point_distance: np.ndarray,
    alive: np.ndarray, occupies: np.ndarray, sonar: np.ndarray, target_x: np.ndarray, target_y: np.ndarray,
    target_vx: np.ndarray, target_vy: np.ndarray, occupied: np.ndarray, t: np.ndarray,
    inv_points: float, inv_max_steps: float,
    index_a: np.ndarray, index_b: np.ndarray, scale: np.ndarray, low: np.ndarray, high: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """The default observation fields ``(B, N * D0)`` float32 of :meth:`ObservationBuilder.observations` (the numpy reference).

    One flat source vector per world holds the quantities involved (per AUV:
    ``x, y, cos, sin, speed, ground vx, vy, current u, v, point x, y, point
    distance, alive, has a point, occupies``; the sonar ranges; then target
    ``x, y, vx, vy``, the occupied fraction, the time left and a zero), and
    every entry is ``clip(float32((src[a] - src[b]) * scale), low, high)``
    with the index maps ``a``, ``b`` and ``scale`` built once per config
    (``low`` and ``high`` float32, as long as ``index_a``). Noise (and extreme
    configs) can push measured values past the declared bounds; the clip
    keeps every observation in its space.
    """
    b = x.shape[0]
    has = assignment >= 0
    rows = np.arange(b)[:, None]
    # Without a point, the "point" is the AUV itself, so its offset is 0.
    px = np.where(has, point_x[rows, assignment], x)
    py = np.where(has, point_y[rows, assignment], y)
    # Per-world scalars go in as (B, 1) columns.
    frac = np.add.reduce(occupied, axis=1, keepdims=True) * inv_points
    time_left = np.maximum(1.0 - t[:, None] * inv_max_steps, 0.0)
    src = np.concatenate(
        [
            x, y, cos_h, sin_h, speed, ground_vx, ground_vy, current_u, current_v, px, py, point_distance,
            alive, has, occupies, sonar.reshape(b, -1), target_x[:, None], target_y[:, None],
            target_vx[:, None], target_vy[:, None], frac, time_left, np.zeros((b, 1)),
        ],
        axis=1,
    )  # fmt: skip
    out = np.subtract(src[:, index_a], src[:, index_b])
    out *= scale
    obs = out.astype(np.float32)
    np.minimum(obs, high, out=obs)
    return np.maximum(obs, low, out=obs)


def _observation_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`observation_vectors`, values beyond the bounds included."""
    b, n, k, beams = (int(v) for v in rng.integers(1, 6, 4))
    width = 15 * n + n * beams + 7
    size = int(rng.integers(1, 80))
    low = rng.uniform(-2, 0, size).astype(np.float32)
    per_auv = [rng.normal(0, 3, (b, n)) for _ in range(9)]
    return (
        *per_auv, rng.normal(0, 3, (b, k)), rng.normal(0, 3, (b, k)), rng.integers(-1, k, (b, n)),
        rng.uniform(0, 5, (b, n)), rng.random((b, n)) < 0.8, rng.random((b, n)) < 0.5,
        rng.uniform(0, 3, (b, n, beams)), *rng.normal(0, 3, (4, b)), rng.random((b, k)) < 0.5,
        rng.integers(0, 300, b), 1.0 / k, float(1.0 / rng.uniform(10, 300)),
        rng.integers(0, width, size), rng.integers(0, width, size), rng.uniform(-2, 2, size),
        low, low + rng.uniform(0, 3, size).astype(np.float32),
    )  # fmt: skip


# Kernel/reference pair with observation_vectors_numpy: alike by design (AGENTS.md, "Kernels mirror numpy");
# tests/test_jit.py checks observation_vectors against it bit for bit.
@kernel(reference=observation_vectors_numpy, example=_observation_example, parallel=True)
def observation_vectors(
    x: np.ndarray, y: np.ndarray, cos_h: np.ndarray, sin_h: np.ndarray, speed: np.ndarray,
    ground_vx: np.ndarray, ground_vy: np.ndarray, current_u: np.ndarray, current_v: np.ndarray,
    point_x: np.ndarray, point_y: np.ndarray, assignment: np.ndarray, point_distance: np.ndarray,
    alive: np.ndarray, occupies: np.ndarray, sonar: np.ndarray, target_x: np.ndarray, target_y: np.ndarray,
    target_vx: np.ndarray, target_vy: np.ndarray, occupied: np.ndarray, t: np.ndarray,
    inv_points: float, inv_max_steps: float,
    index_a: np.ndarray, index_b: np.ndarray, scale: np.ndarray, low: np.ndarray, high: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """:func:`observation_vectors_numpy`, which documents it, in one compiled pass (bit-identical)."""
    b, n = x.shape
    beams = sonar.shape[2]
    size = index_a.shape[0]
    s0 = 15 * n + n * beams
    sources = np.empty((b, s0 + 7))  # one source vector per world: worlds may run on different threads
    out = np.empty((b, size), dtype=np.float32)
    for w in prange(b):
        src = sources[w]
        for i in range(n):
            src[i] = x[w, i]
            src[n + i] = y[w, i]
            src[2 * n + i] = cos_h[w, i]
            src[3 * n + i] = sin_h[w, i]
            src[4 * n + i] = speed[w, i]
            src[5 * n + i] = ground_vx[w, i]
            src[6 * n + i] = ground_vy[w, i]
            src[7 * n + i] = current_u[w, i]
            src[8 * n + i] = current_v[w, i]
            k = assignment[w, i]
            src[9 * n + i] = point_x[w, k] if k >= 0 else x[w, i]
            src[10 * n + i] = point_y[w, k] if k >= 0 else y[w, i]
            src[11 * n + i] = point_distance[w, i]
            src[12 * n + i] = 1.0 if alive[w, i] else 0.0
            src[13 * n + i] = 1.0 if k >= 0 else 0.0
            src[14 * n + i] = 1.0 if occupies[w, i] else 0.0
            for r in range(beams):
                src[15 * n + i * beams + r] = sonar[w, i, r]
        held = 0
        for p in range(occupied.shape[1]):
            if occupied[w, p]:
                held += 1
        src[s0] = target_x[w]
        src[s0 + 1] = target_y[w]
        src[s0 + 2] = target_vx[w]
        src[s0 + 3] = target_vy[w]
        src[s0 + 4] = held * inv_points
        src[s0 + 5] = max(1.0 - t[w] * inv_max_steps, 0.0)
        src[s0 + 6] = 0.0
        for d in range(size):
            v = np.float32((src[index_a[d]] - src[index_b[d]]) * scale[d])
            if v > high[d]:  # np.minimum then np.maximum, NaN-free inputs
                v = high[d]
            if v < low[d]:
                v = low[d]
            out[w, d] = v
    return out


class ObservationBuilder:
    """Builds observations ``(B, N, D)`` and global states ``(B, S)`` from world states.

    Args:
        config: The world configuration.
    """

    def __init__(self, config: EnvConfig) -> None:
        self.config = config
        self.layout = observation_layout(config)
        self.state_layout = state_layout(config)
        w, h = config.workspace.width, config.workspace.height
        self._w, self._h, self._diag = w, h, math.hypot(w, h)
        n = config.auv.count
        # others[i] = indices of every AUV but i, in agent order.
        self._others = np.array([[j for j in range(n) if j != i] for i in range(n)], dtype=np.int64).reshape(n, n - 1)
        self._beams = beam_angles(config.sensors)
        self._beam_trig = (np.cos(self._beams), np.sin(self._beams))
        self._build_gather()
        self._offsets = {name: sl.start for name, sl in self.layout.slices.items()}
        self._inv_points = 1.0 / config.capture.num_points
        self._inv_max_steps = 1.0 / config.max_steps

    def sonar(
        self,
        state: WorldState,
        rng: RandomSource,
        geometry: EpisodeGeometry | None = None,
        heading_trig: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> np.ndarray:
        """Sonar ranges ``(B, N, beams)`` [units] of every AUV.

        Args:
            state: World state.
            rng: Generator for range noise.
            geometry: The worlds' :func:`~auv_capture_env.core.geometry.episode_geometry`
                (the sonar's squared radii and culling bounds); ``None`` builds it for this call.
            heading_trig: ``(cos, sin)`` of the AUVs' headings, if the caller has them.
        """
        a, s, m = state.auvs, state.static_obstacles, state.moving_obstacles
        if geometry is None:
            geometry = episode_geometry(self.config, state)
        cx = np.concatenate([s.x, m.x, a.x], axis=1)
        cy = np.concatenate([s.y, m.y, a.y], axis=1)
        return sonar_ranges(
            a.x, a.y, a.heading, cx, cy, geometry.sonar_r2, self.config.sensors, self.config.workspace, rng,
            beams=self._beams, alive=a.alive, cull=geometry.sonar_cull,
            beam_trig=self._beam_trig, heading_trig=heading_trig,
        )  # fmt: skip

    def measured_current(
        self, true_u: np.ndarray, true_v: np.ndarray, rng: RandomSource
    ) -> tuple[np.ndarray, np.ndarray]:
        """Current as each AUV's sensor reads it (true value plus optional noise)."""
        std = self.config.sensors.current_noise_std
        if std > 0:
            return true_u + rng.normal(0.0, std, true_u.shape), true_v + rng.normal(0.0, std, true_v.shape)
        return true_u, true_v

    def observations(
        self,
        state: WorldState,
        sonar: np.ndarray,
        current_u: np.ndarray,
        current_v: np.ndarray,
        heading_trig: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> np.ndarray:
        """Observations ``(B, N, D)`` float32.

        Every entry is ``(src[a] - src[b]) * scale`` over one flat per-world
        source vector of the quantities involved (precomputed index maps ``a``,
        ``b`` and ``scale``; :func:`observation_vectors_numpy`), built and
        gathered in one compiled pass however many fields the layout has.

        Args:
            state: World state.
            sonar: ``(B, N, beams)`` sonar ranges from :meth:`sonar`.
            current_u: ``(B, N)`` measured current x.
            current_v: ``(B, N)`` measured current y.
            heading_trig: ``(cos, sin)`` of the AUVs' headings, if the caller has them.
        """
        a, cap, tgt = state.auvs, state.capture, state.target
        b, n = a.x.shape
        cos_h, sin_h = (np.cos(a.heading), np.sin(a.heading)) if heading_trig is None else heading_trig
        out = observation_vectors(
            a.x, a.y, cos_h, sin_h, a.speed, a.ground_vx, a.ground_vy, current_u, current_v,
            cap.x, cap.y, cap.assignment, cap.distance, a.alive, cap.auv_occupies, sonar,
            tgt.x, tgt.y, tgt.vx, tgt.vy, cap.occupied, state.t, self._inv_points, self._inv_max_steps,
            self._gather_a, self._gather_b, self._gather_scale, self._low_flat, self._high_flat,
        ).reshape(b, n, self._gathered)  # fmt: skip
        known = knowledge_observations(self.config, state)
        return out if known is None else np.concatenate([out, known], axis=-1)

    def _build_gather(self) -> None:
        """Index maps and scales from the source vector of :meth:`observations` to the layout."""
        cfg, lay = self.config, self.layout
        n, beams = cfg.auv.count, cfg.sensors.num_beams
        per_auv = (
            "x",
            "y",
            "cos",
            "sin",
            "speed",
            "gvx",
            "gvy",
            "cu",
            "cv",
            "px",
            "py",
            "pdist",
            "alive",
            "has",
            "occ",
        )
        base = {name: k * n for k, name in enumerate(per_auv)}
        sonar0 = len(per_auv) * n
        s0 = sonar0 + n * beams
        scalar = {name: s0 + k for k, name in enumerate(("tx", "ty", "tvx", "tvy", "frac", "time_left", "zero"))}
        zero = scalar["zero"]
        inv_v, inv_d = 1.0 / cfg.auv.max_speed, 1.0 / self._diag
        # The gather covers the default fields; the optional knowledge fields come after them.
        gathered = lay.size - sum(f.size for f in knowledge_fields(cfg))
        self._gathered = gathered
        ga = np.zeros((n, gathered), dtype=np.int64)
        gb = np.full((n, gathered), zero, dtype=np.int64)
        sc = np.zeros((n, gathered))
        for i in range(n):  # runs once per config, not per step
            own = {name: base[name] + i for name in per_auv}
            entries: list[tuple[int, int, float]] = [
                (own["x"], zero, 1.0 / self._w), (own["y"], zero, 1.0 / self._h),
                (own["cos"], zero, 1.0), (own["sin"], zero, 1.0), (own["speed"], zero, inv_v),
                (own["gvx"], zero, inv_v), (own["gvy"], zero, inv_v), (own["cu"], zero, inv_v), (own["cv"], zero, inv_v),
                (own["px"], own["x"], inv_d), (own["py"], own["y"], inv_d), (own["pdist"], zero, inv_d),
                (scalar["tx"], own["x"], inv_d), (scalar["ty"], own["y"], inv_d),
                (scalar["tvx"], zero, inv_v), (scalar["tvy"], zero, inv_v),
            ]  # fmt: skip
            for j in self._others[i]:
                entries += [
                    (base["x"] + j, own["x"], inv_d),
                    (base["y"] + j, own["y"], inv_d),
                    (base["alive"] + j, zero, 1.0),
                ]
            entries += [(sonar0 + i * beams + r, zero, 1.0 / cfg.sensors.sonar_range) for r in range(beams)]
            entries += [(own["has"], zero, 1.0), (own["occ"], zero, 1.0), (scalar["frac"], zero, 1.0),
                        (scalar["time_left"], zero, 1.0)]  # fmt: skip
            if len(entries) != gathered:  # pragma: no cover - the layout and this map must agree
                raise AssertionError(f"observation map has {len(entries)} entries, layout {gathered}")
            for d, (ia, ib, scale) in enumerate(entries):
                ga[i, d], gb[i, d], sc[i, d] = ia, ib, scale
        self._gather_a = ga.reshape(-1)
        self._gather_b = gb.reshape(-1)
        self._gather_scale = sc.reshape(-1)
        self._low_flat = np.tile(lay.low[:gathered].astype(np.float32), n)
        self._high_flat = np.tile(lay.high[:gathered].astype(np.float32), n)

    def global_state(self, state: WorldState, true_u: np.ndarray, true_v: np.ndarray) -> np.ndarray:
        """Global state ``(B, S)`` float32 (true current, no sensor noise)."""
        cfg, lay = self.config, self.state_layout
        a, cap, tgt = state.auvs, state.capture, state.target
        s, m = state.static_obstacles, state.moving_obstacles
        b = a.x.shape[0]
        vmax, w, h, diag = cfg.auv.max_speed, self._w, self._h, self._diag
        parts = [
            np.stack([a.x / w, a.y / h], axis=-1).reshape(b, -1),
            np.stack([np.cos(a.heading), np.sin(a.heading)], axis=-1).reshape(b, -1),
            a.speed / vmax,
            a.alive.astype(np.float64),
            np.stack([true_u, true_v], axis=-1).reshape(b, -1) / vmax,
            np.stack([tgt.x / w, tgt.y / h, tgt.vx / vmax, tgt.vy / vmax], axis=-1),
            np.stack([cap.x / w, cap.y / h], axis=-1).reshape(b, -1),
            cap.occupied.astype(np.float64),
            np.stack([s.x / w, s.y / h, s.radius / diag], axis=-1).reshape(b, -1),
            np.stack([m.x / w, m.y / h, m.vx / vmax, m.vy / vmax, m.radius / diag], axis=-1).reshape(b, -1),
            np.clip(1.0 - state.t / cfg.max_steps, 0.0, 1.0)[:, None],
        ]
        out = np.concatenate(parts, axis=1).astype(np.float32)
        return np.clip(out, lay.low, lay.high)
