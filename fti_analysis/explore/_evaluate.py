"""evaluate: every number of the explorer's 1-D views for one setting."""

from __future__ import annotations

import math

import numpy as np

from .._validation import positive_float
from ..design import GROUP_RANGE
from ..stability import ZETA_OSCILLATORY
from ._settings import LoopSettings

__all__ = [
    "evaluate",
    "VERDICTS",
    "CURVE_POINTS",
    "DELAY_SEARCH",
    "CONTACT_THRESHOLD",
    "APPROACH_PHASE",
    "APPROACH_PAPERS_ONLY",
]

#: The verdicts of a setting, over the whole stiffness range.
VERDICTS = ("stable", "oscillatory", "unstable")

#: Stiffnesses of the η*(k_e) curve (log-spaced over the range widened 2x each way).
CURVE_POINTS = 48

#: Extra ticks of delay the delay margin searches (a larger margin reads ">= 16").
DELAY_SEARCH = 16

#: The measured force (N) above which the approach view's controller is in contact:
#: the default of :class:`~fti_analysis.controller.ForceTrackingController` and of
#: :meth:`~fti_analysis.design.ForceLoop.approach_response`.
CONTACT_THRESHOLD = 1.0

#: When the approach view's tool meets the wall, as a fraction of the first adaptation
#: period: :meth:`~fti_analysis.design.ForceLoop.approach_response`'s default.
APPROACH_PHASE = 0.5

#: ``approach_error`` for a law other than the paper's: the approach and impact view
#: (:meth:`~fti_analysis.design.ForceLoop.approach_response`) has no LawLoop counterpart.
APPROACH_PAPERS_ONLY = "the approach view covers the paper's law only"


def _check_options(
    zeta_min: float,
    response_time: float,
    crack_depth: float,
    crack_flank: float,
    approach_time: float = 2.0,
) -> dict:
    """The options of :func:`evaluate` checked, each by its name, as floats.

    zeta_min must be a damping ratio strictly between 0 and 1 (0 or below makes every
    stable setting "stable", 1 or above every one "oscillatory"; NaN would compare
    false and call every one "stable"); the others must be finite and positive.
    """
    z = positive_float("zeta_min", zeta_min)
    if z >= 1.0:
        raise ValueError(
            f"zeta_min must be a damping ratio below 1 (at 1 or above every stable setting "
            f"is oscillatory), got {zeta_min!r}"
        )
    return dict(
        zeta_min=z,
        response_time=positive_float("response_time", response_time),
        crack_depth=positive_float("crack_depth", crack_depth),
        crack_flank=positive_float("crack_flank", crack_flank),
        approach_time=positive_float("approach_time", approach_time),
    )


def _verdict(
    name: str,
    gain: float,
    bound: float,
    ke_worst: float,
    rho: float,
    ke: float,
    bound_nominal: float,
    zeta: float,
    zeta_min: float,
    ke_least_damped: float,
) -> tuple[str, str]:
    """The verdict and its reason; ``name`` is the gain's (``"eta"`` for the paper's law)."""
    if gain >= bound:
        return "unstable", (
            f"{name} = {gain:.4g} >= {name}* = {bound:.4g}: unstable at k_e = {ke_worst:.4g} "
            "N/m in the range"
        )
    if rho >= 1.0:
        return "unstable", (
            f"unstable at the nominal k_e = {ke:.4g} N/m: spectral radius {rho:.4f} >= 1 "
            f"({name}* there is {bound_nominal:.4g})"
        )
    if zeta < zeta_min:
        return "oscillatory", (
            f"stable over the range, but the least damped pole has zeta = {zeta:.3f} < "
            f"{zeta_min:g} (at k_e = {ke_least_damped:.4g} N/m)"
        )
    return "stable", f"stable over the range with zeta >= {zeta:.3f} (>= {zeta_min:g})"


def _curve_grid(s: LoopSettings, top: float, bottom: float = 0.0) -> np.ndarray:
    """The stiffnesses of the bound's curve: the range widened, within [bottom, top]."""
    lo = max(s.ke_min / 2.0, min(s.ke_min, s.ke) / 1.5)
    hi = max(s.ke_max * 2.0, s.ke * 1.5)
    lo = max(lo, bottom * (1 + 1e-12))
    hi = min(hi, top * (1 - 1e-12))
    return np.geomspace(lo, hi, CURVE_POINTS)


