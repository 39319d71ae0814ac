"""Learning benchmark: PPO from scratch and from expert demonstrations, against the scripted policies.

Usage (the README's figure and table; about 20 minutes on a 2-core machine)::

    python baselines/learning_curve.py --scenario random_easy --total-steps 1500000 --seed 0 --out results/learning_curve

Steps, all seeded by ``--seed``:

1. record ``--demo-episodes`` episodes of the expert (``bnwn`` when it is
   registered, else ``greedy``; ``--expert`` picks another) on seeds
   ``0 ..``, keeping the successful ones (all of them if none succeeds);
2. train PPO from scratch, then PPO initialized by behaviour cloning on those
   demonstrations (``baselines/train_sb3.py``, the same settings otherwise),
   each evaluated every ``--eval-every`` steps on seeds ``1000 ..``;
3. run every policy (the expert, ``greedy``, ``random``, both PPO models) on
   the held-out seeds ``2000 .. 2000 + --compare-seeds - 1`` with the shared
   metrics, the table of ``auv-capture compare``.

Writes into ``--out``: ``demos.npz``, ``runs/`` (the two training runs),
``learning_curve.png`` (evaluation success rate and team return against
environment samples, the scripted policies' levels on the same evaluation
seeds as dashed lines), ``table.md`` and ``results.json``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from train_sb3 import Args, read_eval, resolve_config, train  # baselines/ is on sys.path when this script runs

from auv_capture_env import auv_capture_v0
from auv_capture_env.compare import episode_record, summarize, summary_markdown
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.policies.base import is_policy_name, make_policy
from auv_capture_env.rl.demos import collect_demos, save_demos
from auv_capture_env.rollout import run_episode


def evaluate_policy(name: str, config: EnvConfig, seeds: list[int], scenario: str) -> list[dict[str, Any]]:
    """Records of ``auv-capture compare`` for policy ``name`` on ``seeds`` of ``config``."""
    env = auv_capture_v0.parallel_env(config=config)
    policy = make_policy(name)
    try:
        return [episode_record(run_episode(env, policy, seed=s), scenario, name) for s in seeds]
    finally:
        env.close()


def plot(curves: dict[str, list[dict[str, Any]]], levels: dict[str, dict[str, float]], title: str, path: Path) -> None:
    """Two panels: evaluation success rate and team return against environment samples."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.2), dpi=110)
    FigureCanvasAgg(fig)
    colors = {"PPO from scratch": "tab:blue", "PPO from demos (BC + PPO)": "tab:orange"}
    level_colors = ["tab:green", "tab:gray", "tab:red", "tab:purple"]
    for k, (key, label) in enumerate((("success_rate", "success rate"), ("return_mean", "team return"))):
        ax = fig.add_subplot(1, 2, k + 1)
        for name, records in curves.items():
            x = [r["timesteps"] / 1e6 for r in records]
            y = [100 * r[key] if key == "success_rate" else r[key] for r in records]
            ax.plot(x, y, marker="o", ms=3, label=name, color=colors.get(name))
        for (name, values), color in zip(levels.items(), level_colors, strict=False):
            y = 100 * values[key] if key == "success_rate" else values[key]
            ax.axhline(y, ls="--", lw=1, color=color, label=f"{name} (scripted)")
        ax.set_xlabel("environment samples (millions of AUV-steps)")
        ax.set_ylabel(f"{label} (%)" if key == "success_rate" else label)
        ax.set_title(f"evaluation {label}")
        ax.grid(alpha=0.3)
        if key == "success_rate":
            ax.set_ylim(-3, 103)
    fig.axes[0].legend(fontsize=7, loc="best")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path)


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="random_easy", help="scenario (default %(default)s)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override (repeatable)")
    p.add_argument("--total-steps", type=int, default=1_500_000, help="environment samples per PPO run")
    p.add_argument("--n-envs", type=int, default=8, help="worlds stepped together")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="results/learning_curve")
    p.add_argument("--expert", default=None, help="expert policy (default bnwn if registered, else greedy)")
    p.add_argument("--demo-episodes", type=int, default=100, help="expert episodes recorded")
    p.add_argument("--bc-epochs", type=int, default=30)
    p.add_argument("--eval-every", type=int, default=100_000)
    p.add_argument("--eval-seeds", type=int, default=20)
    p.add_argument("--compare-seeds", type=int, default=50, help="held-out seeds of the final table")
    p.add_argument("--checkpoint-every", type=int, default=250_000)
    p.add_argument("--no-progress", dest="progress", action="store_false")
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.time()
    expert = a.expert or ("bnwn" if is_policy_name("bnwn") else "greedy")
    if a.expert is None and expert != "bnwn":
        print("note: bnwn is not registered; using greedy as the expert", file=sys.stderr)
    base = Args(
        scenario=a.scenario, total_steps=a.total_steps, n_envs=a.n_envs, seed=a.seed, out=str(out / "runs"),
        eval_every=a.eval_every, eval_seeds=a.eval_seeds, checkpoint_every=a.checkpoint_every,
        bc_epochs=a.bc_epochs, progress=a.progress, set=list(a.set),
    )  # fmt: skip
    config = resolve_config(base)

    # 1. Expert demonstrations.
    demo_seeds = list(range(a.demo_episodes))
    try:
        demos = collect_demos(expert, demo_seeds, config=config, successful_only=True)
    except ValueError:  # no success at all: clone every episode
        demos = collect_demos(expert, demo_seeds, config=config)
    demos = type(demos)(**{**demos.__dict__, "scenario": a.scenario})
    demo_path = save_demos(out / "demos.npz", demos)
    print(
        f"demos: {len(demos)} samples from {len(demos.seeds)} of {a.demo_episodes} {expert} episodes", file=sys.stderr
    )

    # 2. PPO from scratch and from the demonstrations (fresh runs: earlier ones in --out are replaced).
    runs = {}
    for label, demo_file in (("PPO from scratch", None), ("PPO from demos (BC + PPO)", str(demo_path))):
        args = Args(**{**base.__dict__, "init_from_demos": demo_file})
        run_dir = Path(args.out) / (f"ppo_{Path(a.scenario).stem}_seed{a.seed}" + ("_bc" if demo_file else ""))
        if run_dir.exists():
            import shutil

            shutil.rmtree(run_dir)
        runs[label] = train(args)

    # 3. Scripted levels on the evaluation seeds, and the final table on held-out seeds.
    eval_seeds = list(range(base.eval_seed_start, base.eval_seed_start + a.eval_seeds))
    levels = {}
    for name in dict.fromkeys([expert, "greedy", "random"]):
        records = evaluate_policy(name, config, eval_seeds, a.scenario)
        levels[name] = {
            "success_rate": float(np.mean([r["success"] for r in records])),
            "return_mean": float(np.mean([r["return"] for r in records])),
        }
    curves = {label: read_eval(run_dir / "eval.jsonl") for label, run_dir in runs.items()}
    title = (
        f"{a.scenario}: PPO (parameter sharing, {a.n_envs} worlds x {config.auv.count} AUVs, seed {a.seed}); "
        f"evaluation on seeds {eval_seeds[0]}-{eval_seeds[-1]}; demos from {expert}"
    )
    plot(curves, levels, title, out / "learning_curve.png")

    compare_seeds = list(range(2000, 2000 + a.compare_seeds))
    policies = [*dict.fromkeys([expert, "greedy", "random"])]
    models = {"ppo": runs["PPO from scratch"] / "model.zip", "ppo_bc": runs["PPO from demos (BC + PPO)"] / "model.zip"}
    records = []
    for name in policies:
        records += evaluate_policy(name, config, compare_seeds, a.scenario)
    for short, path in models.items():
        recs = evaluate_policy(f"sb3:{path}", config, compare_seeds, a.scenario)
        records += [{**r, "policy": short} for r in recs]
    rows = summarize(records)
    table = summary_markdown(rows)
    (out / "table.md").write_text(table + "\n", encoding="utf-8")
    (out / "results.json").write_text(
        json.dumps(
            {
                "curves": curves,
                "levels": levels,
                "summary": rows,
                "expert": expert,
                "minutes": (time.time() - start) / 60,
            },
            indent=1,
        ),
        encoding="utf-8",
    )
    print(f"scenario {a.scenario}, held-out seeds {compare_seeds[0]}..{compare_seeds[-1]}, mean ± 95% CI")
    print(table)
    print(
        f"wrote {out / 'learning_curve.png'}, {out / 'table.md'} in {(time.time() - start) / 60:.1f} min",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
