"""The sensor's cut-off and delay, fitted through the contact model, against known truths.

References, each independent of the fit:

* the filter on the grid against scipy's ``lsim`` (a continuous first-order system
  driven by the same piecewise-linear input);
* synthetic touches: an analytic approach, impact and settling (position and velocity
  in closed form), the true force on a grid of 200 points a tick, filtered there by
  ``lsim`` and delayed by whole ticks, then sampled with seeded noise.  The truth is
  the wall's and the sensor's parameters.

Thresholds: noise-free, the delay exact and the cut-off within 0.5 %, k_e within
0.1 %, n within 0.005; with 0.1 N of noise (20 explicit seeds each), the delay exact,
the cut-off within 10 % and k_e within 3 % on every seed, and the 95 % intervals
covering the truth on at least 17 of 20 (the 90 % rule).  The full-robot validation
(the PUMA 560 through ROS 2 bags, 100 seeds) is tests/test_identify_validation.py.
"""

import math

import numpy as np
import pytest
from scipy.signal import lsim

from fti_analysis.identify import (
    ContactLog,
    fit_kelvin_voigt,
    fit_sensor,
    identify,
    identify_contact,
)
from fti_analysis.identify._sensor import UPSAMPLE, _Grid

FINE = 200


def _trajectory(t, v=0.1, xs=0.0, settle=0.02, wobble=0.3):
    """Free approach at v, then from t0 (x = xs) a damped settle to 0.6 mm in: closed form."""
    t0 = 0.15
    x = np.where(t < t0, xs + v * (t - t0), 0.0)
    xd = np.where(t < t0, v, 0.0)
    s = np.clip(t - t0, 0.0, None)
    D, w = 6e-4, 2 * np.pi * 4.0
    a = 1.0 / settle
    # x = xs + D (1 - e^{-a s}) + (v - aD) s e^{-a s}: x(0) = xs, x'(0) = v, x -> xs + D
    e = np.exp(-a * s)
    c = v - a * D
    xin = xs + D * (1 - e) + c * s * e + wobble * D * np.sin(w * s) * (1 - e) ** 2
    ws, u = wobble * D, 1 - e
    wob = w * np.cos(w * s) * u**2 + np.sin(w * s) * 2 * u * a * e
    vin = D * a * e + c * e - a * c * s * e + ws * wob
    on = t >= t0
    x[on], xd[on] = xin[on], vin[on]
    return x, xd


def _touch(seed, *, wall=("kv", 4e4, 0.0), T=1e-3, cutoff=30.0, delay=2, noise=0.1,
           n=1000):  # fmt: skip
    """A synthetic touch through a first-order sensor of ``cutoff`` Hz and ``delay`` ticks."""
    tf = np.arange((n - 1) * FINE + 1) * (T / FINE)
    x, xd = _trajectory(tf)
    if wall[0] == "kv":
        ke, be = wall[1], wall[2]
        f = np.where(x > 0.0, np.maximum(ke * x + be * xd, 0.0), 0.0)
    else:
        k, nn, lam = wall[1:]
        d = np.maximum(x, 0.0)
        f = np.maximum(k * d**nn * (1.0 + lam * xd), 0.0)
    tau = 1.0 / (2 * np.pi * cutoff)
    _, y, _ = lsim(([1.0], [tau, 1.0]), f, tf)
    y = y[::FINE]
    meas = np.concatenate([np.zeros(delay), y[: n - delay]])
    rng = np.random.default_rng(seed)
    meas = meas + noise * rng.standard_normal(n)
    return tf[::FINE], meas, x[::FINE], xd[::FINE]


