"""Draw what limits the scripted pursuit: how each episode of ``bnwn`` ends, and how the points are held.

Usage::

    python docs/make_pursuit_limits_figure.py [--seeds 100] [--policy bnwn]
        [--scenarios pursuit_constant,pursuit_evasive] [--out docs/pursuit_limits.png]

For each scenario, runs the policy on seeds ``0 .. seeds - 1`` and sorts the
episodes into: captured; an AUV lost, by what hit it (a moving obstacle,
anything else); and timed out, by the most capture points ever held at the
same step (0 to 3 of 4). The left panels are those counts. The right panels
follow the timeouts: for every step, how many points were held then,
averaged over the timed-out episodes. So they show whether the AUVs never
reach their points, or reach them and cannot keep all of them at once.
The script prints the counts as a markdown table too.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from auv_capture_env import auv_capture_v1, make_policy, run_episode

OUTCOMES = (
    "captured",
    "AUV lost: moving obstacle",
    "AUV lost: other",
    "timeout, at most 3 held",
    "timeout, at most 2 held",
    "timeout, at most 0-1 held",
)
COLOURS = ("tab:green", "tab:red", "tab:orange", "tab:blue", "tab:cyan", "tab:gray")


def classify(result: dict) -> tuple[str, np.ndarray]:
    """The outcome of one episode (one of :data:`OUTCOMES`) and the points held at each step."""
    held = np.array([int(st.capture.occupied[0].sum()) for st in result["states"]])
    if result["success"]:
        return OUTCOMES[0], held
    kinds = result["collisions_by_kind"]
    if result["auvs_lost"] > 0:
        return (OUTCOMES[1] if kinds.get("moving_obstacle", 0) > 0 else OUTCOMES[2]), held
    most = int(held.max())
    return (OUTCOMES[3] if most >= 3 else OUTCOMES[4] if most == 2 else OUTCOMES[5]), held


def main() -> None:
    """Run the policy on every scenario and write the figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=100, help="episodes per scenario, seeds 0.. (default 100)")
    parser.add_argument("--policy", default="bnwn", help="policy name (default bnwn)")
    parser.add_argument("--scenarios", default="pursuit_constant,pursuit_evasive", help="comma-separated scenarios")
    parser.add_argument("--out", default=str(Path(__file__).with_name("pursuit_limits.png")), help="PNG to write")
    args = parser.parse_args()
    scenarios = [s for s in args.scenarios.split(",") if s]
    fig, axes = plt.subplots(len(scenarios), 2, figsize=(11.0, 3.4 * len(scenarios)), dpi=110, squeeze=False)
    print(f"| scenario | {' | '.join(OUTCOMES)} |")
    print("|---" * (len(OUTCOMES) + 1) + "|")
    for row, scenario in enumerate(scenarios):
        env = auv_capture_v1.parallel_env(scenario=scenario)
        policy = make_policy(args.policy)
        counts = dict.fromkeys(OUTCOMES, 0)
        timeouts: list[np.ndarray] = []
        for seed in range(args.seeds):
            outcome, held = classify(run_episode(env, policy, seed, keep_states=True))
            counts[outcome] += 1
            if outcome.startswith("timeout"):
                timeouts.append(held)
        print(f"| `{scenario}` | " + " | ".join(str(counts[o]) for o in OUTCOMES) + " |")
        ax = axes[row, 0]
        ax.barh(range(len(OUTCOMES)), [counts[o] for o in OUTCOMES], color=COLOURS)
        ax.set_yticks(range(len(OUTCOMES)), OUTCOMES)
        ax.invert_yaxis()
        ax.set_xlabel(f"episodes of {args.seeds} (seeds 0-{args.seeds - 1})")
        ax.set_title(f"{scenario} / {args.policy}: how the episodes end")
        for k, o in enumerate(OUTCOMES):
            ax.text(counts[o] + 0.5, k, str(counts[o]), va="center", fontsize=8)
        ax = axes[row, 1]
        if timeouts:
            length = max(len(h) for h in timeouts)
            padded = np.full((len(timeouts), length), np.nan)
            for k, h in enumerate(timeouts):
                padded[k, : len(h)] = h
            ax.plot(np.nanmean(padded, axis=0), color="tab:blue", label="mean over the timeouts")
            ax.plot(
                np.nanmax(padded, axis=0), color="tab:blue", alpha=0.35, linestyle="--", label="most in any timeout"
            )
            ax.axhline(4, color="tab:green", linewidth=0.8, linestyle=":", label="all 4 (capture)")
            ax.legend(loc="upper left", fontsize=8)
        ax.set_ylim(0, 4.3)
        ax.set_xlabel("step")
        ax.set_ylabel("capture points held")
        ax.set_title(f"{len(timeouts)} timeouts: points held at each step")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
