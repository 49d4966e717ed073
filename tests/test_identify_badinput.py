"""Bad input to fti_analysis.identify: a clear error naming the parameter.

One test per group of the bad-input checker's findings (tools/bad_input_cases/identify.py):
a non-finite contact model given to a fit (was a hang), the arrays (complex and strings
were converted silently, times not checked increasing, magnitudes whose squares
overflow, a force or position that does not vary), fit_hunt_crossley's ``start``, the
``hunt_crossley`` flag, detect_contact's ``threshold``, noise_std's input,
RecursiveLeastSquares (``n``, ``theta0``, ``update``), the readers' ``path``, and the
smaller ones (``bias``, ``min_samples``, a SensorFit made by hand).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.signal import lfilter

from fti_analysis.identify import (
    ContactLog,
    HuntCrossleyFit,
    KelvinVoigtFit,
    RecursiveLeastSquares,
    SensorFit,
    detect_contact,
    fit_hunt_crossley,
    fit_kelvin_voigt,
    fit_sensor,
    identify,
    identify_contact,
    noise_std,
)


def _press(n=700, sub=50, T=1e-3, v=0.05, depth=5e-4, tc=0.15, seed=0):
    """The checker's log: a Kelvin-Voigt press (4e4 N/m, 100 N s/m, surface 10 mm)
    through a 30 Hz sensor two ticks late at 1 kHz, 0.05 N of noise."""
    tf = np.arange(n * sub) * (T / sub)
    s = np.clip(tf - tc, 0.0, None)
    e = np.exp(-s * v / depth)
    w = 2 * math.pi * 10.0
    x = np.where(tf < tc, 0.01 - v * (tc - tf),
                 0.01 + depth * (1 - e) + 1e-4 * np.sin(w * s) * (1 - e) ** 2)  # fmt: skip
    xd = np.where(tf < tc, v, v * e + 1e-4 * (w * np.cos(w * s) * (1 - e) ** 2
                                             + np.sin(w * s) * 2 * (1 - e) * e * v / depth))
    true = np.where(x > 0.01, np.maximum(4e4 * (x - 0.01) + 100.0 * xd, 0.0), 0.0)
    a = math.exp(-(T / sub) * 2 * math.pi * 30.0)
    y = lfilter([1 - a], [1, -a], true)[::sub]
    f = np.r_[0.0, 0.0, y[:-2]] + 0.05 * np.random.default_rng(seed).standard_normal(n)
    return tf[::sub], f, x[::sub], xd[::sub]


T_, F_, X_, XD_ = _press()
ON = F_ > 1.0


@pytest.fixture(scope="module")
def kv():
    return fit_kelvin_voigt(X_[ON], XD_[ON], F_[ON])


def _kv(ke=4e4, be=100.0, surface=0.01):
    return KelvinVoigtFit(ke, be, surface, np.eye(3), 0.1, 10, 1.0)


def _spans(found):
    """detect_contact's stretches and threshold, comparable (t_loss may be NaN)."""
    segs, thr = found
    return [(s.start, s.stop) for s in segs], thr


def _hc(k=2e6, n=1.5, lam=0.5, surface=0.01):
    return HuntCrossleyFit(k, n, lam, surface, np.eye(4), 0.1, 10, 1.0)


# -- 1. a contact model that is not finite (fit_sensor hung on an infinite surface) ------


@pytest.mark.parametrize(
    ("contact", "name"),
    [
        (_kv(surface=math.inf), r"contact\.surface"),
        (_kv(ke=math.nan), r"contact\.ke"),
        (_kv(be=-math.inf), r"contact\.be"),
        (_hc(k=math.inf), r"contact\.k\b"),
        (_hc(n=math.nan), r"contact\.n\b"),
        (_hc(lam=math.inf), r"contact\.lam"),
        (_hc(surface=math.nan), r"contact\.surface"),
    ],
)
def test_fit_sensor_refuses_a_contact_model_that_is_not_finite(contact, name):
    with pytest.raises(ValueError, match=name + " must be finite"):
        fit_sensor(T_, F_, X_, XD_, contact)