def test_the_grid_filter_is_lsim_of_the_same_input():
    """The unrolled first-order hold on the grid equals scipy's lsim (linear interpolation
    between the grid points) to 1e-12 of the input's scale."""
    rng = np.random.default_rng(7)
    T = 1e-3
    x = np.cumsum(rng.standard_normal(60)) * 1e-4
    g = _Grid(x, np.gradient(x, T), T)
    Z = np.column_stack([g.x * 1e3, np.sin(np.arange(g.x.size) * 0.05), g.xd])
    tf = np.arange(g.x.size) * g.h
    for tau in (0.3e-3, 5e-3, 0.1):
        ours = g.filtered(Z, tau)
        for j in range(3):
            _, y, _ = lsim(([1.0], [tau, 1.0]), Z[:, j], tf, X0=[Z[0, j] * tau])
            ref = y[::UPSAMPLE]
            assert np.max(np.abs(ours[:, j] - ref)) <= 1e-12 * np.max(np.abs(Z[:, j])) + 1e-12


@pytest.mark.parametrize(("delay", "cutoff"), [(0, 20.0), (2, 30.0), (3, 80.0)])
def test_noise_free_kelvin_voigt_is_recovered(delay, cutoff):
    t, f, x, xd = _touch(0, delay=delay, cutoff=cutoff, noise=0.0, wall=("kv", 4e4, 30.0))
    on = f > 1.0
    s = fit_sensor(t, f, x, xd, fit_kelvin_voigt(x[on], xd[on], f[on]))
    assert s.delay_samples == delay
    assert s.cutoff_hz == pytest.approx(cutoff, rel=5e-3)
    assert s.contact.ke == pytest.approx(4e4, rel=1e-3)
    assert s.contact.surface == pytest.approx(0.0, abs=1e-6)
    assert s.delay_determined


def test_noise_free_hunt_crossley_is_recovered():
    wall = ("hc", 1.36e6, 1.5, 0.5)
    t, f, x, xd = _touch(0, wall=wall, delay=1, cutoff=31.25, noise=0.0)
    est = identify_contact(t, f, x, xd)
    assert est.model == "hunt-crossley"
    assert est.sensor_fit.delay_samples == 1
    assert est.sensor_fit.cutoff_hz == pytest.approx(31.25, rel=5e-3)
    assert est.hunt_crossley.n == pytest.approx(1.5, abs=5e-3)


def test_an_unfiltered_sensor_reads_as_no_filter_or_one_faster_than_the_rate():
    """Without a filter the cut-off found is None or above the Nyquist frequency."""
    t, f, x, xd = _touch(1, delay=1, cutoff=1e5, noise=0.05)
    est = identify_contact(t, f, x, xd)
    fit = est.sensor_fit
    assert fit.delay_samples == 1
    assert fit.cutoff_hz is None or fit.cutoff_hz > 500.0


@pytest.mark.parametrize("wall", [("kv", 4e4, 0.0), ("kv", 1.5e5, 50.0)])
def test_kelvin_voigt_through_a_noisy_sensor_on_20_seeds(wall):
    covered = {"ke": 0, "cutoff": 0}
    for seed in range(20):
        t, f, x, xd = _touch(seed, wall=wall, delay=2, cutoff=30.0)
        est = identify_contact(t, f, x, xd, hunt_crossley=False)  # the model: the validation's
        fit = est.sensor_fit
        assert fit.delay_samples == 2, seed
        assert fit.cutoff_hz == pytest.approx(30.0, rel=0.10), seed
        assert est.kelvin_voigt.ke == pytest.approx(wall[1], rel=0.03), seed
        lo, hi = est.ke_range()
        covered["ke"] += lo <= wall[1] <= hi
        clo, chi = fit.cutoff_interval
        covered["cutoff"] += clo <= 30.0 <= chi
    assert all(v >= 17 for v in covered.values()), covered


