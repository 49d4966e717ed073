"""Tests of fti_analysis.closed_loop: the linearized sampled PUMA loop and its validation."""

from __future__ import annotations

import math
from dataclasses import replace

import control
import numpy as np
import pytest

from fti_analysis import closed_loop as cl
from fti_analysis import stability as st
from fti_analysis.paper.arm import nominal_arm, true_arm


@pytest.fixture(scope="module")
def op8():
    return cl.operating_point("fig8")


@pytest.fixture(scope="module")
def lin8(op8):
    return cl.linearize(op8)


# --- operating point ---------------------------------------------------------------
def test_operating_point_presses_the_wall_with_fd_at_rest(op8):
    X = op8.plant.fkine(op8.q)
    assert op8.ke * (X[0] - op8.x_wall) == pytest.approx(op8.fd, rel=1e-9)
    assert X[1] == pytest.approx(op8.y, abs=1e-10) and X[2] == pytest.approx(op8.z, abs=1e-10)
    # the holding torque balances gravity and the wall's reaction: Eq. (1) at rest
    fe_joint = op8.plant.jacobian(op8.q).T @ np.array([op8.fd, 0.0, 0.0])
    qdd = op8.plant.forward_dynamics(op8.q, [0.0, 0.0, 0.0], op8.tau, tau_ext=fe_joint)
    assert np.max(np.abs(qdd)) < 1e-9


def test_operating_point_is_a_fixed_point_of_both_phases(op8):
    for adapt in (True, False):
        x1 = cl.loop_step(op8, op8.x0, adapt)
        assert np.max(np.abs(x1 - op8.x0)) < 1e-9


def test_operating_point_rejects_bad_parameters():
    with pytest.raises(ValueError, match="lam"):
        cl.operating_point("fig8", T=0.003)
    with pytest.raises(ValueError, match="ke"):
        cl.operating_point("fig8", ke=-1.0)
    with pytest.raises(ValueError, match="unknown scenario"):
        cl.operating_point("fig99")
    with pytest.raises(ValueError, match="dhat_scale"):
        cl.operating_point("fig8", dhat_scale=0.0)


def test_operating_point_validates_n_sub():
    with pytest.raises(ValueError, match="n_sub"):
        cl.operating_point("fig8", n_sub=0)
    with pytest.raises(ValueError, match="n_sub"):
        cl.operating_point("fig8", n_sub=2.5)
    with pytest.raises(TypeError, match="n_sub"):
        cl.operating_point("fig8", n_sub=True)
    # the default: substeps of at most 0.25 ms, at least 2
    assert cl.operating_point("fig8").n_sub == 4
    assert cl.operating_point("fig8", T=0.0005).n_sub == 2


def test_replace_point_keeps_lambda_a_multiple_of_t(op8):
    """lam = 0.0033 with T = 1 ms would give n_lam = 3 but dt = 0.0033: rejected."""
    with pytest.raises(ValueError, match="lam"):
        cl.replace_point(op8, lam=0.0033)
    with pytest.raises(ValueError, match="lam"):
        cl.replace_point(op8, T=0.003)
    with pytest.raises(ValueError, match="lam"):
        cl.replace_point(op8, lam=-0.005)
    with pytest.raises(ValueError, match="T"):
        cl.replace_point(op8, T=0.0)
    p = cl.replace_point(op8, lam=0.01)
    assert (p.lam, p.T, p.n_lam) == (0.01, 0.001, 10)
    p = cl.replace_point(op8, T=0.0025, lam=0.01)
    assert (p.n_lam, p.n_sub) == (4, 10)


def test_replace_point_validates_n_sub_and_positions(op8):
    with pytest.raises(ValueError, match="n_sub"):
        cl.replace_point(op8, n_sub=0)
    with pytest.raises(ValueError, match="n_sub"):
        cl.replace_point(op8, n_sub=1.5)
    for name in ("x_wall", "y", "z"):
        for bad in (math.nan, math.inf):
            with pytest.raises(ValueError, match=name):
                cl.replace_point(op8, **{name: bad})
    # an explicit n_sub wins over the default that follows a new T
    assert cl.replace_point(op8, T=0.0005, n_sub=3).n_sub == 3
    assert cl.replace_point(op8, T=0.0005).n_sub == 2


