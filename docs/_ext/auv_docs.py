"""Sphinx helpers of the auv_capture_env site: pages generated from the code, so that they cannot drift.

At ``builder-inited`` this writes, under ``docs/_generated/`` (ignored by git,
excluded from the page list, included by the hand-written pages):

* ``env_docstring.md``: the class docstring of
  :class:`auv_capture_env.env.parallel_env.AUVCaptureEnv` (written as
  Markdown), its reST roles turned into MyST roles;
* ``config_keys.md``: every config key, from the dataclasses of
  :mod:`auv_capture_env.core.params`: type, default, the rules its
  ``__post_init__`` checks (read from the source's ``_require`` calls) and
  the meaning (the class docstring's ``Attributes:`` section);
* ``scenarios.md`` and ``scenarios/NAME.png``: every shipped scenario file,
  its header comment and a first frame drawn with the project's renderer
  (redrawn only when the file's text changes).

It also renders Markdown docstrings (``##`` headings, ``|---|`` tables)
through MyST in autodoc, instead of reading them as reST.
"""

from __future__ import annotations

import ast
import dataclasses
import hashlib
import inspect
import re
import textwrap
import types
import typing
from pathlib import Path
from typing import Any, Literal, Union, get_args, get_origin

from docutils import nodes
from docutils.utils import new_document
from sphinx.application import Sphinx
from sphinx.util.docutils import SphinxDirective

ROOT = Path(__file__).resolve().parents[2]

# --------------------------------------------------------------------------- #
# Markdown docstrings                                                          #
# --------------------------------------------------------------------------- #

_ROLE = re.compile(r":(?:py:)?(class|func|meth|attr|mod|data|exc|obj):`([^`]+)`")
_MD_HEADING = re.compile(r"^(#{1,6})\s+(.*\S)\s*$")
_MD_TABLE_RULE = re.compile(r"^\s*\|(\s*:?-{3,}:?\s*\|)+\s*$")


def rst_roles_to_myst(text: str) -> str:
    """``:class:`X``` becomes ``{class}`X```: the docstrings' cross-references, read by MyST."""
    return _ROLE.sub(lambda m: "{py:" + m.group(1) + "}`" + m.group(2) + "`", text)


def is_markdown(lines: list[str]) -> bool:
    """Whether a docstring is written as Markdown (a ``##`` heading or a table rule)."""
    return any(_MD_HEADING.match(line) or _MD_TABLE_RULE.match(line) for line in lines)


def headings_to_rubrics(text: str) -> str:
    """Markdown headings as MyST rubrics (a heading may not open a section inside an API entry)."""
    out = []
    for line in text.splitlines():
        m = _MD_HEADING.match(line)
        out.append(f"```{{rubric}} {m.group(2)}\n```" if m else line)
    return "\n".join(out)


class MarkdownBlock(SphinxDirective):
    """``.. markdown-block::`` with Markdown content, parsed by MyST into the current document."""

    has_content = True

    def run(self) -> list[nodes.Node]:
        """Parse the content with MyST and return its nodes."""
        from myst_parser.parsers.sphinx_ import MystParser

        source, _ = self.get_source_info()
        document = new_document(source or "<docstring>", self.state.document.settings)
        MystParser().parse("\n".join(self.content), document)
        return list(document.children)


def _markdown_docstring(_app: Sphinx, _what: str, _name: str, _obj: Any, _options: Any, lines: list[str]) -> None:
    if not is_markdown(lines):
        return
    # The summary paragraph stays reST (autosummary reads it); the rest goes through MyST.
    cut = lines.index("") if "" in lines else 0
    head, rest = lines[:cut], lines[cut:]
    if is_markdown(head):
        head, rest = [], lines
    body = headings_to_rubrics(rst_roles_to_myst("\n".join(rest)))
    block = [".. markdown-block::", "", *("   " + line if line.strip() else "" for line in body.splitlines()), ""]
    lines[:] = [*head, "", *block]


# --------------------------------------------------------------------------- #
# The environment's docstring as a page                                         #
# --------------------------------------------------------------------------- #


def env_docstring() -> str:
    """The env's class docstring as MyST Markdown (its headings one level below the page title)."""
    from auv_capture_env.env.parallel_env import AUVCaptureEnv

    return rst_roles_to_myst(inspect.getdoc(AUVCaptureEnv) or "") + "\n"


# --------------------------------------------------------------------------- #
# Config keys                                                                   #
# --------------------------------------------------------------------------- #


