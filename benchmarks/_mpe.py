"""PettingZoo MPE's ``simple_tag`` from the ``mpe2`` package, whatever its version suffix."""

from __future__ import annotations

import importlib
import pkgutil
from types import ModuleType

PREFIX = "simple_tag_v"


def simple_tag() -> ModuleType | None:
    """The newest ``mpe2.simple_tag_vN`` module (mpe2 1.2 renamed ``v3`` to ``v4``), or ``None`` without mpe2."""
    try:
        mpe2 = importlib.import_module("mpe2")
    except ImportError:
        return None
    found = [m.name for m in pkgutil.iter_modules(mpe2.__path__) if m.name.startswith(PREFIX)]
    versions = sorted(int(name[len(PREFIX) :]) for name in found if name[len(PREFIX) :].isdigit())
    return importlib.import_module(f"mpe2.{PREFIX}{versions[-1]}") if versions else None
