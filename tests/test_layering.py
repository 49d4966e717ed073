"""The generic machinery never imports the catalogue: no module outside ``fti_analysis/paper/``
imports ``fti_analysis.paper``, but for a short list of catalogue-facing entry points.

Imports are read with :mod:`ast` from every ``import``/``from ... import`` statement, at
module level or inside a function (``from ..paper import puma560`` in a method counts),
relative ones resolved against the file's package, and from ``importlib.import_module``
or ``__import__`` calls with a literal name.  Docstrings and doctests are text, not
imports: examples may use the paper's data.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "fti_analysis"
CATALOGUE = "fti_analysis.paper"

#: Modules outside paper/ that may import it, each for a reason; keep it short.
ALLOWED = {
    # the command line reproduces the paper (runs, figures, claims, errata): it is where
    # the catalogue is driven from, as the architecture's data flow says
    "fti_analysis/cli.py": "the command line, the paper's front end",
    # the explorer's presets start from the paper's designs (Fig. 8, the flat-surface
    # experiment), and its tasks run a Sec. VII scenario (ScenarioTask) or a Sec. VIII
    # experiment (ArmTask.from_experiment) with the explorer's settings
    "fti_analysis/explore/_presets.py": "the explorer's presets are the paper's designs",
    "fti_analysis/explore/_tasks.py": "its Sec. VII and Sec. VIII tasks run the paper's set-ups",
    # known debt, not a licence: closed_loop is still driven by scenario names until the
    # paper's mathematics get their own package (theory/, see ARCHITECTURE.md)
    "fti_analysis/closed_loop.py": "still driven by scenario names (ARCHITECTURE.md)",
}


def _package_of(relpath: str) -> list[str]:
    """The package a file's relative imports start from, as name parts."""
    return list(Path(relpath).parts[:-1])  # a module's or an __init__'s own directory


def _resolve(level: int, module: str | None, package: list[str]) -> str:
    if level == 0:
        return module or ""
    base = package[: len(package) - level + 1]
    return ".".join([*base, *([module] if module else [])])


def _is_catalogue(name: str) -> bool:
    return name == CATALOGUE or name.startswith(CATALOGUE + ".")


def catalogue_imports(source: str, relpath: str) -> list[tuple[int, str]]:
    """``(line, imported name)`` of every import of ``fti_analysis.paper`` in ``source``.

    ``relpath`` is the file's path from the repository root (for relative imports),
    e.g. ``"fti_analysis/robot/serial.py"``.
    """
    package = _package_of(relpath)
    found = []
    for node in ast.walk(ast.parse(source, relpath)):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(node.level, node.module, package)
            names = [base, *(f"{base}.{alias.name}" for alias in node.names)]
        elif isinstance(node, ast.Call) and node.args:
            func = node.func
            fname = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            arg = node.args[0]
            if fname in ("import_module", "__import__") and isinstance(arg, ast.Constant):
                if isinstance(arg.value, str):
                    level = len(arg.value) - len(arg.value.lstrip("."))
                    names = [_resolve(level, arg.value.lstrip(".") or None, package)]
        hits = [n for n in names if _is_catalogue(n)]
        if hits:
            found.append((node.lineno, hits[0]))
    return found


def _machinery() -> list[str]:
    """Every module of the package outside the catalogue, as a path from the root."""
    files = sorted(PACKAGE.rglob("*.py"))
    rel = [p.relative_to(ROOT).as_posix() for p in files]
    return [r for r in rel if not r.startswith("fti_analysis/paper/")]


@pytest.mark.parametrize(
    ("source", "relpath"),
    [
        ("from ..paper import puma560", "fti_analysis/robot/serial.py"),
        ("from ..paper.puma560 import LINKS", "fti_analysis/robot/serial.py"),
        ("def f():\n    from ..paper import puma560\n", "fti_analysis/robot/serial.py"),
        ("from .. import paper", "fti_analysis/robot/serial.py"),
        ("from .paper.puma560 import D4", "fti_analysis/_arm_codegen.py"),
        ("from . import paper", "fti_analysis/__init__.py"),
        ("from ...paper import arm", "fti_analysis/controller/laws/_pi.py"),
        ("import fti_analysis.paper.scenarios as s", "fti_analysis/sim/_simulate.py"),
        ("from fti_analysis import paper", "fti_analysis/sim/_simulate.py"),
        ("importlib.import_module('fti_analysis.paper.arm')", "fti_analysis/sim/x.py"),
        ("class A:\n    def m(self):\n        import fti_analysis.paper\n", "fti_analysis/x.py"),
    ],
)
def test_the_detector_sees_every_form_of_import_of_the_catalogue(source, relpath):
    assert catalogue_imports(source, relpath)


@pytest.mark.parametrize(
    ("source", "relpath"),
    [
        ("from .dh import DHLink", "fti_analysis/robot/serial.py"),
        ("from .. import robot", "fti_analysis/paper/arm.py"),
        ("from ..papers import x", "fti_analysis/robot/serial.py"),
        ('""">>> from fti_analysis.paper import puma560"""', "fti_analysis/robot/__init__.py"),
        ("importlib.import_module(f'.{name}', __name__)", "fti_analysis/__init__.py"),
    ],
)
def test_the_detector_ignores_other_imports_and_doctest_text(source, relpath):
    assert not catalogue_imports(source, relpath)


def test_no_module_of_the_machinery_imports_the_catalogue():
    offenders = {}
    for relpath in _machinery():
        if relpath in ALLOWED:
            continue
        hits = catalogue_imports((ROOT / relpath).read_text(), relpath)
        if hits:
            offenders[relpath] = hits
    assert not offenders, f"the machinery imports fti_analysis.paper: {offenders}"


def test_every_allowed_module_exists_and_still_needs_its_exception():
    # an entry that no longer imports the catalogue is removed from ALLOWED
    machinery = set(_machinery())
    for relpath in ALLOWED:
        assert relpath in machinery, relpath
        assert catalogue_imports((ROOT / relpath).read_text(), relpath), relpath
