"""baselines/rl_table.py: the held-out table of learned against scripted policies (tiny runs, in process)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def rl_table():
    spec = importlib.util.spec_from_file_location("rl_table", ROOT / "baselines" / "rl_table.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["rl_table"] = module
    spec.loader.exec_module(module)
    return module


def test_wilson_interval_formula_check(rl_table):
    low, high = rl_table.wilson_interval(64, 100)
    assert low == pytest.approx(0.5424, abs=1e-4) and high == pytest.approx(0.7273, abs=1e-4)
    assert rl_table.wilson_interval(0, 10)[0] == 0.0 and rl_table.wilson_interval(10, 10)[1] == pytest.approx(1.0)


def test_table_marks_the_training_scenario_and_resumes_from_its_records(rl_table, tmp_path, monkeypatch, capsys):
    records, out = tmp_path / "records.jsonl", tmp_path / "table.md"
    args = ["--policies", "greedy,pretrained:ippo_random_easy", "--scenarios", "random_easy,random_medium"]
    args += ["--seeds", "2", "--seed", "6000", "--records", str(records), "--out", str(out)]
    assert rl_table.main([*args, "--details", str(tmp_path / "details.md")]) == 0
    details = (tmp_path / "details.md").read_text()
    assert "### `random_medium`, seeds 6000-6001" in details and "| greedy | 2 |" in details
    assert len(records.read_text().splitlines()) == 8  # 2 policies x 2 scenarios x 2 seeds
    text = out.read_text()
    row = next(line for line in text.splitlines() if "pretrained:ippo_random_easy" in line)
    assert row.split("|")[2].strip().split()[0].endswith("*")  # trained on random_easy
    assert "*" not in row.split("|")[3] and "*" not in next(line for line in text.splitlines() if "greedy" in line)

    def no_runs(*_args, **_kwargs):
        raise AssertionError("every pair is in the records: nothing should run")

    monkeypatch.setattr(rl_table, "compare_policies", no_runs)
    capsys.readouterr()
    assert rl_table.main(args) == 0
    assert out.read_text() == text


def test_unknown_policy_is_a_usage_error(rl_table):
    with pytest.raises(SystemExit) as exc:
        rl_table.main(["--policies", "nonsense", "--scenarios", "random_easy"])
    assert exc.value.code == 2
