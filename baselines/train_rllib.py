"""Train PPO on RLlib (new API stack): one policy shared by all AUVs, or one per AUV.

The env is :class:`~auv_capture_env.rl.rllib_env.AUVCaptureRLlibEnv`, a
native RLlib ``MultiAgentEnv`` adapter (its docstring says why RLlib's
``ParallelPettingZooEnv`` wrapper is not used: it cannot end an episode in
which an AUV is scrapped on the last step). RLlib's env runners sample it in
parallel, on a local Ray or on a cluster (``--address``).

Usage::

    python baselines/train_rllib.py --scenario random_easy --iterations 50 --num-env-runners 2 --seed 0 --out runs
    python baselines/train_rllib.py --scenario random_easy --iterations 80 --resume   # continue the same run
    python baselines/train_rllib.py --address auto ...                              # join a running cluster

Everything lands in ``OUT/RUN`` with ``RUN = rllib_ppo_{scenario}_seed{seed}``
(``_per_agent`` appended with ``--policy-per-agent``):

* ``args.json``: the arguments;
* ``checkpoints/iter_{k:05d}``: an RLlib checkpoint after every iteration
  (the last ``--keep-checkpoints`` are kept), so an interrupted run loses at
  most one iteration: ``--resume`` restores the newest and trains on to
  ``--iterations``;
* ``eval.jsonl``: one line per evaluation (before the first iteration, every
  ``--eval-every`` iterations and at the end) on the fixed seeds
  ``--eval-seed-start .. + --eval-seeds - 1`` with the shared metrics of
  :func:`auv_capture_env.rollout.run_episode`;
* ``final``: the final checkpoint, a policy like any other
  (``auv-capture compare --scenario SCENARIO [--set ...] --policies bnwn,rllib:OUT/RUN/final``,
  which the script prints at the end with the run's ``--scenario`` and ``--set``).

Each iteration prints one progress line: iteration, env steps so far, env
steps per second of the iteration, the mean training-episode return and the
latest evaluation's success rate. Env steps are world steps (RLlib's
``num_env_steps_sampled_lifetime``); each moves every live AUV once.
``--seed`` seeds RLlib (torch, the env runners' worlds); with several env
runners the sampled batches depend on timing, so runs are not bit-identical.
"""

from __future__ import annotations

import json
import shlex
import shutil
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import ray
from ray.rllib.algorithms.algorithm import Algorithm
from ray.rllib.algorithms.ppo import PPOConfig
from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
from ray.rllib.core.rl_module.rl_module import RLModuleSpec

from auv_capture_env.cli import parse_overrides
from auv_capture_env.core.agents import agent_names
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.rl.eval_records import read_jsonl, summarize_episodes
from auv_capture_env.rl.rllib_env import (
    SHARED,
    per_agent_mapping,
    register_rllib_env,
    resolve_env_config,
    shared_mapping,
)
from auv_capture_env.rl.rllib_policy import evaluate_modules

sys.path.insert(0, str(Path(__file__).resolve().parent))
from options import OUT, SCENARIO, SET, build_parser, option, parse_into


@dataclass
class Args:
    """Command-line arguments (see ``--help``): each field declares its option once (``options.option``)."""

    scenario: str = option("random_easy", SCENARIO)
    set: list[str] = option([], SET, metavar="KEY=VALUE")
    policy_per_agent: bool = option(False, "one policy per AUV instead of one shared")
    iterations: int = option(20, "training iterations in all (default %(default)s)", minimum=1)
    address: str | None = option(None, "Ray cluster to join (e.g. auto or HOST:6379; default: start a local Ray)")
    num_cpus: int | None = option(None, "CPUs of the local Ray (default: all; not with --address)", minimum=1)
    num_env_runners: int = option(1, "RLlib env runners (0: sample in the driver)", minimum=0)
    seed: int = option(0, "seed of RLlib and the worlds (default %(default)s)", minimum=0)
    out: str = option("runs", OUT)
    resume: bool = option(False, "continue from the newest checkpoint of the run")
    eval_every: int = option(5, "iterations between evaluations (0: start, end)", minimum=0)
    eval_seeds: int = option(10, "episodes per evaluation (default %(default)s)", minimum=1)
    eval_seed_start: int = option(1000, "first evaluation seed", minimum=0)
    keep_checkpoints: int = option(2, "iteration checkpoints kept", minimum=1)
    train_batch_size: int = option(4000, "env steps per iteration", minimum=1)
    minibatch_size: int = option(512, "PPO minibatch size", minimum=1)
    num_epochs: int = option(10, "PPO epochs per iteration", minimum=1)
    lr: float = option(3e-4, "Adam step size")
    gamma: float = option(0.99, "discount")
    entropy_coeff: float = option(0.0, "entropy bonus")
    hidden: str = option("64,64", "hidden layer sizes of every network (default %(default)s)")


