"""Smoke run of the RLlib throughput benchmark (a subprocess, tiny budget; needs the ray extra)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("ray")
pytest.importorskip("stable_baselines3")

pytestmark = [pytest.mark.ray, pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[1]


def test_rllib_rate_benchmark_runs():
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    proc = subprocess.run(
        [
            sys.executable,
            str(ROOT / "benchmarks" / "rllib_rate.py"),
            "--steps",
            "400",
            "--repeats",
            "1",
            "--runners",
            "0",
            "--worlds",
            "2",
        ],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "| rllib, 0 env runners |" in proc.stdout
    assert "| sb3 adapter, 2 worlds |" in proc.stdout
