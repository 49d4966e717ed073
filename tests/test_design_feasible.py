"""A design that cannot keep ζ_min says so: no η, the reason, and computed remedies.

The Sec. VIII z axis with the JR3-like sensor (m = 50, b = 1571, λ = T = 5 ms, 31.25 Hz,
one tick late) cannot keep every pole's damping >= 0.3 over 1e4..1e5 N/m for any η:
``Design.feasible`` is False, ``eta`` None, and each remedy's number is checked by
re-running the design with it (feasible) and just below it (not), and against the
public ``damping`` on denser grids with a 1 % margin.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fti_analysis.cli import main
from fti_analysis.design import Design, ForceLoop, Remedy, Sensor

JR3 = Sensor(31.25, 1)
KE = (1e4, 1e5)
#: The example's damping requirement, passed explicitly (to the command line too): it was
#: the design's and the CLI's default before both became stability.ZETA_OSCILLATORY (0.2).
ZMIN = 0.3


@pytest.fixture(scope="module")
def infeasible() -> Design:
    return ForceLoop(50.0, 1571.0, 0.005, sensor=JR3).design(*KE, ZMIN)


@pytest.fixture(scope="module")
def delayed() -> Design:
    """No filter, one tick of delay: a faster rate helps here, a cut-off does not apply."""
    return ForceLoop(50.0, 1571.0, 0.005, sensor=Sensor(None, 1)).design(*KE, ZMIN)


def _remedy(d: Design, name: str) -> Remedy:
    (r,) = [r for r in d.remedies if r.parameter == name]
    return r


def _best_worst_damping(loop: ForceLoop, ke=KE) -> float:
    """max over η in [1e-7, η*) of the least damping over 201 stiffnesses (public API)."""
    kes = np.geomspace(*ke, 201)
    eta_star, _ = loop.eta_bound_over(*ke)
    etas = np.concatenate([[1e-7], np.geomspace(eta_star / 1000, 0.999 * eta_star, 300)])
    return max(float(np.min(loop.damping(e, kes))) for e in etas)


def test_the_infeasible_example_recommends_no_eta_and_says_why(infeasible):
    d = infeasible
    assert d.feasible is False and d.zeta_met is False and d.eta is None
    assert math.isnan(d.zeta) and math.isnan(d.decay_rate) and d.step_slowest is None
    assert math.isnan(d.b_range[0]) and math.isnan(d.ke_slowest)
    # the best worst-case damping of the scan, well below 0.3 (the old report's 0.062 was
    # the damping at the eta it recommended anyway)
    assert d.zeta_best == float(np.max(d.zeta_grid)) and 0.08 < d.zeta_best < 0.09
    assert f"{d.zeta_best:.3f}" in d.reason and ">= 0.3" in d.reason
    assert d.eta_star == pytest.approx(0.03946, rel=1e-3)
    text = str(d)
    assert "recommended eta none: no eta keeps damping >= 0.3" in " ".join(text.split())
    assert "None" not in text and "None" not in d._repr_markdown_()
    assert "nan" not in text and "nan" not in d._repr_markdown_()
    assert any("what would make it feasible" in n for n in d.notes)
    assert repr(d).startswith("Design(eta_star=0.03946, eta=None,")


def test_the_remedy_b_is_the_smallest_feasible_b_to_its_tolerance(infeasible):
    r = _remedy(infeasible, "b")
    assert r.found and r.current == 1571.0 and r.tol == 1e-3
    assert 2500.0 < r.value < 2600.0 and r.search == (1571.0, 3142.0)
    at = ForceLoop(50.0, r.value, 0.005, sensor=JR3).design(*KE, ZMIN)
    below = ForceLoop(50.0, r.value * (1 - r.tol), 0.005, sensor=JR3).design(*KE, ZMIN)
    assert at.feasible and at.eta is not None and at.zeta >= 0.3
    assert not below.feasible and below.eta is None
    assert r.loop.b == r.value and r.loop.design(*KE, ZMIN).feasible
    # independent of the design's grids: 1 % either side of it, on denser η and k_e grids
    assert _best_worst_damping(ForceLoop(50.0, 1.01 * r.value, 0.005, sensor=JR3)) > 0.3
    assert _best_worst_damping(ForceLoop(50.0, 0.99 * r.value, 0.005, sensor=JR3)) < 0.3
    # the number shown, rounded up to 4 digits, is feasible too
    assert r.value <= r.rounded < r.value * (1 + 1e-3)
    assert r.describe() == "b >= 2551 N s/m (now 1571)"
    assert ForceLoop(50.0, r.rounded, 0.005, sensor=JR3).design(*KE, ZMIN).feasible


def test_no_rate_and_no_cutoff_in_the_searched_range_makes_the_example_feasible(infeasible):
    rate, cut = _remedy(infeasible, "rate_hz"), _remedy(infeasible, "cutoff_hz")
    assert rate.value is None and rate.search == (200.0, 20_000.0) and rate.loop is None
    assert cut.value is None and cut.search == (31.25, 31_250.0)
    assert rate.describe() == "none up to 1/T = 2e+04 Hz"
    # the ends of both searches, on denser grids than the design's: still below 0.3
    assert _best_worst_damping(ForceLoop(50.0, 1571.0, 5e-5, sensor=JR3)) < 0.3
    assert _best_worst_damping(ForceLoop(50.0, 1571.0, 0.005, sensor=Sensor(31_250.0, 1))) < 0.3
    # why no rate helps: the continuous-time limit of the loop, m s^2 + b s + ke/(tau s + 1),
    # is itself damped below 0.3 at 1e5 N/m
    tau = JR3.tau
    s = np.roots([tau * 50.0, 50.0 + 1571.0 * tau, 1571.0, 1e5])
    assert np.min(-s.real / np.abs(s)) < 0.3


def test_a_faster_rate_is_found_where_the_delay_is_the_cause(delayed):
    assert not delayed.feasible
    r = _remedy(delayed, "rate_hz")
    assert r.found and 400.0 < r.value < 800.0 and r.current == 200.0
    n = delayed.loop.N
    sensor = Sensor(None, 1)
    at = ForceLoop(50.0, 1571.0, n / r.value, T=1 / r.value, sensor=sensor).design(*KE, ZMIN)
    v = r.value * (1 - r.tol)
    below = ForceLoop(50.0, 1571.0, n / v, T=1 / v, sensor=sensor).design(*KE, ZMIN)
    assert at.feasible and not below.feasible
    assert r.loop.T == pytest.approx(1 / r.value, rel=1e-12) and r.loop.N == n
    lam_ms = 1e3 * n / r.rounded
    assert r.describe() == f"1/T >= {r.rounded:.4g} Hz, lam = {lam_ms:.4g} ms (now 200 Hz)"
    assert r.value <= r.rounded < r.value * (1 + 1e-3)
    cut = _remedy(delayed, "cutoff_hz")
    assert cut.current is None and cut.value is None
    assert cut.describe() == "not applicable: the sensor has no filter"


def test_a_faster_sensor_is_found_at_1_khz():
    """The benchmark's loop: 1 kHz, N = 5, immediate update, the JR3-like sensor."""
    loop = ForceLoop(50.0, 1571.0, 0.005, T=0.001, update="immediate", sensor=JR3)
    d = loop.design(*KE, ZMIN)
    assert not d.feasible and d.eta is None
    r = _remedy(d, "cutoff_hz")
    assert r.found and 150.0 < r.value < 250.0
    kw = {"T": 0.001, "update": "immediate"}
    at = Sensor(r.value, 1)
    assert ForceLoop(50.0, 1571.0, 0.005, sensor=at, **kw).design(*KE, ZMIN).feasible
    lower = Sensor(r.value * (1 - r.tol), 1)
    assert not ForceLoop(50.0, 1571.0, 0.005, sensor=lower, **kw).design(*KE, ZMIN).feasible


