"""Throughput of auv_capture_v1 (parallel and vectorized) against PettingZoo MPE, VMAS and a numpy floor.

Measured in one run, on one machine, with pre-drawn random valid actions (so
the figures are the environments' cost alone):

* ``parallel_env``, B = 1, on the default paper setting (4 AUVs, 20 static
  and 4 moving obstacles, uniform current, 38 observations per agent), the
  PettingZoo dict API, episodes reset when they end;
* ``AUVCaptureVectorEnv`` at each batch size B (default 1, 32, 256, 1024,
  4096) on the same setting, same-step autoreset included (random actions
  end episodes after a few dozen steps, so many worlds restart every step),
  on one thread and with ``threads=T`` (``--threads``, default: every core
  numba sees; the threaded kernels run from B = 128);
* a numpy floor at the same B: the simplest comparable world step, in plain
  numpy with x and y in separate ``(B, N)`` arrays: 4 unicycle agents, 20
  static and 4 moving circles (linear, reflected at the walls), a
  discrete-time overlap test of every agent against every circle, and an
  observation of own pose, target and teammate offsets; no sonar, no swept
  collisions, no capture logic, no resets;
* PettingZoo MPE ``simple_tag`` (package ``mpe2``: 3 adversaries, 1 good
  agent, 2 obstacles, continuous actions), when installed: one env per call,
  so a batch of B is B calls in a Python loop (measured up to B = 256; its
  rate does not depend on B);
* VMAS ``simple_tag`` on the CPU (package ``vmas``, the same 4 agents and 2
  obstacles, batched in torch), when installed, with torch on one thread and
  on T threads; no resets (its episodes do not end). "vs VMAS" compares with
  the faster of the two at the same B.

Each variant is measured ``--repeats`` times and its best is reported; the
numpy variants (ours, the floor, MPE) are taken in turn within each repeat,
so that a machine whose speed drifts during the run slows them alike.

With ``--busy-core`` it also measures the vector env at the batch sizes of
at least ``jit.MIN_PARALLEL_WORLDS`` (that size alone if none is) on one thread and on T while another
process spins on one core (a Python busy loop, started before and stopped
after these rows, the two thread counts taken in turn): the case of a
training process whose other work holds a core, in which kernel threads
must not make a step slower than one thread (see the threading layer in
``auv_capture_env.core.jit``).

It also reports the bytes of the world state per world and the time of a
full ``reset`` of the vector env at each B (and of ``parallel_env.reset``).
Ratios are env-steps/s over the MPE rate (its best) and over VMAS at the
same B. MPE and VMAS are not dependencies of the project: install them in a
separate environment to measure against them (see docs/performance.md).

Usage::

    python benchmarks/throughput.py [--batch-sizes 1,32,256,1024,4096] [--threads T] [--seconds 2] [--repeats 3] [--busy-core] [--out table.md] [--quick]
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.metadata
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
from _machine import cpu_model  # benchmarks/ is on sys.path when a script runs
from _mpe import simple_tag

from auv_capture_env import auv_capture_v1
from auv_capture_env.core import jit
from auv_capture_env.vector import AUVCaptureVectorEnv

ACTION_POOL = 16  # distinct pre-drawn action arrays per variant, used in turn


def _timed(step: Callable[[int], None], seconds: float, min_calls: int = 3) -> tuple[float, int]:
    """Calls ``step(k)`` until ``seconds`` have passed (at least ``min_calls`` times); (seconds, calls)."""
    calls = 0
    start = time.perf_counter()
    while True:
        step(calls)
        calls += 1
        elapsed = time.perf_counter() - start
        if calls >= min_calls and elapsed >= seconds:
            return elapsed, calls


def time_parallel_env(seconds: float, seed: int) -> tuple[float, float]:
    """(env-steps/s, reset ms) of ``parallel_env`` on the default setting, resets included."""
    env = auv_capture_v1.parallel_env()
    start = time.perf_counter()
    for k in range(20):
        env.reset(seed=seed + k)
    reset_ms = (time.perf_counter() - start) / 20 * 1e3
    rng = np.random.default_rng(seed)
    pool = rng.uniform(-1, 1, size=(4096, env.config.auv.count, 2)).astype(np.float32)
    index = {a: i for i, a in enumerate(env.possible_agents)}

    def step(k: int) -> None:
        if not env.agents:
            env.reset()
        row = pool[k % len(pool)]
        env.step({a: row[index[a]] for a in env.agents})

    step(0)
    elapsed, calls = _timed(step, seconds, min_calls=200)
    return calls / elapsed, reset_ms


def time_vector_env(batch: int, seconds: float, seed: int, threads: int = 1) -> dict[str, float]:
    """env-steps/s, reset time and state bytes per world of ``AUVCaptureVectorEnv(batch, threads=threads)``."""
    venv = AUVCaptureVectorEnv(batch, threads=threads)
    start = time.perf_counter()
    venv.reset(seed=seed)
    reset_s = time.perf_counter() - start
    rng = np.random.default_rng(seed)
    pool = rng.uniform(-1, 1, size=(ACTION_POOL, batch, venv.num_agents, 2)).astype(np.float32)
    ended = [0]

    def step(k: int) -> None:
        infos = venv.step(pool[k % ACTION_POOL])[4]
        ended[0] += int(infos["episode_done"].sum())

    for k in range(3):  # warm the caches
        step(k)
    ended[0] = 0
    elapsed, calls = _timed(step, seconds)
    return {
        "rate": batch * calls / elapsed,
        "reset_ms": reset_s * 1e3,
        "state_bytes": venv.state_nbytes() / batch,
        "resets_per_step": ended[0] / calls,
    }


class NumpyFloor:
    """The simplest comparable world in plain numpy: x and y in separate ``(B, N)`` arrays.

    4 unicycle agents with speed and turn controls, 20 static and 4 moving
    circles (straight lines reflected at the walls), an overlap test of every
    agent against every circle (agents that touch one stop), and per-agent
    observations: own position and heading, offsets to the target and to the
    teammates. No sonar, swept tests, capture logic or resets.
    """

    def __init__(self, batch: int, seed: int, n: int = 4, static: int = 20, moving: int = 4) -> None:
        rng = np.random.default_rng(seed)
        self.size, self.vmax, self.n = 300.0, 5.0, n
        self.x = rng.uniform(0, self.size, (batch, n))
        self.y = rng.uniform(0, self.size, (batch, n))
        self.heading = rng.uniform(-np.pi, np.pi, (batch, n))
        self.alive = np.ones((batch, n), dtype=bool)
        self.cx = rng.uniform(0, self.size, (batch, static + moving))
        self.cy = rng.uniform(0, self.size, (batch, static + moving))
        self.cr = rng.uniform(4, 10, (batch, static + moving))
        self.vx = np.zeros((batch, static + moving))
        self.vy = np.zeros((batch, static + moving))
        self.vx[:, static:] = rng.uniform(-8, 8, (batch, moving))
        self.vy[:, static:] = rng.uniform(-8, 8, (batch, moving))
        self.tx = np.full((batch, 1), 150.0)
        self.ty = np.full((batch, 1), 150.0)
        others = [[j for j in range(n) if j != i] for i in range(n)]
        self.others = np.array(others, dtype=np.int64)

    def step(self, speed: np.ndarray, turn: np.ndarray) -> np.ndarray:
        """One step of every world; returns observations ``(B, N, 4 + 2 + 2 (N - 1))`` float32."""
        v = (speed + 1.0) * (0.5 * self.vmax) * self.alive
        self.heading = self.heading + turn * v * 0.1
        self.x = np.clip(self.x + v * np.cos(self.heading), 0.0, self.size)
        self.y = np.clip(self.y + v * np.sin(self.heading), 0.0, self.size)
        self.cx = self.cx + self.vx
        self.cy = self.cy + self.vy
        out_x = (self.cx < 0) | (self.cx > self.size)
        out_y = (self.cy < 0) | (self.cy > self.size)
        self.vx = np.where(out_x, -self.vx, self.vx)
        self.vy = np.where(out_y, -self.vy, self.vy)
        dx = self.x[:, :, None] - self.cx[:, None, :]
        dy = self.y[:, :, None] - self.cy[:, None, :]
        hit = (dx * dx + dy * dy < (self.cr * self.cr)[:, None, :]).any(axis=2)
        self.alive &= ~hit
        obs = np.concatenate(
            [
                self.x / self.size,
                self.y / self.size,
                np.cos(self.heading),
                np.sin(self.heading),
                (self.tx - self.x) / self.size,
                (self.ty - self.y) / self.size,
                ((self.x[:, self.others] - self.x[:, :, None]) / self.size).reshape(len(self.x), -1),
                ((self.y[:, self.others] - self.y[:, :, None]) / self.size).reshape(len(self.x), -1),
            ],
            axis=1,
        )
        return obs.astype(np.float32)


def time_numpy_floor(batch: int, seconds: float, seed: int) -> float:
    world = NumpyFloor(batch, seed)
    rng = np.random.default_rng(seed)
    pool = rng.uniform(-1, 1, size=(ACTION_POOL, 2, batch, world.n))

    def step(k: int) -> None:
        a = pool[k % ACTION_POOL]
        world.step(a[0], a[1])

    step(0)
    elapsed, calls = _timed(step, seconds)
    return batch * calls / elapsed


def time_mpe(batch: int, seconds: float, seed: int) -> float | None:
    """env-steps/s of ``batch`` MPE ``simple_tag`` envs stepped in turn, or ``None`` without ``mpe2``."""
    simple_tag_module = simple_tag()
    if simple_tag_module is None:
        return None
    envs = []
    for b in range(batch):
        env = simple_tag_module.parallel_env(
            num_good=1, num_adversaries=3, num_obstacles=2, max_cycles=10**9, continuous_actions=True
        )
        env.reset(seed=seed + b)
        envs.append(env)
    agents = list(envs[0].agents)
    rng = np.random.default_rng(seed)
    pool = rng.uniform(0, 1, size=(ACTION_POOL, len(agents), 5)).astype(np.float32)

    def step(k: int) -> None:
        row = pool[k % ACTION_POOL]
        acts = {a: row[i] for i, a in enumerate(agents)}
        for env in envs:
            env.step(acts)

    step(0)
    elapsed, calls = _timed(step, seconds)
    return batch * calls / elapsed


def time_vmas(batch: int, seconds: float, seed: int, threads: int = 1) -> float | None:
    """env-steps/s of VMAS ``simple_tag`` on the CPU with ``batch`` envs and torch on ``threads``, or ``None`` without ``vmas``."""
    try:
        import torch
        import vmas
    except ImportError:
        return None
    saved = torch.get_num_threads()
    torch.set_num_threads(threads)
    try:
        return _time_vmas(torch, vmas, batch, seconds, seed)
    finally:
        torch.set_num_threads(saved)


def _time_vmas(torch: Any, vmas: Any, batch: int, seconds: float, seed: int) -> float:
    env = vmas.make_env("simple_tag", num_envs=batch, device="cpu", continuous_actions=True, seed=seed)
    env.reset()
    gen = torch.Generator().manual_seed(seed)
    pool = [
        [torch.rand(batch, env.get_agent_action_size(a), generator=gen) * 2 - 1 for a in env.agents]
        for _ in range(ACTION_POOL)
    ]

    def step(k: int) -> None:
        env.step(pool[k % ACTION_POOL])

    step(0)
    elapsed, calls = _timed(step, seconds)
    return batch * calls / elapsed


def _version(name: str) -> str | None:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return None


def machine_line() -> str:
    parts = [
        f"{cpu_model()} ({os.cpu_count()} cores)",
        f"python {platform.python_version()}",
        f"numpy {np.__version__}",
    ]
    for name in ("auv-capture-env", "pettingzoo", "gymnasium", "mpe2", "vmas", "torch"):
        v = _version(name)
        if v is not None:
            parts.append(f"{name} {v}")
    return ", ".join(parts)


def _fmt(rate: float | None) -> str:
    return "n/a" if rate is None else f"{rate:,.0f}"


def _ratio(a: float | None, b: float | None) -> str:
    return "n/a" if a is None or b is None or b == 0 else f"{a / b:.1f}x"


def _best_of(results: list[Any]) -> Any:
    """The best of several measurements of one variant (a shared machine only ever slows a run down)."""
    if results[0] is None:
        return None
    if isinstance(results[0], dict):
        return max(results, key=lambda r: r["rate"])
    if isinstance(results[0], tuple):
        return max(results, key=lambda r: r[0])
    return max(results)


def _best_interleaved(measures: dict[Any, Callable[[], Any]], repeats: int) -> dict[Any, Any]:
    """The best of ``repeats`` measurements of each variant, the variants taken in turn in every repeat.

    Round-robin rather than one variant's repeats after another's: the
    speed of a shared machine drifts over a run (by up to 1.7x within
    minutes on the 2-core VMs), and taking the variants in turn gives each
    of them the same chances, so that the ratios of one run compare like
    with like.
    """
    results: dict[Any, list[Any]] = {key: [] for key in measures}
    for _ in range(repeats):
        for key, measure in measures.items():
            results[key].append(measure())
    return {key: _best_of(found) for key, found in results.items()}


@contextlib.contextmanager
def busy_core() -> Iterator[None]:
    """Another process spinning on one core for the duration of the block (a Python busy loop)."""
    spinner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.2)  # let it start spinning
        yield
    finally:
        spinner.kill()
        spinner.wait()


def busy_core_rows(batch_sizes: list[int], seconds: float, seed: int, repeats: int, threads: int) -> list[str]:
    """Table rows of the vector env on 1 and ``threads`` threads beside a busy core (B >= MIN_PARALLEL_WORLDS)."""
    sizes = [b for b in batch_sizes if b >= jit.MIN_PARALLEL_WORLDS] or [jit.MIN_PARALLEL_WORLDS]
    if threads < 2:
        return []
    measures: dict[Any, Callable[[], Any]] = {
        (b, t): (lambda b=b, t=t: time_vector_env(b, seconds, seed, t)) for b in sizes for t in (1, threads)
    }
    with busy_core():
        best = _best_interleaved(measures, repeats)
    rows = []
    for b in sizes:
        one = best[b, 1]["rate"]
        for t in (1, threads):
            rate = best[b, t]["rate"]
            rows.append(
                f"| AUVCaptureVectorEnv, {_threads(t)}, one core busy | {b} | {_fmt(rate)} | {_fmt(rate * 4)} "
                f"| {best[b, t]['resets_per_step']:.1f} | {rate / one:.2f}x |"
            )
    return rows


def run(
    batch_sizes: list[int], seconds: float, seed: int, repeats: int = 3, threads: int = 1, busy: bool = False
) -> str:
    """Measure everything; return the Markdown report.

    The numpy variants run first, in turn in every repeat (see
    :func:`_best_interleaved`), and torch (VMAS) last: torch's worker
    threads keep spinning for a while after each call and would slow down
    whatever runs next on a small machine.
    """
    n = 4
    thread_counts = sorted({1, threads})
    mpe_sizes = [b for b in batch_sizes if b <= 256]
    measures: dict[Any, Callable[[], Any]] = {("parallel_env",): lambda: time_parallel_env(seconds, seed)}
    for t in thread_counts:
        for b in batch_sizes:
            measures["vector", b, t] = lambda b=b, t=t: time_vector_env(b, seconds, seed, t)
    for b in batch_sizes:
        measures["floor", b] = lambda b=b: time_numpy_floor(b, seconds, seed)
    for b in mpe_sizes:
        measures["mpe", b] = lambda b=b: time_mpe(b, seconds, seed)
    best = _best_interleaved(measures, repeats)
    pe_rate, pe_reset_ms = best["parallel_env",]
    vec = {(b, t): best["vector", b, t] for t in thread_counts for b in batch_sizes}
    floor = {b: best["floor", b] for b in batch_sizes}
    mpe = {b: best["mpe", b] for b in mpe_sizes}
    mpe_best = max((r for r in mpe.values() if r is not None), default=None)
    busy_rows = busy_core_rows(batch_sizes, seconds, seed, repeats, threads) if busy else []
    vmas_runs = {
        (b, t): _best_of([time_vmas(b, seconds, seed, t) for _ in range(repeats)])
        for t in thread_counts
        for b in batch_sizes
    }
    vmas = {
        b: max((vmas_runs[b, t] for t in thread_counts if vmas_runs[b, t] is not None), default=None)
        for b in batch_sizes
    }
    lines = [
        f"machine: {machine_line()}",
        "",
        "command: `" + " ".join(["python", "benchmarks/throughput.py", *sys.argv[1:]]) + "`",
        "",
        "| variant | B | env-steps/s | agent-steps/s | vs MPE simple_tag | vs VMAS CPU (same B) "
        "| vs numpy floor (same B) | resets per step | state bytes / world | reset ms |",
        "|---|---|---|---|---|---|---|---|---|---|",
        f"| auv_capture_v1 parallel_env | 1 | {_fmt(pe_rate)} | {_fmt(pe_rate * n)} | {_ratio(pe_rate, mpe_best)} "
        f"| {_ratio(pe_rate, vmas.get(1))} | | | | {pe_reset_ms:.2f} |",
    ]
    for t in thread_counts:
        for b in batch_sizes:
            v = vec[b, t]
            lines.append(
                f"| AUVCaptureVectorEnv, {_threads(t)} | {b} | {_fmt(v['rate'])} | {_fmt(v['rate'] * n)} "
                f"| {_ratio(v['rate'], mpe_best)} | {_ratio(v['rate'], vmas[b])} | {_ratio(v['rate'], floor[b])} "
                f"| {v['resets_per_step']:.1f} | {v['state_bytes']:,.0f} | {v['reset_ms']:.1f} |"
            )
    for b in batch_sizes:
        lines.append(
            f"| numpy floor | {b} | {_fmt(floor[b])} | {_fmt(floor[b] * n)} | {_ratio(floor[b], mpe_best)} | | 1.0x | | | |"
        )
    if mpe_best is None:
        lines.append("| PettingZoo MPE simple_tag | | not installed (pip install mpe2) | | | | | | | |")
    else:
        for b, rate in mpe.items():
            lines.append(f"| PettingZoo MPE simple_tag | {b} | {_fmt(rate)} | {_fmt(rate and rate * n)} | | | | | | |")
    if all(r is None for r in vmas.values()):
        lines.append("| VMAS simple_tag (CPU) | | not installed (pip install vmas) | | | | | | | |")
    else:
        for t in thread_counts:
            for b in batch_sizes:
                rate = vmas_runs[b, t]
                lines.append(
                    f"| VMAS simple_tag (CPU), torch on {_threads(t)} | {b} | {_fmt(rate)} | {_fmt(rate and rate * n)} "
                    f"| {_ratio(rate, mpe_best)} | {_ratio(rate, vmas[b])} | {_ratio(rate, floor[b])} | | | |"
                )
    if busy_rows:
        lines += [
            "",
            "With another process busy on one core:",
            "",
            "| variant | B | env-steps/s | agent-steps/s | resets per step | vs 1 thread (same B) |",
            "|---|---|---|---|---|---|",
            *busy_rows,
        ]
    return "\n".join(lines) + "\n"


def _threads(count: int) -> str:
    return "1 thread" if count == 1 else f"{count} threads"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch-sizes", default="1,32,256,1024,4096", help="comma-separated batch sizes")
    parser.add_argument("--seconds", type=float, default=2.0, help="time per measurement")
    parser.add_argument("--repeats", type=int, default=3, help="measurements per variant; the best is reported")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--threads", type=int, default=None, help="threads of the threaded rows (default: every core numba sees)"
    )
    parser.add_argument(
        "--busy-core", action="store_true", help="also measure the vector env beside a process busy on one core"
    )
    parser.add_argument("--out", help="also write the table to this Markdown file")
    parser.add_argument("--quick", action="store_true", help="tiny sizes and times (a smoke test)")
    args = parser.parse_args()
    sizes = [int(s) for s in args.batch_sizes.split(",") if s.strip()]
    if args.quick:
        sizes, args.seconds, args.repeats = [1, 8], 0.05, 1
    if not sizes or min(sizes) < 1:
        parser.error("--batch-sizes needs positive integers")
    if args.repeats < 1:
        parser.error("--repeats must be at least 1")
    threads = jit.max_threads() if args.threads is None else args.threads
    if not 1 <= threads <= jit.max_threads():
        parser.error(f"--threads must be from 1 to {jit.max_threads()}")
    report = run(sizes, args.seconds, args.seed, args.repeats, threads, args.busy_core)
    print(report, end="")
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(report)


if __name__ == "__main__":
    main()
