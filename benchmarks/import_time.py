"""How long ``import auv_capture_env`` and the first ``parallel_env().reset()`` take in a fresh interpreter.

Each run starts a new Python process (so nothing is imported yet) that times,
with :func:`time.perf_counter`:

* ``import``: ``import auv_capture_env``;
* ``reset``: then ``auv_capture_v1.parallel_env()`` and its first
  ``reset(seed=0)``;
* ``total``: the two together;
* the same three as CPU time of the process (:func:`time.process_time`),
  which a busy machine disturbs less than the wall-clock figures;

and the parent times the whole process (``process``: interpreter start and
exit included). For scale it also times numba's own start in the same way:
a fresh interpreter that imports numba and calls one ``njit(cache=True)``
function loaded from numba's cache (``numba floor``), which is what the
first reset pays before any of this package's kernels run. One warm-up run
is made first and not counted, so the figures are with warm caches (the
file system's and numba's on-disk kernel cache); the median of ``--runs``
runs is printed, with the CPU model.

For where the import time goes, ``python -X importtime -c "import
auv_capture_env"`` lists every module with its own and cumulative time.

Usage::

    python benchmarks/import_time.py [--runs 7]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _machine import cpu_model  # benchmarks/ is on sys.path when a script runs

ROOT = Path(__file__).resolve().parents[1]

CHILD = """
import json, time
t0, c0 = time.perf_counter(), time.process_time()
import auv_capture_env
t1, c1 = time.perf_counter(), time.process_time()
from auv_capture_env import auv_capture_v1
env = auv_capture_v1.parallel_env()
env.reset(seed=0)
t2, c2 = time.perf_counter(), time.process_time()
print(json.dumps({"import": t1 - t0, "reset": t2 - t1, "total": t2 - t0,
                  "import_cpu": c1 - c0, "reset_cpu": c2 - c1, "total_cpu": c2 - c0}))
"""


NUMBA_FLOOR = """
import json, time
t0, c0 = time.perf_counter(), time.process_time()
import numba

@numba.njit(cache=True)
def add_one(x):
    return x + 1.0

add_one(1.0)
print(json.dumps({"numba floor": time.perf_counter() - t0, "numba floor_cpu": time.process_time() - c0}))
"""


def _child(script: Path | str, cwd: Path) -> dict[str, float]:
    """The JSON times a fresh interpreter running ``script`` prints, plus the whole process's time."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH", "")) if p)
    command = [sys.executable, str(script)] if isinstance(script, Path) else [sys.executable, "-c", script]
    start = time.perf_counter()
    proc = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, check=True)
    process = time.perf_counter() - start
    times: dict[str, float] = json.loads(proc.stdout.strip().splitlines()[-1])
    times["process"] = process
    return times


def one_run(floor_script: Path) -> dict[str, float]:
    """Times of one fresh interpreter for the package and one for numba's floor, in seconds."""
    times = _child(CHILD, ROOT)
    floor = _child(floor_script, floor_script.parent)
    times["numba floor"] = floor["numba floor"]
    times["numba floor_cpu"] = floor["numba floor_cpu"]
    return times


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--runs", type=int, default=7, help="timed runs (the median is printed); default 7")
    args = parser.parse_args(argv)
    if args.runs < 1:
        parser.error("--runs must be at least 1")
    with tempfile.TemporaryDirectory() as folder:
        # numba caches a function next to its file, so the floor needs a real one
        floor_script = Path(folder) / "numba_floor.py"
        floor_script.write_text(NUMBA_FLOOR)
        one_run(floor_script)  # warm-up: file system and numba caches
        runs = [one_run(floor_script) for _ in range(args.runs)]
    print(f"machine: {cpu_model()}, Python {sys.version.split()[0]}")
    print(f"median of {args.runs} fresh interpreters (one warm-up run not counted), seconds:")
    keys = (
        "import",
        "reset",
        "total",
        "process",
        "import_cpu",
        "reset_cpu",
        "total_cpu",
        "numba floor",
        "numba floor_cpu",
    )
    for key in keys:
        values = [r[key] for r in runs]
        print(f"  {key:15s} {statistics.median(values):.3f}  (min {min(values):.3f}, max {max(values):.3f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
