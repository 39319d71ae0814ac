"""The wheel ships every subpackage: pyproject's explicit package list matches the source tree."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    tomllib = pytest.importorskip("tomli")


def test_every_subpackage_is_listed_in_pyproject():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {
        ".".join(init.parent.relative_to(ROOT).parts)
        for init in (ROOT / "auv_capture_env").rglob("__init__.py")
        if "__pycache__" not in init.parts
    }
    # The top-level configs/ folder and its subfolders, mapped by package-dir.
    found |= {
        ".".join(("auv_capture_env", *init.parent.relative_to(ROOT).parts))
        for init in (ROOT / "configs").rglob("__init__.py")
    }
    assert found - listed == set(), f"missing from [tool.setuptools] packages: {sorted(found - listed)}"
    assert listed - found == set(), f"listed but not in the tree: {sorted(listed - found)}"


def test_the_public_api_is_exported_and_the_version_comes_from_the_metadata():
    import auv_capture_env

    for name in auv_capture_env.__all__:
        assert getattr(auv_capture_env, name) is not None, name
    expected = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert auv_capture_env.__version__ == expected
    for name in ("AUVCaptureVectorEnv", "load_scenario", "list_scenarios", "Policy", "TeamView", "LayoutError"):
        assert name in auv_capture_env.__all__
