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
exit included). One warm-up run is made first and not counted, so the figures
are with warm caches (the file system's and numba's on-disk kernel cache);
the median of ``--runs`` runs is printed, with the CPU model.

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


def one_run() -> dict[str, float]:
    """Times of one fresh interpreter, in seconds."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH", "")) if p)
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", CHILD], cwd=ROOT, env=env, capture_output=True, text=True, check=True)
    process = time.perf_counter() - start
    times: dict[str, float] = json.loads(proc.stdout.strip().splitlines()[-1])
    times["process"] = process
    return times


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--runs", type=int, default=7, help="timed runs (the median is printed); default 7")
    args = parser.parse_args(argv)
    if args.runs < 1:
        parser.error("--runs must be at least 1")
    one_run()  # warm-up: file system and numba caches
    runs = [one_run() for _ in range(args.runs)]
    print(f"machine: {cpu_model()}, Python {sys.version.split()[0]}")
    print(f"median of {args.runs} fresh interpreters (one warm-up run not counted), seconds:")
    for key in ("import", "reset", "total", "process", "import_cpu", "reset_cpu", "total_cpu"):
        values = [r[key] for r in runs]
        print(f"  {key:10s} {statistics.median(values):.3f}  (min {min(values):.3f}, max {max(values):.3f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
