"""Train MAPPO, IPPO or MASAC with BenchMARL on any scenario (the ``marl`` extra).

The task is :class:`~auv_capture_env.rl.benchmarl_task.AUVCaptureBatchedTaskClass`:
one :class:`~auv_capture_env.rl.torchrl_env.AUVCaptureTorchRLEnv` of
``--n-envs`` worlds (default 60) stepped as whole arrays, one agent group
``auv`` with parameter sharing (BenchMARL's default), the env's global state
for the centralized critics (MAPPO, MASAC); a world's episode ends when the
env ends it. ``--pettingzoo`` uses
:class:`~auv_capture_env.rl.benchmarl_task.AUVCaptureTaskClass` instead:
``auv_capture_v1`` through TorchRL's ``PettingZooWrapper``, ``--n-envs``
(default 4) such worlds stepped in turn, a world reset at its first
collision unless ``--done-on-all``. BenchMARL counts frames as world steps
(each moves every live AUV once).

Usage::

    python baselines/train_benchmarl.py --algorithm mappo --scenario paper_dynamic_current --max-frames 1000000 --seed 0
    python baselines/train_benchmarl.py --algorithm masac --scenario random_easy --set auv.count=6
    python baselines/train_benchmarl.py --algorithm masac --pettingzoo --set auv.count=6 --done-on-all
    python baselines/train_benchmarl.py --algorithm ippo --discrete --max-frames 60000 --out runs

Everything lands in ``OUT/`` in BenchMARL's layout: one folder per
experiment (``{algorithm}_auv_capture_mlp__{hash}_{date}``) with
``config.pkl``, a JSON of the evaluations (``--eval-every``) and CSV scalars
(``collection/auv_capture/success_rate``, ``collection/auv/info/*``, returns,
losses, timers). Without ``--eval-every`` only the evaluation before
training runs. Runs on the CPU unless ``--device`` says otherwise.

Threads: the script sets ``OMP_WAIT_POLICY=PASSIVE`` (unless it is set)
before torch is imported, so that torch's OpenMP workers sleep between
operations instead of spinning. On a 2-core machine with other work on it,
spinning workers made one MAPPO iteration 5-10 times slower (the
Performance page's training table); with ``PASSIVE``, two torch threads
train as fast as one there.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # read once, when torch's libgomp loads: before any torch import

import sys
import time
from dataclasses import dataclass
from pathlib import Path

from benchmarl.algorithms import IppoConfig, MappoConfig, MasacConfig
from benchmarl.experiment import Experiment, ExperimentConfig
from benchmarl.models import MlpConfig

from auv_capture_env.cli import parse_overrides
from auv_capture_env.rl.benchmarl_task import (
    AUVCaptureTaskClass,
    auv_capture_batched_task,
    auv_capture_task,
)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from options import SCENARIO, SET, build_parser, option, parse_into

ALGORITHMS = {"mappo": MappoConfig, "ippo": IppoConfig, "masac": MasacConfig}
ON_POLICY = ("mappo", "ippo")


@dataclass
class Args:
    """Command-line arguments (see ``--help``): each field declares its option once (``options.option``)."""

    algorithm: str = option("mappo", "default %(default)s", choices=sorted(ALGORITHMS))
    scenario: str = option("random_easy", SCENARIO)
    set: list[str] = option([], SET, metavar="KEY=VALUE")
    max_frames: int = option(1_000_000, "world steps in all (default %(default)s)", minimum=1)
    seed: int = option(0, "seed of torch and the worlds (default %(default)s)", minimum=0)
    n_envs: int | None = option(None, "worlds per env (default 60; 4 with --pettingzoo, stepped in turn)", minimum=1)
    pettingzoo: bool = option(False, "the PettingZooWrapper task (one world per TorchRL env) instead")
    threads: int = option(1, "kernel threads of the batched env (%(default)s)", minimum=1)
    frames_per_batch: int = option(6000, "world steps per iteration (%(default)s)", minimum=1)
    minibatch_size: int = option(400, "on-policy minibatch (%(default)s)", minimum=1)
    minibatch_iters: int = option(10, "on-policy epochs (%(default)s)", minimum=1)
    optimizer_steps: int = option(1000, "off-policy updates per iteration (%(default)s)", minimum=1)
    train_batch_size: int = option(128, "off-policy batch (%(default)s)", minimum=1)
    memory_size: int = option(1_000_000, "off-policy replay size (%(default)s)", minimum=1)
    lr: float = option(5e-5, "Adam step size (default %(default)s)")
    gamma: float = option(0.99, "discount (default %(default)s)")
    hidden: str = option("256,256", "hidden layer sizes of every network (default %(default)s)")
    discrete: bool = option(False, "discrete actions (action_mode=discrete)")
    done_on_all: bool = option(
        False,
        "reset a world when all AUVs are done (TorchRL use_mask=True, done_on_any=False), not at the first one",
    )
    eval_every: int = option(0, "iterations between evaluations (0: only the first)", minimum=0)
    eval_episodes: int = option(10, "episodes per evaluation", minimum=1)
    device: str = option("cpu", "torch device of sampling and training (default %(default)s)")
    out: str = option("runs/benchmarl", "BenchMARL's save folder (default %(default)s)")
    loggers: str = option("csv", "comma-separated BenchMARL loggers: csv, wandb, ... or ''")


def parse_args(argv: list[str] | None = None) -> Args:
    """Parse the command line into :class:`Args`."""
    args = parse_into(Args, argv, __doc__.split("\n\n")[0])
    if args.n_envs is None:
        args.n_envs = 4 if args.pettingzoo else 60
    if args.done_on_all and not args.pettingzoo:
        build_parser(Args).error(
            "--done-on-all needs --pettingzoo (the batched task always runs the env's own episodes)"
        )
    return args


def experiment_config(args: Args) -> ExperimentConfig:
    """BenchMARL's defaults with the budget, sizes and devices of ``args``."""
    cfg = ExperimentConfig.get_from_yaml()
    cfg.sampling_device = cfg.train_device = cfg.buffer_device = args.device
    cfg.prefer_continuous_actions = not args.discrete
    cfg.max_n_frames = args.max_frames
    cfg.max_n_iters = None
    cfg.gamma = args.gamma
    cfg.lr = args.lr
    cfg.on_policy_collected_frames_per_batch = cfg.off_policy_collected_frames_per_batch = args.frames_per_batch
    assert args.n_envs is not None  # parse_args fills it in
    cfg.on_policy_n_envs_per_worker = cfg.off_policy_n_envs_per_worker = args.n_envs
    cfg.on_policy_minibatch_size = min(args.minibatch_size, args.frames_per_batch)
    cfg.on_policy_n_minibatch_iters = args.minibatch_iters
    cfg.off_policy_n_optimizer_steps = args.optimizer_steps
    cfg.off_policy_train_batch_size = args.train_batch_size
    cfg.off_policy_memory_size = args.memory_size
    cfg.evaluation = True
    # BenchMARL evaluates before the first update and then every evaluation_interval frames.
    every = args.eval_every if args.eval_every > 0 else 10**9
    cfg.evaluation_interval = every * args.frames_per_batch
    cfg.evaluation_episodes = args.eval_episodes
    cfg.render = False
    cfg.loggers = [name for name in args.loggers.split(",") if name]
    cfg.create_json = True
    cfg.save_folder = args.out
    cfg.checkpoint_at_end = True
    return cfg