def test_replace_point_moves_the_equilibrium_with_the_wall_and_references(op8):
    """A new y (or x_wall) is a new rest point: the wrist centre at (x_wall + fd/ke, y, z)."""
    p = cl.replace_point(op8, y=op8.y + 0.02, x_wall=op8.x_wall + 0.01)
    X = p.plant.fkine(p.q)
    assert p.ke * (X[0] - p.x_wall) == pytest.approx(p.fd, rel=1e-9)
    assert X[1] == pytest.approx(op8.y + 0.02, abs=1e-10)
    for adapt in (True, False):
        assert np.max(np.abs(cl.loop_step(p, p.x0, adapt) - p.x0)) < 1e-9


# --- linearization accuracy --------------------------------------------------------
def test_linear_one_lambda_response_matches_nonlinear_to_second_order(op8, lin8):
    """||Phi(x0 + d) - x0 - A d|| shrinks as ||d||^2: halving d divides it by ~4."""
    rng = np.random.default_rng(6)
    d0 = rng.standard_normal(14) * cl._SCALE
    A = lin8.monodromy()
    res = []
    for eps in (0.4, 0.2, 0.1):
        d = eps * d0
        r = (cl.loop_map(op8, op8.x0 + d) - op8.x0 - A @ d) / cl._SCALE
        lin_part = np.max(np.abs(A @ d / cl._SCALE))
        res.append(np.max(np.abs(r)))
        assert res[-1] < 1e-3 * lin_part  # the linear part explains > 99.9 %
    for a, b in zip(res, res[1:], strict=False):
        assert 3.5 < a / b < 4.5  # quadratic, not linear (2) or cubic (8)


def test_jacobian_does_not_depend_on_the_difference_step(op8, lin8, monkeypatch):
    """Truncation + rounding error of the central differences: < 1e-5 of ||A||."""
    A = lin8.monodromy()
    monkeypatch.setattr(cl, "_FD_STEP", 3e-3)
    A2 = cl.linearize(op8).monodromy()
    S = cl._SCALE
    scaled = lambda M: M * S[None, :] / S[:, None]  # noqa: E731
    assert np.linalg.norm(scaled(A2 - A), 2) < 1e-5 * np.linalg.norm(scaled(A), 2)


def test_runge_kutta_substeps_do_not_move_the_poles(op8, lin8):
    """The plant flow is resolved: 2 vs 4 substeps per 1 ms change no pole by 1e-6."""
    z4 = lin8.poles()
    z2 = cl.linearize(replace(op8, n_sub=2)).poles()
    assert np.max([np.min(np.abs(z2 - z)) for z in z4]) < 1e-6


def test_monodromy_is_affine_in_eta(op8, lin8):
    lin6 = cl.linearize(cl.replace_point(op8, eta=0.6))
    S = cl._SCALE
    D = (lin6.monodromy() - lin8.monodromy(0.6)) * S[None, :] / S[:, None]
    assert np.max(np.abs(D)) < 1e-6 * np.max(np.abs(lin6.monodromy() * S[None, :] / S[:, None]))


def test_statespace_has_dt_lambda_named_states_and_exact_force_tracking(op8, lin8):
    sys = lin8.sys
    assert isinstance(sys, control.StateSpace)
    assert sys.dt == op8.lam
    assert list(sys.state_labels) == list(cl.STATE_NAMES)
    assert list(sys.input_labels) == ["fd"] and sys.output_labels[0] == "force_error"
    # Eq. (17) integrates the force error: a step in f_d leaves no steady error, and the
    # wrist centre goes 1/ke deeper per newton; y, z do not move
    G = control.dcgain(sys)
    assert abs(G[0]) < 1e-6
    assert G[1] == pytest.approx(1.0 / op8.ke, rel=1e-6)
    assert abs(G[2]) < 1e-9 and abs(G[3]) < 1e-9


