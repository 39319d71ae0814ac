"""Where the re-laid paper scenarios put their two crossing obstacles (prints the YAML entries).

The paper (Section VI-A, Table 2) has a fast obstacle (about 14.14 per step)
crossing AUV 1's path around iterations 18-21 and a slow one (about 7.07)
crossing AUV 4's around iterations 13-16, inside the S-angle. It publishes no
tracks, so we lay them out by rule, not by outcome:

* the AUV's path is its red-node chain, planned offline from its nominal start
  (no start jitter) around the static map, flown at E1 = 5 per iteration
  through the water, holding the chain with VVS in the scenario's current (so
  each of the three scenarios gets its own timing);
* the contact point ``P`` is where that path is at the contact iteration: the
  last of Table 2's rows (21 for AUV 1, 16 for AUV 4), since the rows are the
  iterations at which DJ has recognised the obstacle that is about to cross;
* the obstacle crosses the path at ``P`` at that iteration, at 135 degrees to
  the AUV's direction of approach (from the path's point ``APPROACH``
  iterations earlier to ``P``; a red node may lie in between), so that it
  comes from ahead and stays inside the sonar cone while it closes in, from
  the side of the path away from the AUV's obstacle group;
* it patrols the line through ``P`` up to 100 either side (cut at the walls),
  phased so that it passes ``P`` at the contact iteration
  (:func:`auv_capture_env.core.crossing.patrol_through`).

Run ``python docs/lay_paper_crossings.py`` to print the entries the three
``configs/paper_*_current.yaml`` files hold (and the start headings along
each AUV's first leg, which they use).
"""

from __future__ import annotations

import math

import numpy as np

from auv_capture_env.core.config import config_to_dict
from auv_capture_env.core.crossing import patrol_through
from auv_capture_env.core.currents import current_velocity, init_current_field
from auv_capture_env.env.parallel_env import AUVCaptureEnv
from auv_capture_env.policies import make_policy
from auv_capture_env.scenarios import load_scenario

CROSSINGS = (  # (AUV index, speed, contact iteration, side: +1 left of the path, -1 right)
    (0, 10.0 * math.sqrt(2.0), 21, +1),
    (3, 5.0 * math.sqrt(2.0), 16, -1),
)
CROSSING_ANGLE = 0.75 * math.pi  # between the obstacle's velocity and the AUV's direction
HALF_LENGTH = 100.0
STEP = 5.0  # E1
APPROACH = 8  # iterations over which the direction of approach is taken


def nominal_paths(scenario: str) -> list[np.ndarray]:
    """Every AUV's red-node polyline from its nominal start (no jitter, no moving obstacles)."""
    data = config_to_dict(load_scenario(scenario))
    data["auv"]["start_jitter"] = 0.0
    data["moving_obstacles"] = {"count": 0}
    env = AUVCaptureEnv(config=data)
    env.reset(seed=0)
    policy = make_policy("bnwn")
    policy.reset(env.config, np.random.default_rng(0))
    policy.act(env.team_view())
    return [c.polyline for c in policy.chains[0]]


def point_at(polyline: np.ndarray, arc: float) -> tuple[np.ndarray, np.ndarray]:
    """The point at arc length ``arc`` along a polyline, and the unit direction there."""
    seg = np.diff(polyline, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    k = int(np.searchsorted(np.cumsum(lengths), arc))
    k = min(k, len(seg) - 1)
    u = seg[k] / lengths[k]
    return polyline[k] + (arc - lengths[:k].sum()) * u, u


def flown(scenario: str, polyline: np.ndarray, iterations: int) -> np.ndarray:
    """Where an AUV is at each iteration flying ``polyline`` at ``STEP`` through the water with VVS.

    Its ground speed along the leg is ``sqrt(STEP^2 - c_n^2) + c_l`` (eq. 28)
    with the scenario's current ``c`` where and when it is.
    """
    cfg = load_scenario(scenario)
    field = init_current_field(cfg.current, cfg.workspace, np.random.default_rng(0), 1)
    out, arc = [], 0.0
    for t in range(iterations + 1):
        p, u = point_at(polyline, arc)
        out.append(p)
        cu, cv = current_velocity(
            cfg.current, cfg.workspace, field, np.array([[p[0]]]), np.array([[p[1]]]), np.array([t])
        )
        c_l, c_n = float(cu[0, 0] * u[0] + cv[0, 0] * u[1]), float(-cu[0, 0] * u[1] + cv[0, 0] * u[0])
        arc += math.sqrt(max(STEP * STEP - c_n * c_n, 0.0)) + c_l
    return np.array(out)


def crab(scenario: str, p: np.ndarray, u: np.ndarray, t: int) -> float:
    """Heading offset [rad] from the ground track of an AUV holding direction ``u`` with VVS at ``p``."""
    cfg = load_scenario(scenario)
    field = init_current_field(cfg.current, cfg.workspace, np.random.default_rng(0), 1)
    cu, cv = current_velocity(cfg.current, cfg.workspace, field, np.array([[p[0]]]), np.array([[p[1]]]), np.array([t]))
    c_n = float(-cu[0, 0] * u[1] + cv[0, 0] * u[0])
    return -math.asin(max(-1.0, min(1.0, c_n / STEP)))


def main() -> int:
    """Print the patrol entries of the three paper scenarios."""
    for scenario in ("paper_no_current", "paper_static_current", "paper_dynamic_current"):
        print(f"# {scenario}")
        lay(scenario)
    return 0


def lay(scenario: str) -> None:
    """Print the two patrol entries of one scenario."""
    cfg = load_scenario(scenario)
    paths = nominal_paths(scenario)
    print(f"# start headings along the first legs: {[round(math.atan2(*(q[1] - q[0])[::-1]), 4) for q in paths]}")
    for auv, speed, t_c, side in CROSSINGS:
        track = flown(scenario, paths[auv], t_c)
        p, before = track[t_c], track[t_c - APPROACH]
        u = (p - before) / np.hypot(*(p - before))
        n = np.array([-u[1], u[0]])
        # The obstacle comes from the `side` of the path: its velocity has a component toward -side n.
        h = math.cos(CROSSING_ANGLE) * u - side * math.sin(CROSSING_ANGLE) * n
        ax, ay, ex, ey, phase, direction = (
            float(v)
            for v in patrol_through(
                p[0], p[1], h[0], h[1], speed, float(t_c), HALF_LENGTH, 5.0, cfg.workspace.width, cfg.workspace.height
            )
        )
        ground = np.hypot(*(track[t_c] - track[t_c - 1]))
        rel = ground * u - speed * h
        bearing = math.degrees(math.atan2(rel @ n, rel @ u) - crab(scenario, p, u, t_c))
        print(
            f"    # AUV {auv + 1}: contact at iteration {t_c} at ({p[0]:.1f}, {p[1]:.1f}), seen at bearing"
            f" {bearing:.0f} deg off its heading"
        )
        print(
            f"    - {{motion: patrol, position: [{ax:.2f}, {ay:.2f}], end: [{ex:.2f}, {ey:.2f}], speed: {speed:.2f},"
            f" radius: 5, phase: {phase:.4f}{', clockwise: true' if direction < 0 else ''}}}"
        )


if __name__ == "__main__":
    raise SystemExit(main())
