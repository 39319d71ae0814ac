"""Shipped learned policies under small changes of conditions, with and without the normalizer's variance floor.

Every ``pretrained:NAME`` runs on its training scenario (as shipped) and
under the small changes of issue 33, each a set of ``--set`` overrides:

* ``current 0.01``: a uniform current of magnitude 0.01 at 30 degrees
  (scenarios without a current);
* ``angle +1 deg`` / ``angle -1 deg`` / ``magnitude -1%``: the scenario's
  uniform current turned or weakened (scenarios with one);
* ``start jitter 10``: each start moved by up to 10 in x and y.

Two variants of each file run on the same seeded episodes: ``floor 0``, a
copy with ``obs_var_floor = 0`` (the normalizer as plain ``VecNormalize``
applied it, what the files did before the floor), and ``floored``, the file
as the package reads it now. The episodes are those of
:func:`auv_capture_env.compare.compare_policies` (``auv-capture compare``).
Each (policy, condition) cell is written to ``--out`` (JSON) as it finishes,
and a finished cell is not run again (resume by rerunning the command).

Usage::

    nice -n 10 python benchmarks/small_changes.py --seeds 100 --seed 6000 --workers 2 --out benchmarks/small_changes.json
    python benchmarks/small_changes.py --policies ippo_random_easy --seeds 10 --out /tmp/sc.json
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from _machine import cpu_model

from auv_capture_env.cli import parse_overrides
from auv_capture_env.compare import compare_policies
from auv_capture_env.core.params import CurrentParams
from auv_capture_env.policies.pretrained import PRETRAINED_DIR, load_weights, pretrained_names, save_weights
from auv_capture_env.scenarios import load_scenario


def conditions(scenario: str, base_set: list[str]) -> dict[str, list[str]]:
    """The small changes for ``scenario`` (with the file's own overrides ``base_set``): name -> ``--set`` items."""
    current: CurrentParams = load_scenario(scenario, **parse_overrides(base_set)).current
    out: dict[str, list[str]] = {"as shipped": []}
    if current.kind == "none" or (current.kind == "uniform" and current.magnitude == 0):
        out["current 0.01"] = ["current.kind=uniform", "current.magnitude=0.01", f"current.angle={math.pi / 6!r}"]
    elif current.kind == "uniform":
        out["angle +1 deg"] = [f"current.angle={current.angle + math.radians(1)!r}"]
        out["angle -1 deg"] = [f"current.angle={current.angle - math.radians(1)!r}"]
        out["magnitude -1%"] = [f"current.magnitude={current.magnitude * 0.99!r}"]
    out["start jitter 10"] = ["auv.start_jitter=10"]
    return out


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policies", default="", help="comma-separated shipped names (default: every pretrained file)")
    p.add_argument("--seeds", type=int, default=100, help="episodes per cell (default %(default)s)")
    p.add_argument("--seed", type=int, default=6000, help="first seed (default %(default)s)")
    p.add_argument("--workers", type=int, default=1, help="worker processes (default %(default)s)")
    p.add_argument("--out", required=True, help="JSON file of the results (read back to resume)")
    args = p.parse_args(argv)
    names = [n.strip() for n in args.policies.split(",") if n.strip()] or pretrained_names()
    unknown = sorted(set(names) - set(pretrained_names()))
    if unknown or args.seeds <= 0 or args.workers <= 0:
        p.error(
            f"unknown shipped policies {unknown} (known: {pretrained_names()})"
            if unknown
            else "counts must be positive"
        )
    out = Path(args.out)
    result: dict[str, Any] = json.loads(out.read_text(encoding="utf-8")) if out.is_file() else {}
    if result and (result.get("seeds"), result.get("seed")) != (args.seeds, args.seed):
        p.error(f"{out} holds seeds {result.get('seed')}+{result.get('seeds')}; use another --out")
    result.update({"seeds": args.seeds, "seed": args.seed, "cpu": cpu_model()})
    result.setdefault("cells", [])
    done = {(c["policy"], c["condition"]) for c in result["cells"]}
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            weights = load_weights(PRETRAINED_DIR / f"{name}.npz")
            plain = save_weights(Path(tmp) / f"{name}.npz", dataclasses.replace(weights, obs_var_floor=0.0))
            variants = {"floor 0": f"npz:{plain}", "floored": f"pretrained:{name}"}
            scenario = str(weights.metadata["scenario"])
            base_set = list(weights.metadata.get("scenario_overrides", []))
            for condition, items in conditions(scenario, base_set).items():
                if (name, condition) in done:
                    continue
                t = time.time()
                records = compare_policies(
                    scenario,
                    list(variants.values()),
                    list(range(args.seed, args.seed + args.seeds)),
                    workers=args.workers,
                    overrides=parse_overrides([*base_set, *items]),
                )
                cell: dict[str, Any] = {"policy": name, "scenario": scenario, "condition": condition, "set": items}
                for label, policy in variants.items():
                    mine = [r for r in records if r["policy"] == policy]
                    cell[label] = {
                        "success": sum(bool(r["success"]) for r in mine) / len(mine),
                        "collisions_mean": sum(r["collisions"] for r in mine) / len(mine),
                        "steps_mean": sum(r["steps"] for r in mine) / len(mine),
                    }
                cell["wall_s"] = round(time.time() - t, 1)
                result["cells"].append(cell)
                out.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
                print(
                    f"{name:28s} {condition:16s} floor 0 {100 * cell['floor 0']['success']:5.1f}%  "
                    f"floored {100 * cell['floored']['success']:5.1f}%  ({cell['wall_s']} s)",
                    file=sys.stderr,
                )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