def test_fit_hunt_crossleys_start_must_be_finite():
    with pytest.raises(ValueError, match=r"start\.surface must be finite"):
        fit_hunt_crossley(X_[ON], XD_[ON], F_[ON], start=_kv(surface=math.inf))


# -- 2. the arrays -------------------------------------------------------------------------


def test_arrays_complex_strings_unordered_huge_and_constant():
    x, xd, f = X_[ON], XD_[ON], F_[ON]
    with pytest.raises(TypeError, match=r"^x must be real"):
        fit_kelvin_voigt(x + 1j, xd, f)
    with pytest.raises(TypeError, match=r"^xd must be a real number"):
        fit_hunt_crossley(x, xd.astype(str), f)
    with pytest.raises(TypeError, match=r"^f must be a real number"):
        identify_contact(T_, [None] * T_.size, X_, XD_)
    with pytest.raises(TypeError, match=r"^t must be real"):
        detect_contact(T_ + 0j, F_)
    for call in (lambda t: detect_contact(t, F_), lambda t: identify_contact(t, F_, X_, XD_),
                 lambda t: fit_sensor(t, F_, X_, XD_, _kv())):  # fmt: skip
        with pytest.raises(ValueError, match=r"t must be strictly increasing: t\[1\]"):
            call(T_[::-1])
        with pytest.raises(ValueError, match=r"t must be strictly increasing: t\[9\]"):
            call(np.r_[T_[:9], T_[8], T_[10:]])
    # magnitudes whose squares overflow: refused naming the array, not an OverflowError
    with pytest.raises(ValueError, match=r"^f holds .* beyond 1e\+150"):
        fit_kelvin_voigt(x, xd, f * 1e300)
    with pytest.raises(ValueError, match=r"^x holds .* beyond 1e\+150"):
        fit_hunt_crossley(x * 1e300, xd, f)
    with pytest.raises(ValueError, match=r"^t holds .* beyond 1e\+150"):
        identify_contact(T_ * 1e300, F_, X_, XD_)
    with pytest.raises(ValueError, match=r"^xd holds .* beyond 1e\+150"):
        fit_sensor(T_, F_, X_, XD_ * 1e300, _kv())
    # a force or position that does not vary determines no sensor
    with pytest.raises(ValueError, match=r"^f does not vary"):
        fit_sensor(T_, 0 * F_ + 5.0, X_, XD_, _kv())
    with pytest.raises(ValueError, match=r"^x does not vary"):
        fit_sensor(T_, F_, 0 * X_ + 0.01, XD_, _kv())
    # the non-finite entry keeps its index
    with pytest.raises(ValueError, match="xd has a non-finite value at index 5"):
        fit_kelvin_voigt(x, np.where(np.arange(x.size) == 5, np.nan, xd), f)


# -- 3. fit_hunt_crossley's start ----------------------------------------------------------


def test_fit_hunt_crossleys_start(kv):
    x, xd, f = X_[ON], XD_[ON], F_[ON]
    for bad in ("x", 1.0, True, [1.0, 2.0], _hc()):
        with pytest.raises(TypeError, match=r"^start must be a KelvinVoigtFit"):
            fit_hunt_crossley(x, xd, f, start=bad)
    with pytest.raises(ValueError, match=r"^start\.ke must be finite"):
        fit_hunt_crossley(x, xd, f, start=_kv(ke=math.nan))
    with pytest.raises(ValueError, match=r"^start\.ke must be positive"):
        fit_hunt_crossley(x, xd, f, start=_kv(ke=-1e4))
    with pytest.raises(TypeError, match=r"^start\.be must be a real number"):
        fit_hunt_crossley(x, xd, f, start=_kv(be="100"))
    # a start from the fit itself is the default's
    a, b = fit_hunt_crossley(x, xd, f, start=kv), fit_hunt_crossley(x, xd, f)
    assert (a.k, a.n, a.lam, a.surface) == (b.k, b.n, b.lam, b.surface)


# -- 4. the hunt_crossley flag -------------------------------------------------------------


