"""The console script: the bounds subcommand prints the paper's numbers; errors are clear."""

import pytest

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


def test_bounds_prints_exact_bounds_beside_taylor_and_warns_when_taylor_is_unsafe(capsys):
    """m = 5, b = 800 at 500 Hz on ke = 2e5: Taylor 0.2424 > exact digital 0.2288."""
    from fti_analysis.stability import exact_eta_bound

    assert main(["bounds", "--m", "5", "--b", "800", "--lam", "0.002", "--ke", "2e5"]) == 0
    out = capsys.readouterr().out
    assert "eta < 0.2424" in out
    assert f"eta* = {exact_eta_bound(5, 800, 2e5, 0.002, 'digital'):.4f}" in out
    assert "eta* = 0.2288" in out
    assert f"eta* = {exact_eta_bound(5, 800, 2e5, 0.002, 'sampled'):.4f}" in out
    assert "warning: the Taylor bound 0.2424 exceeds the exact digital bound 0.2288" in out
    assert "exact sampled bound" not in out  # 0.2551 > 0.2424: no warning for that one


def test_bounds_with_rate_sensor_and_range_uses_the_implemented_loop(capsys):
    from fti_analysis.design import ForceLoop, Sensor

    argv = [
        "bounds",
        "--m",
        "50",
        "--b",
        "1571",
        "--ke",
        "1e4:1e5",
        "--rate",
        "1000",
        "--sensor-cutoff",
        "31.25",
        "--sensor-delay",
        "1",
        "--update",
        "immediate",
    ]
    assert main(argv) == 0
    out = capsys.readouterr().out
    loop = ForceLoop(50, 1571, 0.005, T=0.001, update="immediate", sensor=Sensor(31.25, 1))
    eta, ke = loop.eta_bound_over(1e4, 1e5)
    assert f"eta* = {eta:.4f}  (worst at ke = {ke:.4g} N/m)" in out
    assert "1000 Hz, update immediate, sensor low-pass 31.25 Hz, 1-tick delay" in out


@pytest.mark.parametrize(
    "extra, text",
    [
        (["--ke", "1e5:1e4"], "--ke: LO must not exceed HI"),
        (["--ke", "abc"], "--ke must be a number"),
        (["--ke", "-4"], "--ke must be positive"),
        (["--rate", "300"],
         "--rate 300.0 Hz with --lam 0.005 s: lam must be an integer multiple of T"),
        (["--rate", "0"], "--rate must be a positive"),
        (["--sensor-cutoff", "-1"], "--sensor-cutoff must be positive"),
        (["--sensor-delay", "-2"], "--sensor-delay must be >= 0"),
    ],
)
def test_bounds_and_design_bad_loop_options_exit_2_naming_them(extra, text, capsys):
    for cmd in ("bounds", "design"):
        assert main([cmd, *extra]) == 2
        assert text in capsys.readouterr().err


def test_design_json_is_the_library_design(capsys):
    import json

    from fti_analysis.design import ForceLoop, Sensor

    argv = [
        "design",
        "--m",
        "50",
        "--b",
        "1571",
        "--lam",
        "0.005",
        "--rate",
        "200",
        "--ke",
        "1e4:1e5",
        "--sensor-cutoff",
        "31.25",
        "--sensor-delay",
        "1",
        "--json",
    ]
    assert main(argv) == 0
    got = json.loads(capsys.readouterr().out)
    ref = ForceLoop(50, 1571, 0.005, T=0.005, sensor=Sensor(31.25, 1)).design(1e4, 1e5)
    assert got["eta_star"] == ref.eta_star and got["eta"] == ref.eta
    assert got["b_range"] == list(ref.b_range)
    assert got["loop"]["sensor_delay_samples"] == 1


