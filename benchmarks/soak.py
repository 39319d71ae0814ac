"""Soak test: many random-action steps on the default config, watching values and memory.

Not part of CI (the default million steps take minutes). It steps
``auv_capture_v1.parallel_env()`` with uniformly random actions from
``np.random.default_rng(seed)``, resetting whenever an episode ends, and

* raises on the first observation or reward that is NaN or infinite, naming
  the step, episode and agent;
* lets every exception of the env propagate (nothing is caught);
* reads the resident set size (RSS) from ``/proc/self/statm`` (falling back
  to the peak from ``resource.getrusage`` elsewhere) at the start and at
  every 10% of the run; no tracemalloc, which would slow the step and
  allocate memory itself.

The run exits with status 1 when RSS grew by more than ``--max-growth-mib``
(default 50) between the end of the warm-up (the first 10%) and the end.

With ``--num-envs B`` it soaks the vector env instead: ``B`` worlds of
``--scenario`` stepped together (``--steps`` counts world-steps, B per
call), every observation checked finite and inside the declared space. The
acceptance run of issue 36 is 256 worlds of ``random_crossing_dynamic_current``
for 10M world-steps (about 8-10 minutes on a free core)::

    python benchmarks/soak.py --num-envs 256 --scenario random_crossing_dynamic_current --steps 10000000

Usage::

    python benchmarks/soak.py [--steps 1000000] [--seed 0] [--max-growth-mib 50] [--num-envs B --scenario NAME]
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import sys
import time
from typing import Any

import numpy as np
from _machine import cpu_model  # benchmarks/ is on sys.path when a script runs
from gymnasium import spaces

from auv_capture_env import AUVCaptureVectorEnv, auv_capture_v1

MIB = 1024 * 1024
CHECKPOINTS = 10


def rss_bytes() -> int:
    """Current resident set size in bytes (peak RSS where ``/proc`` is missing)."""
    try:
        with open("/proc/self/statm", encoding="ascii") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        return peak_rss_bytes()


def peak_rss_bytes() -> int:
    """Peak resident set size in bytes (Linux updates it lazily: it may trail the current RSS a little)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak if sys.platform == "darwin" else peak * 1024  # bytes on macOS, KiB on Linux


def check_finite(step: int, episode: int, observations: dict[str, np.ndarray], rewards: dict[str, float]) -> None:
    """Raise ``FloatingPointError`` on the first non-finite observation or reward."""
    for agent, obs in observations.items():
        if not np.isfinite(obs).all():
            bad = np.flatnonzero(~np.isfinite(obs)).tolist()
            raise FloatingPointError(f"step {step} (episode {episode}): observation of {agent} not finite at {bad}")
    for agent, reward in rewards.items():
        if not np.isfinite(reward):
            raise FloatingPointError(f"step {step} (episode {episode}): reward of {agent} is {reward}")


