"""The README's two set-up commands, in order, in one venv, leave a CLI that works from any folder.

The failure this guards against: the compiled kernels' cache used to be
written into ``site-packages/auv_capture_env/*/__pycache__``; ``pip install
-e .`` after ``pip install .`` uninstalled the files pip knew and left those
folders behind, and they shadowed the editable install as a namespace
package (``No module named 'auv_capture_env.env.parallel_env'`` from any
folder but the repository root).

The fresh venv gets the package itself through pip and its dependencies
from the venv running the tests (a ``.pth`` line), so that nothing is
downloaded.
"""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.slow


def _run(args: list[str], cwd: Path, env: dict[str, str]) -> str:
    done = subprocess.run(args, check=False, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{' '.join(args)} failed:\n{done.stdout}\n{done.stderr}"
    return done.stdout


def _source_copy(target: Path) -> Path:
    """The tracked and untracked-but-not-ignored files of the checkout, copied to ``target``."""
    git = shutil.which("git")
    if git is None or not (ROOT / ".git").exists():
        pytest.skip("needs a git checkout to know which files are the project's")
    listed = subprocess.run(
        [git, "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
        cwd=ROOT,
        capture_output=True,
        check=True,
    ).stdout.decode()
    for name in filter(None, listed.split("\0")):
        source = ROOT / name
        if source.is_file():
            (target / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target / name)
    return target


def test_install_then_editable_install_keeps_the_cli_working_outside_the_repo(tmp_path):
    # Build without isolation on this venv's setuptools when it is new enough for pyproject's
    # license field (77+), else let pip fetch a build environment.
    try:
        new_enough = int(metadata.version("setuptools").split(".")[0]) >= 77
    except metadata.PackageNotFoundError:
        new_enough = False
    build = ["--no-build-isolation"] if new_enough else []
    src = _source_copy(tmp_path / "src")
    venv = tmp_path / "venv"
    # No pip of its own (nor the old setuptools ensurepip brings): this venv's pip drives it (--python).
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=300)
    python = venv / "bin" / "python"
    (purelib,) = (
        subprocess.run(
            [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            capture_output=True,
            text=True,
            check=True,
        )
        .stdout.strip()
        .splitlines()
    )
    site_packages = Path(purelib)
    # Dependencies from the test venv, appended after the new venv's own site-packages.
    (site_packages / "zz_test_dependencies.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in {"PYTHONPATH", "AUV_CAPTURE_CACHE_DIR", "NUMBA_CACHE_DIR"}}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    pip = [sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", *build, "-q"]
    cli = str(venv / "bin" / "auv-capture")

    # 1. pip install . and run an episode (which compiles and caches the kernels).
    _run([*pip, str(src)], cwd=tmp_path, env=env)
    assert "paper_no_current" in _run([cli, "scenarios"], cwd=outside, env=env)
    _run([cli, "run", "--scenario", "paper_no_current", "--policy", "greedy", "--episodes", "1"], cwd=outside, env=env)
    package = site_packages / "auv_capture_env"
    assert not [p.name for p in package.rglob("*.nb[ic]")], "kernel cache written into site-packages"
    assert list((tmp_path / "cache" / "auv_capture_env" / "numba").rglob("*.nbi")), "the kernels were not cached"

    # 2. pip install -e . over it: the CLI and the import work from another folder.
    _run([*pip, "-e", str(src)], cwd=tmp_path, env=env)
    assert "paper_no_current" in _run([cli, "scenarios"], cwd=outside, env=env)
    where = _run([str(python), "-c", "import auv_capture_env; print(auv_capture_env.__file__)"], cwd=outside, env=env)
    assert Path(where.strip()).resolve().is_relative_to(src.resolve())
    _run([str(python), "-c", "from auv_capture_env import auv_capture_v1; auv_capture_v1.parallel_env()"], outside, env)

    # 3. pip uninstall leaves nothing of the package in site-packages.
    _run(
        [sys.executable, "-m", "pip", "--python", str(python), "uninstall", "-y", "-q", "auv-capture-env"],
        tmp_path,
        env,
    )
    left = sorted(p.name for p in site_packages.iterdir() if "auv_capture" in p.name.lower())
    assert left == [], f"left behind in site-packages: {left}"
