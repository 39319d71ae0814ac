"""PPO environment samples per second: the batched adapter against env copies in SB3's DummyVecEnv.

Three ways to feed the same SB3 PPO (same hyperparameters, MLP 64x64, CPU)
on the default scenario (4 AUVs), each with ``--worlds`` worlds:

* ``adapter``: :class:`~auv_capture_env.rl.vec_env.AUVCaptureSB3VecEnv` on
  the batched :class:`~auv_capture_env.vector.AUVCaptureVectorEnv`, one slot
  per AUV (``worlds * 4`` slots, parameter sharing);
* ``supersuit``: SuperSuit's ``pettingzoo_env_to_vec_env_v1`` +
  ``concat_vec_envs_v1`` over ``worlds`` copies of ``parallel_env``, one slot
  per AUV (the same learning problem; only when SuperSuit is installed);
* ``dummy``: SB3's ``DummyVecEnv`` over ``worlds`` copies of the centralized
  ``AUVCapture-v0`` view (one slot per world, observation and action of all
  four AUVs end to end).

A sample is one AUV-step (a ``dummy`` slot-step counts as 4), so the
figures compare how fast each route turns wall-clock time into experience
for the AUVs. ``PPO`` is PPO's ``learn`` (collection and updates),
``collect`` the environment side alone (the same env stepped with actions
from the untrained policy's ``predict``, no updates).

Usage::

    python benchmarks/ppo_rate.py [--worlds 8] [--steps 40000] [--repeats 3]
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import platform
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from _machine import cpu_model  # benchmarks/ is on sys.path when a script runs

N_AUVS = 4


def make_adapter(worlds: int) -> Any:
    from auv_capture_env.rl.vec_env import AUVCaptureSB3VecEnv

    return AUVCaptureSB3VecEnv(num_worlds=worlds)


def make_supersuit(worlds: int) -> Any:
    import supersuit as ss

    from auv_capture_env import auv_capture_v1

    venv = ss.pettingzoo_env_to_vec_env_v1(auv_capture_v1.parallel_env())
    return ss.concat_vec_envs_v1(venv, worlds, num_cpus=0, base_class="stable_baselines3")


def make_dummy(worlds: int) -> Any:
    import gymnasium
    from stable_baselines3.common.vec_env import DummyVecEnv

    import auv_capture_env  # noqa: F401 - registers AUVCapture-v0

    return DummyVecEnv([lambda: gymnasium.make("AUVCapture-v0") for _ in range(worlds)])


ROUTES: dict[str, tuple[Callable[[int], Any], int]] = {
    # name: (factory, AUV samples per slot-step)
    "adapter": (make_adapter, 1),
    "supersuit": (make_supersuit, 1),
    "dummy": (make_dummy, N_AUVS),
}


def ppo_rate(route: str, worlds: int, steps: int, seed: int) -> tuple[float, float]:
    """``(PPO learn, collection only)`` AUV samples per second of one route."""
    from stable_baselines3 import PPO

    factory, per_slot = ROUTES[route]
    env = factory(worlds)
    slot_steps = max(steps // per_slot, env.num_envs * 8)
    n_steps = max(8, min(4096, steps) // (env.num_envs * per_slot))  # rollouts of about 4096 AUV samples
    # SuperSuit's SB3 wrapper has no seed(), which PPO(seed=...) calls.
    model = PPO(
        "MlpPolicy", env, n_steps=n_steps, batch_size=512, n_epochs=5, device="cpu", verbose=0,
        seed=None if route == "supersuit" else seed,
    )  # fmt: skip
    start = time.perf_counter()
    model.learn(slot_steps)
    learn_rate = model.num_timesteps * per_slot / (time.perf_counter() - start)

    obs = env.reset()
    iterations = slot_steps // env.num_envs
    start = time.perf_counter()
    for _ in range(iterations):
        actions, _ = model.predict(obs)
        obs, _, _, _ = env.step(actions)
    collect_rate = iterations * env.num_envs * per_slot / (time.perf_counter() - start)
    env.close()
    return learn_rate, collect_rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--worlds", type=int, default=8, help="worlds (env copies) per route")
    parser.add_argument("--steps", type=int, default=40_000, help="AUV samples per timing")
    parser.add_argument("--repeats", type=int, default=3, help="timings per route (best is reported)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    import torch

    torch.set_num_threads(1)
    routes = [r for r in ROUTES if r != "supersuit" or importlib.util.find_spec("supersuit") is not None]
    results: dict[str, list[tuple[float, float]]] = {r: [] for r in routes}
    for _ in range(args.repeats):
        for route in routes:  # interleaved, so that machine noise hits every route alike
            results[route].append(ppo_rate(route, args.worlds, args.steps, args.seed))
    print(
        f"{cpu_model()}, {os.cpu_count()} cores, python {platform.python_version()}, numpy {np.__version__}, "
        f"torch {torch.__version__} (1 thread); default scenario, {args.worlds} worlds, "
        f"{args.steps} AUV samples per timing, best of {args.repeats}"
    )
    base = max(learn for learn, _ in results["dummy"])
    print("| route | PPO AUV samples/s | collect-only AUV samples/s | PPO ratio to dummy |")
    print("|---|---|---|---|")
    for route in routes:
        learn = max(v for v, _ in results[route])
        collect = max(v for _, v in results[route])
        print(f"| {route} | {learn:,.0f} | {collect:,.0f} | {learn / base:.2f} |")


if __name__ == "__main__":
    main()
