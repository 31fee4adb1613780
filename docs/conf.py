"""Sphinx configuration of the forcechain documentation site.

Build: ``python -m sphinx -W docs docs/_build/html`` (warnings are errors; CI does it).
The Markdown pages are read with MyST; the API pages come from the docstrings
(autodoc), the command-line pages from the click program itself (sphinx-click), and the
configuration-key table is regenerated from ``forcechain.config`` before every build.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "docs"))

import forcechain  # noqa: E402
from forcechain.config import key_table_page  # noqa: E402

project = "forcechain"
author = "The forcechain developers"
copyright = "2026, the forcechain developers"
release = forcechain.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx_click",
]
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 4
# MathJax renders the equations; FORCECHAIN_DOCS_MATHJAX points at a local MathJax 3 for a
# site read offline (e.g. the tex-chtml.js that the sphinx-mathjax-offline package ships)
if os.environ.get("FORCECHAIN_DOCS_MATHJAX"):
    mathjax_path = os.environ["FORCECHAIN_DOCS_MATHJAX"]
source_suffix = {".md": "markdown"}
root_doc = "index"
exclude_patterns = [
    "_build",
    "scripts",
    "validation/*/README.md",
    "validation/**/*.md",
]
# Pages of run results and measurement diaries that are linked, not part of the tree
include_patterns = ["**"]
html_theme = "furo"
html_title = f"forcechain {release}"
html_static_path: list[str] = []
autodoc_member_order = "bysource"
autodoc_typehints = "none"
autodoc_default_options = {"members": True, "undoc-members": False}
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True  # Attributes: sections as fields, not duplicate objects
# links to source files of the repository (e.g. `tests/unit/test_walls.py`) are not
# documents of the site
suppress_warnings: list[str] = []


def _write_key_table(_app: object) -> None:
    path = ROOT / "docs" / "config-keys.md"
    text = key_table_page()
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def setup(app: object) -> None:
    app.connect("builder-inited", _write_key_table)  # type: ignore[attr-defined]
