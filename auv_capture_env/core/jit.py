"""Compiled kernels for the hot parts of a step (numba), bit-identical to the numpy reference.

At small batch sizes (the B = 1 PettingZoo env) a step costs what its numpy
calls cost, not what its arithmetic costs: the sonar's ray test and the
swept collision test alone were some forty small array operations over
``(B, N, beams, C)`` and ``(B, N, C)`` pairs. Each kernel here does the
arithmetic of the numpy code it replaces in one compiled loop, with the same
floating-point operations in the same order and without fast-math, so its
results are bit-identical to that code, which stays as the reference:

* :func:`sonar_dense`: the sonar (:func:`~auv_capture_env.core.sensors.sonar_ranges`);
* :func:`swept_dense`: the swept contact tests of
  :meth:`~auv_capture_env.core.step.Simulator.step`, walls included;
* :func:`occupancy`: :func:`~auv_capture_env.core.capture.occupancy`;
* :func:`gather_observations`: the last pass of the observation builder;
* :func:`compile_kernel`: the same compilation for kernels of the layers
  above (the env's reward parts).

``tests/test_jit.py`` checks the agreement on random worlds and on whole
rollouts. The kernels are used when numba can be imported and the
environment variable ``AUV_CAPTURE_JIT`` is not ``0``; otherwise the numpy
reference runs, with the same results, more slowly. :data:`ENABLED` says
which, and is read at every call.

Compiled code is cached on disk, so only the first run on a machine pays
the compilation (about two seconds). The cache lives outside the installed
package (:func:`kernel_cache_dir`: ``AUV_CAPTURE_CACHE_DIR``, else
``NUMBA_CACHE_DIR``, else the user's cache folder), never beside this file:
files that pip did not install would outlive ``pip uninstall`` in
``site-packages`` and shadow a later editable install as a namespace
package. Without a writable cache folder the kernels are compiled in every
process.
"""

from __future__ import annotations

import math
import os
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "ENABLED",
    "compile_kernel",
    "gather_observations",
    "kernel_cache_dir",
    "occupancy",
    "sonar_dense",
    "swept_dense",
]


def kernel_cache_dir() -> Path | None:
    """The folder for the compiled kernels' cache, created if needed; ``None`` if none is writable.

    In order: ``AUV_CAPTURE_CACHE_DIR``; numba's own ``NUMBA_CACHE_DIR``;
    ``auv_capture_env/numba`` in the user's cache folder (``XDG_CACHE_HOME``
    or ``~/.cache``; ``LOCALAPPDATA`` on Windows).
    """
    chosen = os.environ.get("AUV_CAPTURE_CACHE_DIR") or os.environ.get("NUMBA_CACHE_DIR")
    if chosen:
        folder = Path(chosen)
    else:
        if sys.platform == "win32":
            base = os.environ.get("LOCALAPPDATA") or str(Path.home() / "AppData" / "Local")
        else:
            base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        folder = Path(base) / "auv_capture_env" / "numba"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (OSError, RuntimeError):  # RuntimeError: Path.home() without a home directory
        return None
    return folder if os.access(folder, os.W_OK | os.X_OK) else None


def _load_numba() -> Callable[..., Any] | None:
    if os.environ.get("AUV_CAPTURE_JIT", "1").strip() == "0":
        return None
    try:
        from numba import njit
    except ImportError as exc:  # pragma: no cover - numba is a dependency; this guards exotic platforms
        warnings.warn(
            f"numba could not be imported ({exc}); auv_capture_env runs its numpy reference instead "
            "(the same results, slower). Set AUV_CAPTURE_JIT=0 to choose that without this warning.",
            stacklevel=2,
        )
        return None

    from numba.core import config as numba_config

    cache_dir = kernel_cache_dir()

    def compile_with_cache(function: Callable[..., Any]) -> Callable[..., Any]:
        if cache_dir is None:  # nowhere to write: compile in every process rather than beside the package
            return njit(cache=False, nogil=True, error_model="numpy")(function)
        # numba picks the folder when the function is decorated; point it at ours only for this
        # call, so that other numba code in the process keeps its own setting.
        saved = getattr(numba_config, "CACHE_DIR", "")
        setattr(numba_config, "CACHE_DIR", str(cache_dir))  # noqa: B010 - set at run time, unknown to the type stubs
        try:
            return njit(cache=True, nogil=True, error_model="numpy")(function)
        except RuntimeError:  # no cache locator accepted the folder: compile every run
            return njit(cache=False, nogil=True, error_model="numpy")(function)
        finally:
            setattr(numba_config, "CACHE_DIR", saved)  # noqa: B010

    return compile_with_cache


_njit = _load_numba()
ENABLED: bool = _njit is not None
"""Whether the compiled kernels are in use (numba present and ``AUV_CAPTURE_JIT != 0``)."""


