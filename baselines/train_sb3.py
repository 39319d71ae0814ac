"""Train one shared Stable-Baselines3 policy for every AUV (parameter sharing).

The env is :class:`~auv_capture_env.rl.vec_env.AUVCaptureSB3VecEnv`: ``--n-envs``
worlds stepped together by the batched env, one SB3 slot per AUV. PPO (the
default) keeps scrapped-AUV slots out of its losses
(:mod:`auv_capture_env.rl.buffers`); SAC and TD3 need continuous actions.

Usage::

    python baselines/train_sb3.py --scenario random_easy --total-steps 500000 --n-envs 8 --seed 0 --out runs
    python baselines/train_sb3.py --scenario random_easy --init-from-demos demos/bnwn_random_easy.npz
    python baselines/train_sb3.py --scenario random_easy --resume      # continue from the last checkpoint
    python baselines/train_sb3.py --recipe ippo_random_easy --seed 1   # a recipe of baselines/recipes/
    python baselines/train_sb3.py --recipe ippo_random_easy --all-seeds

A recipe (:mod:`recipe`, ``baselines/recipes/NAME.yaml``) sets the scenario,
budget, seeds and hyper-parameters, and may add observation and reward
normalization (SB3's ``VecNormalize``), a curriculum (a sequence of
scenarios with their step counts) and the centralized critic of MAPPO
(:mod:`auv_capture_env.rl.mappo`); flags given on the command line override
it. Its runs are named ``{recipe}_seed{seed}``.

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
* ``model.npz`` (PPO): the final actor exported for the numpy forward pass
  (``npz:OUT/RUN/model.npz``, no torch needed; the file records the recipe,
  seed, commit and steps), and ``best.npz``, the actor of the evaluation
  with the highest success rate. PPO's evaluations run this exported actor,
  so they include the ``VecNormalize`` statistics when a recipe uses them;
* ``vecnormalize.pkl`` (with normalization): SB3's statistics, also kept
  with every checkpoint for ``--resume``;
* ``tb/``: TensorBoard logs, when tensorboard is installed
  (``tensorboard --logdir OUT``).

Steps are environment samples, one per AUV per world step (SB3's
``num_timesteps``). Everything is seeded by ``--seed``: torch, the worlds
(the batched env's generator), PPO's minibatch order. Torch runs
``--torch-threads`` threads (default 1). Each ``eval.jsonl`` record also
has ``env_s`` (seconds spent stepping the env so far) and ``eval_s``
(seconds spent evaluating), so that ``wall_s - env_s - eval_s`` is SB3's
own work (rollout inference and the PPO update).
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.utils import LinearSchedule
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecFrameStack, VecNormalize
from stable_baselines3.common.vec_env.base_vec_env import VecEnvStepReturn
from torch import nn

from auv_capture_env import auv_capture_v1
from auv_capture_env.cli import parse_overrides
from auv_capture_env.core.params import ConfigError, EnvConfig, config_from_dict
from auv_capture_env.policies.pretrained import DEFAULT_OBS_VAR_FLOOR, PretrainedPolicy, save_weights
from auv_capture_env.rl.bc import behaviour_cloning
from auv_capture_env.rl.buffers import GhostMaskCallback, MaskedRolloutBuffer
from auv_capture_env.rl.demos import Demos, collect_demos, load_demos, save_demos
from auv_capture_env.rl.eval_records import read_jsonl, summarize_episodes
from auv_capture_env.rl.export import git_commit, weights_from_model
from auv_capture_env.rl.family_vec_env import FamilyVecEnv
from auv_capture_env.rl.normalize import FlooredVecNormalize
from auv_capture_env.rl.sb3_policy import evaluate_model
from auv_capture_env.rl.vec_env import AUVCaptureSB3VecEnv
from auv_capture_env.rollout import run_episode
from auv_capture_env.scenarios import load_scenario
from auv_capture_env.scenarios.families import Family, episode_config, load_family, with_overrides

sys.path.insert(0, str(Path(__file__).resolve().parent))
from options import OUT, SCENARIO, SET, build_parser, check_bounds, option
from recipe import Recipe, RecipeError, load_recipe

ALGOS: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "sac": SAC, "td3": TD3}


@dataclass
class Args:
    """Command-line arguments (see ``--help``): each field declares its option once (``options.option``)."""

    scenario: str = option("random_easy", SCENARIO)
    algo: str = option("ppo", "algorithm (default %(default)s)", choices=sorted(ALGOS))
    total_steps: int = option(200_000, "environment samples (AUV steps) in all", minimum=1)
    n_envs: int = option(8, "worlds stepped together (SB3 sees n_envs * N slots)", minimum=1)
    seed: int = option(0, "seed of everything (default %(default)s)", minimum=0)
    out: str = option("runs", OUT)
    init_from_demos: str | None = option(None, "behaviour-clone these demonstrations first (PPO)", metavar="FILE.npz")
    resume: bool = option(False, "continue from the newest checkpoint of the run")
    eval_every: int = option(50_000, "steps between evaluations (0: start, end)", minimum=0)
    eval_seeds: int = option(20, "episodes per evaluation (default %(default)s)", minimum=1)
    eval_seed_start: int = option(1000, "first evaluation seed", minimum=0)
    checkpoint_every: int = option(50_000, "steps between checkpoints", minimum=0)
    n_steps: int = option(128, "PPO: rollout steps per slot", minimum=1)
    batch_size: int = option(512, "minibatch size", minimum=1)
    learning_rate: float = option(3e-4, "Adam step size")
    lr_schedule: str = option(
        "constant",
        "constant, or linear from --learning-rate to 0 over the run (SB3's progress; default %(default)s)",
        choices=("constant", "linear"),
    )
    gamma: float = option(0.99, "discount")
    ent_coef: float = option(0.0, "PPO: entropy bonus")
    bc_epochs: int = option(30, "behaviour-cloning epochs over the demos", minimum=1)
    buffer_size: int = option(200_000, "SAC/TD3: replay buffer size", minimum=1)
    net_arch: str = option("64,64", "hidden layer sizes of every network (default %(default)s)")
    device: str = option("cpu", "torch device (default %(default)s)")
    progress: bool = option(True, "no progress bar", flag="--no-progress")
    set: list[str] = option([], SET, metavar="KEY=VALUE")
    n_epochs: int = option(5, "PPO: epochs over each rollout")
    gae_lambda: float = option(0.95, "PPO: GAE lambda")
    clip_range: float = option(0.2, "PPO: clip range")
    vf_coef: float = option(0.5, "PPO: value-loss weight")
    max_grad_norm: float = option(0.5, "PPO: gradient clipping")
    activation: str = option("tanh", "hidden activation", choices=["tanh", "relu"])
    norm_obs: bool = option(False, "VecNormalize obs", negatable=True)
    norm_reward: bool = option(False, "... rewards", negatable=True)
    obs_var_floor: float = option(
        DEFAULT_OBS_VAR_FLOOR,
        "with --norm-obs: smallest observation variance divided by (0: plain VecNormalize; default %(default)s)",
        minimum=0,
    )
    central_critic: bool = option(
        False, "MAPPO: the critic also reads env.state() (auv_capture_env.rl.mappo)", negatable=True
    )
    curriculum: list[list[Any]] = option([], "[[scenario, steps], ...], from a recipe", cli=False)
    recipe: str | None = option(None, "baselines/recipes/NAME.yaml (or a path); flags override it")
    torch_threads: int = option(1, "torch.set_num_threads (default 1)", minimum=1)
    frame_stack: int = option(1, "PPO: the actor reads the last K observations", minimum=1)
    demos: dict[str, Any] | None = option(None, "a recipe's demos section (DemoSettings fields)", cli=False)
    family: str = option(
        "",
        "train on scenario families (configs/families/NAME or YAML paths, comma-separated): a member per episode",
    )


def recipe_defaults(recipe: Recipe) -> dict[str, Any]:
    """The :class:`Args` values that ``recipe`` sets (command-line flags override them)."""
    ppo = recipe.ppo
    return {
        "scenario": recipe.scenario,
        "algo": "ppo",
        "total_steps": recipe.total_steps,
        "n_envs": recipe.n_envs,
        "seed": recipe.seeds[0],
        "eval_every": recipe.eval.every,
        "eval_seeds": recipe.eval.seeds,
        "eval_seed_start": recipe.eval.seed_start,
        "n_steps": ppo.n_steps,
        "batch_size": ppo.batch_size,
        "learning_rate": ppo.learning_rate,
        "lr_schedule": ppo.learning_rate_schedule,
        "gamma": ppo.gamma,
        "ent_coef": ppo.ent_coef,
        "net_arch": ",".join(str(w) for w in ppo.net_arch),
        "n_epochs": ppo.n_epochs,
        "gae_lambda": ppo.gae_lambda,
        "clip_range": ppo.clip_range,
        "vf_coef": ppo.vf_coef,
        "max_grad_norm": ppo.max_grad_norm,
        "activation": ppo.activation,
        "norm_obs": recipe.normalize.obs,
        "norm_reward": recipe.normalize.reward,
        "obs_var_floor": recipe.normalize.obs_var_floor,
        "central_critic": recipe.algo == "mappo",
        "curriculum": [[p.scenario, p.steps] for p in recipe.curriculum],
        "set": list(recipe.set),
        "recipe": recipe.name,
        "frame_stack": recipe.frame_stack,
        "demos": None if recipe.demos is None else asdict(recipe.demos),
        "bc_epochs": Args.bc_epochs if recipe.demos is None else recipe.demos.epochs,
        "family": recipe.family,
    }


def parse_args(argv: list[str] | None = None) -> Args:
    """Parse the command line into :class:`Args` (a recipe's values under the flags)."""
    p = build_parser(Args, __doc__.split("\n\n")[0])
    p.add_argument("--all-seeds", action="store_true", help="with --recipe: train every seed of the recipe in turn")
    p.add_argument(
        "--demo-episodes", type=int, default=None, help="with a recipe that clones an expert: record this many episodes"
    )
    first, _ = p.parse_known_args(argv)
    if first.recipe:
        try:
            recipe = load_recipe(first.recipe)
        except RecipeError as exc:
            p.error(str(exc))
        p.set_defaults(**recipe_defaults(recipe))
    ns = vars(p.parse_args(argv))
    all_seeds = ns.pop("all_seeds")
    demo_episodes = ns.pop("demo_episodes")
    if demo_episodes is not None:
        if demo_episodes <= 0:
            p.error("--demo-episodes must be positive")
        if ns.get("demos") is not None:
            ns["demos"] = {**ns["demos"], "episodes": demo_episodes}
    if all_seeds and not ns["recipe"]:
        p.error("--all-seeds needs --recipe")
    args = Args(**ns)
    args.all_seeds = all_seeds  # type: ignore[attr-defined]
    check_bounds(p, args)
    if args.init_from_demos and args.algo != "ppo":
        p.error("--init-from-demos clones into PPO's actor-critic policy; use --algo ppo")
    if args.central_critic and (args.algo != "ppo" or args.init_from_demos):
        p.error("--central-critic is for PPO from scratch")
    if args.init_from_demos and args.demos is not None:
        p.error("the recipe records its own demonstrations; --init-from-demos is for runs without one")
    if args.frame_stack > 1 and (args.algo != "ppo" or args.init_from_demos or args.central_critic):
        p.error("--frame-stack is for IPPO from scratch (no demos, no central critic)")
    if args.family and (args.curriculum or args.central_critic or args.algo != "ppo"):
        p.error("--family is for IPPO on the families alone (no curriculum, no central critic)")
    if args.family:
        try:
            FamilyVecEnv(family_list(args.family, args.set), num_worlds=1).close()  # they exist and fit one policy
        except (ConfigError, ValueError) as exc:
            p.error(str(exc))
    if args.lr_schedule != "constant" and args.curriculum:
        p.error("--lr-schedule linear runs over one learn() call; it is not supported with a curriculum")
    planned = sum(int(s) for _, s in args.curriculum)
    if args.curriculum and planned != args.total_steps:  # --total-steps rescales the recipe's phases
        scaled = [[sc, max(1, int(st) * args.total_steps // planned)] for sc, st in args.curriculum]
        scaled[-1][1] = args.total_steps - sum(st for _, st in scaled[:-1])
        if scaled[-1][1] <= 0:
            p.error("--total-steps is too small for the recipe's curriculum")
        args.curriculum = scaled
    return args


def family_list(spec: str, overrides: list[str] | None = None) -> list[Family]:
    """The families of ``--family`` (comma-separated names or paths) with the ``--set`` overrides; empty for none."""
    sections = parse_overrides(overrides or [])
    return [with_overrides(load_family(name.strip()), sections) for name in spec.split(",") if name.strip()]


def run_name(args: Args) -> str:
    """``{algo}_{scenario}_seed{seed}`` (``{recipe}_seed{seed}``), ``_bc`` appended when starting from demonstrations."""
    if args.recipe:
        return f"{Path(args.recipe).stem}_seed{args.seed}" + ("_bc" if args.init_from_demos else "")
    scenario = Path(args.scenario).stem
    return f"{args.algo}_{scenario}_seed{args.seed}" + ("_bc" if args.init_from_demos else "")


def resolve_config(args: Args, scenario: str | None = None) -> EnvConfig:
    """The training config: the scenario (or ``scenario``, a curriculum phase's) with the ``--set`` overrides.

    With ``--family``, the family's base config (the layout every member shares).
    """
    if args.family:
        return family_list(args.family, args.set)[0].config
    overrides = parse_overrides(args.set)
    name = scenario or args.scenario
    return load_scenario(name, **overrides) if name else config_from_dict(None, **overrides)


class TimedVecEnv(VecEnvWrapper):
    """Counts the seconds spent in the env's ``step_wait`` and ``reset`` (``env_s``)."""

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv)
        self.env_s = 0.0

    def reset(self) -> Any:
        """Reset the wrapped env, timed."""
        t = time.perf_counter()
        obs = self.venv.reset()
        self.env_s += time.perf_counter() - t
        return obs

    def step_wait(self) -> VecEnvStepReturn:
        """Step the wrapped env, timed."""
        t = time.perf_counter()
        out = self.venv.step_wait()
        self.env_s += time.perf_counter() - t
        return out


def make_env(args: Args, config: EnvConfig) -> VecEnv:
    """The training env: the batched adapter (with the global state for MAPPO), timed, maybe normalized and stacked.

    ``VecFrameStack`` goes outside ``VecNormalize``, so the statistics are those of one observation and a
    missing frame is zeros after normalization, as the exported actor's history keeps it.
    """
    base: AUVCaptureSB3VecEnv | FamilyVecEnv
    if args.family:
        base = FamilyVecEnv(family_list(args.family, args.set), num_worlds=args.n_envs)
    elif args.central_critic:
        from auv_capture_env.rl.mappo import CentralStateVecEnv

        base = CentralStateVecEnv(num_worlds=args.n_envs, config=config)
    else:
        base = AUVCaptureSB3VecEnv(num_worlds=args.n_envs, config=config)
    env: VecEnv = TimedVecEnv(base)
    if args.norm_obs or args.norm_reward:
        env = FlooredVecNormalize(
            env, var_floor=args.obs_var_floor, norm_obs=args.norm_obs, norm_reward=args.norm_reward, gamma=args.gamma
        )
    if args.frame_stack > 1:
        env = VecFrameStack(env, n_stack=args.frame_stack)
    return env


def find_wrapper(env: VecEnv, cls: type) -> Any:
    """The first wrapper of type ``cls`` around ``env`` (``env`` itself included), or ``None``."""
    current: Any = env
    while current is not None:
        if isinstance(current, cls):
            return current
        current = getattr(current, "venv", None)
    return None


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The checkpoint with the most steps in ``run_dir/checkpoints``, if any."""
    found = sorted((run_dir / "checkpoints").glob("ckpt_*.zip"))
    return found[-1] if found else None


def make_model(args: Args, env: VecEnv, tb_dir: str | None) -> BaseAlgorithm:
    """A fresh model of ``args.algo`` on ``env``."""
    policy_kwargs: dict[str, Any] = {
        "net_arch": [int(w) for w in args.net_arch.split(",") if w.strip()],
        "activation_fn": {"tanh": nn.Tanh, "relu": nn.ReLU}[args.activation],
    }
    # SB3 calls the schedule with its progress_remaining (1 at the start, 0 at total_steps, resumed runs included).
    learning_rate = (
        args.learning_rate if args.lr_schedule == "constant" else LinearSchedule(args.learning_rate, 0.0, 1.0)
    )
    common: dict[str, Any] = {
        "learning_rate": learning_rate,
        "gamma": args.gamma,
        "seed": args.seed,
        "device": args.device,
        "tensorboard_log": tb_dir,
        "verbose": 0,
        "policy_kwargs": policy_kwargs,
    }
    if args.algo == "ppo":
        policy: Any = "MlpPolicy"
        if args.central_critic:
            from auv_capture_env.rl.mappo import CentralCriticPolicy, CentralStateVecEnv

            policy = CentralCriticPolicy
            policy_kwargs["actor_dim"] = find_wrapper(env, CentralStateVecEnv).own_size
        return PPO(
            policy,
            env,
            n_steps=args.n_steps,
            batch_size=args.batch_size,
            n_epochs=args.n_epochs,
            gae_lambda=args.gae_lambda,
            clip_range=args.clip_range,
            vf_coef=args.vf_coef,
            max_grad_norm=args.max_grad_norm,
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
        norm = find_wrapper(self.model.get_env(), VecNormalize)
        if norm is not None:
            norm.save(str(self.folder / f"vecnormalize_{self.model.num_timesteps:010d}.pkl"))
        return path


class PeriodicEval(BaseCallback):
    """Evaluates the policy on fixed seeds with the shared metrics; appends the results to ``eval.jsonl``.

    PPO is evaluated through its exported actor (the numpy forward pass of
    ``pretrained:`` policies, with the ``VecNormalize`` statistics when the env
    has them), the file that ships; the best evaluation's actor is written to
    ``best.npz`` next to ``eval.jsonl``. Other algorithms are evaluated with SB3's ``predict``.
    """

    def __init__(
        self,
        path: Path,
        config: EnvConfig,
        seeds: list[int],
        every: int,
        name: str,
        metadata: dict[str, Any],
        family: list[Family] | None = None,
    ) -> None:
        super().__init__()
        self.path, self.config, self.seeds, self.every, self.name = path, config, seeds, every, name
        self.metadata = metadata
        self.family = family  # with families, the episode of seed s plays the member of seed s (episode_config)
        self.next = 0
        earlier = read_eval(path)  # a resumed run counts its wall-clock time on from its last record
        self.start = time.time() - (earlier[-1]["wall_s"] if earlier else 0.0)
        self.eval_s = float(earlier[-1].get("eval_s", 0.0)) if earlier else 0.0
        self.env_s0 = float(earlier[-1].get("env_s", 0.0)) if earlier else 0.0
        self.best = max((r["success_rate"] for r in earlier), default=-1.0)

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

    def final(self) -> None:
        """The final policy, unless the last evaluation was of this very step.

        The exported ``model.npz`` records the last evaluation as its ``eval``
        and the shipped seed is picked by it, so it must be the exported
        actor's own (PPO's last rollout usually ends past the last periodic
        evaluation).
        """
        earlier = read_eval(self.path)
        if not earlier or earlier[-1]["timesteps"] != self.model.num_timesteps:
            self.evaluate()

    def exported(self) -> Any:
        """The current actor as :class:`~auv_capture_env.policies.pretrained.PretrainedWeights` (PPO)."""
        norm = find_wrapper(self.model.get_env(), VecNormalize)
        kwargs: dict[str, Any] = {}
        if norm is not None and norm.norm_obs:
            kwargs = {
                "obs_rms": norm.obs_rms,
                "clip_obs": norm.clip_obs,
                "epsilon": norm.epsilon,
                "var_floor": float(getattr(norm, "var_floor", 0.0)),
            }
        meta = {**self.metadata, "timesteps": int(self.model.num_timesteps)}
        stack = find_wrapper(self.model.get_env(), VecFrameStack)
        frames = int(stack.stacked_obs.n_stack) if stack is not None else 1
        return weights_from_model(self.model, self.config, metadata=meta, frames=frames, **kwargs)

    def evaluate(self) -> dict[str, Any]:
        """One evaluation: record, log and return it."""
        t = time.time()
        weights = None
        if isinstance(self.model, PPO):
            weights = self.exported()
            policy = PretrainedPolicy(weights, name=self.name)
            results = []
            for s in self.seeds:
                config = self.config if self.family is None else episode_config(self.family, int(s))
                env = auv_capture_v1.parallel_env(config=config)
                try:
                    results.append(run_episode(env, policy, seed=int(s)))
                finally:
                    env.close()
        else:
            results = evaluate_model(self.model, self.seeds, config=self.config, name=self.name)
        self.eval_s += time.time() - t
        record = summarize_eval(results, self.model.num_timesteps, time.time() - self.start)
        timed = find_wrapper(self.model.get_env(), TimedVecEnv)
        record["env_s"] = round(self.env_s0 + (timed.env_s if timed is not None else 0.0), 1)
        record["eval_s"] = round(self.eval_s, 1)
        with self.path.open("a", encoding="utf-8") as f:
            f.write(json.dumps(record) + "\n")
        if weights is not None and record["success_rate"] > self.best:
            self.best = record["success_rate"]
            weights.metadata["eval"] = record
            save_weights(self.path.parent / "best.npz", weights)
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


def phases(args: Args) -> list[tuple[str, int]]:
    """The training phases ``(scenario, end step)``: the curriculum's, or the one scenario up to ``total_steps``."""
    if not args.curriculum:
        return [(args.scenario, args.total_steps)]
    out, end = [], 0
    for scenario, steps in args.curriculum:
        end += int(steps)
        out.append((str(scenario), end))
    return out


def provenance(args: Args, config: EnvConfig) -> dict[str, Any]:
    """What an exported weight file records about the run that made it."""
    return {
        "recipe": args.recipe or "",
        "seed": args.seed,
        "scenario": Path(args.scenario).stem,
        "scenario_overrides": list(args.set),
        "commit": git_commit(),
        "algo": "mappo" if args.central_critic else "ippo",
        "total_steps": args.total_steps,
        "curriculum": [[str(a), int(b)] for a, b in args.curriculum],
        "n_agents": config.auv.count,
        "torch_threads": args.torch_threads,
        "frame_stack": args.frame_stack,
        "family": args.family,
    }


def record_recipe_demos(args: Args, config: EnvConfig) -> Path:
    """The recipe's demonstrations, recorded into ``OUT/demos/`` on first use (then read back)."""
    assert args.demos is not None
    d = args.demos
    tag = "_successful" if d["successful_only"] else ""
    if args.set:  # the overrides can change the observation, so they are part of the file's name
        tag += "_set" + hashlib.sha256("\n".join(args.set).encode()).hexdigest()[:8]
    path = Path(args.out) / "demos" / f"{d['policy']}_{Path(args.scenario).stem}_{d['seed']}x{d['episodes']}{tag}.npz"
    if not path.is_file():
        seeds = range(int(d["seed"]), int(d["seed"]) + int(d["episodes"]))
        print(f"recording {d['episodes']} episodes of {d['policy']!r} into {path}", file=sys.stderr)
        demos = collect_demos(str(d["policy"]), list(seeds), config=config, successful_only=bool(d["successful_only"]))
        # Written aside and renamed: seeds launched together never read a half-written file.
        partial = save_demos(
            path.with_name(f"{path.stem}.{os.getpid()}.partial.npz"), replace(demos, scenario=args.scenario)
        )
        os.replace(partial, path)
    return path


def normalized_demos(demos: Demos, norm: VecNormalize | None, gamma: float) -> tuple[Demos, float]:
    """``demos`` as the policy will see them under ``norm``, and the scale of its critic's returns.

    With observation normalization the policy reads normalized observations,
    so the expert's are normalized the same way, after seeding the running
    statistics with them (PPO's rollouts then go on updating them); with
    reward normalization the critic learns returns in units of
    ``sqrt(var)`` of the discounted return, whose statistics are seeded with
    the expert's. Without ``norm`` the demos are returned as they are.
    """
    if norm is None:
        return demos, 1.0
    scale = 1.0
    if norm.norm_obs:
        norm.obs_rms.update(demos.observations)
        demos = replace(demos, observations=norm.normalize_obs(demos.observations).astype(np.float32))
    if norm.norm_reward:
        # VecNormalize's running discounted return of each (episode, AUV), as its rollouts would build it.
        running = np.zeros(len(demos))
        last: dict[tuple[int, int], float] = {}
        for t, key in enumerate(zip(demos.episode.tolist(), demos.agent.tolist(), strict=True)):
            running[t] = last.get(key, 0.0) * gamma + float(demos.rewards[t])
            last[key] = running[t]
        norm.ret_rms.update(running)
        scale = 1.0 / float(np.sqrt(norm.ret_rms.var + norm.epsilon))
    return demos, scale


def train(args: Args) -> Path:
    """Train (or resume) the run described by ``args``; the run folder.

    Raises:
        SystemExit: The run folder has checkpoints but ``--resume`` was not given.
    """
    import torch

    torch.set_num_threads(args.torch_threads)
    run_dir = Path(args.out) / run_name(args)
    ckpt_dir = run_dir / "checkpoints"
    eval_path = run_dir / "eval.jsonl"
    config = resolve_config(args)  # evaluated on (and trained on, without a curriculum)
    plan = phases(args)
    tb_dir = str(run_dir / "tb") if importlib.util.find_spec("tensorboard") is not None else None
    checkpoint = latest_checkpoint(run_dir)
    if checkpoint is not None and not args.resume:
        raise SystemExit(f"{run_dir} already has checkpoints: add --resume to continue it, or pick another --out")
    run_dir.mkdir(parents=True, exist_ok=True)
    saved = {k: v for k, v in asdict(args).items() if k != "all_seeds"}
    (run_dir / "args.json").write_text(json.dumps(saved, indent=1), encoding="utf-8")

    def env_for(step: int) -> VecEnv:
        scenario = next((sc for sc, end in plan if step < end), plan[-1][0])
        return make_env(args, resolve_config(args, scenario) if args.curriculum else config)

    if checkpoint is not None:
        steps_done = int(checkpoint.stem.split("_")[-1])
        env = env_for(steps_done)
        stats = ckpt_dir / f"vecnormalize_{steps_done:010d}.pkl"
        norm = find_wrapper(env, VecNormalize)
        if norm is not None and stats.exists():  # the checkpoint's statistics, in the wrappers make_env built
            saved = VecNormalize.load(str(stats), norm.venv)
            norm.obs_rms, norm.ret_rms = saved.obs_rms, saved.ret_rms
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
        (run_dir / "best.npz").unlink(missing_ok=True)
        env = env_for(0)
        model = make_model(args, env, tb_dir)
        demos_file = args.init_from_demos or (None if args.demos is None else str(record_recipe_demos(args, config)))
        if demos_file:
            demos = load_demos(demos_file)
            if demos.observations.shape[1:] != env.observation_space.shape:
                raise SystemExit(
                    f"{demos_file}: the demonstrations' observations have shape {demos.observations.shape[1:]}, "
                    f"the training env's {env.observation_space.shape} (recorded with other observation options?)"
                )
            if demos.scenario != Path(args.scenario).stem and demos.scenario != args.scenario:
                print(f"note: demos recorded on {demos.scenario!r}, training on {args.scenario!r}", file=sys.stderr)
            demos, return_scale = normalized_demos(demos, find_wrapper(env, VecNormalize), args.gamma)
            result = behaviour_cloning(
                model.policy,
                demos,
                epochs=args.bc_epochs,
                gamma=args.gamma,
                seed=args.seed,  # type: ignore[arg-type]
                return_scale=return_scale,
            )
            print(
                f"behaviour cloning on {result.samples} samples of {demos.policy!r}: "
                f"expert-action NLL {result.nll_before:.3f} -> {result.nll_after:.3f}",
                file=sys.stderr,
            )

    meta = provenance(args, config)
    seeds = list(range(args.eval_seed_start, args.eval_seed_start + args.eval_seeds))
    checkpoints = Checkpoints(ckpt_dir, args.checkpoint_every)
    family = family_list(args.family, args.set) or None
    evaluator = PeriodicEval(eval_path, config, seeds, args.eval_every, run_name(args), meta, family)
    callbacks: list[BaseCallback] = [GhostMaskCallback(), checkpoints, evaluator]
    if args.progress:
        callbacks.append(ProgressBar(args.total_steps, model.num_timesteps))
    first_call = checkpoint is None
    trained = False
    for k, (scenario, end) in enumerate(plan):
        remaining = end - model.num_timesteps
        if remaining <= 0:
            continue
        if args.curriculum and (trained or checkpoint is not None):
            old = model.get_env()
            new = env_for(model.num_timesteps)
            new_norm, old_norm = find_wrapper(new, VecNormalize), find_wrapper(old, VecNormalize)
            if new_norm is not None and old_norm is not None:  # the statistics go on across phases
                new_norm.obs_rms, new_norm.ret_rms = old_norm.obs_rms, old_norm.ret_rms
            # Scenarios with other observation bounds (currents, target speed) have the same layout.
            for cls in (VecFrameStack, VecNormalize, TimedVecEnv):
                new_wrapper, old_wrapper = find_wrapper(new, cls), find_wrapper(old, cls)
                if new_wrapper is not None and old_wrapper is not None:
                    new_wrapper.observation_space = old_wrapper.observation_space
            model.set_env(new)
            old.close()
        if args.curriculum:
            print(f"phase {k}: {scenario} up to {end} steps", file=sys.stderr)
        model.learn(
            remaining,
            callback=CallbackList(callbacks),
            reset_num_timesteps=first_call,
            tb_log_name="train",
        )
        first_call = False
        trained = True
    if trained:
        evaluator.final()
        checkpoints.save()
    model.save(run_dir / "model.zip")
    norm = find_wrapper(model.get_env(), VecNormalize)
    if norm is not None:
        norm.save(str(run_dir / "vecnormalize.pkl"))
    last = read_eval(eval_path)[-1] if read_eval(eval_path) else None
    if isinstance(model, PPO):
        weights = evaluator.exported()
        weights.metadata["eval"] = last
        save_weights(run_dir / "model.npz", weights)
    model.get_env().close()
    if last is not None:
        print(
            f"{run_dir.name}: {model.num_timesteps} steps, eval success {100 * last['success_rate']:.0f}% "
            f"on {last['episodes']} seeds, team return {last['return_mean']:.1f}; wrote {run_dir / 'model.zip'}"
        )
    return run_dir


def train_all(args: Args) -> list[Path]:
    """Train every seed of ``args.recipe`` (``--all-seeds``) or just ``args``; the run folders."""
    if not getattr(args, "all_seeds", False):
        return [train(args)]
    recipe = load_recipe(str(args.recipe))
    return [train(replace(args, seed=seed)) for seed in recipe.seeds]


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    train_all(parse_args(argv))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
