"""The effective mass along the force axis, against an independent reference.

The reference: a point mass m_r pressed by a known actuation force u(t) (a multisine
around 25 N, 3 to 17 Hz) against a Kelvin–Voigt wall (k_e = 5e4 N/m, b_e = 100 N s/m),
with a constant bias c = -2 N, integrated by scipy's ``solve_ivp`` (DOP853,
rtol 1e-11, atol 1e-14, restarted at every touch and lift-off so that the force's jump
b_e ẋ at a touch falls on a step boundary), sampled at 1 kHz for 2 s.  The logged f
gets 0.1 N of seeded white noise, u 0.05 N; the velocity is the reference's.

The claims and their thresholds, fixed before looking at the numbers and not moved:

* pressed in steady contact (no touch or lift-off in the log), for 3.7 kg and 1.5 kg:
  the mass within 2 % of the truth on each of 20 seeds, and the 95 % interval holding
  the truth on at least 17 of the 20 (a binomial(20, 0.95) count falls below 17 with
  probability 1.6 %); measured: within 0.08 % (3.7 kg) and 0.6 % (1.5 kg), 19 and 19
  of 20 (over 200 seeds the standardised errors have mean 0.03 and 0.06, standard
  deviation 1.01 and 1.02);
* with the approach, the impact and the bounces in the log: within 2 % still
  (measured 0.05 % and 0.4 %); the interval is not claimed there (the acceleration's
  jump at a touch defeats every finite difference; for 1.5 kg it held on 0 of 20,
  see ``fit_effective_mass``'s Notes);
* why fourth-order differences: on the noise-free 3.7 kg log they give the mass to
  5e-6, the central differences of ``numpy.gradient`` are off by about (ωΔt)²/6
  (measured 1.9e-3, some five standard errors: with them the interval held on 0 of
  20 seeds).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fti_analysis.identify._log import ContactLog, write_bag
from fti_analysis.identify._mass import (
    MassFit,
    _acceleration,
    effective_mass,
    fit_effective_mass,
)

KE, BE, BIAS = 5e4, 100.0, -2.0  # the wall (N/m, N s/m) and the constant force c (N)
FS, DURATION = 1000.0, 2.0  # sampling (Hz), log length (s)
SIGMA_F, SIGMA_U = 0.1, 0.05  # noise on the logged contact force and actuation (N)
SEEDS = range(20)
MASS_TOLERANCE = 0.02  # relative, on every seed
MIN_COVERED = 17  # of 20 seeds, the 95 % interval


def _u(t):
    """The actuation force (N): a multisine around 25 N, 3 to 17 Hz."""
    return (
        25.0
        + 6.0 * np.sin(2 * np.pi * 3.0 * t)
        + 4.0 * np.sin(2 * np.pi * 11.0 * t + 0.5)
        + 3.0 * np.sin(2 * np.pi * 17.0 * t + 1.0)
    )


def _wall(x, xd):
    """Kelvin–Voigt, never pulling: f = max(k_e x + b_e ẋ, 0) beyond the surface x = 0."""
    return np.where(x > 0.0, np.maximum(KE * x + BE * xd, 0.0), 0.0)


@functools.lru_cache
def _press(m: float, start: str) -> tuple[np.ndarray, ...]:
    """The reference log (t, x, xd, u, f), noise-free: ``start`` "contact" at the static
    equilibrium under u(0), or "approach" 2 mm before the wall, at rest."""

    def rhs(t, y):
        return [y[1], (_u(t) - _wall(y[0], y[1]) + BIAS) / m]

    def surface(t, y):  # touch and lift-off: the force may jump there
        return y[0]

    surface.terminal = True
    t = np.arange(int(DURATION * FS) + 1) / FS
    y0 = [(_u(0.0) + BIAS) / KE if start == "contact" else -2e-3, 0.0]
    x, xd = np.empty_like(t), np.empty_like(t)
    t0, filled = 0.0, 0
    while filled < t.size:
        sol = solve_ivp(rhs, (t0, t[-1]), y0, method="DOP853", rtol=1e-11, atol=1e-14,
                        dense_output=True, events=surface)  # fmt: skip
        end = sol.t[-1]
        upto = t.size if sol.status == 0 else int(np.searchsorted(t, end, side="right"))
        x[filled:upto], xd[filled:upto] = sol.sol(t[filled:upto])
        filled = upto
        if sol.status == 0:
            break
        # restart just past the crossing, on the other side of the surface
        t0, y0 = end, sol.y_events[0][0]
        y0 = [np.sign(y0[1]) * 1e-15, y0[1]]
    return t, x, xd, _u(t), _wall(x, xd)


def _noisy(m: float, start: str, seed: int):
    t, x, xd, u, f = _press(m, start)
    rng = np.random.default_rng(seed)
    return (t, x, xd, u + SIGMA_U * rng.standard_normal(t.size),
            f + SIGMA_F * rng.standard_normal(t.size))  # fmt: skip


def test_the_reference_presses_in_steady_contact_and_the_approach_touches_and_bounces():
    for m in (3.7, 1.5):
        _, _, _, _, f = _press(m, "contact")
        assert f.min() > 1.0  # in contact on every sample: no jump in the acceleration
    _, x, _, _, f = _press(3.7, "approach")
    touches = np.count_nonzero(np.diff((x > 0).astype(int)) == 1)
    assert touches >= 2 and f[0] == 0.0 and f[-1] > 0.0


# --- accuracy against the reference -------------------------------------------------
@pytest.mark.parametrize("m", [3.7, 1.5])
def test_mass_within_2_percent_on_each_seed_and_the_95_interval_holds_it_on_17_of_20(m):
    errors, covered, bias_covered = [], 0, 0
    for seed in SEEDS:
        fit = fit_effective_mass(*_noisy(m, "contact", seed))
        errors.append(abs(fit.mass / m - 1.0))
        lo, hi = fit.interval("mass", 0.95)
        covered += lo <= m <= hi
        lo, hi = fit.interval("bias")
        bias_covered += lo <= BIAS <= hi
        assert fit.n_samples == 2001 and 0.9 * SIGMA_F < fit.sigma < 1.3 * SIGMA_F
    assert max(errors) < MASS_TOLERANCE, max(errors)
    assert covered >= MIN_COVERED, covered
    assert bias_covered >= MIN_COVERED, bias_covered


@pytest.mark.parametrize("m", [3.7, 1.5])
def test_mass_within_2_percent_with_the_impact_and_bounces_in_the_log(m):
    errors = [abs(fit_effective_mass(*_noisy(m, "approach", s)).mass / m - 1.0) for s in SEEDS]
    assert max(errors) < MASS_TOLERANCE, max(errors)


def test_fourth_order_differences_remove_the_bias_of_central_differences():
    t, x, xd, u, f = _press(3.7, "contact")
    fit = fit_effective_mass(t, x, xd, u, f)
    assert abs(fit.mass / 3.7 - 1.0) < 2e-5 and abs(fit.bias - BIAS) < 1e-3
    # the same regression on numpy.gradient's acceleration: off by ~(omega dt)^2 / 6
    A = np.column_stack([np.gradient(xd, t, edge_order=2), -np.ones(t.size)])
    m_central = np.linalg.lstsq(A, u - f, rcond=None)[0][0]
    assert m_central / 3.7 - 1.0 > 1e-3


def test_the_acceleration_is_fourth_order_also_on_uneven_times_and_from_the_position():
    w = 2 * np.pi * 20.0
    errors = []
    for dt in (2e-3, 1e-3):
        t = np.arange(0.0, 0.5, dt)
        a, _ = _acceleration(t, np.sin(w * t) / w, t)  # xd = sin(wt)/w: a = cos(wt)
        errors.append(np.abs(a - np.cos(w * t))[2:-2].max())
    assert 14.0 < errors[0] / errors[1] < 18.0  # 2^4 = 16
    rng = np.random.default_rng(3)
    t = np.cumsum(1e-3 * (1.0 + 0.4 * (rng.random(500) - 0.5)))  # +-20 % jitter
    a, _ = _acceleration(t, np.sin(w * t) / w, t)
    assert np.abs(a - np.cos(w * t)).max() < 1e-4
    a, _ = _acceleration(t, None, -np.cos(w * t) / w**2)  # from x alone
    assert np.abs(a - np.cos(w * t))[2:-2].max() < 1e-4


def test_without_a_velocity_the_mass_comes_from_the_position():
    t, x, xd, u, f = _press(3.7, "contact")
    assert abs(fit_effective_mass(t, x, None, u, f).mass / 3.7 - 1.0) < 1e-3


def test_effective_mass_reads_the_log_and_takes_a_modelled_force():
    t, x, xd, u, f = _noisy(3.7, "contact", 0)
    log = ContactLog.from_arrays(t, f, x, xd=xd, u=u)
    fit = effective_mass(log, confidence=0.9)
    direct = fit_effective_mass(t, x, xd, u, f, confidence=0.9)
    assert isinstance(fit, MassFit) and fit == direct and fit.confidence == 0.9
    assert fit.interval() == direct.interval("mass", 0.9)
    clean = _press(3.7, "contact")[4]
    assert effective_mass(log, f=clean).sigma < fit.sigma  # the model's force: u's noise only
    # no xd in the log: the second derivative of x, not log.velocity()'s central differences
    t, x, _, u, f = _press(3.7, "contact")
    assert abs(effective_mass(ContactLog.from_arrays(t, f, x, u=u)).mass / 3.7 - 1) < 1e-3


def test_mass_fit_is_frozen_with_a_read_only_covariance():
    fit = fit_effective_mass(*_noisy(3.7, "contact", 1))
    with pytest.raises(AttributeError):
        fit.mass = 1.0
    with pytest.raises(ValueError):
        fit.cov[0, 0] = 0.0
    assert fit.cov.shape == (2, 2) and fit.rss == pytest.approx(fit.sigma**2 * (2001 - 2))
    lo, hi = fit.interval()
    lo99, hi99 = fit.interval("mass", 0.99)
    assert lo99 < lo < fit.mass < hi < hi99


# --- bad input ----------------------------------------------------------------------
def _small(n: int = 50):
    t = np.arange(n) * 1e-3
    w = 2 * np.pi * 10.0
    xd = 0.01 * np.sin(w * t)
    f = np.full(n, 5.0)
    return t, -0.01 / w * np.cos(w * t), xd, 2.0 * 0.01 * w * np.cos(w * t) + f, f


@pytest.mark.parametrize(
    ("index", "bad", "match"),
    [
        (0, np.nan, r"t is not finite at index 3 \(nan\); 2 NaN"),
        (1, np.inf, r"x is not finite at index 3 \(inf\)"),
        (2, -np.inf, r"xd is not finite at index 3 \(-inf\)"),
        (3, np.nan, r"u is not finite at index 3"),
        (4, np.inf, r"f is not finite at index 3"),
    ],
)
def test_a_nan_or_infinity_is_refused_naming_the_parameter_and_first_index(index, bad, match):
    args = [np.array(a) for a in _small()]
    args[index][[3, 7]] = bad
    with pytest.raises(ValueError, match=match):
        fit_effective_mass(*args)


def test_lengths_shapes_counts_times_and_types_are_refused_naming_the_parameter():
    t, x, xd, u, f = _small()
    with pytest.raises(ValueError, match="u has 49 samples but t has 50"):
        fit_effective_mass(t, x, xd, u[:-1], f)
    with pytest.raises(ValueError, match="xd has 51 samples but t has 50"):
        fit_effective_mass(t, x, np.append(xd, 0.0), u, f)
    with pytest.raises(ValueError, match=r"f must be 1-D .* shape \(5, 10\)"):
        fit_effective_mass(t, x, xd, u, f.reshape(5, 10))
    with pytest.raises(ValueError, match="at least 5 samples, got 4"):
        fit_effective_mass(t[:4], x[:4], xd[:4], u[:4], f[:4])
    t_bad = t.copy()
    t_bad[6] = t_bad[5]
    with pytest.raises(ValueError, match=r"t must be strictly increasing: t\[6\]"):
        fit_effective_mass(t_bad, x, xd, u, f)
    with pytest.raises(TypeError, match="u must be a real number"):
        fit_effective_mass(t, x, xd, ["a"] * 50, f)
    with pytest.raises(TypeError, match="f is required"):
        fit_effective_mass(t, x, xd, u, None)
    with pytest.raises(ValueError, match=r"confidence must be in \(0, 1\), got 1.5"):
        fit_effective_mass(t, x, xd, u, f, confidence=1.5)
    fit = fit_effective_mass(t, x, xd, u, f)
    with pytest.raises(ValueError, match="name must be one of .*'mass', 'bias'.*got 'k'"):
        fit.interval("k")
    with pytest.raises(ValueError, match="confidence must be positive, got 0.0"):
        fit.interval("mass", 0.0)


def test_an_acceleration_without_variation_is_refused_as_not_identifiable():
    t, x, _, u, f = _small()
    for xd in (np.full(50, 0.02), 0.3 * t, np.zeros(50)):  # constant velocity, acceleration
        with pytest.raises(ValueError, match="acceleration from xd does not vary .* not ident"):
            fit_effective_mass(t, x, xd, u, f)
    with pytest.raises(ValueError, match="acceleration from x does not vary"):
        fit_effective_mass(t, 0.1 + 0.02 * t, None, u, f)


def test_a_mass_that_is_not_positive_is_refused_as_not_allowed_by_the_log():
    t, x, xd, u, f = _small()
    with pytest.raises(ValueError, match=r"fitted mass is not positive \(m_r = -2 kg.*does not "
                                         r"allow the effective mass"):  # fmt: skip
        fit_effective_mass(t, x, xd, 2 * f - u, f)  # u's sign flipped


def test_effective_mass_refuses_a_log_without_u_and_what_is_not_a_log():
    t, x, xd, u, f = _small()
    message = (
        "the log has no actuation force u: the effective mass is not identifiable from "
        "positions and forces alone"
    )
    with pytest.raises(ValueError, match=f"^{message}$"):
        effective_mass(ContactLog.from_arrays(t, f, x, xd=xd))
    with pytest.raises(TypeError, match="log must be a fti_analysis.identify.ContactLog"):
        effective_mass({"t": t, "u": u})
    with pytest.raises(ValueError, match="f has 3 samples but t has 50"):
        effective_mass(ContactLog.from_arrays(t, f, x, xd=xd, u=u), f=[1.0, 2.0, 3.0])


# --- the u column of a ContactLog -------------------------------------------------------
def _log_with_u() -> ContactLog:
    t, x, xd, u, f = _noisy(3.7, "contact", 2)
    return ContactLog.from_arrays(t, f, x, xd=xd, x_cmd=1.01 * x, u=u, source="bench")


def test_u_is_a_checked_read_only_optional_column_kept_by_slice_and_to_dict():
    log = _log_with_u()
    assert log.columns == ("t", "f", "x", "xd", "x_cmd", "u") and "u" in log.to_dict()
    with pytest.raises(ValueError):
        log.u[0] = 0.0
    part = log.slice(0.5, 1.0)
    assert np.array_equal(part.u, log.u[(log.t >= 0.5) & (log.t <= 1.0)])
    assert ContactLog.from_arrays(log.t, log.f, log.x).u is None
    t = np.arange(8.0)
    u = np.ones(8)
    u[4] = np.nan
    with pytest.raises(ValueError, match=r"column 'u' is not finite at index 4"):
        ContactLog.from_arrays(t, t, t, u=u)
    with pytest.raises(ValueError, match="column 'u' has 7 samples but t has 8"):
        ContactLog(t, t, t, u=t[:7])
    # the positional order of the earlier fields is kept: source is still the sixth
    assert ContactLog(t, t, t, None, None, "old order").source == "old order"


def test_u_round_trips_exactly_through_csv_and_a_dataframe(tmp_path):
    log = _log_with_u()
    back = ContactLog.from_csv(log.to_csv(tmp_path / "log.csv"))
    assert back.columns == log.columns
    for c in log.columns:
        assert np.array_equal(getattr(back, c), getattr(log, c)), c
    frame = ContactLog.from_dataframe(log.to_pandas())
    assert frame.columns == log.columns
    for c in log.columns:
        assert np.array_equal(getattr(frame, c), getattr(log, c)), c
    assert effective_mass(back) == effective_mass(log) == effective_mass(frame)


def test_u_is_mapped_and_takes_the_axis_sign_but_not_the_sensor_sign(tmp_path):
    import pandas as pd  # the dev extra installs it

    p = tmp_path / "robot.csv"
    rows = "\n".join(f"{0.01 * i},{2.0 * i},{-0.001 * i},{-3.0 * i}" for i in range(6))
    p.write_text(f"time,fz,z,effort_z\n{rows}\n")
    mapping = {"t": "time", "f": "fz", "x": "z", "u": "effort_z"}
    log = ContactLog.from_csv(p, mapping, axis_sign=-1, sign=-1)
    assert np.array_equal(log.f, 2.0 * np.arange(6)) and np.array_equal(log.u, 3.0 * np.arange(6))
    df = pd.read_csv(p)
    assert np.array_equal(ContactLog.from_dataframe(df, mapping, axis_sign=-1, sign=-1).u, log.u)
    with pytest.raises(ValueError, match=r"column 'u' \(mapped to 'tau'\) is not in"):
        ContactLog.from_csv(p, {**mapping, "u": "tau"})
    assert ContactLog.from_csv(p, {"t": "time", "f": "fz", "x": "z"}).u is None


def test_a_bag_carries_no_u(tmp_path):
    log = _log_with_u().slice(0.0, 0.05)
    back = ContactLog.from_bag(write_bag(tmp_path / "run", log), "/ft_sensor/wrench",
                               pose_topic="/tool_pose")  # fmt: skip
    assert back.u is None and np.array_equal(back.f, log.f)