def evaluate(
    s: LoopSettings,
    zeta_min: float = ZETA_OSCILLATORY,
    response_time: float = 1.0,
    crack_depth: float = 0.02,
    crack_flank: float = 1.0,
    approach_time: float = 2.0,
) -> dict:
    """The explorer's numbers for one setting, from :class:`~fti_analysis.design.ForceLoop`.

    For ``s.law`` other than ``"jung"`` the same numbers come from the law's
    :class:`~fti_analysis.design.LawLoop` (:meth:`LoopSettings.law_loop`, on the ideal
    inner loop), with ``s.eta`` as the law's gain: ``eta_bound`` is then the gain's
    bound (:meth:`~fti_analysis.design.LawLoop.gain_bound_over`), ``eta_curve`` its
    :meth:`~fti_analysis.design.LawLoop.gain_bound` over ``ke_grid``, ``eta_margin`` the
    bound over the gain, and the reason names the gain (``gain_name``).  The Taylor bound
    (32) and the approach are the paper's law's: ``taylor_bound``, ``approach``,
    ``approach_limit`` and ``approach_margin`` are None and ``approach_error`` is
    :data:`APPROACH_PAPERS_ONLY`.

    Parameters
    ----------
    s : LoopSettings
        The setting.
    zeta_min : float
        Damping ratio below which a stable setting is called oscillatory, 0 < zeta_min
        < 1 and finite; default :data:`~fti_analysis.stability.ZETA_OSCILLATORY` (0.2,
        as :func:`~fti_analysis.stability.stability_verdict`; 0.3 before).
    response_time : float
        Length of the step response (s), > 0 (at most 2e6 controller ticks).
    crack_depth, crack_flank : float
        The crack of the crack response (m, s a flank), > 0; default the paper's
        (the response lasts three flanks: at most 2e6 ticks).
    approach_time : float
        Length of the approach response (s) from the start of the free approach, > 0
        (it must reach the impact, half an adaptation period in, and be at most 2e6
        ticks); default 2.

    Returns
    -------
    dict
        ``loop``, ``eta_bound`` (η* certified over [ke_min, ke_max]), ``ke_worst``,
        ``eta_bound_nominal`` (at ``ke``), ``taylor_bound`` (32), ``ke_grid`` and
        ``eta_curve`` (η*(k_e) over the widened range), ``poles`` (at η, ke),
        ``poles_range`` (at η over the range), ``spectral_radius``, ``damping`` (the
        least ζ over the range), ``ke_least_damped``, ``verdict``, ``reason``,
        ``eta_margin`` (η*/η), ``ke_limit``, ``ke_margin`` (ke_limit/ke_max),
        ``delay_margin`` (extra ticks at the worst stiffness), ``step``
        (:class:`~fti_analysis.design.StepResponse`), ``crack``
        (:class:`~fti_analysis.design.CrackResponse`), and the approach at
        ``s.approach_speed`` onto the nominal stiffness: ``approach``
        (:class:`~fti_analysis.design.ApproachResponse`, f_d and a contact threshold of
        :data:`CONTACT_THRESHOLD`), ``approach_limit`` (the largest approach speed
        without contact loss there, m/s, :meth:`ForceLoop.approach_speed_limit
        <fti_analysis.design.ForceLoop.approach_speed_limit>`), ``approach_margin``
        (``approach_limit / approach_speed``) and ``approach_error``: None, or why the
        approach is not computed (``fd`` not above the contact threshold: the
        controller would never see contact; or what ForceLoop refused at these
        numbers), and ``approach``, ``approach_limit`` and ``approach_margin`` are then
        None: the other views stand.  Also ``law`` (``s.law``) and ``gain_name`` (the
        law's gain: ``"eta"``, ``"sigma"``, ``"K_I"``, ``"delta1"`` or ``"k_i"``).

    Raises
    ------
    ValueError, TypeError
        Whatever :class:`~fti_analysis.design.ForceLoop` (or, for another law,
        :class:`~fti_analysis.design.LawLoop`) refuses (the message names the
        parameter); s that is not a :class:`LoopSettings`; zeta_min not in
        (0, 1), response_time, crack_depth or crack_flank not finite and positive,
        or a response longer than ForceLoop computes, an approach_time that ends
        before the impact (the message names the option).

    Examples
    --------
    >>> s = LoopSettings(m=1.0, b=440.0, ke_min=4e4, ke_max=8e4, ke=8e4,
    ...                  rate_hz=1000.0, n_lam=5, eta=0.3, fd=20.0)
    >>> out = evaluate(s)
    >>> round(out["eta_bound"], 4), round(out["taylor_bound"], 4), out["verdict"]
    (0.7879, 0.6875, 'stable')
    >>> out = evaluate(s.replace(law="lasky-hsia", eta=4e-3))
    >>> out["gain_name"], round(out["eta_bound"], 5), out["taylor_bound"], out["verdict"]
    ('K_I', 0.01535, None, 'stable')
    """
    if not isinstance(s, LoopSettings):
        raise TypeError(f"s must be a LoopSettings, got {type(s).__name__}: {s!r}")
    opts = _check_options(zeta_min, response_time, crack_depth, crack_flank, approach_time)
    zeta_min = opts["zeta_min"]
    if s.law != "jung":
        return _evaluate_law(s, opts, response_time, crack_depth, crack_flank)
    loop = s.loop()
    try:
        eta_star, ke_worst = loop.eta_bound_over(s.ke_min, s.ke_max)
    except ValueError as exc:  # ForceLoop speaks of "ke": say which end of the range
        raise ValueError(f"ke_min={s.ke_min!r}, ke_max={s.ke_max!r} N/m: {exc}") from exc
    # the curve's widened range stays where ForceLoop computes the loop (k_e T^2 over
    # each inertia within GROUP_RANGE), so that a range near its edge is still drawn
    masses = [loop.m] + ([loop.robot_mass, loop.model_mass] if loop.inner == "tdc" else [])
    grid = _curve_grid(
        s, GROUP_RANGE[1] * min(masses) / loop.T**2, GROUP_RANGE[0] * max(masses) / loop.T**2
    )
    curve = np.asarray(loop.eta_bound(grid), float)
    in_range = np.geomspace(s.ke_min, s.ke_max, 9) if s.ke_max > s.ke_min else np.array([s.ke])
    eta_nominal = float(loop.eta_bound(s.ke))
    poles = loop.poles(s.eta, s.ke)
    poles_range = loop.poles(s.eta, in_range)
    rho = float(np.max(np.abs(poles)))
    zetas = np.asarray(loop.damping(s.eta, in_range), float).reshape(-1)
    i_zeta = int(np.argmin(zetas))
    zeta = float(zetas[i_zeta])
    verdict, reason = _verdict(
        "eta", s.eta, eta_star, ke_worst, rho, s.ke, eta_nominal, zeta, zeta_min,
        float(in_range[i_zeta]),
    )  # fmt: skip
    if s.eta > 0:
        ke_limit = float(loop.ke_limit(s.eta))
        eta_margin = eta_star / s.eta
    else:
        ke_limit, eta_margin = math.inf, math.inf
    delay_margin = (
        int(loop.delay_margin(s.eta, ke_worst, max_extra=DELAY_SEARCH))
        if verdict != "unstable"
        else -1
    )
    try:
        step = loop.step_response(s.eta, s.ke, duration=opts["response_time"])
    except ValueError as exc:  # too many ticks: say which option asked for them
        raise ValueError(f"response_time={response_time!r} s: {exc}") from exc
    try:
        crack = loop.crack_response(
            s.eta,
            s.ke,
            fd=s.fd,
            depth=opts["crack_depth"],
            flank_time=opts["crack_flank"],
            duration=3.0 * opts["crack_flank"],
        )
    except ValueError as exc:
        raise ValueError(
            f"crack_depth={crack_depth!r} m, crack_flank={crack_flank!r} s: {exc}"
        ) from exc
    approach, approach_limit, approach_margin, approach_error = None, None, None, None
    impact = APPROACH_PHASE * s.lam
    if not opts["approach_time"] > impact:
        raise ValueError(
            f"approach_time={approach_time!r} s ends before the impact at t = {impact:.6g} s "
            f"({APPROACH_PHASE:g} lam)"
        )
    if s.fd > CONTACT_THRESHOLD:
        approach_args = dict(fd=s.fd, contact_threshold=CONTACT_THRESHOLD, phase=APPROACH_PHASE)
        try:
            approach = loop.approach_response(
                s.eta, s.ke, speed=s.approach_speed, duration=opts["approach_time"],
                **approach_args,
            )  # fmt: skip
            approach_limit = float(loop.approach_speed_limit(s.eta, s.ke, s.ke, **approach_args))
        except ValueError as exc:
            if "ticks" in str(exc):  # the option asked for too many: refused, as response_time
                raise ValueError(f"approach_time={approach_time!r} s: {exc}") from exc
            # what ForceLoop cannot run at these numbers: the approach view says so, the
            # other views stand
            approach, approach_limit = None, None
            approach_error = (
                f"ForceLoop.approach_response at approach_speed={s.approach_speed!r} m/s, "
                f"fd={s.fd!r} N: {exc}"
            )
        else:
            approach_margin = approach_limit / s.approach_speed
    else:
        approach_error = (
            f"fd = {s.fd:g} N is not above the contact threshold of {CONTACT_THRESHOLD:g} N: "
            "the controller would never see contact"
        )
    return {
        "settings": s,
        "loop": loop,
        "eta_bound": float(eta_star),
        "ke_worst": float(ke_worst),
        "eta_bound_nominal": eta_nominal,
        "taylor_bound": float(loop.taylor_bound()),
        "ke_grid": grid,
        "eta_curve": curve,
        "ke_range_grid": in_range,
        "poles": poles,
        "poles_range": poles_range,
        "spectral_radius": rho,
        "damping": zeta,
        "ke_least_damped": float(in_range[i_zeta]),
        "zeta_min": float(zeta_min),
        "verdict": verdict,
        "reason": reason,
        "eta_margin": float(eta_margin),
        "ke_limit": ke_limit,
        "ke_margin": ke_limit / s.ke_max,
        "delay_margin": delay_margin,
        "step": step,
        "crack": crack,
        "approach": approach,
        "approach_limit": approach_limit,
        "approach_margin": approach_margin,
        "approach_error": approach_error,
        "law": s.law,
        "gain_name": s.gain_name,
    }


