r"""Learned policies against the scripted planners on held-out seeds of several scenarios, as one table.

Every policy runs on the same seeds of every scenario (``compare_policies``,
the engine of ``auv-capture compare``). The table has one row per policy and,
per scenario, the success rate with its 95% Wilson interval; a cell is marked
``*`` where the policy was trained on that scenario (read from a weight
file's metadata), so the other cells of its row measure generalization.

Episode records are appended to ``--records`` as JSON lines while they
finish; a (scenario, policy) pair already complete there is not run again,
so an interrupted run resumes and the table can be redrawn for free.
``--details`` also writes, per scenario, the table of ``auv-capture
compare`` (every metric, mean and 95% interval) for the same records.

Usage::

    python baselines/rl_table.py --policies bnwn,bnwn-paper,apf,astar,greedy,pretrained:ippo_random_easy \\
        --scenarios random_easy,random_medium,random_crossing,paper_static_current \\
        --seeds 100 --seed 6000 --workers 2 --records runs/rl_table.jsonl --out rl_table.md
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from auv_capture_env.compare import compare_policies, summarize, summary_markdown
from auv_capture_env.policies import make_policy


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The 95% Wilson score interval of a success rate (a binomial proportion), as fractions."""
    if n <= 0:
        return math.nan, math.nan
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def training_scenario(policy: str) -> str | None:
    """The scenario a learned policy was trained on (its weight file's metadata), ``None`` for a scripted one."""
    made = make_policy(policy)
    weights = getattr(made, "weights", None)
    metadata = getattr(weights, "metadata", None) or {}
    scenario = metadata.get("scenario")
    return str(scenario) if scenario is not None else None


def load_records(path: Path | None) -> list[dict[str, Any]]:
    """The records saved so far (none without a file)."""
    if path is None or not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def run_missing(
    policies: Sequence[str],
    scenarios: Sequence[str],
    seeds: Sequence[int],
    workers: int,
    records_path: Path | None,
) -> list[dict[str, Any]]:
    """Every (scenario, policy, seed) record, running only the pairs the records file lacks."""
    records = load_records(records_path)
    wanted = set(seeds)

    def line(record: dict[str, Any]) -> str:
        return json.dumps(record, default=float) + "\n"

    def save(record: dict[str, Any]) -> None:
        if records_path is not None:
            with records_path.open("a") as handle:
                handle.write(line(record))

    for scenario in scenarios:
        have = {p: {r["seed"] for r in records if r["scenario"] == scenario and r["policy"] == p} for p in policies}
        todo = [p for p in policies if not wanted <= have[p]]
        if not todo:
            continue
        # A pair not complete is run again whole; its partial records are dropped.
        records = [r for r in records if not (r["scenario"] == scenario and r["policy"] in todo)]
        if records_path is not None:
            records_path.parent.mkdir(parents=True, exist_ok=True)
            records_path.write_text("".join(line(r) for r in records))
        print(f"{scenario}: running {', '.join(todo)} on {len(wanted)} seeds", flush=True)
        records += compare_policies(scenario, todo, list(seeds), workers=workers, on_record=save)
    return records


def success_table(
    records: Sequence[dict[str, Any]], policies: Sequence[str], scenarios: Sequence[str], seeds: Sequence[int]
) -> str:
    """The Markdown table: success (95% Wilson interval) per policy and scenario, ``*`` on training scenarios."""
    wanted = set(seeds)
    header = "| policy | " + " | ".join(f"`{s}`" for s in scenarios) + " |"
    lines = [header, "|---|" + "---:|" * len(scenarios)]
    for policy in policies:
        trained_on = training_scenario(policy)
        cells = []
        for scenario in scenarios:
            mine = [r for r in records if r["scenario"] == scenario and r["policy"] == policy and r["seed"] in wanted]
            wins = sum(bool(r["success"]) for r in mine)
            low, high = wilson_interval(wins, len(mine))
            mark = "*" if scenario == trained_on else ""
            cells.append(f"{100 * wins / len(mine):.0f}%{mark} ({100 * low:.0f}-{100 * high:.0f})" if mine else "-")
        lines.append(f"| `{policy}` | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def details_markdown(
    records: Sequence[dict[str, Any]], policies: Sequence[str], scenarios: Sequence[str], seeds: Sequence[int]
) -> str:
    """Per scenario, the metrics table of ``auv-capture compare`` over the same records."""
    wanted = set(seeds)
    parts = []
    for scenario in scenarios:
        mine = [r for r in records if r["scenario"] == scenario and r["policy"] in policies and r["seed"] in wanted]
        mine.sort(key=lambda r: policies.index(r["policy"]))
        parts.append(f"### `{scenario}`, seeds {min(seeds)}-{max(seeds)}\n\n" + summary_markdown(summarize(mine)))
    return "\n\n".join(parts) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policies", required=True, help="comma-separated policy names (see auv-capture policies)")
    parser.add_argument("--scenarios", required=True, help="comma-separated scenario names")
    parser.add_argument("--seeds", type=int, default=100, help="episodes per scenario and policy (default 100)")
    parser.add_argument("--seed", type=int, default=6000, help="first seed (default 6000: held out from training)")
    parser.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--records", type=Path, default=None, help="JSON lines of episode records, read and extended")
    parser.add_argument("--out", type=Path, default=None, help="also write the table here")
    parser.add_argument("--details", type=Path, default=None, help="also write every metric, per scenario, here")
    args = parser.parse_args(argv)
    if args.seeds < 1:
        parser.error("--seeds must be at least 1")
    policies = [p for p in args.policies.split(",") if p]
    scenarios = [s for s in args.scenarios.split(",") if s]
    for policy in policies:
        try:
            make_policy(policy)
        except (KeyError, ValueError, FileNotFoundError) as exc:
            parser.error(f"--policies: {policy!r}: {exc}")
    seeds = range(args.seed, args.seed + args.seeds)
    records = run_missing(policies, scenarios, seeds, args.workers, args.records)
    table = success_table(records, policies, scenarios, seeds)
    note = (
        f"Success on seeds {seeds.start}-{seeds.stop - 1} ({len(seeds)} episodes per cell; 95% Wilson interval); "
        "* marks the scenario the policy was trained on."
    )
    print(table + "\n\n" + note)
    if args.out is not None:
        args.out.write_text(table + "\n\n" + note + "\n")
    if args.details is not None:
        args.details.write_text(details_markdown(records, policies, scenarios, seeds))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
