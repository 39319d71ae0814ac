"""Reading YAML that a user hands in (scenario files, ``--set`` values) without hangs or surprises.

``yaml.safe_load`` builds no Python objects beyond plain data, but it still
accepts three things this package refuses:

* **aliases** (``*name``): nested aliases expand exponentially (a "billion
  laughs" file of a few hundred bytes becomes gigabytes once printed in an
  error message), and no config needs them;
* **duplicate keys**: PyYAML keeps the last one silently, so a file whose
  section appears twice is not the world its author read;
* **large or non-UTF-8 files**: a scenario is a few kilobytes of text; a file
  above :data:`MAX_YAML_BYTES` or not UTF-8 is refused with a clear error.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml
from yaml.constructor import ConstructorError
from yaml.events import AliasEvent
from yaml.nodes import MappingNode, Node

__all__ = ["MAX_YAML_BYTES", "YAMLInputError", "one_line", "parse_set_items", "parse_yaml", "read_yaml_file"]

MAX_YAML_BYTES = 1_000_000
"""Largest scenario file read (bytes)."""


class YAMLInputError(ValueError):
    """YAML text that is refused: invalid, with an alias or a duplicate key, too large, or not UTF-8."""


class _StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses aliases and duplicate mapping keys."""

    def compose_node(self, parent: Node | None, index: Any) -> Node | None:  # type: ignore[override]
        if self.check_event(AliasEvent):
            event = self.peek_event()
            raise yaml.composer.ComposerError(
                None, None, f"aliases (*{event.anchor}) are not accepted in config files", event.start_mark
            )
        return super().compose_node(parent, index)

    def construct_mapping(self, node: Node, deep: bool = False) -> dict[Any, Any]:
        if isinstance(node, MappingNode):
            seen: set[Any] = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)  # type: ignore[no-untyped-call]
                try:
                    duplicate = key in seen
                except TypeError:  # an unhashable key: the base class reports it
                    break
                if duplicate:
                    raise ConstructorError(
                        "while reading a mapping", node.start_mark, f"duplicate key {key!r}", key_node.start_mark
                    )
                seen.add(key)
        return super().construct_mapping(node, deep=deep)  # type: ignore[arg-type]


def one_line(text: str) -> str:
    """``text`` with every run of whitespace, newlines included, made one space.

    YAML parser messages span several lines; errors about user input are
    reported on one (by this module and by the ``auv-capture`` command).
    """
    return " ".join(text.split())


def _problem(exc: yaml.YAMLError) -> str:
    """A one-line description of a YAML error, with its position when known."""
    problem = getattr(exc, "problem", None) or one_line(str(exc))
    mark = getattr(exc, "problem_mark", None)
    return f"{problem} (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else problem


def parse_yaml(text: str) -> Any:
    """The plain data of ``text`` (``yaml.safe_load``'s types), refusing aliases and duplicate keys.

    Raises:
        YAMLInputError: Invalid YAML, an alias or a duplicate key (one line, with the position).
    """
    try:
        return yaml.load(text, Loader=_StrictLoader)
    except yaml.YAMLError as exc:
        raise YAMLInputError(f"invalid YAML: {_problem(exc)}") from None


def parse_set_items(items: Sequence[str]) -> dict[str, Any]:
    """Nested dict from ``KEY=VALUE`` override items with dotted keys (``--set`` and a weight file's overrides).

    Each value is read with :func:`parse_yaml` as plain data; a later item
    for the same key wins. ``auv_capture_env.cli.parse_overrides`` is this
    parser with the CLI's error type.

    Raises:
        YAMLInputError: An item without ``=``, an empty key or key part, a
            value that is not valid YAML, or a key that is both a value and
            a section (``a=1`` and ``a.b=2``).
    """
    out: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise YAMLInputError(f"--set expects KEY=VALUE with a dotted key (e.g. auv.count=6), got {item!r}")
        parts = key.split(".")
        if any(not p for p in parts):
            raise YAMLInputError(f"--set {item!r}: empty part in the dotted key {key!r}")
        try:
            value = parse_yaml(text)
        except YAMLInputError as exc:
            raise YAMLInputError(f"--set {item!r}: {exc}") from None
        node = out
        for depth, part in enumerate(parts[:-1]):
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise YAMLInputError(f"--set {item!r}: {'.'.join(parts[: depth + 1])} is already set to a value")
            node = child
        if isinstance(node.get(parts[-1]), dict) and not isinstance(value, dict):
            raise YAMLInputError(f"--set {item!r}: {key} is already set as a section by another --set")
        node[parts[-1]] = value
    return out


def read_yaml_file(path: Path) -> Any:
    """The plain data of a YAML file, refusing what :func:`parse_yaml` refuses and files too large or not UTF-8.

    Raises:
        OSError: The file cannot be read.
        YAMLInputError: As :func:`parse_yaml`, or a file over :data:`MAX_YAML_BYTES` or not UTF-8.
    """
    with open(path, "rb") as handle:
        raw = handle.read(MAX_YAML_BYTES + 1)
    if len(raw) > MAX_YAML_BYTES:
        raise YAMLInputError(f"larger than {MAX_YAML_BYTES:,} bytes; config files are small")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise YAMLInputError(f"not UTF-8 text (byte {exc.start} is {raw[exc.start]:#04x})") from None
    return parse_yaml(text)
