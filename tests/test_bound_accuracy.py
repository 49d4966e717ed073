"""The accuracy of ForceLoop's exact bounds, against an independent reference.

The reference, written here from the text of :class:`fti_analysis.design.ForceLoop`
and shared with none of ``design._loopmap``'s algebra (no crossing polynomial, no
dimensionless groups, no rank-one update):

* ``_period_map``: the period map of the loop as implemented, in physical units, built
  column by column by stepping each unit state through the N ticks of one adaptation
  period in mpmath (``mp.expm`` for the plant and the filter over a tick, a list for the
  delay line, Eq. (17) with an explicit stored error for the "literal" timing, (42)
  with an explicit torque and velocity memory for time-delay control).  The state has
  one more entry than the package's for the literal timing (the stored error and the
  applied Ω are kept apart).
* ``_reference_eta``: η* as the first η > 0 at which the spectral radius of that map
  reaches 1: a dense scan and a bisection in double precision, then the bracket
  η_ref (1 ∓ 1e-11) checked in 30-digit arithmetic (``mp.eig``): the spectral radius is
  below 1 at the lower end and at least 1 at the upper one.  Where the double-precision
  bisection misses that bracket, it is bisected again in mpmath.

The stated accuracy is 1e-9 relative for ``eta_bound`` and ``ke_limit`` where the
stiffness group per adaptation period κ = k_e λ²/m is at least 1e-5, on 200 random loops,
half of them with time-delay control and a sensor delay of at least one tick, and
1e-14/κ below it (24 loops with κ in [1e-8, 1e-5]).
"""

from __future__ import annotations

import math
from functools import cache

import mpmath as mp
import numpy as np
import pytest
import scipy.linalg

from fti_analysis.design import ForceLoop, Sensor

#: The accuracy every bound is held to (relative), as stated in the docstrings.
ACCURACY = 1e-9

_DPS = 30


def _tick_parts(loop: ForceLoop, ke: float, exact: bool):
    """Exact ZOH of the continuous part (y, v, [s]) over one tick, input held.

    ideal: y'' = a (the command); tdc: m_r y'' = τ - k_e y; the filter s' = (k_e y - s)/τ_s.
    Returns (Φ, Γ, p) as nested lists (p x p, p) of mpmath numbers (``exact``) or floats.
    """
    F = mp.mpf if exact else float
    tdc = loop.inner == "tdc"
    filt = loop.sensor.cutoff_hz is not None
    p = 3 if filt else 2
    c = [[F(0)] * (p + 1) for _ in range(p + 1)]
    c[0][1] = F(1)
    if tdc:
        mr = F(loop.robot_mass)
        c[1][0] = -F(ke) / mr
        c[1][p] = 1 / mr
    else:
        c[1][p] = F(1)
    if filt:
        tau = 1 / (2 * (mp.pi if exact else math.pi) * F(loop.sensor.cutoff_hz))
        c[2][0] = F(ke) / tau
        c[2][2] = -1 / tau
    if exact:
        e = mp.expm(mp.matrix(c) * F(loop.T))
        e = [[e[i, j] for j in range(p + 1)] for i in range(p + 1)]
    else:
        e = scipy.linalg.expm(np.array(c) * loop.T).tolist()
    return [row[:p] for row in e[:p]], [row[p] for row in e[:p]], p


def _layout(loop: ForceLoop):
    filt = loop.sensor.cutoff_hz is not None
    d = loop.sensor.delay_samples
    p = 3 if filt else 2
    idx = {"y": 0, "v": 1}
    if filt:
        idx["s"] = 2
    idx["line"] = list(range(p, p + d))
    k = p + d
    if loop.inner == "tdc":
        idx["tau_prev"], idx["v_prev"] = k, k + 1
        k += 2
    idx["omega"] = k
    k += 1
    if loop.update == "literal":
        idx["stored"] = k
        k += 1
    return idx, k


