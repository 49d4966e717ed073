"""The package's public surface: explicit re-exports, lazy imports, no duplicate stacks."""

import importlib
import pkgutil
import subprocess
import sys

import pytest

import fti_analysis


def test_import_loads_neither_sympy_nor_python_control_nor_the_modules():
    code = (
        "import sys, fti_analysis; "
        "print(sorted(m for m in ('sympy', 'control', 'scipy', 'fti_analysis.sim', "
        "'fti_analysis.stability') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("name", sorted(fti_analysis.HEADLINES))
def test_each_headline_name_is_its_modules_own_public_name(name):
    module = importlib.import_module(f"fti_analysis.{fti_analysis.HEADLINES[name]}")
    assert name in module.__all__
    assert getattr(fti_analysis, name) is getattr(module, name)


def test_every_public_module_is_listed_and_every_listed_name_exists():
    found = {
        m.name
        for m in pkgutil.iter_modules(fti_analysis.__path__)
        if not m.name.startswith("_")
    }
    assert found == set(fti_analysis.MODULES)
    for mod in fti_analysis.MODULES:
        module = importlib.import_module(f"fti_analysis.{mod}")
        if mod == "cli":
            continue
        assert module.__all__, mod
        missing = [n for n in module.__all__ if not hasattr(module, n)]
        assert not missing, (mod, missing)
    with pytest.raises(AttributeError, match="has no attribute 'controllers'"):
        fti_analysis.controllers  # noqa: B018  (the old Sec. VII stack is gone)


@pytest.mark.parametrize("old", ["controllers", "simulate", "arm6", "controller6", "simulate6"])
def test_the_old_parallel_modules_are_gone(old):
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module(f"fti_analysis.{old}")
