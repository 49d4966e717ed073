"""The explorer's law selector: every law's numbers against its own LawLoop, built here.

References: each law's :class:`fti_analysis.design.LawLoop` built in this file from
the law's class and the parametrisation the explorer documents (that of
:func:`fti_analysis.paper.baselines.laws`: the critically damped target stiffness
b²/(4m), k_p(0) = 0.5/sqrt(ke_min ke_max), M = m with S from
:func:`~fti_analysis.controller.laws.stiffness_for_damping`, Franka's k_p = 1), a dense
scan of its spectral radius for the verdict, :class:`~fti_analysis.design.ForceLoop`
for Duan's law (whose declared form is Jung's literal one) and for the paper's law
after a round trip through the dropdown.
"""

from __future__ import annotations

import html
import math

import numpy as np
import pytest

from fti_analysis.controller.laws import (
    AdmittanceLaw,
    DuanLaw,
    FrankaForcePI,
    LaskyHsiaLaw,
    SerajiColbaughAdaptive,
    stiffness_for_damping,
)
from fti_analysis.design import ForceLoop, LawLoop, Sensor
from fti_analysis.explore import (
    APPROACH_PAPERS_ONLY,
    GAIN_SYMBOLS,
    LAWS,
    Explorer,
    LoopSettings,
    ScenarioTask,
    evaluate,
)
from fti_analysis.explore._views import LoopViews
from fti_analysis.stability import ZETA_OSCILLATORY

OTHER_LAWS = tuple(law for law in LAWS if law != "jung")

#: Sec. VII-C's crack loop (Fig. 8) and Sec. VIII's z axis with the JR3-like sensor on
#: the ideal inner loop; the robot's inertia and viscous damping along the axis for
#: Franka's PI are :func:`fti_analysis.paper.baselines.robot_axis`'s, rounded
#: (20.59 kg, 64.04 N s/m on the three-link arm; 8.5 kg, 17.03 N s/m on the PUMA 560).
CASES = {
    "sec7": dict(m=1.0, b=440.0, ke_min=4e4, ke_max=8e4, ke=8e4, rate_hz=1000.0, n_lam=5,
                 fd=20.0, robot_mass=20.59, robot_damping=64.04),
    "sec8": dict(m=50.0, b=1571.0, ke_min=1e4, ke_max=1e5, ke=1e5, rate_hz=200.0, n_lam=1,
                 cutoff_hz=31.25, delay=1, fd=20.0, robot_mass=8.5, robot_damping=17.03),
}  # fmt: skip

#: The certified bounds over the range, as measured here (the test checks them against
#: the LawLoops to 1e-12 and records them to 1e-4 relative).
BOUNDS = {
    ("sec7", "duan"): 0.787949,
    ("sec7", "lasky-hsia"): 0.0153454,
    ("sec7", "seraji-colbaugh-adaptive"): 0.0183571,
    ("sec7", "admittance"): 0.749437,
    ("sec7", "franka"): 2.33612,
    ("sec8", "duan"): 0.0394597,
    ("sec8", "lasky-hsia"): 6.54826e-4,
    ("sec8", "seraji-colbaugh-adaptive"): 3.56877e-4,
    ("sec8", "admittance"): 2.18768e-3,
    ("sec8", "franka"): 0.0,
}


def _reference(case: str, law: str, gain: float) -> LawLoop:
    """The law's LawLoop built from its class, independently of LoopSettings."""
    c = CASES[case]
    m, b, T = c["m"], c["b"], 1.0 / c["rate_hz"]
    lam = c["n_lam"] * T
    sensor = Sensor(c.get("cutoff_hz"), c.get("delay", 0))
    k = b * b / (4.0 * m)
    if law == "duan":
        return LawLoop(DuanLaw(m, b, gain, T, lam), sensor)
    if law == "lasky-hsia":
        return LawLoop(LaskyHsiaLaw(m, b, k, gain, T), sensor)
    if law == "seraji-colbaugh-adaptive":
        kp0 = 0.5 / math.sqrt(c["ke_min"] * c["ke_max"])
        return LawLoop(
            SerajiColbaughAdaptive(m, b, k, T, kp0=kp0, kv0=0.0, w_p=1.0, w_v=0.0,
                                   delta1=gain, delta2=0.0),
            sensor,
        )  # fmt: skip
    if law == "admittance":
        S = stiffness_for_damping(b, m, 1.0)
        return LawLoop(AdmittanceLaw(m, 1.0, S, T, eta=gain, lam=lam), sensor)
    assert law == "franka"
    return LawLoop(FrankaForcePI(1.0, gain, T), sensor, robot_mass=c["robot_mass"],
                   robot_damping=c["robot_damping"])  # fmt: skip


