"""Contact identification on synthetic logs whose truth is known.

The logs here are the contact laws themselves sampled with seeded white noise (the
full-robot logs, with the sensor's filter and delay, come with the sensor's
identification).  References: the truth; for the intervals, their coverage over 100
explicit seeds (at least 90 of 100 must cover the truth at 95 %); for the recursive
fit, the batch least squares.
"""

import math

import numpy as np
import pytest

from fti_analysis.identify._contact import (
    RecursiveLeastSquares,
    detect_contact,
    fit_kelvin_voigt,
    identify_contact,
    noise_std,
)

SEEDS = range(100)


def _press(seed, law, noise=0.1, n=2000, T=1e-3):
    """A press from the surface to about 20 N, then held with a slow 2-Hz wobble of the
    penetration (0.3 of it)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * T
    d0, w, ph = law["d0"], 2 * np.pi * 2.0, rng.uniform(0, 2 * np.pi)
    # loading from the surface over ~0.2 s, then held with the wobble
    ramp, dramp = 1.0 - np.exp(-t / 0.2), np.exp(-t / 0.2) / 0.2
    wob, dwob = 1.0 + 0.3 * np.sin(w * t + ph), 0.3 * w * np.cos(w * t + ph)
    d, dd = d0 * ramp * wob, d0 * (dramp * wob + ramp * dwob)
    xs = 0.4
    x, xd = xs + d, dd + 0.0
    if law["kind"] == "kv":
        f = law["k"] * d + law["b"] * xd
    else:
        f = law["k"] * d ** law["n"] * (1.0 + law["lam"] * xd)
    return t, f + noise * rng.standard_normal(n), x, xd, xs


KV = {"kind": "kv", "k": 1e5, "b": 200.0, "d0": 2e-4}
HC = {"kind": "hc", "k": 2e7, "n": 1.5, "lam": 0.3, "d0": (20.0 / 2e7) ** (1 / 1.5)}


def test_noise_std_recovers_the_noise():
    t = np.arange(20000) * 1e-3
    for seed, sigma in enumerate((0.05, 0.1, 0.5)):
        rng = np.random.default_rng(seed)
        f = 20.0 + 2.0 * np.sin(2 * np.pi * 0.5 * t) + sigma * rng.standard_normal(t.size)
        assert noise_std(f) == pytest.approx(sigma, rel=0.03)


def test_detect_contact_onset_loss_and_no_contact():
    t = np.arange(3000) * 1e-3
    f = np.where((t >= 0.5) & (t < 1.2), 20.0, 0.0) + np.where((t >= 2.0), 15.0, 0.0)
    segs, thr = detect_contact(t, f, threshold=1.0)
    assert [(s.start, s.stop) for s in segs] == [(500, 1200), (2000, 3000)]
    assert segs[0].t_onset == t[500] and segs[0].t_loss == t[1200]
    assert math.isnan(segs[1].t_loss) and thr == 1.0
    # the default threshold sees through a sensor bias of 3 N and 0.1 N noise
    rng = np.random.default_rng(0)
    segs, thr = detect_contact(t, f + 3.0 + 0.1 * rng.standard_normal(t.size))
    assert [(s.start, s.stop) for s in segs] == [(500, 1200), (2000, 3000)]
    assert 3.0 < thr < 4.0
    with pytest.raises(ValueError, match="has no contact: the largest force is 0.5 N"):
        detect_contact(t, np.full(t.size, 0.5), threshold=1.0)
    with pytest.raises(ValueError, match="f has a non-finite value at index 3"):
        detect_contact(t, np.where(np.arange(t.size) == 3, np.nan, 1.0))


def test_kelvin_voigt_within_3_percent_and_its_intervals_cover_the_truth():
    covered = {"ke": 0, "be": 0, "surface": 0}
    worst = 0.0
    for seed in SEEDS:
        t, f, x, xd, xs = _press(seed, KV)
        r = fit_kelvin_voigt(x, xd, f)
        worst = max(worst, abs(r.ke / KV["k"] - 1.0))
        for name, truth in (("ke", KV["k"]), ("be", KV["b"]), ("surface", xs)):
            lo, hi = r.interval(name)
            covered[name] += lo <= truth <= hi
    assert worst < 0.03  # k_e within 3 % at 0.1 N noise, on every seed
    assert all(v >= 90 for v in covered.values()), covered


def test_hunt_crossley_n_within_0_05_and_its_intervals_cover_the_truth():
    covered = {"k": 0, "n": 0, "lam": 0, "tangent": 0}
    worst = 0.0
    for seed in range(40):  # each fit is a nonlinear solve: 40 seeds, the same 90 % rule
        t, f, x, xd, xs = _press(seed, HC)
        est = identify_contact(t, f, x, xd)
        assert est.model == "hunt-crossley"
        r = est.hunt_crossley
        worst = max(worst, abs(r.n - HC["n"]))
        for name in ("k", "n", "lam"):
            lo, hi = r.interval(name)
            covered[name] += lo <= HC[name] <= hi
        # the design's range: the tangent stiffness at the median press force
        d = (est.fd / HC["k"]) ** (1 / HC["n"])
        lo, hi = est.ke_range()
        covered["tangent"] += lo <= HC["n"] * HC["k"] * d ** (HC["n"] - 1) <= hi
    assert worst < 0.05
    assert all(v >= 36 for v in covered.values()), covered


def test_the_model_the_data_support():
    t, f, x, xd, _ = _press(1, KV)
    est = identify_contact(t, f, x, xd)
    assert est.model == "kelvin-voigt" and est.notes  # n's interval holds 1
    lo, hi = est.ke_range()
    assert lo < KV["k"] < hi and hi / lo < 1.02
    t, f, x, xd, _ = _press(1, HC)
    est = identify_contact(t, f, x, xd)
    assert est.model == "hunt-crossley" and est.surface == pytest.approx(0.4, abs=2e-6)
    lo, hi = est.ke_range()
    assert hi / lo < 1.2


def test_recursive_least_squares_equals_the_batch_fit():
    t, f, x, xd, xs = _press(3, KV)
    batch = fit_kelvin_voigt(x, xd, f)
    rls = RecursiveLeastSquares(3, p0=1e12)
    for i in range(f.size):
        rls.update((x[i], 1.0, xd[i]), f[i])
    k, c, b = rls.theta
    assert k == pytest.approx(batch.ke, rel=1e-6) and b == pytest.approx(batch.be, rel=1e-5)
    assert -c / k == pytest.approx(batch.surface, abs=1e-9)
    # the general update (n = 4: a zero regressor added) gives the same estimate
    rls4 = RecursiveLeastSquares(4, p0=1e12)
    for i in range(f.size):
        rls4.update((x[i], 1.0, xd[i], 0.0), f[i])
    assert rls4.theta[:3] == pytest.approx(rls.theta, rel=1e-6)
    # forgetting tracks a stiffness that changes half way
    f2 = np.where(t < 1.0, f, 2.0 * KV["k"] * (x - xs) + KV["b"] * xd)
    rls = RecursiveLeastSquares(3, forgetting=0.995, p0=1e12)
    for i in range(f.size):
        rls.update((x[i], 1.0, xd[i]), f2[i])
    assert rls.theta[0] == pytest.approx(2.0 * KV["k"], rel=0.03)


def test_bad_input_is_named():
    t, f, x, xd, _ = _press(0, KV)
    with pytest.raises(ValueError, match="one length"):
        identify_contact(t, f[:-1], x, xd)
    with pytest.raises(ValueError, match="confidence must be in"):
        identify_contact(t, f, x, xd, confidence=1.0)
    with pytest.raises(ValueError, match="x has a non-finite value at index 5"):
        fit_kelvin_voigt(np.where(np.arange(x.size) == 5, np.inf, x), xd, f)
    with pytest.raises(ValueError, match="rank < 3"):
        fit_kelvin_voigt(np.full(50, 0.401), np.zeros(50), np.full(50, 20.0))
    with pytest.raises(ValueError, match="forgetting must be in"):
        RecursiveLeastSquares(3, forgetting=1.5)
    with pytest.raises(ValueError, match="phi must have 3 entries"):
        RecursiveLeastSquares(3).update((1.0, 2.0), 3.0)
    with pytest.raises(ValueError, match="not finite"):
        RecursiveLeastSquares(3).update((math.nan, 1.0, 0.0), 3.0)


def test_a_full_robot_log_through_a_bag(tmp_path):
    """The six-axis PUMA 560 under the paper's law (200 Hz, f_d = 20 N) pressing a
    Kelvin-Voigt floor (k_e = 5e4 N/m) 5 mm below its tool, the sensor unfiltered and
    undelayed with 0.1 N noise (seed 1), two RK4 substeps a tick; the log written to a
    ROS 2 bag (wrench and pose topics), read back and identified: Kelvin-Voigt's k_e
    within 3 %, the surface within 10 µm, the range holding 5e4.  Which model the data
    support is a decision near a threshold, counted over 100 seeds by the validation
    (tests/test_identify_validation.py), not asserted on one."""
    from fti_analysis.controller import ApproachReference, ForceTrackingController
    from fti_analysis.env import Wall
    from fti_analysis.identify import ContactLog, identify, write_bag
    from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT
    from fti_analysis.paper.puma560 import LINKS6, Q_NOMINAL6
    from fti_analysis.robot import SerialArm, Tool
    from fti_analysis.sensor import ForceSensor
    from fti_analysis.sim import simulate

    arm = SerialArm(LINKS6, tool=Tool(tcp=(0.0, 0.0, 0.2)))
    T0 = arm.fkine(Q_NOMINAL6)
    z0 = T0[2, 3] - 0.005
    ref = ApproachReference(T0[:3, 3], T0[:3, :3], (0, 0, -1), 0.01, 0.5)
    ctrl = ForceTrackingController(arm, IMPEDANCE_EXPERIMENT, ref, (0, 0, -1), fd=20.0)
    sensor = ForceSensor(noise_std=0.1, cutoff_hz=math.inf, delay_samples=0, seed=1)
    res = simulate(arm, ctrl, Wall((0, 0, 1), (0, 0, z0), ke=5e4), Q_NOMINAL6, 2.0, n_sub=2,
                   sensor=sensor)  # fmt: skip
    log = ContactLog.from_arrays(res.t, res.f_press_meas, -res.x[:, 2])  # x into the floor
    bag = tmp_path / "touch"
    write_bag(bag, log, axis=(0, 0, -1))
    back = ContactLog.from_bag(bag, "/ft_sensor/wrench", pose_topic="/tool_pose",
                               axis=(0, 0, -1))  # fmt: skip
    est = identify(back)
    assert est.kelvin_voigt.ke == pytest.approx(5e4, rel=0.03)
    assert est.kelvin_voigt.surface == pytest.approx(-z0, abs=1e-5)
    lo, hi = est.kelvin_voigt.interval("ke")
    assert lo < 5e4 < hi