def parse_args(argv: list[str] | None = None) -> Args:
    """Parse the command line into :class:`Args`."""
    args = parse_into(Args, argv, __doc__.split("\n\n")[0])
    if args.num_cpus is not None and args.address:
        build_parser(Args).error("--num-cpus sizes a local Ray; leave it out with --address")
    return args


def run_name(args: Args) -> str:
    """``rllib_ppo_{scenario}_seed{seed}``, ``_per_agent`` appended with ``--policy-per-agent``."""
    return f"rllib_ppo_{Path(args.scenario).stem}_seed{args.seed}" + ("_per_agent" if args.policy_per_agent else "")


def env_config(args: Args) -> dict[str, Any]:
    """RLlib's ``env_config``: the scenario and the ``--set`` overrides (plain data, shipped to every env runner)."""
    return {"scenario": args.scenario, "overrides": parse_overrides(args.set)}


def compare_command(args: Args, final: Path) -> str:
    """The ``auv-capture compare`` command that scores checkpoint ``final`` on the run's own config.

    It carries the run's ``--scenario`` and every ``--set``, so the policy is
    evaluated on the observations it was trained on (quoted for a POSIX shell).
    """
    words = ["auv-capture", "compare", "--scenario", args.scenario]
    for item in args.set:
        words += ["--set", item]
    words += ["--policies", f"bnwn,rllib:{final}"]
    return shlex.join(words)


def make_algo_config(args: Args, config: EnvConfig) -> PPOConfig:
    """PPO on the new API stack (RL modules, learners, env runners) for ``args``."""
    agents = agent_names(config.auv.count)
    module_ids = agents if args.policy_per_agent else [SHARED]
    model = {"fcnet_hiddens": [int(h) for h in args.hidden.split(",")], "vf_share_layers": False}
    return (
        PPOConfig()
        .api_stack(enable_rl_module_and_learner=True, enable_env_runner_and_connector_v2=True)
        .environment(register_rllib_env(), env_config=env_config(args))
        .env_runners(num_env_runners=args.num_env_runners, num_envs_per_env_runner=1)
        .multi_agent(
            policies=set(module_ids),
            policy_mapping_fn=per_agent_mapping if args.policy_per_agent else shared_mapping,
        )
        .rl_module(
            rl_module_spec=MultiRLModuleSpec(rl_module_specs={m: RLModuleSpec(model_config=model) for m in module_ids})
        )
        .training(
            train_batch_size_per_learner=args.train_batch_size,
            minibatch_size=min(args.minibatch_size, args.train_batch_size),
            num_epochs=args.num_epochs,
            lr=args.lr,
            gamma=args.gamma,
            entropy_coeff=args.entropy_coeff,
        )
        .debugging(seed=args.seed)
    )


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The iteration checkpoint with the highest iteration in ``run_dir/checkpoints``, if any."""
    found = sorted((run_dir / "checkpoints").glob("iter_*"))
    return found[-1] if found else None


def save_checkpoint(algo: Algorithm, run_dir: Path, keep: int) -> Path:
    """Save ``algo`` to ``checkpoints/iter_{k:05d}`` and drop all but the newest ``keep``."""
    path = run_dir / "checkpoints" / f"iter_{algo.iteration:05d}"
    partial = path.with_name(path.name + ".partial")  # renamed when complete: an interrupted save is never "latest"
    shutil.rmtree(partial, ignore_errors=True)
    algo.save_to_path(str(partial.resolve()))
    shutil.rmtree(path, ignore_errors=True)
    partial.rename(path)
    for old in sorted((run_dir / "checkpoints").glob("iter_*"))[:-keep]:
        shutil.rmtree(old, ignore_errors=True)
    return path


def summarize_eval(results: list[dict[str, Any]], iteration: int, env_steps: int, wall_s: float) -> dict[str, Any]:
    """One ``eval.jsonl`` record from :func:`~auv_capture_env.rl.rllib_policy.evaluate_modules`' results."""
    return {
        "iteration": int(iteration),
        "env_steps": int(env_steps),
        "wall_s": round(wall_s, 1),
        **summarize_episodes(results),
    }