def _settings(case: str, law: str, gain: float) -> LoopSettings:
    c = dict(CASES[case])
    if law != "franka":
        c.pop("robot_damping")
    return LoopSettings(**c, eta=gain, law=law)


def _gain(case: str, law: str) -> float:
    """Half the law's bound (1.0 where the bound is 0: unstable for every gain)."""
    bound = BOUNDS[(case, law)]
    return 0.5 * bound if bound > 0 else 1.0


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("law", OTHER_LAWS)
def test_evaluate_gives_the_laws_own_lawloop_numbers(case, law):
    gain = _gain(case, law)
    s = _settings(case, law, gain)
    ref = _reference(case, law, gain)
    out = evaluate(s)
    c = CASES[case]
    bound, ke_worst = ref.gain_bound_over(c["ke_min"], c["ke_max"])
    assert out["law"] == law and out["gain_name"] == ref.law.gain_name == s.gain_name
    assert out["eta_bound"] == pytest.approx(bound, rel=1e-12, abs=1e-15)
    assert out["ke_worst"] == pytest.approx(ke_worst, rel=1e-12)
    assert out["eta_bound"] == pytest.approx(BOUNDS[(case, law)], rel=1e-4, abs=1e-12)
    assert out["eta_bound_nominal"] == pytest.approx(ref.gain_bound(c["ke"]), rel=1e-12)
    np.testing.assert_allclose(out["eta_curve"], ref.gain_bound(out["ke_grid"]), rtol=1e-12)
    poles, ref_poles = np.sort_complex(out["poles"]), np.sort_complex(ref.poles(c["ke"]))
    np.testing.assert_allclose(poles, ref_poles, rtol=1e-12, atol=1e-14)
    assert out["spectral_radius"] == pytest.approx(ref.spectral_radius(c["ke"]), rel=1e-12)
    zetas = np.asarray(ref.damping(out["ke_range_grid"]))
    assert out["damping"] == pytest.approx(zetas.min(), rel=1e-12, abs=1e-15)
    assert out["ke_limit"] == pytest.approx(ref.ke_limit(), rel=1e-12)
    step = ref.step_response(c["ke"], duration=1.0)
    np.testing.assert_allclose(out["step"].force, step.force, rtol=1e-12, atol=1e-12)
    crack = ref.crack_response(c["ke"], fd=c["fd"], depth=0.02, flank_time=1.0, duration=3.0)
    np.testing.assert_allclose(out["crack"].force_error, crack.force_error, rtol=1e-12,
                               atol=1e-9)  # fmt: skip
    # what is the paper's law's alone is left out, and says so
    assert out["taylor_bound"] is None
    assert out["approach"] is out["approach_limit"] is out["approach_margin"] is None
    assert out["approach_error"] == APPROACH_PAPERS_ONLY and "paper's law" in APPROACH_PAPERS_ONLY
    # the verdict follows the spectral radius: a dense scan of the range at the gain
    rho = np.asarray(ref.spectral_radius(np.geomspace(c["ke_min"], c["ke_max"], 33)))
    if out["verdict"] == "unstable":
        assert out["delay_margin"] == -1
        assert rho.max() >= 1.0 or out["spectral_radius"] >= 1.0
        assert s.gain_name in out["reason"]
    else:
        assert rho.max() < 1.0 and out["spectral_radius"] < 1.0
        assert (out["verdict"] == "oscillatory") == (out["damping"] < ZETA_OSCILLATORY)
        assert out["eta_margin"] == pytest.approx(bound / gain, rel=1e-12)
        assert out["delay_margin"] == ref.delay_margin(ke_worst, max_extra=16)