def _sonar_dense(
    x: np.ndarray,
    y: np.ndarray,
    ch: np.ndarray,
    sh: np.ndarray,
    cb: np.ndarray,
    sb: np.ndarray,
    circle_x: np.ndarray,
    circle_y: np.ndarray,
    circle_r2: np.ndarray,
    reach2: np.ndarray,
    check_inside: bool,
    sonar_range: float,
    width: float,
    height: float,
) -> np.ndarray:
    """Ranges ``(B, N, R)`` of every ray against every circle and the walls, capped to ``[0, sonar_range]``.

    Same arithmetic as the dense pass of
    :func:`~auv_capture_env.core.sensors.sonar_ranges`, which documents the
    arguments; ``circle_r2`` is ``(B, N, C)``, ``reach2`` its
    :func:`~auv_capture_env.core.sensors.sonar_cull_bounds` (the same shape),
    and ``check_inside`` says that a wreck may rest inside a circle (the ray
    then returns 0).
    """
    b, n = x.shape
    num_beams = cb.shape[0]
    num_circles = circle_x.shape[1]
    out = np.empty((b, n, num_beams))
    near_wall = (sonar_range, width - sonar_range, height - sonar_range)
    # The circles in reach of the current AUV, as positions in circle order.
    gx = np.empty(num_circles)
    gy = np.empty(num_circles)
    c = np.empty(num_circles)
    for w in range(b):
        for i in range(n):
            xi, yi = x[w, i], y[w, i]
            inside = False
            kept = 0
            for j in range(num_circles):
                ox = circle_x[w, j] - xi
                oy = circle_y[w, j] - yi
                d2 = ox * ox + oy * oy
                cj = d2 - circle_r2[w, i, j]
                if cj <= 0:
                    inside = True
                # A circle out of reach (or hidden: reach2 = -inf) can only give a
                # range the cap replaces by sonar_range: skip it.
                elif d2 > reach2[w, i, j]:
                    continue
                gx[kept], gy[kept], c[kept] = ox, oy, cj
                kept += 1
            walls = xi < near_wall[0] or yi < near_wall[0] or xi > near_wall[1] or yi > near_wall[2]
            for k in range(num_beams):
                ux = ch[w, i] * cb[k] - sh[w, i] * sb[k]
                uy = sh[w, i] * cb[k] + ch[w, i] * sb[k]
                best = math.inf
                for j in range(kept):
                    q = gx[j] * ux + gy[j] * uy
                    root = q * abs(q) - c[j]
                    if root >= 0:  # a negative root is a miss (NaN in the numpy pass)
                        near = q - math.sqrt(root)
                        if near < best:
                            best = near
                if check_inside and inside:
                    best = 0.0
                if walls:
                    tx = abs(((width - xi) if ux >= 0 else xi) / ux)
                    ty = abs(((height - yi) if uy >= 0 else yi) / uy)
                    if tx < best:
                        best = tx
                    if ty < best:
                        best = ty
                if best > sonar_range:
                    best = sonar_range
                out[w, i, k] = best if best >= 0.0 else 0.0  # np.maximum keeps -0.0
    return out


