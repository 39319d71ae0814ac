"""Sphinx configuration of the auv_capture_env documentation.

Build with ``sphinx-build -W -b html docs docs/_build/html`` (the ``docs``
extra). Parts of the pages are generated from the code at build time by
``docs/_ext/auv_docs.py`` into ``docs/_generated/``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))
sys.path.insert(0, str(HERE.parent))
os.environ.setdefault("MPLBACKEND", "Agg")

import auv_capture_env  # noqa: E402

project = "auv_capture_env"
author = "auv_capture_env developers"
copyright = "auv_capture_env developers, MIT license"
release = auv_capture_env.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "auv_docs",
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build", "_generated", "Thumbs.db", ".DS_Store"]
myst_enable_extensions = ["colon_fence", "dollarmath"]
myst_heading_anchors = 3

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"show-inheritance": False}
autosummary_generate = False
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True  # dataclass fields: one entry each, no duplicates of autodoc's attributes
nitpicky = False

html_theme = "furo"
html_title = "auv_capture_env"
html_static_path: list[str] = []
