"""The generic machinery never imports the catalogue: no module outside ``fti_analysis/paper/``
imports ``fti_analysis.paper``, but for a short list of catalogue-facing entry points.

Imports are read with :mod:`ast` from every ``import``/``from ... import`` statement, at
module level or inside a function (``from ..paper import puma560`` in a method counts),
relative ones resolved against the file's package, and from ``importlib.import_module``
or ``__import__`` calls with a literal name.  Docstrings and doctests are text, not
imports: examples may use the paper's data.

Nor does a module import a private name (one leading underscore, not a dunder) from a
module of another subpackage than its own: what two subpackages share has a public,
documented name.  A top-level module (``stability``, ``sensor``, ``cli``, ...) is a
subpackage of its own; the shared private helpers of :data:`SHARED` are the exception.
When it was added this caught ``cli`` importing ``design._forceloop._minimise_over`` and
``design._report._num``, ``closed_loop`` importing ``analysis._loop._jacobian``,
``analysis._loop._scales`` and ``stability._min_damping``, ``errata`` importing
``derivation._require`` and ``sim._cenv`` importing ``env._surfaces._TANH_SMALL`` and
``sensor._NOISE_BLOCK`` (now ``minimise_over``, ``json_number``, ``loop_jacobian``,
``loop_state_scales``, ``min_damping_ratio``, ``require``, ``TANH_SMALL``,
``NOISE_BLOCK``).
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


# --- private names across subpackages -----------------------------------------------------

#: The shared top-level private helpers, whose private names any module may import.
SHARED = {
    "fti_analysis._validation": "one validation of arguments for every subpackage",
    "fti_analysis._smalllinalg": "small dense linear algebra of the loop maps",
    "fti_analysis._plotting": "the figures' common matplotlib set-up",
    "fti_analysis._sampled": "the sampled-loop closed forms behind stability and design",
    "fti_analysis._quasipoly": "the quasi-polynomial roots behind stability",
}


def _unit(module: str) -> str:
    """The subpackage a dotted module name belongs to: ``fti_analysis.<first part>``."""
    return ".".join(module.split(".")[:2])


def _module_of(relpath: str) -> str:
    parts = list(Path(relpath).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def private_crossings(source: str, relpath: str) -> list[tuple[int, str]]:
    """``(line, "module.name")`` of every private name ``source`` imports across subpackages.

    A name imported with ``from X import _name`` (at module level or in a function,
    relative imports resolved) where X is in ``fti_analysis`` and X (or, for
    ``from fti_analysis import _mod``, the module ``_mod`` itself) belongs to another
    subpackage than the file, and is not one of :data:`SHARED`.
    """
    package = _package_of(relpath)
    own = _unit(_module_of(relpath))
    found = []
    for node in ast.walk(ast.parse(source, relpath)):
        if not isinstance(node, ast.ImportFrom):
            continue
        base = _resolve(node.level, node.module, package)
        if base != "fti_analysis" and not base.startswith("fti_analysis."):
            continue
        for alias in node.names:
            if not _is_private(alias.name):
                continue
            owner = _unit(base if "." in base else f"{base}.{alias.name}")
            if owner != own and owner not in SHARED:
                found.append((node.lineno, f"{base}.{alias.name}"))
    return found


def _every_module() -> list[str]:
    return [p.relative_to(ROOT).as_posix() for p in sorted(PACKAGE.rglob("*.py"))]


@pytest.mark.parametrize(
    ("source", "relpath"),
    [
        ("from .design._report import _num", "fti_analysis/cli.py"),
        ("def f():\n    from .design._forceloop import _minimise_over\n", "fti_analysis/cli.py"),
        ("from .stability import ZETA_OSCILLATORY, _min_damping", "fti_analysis/closed_loop.py"),
        ("from ..sensor import _NOISE_BLOCK, SensorState", "fti_analysis/sim/_cenv.py"),
        ("from ..env._surfaces import _TANH_SMALL", "fti_analysis/sim/_cenv.py"),
        ("from fti_analysis.analysis._loop import _scales", "fti_analysis/closed_loop.py"),
        ("from ..design import _forceloop", "fti_analysis/explore/_tasks.py"),
        ("from .. import _arm_codegen", "fti_analysis/robot/serial.py"),
        ("from ..design._report import _num", "fti_analysis/paper/figures.py"),
        ("from ...design._report import _num", "fti_analysis/controller/laws/_pi.py"),
    ],
)
def test_the_detector_sees_a_private_name_imported_across_subpackages(source, relpath):
    assert private_crossings(source, relpath)


@pytest.mark.parametrize(
    ("source", "relpath"),
    [
        ("from ._forceloop import _min_damping_batch", "fti_analysis/design/_lawloop.py"),
        ("from ._lawloop import _x", "fti_analysis/design/_forceloop.py"),
        ("from ..._validation import _as_real_array", "fti_analysis/controller/laws/_pi.py"),
        ("from .._validation import _as_real_array", "fti_analysis/identify/_log.py"),
        ("from . import _quasipoly, _sampled", "fti_analysis/stability.py"),
        ("from .laws._pi import _y", "fti_analysis/controller/_tracking.py"),
        ("from .puma560 import _LINKS", "fti_analysis/paper/arm.py"),
        ("from ..design import ForceLoop", "fti_analysis/paper/figures.py"),
        ("from ..env._surfaces import TANH_SMALL", "fti_analysis/sim/_cenv.py"),
        ("from .design import __version__", "fti_analysis/cli.py"),
        ("from numpy._core import _x", "fti_analysis/cli.py"),
        ('""">>> from fti_analysis.sensor import _NOISE_BLOCK"""', "fti_analysis/x.py"),
    ],
)
def test_the_detector_ignores_public_names_and_names_of_the_same_subpackage(source, relpath):
    assert not private_crossings(source, relpath)


def test_no_module_imports_a_private_name_of_another_subpackage():
    offenders = {}
    for relpath in _every_module():
        hits = private_crossings((ROOT / relpath).read_text(), relpath)
        if hits:
            offenders[relpath] = hits
    assert not offenders, f"private names imported across subpackages: {offenders}"


def test_every_shared_helper_exists():
    for module in SHARED:
        assert (ROOT / (module.replace(".", "/") + ".py")).is_file(), module
