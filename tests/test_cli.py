"""The console script: the bounds subcommand prints the paper's numbers; errors are clear."""

from pathlib import Path

import pytest

from fti_analysis.cli import main
from fti_analysis.stability import ZETA_OSCILLATORY

ROOT = Path(__file__).resolve().parents[1]
README = str(ROOT / "README.md")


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
        (
            ["--rate", "300"],
            "--rate 300.0 Hz with --lam 0.005 s: lam must be an integer multiple of T",
        ),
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
        "3142",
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
    ref = ForceLoop(50, 3142, 0.005, T=0.005, sensor=Sensor(31.25, 1)).design(1e4, 1e5)
    # printed to 10 significant digits (the digits past the bound's accuracy are the kernel's)
    assert got["eta_star"] == float(f"{ref.eta_star:.10g}") and got["feasible"]
    assert got["eta"] == pytest.approx(ref.eta, rel=1e-9, abs=0)
    assert got["b_range"] == pytest.approx(list(ref.b_range), rel=1e-9, abs=0)
    assert got["loop"]["sensor_delay_samples"] == 1


def test_design_table_flags_the_sec_viii_range_as_unstable_with_the_jr3_sensor(capsys):
    argv = ["design", "--sensor-cutoff", "31.25", "--sensor-delay", "1"]
    assert main(argv) == 1  # infeasible: no eta is stable over the whole range
    cap = capsys.readouterr()
    out = " ".join(cap.out.split())
    assert "recommended eta none: unstable for every eta" in out
    assert "Taylor bound (32) 0.1358 (UNSAFE: above eta*)" in out
    assert cap.err.startswith(
        "fti-analysis: infeasible design: the loop is unstable for every eta > 0 at ke = 1.376e+05"
    )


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
    assert got["loop"]["inner"] == "tdc"
    assert got["eta_star"] == pytest.approx(loop.eta_bound_over(1e4, 1e6)[0], rel=1e-9, abs=0)
    assert main(["bounds", "--robot-mass", "3"]) == 2
    assert "--robot-mass and --model-mass need --inner tdc" in capsys.readouterr().err
    assert main(["bounds", "--inner", "tdc"]) == 2
    assert "needs robot_mass" in capsys.readouterr().err


# -- the approach: design --approach-speed, --b-range/--m-range, bounds --eta -----------

#: the KR210-like loop of tests/test_approach_robot.py on the ideal inner loop: m = 200 kg,
#: b = 6000 N s/m, 500 Hz, lam = 2 ms, the JR3-like sensor, a 2e5 N/m wall
KR210_LIKE = ["--m", "200", "--b", "6000", "--lam", "0.002", "--rate", "500",
              "--sensor-cutoff", "31.25", "--sensor-delay", "1", "--ke", "2e5"]  # fmt: skip


def _kr210_like():
    from fti_analysis.design import ForceLoop, Sensor

    return ForceLoop(200.0, 6000.0, 0.002, sensor=Sensor(31.25, 1))


def _number_after(text: str, label: str) -> float:
    """The first number after ``label`` in ``text``."""
    import re

    return float(re.search(re.escape(label) + r"\s*([-+0-9.e]+)", text)[1])


@pytest.fixture
def one_blas_thread():
    """The library calls of these tests on one BLAS thread, as the command runs them
    (the same numbers, several times faster on a loaded machine)."""
    from fti_analysis.cli import _one_blas_thread

    with _one_blas_thread():
        yield


