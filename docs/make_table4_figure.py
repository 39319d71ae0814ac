"""Draw the Table 4 comparison like the paper's Fig. 16: every method's path on one map.

Usage::

    python docs/make_table4_figure.py [--seed 0] [--policies bnwn,apf,apf-reactive,astar] [--out docs/table4.png]

Runs each policy for one episode of ``paper_comparison`` (the same seed, so
the same start), and draws the static obstacles with their influence rings,
BNWN's red-node chain, Table 3's AUV-1 chain for reference, and each path
with its length and turn count in the legend.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from auv_capture_env import auv_capture_v1, make_policy, run_episode

# Table 3 of the paper: AUV 1's red nodes, ending at its capture point.
TABLE3_AUV1 = np.array([[12.69, 35.82], [32.69, 55.82], [67.69, 101.82], [140.0, 150.0]])
STYLES = {"bnwn": ("tab:red", "-"), "apf": ("tab:blue", "-"), "apf-reactive": ("tab:cyan", "--"),
          "astar": ("tab:green", "-"), "som": ("tab:purple", ":")}  # fmt: skip


def main() -> None:
    """Run the policies on one seed of ``paper_comparison`` and write the figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    parser.add_argument("--policies", default="bnwn,apf,apf-reactive,astar", help="comma-separated policy names")
    parser.add_argument("--out", default=str(Path(__file__).with_name("table4.png")), help="PNG to write")
    args = parser.parse_args()
    fig, ax = plt.subplots(figsize=(9.0, 6.0), dpi=120)
    chain = None
    for name in args.policies.split(","):
        env = auv_capture_v1.parallel_env(scenario="paper_comparison")
        policy = make_policy(name)
        result = run_episode(env, policy, seed=args.seed, keep_states=True)
        if name == "bnwn":
            chain = policy.chains[0][0].polyline
        xy = np.array([[s.auvs.x[0, 0], s.auvs.y[0, 0]] for s in result["states"]])
        color, style = STYLES.get(name, ("black", "-"))
        label = f"{name}: {result['path_length']:.1f} long, {result['turns_per_auv'][0]} turns"
        ax.plot(xy[:, 0], xy[:, 1], style, color=color, lw=1.8, label=label)
        env.close()
    cfg = env.config
    for k, (x, y, r) in enumerate(cfg.static_obstacles.circles or ()):
        ax.add_patch(plt.Circle((x, y), r, color="0.35", label="static obstacle" if k == 0 else None))
        ring = "influence ring (+R)" if k == 0 else None
        ax.add_patch(plt.Circle((x, y), r + cfg.auv.turn_radius, fill=False, ls=":", color="0.6", label=ring))
    if chain is not None:
        ax.plot(chain[1:-1, 0], chain[1:-1, 1], "o", color="tab:red", ms=5, label="bnwn red nodes")
    ax.plot(TABLE3_AUV1[:-1, 0], TABLE3_AUV1[:-1, 1], "x", color="black", ms=7, label="paper Table 3, AUV 1")
    start = np.array(cfg.auv.starts[0][:2])
    ax.plot(*start, "o", mfc="white", color="black", ms=6)
    ax.plot(140.0, 150.0, "s", color="tab:green", ms=7, label="capture point (140, 150)")
    ax.plot(*cfg.target.position, "*", color="darkred", ms=12, label="target")
    ax.set(xlim=(0, 170), ylim=(0, 170), aspect="equal", xlabel="x", ylabel="y")
    ax.set_title(f"paper_comparison (Table 4, Fig. 16), seed {args.seed}")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, frameon=False)
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