def test_design_table_flags_the_sec_viii_range_as_unstable_with_the_jr3_sensor(capsys):
    argv = ["design", "--sensor-cutoff", "31.25", "--sensor-delay", "1"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "recommended eta            none: unstable for every eta" in out
    assert "Taylor bound (32)          0.1358  (UNSAFE: above eta*)" in out


def test_bounds_and_design_take_the_tdc_inner_loop(capsys):
    import json

    from fti_analysis.design import ForceLoop, Sensor

    tdc = [
        "--sensor-cutoff",
        "31.25",
        "--sensor-delay",
        "1",
        "--inner",
        "tdc",
        "--robot-mass",
        "15.78",
        "--model-mass",
        "14.78",
    ]
    assert main(["bounds", "--m", "50", "--b", "1571", "--ke", "1e4:1e6", *tdc]) == 0
    loop = ForceLoop(
        50, 1571, 0.005, sensor=Sensor(31.25, 1), inner="tdc", robot_mass=15.78, model_mass=14.78
    )
    eta, ke = loop.eta_bound_over(1e4, 1e6)
    out = capsys.readouterr().out
    assert f"eta* = {eta:.4f}  (worst at ke = {ke:.4g} N/m)" in out
    assert "TDC inner loop on 15.78 kg (model 14.78 kg)" in out
    assert main(["design", *tdc, "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["loop"]["inner"] == "tdc" and got["eta_star"] == loop.eta_bound_over(1e4, 1e6)[0]
    assert main(["bounds", "--robot-mass", "3"]) == 2
    assert "--robot-mass and --model-mass need --inner tdc" in capsys.readouterr().err
    assert main(["bounds", "--inner", "tdc"]) == 2
    assert "needs robot_mass" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, message",
    [
        (["figures", "fig1", "--out", "/proc/x", "--no-cache"], "--out: cannot create the folder"),
        (["figures", "fig1", "--out", "FILE", "--no-cache"], "'FILE' is a file, not a folder"),
        (["figures", "fig1", "--readme", "/nonexistent.md", "--out", "NEW", "--no-cache"],
         "--readme: no such file '/nonexistent.md'"),
        (["claims", "--out", "/proc/x/claims.md", "--no-cache"],
         "--out: the folder of '/proc/x/claims.md' does not exist"),
        (["claims", "--readme", "FILE", "--no-cache"], "--readme: 'FILE' has no <!-- claims:start"),
        (["sensitivity", "--out", "/proc/x"], "--out: cannot create the folder"),
        (["sensitivity", "--workers", "0", "--out", "NEW"], "--workers must be >= 1, got 0"),
        (["sensitivity", "--store", "/proc/x/s.csv", "--out", "NEW"],
         "store: the folder of '/proc/x/s.csv' does not exist"),
        (["sensitivity", "--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "1",
          "--out", "NEW"], "no Dask scheduler answered at 'tcp://127.0.0.1:9' within 1 s"),
        (["seeds", "--workers", "0", "--out", "NEW"], "--workers must be >= 1, got 0"),
        (["montecarlo", "exp_wavy", "--out", "NEW"], "EXPERIMENT must be one of exp_flat"),
        (["montecarlo", "exp_flat", "--n", "0", "--out", "NEW"], "--n must be >= 1, got 0"),
        (["montecarlo", "exp_flat", "--vary", "colour=uniform:0:1", "--out", "NEW"],
         "--vary: unknown field 'colour'; known: ke, eta, friction"),
        (["montecarlo", "exp_flat", "--vary", "ke=gauss:1e5:2", "--out", "NEW"],
         "--vary ke: unknown distribution 'gauss'; known: uniform, loguniform"),
        (["montecarlo", "exp_flat", "--vary", "ke=uniform:2e5:1e5", "--out", "NEW"],
         "--vary ke: uniform: LO must not exceed HI, got 200000.0 > 100000.0"),
        (["montecarlo", "exp_flat", "--vary", "ke=lognormal:1e5", "--out", "NEW"],
         "--vary ke: the distribution must read KIND:A:B"),
        (["montecarlo", "exp_flat", "--vary", "ke=lognormal:x:0.5", "--out", "NEW"],
         "--vary ke: lognormal:MEDIAN:SIGMA"),
        (["montecarlo", "exp_flat", "--vary", "ke", "--out", "NEW"],
         "--vary must read FIELD=KIND:A:B, got 'ke'"),
        (["montecarlo", "exp_flat", "--vary", "ke=normal:1e5:nan", "--out", "NEW"],
         "normal second number must be finite (no NaN or infinity), got nan"),
        (["montecarlo", "exp_flat", "--vary", "eta=uniform:0:1", "--vary", "eta=uniform:0:2",
          "--out", "NEW"], "--vary: 'eta' is given twice"),
        (["montecarlo", "exp_flat", "--serial", "--scheduler", "tcp://127.0.0.1:9",
          "--out", "NEW"], "--serial and --scheduler"),
        (["seeds", "--out", "/proc/x/s.csv"], "--out: cannot create the folder '/proc/x'"),
        (["errata", "--readme", "/nonexistent.md"], "--readme: no such file"),
    ],
)  # fmt: skip
def test_output_paths_are_checked_before_any_work(tmp_path, capsys, monkeypatch, argv, message):
    """A bad --out/--readme/--workers/--vary/--scheduler is "fti-analysis: error: ..."
    with exit 2 at once: no traceback, no simulation first (each would fail the test),
    no folder made."""
    from fti_analysis.paper import experiments, montecarlo, runs

    def no_work(*args, **kwargs):
        raise AssertionError("a simulation started before the arguments were checked")

    for module, name in ((runs, "run"), (experiments, "seed_distribution"),
                         (experiments, "sensitivity"), (montecarlo, "montecarlo"),
                         (experiments, "run_experiment")):  # fmt: skip
        monkeypatch.setattr(module, name, no_work)
    afile = tmp_path / "afile"
    afile.write_text("no markers here\n")
    new = tmp_path / "new"
    argv = [str(afile) if a == "FILE" else str(new) if a == "NEW" else a for a in argv]
    message = message.replace("FILE", str(afile))
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("fti-analysis: error: ") and message in err
    assert not new.exists()


def test_version_is_the_installed_distributions(capsys):
    from importlib.metadata import version

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"fti-analysis {version('fti-analysis')}"
