"""The ``auv-capture`` command line: run policies, list them, show the resolved config.

Usage::

    auv-capture run [--policy greedy] [--seed 0] [--episodes 1] [--set KEY=VALUE ...]
                    [--config NAME|FILE.yaml] [--video PATH.gif|.mp4] [--json]
    auv-capture policies
    auv-capture config [--set KEY=VALUE ...] [--config NAME|FILE.yaml]
    auv-capture --version

``--set`` takes a dotted key and a value read as YAML, so numbers, booleans,
``null`` and lists work: ``--set auv.count=6 --set current.kind=none
--set auv.starts='[[20, 20, 0.8], ...]'``. ``--config`` takes a shipped
scenario name or a YAML file (read by :func:`auv_capture_env.scenarios.load_scenario`);
``--set`` wins over ``--config``, which wins over the defaults. Errors print one line to stderr and exit with
status 2.

Torch is never imported; imageio is imported only when ``--video`` is given.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from auv_capture_env import __version__, auv_capture_v0
from auv_capture_env.core.params import ConfigError, EnvConfig, config_from_dict, config_to_dict
from auv_capture_env.policies import make_policy, policy_names
from auv_capture_env.rollout import run_episode
from auv_capture_env.scenarios import ScenarioError, load_scenario

__all__ = ["CLIError", "main", "parse_overrides"]

PROG = "auv-capture"

# Columns of the per-episode table: (metric key, header, format of a value).
_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("seed", "seed", "{:d}"),
    ("success", "success", "{}"),
    ("steps", "steps", "{:d}"),
    ("capture_time", "capture_time", "{:d}"),
    ("path_length", "path_length", "{:.1f}"),
    ("energy", "energy", "{:.1f}"),
    ("collisions", "collisions", "{:d}"),
)


class CLIError(Exception):
    """A user error: printed as one ``auv-capture: error: ...`` line, exit status 2."""


# --------------------------------------------------------------------------- #
# Configuration from the command line                                           #
# --------------------------------------------------------------------------- #


def parse_overrides(items: Sequence[str]) -> dict[str, Any]:
    """Nested dict from ``KEY=VALUE`` items with dotted keys.

    Args:
        items: Strings such as ``"auv.count=6"``; the value is read with
            ``yaml.safe_load`` (``"6"`` is an int, ``"[1, 2]"`` a list,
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
    out: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise CLIError(f"--set expects KEY=VALUE with a dotted key (e.g. auv.count=6), got {item!r}")
        parts = key.split(".")
        if any(not p for p in parts):
            raise CLIError(f"--set {item!r}: empty part in the dotted key {key!r}")
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise CLIError(f"--set {item!r}: the value is not valid YAML: {_yaml_problem(exc)}") from None
        node = out
        for depth, part in enumerate(parts[:-1]):
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise CLIError(f"--set {item!r}: {'.'.join(parts[: depth + 1])} is already set to a value")
            node = child
        if isinstance(node.get(parts[-1]), dict) and not isinstance(value, dict):
            raise CLIError(f"--set {item!r}: {key} is already set as a section by another --set")
        node[parts[-1]] = value
    return out


def _yaml_problem(exc: yaml.YAMLError) -> str:
    """A one-line description of a YAML error, with its position when known."""
    problem = getattr(exc, "problem", None) or " ".join(str(exc).split())
    mark = getattr(exc, "problem_mark", None)
    return f"{problem} (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else problem


def resolve_config(args: argparse.Namespace) -> EnvConfig:
    """The validated config from ``--config`` (a scenario name or YAML file) and ``--set``.

    Raises:
        CLIError: A bad scenario, file or ``--set`` item, or an invalid value
            (the message names the file, if any, and the dotted key).
    """
    overrides = parse_overrides(args.set)
    try:
        if args.config:
            return load_scenario(args.config, **overrides)
        return config_from_dict(None, **overrides)
    except ScenarioError as exc:
        # One line: YAML parser messages span several.
        raise CLIError(f"scenario {' '.join(str(exc).split())}") from None
    except ConfigError as exc:
        raise CLIError(f"invalid config: {exc}") from None


# --------------------------------------------------------------------------- #
# Subcommands                                                                   #
# --------------------------------------------------------------------------- #


def _check_video_path(path: str) -> str:
    """The lower-case suffix of a writable video path, checked before any episode runs."""
    suffix = Path(path).suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise CLIError(f"--video must end in .gif or .mp4, got {path!r}")
    if importlib.util.find_spec("imageio") is None:
        raise CLIError("--video needs imageio: pip install imageio")
    if suffix == ".mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        raise CLIError("writing .mp4 needs imageio-ffmpeg: pip install imageio-ffmpeg (or write a .gif)")
    parent = Path(path).parent
    if not parent.is_dir():
        raise CLIError(f"--video: folder {parent} does not exist")
    return suffix


def write_video(path: str, frames: Sequence[Any], fps: float) -> None:
    """Write RGB frames ``(H, W, 3)`` uint8 to a looping GIF or an MP4.

    Raises:
        CLIError: imageio cannot write the file.
    """
    import imageio.v3 as iio

    try:
        if Path(path).suffix.lower() == ".gif":
            iio.imwrite(path, list(frames), duration=1000.0 / fps, loop=0)
        else:
            # Even sizes suffice for H.264 (yuv420p); the default block of 16 would rescale 600 px frames.
            iio.imwrite(path, list(frames), plugin="FFMPEG", fps=fps, macro_block_size=2)
    except OSError as exc:
        raise CLIError(f"cannot write video {path}: {exc.strerror or exc}") from None


def _format_cell(value: Any, fmt: str) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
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
    mean_path = math.fsum(r["path_length"] for r in results) / n
    return f"success rate {wins}/{n} ({100.0 * wins / n:.1f}%), mean path length {mean_path:.1f}"


def cmd_run(args: argparse.Namespace) -> int:
    """``auv-capture run``: episodes of one policy, as a table or JSON lines."""
    names = policy_names()
    if args.policy not in names:
        raise CLIError(f"unknown policy {args.policy!r}; available: {', '.join(names)}")
    config = resolve_config(args)
    if args.video:
        _check_video_path(args.video)
    policy = make_policy(args.policy)
    env = auv_capture_v0.parallel_env(render_mode="rgb_array" if args.video else None, config=config)
    results = []
    try:
        for k in range(args.episodes):
            record = run_episode(env, policy, seed=args.seed + k, render=bool(args.video) and k == 0)
            frames = record.pop("frames", None)
            if frames is not None:
                write_video(args.video, frames, fps=env.metadata["render_fps"])
                print(f"wrote {args.video} ({len(frames)} frames of seed {args.seed + k})", file=sys.stderr)
            if args.json:
                print(json.dumps(record), flush=True)
            results.append(record)
    finally:
        env.close()
    if not args.json:
        print(f"policy {args.policy}, {args.episodes} episode(s) from seed {args.seed}")
        print(format_table(results))
        print(format_summary(results))
    return 0


def cmd_policies(args: argparse.Namespace) -> int:  # noqa: ARG001 - the subcommand takes no options
    """``auv-capture policies``: registered policy names and descriptions."""
    names = policy_names()
    width = max(len(n) for n in names)
    for name, description in names.items():
        print(f"{name.ljust(width)}  {description}")
    return 0


def cmd_config(args: argparse.Namespace) -> int:
    """``auv-capture config``: the full resolved config as YAML."""
    config = resolve_config(args)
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
        description="Multi-AUV cooperative target capture benchmark (auv_capture_v0).",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    config_opts = argparse.ArgumentParser(add_help=False)
    config_opts.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one config value by dotted key, value read as YAML (repeatable), e.g. auv.count=6",
    )
    config_opts.add_argument(
        "--config",
        metavar="NAME|FILE.yaml",
        help="shipped scenario name (e.g. paper_default) or YAML file of config sections; --set applies on top",
    )

    run = sub.add_parser("run", parents=[config_opts], help="run episodes of a policy and print metrics")
    run.add_argument("--policy", default="greedy", help="registered policy name (see `auv-capture policies`)")
    run.add_argument("--seed", type=_non_negative_int, default=0, help="seed of the first episode (default 0)")
    run.add_argument("--episodes", type=_positive_int, default=1, help="episodes, seeds seed..seed+episodes-1")
    run.add_argument("--video", metavar="PATH", help="write the first episode as a .gif or .mp4 (needs imageio)")
    run.add_argument("--json", action="store_true", help="print one JSON object per episode instead of a table")
    run.set_defaults(func=cmd_run)

    pol = sub.add_parser("policies", help="list the registered policies")
    pol.set_defaults(func=cmd_policies)

    cfg = sub.add_parser("config", parents=[config_opts], help="print the full resolved config as YAML")
    cfg.set_defaults(func=cmd_config)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line.

    Args:
        argv: Arguments without the program name; ``None`` reads ``sys.argv``.

    Returns:
        The exit status: 0 on success, 2 on a usage or configuration error.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and argparse's own errors
        return exc.code if isinstance(exc.code, int) else 0
    try:
        return int(args.func(args))
    except CLIError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