def _step_period(loop: ForceLoop, ke, eta, parts, state: list, F) -> list:
    """One adaptation period (N ticks, the update at the first) on a state (a list)."""
    phi, gam, p = parts
    idx, _ = _layout(loop)
    m, b, T = F(loop.m), F(loop.b), F(loop.T)
    ke = F(ke)
    s = list(state)
    for k in range(loop.N):
        sample = s[idx["s"]] if "s" in idx else ke * s[0]
        line = idx["line"]
        if line:
            reading = s[line[-1]]
            for i in range(len(line) - 1, 0, -1):
                s[line[i]] = s[line[i - 1]]
            s[line[0]] = sample
        else:
            reading = sample
        err = -reading  # f_d - f_meas in deviations from f_d
        if k == 0:  # the update instant
            if loop.update == "literal":  # Ω(t) = Ω(t - λ) + η ε(t - λ)/b
                s[idx["omega"]] += eta * s[idx["stored"]] / b
                s[idx["stored"]] = err
            else:
                s[idx["omega"]] += eta * err / b
        acc = (-reading - b * s[1] + b * s[idx["omega"]]) / m  # (41), K = 0
        if loop.inner == "tdc":  # (42)
            u = s[idx["tau_prev"]] + F(loop.model_mass) * (acc - (s[1] - s[idx["v_prev"]]) / T)
            s[idx["tau_prev"]], s[idx["v_prev"]] = u, s[1]
        else:
            u = acc
        cont = [sum(phi[i][j] * s[j] for j in range(p)) + gam[i] * u for i in range(p)]
        s[:p] = cont
    return s


def _build(loop: ForceLoop, ke: float, exact: bool):
    F = mp.mpf if exact else float
    parts = _tick_parts(loop, ke, exact)
    _, n = _layout(loop)
    mats = []
    for eta in (0, 1):
        cols = []
        for j in range(n):
            e = [F(0)] * n
            e[j] = F(1)
            cols.append(_step_period(loop, ke, F(eta), parts, e, F))
        mats.append([[cols[j][i] for j in range(n)] for i in range(n)])
    return mats


@cache
def _period_map(loop: ForceLoop, ke: float):
    """(M_a, M_b) as mpmath matrices: the period map is M_a + η M_b (η enters (17) once)."""
    with mp.workdps(_DPS):
        ma, m1 = (mp.matrix(x) for x in _build(loop, ke, exact=True))
        return ma, m1 - ma


def _period_map_double(loop: ForceLoop, ke: float):
    """The same in double precision (scipy's expm): for the scans."""
    ma, m1 = (np.array(x) for x in _build(loop, ke, exact=False))
    return ma, m1 - ma


def _rho_double(loop, ke, eta) -> np.ndarray:
    ma, mb = _period_map(loop, ke)
    a = np.array(ma.tolist(), dtype=float)
    bb = np.array(mb.tolist(), dtype=float)
    eta = np.atleast_1d(np.asarray(eta, float))
    return np.max(np.abs(np.linalg.eigvals(a + eta[:, None, None] * bb)), axis=-1)


def _rho_mp(loop, ke, eta) -> mp.mpf:
    ma, mb = _period_map(loop, ke)
    with mp.workdps(_DPS):
        ev = mp.eig(ma + mp.mpf(eta) * mb, left=False, right=False)
        return max(abs(z) for z in ev)


def _reference_eta(loop: ForceLoop, ke: float, eta_max: float = 50.0) -> float:
    """The first η > 0 with spectral radius 1 (0.0 if unstable at once, inf if none)."""
    taylor = (loop.b * loop.lam / loop.m) / (1.0 + loop.b * loop.lam / loop.m)
    top = max(eta_max, 20.0 / taylor)  # up to 50 times the Taylor bound (32), and to 20
    etas = np.concatenate([np.geomspace(1e-9, 1e-2, 60), np.linspace(1e-2, top, 4000)[1:]])
    etas = etas * taylor
    rho = _rho_double(loop, ke, etas)
    bad = np.nonzero(rho >= 1.0)[0]
    if bad.size == 0:
        return math.inf
    if bad[0] == 0:
        return 0.0
    lo, hi = float(etas[bad[0] - 1]), float(etas[bad[0]])
    while hi - lo > 1e-15 * hi:
        mid = 0.5 * (lo + hi)
        if _rho_double(loop, ke, mid)[0] >= 1.0:
            hi = mid
        else:
            lo = mid
    ref = 0.5 * (lo + hi)
    # the bracket in 30 digits; where double precision did not hold it, bisect there
    delta = 1e-11
    if not (_rho_mp(loop, ke, ref * (1 - delta)) < 1 <= _rho_mp(loop, ke, ref * (1 + delta))):
        lo, hi = ref * (1 - 1e-6), ref * (1 + 1e-6)
        assert _rho_mp(loop, ke, lo) < 1 <= _rho_mp(loop, ke, hi), "no crossing near the scan's"
        while hi - lo > delta * hi:
            mid = 0.5 * (lo + hi)
            if _rho_mp(loop, ke, mid) < 1:
                lo = mid
            else:
                hi = mid
        ref = 0.5 * (lo + hi)
    return ref


