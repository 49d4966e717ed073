"""Scenarios carry the paper's numbers; the 200 Hz runs behave as the 'digital' model says."""

import numpy as np
import pytest

from fti_analysis.cli import main
from fti_analysis.paper.scenarios import SCENARIOS, run, scenario
from fti_analysis.stability import stability_verdict

# The paper's numbers, typed from Sec. VII (not read from the code under test).
PAPER = {
    "fig2_tdc": dict(b=(500, 40, 500), k=(300, 100, 300), eta=0.0, ke="49"),
    "fig3_eta0.75": dict(b=(600, 20, 20), k=(500, 100, 100), eta=0.75, ke="50"),
    "fig3_eta0.2": dict(b=(600, 20, 20), k=(500, 100, 100), eta=0.2, ke="50"),
    "fig3_eta0.05": dict(b=(600, 20, 20), k=(500, 100, 100), eta=0.05, ke="50"),
    "fig7": dict(b=(440, 40, 440), k=(300, 100, 300), eta=0.0, ke="51"),
    "fig8": dict(b=(440, 40, 440), k=(300, 100, 300), eta=0.3, ke="51"),
    "fig10_b200": dict(b=(200, 20, 20), eta=0.0, ke="52"),
    "fig10_b400": dict(b=(400, 20, 20), eta=0.0, ke="52"),
    "fig11_eta0.67": dict(b=(400, 20, 20), eta=0.67, ke="52"),
    "fig11_eta0.8": dict(b=(400, 20, 20), eta=0.8, ke="52"),
}


@pytest.mark.parametrize("name", sorted(PAPER))
def test_scenario_uses_the_papers_gains_rate_and_stiffness(name):
    sc, p = scenario(name), PAPER[name]
    assert sc.gains.b == p["b"]
    if "k" in p:
        assert sc.gains.k == p["k"]
    assert sc.gains.k_contact == (0, 100, 100)  # K at contact, every section
    assert sc.gains.m == (1.0, 1.0, 1.0)  # M = I
    assert sc.eta == p["eta"] and sc.stiffness == p["ke"]
    assert sc.lam == 0.005 and sc.fd == 20.0


def test_fig6_and_fig8_use_the_papers_position_inaccuracies():
    assert [scenario(f"fig6_dxe{d}").dxe for d in ("0.03", "0.06", "0.1")] == [0.03, 0.06, 0.1]
    assert scenario("fig8").dxe == 0.03 and scenario("fig8").depth == 0.02


def test_crack_flanks_move_the_wall_at_0_02_m_per_s_as_the_papers_8_8_n_assumes():
    res = run("fig7")
    for t0, t1, sign in ((3.6, 4.4, 1.0), (4.6, 5.4, -1.0)):
        w = (res.t >= t0) & (res.t < t1)
        slope = np.polyfit(res.t[w], res.xe[w], 1)[0]
        assert slope == pytest.approx(sign * 0.02, rel=0.02)


def test_halving_the_controller_period_changes_the_force_by_under_0_2_n_rms():
    a = run("fig8", duration=5.0)
    b = run("fig8", duration=5.0, T=0.0005)
    assert np.sqrt(np.mean((a.f_press - b.f_press[::2]) ** 2)) < 0.2
    assert b.metrics["rms_flank1"] == pytest.approx(a.metrics["rms_flank1"], rel=0.05)


@pytest.mark.parametrize("name", ["fig3_eta0.2", "fig2_tdc", "fig10_b200"])
def test_whole_controller_at_200_hz_behaves_as_the_digital_model_predicts(name):
    # the "digital" model assumes the inner loop realizes V exactly: model="exact"
    sc = scenario(name)
    b = sc.gains.b[0]
    predicted = stability_verdict(max(sc.eta, 0.0), 1.0, b, 40_000.0, 0.005, model="digital")
    res = run(name, T=0.005, model="exact", duration=3.0)
    if predicted == "unstable":
        assert res.diverged, f"digital model: unstable for b = {b}, the run did not diverge"
    else:
        assert not res.diverged and abs(res.f_press[-1] - 20.0) < 1.0


def test_at_200_hz_the_nominal_model_tdc_does_not_diverge_where_the_digital_model_does():
    # a finding, not a paper claim: the missing 10 kg tool makes D^-1 D^ < 1, so the
    # time-delay loop realizes only part of V per period, which damps the loop
    assert stability_verdict(0.2, 1.0, 600.0, 40_000.0, 0.005, model="digital") == "unstable"
    res = run("fig3_eta0.2", T=0.005, duration=3.0)
    assert not res.diverged and res.metrics["rms_error"] < 1.0


def test_unknown_scenario_and_bad_overrides_raise_value_error():
    with pytest.raises(ValueError, match="unknown scenario 'fig99'"):
        scenario("fig99")
    with pytest.raises(ValueError, match="T must be positive"):
        run("fig8", T=-0.001)
    with pytest.raises(ValueError, match="b"):
        run(
            "fig8",
            gains=type(SCENARIOS["fig8"].gains)(b=(-1, 1, 1), k=(1, 1, 1), k_contact=(0, 1, 1)),
        )
    with pytest.raises(ValueError, match="model"):
        run("fig8", model="perfect")


def test_unknown_stiffness_raises_value_error_listing_the_schedules():
    # was a KeyError from the schedule table
    with pytest.raises(ValueError, match=r"^stiffness must be one of 49, 50, 51, 52, 40000"):
        run("fig8", stiffness="99")


def test_cli_figures_writes_fig1_and_rejects_unknown_names(tmp_path, capsys):
    assert main(["figures", "fig1", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "fig1.png").stat().st_size > 10_000
    assert "fig1:" in capsys.readouterr().out
    assert main(["figures", "fig99", "--out", str(tmp_path)]) == 2
    assert "unknown figure 'fig99'" in capsys.readouterr().err


def test_run_reports_progress_every_period_and_the_result_is_unchanged():
    seen = []
    res = run("fig8", duration=0.2, progress=lambda t, d: seen.append(t))
    ref = run("fig8", duration=0.2)
    assert len(seen) == len(res.t) == 201 and seen[-1] == pytest.approx(0.2)
    np.testing.assert_array_equal(res.f_press, ref.f_press)
    with pytest.raises(TypeError, match="progress"):
        run("fig8", duration=0.2, progress="bar")