@pytest.mark.parametrize("bad", [1, 0, "x", None, np.bool_(True), 1.0])
def test_hunt_crossley_must_be_a_bool(bad):
    log = ContactLog.from_arrays(T_, F_, X_, XD_)
    with pytest.raises(TypeError, match=r"^hunt_crossley must be True or False"):
        identify(log, hunt_crossley=bad)
    with pytest.raises(TypeError, match=r"^hunt_crossley must be True or False"):
        identify_contact(T_, F_, X_, XD_, hunt_crossley=bad)


# -- 5. detect_contact's threshold ---------------------------------------------------------


def test_detect_contacts_threshold():
    for bad in ("x", 1 + 2j, [1.0, 2.0], True):
        with pytest.raises(TypeError, match=r"^threshold must be"):
            detect_contact(T_, F_, bad)
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(ValueError, match=r"^threshold must be finite"):
            detect_contact(T_, F_, bad)
    # numpy numbers are numbers
    assert _spans(detect_contact(T_, F_, np.float64(1.0))) == _spans(detect_contact(T_, F_, 1.0))


# -- 6. noise_std's input -----------------------------------------------------------------


def test_noise_std_checks_its_input():
    for bad in ("x", None, True, 1 + 2j, F_ + 1j, F_.astype(str)):
        with pytest.raises(TypeError, match=r"^f must be"):
            noise_std(bad)
    for bad, msg in ((math.nan, "f must be 1-D"), (np.ones((5, 2)), "f must be 1-D"),
                     ([1.0, 2.0], "f needs at least 3 samples"),
                     (np.r_[F_[:7], np.nan], "f has a non-finite value at index 7"),
                     (F_ * 1e300, "f holds")):  # fmt: skip
        with pytest.raises(ValueError, match=r"^" + msg):
            noise_std(bad)
    assert noise_std(list(F_)) == noise_std(F_)


# -- 7. RecursiveLeastSquares -------------------------------------------------------------


def test_recursive_least_squares_checks_n_theta0_phi_and_y():
    for bad in (3.0, "3", None, True, [3]):
        with pytest.raises(TypeError, match=r"^n must be an integer"):
            RecursiveLeastSquares(bad)
    for bad in (0, -1, 1001, 10**5):
        with pytest.raises(ValueError, match=r"^n must be 1 \.\.\. 1000"):
            RecursiveLeastSquares(bad)
    assert RecursiveLeastSquares(np.int64(3)).n == 3
    for bad in ("abc", [1.0, "2", 3.0], [1j, 0.0, 0.0]):
        with pytest.raises(TypeError, match=r"^theta0 must be"):
            RecursiveLeastSquares(3, theta0=bad)
    for bad in (5.0, [1.0, 2.0], np.zeros((3, 1)), [1.0, 2.0, math.nan]):
        with pytest.raises(ValueError, match=r"^theta0 must be"):
            RecursiveLeastSquares(3, theta0=bad)
    for n in (2, 3):  # the general update and the unrolled one
        rls = RecursiveLeastSquares(n)
        ok = [1.0] * n
        for bad in ("ab" + "c" * (n - 2), None, 1.0, [True] + [1.0] * (n - 1), [1j] * n):
            with pytest.raises(TypeError, match=r"^phi must be"):
                rls.update(bad, 2.0)
        for bad in ([1.0] * (n + 1), np.ones((n, 1)), [math.nan] * n, [1.0] * (n - 1) + [10**400]):
            with pytest.raises(ValueError, match=r"^phi must"):
                rls.update(bad, 2.0)
        for bad in ("x", None, 1 + 2j, [1.0, 2.0], np.array([2.0])):
            with pytest.raises(TypeError, match=r"^y must be"):
                rls.update(ok, bad)
        for bad in (math.nan, -math.inf, 10**400):
            with pytest.raises(ValueError, match=r"^y must be finite"):
                rls.update(ok, bad)
        with pytest.raises(ValueError, match=r"the update's denominator is inf for phi = "):
            rls.update([1e300] * n, 2.0)
        assert rls.samples == 0 and rls.theta == [0.0] * n  # nothing refused was taken
    # ints, numpy numbers and arrays give the floats' estimate
    a, b = RecursiveLeastSquares(3), RecursiveLeastSquares(3)
    for i in range(20):
        a.update((float(i), 1.0, 0.5 * i), 3.0 * i + 1.0)
        b.update(np.array([i, 1, 0.5 * i], dtype=np.float32), np.int64(3 * i + 1))
    assert a.theta == b.theta and a.P == b.P


