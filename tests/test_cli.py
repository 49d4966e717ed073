"""The console script: the bounds subcommand prints the paper's numbers; errors are clear."""

from fti_analysis.cli import main


def test_bounds_default_prints_fig3_bound(capsys):
    assert main(["bounds"]) == 0
    out = capsys.readouterr().out
    assert "eta < 0.7500" in out


def test_bounds_paper_lists_every_design_point(capsys):
    assert main(["bounds", "--paper"]) == 0
    out = capsys.readouterr().out
    assert "eta < 0.6875" in out and "eta < 0.6667" in out


def test_bounds_bad_input_exits_2_with_parameter_name(capsys):
    assert main(["bounds", "--b", "-3"]) == 2
    assert "b must be positive" in capsys.readouterr().err


def test_errata_writes_the_generated_table_between_the_markers(tmp_path, capsys):
    from fti_analysis.errata import errata_markdown

    readme = tmp_path / "README.md"
    readme.write_text("a\n<!-- errata:start -->\nold\n<!-- errata:end -->\nb\n")
    assert main(["errata", "--readme", str(readme)]) == 0
    assert errata_markdown() in capsys.readouterr().out
    text = readme.read_text()
    assert "\nold\n" not in text and text.startswith("a\n<!-- errata:start -->\n| Eq. |")


def test_claims_with_a_missing_seeds_file_is_a_clear_error(tmp_path, capsys):
    assert main(["claims", "--seeds", str(tmp_path / "nope.csv")]) == 2
    assert "--seeds: no such file" in capsys.readouterr().err