# --- the eta bound -----------------------------------------------------------------
def test_eta_bound_separates_stable_from_unstable(lin8):
    eta = cl.closed_loop_eta_bound(lin8)
    assert lin8.spectral_radius(eta * (1 - 1e-4)) < 1.0 < lin8.spectral_radius(eta * (1 + 1e-4))
    grid = np.linspace(1e-3, eta * 0.999, 50)
    assert all(lin8.spectral_radius(e) < 1 for e in grid)


def test_eta_bound_and_verdict_validate_their_arguments(lin8):
    for bad in (0, 1, 2.5):
        with pytest.raises(ValueError, match="num"):
            cl.closed_loop_eta_bound(lin8, num=bad)
    with pytest.raises(ValueError, match="rtol"):
        cl.closed_loop_eta_bound(lin8, rtol=0.0)
    with pytest.raises(ValueError, match="eta_max"):
        cl.closed_loop_eta_bound(lin8, eta_max=-1.0)
    for bad in (0.0, -0.1, 1.0, 1.5):
        with pytest.raises(ValueError, match="zeta_min"):
            cl.loop_verdict(lin8, 0.3, zeta_min=bad)
    with pytest.raises(ValueError, match="eta"):
        cl.loop_verdict(lin8, -0.1)


def test_loop_verdict_damping_threshold_matches_the_force_poles(lin8):
    """The verdict switches at the smallest damping ratio of the visible force poles,
    zeta = -ln|z| / |ln z| (computed here from the poles, independently)."""
    z = lin8.force_poles(0.6)
    s = np.log(z.astype(complex))
    zeta = float(np.min(-s.real / np.abs(s)))
    assert 0.0 < zeta < 1.0
    assert cl.loop_verdict(lin8, 0.6, zeta_min=zeta * 0.99) == "stable"
    assert cl.loop_verdict(lin8, 0.6, zeta_min=min(zeta * 1.01, 0.999)) == "oscillatory"


def test_200_hz_window_of_the_dhat_scale():
    """T = lam = 5 ms, eta = 0.3, ke = 40 000: stable for 0.36 < s < 1.33 (to 2 decimals,
    notebook 05), i.e. unstable at 0.355 and 1.335, stable at 0.365 and 1.325."""
    op = cl.operating_point("fig8", T=0.005)
    sw = cl.closed_loop_sweep(op, "dhat_scale", [0.355, 0.365, 1.325, 1.335])
    assert sw.rho[0] > 1.0 > sw.rho[1]
    assert sw.rho[2] < 1.0 < sw.rho[3]


def test_fast_sampling_exact_model_force_poles_approach_the_sampled_model():
    """No tool, no friction, D^ = D and T -> 0: the 1-D "sampled" model's poles and
    bound (stability.py), with an O(T) error."""
    dist, bounds = [], []
    for T in (0.0005, 0.0001):
        op = cl.operating_point("fig3_eta0.2", T=T, plant=nominal_arm(), model=nominal_arm())
        lin = cl.linearize(op)
        z1 = st.closed_loop_poles(op.eta, op.m[0], op.b[0], op.ke, op.lam, model="sampled")
        z = lin.poles()
        dist.append(max(np.min(np.abs(z - p)) for p in z1))
        bounds.append(cl.closed_loop_eta_bound(lin))
    ref = st.exact_eta_bound(1.0, 600.0, 40_000.0, 0.005, model="sampled")
    assert dist[1] < 0.3 * dist[0]  # O(T): T / 5 gives ~ / 5
    assert dist[1] < 0.01
    assert abs(bounds[1] / ref - 1) < 0.01
    assert abs(bounds[1] / ref - 1) < 0.5 * abs(bounds[0] / ref - 1)


