"""Compare policies on the same seeded episodes: the engine of ``auv-capture compare``.

Every policy runs on seeds ``seed .. seed + n - 1`` of one scenario, so each
row of the table is measured on identical worlds. Episodes are independent,
so they can run in worker processes, or as Ray tasks on a local Ray or a
cluster (``backend="ray"``); the records are the same whatever the number of
workers or the backend (each episode is seeded on its own), except the
wall-clock field ``decision_time_ms`` (each record names it in
``wall_clock_fields``).

Tasks are made one at a time and at most two per worker are in flight, so
memory does not grow with the number of seeds (at most :data:`MAX_SEEDS`
per policy, :data:`MAX_WORKERS` workers); the workers die with the parent
(:func:`~auv_capture_env.workers.die_with_parent`). Episodes already done
(``done``) are not run again: their records come back in their places, which
is how ``auv-capture compare`` resumes an interrupted run.
"""

from __future__ import annotations

import collections
import csv
import io
import json
import math
import os
import re
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from auv_capture_env.core.agents import agent_name
from auv_capture_env.core.files import atomic_path, write_text_atomic

__all__ = [
    "BACKENDS",
    "MAX_SEEDS",
    "MAX_WORKERS",
    "WALL_CLOCK_FIELDS",
    "CompareError",
    "compare_policies",
    "episode_record",
    "run_local",
    "summarize",
    "summary_markdown",
    "write_figures",
    "write_outputs",
]

# Per-episode quantities summarized in the table: (record key, column header, reduce lists by: sum or mean).
_SUMMARY: tuple[tuple[str, str, str], ...] = (
    ("path_length_total", "path length (sum over AUVs)", "sum"),
    ("turns", "turns (sum over AUVs)", "sum"),
    ("energy_total", "energy", "sum"),
    ("collisions", "collisions", "sum"),
    ("speed_jumps", "speed jumps", "sum"),
    ("capture_time", "capture time (successes)", "value"),
    ("point_held_steps", "steps a point was held (mean over points)", "mean"),
    ("target_path_length", "target path", "value"),
    ("steps", "steps", "value"),
    ("decision_time_ms", "decision ms/step", "value"),
)


BACKENDS = ("local", "ray")
"""Where :func:`compare_policies` runs the episodes: this machine's processes, or Ray tasks."""

WALL_CLOCK_FIELDS = ("decision_time_ms",)
"""Record fields measured in wall-clock time: they differ between runs, machines and backends."""
MAX_SEEDS = 100_000
"""Most seeds per policy in one comparison."""
MAX_WORKERS = 64
"""Most worker processes of the local backend (never more than there are episodes to run)."""


class CompareError(RuntimeError):
    """Some episodes failed; the others' records are kept.

    Attributes:
        records: The records of the episodes that finished, ordered by policy then seed.
        failures: One ``{"scenario", "policy", "seed", "error"}`` dict per failed episode.
    """

    def __init__(self, records: list[dict[str, Any]], failures: list[dict[str, Any]]) -> None:
        self.records = records
        self.failures = failures
        lines = [f"{f['policy']} seed {f['seed']}: {f['error']}" for f in failures]
        super().__init__(f"{len(failures)} of {len(records) + len(failures)} episodes failed:\n" + "\n".join(lines))


def episode_record(metrics: dict[str, Any], scenario: str, policy: str) -> dict[str, Any]:
    """The JSON record of one episode from :func:`~auv_capture_env.rollout.run_episode`'s result.

    ``path_length``, ``turns`` and ``energy`` are lists with one value per AUV;
    ``path_length_total`` and ``energy_total`` are their sums.
    """
    return {
        "scenario": scenario,
        "policy": policy,
        "seed": metrics["seed"],
        "success": metrics["success"],
        "steps": metrics["steps"],
        "capture_time": metrics["capture_time"],
        "collisions": metrics["collisions"],
        "collisions_by_kind": metrics["collisions_by_kind"],
        "auvs_lost": metrics["auvs_lost"],
        "point_held_steps": metrics["point_held_steps"],
        "point_first_held": metrics["point_first_held"],
        "target_path_length": metrics["target_path_length"],
        "path_length": metrics["path_length_per_auv"],
        "turns": metrics["turns_per_auv"],
        "energy": metrics["energy_per_auv"],
        "path_length_total": metrics["path_length"],
        "energy_total": metrics["energy"],
        "speed_jumps": metrics["speed_jumps_per_auv"],
        "min_clearance": metrics["min_clearance_per_auv"],
        "turns_by_threshold": metrics["turns_by_threshold"],
        "decision_time_ms": metrics["decision_time_ms_mean"],
        "cross_track_mean": metrics["cross_track_mean_per_auv"],
        "return": metrics["return"],
        "wall_clock_fields": list(WALL_CLOCK_FIELDS),
    }


