"""Replay, in the env, the wait schedule that the patrol suite's solvability check found for each layout.

The patrol suite (``random_patrol`` and its current variants) keeps a layout
only if every AUV has a ground speed (a fraction in ``crossing.slow_speeds``
of its VVS ground speed) at which its straight run keeps clear of every
obstacle under the env's swept-contact rule
(:func:`auv_capture_env.core.crossing.solving_leg_speeds`). This script
drives the env with that schedule: every AUV heads straight for its capture
point at that ground speed, the current subtracted, and holds the point (the
``greedy`` policy's command, slowed). The same at full speed is the
control: the obstacles are aimed at an AUV that does not slow down. The
check idealizes the AUV (straight from the first step, no turning radius),
so a replay can fail where the check passes; the gap says how much room the
check leaves.

    python benchmarks/patrol_schedule.py --seeds 100 --seed 6000
    python benchmarks/patrol_schedule.py --quick
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _machine import cpu_model

from auv_capture_env.core.crossing import solving_leg_speeds
from auv_capture_env.env.parallel_env import AUVCaptureEnv
from auv_capture_env.policies.controller import ground_velocity_to_action

SUITE = ("random_patrol", "random_patrol_static_current", "random_patrol_dynamic_current")


def replay(scenario: str, seeds: range, slowed: bool = True) -> dict[str, float]:
    """Success and collision rates of the check's schedule (``slowed``) or of full speed, and the slowing used."""
    env = AUVCaptureEnv(scenario=scenario)
    success = collided = 0
    fractions: list[float] = []
    vmax = env.config.auv.max_speed
    for seed in seeds:
        env.reset(seed=seed)
        st, view = env.world_state, env.team_view()
        starts = np.stack([st.auvs.x, st.auvs.y, st.auvs.heading], axis=-1)
        fraction, ground = solving_leg_speeds(
            env.config, starts, st.capture.x, st.capture.y, st.capture.assignment, st.moving_obstacles,
            (view.current_u, view.current_v),
        )  # fmt: skip
        if np.isnan(fraction).any():
            raise RuntimeError(f"{scenario} seed {seed}: an accepted layout without a solving schedule")
        fractions.extend(fraction[0].tolist())
        speed = fraction * ground
        if not slowed:
            speed = np.full_like(speed, vmax)
        while env.agents:
            view = env.team_view()
            gx, gy = view.point_x - view.x, view.point_y - view.y
            scale = np.minimum(1.0, speed / np.maximum(np.hypot(gx, gy), 1e-9))
            actions = ground_velocity_to_action(env.config, view, gx * scale, gy * scale)
            env.step({a: actions[0, i] for i, a in enumerate(env.possible_agents) if a in env.agents})
        state = env.world_state
        lost = int((~state.auvs.alive[0]).sum())
        success += int(bool(state.capture.occupied[0].all()) and lost == 0)
        collided += int(lost > 0)
    n = len(seeds)
    f = np.array(fractions)
    return {
        "success": 100.0 * success / n,
        "collision": 100.0 * collided / n,
        "fraction_mean": float(f.mean()),
        "fraction_min": float(f.min()),
        "slowing": 100.0 * float((f < 1.0 - 1e-9).mean()),
    }


def main(argv: list[str] | None = None) -> int:
    """Print the replay table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", default=",".join(SUITE))
    parser.add_argument("--seeds", type=int, default=100)
    parser.add_argument("--seed", type=int, default=6000, help="first seed")
    parser.add_argument("--quick", action="store_true", help="3 seeds, the first scenario (smoke test)")
    args = parser.parse_args(argv)
    seeds = range(args.seed, args.seed + (3 if args.quick else args.seeds))
    scenarios = args.scenarios.split(",")[:1] if args.quick else args.scenarios.split(",")
    print(f"machine: {cpu_model()}; seeds {seeds.start}..{seeds.stop - 1} ({len(seeds)} per row)\n")
    print("| scenario | schedule | success | collision episodes | AUVs that slow | mean speed fraction | lowest |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for scenario in scenarios:
        for slowed in (True, False):
            r = replay(scenario, seeds, slowed)
            name = "check's speeds" if slowed else "full speed"
            print(
                f"| {scenario} | {name} | {r['success']:.0f}% | {r['collision']:.0f}% | {r['slowing']:.0f}% "
                f"| {r['fraction_mean']:.2f} | {r['fraction_min']:.2f} |",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