def test_design_approach_speed_prints_the_speed_limit_its_eta_keeps(capsys, one_blas_thread):
    """10 mm/s: the recommended eta keeps contact (its limit, recomputed here, is the one
    printed and above 10 mm/s; the response at 10 mm/s does not leave the wall) and keeps
    the damping; the row is the library's "approach speed limit" row."""
    assert main(["design", *KR210_LIKE, "--approach-speed", "0.01"]) == 0
    out = capsys.readouterr().out
    eta = _number_after(out, "recommended eta")
    printed = _number_after(out, "approach speed limit") / 1e3  # mm/s, 4 significant digits
    assert "mm/s without contact loss (worst at ke = 2e+05 N/m; asked 10 mm/s)" in out
    assert "approach: 10 mm/s asked, f_d = 20 N, contact when the measured force exceeds 1 N" in out
    loop = _kr210_like()
    limit = loop.approach_speed_limit(eta, 2e5, 2e5)
    assert printed == pytest.approx(limit, rel=1e-3) and limit > 0.01
    assert loop.approach_response(eta, 2e5, speed=0.01).contact_losses == 0
    assert loop.damping(eta, 2e5) >= ZETA_OSCILLATORY - 1e-3  # eta printed to 4 digits
    # the damping's own recommendation loses contact at 10 mm/s: the design moved eta
    plain = loop.design(2e5, 2e5)
    assert loop.approach_speed_limit(plain.eta, 2e5, 2e5) < 0.01 and eta < plain.eta


def test_design_approach_speed_infeasible_exits_1_with_a_slower_approach_among_the_remedies(
    capsys, one_blas_thread
):
    """40 mm/s bounces off for every damped eta tried: exit 1, the remedies on stderr (a
    slower approach, a larger b, none by rate or sensor), the JSON with the new fields;
    the best limit is one that the library gives at a damped eta, and the impact at
    40 mm/s loses contact there."""
    import json

    assert main(["design", *KR210_LIKE, "--approach-speed", "0.04", "--json"]) == 1
    cap = capsys.readouterr()
    got = json.loads(cap.out)
    assert got["feasible"] is False and got["eta"] is None and got["approach_speed"] == 0.04
    assert got["approach_ke"] == 2e5 and got["reason"].startswith("no eta keeps contact")
    kinds = [r["parameter"] for r in got["remedies"]]
    assert kinds == ["approach_speed", "b", "rate_hz", "cutoff_hz"]
    slower, larger_b, rate, sensor = got["remedies"]
    assert slower["value"] == got["approach_speed_limit"] and rate["value"] is None
    assert sensor["value"] is None and larger_b["value"] > 6000
    err = cap.err.splitlines()
    assert err[0].startswith("fti-analysis: infeasible design: no eta keeps contact at an "
                             "approach speed of 40 mm/s")  # fmt: skip
    assert f"fti-analysis:   a slower approach: {slower['text']}" in err
    assert f"fti-analysis:   a larger b: {larger_b['text']}" in err
    # the best limit: the damped eta the reason names, recomputed
    loop = _kr210_like()
    eta = _number_after(got["reason"], "(eta =")
    assert loop.damping(eta, 2e5) >= ZETA_OSCILLATORY
    limit = loop.approach_speed_limit(eta, 2e5, 2e5)
    assert got["approach_speed_limit"] == pytest.approx(limit, rel=1e-3) and limit < 0.04
    assert loop.approach_response(eta, 2e5, speed=0.04).contact_losses >= 1
    # the larger b keeps contact at 40 mm/s with its own recommended eta
    from fti_analysis.design import ForceLoop

    wide = ForceLoop(200.0, larger_b["value"], 0.002, sensor=loop.sensor)
    d = wide.design(2e5, 2e5)
    assert d.feasible and wide.approach_speed_limit(d.eta, 2e5, 2e5) > 0.04