@pytest.mark.parametrize("law", OTHER_LAWS)
def test_the_verdict_turns_unstable_just_above_the_bound_and_names_the_gain(law):
    if BOUNDS[("sec7", law)] == 0.0:
        pytest.skip("no stable gain")
    bound = BOUNDS[("sec7", law)]
    above = evaluate(_settings("sec7", law, 1.02 * bound))
    below = evaluate(_settings("sec7", law, 0.98 * bound))
    assert above["verdict"] == "unstable" and below["verdict"] != "unstable"
    name = LoopSettings(**CASES["sec7"], law=law).gain_name
    assert above["reason"].startswith(f"{name} = ") and f">= {name}* = " in above["reason"]
    ref = _reference("sec7", law, 1.02 * bound)
    assert ref.spectral_radius(above["ke_worst"]) >= 1.0
    assert _reference("sec7", law, 0.98 * bound).spectral_radius(above["ke_worst"]) < 1.0


def test_duan_is_jungs_bound_and_franka_without_damping_has_none():
    # Duan's declared form is Jung's literal one with eta = sigma: ForceLoop's bound
    eta_star = ForceLoop(1.0, 440.0, 0.005, T=0.001).eta_bound_over(4e4, 8e4)[0]
    assert evaluate(_settings("sec7", "duan", 0.3))["eta_bound"] == pytest.approx(
        eta_star, rel=1e-9
    )
    # Franka's PI has no damping of its own: with robot_damping = 0 (the default) every
    # k_i > 0 is unstable
    s = LoopSettings(**{**CASES["sec7"], "robot_damping": 0.0}, eta=0.5, law="franka")
    out = evaluate(s)
    assert out["eta_bound"] == 0.0 and out["verdict"] == "unstable"
    assert out["reason"].startswith("k_i = 0.5 >= k_i* = 0")


def test_the_paper_law_on_lawloop_is_forceloops_and_jung_keeps_its_keys():
    s = LoopSettings(**{k: v for k, v in CASES["sec7"].items() if k != "robot_damping"},
                     eta=0.3)  # fmt: skip
    bound = s.law_loop().gain_bound_over(4e4, 8e4)[0]
    assert bound == pytest.approx(s.loop().eta_bound_over(4e4, 8e4)[0], rel=1e-9)
    out = evaluate(s)
    assert out["law"] == "jung" and out["gain_name"] == "eta"
    assert out["taylor_bound"] == pytest.approx(0.6875, abs=1e-12)
    assert out["approach"] is not None and out["approach_error"] is None


@pytest.mark.parametrize("law", OTHER_LAWS)
def test_the_views_draw_each_law_with_its_gains_name(law):
    views = LoopViews()
    png = views.update(evaluate(_settings("sec7", law, _gain("sec7", law))))
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    g = GAIN_SYMBOLS[LoopSettings(**CASES["sec7"], law=law).gain_name]
    assert views.curve.get_label() == f"exact {g}*(k_e)"
    assert views.eta_line.get_label() == f"chosen {g}"
    assert views.ylabel_eta.get_text() == g and views.title_eta.get_text().startswith(f"{g}*")
    legend = [t.get_text() for t in views.ax_eta.get_legend().get_texts()]
    assert legend == [f"exact {g}*(k_e)", f"chosen {g}"]
    assert not views.taylor.get_visible()
    assert views.approach_note.get_visible() and "paper's law only" in (
        views.approach_note.get_text()
    )  # fmt: skip
    # back to the paper's law: its labels and its Taylor line again
    jung = LoopSettings(**{k: v for k, v in CASES["sec7"].items() if k != "robot_damping"},
                        eta=0.3)  # fmt: skip
    views.update(evaluate(jung))
    assert views.curve.get_label() == "exact η*(k_e)" and views.taylor.get_visible()
    assert not views.approach_note.get_visible()
    legend = [t.get_text() for t in views.ax_eta.get_legend().get_texts()]
    assert legend == ["exact η*(k_e)", "Taylor (32)", "chosen η"]


