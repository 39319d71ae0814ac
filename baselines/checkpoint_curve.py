"""Held-out success of every checkpoint of a recipe's runs: the learning curve on the test seeds.

Usage::

    python baselines/checkpoint_curve.py --recipe ippo_random_medium [--recipe ...] --runs runs/recipes
        [--seeds 100] [--seed-start 6000] --out docs/checkpoint_curve.png

For every seed of each recipe, reads ``RUNS/{recipe}_seed{s}/checkpoints/``
(``ckpt_{step}.zip`` with its ``vecnormalize_{step}.pkl``, as written by
``train_sb3.py --checkpoint-every``), exports each checkpoint's actor as the
numpy policy the shipped files use, and runs it on the held-out seeds
``seed_start .. seed_start + seeds - 1`` of the recipe's scenario (with the
recipe's ``set``), the episodes ``auv-capture compare`` scores. ``bnwn`` runs
on the same episodes as a level. Writes the figure (success against samples:
every seed, the recipe's mean, ``bnwn``), ``OUT.json`` with every number, and
prints a markdown table.

``learning_curve.py`` draws the evaluations made during training (30
seeds, 5000-5029, the set ``best.npz`` is chosen on); this script answers
what a reader of a results table needs: how much the held-out success of
one run moves from one checkpoint to the next.

Loading a checkpoint unpickles its ``.zip`` and ``.pkl``: use it only on runs
you trust (your own).
"""

from __future__ import annotations

import argparse
import json
import pickle
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from recipe import load_recipe  # baselines/ is on sys.path here
from train_sb3 import Args, resolve_config

from auv_capture_env.cli import parse_overrides
from auv_capture_env.compare import compare_policies
from auv_capture_env.rl.export import export_policy


def checkpoints(run: Path) -> list[tuple[int, Path, Path | None]]:
    """``(step, model zip, VecNormalize pickle or None)`` of every checkpoint of ``run``, by step."""
    out = []
    for zip_path in (run / "checkpoints").glob("ckpt_*.zip"):
        step = zip_path.stem.split("_")[1]
        stats = run / "checkpoints" / f"vecnormalize_{step}.pkl"
        out.append((int(step), zip_path, stats if stats.exists() else None))
    return sorted(out)


def export_checkpoint(zip_path: Path, stats: Path | None, config: Any, frames: int, out: Path) -> Path:
    """Write the actor of one checkpoint to ``out`` (``.npz``), with its observation normalization."""
    from stable_baselines3 import PPO

    norm = None
    if stats is not None:
        with stats.open("rb") as f:
            norm = pickle.load(f)  # the caller's own training runs (see the module docstring)
    model = PPO.load(str(zip_path), device="cpu")
    return export_policy(model, out, config, vec_normalize=norm, metadata={"checkpoint": str(zip_path)}, frames=frames)


def success(scenario: str, policy: str, seeds: list[int], overrides: dict[str, Any]) -> float:
    """Success rate of ``policy`` over ``seeds``."""
    records = compare_policies(scenario, [policy], seeds, overrides=overrides)
    return float(np.mean([r["success"] for r in records]))


def plot(curves: dict[str, dict[int, list[tuple[int, float]]]], levels: dict[str, float], path: Path) -> None:
    """Success against samples: each seed thin, the recipe's mean thick, ``bnwn`` dashed."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 4.4), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    colours = ["tab:blue", "tab:orange", "tab:purple", "tab:brown", "tab:pink"]
    for (name, runs), colour in zip(curves.items(), colours, strict=False):
        steps = sorted({s for pts in runs.values() for s, _ in pts})
        for seed, pts in runs.items():
            ax.plot([s / 1e6 for s, _ in pts], [100 * v for _, v in pts], color=colour, lw=0.8, alpha=0.45)
            ax.annotate(f"s{seed}", (pts[-1][0] / 1e6, 100 * pts[-1][1]), fontsize=6, color=colour)
        mean = [np.mean([v for pts in runs.values() for s, v in pts if s == step]) for step in steps]
        ax.plot([s / 1e6 for s in steps], [100 * m for m in mean], color=colour, lw=2.2, marker="o", ms=3,
                label=f"{name} (mean of {len(runs)} seeds)")  # fmt: skip
    for k, (scenario, value) in enumerate(levels.items()):
        ax.axhline(100 * value, color="tab:green", ls="--", lw=1.2 - 0.3 * k, label=f"bnwn on {scenario}")
    ax.set_xlabel("environment samples (millions of AUV-steps)")
    ax.set_ylabel("success on the held-out seeds (%)")
    ax.set_title("held-out success of every checkpoint", fontsize=10)
    ax.set_ylim(-3, 103)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path)


def main(argv: list[str] | None = None) -> int:
    """Evaluate the checkpoints and write the figure, the JSON and the table."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--recipe", action="append", required=True, help="recipe whose runs to read (repeatable)")
    p.add_argument("--runs", default="runs/recipes", help="folder holding RUN/{recipe}_seed{s} (default %(default)s)")
    p.add_argument("--seeds", type=int, default=100, help="held-out episodes per checkpoint (default %(default)s)")
    p.add_argument("--seed-start", type=int, default=6000, help="first held-out seed (default %(default)s)")
    p.add_argument("--out", default="checkpoint_curve.png", help="figure to write; the numbers go to OUT.json")
    a = p.parse_args(argv)
    seeds = list(range(a.seed_start, a.seed_start + a.seeds))
    curves: dict[str, dict[int, list[tuple[int, float]]]] = {}
    levels: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in a.recipe:
            recipe = load_recipe(name)
            config = resolve_config(Args(scenario=recipe.scenario, set=list(recipe.set)))
            overrides = parse_overrides(list(recipe.set))
            curves[name] = {}
            for seed in recipe.seeds:
                run = Path(a.runs) / f"{name}_seed{seed}"
                found = checkpoints(run)
                if not found:
                    print(f"{run}: no checkpoints, skipped", file=sys.stderr)
                    continue
                pts = []
                for step, zip_path, stats in found:
                    npz = export_checkpoint(zip_path, stats, config, recipe.frame_stack, Path(tmp) / f"{step}.npz")
                    pts.append((step, success(recipe.scenario, f"npz:{npz}", seeds, overrides)))
                curves[name][seed] = pts
            if recipe.scenario not in levels:
                levels[recipe.scenario] = success(recipe.scenario, "bnwn", seeds, overrides)
    out = Path(a.out)
    plot(curves, levels, out)
    data = {"seeds": [seeds[0], seeds[-1]], "bnwn": levels, "curves": {n: {str(s): pts for s, pts in r.items()} for n, r in curves.items()}}  # fmt: skip
    out.with_suffix(".json").write_text(json.dumps(data, indent=1))
    print(
        f"held-out seeds {seeds[0]}-{seeds[-1]}; bnwn: " + ", ".join(f"{k} {100 * v:.0f}%" for k, v in levels.items())
    )
    print("| recipe | seed | samples: held-out success |")
    print("|---|---|---|")
    for name, runs in curves.items():
        for seed, pts in runs.items():
            print(f"| `{name}` | {seed} | " + ", ".join(f"{s / 1e6:.2f}M: {100 * v:.0f}%" for s, v in pts) + " |")
    print(f"wrote {out} and {out.with_suffix('.json')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