def _evaluate_law(s: LoopSettings, opts: dict, response_time, crack_depth, crack_flank) -> dict:
    """:func:`evaluate` for a law other than the paper's, on LawLoop."""
    zeta_min = opts["zeta_min"]
    loop = s.law_loop()
    gain, name = s.eta, s.gain_name
    try:
        bound, ke_worst = loop.gain_bound_over(s.ke_min, s.ke_max)
    except ValueError as exc:  # LawLoop speaks of "ke": say which end of the range
        raise ValueError(f"ke_min={s.ke_min!r}, ke_max={s.ke_max!r} N/m: {exc}") from exc
    # LawLoop computes up to k_e T^2 = GROUP_RANGE[1] times the law's mass (the robot's
    # for a force-commanding law)
    mass = getattr(loop.law, "m", None) or loop.robot_mass
    grid = _curve_grid(s, GROUP_RANGE[1] * mass / loop.T**2)
    curve = np.asarray(loop.gain_bound(grid), float)
    in_range = np.geomspace(s.ke_min, s.ke_max, 9) if s.ke_max > s.ke_min else np.array([s.ke])
    bound_nominal = float(loop.gain_bound(s.ke))
    poles = loop.poles(s.ke, gain)
    poles_range = loop.poles(in_range, gain)
    rho = float(np.max(np.abs(poles)))
    zetas = np.asarray(loop.damping(in_range, gain), float).reshape(-1)
    i_zeta = int(np.argmin(zetas))
    zeta = float(zetas[i_zeta])
    verdict, reason = _verdict(
        name, gain, bound, ke_worst, rho, s.ke, bound_nominal, zeta, zeta_min,
        float(in_range[i_zeta]),
    )  # fmt: skip
    ke_limit = float(loop.ke_limit(gain))
    margin = bound / gain if gain > 0 else math.inf
    delay_margin = (
        int(loop.delay_margin(ke_worst, gain, max_extra=DELAY_SEARCH))
        if verdict != "unstable"
        else -1
    )
    try:
        step = loop.step_response(s.ke, gain, duration=opts["response_time"])
    except ValueError as exc:
        raise ValueError(f"response_time={response_time!r} s: {exc}") from exc
    try:
        crack = loop.crack_response(
            s.ke, gain, fd=s.fd, depth=opts["crack_depth"], flank_time=opts["crack_flank"],
            duration=3.0 * opts["crack_flank"],
        )  # fmt: skip
    except ValueError as exc:
        raise ValueError(
            f"crack_depth={crack_depth!r} m, crack_flank={crack_flank!r} s: {exc}"
        ) from exc
    return {
        "settings": s,
        "loop": loop,
        "eta_bound": float(bound),
        "ke_worst": float(ke_worst),
        "eta_bound_nominal": bound_nominal,
        "taylor_bound": None,
        "ke_grid": grid,
        "eta_curve": curve,
        "ke_range_grid": in_range,
        "poles": poles,
        "poles_range": poles_range,
        "spectral_radius": rho,
        "damping": zeta,
        "ke_least_damped": float(in_range[i_zeta]),
        "zeta_min": float(zeta_min),
        "verdict": verdict,
        "reason": reason,
        "eta_margin": float(margin),
        "ke_limit": ke_limit,
        "ke_margin": ke_limit / s.ke_max,
        "delay_margin": delay_margin,
        "step": step,
        "crack": crack,
        "approach": None,
        "approach_limit": None,
        "approach_margin": None,
        "approach_error": APPROACH_PAPERS_ONLY,
        "law": s.law,
        "gain_name": name,
    }
