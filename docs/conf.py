"""Sphinx configuration: the API reference (autosummary, autodoc, numpydoc) and the notebooks.

Build with ``sphinx-build -W --keep-going -b html docs docs/_build/html`` from the
repository root.  The committed notebooks (``notebooks/*.ipynb``) are rendered with
their committed outputs, never executed: at the start of each build they are copied
into ``docs/_notebooks/`` (ignored by git), so that Sphinx reads only the ``.ipynb``
files and never their jupytext ``.py`` twins.  The API pages are generated into
``docs/api/generated/`` (ignored too) from each public module's ``__all__``.
"""

from __future__ import annotations

import importlib
import inspect
import json
import re
import shutil
from pathlib import Path

from sphinx.ext import autosummary

import fti_analysis
from fti_analysis import paper

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent

# -- the notebooks: copied, not executed -------------------------------------------------
# The copy mirrors the repository's layout (notebooks/ beside figures/), so that a
# notebook's relative links (``../figures/fig2.png``) still point at their files.
COPIES = DOCS / "_notebooks"
if COPIES.exists():
    shutil.rmtree(COPIES)
(COPIES / "notebooks").mkdir(parents=True)
(COPIES / "figures").mkdir()
for notebook in sorted((ROOT / "notebooks").glob("*.ipynb")):
    nb = json.loads(notebook.read_text(encoding="utf-8"))
    # The opening ``%matplotlib inline`` cell says nothing to a reader: not shown.
    for cell in nb["cells"]:
        if cell["cell_type"] == "code" and "".join(cell["source"]).strip() == "%matplotlib inline":
            tags = cell.setdefault("metadata", {}).setdefault("tags", [])
            tags.append("remove-cell")
    (COPIES / "notebooks" / notebook.name).write_text(json.dumps(nb), encoding="utf-8")
for image in sorted((ROOT / "figures").glob("*.png")):
    shutil.copy2(image, COPIES / "figures" / image.name)

# The API stubs are generated afresh by every build (a stub left from a name that has
# since gone would fail the build).
shutil.rmtree(DOCS / "api" / "generated", ignore_errors=True)

# -- project -----------------------------------------------------------------------------
project = "fti-analysis"
author = "the fti-analysis authors"
copyright = "the fti-analysis authors"  # noqa: A001  (Sphinx's name)
release = fti_analysis.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    # MathJax 3 copied into _static/mathjax (no CDN): equations render offline
    "sphinx-mathjax-offline",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_nb",
]

source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"
templates_path = ["_templates"]
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "**.ipynb_checkpoints"]

# -- MyST and myst-nb --------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3
nb_execution_mode = "off"  # the committed outputs are the record; never re-executed
nb_merge_streams = True
nb_render_markdown_format = "myst"  # the notebooks display Markdown tables

# -- autodoc, autosummary, numpydoc ------------------------------------------------------
autosummary_generate = True
autosummary_ignore_module_all = False  # a module's public names are its __all__
autosummary_imported_members = True  # ... which re-export names from private modules
autodoc_default_options = {"member-order": "bysource"}
autodoc_typehints = "signature"
numpydoc_show_class_members = False  # the class template lists the members itself
numpydoc_class_members_toctree = False
numpydoc_attributes_as_param_list = True

# The paper's citations ("Sec. VIII", "Eqs. (16)-(33)", "Fig. 7") do not end a summary
# line of the autosummary tables.
autosummary.WELL_KNOWN_ABBREVIATIONS = (
    *autosummary.WELL_KNOWN_ABBREVIATIONS,
    *("Sec.", "Secs.", "Eq.", "Eqs.", "Fig.", "Figs.", "Ref.", "Refs."),
)

#: Public subpackages of a public module, listed right after it.
SUBPACKAGES: dict[str, tuple[str, ...]] = {"controller": ("laws",)}

#: The public modules of the API reference, in the order of the reference's index.
API_MODULES: tuple[str, ...] = (
    "fti_analysis",
    *(
        mod
        for name in fti_analysis.MODULES
        if name != "cli"
        for mod in (
            f"fti_analysis.{name}",
            *(f"fti_analysis.{name}.{sub}" for sub in SUBPACKAGES.get(name, ())),
        )
    ),
    *(f"fti_analysis.paper.{name}" for name in paper.MODULES),
)


def _check_api_index() -> None:
    """The reference's index (``api/index.rst``) lists exactly :data:`API_MODULES`, the
    package's public modules (``fti_analysis.MODULES`` and ``paper.MODULES``; the CLI is
    documented by its help), in that order."""
    text = (DOCS / "api" / "index.rst").read_text(encoding="utf-8")
    listed = tuple(line.strip() for line in text.splitlines() if line.startswith("   fti_"))
    if listed != API_MODULES:
        raise RuntimeError(
            "docs/api/index.rst and the package's public modules disagree: "
            f"missing from the index {sorted(set(API_MODULES) - set(listed))}, "
            f"not public {sorted(set(listed) - set(API_MODULES))}, or not in order"
        )


