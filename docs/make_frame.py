"""Render a mid-episode frame of the paper's method: what BNWN thinks, drawn by the env's renderer.

Usage::

    python docs/make_frame.py [--scenario paper_static_current] [--seed 1] [--step 20] [--out docs/frame.png]

Runs ``bnwn`` for ``--step`` steps and writes the env's ``rgb_array`` frame
with the policy's overlays: every AUV's red-node chain, its current
boundary ellipse (green in free motion, black while DJ reports a dangerous
moving obstacle), its candidate neurons and the one it chose.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from matplotlib import image

from auv_capture_env import auv_capture_v1
from auv_capture_env.policies import make_policy
from auv_capture_env.policies.base import policy_rng


def main() -> None:
    """Run ``bnwn`` for ``--step`` steps and write that frame."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper_static_current", help="scenario name or file")
    parser.add_argument("--seed", type=int, default=1, help="episode seed (default 1)")
    parser.add_argument("--step", type=int, default=20, help="step to draw (default 20)")
    parser.add_argument("--out", default=str(Path(__file__).with_name("frame.png")), help="PNG to write")
    args = parser.parse_args()
    env = auv_capture_v1.parallel_env(scenario=args.scenario, render_mode="rgb_array")
    env.reset(seed=args.seed)
    policy = make_policy("bnwn")
    policy.reset(env.config, policy_rng(args.seed))
    frame = env.render()
    for _ in range(args.step):
        if not env.agents:
            break
        actions = policy.act(env.team_view())[0]
        env.step({a: actions[k] for k, a in enumerate(env.possible_agents) if a in env.agents})
        env.set_render_overlays(policy.overlays())
        frame = env.render()
    env.close()
    image.imsave(args.out, frame)
    print(f"wrote {args.out}: {args.scenario}, seed {args.seed}, step {env.world_state.t[0]}")


if __name__ == "__main__":
    main()