Task = tuple[str, str, int, dict[str, Any]]  # scenario, policy, seed, config overrides


def _run_one(task: Task) -> dict[str, Any]:
    from auv_capture_env import auv_capture_v1
    from auv_capture_env.policies import make_policy
    from auv_capture_env.rollout import run_episode

    scenario, policy, seed, overrides = task
    env = auv_capture_v1.parallel_env(scenario=scenario, **overrides)
    try:
        return episode_record(run_episode(env, make_policy(policy), seed=seed), scenario, policy)
    finally:
        env.close()


def compare_policies(
    scenario: str,
    policies: Sequence[str],
    seeds: Sequence[int],
    workers: int = 1,
    progress: Callable[[int], None] | None = None,
    backend: str = "local",
    address: str | None = None,
    on_record: Callable[[dict[str, Any]], None] | None = None,
    overrides: Mapping[str, Any] | None = None,
    done: Mapping[tuple[str, int], dict[str, Any]] | None = None,
) -> list[dict[str, Any]]:
    """Run every policy on every seed of ``scenario``.

    Args:
        scenario: Shipped scenario name or YAML path.
        policies: Registered policy names.
        seeds: Episode seeds, the same for every policy.
        workers: Worker processes of the local backend (1 runs in this process).
        progress: Called with 1 after each finished episode.
        on_record: Called with each finished episode's record as it arrives (in
            the order of the result, policy then seed; with Ray in the order they
            finish), e.g. to save it before the run is over; not for ``done`` ones.
        backend: ``"local"`` or ``"ray"``: every (policy, seed) episode is a
            Ray task, on the Ray this process already joined, or else on the
            one ``ray.init(address=address)`` finds or starts.
        address: Ray cluster address (``"auto"``, ``"HOST:6379"``); ``None``
            starts a local Ray. Only with ``backend="ray"``.
        overrides: Config sections merged over the scenario (as
            ``auv_capture_v1.parallel_env(scenario=..., **overrides)``), e.g.
            the observation options a weight file needs.
        done: Records already made, by ``(policy, seed)``: those episodes are
            not run again, and their records take their places in the result.

    Returns:
        One record per (policy, seed), ordered by policy then seed.

    Raises:
        ValueError: A bad backend, more than :data:`MAX_SEEDS` seeds or
            :data:`MAX_WORKERS` workers (checked before anything runs).
        CompareError: With the Ray backend, when some episodes failed: it
            holds the other episodes' records and each failure with its seed.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if address is not None and backend != "ray":
        raise ValueError("address is for backend='ray'")
    if len(seeds) > MAX_SEEDS:
        raise ValueError(f"at most {MAX_SEEDS} seeds per policy, got {len(seeds)}")
    if not 1 <= workers <= MAX_WORKERS:
        raise ValueError(f"workers must be in 1..{MAX_WORKERS}, got {workers}")
    from auv_capture_env.policies.pretrained import reading_once

    extra = dict(overrides or {})
    finished = dict(done or {})
    tasks: Iterator[Task | dict[str, Any]] = (
        finished.get((p, int(s))) or (scenario, p, int(s), extra) for p in policies for s in seeds
    )
    todo = sum((p, int(s)) not in finished for p in policies for s in seeds)

    def report(record: dict[str, Any] | None, new: bool = True) -> None:
        if record is not None and new and on_record is not None:
            on_record(record)
        if progress is not None:
            progress(1)

    with reading_once(policies if backend == "local" else ()) as weight_files:  # each weight file read once
        if backend == "ray":
            return _compare_ray(tasks, address, report)
        out = []
        for record, new in run_local(tasks, min(workers, max(todo, 1)), weight_files):
            out.append(record)
            report(record, new)
        return out


def run_local(
    tasks: Iterable[Any],
    workers: int,
    weight_files: dict[str, Any],
    run: Callable[[Any], dict[str, Any]] = _run_one,
) -> Iterator[tuple[dict[str, Any], bool]]:
    """``(record, newly run)`` per task, in order; a record given in place of a task comes back as it is.

    ``run`` makes a task's record (a module-level function, so that worker
    processes can unpickle it; :func:`compare_policies`'s episodes by
    default). With workers, at most ``2 * workers`` episodes are in flight:
    the tasks are drawn from the iterator as results come back, never
    listed whole; every worker dies with this process and reads no weight
    file again (``weight_files``, the session of
    :func:`~auv_capture_env.policies.pretrained.reading_once`).
    """
    if workers <= 1:
        for task in tasks:
            yield (task, False) if isinstance(task, dict) else (run(task), True)
        return
    parent = os.getpid()
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_start_worker, initargs=(weight_files, parent))
    window: collections.deque[Future[dict[str, Any]] | dict[str, Any]] = collections.deque()
    try:
        for task in tasks:
            window.append(task if isinstance(task, dict) else pool.submit(run, task))
            while len(window) > 2 * workers or (window and isinstance(window[0], dict)):
                yield _settle(window.popleft())
        while window:
            yield _settle(window.popleft())
    finally:
        for item in window:
            if isinstance(item, Future):
                item.cancel()
        pool.shutdown(wait=True, cancel_futures=True)


def _settle(item: Future[dict[str, Any]] | dict[str, Any]) -> tuple[dict[str, Any], bool]:
    return (item, False) if isinstance(item, dict) else (item.result(), True)


def _start_worker(weight_files: dict[str, Any], parent: int) -> None:
    """A local worker's start: die with the parent, and take the weight files it read (none is read again)."""
    from auv_capture_env.policies.pretrained import join_session
    from auv_capture_env.workers import die_with_parent

    die_with_parent(parent)
    join_session(weight_files)