_check_api_index()

# The top-level package re-exports headline names; its page links them to their own
# module's entry rather than documenting each twice.  Names are relative to the page's
# module (autosummary refuses the module's own name as a prefix).
autosummary_context = {
    "headlines": [f"{mod}.{name}" for name, mod in fti_analysis.HEADLINES.items()],
    "lazy_modules": {
        "fti_analysis": [m for m in fti_analysis.MODULES if m != "cli"],
        "fti_analysis.paper": list(paper.MODULES),
    },
}


def _reexported_classes() -> list[str]:
    """The public names of a class already documented under an earlier module's name.

    A class re-exported by two public modules (``fti_analysis.analysis.TdcEigenvalues``
    is ``fti_analysis.closed_loop.TdcEigenvalues``) is indexed once, on its first page.
    """
    first: dict[int, str] = {}
    again = []
    for modname in API_MODULES[1:]:
        module = importlib.import_module(modname)
        for name in module.__all__:
            obj = getattr(module, name)
            if not inspect.isclass(obj):
                continue
            if id(obj) in first:
                again.append(f"{modname}.{name}")
            else:
                first[id(obj)] = f"{modname}.{name}"
    return again


autosummary_context["reexported"] = _reexported_classes()

# -- HTML --------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"fti-analysis {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
html_sidebars = {"**": ["sidebar-nav-bs"]}
html_static_path: list[str] = []
html_show_sourcelink = False


# -- a re-exported constant keeps the ``#:`` comment of the module that defines it -------
def _defining_comment(package: str, name: str, value: object) -> list[str]:
    """The ``#:`` comment of ``name`` in the submodule of ``package`` that defines it."""
    from sphinx.pycode import ModuleAnalyzer

    module = importlib.import_module(package)
    candidates = [package]
    path = getattr(module, "__path__", None)
    if path is not None:
        import pkgutil

        candidates += [f"{package}.{m.name}" for m in pkgutil.iter_modules(path)]
    for modname in candidates:
        try:
            sub = importlib.import_module(modname)
        except ImportError:
            continue
        if getattr(sub, name, _MISSING) is not value:
            continue
        try:
            docs = ModuleAnalyzer.for_module(modname).find_attr_docs()
        except Exception:  # noqa: BLE001  (no source: no comment)
            continue
        if ("", name) in docs:
            return list(docs[("", name)])
    return []


_MISSING = object()


_BUILTIN_TYPES = (bool, int, float, complex, str, bytes, tuple, list, dict, set, frozenset)


def _data_docstring(app, what, name, obj, options, lines):
    """A constant's own ``#:`` comment (found where it is defined), and a short value.

    A constant re-exported from a private module has no comment in the re-exporting
    module, and autodoc would fall back on the docstring of its type (``float``).
    """
    if what != "data":
        return
    package, _, attr = name.rpartition(".")
    comment = _defining_comment(package, attr, obj)
    if comment:
        lines[:] = comment
    elif isinstance(obj, _BUILTIN_TYPES) or obj is None or inspect.ismodule(obj):
        lines[:] = []
    value = repr(obj)
    if isinstance(obj, _BUILTIN_TYPES) and len(value) <= 60:
        lines += ["", f"Value: ``{value}``"]


_INLINE = re.compile(r"(``.*?``|`[^`]*`)")


def _escape_bars(app, what, name, obj, options, lines):
    """Escape ``|x|`` (an absolute value in a docstring) so that reST reads no substitution.

    Literal text (inline literals and roles, doctest blocks, ``::`` literal blocks) is
    left alone; the package's docstrings use no substitutions.
    """
    in_doctest = False
    literal_indent: int | None = None
    for i, line in enumerate(lines):
        stripped = line.strip()
        indent = len(line) - len(line.lstrip())
        if literal_indent is not None:
            if stripped and indent <= literal_indent:
                literal_indent = None
            else:
                continue
        if stripped.startswith(">>>"):
            in_doctest = True
        elif not stripped:
            in_doctest = False
        if in_doctest or "|" not in line:
            if stripped.endswith("::"):
                literal_indent = indent
            continue
        parts = _INLINE.split(line)
        lines[i] = "".join(
            part if k % 2 else part.replace("|", "\\|") for k, part in enumerate(parts)
        )
        if stripped.endswith("::"):
            literal_indent = indent


def setup(app):
    # before numpydoc (priority 500), so that the comment is processed like a docstring
    app.connect("autodoc-process-docstring", _data_docstring, priority=400)
    app.connect("autodoc-process-docstring", _escape_bars)
