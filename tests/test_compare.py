"""`auv-capture compare`: same seeds for every policy, stable records, summary statistics, outputs."""

from __future__ import annotations

import json
import math

import pytest

from auv_capture_env.cli import main
from auv_capture_env.compare import (
    _mean_ci,
    compare_policies,
    summarize,
    summary_markdown,
    write_figures,
    write_outputs,
)


def test_mean_ci_matches_the_t_interval():
    mean, half = _mean_ci([1.0, 2.0, 3.0, 4.0])
    assert mean == 2.5
    # t(0.975, 3) = 3.182446; sd = 1.290994; sem = 0.645497
    assert math.isclose(half, 3.182446305284263 * 0.6454972243679028, rel_tol=1e-9)
    assert _mean_ci([7.0]) == (7.0, 0.0)


def test_every_policy_sees_the_same_seeds_and_workers_do_not_change_records():
    serial = compare_policies("paper_comparison", ["greedy", "apf"], [0, 1], workers=1)
    parallel = compare_policies("paper_comparison", ["greedy", "apf"], [0, 1], workers=2)

    def untimed(records):  # wall-clock decision times differ between runs; everything else must not
        return [{k: v for k, v in r.items() if k != "decision_time_ms"} for r in records]

    assert untimed(serial) == untimed(parallel)
    assert [(r["policy"], r["seed"]) for r in serial] == [("greedy", 0), ("greedy", 1), ("apf", 0), ("apf", 1)]


def test_summary_rows_and_markdown():
    records = [
        {"policy": "a", "success": True, "path_length_total": 10.0, "turns": [1, 2], "energy_total": 5.0,
         "collisions": 0, "capture_time": 12, "steps": 12, "speed_jumps": [1, 0], "decision_time_ms": 0.1},
        {"policy": "a", "success": False, "path_length_total": 14.0, "turns": [3, 0], "energy_total": 7.0,
         "collisions": 1, "capture_time": None, "steps": 20, "speed_jumps": [2, 1], "decision_time_ms": 0.3},
    ]  # fmt: skip
    (row,) = summarize(records)
    assert row["episodes"] == 2 and row["success_rate"] == 0.5
    assert row["path_length_total"] == 12.0 and row["turns"] == 3.0
    assert row["capture_time"] == 12.0 and row["capture_time_ci95"] == 0.0  # failures have no capture time
    table = summary_markdown([row])
    assert table.splitlines()[0].startswith("| policy | episodes | success")
    assert "| a | 2 | 50% | 12.0 ±" in table


def test_outputs_and_figures_are_written(tmp_path):
    records = compare_policies("paper_comparison", ["greedy"], [0], workers=1)
    rows = summarize(records)
    paths = write_outputs(records, rows, tmp_path) + write_figures(records, "paper_comparison", ["greedy"], 0, tmp_path)
    names = {p.name for p in paths}
    assert {
        "results.json",
        "summary.csv",
        "summary.md",
        "boxplots.png",
        "trajectories_greedy.png",
        "speed.png",
        "trajectories.png",
    } <= names
    assert json.loads((tmp_path / "results.json").read_text())[0]["policy"] == "greedy"
    for p in paths:
        assert p.stat().st_size > 0


def test_cli_compare_prints_the_table(capsys, tmp_path):
    assert main(["compare", "--scenario", "paper_comparison", "--policies", "greedy,apf", "--seeds", "2",
                 "--out", str(tmp_path), "--no-figures"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "| greedy | 2 |" in out and "| apf | 2 | 100% |" in out
    assert (tmp_path / "results.json").exists() and not (tmp_path / "boxplots.png").exists()


@pytest.mark.parametrize(
    ("argv", "fragment"), [(["--policies", "greedy,nope"], "nope"), (["--scenario", "nowhere"], "nowhere")]
)
def test_cli_compare_errors(capsys, argv, fragment):
    assert main(["compare", *argv]) == 2
    assert fragment in capsys.readouterr().err
