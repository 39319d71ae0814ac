"""The documentation site builds with warnings as errors (the README's docs command).

Skipped without the ``docs`` extra (``pip install -e ".[docs]"``). The build
goes to a temporary folder; the generated page parts (``docs/_generated``,
ignored by git) are written in place, as the README's command does.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = [pytest.mark.docs, pytest.mark.slow]


def test_site_builds_without_warnings(tmp_path):
    pytest.importorskip("sphinx")
    pytest.importorskip("myst_parser")
    pytest.importorskip("furo")
    env = {**os.environ, "MPLBACKEND": "Agg"}
    done = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", "docs", str(tmp_path / "html")],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, f"sphinx-build failed:\n{done.stdout}\n{done.stderr}"
    for page in ("index", "getting_started", "environment", "scenarios", "policies", "reference"):
        assert (tmp_path / "html" / f"{page}.html").exists()
    scenarios = (tmp_path / "html" / "scenarios.html").read_text(encoding="utf-8")
    assert "auv.count" in scenarios  # the generated config keys
    environment = (tmp_path / "html" / "environment.html").read_text(encoding="utf-8")
    assert "Version History" in environment  # the env's docstring
