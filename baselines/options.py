"""Command-line options declared once, on the training scripts' typed ``Args`` dataclasses.

Each field of an ``Args`` dataclass is declared with :func:`option`: its
default, its help line, and what argparse needs beyond the field's type
(a lower bound, choices, a metavar). :func:`build_parser` makes the
``argparse`` parser from the fields (``--kebab-case`` flags, types from the
annotations: ``bool`` is a switch, ``list[str]`` a repeatable option,
``X | None`` an optional ``X``), and :func:`parse_into` parses a command
line into the dataclass and enforces the bounds, so a default, a type and
a help line are written in one place. Fields declared with
``option(..., cli=False)`` are set by code (a recipe), never on the command
line. The options every training script shares are :data:`SCENARIO`,
:data:`SET` and :data:`OUT`.
"""

from __future__ import annotations

import argparse
import dataclasses
import types
import typing
from collections.abc import Sequence
from typing import Any, TypeVar

__all__ = ["OUT", "SCENARIO", "SET", "build_parser", "check_bounds", "option", "parse_into"]

T = TypeVar("T")


def option(
    default: Any,
    help: str,
    *,
    minimum: int | None = None,
    choices: Sequence[Any] | None = None,
    metavar: str | None = None,
    flag: str | None = None,
    negatable: bool = False,
    cli: bool = True,
) -> Any:
    """A dataclass field that also declares its command-line option.

    Args:
        default: The default; a list is copied for each instance.
        help: The help line (``%(default)s`` is argparse's default).
        minimum: Smallest value allowed (``1``: "must be at least 1", ``0``: "must be non-negative").
        choices: The allowed values.
        metavar: argparse's metavar.
        flag: The flag, when not ``--`` and the field's name in kebab case
            (a ``bool`` defaulting to true is a switch that clears it: ``flag="--no-NAME"``).
        negatable: A ``bool`` given as ``--NAME`` / ``--no-NAME``.
        cli: ``False``: no option; the value is set by code.
    """
    meta = {
        "help": help, "minimum": minimum, "choices": choices, "metavar": metavar, "flag": flag,
        "negatable": negatable, "cli": cli,
    }  # fmt: skip
    if isinstance(default, list):
        return dataclasses.field(default_factory=lambda: list(default), metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def _scalar(hint: Any) -> Any:
    """The type of a field's annotation, ``None`` left out (``int | None`` gives ``int``)."""
    args = typing.get_args(hint)
    if typing.get_origin(hint) in (typing.Union, types.UnionType) and type(None) in args:
        (inner,) = [a for a in args if a is not type(None)]
        return inner
    return hint


def build_parser(cls: type, description: str | None = None) -> argparse.ArgumentParser:
    """The parser of dataclass ``cls``'s :func:`option` fields, in field order."""
    parser = argparse.ArgumentParser(description=description, formatter_class=argparse.RawTextHelpFormatter)
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        meta = f.metadata
        if not meta or not meta["cli"]:
            continue
        flag = meta["flag"] or "--" + f.name.replace("_", "-")
        kwargs: dict[str, Any] = {"dest": f.name, "help": meta["help"]}
        kind = _scalar(hints[f.name])
        if kind is bool:
            if meta["negatable"]:
                kwargs["action"] = argparse.BooleanOptionalAction
            else:  # a switch: on when the default is off, and off (flag --no-NAME) when it is on
                kwargs["action"] = "store_false" if f.default else "store_true"
            kwargs["default"] = f.default
        elif typing.get_origin(kind) is list:
            kwargs.update(action="append", default=[], type=typing.get_args(kind)[0])
        else:
            kwargs.update(type=kind, default=f.default)
        for key in ("choices", "metavar"):
            if meta[key] is not None:
                kwargs[key] = meta[key]
        parser.add_argument(flag, **kwargs)
    return parser


def check_bounds(parser: argparse.ArgumentParser, args: Any) -> None:
    """``parser.error`` (exit 2) for a field below its :func:`option` minimum."""
    for f in dataclasses.fields(args):
        minimum = f.metadata.get("minimum") if f.metadata else None
        value = getattr(args, f.name)
        if minimum is not None and value is not None and value < minimum:
            flag = f.metadata["flag"] or "--" + f.name.replace("_", "-")
            parser.error(f"{flag} must be {'non-negative' if minimum == 0 else f'at least {minimum}'}")


def parse_into(cls: type[T], argv: Sequence[str] | None, description: str | None = None) -> T:
    """Parse ``argv`` into a ``cls`` instance (bounds checked; see :func:`build_parser`)."""
    parser = build_parser(cls, description)
    args = cls(**vars(parser.parse_args(argv)))
    check_bounds(parser, args)
    return args


SCENARIO = "shipped scenario name or YAML file (default %(default)s)"
"""Help of ``--scenario``, the same in every script."""
SET = "config override KEY=VALUE with a dotted key (repeatable), as for auv-capture"
"""Help of ``--set``."""
OUT = "output folder; the run goes into OUT/RUN (default %(default)s)"
"""Help of ``--out``."""
