"""Learning benchmark: PPO from scratch and from expert demonstrations, against the scripted policies.

Usage (the figure and table of docs/training.md, "An earlier, smaller budget"; about 20 minutes on a 2-core machine)::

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

Recipe curves (``--recipe``, repeatable): the curves of a recipe's runs over
all of its seeds, one figure row per recipe::

    python baselines/learning_curve.py --recipe ippo_random_easy --recipe ippo_random_medium \
        --runs runs/recipes --out docs/learning_curves.png [--train]

reads ``RUNS/{recipe}_seed{s}/eval.jsonl`` for every seed of the recipe
(``--train`` first trains the seeds whose run is missing, with
``train_sb3.py --recipe``), and draws success rate and team return against
environment samples and against training wall-clock (``wall_s - eval_s``:
the evaluations left out): every seed as a thin line, their mean and
min-max band, and the scripted policies (``bnwn``, ``apf``, ``astar``,
``greedy``) on the same evaluation seeds as dashed levels. It also prints,
per recipe and seed, the training wall-clock at which the evaluation success
first reached ``greedy``'s and ``bnwn``'s level, and writes it with the
curves to ``OUT.json``. ``--speed-figure PATH`` also draws those times: one
row per recipe, one marker per seed and level, and a hollow marker at the
run's end for a level the seed never reached. ``--budget-only`` leaves
out the evaluations of a run resumed past its recipe's budget (an
exploratory extension), so the times are those of the recipe.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from train_sb3 import Args, parse_args, read_eval, resolve_config, train  # baselines/ is on sys.path here

from auv_capture_env import auv_capture_v1
from auv_capture_env.compare import episode_record, summarize, summary_markdown
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.policies.base import is_policy_name, make_policy
from auv_capture_env.rl.demos import collect_demos, save_demos
from auv_capture_env.rollout import run_episode


def evaluate_policy(name: str, config: EnvConfig, seeds: list[int], scenario: str) -> list[dict[str, Any]]:
    """Records of ``auv-capture compare`` for policy ``name`` on ``seeds`` of ``config``."""
    env = auv_capture_v1.parallel_env(config=config)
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


LEVEL_POLICIES = ("bnwn", "apf", "astar", "greedy")


def scripted_levels(scenario: str, seeds: list[int], overrides: list[str]) -> dict[str, dict[str, float]]:
    """Success rate and team return of the scripted policies on ``seeds`` (the recipe's evaluation seeds)."""
    config = resolve_config(Args(scenario=scenario, set=list(overrides)))
    levels = {}
    for name in LEVEL_POLICIES:
        if not is_policy_name(name):
            continue
        records = evaluate_policy(name, config, seeds, scenario)
        levels[name] = {
            "success_rate": float(np.mean([r["success"] for r in records])),
            "return_mean": float(np.mean([r["return"] for r in records])),
        }
    return levels


def time_to_level(records: list[dict[str, Any]], level: float) -> float | None:
    """Training wall-clock seconds (evaluations left out) of the first evaluation at or above ``level``."""
    for r in records:
        if r["success_rate"] >= level - 1e-9:
            return float(r["wall_s"] - r.get("eval_s", 0.0))
    return None


def plot_recipes(
    curves: dict[str, dict[int, list[dict[str, Any]]]],
    levels: dict[str, dict[str, dict[str, float]]],
    titles: dict[str, str],
    path: Path,
) -> None:
    """One row per recipe: success and return against samples and against training wall-clock."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows = len(curves)
    fig = Figure(figsize=(17, 3.9 * rows), dpi=100)
    FigureCanvasAgg(fig)
    level_colors = {"bnwn": "tab:red", "apf": "tab:green", "astar": "tab:purple", "greedy": "tab:gray"}
    panels = (
        ("success_rate", "samples"),
        ("return_mean", "samples"),
        ("success_rate", "wall"),
        ("return_mean", "wall"),
    )
    for row, (recipe, runs) in enumerate(curves.items()):
        for col, (key, axis) in enumerate(panels):
            ax = fig.add_subplot(rows, 4, row * 4 + col + 1)
            scale = 100.0 if key == "success_rate" else 1.0
            n = min(len(r) for r in runs.values()) if runs else 0
            xs_all, ys_all = [], []
            for seed, records in sorted(runs.items()):
                if axis == "samples":
                    x = np.array([r["timesteps"] / 1e6 for r in records])
                else:
                    x = np.array([(r["wall_s"] - r.get("eval_s", 0.0)) / 60 for r in records])
                y = np.array([scale * r[key] for r in records])
                ax.plot(x, y, lw=0.8, alpha=0.55, color="tab:blue", ls=":")
                ax.annotate(f"s{seed}", (x[-1], y[-1]), fontsize=6, color="tab:blue")
                xs_all.append(x[:n])
                ys_all.append(y[:n])
            if n:
                xm, ya = np.mean(xs_all, axis=0), np.array(ys_all)
                ax.fill_between(xm, ya.min(axis=0), ya.max(axis=0), color="tab:blue", alpha=0.18, lw=0)
                ax.plot(xm, ya.mean(axis=0), color="tab:blue", lw=2, label=f"mean of {len(runs)} seeds, min-max band")
            for name, values in levels[recipe].items():
                ax.axhline(scale * values[key], ls="--", lw=1, color=level_colors.get(name), label=name)
            ax.set_xlabel(
                "environment samples (millions of AUV-steps)" if axis == "samples" else "training wall-clock (min)"
            )
            ax.set_ylabel("evaluation success (%)" if key == "success_rate" else "evaluation team return")
            if key == "success_rate":
                ax.set_ylim(-3, 103)
            ax.grid(alpha=0.3)
            ax.set_title(titles[recipe] if col == 0 else "", fontsize=8, loc="left")
            if col == 0:
                ax.legend(fontsize=6, loc="lower right")
    fig.tight_layout()
    fig.savefig(path)


def plot_speed(
    speed: dict[str, dict[int, dict[str, float | None]]],
    ends: dict[str, dict[int, float]],
    path: Path,
    machine: str,
) -> None:
    """Training wall-clock to ``greedy``'s and ``bnwn``'s level per recipe and seed (hollow: not reached by the end)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    recipes = list(speed)
    fig = Figure(figsize=(9, 0.8 + 0.5 * len(recipes)), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    colors = {"greedy": "tab:gray", "bnwn": "tab:red"}
    offsets = {"greedy": -0.12, "bnwn": 0.12}
    for row, recipe in enumerate(recipes):
        for seed, times in sorted(speed[recipe].items()):
            for level, color in colors.items():
                key = f"to_{level}_s"
                if key not in times:
                    continue
                reached = times[key] is not None
                x = (times[key] if reached else ends[recipe][seed]) / 60  # type: ignore[operator]
                ax.plot(
                    x, row + offsets[level], "o", ms=6, color=color, mfc=color if reached else "none",
                    label=f"{level}'s level" + ("" if reached else " not reached (run's end)"),
                )  # fmt: skip
                ax.annotate(
                    f"s{seed}", (x, row + offsets[level]), fontsize=6, xytext=(3, 2), textcoords="offset points"
                )
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))
    ax.legend(unique.values(), unique.keys(), fontsize=7, loc="best")
    ax.set_yticks(range(len(recipes)), recipes, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("training wall-clock to the level on the evaluation seeds (min, evaluations left out)")
    ax.set_title(f"Speed of learning: first evaluation at the scripted level ({machine})", fontsize=8, loc="left")
    ax.grid(alpha=0.3, axis="x")
    fig.tight_layout()
    fig.savefig(path)


def recipe_main(a: argparse.Namespace) -> int:
    """``--recipe`` mode: the multi-seed curves of each recipe (training missing seeds with ``--train``)."""
    from recipe import load_recipe

    runs_dir = Path(a.runs)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    curves: dict[str, dict[int, list[dict[str, Any]]]] = {}
    levels: dict[str, dict[str, dict[str, float]]] = {}
    titles: dict[str, str] = {}
    speed: dict[str, dict[int, dict[str, float | None]]] = {}
    level_cache: dict[tuple[Any, ...], dict[str, dict[str, float]]] = {}
    for name in a.recipe:
        recipe = load_recipe(name)
        curves[recipe.name] = {}
        for seed in recipe.seeds:
            eval_path = runs_dir / f"{recipe.name}_seed{seed}" / "eval.jsonl"
            if not eval_path.exists() and a.train:
                train(parse_args(["--recipe", name, "--seed", str(seed), "--out", str(runs_dir), "--no-progress"]))
            if eval_path.exists():
                records = read_eval(eval_path)
                if a.budget_only:  # a run resumed past its recipe's budget is cut back to it
                    records = [r for r in records if r["timesteps"] <= 1.01 * recipe.total_steps]
                curves[recipe.name][seed] = records
            else:
                print(f"note: no run {eval_path.parent} (add --train to train it)", file=sys.stderr)
        seeds = list(range(recipe.eval.seed_start, recipe.eval.seed_start + recipe.eval.seeds))
        key = (recipe.scenario, tuple(recipe.set), tuple(seeds))  # recipes on the same episodes share their levels
        if key not in level_cache:
            level_cache[key] = scripted_levels(recipe.scenario, seeds, list(recipe.set))
        levels[recipe.name] = level_cache[key]
        budget = max((r[-1]["timesteps"] for r in curves[recipe.name].values()), default=0)
        titles[recipe.name] = (
            f"{recipe.name}: {recipe.algo.upper()} on {recipe.scenario}, {recipe.n_envs} worlds, "
            f"seeds {sorted(curves[recipe.name])}, {budget / 1e6:.1f}M samples; eval seeds {seeds[0]}-{seeds[-1]}"
        )
        speed[recipe.name] = {
            seed: {
                f"to_{lv}_s": time_to_level(records, levels[recipe.name][lv]["success_rate"])
                for lv in ("greedy", "bnwn")
                if lv in levels[recipe.name]
            }
            for seed, records in curves[recipe.name].items()
        }
        for seed, records in sorted(curves[recipe.name].items()):
            best = max(records, key=lambda r: r["success_rate"])
            print(
                f"{recipe.name} seed {seed}: {records[-1]['timesteps']} steps, {records[-1]['wall_s'] / 60:.1f} min, "
                f"final {100 * records[-1]['success_rate']:.0f}%, best {100 * best['success_rate']:.0f}% "
                f"at {best['timesteps']}; to greedy/bnwn level (s): {speed[recipe.name][seed]}"
            )
        print(f"{recipe.name} levels on the eval seeds: {levels[recipe.name]}")
    plot_recipes(curves, levels, titles, out)
    if a.speed_figure:
        sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
        from _machine import cpu_model  # the benchmarks' machine name

        ends = {
            name: {seed: float(r[-1]["wall_s"] - r[-1].get("eval_s", 0.0)) for seed, r in runs.items()}
            for name, runs in curves.items()
        }
        plot_speed(speed, ends, Path(a.speed_figure), f"{cpu_model()}, {os.cpu_count()} cores")
        print(f"wrote {a.speed_figure}", file=sys.stderr)
    out.with_suffix(".json").write_text(
        json.dumps({"curves": curves, "levels": levels, "time_to_level": speed}, indent=1), encoding="utf-8"
    )
    print(f"wrote {out} and {out.with_suffix('.json')}", file=sys.stderr)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--recipe", action="append", default=[], help="recipe mode: curves of this recipe (repeatable)")
    p.add_argument("--runs", default="runs/recipes", help="recipe mode: folder of the recipe runs")
    p.add_argument("--train", action="store_true", help="recipe mode: train the seeds whose run is missing")
    p.add_argument(
        "--budget-only", action="store_true", help="recipe mode: leave out evaluations past the recipe's budget"
    )
    p.add_argument(
        "--speed-figure", default=None, metavar="PATH.png", help="recipe mode: also draw the time to the levels"
    )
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
    if a.recipe:
        if a.out == "results/learning_curve":
            a.out = "results/learning_curves.png"
        return recipe_main(a)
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