def _swept_dense(
    x0: np.ndarray,
    y0: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    circle_x: np.ndarray,
    circle_y: np.ndarray,
    circle_dx: np.ndarray,
    circle_dy: np.ndarray,
    reach: np.ndarray,
    reach2: np.ndarray,
    alive: np.ndarray,
    num_obstacle_columns: int,
    min_clearance: np.ndarray,
    width: float,
    height: float,
    body_radius: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Earliest contact fractions of a step: every (AUV, circle) pair ``(B, N, C)``, per AUV ``(B, N)``, walls ``(B, N)``.

    Same arithmetic as
    :func:`~auv_capture_env.core.collisions.first_contact_offsets` on every
    pair, followed by the clearance update of
    :func:`~auv_capture_env.core.contacts.swept_contacts_dense`
    (``min_clearance`` is lowered in place to the surface gap of each live
    AUV to its nearest obstacle); dead AUVs get ``inf``. The walls are
    :func:`~auv_capture_env.core.collisions.boundary_contact`'s test.
    """
    b, n = x0.shape
    num_circles = circle_x.shape[1]
    s_all = np.empty((b, n, num_circles))
    s_min = np.empty((b, n))
    s_wall = np.empty((b, n))
    lo_x, hi_x, lo_y, hi_y = body_radius, width - body_radius, body_radius, height - body_radius
    margin = 1e-9 * (width + height)
    for w in range(b):
        for i in range(n):
            s_wall[w, i] = _wall_contact(x0[w, i], y0[w, i], dx[w, i], dy[w, i], lo_x, hi_x, lo_y, hi_y)
            first = math.inf
            if not alive[w, i]:
                for j in range(num_circles):
                    s_all[w, i, j] = math.inf
                s_min[w, i] = first
                continue
            gap_min = math.inf
            for j in range(num_circles):
                gx = circle_x[w, j] - x0[w, i]
                gy = circle_y[w, j] - y0[w, i]
                c = (gx * gx + gy * gy) - reach2[w, i, j]
                rdx = dx[w, i] - circle_dx[w, j]
                rdy = dy[w, i] - circle_dy[w, j]
                a = rdx * rdx + rdy * rdy
                bb = gx * rdx + gy * rdy
                root = bb * bb - a * c
                s = math.inf
                if c <= 0:
                    s = 0.0
                elif root >= 0 and a > 0:
                    t = (bb - math.sqrt(root)) / a
                    if t >= 0 and t <= 1:
                        s = t
                s_all[w, i, j] = s
                if s < first:
                    first = s
                # The clearance record uses np.hypot's value; sqrt(d2) (within
                # rounding of it) decides cheaply which gaps could be the least.
                if j < num_obstacle_columns and math.sqrt(gx * gx + gy * gy) - reach[w, i, j] <= gap_min + margin:
                    gap = math.hypot(gx, gy) - reach[w, i, j]
                    if gap < gap_min:
                        gap_min = gap
            s_min[w, i] = first
            if gap_min < min_clearance[w, i]:
                min_clearance[w, i] = gap_min
    return s_all, s_min, s_wall


def _wall_contact(
    x0: float, y0: float, dx: float, dy: float, lo_x: float, hi_x: float, lo_y: float, hi_y: float
) -> float:
    x1, y1 = x0 + dx, y0 + dy
    if not (x1 < lo_x or x1 > hi_x or y1 < lo_y or y1 > hi_y):
        return math.inf
    sx = (lo_x - x0) / dx if dx < 0 else ((hi_x - x0) / dx if dx > 0 else math.inf)
    sy = (lo_y - y0) / dy if dy < 0 else ((hi_y - y0) / dy if dy > 0 else math.inf)
    s = sx if sx <= sy else sy
    s = s if s >= 0.0 else 0.0
    return s if s <= 1.0 else 1.0


def _gather_observations(
    src: np.ndarray, index_a: np.ndarray, index_b: np.ndarray, scale: np.ndarray, low: np.ndarray, high: np.ndarray
) -> np.ndarray:
    """``clip(float32((src[:, a] - src[:, b]) * scale), low, high)`` ``(B, D)``, one pass.

    The observation builder's map from its per-world source vector to the
    layout (see ``ObservationBuilder.observations``); ``low`` and ``high``
    are float32 and as long as ``index_a``.
    """
    b = src.shape[0]
    size = index_a.shape[0]
    out = np.empty((b, size), dtype=np.float32)
    for w in range(b):
        for d in range(size):
            v = np.float32((src[w, index_a[d]] - src[w, index_b[d]]) * scale[d])
            if v > high[d]:  # np.minimum then np.maximum, NaN-free inputs
                v = high[d]
            if v < low[d]:
                v = low[d]
            out[w, d] = v
    return out


def _occupancy(
    auv_x: np.ndarray,
    auv_y: np.ndarray,
    alive: np.ndarray,
    assignment: np.ndarray,
    point_x: np.ndarray,
    point_y: np.ndarray,
    occupy_distance: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`~auv_capture_env.core.capture.occupancy`, which documents it, in one pass."""
    b, n = auv_x.shape
    num_points = point_x.shape[1]
    point_occupied = np.zeros((b, num_points), dtype=np.bool_)
    auv_occupies = np.zeros((b, n), dtype=np.bool_)
    distance = np.zeros((b, n))
    for w in range(b):
        for i in range(n):
            k = assignment[w, i]
            if k < 0:
                continue
            d = math.hypot(point_x[w, k] - auv_x[w, i], point_y[w, k] - auv_y[w, i])
            distance[w, i] = d
            if alive[w, i] and d <= occupy_distance:
                auv_occupies[w, i] = True
                point_occupied[w, k] = True
    return point_occupied, auv_occupies, distance


def compile_kernel(function: Callable[..., Any]) -> Callable[..., Any]:
    """``function`` compiled like this module's kernels when :data:`ENABLED`, else ``function`` itself.

    For kernels that belong to a layer above the core (the env's reward parts).
    """
    return function if _njit is None else _njit(function)


if _njit is not None:
    _wall_contact = _njit(_wall_contact)  # called from swept_dense, so compiled first
    sonar_dense = _njit(_sonar_dense)
    swept_dense = _njit(_swept_dense)
    gather_observations = _njit(_gather_observations)
    occupancy = _njit(_occupancy)
else:
    sonar_dense = _sonar_dense
    swept_dense = _swept_dense
    gather_observations = _gather_observations
    occupancy = _occupancy