def test_design_b_range_and_m_range_search_the_impedance(capsys, one_blas_thread):
    """--b-range: 7 log-spaced b, the design returned keeps contact at 40 mm/s (checked
    here) with a b of the grid; --m-range alone: 5 m, the fastest-decaying feasible one."""
    import json

    import numpy as np

    argv = ["design", *KR210_LIKE, "--approach-speed", "0.04", "--b-range", "6000:30000"]
    assert main([*argv, "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    grid = np.geomspace(6000.0, 30000.0, 7)
    assert [r["b"] for r in got["impedance_search"]] == pytest.approx(list(grid), rel=1e-9)
    b = got["loop"]["b"]
    assert got["feasible"] and min(abs(grid / b - 1)) < 1e-9 and got["loop"]["m"] == 200
    from fti_analysis.design import ForceLoop, Sensor

    chosen = ForceLoop(200.0, b, 0.002, sensor=Sensor(31.25, 1))
    limit = chosen.approach_speed_limit(got["eta"], 2e5, 2e5)
    assert got["approach_speed_limit"] == pytest.approx(limit, rel=1e-3) and limit > 0.04
    assert chosen.damping(got["eta"], 2e5) >= ZETA_OSCILLATORY
    assert main(["design", *KR210_LIKE, "--m-range", "100:300", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    rows = got["impedance_search"]
    assert [r["m"] for r in rows] == pytest.approx(list(np.geomspace(100, 300, 5)), rel=1e-9)
    best = max((r for r in rows if r["feasible"]), key=lambda r: r["decay_rate"])
    assert got["loop"]["m"] == pytest.approx(best["m"], rel=1e-9)
    ref = ForceLoop(best["m"], 6000.0, 0.002, sensor=Sensor(31.25, 1)).design(2e5, 2e5)
    assert got["eta"] == pytest.approx(ref.eta, rel=1e-9) and got["approach_speed"] is None


def test_bounds_eta_prints_the_approach_speed_limit(capsys, one_blas_thread):
    """--eta 0.00337 on the KR210-like loop: stable, and the limit over 1.5e5..2e5 N/m is
    the library's to the 3 digits printed (about 12.4 mm/s, worst at the stiff end)."""
    assert main(["bounds", *KR210_LIKE[:-1], "1.5e5:2e5", "--eta", "0.00337"]) == 0
    out = capsys.readouterr().out
    loop = _kr210_like()
    lim = loop.approach_speed_limit(0.00337, 1.5e5, 2e5, full_output=True)
    printed = _number_after(out, "approach speed limit:") / 1e3
    assert printed == pytest.approx(lim.speed, rel=5e-3)  # 3 significant digits
    assert f"mm/s (worst at ke = {lim.ke:.4g} N/m)" in out and 1.5e5 <= lim.ke <= 2e5
    assert f"stable (digital eta* = {loop.eta_bound_over(1.5e5, 2e5)[0]:.4f})" in out
    assert "At eta = 0.00337 (--eta), over ke = 150000 .. 200000 N/m:" in out
    # an eta above eta*: unstable, and no approach speed keeps contact
    assert main(["bounds", *KR210_LIKE, "--eta", "0.05"]) == 0
    out = capsys.readouterr().out
    assert "the loop as implemented: UNSTABLE (digital eta* = 0.0379)" in out
    assert "approach speed limit: none: the contact loop is not stable at eta=0.05" in out
    assert loop.approach_speed_limit(0.05, 2e5, 2e5) == 0.0


@pytest.mark.parametrize(
    "argv, message",
    [
        (["design", "--approach-speed", "0"], "--approach-speed must be positive, got 0.0"),
        (["design", "--approach-speed", "-0.01"], "--approach-speed must be positive, got -0.01"),
        (["design", "--approach-speed", "nan"],
         "--approach-speed must be finite (no NaN or infinity), got nan"),
        (["design", "--approach-speed", "inf"],
         "--approach-speed must be finite (no NaN or infinity), got inf"),
        (["design", "--fd", "30"], "--fd needs --approach-speed (it describes the approach)"),
        (["design", "--approach-speed", "0.01", "--fd", "1", "--contact-threshold", "2"],
         "--fd must exceed --contact-threshold"),
        (["design", "--approach-speed", "0.01", "--contact-threshold", "-1"],
         "--contact-threshold must be non-negative, got -1.0"),
        (["design", "--b-range", "3000"], "--b-range must be LO:HI, got '3000'"),
        (["design", "--b-range", "9e3:3e3"], "--b-range: LO must not exceed HI, got '9e3:3e3'"),
        (["design", "--m-range", "a:b"], "--m-range must be LO:HI of numbers, got 'a:b'"),
        (["design", "--m-range", "0:50"], "--m-range must be positive and finite, got '0:50'"),
        (["bounds", "--eta", "-1"], "--eta must be non-negative, got -1.0"),
        (["bounds", "--eta", "nan"], "--eta must be finite (no NaN or infinity), got nan"),
        (["bounds", "--fd", "30", "--contact-threshold", "2"],
         "--fd and --contact-threshold need --eta (they describe the approach)"),
    ],
)  # fmt: skip
def test_bad_approach_options_exit_2_naming_them_before_any_work(argv, message, capsys,
                                                                 monkeypatch):  # fmt: skip
    from fti_analysis.design import ForceLoop

    def no_work(*args, **kwargs):
        raise AssertionError("the design started before the arguments were checked")

    monkeypatch.setattr(ForceLoop, "design", no_work)
    monkeypatch.setattr(ForceLoop, "approach_speed_limit", no_work)
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert err.startswith("fti-analysis: error: ") and message in err
    assert len(err.splitlines()) == 1 and out == ""


@pytest.mark.parametrize("option", ["--approach-speed", "--fd", "--contact-threshold"])
def test_approach_options_given_text_are_an_argparse_error_naming_them(option, capsys):
    with pytest.raises(SystemExit) as info:
        main(["design", "--approach-speed", "0.01", option, "fast"])
    assert info.value.code == 2
    assert f"argument {option}: invalid float value: 'fast'" in capsys.readouterr().err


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
        (["figures", "fig99", "--out", "NEW"], "unknown figure 'fig99'; known: fig1, fig2"),
        (["figures", "fig1", "--out", "/proc", "--no-cache"],
         "--out: cannot write in the folder '/proc'"),  # exists; os.access says yes to root
        (["figures", "fig1", "--out", "FILE/sub", "--no-cache"],
         "--out: cannot create the folder 'FILE/sub': 'FILE' is a file, not a folder"),
        (["figures", "fig7", "--out", "NEW", "--cache", "/proc/cache"],
         "--cache: cannot create the folder '/proc/cache'"),
        (["figures", "fig7", "--out", "NEW", "--cache", "FILE"],
         "--cache: 'FILE' is a file, not a folder"),
        (["claims", "--out", "FILE/claims.md", "--no-cache"],
         "--out: 'FILE' is a file, not a folder (in 'FILE/claims.md')"),
        (["claims", "--json", "/proc/claims.json", "--no-cache"],
         "--json: cannot write '/proc/claims.json' in its folder"),
        (["claims", "--out", "TMP/c.md", "--json", "TMP/c.md", "--no-cache"],
         "--out and --json name the same file"),
        (["claims", "--seeds", "FILE", "--no-cache"], "--seeds: no seed rows of 'exp_flat'"),
        (["claims", "--seeds", "TMP", "--no-cache"], "--seeds: 'TMP' is a folder, not a file"),
        (["claims", "--seeds", "README", "--no-cache"], "--seeds: not a CSV of fti-analysis seeds"),
        (["seeds", "--connect-timeout", "-1", "--out", "NEW/s.csv"],
         "--connect-timeout must be positive, got -1.0"),
        (["seeds", "--out", "TMP/s.csv", "--store", "TMP/s.csv"],
         "--store and --out name the same file"),
        (["sensitivity", "--store", "/proc/s.csv", "--out", "NEW"],
         "--store: cannot write '/proc/s.csv' in its folder"),
        (["sensitivity", "--out", "/proc"], "--out: cannot write in the folder '/proc'"),
        (["montecarlo", "exp_flat", "--store", "FILE", "--out", "NEW"],
         "--store: 'FILE' is not a sweep store"),
        (["montecarlo", "exp_flat", "--n", "3", "--out", "FILE/mc"],
         "--out: cannot create the folder 'FILE/mc': 'FILE' is a file, not a folder"),
        (["design", "--zeta-min", "1.5"], "--zeta-min must be below 1, got 1.5"),
        (["design", "--zeta-min", "-0.1"], "--zeta-min must be positive, got -0.1"),
    ],
)  # fmt: skip
def test_output_paths_are_checked_before_any_work(tmp_path, capsys, monkeypatch, argv, message):
    """A bad argument or output path (--out, --readme, --cache, --store, --seeds, --json,
    --workers, --vary, --scheduler, a figure name, --zeta-min) is "fti-analysis: error: ..."
    with exit 2 at once: no traceback, nothing printed or simulated first (each would fail
    the test), no folder or file made."""
    from fti_analysis.paper import claims, experiments, figures, montecarlo, runs

    def no_work(*args, **kwargs):
        raise AssertionError("a simulation started before the arguments were checked")

    for module, name in ((runs, "run"), (experiments, "seed_distribution"),
                         (experiments, "sensitivity"), (montecarlo, "montecarlo"),
                         (experiments, "run_experiment"), (figures, "save_figures"),
                         (claims, "evaluate_claims")):  # fmt: skip
        monkeypatch.setattr(module, name, no_work)
    afile = tmp_path / "afile"
    afile.write_text("no markers here\n")
    new = tmp_path / "new"
    names = {"FILE": str(afile), "NEW": str(new), "TMP": str(tmp_path), "README": README}

    def path(arg: str) -> str:  # FILE/sub -> <tmp>/afile/sub
        head, sep, rest = arg.partition("/")
        return names.get(head, head) + sep + rest

    argv = [path(a) for a in argv]
    for token, value in names.items():
        message = message.replace(f"'{token}", f"'{value}")
    before = sorted(tmp_path.rglob("*"))
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert err.startswith("fti-analysis: error: ") and message in err
    assert len(err.splitlines()) == 1 and out == ""  # nothing printed before the error
    assert not new.exists() and sorted(tmp_path.rglob("*")) == before  # nothing written


def test_the_folder_check_is_a_real_write_and_agrees_with_the_file_system(tmp_path, capsys):
    """A read-only folder: refused up front when a file cannot be made in it (any user but
    root); for root, who may write there, the figure is written (``os.access`` alone would
    answer "writable" for /proc as well, where nothing can be written)."""
    import os
    import stat

    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        try:
            (ro / "probe").write_text("x")
            (ro / "probe").unlink()
            writable = True
        except OSError:
            writable = False
        rc = main(["figures", "fig1", "--out", str(ro), "--no-cache", "--no-progress"])
        out, err = capsys.readouterr()
        if writable:  # root
            assert rc == 0 and (ro / "fig1.png").stat().st_size > 10_000
        else:
            assert rc == 2 and f"--out: cannot write in the folder '{ro}'" in err and out == ""
            assert not os.listdir(ro)
    finally:
        ro.chmod(stat.S_IRWXU)


def test_version_is_the_installed_distributions(capsys):
    from importlib.metadata import version

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"fti-analysis {version('fti-analysis')}"


# -- units in --help ------------------------------------------------------------------

UNIT = r"\[(kg|N s/m|N/m|N|m|m/s|s|Hz|controller ticks|dimensionless|count|integer)\]"
NUMBER_TEXT = {"--ke", "--vary", "--b-range", "--m-range"}  # numbers given as text:
# KE or LO:HI, FIELD=KIND:A:B


def _subparsers(parser):
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    return sub.choices


def _unitless(parsers) -> list[str]:
    """``"COMMAND --option"`` for each numeric option whose help names no unit."""
    import argparse
    import re

    bad = []
    for command, p in parsers.items():
        for a in p._actions:
            if not a.option_strings or isinstance(a, argparse._HelpAction):
                continue
            numeric = a.type in (int, float) or NUMBER_TEXT & set(a.option_strings)
            if numeric and not re.search(UNIT, a.help or ""):
                bad.append(f"{command} {a.option_strings[-1]}")
    return bad


def test_every_numeric_option_states_its_unit_in_the_help():
    from fti_analysis.cli import build_parser

    parsers = _subparsers(build_parser())
    assert set(parsers) >= {"bounds", "design", "figures", "claims", "seeds", "montecarlo"}
    numeric = sum(
        a.type in (int, float) for p in parsers.values() for a in p._actions if a.option_strings
    )
    assert numeric >= 20  # the walk sees the options (bounds alone has 7)
    assert _unitless(parsers) == []


def test_the_unit_check_flags_an_option_without_a_unit():
    import argparse

    p = argparse.ArgumentParser()
    p.add_argument("--mass", type=float, help="the mass")
    p.add_argument("--stiffness", type=float, help="stiffness [N/m]")
    p.add_argument("--ticks", type=int, help="a delay [ms]")  # not a unit the CLI uses
    p.add_argument("--ke", help="stiffness, LO:HI")
    p.add_argument("--name", help="no number")
    assert _unitless({"made-up": p}) == ["made-up --mass", "made-up --ticks", "made-up --ke"]


def test_the_help_says_what_each_symbol_of_the_paper_is():
    """m and b are the target impedance of (41), not the robot; lam is the adaptation
    period of (17); the robot's inertia is --robot-mass (the TDC inner loop)."""
    from fti_analysis.cli import build_parser

    parsers = _subparsers(build_parser())
    for command in ("bounds", "design"):
        helps = {a.option_strings[-1]: a.help for a in parsers[command]._actions if a.help}
        assert "target impedance inertia m of (41)" in helps["--m"]
        assert "not the robot's mass [kg]" in helps["--m"]
        assert "target impedance damping b of (41) [N s/m]" in helps["--b"]
        assert "adaptation period lambda of (17)" in helps["--lam"] and "[s]" in helps["--lam"]
        assert "environment stiffness k_e [N/m]" in helps["--ke"]
        assert "robot's effective inertia" in helps["--robot-mass"]
    text = parsers["montecarlo"].format_help()
    assert "update rate eta of (17) (dimensionless)" in text
    assert "ke: surface stiffness k_e (N/m)" in text


# -- progress ---------------------------------------------------------------------------


from _terminal import Terminal as _Terminal  # noqa: E402  (shared by the CLI tests)


def test_figures_show_a_progress_bar_on_a_terminal_only(tmp_path, capsys, monkeypatch):
    argv = ["figures", "fig1", "--out", str(tmp_path), "--no-cache"]
    tty = _Terminal()
    monkeypatch.setattr("sys.stderr", tty)
    assert main(argv) == 0
    assert "figures:" in tty.buffer.getvalue() and "1/1" in tty.buffer.getvalue()
    assert f"  fig1: {tmp_path / 'fig1.png'}" in capsys.readouterr().out
    quiet = _Terminal()
    monkeypatch.setattr("sys.stderr", quiet)
    assert main([*argv, "--no-progress"]) == 0
    assert quiet.buffer.getvalue() == ""
    assert "  fig1: " in capsys.readouterr().out
    monkeypatch.undo()
    assert main(argv) == 0  # stderr captured: not a terminal, no bar
    out, err = capsys.readouterr()
    assert err == "" and "  fig1: " in out


# -- claims -------------------------------------------------------------------------------


@pytest.fixture
def committed_claims():
    from fti_analysis.paper.claims import read_claims

    return read_claims(ROOT / "figures" / "claims.json")


@pytest.fixture
def claims_without_runs(monkeypatch, committed_claims):
    """``fti-analysis claims`` with its runs and their evaluation replaced by the committed
    claims (the evaluation itself is tests/test_claims.py's): the CLI's part only.  Yields
    the arguments each fake received."""
    from fti_analysis.paper import claims, runs

    seen = {"runs": [], "seeds": None}

    def results_for(names, cache=None, progress=None, **overrides):
        for name in names:
            progress(name, False)
            seen["runs"].append(name)
        return {name: None for name in names}

    def evaluate(results, experiments=True, seeds=None):
        assert list(results) == seen["runs"]  # each run asked for once, in this order
        seen["runs"], seen["evaluated"], seen["seeds"] = [], list(results), seeds
        return committed_claims

    monkeypatch.setattr(runs, "results_for", results_for)
    monkeypatch.setattr(claims, "evaluate_claims", evaluate)
    return seen


def test_claims_prints_one_row_per_claim_within_100_columns_then_the_summary(
    claims_without_runs, committed_claims, capsys, monkeypatch
):
    from fti_analysis.paper.claims import CLAIM_RUNS, EXPERIMENT_RUNS, claims_summary
    from fti_analysis.paper.experiments import read_sensitivity

    tty = _Terminal()
    monkeypatch.setattr("sys.stderr", tty)
    seeds = str(ROOT / "figures" / "seeds.csv")
    assert main(["claims", "--seeds", seeds, "--no-cache"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert claims_without_runs["evaluated"] == [*CLAIM_RUNS, *EXPERIMENT_RUNS]
    assert claims_without_runs["seeds"] == read_sensitivity(seeds)
    assert lines[0] == f"seed distribution of the experiments from {seeds}"
    assert lines[1] == "21 runs: 0 from the cache, 21 simulated"
    assert lines[-1] == claims_summary(committed_claims)
    assert lines[-1].startswith("21 of 25 claims reproduced; not reproduced: Fig. 6")
    assert max(len(s) for s in lines[2:]) <= 100 and not any("|" in s[:6] for s in lines)
    rows = [s.split() for s in lines[3:-1] if s[:3].strip().isdigit()]
    assert [int(r[0]) for r in rows] == list(range(1, 26))
    verdicts = [s[33 - 12 : 33 - 2].strip() for s in lines[3:-1] if s[:3].strip().isdigit()]
    assert verdicts == ["yes" if c.passed else "no" for c in committed_claims]
    assert verdicts.count("no") == 4
    assert "runs:" in tty.buffer.getvalue() and "/21" in tty.buffer.getvalue()


def test_claims_markdown_prints_the_table_the_files_hold(
    claims_without_runs, committed_claims, tmp_path, capsys
):
    from fti_analysis.paper.claims import claims_markdown, claims_summary, read_claims

    table = claims_markdown(committed_claims)
    readme = tmp_path / "README.md"
    readme.write_text("a\n<!-- claims:start -->\nold\n<!-- claims:end -->\nb\n")
    out_md, out_json = tmp_path / "claims.md", tmp_path / "claims.json"
    argv = ["claims", "--seeds", str(ROOT / "figures" / "seeds.csv"), "--no-cache",
            "--out", str(out_md), "--json", str(out_json), "--readme", str(readme)]  # fmt: skip
    assert main([*argv, "--markdown"]) == 0
    out = capsys.readouterr().out
    assert f"\n{table}\n{claims_summary(committed_claims)}\n" in out
    assert out_md.read_text() == table + "\n"  # as figures/claims.md
    assert read_claims(out_json) == committed_claims
    assert readme.read_text() == f"a\n<!-- claims:start -->\n{table}\n<!-- claims:end -->\nb\n"
    assert main(argv) == 0  # the rows on the terminal; the files the same markdown
    assert "| figure |" not in capsys.readouterr().out
    assert out_md.read_text() == table + "\n"
    # --summary writes the one-line summary between the README's claims-summary markers
    front = tmp_path / "FRONT.md"
    front.write_text("a\n<!-- claims-summary:start -->\nold\n<!-- claims-summary:end -->\nb\n")
    assert main([*argv, "--summary", str(front)]) == 0
    summary = claims_summary(committed_claims)
    assert front.read_text() == (
        f"a\n<!-- claims-summary:start -->\n{summary}\n<!-- claims-summary:end -->\nb\n"
    )
    capsys.readouterr()
    assert main([*argv, "--summary", str(readme)]) == 2  # it has no claims-summary markers
    assert "--summary: " in capsys.readouterr().err


def test_claims_text_of_the_committed_claims(committed_claims):
    """The rows of the 25 committed claims: numbered, yes/no as the verdict, no line over
    the width, each part cut to max_lines with "...", whole when there is room."""
    import re

    from fti_analysis.paper.claims import claims_text

    for width in (100, 72):
        lines = claims_text(committed_claims, width=width).splitlines()
        assert max(map(len, lines)) <= width and len(lines[0]) <= width
        firsts = [s for s in lines[1:] if re.match(r"^ *\d+  ", s)]
        assert len(firsts) == 25
        for i, (line, c) in enumerate(zip(firsts, committed_claims, strict=True), start=1):
            head = f"{i:>3}  {c.figure:<14}  {'yes' if c.passed else 'no':<10}  "
            assert line.startswith(head), (line, head)
            assert c.claim.startswith(line[len(head) :].removesuffix(" ..."))
    rows = _rows(claims_text(committed_claims))
    by_claim = dict(zip(range(25), rows, strict=True))
    # claim 24 (Fig. 17 settling): its measured text and its reason are cut at 2 lines
    c = committed_claims[23]
    assert not c.passed and len(by_claim[23]) == 1 + 2 + 2
    assert by_claim[23][2].endswith(" ...") and by_claim[23][4].endswith(" ...")
    assert by_claim[23][3].lstrip().startswith("why not: 20 of 20 seeds do not settle")
    # claim 4 (Fig. 3, reproduced): one line each, no reason
    assert [s.strip() for s in by_claim[3]] == [
        f"4  Fig. 3          yes         {committed_claims[3].claim}",
        f"measured: {committed_claims[3].measured}",
    ]
    # with room for everything, the parts are whole
    whole = _rows(claims_text(committed_claims, max_lines=20))
    for c, row in zip(committed_claims, whole, strict=True):
        text = " ".join(s.strip() for s in row)
        assert c.claim in text and f"measured: {c.measured}" in text and "..." not in text[-4:]
        if not c.passed:
            assert "why not: " + c.verdict.removeprefix("not reproduced: ") in text


def _rows(text: str) -> list[list[str]]:
    """The lines of each row of claims_text (a row starts with its number)."""
    import re

    rows: list[list[str]] = []
    for line in text.splitlines()[1:]:
        if re.match(r"^ *\d+  ", line):
            rows.append([])
        rows[-1].append(line)
    return rows


def test_claims_text_refuses_no_claims_and_a_narrow_width(committed_claims):
    from fti_analysis.paper.claims import claims_text

    with pytest.raises(ValueError, match="^claims must hold at least one claim"):
        claims_text([])
    with pytest.raises(ValueError, match="^width must be >= 60, got 40"):
        claims_text(committed_claims, width=40)
    with pytest.raises(ValueError, match="^max_lines must be >= 1, got 0"):
        claims_text(committed_claims, max_lines=0)
    with pytest.raises(TypeError, match="^width must be an integer"):
        claims_text(committed_claims, width="wide")


@pytest.mark.parametrize(
    "argv, module, name",
    [
        (["sensitivity", "--serial", "--out", "NEW"], "experiments", "sensitivity"),
        (["seeds", "--serial", "--n", "2", "--out", "NEW/s.csv"], "experiments",
         "seed_distribution"),
        (["montecarlo", "exp_flat", "--serial", "--n", "2", "--out", "NEW"], "montecarlo",
         "montecarlo"),
    ],
)  # fmt: skip
def test_sweeps_show_their_bar_on_a_terminal_only(tmp_path, monkeypatch, argv, module, name):
    """The sweep gets progress=True on a terminal, False with --no-progress or in a pipe."""
    import importlib
    import io

    class Started(Exception):
        pass

    seen = []

    def sweep(*args, progress=None, **kwargs):
        seen.append(progress)
        raise Started

    monkeypatch.setattr(importlib.import_module(f"fti_analysis.paper.{module}"), name, sweep)
    argv = [a.replace("NEW", str(tmp_path / "new")) for a in argv]
    for stderr, extra in ((_Terminal(), []), (_Terminal(), ["--no-progress"]), (io.StringIO(), [])):
        monkeypatch.setattr("sys.stderr", stderr)
        with pytest.raises(Started):
            main([*argv, *extra])
    assert seen == [True, False, False]


def test_an_interrupt_says_what_was_kept(tmp_path, capsys, monkeypatch):
    from fti_analysis.paper import figures

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(figures, "save_figures", interrupted)
    argv = ["figures", "fig1", "--out", str(tmp_path / "f")]
    assert main([*argv, "--cache", str(tmp_path / "c")]) == 130
    assert capsys.readouterr().err == (
        "fti-analysis: interrupted; finished runs are kept in the cache\n"
    )
    assert main([*argv, "--no-cache"]) == 130
    assert capsys.readouterr().err == "fti-analysis: interrupted\n"