def test_exact_model_at_200_hz_follows_the_digital_model():
    """T = lambda = 5 ms with D^ = D: b T/m = 2.2 > 2, no eta is stable (digital model)."""
    op = cl.operating_point("fig8", T=0.005, plant=nominal_arm(), model=nominal_arm())
    assert st.exact_eta_bound(1.0, 440.0, 40_000.0, 0.005, model="digital") == 0.0
    assert cl.closed_loop_eta_bound(cl.linearize(op)) == 0.0


# --- Eq. (48) ----------------------------------------------------------------------
def test_tdc_eigenvalues_match_direct_computation_and_limits(op8):
    D = true_arm().inertia(op8.q)
    Dm = nominal_arm().inertia(op8.q)
    for s in (0.5, 1.0, 2.0):
        ev = cl.tdc_eigenvalues(op8.q, s)
        direct = np.sort(np.linalg.eigvals(np.eye(3) - np.linalg.solve(D, s * Dm)).real)
        assert np.allclose(ev.eigenvalues, direct, atol=1e-12)
    # the tool only adds inertia: 0 < eig < 1 for the paper's D^
    ev = cl.tdc_eigenvalues(op8.q)
    assert ev.stable and np.all((ev.eigenvalues > 0) & (ev.eigenvalues < 1))
    # at the end of the stable scale range an eigenvalue sits on -1
    s_max = ev.stable_scales[1]
    assert cl.tdc_eigenvalues(op8.q, s_max).eigenvalues[0] == pytest.approx(-1.0, abs=1e-12)
    assert not cl.tdc_eigenvalues(op8.q, 1.01 * s_max).stable
    # D^ = D: the time-delay error dies in one sample
    exact = cl.tdc_eigenvalues(op8.q, plant=nominal_arm())
    assert np.allclose(exact.eigenvalues, 0.0, atol=1e-12)


# --- sweeps ------------------------------------------------------------------------
def test_sweep_eta_equals_spectral_radius_and_checks_input(op8, lin8):
    sw = cl.closed_loop_sweep(op8, "eta", [0.1, 0.5, 1.0])
    assert np.allclose(sw.rho, [lin8.spectral_radius(e) for e in (0.1, 0.5, 1.0)])
    assert np.allclose(sw.rho_per_sample, sw.rho ** (1 / 5))
    with pytest.raises(ValueError, match="parameter"):
        cl.closed_loop_sweep(op8, "m", [1.0])
    with pytest.raises(ValueError, match="T"):
        cl.closed_loop_sweep(op8, "T", [0.003])
    with pytest.raises(ValueError, match="values"):
        cl.closed_loop_sweep(op8, "ke", [-1.0])


def test_sweep_dhat_scale_beyond_the_48_range_is_unstable(op8):
    """D^ scaled past 2/mu_max puts a time-delay pole outside |z| = 1 (Eq. (48))."""
    s_max = cl.tdc_eigenvalues(op8.q).stable_scales[1]
    sw = cl.closed_loop_sweep(op8, "dhat_scale", [1.0, 1.05 * s_max])
    assert sw.rho[0] < 1.0 < sw.rho[1]


# --- validation against the nonlinear simulator --------------------------------------
CASES = [
    ("fig3_eta0.2", {}),
    ("fig8", {}),
    ("fig12_eta0.2", {}),
    ("fig8", {"T": 0.005}),
    ("fig8", {"T": 0.005, "ke": 80_000.0}),
    ("fig8", {"dhat_scale": 2.0}),
    ("fig8", {"b": 100.0}),
]


