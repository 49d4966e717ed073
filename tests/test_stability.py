"""Exact stability of the adaptive law (17): z-domain models, η*, chart, quasi-polynomial (28).

Each fast result is checked against an independent computation: python-control's
c2d in physical units, a naive bisection with general eigenvalue calls, brute-force
time stepping, hand-derived Jury conditions, or the asymptotics of (28).
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fti_analysis import _sampled
from fti_analysis.paper.parameters import DESIGN_POINTS, EXPERIMENT_POINTS
from fti_analysis.stability import (
    chain_root_estimate,
    closed_loop_poles,
    exact_eta_bound,
    loop_transfer,
    quasipolynomial_roots,
    spectral_radius,
    stability_chart,
    stability_verdict,
    stable_periods,
    taylor_eta_bound,
)

MODELS = ("sampled", "digital")
FIG3 = DESIGN_POINTS["fig3"]
SETTINGS = settings(max_examples=40, deadline=None, derandomize=True)

# dimensionless groups drawn for property tests: β = bλ/m, κ = k_e λ²/m
betas = st.floats(0.05, 4.0)
kappas = st.floats(0.01, 3.0)


def _physical(beta, kappa, m=2.0, lam=0.004):
    """(m, b, ke, lam) with the given groups."""
    return m, beta * m / lam, kappa * m / lam**2, lam


def _rho_c2d(eta, m, b, ke, lam, model):
    """Spectral radius from the independent python-control construction."""
    mat = _sampled.physical_closed_loop(eta, m, b, ke, lam, model)
    return float(np.max(np.abs(np.linalg.eigvals(mat))))


# --------------------------------------------------------------------------- poles


@SETTINGS
@given(beta=betas, kappa=kappas, eta=st.floats(0.0, 1.5), model=st.sampled_from(MODELS))
def test_closed_form_poles_equal_python_control_c2d_poles(beta, kappa, eta, model):
    m, b, ke, lam = _physical(beta, kappa)
    fast = np.sort_complex(closed_loop_poles(eta, m, b, ke, lam, model))
    ref = np.sort_complex(
        np.linalg.eigvals(_sampled.physical_closed_loop(eta, m, b, ke, lam, model))
    )
    assert np.allclose(fast, ref, atol=1e-9)


def test_loop_transfer_root_locus_gives_the_closed_loop_poles():
    import control

    L = loop_transfer(FIG3.m, FIG3.b, 40_000.0, FIG3.lam)
    for eta in (0.05, 0.2, 0.75):
        cl = np.sort_complex(control.poles(control.feedback(eta * L, 1)))
        z = np.sort_complex(closed_loop_poles(eta, FIG3.m, FIG3.b, 40_000.0, FIG3.lam))
        assert np.allclose(cl, z, atol=1e-9)


@pytest.mark.parametrize("model", MODELS)
def test_omega_integrator_pole_leaves_z1_inward_as_one_minus_eta(model):
    # p(z) = (z-1)D(z) + eta N(z) with N(1) = D(1) (unit DC gain from u to y):
    # dz/deta = -N(1)/D(1) = -1 at z = 1, so the pole is 1 - eta + O(eta^2).
    m, b, ke, lam = 1.0, 200.0, 40_000.0, 0.005
    for eta in (1e-3, 1e-4):
        z = closed_loop_poles(eta, m, b, ke, lam, model)
        near = z[np.argmin(np.abs(z - 1))]
        assert abs(near - (1 - eta)) < 50 * eta**2


# --------------------------------------------------------------------------- eta*


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize(
    ("m", "b", "ke", "lam"),
    [
        (1.0, 600.0, 40_000.0, 0.005),  # Fig. 3
        (1.0, 200.0, 35_000.0, 0.005),  # Fig. 10 damping
        (1.0, 400.0, 45_000.0, 0.005),  # Fig. 11-12
        (50.0, 1571.0, 1e5, 0.005),  # Section VIII
        (3.0, 10.0, 500.0, 0.02),
    ],
)
def test_exact_bound_equals_naive_eigenvalue_bisection(m, b, ke, lam, model):
    naive = _sampled.naive_eta_bound(m, b, ke, lam, model)
    fast = exact_eta_bound(m, b, ke, lam, model)
    assert fast == pytest.approx(naive, abs=1e-9)


@SETTINGS
@given(beta=betas, kappa=kappas, model=st.sampled_from(MODELS))
def test_poles_inside_just_below_eta_star_and_not_just_above(beta, kappa, model):
    m, b, ke, lam = _physical(beta, kappa)
    star = exact_eta_bound(m, b, ke, lam, model)
    if star == 0.0:
        # unstable (or marginal) for every small eta, checked on the c2d reference
        assert _rho_c2d(1e-6, m, b, ke, lam, model) >= 1 - 1e-9
        return
    for frac in (0.001, 0.25, 0.5, 0.9, 0.999):
        assert _rho_c2d(frac * star, m, b, ke, lam, model) < 1
    assert _rho_c2d(star * (1 + 1e-6), m, b, ke, lam, model) > 1
    assert _rho_c2d(star, m, b, ke, lam, model) == pytest.approx(1.0, abs=1e-7)


@SETTINGS
@given(
    beta=betas,
    kappa=kappas,
    m1=st.floats(0.1, 100.0),
    m2=st.floats(0.1, 100.0),
    lam1=st.floats(1e-4, 0.05),
    lam2=st.floats(1e-4, 0.05),
    model=st.sampled_from(MODELS),
)
def test_eta_star_depends_on_beta_and_kappa_only(beta, kappa, m1, m2, lam1, lam2, model):
    p1 = _physical(beta, kappa, m1, lam1)
    p2 = _physical(beta, kappa, m2, lam2)
    # the naive reference works in physical units, with no dimensionless groups
    n1 = _sampled.naive_eta_bound(*p1, model)
    n2 = _sampled.naive_eta_bound(*p2, model)
    assert n1 == pytest.approx(n2, abs=1e-8)
    assert exact_eta_bound(*p1, model) == pytest.approx(n1, abs=1e-8)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(m=st.floats(0.5, 50.0), b=st.floats(1.0, 5000.0), ke=st.floats(100.0, 1e6))
def test_sampled_eta_star_tends_to_taylor_bound_as_lam_to_zero(m, b, ke):
    # In samples the sampled loop is L(e^{jθ}) ≈ η G(jθ) e^{-jθ}/(jθ), G = κ/(s² + βs + κ)
    # (ZOH over the held Ω times the one-sample delay of (17), aliasing neglected).
    # Phase -π needs (κ - θ²)/(βθ) = tan θ ≈ θ, so θ² = κ/(1 + β), and |L| = 1 gives
    # η* ≈ β/(1+β) sqrt(1 + κ/(1+β)):  η*/η_Taylor = 1 + κ/2 + O(κ(β + κ)) -> 1 as λ -> 0.
    lam0 = min(0.1 * m / b, math.sqrt(0.1 * m / ke))
    errs = []
    for k in range(4):
        lam = lam0 * 10.0**-k
        beta, kappa = b * lam / m, ke * lam**2 / m
        ratio = exact_eta_bound(m, b, ke, lam) / taylor_eta_bound(m, b, lam)
        assert abs(ratio - 1 - kappa / 2) <= 2 * kappa * (beta + kappa)
        errs.append(abs(ratio - 1))
    assert errs[-1] <= errs[0] / 100 + 1e-12


def _digital_jury_bound(beta, kappa, n=200_001, eta_max=4.0):
    """First grid eta at which Jury's conditions fail for the digital cubic, by hand.

    V held over a sample: y+ = y + y' + V/2, y'+ = y' + V, V = -kappa y - beta y' + kappa u,
    u+ = u - eta y.  det(zI - M) = z^3 + a2 z^2 + a1 z + a0 with
    a2 = beta + kappa/2 - 3, a1 = 3 - 2 beta + eta kappa/2, a0 = beta - 1 - kappa/2 + eta kappa/2.
    """
    eta = np.linspace(0.0, eta_max, n)[1:]
    a2 = beta + kappa / 2 - 3
    a1 = 3 - 2 * beta + eta * kappa / 2
    a0 = beta - 1 - kappa / 2 + eta * kappa / 2
    ok = (
        (1 + a2 + a1 + a0 > 0)
        & (-(-1 + a2 - a1 + a0) > 0)
        & (np.abs(a0) < 1)
        & (np.abs(a0**2 - 1) > np.abs(a0 * a2 - a1))
    )
    if not ok[0]:
        return 0.0, eta[1] - eta[0]
    return float(eta[np.argmin(ok)]), float(eta[1] - eta[0])


@SETTINGS
@given(beta=betas, kappa=kappas)
def test_digital_eta_star_matches_hand_derived_jury_conditions(beta, kappa):
    ref, step = _digital_jury_bound(beta, kappa)
    star = exact_eta_bound(*_physical(beta, kappa), model="digital")
    assert abs(star - ref) <= step + 1e-12


def test_digital_model_unstable_for_every_eta_when_b_lam_over_m_exceeds_two():
    # Jury for the cubic at z = -1: -p(-1) = 4 (2 - beta) > 0 needs beta = b lam/m < 2,
    # for every eta (N(-1) = 0).  Fig. 3 (beta = 3) and Fig. 8 (beta = 2.2) fail it.
    for ke in FIG3.ke:
        assert exact_eta_bound(FIG3.m, FIG3.b, ke, FIG3.lam, model="digital") == 0.0
    fig8 = DESIGN_POINTS["fig8"]
    for ke in fig8.ke:
        assert exact_eta_bound(fig8.m, fig8.b, ke, fig8.lam, model="digital") == 0.0
    # b = 400 gives beta = 2 exactly: a pole sits on z = -1 for every eta (marginal)
    z = closed_loop_poles(0.2, 1.0, 400.0, 40_000.0, 0.005, model="digital")
    assert np.min(np.abs(z + 1)) < 1e-12
    assert exact_eta_bound(1.0, 400.0, 40_000.0, 0.005, model="digital") == 0.0


def test_digital_eta0_stability_needs_ke_lam_below_two_b():
    # eta = 0: D(z) = z^2 - (2 - beta - kappa/2) z + (1 - beta + kappa/2); |D(0)| < 1 needs
    # kappa < 2 beta, i.e. ke lam < 2 b.  Section VIII: ke < 2 * 1571 / 0.005 = 628,400 N/m.
    m, b, lam = 50.0, 1571.0, 0.005
    crit = 2 * b / lam
    assert exact_eta_bound(m, b, 0.99 * crit, lam, model="digital") > 0.0
    assert exact_eta_bound(m, b, 1.01 * crit, lam, model="digital") == 0.0


# --------------------------------------------------------------------------- time stepping


def _brute_force_rate(eta, m, b, ke, lam, model, steps=500, burn=150, sub=64, seed=0):
    """Per-sample growth factor of ||state|| from RK4 time stepping of the physical loop.

    Deviation variables (x - x_ss, xdot, Omega); Omega_k from (17) with f_e(t_{k-1}),
    held over [t_k, t_{k+1}); "sampled": m x'' + b x' + ke x = b Omega integrated with
    `sub` RK4 steps per sample; "digital": x'' = V_k = (-ke x_k - b x'_k + b Omega_k)/m held.
    """
    rng = np.random.default_rng(seed)
    x, v = rng.standard_normal(2) * np.array([1e-3, 1e-3 / lam])
    omega = 1e-3 / lam * rng.standard_normal()
    x_prev = x  # f_e(t_{k-1}) for the first update
    h = lam / sub
    log_norm = 0.0
    logs = []
    for _k in range(steps):
        omega = omega - eta * ke * x_prev / b
        x_prev = x
        if model == "sampled":

            def f(x_, v_):
                return v_, (b * omega - b * v_ - ke * x_) / m  # noqa: B023

        else:
            acc = (-ke * x - b * v + b * omega) / m

            def f(x_, v_):
                return v_, acc  # noqa: B023

        for _ in range(sub):
            k1 = f(x, v)
            k2 = f(x + h / 2 * k1[0], v + h / 2 * k1[1])
            k3 = f(x + h / 2 * k2[0], v + h / 2 * k2[1])
            k4 = f(x + h * k3[0], v + h * k3[1])
            x = x + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            v = v + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        # the state of the delayed loop is (x_k, v_k, Omega_k, x_{k-1}); renormalise it
        nrm = math.sqrt(x * x + (lam * v) ** 2 + (lam * omega) ** 2 + x_prev**2)
        log_norm += math.log(nrm)
        x, v, omega, x_prev = x / nrm, v / nrm, omega / nrm, x_prev / nrm
        logs.append(log_norm)
    return math.exp((logs[-1] - logs[burn]) / (steps - 1 - burn))


@settings(max_examples=12, deadline=None, derandomize=True)
@given(
    beta=st.floats(0.3, 3.0),
    kappa=st.floats(0.1, 2.0),
    frac=st.floats(0.1, 1.4),
    model=st.sampled_from(MODELS),
)
def test_time_stepping_grows_or_decays_at_the_spectral_radius(beta, kappa, frac, model):
    m, b, ke, lam = _physical(beta, kappa, m=1.0, lam=0.005)
    star = exact_eta_bound(m, b, ke, lam, "sampled")
    eta = frac * star
    rho = spectral_radius(eta, m, b, ke, lam, model)
    rate = _brute_force_rate(eta, m, b, ke, lam, model)
    # growth over 350 samples: an eigenvector-conditioning factor c changes the rate
    # by at most log(c)/350; c < 30 gives < 1 %
    assert rate == pytest.approx(rho, rel=0.01)


# --------------------------------------------------------------------------- chart


def test_stability_chart_equals_pointwise_bound_and_taylor_curve():
    beta = np.array([0.1, 1.0, 2.0, 3.0])
    kappa = np.array([0.05, 1.0, 2.5])
    for model in MODELS:
        ch = stability_chart(beta, kappa, model)
        assert ch.eta_star.shape == (3, 4)
        for i, k in enumerate(kappa):
            for j, bt in enumerate(beta):
                m, b, ke, lam = _physical(bt, k)
                assert ch.eta_star[i, j] == pytest.approx(exact_eta_bound(m, b, ke, lam, model))
        assert np.allclose(ch.taylor, beta / (beta + 1))


# --------------------------------------------------------------------------- paper


def test_sampled_model_agrees_with_fig3_reports():
    # Fig. 3: eta = 0.75 (the Taylor bound) "quite oscillatory", 0.2 and 0.05 good
    for ke in FIG3.ke:
        assert taylor_eta_bound(FIG3.m, FIG3.b, FIG3.lam) < exact_eta_bound(
            FIG3.m, FIG3.b, ke, FIG3.lam
        )
        assert stability_verdict(0.75, FIG3.m, FIG3.b, ke, FIG3.lam) == "oscillatory"
        assert stability_verdict(0.2, FIG3.m, FIG3.b, ke, FIG3.lam) == "stable"
        assert stability_verdict(0.05, FIG3.m, FIG3.b, ke, FIG3.lam) == "stable"
        assert stability_verdict(0.2, FIG3.m, FIG3.b, ke, FIG3.lam, "digital") == "unstable"


def test_fig11_eta08_is_beyond_the_exact_sampled_bound():
    # Paper: eta = 0.8 "oscillatory"; the sampled model: unstable (eta* < 0.8 for all ke).
    p = DESIGN_POINTS["fig11_12"]
    for ke in p.ke:
        assert exact_eta_bound(p.m, p.b, ke, p.lam) < 0.8
        assert spectral_radius(0.8, p.m, p.b, ke, p.lam) > 1


def test_experiment_rates_are_far_inside_both_bounds_for_moderate_stiffness():
    for p in EXPERIMENT_POINTS.values():
        for ke in (1e4, 1e5):
            for model in MODELS:
                assert p.etas[0] < 0.2 * exact_eta_bound(p.m, p.b, ke, p.lam, model)


def test_largest_stable_digital_period_for_fig3_is_2m_over_b():
    # For eta inside the bound the digital loop's last constraint is beta < 2 (z = -1)
    for eta in FIG3.etas[1:]:
        sp = stable_periods(eta, FIG3.m, FIG3.b, FIG3.ke, model="digital")
        assert sp.largest == pytest.approx(2 * FIG3.m / FIG3.b, rel=1e-8)
        lo = sp.intervals[-1][0]
        # the lower end: eta < eta*(lam) ~ b lam/m, so lam > eta m / b at least
        assert lo > eta * FIG3.m / FIG3.b


# --------------------------------------------------------------------------- (28)


@settings(max_examples=12, deadline=None, derandomize=True)
@given(beta=st.floats(0.2, 5.0), kappa=st.floats(0.05, 4.0), eta=st.floats(0.0, 1.0))
def test_quasipolynomial_roots_satisfy_28_and_match_the_certificate(beta, kappa, eta):
    m, b, ke, lam = _physical(beta, kappa, m=1.0, lam=0.005)
    qp = quasipolynomial_roots(eta, m, b, ke, lam, band=4 * 2 * np.pi / lam)
    assert qp.count == qp.roots.size
    s = qp.roots
    q = (m * s**2 + b * s + ke) * (1 - np.exp(-lam * s)) + ke * eta * np.exp(-lam * s)
    scale = (m * np.abs(s) ** 2 + b * np.abs(s) + ke) * (1 + np.exp(-lam * s.real)) + ke * eta
    assert np.max(np.abs(q) / scale) < 1e-10
    assert np.all((s.real > qp.strip[0]) & (s.real < qp.strip[1]))
    assert np.all(np.abs(s.imag) < qp.band)
    # one root per chain n = -4..4 (n != 0) plus the three low-frequency roots
    assert qp.count == 2 * 4 + 3
    if eta > 0:
        assert qp.rightmost.real > 0  # the chain lies in the right half-plane


def test_quasipolynomial_roots_at_eta0_are_impedance_poles_and_the_chain():
    m, b, ke, lam = 1.0, 600.0, 40_000.0, 0.005
    qp = quasipolynomial_roots(0.0, m, b, ke, lam)
    expected = np.concatenate([np.roots([m, b, ke]), 2j * np.pi * np.arange(-10, 11) / lam])
    assert qp.count == expected.size
    dist = np.abs(qp.roots[:, None] - expected[None, :])
    assert np.max(np.min(dist, axis=0)) < 1e-6  # every expected root is found
    assert np.max(np.min(dist, axis=1)) < 1e-6  # and nothing else


def test_quasipolynomial_chain_roots_match_asymptotics_for_fig3():
    # s_n = (j 2 pi n + delta)/lam with e^delta - 1 = eps(s), eps = -kappa eta / P(s).  To
    # second order delta = eps0 - eps0^2 (1/2 + P'/P)(j 2 pi n); eps0 is nearly real and
    # P'/P ~ -2j/(2 pi n), so Re delta = Re eps0 (1 - eps0/2 + O(beta eps0/(2 pi n)^2)):
    # the first-order estimate is off by a relative ~|eps0|/2; allow |eps0|.
    m, b, lam = FIG3.m, FIG3.b, FIG3.lam
    for eta in FIG3.etas:
        qp = quasipolynomial_roots(eta, m, b, 40_000.0, lam)
        for n in range(1, 11):
            est = complex(chain_root_estimate(n, eta, m, b, 40_000.0, lam))
            eps0 = abs(est * lam - 2j * np.pi * n)
            got = qp.roots[np.argmin(np.abs(qp.roots - est))]
            assert got.real > 0
            assert got.real == pytest.approx(est.real, rel=eps0)
            assert got.real < est.real  # the second-order term is -eps0^2/2 < 0


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("param", ["m", "b", "ke", "lam"])
@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan")])
def test_functions_reject_bad_parameters_naming_them(param, bad):
    kw = {"m": 1.0, "b": 600.0, "ke": 40_000.0, "lam": 0.005, param: bad}
    with pytest.raises(ValueError, match=param):
        exact_eta_bound(**kw)
    with pytest.raises(ValueError, match=param):
        closed_loop_poles(0.2, **kw)
    with pytest.raises(ValueError, match=param):
        quasipolynomial_roots(0.2, **kw)


@pytest.mark.parametrize("bad", [-0.1, float("nan")])
def test_negative_or_nan_eta_is_rejected(bad):
    with pytest.raises(ValueError, match="eta"):
        closed_loop_poles(bad, 1.0, 600.0, 40_000.0, 0.005)
    with pytest.raises(ValueError, match="eta"):
        quasipolynomial_roots(bad, 1.0, 600.0, 40_000.0, 0.005)


def test_unknown_model_and_bad_chart_axes_are_rejected():
    with pytest.raises(ValueError, match="model"):
        exact_eta_bound(1.0, 600.0, 40_000.0, 0.005, model="continuous")
    with pytest.raises(ValueError, match="model"):
        closed_loop_poles(0.2, 1.0, 600.0, 40_000.0, 0.005, model="zoh")
    with pytest.raises(ValueError, match="beta"):
        stability_chart([0.0, 1.0], [1.0])
    with pytest.raises(ValueError, match="kappa"):
        stability_chart([1.0], [float("nan")])


@pytest.mark.parametrize("num", [0, 2, 2.7, float("nan")])
def test_stable_periods_rejects_bad_grid_size_naming_num(num):
    with pytest.raises((ValueError, TypeError), match="num"):
        stable_periods(0.2, 1.0, 600.0, 40_000.0, num=num)


def test_stable_periods_flags_an_interval_cut_by_the_search_range():
    # Fig. 3, digital: stable for 0.375 ms < T < 2m/b = 3.333 ms.  A range ending at 2 ms
    # cuts the interval: the end reported is the range's end, and the flag says so.
    cut = stable_periods(0.2, 1.0, 600.0, 40_000.0, lam_range=(1e-4, 2e-3))
    assert cut.truncated_high and not cut.truncated_low
    assert cut.largest == pytest.approx(2e-3)
    full = stable_periods(0.2, 1.0, 600.0, 40_000.0)
    assert not full.truncated_high and not full.truncated_low
    assert full.largest == pytest.approx(2.0 / 600.0, rel=1e-8)


@pytest.mark.parametrize("n", [0.5, float("nan"), [1, 0]])
def test_chain_root_estimate_rejects_non_integer_or_zero_n(n):
    with pytest.raises(ValueError, match="n must"):
        chain_root_estimate(n, 0.2, 1.0, 600.0, 40_000.0, 0.005)


def test_public_functions_reject_strings_naming_the_parameter():
    with pytest.raises(TypeError, match="m must be a real number"):
        taylor_eta_bound("1", 600.0, 0.005)
    with pytest.raises(TypeError, match="ke"):
        exact_eta_bound(1.0, 600.0, "40000", 0.005)