def _compare_ray(
    given: Iterable[Task | dict[str, Any]], address: str | None, done: Callable[..., None]
) -> list[dict[str, Any]]:
    """The tasks as Ray tasks, one episode each (one CPU each); failures collected, not raised one by one."""
    import ray

    items = list(given)
    tasks: list[Task] = [t for t in items if not isinstance(t, dict)]

    started = not ray.is_initialized()
    if started:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    try:
        run_one = ray.remote(num_cpus=1, max_retries=0)(_run_one)
        refs = [run_one.remote(task) for task in tasks]
        index = {ref: k for k, ref in enumerate(refs)}
        results: list[dict[str, Any] | None] = [None] * len(tasks)
        failed: dict[int, dict[str, Any]] = {}
        pending = refs
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            k = index[ready[0]]
            try:
                results[k] = ray.get(ready[0])
            except Exception as exc:  # a task's error (RayTaskError wraps it) or a lost worker
                cause = getattr(exc, "cause", None) or exc
                scenario, policy, seed, _ = tasks[k]
                error = " ".join(f"{type(cause).__name__}: {cause}".split())
                failed[k] = {"scenario": scenario, "policy": policy, "seed": seed, "error": error}
            done(results[k])
    finally:
        if started:
            ray.shutdown()
    new = iter(results)
    merged = [item if isinstance(item, dict) else next(new) for item in items]
    records = [r for r in merged if r is not None]
    for item in items:
        if isinstance(item, dict):
            done(item, False)
    if failed:
        raise CompareError(records, [failed[k] for k in sorted(failed)])
    return records


def _mean_ci(values: Sequence[float]) -> tuple[float, float]:
    """Mean and the half-width of its 95% confidence interval (t distribution; 0 for one value)."""
    from scipy import stats

    arr = np.asarray(values, dtype=np.float64)
    if arr.size == 0:
        return math.nan, math.nan
    if arr.size == 1:
        return float(arr[0]), 0.0
    sem = float(arr.std(ddof=1) / math.sqrt(arr.size))
    return float(arr.mean()), float(stats.t.ppf(0.975, arr.size - 1) * sem)


