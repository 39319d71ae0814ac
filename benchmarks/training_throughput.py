"""Training throughput: BenchMARL MAPPO frames/s on our batched task, our PettingZoo task and VMAS simple_tag; SB3 PPO samples/s.

Measured in one run, on one machine, training as a user would (collection,
losses and updates together):

* BenchMARL MAPPO (its default YAML, the MLP of ``--hidden`` for actor and
  critic, ``--frames-per-batch`` frames per iteration, minibatch and epochs
  as ``baselines/train_benchmarl.py`` sets them, no evaluation, no logger,
  torch's default threads) on three tasks with ``--worlds`` worlds each:

  - ``batched``: :func:`~auv_capture_env.rl.benchmarl_task.auv_capture_batched_task`,
    one :class:`~auv_capture_env.rl.torchrl_env.AUVCaptureTorchRLEnv` of B worlds;
  - ``pettingzoo``: :func:`~auv_capture_env.rl.benchmarl_task.auv_capture_task`,
    B ``PettingZooWrapper`` worlds in BenchMARL's ``SerialEnv``;
  - ``vmas``: BenchMARL's VMAS ``simple_tag`` (its YAML; 4 agents in two groups,
    2 obstacles), one ``VmasEnv`` of B worlds on the CPU (package ``vmas``,
    not a dependency: install it apart, see the Performance page).

  A frame is one world step (every agent of the world acts once); frames/s
  is BenchMARL's frame count over the wall time of ``Experiment.run``, and
  the collection and training columns split it with BenchMARL's own timers
  (``timers/collection_time``, ``timers/training_time``): collection is
  where the env's speed shows, training is BenchMARL's MAPPO update on the
  same number of frames. ``pettingzoo`` runs ``--pettingzoo-frames``
  (default ``--frames``).
* TorchRL ``rollout`` of the same three envs (``--rollout-steps`` steps of
  B worlds, random actions from the action spec, TorchRL's partial resets,
  no policy network and no BenchMARL): the env and TorchRL's per-step cost
  alone, in frames/s;
* SB3 PPO on :class:`~auv_capture_env.rl.vec_env.AUVCaptureSB3VecEnv`
  (one slot per AUV of B worlds, ``benchmarks/ppo_rate.py``'s settings) at
  each B of ``--sb3-worlds``: AUV samples/s of ``learn`` and of collection
  alone.

torch runs on ``--torch-threads`` for BenchMARL (default 1), with
``OMP_WAIT_POLICY=PASSIVE`` unless the environment sets it (as
``baselines/train_benchmarl.py`` does; ``OMP_WAIT_POLICY=ACTIVE`` shows
what spinning OpenMP workers cost on a loaded machine).

Usage::

    python benchmarks/training_throughput.py [--scenario paper_dynamic_current] [--worlds 60] [--frames 12000] [--frames-per-batch 6000] [--sb3-worlds 64,256] [--out table.md] [--quick]
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import os
import platform
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # before torch is imported (train_benchmarl imports it)

import numpy as np
from _machine import cpu_model  # benchmarks/ is on sys.path when a script runs
from ppo_rate import ppo_rate

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "baselines"))
import train_benchmarl  # the script's experiment and model settings

TASKS = ("batched", "pettingzoo", "vmas")


def _task(name: str, scenario: str) -> Any:
    from auv_capture_env.rl.benchmarl_task import auv_capture_batched_task, auv_capture_task

    if name == "batched":
        return auv_capture_batched_task(scenario)
    if name == "pettingzoo":
        return auv_capture_task(scenario)
    from benchmarl.environments import VmasTask

    return VmasTask.SIMPLE_TAG.get_from_yaml()


def _torchrl_env(name: str, scenario: str, worlds: int) -> Any:
    """The TorchRL env of one task as BenchMARL would build it for collection (``SerialEnv`` for PettingZoo)."""
    from torchrl.envs import SerialEnv

    make = _task(name, scenario).get_env_fun(num_envs=worlds, continuous_actions=True, seed=0, device="cpu")
    return SerialEnv(worlds, make) if name == "pettingzoo" else make()


def rollout_rate(name: str, scenario: str, worlds: int, steps: int) -> float:
    """Frames/s of a random-action TorchRL ``rollout`` of ``steps`` steps on ``worlds`` worlds (after 5 warm-up steps)."""
    env = _torchrl_env(name, scenario, worlds)
    env.rollout(5, break_when_any_done=False)
    start = time.perf_counter()
    env.rollout(steps, break_when_any_done=False)
    rate = worlds * steps / (time.perf_counter() - start)
    env.close()
    return rate


def benchmarl_rate(
    name: str, scenario: str, worlds: int, frames: int, frames_per_batch: int, hidden: str
) -> dict[str, float]:
    """BenchMARL MAPPO on one task: ``frames``, ``wall`` (s of ``Experiment.run``), ``collection`` and ``training`` (s)."""
    from benchmarl.algorithms import MappoConfig
    from benchmarl.experiment import Experiment

    with tempfile.TemporaryDirectory() as out:
        args = train_benchmarl.Args(
            max_frames=frames, frames_per_batch=frames_per_batch, n_envs=worlds, out=out, loggers="csv", hidden=hidden
        )
        cfg = train_benchmarl.experiment_config(args)
        cfg.evaluation = False
        cfg.checkpoint_at_end = False
        cfg.create_json = False
        experiment = Experiment(
            task=_task(name, scenario),
            algorithm_config=MappoConfig.get_from_yaml(),
            model_config=train_benchmarl.model_config(hidden),
            critic_model_config=train_benchmarl.model_config(hidden),
            seed=0,
            config=cfg,
        )
        start = time.perf_counter()
        experiment.run()
        wall = time.perf_counter() - start
        timers = {
            part: sum(float(row[1]) for row in csv.reader(path.open(encoding="utf-8")))
            for part in ("collection", "training")
            for path in Path(out).rglob(f"scalars/timers_{part}_time.csv")
        }
        return {"frames": float(experiment.total_frames), "wall": wall, **timers}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper_dynamic_current", help="our tasks' scenario")
    parser.add_argument("--worlds", type=int, default=60, help="worlds per BenchMARL task")
    parser.add_argument("--frames", type=int, default=6000, help="frames of the batched and VMAS runs")
    parser.add_argument("--pettingzoo-frames", type=int, default=None, help="frames of the PettingZoo run")
    parser.add_argument("--frames-per-batch", type=int, default=6000)
    parser.add_argument("--hidden", default="256,256", help="hidden sizes of actor and critic")
    parser.add_argument("--torch-threads", type=int, default=1, help="torch threads of the BenchMARL and rollout rows")
    parser.add_argument("--rollout-steps", type=int, default=100, help="steps of the TorchRL rollout rows")
    parser.add_argument("--sb3-worlds", default="64,256", help="comma-separated B of the SB3 rows ('' for none)")
    parser.add_argument("--sb3-steps", type=int, default=40_000, help="AUV samples per SB3 timing")
    parser.add_argument("--tasks", default=",".join(TASKS), help="BenchMARL tasks to run")
    parser.add_argument("--out", help="also write the table to this Markdown file")
    parser.add_argument("--quick", action="store_true", help="tiny sizes (a smoke test)")
    args = parser.parse_args()
    if args.quick:
        args.worlds, args.frames, args.frames_per_batch, args.hidden = 4, 40, 40, "16"
        args.sb3_worlds, args.sb3_steps, args.rollout_steps = "4", 256, 5
    pz_frames = args.pettingzoo_frames or args.frames
    tasks = [t for t in args.tasks.split(",") if t]
    if unknown := set(tasks) - set(TASKS):
        parser.error(f"unknown --tasks {sorted(unknown)}; choose from {TASKS}")
    sb3_worlds = [int(w) for w in args.sb3_worlds.split(",") if w.strip()]
    import torch

    threads = args.torch_threads
    has_vmas = importlib.util.find_spec("vmas") is not None
    rates: dict[str, dict[str, float] | None] = {}
    for name in tasks:
        if name == "vmas" and not has_vmas:
            rates[name] = None
            continue
        frames = pz_frames if name == "pettingzoo" else args.frames
        torch.set_num_threads(threads)  # every task alike (TorchRL's SerialEnv sets its own count)
        rates[name] = benchmarl_rate(name, args.scenario, args.worlds, frames, args.frames_per_batch, args.hidden)
    rollouts = {}
    for name in tasks:
        if name != "vmas" or has_vmas:
            torch.set_num_threads(threads)
            rollouts[name] = rollout_rate(name, args.scenario, args.worlds, args.rollout_steps)
    torch.set_num_threads(1)  # as benchmarks/ppo_rate.py measures SB3
    sb3 = {b: ppo_rate("adapter", b, args.sb3_steps, 0) for b in sb3_worlds}
    lines = [
        f"machine: {cpu_model()} ({os.cpu_count()} cores), python {platform.python_version()}, numpy {np.__version__}, "
        f"torch {torch.__version__} ({threads} threads for BenchMARL and the rollouts, 1 for SB3), "
        f"OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY')}",
        "",
        "command: `" + " ".join(["python", "benchmarks/training_throughput.py", *sys.argv[1:]]) + "`",
        "",
        f"BenchMARL MAPPO, {args.worlds} worlds, {args.frames_per_batch} frames per batch, MLP {args.hidden}:",
        "",
        "| task | frames | frames/s | vs PettingZoo task | vs VMAS simple_tag | collection s | collection frames/s "
        "| collection vs PettingZoo | collection vs VMAS | training s |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    total = {k: None if r is None else r["frames"] / r["wall"] for k, r in rates.items()}
    collect = {k: None if r is None else r["frames"] / r["collection"] for k, r in rates.items()}
    names = {"batched": f"ours, batched ({args.scenario})", "pettingzoo": f"ours, PettingZoo ({args.scenario})"}
    names["vmas"] = "VMAS simple_tag (CPU)"
    for name in tasks:
        run = rates[name]
        if run is None:
            lines.append(f"| {names[name]} | | not installed (pip install vmas) | | | | | | | |")
            continue
        rate, gather = run["frames"] / run["wall"], run["frames"] / run["collection"]
        lines.append(
            f"| {names[name]} | {run['frames']:,.0f} | {rate:,.0f} | {_ratio(rate, total.get('pettingzoo'))} "
            f"| {_ratio(rate, total.get('vmas'))} | {run['collection']:.1f} | {gather:,.0f} "
            f"| {_ratio(gather, collect.get('pettingzoo'))} | {_ratio(gather, collect.get('vmas'))} "
            f"| {run['training']:.1f} |"
        )
    lines += [
        "",
        f"TorchRL rollout, random actions, {args.worlds} worlds, {args.rollout_steps} steps:",
        "",
        "| env | frames/s | vs PettingZoo task | vs VMAS simple_tag |",
        "|---|---|---|---|",
        *(
            f"| {names[name]} | {rate:,.0f} | {_ratio(rate, rollouts.get('pettingzoo'))} "
            f"| {_ratio(rate, rollouts.get('vmas'))} |"
            for name, rate in rollouts.items()
        ),
    ]
    if sb3:
        lines += [
            "",
            "SB3 PPO on AUVCaptureSB3VecEnv (default scenario, MLP 64x64, torch on 1 thread):",
            "",
            "| B | PPO AUV samples/s | collect-only AUV samples/s |",
            "|---|---|---|",
            *(f"| {b} | {learn:,.0f} | {collect:,.0f} |" for b, (learn, collect) in sb3.items()),
        ]
    report = "\n".join(lines) + "\n"
    print(report, end="")
    if args.out:
        Path(args.out).write_text(report, encoding="utf-8")


def _ratio(a: float, b: float | None) -> str:
    return "n/a" if b is None or b == 0 else f"{a / b:.1f}x"


if __name__ == "__main__":
    main()