def soak(steps: int, seed: int, progress: Any = None) -> dict[str, Any]:
    """Run the soak and return its figures (RSS in bytes, wall time in seconds)."""
    env = auv_capture_v1.parallel_env()
    space = env.action_space(env.possible_agents[0])
    if not isinstance(space, spaces.Box):
        raise TypeError(f"the soak drives Box actions; the default config has {space}")
    low, high = space.low, space.high
    rng = np.random.default_rng(seed)
    checkpoints = {max(1, steps * k // CHECKPOINTS) for k in range(1, CHECKPOINTS + 1)}
    rss = {"start": rss_bytes()}
    episode = 1
    observations, _ = env.reset(seed=seed)
    check_finite(0, episode, observations, {})
    tick = max(1, steps // 1000)  # progress-bar updates, kept off most steps
    start = time.perf_counter()
    for step in range(1, steps + 1):
        if not env.agents:
            episode += 1
            observations, _ = env.reset()
            check_finite(step, episode, observations, {})
        agents = env.agents
        actions = rng.uniform(low, high, size=(len(agents), *low.shape)).astype(np.float32)
        observations, rewards, _, _, _ = env.step(dict(zip(agents, actions, strict=True)))
        check_finite(step, episode, observations, rewards)
        if progress is not None and step % tick == 0:
            progress.update(step - progress.n)
        if step in checkpoints:
            now = rss_bytes()
            rss.setdefault("warmup", now)
            elapsed = time.perf_counter() - start
            line = (
                f"step {step:>9,} / {steps:,}  episodes {episode:>7,}  {step / elapsed:>7,.0f} steps/s"
                f"  RSS {now / MIB:7.1f} MiB"
            )
            if progress is not None:
                progress.write(line)
            else:
                print(line, flush=True)
    wall = time.perf_counter() - start
    env.close()
    rss["end"] = rss_bytes()
    return {"steps": steps, "episodes": episode, "wall_s": wall, "rss": rss, "peak_rss": peak_rss_bytes()}


def soak_vector(num_envs: int, world_steps: int, seed: int, scenario: str, progress: Any = None) -> dict[str, Any]:
    """The soak on ``num_envs`` worlds of ``scenario``; ``world_steps`` in all (``num_envs`` per call)."""
    env = AUVCaptureVectorEnv(num_envs, scenario=scenario)
    space = env.single_observation_space
    assert isinstance(space, spaces.Box)
    low, high = space.low, space.high
    rng = np.random.default_rng(seed)
    calls = max(CHECKPOINTS, world_steps // num_envs)
    checkpoints = {max(1, calls * k // CHECKPOINTS) for k in range(1, CHECKPOINTS + 1)}
    rss = {"start": rss_bytes()}
    obs, _ = env.reset(seed=seed)
    episodes = num_envs
    shape = env.action_space.shape
    assert shape is not None
    start = time.perf_counter()
    for call in range(1, calls + 1):
        obs, rewards, _, _, infos = env.step(rng.uniform(-1.0, 1.0, size=shape).astype(np.float32))
        episodes += int(infos["episode_done"].sum())
        if not (np.isfinite(obs).all() and np.isfinite(rewards).all()):
            raise FloatingPointError(f"call {call}: a non-finite observation or reward")
        if not ((obs >= low) & (obs <= high)).all():
            raise FloatingPointError(f"call {call}: an observation outside the declared space")
        if progress is not None and call % max(1, calls // 1000) == 0:
            progress.update(call * num_envs - progress.n)
        if call in checkpoints:
            now = rss_bytes()
            rss.setdefault("warmup", now)
            rate = call * num_envs / (time.perf_counter() - start)
            line = (
                f"world-step {call * num_envs:>11,}  episodes {episodes:>8,}  {rate:>8,.0f}/s  RSS {now / MIB:7.1f} MiB"
            )
            (progress.write if progress is not None else print)(line)
    wall = time.perf_counter() - start
    rss["end"] = rss_bytes()
    return {"steps": calls * num_envs, "episodes": episodes, "wall_s": wall, "rss": rss, "peak_rss": peak_rss_bytes()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000, help="env steps in all (default 1,000,000)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the env's first reset and of the actions")
    parser.add_argument(
        "--max-growth-mib", type=float, default=50.0, help="largest RSS growth after the warm-up (default 50 MiB)"
    )
    parser.add_argument("--num-envs", type=int, default=0, help="soak the vector env with this many worlds")
    parser.add_argument(
        "--scenario", default="paper_default", help="with --num-envs: the scenario (default %(default)s)"
    )
    args = parser.parse_args()
    if args.steps < CHECKPOINTS:
        parser.error(f"--steps must be at least {CHECKPOINTS}")
    try:
        from tqdm import tqdm
    except ImportError:
        tqdm = None
    what = f"{args.num_envs} worlds of {args.scenario}" if args.num_envs else "default config"
    print(f"soak: {args.steps:,} random-action steps, seed {args.seed}, {what}")
    print(f"machine: {cpu_model()}, python {platform.python_version()}, numpy {np.__version__}")
    bar = tqdm(total=args.steps, unit="step", mininterval=1.0) if tqdm is not None else None
    try:
        if args.num_envs:
            result = soak_vector(args.num_envs, args.steps, args.seed, args.scenario, bar)
        else:
            result = soak(args.steps, args.seed, bar)
    finally:
        if bar is not None:
            bar.close()
    rss = result["rss"]
    growth = rss["end"] - rss["warmup"]
    print(f"steps:       {result['steps']:,}")
    print(f"episodes:    {result['episodes']:,}")
    print(f"wall time:   {result['wall_s']:.1f} s")
    print(f"steps/s:     {result['steps'] / result['wall_s']:,.0f}")
    print(f"RSS start:   {rss['start'] / MIB:.1f} MiB")
    print(f"RSS warm-up: {rss['warmup'] / MIB:.1f} MiB (after the first 10%)")
    print(f"RSS end:     {rss['end'] / MIB:.1f} MiB (getrusage peak {result['peak_rss'] / MIB:.1f} MiB)")
    print(f"growth after warm-up: {growth / MIB:+.1f} MiB (limit {args.max_growth_mib:g} MiB)")
    if growth > args.max_growth_mib * MIB:
        print("FAIL: memory grew after the warm-up", file=sys.stderr)
        return 1
    print("OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