# -- 8. the readers' path -----------------------------------------------------------------


@pytest.mark.parametrize("bad", [math.nan, None, True, [1.0], 5])
def test_readers_path_must_be_a_path(bad):
    with pytest.raises(TypeError, match=r"^path must be a file path"):
        ContactLog.from_csv(bad)
    pytest.importorskip("rosbags")
    with pytest.raises(TypeError, match=r"^path must be a file path"):
        ContactLog.from_bag(bad, "/ft_sensor/wrench", pose_topic="/tool_pose")


def test_a_binary_csv_names_the_file(tmp_path):
    p = tmp_path / "b.csv"
    p.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(ValueError, match=r"b\.csv is not a text CSV file"):
        ContactLog.from_csv(p)


# -- 9. bias, min_samples, a SensorFit made by hand; no warning -----------------------------


def test_bias_min_samples_and_a_sensor_fit_by_hand():
    log = ContactLog.from_arrays(T_, F_, X_, XD_)
    for bad in (1e300, -1e300, 1e9 * float(np.max(np.abs(F_)))):
        with pytest.raises(ValueError, match=r"^bias = .* beyond 1e\+06 times"):
            identify(log, bias=bad, sensor=False)
    with pytest.raises(ValueError, match=r"^bias must be finite"):
        identify(log, bias=math.inf, sensor=False)
    with pytest.raises(TypeError, match=r"^bias must be a real number"):
        identify(log, bias="0.1", sensor=False)
    # numpy integers (and integral floats) are counts
    spans = _spans(detect_contact(T_, F_, 1.0, 5))
    assert _spans(detect_contact(T_, F_, 1.0, np.int64(5))) == spans
    assert _spans(detect_contact(T_, F_, 1.0, 5.0)) == spans
    for bad, kind in (("5", TypeError), (None, TypeError), (True, TypeError),
                      (2.5, ValueError), (0, ValueError), (math.nan, ValueError)):  # fmt: skip
        with pytest.raises(kind, match=r"^min_samples must be"):
            detect_contact(T_, F_, 1.0, bad)
    args = dict(T=1e-3, delay_samples=2, tau=0.0053, tau_interval=(0.005, 0.0056),
                confidence=0.95, rss_by_delay=(1.0, 1.0), rss=1.0, rows=100)  # fmt: skip
    for name, bad, kind in (("tau", "x", TypeError), ("tau", None, TypeError),
                            ("tau", -1.0, ValueError), ("tau", math.nan, ValueError),
                            ("delay_samples", 1.5, ValueError),
                            ("delay_samples", "2", TypeError), ("delay_samples", -1, ValueError),
                            ("T", 0.0, ValueError), ("T", math.inf, ValueError)):  # fmt: skip
        with pytest.raises(kind, match=rf"^{name} must be"):
            SensorFit(**{**args, name: bad})
    s = SensorFit(**{**args, "delay_samples": np.int64(2)}).sensor()
    assert s.delay_samples == 2 and s.cutoff_hz == pytest.approx(1 / (2 * math.pi * 0.0053))


def test_hunt_crossley_fits_print_no_overflow_warning():
    rng = np.random.default_rng(2)
    x = 0.01 + 1e-3 * rng.random(300)
    xd = 0.02 * rng.standard_normal(300)
    f = 2e6 * (x - 0.01) ** 4.9 * (1 + 0.5 * xd) + 1e-6 * rng.standard_normal(300)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        try:
            fit_hunt_crossley(x, xd, f)
        except ValueError:  # a fit that fails says so; no warning on the way
            pass