def test_hunt_crossley_through_a_noisy_sensor_on_20_seeds():
    wall = ("hc", 1.36e6, 1.5, 0.5)
    covered = {"n": 0, "cutoff": 0}
    for seed in range(20):
        t, f, x, xd = _touch(seed, wall=wall, delay=1, cutoff=31.25)
        est = identify_contact(t, f, x, xd)
        fit = est.sensor_fit
        assert est.model == "hunt-crossley", seed
        assert fit.delay_samples == 1, seed
        assert fit.cutoff_hz == pytest.approx(31.25, rel=0.10), seed
        assert est.hunt_crossley.n == pytest.approx(1.5, abs=0.05), seed
        lo, hi = est.hunt_crossley.interval("n")
        covered["n"] += lo <= 1.5 <= hi
        clo, chi = fit.cutoff_interval
        covered["cutoff"] += clo <= 31.25 <= chi
    assert all(v >= 17 for v in covered.values()), covered


def test_the_sensor_and_the_design_inputs():
    t, f, x, xd = _touch(3, delay=2, cutoff=30.0)
    est = identify(ContactLog.from_arrays(t, f, x, xd=xd))
    s = est.sensor()
    assert s.delay_samples == 2 and s.cutoff_hz == pytest.approx(30.0, rel=0.1)
    di = est.design_inputs()
    assert di["sensor"] == s and di["T"] == pytest.approx(1e-3)
    assert di["ke_min"] < 4e4 < di["ke_max"]
    assert est.approach_speed == pytest.approx(0.1, rel=0.02)
    no = identify(ContactLog.from_arrays(t, f, x, xd=xd), sensor=False)
    assert no.sensor_fit is None and no.design_inputs()["sensor"] is None
    with pytest.raises(ValueError, match="sensor was not identified"):
        no.sensor()


def test_a_log_whose_time_is_not_in_seconds():
    """Time in years (x 3e7): the 2-s window would hold no tick; it runs 100 at least."""
    t, f, x, xd = _touch(5, delay=2, cutoff=30.0)
    est = identify_contact(t * 3e7, f, x, xd / 3e7, hunt_crossley=False)
    assert est.kelvin_voigt.ke == pytest.approx(4e4, rel=0.03)
    assert est.sensor_fit.delay_samples == 2
    assert est.sensor_fit.cutoff_hz * 3e7 == pytest.approx(30.0, rel=0.1)


def test_a_bias_is_removed_from_the_free_approach():
    t, f, x, xd = _touch(4, delay=1, cutoff=40.0)
    est = identify_contact(t, f + 0.4, x, xd)
    assert est.bias == pytest.approx(0.4, abs=0.05)
    assert est.kelvin_voigt.surface == pytest.approx(0.0, abs=2e-6)
    given = identify_contact(t, f + 0.4, x, xd, bias=0.4)
    assert given.bias == 0.4


def test_bad_input_is_named():
    t, f, x, xd = _touch(0, noise=0.0)
    on = f > 1.0
    kv = fit_kelvin_voigt(x[on], xd[on], f[on])
    tj = t.copy()
    tj[500:] += 0.3e-3
    with pytest.raises(ValueError, match=r"uniformly sampled.*t\[500\]"):
        fit_sensor(tj, f, x, xd, kv)
    with pytest.raises(ValueError, match="max_delay must be in 0"):
        fit_sensor(t, f, x, xd, kv, max_delay=65)
    with pytest.raises(TypeError, match="max_delay must be an int, got 2.5"):
        fit_sensor(t, f, x, xd, kv, max_delay=2.5)
    with pytest.raises(TypeError, match="contact must be a KelvinVoigtFit"):
        fit_sensor(t, f, x, xd, "kv")
    with pytest.raises(ValueError, match="at least max_delay"):
        fit_sensor(t[:25], f[:25], x[:25], xd[:25], kv, max_delay=10)
    with pytest.raises(TypeError, match="sensor must be True or False"):
        identify_contact(t, f, x, xd, sensor="yes")
    with pytest.raises(ValueError, match="bias must be finite"):
        identify_contact(t, f, x, xd, bias=math.nan)
    # a log that is not uniform is fitted without the sensor, and says so
    est = identify_contact(tj, f, x, xd)
    assert est.sensor_fit is None
    assert any("sensor not fitted" in n for n in est.notes)