@pytest.mark.parametrize(("name", "kw"), CASES)
def test_simulated_rate_and_verdict_match_on_both_sides_of_the_bound(name, kw):
    """5 % is the issue's tolerance; the agreement found is ~1e-5."""
    op = cl.operating_point(name, **kw)
    lin = cl.linearize(op)
    eta_star = cl.closed_loop_eta_bound(lin)
    assert eta_star > 0
    skip = 0.3 if op.T == op.lam else 0.2
    for f in (0.9, 1.1):
        v = cl.validate(op, f * eta_star, lin=lin, skip=skip)
        assert v.window[1] - v.window[0] > 30
        assert abs(v.rel_diff) < 0.05
        assert abs(v.rel_diff) < 1e-3
        assert v.predicted_stable == (f < 1) == v.simulated_stable


def test_verdict_with_coulomb_friction(op8, lin8):
    """With 5 N m Coulomb friction: bounded below the bound, contact lost above it."""
    eta_star = cl.closed_loop_eta_bound(lin8)
    for f in (0.9, 1.1):
        v = cl.validate(op8, f * eta_star, lin=lin8, coulomb=True, dx=2e-5, duration=2.0)
        assert v.predicted_stable == (f < 1) == v.simulated_stable
        if f < 1:
            assert v.final_amplitude < 0.25 * op8.fd


def test_validate_linear_trajectory_tracks_the_simulation(op8, lin8):
    v = cl.validate(op8, 0.3, lin=lin8, duration=0.5)
    scale = np.max(np.abs(v.force_error))
    assert np.max(np.abs(v.force_error - v.force_error_linear)) < 1e-3 * scale
    assert math.isfinite(v.rho_measured)


def test_underdamped_robot_loop_bound_is_below_the_taylor_bound():
    """b = 100 < 2 sqrt(ke m): eta* of the robot loop at 1 kHz < b lam / (b lam + m)."""
    lin = cl.linearize(cl.operating_point("fig8", b=100.0))
    eta_star = cl.closed_loop_eta_bound(lin)
    taylor = st.taylor_eta_bound(1.0, 100.0, 0.005)
    assert eta_star < 0.8 * taylor
    assert cl.loop_verdict(lin, 0.95 * taylor) == "unstable"


def test_robot_loop_verdicts_at_1khz_agree_with_the_sampled_model_for_the_papers_etas():
    """Two independent models classify the paper's eta values the same way (k_e = 40 000)."""
    from fti_analysis.paper.parameters import DESIGN_POINTS

    for name, dp in (("fig3_eta0.2", "fig3"), ("fig8", "fig8"), ("fig12_eta0.2", "fig11_12")):
        d = DESIGN_POINTS[dp]
        lin = cl.linearize(cl.operating_point(name))
        for eta in d.etas:
            ref = st.stability_verdict(eta, d.m, d.b, 40_000.0, d.lam, model="sampled")
            assert cl.loop_verdict(lin, eta) == ref, (name, eta)


def test_exact_eta_bound_matches_the_unit_circle_crossings_of_the_rank_one_update(lin8):
    """Independent check of the scan + bisection: M(eta) = M0 + eta u v^T, so a pole
    on z = e^{j theta} needs 1 = eta v^T (zI - M0)^{-1} u with eta real."""
    from scipy.optimize import brentq

    M0 = lin8.monodromy(0.0)
    M1 = lin8.monodromy(1.0) - M0
    U, sv, Vt = np.linalg.svd(M1)
    assert sv[1] < 1e-8 * sv[0]  # rank one: (17) acts through one state
    u, v = U[:, 0] * sv[0], Vt[0]

    def g(th):
        return v @ np.linalg.solve(np.exp(1j * th) * np.eye(14) - M0, u)

    th = np.linspace(1e-4, np.pi, 20001)
    im = np.array([g(t).imag for t in th])
    etas = []
    for i in np.flatnonzero(np.sign(im[1:]) != np.sign(im[:-1])):
        t = brentq(lambda x: g(x).imag, th[i], th[i + 1], xtol=1e-14)
        gr = g(t).real
        if gr > 0:
            etas.append(1.0 / gr)
    gr = g(np.pi).real
    if gr > 0:
        etas.append(1.0 / gr)
    assert cl.closed_loop_eta_bound(lin8) == pytest.approx(min(etas), rel=2e-6)
