"""Smoke tests of the benchmark scripts: they run from the checkout and print what they promise (no timings checked)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from auv_capture_env.core import jit

ROOT = Path(__file__).resolve().parents[1]


def run_script(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH", "")) if p)
    return subprocess.run(
        [sys.executable, *args], cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )


def test_throughput_quick_writes_its_table(tmp_path):
    out = tmp_path / "table.md"
    proc = run_script(str(ROOT / "benchmarks" / "throughput.py"), "--quick", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    text = out.read_text(encoding="utf-8")
    assert text == proc.stdout
    assert text.startswith("machine: ")
    for row in ("| auv_capture_v1 parallel_env | 1 |", "| AUVCaptureVectorEnv, 1 thread | 1 |",
                "| AUVCaptureVectorEnv, 1 thread | 8 |", "| numpy floor | 8 |", "PettingZoo MPE simple_tag",
                "VMAS simple_tag (CPU)"):  # fmt: skip
        assert row in text, row
    # Every measured rate is a positive number; with two threads there are threaded rows too.
    vector_rows = [line for line in text.splitlines() if line.startswith("| AUVCaptureVectorEnv, ")]
    assert len(vector_rows) == (4 if jit.max_threads() > 1 else 2)
    for line in vector_rows:
        rate = float(line.split("|")[3].replace(",", ""))
        assert rate > 0


@pytest.mark.skipif(jit.max_threads() < 2, reason="numba has a single thread here")
def test_throughput_busy_core_rows_compare_the_thread_counts():
    proc = run_script(str(ROOT / "benchmarks" / "throughput.py"), "--quick", "--busy-core", "--threads", "2")
    assert proc.returncode == 0, proc.stderr
    rows = [line for line in proc.stdout.splitlines() if "one core busy" in line]
    assert [row.split("|")[1].strip() for row in rows] == [
        "AUVCaptureVectorEnv, 1 thread, one core busy",
        "AUVCaptureVectorEnv, 2 threads, one core busy",
    ]
    assert rows[0].endswith("| 1.00x |") and float(rows[1].split("|")[-2].strip().rstrip("x")) > 0


def test_throughput_rejects_a_bad_thread_count():
    proc = run_script(str(ROOT / "benchmarks" / "throughput.py"), "--threads", "0")
    assert proc.returncode == 2
    assert "--threads" in proc.stderr


def test_throughput_rejects_bad_batch_sizes():
    proc = run_script(str(ROOT / "benchmarks" / "throughput.py"), "--batch-sizes", "0,4")
    assert proc.returncode == 2
    assert "--batch-sizes" in proc.stderr


def test_bnwn_ablation_quick_writes_its_table(tmp_path):
    out = tmp_path / "ablation.md"
    proc = run_script(str(ROOT / "benchmarks" / "bnwn_ablation.py"), "--quick", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    text = out.read_text(encoding="utf-8")
    assert text.startswith("machine: ")
    assert "| paper_no_current | paper |" in text and "| paper_no_current | paper+predict |" in text


def test_patrol_schedule_quick_replays_the_checked_schedule():
    proc = run_script(str(ROOT / "benchmarks" / "patrol_schedule.py"), "--quick")
    assert proc.returncode == 0, proc.stderr
    rows = [line for line in proc.stdout.splitlines() if line.startswith("| random_patrol |")]
    assert len(rows) == 2
    slowed, full = (float(r.split("|")[3].strip().rstrip("%")) for r in rows)
    assert full == 0.0  # aimed at an AUV that does not slow down
    assert slowed == 100.0  # in still water the checked schedule gets every AUV through (seeds 6000-6002)


def test_bnwn_ablation_rejects_unknown_variants():
    proc = run_script(str(ROOT / "benchmarks" / "bnwn_ablation.py"), "--variants", "paper,nonsense")
    assert proc.returncode == 2 and "nonsense" in proc.stderr


def test_import_time_prints_its_figures():
    proc = run_script(str(ROOT / "benchmarks" / "import_time.py"), "--runs", "1")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("machine: ")
    for key in ("import", "reset", "total", "process", "numba floor"):
        line = next(line.strip() for line in proc.stdout.splitlines() if line.strip().startswith(key + " "))
        assert float(line[len(key) :].split()[0]) > 0, line


def test_import_time_rejects_zero_runs():
    proc = run_script(str(ROOT / "benchmarks" / "import_time.py"), "--runs", "0")
    assert proc.returncode == 2 and "--runs" in proc.stderr


def test_bnwn_ablation_oracle_view_shows_the_true_obstacles_to_live_auvs():
    import importlib.util

    import numpy as np

    from auv_capture_env.env.parallel_env import AUVCaptureEnv

    sys.path.insert(0, str(ROOT / "benchmarks"))
    spec = importlib.util.spec_from_file_location("bnwn_ablation", ROOT / "benchmarks" / "bnwn_ablation.py")
    assert spec is not None and spec.loader is not None
    ablation = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ablation)
    env = AUVCaptureEnv(scenario="paper_no_current")
    env.reset(seed=0)
    sonar, every = env.team_view(), ablation.oracle_view(env)
    mob = env.world_state.moving_obstacles
    assert np.isnan(sonar.moving_x).any()  # at the start some obstacle is out of every cone
    np.testing.assert_array_equal(every.moving_x, np.broadcast_to(mob.x[:, None, :], every.moving_x.shape))
    known = np.zeros(mob.x.shape[1], dtype=bool)
    known[0] = True
    some = ablation.oracle_view(env, known)
    np.testing.assert_array_equal(some.moving_x[0, :, 0], np.full(env.config.auv.count, mob.x[0, 0]))
    np.testing.assert_array_equal(some.moving_x[..., 1:], sonar.moving_x[..., 1:])


def test_trajectory_hash_quick_prints_both_hashes():
    proc = run_script(str(ROOT / "benchmarks" / "trajectory_hash.py"), "--quick")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert [line.split()[0] for line in lines] == ["vector", "bnwn"]
    assert all(len(line.split()[1]) == 8 for line in lines)


@pytest.mark.slow
def test_training_throughput_quick_runs_the_batched_task_and_sb3(tmp_path):
    pytest.importorskip("benchmarl")
    out = tmp_path / "training.md"
    proc = run_script(
        str(ROOT / "benchmarks" / "training_throughput.py"), "--quick", "--tasks", "batched", "--out", str(out)
    )
    assert proc.returncode == 0, proc.stderr
    text = out.read_text(encoding="utf-8")
    row = next(line for line in text.splitlines() if line.startswith("| ours, batched"))
    cells = [cell.strip() for cell in row.split("|")[1:-1]]
    assert float(cells[2].replace(",", "")) > 0 and cells[3:5] == ["n/a", "n/a"]  # nothing to compare with
    assert "| 4 | " in text  # the SB3 row of B = 4