def read_eval(path: Path) -> list[dict[str, Any]]:
    """The records of an ``eval.jsonl`` (empty if there is none)."""
    return read_jsonl(path)


def _env_steps(algo: Algorithm) -> int:
    """World steps sampled so far (lifetime, survives a restore)."""
    from ray.rllib.utils.metrics import ENV_RUNNER_RESULTS, NUM_ENV_STEPS_SAMPLED_LIFETIME

    try:
        value = algo.metrics.peek((ENV_RUNNER_RESULTS, NUM_ENV_STEPS_SAMPLED_LIFETIME), default=0)
    except KeyError:
        value = 0
    return int(value)


def train(args: Args) -> Path:
    """Train (or resume) the run of ``args``; returns the final checkpoint folder."""
    config = resolve_env_config(env_config(args))
    run_dir = Path(args.out) / run_name(args)
    eval_path = run_dir / "eval.jsonl"
    if run_dir.exists() and not args.resume and (latest_checkpoint(run_dir) or eval_path.exists()):
        raise SystemExit(f"{run_dir} already holds a run: pass --resume to continue it, or choose another --out")
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "args.json").write_text(json.dumps(asdict(args), indent=1), encoding="utf-8")
    if not ray.is_initialized():  # a caller (or a test) may have started Ray already
        ray.init(address=args.address, num_cpus=args.num_cpus, include_dashboard=False, log_to_driver=False)

    algo = make_algo_config(args, config).build_algo()
    try:
        earlier = read_eval(eval_path)
        start = time.time() - (earlier[-1]["wall_s"] if earlier else 0.0)
        ckpt = latest_checkpoint(run_dir) if args.resume else None
        if ckpt is not None:
            algo.restore_from_path(str(ckpt.resolve()))
            print(f"resumed from {ckpt} (iteration {algo.iteration})", file=sys.stderr)
        seeds = list(range(args.eval_seed_start, args.eval_seed_start + args.eval_seeds))

        def evaluate() -> dict[str, Any]:
            results = evaluate_modules(algo.env_runner.module, seeds, config=config, name="rllib")
            record = summarize_eval(results, algo.iteration, _env_steps(algo), time.time() - start)
            with eval_path.open("a", encoding="utf-8") as f:
                f.write(json.dumps(record) + "\n")
            return record

        done = {r["iteration"] for r in earlier}
        last = evaluate() if algo.iteration not in done else earlier[-1]
        while algo.iteration < args.iterations:
            before, t0 = _env_steps(algo), time.perf_counter()
            result = algo.train()
            rate = (_env_steps(algo) - before) / max(time.perf_counter() - t0, 1e-9)
            save_checkpoint(algo, run_dir, args.keep_checkpoints)
            if algo.iteration == args.iterations or (args.eval_every and algo.iteration % args.eval_every == 0):
                last = evaluate()
            ret = result.get("env_runners", {}).get("episode_return_mean", float("nan"))
            print(
                f"iter {algo.iteration}/{args.iterations} | env steps {_env_steps(algo)} | {rate:.0f} steps/s"
                f" | train return {ret:.2f} | eval success {last['success_rate']:.2f} (iter {last['iteration']})",
                flush=True,
            )
        final = run_dir / "final"
        shutil.rmtree(final, ignore_errors=True)
        algo.save_to_path(str(final.resolve()))
    finally:
        algo.stop()
    print(f"final checkpoint {final}; compare it with: {compare_command(args, final)}")
    return final


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    train(parse_args(argv))
    return 0


if __name__ == "__main__":
    sys.exit(main())