def _fig8_settings(**changes) -> LoopSettings:
    base = dict(m=1.0, b=440.0, ke_min=4e4, ke_max=8e4, ke=8e4, rate_hz=1000.0, n_lam=5,
                eta=0.3, fd=20.0)  # fmt: skip
    return LoopSettings(**{**base, **changes})


def test_the_law_dropdown_drives_the_explorer_and_each_law_keeps_its_gain():
    ex = Explorer(_fig8_settings(), task=None)
    assert ex.law_control.value == "jung" and ex.state["law"] == "jung"
    jung_bound = ex.state["eta_bound"]
    ex.law_control.value = "lasky-hsia"
    st = ex.state
    assert st["error"] is None and st["law"] == "lasky-hsia" and st["gain_name"] == "K_I"
    # the first gain of a law is its design over the range at zeta_min (the default)
    design = _reference("sec7", "lasky-hsia", 0.0).design(4e4, 8e4, ZETA_OSCILLATORY)
    assert design.feasible
    assert ex.controls["eta"].value == pytest.approx(design.gain, rel=1e-12)
    assert st["settings"].eta == ex.controls["eta"].value
    ref = _reference("sec7", "lasky-hsia", ex.controls["eta"].value)
    assert st["eta_bound"] == pytest.approx(ref.gain_bound_over(4e4, 8e4)[0], rel=1e-12)
    assert st["verdict"] == "stable"  # the design keeps zeta >= zeta_min
    assert ex.controls["eta"].description == "K_I"
    assert ex.controls["n_lam"].disabled and ex.controls["update"].disabled
    assert "K_I* over the range" in st["message"] and "n/a" in st["message"]
    assert f'<span class="fti-eta-star">{st["eta_bound"]:.4g}</span>' in st["message"]
    assert f"n/a: {html.escape(APPROACH_PAPERS_ONLY)}" in st["message"]  # the approach row
    assert ex._views.curve.get_label() == "exact K_I*(k_e)"
    # a gain set on the slider is this law's
    ex.controls["eta"].value = 0.01
    assert ex.state["settings"].eta == 0.01 and ex.state["law"] == "lasky-hsia"
    # the paper's law again: its gain, its numbers, its controls
    ex.law_control.value = "jung"
    assert ex.controls["eta"].value == 0.3 and ex.controls["eta"].description == "η"
    assert ex.state["eta_bound"] == jung_bound and ex.state["taylor_bound"] is not None
    assert not ex.controls["n_lam"].disabled and not ex.controls["update"].disabled
    ex.law_control.value = "lasky-hsia"
    assert ex.controls["eta"].value == 0.01  # where it was left


def test_an_explorer_started_on_another_law_shows_it():
    ex = Explorer(_fig8_settings(law="seraji-colbaugh-adaptive", eta=5e-3), task=None)
    assert ex.law_control.value == "seraji-colbaugh-adaptive" and ex.state["error"] is None
    assert ex.controls["eta"].description == "δ1" and ex.controls["eta"].value == 5e-3
    ref = _reference("sec7", "seraji-colbaugh-adaptive", 5e-3)
    assert ex.state["eta_bound"] == pytest.approx(ref.gain_bound_over(4e4, 8e4)[0], rel=1e-12)
    assert ex._views.curve.get_label() == "exact δ1*(k_e)"
    ex.law_control.value = "jung"  # never shown before: its design, not the δ1 value
    assert ex.state["law"] == "jung" and ex.state["error"] is None
    d = ForceLoop(1.0, 440.0, 0.005, T=0.001).design(4e4, 8e4, ZETA_OSCILLATORY)
    assert ex.controls["eta"].value == pytest.approx(d.eta, rel=1e-12)


def test_law_and_gain_change_together_in_one_hold():
    ex = Explorer(_fig8_settings(), task=None)
    with ex.hold():
        ex.law_control.value = "admittance"
        ex.controls["eta"].value = 0.2
    st = ex.state
    assert st["law"] == "admittance" and st["settings"].eta == 0.2 and st["error"] is None
    ref = _reference("sec7", "admittance", 0.2)
    assert st["eta_bound"] == pytest.approx(ref.gain_bound_over(4e4, 8e4)[0], rel=1e-12)