def model_config(hidden: str) -> MlpConfig:
    """An MLP with the given hidden sizes (``"256,256"``), BenchMARL's activation."""
    model = MlpConfig.get_from_yaml()
    model.num_cells = [int(h) for h in hidden.split(",")]
    return model


def build(args: Args) -> Experiment:
    """The BenchMARL experiment for ``args`` (the save folder is created)."""
    Path(args.out).mkdir(parents=True, exist_ok=True)
    task: AUVCaptureTaskClass
    if args.pettingzoo:
        task = auv_capture_task(
            args.scenario,
            use_mask=args.done_on_all,
            done_on_any=not args.done_on_all,
            **parse_overrides(args.set),
        )
    else:
        task = auv_capture_batched_task(args.scenario, threads=args.threads, **parse_overrides(args.set))
    return Experiment(
        task=task,
        algorithm_config=ALGORITHMS[args.algorithm].get_from_yaml(),
        model_config=model_config(args.hidden),
        critic_model_config=model_config(args.hidden),
        seed=args.seed,
        config=experiment_config(args),
    )


def train(args: Args) -> Experiment:
    """Build and run the experiment; print one summary line."""
    t0 = time.perf_counter()
    experiment = build(args)
    experiment.run()
    wall = time.perf_counter() - t0
    print(
        f"{args.algorithm} {Path(args.scenario).stem} seed {args.seed}: {experiment.n_iters_performed} iterations, "
        f"{experiment.total_frames} frames, {experiment.total_frames / wall:.0f} frames/s, "
        f"mean return {experiment.mean_return:.3f}, folder {experiment.folder_name}"
    )
    return experiment


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    train(parse_args(argv))
    return 0


if __name__ == "__main__":
    sys.exit(main())