def _random_loops(n: int, seed: int, log_kappa=(-5.0, 0.0)):
    """Random loops at a random stiffness: half time-delay control with a delay >= 1.

    The stiffness group per adaptation period, κ = k_e λ²/m, is log-uniform in
    10^log_kappa (by default the domain of the stated accuracy, [1e-5, 1]).
    """
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        i = len(out)
        tdc_delay = i % 2 == 0
        N = int(rng.choice([1, 2, 3, 4, 5, 6, 10, 20]))
        lam = float(10 ** rng.uniform(math.log10(5e-4), -2))
        T = lam / N
        m = float(10 ** rng.uniform(0, 2))
        beta = float(10 ** rng.uniform(math.log10(0.1), math.log10(3.0)))
        b = beta * m / lam
        if rng.uniform() < 0.6:  # a filter with T/τ in [0.02, 2]
            a = float(10 ** rng.uniform(math.log10(0.02), math.log10(2.0)))
            cut = a / T / (2 * math.pi)
        else:
            cut = None
        d = int(rng.integers(1, 4)) if tdc_delay else int(rng.integers(0, 3))
        update = ("literal", "immediate")[int(rng.integers(0, 2))]
        kappa = float(10 ** rng.uniform(*log_kappa))
        ke = kappa * m / lam**2
        if ke * T**2 / m < 1e-8:  # far below GROUP_RANGE's floor for the tick groups
            continue
        if tdc_delay or rng.uniform() < 0.2:
            mr = m * float(10 ** rng.uniform(math.log10(0.05), 0.5))
            mhat = mr * float(rng.uniform(0.7, 1.3))
            if ke * T**2 / mr > 4.0:  # a time-delay loop this stiff per tick is not sought
                continue
            loop = ForceLoop(m, b, lam, T=T, update=update, sensor=Sensor(cut, d), inner="tdc",
                             robot_mass=mr, model_mass=mhat)  # fmt: skip
        else:
            loop = ForceLoop(m, b, lam, T=T, update=update, sensor=Sensor(cut, d))
        out.append((loop, ke))
    return out


LOOPS = _random_loops(200, seed=20261223)

#: Below the stated domain: κ in [1e-8, 1e-5], where the slow poles sit within about κ of
#: z = 1 and the period map's rounding limits the bound to about 3e-15/κ (measured on
#: 300 random loops: 2.6e-9 for κ in [1e-6, 1e-5], 1.4e-8 in [1e-7, 1e-6], 2.3e-7 in
#: [1e-8, 1e-7]); the docstring states 1e-14/κ there.
SOFT = _random_loops(24, seed=20261224, log_kappa=(-8.0, -5.0))


@cache
def _ref(i: int) -> float:
    loop, ke = LOOPS[i]
    return _reference_eta(loop, ke)


@pytest.mark.parametrize("i", range(len(SOFT)))
def test_eta_bound_below_the_domain_is_within_its_stated_accuracy(i):
    loop, ke = SOFT[i]
    kappa = ke * loop.lam**2 / loop.m
    ref = _reference_eta(loop, ke)
    got = float(loop.eta_bound(ke))
    if ref in (0.0, math.inf):
        assert got == ref
    else:
        assert abs(got / ref - 1.0) <= max(ACCURACY, 1e-14 / kappa), (loop, ke, got, ref)


def test_the_random_loops_cover_what_the_accuracy_claim_names():
    tdc_delay = [lp for lp, _ in LOOPS if lp.inner == "tdc" and lp.sensor.delay_samples >= 1]
    assert len(LOOPS) == 200 and len(tdc_delay) >= 100
    kappas = [ke * lp.lam**2 / lp.m for lp, ke in LOOPS]
    assert min(kappas) >= 1e-5 and sum(k < 1e-4 for k in kappas) >= 20  # the domain's edge
    finite = [i for i in range(len(LOOPS)) if 0.0 < _ref(i) < math.inf]
    assert len(finite) >= 150  # most have a finite, positive bound


