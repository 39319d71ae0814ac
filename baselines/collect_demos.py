"""Record expert episodes (``bnwn`` by default) to a compressed ``.npz`` for behaviour cloning.

Usage::

    python baselines/collect_demos.py --scenario random_easy --episodes 50 --seed 0 --out demos/bnwn_random_easy.npz
    python baselines/collect_demos.py --policy apf --successful-only --out demos/apf.npz

Episode ``k`` uses seed ``seed + k``, as ``auv-capture run`` does. The file
holds one sample per live AUV and step (observations, actions, rewards,
dones, ...) and the seed of every episode; the schema is documented in
:mod:`auv_capture_env.rl.demos` and read back by
:func:`auv_capture_env.rl.demos.load_demos`. Needs numpy only (no torch).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

from auv_capture_env.cli import parse_overrides
from auv_capture_env.policies.base import is_policy_name, policy_names
from auv_capture_env.rl.demos import collect_demos, save_demos
from auv_capture_env.scenarios import load_scenario


@dataclass
class Args:
    """Command-line arguments (see ``--help``)."""

    scenario: str
    policy: str
    episodes: int
    seed: int
    out: str
    successful_only: bool
    set: list[str]


def parse_args(argv: list[str] | None = None) -> Args:
    """Parse the command line into :class:`Args`."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="random_easy", help="shipped scenario name or YAML file (default %(default)s)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override (repeatable)")
    p.add_argument("--policy", default="bnwn", help="the expert's registered policy name (default %(default)s)")
    p.add_argument(
        "--episodes", type=int, default=50, help="episodes, seeds seed..seed+episodes-1 (default %(default)s)"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (default %(default)s)")
    p.add_argument("--out", default="demos/demos.npz", help="output .npz (default %(default)s)")
    p.add_argument("--successful-only", action="store_true", help="keep only the episodes that captured the target")
    args = Args(**vars(p.parse_args(argv)))
    if args.episodes <= 0 or args.seed < 0:
        p.error("--episodes must be positive and --seed non-negative")
    if not is_policy_name(args.policy):
        hint = (
            " (the BNWN expert is not registered in this version; pass --policy NAME)" if args.policy == "bnwn" else ""
        )
        p.error(f"unknown policy {args.policy!r}{hint}; available: {', '.join(policy_names())}")
    return args


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    from tqdm import tqdm

    args = parse_args(argv)
    config = load_scenario(args.scenario, **parse_overrides(args.set))
    seeds = list(range(args.seed, args.seed + args.episodes))
    with tqdm(total=len(seeds), unit="episode", file=sys.stderr, leave=False) as bar:
        demos = collect_demos(
            args.policy, seeds, config=config, successful_only=args.successful_only, progress=bar.update
        )
    demos = type(demos)(**{**demos.__dict__, "scenario": args.scenario})
    path = save_demos(args.out, demos)
    print(
        f"wrote {path}: {len(demos)} samples from {len(demos.seeds)} of {len(seeds)} episodes of {args.policy!r} "
        f"on {args.scenario} ({int(demos.episode_success.sum())} successful)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
