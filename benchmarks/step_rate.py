"""Steps per second of ``auv_capture_v1.parallel_env`` on the paper's default setting.

Default setting: 4 AUVs, 20 static and 4 moving obstacles, a uniform current
(magnitude 2 at 30 degrees). Actions are random and drawn before timing, so
the figure is the env's cost alone; episodes are reset when they end (resets
are included, as in training).

Reports, from the same run, the best of ``--repeats`` timings of:

* ``parallel_env``: the full PettingZoo ``step`` (validation, core, sensors,
  observations, rewards, infos);
* the same with the compiled kernels switched off (``AUV_CAPTURE_JIT=0``,
  the numpy reference, identical results): the ratio is what the kernels
  of :mod:`auv_capture_env.core.jit` buy;
* ``core``: the core's ``Simulator.step`` alone at B = 1, the floor under the
  env layer, with and without the kernels;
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
from _mpe import simple_tag

from auv_capture_env import auv_capture_v1
from auv_capture_env.core import jit
from auv_capture_env.core.step import Simulator


def time_env(steps: int, seed: int, **sections: Any) -> float:
    """Env-steps/s of ``parallel_env(**sections)`` under pre-drawn random actions, resets included."""
    env = auv_capture_v1.parallel_env(**sections)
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
    env = auv_capture_v1.parallel_env()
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
    simple_tag_module = simple_tag()
    if simple_tag_module is None:
        return None
    env = simple_tag_module.parallel_env(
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


def with_kernels(enabled: bool, fn: Any, *args: Any) -> float:
    """``fn(*args)`` with the compiled kernels on or off (the numpy reference); restores the setting."""
    saved = jit.ENABLED
    jit.ENABLED = enabled and saved
    try:
        return fn(*args)
    finally:
        jit.ENABLED = saved


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000, help="steps per timing")
    parser.add_argument("--repeats", type=int, default=5, help="timings per variant; the best is reported")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    with_kernels(True, time_env, 200, args.seed)  # compile (or load the cached kernels) before timing
    rates: dict[str, list[float]] = {"env": [], "env_ref": [], "core": [], "core_ref": [], "mpe": []}
    for r in range(args.repeats):
        seed = args.seed + r
        rates["env"].append(with_kernels(True, time_env, args.steps, seed))
        rates["env_ref"].append(with_kernels(False, time_env, args.steps, seed))
        rates["core"].append(with_kernels(True, time_core, args.steps, seed))
        rates["core_ref"].append(with_kernels(False, time_core, args.steps, seed))
        mpe = time_mpe(args.steps, seed)
        if mpe is not None:
            rates["mpe"].append(mpe)
    best = {k: max(v) for k, v in rates.items() if v}
    print(
        f"machine: {cpu_model()} ({os.cpu_count()} cores), python {platform.python_version()}, numpy {np.__version__}"
        f", compiled kernels: {'yes' if jit.ENABLED else 'no (numba missing or AUV_CAPTURE_JIT=0)'}"
    )
    ref = best["env_ref"]

    def vs_mpe(rate: float) -> str:
        return f"{rate / best['mpe']:.2f}" if "mpe" in best else "n/a (pip install mpe2)"

    print(f"| variant | env-steps/s (best of {args.repeats}) | median | ratio to numpy-reference env "
          "| ratio to MPE simple_tag |")  # fmt: skip
    print("|---|---|---|---|---|")
    rows = [
        ("auv_capture_v1 parallel_env (B = 1)", "env"),
        ("parallel_env, numpy reference (AUV_CAPTURE_JIT=0)", "env_ref"),
        ("core Simulator.step alone (B = 1)", "core"),
        ("core Simulator.step alone, numpy reference", "core_ref"),
        ("MPE simple_tag parallel_env (mpe2)", "mpe"),
    ]
    for label, key in rows:
        if key in best:
            print(f"| {label} | {best[key]:,.0f} | {np.median(rates[key]):,.0f} | {best[key] / ref:.2f} "
                  f"| {vs_mpe(best[key])} |")  # fmt: skip


if __name__ == "__main__":
    main()
