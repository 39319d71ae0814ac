"""PPO environment samples per second on RLlib, next to the SB3 adapter, in the same run.

RLlib's PPO (new API stack, one module shared by the four AUVs, MLP 64x64,
CPU) trains on :class:`~auv_capture_env.rl.rllib_env.AUVCaptureRLlibEnv`
(default scenario) on a local Ray, with ``0`` env runners (sampling in the
driver) and with ``--runners`` remote env runners; the SB3 row is
``benchmarks/ppo_rate.py``'s ``adapter`` route
(:class:`~auv_capture_env.rl.vec_env.AUVCaptureSB3VecEnv`, ``--worlds``
worlds) timed in the same process, with the same PPO settings: rollouts of
about 4096 AUV samples, minibatches of 512, 5 epochs.

A sample is one AUV-step, as in ``ppo_rate.py``; RLlib's env steps are world
steps (each moves every live AUV once) and are shown too. ``PPO`` is the
whole training iteration (sampling and updates, after one warm-up
iteration); ``collect`` the sampling alone (RLlib: ``env_runner.sample``
in the driver, one iteration's rollout at a time; SB3: the env stepped with
the untrained policy's ``predict``).

Usage::

    python benchmarks/rllib_rate.py [--steps 20000] [--repeats 2] [--runners 1] [--worlds 8]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
from _machine import cpu_model  # benchmarks/ is on sys.path when a script runs

ROLLOUT = 4096  # AUV samples per PPO iteration, as in ppo_rate.py
N_AUVS = 4


def rllib_rate(runners: int, steps: int, seed: int) -> tuple[float, float, float]:
    """``(PPO AUV samples/s, collect-only AUV samples/s, PPO world steps/s)`` of RLlib with ``runners`` env runners."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
    from ray.rllib.core.rl_module.rl_module import RLModuleSpec
    from ray.rllib.utils.metrics import (
        ENV_RUNNER_RESULTS,
        NUM_AGENT_STEPS_SAMPLED_LIFETIME,
        NUM_ENV_STEPS_SAMPLED_LIFETIME,
    )

    from auv_capture_env.rl.rllib_env import SHARED, register_rllib_env, shared_mapping

    config = (
        PPOConfig()
        .environment(register_rllib_env(), env_config={})
        .env_runners(num_env_runners=runners, num_envs_per_env_runner=1)
        .multi_agent(policies={SHARED}, policy_mapping_fn=shared_mapping)
        .rl_module(
            rl_module_spec=MultiRLModuleSpec(
                rl_module_specs={SHARED: RLModuleSpec(model_config={"fcnet_hiddens": [64, 64]})}
            )
        )
        .training(train_batch_size_per_learner=ROLLOUT // N_AUVS, minibatch_size=512, num_epochs=5)
        .debugging(seed=seed)
    )
    algo = config.build_algo()
    try:

        def counts() -> tuple[int, int]:
            agent = algo.metrics.peek((ENV_RUNNER_RESULTS, NUM_AGENT_STEPS_SAMPLED_LIFETIME), default={})
            world = algo.metrics.peek((ENV_RUNNER_RESULTS, NUM_ENV_STEPS_SAMPLED_LIFETIME), default=0)
            total = sum(agent.values()) if isinstance(agent, dict) else agent
            return int(total), int(world)

        algo.train()  # warm-up: actor start, first forward passes
        agents0, world0 = counts()
        start = time.perf_counter()
        while counts()[0] - agents0 < steps:
            algo.train()
        elapsed = time.perf_counter() - start
        agents1, world1 = counts()
        learn_rate, world_rate = (agents1 - agents0) / elapsed, (world1 - world0) / elapsed

        collect_rate = float("nan")
        if runners == 0:  # the driver's own env runner: sampling alone, no updates, in rollouts of one iteration
            sampled = 0
            start = time.perf_counter()
            while sampled < steps:
                episodes = algo.env_runner.sample(num_timesteps=ROLLOUT // N_AUVS, random_actions=False)
                sampled += sum(e.agent_steps() for e in episodes)
            collect_rate = sampled / (time.perf_counter() - start)
        return learn_rate, collect_rate, world_rate
    finally:
        algo.stop()


def main() -> None:
    """Time RLlib and the SB3 adapter, interleaved, and print a Markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=20_000, help="AUV samples per timing")
    parser.add_argument("--repeats", type=int, default=2, help="timings per route (best is reported)")
    parser.add_argument("--runners", type=int, default=1, help="remote env runners of the second RLlib row")
    parser.add_argument("--worlds", type=int, default=8, help="worlds of the SB3 adapter")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    import ray
    import torch
    from ppo_rate import ppo_rate  # benchmarks/ppo_rate.py: the SB3 routes

    torch.set_num_threads(1)
    ray.init(num_cpus=os.cpu_count(), include_dashboard=False, log_to_driver=False)
    routes = {
        "rllib, 0 env runners": lambda: rllib_rate(0, args.steps, args.seed),
        f"rllib, {args.runners} env runners": lambda: rllib_rate(args.runners, args.steps, args.seed),
        f"sb3 adapter, {args.worlds} worlds": lambda: (*ppo_rate("adapter", args.worlds, args.steps, args.seed), None),
    }
    results: dict[str, list[tuple[float, float, float | None]]] = {r: [] for r in routes}
    try:
        for _ in range(args.repeats):
            for name, timing in routes.items():  # interleaved, so that machine noise hits every route alike
                results[name].append(timing())
    finally:
        ray.shutdown()
    print(
        f"{cpu_model()}, {os.cpu_count()} cores, python {platform.python_version()}, numpy {np.__version__}, "
        f"torch {torch.__version__} (1 thread in the driver), ray {ray.__version__}; default scenario (4 AUVs), "
        f"{args.steps} AUV samples per timing, best of {args.repeats}"
    )
    print("| route | PPO AUV samples/s | PPO world steps/s | collect-only AUV samples/s |")
    print("|---|---|---|---|")
    for name, rows in results.items():
        learn = max(r[0] for r in rows)
        collect = max(r[1] for r in rows)
        world = max(r[2] for r in rows) if rows[0][2] is not None else learn / N_AUVS
        collect_cell = "-" if np.isnan(collect) else f"{collect:,.0f}"
        print(f"| {name} | {learn:,.0f} | {world:,.0f} | {collect_cell} |")


if __name__ == "__main__":
    main()
