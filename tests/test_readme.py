"""The README is the front door: its Python examples run, and the numbers it quotes are current."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
BLOCKS = re.findall(r"```python\n(.*?)```", README, flags=re.S)


def test_readme_has_python_examples():
    assert len(BLOCKS) >= 4


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_python_example_runs(index):
    exec(compile(BLOCKS[index], f"README.md python block {index}", "exec"), {})


def test_readme_quoted_numbers_match_the_library():
    from fti_analysis import closed_loop as cl
    from fti_analysis.scenarios import run
    from fti_analysis.stability import exact_eta_bound, taylor_eta_bound

    assert "# 0.75, the bound (32)" in README
    assert round(taylor_eta_bound(m=1.0, b=600.0, lam=0.005), 4) == 0.75
    assert "# 0.7931, no Taylor step" in README
    assert round(exact_eta_bound(1.0, 600.0, 40_000.0, 0.005), 4) == 0.7931
    assert exact_eta_bound(1.0, 600.0, 40_000.0, 0.005, model="digital") == 0.0
    assert "exact η* of the robot loop: 0.782" in README
    op = cl.operating_point("fig8", T=0.001)
    assert round(cl.closed_loop_eta_bound(cl.linearize(op)), 3) == 0.782
    assert "# ≈ 0.15 N" in README
    assert abs(run("fig8").metrics["mean_err_flank1"] - 0.15) < 0.01


def _section(marker: str) -> str:
    start, end = f"<!-- {marker}:start -->\n", f"\n<!-- {marker}:end -->"
    return README[README.index(start) + len(start) : README.index(end)]


def test_readme_errata_table_is_generated_from_errata():
    from fti_analysis.errata import errata, errata_markdown

    section = _section("errata")
    assert section == errata_markdown()
    assert section.count("\n| (") == len(errata())  # one row per erratum
