"""Render the README picture: one frame of a greedy episode on the default config.

Usage::

    python docs/make_frame.py [--seed 2] [--frame -1] [--out docs/frame.png]

The frame is drawn by the env's own renderer (``render_mode="rgb_array"``)
and written with matplotlib, so nothing beyond the package's dependencies is
needed. ``--frame`` indexes the episode's frames (0 is the reset, -1 the
last step).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from matplotlib import image

from auv_capture_env import auv_capture_v0, make_policy, run_episode


def main() -> None:
    """Run the episode and write the chosen frame."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=2, help="episode seed (default 2)")
    parser.add_argument("--frame", type=int, default=-1, help="index of the frame to keep (default -1, the last)")
    parser.add_argument("--out", default=str(Path(__file__).with_name("frame.png")), help="PNG to write")
    args = parser.parse_args()
    env = auv_capture_v0.parallel_env(render_mode="rgb_array")
    result = run_episode(env, make_policy("greedy"), seed=args.seed, render=True)
    env.close()
    frames = result["frames"]
    image.imsave(args.out, frames[args.frame])
    outcome = "success" if result["success"] else "failure"
    print(
        f"wrote {args.out}: frame {args.frame} of {len(frames)}, seed {args.seed}, {outcome} after {result['steps']} steps"
    )


if __name__ == "__main__":
    main()
