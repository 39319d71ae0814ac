"""The ``auv-capture`` command line: run policies, list them, show the resolved config.

Usage::

    auv-capture run [--scenario NAME|FILE.yaml] [--policy greedy] [--seed 0] [--episodes 1]
                    [--set KEY=VALUE ...] [--render PATH.gif|.mp4] [--plot PATH.png] [--json [PATH]]
    auv-capture compare [--scenario NAME] [--set KEY=VALUE ...] [--policies greedy,apf,astar] [--seeds 20] [--seed 0]
                        [--workers 1 | --backend ray [--address ADDR]] [--out DIR]
    auv-capture benchmark --policies bnwn,pretrained:ippo_generalist --out DIR [--episodes 100] [--blocks 5]
                          [--workers 1] [--reps 2000] [--no-figure]
    auv-capture scenarios
    auv-capture policies [--metadata pretrained:NAME|npz:PATH]
    auv-capture config [--scenario NAME|FILE.yaml] [--set KEY=VALUE ...]
    auv-capture --version

Episode ``k`` of a run uses seed ``seed + k``. ``--render`` writes the first
episode as a video, ``--plot`` its final state with the trajectories as a
PNG; both keep a bounded history (at most 400 frames and 5000 states: an
episode longer than that is filmed and traced every k-th step). ``--json`` prints one JSON record per episode (or writes them to PATH as
JSON lines) with the keys ``scenario``, ``policy``, ``seed``, ``success``,
``steps``, ``capture_time``, ``collisions``, ``path_length``, ``turns`` and
``energy`` (the last three are lists, one value per AUV), and more.

``--set`` takes a dotted key and a value read as YAML, so numbers, booleans,
``null`` and lists work: ``--set auv.count=6 --set current.kind=none
--set auv.starts='[[20, 20, 0.8], ...]'``. ``--scenario`` (alias ``--config``)
takes a shipped scenario name (``auv-capture scenarios`` lists them) or a YAML
file (read by :func:`auv_capture_env.scenarios.load_scenario`); ``--set``
wins over ``--scenario``, which wins over the defaults. Errors print one line to stderr and exit with
status 2 (a failed write too); Ctrl-C exits with status 130.

Output files are complete or absent: results, tables and pictures are
written to a temporary file beside their name and renamed when whole;
journals (``compare --out``'s ``results.jsonl``, ``run --json PATH``) grow
one whole record per write, so a killed run keeps what it finished.
``compare --out DIR`` resumes when ``DIR/results.jsonl`` is the journal of
the same comparison (same resolved config, policies, seeds and weight
files): the episodes it holds are not run again, and ``results.json`` comes
out byte for byte as an uninterrupted run's, apart from the wall-clock
fields each record names (``wall_clock_fields``). ``--fresh`` starts over.

Torch is never imported; matplotlib and imageio only when a picture is written.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import json
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from auv_capture_env import __version__, auv_capture_v1
from auv_capture_env.compare import (
    MAX_SEEDS,
    MAX_WORKERS,
    CompareError,
    compare_policies,
    episode_record,
    summarize,
    summary_markdown,
    write_figures,
    write_outputs,
)
from auv_capture_env.core.config import config_to_dict
from auv_capture_env.core.files import Journal, JournalError, read_journal, write_text_atomic
from auv_capture_env.core.obstacles import LayoutError
from auv_capture_env.core.params import ConfigError, EnvConfig
from auv_capture_env.env.actions import InvalidActionError
from auv_capture_env.env.contract import MAX_SEED, resolve_config
from auv_capture_env.env.observations import observation_layout
from auv_capture_env.policies import make_policy, policy_names
from auv_capture_env.policies.base import is_policy_name, policy_prefixes
from auv_capture_env.policies.pretrained import policy_file, reading_once, session_weights
from auv_capture_env.rollout import run_episode
from auv_capture_env.scenarios import ScenarioError, list_scenarios
from auv_capture_env.scenarios.yaml_io import YAMLInputError, one_line, parse_set_items

__all__ = ["CLIError", "main", "parse_overrides"]

PROG = "auv-capture"

# Columns of the per-episode table: (metric key, header, format of a value).
_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("seed", "seed", "{:d}"),
    ("success", "success", "{}"),
    ("steps", "steps", "{:d}"),
    ("capture_time", "capture", "{:d}"),
    ("path_length", "path length per AUV", "{:.1f}"),
    ("turns", "turns per AUV", "{:d}"),
    ("energy_total", "energy", "{:.0f}"),
    ("collisions", "collisions", "{:d}"),
)


MAX_KEPT_FRAMES = 400
"""Most frames ``--render`` keeps (about 1.6 MB each): a longer episode is filmed every k-th step."""
MAX_KEPT_STATES = 5000
"""Most world states ``--plot`` keeps for the trajectories: a longer episode is drawn every k-th step."""


class CLIError(Exception):
    """A user error: printed as one ``auv-capture: error: ...`` line, exit status 2."""


# --------------------------------------------------------------------------- #
# Configuration from the command line                                           #
# --------------------------------------------------------------------------- #


def parse_overrides(items: Sequence[str]) -> dict[str, Any]:
    """Nested dict from ``KEY=VALUE`` items with dotted keys.

    Args:
        items: Strings such as ``"auv.count=6"``; the value is read with
            YAML as plain data (``"6"`` is an int, ``"[1, 2]"`` a list,
            ``"none"`` the string ``"none"``, ``"null"`` is ``None``).

    Returns:
        ``{"auv": {"count": 6}}``-style nested mapping; a later item for the
        same key wins.

    Raises:
        CLIError: An item without ``=``, an empty key or key part, a value
            that is not valid YAML, or a key that is both a value and a
            section (``a=1`` and ``a.b=2``).

    Example:
        >>> parse_overrides(["auv.count=6", "max_steps=50", "current.kind=none"])
        {'auv': {'count': 6}, 'max_steps': 50, 'current': {'kind': 'none'}}
    """
    try:
        return parse_set_items(items)
    except YAMLInputError as exc:
        raise CLIError(str(exc)) from None


def config_from_args(args: argparse.Namespace) -> EnvConfig:
    """The validated config from ``--config`` (a scenario name or YAML file) and ``--set``.

    Resolved as the envs resolve theirs
    (:func:`~auv_capture_env.env.parallel_env.resolve_config`: the scenario,
    then the ``--set`` sections merged over it).

    Raises:
        CLIError: A bad scenario, file or ``--set`` item, or an invalid value
            (the message names the file, if any, and the dotted key).
    """
    return _resolve(args.scenario or None, parse_overrides(args.set))


def _resolve(scenario: str | None, overrides: dict[str, Any]) -> EnvConfig:
    """:func:`config_from_args` for a scenario and parsed ``--set`` sections."""
    try:
        return resolve_config(None, scenario, **overrides)
    except ScenarioError as exc:
        raise _scenario_error(exc) from None
    except ConfigError as exc:
        raise CLIError(f"invalid config: {exc}") from None


# --------------------------------------------------------------------------- #
# Subcommands                                                                   #
# --------------------------------------------------------------------------- #


def _check_output_path(path: str, option: str, suffixes: tuple[str, ...]) -> str:
    """The lower-case suffix of an output path, checked before any episode runs."""
    suffix = Path(path).suffix.lower()
    if suffix not in suffixes:
        raise CLIError(f"{option} must end in {' or '.join(suffixes)}, got {path!r}")
    if suffix == ".mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        raise CLIError("writing .mp4 needs imageio-ffmpeg: pip install imageio-ffmpeg (or write a .gif)")
    _check_writable_folder(Path(path).parent, option)
    return suffix


def _check_writable_folder(folder: Path, option: str, create: bool = False) -> None:
    """Refuse, before any episode runs, an output folder that does not exist (or cannot be made) or is read-only."""
    if create:
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise CLIError(f"{option}: cannot create folder {folder}: {exc.strerror or exc}") from None
    if not folder.is_dir():
        raise CLIError(f"{option}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise CLIError(f"{option}: folder {folder} is not writable")


def _format_cell(value: Any, fmt: str) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, list):
        return " ".join(fmt.format(v) for v in value)
    return fmt.format(value)


def format_table(results: Sequence[dict[str, Any]]) -> str:
    """The per-episode table, right-aligned columns under a header."""
    rows = [[header for _, header, _ in _COLUMNS]]
    rows += [[_format_cell(r.get(key), fmt) for key, _, fmt in _COLUMNS] for r in results]
    widths = [max(len(row[c]) for row in rows) for c in range(len(_COLUMNS))]
    lines = ["  ".join(cell.rjust(w) for cell, w in zip(row, widths, strict=True)) for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def format_summary(results: Sequence[dict[str, Any]]) -> str:
    """One line: success rate and mean path length over the episodes."""
    n = len(results)
    wins = sum(bool(r["success"]) for r in results)
    mean_path = math.fsum(r["path_length_total"] for r in results) / n
    return f"success rate {wins}/{n} ({100.0 * wins / n:.1f}%), mean total path length {mean_path:.1f}"


def _progress(total: int) -> Any:
    """A tqdm bar on stderr for more than one episode (``None`` when not wanted or tqdm is missing).

    Only on a terminal: redirected to a file or a pipe (a CI log, ``2>&1 |
    tee``), a bar's redraws would be mixed into the printed table. It is
    closed (and its line cleared) before the table is printed.
    """
    if total <= 1 or not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None
    return tqdm(total=total, unit="episode", file=sys.stderr, leave=False)


def _above(bar: Any) -> Any:
    """A context in which printed lines go above the bar (tqdm's external write mode), or none without a bar."""
    if bar is None:
        return contextlib.nullcontext()
    return bar.external_write_mode(file=sys.stderr)


def cmd_run(args: argparse.Namespace) -> int:
    """``auv-capture run``: episodes of one policy, as a table or JSON records."""
    if args.episodes > MAX_SEEDS:
        raise CLIError(f"--episodes: at most {MAX_SEEDS}, got {args.episodes}")
    _check_seed_range(args.seed, args.episodes, "--episodes")
    if not is_policy_name(args.policy):
        raise CLIError(f"unknown policy {args.policy!r}; available: {_available()}")
    config = config_from_args(args)
    if args.render:
        _check_output_path(args.render, "--render", (".gif", ".mp4"))
    if args.plot:
        _check_output_path(args.plot, "--plot", (".png",))
    json_out = None
    if args.json not in (None, "-"):
        _check_writable_folder(Path(args.json).parent, "--json")
        if Path(args.json).is_dir():
            raise CLIError(f"--json: {args.json} is a folder; give a file path")
    scenario = str(args.scenario or "default")
    policy = _make_policy(args.policy, config)
    if args.json not in (None, "-"):  # opened (and an old file emptied) only once the policy has loaded
        json_out = _open_journal(Path(args.json), "--json")
    env = auv_capture_v1.parallel_env(render_mode="rgb_array" if args.render else None, config=config)
    results: list[dict[str, Any]] = []
    bar = _progress(args.episodes)
    try:
        try:
            _run_episodes(args, env, policy, scenario, json_out, results, bar)
        except SystemError as exc:
            raise _interrupt_or(exc) from None
    except KeyboardInterrupt:
        where = f"; the {len(results)} finished episode(s) are in {args.json}" if json_out is not None else ""
        print(f"{PROG}: interrupted{where}", file=sys.stderr)
        return 130
    finally:
        if bar is not None:
            bar.close()
        if json_out is not None:
            json_out.close()
        env.close()
    if args.json != "-":
        print(f"scenario {scenario}, policy {args.policy}, {args.episodes} episode(s) from seed {args.seed}")
        print(format_table(results))
        print(format_summary(results))
        if json_out is not None:
            print(f"wrote {args.json} ({len(results)} records)")
    return 0


def _check_seed_range(first: int, count: int, option: str) -> None:
    """Refuse seeds ``first .. first + count - 1`` that pass the largest seed ``reset`` accepts."""
    if first + count - 1 > MAX_SEED:
        raise CLIError(f"--seed {first} with {option} {count}: the seeds must be at most 2**62 - 1 = {MAX_SEED}")


def _interrupt_or(exc: SystemError) -> BaseException:
    """The ``KeyboardInterrupt`` behind a ``SystemError`` (Ctrl-C during a compiled call makes one), else ``exc``."""
    context = exc.__context__ or exc.__cause__
    return context if isinstance(context, KeyboardInterrupt) else exc


def _open_journal(path: Path, option: str, keep: int = 0, header: dict[str, Any] | None = None) -> Journal:
    """:class:`~auv_capture_env.core.files.Journal`, with a failure to open it as a usage error."""
    try:
        return Journal(path, keep=keep, header=header)
    except OSError as exc:
        raise CLIError(f"{option}: cannot write {path}: {exc.strerror or exc}") from None


def _run_episodes(
    args: argparse.Namespace,
    env: Any,
    policy: Any,
    scenario: str,
    json_out: Journal | None,
    results: list[dict[str, Any]],
    bar: Any,
) -> None:
    """``run``'s episodes: each record printed or appended to the journal as soon as it is made."""
    # --render and --plot keep at most MAX_KEPT_FRAMES frames and MAX_KEPT_STATES states of the first episode.
    render_every = math.ceil((env.config.max_steps + 1) / MAX_KEPT_FRAMES) if args.render else 1
    plot_every = math.ceil((env.config.max_steps + 1) / MAX_KEPT_STATES) if args.plot else 1
    for k in range(args.episodes):
        first = k == 0
        metrics = run_episode(
            env,
            policy,
            seed=args.seed + k,
            render=bool(args.render) and first,
            keep_states=bool(args.plot) and first,
            keep_every=max(render_every, plot_every) if first else 1,
        )
        frames, states = metrics.pop("frames", None), metrics.pop("states", None)
        if first:
            with _above(bar):
                _write_pictures(args, env, frames, states, policy)
        record = episode_record(metrics, scenario, args.policy)
        if args.json == "-":
            with _above(bar):
                print(json.dumps(record), flush=True)
        elif json_out is not None:
            try:
                json_out.append(record)
            except OSError as exc:
                raise CLIError(
                    f"--json: cannot write {args.json}: {exc.strerror or exc} "
                    f"(it ends on the last whole record, {len(results)} of them)"
                ) from None
        results.append(record)
        if bar is not None:
            bar.update(1)


def _write_pictures(
    args: argparse.Namespace,
    env: Any,
    frames: Sequence[Any] | None,
    states: Sequence[Any] | None,
    policy: Any = None,
) -> None:
    """The first episode's video (``--render``) and final-state figure (``--plot``).

    A policy with ``figure_overlays()`` (``bnwn``) has its drawings added to
    the ``--plot`` figure, and one with ``grid_series()`` also gets
    ``<plot>_grid.png`` (its grid densities and steps over time).
    """
    from auv_capture_env.render import diagnostics, video

    try:
        if args.render and frames is not None:
            video.save_video(frames, args.render, fps=env.metadata["render_fps"])
            print(f"wrote {args.render} ({len(frames)} frames of seed {args.seed})", file=sys.stderr)
        if args.plot:
            title = f"{args.scenario or 'default'} / {args.policy}, seed {args.seed}"
            figure_overlays = getattr(policy, "figure_overlays", None)
            video.save_trajectory_plot(
                list(states or [env.world_state]),
                env.config,
                args.plot,
                overlays=figure_overlays() if figure_overlays is not None else None,
                title=title,
            )
            print(f"wrote {args.plot}", file=sys.stderr)
            grid_series = getattr(policy, "grid_series", None)
            if grid_series is not None:
                grid_path = Path(args.plot).with_name(Path(args.plot).stem + "_grid.png")
                diagnostics.save_grid_series_plot(grid_series(), grid_path, title=f"{title}: dynamic grid")
                print(f"wrote {grid_path}", file=sys.stderr)
    except (OSError, ImportError, ValueError) as exc:
        raise CLIError(f"cannot write picture: {exc}") from None


def _print_names(described: dict[str, str]) -> int:
    """Names and their one-line descriptions in two aligned columns."""
    width = max(len(n) for n in described)
    for name, description in described.items():
        print(f"{name.ljust(width)}  {description}")
    return 0


def _scenario_error(exc: ScenarioError) -> CLIError:
    return CLIError(f"scenario {one_line(str(exc))}")


def cmd_scenarios(args: argparse.Namespace) -> int:  # noqa: ARG001 - the subcommand takes no options
    """``auv-capture scenarios``: shipped scenario names and one-line descriptions."""
    return _print_names(list_scenarios())


def cmd_compare(args: argparse.Namespace) -> int:
    """``auv-capture compare``: every policy on the same seeded episodes, a table, files and figures.

    Runs in one weight-file session: each ``npz:``/``pretrained:`` file is read once, for the usage
    checks, the journal's identity and every episode alike.
    """
    with reading_once():
        return _compare(args)


def _check_compare_request(args: argparse.Namespace, policies: Sequence[str], config: EnvConfig) -> None:
    """``compare``'s options checked together, and each ``PREFIX:ARGUMENT`` policy loaded once, before any episode."""
    if args.backend != "ray" and args.address:
        raise CLIError("--address is for --backend ray")
    if args.backend == "ray" and args.workers > 1:
        raise CLIError("--workers is for --backend local; Ray runs as many episodes at once as it has CPUs")
    if args.backend == "ray" and importlib.util.find_spec("ray") is None:
        raise CLIError("--backend ray needs Ray: pip install 'auv-capture-env[ray]'")
    if args.seeds > MAX_SEEDS:
        raise CLIError(f"--seeds: at most {MAX_SEEDS} episodes per policy, got {args.seeds}")
    _check_seed_range(args.seed, args.seeds, "--seeds")
    if args.workers > MAX_WORKERS:
        raise CLIError(f"--workers: at most {MAX_WORKERS}, got {args.workers}")
    for p in policies:
        if ":" in p:  # a PREFIX:ARGUMENT policy (sb3:model.zip): load it once here so a bad file is a usage error
            _make_policy(p, config)


def _compare(args: argparse.Namespace) -> int:
    """:func:`cmd_compare` inside its session."""
    policies = [p.strip() for p in args.policies.split(",") if p.strip()]
    unknown = [p for p in policies if not is_policy_name(p)]
    if not policies or unknown:
        raise CLIError(f"unknown policies {unknown or [args.policies]}; available: {_available()}")
    scenario = args.scenario or "paper_default"
    overrides = parse_overrides(args.set)
    config = _resolve(scenario, overrides)
    _check_compare_request(args, policies, config)
    seeds = range(args.seed, args.seed + args.seeds)
    journal, done = _compare_journal(args, config, scenario, policies) if args.out else (None, {})
    bar = _progress(len(policies) * len(seeds))
    if bar is not None and done:
        bar.update(len(done))
    failures: list[dict[str, Any]] = []

    def finished(record: dict[str, Any]) -> None:
        if journal is not None:
            journal.append(record)
        if bar is not None:
            bar.update(1)

    try:
        try:
            records = compare_policies(
                scenario,
                policies,
                seeds,
                workers=args.workers,
                on_record=finished,
                backend=args.backend,
                address=args.address,
                overrides=overrides,
                done=done,
            )
        except SystemError as exc:
            raise _interrupt_or(exc) from None
    except CompareError as exc:  # some Ray tasks failed: report them, keep the others' results
        records, failures = exc.records, exc.failures
    except KeyboardInterrupt:
        if journal is not None:
            print(
                f"{PROG}: interrupted; the finished episodes are in {journal.path}: run the same command to resume",
                file=sys.stderr,
            )
        return 130
    except OSError as exc:
        if journal is None:
            raise
        raise CLIError(
            f"--out: cannot write {journal.path}: {exc.strerror or exc} (it ends on the last whole record; "
            "run the same command again to resume)"
        ) from None
    finally:
        if bar is not None:
            bar.close()
        if journal is not None:
            journal.close()
    for f in failures:
        print(f"{PROG}: episode failed: policy {f['policy']}, seed {f['seed']}: {f['error']}", file=sys.stderr)
    if not records:
        raise CLIError(f"all {len(failures)} episodes failed")
    rows = summarize(records)
    print(f"scenario {scenario}, seeds {seeds[0]}..{seeds[-1]} ({len(seeds)} per policy), mean ± 95% CI")
    print(summary_markdown(rows))
    if args.out:
        try:
            written = write_outputs(records, rows, args.out)
            if failures:  # the figures rerun each policy's first seed, which may be an episode that failed
                write_text_atomic(Path(args.out) / "failures.json", json.dumps(failures, indent=1))
                print(f"{PROG}: figures skipped because episodes failed", file=sys.stderr)
            elif not args.no_figures:
                written += write_figures(records, scenario, policies, seeds[0], args.out, overrides)
        except OSError as exc:
            raise CLIError(f"--out: cannot write into {args.out}: {exc.strerror or exc}") from None
        print(f"wrote {', '.join(str(p) for p in written)}", file=sys.stderr)
    return 1 if failures else 0


JOURNAL_KEY = "journal"
"""The key of a journal's header line (its value names the command)."""


def _compare_identity(config: EnvConfig, scenario: str, policies: Sequence[str], seeds: range) -> dict[str, Any]:
    """What makes two comparisons the same: the resolved config, the policies, the seeds and the weight files."""
    weights = {}
    for p in policies:
        path = policy_file(p)
        if path is not None:  # read in this run's session: the same bytes the episodes use
            weights[p] = session_weights(path).sha256
    identity = {
        JOURNAL_KEY: "auv-capture compare",
        "version": 1,
        "scenario": scenario,
        "config": config_to_dict(config),
        "policies": list(policies),
        "seeds": [seeds.start, len(seeds)],
        "weight_files": weights,
    }
    return dict(json.loads(json.dumps(identity)))  # as it reads back from the journal


def _compare_journal(
    args: argparse.Namespace, config: EnvConfig, scenario: str, policies: Sequence[str]
) -> tuple[Journal, dict[tuple[str, int], dict[str, Any]]]:
    """``--out``'s journal, continued when it is of the same comparison (and the episodes it holds), else new.

    Checked before any episode runs: the folder, the journal's lines (a
    truncated last line is skipped and reported; another bad line is an
    error), and whether it can be written.
    """
    folder = Path(args.out)
    _check_writable_folder(folder, "--out", create=True)
    path = folder / "results.jsonl"
    header = _compare_identity(config, scenario, policies, range(args.seed, args.seed + args.seeds))
    try:
        old = read_journal(path, header_key=JOURNAL_KEY) if not args.fresh else None
    except (JournalError, OSError) as exc:
        raise CLIError(f"--out: {exc}; move it away or pass --fresh to start over") from None
    if old is not None and old.header == header:
        done = {(r["policy"], int(r["seed"])): r for r in old.records}
        skipped = " (a truncated last record was skipped and runs again)" if old.truncated else ""
        print(f"{PROG}: resuming: {len(done)} finished episode(s) in {path}{skipped}", file=sys.stderr)
        return _open_journal(path, "--out", keep=old.size), done
    if old is not None and (old.header is not None or old.records):
        print(f"{PROG}: {path} is the journal of another comparison: starting over", file=sys.stderr)
    return _open_journal(path, "--out", header=header), {}


def cmd_benchmark(args: argparse.Namespace) -> int:
    """``auv-capture benchmark``: the generalization protocol, scored with rliable (:mod:`auv_capture_env.benchmark`)."""
    from auv_capture_env import benchmark

    try:
        entries = benchmark.parse_policies(args.policies)
        benchmark.require_rliable()  # a missing extra is an error before any episode runs
        _check_writable_folder(Path(args.out), "--out", create=True)
        total = len({m for e in entries for m in e.members}) * len(benchmark.TASKS) * args.episodes
        bar = _progress(total)
        try:
            records = benchmark.run_benchmark(
                entries,
                args.out,
                episodes=args.episodes,
                blocks=args.blocks,
                workers=args.workers,
                progress=None if bar is None else bar.update,
            )
        finally:
            if bar is not None:
                bar.close()
        card = benchmark.scorecard(records, entries, args.episodes, args.blocks, reps=args.reps)
    except benchmark.BenchmarkError as exc:
        raise CLIError(str(exc)) from None
    except KeyboardInterrupt:
        print(
            f"{PROG}: interrupted; the finished episodes are in {args.out}: run the same command to resume",
            file=sys.stderr,
        )
        return 130
    except OSError as exc:
        raise CLIError(f"--out: cannot write into {args.out}: {exc.strerror or exc}") from None
    out = Path(args.out)
    markdown = benchmark.scorecard_markdown(card)
    try:
        written = [
            out / "records.jsonl",
            write_text_atomic(out / "scorecard.json", json.dumps(card, indent=1) + "\n"),
            write_text_atomic(out / "scorecard.md", markdown),
        ]
        if not args.no_figure:
            written.append(benchmark.write_figure(card, out / "scorecard.png"))
    except OSError as exc:
        raise CLIError(f"--out: cannot write into {args.out}: {exc.strerror or exc}") from None
    print(markdown)
    print(f"wrote {', '.join(str(p) for p in written)}", file=sys.stderr)
    return 0


def cmd_policies(args: argparse.Namespace) -> int:
    """``auv-capture policies``: registered policy names and prefixes, with descriptions.

    With ``--metadata pretrained:NAME`` (or ``npz:PATH``): the weight file's
    metadata as JSON (training scenario and overrides, recipe, seed, commit,
    evaluation) and the config fields that fix its observation spec.
    """
    if args.metadata is None:
        return _print_names({**policy_names(), **{f"{p}:ARG": d for p, d in policy_prefixes().items()}})
    from auv_capture_env.policies.pretrained import PRETRAINED_DIR, load_weights

    kind, _, ref = args.metadata.partition(":")
    if kind not in ("pretrained", "npz") or not ref:
        raise CLIError(f"--metadata takes pretrained:NAME or npz:PATH, got {args.metadata!r}")
    path = PRETRAINED_DIR / f"{ref}.npz" if kind == "pretrained" else Path(ref)
    try:
        weights = load_weights(path)
    except (OSError, ValueError) as exc:
        raise CLIError(f"--metadata {args.metadata}: {' '.join(str(exc).split())}") from None
    print(json.dumps({"metadata": weights.metadata, "spec": weights.config}, indent=1, sort_keys=True))
    return 0


def _available() -> str:
    """The registered policy names and prefixes, for error messages."""
    return ", ".join([*policy_names(), *(f"{p}:..." for p in policy_prefixes())])


def _make_policy(name: str, config: EnvConfig) -> Any:
    """:func:`make_policy`, with a failure to build it as a usage error.

    A ``PREFIX:ARGUMENT`` policy (``sb3:model.zip``) is also reset once with
    ``config``, so that a missing file, a missing extra or a model trained on
    other spaces is reported before any episode runs.
    """
    try:
        policy = make_policy(name)
        if ":" in name:
            policy.reset(config, np.random.default_rng(0))
            check_spec = getattr(policy, "check_observation_spec", None)
            if check_spec is not None:
                check_spec(observation_layout(config))
    except (ValueError, OSError, ImportError) as exc:
        raise CLIError(f"policy {name!r}: {' '.join(str(exc).split())}") from None
    return policy


def cmd_config(args: argparse.Namespace) -> int:
    """``auv-capture config``: the full resolved config as YAML."""
    config = config_from_args(args)
    sys.stdout.write(yaml.safe_dump(config_to_dict(config), sort_keys=False))
    return 0


# --------------------------------------------------------------------------- #
# Entry point                                                                   #
# --------------------------------------------------------------------------- #


def _non_negative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {value}")
    return value


def _positive_int(text: str) -> int:
    value = _non_negative_int(text)
    if value == 0:
        raise argparse.ArgumentTypeError("expected a positive integer, got 0")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``auv-capture``."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Multi-AUV cooperative target capture benchmark (auv_capture_v1).",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    set_opts = argparse.ArgumentParser(add_help=False)
    set_opts.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one config value by dotted key, value read as YAML (repeatable), e.g. auv.count=6",
    )
    config_opts = argparse.ArgumentParser(add_help=False, parents=[set_opts])
    config_opts.add_argument(
        "--scenario",
        "--config",
        dest="scenario",
        metavar="NAME|FILE.yaml",
        help="shipped scenario name (see `auv-capture scenarios`) or YAML file; --set applies on top",
    )

    run = sub.add_parser("run", parents=[config_opts], help="run episodes of a policy and print metrics")
    run.add_argument("--policy", default="greedy", help="registered policy name (see `auv-capture policies`)")
    run.add_argument("--seed", type=_non_negative_int, default=0, help="seed of the first episode (default 0)")
    run.add_argument("--episodes", type=_positive_int, default=1, help="episodes, seeds seed..seed+episodes-1")
    run.add_argument(
        "--render",
        "--video",
        dest="render",
        metavar="PATH",
        help="write the first episode as a .gif or .mp4 video (.mp4 needs imageio-ffmpeg)",
    )
    run.add_argument("--plot", metavar="PATH.png", help="write the first episode's final state and trajectories")
    run.add_argument(
        "--json",
        nargs="?",
        const="-",
        metavar="PATH",
        help="one JSON record per episode: to PATH as JSON lines, or to stdout (instead of the table) without PATH",
    )
    run.set_defaults(func=cmd_run)

    comp = sub.add_parser(
        "compare", parents=[set_opts], help="run several policies on the same seeded episodes and compare them"
    )
    comp.add_argument(
        "--scenario", "--config", dest="scenario", metavar="NAME|FILE.yaml", help="scenario (default paper_default)"
    )
    comp.add_argument("--policies", default="greedy,apf,astar", help="comma-separated policy names")
    comp.add_argument("--seeds", type=_positive_int, default=20, help="episodes per policy (default 20)")
    comp.add_argument("--seed", type=_non_negative_int, default=0, help="first seed (default 0)")
    comp.add_argument("--workers", type=_positive_int, default=1, help="worker processes (default 1)")
    comp.add_argument(
        "--backend", choices=("local", "ray"), default="local", help="local processes, or one Ray task per episode"
    )
    comp.add_argument(
        "--address", metavar="ADDR", help="with --backend ray: the cluster (auto, HOST:6379); default local"
    )
    comp.add_argument("--out", metavar="DIR", help="write results.json, summary.csv, summary.md and figures here")
    comp.add_argument("--no-figures", action="store_true", help="with --out, skip the figures")
    comp.add_argument(
        "--fresh", action="store_true", help="with --out, start over instead of resuming the journal there"
    )
    comp.set_defaults(func=cmd_compare)

    bench = sub.add_parser(
        "benchmark", help="score policies on the generalization protocol (train/test splits, rliable aggregates)"
    )
    bench.add_argument(
        "--policies",
        required=True,
        help="comma-separated NAME or LABEL=NAME+NAME+... (the members' runs are pooled, e.g. three training seeds)",
    )
    bench.add_argument("--out", required=True, metavar="DIR", help="records.jsonl (resumable), scorecard.json/.md/.png")
    bench.add_argument("--episodes", type=_positive_int, default=100, help="test episodes per task (default 100)")
    bench.add_argument("--blocks", type=_positive_int, default=5, help="test-seed blocks per member (runs; default 5)")
    bench.add_argument("--workers", type=_positive_int, default=1, help="worker processes (default 1)")
    bench.add_argument("--reps", type=_positive_int, default=2000, help="bootstrap resamples (default 2000)")
    bench.add_argument("--no-figure", action="store_true", help="skip scorecard.png")
    bench.set_defaults(func=cmd_benchmark)

    scen = sub.add_parser("scenarios", help="list the shipped scenarios")
    scen.set_defaults(func=cmd_scenarios)

    pol = sub.add_parser("policies", help="list the registered policies, or show a weight file's metadata")
    pol.add_argument(
        "--metadata",
        metavar="pretrained:NAME|npz:PATH",
        help="print the weight file's metadata (training scenario, recipe, seed, evaluation) as JSON",
    )
    pol.set_defaults(func=cmd_policies)

    cfg = sub.add_parser("config", parents=[config_opts], help="print the full resolved config as YAML")
    cfg.set_defaults(func=cmd_config)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line.

    Args:
        argv: Arguments without the program name; ``None`` reads ``sys.argv``.

    Returns:
        The exit status: 0 on success, 2 on a usage or configuration error (also one
        found at reset, such as obstacles that cannot be placed).
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and argparse's own errors
        return exc.code if isinstance(exc.code, int) else 0
    try:
        return int(args.func(args))
    except (CLIError, ConfigError, InvalidActionError, LayoutError) as exc:
        # One line, never a traceback: a bad config, a policy's bad action or a layout that cannot be drawn.
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
