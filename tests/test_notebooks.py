"""The notebooks: each jupytext twin holds the same cells as its committed ``.ipynb``.

nbval executes the ``.ipynb`` files; the ``.py`` percent twins exist for readable diffs
and are kept out of pytest's collection (``collect_ignore_glob`` in the root
``conftest.py``), so a
notebook's assert can fail its own cell but never stop the collection of the suite.
"""

import subprocess
import sys
from pathlib import Path

import jupytext
import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def _cells(nb) -> list[tuple[str, str]]:
    return [(c.cell_type, c.source.strip()) for c in nb.cells]


def test_every_notebook_has_a_twin_and_every_twin_a_notebook():
    twins = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.py"))
    assert len(NOTEBOOKS) >= 6
    assert [p.stem for p in NOTEBOOKS] == [p.stem for p in twins]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_twin_cells_equal_the_notebook_cells(path):
    ipynb = _cells(nbformat.read(path, as_version=4))
    twin = _cells(jupytext.read(path.with_suffix(".py")))
    assert len(twin) == len(ipynb)
    for k, (a, b) in enumerate(zip(ipynb, twin, strict=True)):
        assert a == b, f"{path.name} cell {k} differs from its .py twin"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_committed_with_outputs_and_starts_inline(path):
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code[0].source.strip() == "%matplotlib inline"
    assert sum(bool(c.outputs) for c in code) >= len(code) // 2


def test_pytest_collects_the_notebooks_but_not_their_twins():
    out = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", "notebooks"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    items = [ln for ln in out.stdout.splitlines() if "::" in ln]
    assert {ln.split("::")[0] for ln in items} == {f"notebooks/{p.name}" for p in NOTEBOOKS}
