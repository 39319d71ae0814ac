"""Train one shared Stable-Baselines3 policy for every AUV (parameter sharing).

The env is :class:`~auv_capture_env.rl.vec_env.AUVCaptureSB3VecEnv`: ``--n-envs``
worlds stepped together by the batched env, one SB3 slot per AUV. PPO (the
default) keeps scrapped-AUV slots out of its losses
(:mod:`auv_capture_env.rl.buffers`); SAC and TD3 need continuous actions.

Usage::

    python baselines/train_sb3.py --scenario random_easy --total-steps 500000 --n-envs 8 --seed 0 --out runs
    python baselines/train_sb3.py --scenario random_easy --init-from-demos demos/bnwn_random_easy.npz
    python baselines/train_sb3.py --scenario random_easy --resume      # continue from the last checkpoint

Everything lands in ``OUT/RUN`` with ``RUN = {algo}_{scenario}_seed{seed}``
(``_bc`` appended with ``--init-from-demos``):

* ``args.json``: the arguments;
* ``checkpoints/ckpt_{steps}.zip`` every ``--checkpoint-every`` steps (and
  ``replay_buffer.pkl`` for SAC/TD3), so an interrupted run loses at most
  one interval: ``--resume`` loads the newest one and trains on to
  ``--total-steps``;
* ``eval.jsonl``: one line per evaluation (every ``--eval-every`` steps, at
  the start and at the end) on the fixed seeds ``--eval-seed-start ..
  + --eval-seeds - 1`` with the shared metrics of
  :func:`auv_capture_env.rollout.run_episode` (success rate, team return,
  steps, collisions, path length);
* ``model.zip``: the final model, a policy like any other
  (``auv-capture compare --policies bnwn,sb3:OUT/RUN/model.zip``);
* ``tb/``: TensorBoard logs, when tensorboard is installed
  (``tensorboard --logdir OUT``).

Steps are environment samples, one per AUV per world step (SB3's
``num_timesteps``). Everything is seeded by ``--seed``: torch, the worlds
(the batched env's generator), PPO's minibatch order.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from gymnasium import spaces
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

from auv_capture_env.cli import parse_overrides
from auv_capture_env.core.params import EnvConfig, config_from_dict
from auv_capture_env.rl.bc import behaviour_cloning
from auv_capture_env.rl.buffers import GhostMaskCallback, MaskedRolloutBuffer
from auv_capture_env.rl.demos import load_demos
from auv_capture_env.rl.records import read_jsonl, summarize_episodes
from auv_capture_env.rl.sb3_policy import evaluate_model
from auv_capture_env.rl.vec_env import AUVCaptureSB3VecEnv
from auv_capture_env.scenarios import load_scenario

ALGOS: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "sac": SAC, "td3": TD3}


@dataclass
class Args:
    """Command-line arguments (see ``--help``)."""

    scenario: str = "random_easy"
    algo: str = "ppo"
    total_steps: int = 200_000
    n_envs: int = 8
    seed: int = 0
    out: str = "runs"
    init_from_demos: str | None = None
    resume: bool = False
    eval_every: int = 50_000
    eval_seeds: int = 20
    eval_seed_start: int = 1000
    checkpoint_every: int = 50_000
    n_steps: int = 128
    batch_size: int = 512
    learning_rate: float = 3e-4
    gamma: float = 0.99
    ent_coef: float = 0.0
    bc_epochs: int = 30
    buffer_size: int = 200_000
    net_arch: str = "64,64"
    device: str = "cpu"
    progress: bool = True
    set: list[str] = field(default_factory=list)


def parse_args(argv: list[str] | None = None) -> Args:
    """Parse the command line into :class:`Args`."""
    d = Args()
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--scenario", default=d.scenario, help="shipped scenario name or YAML file (default %(default)s)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override (repeatable)")
    p.add_argument("--algo", choices=sorted(ALGOS), default=d.algo, help="algorithm (default %(default)s)")
    p.add_argument("--total-steps", type=int, default=d.total_steps, help="environment samples (AUV steps) in all")
    p.add_argument("--n-envs", type=int, default=d.n_envs, help="worlds stepped together (SB3 sees n_envs * N slots)")
    p.add_argument("--seed", type=int, default=d.seed, help="seed of everything (default %(default)s)")
    p.add_argument("--out", default=d.out, help="output folder; the run goes into OUT/RUN (default %(default)s)")
    p.add_argument("--init-from-demos", metavar="FILE.npz", help="behaviour-clone these demonstrations first (PPO)")
    p.add_argument("--resume", action="store_true", help="continue from the newest checkpoint of the run")
    p.add_argument("--eval-every", type=int, default=d.eval_every, help="steps between evaluations (0: start, end)")
    p.add_argument("--eval-seeds", type=int, default=d.eval_seeds, help="episodes per evaluation (default %(default)s)")
    p.add_argument("--eval-seed-start", type=int, default=d.eval_seed_start, help="first evaluation seed")
    p.add_argument("--checkpoint-every", type=int, default=d.checkpoint_every, help="steps between checkpoints")
    p.add_argument("--n-steps", type=int, default=d.n_steps, help="PPO: rollout steps per slot")
    p.add_argument("--batch-size", type=int, default=d.batch_size, help="minibatch size")
    p.add_argument("--learning-rate", type=float, default=d.learning_rate, help="Adam step size")
    p.add_argument("--gamma", type=float, default=d.gamma, help="discount")
    p.add_argument("--ent-coef", type=float, default=d.ent_coef, help="PPO: entropy bonus")
    p.add_argument("--bc-epochs", type=int, default=d.bc_epochs, help="behaviour-cloning epochs over the demos")
    p.add_argument("--buffer-size", type=int, default=d.buffer_size, help="SAC/TD3: replay buffer size")
    p.add_argument("--net-arch", default=d.net_arch, help="hidden layer sizes of every network (default %(default)s)")
    p.add_argument("--device", default=d.device, help="torch device (default %(default)s)")
    p.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    ns = p.parse_args(argv)
    args = Args(**vars(ns))
    for name in ("total_steps", "n_envs", "n_steps", "batch_size", "eval_seeds", "bc_epochs", "buffer_size"):
        if getattr(args, name) <= 0:
            p.error(f"--{name.replace('_', '-')} must be positive")
    for name in ("eval_every", "checkpoint_every", "seed", "eval_seed_start"):
        if getattr(args, name) < 0:
            p.error(f"--{name.replace('_', '-')} must be non-negative")
    if args.init_from_demos and args.algo != "ppo":
        p.error("--init-from-demos clones into PPO's actor-critic policy; use --algo ppo")
    return args


def run_name(args: Args) -> str:
    """``{algo}_{scenario}_seed{seed}``, ``_bc`` appended when starting from demonstrations."""
    scenario = Path(args.scenario).stem
    return f"{args.algo}_{scenario}_seed{args.seed}" + ("_bc" if args.init_from_demos else "")


def resolve_config(args: Args) -> EnvConfig:
    """The training config: the scenario with the ``--set`` overrides."""
    overrides = parse_overrides(args.set)
    return load_scenario(args.scenario, **overrides) if args.scenario else config_from_dict(None, **overrides)


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The checkpoint with the most steps in ``run_dir/checkpoints``, if any."""
    found = sorted((run_dir / "checkpoints").glob("ckpt_*.zip"))
    return found[-1] if found else None