def test_a_law_the_setting_cannot_run_is_refused_on_the_page_by_name():
    ex = Explorer(_fig8_settings(), task=None)
    before = ex.state["eta_bound"]
    ex.law_control.value = "franka"  # the Fig. 8 setting has no robot_mass
    assert "robot_mass" in ex.state["error"] and "setting refused" in ex.state["message"]
    assert ex.state["eta_bound"] == before  # the views keep the last good numbers
    tdc = Explorer(_fig8_settings(inner="tdc", robot_mass=20.59), task=None)
    tdc.law_control.value = "duan"
    assert "inner" in tdc.state["error"]
    tdc.controls["inner"].value = "ideal"
    assert tdc.state["error"] is None and tdc.state["law"] == "duan"


def test_the_robot_run_says_it_covers_the_papers_law_only():
    ex = Explorer(_fig8_settings(), task=ScenarioTask("fig8"))
    ex.law_control.value = "duan"
    assert ex.run_robot(wait=True) is None
    assert "paper's law only" in ex._robot_status.value and ex.state["robot"] is None
    assert ex.png(robot=True) == b""
    with pytest.raises(ValueError, match="law"):
        ScenarioTask("fig8").run(_fig8_settings(law="duan"))


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        (dict(law="pid"), "law"),
        (dict(law="Jung"), "law"),
        (dict(law=3), "law"),
        (dict(law="franka"), "robot_mass"),
        (dict(law="duan", inner="tdc", robot_mass=8.5), "inner"),
        (dict(law="admittance", inner="tdc", robot_mass=8.5), "inner"),
        (dict(law="duan", update="immediate"), "update"),
        (dict(law="lasky-hsia", k=-1.0), "k"),
        (dict(law="franka", robot_mass=8.5, robot_damping=-1.0), "robot_damping"),
        (dict(law="franka", robot_mass=8.5, robot_damping=float("nan")), "robot_damping"),
    ],
)  # fmt: skip
def test_bad_law_settings_are_refused_by_name(changes, field):
    with pytest.raises(ValueError, match=rf"\b{field}\b"):
        _fig8_settings(**changes)


def test_each_engine_refuses_the_others_law_by_name():
    with pytest.raises(ValueError, match="law"):
        _fig8_settings(law="duan").loop()
    with pytest.raises(ValueError, match="inner"):
        _fig8_settings(inner="tdc", robot_mass=20.0).law_loop()
    with pytest.raises(ValueError, match="law"):
        evaluate(_fig8_settings().replace(law="nope"))


def test_the_guides_other_laws_numbers_are_computed():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "guide" / "explorer.md").read_text(
        encoding="utf-8"
    )
    text = " ".join(text.split("## Other laws", 1)[1].split())
    ex = Explorer(_fig8_settings(), task=None)  # the Fig. 8 preset's loop
    ex.law_control.value = "lasky-hsia"
    assert f"# {ex.controls['eta'].value:.4g}: K_I designed over the range" in text
    st = ex.state
    assert f"# ({st['eta_bound']:.4g}, '{st['verdict']}'): K_I* over 40 000–80 000" in text
    ex.law_control.value = "franka"
    assert "robot_mass" in ex.state["error"] and "the Fig. 8 preset has none" in text
    franka = evaluate(_settings("sec7", "franka", 1.0))
    assert "robot_damping=64.04)` for the three-link arm" in text
    assert f"gives k_i* = {franka['eta_bound']:.4g} over Fig. 8's range" in text
    zero = evaluate(_settings("sec7", "franka", 1.0).replace(robot_damping=0.0))
    assert zero["eta_bound"] == 0.0 and "(k_i* = 0)" in text


def test_a_preset_without_its_robot_task():
    """``Explorer.preset(name, task=None)`` replaces the preset's robot task (it used to be
    passed twice, a TypeError)."""
    from fti_analysis.explore import Explorer

    ex = Explorer.preset("fig8", task=None)
    assert ex.settings().b == 440.0
