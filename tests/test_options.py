"""baselines/options.py: a training script's options declared once, on its Args dataclass."""

from __future__ import annotations

import sys
from dataclasses import dataclass, fields
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "baselines"))
from options import build_parser, option, parse_into


@dataclass
class Args:
    scenario: str = option("random_easy", "scenario (default %(default)s)")
    set: list[str] = option([], "override", metavar="KEY=VALUE")
    steps: int = option(10, "steps", minimum=1)
    seed: int = option(0, "seed", minimum=0)
    lr: float = option(0.1, "step size")
    resume: bool = option(False, "resume")
    progress: bool = option(True, "no progress bar", flag="--no-progress")
    norm: bool = option(False, "normalize", negatable=True)
    path: str | None = option(None, "a file", metavar="FILE")
    algo: str = option("ppo", "algorithm", choices=("ppo", "sac"))
    phases: list[list[int]] = option([], "set by code", cli=False)


def test_defaults_types_and_flags_come_from_the_fields():
    assert parse_into(Args, []) == Args()
    got = parse_into(
        Args,
        ["--set", "a=1", "--set", "b=2", "--steps", "3", "--lr", "0.5", "--resume", "--no-progress", "--no-norm"],
    )
    assert got == Args(set=["a=1", "b=2"], steps=3, lr=0.5, resume=True, progress=False, norm=False)
    assert parse_into(Args, ["--norm", "--path", "x.npz", "--algo", "sac"]) == Args(norm=True, path="x.npz", algo="sac")
    assert Args().set is not Args().set  # a list default is copied per instance


def test_a_field_set_by_code_has_no_option():
    parser = build_parser(Args)
    assert "--phases" not in parser.format_help()
    assert {f.name for f in fields(Args)} - {a.dest for a in parser._actions} == {"phases"}


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--steps", "0"], "--steps must be at least 1"),
        (["--seed", "-1"], "--seed must be non-negative"),
        (["--algo", "td3"], "invalid choice"),
        (["--steps", "x"], "invalid int value"),
    ],
)
def test_bad_values_are_usage_errors(argv, message, capsys):
    with pytest.raises(SystemExit) as caught:
        parse_into(Args, argv)
    assert caught.value.code == 2
    assert message in capsys.readouterr().err
