"""Decision time of a scripted policy per AUV per step (median and 95th percentile).

Runs whole episodes through ``run_episode``'s loop, timing ``policy.act``
alone, and divides each step's time by the number of live AUVs. The default
is the paper's method (``bnwn``) on the three paper scenarios; absolute times
depend on the machine, so compare policies measured in the same run
(``--policies bnwn,apf,astar``).

    python benchmarks/decision_time.py --episodes 5
    python benchmarks/decision_time.py --scenarios random_medium --policies bnwn,apf --quick
    python benchmarks/decision_time.py --clock cpu   # CPU time of this process: robust on a busy machine
    python benchmarks/decision_time.py --scenarios random_patrol --set pace=true --set line_forecast=true
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _machine import cpu_model

from auv_capture_env import auv_capture_v1
from auv_capture_env.policies import make_policy
from auv_capture_env.policies.base import policy_rng
from auv_capture_env.scenarios import load_scenario


def time_policy(
    scenario: str,
    policy_name: str,
    episodes: int,
    seed: int,
    clock: str = "wall",
    policy_kwargs: dict[str, Any] | None = None,
) -> np.ndarray:
    """Milliseconds per live AUV of every ``act`` call over ``episodes`` episodes.

    ``clock``: ``"wall"`` (``time.perf_counter``) or ``"cpu"`` (``time.process_time``, which does
    not count the time the process waits for a core on a shared machine); ``policy_kwargs`` go to
    ``make_policy``.
    """
    timer = time.perf_counter if clock == "wall" else time.process_time
    env = auv_capture_v1.parallel_env(config=load_scenario(scenario))
    policy = make_policy(policy_name, **(policy_kwargs or {}))
    samples: list[float] = []
    for k in range(episodes):
        env.reset(seed=seed + k)
        policy.reset(env.config, policy_rng(seed + k))
        while env.agents:
            view = env.team_view()
            start = timer()
            actions = policy.act(view)[0]
            elapsed = timer() - start
            samples.append(1e3 * elapsed / max(int(view.alive[0].sum()), 1))
            env.step({a: actions[i] for i, a in enumerate(env.possible_agents) if a in env.agents})
    return np.array(samples)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", default="paper_no_current,paper_static_current,paper_dynamic_current")
    parser.add_argument("--policies", default="bnwn")
    parser.add_argument("--episodes", type=int, default=5, help="episodes per scenario and policy")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quick", action="store_true", help="one short episode each (smoke test)")
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall", help="wall-clock or process CPU time")
    parser.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="a policy argument (YAML value), repeatable"
    )
    args = parser.parse_args(argv)
    kwargs: dict[str, Any] = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep or not key:
            parser.error(f"--set needs KEY=VALUE, got {item!r}")
        kwargs[key] = yaml.safe_load(value)
    episodes = 1 if args.quick else args.episodes
    if episodes < 1:
        parser.error("--episodes must be >= 1")
    extra = f"; policy arguments {kwargs}" if kwargs else ""
    print(f"machine: {cpu_model()}; {episodes} episode(s) per row from seed {args.seed}; {args.clock} clock{extra}")
    print("| scenario | policy | steps | median ms / AUV / step | p95 ms | max ms |")
    print("|---|---|---:|---:|---:|---:|")
    for scenario in args.scenarios.split(","):
        for name in args.policies.split(","):
            ms = time_policy(scenario, name, episodes, args.seed, args.clock, kwargs)
            print(
                f"| {scenario} | {name} | {ms.size} | {np.median(ms):.3f} | {np.percentile(ms, 95):.3f} | {ms.max():.3f} |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
