"""Benchmark of the contact identification, beside the reference library in the same run.

Targets (the work item's):

| operation | target |
|---|---|
| batch identification of a 20-s log at 1 kHz, the sensor included | <= 1 s |
| recursive least squares, Kelvin-Voigt's three parameters | <= 5 us a sample |

Beside each, in the same run: the identification without the sensor (``sensor=False``,
the previous design), scipy's ``curve_fit`` (numerical Jacobian, Levenberg-
Marquardt) on the same Hunt-Crossley samples from the same start, and a numpy RLS (the
textbook matrix update with ``np.outer`` per sample).  The logs are synthetic presses
(a Hunt-Crossley wall, n = 1.5, 0.1 N noise, seed 0), so the estimates are printed
against the truth too.

Run: ``python benchmarks/bench_identify.py`` (best of several repeats).
"""

from __future__ import annotations

import numpy as np
from _timing import best
from scipy.optimize import curve_fit

from fti_analysis.identify._contact import (
    RecursiveLeastSquares,
    fit_hunt_crossley,
    fit_kelvin_voigt,
    identify_contact,
)

K, N_EXP, LAM, XS = 2e7, 1.5, 0.3, 0.4


def log(n=20000, T=1e-3, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * T
    d0, w = (20.0 / K) ** (1 / N_EXP), 2 * np.pi * 2.0
    ramp, dramp = 1.0 - np.exp(-t / 0.2), np.exp(-t / 0.2) / 0.2
    wob, dwob = 1.0 + 0.3 * np.sin(w * t), 0.3 * w * np.cos(w * t)
    d, dd = d0 * ramp * wob, d0 * (dramp * wob + ramp * dwob)
    f = K * d**N_EXP * (1.0 + LAM * dd) + 0.1 * rng.standard_normal(n)
    free = np.zeros(500)
    return (np.concatenate([t[:500] - 0.5, t]), np.concatenate([0.1 * rng.standard_normal(500), f]),
            np.concatenate([XS - 1e-3 + free, XS + d]), np.concatenate([free, dd]))  # fmt: skip


def numpy_rls(x, xd, f):
    theta, P = np.zeros(3), 1e12 * np.eye(3)
    for i in range(f.size):
        phi = np.array([x[i], 1.0, xd[i]])
        Pphi = P @ phi
        k = Pphi / (1.0 + phi @ Pphi)
        theta = theta + k * (f[i] - phi @ theta)
        P = P - np.outer(k, Pphi)
    return theta


def main() -> None:
    t, f, x, xd = log()
    n = t.size
    est = identify_contact(t, f, x, xd)
    hc = est.hunt_crossley
    sf = est.sensor_fit
    t_batch = best(lambda: identify_contact(t, f, x, xd), 1, 5)
    t_contact = best(lambda: identify_contact(t, f, x, xd, sensor=False), 1, 5)
    t_seq = best(lambda: (identify_contact(t, f, x, xd, sensor=False),
                          identify_contact(t, f, x, xd)), 1, 3)  # fmt: skip
    s = slice(est.segments[0].start, est.segments[0].stop)
    kv = fit_kelvin_voigt(x[s], xd[s], f[s])
    t_hc = best(lambda: fit_hunt_crossley(x[s], xd[s], f[s], kv), 1, 5)
    raw = fit_hunt_crossley(x[s], xd[s], f[s], kv)

    def model(X, k, n_, lam, xs):
        d = np.maximum(X[0] - xs, 1e-300)
        return k * d**n_ * (1.0 + lam * X[1])

    p0 = [kv.ke, 1.0, kv.be / kv.ke, min(kv.surface, float(x[s].min()) - 1e-9)]
    ref = curve_fit(model, np.vstack([x[s], xd[s]]), f[s], p0=p0, maxfev=20000)[0]
    t_ref = best(lambda: curve_fit(model, np.vstack([x[s], xd[s]]), f[s], p0=p0,
                                   maxfev=20000), 1, 3)  # fmt: skip
    print(f"contact identification benchmark: a {n / 1000:g}-s log at 1 kHz ({n} samples), "
          f"Hunt-Crossley truth k = {K:g}, n = {N_EXP}, lambda = {LAM}, 0.1 N noise")  # fmt: skip
    print(f"batch identify_contact (detection, bias, KV, HC, the sensor through each): "
          f"{1e3 * t_batch:8.1f} ms  target 1000 ms "
          f"{'PASS' if t_batch <= 1.0 else 'FAIL'}")  # fmt: skip
    print(f"  the same without the sensor (the previous design, sensor=False): "
          f"{1e3 * t_contact:8.1f} ms; the sensor's share {1e3 * (t_batch - t_contact):.1f} ms; "
          f"both in one call of the timer: {1e3 * t_seq:.1f} ms")  # fmt: skip
    print(f"  sensor: delay {sf.delay_samples} (truth 0: an ideal sensor), cut-off "
          f"{'none' if sf.cutoff_hz is None else f'{sf.cutoff_hz:.0f} Hz'}")  # fmt: skip
    print(f"  model {est.model}; n = {hc.n:.4f} (truth {N_EXP}), k = {hc.k:.5g}, lambda = "
          f"{hc.lam:.4f}, surface {hc.surface:.7f} m (truth {XS})")  # fmt: skip
    print(f"Hunt-Crossley fit alone:   {1e3 * t_hc:8.1f} ms   scipy curve_fit (reference): "
          f"{1e3 * t_ref:8.1f} ms   ratio {t_ref / t_hc:.1f}x; "
          f"n {raw.n:.6f} vs {ref[1]:.6f}")  # fmt: skip
    xl, xdl, fl = x[s].tolist(), xd[s].tolist(), f[s].tolist()

    def ours():
        r = RecursiveLeastSquares(3, p0=1e12)
        for i in range(len(fl)):
            r.update((xl[i], 1.0, xdl[i]), fl[i])
        return r

    m = len(fl)
    t_rls = best(ours, 1, 5) / m
    t_np = best(lambda: numpy_rls(x[s], xd[s], f[s]), 1, 3) / m
    th = ours().theta
    thn = numpy_rls(x[s], xd[s], f[s])
    print(f"RLS (KV, 3 parameters):    {1e6 * t_rls:8.2f} us/sample  target 5 us "
          f"{'PASS' if t_rls <= 5e-6 else 'FAIL'};  numpy matrix RLS {1e6 * t_np:.2f} us/sample, "
          f"ratio {t_np / t_rls:.1f}x; k_e {th[0]:.6g} vs {thn[0]:.6g} N/m")  # fmt: skip


if __name__ == "__main__":
    main()