def test_a_feasible_design_keeps_its_eta_and_has_no_remedies():
    # the values of the design before it could say "infeasible" (a numerical search:
    # compared with a tolerance)
    before = {
        (3142.0, None): 0.007840716159497534,
        (1571.0, 0.001): 0.01562738187844645,
    }
    for (b, T), eta in before.items():
        sensor = JR3 if T is None else None
        hi = 1e5 if T is None else 5e4
        d = ForceLoop(50.0, b, 0.005, T=T, sensor=sensor).design(1e4, hi, ZMIN)
        assert d.feasible and d.reason is None and d.remedies == ()
        assert d.eta == pytest.approx(eta, rel=1e-6)
        assert d.zeta_best >= d.zeta >= 0.3
        assert d.as_dict()["feasible"] is True and d.as_dict()["remedies"] == []


def test_json_of_an_infeasible_design_has_null_eta_and_the_remedies(infeasible):
    got = json.loads(json.dumps(infeasible.as_dict()))
    assert got["feasible"] is False and got["eta"] is None and got["zeta"] is None
    assert got["b_range"] == [None, None] and got["step_slowest"] is None
    rem = {r["parameter"]: r for r in got["remedies"]}
    assert rem["b"]["value"] == _remedy(infeasible, "b").value and rem["rate_hz"]["value"] is None
    assert got["reason"] == infeasible.reason


