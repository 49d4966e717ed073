"""The paper's claims (Figs. 2-13 of Sec. VII, Figs. 15 and 17 of Sec. VIII) as measured checks.

Figs. 15 and 17 are experiments; their claims are checked on the simulated
counterparts of :mod:`fti_analysis.paper.experiments` (no measured data exist), and the
table says so.

Every claim is evaluated on the numbers of the simulated runs of
:mod:`fti_analysis.paper.scenarios`; each :class:`Claim` states the paper's words, the
metric, the threshold decided before looking at the verdict, the measured value
and the verdict (``"reproduced"`` or ``"not reproduced"``, with the reason when not).

Metrics used (force error ``e = fd - fe``):

* ``rms_contact``: RMS of e from first contact to the end (impact included);
* ``rms_settled``: RMS of e from 0.5 s after first contact to the end;
* ``overshoot``: peak ``fe - fd`` within 0.5 s after first contact;
* ``rings``: reversals of e between +1 N and -1 N within 0.5 s after first contact
  (0 for a non-oscillatory impact);
* ``osc(t0, t1)``: half the peak-to-peak of e in a window;
* ``mean_err(window)``: mean of e on a crack/burr flank;
* ``wall_gap``: the largest ``|x - x_e(z)|`` from 0.5 s after first contact on, and
  whether contact held all that time (position tracking, Figs. 4, 5, 9).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .parameters import IMPEDANCE_EXPERIMENT
from .scenarios import _KE, ScenarioResult, scenario

__all__ = [
    "Claim",
    "CLAIM_RUNS",
    "EXPERIMENT_RUNS",
    "EXPERIMENT_SEEDS",
    "seed_key",
    "experiment_claims",
    "rms_window",
    "osc_window",
    "rings",
    "wall_gap",
    "evaluate_claims",
    "claims_markdown",
    "claims_summary",
    "claims_text",
    "write_claims",
    "read_claims",
    "write_readme_table",
]

#: The simulated experiments (Sec. VIII) that the claims need.
EXPERIMENT_RUNS: tuple[str, ...] = ("exp_flat", "exp_curved")

#: Further sensor-noise seeds of each experiment that the tests re-run and compare with
#: the committed seed distribution (the nominal is seed 0).  Result keys
#: ``"<name>@seed<k>"``.
EXPERIMENT_SEEDS: tuple[int, ...] = (1, 2)


def seed_key(name: str, seed: int) -> str:
    """Result key of experiment ``name`` with sensor-noise seed ``seed`` (``"exp_flat@seed1"``).

    Parameters
    ----------
    name : str
        The experiment (``"exp_flat"``, ``"exp_curved"``).
    seed : int
        The sensor-noise seed.
    """
    return f"{name}@seed{seed}"


#: Every scenario of Sec. VII that the claims need.
CLAIM_RUNS: tuple[str, ...] = (
    "fig2_tdc",
    "fig2_ct",
    "fig3_eta0.75",
    "fig3_eta0.2",
    "fig3_eta0.05",
    "fig6_dxe0.03",
    "fig6_dxe0.06",
    "fig6_dxe0.1",
    "fig7",
    "fig8",
    "fig10_b200",
    "fig10_b400",
    "fig11_eta0.67",
    "fig11_eta0.8",
    "fig12_eta0.05",
    "fig12_eta0.2",
    "fig12_eta0.5",
    "fig13",
    "fig3_eta0.05@ke40000",  # Fig. 4's comparison at constant stiffness (runs.VARIANTS)
)


@dataclass(frozen=True)
class Claim:
    """One claim of the paper, checked on the simulation.

    Attributes
    ----------
    figure : str
    claim : str
        What the paper says (paraphrased closely).
    metric : str
        What is measured and the threshold for "reproduced".
    measured : str
        The measured numbers.
    passed : bool
        Whether the threshold holds.
    verdict : str
        ``"reproduced"`` or ``"not reproduced: <why>"``.
    values : dict
        The raw measured numbers.
    """

    figure: str
    claim: str
    metric: str
    measured: str
    passed: bool
    verdict: str
    values: dict


def rms_window(res: ScenarioResult, t0: float, t1: float = math.inf) -> float:
    """RMS of ``fd - fe`` over ``t0 <= t < t1``.

    Parameters
    ----------
    res : ScenarioResult
        A simulated run.
    t0, t1 : float
        The window (s); ``t1`` defaults to the end of the run.

    Returns
    -------
    float
        The RMS force error (N); NaN when no sample lies in the window.

    Examples
    --------
    >>> import numpy as np
    >>> from fti_analysis.paper.scenarios import ScenarioResult
    >>> t = np.arange(4.0); z = np.zeros((4, 3))
    >>> r = ScenarioResult(t, z, z, z, z, np.array([0., 1, 3, 3]), np.full(4, 2.0),
    ...                      t, t > 0, z, t, t, {})
    >>> rms_window(r, 1.0)
    1.0
    """
    w = (res.t >= t0) & (res.t < t1)
    e = res.fd[w] - res.f_press[w]
    return float(np.sqrt(np.mean(e**2))) if e.size else math.nan


def osc_window(res: ScenarioResult, t0: float, t1: float) -> float:
    """Half the peak-to-peak of ``fd - fe`` over ``t0 <= t < t1`` (N).

    Parameters
    ----------
    res : ScenarioResult
        A simulated run.
    t0, t1 : float
        The window (s).

    Returns
    -------
    float
        ``(max e - min e) / 2`` of the force error e in the window (N); NaN when no
        sample lies in it.

    Examples
    --------
    >>> import numpy as np
    >>> from fti_analysis.paper.scenarios import ScenarioResult
    >>> t = np.arange(4.0); z = np.zeros((4, 3))
    >>> r = ScenarioResult(t, z, z, z, z, np.array([0., 1, 3, 3]), np.full(4, 2.0),
    ...                      t, t > 0, z, t, t, {})
    >>> osc_window(r, 1.0, 4.0)   # e = 1, -1, -1
    1.0
    """
    w = (res.t >= t0) & (res.t < t1)
    e = res.fd[w] - res.f_press[w]
    return float(0.5 * (e.max() - e.min())) if e.size else math.nan


def rings(res: ScenarioResult, band: float = 1.0, span: float = 0.5) -> int:
    """Reversals of ``fd - fe`` between ``+band`` and ``-band`` within ``span`` s of contact.

    Parameters
    ----------
    res : ScenarioResult
        A simulated run.
    band : float
        Half-width (N) of the dead band: the error must leave ``[-band, band]`` on the
        other side to count as a reversal.
    span : float
        Time after first contact (s) over which reversals are counted.

    Returns
    -------
    int
        The number of reversals; 0 when the run never makes contact.

    Examples
    --------
    >>> import numpy as np
    >>> from fti_analysis.paper.scenarios import ScenarioResult
    >>> t = np.arange(5) * 0.1; z = np.zeros((5, 3))
    >>> fe = np.array([0.0, 22.0, 18.0, 22.0, 20.0])   # e = 20, -2, 2, -2, 0
    >>> r = ScenarioResult(t, z, z, z, z, fe, np.full(5, 20.0), t, fe > 0, z, t, t, {})
    >>> rings(r)
    2
    """
    idx = np.nonzero(res.contact)[0]
    if idx.size == 0:
        return 0
    tc = res.t[idx[0]]
    w = (res.t >= tc) & (res.t < tc + span)
    side, n = 0, 0
    for v in (res.fd[w] - res.f_press[w]).tolist():
        if v > band:
            n += side < 0
            side = 1
        elif v < -band:
            n += side > 0
            side = -1
    return n


def _tc(res: ScenarioResult) -> float:
    return float(res.metrics["t_contact"])


def wall_gap(res: ScenarioResult, settle: float = 0.5) -> tuple[float, bool]:
    """Largest ``|x - x_e(z)|`` (m) from ``settle`` s after first contact, and contact held.

    Parameters
    ----------
    res : fti_analysis.paper.scenarios.ScenarioResult
        A Sec. VII run.
    settle : float, optional
        Time after the first contact from which the gap is measured (s); default 0.5.

    Returns
    -------
    (float, bool)
        The largest gap (m) and whether contact was held all that time.

    Examples
    --------
    >>> import numpy as np
    >>> from fti_analysis.paper.scenarios import ScenarioResult
    >>> t = np.arange(4.0); X = np.zeros((4, 3)); X[:, 0] = [0.0, 1.0, 1.002, 0.999]
    >>> r = ScenarioResult(t, X, X, X, X, t, t, t, t > 0, X, np.ones(4), t, {},
    ...                      metrics={"t_contact": 1.0})
    >>> gap, held = wall_gap(r)
    >>> round(gap, 6), held
    (0.002, True)
    """
    w = res.t >= _tc(res) + settle
    return float(np.max(np.abs(res.x[w, 0] - res.xe[w]))), bool(np.all(res.contact[w]))


def _position_claim(figure: str, claim: str, res: ScenarioResult, variation: float) -> Claim:
    gap, held = wall_gap(res)
    return _claim(
        figure,
        claim,
        "from 0.5 s after first contact: contact never lost and |x - xe(z)| <= 1 mm "
        f"while the wall moves {variation * 1e3:.0f} mm",
        f"max |x - xe| = {gap * 1e3:.2f} mm; contact {'held' if held else 'lost'}",
        held and gap <= 1e-3,
        "",
        {"gap": gap, "held": held},
    )


def _claim(figure, claim, metric, measured, passed, why_not, values) -> Claim:
    verdict = "reproduced" if passed else f"not reproduced: {why_not}"
    return Claim(figure, claim, metric, measured, bool(passed), verdict, values)


def _fig2_robust_control(R: Mapping) -> list[Claim]:
    """Fig. 2: the robust position controller against the uncompensated force, and the
    overshoots at the sudden stiffness changes (49)."""
    out: list[Claim] = []
    tdc, ct = R["fig2_tdc"], R["fig2_ct"]
    a, b = tdc.metrics["rms_error"], ct.metrics["rms_error"]
    out.append(
        _claim(
            "Fig. 2",
            "force tracking with the robust position controller is excellent compared "
            "with the uncompensated force",
            "RMS force error after contact settles: uncompensated >= 5 x compensated",
            f"{a:.2f} N vs {b:.2f} N (ratio {b / a:.1f})",
            b >= 5 * a,
            "",
            {"rms_tdc": a, "rms_ct": b},
        )
    )
    peaks = [osc_window(tdc, ts, ts + 0.1) * 2 for ts in (2.0, 4.0)]
    quiet = osc_window(tdc, 1.5, 1.95) * 2
    out.append(
        _claim(
            "Fig. 2",
            "force overshoots at the sudden changes of environment stiffness (49)",
            "peak |fd - fe| in 0.1 s after t = 2 s and 4 s >= 5 N, while < 0.5 N "
            "on the steady wall before",
            f"{peaks[0]:.1f} N at 2 s, {peaks[1]:.1f} N at 4 s; {quiet:.3f} N before",
            min(peaks) >= 5.0 and quiet < 0.5,
            "",
            {"peak_2s": peaks[0], "peak_4s": peaks[1], "steady": quiet},
        )
    )
    return out


def _fig3_adaptation_gain(R: Mapping) -> list[Claim]:
    """Fig. 3: eta = 0.75 (the Taylor bound) oscillates, 0.2 tracks best, 0.05 has the
    smallest impact overshoot."""
    from ..stability import exact_eta_bound

    out: list[Claim] = []
    f3 = {e: R[f"fig3_eta{e}"] for e in ("0.75", "0.2", "0.05")}
    rc = {e: rms_window(r, _tc(r)) for e, r in f3.items()}
    rg = {e: rings(r) for e, r in f3.items()}
    os_ = {e: r.metrics["overshoot"] for e, r in f3.items()}
    sc3 = scenario("fig3_eta0.75")
    ke3 = float(_KE[sc3.stiffness](_tc(f3["0.75"])))
    bound = float(exact_eta_bound(sc3.gains.m[0], sc3.gains.b[0], ke3, sc3.lam, model="sampled"))
    kind3 = "decaying, not growing" if sc3.eta < bound else "growing"
    out.append(
        _claim(
            "Fig. 3",
            "eta = 0.75 (the Taylor bound) gives quite oscillatory force tracking",
            "force-error reversals (+-1 N) within 0.5 s of contact: eta = 0.75 >= 3 x eta = 0.2",
            f"{rg['0.75']} vs {rg['0.2']} reversals (exact sampled bound "
            f"eta* = {bound:.3f} at the contact's ke = {ke3:.0f} N/m: {kind3}, oscillation)",
            rg["0.75"] >= 3 * max(rg["0.2"], 1),
            "",
            {"rings": rg, "exact_bound": bound},
        )
    )
    best = min(rc, key=rc.get)
    out.append(
        _claim(
            "Fig. 3",
            "eta = 0.2 gives the best force tracking",
            "RMS force error from first contact on is smallest for eta = 0.2",
            ", ".join(f"eta={e}: {v:.2f} N" for e, v in rc.items()),
            best == "0.2",
            f"eta = {best} is best",
            {"rms_contact": rc},
        )
    )
    out.append(
        _claim(
            "Fig. 3",
            "eta = 0.05 notably minimizes the initial impact overshoot, but the force "
            "error is a little larger than with eta = 0.2",
            "impact overshoot smallest for eta = 0.05 and RMS error after settling "
            "larger than for eta = 0.2",
            ", ".join(f"eta={e}: {v:.1f} N" for e, v in os_.items())
            + f"; settled RMS {f3['0.05'].metrics['rms_error']:.2f} vs "
            f"{f3['0.2'].metrics['rms_error']:.2f} N",
            min(os_, key=os_.get) == "0.05"
            and f3["0.05"].metrics["rms_error"] > f3["0.2"].metrics["rms_error"],
            "",
            {"overshoot": os_},
        )
    )
    return out


def _fig4_fig5_stiffness_and_position(R: Mapping) -> list[Claim]:
    """Figs. 4, 5: no overshoot from the stiffness changes (50), against the same eta = 0.05
    run at a constant stiffness; the tool follows the sinusoidal wall and the crack."""
    out: list[Claim] = []
    f4 = R["fig3_eta0.05"]
    key = "fig3_eta0.05@ke40000"
    w = f4.t >= _tc(f4) + 0.5
    dke = float(np.max(np.abs(f4.f_press[w] - R[key].f_press[w])))
    out.append(
        _claim(
            "Fig. 4",
            "no force overshoots due to the changes of environment stiffness (50)",
            "from 0.5 s after contact, max |fe(ke (50)) - fe(ke = 40 000 N/m constant)| "
            "< 1 N (5 % of fd), eta = 0.05",
            f"{dke:.2f} N",
            dke < 1.0,
            "the varying stiffness moves the force",
            {"max_dfe": dke},
        )
    )
    out.append(
        _position_claim(
            "Fig. 4",
            "position tracking on x (eta = 0.05): the tool follows the unknown sinusoidal wall",
            f4,
            scenario("fig3_eta0.05").depth,
        )
    )
    out.append(
        _position_claim(
            "Fig. 5",
            "position tracking over the triangular crack with the adaptive law (eta = 0.3)",
            R["fig8"],
            scenario("fig8").depth,
        )
    )
    return out


def _fig6_approach_offset(R: Mapping) -> list[Claim]:
    """Fig. 6: a larger dxe makes contact sooner and (the paper says) overshoots more."""
    out: list[Claim] = []
    f6 = [R[f"fig6_dxe{d}"] for d in ("0.03", "0.06", "0.1")]
    tcs = [r.metrics["t_contact"] for r in f6]
    ovs = [r.metrics["overshoot"] for r in f6]
    out.append(
        _claim(
            "Fig. 6",
            "larger dxe gives the shorter contact time",
            "first-contact time strictly decreases for dxe = 0.03, 0.06, 0.1 m",
            ", ".join(f"{t:.3f} s" for t in tcs),
            tcs[0] > tcs[1] > tcs[2],
            "",
            {"t_contact": tcs},
        )
    )
    # The contact mode m x'' + b x' + ke x = fd (K -> 0 in contact) of the scenario's own
    # gains: over-damped when zeta = b / (2 sqrt(ke m)) > 1, and then the impact overshoots
    # only if the impact speed exceeds (fd/ke)|s_fast|; the free-space approach
    # m x'' + b x' + k x = fd + k dxe arrives at v_c = (dxe + fd/k)|s_slow|, independent of
    # the starting distance.
    sc6 = [scenario(f"fig6_dxe{d}") for d in ("0.03", "0.06", "0.1")]
    g6 = sc6[0].gains
    m6, b6, k6, fd6 = g6.m[0], g6.b[0], g6.k[0], sc6[0].fd
    ke6 = float(_KE[sc6[0].stiffness](min(tcs)))
    zeta6 = b6 / (2.0 * math.sqrt(ke6 * m6))
    s_slow = (-b6 + math.sqrt(b6**2 - 4 * m6 * k6)) / (2 * m6)
    s_fast = (-b6 - math.sqrt(b6**2 - 4 * m6 * ke6)) / (2 * m6) if zeta6 >= 1 else math.nan
    v_c = [(sc.dxe + fd6 / k6) * abs(s_slow) for sc in sc6]
    v_thr = fd6 / ke6 * abs(s_fast)
    out.append(
        _claim(
            "Fig. 6",
            "larger dxe gives the larger force overshoot at initial contact",
            "impact overshoot strictly increases with dxe and exceeds 1 N for dxe = 0.1 m",
            ", ".join(f"{o:.3f} N" for o in ovs),
            ovs[0] < ovs[1] < ovs[2] and ovs[2] > 1.0,
            f"no overshoot with the paper's gains: the contact is over-damped (zeta = "
            f"{zeta6:.2f} at ke = {ke6:.0f} N/m) "
            f"and the ideal impact speed v_c = (dxe + fd/k)|s_slow| = "
            f"{v_c[0]:.3f}-{v_c[2]:.3f} m/s stays below the overshoot threshold "
            f"(fd/ke)|s_fast| = {v_thr:.3f} m/s"
            if zeta6 >= 1 and max(v_c) < v_thr
            else f"the impact overshoot does not grow with dxe (zeta = {zeta6:.2f})",
            {"overshoot": ovs, "v_c": v_c, "v_threshold": v_thr, "zeta": zeta6, "ke": ke6},
        )
    )
    return out


def _fig7_fig8_crack_flanks(R: Mapping) -> list[Claim]:
    """Figs. 7, 8: the force error on the crack flanks without adaptation (b xe') and with it."""
    out: list[Claim] = []
    f7, f8 = R["fig7"], R["fig8"]
    m7 = [f7.metrics["mean_err_flank1"], f7.metrics["mean_err_flank2"]]
    out.append(
        _claim(
            "Fig. 7",
            "without adaptation the force deviates on the crack flanks by "
            "delta f ~ b xe' = 440 x 0.02 = 8.8 N",
            "mean |fd - fe| on each flank within 10 % of 8.8 N",
            f"{m7[0]:+.2f} N (descending), {m7[1]:+.2f} N (rising)",
            all(abs(abs(v) - 8.8) <= 0.88 for v in m7),
            "",
            {"mean_err_flanks": m7},
        )
    )
    m8 = [f8.metrics["mean_err_flank1"], f8.metrics["mean_err_flank2"]]
    r7 = [f7.metrics["rms_flank1"], f7.metrics["rms_flank2"]]
    r8 = [f8.metrics["rms_flank1"], f8.metrics["rms_flank2"]]
    out.append(
        _claim(
            "Fig. 8",
            "with the adaptive law (eta = 0.3) the force tracking on the crack is excellent",
            "mean error on each flank < 1 N and flank RMS error < 0.3 x that of Fig. 7",
            f"mean {m8[0]:+.2f} / {m8[1]:+.2f} N; RMS {r8[0]:.2f} / {r8[1]:.2f} N "
            f"vs {r7[0]:.2f} / {r7[1]:.2f} N",
            all(abs(v) < 1.0 for v in m8) and all(x < 0.3 * y for x, y in zip(r8, r7, strict=True)),
            "",
            {"mean_err_flanks": m8, "rms_flanks": r8},
        )
    )
    return out


def _fig9_burr_position(R: Mapping) -> list[Claim]:
    """Fig. 9: the tool rides over the burr (position tracking)."""
    return [
        _position_claim(
            "Fig. 9",
            "position tracking on the burr (eta = 0.2): the tool rides over the burr",
            R["fig12_eta0.2"],
            scenario("fig12_eta0.2").depth,
        )
    ]


def _fig10_damping(R: Mapping) -> list[Claim]:
    """Fig. 10: b = 200 chatters, b = 400 does not, and errs by about b xe' on the burr."""
    out: list[Claim] = []
    b2, b4 = R["fig10_b200"], R["fig10_b400"]
    out.append(
        _claim(
            "Fig. 10",
            "b = 200 < 2 sqrt(40 000) (under-damped) chatters; b = 400 (critically "
            "damped) removes the oscillation",
            "b = 200: >= 2 force reversals (+-1 N) after impact and overshoot > 5 N; "
            "b = 400: no reversal and overshoot < 1 N",
            f"b=200: {rings(b2)} reversals, overshoot {b2.metrics['overshoot']:.1f} N; "
            f"b=400: {rings(b4)}, {b4.metrics['overshoot']:.2f} N",
            rings(b2) >= 2
            and b2.metrics["overshoot"] > 5
            and rings(b4) == 0
            and b4.metrics["overshoot"] < 1,
            "",
            {"rings": (rings(b2), rings(b4))},
        )
    )
    m4 = [b4.metrics["mean_err_flank1"], b4.metrics["mean_err_flank2"]]
    out.append(
        _claim(
            "Fig. 10",
            "with b = 400 a large force error is observed when the burr is met",
            "mean |fd - fe| on each burr flank >= 5 N (b xe' = 400 x 0.02 = 8 N)",
            f"{m4[0]:+.2f} N, {m4[1]:+.2f} N",
            all(abs(v) >= 5.0 for v in m4),
            "",
            {"mean_err_flanks": m4},
        )
    )
    return out


def _fig11_taylor_bound(R: Mapping) -> list[Claim]:
    """Fig. 11: eta = 0.67 (the Taylor bound) and 0.8 both oscillate, 0.67 less."""
    from ..stability import exact_eta_bound

    out: list[Claim] = []
    e67, e8, e2 = R["fig11_eta0.67"], R["fig11_eta0.8"], R["fig12_eta0.2"]
    o = [osc_window(r, 2.0, 3.0) for r in (e67, e8, e2)]
    sc11 = scenario("fig11_eta0.8")
    ke11 = float(_KE[sc11.stiffness](2.0))  # the flat wall before the burr, 2-3 s
    bound4 = float(
        exact_eta_bound(sc11.gains.m[0], sc11.gains.b[0], ke11, sc11.lam, model="sampled")
    )
    fate = {e: "decays" if e < bound4 else "grows" for e in (0.67, 0.8)}
    out.append(
        _claim(
            "Fig. 11",
            "eta = 0.67 (the Taylor bound) and 0.8 both oscillate; 0.67 less",
            "force-error oscillation on the flat wall before the burr (2-3 s) > 1 N for "
            "both, > 10 x that of eta = 0.2, and smaller for 0.67 than for 0.8",
            f"eta=0.67: {o[0]:.2f} N, eta=0.8: {o[1]:.2f} N, eta=0.2: {o[2]:.3f} N "
            f"(exact sampled bound eta* = {bound4:.3f} at ke = {ke11:.0f} N/m: 0.67 "
            f"{fate[0.67]}, 0.8 {fate[0.8]}, {e8.metrics['contact_losses']:.0f} contact "
            "losses)",
            o[0] > 1 and o[1] > 1 and min(o[:2]) > 10 * o[2] and o[0] < o[1],
            "",
            {"osc": o, "exact_bound": bound4},
        )
    )
    return out


def _fig12_burr_adaptation_gain(R: Mapping) -> list[Claim]:
    """Fig. 12: a larger eta converges faster on the burr but oscillates more; eta = 0.2 is
    best and much better than no adaptation."""
    out: list[Claim] = []
    f12 = {e: R[f"fig12_eta{e}"] for e in ("0.05", "0.2", "0.5")}
    conv = {e: r.metrics["rms_flank1"] for e, r in f12.items()}
    osc2 = {e: r.metrics["osc_flank2"] for e, r in f12.items()}
    rc12 = {e: rms_window(r, _tc(r)) for e, r in f12.items()}
    out.append(
        _claim(
            "Fig. 12",
            "the larger eta gives the faster convergence but more oscillatory behaviour",
            "RMS error on the burr's rising flank decreases and the error oscillation on "
            "its falling flank increases with eta = 0.05, 0.2, 0.5",
            "RMS "
            + ", ".join(f"{v:.2f}" for v in conv.values())
            + " N; oscillation "
            + ", ".join(f"{v:.2f}" for v in osc2.values())
            + " N",
            conv["0.05"] > conv["0.2"] > conv["0.5"] and osc2["0.05"] < osc2["0.2"] < osc2["0.5"],
            "",
            {"rms_flank1": conv, "osc_flank2": osc2},
        )
    )
    b4 = R["fig10_b400"]  # no adaptation (Fig. 10)
    best12 = min(rc12, key=rc12.get)
    burr_ad = math.hypot(f12["0.2"].metrics["rms_flank1"], f12["0.2"].metrics["rms_flank2"])
    burr_no = math.hypot(b4.metrics["rms_flank1"], b4.metrics["rms_flank2"])
    out.append(
        _claim(
            "Fig. 12",
            "eta = 0.2 is best, and much better than without adaptation",
            "RMS error from first contact smallest for eta = 0.2; its RMS error on the burr "
            "< 0.5 x that without adaptation (b = 400)",
            ", ".join(f"eta={e}: {v:.2f} N" for e, v in rc12.items())
            + f"; burr {burr_ad:.2f} vs {burr_no:.2f} N",
            best12 == "0.2" and burr_ad < 0.5 * burr_no,
            f"eta = {best12} is best",
            {"rms_contact": rc12},
        )
    )
    return out


def _fig13_force_step_at_burr(R: Mapping) -> list[Claim]:
    """Fig. 13: the desired force steps to 40 N when the burr is detected, and is tracked."""
    out: list[Claim] = []
    f13 = R["fig13"]
    td = f13.params.get("t_burr_detected")
    w = (f13.t >= 5.0) & (f13.t < 6.0 + 1e-9)
    late = float(np.mean(np.abs(f13.f_press[w] - 40.0)))
    out.append(
        _claim(
            "Fig. 13",
            "the desired force is raised to 40 N when the burr is detected, and tracked",
            "burr detected on its rising flank (3.0-3.5 s); mean |fe - 40 N| over 5-6 s < 1 N",
            f"detected at {td:.3f} s; mean |fe - 40| = {late:.3f} N"
            if td is not None
            else "not detected",
            td is not None and 3.0 <= td <= 3.5 and late < 1.0,
            "",
            {"t_detected": td, "late_error": late},
        )
    )
    return out


#: The claims of Sec. VII, one step per figure (or pair of figures), in figure order.
_SECTION7 = (
    _fig2_robust_control,
    _fig3_adaptation_gain,
    _fig4_fig5_stiffness_and_position,
    _fig6_approach_offset,
    _fig7_fig8_crack_flanks,
    _fig9_burr_position,
    _fig10_damping,
    _fig11_taylor_bound,
    _fig12_burr_adaptation_gain,
    _fig13_force_step_at_burr,
)


def _check_runs(results: Mapping, experiments: bool, seeds) -> None:
    """Refuse results that lack a run the claims need, or mix controller periods, and
    experiments without their seed distribution."""
    needed = [*CLAIM_RUNS, *(EXPERIMENT_RUNS if experiments else ())]
    missing = [name for name in needed if name not in results]
    if missing:
        raise ValueError(
            f"the claims need the runs {missing}, not in results: compute them with "
            "fti_analysis.paper.runs.results_for"
        )
    periods = {results[name].params["T"] for name in CLAIM_RUNS}
    if len(periods) != 1:
        raise ValueError(f"the Sec. VII runs must share one controller period, got {periods}")
    if experiments and seeds is None:
        raise ValueError(
            "seeds: pass the experiments' seed distribution "
            "(experiments.seed_distribution, or the committed figures/seeds.csv)"
        )


def evaluate_claims(
    results: Mapping, experiments: bool = True, seeds: list[dict] | None = None
) -> list[Claim]:
    """Check every claim on the results of the runs (claims never start simulations).

    Parameters
    ----------
    results : mapping
        Run name -> result, holding :data:`CLAIM_RUNS` (and :data:`EXPERIMENT_RUNS`
        with ``experiments``): :func:`fti_analysis.paper.runs.results_for`.  All at
        one controller period (``results_for(CLAIM_RUNS, T=0.005)`` for 200 Hz).
    experiments : bool
        Also check the claims of the simulated experiments (Figs. 15, 17,
        :func:`experiment_claims`); False for Sec. VII only.
    seeds : list of dict, optional
        The seed distribution of the experiments (rows of
        :func:`fti_analysis.paper.experiments.seed_distribution`, e.g. the committed
        ``figures/seeds.csv``); required with ``experiments``.

    Returns
    -------
    list of Claim

    Raises
    ------
    ValueError
        For a run missing from ``results``, runs at different controller periods, or
        ``experiments`` without ``seeds``.
    """
    _check_runs(results, experiments, seeds)
    out = [claim for step in _SECTION7 for claim in step(results)]
    if experiments:
        out.extend(experiment_claims(results, seeds))
    return out


def experiment_claims(results: dict, seeds: list[dict]) -> list[Claim]:
    """The claims of Sec. VIII (Figs. 15, 17), checked on the simulated experiments.

    The paper reports, for both experiments: "the initial overshoot is approximately
    60% and the force settles to -20 N in approximately 2 s.  During the motion the
    force is controlled to within +-20%."  The joints' stick/slip makes these numbers
    depend on the sensor-noise realization (and on last-bit differences:
    ``figures/spread.json``), so each claim is decided on the distribution over the
    noise seeds of :func:`fti_analysis.paper.experiments.seed_distribution`, with rules
    fixed before the runs:

    * overshoot: the median over the seeds within 40-80 %;
    * settling: the median over the seeds of the time until the force is back inside
      +-5 % of f_d and stays there until the traverse, at least 0.5 s, within 1-3 s of
      contact (a seed that does not settle counts as never settling);
    * band: the 90th percentile over the seeds of the largest deviation during the
      traverse <= 20 %.

    Parameters
    ----------
    results : dict
        Must hold ``"exp_flat"`` and ``"exp_curved"`` (ExperimentResult with metrics,
        seed 0), whose signals give the reasons (the force and b Omega over the hold).
    seeds : list of dict
        Rows of :func:`~fti_analysis.paper.experiments.seed_distribution` for both experiments
        (e.g. :func:`~fti_analysis.paper.experiments.read_sensitivity` of
        ``figures/seeds.csv``).

    Returns
    -------
    list of Claim
        Three per experiment, figure labels ``"Fig. 15 (sim.)"`` and ``"Fig. 17 (sim.)"``.

    Raises
    ------
    ValueError
        If an experiment has no seed rows, or a seed run diverged.
    """
    from .experiments import seed_statistics as _dist

    out = []
    for name, fig in (("exp_flat", "Fig. 15 (sim.)"), ("exp_curved", "Fig. 17 (sim.)")):
        rows = [r for r in seeds if r["experiment"] == name and r["field"] == "seed"]
        if not rows:
            raise ValueError(f"seeds has no rows of {name!r}")
        bad = [r["value"] for r in rows if r["diverged"]]
        if bad:
            raise ValueError(f"seed runs of {name!r} diverged: seeds {bad}")
        n = len(rows)
        res = results[name]
        m = res.metrics
        ov = _dist(rows, "overshoot_pct")
        fd0 = float(res.fd[-1])
        # the contact mode m u'' + b u' + ke u = f_d of the force axis (K -> 0 in contact)
        m_z, b_z, ke = IMPEDANCE_EXPERIMENT.m[2], float(res.params["b"]), float(res.params["ke"])
        zeta = b_z / (2.0 * math.sqrt(ke * m_z))
        if zeta < 1.0:
            why_ov = (
                f"the contact mode is under-damped (zeta = {zeta:.2f} at the assumed ke = "
                f"{ke:.0e} N/m): the impact peak is set by the approach speed and the contact "
                "stiffness, which the paper does not give (sweep: figures/sensitivity.md)"
            )
        else:
            why_ov = (
                f"the contact mode is over-damped (zeta = {zeta:.2f} at the assumed ke = "
                f"{ke:.0e} N/m): the force creeps up and the peak is the adaptive law's "
                "wind-up on that slow rise, set by eta, the stiffness and the approach "
                "(sweep: figures/sensitivity.md)"
            )
        out.append(
            _claim(
                fig,
                "the initial overshoot is approximately 60%",
                "simulated: peak of the measured force within 1 s of contact, 40-80 % above "
                f"f_d, median over {n} sensor-noise seeds",
                f"median {ov['median']:.0f} % (peak {fd0 * (1 + ov['median'] / 100):.1f} N), "
                f"range {ov['min']:.0f}-{ov['max']:.0f} %",
                40.0 <= ov["median"] <= 80.0,
                why_ov,
                {"overshoot_pct": ov, "zeta": zeta, "ke": ke},
            )
        )
        hold = (res.t >= res.params["t_move"] - 0.5) & (res.t < res.params["t_move"])
        gap_hold = float(np.mean(res.fd[hold] - res.f_press_meas[hold]))
        b_omega = float(res.params["b"] * res.omega[hold][-1])
        # quasi-static force line (41) at rest: f = f_d + b Omega, i.e. f_d - f = -b Omega;
        # a residual means the arm is not free to move there: the joints' friction holds it
        residual = gap_hold + b_omega
        # a seed that does not settle before the traverse (settled False, its settling
        # time None) counts as never settling
        eff = [r["settling_time"] if r["settled"] else math.inf for r in rows]
        ts = _dist(rows, "settling_time")
        n_settled = sum(math.isfinite(v) for v in eff)
        n_fast = sum(v < 1.0 for v in eff)
        n_slow = sum(v > 3.0 for v in eff)
        n_ok = n - n_fast - n_slow
        med = ts["median"]
        if not math.isfinite(med) and abs(residual) > 0.3:
            why = (
                f"{n - n_settled} of {n} seeds do not settle; with seed 0 the force stays "
                f"{gap_hold:+.2f} N off f_d where the force line (41) with b Omega = "
                f"{b_omega:+.2f} N would put it {-b_omega:+.2f} N off: the joints' Coulomb "
                "friction holds the arm while (17) winds Omega up (without friction it "
                "settles: figures/sensitivity.md)"
            )
        elif not math.isfinite(med) and res.params["eta"] == 0.0:
            why = f"{n - n_settled} of {n} seeds do not settle without adaptation"
        elif not math.isfinite(med):
            why = (
                f"{n - n_settled} of {n} seeds do not settle: the adaptive term of (17) "
                f"still holds b Omega = {b_omega:+.2f} N at the traverse start (seed 0), "
                "forgetting the impact transient with the time constant lam/eta = "
                f"{res.params['lam'] / res.params['eta']:.1f} s"
            )
        elif med < 1.0:
            why = f"settles faster than reported: {n_fast} of {n} seeds under 1 s"
        else:
            why = f"settles slower than reported: {n_slow} of {n} seeds over 3 s"
        med_text = f"{med:.2f} s" if math.isfinite(med) else "not settled"
        out.append(
            _claim(
                fig,
                "the force settles to -20 N in approximately 2 s",
                "simulated: measured force back inside +-5 % of f_d and staying inside until "
                "the traverse, at least 0.5 s; median settling time over "
                f"{n} sensor-noise seeds (a seed that does not settle counts as never) "
                "within 1-3 s of contact",
                f"median {med_text}; {n_ok} of {n} seeds within 1-3 s, {n_fast} faster, "
                f"{n_settled} settled; seed 0: mean error over the last 0.5 s of the hold "
                f"{gap_hold:+.2f} N",
                1.0 <= med <= 3.0,
                why,
                {
                    "settling_time": ts,
                    "n_ok": n_ok,
                    "n_fast": n_fast,
                    "n_settled": n_settled,
                    "hold_error": gap_hold,
                    "b_omega": b_omega,
                    "residual": residual,
                },
            )
        )
        band = _dist(rows, "band_motion_pct")
        worst = max(rows, key=lambda r: r["band_motion_pct"])
        n_out = sum(r["band_motion_pct"] > 20.0 for r in rows)
        out.append(
            _claim(
                fig,
                "during the motion the force is controlled to within +-20%",
                "simulated: largest |f - f_d| during the 15-s traverse <= 20 % of f_d, 90th "
                f"percentile over {n} sensor-noise seeds",
                f"90th percentile {band['p90']:.1f} %, median {band['median']:.1f} %, range "
                f"{band['min']:.1f}-{band['max']:.1f} %; {n_out} of {n} seeds beyond 20 %",
                band["p90"] <= 20.0,
                f"{n_out} of {n} seeds exceed 20 % (up to {worst['band_motion_pct']:.1f} % "
                f"with seed {worst['value']:.0f}: a stick-slip break-away of the joints as "
                "the traverse starts)",
                {"band_motion_pct": band, "n_out": n_out, "rms_motion_seed0": m["rms_motion"]},
            )
        )
    return out


def write_claims(claims: list[Claim], path: str | Path) -> None:
    """Write the claims as JSON (the committed ``figures/claims.json``).

    Parameters
    ----------
    claims : list of Claim
    path : str or pathlib.Path
    """
    import dataclasses
    import json

    data = [dataclasses.asdict(c) for c in claims]
    Path(path).write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")


def read_claims(path: str | Path) -> list[Claim]:
    """Claims from a file of :func:`write_claims`.

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    list of Claim
    """
    import json

    return [Claim(**c) for c in json.loads(Path(path).read_text(encoding="utf-8"))]


def claims_summary(claims: list[Claim]) -> str:
    """One line: how many claims reproduce, and the figures of those that do not.

    Parameters
    ----------
    claims : list of Claim

    Returns
    -------
    str

    Examples
    --------
    >>> ok = Claim("Fig. 3", "a", "m", "1", True, "reproduced", {})
    >>> no = Claim("Fig. 15 (sim.)", "b", "m", "2", False, "not reproduced: x", {})
    >>> claims_summary([ok, no, ok])
    '2 of 3 claims reproduced; not reproduced: Fig. 15 (sim.)'
    """
    if not claims:
        raise ValueError("claims must hold at least one claim, got none")
    passed = sum(c.passed for c in claims)
    line = f"{passed} of {len(claims)} claims reproduced"
    failed = list(dict.fromkeys(c.figure for c in claims if not c.passed))
    return line + (f"; not reproduced: {', '.join(failed)}" if failed else "")


def claims_text(claims: list[Claim], width: int = 100, max_lines: int = 2) -> str:
    """The claims as plain text for a terminal: one row per claim, no line over ``width``.

    Each row starts with the claim's number (its place in ``claims``), its figure and
    ``yes``/``no`` for reproduced, then the paper's claim; below it what was measured
    and, for a claim not reproduced, why not.  Each of these parts is wrapped at word
    boundaries to at most ``max_lines`` lines, the last one ending in ``...`` where
    the text was cut (the whole text is in :func:`claims_markdown`).

    Parameters
    ----------
    claims : list of Claim
        From :func:`evaluate_claims` (or :func:`read_claims`).
    width : int
        Characters per line, >= 60.
    max_lines : int
        Lines per part (claim, measured, why not), >= 1.

    Returns
    -------
    str
        A header line and the rows, lines joined by newlines (no trailing newline).

    Raises
    ------
    ValueError
        For no claims, or ``width`` or ``max_lines`` out of range.
    TypeError
        For a ``width`` or ``max_lines`` that is not a whole number.

    Examples
    --------
    >>> ok = Claim("Fig. 3", "eta = 0.2 gives the best force tracking", "m", "0.31 N",
    ...            True, "reproduced", {})
    >>> no = Claim("Fig. 15 (sim.)", "overshoot approximately 60%", "m", "median 12 %",
    ...            False, "not reproduced: the contact mode is over-damped", {})
    >>> print(claims_text([ok, no]))
     #  figure          reproduced  the paper's claim / measured
     1  Fig. 3          yes         eta = 0.2 gives the best force tracking
                                    measured: 0.31 N
     2  Fig. 15 (sim.)  no          overshoot approximately 60%
                                    measured: median 12 %
                                    why not: the contact mode is over-damped
    """
    import textwrap

    from .._validation import as_count

    if not claims:
        raise ValueError("claims must hold at least one claim, got none")
    width = as_count("width", width, 60)
    max_lines = as_count("max_lines", max_lines, 1)
    num = len(str(len(claims)))
    fig = max(len("figure"), *(len(c.figure) for c in claims))
    lead = f"{'#':>{num + 1}}  {'figure':<{fig}}  reproduced  "
    if width < len(lead) + 20:
        raise ValueError(f"width must leave 20 characters beside the figures, got {width}")
    wrap = textwrap.TextWrapper(
        width=width,
        initial_indent=" " * len(lead),
        subsequent_indent=" " * len(lead),
        max_lines=max_lines,
        placeholder=" ...",
        break_on_hyphens=False,
    )
    lines = [(lead + "the paper's claim / measured")[:width]]
    for i, c in enumerate(claims, start=1):
        why = c.verdict.partition(":")[2].strip() if not c.passed else ""
        parts = [c.claim, f"measured: {c.measured}"] + ([f"why not: {why}"] if why else [])
        row = [
            line
            for part in parts
            for line in wrap.wrap(" ".join(part.split())) or [wrap.initial_indent]
        ]
        first = f"{i:>{num + 1}}  {c.figure:<{fig}}  {'yes' if c.passed else 'no':<10}  "
        lines += [first + row[0][len(lead) :], *row[1:]]
    return "\n".join(lines)


def claims_markdown(claims: list[Claim]) -> str:
    """The claims as a markdown table: figure, paper's claim, check, measured, verdict.

    Parameters
    ----------
    claims : list of Claim
        From :func:`evaluate_claims`.

    Returns
    -------
    str
        The table, one row per claim, with ``|`` in the cells escaped.
    """
    lines = [
        "| figure | the paper's claim | check (threshold) | measured | verdict |",
        "|---|---|---|---|---|",
    ]
    for c in claims:
        cells = [c.figure, c.claim, c.metric, c.measured, c.verdict]
        lines.append("| " + " | ".join(s.replace("|", "\\|") for s in cells) + " |")
    return "\n".join(lines)


def write_readme_table(readme: str | Path, table: str, marker: str = "claims") -> None:
    """Replace the text between ``<!-- {marker}:start -->`` and ``<!-- {marker}:end -->``.

    Parameters
    ----------
    readme : str or Path
        The README file (rewritten in place; the rest of it is kept verbatim).
    table : str
        The new text between the markers.
    marker : str
        ``"claims"`` (the claims table) or ``"gallery"`` (the figure gallery).

    Raises
    ------
    ValueError
        If the markers are missing.
    """
    path = Path(readme)
    text = path.read_text(encoding="utf-8")
    start, end = f"<!-- {marker}:start -->", f"<!-- {marker}:end -->"
    i, j = text.find(start), text.find(end)
    if i < 0 or j < i:
        raise ValueError(f"{path} has no {start} ... {end} markers")
    path.write_text(text[: i + len(start)] + "\n" + table + "\n" + text[j:], encoding="utf-8")