@pytest.mark.parametrize("i", range(len(LOOPS)))
def test_eta_bound_is_accurate_against_an_extended_precision_reference(i):
    loop, ke = LOOPS[i]
    ref = _ref(i)
    got = float(loop.eta_bound(ke))
    if ref in (0.0, math.inf):
        assert got == ref
    else:
        assert abs(got / ref - 1.0) <= ACCURACY, (loop, ke, got, ref)


def _rho_double_at(loop, ke, eta) -> float:
    """ρ of the double-precision reference map at one (η, k_e): for the scans."""
    ma, mb = _period_map_double(loop, ke)
    return float(np.max(np.abs(np.linalg.eigvals(ma + eta * mb))))


def _with_delay(loop: ForceLoop, d: int) -> ForceLoop:
    sensor = Sensor(loop.sensor.cutoff_hz, d)
    if loop.inner == "tdc":
        return ForceLoop(
            loop.m, loop.b, loop.lam, T=loop.T, update=loop.update, sensor=sensor, inner="tdc",
            robot_mass=loop.robot_mass, model_mass=loop.model_mass,
        )  # fmt: skip
    return ForceLoop(loop.m, loop.b, loop.lam, T=loop.T, update=loop.update, sensor=sensor)


#: The loops whose ke_limit and delay_margin are checked (every other one of LOOPS, so
#: half of them time-delay control with a delay): each check builds reference maps at
#: new stiffnesses or delays, a few hundred ms of mpmath.
SUBSET = [i for i in range(0, len(LOOPS), 2)] + [i for i in range(1, 60, 2)]


@pytest.mark.parametrize("i", SUBSET)
def test_ke_limit_is_accurate_against_the_reference(i):
    loop, ke = LOOPS[i]
    ref = _ref(i)
    if not 0.0 < ref < math.inf:
        return
    eta = 0.5 * ref
    got = loop.ke_limit(eta)
    start = 1e-4 * loop.m / loop.lam**2
    if got == 0.0:
        assert _rho_double_at(loop, start, eta) >= 1.0
        return
    assert math.isfinite(got)
    # stable on a scan from the start up to just below the limit, in double precision ...
    scan = np.geomspace(start, got * (1 - ACCURACY), 40)
    assert max(_rho_double_at(loop, k, eta) for k in scan) < 1.0
    # ... and the limit itself within 1e-9, in 30 digits
    assert _rho_mp(loop, got * (1 - ACCURACY), eta) < 1 <= _rho_mp(loop, got * (1 + ACCURACY), eta)


@pytest.mark.parametrize("i", SUBSET[::2])
def test_delay_margin_is_exact_against_the_reference(i):
    loop, ke = LOOPS[i]
    ref = _ref(i)
    if not 0.0 < ref < math.inf:
        return
    eta = 0.5 * ref
    extra = 6
    got = loop.delay_margin(eta, ke, max_extra=extra)
    d0 = loop.sensor.delay_samples
    assert got >= 0  # stable at half its own bound
    for j in range(got + 1):
        lp = _with_delay(loop, d0 + j)
        assert _rho_double_at(lp, ke, eta) < 1.0
    last = _with_delay(loop, d0 + got)
    assert _rho_mp(last, ke, eta) < 1
    if got < extra:
        assert _rho_mp(_with_delay(loop, d0 + got + 1), ke, eta) >= 1


#: Adversarial stiffness intervals for eta_bound_over: time-delay loops with a delay,
#: each over 2.6 decades around its stiffness (so most hold interior minima or the
#: onset of instability for every η).
OVER = [i for i in range(0, len(LOOPS), 2)][:40]


@pytest.mark.parametrize("i", OVER)
def test_eta_bound_over_is_never_above_a_dense_scan(i):
    loop, ke = LOOPS[i]
    assert loop.inner == "tdc" and loop.sensor.delay_samples >= 1
    k0 = max(ke / 20.0, 1e-5 * loop.m / loop.lam**2)  # within the stated domain, κ >= 1e-5
    k1 = min(ke * 20.0, 4.0 * loop.robot_mass / loop.T**2, 1e6 * loop.m / loop.T**2)
    eta, ke_w = loop.eta_bound_over(k0, k1)
    dense = np.asarray(loop.eta_bound(np.geomspace(k0, k1, 2001)))
    assert eta <= float(np.min(dense)) * (1 + ACCURACY)
    assert k0 <= ke_w <= k1
    if eta > 0.0:
        # the worst stiffness's own bound, and the reference's there
        assert abs(float(loop.eta_bound(ke_w)) / eta - 1.0) <= ACCURACY
        assert abs(_reference_eta(loop, ke_w) / eta - 1.0) <= ACCURACY
    else:
        assert float(np.min(dense)) == 0.0 or _reference_eta(loop, ke_w * (1 + 1e-9)) == 0.0