def make_model(args: Args, env: AUVCaptureSB3VecEnv, tb_dir: str | None) -> BaseAlgorithm:
    """A fresh model of ``args.algo`` on ``env``."""
    common: dict[str, Any] = {
        "learning_rate": args.learning_rate,
        "gamma": args.gamma,
        "seed": args.seed,
        "device": args.device,
        "tensorboard_log": tb_dir,
        "verbose": 0,
        "policy_kwargs": {"net_arch": [int(w) for w in args.net_arch.split(",") if w.strip()]},
    }
    if args.algo == "ppo":
        return PPO(
            "MlpPolicy",
            env,
            n_steps=args.n_steps,
            batch_size=args.batch_size,
            n_epochs=5,
            gae_lambda=0.95,
            ent_coef=args.ent_coef,
            # Ghost slots (scrapped AUVs) are kept out of the losses, see auv_capture_env.rl.buffers.
            rollout_buffer_class=MaskedRolloutBuffer,
            rollout_buffer_kwargs={"seed": args.seed},
            **common,
        )
    if not isinstance(env.action_space, spaces.Box):
        raise SystemExit(f"--algo {args.algo} needs continuous actions (action_mode speed_turn or velocity)")
    return ALGOS[args.algo](
        "MlpPolicy",
        env,
        buffer_size=args.buffer_size,
        batch_size=args.batch_size,
        learning_starts=min(1000, args.total_steps // 4),
        **common,
    )


# --------------------------------------------------------------------------- callbacks


class ProgressBar(BaseCallback):
    """A tqdm bar over the environment samples, with the latest evaluation's success rate."""

    def __init__(self, total: int, initial: int) -> None:
        super().__init__()
        self.total, self.initial = total, initial
        self.bar: Any = None

    def _on_training_start(self) -> None:
        from tqdm import tqdm

        self.bar = tqdm(total=self.total, initial=self.initial, unit="step", unit_scale=True, file=sys.stderr)

    def _on_step(self) -> bool:
        self.bar.update(self.model.num_timesteps - self.bar.n)
        return True

    def _on_training_end(self) -> None:
        self.bar.close()


class Checkpoints(BaseCallback):
    """Saves ``checkpoints/ckpt_{steps}.zip`` every ``every`` steps (and the replay buffer of off-policy algorithms)."""

    def __init__(self, folder: Path, every: int) -> None:
        super().__init__()
        self.folder, self.every = folder, every
        self.next = 0

    def _on_training_start(self) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        self.next = (self.model.num_timesteps // self.every + 1) * self.every if self.every else 0

    def _on_step(self) -> bool:
        if self.every and self.model.num_timesteps >= self.next:
            self.save()
            self.next = (self.model.num_timesteps // self.every + 1) * self.every
        return True

    def save(self) -> Path:
        """Write a checkpoint at the current step count."""
        path = self.folder / f"ckpt_{self.model.num_timesteps:010d}.zip"
        self.model.save(path)
        if isinstance(self.model, OffPolicyAlgorithm):
            self.model.save_replay_buffer(self.folder / "replay_buffer.pkl")
        return path


class PeriodicEval(BaseCallback):
    """Evaluates the policy on fixed seeds with the shared metrics; appends the results to ``eval.jsonl``."""

    def __init__(self, path: Path, config: EnvConfig, seeds: list[int], every: int, name: str) -> None:
        super().__init__()
        self.path, self.config, self.seeds, self.every, self.name = path, config, seeds, every, name
        self.next = 0
        earlier = read_eval(path)  # a resumed run counts its wall-clock time on from its last record
        self.start = time.time() - (earlier[-1]["wall_s"] if earlier else 0.0)

    def _on_training_start(self) -> None:
        done = {r["timesteps"] for r in read_eval(self.path)}
        if self.model.num_timesteps not in done:
            self.evaluate()
        self.next = (self.model.num_timesteps // self.every + 1) * self.every if self.every else sys.maxsize

    def _on_step(self) -> bool:
        if self.model.num_timesteps >= self.next:
            self.evaluate()
            self.next = (self.model.num_timesteps // self.every + 1) * self.every
        return True

    def _on_training_end(self) -> None:
        # The final policy, unless an evaluation ran less than half an interval before.
        earlier = read_eval(self.path)
        if not earlier or self.model.num_timesteps - earlier[-1]["timesteps"] >= max(self.every // 2, 1):
            self.evaluate()

    def evaluate(self) -> dict[str, Any]:
        """One evaluation: record, log and return it."""
        results = evaluate_model(self.model, self.seeds, config=self.config, name=self.name)
        record = summarize_eval(results, self.model.num_timesteps, time.time() - self.start)
        with self.path.open("a", encoding="utf-8") as f:
            f.write(json.dumps(record) + "\n")
        for key in ("success_rate", "return_mean", "steps_mean", "collisions_mean"):
            self.logger.record(f"eval/{key}", record[key])
        return record


def summarize_eval(results: list[dict[str, Any]], timesteps: int, wall_s: float) -> dict[str, Any]:
    """One ``eval.jsonl`` record from :func:`~auv_capture_env.rl.sb3_policy.evaluate_model`'s results."""
    return {
        "timesteps": int(timesteps),
        "wall_s": round(wall_s, 1),
        **summarize_episodes(results),
    }


def read_eval(path: Path) -> list[dict[str, Any]]:
    """The records of an ``eval.jsonl`` (empty if there is none)."""
    return read_jsonl(path)


# --------------------------------------------------------------------------- training


def train(args: Args) -> Path:
    """Train (or resume) the run described by ``args``; the run folder.

    Raises:
        SystemExit: The run folder has checkpoints but ``--resume`` was not given.
    """
    run_dir = Path(args.out) / run_name(args)
    ckpt_dir = run_dir / "checkpoints"
    eval_path = run_dir / "eval.jsonl"
    config = resolve_config(args)
    env = AUVCaptureSB3VecEnv(num_worlds=args.n_envs, config=config)
    tb_dir = str(run_dir / "tb") if importlib.util.find_spec("tensorboard") is not None else None
    checkpoint = latest_checkpoint(run_dir)
    if checkpoint is not None and not args.resume:
        raise SystemExit(f"{run_dir} already has checkpoints: add --resume to continue it, or pick another --out")
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "args.json").write_text(json.dumps(asdict(args), indent=1), encoding="utf-8")

    if checkpoint is not None:
        model = ALGOS[args.algo].load(checkpoint, env=env, device=args.device, tensorboard_log=tb_dir)
        replay = ckpt_dir / "replay_buffer.pkl"
        if isinstance(model, OffPolicyAlgorithm) and replay.exists():
            model.load_replay_buffer(replay)
        # New worlds from a seed of their own, so a resumed run does not replay the first episodes.
        model.set_random_seed(args.seed + model.num_timesteps)
        kept = [r for r in read_eval(eval_path) if r["timesteps"] <= model.num_timesteps]
        eval_path.write_text("".join(json.dumps(r) + "\n" for r in kept), encoding="utf-8")
        print(f"resuming {run_dir.name} from {checkpoint.name} at {model.num_timesteps} steps", file=sys.stderr)
    else:
        eval_path.unlink(missing_ok=True)
        model = make_model(args, env, tb_dir)
        if args.init_from_demos:
            demos = load_demos(args.init_from_demos)
            if demos.scenario != Path(args.scenario).stem and demos.scenario != args.scenario:
                print(f"note: demos recorded on {demos.scenario!r}, training on {args.scenario!r}", file=sys.stderr)
            result = behaviour_cloning(
                model.policy,
                demos,
                epochs=args.bc_epochs,
                gamma=args.gamma,
                seed=args.seed,  # type: ignore[arg-type]
            )
            print(
                f"behaviour cloning on {result.samples} samples of {demos.policy!r}: "
                f"expert-action NLL {result.nll_before:.3f} -> {result.nll_after:.3f}",
                file=sys.stderr,
            )

    remaining = args.total_steps - model.num_timesteps
    seeds = list(range(args.eval_seed_start, args.eval_seed_start + args.eval_seeds))
    checkpoints = Checkpoints(ckpt_dir, args.checkpoint_every)
    callbacks: list[BaseCallback] = [
        GhostMaskCallback(),
        checkpoints,
        PeriodicEval(eval_path, config, seeds, args.eval_every, run_name(args)),
    ]
    if args.progress:
        callbacks.append(ProgressBar(args.total_steps, model.num_timesteps))
    if remaining > 0:
        model.learn(
            remaining,
            callback=CallbackList(callbacks),
            reset_num_timesteps=checkpoint is None,
            tb_log_name="train",
        )
        checkpoints.save()
    model.save(run_dir / "model.zip")
    env.close()
    last = read_eval(eval_path)[-1] if read_eval(eval_path) else None
    if last is not None:
        print(
            f"{run_dir.name}: {model.num_timesteps} steps, eval success {100 * last['success_rate']:.0f}% "
            f"on {last['episodes']} seeds, team return {last['return_mean']:.1f}; wrote {run_dir / 'model.zip'}"
        )
    return run_dir


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    train(parse_args(argv))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