def type_text(hint: Any) -> str:
    """A config type as a scenario file's author reads it."""
    origin = get_origin(hint)
    if origin is Literal:
        return "one of " + ", ".join(f"`{v}`" for v in get_args(hint))
    if origin in (Union, types.UnionType):
        parts = [type_text(a) for a in get_args(hint) if a is not type(None)]
        text = " or ".join(parts)
        return text + " or null" if type(None) in get_args(hint) else text
    if origin is tuple:
        args = get_args(hint)
        if len(args) == 2 and args[1] is Ellipsis:
            return f"list of ({type_text(args[0])})"
        return "[" + ", ".join(type_text(a) for a in args) + "]"
    if dataclasses.is_dataclass(hint):
        return "entries (table below)"
    return {bool: "bool", int: "int", float: "float", str: "str"}.get(hint, getattr(hint, "__name__", str(hint)))


def attribute_docs(cls: type) -> dict[str, str]:
    """The ``Attributes:`` section of a Google-style class docstring, one line of text per name."""
    doc = inspect.getdoc(cls) or ""
    found: dict[str, str] = {}
    in_section, current = False, None
    for line in doc.splitlines():
        if line.strip() == "Attributes:":
            in_section = True
            continue
        if not in_section:
            continue
        if line and not line.startswith(" "):
            break
        m = re.match(r"^ {4}(\w+)(?: \([^)]*\))?:\s*(.*)$", line)
        if m:
            current = m.group(1)
            found[current] = m.group(2)
        elif current and line.strip():
            found[current] += " " + line.strip()
    return found


def _literal_text(node: ast.expr) -> str | None:
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.JoinedStr):
        return "".join(v.value if isinstance(v, ast.Constant) else "{}" for v in node.values)
    return None


def checked_rules(cls: type) -> dict[str, list[str]]:
    """What ``cls.__post_init__`` requires of each field, read from its ``_require(cond, key, reason)`` calls.

    A ``_within(value, key, BOUND)`` or ``_within_range(pair, key, BOUND)`` call states the rule of the module's named
    :class:`~auv_capture_env.core.coerce.Bound`.
    """
    try:
        source = textwrap.dedent(inspect.getsource(cls))
    except (OSError, TypeError):
        return {}
    rules: dict[str, list[str]] = {}
    module = inspect.getmodule(cls)
    for node in ast.walk(ast.parse(source)):
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)):
            continue
        if node.func.id not in ("_require", "_within", "_within_range") or len(node.args) != 3:
            continue
        key, reason = _literal_text(node.args[1]), _literal_text(node.args[2])
        if node.func.id != "_require" and isinstance(node.args[2], ast.Name):  # a named Bound of the module
            reason = getattr(getattr(module, node.args[2].id, None), "rule", None)
        if key is None or reason is None:
            continue
        field_name = re.split(r"[\[.]", key)[0]
        reason = re.split(r"[,:;]? got ", reason)[0].strip()
        reason = re.sub(r"\(\{\}[^)]*\)", "", reason).replace("{}", "…").strip()
        if reason and reason not in rules.setdefault(field_name, []):
            rules[field_name].append(reason)
    return rules


def _default_text(f: dataclasses.Field[Any]) -> str:
    if f.default is not dataclasses.MISSING:
        value = f.default
    elif f.default_factory is not dataclasses.MISSING:
        value = f.default_factory()
        if dataclasses.is_dataclass(value):
            return "(section)"
    else:
        return "required"
    if value is None:
        return "`null`"
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    if isinstance(value, float):
        return f"`{value:.6g}`" if value != int(value) else f"`{value:.1f}`"
    if isinstance(value, tuple):
        return "`" + repr(list(value)).replace("'", "") + "`"
    return f"`{value}`"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def config_tables() -> str:
    """One table per config section: key, type, default, checked rules, meaning."""
    from auv_capture_env.core import params

    out: list[str] = []

    def table(cls: type, prefix: str, title: str) -> None:
        hints = typing.get_type_hints(cls)
        docs, rules = attribute_docs(cls), checked_rules(cls)
        nested: list[tuple[type, str, str]] = []
        rows = []
        for f in dataclasses.fields(cls):
            if not f.init:
                continue
            hint = hints[f.name]
            key = prefix + f.name
            if dataclasses.is_dataclass(hint):
                nested.append((hint, key + ".", f"`{key}`"))
                continue
            inner = [a for a in get_args(hint) if dataclasses.is_dataclass(a)]
            if get_origin(hint) in (tuple, Union, types.UnionType) or inner:
                for a in get_args(hint):
                    for b in (a, *get_args(a)):
                        if isinstance(b, type) and dataclasses.is_dataclass(b):
                            nested.append((b, key + "[i].", f"`{key}[i]` (each entry)"))
            rows.append(
                f"| `{key}` | {_cell(type_text(hint))} | {_cell(_default_text(f))} | "
                f"{_cell('; '.join(rules.get(f.name, [])))} | {_cell(rst_roles_to_myst(docs.get(f.name, '')))} |"
            )
        out.append(f"### {title}\n")
        summary = (inspect.getdoc(cls) or "").split("\n\n")[0].replace("\n", " ")
        out.append(rst_roles_to_myst(summary) + f" ({{py:class}}`~{cls.__module__}.{cls.__qualname__}`)\n")
        if rows:
            out.append("| key | type | default | range and rules | meaning |\n|---|---|---|---|---|")
            out.extend(rows)
            out.append("")
        for sub in nested:
            if sub[0] is not cls:
                table(*sub)

    table(params.EnvConfig, "", "Top level")
    return "\n".join(out) + "\n"


