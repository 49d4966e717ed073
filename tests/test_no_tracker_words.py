"""The project speaks of itself: no tracker words ("issue") in the package, the notebooks,
the README, the documentation, the committed results, the benchmarks or the CLI's output."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
WORD = re.compile(r"\bissues?\b", re.IGNORECASE)
PLACES = [
    *sorted((ROOT / "fti_analysis").rglob("*.py")),
    *sorted((ROOT / "notebooks").glob("*.py")),
    *sorted((ROOT / "notebooks").glob("*.ipynb")),
    *sorted((ROOT / "benchmarks").rglob("*.py")),
    *sorted((ROOT / "benchmarks" / "results").glob("*.txt")),
    *sorted((ROOT / "tools").glob("*.py")),
    *[p for p in sorted((ROOT / "figures").rglob("*")) if p.suffix in (".md", ".json", ".csv")],
    ROOT / "README.md",
    *[  # the documentation's sources, not its build outputs (docs/_build, docs/_notebooks)
        p
        for p in sorted((ROOT / "docs").rglob("*.md"))
        if not any(part.startswith("_") for part in p.relative_to(ROOT / "docs").parts)
    ],
    *sorted((ROOT / "docs").glob("*.py")),
]


def test_the_places_exist():
    assert len(PLACES) > 100 and (ROOT / "README.md") in PLACES


@pytest.mark.parametrize("path", PLACES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_tracker_words_in(path):
    hits = [
        f"{i}: {line.strip()[:120]}"
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1)
        if WORD.search(line)
    ]
    assert not hits, hits


def test_no_tracker_words_in_the_cli_help(capsys):
    from fti_analysis.cli import build_parser

    parser = build_parser()
    texts = [parser.format_help()]
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    texts += [p.format_help() for p in sub.choices.values()]
    assert len(texts) > 8
    for text in texts:
        assert not WORD.search(text), text