LAYOUTS = [
    (inner, a, d, N, update)
    for inner in ("ideal", "tdc")
    for a in (None, 0.3)
    for d in (0, 1, 2, 3)
    for N in (1, 2, 4, 7)
    for update in ("literal", "immediate")
]


@pytest.mark.parametrize("layout", LAYOUTS)
def test_the_coefficients_deflated_as_structural_zeros_are_zero(layout):
    """Without the deflation, every coefficient it sets to zero is rounding noise
    (<= 1e-12 of the largest), at random loops of each layout."""
    from fti_analysis.design import _loopmap

    inner, a, d, N, update = layout
    st = _loopmap.Structure(N, a, d, update, inner, 0.8, 0.9)
    k, j = st.structural_zeros()
    rng = np.random.default_rng(len(LAYOUTS) + LAYOUTS.index(layout))
    bt = 10 ** rng.uniform(-2, 0, 5)
    kt = 10 ** rng.uniform(-3, -1, 5)
    m0, g = st.period_maps(bt, kt)
    saved = st.structural_zeros
    st.structural_zeros = lambda: (0, 0)
    try:
        dc, nc = st.polynomials(m0, g)
    finally:
        st.structural_zeros = saved
    dmax = np.max(np.abs(dc), axis=-1)
    nmax = np.max(np.abs(nc), axis=-1)
    assert np.all(np.abs(dc[:, :k]) <= 1e-12 * dmax[:, None])
    assert np.all(np.abs(nc[:, : k + j]) <= 1e-12 * nmax[:, None])


def test_the_reported_time_delay_loop_is_stable_below_its_bound():
    """The loop an audit found "stable" below a bound that was 5.6e-4 too high."""
    loop = ForceLoop(m=26.1503, b=4206.76, lam=0.0005, T=0.0005, update="literal",
                     sensor=Sensor(127.16483894635583, 2), inner="tdc", robot_mass=5.06482,
                     model_mass=5.23263)  # fmt: skip
    ke = 17967.95145207526
    eta = float(loop.eta_bound(ke))
    assert abs(eta / _reference_eta(loop, ke) - 1.0) <= ACCURACY
    assert loop.spectral_radius(0.9995 * eta, ke) < 1.0 < loop.spectral_radius(1.0005 * eta, ke)


def test_eta_bound_over_catches_a_minimum_its_scan_missed(monkeypatch):
    """The a posteriori check: a scan that reports 5 % too high an η is caught by the
    stability check on the finer grid, and the cell is searched again."""
    from fti_analysis.design import _forceloop

    loop = ForceLoop(50.0, 1571.0, 0.005, sensor=Sensor(31.25, 1))
    true_eta, true_ke = loop.eta_bound_over(1e4, 1e5)
    real = _forceloop.minimise_over
    calls = []

    def wrong_first(func, grid):
        calls.append(len(grid))
        eta, ke = real(func, grid)
        return (1.05 * eta, ke) if len(calls) == 1 else (eta, ke)

    monkeypatch.setattr(_forceloop, "minimise_over", wrong_first)
    eta, ke = loop.eta_bound_over(1e4, 1e5)
    assert len(calls) == 2  # the check ran a second search
    assert abs(eta / true_eta - 1.0) <= ACCURACY and abs(ke / true_ke - 1.0) < 1e-6


def test_a_crossing_the_polynomial_misses_below_its_candidate_is_found():
    """A loop map near the identity (200 kHz, κ = 5e-9): the crossing polynomial's first
    candidate (3.0e-4) lies above the true crossing (1.3e-4), and the loop is unstable at
    half of it; that was reported as η* = 0 although the loop is stable at 1e-4."""
    loop = ForceLoop(50.0, 1571.0, 5e-6, sensor=Sensor(31.25, 1))
    eta = float(loop.eta_bound(1e4))
    assert loop.spectral_radius(1e-4, 1e4) < 1.0
    assert 1.2e-4 < eta < 1.4e-4
    assert loop.spectral_radius(0.99 * eta, 1e4) < 1.0 < loop.spectral_radius(1.01 * eta, 1e4)
