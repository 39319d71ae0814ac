"""Which part of BNWN avoids the moving obstacles: the paper's mechanism, our extras, or DJ.

Runs ``bnwn`` variants on the same seeded episodes of the crossing scenarios
and prints success, collision and DJ figures per scenario and variant:

* ``paper``: the paper's mechanism only. DJ (algorithm box, ``arrival``
  reading) sets ``v_b``, so the grid's ``tau`` / ``kappa`` set the step to the
  chosen neuron; the centre neuron (waiting) is offered while DJ flags an
  obstacle; only the obstacles DJ flags are eq. 7 sources, at their sighted
  positions (``predict_moving=False, repel_moving="dangerous",
  hold_on_threat=False, swept_moving=False, wall_guard=False,
  reflect_walls=False, share_sightings=False``).
* ``paper+predict``: plus our prediction of moving obstacles (``predict_moving``).
* ``paper+repel_all``: plus every moving obstacle in view as a source (``repel_moving="all"``).
* ``paper+hold_on_threat``: plus waiting whenever a moving source is predicted near (``hold_on_threat``).
* ``paper+geometry``: the paper's sources (only what DJ flags) with our
  prediction, swept distances, wall guard and wall reflection; ``paper+geometry-dj`` the same
  without DJ (so without moving sources: DJ is what picks them).
* ``all``: the default ``bnwn`` (every extra on).
* ``all-swept`` / ``all-wall_guard`` / ``all-reflect``: the default without the
  swept distance to moving sources (``swept_moving``), without the wall guard
  (``wall_guard``) or with predicted obstacles passing through the walls
  (``reflect_walls=False``); ``all-hold_on_threat``: waiting offered only while
  DJ flags an obstacle, as in the paper; ``all-share_sightings``: each AUV knows only
  the moving obstacles its own sonar saw.
* ``all+dj_literal``: the default with DJ read literally (``dj_reading="literal"``).
* ``all+landing_clearance``: the default, but an AUV gives up landing on or
  holding its capture point while a moving obstacle is predicted within 8 of
  it (``landing_clearance=8.0``; for the pursuit scenarios, where the target
  drags the points across the obstacles' paths).
* ``all-hold_along_heading``: the default without cutting the landing and hold command to
  its component along the AUV's heading (``hold_along_heading=0``; the default cuts it where
  the current is slower than 1.5 per step, issue 32: an AUV facing away from its point stops
  and drifts instead of swimming away from it); ``all+hold_along_heading`` cuts it under any
  current (``inf``).
* ``all-dj`` and ``paper-dj``: ``use_dj=False``, DJ never fires (``v_b = 0``).
* ``all+pace``: the default with the pace stage and the line forecast
  (``pace=True, line_forecast=True``, issue 32): each AUV takes only the
  fraction of its chosen step that keeps clear of the patrols fitted to the
  sightings (forecast back and forth) and of the forecast obstacles over a
  half turn plus two steps. ``all+pace-line_forecast`` without the line
  forecast, ``all+line_forecast`` the line forecast alone;
  ``all+pace-receding`` forecasts the return pass of every fitted patrol in
  sight, not only of those going away from the AUV; ``all+pace-forecast``
  keeps clear of the fitted patrols only; ``all+pace+ghosts`` follows a
  patrol out of sight at 6 phases over its stretched extent;
  ``all+pace+needs_turn`` fits only tracks seen turning round;
  ``all+pace-patrol_only`` slows down for the forecast obstacles too, not
  only for a fitted patrol's return; ``all+pace+turnable`` takes only a pace
  whose water velocity is within the step's turn of the heading.
* ``all+oracle_tracking`` and ``all+oracle_sensing``: diagnostics of the
  sensing, not planner settings. The default planner gets a view in which
  every live AUV sees, every step, each moving obstacle that some AUV's sonar
  has seen once in the episode (``oracle_tracking``: sighted obstacles are
  never lost or mispredicted afterwards), or every moving obstacle from the
  first step (``oracle_sensing``). The gap between ``all`` and these rows is
  what the sonar's field of view costs the planner; the gap left under them
  is the planner's own.

    python benchmarks/bnwn_ablation.py --seeds 100 --out benchmarks/bnwn_ablation.md
    python benchmarks/bnwn_ablation.py --seeds 100 --seed 6000 --scenarios random_easy --current 0.25 \
        --variants all,all+pace   # a uniform current instead of the scenario's
    python benchmarks/bnwn_ablation.py --quick   # smoke test

A collision episode is one in which any AUV was lost; "DJ fired" is the
share of episodes in which DJ flagged an obstacle for some AUV.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _machine import cpu_model

from auv_capture_env.core.views import TeamView
from auv_capture_env.env.parallel_env import AUVCaptureEnv
from auv_capture_env.policies import make_policy
from auv_capture_env.policies.base import policy_rng
from auv_capture_env.policies.bnwn.params import PAPER_AVOIDANCE
from auv_capture_env.scenarios import load_scenario

PAPER: dict[str, Any] = dict(PAPER_AVOIDANCE)  # the bnwn-paper policy
GEOMETRY: dict[str, Any] = {"predict_moving": True, "swept_moving": True, "wall_guard": True, "reflect_walls": True}
VARIANTS: dict[str, dict[str, Any]] = {
    "paper": PAPER,
    "paper+predict": {**PAPER, "predict_moving": True},
    "paper+repel_all": {**PAPER, "repel_moving": "all"},
    "paper+hold_on_threat": {**PAPER, "hold_on_threat": True},
    "paper+geometry": {**PAPER, **GEOMETRY},
    "paper+geometry-dj": {**PAPER, **GEOMETRY, "use_dj": False},
    "all": {},
    "all-swept": {"swept_moving": False},
    "all-wall_guard": {"wall_guard": False},
    "all-reflect": {"reflect_walls": False},
    "all-share_sightings": {"share_sightings": False},
    "all-hold_on_threat": {"hold_on_threat": False},
    "all+dj_literal": {"dj_reading": "literal"},
    "all+landing_clearance": {"landing_clearance": 8.0},
    "all+hold_along_heading": {"hold_along_heading": float("inf")},
    "all-hold_along_heading": {"hold_along_heading": 0.0},
    "all-dj": {"use_dj": False},
    "paper-dj": {**PAPER, "use_dj": False},
    "all+pace": {"pace": True, "line_forecast": True},
    "all+pace-line_forecast": {"pace": True},
    "all+line_forecast": {"line_forecast": True},
    "all+pace-receding": {"pace": True, "line_forecast": True, "pace_receding": False},
    "all+pace-forecast": {"pace": True, "line_forecast": True, "pace_forecast": False},
    "all+pace+ghosts": {"pace": True, "line_forecast": True, "pace_ghosts": 6},
    "all+pace+needs_turn": {"pace": True, "line_forecast": True, "patrol_needs_turn": True},
    "all+pace-patrol_only": {"pace": True, "line_forecast": True, "pace_patrol_only": False},
    "all+pace+turnable": {"pace": True, "line_forecast": True, "pace_turnable": True},
    "all+oracle_tracking": {},
    "all+oracle_sensing": {},
}
# The view each variant's planner gets: the env's own (what the sonars see) unless named here.
SENSING: dict[str, str] = {"all+oracle_tracking": "tracking", "all+oracle_sensing": "oracle"}
SCENARIOS = (
    "paper_no_current",
    "paper_static_current",
    "paper_dynamic_current",
    "random_crossing",
    "random_crossing_static_current",
    "random_crossing_dynamic_current",
    "random_patrol",
    "random_patrol_static_current",
    "random_patrol_dynamic_current",
)


def oracle_view(env: AUVCaptureEnv, known: np.ndarray | None = None) -> TeamView:
    """The env's team view with moving obstacles shown to every live AUV (a sensing diagnostic).

    Args:
        env: The parallel env (B = 1).
        known: ``(O,)`` bool, the obstacles to show; ``None`` shows all of them.
    """
    view = env.team_view()
    mob = env.world_state.moving_obstacles
    shown = view.alive[..., None] & (True if known is None else known[None, None, :])
    return dataclasses.replace(
        view,
        moving_x=np.where(shown, mob.x[:, None, :], view.moving_x),
        moving_y=np.where(shown, mob.y[:, None, :], view.moving_y),
        moving_r=np.where(shown, mob.radius[:, None, :], view.moving_r),
    )


def run(
    scenario: str,
    kwargs: dict[str, Any],
    seeds: range,
    max_steps: int | None = None,
    sensing: str = "sonar",
    current: float | None = None,
) -> dict[str, float]:
    """Success, collision and DJ rates of one ``bnwn`` variant over ``seeds`` of ``scenario``.

    ``sensing`` is ``"sonar"`` (the env's view), ``"tracking"`` or ``"oracle"`` (see :func:`oracle_view`);
    ``current``, when given, replaces the scenario's current by a uniform one of that magnitude at the
    paper's static angle (30 degrees).
    """
    overrides: dict[str, Any] = {} if max_steps is None else {"max_steps": max_steps}
    if current is not None:
        overrides["current"] = {"kind": "uniform", "magnitude": current, "angle": float(np.pi / 6)}
    cfg = load_scenario(scenario, **overrides)
    env = AUVCaptureEnv(config=cfg)
    policy = make_policy("bnwn", record=False, **kwargs)
    success = collided = fired = 0
    steps = 0
    ms: list[float] = []
    for seed in seeds:
        env.reset(seed=seed)
        policy.reset(env.config, policy_rng(seed))
        dj = False
        sighted = np.zeros(env.world_state.moving_obstacles.x.shape[1], dtype=bool)
        while env.agents:
            view = env.team_view()
            if sensing == "tracking":
                sighted |= np.isfinite(view.moving_x[0]).any(axis=0)
                view = oracle_view(env, sighted)
            elif sensing == "oracle":
                view = oracle_view(env)
            start = time.perf_counter()
            actions = policy.act(view)[0]
            ms.append(1e3 * (time.perf_counter() - start) / max(int(view.alive[0].sum()), 1))
            dj |= bool(policy.last is not None and policy.last.dangerous.any())
            env.step({a: actions[i] for i, a in enumerate(env.possible_agents) if a in env.agents})
            steps += 1
        state = env.world_state
        lost = int((~state.auvs.alive[0]).sum())
        success += int(bool(state.capture.occupied[0].all()) and lost == 0)
        collided += int(lost > 0)
        fired += int(dj)
    n = len(seeds)
    return {
        "success": 100.0 * success / n,
        "collision": 100.0 * collided / n,
        "dj_fired": 100.0 * fired / n,
        "steps": steps / n,
        "ms_median": float(np.median(ms)) if ms else float("nan"),
    }


def main(argv: list[str] | None = None) -> int:
    """Run the ablation and print (or write) the markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", default=",".join(SCENARIOS))
    parser.add_argument("--variants", default=",".join(VARIANTS), help="comma-separated names of VARIANTS")
    parser.add_argument("--seeds", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0, help="first seed")
    parser.add_argument("--quick", action="store_true", help="2 seeds, 30 steps, 2 variants (smoke test)")
    parser.add_argument("--out", type=Path, default=None, help="also write the table here")
    parser.add_argument(
        "--current", type=float, default=None, help="a uniform current of this magnitude (at 30 deg) instead"
    )
    args = parser.parse_args(argv)
    names = args.variants.split(",")
    unknown = [v for v in names if v not in VARIANTS]
    if unknown:
        parser.error(f"unknown variants {unknown}; choose from {list(VARIANTS)}")
    seeds = range(args.seed, args.seed + (2 if args.quick else args.seeds))
    scenarios = args.scenarios.split(",")
    if args.quick:
        names, scenarios = names[:2], scenarios[:1]
    lines = [
        f"machine: {cpu_model()}; seeds {seeds.start}..{seeds.stop - 1} ({len(seeds)} per row)",
        "",
        "| scenario | variant | success | collision episodes | DJ fired | steps | median ms / AUV-step |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    print("\n".join(lines), flush=True)
    for scenario in scenarios:
        for name in names:
            r = run(
                scenario, VARIANTS[name], seeds, 30 if args.quick else None, SENSING.get(name, "sonar"), args.current
            )
            label = scenario if args.current is None else f"{scenario} (current {args.current:g})"
            line = (
                f"| {label} | {name} | {r['success']:.0f}% | {r['collision']:.0f}% | {r['dj_fired']:.0f}% "
                f"| {r['steps']:.1f} | {r['ms_median']:.3f} |"
            )
            lines.append(line)
            print(line, flush=True)
    if args.out is not None:
        args.out.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