def summarize(records: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per-policy means with 95% confidence half-widths, in first-seen policy order."""
    rows = []
    for policy in dict.fromkeys(r["policy"] for r in records):
        mine = [r for r in records if r["policy"] == policy]
        row: dict[str, Any] = {"policy": policy, "episodes": len(mine)}
        row["success_rate"] = sum(bool(r["success"]) for r in mine) / len(mine)
        for key, _, how in _SUMMARY:
            values = []
            for r in mine:
                v = r.get(key)  # records written before a column was added lack it
                if v is None or (isinstance(v, list) and not v):
                    continue
                if isinstance(v, list):
                    values.append(float(sum(v)) if how == "sum" else float(sum(v)) / len(v))
                else:
                    values.append(float(v))
            row[key], row[f"{key}_ci95"] = _mean_ci(values)
        rows.append(row)
    return rows


def summary_markdown(rows: Sequence[dict[str, Any]]) -> str:
    """The summary as a Markdown table (mean ± 95% CI half-width)."""
    headers = ["policy", "episodes", "success"] + [h for _, h, _ in _SUMMARY]
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    for row in rows:
        cells = [row["policy"], str(row["episodes"]), f"{100 * row['success_rate']:.0f}%"]
        for key, _, _ in _SUMMARY:
            mean, ci = row[key], row[f"{key}_ci95"]
            cells.append("-" if math.isnan(mean) else f"{mean:.1f} ± {ci:.1f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write_outputs(records: Sequence[dict[str, Any]], rows: Sequence[dict[str, Any]], out: str | Path) -> list[Path]:
    """Write ``results.json`` (every record), ``summary.csv`` and ``summary.md`` into ``out``.

    Each file is written whole to a temporary file beside it and renamed
    (:func:`~auv_capture_env.core.files.atomic_path`): a failure leaves the
    previous file, never a part of one.

    Returns:
        The written paths.

    Raises:
        OSError: A file could not be written (nothing partial is left).
    """
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    table = io.StringIO(newline="")
    writer = csv.DictWriter(table, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    return [
        write_text_atomic(folder / "results.json", json.dumps(list(records), indent=1)),
        write_text_atomic(folder / "summary.csv", table.getvalue()),
        write_text_atomic(folder / "summary.md", summary_markdown(rows) + "\n"),
    ]


def _file_stem(policy: str) -> str:
    """``policy`` as a file-name part: ``rllib:runs/x/final`` -> ``rllib_runs_x_final`` (names stay as they are)."""
    return re.sub(r"[^A-Za-z0-9_.+-]+", "_", policy).strip("_") or "policy"


def _side_by_side(paths: Sequence[Path], out: Path) -> Path:
    """Paste same-height PNGs left to right into one PNG."""
    import imageio.v3 as iio

    images = [iio.imread(p)[..., :3] for p in paths]
    height = max(im.shape[0] for im in images)
    padded = [np.pad(im, ((0, height - im.shape[0]), (0, 0), (0, 0)), constant_values=255) for im in images]
    with atomic_path(out) as partial:
        iio.imwrite(partial, np.concatenate(padded, axis=1))
    return out


def write_figures(
    records: Sequence[dict[str, Any]],
    scenario: str,
    policies: Sequence[str],
    seed: int,
    out: str | Path,
    overrides: Mapping[str, Any] | None = None,
) -> list[Path]:
    """Figures of a comparison: box plots, each policy's trajectories and speeds on one seed.

    Writes ``boxplots.png`` (path length and turns per policy over all
    episodes), ``trajectories_<policy>.png`` (seed ``seed``, Fig. 16-18 style;
    characters other than letters, digits and ``_.+-`` of the name become ``_``)
    and all of them side by side in ``trajectories.png``, and ``speed.png`` (water-relative speed of every AUV over time on that
    seed, one panel per policy: the paper's Fig. 19 criterion). ``overrides``
    are the config sections the episodes ran with (see :func:`compare_policies`).

    Returns:
        The written paths.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from auv_capture_env import auv_capture_v1
    from auv_capture_env.policies import make_policy
    from auv_capture_env.render.video import save_trajectory_plot
    from auv_capture_env.rollout import run_episode

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    written = []

    fig = Figure(figsize=(10, 4), dpi=100)
    FigureCanvasAgg(fig)
    for k, (key, label) in enumerate((("path_length_total", "path length (sum over AUVs)"), ("turns", "turns"))):
        ax = fig.add_subplot(1, 2, k + 1)
        data = [
            [float(sum(r[key])) if isinstance(r[key], list) else float(r[key]) for r in records if r["policy"] == p]
            for p in policies
        ]
        ax.boxplot(data, tick_labels=list(policies))
        ax.set_title(label)
        ax.grid(alpha=0.3)
    fig.suptitle(f"{scenario}: {len(records) // max(len(policies), 1)} seeds per policy")
    fig.tight_layout()
    path = folder / "boxplots.png"
    with atomic_path(path) as partial:
        fig.savefig(partial)
    written.append(path)

    speed_fig = Figure(figsize=(10, 2.6 * len(policies)), dpi=100)
    FigureCanvasAgg(speed_fig)
    for k, policy in enumerate(policies):
        env = auv_capture_v1.parallel_env(scenario=scenario, **(overrides or {}))
        result = run_episode(env, make_policy(policy), seed=seed, keep_states=True)
        states = result["states"]
        path = folder / f"trajectories_{_file_stem(policy)}.png"
        save_trajectory_plot(states, env.config, path, title=f"{scenario} / {policy}, seed {seed}")
        written.append(path)
        speeds = np.array([s.auvs.speed[0] for s in states])  # (T + 1, N)
        ax = speed_fig.add_subplot(len(policies), 1, k + 1)
        for i in range(speeds.shape[1]):
            ax.plot(speeds[:, i], label=agent_name(i))
        ax.set_ylabel("speed")
        ax.set_title(policy, fontsize=9)
        ax.grid(alpha=0.3)
        env.close()
    stems = [folder / f"trajectories_{_file_stem(p)}.png" for p in policies]
    written.append(_side_by_side(stems, folder / "trajectories.png"))
    speed_fig.axes[-1].set_xlabel("step")
    speed_fig.axes[0].legend(fontsize=7, ncol=4)
    speed_fig.tight_layout()
    path = folder / "speed.png"
    with atomic_path(path) as partial:
        speed_fig.savefig(partial)
    written.append(path)
    return written
