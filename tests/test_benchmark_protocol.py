"""auv-capture benchmark: the protocol's runs and records (resume), the rliable scorecard, bad input."""

from __future__ import annotations

import json
import os
import sys

import numpy as np
import pytest

from auv_capture_env import benchmark
from auv_capture_env.benchmark import TASKS, TEST_SEED_START, BenchmarkError, PolicyEntry, parse_policies


def test_parse_policies():
    entries = parse_policies("bnwn, easy=pretrained:ippo_random_easy+pretrained:mappo_random_easy")
    assert entries == [
        PolicyEntry("bnwn", ("bnwn",)),
        PolicyEntry("easy", ("pretrained:ippo_random_easy", "pretrained:mappo_random_easy")),
    ]
    with pytest.raises(BenchmarkError, match="unknown policy"):
        parse_policies("bnwn,nonsense")
    with pytest.raises(BenchmarkError, match="empty entry"):
        parse_policies("bnwn,,greedy")
    with pytest.raises(BenchmarkError, match="used twice"):
        parse_policies("greedy,greedy")


def test_seeds_are_disjoint_from_selection_and_held_out_seeds():
    test = set(range(TEST_SEED_START, TEST_SEED_START + benchmark.MAX_EPISODES))
    selection = set(range(benchmark.SELECTION_SEEDS[0], benchmark.SELECTION_SEEDS[1] + 1))
    held_out = set(range(6000, 6100))  # the training notes' held-out compare seeds
    assert not test & selection and not test & held_out
    assert {t.split for t in TASKS} == set(benchmark.SPLITS)


def test_records_stream_and_a_rerun_runs_only_the_missing_episodes(tmp_path):
    entries = parse_policies("greedy")
    first = benchmark.run_benchmark(entries, tmp_path / "a", episodes=2, blocks=1)
    assert len(first) == 2 * len(TASKS)
    assert {(r["task"], r["seed"]) for r in first} == {(t.name, s) for t in TASKS for s in (7000, 7001)}
    journal = tmp_path / "a" / "records.jsonl"
    lines = journal.read_text(encoding="utf-8").splitlines()
    journal.write_text("\n".join(lines[:5]) + "\n" + lines[5][:20], encoding="utf-8")  # interrupted mid-line
    ran: list[int] = []
    again = benchmark.run_benchmark(entries, tmp_path / "a", episodes=2, blocks=1, progress=ran.append)
    assert len(ran) == len(first) - 5

    def key(r):
        return (r["task"], r["seed"])

    def strip(r):
        return {k: v for k, v in r.items() if k != "decision_time_ms"}

    assert sorted(map(strip, again), key=key) == sorted(map(strip, first), key=key)
    with pytest.raises(BenchmarkError, match="another protocol"):
        benchmark.run_benchmark(entries, tmp_path / "a", episodes=4, blocks=1)
    with pytest.raises(BenchmarkError, match="blocks must divide"):
        benchmark.run_benchmark(entries, tmp_path / "b", episodes=5, blocks=2)
    with pytest.raises(BenchmarkError, match="episodes must be in"):
        benchmark.run_benchmark(entries, tmp_path / "b", episodes=0)


def _records(rates: dict[str, list[float]], episodes: int) -> list[dict]:
    """Synthetic records: member ``m`` succeeds on ``round(5 * rate)`` of every 5 seeds of a task."""
    out = []
    for member, per_task in rates.items():
        for task, rate in zip(TASKS, per_task, strict=True):
            for k in range(episodes):
                out.append(
                    {
                        "policy": member,
                        "task": task.name,
                        "seed": TEST_SEED_START + k,
                        "success": k % 5 < round(5 * rate),
                    }
                )
    return out


def test_score_matrices_pool_members_and_blocks():
    records = _records({"a": [1.0] * len(TASKS), "b": [0.5] * len(TASKS)}, episodes=4)
    scores = benchmark.score_matrices(records, [PolicyEntry("ab", ("a", "b"))], episodes=4, blocks=2)
    assert scores["ab"].shape == (4, len(TASKS))  # 2 members x 2 blocks
    np.testing.assert_array_equal(scores["ab"][:, 0], [1.0, 1.0, 1.0, 0.0])  # b: first block all, second none
    with pytest.raises(BenchmarkError, match="episodes missing"):
        benchmark.score_matrices(records[1:], [PolicyEntry("a", ("a",))], episodes=4, blocks=2)


def test_scorecard_needs_rliable_and_says_how_to_get_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "rliable", None)  # import rliable raises ImportError
    records = _records({"a": [1.0] * len(TASKS)}, episodes=2)
    with pytest.raises(BenchmarkError, match=r"pip install 'auv-capture-env\[benchmark\]'"):
        benchmark.scorecard(records, [PolicyEntry("a", ("a",))], episodes=2, blocks=1)


def test_scorecard_with_rliable(tmp_path):
    if os.environ.get("AUV_REQUIRE_RLIABLE"):  # .ci/run's benchmark venv: a missing rliable is a failure there
        import rliable  # noqa: F401
    else:
        pytest.importorskip("rliable")
    rng = np.random.default_rng(0)
    good = list(rng.uniform(0.6, 0.95, len(TASKS)))
    weak = [r / 2 for r in good]
    records = _records({"good": good, "weak": weak}, episodes=20)
    entries = [PolicyEntry("good", ("good",)), PolicyEntry("weak", ("weak",))]
    card = benchmark.scorecard(records, entries, episodes=20, blocks=4, reps=200)
    assert card == benchmark.scorecard(records, entries, episodes=20, blocks=4, reps=200)  # seeded bootstrap
    for label, rates in (("good", good), ("weak", weak)):
        for task, rate in zip(TASKS, rates, strict=True):
            point, lo, hi = card["policies"][label]["tasks"][task.name]
            assert point == pytest.approx(round(5 * rate) / 5) and lo <= point <= hi
        for split in ("in-distribution", "out-of-distribution", "all"):
            for name in ("IQM", "mean", "optimality_gap"):
                point, lo, hi = card["policies"][label]["aggregates"][split][name]
                assert 0 <= lo <= point <= hi <= 1
    gap = card["policies"]["weak"]["aggregates"]["all"]["optimality_gap"][0]
    assert gap == pytest.approx(1 - card["policies"]["weak"]["aggregates"]["all"]["mean"][0])  # every score < 1
    # good beats weak on every task and block (3-5 of 5 against at most 2): the probability of improvement is 1.
    assert card["probability_of_improvement"]["all"]["good > weak"][0] == pytest.approx(1.0)
    profile = card["performance_profile"]
    assert profile["good"]["fraction"][0] == 1.0 and profile["good"]["fraction"][-1] == 0.0
    markdown = benchmark.scorecard_markdown(card)
    assert "| IQM | all |" in markdown and "good > weak" in markdown
    assert benchmark.write_figure(card, tmp_path / "card.png").stat().st_size > 0
    json.dumps(card)  # plain data


def test_cli_bad_input(tmp_path, capsys):
    from auv_capture_env.cli import main

    assert main(["benchmark", "--policies", "nonsense", "--out", str(tmp_path)]) == 2
    assert "unknown policy" in capsys.readouterr().err
    assert main(["benchmark", "--policies", "greedy", "--out", str(tmp_path), "--episodes", "5", "--blocks", "2"]) == 2
