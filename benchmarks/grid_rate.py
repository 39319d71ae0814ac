"""Cost of the grid observation: ``parallel_env`` steps per second with the grid on and off.

Both variants run the same world (the paper's default setting: 4 AUVs, 20
static and 4 moving obstacles, a uniform current; the grid's shape is set by
``--size``, ``--cell-size`` and ``--world-aligned``) with the same pre-drawn
random actions, interleaved in one run, so that the ratio is the grid's cost
alone (the grid draws nothing from the generator, so the episodes match); episodes are reset when they end
(resets included, as in training). The figures of ``step_rate.py`` (grid
off, the default) are not affected.

Reports, for each variant, the best of ``--repeats`` timings, the median, and
the ratio of the grid-on rate to the grid-off rate; plus the time of one
``GridBuilder.grids`` call at B = 1.

Usage::

    python benchmarks/grid_rate.py [--steps 5000] [--repeats 5] [--size 11] [--cell-size 5] [--world-aligned]
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from typing import Any

import numpy as np
from _machine import cpu_model  # benchmarks/ is on sys.path when a script runs
from step_rate import time_env

from auv_capture_env import auv_capture_v1
from auv_capture_env.env.grid import GridBuilder


def time_builder(calls: int, seed: int, grid: dict[str, Any]) -> float:
    """Microseconds per ``GridBuilder.grids`` call at B = 1 (the env's own builder and state)."""
    env = auv_capture_v1.parallel_env(grid=grid)
    env.reset(seed=seed)
    builder, state, view = GridBuilder(env.config), env.world_state, env.team_view()
    u, v = view.current_u, view.current_v
    start = time.perf_counter()
    for _ in range(calls):
        builder.grids(state, u, v)
    return (time.perf_counter() - start) / calls * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000, help="steps per timing")
    parser.add_argument("--repeats", type=int, default=5, help="timings per variant; the best is reported")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--size", type=int, default=11, help="grid.size k (odd)")
    parser.add_argument("--cell-size", type=float, default=5.0, help="grid.cell_size")
    parser.add_argument("--world-aligned", action="store_true", help="grid.heading_up = false")
    args = parser.parse_args()
    shape = {"size": args.size, "cell_size": args.cell_size, "heading_up": not args.world_aligned}
    on_cfg, off_cfg = {"enabled": True, **shape}, {"enabled": False}
    on_rates, off_rates = [], []
    for r in range(args.repeats):  # interleaved, so both variants see the same machine state
        off_rates.append(time_env(args.steps, args.seed + r, grid=off_cfg))
        on_rates.append(time_env(args.steps, args.seed + r, grid=on_cfg))
    builder_us = min(time_builder(max(args.steps // 5, 100), args.seed + r, on_cfg) for r in range(args.repeats))
    on_best, off_best = max(on_rates), max(off_rates)
    print(
        f"machine: {cpu_model()} ({os.cpu_count()} cores), python {platform.python_version()}, numpy {np.__version__}"
    )
    orient = "heading-up" if shape["heading_up"] else "world-aligned"
    print(f"grid: {args.size} x {args.size} cells of {args.cell_size:g}, {orient}, 7 channels; default world otherwise")
    print(f"| variant | env-steps/s (best of {args.repeats}) | median | ratio to grid off |")
    print("|---|---|---|---|")
    print(f"| parallel_env, grid off (default) | {off_best:,.0f} | {np.median(off_rates):,.0f} | 1.00 |")
    print(f"| parallel_env, grid on | {on_best:,.0f} | {np.median(on_rates):,.0f} | {on_best / off_best:.2f} |")
    print(f"GridBuilder.grids (B = 1, N = 4): {builder_us:.1f} us per call (best of {args.repeats})")


if __name__ == "__main__":
    main()