# --------------------------------------------------------------------------- #
# Scenarios                                                                     #
# --------------------------------------------------------------------------- #


def yaml_header(text: str) -> str:
    """The comment lines at the top of a scenario file, without their ``#``."""
    lines = []
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        lines.append(line[1:].removeprefix(" "))
    return "\n".join(lines).strip()


def draw_scenario(name: str, path: Path, seed: int = 0) -> None:
    """The first frame of episode ``seed`` of scenario ``name``, drawn by the env's renderer."""
    from matplotlib import image

    from auv_capture_env import auv_capture_v1

    env = auv_capture_v1.parallel_env(scenario=name, render_mode="rgb_array")
    env.reset(seed=seed)
    frame = env.render()
    env.close()
    image.imsave(path, frame)


def scenario_table() -> str:
    """One row per shipped scenario: its name and the file's ``description``."""
    from auv_capture_env.scenarios import list_scenarios

    rows = [f"| [`{name}`](#{name}) | {_cell(text)} |" for name, text in list_scenarios().items()]
    return "| Scenario | What it is |\n|---|---|\n" + "\n".join(rows) + "\n"


def scenarios_page(out: Path) -> str:
    """The shipped scenarios: description, picture, header comment and the file itself."""
    from auv_capture_env.scenarios import list_scenarios, scenario_path

    pictures = out / "scenarios"
    pictures.mkdir(parents=True, exist_ok=True)
    parts = []
    for name, description in list_scenarios().items():
        path = scenario_path(name)
        text = path.read_text(encoding="utf-8")
        digest = hashlib.sha256(text.encode()).hexdigest()[:16]
        png, stamp = pictures / f"{name}.png", pictures / f"{name}.sha"
        if not png.exists() or not stamp.exists() or stamp.read_text() != digest:
            draw_scenario(name, png)
            stamp.write_text(digest)
        body = "\n".join(line for line in text.splitlines() if not line.startswith("#")).strip()
        parts.append(
            f"### `{name}`\n\n{description}\n\n"
            f"```{{figure}} /_generated/scenarios/{name}.png\n:alt: First frame of {name}, seed 0\n:width: 100%\n\n"
            f"`{name}`, seed 0, step 0 (drawn when the docs are built).\n```\n\n"
            f"From the file's header (what is from the paper, what is chosen):\n\n"
            f"```text\n{yaml_header(text)}\n```\n\n"
            f"The settings (`configs/{path.name}`; a key left out takes its default):\n\n"
            f"```yaml\n{body}\n```\n"
        )
    return "\n".join(parts)


# --------------------------------------------------------------------------- #
# Wiring                                                                        #
# --------------------------------------------------------------------------- #


def _write_if_changed(path: Path, text: str) -> None:
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")


def generate(app: Sphinx) -> None:
    """Write the generated page parts under ``docs/_generated``."""
    out = Path(app.srcdir) / "_generated"
    out.mkdir(exist_ok=True)
    _write_if_changed(out / "env_docstring.md", env_docstring())
    _write_if_changed(out / "config_keys.md", config_tables())
    _write_if_changed(out / "scenarios.md", scenarios_page(out))
    _write_if_changed(out / "scenario_table.md", scenario_table())


def setup(app: Sphinx) -> dict[str, Any]:
    """Register the directive and the hooks."""
    app.add_directive("markdown-block", MarkdownBlock)
    app.connect("builder-inited", generate)
    app.connect("autodoc-process-docstring", _markdown_docstring)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
