"""Render the README picture: a frame of the ``paper_static_current`` scenario.

Usage::

    python docs/make_frame.py [--seed 0] [--step 30] [--out docs/frame.png]

The AUVs follow the paper's Table 3 red-node chains with a plain waypoint
controller that subtracts the measured current (a stand-in until the BNWN
planner lands: the chains are the paper's published sub-targets, not planned
here). The chains are drawn through the env's overlay hook, and the frame is
drawn by the env's own renderer.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from matplotlib import image

from auv_capture_env import auv_capture_v0
from auv_capture_env.policies import velocity_to_action

# Table 3 of the paper: red nodes of each AUV, ending at its capture point.
TABLE3_CHAINS = [
    [(12.69, 35.82), (32.69, 55.82), (67.69, 101.82), (140.0, 150.0)],
    [(277.31, 263.18), (227.31, 203.18), (197.31, 163.18), (160.0, 150.0)],
    [(276.82, 47.31), (226.82, 97.31), (150.0, 140.0)],
    [(46.82, 277.31), (96.82, 227.31), (150.0, 160.0)],
]


def main() -> None:
    """Follow the chains for ``--step`` steps and write that frame."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    parser.add_argument("--step", type=int, default=30, help="step to draw (default 30)")
    parser.add_argument("--out", default=str(Path(__file__).with_name("frame.png")), help="PNG to write")
    args = parser.parse_args()
    env = auv_capture_v0.parallel_env(scenario="paper_static_current", render_mode="rgb_array")
    env.reset(seed=args.seed)
    env.set_render_overlays(
        [
            {"kind": "polyline", "xy": np.array(chain), "agent": i, "linestyle": ":", "marker": "o",
             "label": "Table 3 red nodes" if i == 0 else None}
            for i, chain in enumerate(TABLE3_CHAINS)
        ]
    )  # fmt: skip
    next_node = [0] * len(TABLE3_CHAINS)
    frame = env.render()
    for _ in range(args.step):
        if not env.agents:
            break
        view = env.team_view()
        vx, vy = np.zeros_like(view.x), np.zeros_like(view.y)
        for i, chain in enumerate(TABLE3_CHAINS):
            gx, gy = chain[next_node[i]]
            dx, dy = gx - view.x[0, i], gy - view.y[0, i]
            if np.hypot(dx, dy) < 3.0 and next_node[i] < len(chain) - 1:
                next_node[i] += 1
                gx, gy = chain[next_node[i]]
                dx, dy = gx - view.x[0, i], gy - view.y[0, i]
            scale = min(1.0, env.config.auv.max_speed / max(np.hypot(dx, dy), 1e-9))
            vx[0, i] = dx * scale - view.current_u[0, i]
            vy[0, i] = dy * scale - view.current_v[0, i]
        actions = velocity_to_action(env.config, view.heading, vx, vy)[0]
        env.step({a: actions[k] for k, a in enumerate(env.possible_agents) if a in env.agents})
        frame = env.render()
    env.close()
    image.imsave(args.out, frame)
    print(f"wrote {args.out}: paper_static_current, seed {args.seed}, step {env.world_state.t[0]}")


if __name__ == "__main__":
    main()
