"""A short hash of full rollouts, to show that a change leaves every trajectory bit for bit as it was.

Run it before and after a change (for example on a ``git worktree`` of the
base commit, with ``PYTHONPATH`` pointing at it) and compare the two lines.
Two rollout families:

* ``vector``: ``AUVCaptureVectorEnv`` on several scenarios, in both autoreset
  modes, with random actions drawn from a fixed seed; the hash covers the
  observations, rewards, terminations, truncations, the reward parts and
  the per-step infos, the episode seeds and every ended episode's metrics;
* ``bnwn``: ``run_episode`` of the ``bnwn`` family of scripted policies on
  the paper scenarios and the crossing suite; the hash covers every AUV
  position and the episode metrics.

The hashes depend on the floating-point results of numpy and the C library,
so compare them on one machine; they are not golden values for the test
suite. Kernels on and off (``AUV_CAPTURE_JIT=0``) must give the same hash.

Usage::

    python benchmarks/trajectory_hash.py [--part vector|bnwn|all] [--quick]
"""

from __future__ import annotations

import argparse
import hashlib
import json
from typing import Any

import numpy as np

VECTOR_SCENARIOS = (
    "paper_no_current",
    "paper_static_current",
    "paper_dynamic_current",
    "random_medium",
    "random_crossing",
    "pursuit_random_evasive",
)
BNWN_CASES = (
    ("bnwn", "paper_no_current", 0),
    ("bnwn", "paper_static_current", 1),
    ("bnwn", "paper_dynamic_current", 2),
    ("bnwn", "random_crossing", 3),
    ("bnwn", "random_medium", 4),
    ("bnwn-paper", "paper_no_current", 5),
    ("bnwn-paper", "random_crossing", 6),
    ("bnwn", "random_crossing_dynamic_current", 7),
)


def _feed(digest: Any, value: Any) -> None:
    """Adds a value (arrays, dicts, lists, scalars, None) to the digest in a fixed order."""
    if isinstance(value, dict):
        for key in sorted(value):
            digest.update(str(key).encode())
            _feed(digest, value[key])
    elif isinstance(value, (list, tuple)) or (isinstance(value, np.ndarray) and value.dtype == object):
        for item in value:
            _feed(digest, item)
    elif isinstance(value, np.ndarray):
        digest.update(np.ascontiguousarray(value).tobytes())
    else:
        digest.update(json.dumps(value, sort_keys=True, default=float).encode())


def _v1_infos(infos: dict[str, Any]) -> dict[str, Any]:
    """The infos as ``auv_capture_vector_v1`` laid them out (no masks, ``final_metrics`` dicts or ``None``).

    The hash covers what the worlds did, not how the infos are laid out: a
    tree with the v1 layout and one with v2's give the same hash for the same
    trajectories.
    """
    if "_alive" not in infos:  # v1 already
        return infos
    from auv_capture_env.vector.infos import final_metrics_of, take_rows

    every = np.arange(len(infos["alive"]))
    out = take_rows(infos, every)
    if "final_metrics" in infos:
        ended = np.flatnonzero(infos["_final_metrics"])
        metrics = np.full(len(every), None, dtype=object)
        for b, row in zip(ended.tolist(), final_metrics_of(infos["final_metrics"], ended), strict=True):
            metrics[b] = row
        out["final_metrics"] = metrics
    return out


def vector_hash(worlds: int, steps: int) -> str:
    """Hash of random-action rollouts of the vector env on :data:`VECTOR_SCENARIOS`, both autoreset modes."""
    from auv_capture_env.vector import AUVCaptureVectorEnv

    digest = hashlib.sha256()
    for scenario in VECTOR_SCENARIOS:
        for mode in ("same_step", "next_step"):
            env = AUVCaptureVectorEnv(worlds, scenario=scenario, autoreset_mode=mode)
            actions = np.random.default_rng(12345)
            obs, infos = env.reset(seed=100)
            _feed(digest, (obs, _v1_infos(infos)))
            for _ in range(steps):
                act = actions.uniform(-1.0, 1.0, size=(worlds, env.num_agents, 2))
                *arrays, infos = env.step(act)
                _feed(digest, (*arrays, _v1_infos(infos)))
    return digest.hexdigest()[:8]


def bnwn_hash(cases: tuple[tuple[str, str, int], ...]) -> str:
    """Hash of the AUV positions and metrics of scripted ``bnwn``-family episodes."""
    from auv_capture_env import auv_capture_v1
    from auv_capture_env.policies import make_policy
    from auv_capture_env.rollout import run_episode

    digest = hashlib.sha256()
    for name, scenario, seed in cases:
        env = auv_capture_v1.parallel_env(scenario=scenario)
        result = run_episode(env, make_policy(name), seed=seed, keep_states=True)
        states = result.pop("states")
        for timing in ("decision_time_ms_mean", "decision_time_ms_max"):
            result.pop(timing)
        _feed(digest, result)
        _feed(digest, [np.stack([s.auvs.x, s.auvs.y]) for s in states])
    return digest.hexdigest()[:8]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--part", choices=("vector", "bnwn", "all"), default="all")
    parser.add_argument("--quick", action="store_true", help="a few worlds, steps and cases (smoke test)")
    args = parser.parse_args()
    worlds, steps, cases = (4, 10, BNWN_CASES[:1]) if args.quick else (48, 150, BNWN_CASES)
    if args.part in ("vector", "all"):
        print(f"vector {vector_hash(worlds, steps)} ({len(VECTOR_SCENARIOS)} scenarios x 2 modes, "
              f"{worlds} worlds, {steps} steps)")  # fmt: skip
    if args.part in ("bnwn", "all"):
        print(f"bnwn {bnwn_hash(cases)} ({len(cases)} episodes)")


if __name__ == "__main__":
    main()
