r"""Learned policies against the scripted planners on held-out seeds of several scenarios, as one table.

Every policy runs on the same seeds of every scenario (``compare_policies``,
the engine of ``auv-capture compare``). The table has one row per policy and,
per scenario, the success rate with its 95% Wilson interval; a cell is marked
``*`` where the policy was trained on that scenario (read from a weight
file's metadata), so the other cells of its row measure generalization.

Episode records are appended to ``--records`` as JSON lines while they
finish, one whole line per write (the file is never rewritten); an episode
already there is not run again, so an interrupted run resumes where it
stopped (a truncated last line, from a kill in the middle of a write, is
skipped, reported and run again) and the table can be redrawn for free. The
table and the details are written whole and renamed into place.
``--details`` also writes, per scenario, the table of ``auv-capture
compare`` (every metric, mean and 95% interval) for the same records.

Usage::

    python baselines/rl_table.py --policies bnwn,bnwn-paper,apf,astar,greedy,pretrained:ippo_random_easy \\
        --scenarios random_easy,random_medium,random_crossing,paper_static_current \\
        --seeds 100 --seed 6000 --workers 2 --records runs/rl_table.jsonl --out rl_table.md
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from auv_capture_env.compare import MAX_SEEDS, MAX_WORKERS, compare_policies, summarize, summary_markdown
from auv_capture_env.core.files import Journal, JournalError, read_journal, write_text_atomic
from auv_capture_env.env.parallel_env import MAX_SEED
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
    """The whole records saved so far (none without a file), one per (scenario, policy, seed), the last kept."""
    if path is None:
        return []
    contents = read_journal(path)
    if contents.truncated:
        print(f"{path}: a truncated last record was skipped (it runs again)", file=sys.stderr)
    unique = {(r["scenario"], r["policy"], r["seed"]): r for r in contents.records}
    return list(unique.values())


def run_missing(
    policies: Sequence[str],
    scenarios: Sequence[str],
    seeds: Sequence[int],
    workers: int,
    records_path: Path | None,
) -> list[dict[str, Any]]:
    """Every (scenario, policy, seed) record, running only the episodes the records file lacks (appended to it)."""
    records = load_records(records_path)
    journal = None
    if records_path is not None:
        records_path.parent.mkdir(parents=True, exist_ok=True)
        journal = Journal(records_path, keep=read_journal(records_path).size)  # cut a truncated last line
    try:
        for scenario in scenarios:
            done = {(r["policy"], r["seed"]): r for r in records if r["scenario"] == scenario}
            missing = sum((p, s) not in done for p in policies for s in seeds)
            if not missing:
                continue
            print(f"{scenario}: running {missing} episodes of {', '.join(policies)} on {len(seeds)} seeds", flush=True)
            save = journal.append if journal is not None else None
            result = compare_policies(scenario, policies, list(seeds), workers=workers, on_record=save, done=done)
            records += [r for r in result if (r["policy"], r["seed"]) not in done]
    finally:
        if journal is not None:
            journal.close()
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
    if not 1 <= args.seeds <= MAX_SEEDS:
        parser.error(f"--seeds must be in 1..{MAX_SEEDS}")
    if not 1 <= args.workers <= MAX_WORKERS:
        parser.error(f"--workers must be in 1..{MAX_WORKERS}")
    if not 0 <= args.seed <= MAX_SEED - args.seeds + 1:
        parser.error(f"--seed: the seeds must be in 0..2**62 - 1 = {MAX_SEED}")
    policies = [p for p in args.policies.split(",") if p]
    scenarios = [s for s in args.scenarios.split(",") if s]
    for policy in policies:
        try:
            make_policy(policy)
        except (KeyError, ValueError, FileNotFoundError) as exc:
            parser.error(f"--policies: {policy!r}: {exc}")
    seeds = range(args.seed, args.seed + args.seeds)
    try:
        records = run_missing(policies, scenarios, seeds, args.workers, args.records)
    except JournalError as exc:
        print(f"rl_table.py: error: --records: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(
            f"rl_table.py: error: cannot write {exc.filename or args.records}: {exc.strerror or exc}", file=sys.stderr
        )
        return 2
    except KeyboardInterrupt:
        print(
            f"rl_table.py: interrupted; the finished episodes are in {args.records}: run again to resume",
            file=sys.stderr,
        )
        return 130
    table = success_table(records, policies, scenarios, seeds)
    note = (
        f"Success on seeds {seeds.start}-{seeds.stop - 1} ({len(seeds)} episodes per cell; 95% Wilson interval); "
        "* marks the scenario the policy was trained on."
    )
    print(table + "\n\n" + note)
    try:
        if args.out is not None:
            write_text_atomic(args.out, table + "\n\n" + note + "\n")
        if args.details is not None:
            write_text_atomic(args.details, details_markdown(records, policies, scenarios, seeds))
    except OSError as exc:
        print(f"rl_table.py: error: cannot write {exc.filename}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
