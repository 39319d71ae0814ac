"""Steps per second of ``auv_capture_v0.parallel_env`` on the paper's default setting.

Default setting: 4 AUVs, 20 static and 4 moving obstacles, a uniform current
(magnitude 2 at 30 degrees). Actions are random and drawn before timing, so
the figure is the env's cost alone; episodes are reset when they end (resets
are included, as in training).

Reports, from the same run, the best of ``--repeats`` timings of:

* ``parallel_env``: the full PettingZoo ``step`` (validation, core, sensors,
  observations, rewards, infos);
* ``core``: the core's ``Simulator.step`` alone at B = 1, the floor under the
  env layer; the ratio says how much the API adapter costs;
* PettingZoo MPE ``simple_tag`` (4 agents, 2 obstacles, continuous actions),
  when the ``mpe2`` package is installed, as an outside reference.

Usage::

    python benchmarks/step_rate.py [--steps 5000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from typing import Any

import numpy as np
from _machine import cpu_model  # benchmarks/ is on sys.path when a script runs

from auv_capture_env import auv_capture_v0
from auv_capture_env.core.step import Simulator


def time_env(steps: int, seed: int, **sections: Any) -> float:
    """Env-steps/s of ``parallel_env(**sections)`` under pre-drawn random actions, resets included."""
    env = auv_capture_v0.parallel_env(**sections)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, size=(steps, env.config.auv.count, 2)).astype(np.float32)
    index = {a: i for i, a in enumerate(env.possible_agents)}
    start = time.perf_counter()
    for k in range(steps):
        if not env.agents:
            env.reset()
        row = actions[k]
        env.step({a: row[index[a]] for a in env.agents})
    return steps / (time.perf_counter() - start)


def time_core(steps: int, seed: int) -> float:
    env = auv_capture_v0.parallel_env()
    sim = Simulator(env.config)
    rng = np.random.default_rng(seed)
    state = sim.reset(rng, 1)
    speed = rng.uniform(0, 1, size=(steps, 1, env.config.auv.count))
    turn = rng.uniform(-1, 1, size=(steps, 1, env.config.auv.count))
    start = time.perf_counter()
    for k in range(steps):
        events = sim.step(state, speed[k], turn[k], rng)
        if events.failed[0] or events.success[0] or state.t[0] >= env.config.max_steps:
            state = sim.reset(rng, 1)
    return steps / (time.perf_counter() - start)


def time_mpe(steps: int, seed: int) -> float | None:
    """PettingZoo MPE ``simple_tag`` (4 agents, 2 obstacles), if the ``mpe2`` package is installed."""
    try:
        from mpe2 import simple_tag_v3
    except ImportError:
        return None
    env = simple_tag_v3.parallel_env(
        num_good=1, num_adversaries=3, num_obstacles=2, max_cycles=10**9, continuous_actions=True
    )
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    agents = list(env.agents)
    actions = rng.uniform(0, 1, size=(steps, len(agents), 5)).astype(np.float32)
    start = time.perf_counter()
    for k in range(steps):
        row = actions[k]
        env.step({a: row[i] for i, a in enumerate(agents)})
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000, help="steps per timing")
    parser.add_argument("--repeats", type=int, default=5, help="timings per variant; the best is reported")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    env_rates, core_rates, mpe_rates = [], [], []
    for r in range(args.repeats):
        env_rates.append(time_env(args.steps, args.seed + r))
        core_rates.append(time_core(args.steps, args.seed + r))
        mpe = time_mpe(args.steps, args.seed + r)
        if mpe is not None:
            mpe_rates.append(mpe)
    env_best, core_best = max(env_rates), max(core_rates)
    print(
        f"machine: {cpu_model()} ({os.cpu_count()} cores), python {platform.python_version()}, numpy {np.__version__}"
    )
    mpe_best = max(mpe_rates) if mpe_rates else None

    def vs_mpe(rate: float) -> str:
        return f"{rate / mpe_best:.2f}" if mpe_best else "n/a (pip install mpe2)"

    print(f"| variant | env-steps/s (best of {args.repeats}) | median | ratio to core | ratio to MPE simple_tag |")
    print("|---|---|---|---|---|")
    print(
        f"| auv_capture_v0 parallel_env (B = 1) | {env_best:,.0f} | {np.median(env_rates):,.0f} "
        f"| {env_best / core_best:.2f} | {vs_mpe(env_best)} |"
    )
    print(f"| auv_capture core Simulator.step (B = 1) | {core_best:,.0f} | {np.median(core_rates):,.0f} | 1.00 "
          f"| {vs_mpe(core_best)} |")  # fmt: skip
    if mpe_best:
        print(f"| MPE simple_tag_v3 parallel_env | {mpe_best:,.0f} | {np.median(mpe_rates):,.0f} "
              f"| {mpe_best / core_best:.2f} | 1.00 |")  # fmt: skip


if __name__ == "__main__":
    main()
