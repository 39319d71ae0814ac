"""The generalization protocol and its scorecard: the engine of ``auv-capture benchmark``.

The protocol, as Procgen keeps training and test levels apart and rliable
aggregates scores (Agarwal et al., 2021), is a fixed list of :data:`TASKS`:

* **in distribution**: each training family's members on test seeds
  (``easy_family``, ``medium_family``, see :mod:`auv_capture_env.scenarios.families`),
  and the two single scenarios the specialists train on (``random_easy``,
  ``random_medium``);
* **out of distribution**: conditions outside every training range: a
  current of 3-4 (``ood_strong_current``, training draws up to 2.5), more
  and faster obstacles (``ood_crowded``), patrols aimed across the legs
  (``random_crossing``: a patrol pattern no family draws) and the paper's
  hand-placed layout under its current (``paper_static_current``).

Seeds: every task's episodes use the test seeds :data:`TEST_SEED_START` ..
``+ episodes - 1`` (at most :data:`MAX_EPISODES`). Training never sees them:
a run draws its members from its own generator, and the recipes pick their
shipped seed on the evaluation seeds 5000-5099 (:data:`SELECTION_SEEDS`);
the held-out seeds of the training notes are 6000-6099.

Scores: a policy's score on a task is its success rate. A *run* is one of
the policy's files (``LABEL=POLICY+POLICY+...``: e.g. the three training
seeds of a recipe) on one block of the test seeds (``blocks`` blocks of
``episodes / blocks`` seeds), so the intervals cover both the training seeds
and the sampling of the test worlds. rliable computes, with stratified
bootstrap 95% intervals: per-task success, the IQM, mean and optimality gap
(to a success of 1) over each split's tasks, the probability of improvement
of the first policy of ``--policies`` over each other one, and performance
profiles (the fraction of run-task scores above each success level).

Records stream to ``OUT/records.jsonl`` as episodes finish (one per
policy, task and seed, with :func:`~auv_capture_env.compare.episode_record`'s
fields); running the same command again skips the episodes already there.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from auv_capture_env.core.files import Journal, JournalError, atomic_path, read_journal, write_text_atomic

__all__ = [
    "MAX_EPISODES",
    "SELECTION_SEEDS",
    "TASKS",
    "TEST_SEED_START",
    "BenchmarkError",
    "PolicyEntry",
    "Task",
    "parse_policies",
    "require_rliable",
    "run_benchmark",
    "scorecard",
    "scorecard_markdown",
    "write_figure",
]

TEST_SEED_START = 7000
MAX_EPISODES = 1000
SELECTION_SEEDS = (5000, 5099)
SPLITS = ("in-distribution", "out-of-distribution")
POI_REPS = 500
"""Bootstrap resamples of the probabilities of improvement (rliable's takes about 12 ms a resample for 15 runs x 8 tasks)."""


class BenchmarkError(ValueError):
    """Bad benchmark input (policies, counts, an output folder of another protocol, a missing extra)."""


@dataclass(frozen=True)
class Task:
    """One row of the scorecard: a family's members or a scenario, on the test seeds."""

    name: str
    kind: str  # "family" or "scenario"
    split: str  # "in-distribution" or "out-of-distribution"
    description: str


TASKS: tuple[Task, ...] = (
    Task("easy_family", "family", "in-distribution", "random_easy, randomized per episode (a training family)"),
    Task("medium_family", "family", "in-distribution", "random_medium, randomized per episode (a training family)"),
    Task("random_easy", "scenario", "in-distribution", "the easy specialists' training scenario"),
    Task("random_medium", "scenario", "in-distribution", "the medium specialists' training scenario"),
    Task("ood_strong_current", "family", "out-of-distribution", "random_medium, current 3-4 in any direction"),
    Task("ood_crowded", "family", "out-of-distribution", "random_medium, 28-34 static, 7-8 fast moving"),
    Task("random_crossing", "scenario", "out-of-distribution", "patrols aimed across the legs (no family draws them)"),
    Task("paper_static_current", "scenario", "out-of-distribution", "the paper's layout under its current"),
)


@dataclass(frozen=True)
class PolicyEntry:
    """A scorecard column: a label and the policy names whose runs it pools (e.g. one per training seed)."""

    label: str
    members: tuple[str, ...]


def parse_policies(spec: str) -> list[PolicyEntry]:
    """``--policies``: comma-separated ``NAME`` or ``LABEL=NAME+NAME+...`` entries.

    Raises:
        BenchmarkError: An empty entry, an unknown policy name, or a label used twice.
    """
    from auv_capture_env.policies.base import is_policy_name, policy_names

    entries: list[PolicyEntry] = []
    for item in (s.strip() for s in spec.split(",")):
        if not item:
            raise BenchmarkError(f"--policies {spec!r}: an empty entry")
        label, sep, rest = item.partition("=")
        members = tuple(m.strip() for m in (rest if sep else item).split("+"))
        label = label.strip() if sep else item
        bad = [m for m in members if not m or not is_policy_name(m)]
        if not label or bad:
            raise BenchmarkError(
                f"--policies: unknown policy {bad or [item]} in {item!r}; known: {sorted(policy_names())}"
            )
        entries.append(PolicyEntry(label, members))
    labels = [e.label for e in entries]
    if len(set(labels)) != len(labels):
        raise BenchmarkError(f"--policies: a label is used twice in {labels}")
    return entries


def _config(task: Task, seed: int) -> Any:
    from auv_capture_env.scenarios import load_scenario
    from auv_capture_env.scenarios.families import episode_config, load_family

    return episode_config(load_family(task.name), seed) if task.kind == "family" else load_scenario(task.name)


def _episode(job: tuple[str, str, int]) -> dict[str, Any]:
    """One episode: ``(policy, task name, seed)`` -> its record."""
    from auv_capture_env import auv_capture_v1
    from auv_capture_env.compare import episode_record
    from auv_capture_env.policies import make_policy
    from auv_capture_env.rollout import run_episode

    policy, task_name, seed = job
    task = next(t for t in TASKS if t.name == task_name)
    env = auv_capture_v1.parallel_env(config=_config(task, seed))
    try:
        record = episode_record(run_episode(env, make_policy(policy), seed=seed), task.name, policy)
    finally:
        env.close()
    record["task"] = task.name
    return record


def _protocol(episodes: int, blocks: int) -> dict[str, Any]:
    return {
        "tasks": [asdict(t) for t in TASKS],
        "episodes": episodes,
        "blocks": blocks,
        "test_seeds": [TEST_SEED_START, TEST_SEED_START + episodes - 1],
        "selection_seeds": list(SELECTION_SEEDS),
    }


def run_benchmark(
    policies: Sequence[PolicyEntry],
    out: str | Path,
    episodes: int = 100,
    blocks: int = 5,
    workers: int = 1,
    progress: Callable[[int], None] | None = None,
) -> list[dict[str, Any]]:
    """Run every member of every entry on every task's test seeds; the records (old and new).

    Episodes already in ``OUT/records.jsonl`` (of the same protocol, ``OUT/protocol.json``)
    are not run again; each new one is appended as it finishes.

    Raises:
        BenchmarkError: Bad counts, or ``out`` holds records of another protocol or episode count.
    """
    if not 1 <= episodes <= MAX_EPISODES:
        raise BenchmarkError(f"episodes must be in 1..{MAX_EPISODES}, got {episodes}")
    if blocks < 1 or episodes % blocks:
        raise BenchmarkError(f"blocks must divide the episodes ({episodes}) into equal blocks, got {blocks}")
    if workers < 1:
        raise BenchmarkError(f"workers must be at least 1, got {workers}")
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    protocol = _protocol(episodes, blocks)
    header = folder / "protocol.json"
    if header.is_file() and json.loads(header.read_text(encoding="utf-8")) != protocol:
        raise BenchmarkError(
            f"{folder} holds the records of another protocol or --episodes/--blocks; use another --out"
        )
    write_text_atomic(header, json.dumps(protocol, indent=1) + "\n")
    journal = folder / "records.jsonl"
    try:
        old = read_journal(journal)
    except JournalError as exc:
        raise BenchmarkError(f"{exc}; use another --out") from None
    records = old.records
    done = {(r["policy"], r["task"], int(r["seed"])) for r in records}
    seeds = range(TEST_SEED_START, TEST_SEED_START + episodes)
    members = list(dict.fromkeys(m for e in policies for m in e.members))
    jobs = [(m, t.name, s) for m in members for t in TASKS for s in seeds if (m, t.name, s) not in done]
    from auv_capture_env.compare import run_local
    from auv_capture_env.policies.pretrained import reading_once

    # compare's runner: each weight file read once, workers that die with this process, a bounded window of jobs;
    # a line cut short by an interruption is cut off the journal, and its episode runs again.
    with reading_once(members) as weight_files, Journal(journal, keep=old.size) as f:
        for record, _ in run_local(jobs, min(workers, max(len(jobs), 1)), weight_files, run=_episode):
            f.append(record)
            records.append(record)
            if progress is not None:
                progress(1)
    return records


def require_rliable() -> tuple[Any, Any]:
    """The ``library`` and ``metrics`` modules of rliable.

    Raises:
        BenchmarkError: rliable is not installed (saying how to install it).
    """
    try:
        from rliable import library, metrics
    except ImportError as exc:
        raise BenchmarkError(
            f"the scorecard needs rliable ({exc}): pip install 'auv-capture-env[benchmark]' "
            "(rliable 1.2.0 with arch<8 and pandas<3, best in a venv of its own)"
        ) from None
    return library, metrics


def _seeded_bootstraps(library: Any) -> tuple[type, type]:
    """The stratified bootstraps of rliable, drawing from the generator they are given.

    rliable 1.2.0 hands its ``random_state`` to arch but draws the resampled
    runs with the global ``np.random.choice``, so its intervals change from
    one call to the next; these subclasses draw them from arch's generator
    (the ``seed=`` passed in) instead, and are otherwise rliable's.
    """

    class Seeded(library.StratifiedBootstrap):  # type: ignore[misc, name-defined]
        def update_indices(self) -> tuple[np.ndarray, ...]:
            indices = self._generator.choice(self._num_items, self._args_shape, replace=True)
            return (indices, *self._strata_indices)

    class SeededIndependent(library.StratifiedIndependentBootstrap):  # type: ignore[misc, name-defined]
        def _get_indices(
            self, num_runs: int, array_shape: tuple[int, ...], strata_indices: list[np.ndarray]
        ) -> tuple[np.ndarray, ...]:
            return (self._generator.choice(num_runs, array_shape, replace=True), *strata_indices)

    return Seeded, SeededIndependent


def score_matrices(
    records: Sequence[dict[str, Any]], policies: Sequence[PolicyEntry], episodes: int, blocks: int
) -> dict[str, np.ndarray]:
    """Per entry, the ``(runs, tasks)`` success rates: a run is one member on one block of test seeds.

    Raises:
        BenchmarkError: Some episode of an entry is missing from ``records``.
    """
    size = episodes // blocks
    success = {(r["policy"], r["task"], int(r["seed"])): bool(r["success"]) for r in records}
    out = {}
    for entry in policies:
        rows = []
        for member in entry.members:
            for k in range(blocks):
                row = []
                for task in TASKS:
                    block = range(TEST_SEED_START + k * size, TEST_SEED_START + (k + 1) * size)
                    missing = [s for s in block if (member, task.name, s) not in success]
                    if missing:
                        raise BenchmarkError(
                            f"{member} on {task.name}: {len(missing)} episodes missing, e.g. seed {missing[0]}"
                        )
                    row.append(sum(success[(member, task.name, s)] for s in block) / size)
                rows.append(row)
        out[entry.label] = np.asarray(rows, dtype=np.float64)
    return out


def scorecard(
    records: Sequence[dict[str, Any]],
    policies: Sequence[PolicyEntry],
    episodes: int,
    blocks: int,
    reps: int = 2000,
    seed: int = 0,
) -> dict[str, Any]:
    """The scorecard: per-task success and the aggregates with stratified-bootstrap 95% intervals (rliable).

    Raises:
        BenchmarkError: rliable is not installed, or episodes are missing.
    """
    library, metrics = require_rliable()
    scores = score_matrices(records, policies, episodes, blocks)
    seeded, seeded_independent = _seeded_bootstraps(library)
    generator = np.random.default_rng(seed)

    def estimate(score_dict: dict[str, Any], func: Callable[..., np.ndarray], n: int = reps) -> tuple[dict, dict]:
        """The body of rliable's ``get_interval_estimates`` (percentile, 95%) on this call's generator."""
        point, interval = {}, {}
        for key, x in score_dict.items():
            bs = seeded_independent(*x, seed=generator) if isinstance(x, tuple) else seeded(x, seed=generator)
            point[key] = func(*x) if isinstance(x, tuple) else func(x)
            interval[key] = bs.conf_int(func, reps=n, size=0.95, method="percentile")
        return point, interval

    card: dict[str, Any] = {"protocol": _protocol(episodes, blocks), "reps": reps, "policies": {}}
    for entry in policies:
        card["policies"][entry.label] = {"members": list(entry.members), "tasks": {}, "aggregates": {}}
    point, interval = estimate(scores, lambda x: x.mean(axis=0))  # per task, runs resampled within each task
    for j, task in enumerate(TASKS):
        for label in scores:
            card["policies"][label]["tasks"][task.name] = [float(point[label][j]), *map(float, interval[label][:, j])]
    names = ("IQM", "mean", "optimality_gap")

    def aggregates(x: np.ndarray) -> np.ndarray:
        return np.array([metrics.aggregate_iqm(x), metrics.aggregate_mean(x), metrics.aggregate_optimality_gap(x, 1.0)])

    splits = {split: [j for j, t in enumerate(TASKS) if t.split == split] for split in SPLITS}
    splits["all"] = list(range(len(TASKS)))
    for split, cols in splits.items():
        point, interval = estimate({label: m[:, cols] for label, m in scores.items()}, aggregates)
        for label in scores:
            card["policies"][label]["aggregates"][split] = {
                name: [float(point[label][i]), float(interval[label][0, i]), float(interval[label][1, i])]
                for i, name in enumerate(names)
            }
    labels = list(scores)
    # The first policy against each other one: P(b > a) is 1 - P(a > b) (ties count one half), interval mirrored.
    pairs = {f"{labels[0]} > {b}": (scores[labels[0]], scores[b]) for b in labels[1:]}
    card["probability_of_improvement"] = {}
    card["probability_of_improvement_reps"] = poi_reps = min(reps, POI_REPS)
    if pairs:
        for split, cols in splits.items():
            sub = {k: (x[:, cols], y[:, cols]) for k, (x, y) in pairs.items()}
            point, interval = estimate(sub, metrics.probability_of_improvement, poi_reps)
            card["probability_of_improvement"][split] = {
                k: [float(np.ravel(point[k])[0]), *map(float, np.ravel(interval[k]))] for k in sub
            }
    # rliable's score-distribution profile (the fraction of run-task scores above tau), through its seeded
    # stratified bootstrap (create_performance_profile takes no generator).
    taus = np.linspace(0.0, 1.0, 21)
    point, interval = estimate(scores, lambda x: np.array([np.mean(x > tau) for tau in taus]))
    card["performance_profile"] = {
        "tau": taus.tolist(),
        **{label: {"fraction": point[label].tolist(), "ci": np.asarray(interval[label]).tolist()} for label in labels},
    }
    return card


def _cell(v: Sequence[float], scale: float = 100.0) -> str:
    return f"{scale * v[0]:.0f} [{scale * v[1]:.0f}, {scale * v[2]:.0f}]"


def scorecard_markdown(card: dict[str, Any]) -> str:
    """The scorecard as Markdown: per-task success, the aggregates, the probabilities of improvement (in %)."""
    labels = list(card["policies"])
    split_of = {t["name"]: t["split"] for t in card["protocol"]["tasks"]}
    lines = [
        f"Success in % with stratified-bootstrap 95% intervals ({card['protocol']['episodes']} test episodes per task, "
        f"seeds {card['protocol']['test_seeds'][0]}-{card['protocol']['test_seeds'][1]}).",
        "",
        "| task | split | " + " | ".join(labels) + " |",
        "|---|---|" + "---|" * len(labels),
    ]
    for task, split in split_of.items():
        lines.append(
            f"| {task} | {split} | " + " | ".join(_cell(card["policies"][p]["tasks"][task]) for p in labels) + " |"
        )
    lines += ["", "| aggregate | split | " + " | ".join(labels) + " |", "|---|---|" + "---|" * len(labels)]
    for split in (*SPLITS, "all"):
        for name in ("IQM", "mean", "optimality_gap"):
            cells = [_cell(card["policies"][p]["aggregates"][split][name]) for p in labels]
            lines.append(f"| {name} | {split} | " + " | ".join(cells) + " |")
    if card["probability_of_improvement"]:
        lines += ["", "| probability of improvement | " + " | ".join((*SPLITS, "all")) + " |", "|---|" + "---|" * 3]
        for pair in card["probability_of_improvement"]["all"]:
            cells = [_cell(card["probability_of_improvement"][s][pair]) for s in (*SPLITS, "all")]
            lines.append(f"| {pair} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_figure(card: dict[str, Any], path: str | Path) -> Path:
    """The aggregates with their intervals and the performance profiles, as one figure (matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = list(card["policies"])
    names = ("IQM", "mean", "optimality_gap")
    fig = plt.figure(figsize=(15, 0.55 * len(labels) + 3.2))
    grid = fig.add_gridspec(1, 5, width_ratios=(1, 1, 1, 0.15, 1.6))
    axes = [fig.add_subplot(grid[0, k]) for k in range(3)]
    for k, (ax, name) in enumerate(zip(axes, names, strict=True)):
        for s, split in enumerate((*SPLITS, "all")):
            for i, label in enumerate(labels):
                v, lo, hi = card["policies"][label]["aggregates"][split][name]
                y = i + (s - 1) * 0.25
                ax.errorbar(v, y, xerr=[[v - lo], [hi - v]], fmt="o", color=f"C{s}", label=split if i == 0 else None)
        ax.set_yticks(range(len(labels)), labels if k == 0 else [])  # the policies named once, on the left
        ax.set_ylim(-0.6, len(labels) - 0.4)
        ax.set_xlim(-0.02, 1.02)
        ax.grid(axis="x", alpha=0.3)
        ax.set_title(name.replace("_", " "))
    axes[1].legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3, frameon=False)
    profile_ax = fig.add_subplot(grid[0, 4])
    profile = card["performance_profile"]
    for i, label in enumerate(labels):
        fraction, ci = np.asarray(profile[label]["fraction"]), np.asarray(profile[label]["ci"])
        profile_ax.plot(profile["tau"], fraction, color=f"C{i}", label=label)
        if ci.shape == (2, len(fraction)):
            profile_ax.fill_between(profile["tau"], ci[0], ci[1], color=f"C{i}", alpha=0.2)
    profile_ax.set_xlabel("success rate tau")
    profile_ax.set_ylabel("fraction of runs above tau")
    profile_ax.set_title("performance profile, all tasks")
    profile_ax.set_ylim(-0.02, 1.02)
    profile_ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    fig.tight_layout()
    out = Path(path)
    try:
        with atomic_path(out) as partial:
            fig.savefig(partial, dpi=100)
    finally:
        plt.close(fig)
    return out