def test_an_infeasible_design_plots_without_a_step(infeasible):
    import matplotlib.pyplot as plt

    fig = infeasible.plot()
    assert len(fig.axes[1].lines) == 0 and "no recommended eta" in fig.axes[1].get_title()
    plt.close(fig)


def test_unstable_for_every_eta_is_infeasible_with_its_searches_stated():
    d = ForceLoop(50.0, 1571.0, 0.005, sensor=JR3).design(1e4, 1e6, ZMIN)
    assert d.eta_star == 0.0 and not d.feasible and d.eta is None
    assert "unstable for every eta" in d.reason
    assert [r.parameter for r in d.remedies] == ["b", "rate_hz", "cutoff_hz"]
    assert all(r.value is None for r in d.remedies)
    assert _remedy(d, "b").search == (1571.0, 1571.0 * 1000)
    # the top of the b search is unstable for every eta too (beta_T = b T/m = 157)
    assert ForceLoop(50.0, 1571.0 * 1000, 0.005, sensor=JR3).eta_bound_over(1e4, 1e6)[0] == 0.0
    # and the stable window on the way (b = 12568 of the 2^k grid) is damped below 0.3
    assert 0.2 < _best_worst_damping(ForceLoop(50.0, 12568.0, 0.005, sensor=JR3), (1e4, 1e6)) < 0.3


_DESIGN = ["design", "--m", "50", "--lam", "0.005", "--rate", "200", "--ke", "1e4:1e5",
           "--sensor-cutoff", "31.25", "--sensor-delay", "1"]  # fmt: skip


def test_cli_design_exits_1_with_the_reason_and_the_remedies_when_infeasible(capsys, infeasible):
    assert main([*_DESIGN, "--b", "1571", "--zeta-min", str(ZMIN)]) == 1
    cap = capsys.readouterr()
    err = cap.err.splitlines()
    assert err[0] == f"fti-analysis: infeasible design: {infeasible.reason}"
    r = _remedy(infeasible, "b")
    assert f"fti-analysis:   a larger b: b >= {r.rounded:.4g} N s/m (now 1571)" in err
    assert "fti-analysis:   a faster rate: none up to 1/T = 2e+04 Hz" in err
    assert "recommended eta none: no eta keeps damping >= 0.3" in " ".join(cap.out.split())
    assert main([*_DESIGN, "--b", "1571", "--zeta-min", str(ZMIN), "--json"]) == 1
    cap = capsys.readouterr()
    got = json.loads(cap.out)
    assert got["feasible"] is False and got["eta"] is None
    assert cap.err.startswith("fti-analysis: infeasible design: ")


def test_cli_design_exits_0_and_writes_nothing_on_stderr_when_feasible(capsys):
    assert main([*_DESIGN, "--b", "3142"]) == 0
    cap = capsys.readouterr()
    assert cap.err == "" and "recommended eta 0.007841" in " ".join(cap.out.split())


@pytest.mark.parametrize("exact_at", [2.0 * 1571.0 / 1.7, 1.003 * 2551.0, 0.95 * 2551.0, 2551.0])
def test_the_search_ends_on_the_exact_threshold_whatever_its_guide_says(exact_at):
    """The guide (feasible from 2551) leads; the exact test (from ``exact_at``) decides:
    within 0.1 % of its threshold, moved there in a few steps or searched again alone."""
    from fti_analysis.design._report import _REMEDY_TOL, _smallest_feasible

    calls = []

    def exact(x):
        calls.append(x)
        return x >= exact_at

    value, tried, at = _smallest_feasible(lambda x: x, 1571.0, 1000.0, lambda x: x >= 2551.0, exact)
    assert exact(value) and not exact(value * (1 - _REMEDY_TOL)) and at == value
    assert exact_at <= value < exact_at * (1 + 1.01 * _REMEDY_TOL) and tried >= value
    if abs(exact_at / 2551.0 - 1) < 0.005:
        assert len(set(calls)) <= 6  # the polish: a few exact calls, no search again


def test_the_search_says_none_when_its_guide_finds_nothing_up_to_its_top():
    from fti_analysis.design._report import _smallest_feasible

    value, tried, at = _smallest_feasible(lambda x: x, 1.0, 100.0, lambda x: False, lambda x: True)
    assert value is None and at is None and tried == 100.0


def test_the_search_stops_below_a_value_the_loop_map_refuses():
    from fti_analysis.design._report import _smallest_feasible

    def make(x):
        if x > 500.0:
            raise ValueError(f"x = {x} is outside the loop map's limits")
        return x

    value, tried, _ = _smallest_feasible(make, 100.0, 1000.0, lambda x: False, lambda x: False)
    assert value is None and tried == 400.0
