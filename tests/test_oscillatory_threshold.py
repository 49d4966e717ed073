"""One damping threshold for "oscillatory": :data:`fti_analysis.stability.ZETA_OSCILLATORY`.

The stability verdicts said "oscillatory" below ζ = 0.2, the explorer below 0.3 (the
design's default ``zeta_min``): one loop could be "stable" in one and "oscillatory" in
the other.  Now every verdict and the design default to the one constant, and its value
separates the paper's oscillatory rates from its good ones in every model.
"""

import inspect

import numpy as np
import pytest

from fti_analysis import closed_loop as cl
from fti_analysis.design import ForceLoop
from fti_analysis.explore import Explorer, LoopSettings, evaluate
from fti_analysis.paper.parameters import DESIGN_POINTS
from fti_analysis.stability import (
    ZETA_OSCILLATORY,
    closed_loop_poles,
    min_damping_ratio,
    stability_verdict,
)

#: The paper's rates by its own words (Fig. 11's eta = 0.8 is unstable in every model).
PAPER_OSCILLATORY = (("fig3", 0.75), ("fig11_12", 0.67))
PAPER_GOOD = (("fig3", 0.2), ("fig3", 0.05), ("fig8", 0.3), ("fig11_12", 0.2))
#: The robot-loop scenario of each design point, and the stiffnesses of its schedule.
ROBOT = {"fig3": "fig3_eta0.2", "fig8": "fig8", "fig11_12": "fig12_eta0.2"}


def _default(func, name="zeta_min"):
    return inspect.signature(func).parameters[name].default


def test_the_threshold_is_one_public_constant_of_0_2():
    import fti_analysis.stability as st

    assert ZETA_OSCILLATORY == 0.2 and "ZETA_OSCILLATORY" in st.__all__


@pytest.mark.parametrize(
    "func", [stability_verdict, ForceLoop.design, evaluate, Explorer.__init__],
    ids=["stability_verdict", "ForceLoop.design", "evaluate", "Explorer"],
)  # fmt: skip
def test_every_verdict_and_the_design_default_to_the_constant(func):
    assert _default(func) == ZETA_OSCILLATORY


def test_the_export_and_the_baselines_design_at_the_constant():
    from fti_analysis.export import design_bundle, ros2_admittance
    from fti_analysis.paper.baselines import CASES

    assert _default(design_bundle) == _default(ros2_admittance) == ZETA_OSCILLATORY
    assert {c.zeta_min for c in CASES.values()} == {ZETA_OSCILLATORY}


def test_the_robot_loop_verdict_defaults_to_the_constant():
    # Fig. 3's eta = 0.2 ("excellent") on the 200-Hz robot loop, stiff end of (50):
    # damped between the two old thresholds
    lin = cl.linearize(cl.operating_point("fig3_eta0.2", T=0.005, ke=45_000.0))
    zeta = min_damping_ratio(lin.force_poles(0.2))
    assert ZETA_OSCILLATORY < zeta < 0.3
    assert cl.loop_verdict(lin, 0.2) == "stable" == cl.loop_verdict(lin, 0.2, ZETA_OSCILLATORY)
    assert cl.loop_verdict(lin, 0.2, 0.3) == "oscillatory"


def test_a_setting_damped_between_0_2_and_0_3_is_stable_in_the_explorer_now():
    # Fig. 8's preset with b = 880: zeta = 0.289, which the explorer called oscillatory
    s = LoopSettings(1.0, 880.0, 4e4, 8e4, 8e4, 1000.0, n_lam=5, eta=0.3, fd=20.0)
    out = evaluate(s)
    assert ZETA_OSCILLATORY <= out["damping"] < 0.3
    assert out["verdict"] == "stable" and out["zeta_min"] == ZETA_OSCILLATORY
    assert evaluate(s, zeta_min=0.3)["verdict"] == "oscillatory"


def test_the_default_design_is_not_oscillatory_in_the_explorer():
    d = ForceLoop(50.0, 1571.0, 0.005).design(1e4, 1e5)
    assert d.feasible and d.zeta_min == ZETA_OSCILLATORY and d.zeta >= ZETA_OSCILLATORY
    s = LoopSettings(50.0, 1571.0, 1e4, 1e5, 1e5, 200.0, n_lam=1, eta=d.eta)
    out = evaluate(s)
    assert out["verdict"] == "stable" and out["damping"] == pytest.approx(d.zeta, rel=1e-6)


def _sampled_damping(name, eta):
    p = DESIGN_POINTS[name]
    zetas = []
    for ke in np.linspace(*p.ke, 11):
        z = closed_loop_poles(eta, p.m, p.b, ke, p.lam)
        assert np.max(np.abs(z)) < 1.0, (name, eta, ke)
        zetas.append(min_damping_ratio(z))
    return min(zetas)


def _robot_damping(name, eta, T):
    kes = DESIGN_POINTS[name].ke
    lins = [cl.linearize(cl.operating_point(ROBOT[name], T=T, ke=ke)) for ke in kes]
    return min(min_damping_ratio(lin.force_poles(eta)) for lin in lins)


def test_the_threshold_separates_the_papers_oscillatory_rates_from_its_good_ones():
    """Sampled model, robot loop at 1 kHz and at 200 Hz (Fig. 8 at 200 Hz aside: its
    robot loop is lightly damped there, notebook 05), each with a margin."""
    for name, eta in PAPER_OSCILLATORY:
        assert _sampled_damping(name, eta) < 0.05, (name, eta)
        assert _robot_damping(name, eta, 0.001) < 0.1, (name, eta)
        assert _robot_damping(name, eta, 0.005) < 0.15, (name, eta)
    for name, eta in PAPER_GOOD:
        assert _sampled_damping(name, eta) > 0.35, (name, eta)
        assert _robot_damping(name, eta, 0.001) > 0.3, (name, eta)
        if name != "fig8":
            assert 0.21 < _robot_damping(name, eta, 0.005) < 0.3, (name, eta)


def test_the_papers_verdicts_hold_at_the_threshold_in_the_sampled_model():
    for name, eta in PAPER_OSCILLATORY + PAPER_GOOD:
        p = DESIGN_POINTS[name]
        got = stability_verdict(eta, p.m, p.b, np.linspace(*p.ke, 11), p.lam)
        assert got == p.paper_verdict[eta], (name, eta)
