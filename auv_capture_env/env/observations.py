"""Per-agent observations and the global state, batched over worlds.

Normalization: positions by the workspace size, relative offsets by the
workspace diagonal, speeds by ``auv.max_speed``, sonar ranges by
``sensors.sonar_range``. Teammates are listed in agent order (skipping
oneself), in the world frame. Measured values that noise could push past the
declared bounds are clipped to them.
"""

from __future__ import annotations

import math

import numpy as np

from auv_capture_env.core.currents import max_current_speed
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.sensors import beam_angles, sonar_ranges
from auv_capture_env.core.state import WorldState
from auv_capture_env.env.layout import Field, VectorLayout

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
        ]
    )


def state_layout(config: EnvConfig) -> VectorLayout:
    """The global state layout (for centralized critics) for ``config``."""
    n, k = config.auv.count, config.capture.num_points
    m, o = config.static_obstacles.num_obstacles, config.moving_obstacles.count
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
        self._self_index = np.arange(n) + config.static_obstacles.num_obstacles + config.moving_obstacles.count
        self._beams = beam_angles(config.sensors)
        self._views: dict[str, np.ndarray] | None = None
        self._r2_src: np.ndarray | None = None
        self._r2 = np.zeros((1, 1, 0))
        self._others_t = np.ascontiguousarray(self._others.T)
        self._offsets = {name: sl.start for name, sl in self.layout.slices.items()}

    def sonar(self, state: WorldState, rng: np.random.Generator) -> np.ndarray:
        """Sonar ranges ``(B, N, beams)`` [units] of every AUV."""
        a, s, m = state.auvs, state.static_obstacles, state.moving_obstacles
        cx = np.concatenate([s.x, m.x, a.x], axis=1)
        cy = np.concatenate([s.y, m.y, a.y], axis=1)
        return sonar_ranges(
            a.x, a.y, a.heading, cx, cy, self._sonar_r2(state), self.config.sensors, self.config.workspace, rng,
            beams=self._beams, alive=a.alive,
        )  # fmt: skip

    def _sonar_r2(self, state: WorldState) -> np.ndarray:
        """Squared radii ``(B, N, C)`` of the circles each AUV's sonar sees (itself hidden); cached per episode."""
        s = state.static_obstacles
        if self._r2_src is not s.radius:
            a, m = state.auvs, state.moving_obstacles
            body = np.full(a.x.shape, self.config.auv.body_radius)
            r = np.concatenate([s.radius, m.radius, body], axis=1)
            r2 = np.repeat((r * r)[:, None, :], a.x.shape[1], axis=1)
            r2[:, np.arange(a.x.shape[1]), self._self_index] = -np.inf
            self._r2, self._r2_src = r2, s.radius
        return self._r2

    def measured_current(
        self, true_u: np.ndarray, true_v: np.ndarray, rng: np.random.Generator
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
    ) -> np.ndarray:
        """Observations ``(B, N, D)`` float32.

        Args:
            state: World state.
            sonar: ``(B, N, beams)`` sonar ranges from :meth:`sonar`.
            current_u: ``(B, N)`` measured current x.
            current_v: ``(B, N)`` measured current y.
        """
        cfg = self.config
        a, cap, tgt = state.auvs, state.capture, state.target
        b, n = a.x.shape
        inv_v, inv_d = 1.0 / cfg.auv.max_speed, 1.0 / self._diag
        has = cap.assignment >= 0
        rows = np.arange(b)[:, None]
        v = self._column_views(b)
        # Features are written row by row into a persistent feature-major
        # (D, B, N) buffer: every write is one ufunc into a contiguous row (no
        # temporaries to stack, no strided stores, no views built per step,
        # which dominate at B = 1); one cast-and-transpose copy gives (B, N, D).
        mul = np.multiply
        mul(a.x, 1.0 / self._w, out=v["x"])
        mul(a.y, 1.0 / self._h, out=v["y"])
        np.cos(a.heading, out=v["cos"])
        np.sin(a.heading, out=v["sin"])
        mul(a.speed, inv_v, out=v["speed"])
        mul(a.ground_vx, inv_v, out=v["gvx"])
        mul(a.ground_vy, inv_v, out=v["gvy"])
        mul(current_u, inv_v, out=v["cu"])
        mul(current_v, inv_v, out=v["cv"])
        point_scale = has * inv_d
        mul(cap.x[rows, cap.assignment] - a.x, point_scale, out=v["pdx"])
        mul(cap.y[rows, cap.assignment] - a.y, point_scale, out=v["pdy"])
        mul(cap.distance, inv_d, out=v["pdist"])
        mul(tgt.x[:, None] - a.x, inv_d, out=v["tdx"])
        mul(tgt.y[:, None] - a.y, inv_d, out=v["tdy"])
        mul(tgt.vx[:, None], inv_v, out=v["tvx"])
        mul(tgt.vy[:, None], inv_v, out=v["tvy"])
        if n > 1:
            others = self._others_t  # (N-1, N): row k holds the k-th teammate of each AUV
            mx, my = v["mate_dx"], v["mate_dy"]
            np.subtract(a.x[:, others].swapaxes(0, 1), a.x, out=mx)
            np.subtract(a.y[:, others].swapaxes(0, 1), a.y, out=my)
            mul(mx, inv_d, out=mx)
            mul(my, inv_d, out=my)
            np.copyto(v["mate_alive"], a.alive[:, others].swapaxes(0, 1))
        mul(sonar.transpose(2, 0, 1), 1.0 / cfg.sensors.sonar_range, out=v["sonar"])
        np.copyto(v["has"], has)
        np.copyto(v["occupies"], cap.auv_occupies)
        mul(np.add.reduce(cap.occupied, axis=1)[:, None], 1.0 / cap.occupied.shape[1], out=v["fraction"])
        np.maximum(1.0 - state.t[:, None] * (1.0 / cfg.max_steps), 0.0, out=v["time_left"])
        out = np.array(v["all"].transpose(1, 2, 0), dtype=np.float32, order="C")
        # Noise (and extreme configs) can push measured values past the declared
        # bounds; one clip of the whole array keeps every observation in its space.
        np.minimum(out, self.layout.high, out=out)
        return np.maximum(out, self.layout.low, out=out)

    def _column_views(self, b: int) -> dict[str, np.ndarray]:
        """Row views into a persistent ``(D, B, N)`` buffer, one per written feature (rebuilt when B changes)."""
        if self._views is not None and self._views["all"].shape[1] == b:
            return self._views
        n = self.config.auv.count
        buf = np.zeros((self.layout.size, b, n))
        i = self._offsets
        views = {"all": buf}
        for name, col in (
            ("x", i["position"]), ("y", i["position"] + 1), ("cos", i["heading"]), ("sin", i["heading"] + 1),
            ("speed", i["speed"]), ("gvx", i["ground_velocity"]), ("gvy", i["ground_velocity"] + 1),
            ("cu", i["current"]), ("cv", i["current"] + 1), ("pdx", i["capture_point"]),
            ("pdy", i["capture_point"] + 1), ("pdist", i["capture_point"] + 2), ("tdx", i["target"]),
            ("tdy", i["target"] + 1), ("tvx", i["target"] + 2), ("tvy", i["target"] + 3), ("has", i["status"]),
            ("occupies", i["status"] + 1), ("fraction", i["status"] + 2), ("time_left", i["status"] + 3),
        ):  # fmt: skip
            views[name] = buf[col]
        j, m = i["teammates"], 3 * (n - 1)
        views["mate_dx"] = buf[j : j + m : 3]
        views["mate_dy"] = buf[j + 1 : j + m : 3]
        views["mate_alive"] = buf[j + 2 : j + m : 3]
        views["sonar"] = buf[self.layout.slices["sonar"]]
        self._views = views
        return views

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
