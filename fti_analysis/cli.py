"""Command-line entry point ``fti-analysis``: bounds, figures, claims, sweeps.

Every command checks all its arguments and output paths before it simulates or writes
anything; a bad one is ``fti-analysis: error: ...`` on stderr with exit status 2 (no
traceback).  The long commands show tqdm progress bars on stderr, only when it is a
terminal (``--no-progress``: none); their lines of output go to stdout.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .paper.parameters import (
    B_EXPERIMENT_Z,
    DESIGN_POINTS,
    KE_EXPERIMENT,
    LAM_PAPER,
    M_EXPERIMENT,
    M_SIM,
)

__all__ = ["main", "build_parser"]

_FIG3 = DESIGN_POINTS["fig3"]


def _parse_interval(text: str, option: str, single: bool = True) -> tuple[float, float]:
    """``option``'s text: an interval ``LO:HI`` of positive numbers (or, with ``single``,
    one value ``V``, the interval ``V:V``)."""
    parts = text.split(":")
    if len(parts) not in ((1, 2) if single else (2,)):
        raise ValueError(f"{option} must be {'a value or ' if single else ''}LO:HI, got {text!r}")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        what = "a number or LO:HI of numbers" if single else "LO:HI of numbers"
        raise ValueError(f"{option} must be {what}, got {text!r}") from None
    lo, hi = vals[0], vals[-1]
    if not all(math.isfinite(v) and v > 0 for v in vals):
        raise ValueError(f"{option} must be positive and finite, got {text!r}")
    if lo > hi:
        raise ValueError(f"{option}: LO must not exceed HI, got {text!r}")
    return lo, hi


def _parse_ke(text: str) -> tuple[float, float]:
    """``--ke``: one stiffness ``4e4`` or an interval ``1e4:1e6`` (N/m)."""
    return _parse_interval(text, "--ke")


def _one_blas_thread():
    """A context with BLAS on one thread, where ``threadpoolctl`` is installed.

    The approach computations (:meth:`~fti_analysis.design.ForceLoop.approach_response`
    and what calls it) take thousands of matrix exponentials of matrices a few states
    wide; OpenBLAS's threads only wait on each other there: on this project's loaded
    2-core machine one thread was 4-28 times faster, with the same numbers.
    """
    import contextlib

    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - a dev dependency
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def _needs(args: argparse.Namespace, option: str) -> None:
    """``--fd`` and ``--contact-threshold`` set the approach: an error without ``option``."""
    given = [o for o, v in (("--fd", args.fd), ("--contact-threshold", args.contact_threshold))
             if v is not None]  # fmt: skip
    if given:
        verb = "needs" if len(given) == 1 else "need"
        what = "it describes" if len(given) == 1 else "they describe"
        raise ValueError(f"{' and '.join(given)} {verb} {option} ({what} the approach)")


def _approach_args(fd: float | None, threshold: float | None) -> tuple[float, float]:
    """``--fd`` and ``--contact-threshold``, checked: (f_d, threshold) in N, by default
    20 N (the paper's) and 1 N (the controller's)."""
    from ._validation import nonnegative_float, positive_float

    fd_ = 20.0 if fd is None else positive_float("--fd", fd)
    thr = 1.0 if threshold is None else nonnegative_float("--contact-threshold", threshold)
    if not fd_ > thr:
        raise ValueError(
            f"--fd must exceed --contact-threshold (the controller would never see the "
            f"set-point as contact), got --fd {fd_!r}, --contact-threshold {thr!r}"
        )
    return fd_, thr


def _loop_from_args(args: argparse.Namespace):
    from ._validation import as_count, positive_float
    from .design import ForceLoop, Sensor

    for opt in ("m", "b", "lam"):  # named as the user typed them
        positive_float(f"--{opt}", getattr(args, opt))
    if args.sensor_cutoff is not None:
        positive_float("--sensor-cutoff", args.sensor_cutoff)
    as_count("--sensor-delay", args.sensor_delay, 0)

    if args.rate is not None and not (math.isfinite(args.rate) and args.rate > 0):
        raise ValueError(f"--rate must be a positive frequency in Hz, got {args.rate!r}")
    T = None if args.rate is None else 1.0 / args.rate
    sensor = Sensor(cutoff_hz=args.sensor_cutoff, delay_samples=args.sensor_delay)
    if args.inner == "ideal" and (args.robot_mass is not None or args.model_mass is not None):
        raise ValueError("--robot-mass and --model-mass need --inner tdc")
    tdc = (
        {}
        if args.inner == "ideal"
        else {"robot_mass": args.robot_mass, "model_mass": args.model_mass}
    )
    try:
        return ForceLoop(
            args.m,
            args.b,
            args.lam,
            T=T,
            update=args.update,
            sensor=sensor,
            inner=args.inner,
            **tdc,
        )
    except ValueError as exc:  # the period T is the user's --rate
        if T is None or "T" not in str(exc):
            raise
        raise ValueError(f"--rate {args.rate!r} Hz with --lam {args.lam!r} s: {exc}") from None


def _exact_lines(m: float, b: float, lam: float, ke: tuple[float, float], loop,
                 default_rate: bool = False) -> list:  # fmt: skip
    """(label, eta*, worst ke, note) for the "sampled" model and the loop as implemented;
    ``default_rate``: the rate is 1/lam because --rate was not given (the line says so)."""
    from .design import minimise_over
    from .stability import exact_eta_bound

    lo, hi = ke
    if lo == hi:
        sampled = (float(exact_eta_bound(m, b, lo, lam, "sampled")), lo)
    else:
        grid = np.geomspace(lo, hi, 65)
        sampled = minimise_over(
            lambda k: np.asarray(exact_eta_bound(m, b, k, lam, "sampled")), grid
        )
    digital = loop.eta_bound_over(lo, hi)
    rate = 1.0 / loop.T
    return [
        ("sampled", "impedance (16) in continuous time, Omega updated every lam", *sampled),
        (
            "digital",
            f"the loop as implemented: {rate:g} Hz"
            + (" (1/lam: --rate not given)" if default_rate else "")
            + f", update {loop.update}, "
            f"sensor {loop.sensor.describe()}"
            + (
                ""
                if loop.inner == "ideal"
                else f", TDC inner loop on {loop.robot_mass:g} kg (model {loop.model_mass:g} kg)"
            ),
            *digital,
        ),
    ]


def _fmt_eta(eta: float, ke_w: float) -> str:
    if eta == 0.0:
        return (
            f"eta* = 0: unstable for every eta > 0 at ke = {ke_w:.4g} N/m "
            "(the softest such stiffness of the range)"
        )
    if math.isinf(eta):
        return "no bound: stable for every eta > 0"
    return f"eta* = {eta:.4f}  (worst at ke = {ke_w:.4g} N/m)"


def _cmd_bounds(args: argparse.Namespace) -> int:
    from ._validation import nonnegative_float
    from .stability import taylor_eta_bound

    ke = _parse_ke(args.ke)
    loop = _loop_from_args(args)
    if args.eta is None:
        _needs(args, "--eta")
    else:
        eta_use = nonnegative_float("--eta", args.eta)
        fd, thr = _approach_args(args.fd, args.contact_threshold)
    eta = taylor_eta_bound(args.m, args.b, args.lam)
    lines = _exact_lines(args.m, args.b, args.lam, ke, loop, default_rate=args.rate is None)
    print("Taylor bound (32): eta < b*lam/(b*lam + m)   [it sees no rate, sensor or ke]")
    print(f"  m = {args.m:g} kg, b = {args.b:g} N s/m, lam = {args.lam:g} s")
    print(f"  eta < {eta:.4f}")
    span = f"ke = {ke[0]:g} N/m" if ke[0] == ke[1] else f"ke = {ke[0]:g} .. {ke[1]:g} N/m"
    print(f"Exact bounds (no Taylor step) over {span}:")
    for name, what, eta_x, ke_w in lines:
        print(f"  {name:<8} ({what}):")
        print(f"           {_fmt_eta(eta_x, ke_w)}")
    for name, _, eta_x, _ in lines:
        if eta > eta_x:
            print(
                f"warning: the Taylor bound {eta:.4f} exceeds the exact {name} bound "
                f"{eta_x:.4f}: it is NOT safe for the {name} loop"
            )
    if args.paper:
        print()
        print("Paper design points (m, b, lam) -> Taylor bound, eta used:")
        for point in DESIGN_POINTS.values():
            bound = taylor_eta_bound(point.m, point.b, point.lam)
            etas = ", ".join(f"{e:g}" for e in point.etas) or "-"
            print(
                f"  {point.figure:<12} m={point.m:g} b={point.b:g} lam={point.lam:g}"
                f"  ->  eta < {bound:.4f}   (paper used eta = {etas})"
            )
            from .design import ForceLoop

            pl = ForceLoop(point.m, point.b, point.lam)
            ex = _exact_lines(point.m, point.b, point.lam, (min(point.ke), max(point.ke)), pl)
            print(
                f"  {'':<12} exact over ke {min(point.ke):g} .. {max(point.ke):g}: "
                f"sampled {ex[0][2]:.4f}, digital at {1 / point.lam:g} Hz {ex[1][2]:.4f}"
            )
    if args.eta is not None:
        print()
        _print_approach(loop, eta_use, ke, fd, thr, lines[1][2])
    return 0


def _print_approach(loop, eta: float, ke: tuple[float, float], fd: float, thr: float,
                    eta_star: float) -> None:  # fmt: skip
    """The ``--eta`` lines of ``bounds``: stable or not, and the approach speed limit."""
    with _one_blas_thread():
        lim = loop.approach_speed_limit(eta, ke[0], ke[1], fd=fd, contact_threshold=thr,
                                        full_output=True)  # fmt: skip
    span = f"ke = {ke[0]:g} N/m" if ke[0] == ke[1] else f"ke = {ke[0]:g} .. {ke[1]:g} N/m"
    print(f"At eta = {eta:g} (--eta), over {span}:")
    if eta_star == 0.0:
        verdict = "UNSTABLE for every eta > 0 (digital eta* = 0)"
    else:
        verdict = f"{'stable' if eta < eta_star else 'UNSTABLE'} (digital eta* = {eta_star:.4f})"
    print(f"  the loop as implemented: {verdict}")
    head = "  approach speed limit: "
    if lim.speed == 0.0:
        print(f"{head}none: {lim.reason}")
    elif math.isinf(lim.speed):
        print(f"{head}none found: no contact loss at any approach speed up to 100 m/s")
    else:
        # to 3 significant digits: the search is to 1e-4, and the margin is a sawtooth in
        # the speed at the 1 % level (ForceLoop.approach_speed_limit)
        print(f"{head}{1e3 * lim.speed:.3g} mm/s (worst at ke = {lim.ke:.4g} N/m)")
    print(
        f"  (the fastest free approach after which the tool keeps contact; f_d = {fd:g} N,\n"
        f"  contact when the measured force exceeds {thr:g} N, the impact at mid adaptation "
        "period)"
    )


def _stable_digits(obj):
    """Every float of a JSON-ready object to 10 significant digits (ints, strings, None kept).

    The bounds are accurate to 1e-9 relative (``design.ACCURACY``); the last digits of a
    float that comes out of an eigenvalue call change with the BLAS kernel (2e-14 seen),
    and nothing printed may depend on it.
    """
    if isinstance(obj, float):
        return float(f"{obj:.10g}")
    if isinstance(obj, dict):
        return {k: _stable_digits(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_stable_digits(v) for v in obj]
    return obj


def _cmd_design(args: argparse.Namespace) -> int:
    import contextlib
    import json

    from ._validation import positive_float

    ke = _parse_ke(args.ke)
    loop = _loop_from_args(args)
    zeta_min = positive_float("--zeta-min", args.zeta_min)
    if zeta_min >= 1:
        raise ValueError(f"--zeta-min must be below 1, got {zeta_min!r}")
    v = (
        None
        if args.approach_speed is None
        else positive_float("--approach-speed", args.approach_speed)
    )
    if v is None:
        _needs(args, "--approach-speed")
    fd, thr = _approach_args(args.fd, args.contact_threshold)
    b_range = None if args.b_range is None else _parse_interval(args.b_range, "--b-range", False)
    m_range = None if args.m_range is None else _parse_interval(args.m_range, "--m-range", False)
    searched = v is not None or b_range is not None or m_range is not None
    with _one_blas_thread() if searched else contextlib.nullcontext():
        design = loop.design(ke[0], ke[1], zeta_min=zeta_min, approach_speed=v, fd=fd,
                             contact_threshold=thr, b_range=b_range, m_range=m_range)  # fmt: skip
    if args.json:
        print(json.dumps(_stable_digits(design.as_dict()), indent=2))
    else:
        print(design)
        if v is not None:
            print(
                f"approach: {1e3 * v:g} mm/s asked, f_d = {fd:g} N, contact when the measured "
                f"force exceeds {thr:g} N, the impact at mid adaptation period"
            )
    if design.feasible:
        return 0
    # infeasible: why, and what would make it feasible, on stderr; exit status 1
    print(f"fti-analysis: infeasible design: {design.reason}", file=sys.stderr)
    for r in design.remedies:
        print(f"fti-analysis:   {r.label}: {r.describe()}", file=sys.stderr)
    return 1


def _admittance_law_from_args(args: argparse.Namespace):
    """(the file's parameters on the axis, the stock AdmittanceLaw, its LawLoop), all checked."""
    from ._validation import as_count, positive_float
    from .controller.laws._admittance import AdmittanceLaw
    from .controller.laws._ros2_params import LAW_KEYS, read_admittance_params
    from .design import Sensor
    from .design._lawloop import LawLoop

    if args.rate is None or not (math.isfinite(args.rate) and args.rate > 0):
        raise ValueError(f"--rate must be a positive frequency in Hz, got {args.rate!r}")
    if args.sensor_cutoff is not None:
        positive_float("--sensor-cutoff", args.sensor_cutoff)
    as_count("--sensor-delay", args.sensor_delay, 0)
    if not 0 <= args.axis <= 5:
        raise ValueError(f"--axis must be 0..5 (x, y, z, rx, ry, rz), got {args.axis!r}")
    params = read_admittance_params(args.params, axis=args.axis, node=args.node)
    law = AdmittanceLaw(T=1.0 / args.rate, **{k: params[k] for k in LAW_KEYS})
    sensor = Sensor(cutoff_hz=args.sensor_cutoff, delay_samples=args.sensor_delay)
    return params, law, LawLoop(law, sensor=sensor)


#: The range's stiffnesses scanned for its stability and its worst (least stable) point.
_ADMITTANCE_GRID = 65


def _admittance_report(law, loop, ke: tuple[float, float]) -> dict:
    """The numbers ``check-admittance`` prints: the exact loop of ``law`` (stock, eta=None)."""
    from .controller.laws._admittance import AdmittanceLaw, stiffness_for_damping

    lo, hi = ke
    mid = math.sqrt(lo * hi)
    grid = np.array([lo]) if lo == hi else np.geomspace(lo, hi, _ADMITTANCE_GRID)
    limit = loop.ke_limit()
    radii = np.atleast_1d(loop.spectral_radius(grid))
    i = int(np.argmax(radii))
    worst = float(grid[i])
    S = law.stiffness

    def step(k: float) -> dict:
        row = {"ke": k, "steady_error": S / (S + k)}
        if not loop.spectral_radius(k) < 1.0:
            return {**row, "stable": False, "overshoot_pct": None, "settling_s": None}
        r = loop.step_response(k)
        return {**row, "stable": True, "overshoot_pct": r.overshoot, "settling_s": r.settling}

    out = {
        "mass": law.mass, "damping_ratio": law.damping_ratio, "stiffness": S,
        "damping": law.damping, "joint_damping": law.joint_damping, "b_eff": law.b_eff,
        "filter_coefficient": law.filter_coefficient, "rate_hz": 1.0 / law.T, "T": law.T,
        "sensor": loop.sensor.describe(), "ke_range": [lo, hi], "ke_limit": limit,
        "range_stable": bool(np.all(radii < 1.0) and hi < limit),
        "worst_ke": worst, "worst_spectral_radius": float(radii[i]),
        "delay_margin": loop.delay_margin(worst),
        "steps": [step(k) for k in ((lo,) if lo == hi else (lo, mid, hi))],
        "trap": None,
    }  # fmt: skip
    if S == 0.0:
        # the contact mode M s^2 + b s + ke_hi critically damped (continuous time, the
        # smoothing ignored): b = 2 sqrt(M ke_hi), of which D = b - M joint_damping
        b_crit = 2.0 * math.sqrt(law.mass * hi)
        d_need = max(b_crit - law.mass * law.joint_damping, 0.0)
        trap = {"zeta_contact": law.b_eff / b_crit, "damping_needed": d_need,
                "stiffness_needed": None}  # fmt: skip
        if law.damping_ratio > 0.0 and d_need > 0.0:
            s_need = stiffness_for_damping(d_need, law.mass, law.damping_ratio)
            p = law.params()
            p["stiffness"] = s_need
            fixed = type(loop)(AdmittanceLaw(**p), sensor=loop.sensor)
            r_fixed = np.atleast_1d(fixed.spectral_radius(grid))
            lim_fixed = fixed.ke_limit()
            ok = bool(np.all(r_fixed < 1.0) and hi < lim_fixed)
            trap.update(stiffness_needed=s_need, steady_error_at_lo=s_need / (s_need + lo),
                        ke_limit_with_it=lim_fixed, range_stable_with_it=ok)  # fmt: skip
        out["trap"] = trap
    return out


def _fmt_ke_limit(limit: float) -> str:
    if limit == 0.0:
        return "none: unstable already on the softest wall checked"
    if math.isinf(limit):
        return "none: stable to the top of the checked range"
    return f"ke < {limit:.6g} N/m"


def _print_admittance(args: argparse.Namespace, axis_name: str, rep: dict) -> None:
    lo, hi = rep["ke_range"]
    span = f"ke = {lo:g} N/m" if lo == hi else f"ke = {lo:g} .. {hi:g} N/m"
    print(f"Admittance controller (ros2_controllers), {args.params}, axis {args.axis} "
          f"({axis_name}), at {rep['rate_hz']:g} Hz (T = {rep['T']:g} s):")  # fmt: skip
    print(f"  M = {rep['mass']:g} kg, damping_ratio = {rep['damping_ratio']:.7g}, "
          f"S = {rep['stiffness']:g} N/m -> D = damping_ratio*2*sqrt(M*S) = "
          f"{rep['damping']:.6g} N s/m")  # fmt: skip
    print(f"  joint_damping = {rep['joint_damping']:g} 1/s (b_eff = D + M*joint_damping = "
          f"{rep['b_eff']:.6g} N s/m), filter_coefficient = {rep['filter_coefficient']:g}, "
          f"sensor {rep['sensor']}")  # fmt: skip
    print(
        "  (the exact sampled loop as implemented: the admittance's tick, the tool at the "
        "commanded position at the tick's end)"
    )
    print(f"  stiffness limit: {_fmt_ke_limit(rep['ke_limit'])}")
    verdict = "stable" if rep["range_stable"] else "UNSTABLE"
    print(f"  over {span}: {verdict} (largest spectral radius {rep['worst_spectral_radius']:.6f} "
          f"per tick, at ke = {rep['worst_ke']:.6g} N/m)")  # fmt: skip
    dm = rep["delay_margin"]
    what = ("unstable already" if dm < 0 else
            f"{dm} extra ticks of sensor delay" + (" or more (the most checked)" if dm >= 64
                                                   else ""))  # fmt: skip
    print(f"  delay margin at ke = {rep['worst_ke']:.6g} N/m (the least stable of the range): "
          f"{what}")  # fmt: skip
    print(
        "  step of f_d (contact force; overshoot in % of its final change, settling to 2 %, "
        "steady error S/(S+ke) of f_d):"
    )
    names = ["ke_lo", "mid", "ke_hi"] if len(rep["steps"]) == 3 else ["ke"]
    for name, s in zip(names, rep["steps"], strict=True):
        head = f"    {name:<5} ke = {s['ke']:g} N/m: "
        if not s["stable"]:
            print(f"{head}UNSTABLE")
            continue
        settle = "not settled" if math.isinf(s["settling_s"]) else f"{s['settling_s']:.4g} s"
        print(f"{head}overshoot {s['overshoot_pct']:.3g} %, settling {settle}, steady error "
              f"{100 * s['steady_error']:.3g} %")  # fmt: skip
    trap = rep["trap"]
    if trap is None:
        return
    print(f"warning: admittance.stiffness is 0 on axis {args.axis} ({axis_name}): "
          f"D = damping_ratio*2*sqrt(M*S) = 0 whatever damping_ratio is; only "
          f"M*joint_damping = {rep['b_eff']:.4g} N s/m damps the contact mode (damping ratio "
          f"{trap['zeta_contact']:.3g} at ke = {hi:g} N/m, continuous time)")  # fmt: skip
    if trap["damping_needed"] == 0.0:
        print("  (joint_damping alone damps the contact mode critically at that stiffness)")
    elif trap["stiffness_needed"] is None:
        print("  with damping_ratio 0 no stiffness gives any damping: raise damping_ratio")
    else:
        print(f"  to damp it critically there (D = 2*sqrt(M*ke) - M*joint_damping = "
              f"{trap['damping_needed']:.6g} N s/m) at damping_ratio {rep['damping_ratio']:.7g} "
              f"needs S = D^2/(4*damping_ratio^2*M) = {trap['stiffness_needed']:.6g} N/m, at the "
              f"cost of a steady force error S/(S+ke) = "
              f"{100 * trap['steady_error_at_lo']:.3g} % of f_d at ke = {lo:g} N/m (which an "
              "adaptive wrench reference, AdmittanceLaw(eta=...), removes);")  # fmt: skip
        print(
            f"  with that S: stiffness limit {_fmt_ke_limit(trap['ke_limit_with_it'])}, "
            f"{'stable' if trap['range_stable_with_it'] else 'UNSTABLE'} over {span}"
        )


def _cmd_check_admittance(args: argparse.Namespace) -> int:
    import json

    from .controller.laws._ros2_params import AXES
    from .design import json_number as _num

    ke = _parse_ke(args.ke)
    _, law, loop = _admittance_law_from_args(args)
    rep = _admittance_report(law, loop, ke)
    if args.json:

        def clean(v):
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            if isinstance(v, list):
                return [clean(x) for x in v]
            return _num(v) if isinstance(v, float) else v

        print(json.dumps(_stable_digits(clean({"params": str(args.params), "axis": args.axis,
                                               **rep})), indent=2))  # fmt: skip
    else:
        _print_admittance(args, AXES[args.axis], rep)
    return 0 if rep["range_stable"] else 1


def _cmd_export(args: argparse.Namespace) -> int:
    from ._validation import nonnegative_float, positive_float
    from .export import export_bundle

    ke = _parse_ke(args.ke)
    for opt in ("m", "b"):
        positive_float(f"--{opt}", getattr(args, opt))
    if args.rate is None or not (math.isfinite(args.rate) and args.rate > 0):
        raise ValueError(f"--rate must be a positive frequency in Hz, got {args.rate!r}")
    if args.lam is not None:
        positive_float("--lam", args.lam)
    if args.eta is not None:
        nonnegative_float("--eta", args.eta)
    if args.sensor_cutoff is not None:
        positive_float("--sensor-cutoff", args.sensor_cutoff)
    zeta_min = positive_float("--zeta-min", args.zeta_min)
    if zeta_min >= 1:
        raise ValueError(f"--zeta-min must be below 1, got {zeta_min!r}")
    if not args.no_ros2 and abs(args.rate - round(args.rate)) > 1e-9 * args.rate:
        raise ValueError(
            f"--rate must be a whole number of Hz for ros2_control's update_rate, got "
            f"{args.rate!r} (or pass --no-ros2)"
        )
    out = _out_folder(args.out, "--out")
    if out.exists() and not args.force:
        raise ValueError(f"--out {args.out} exists: pass --force to replace it")
    with _one_blas_thread():
        bundle = export_bundle(
            out, force=args.force, m=args.m, b=args.b, T=1.0 / args.rate, ke_min=ke[0],
            ke_max=ke[1], lam=args.lam, update=args.update, eta=args.eta, zeta_min=zeta_min,
            sensor_cutoff=args.sensor_cutoff, sensor_delay=args.sensor_delay,
            contact_threshold=args.contact_threshold, ros2=not args.no_ros2, axis=args.axis,
        )  # fmt: skip
    c = bundle.c.certificate
    how = "designed" if bundle.eta_designed else "given"
    print(f"wrote {len(bundle.files)} files to {out}: {', '.join(sorted(bundle.files))}")
    print(f"  fti_jung: eta = {c.gain:.6g} ({how}), certified bound eta* = {c.gain_bound:.6g} "
          f"over ke = {c.ke_min:g} .. {c.ke_max:g} N/m, gain margin {c.gain_margin:.4g}, "
          f"delay margin {c.delay_margin} ticks at ke = {c.ke_max:g} N/m")  # fmt: skip
    if bundle.ros2 is not None:
        r = bundle.ros2.certificate
        law = bundle.ros2.law
        print(f"  admittance_controller: M = {law.mass:g} kg, damping_ratio = "
              f"{law.damping_ratio:g}, S = {law.stiffness:.6g} N/m (D = {law.damping:.6g} N s/m), "
              f"filter_coefficient = {law.filter_coefficient:.6g}; with fti_offset: eta = "
              f"{r.gain:.6g}, eta* = {r.gain_bound:.6g}, gain margin "
              f"{r.gain_margin:.4g}")  # fmt: skip
    return 0


# -- identify: the contact from a log ------------------------------------------------

#: ``--axis``: the pressing direction in the bag's frame, as ContactLog.from_bag takes it.
_AXES = {
    "x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0),
    "-x": (-1.0, 0.0, 0.0), "-y": (0.0, -1.0, 0.0), "-z": (0.0, 0.0, -1.0),
}  # fmt: skip
#: The wrench and pose topics read by default (those write_bag writes).
_WRENCH_TOPIC, _POSE_TOPIC = "/ft_sensor/wrench", "/tool_pose"


def _log_format(path: Path, given: str | None) -> str:
    """``--format``, or the format told by the path: a folder, .db3 or .mcap is a bag,
    .csv a CSV file."""
    if given is not None:
        return given
    if path.is_dir() or path.suffix.lower() in (".db3", ".mcap"):
        return "bag"
    if path.suffix.lower() == ".csv":
        return "csv"
    raise ValueError(
        f"LOG {str(path)!r}: cannot tell its format from the name (a .csv file, or a bag: a "
        "folder, .db3 or .mcap); pass --format csv or --format bag"
    )


def _parse_columns(text: str) -> dict[str, str]:
    """``--columns t=time,f=force,x=pos``: the CSV's column for each log column."""
    from .identify import COLUMNS

    out: dict[str, str] = {}
    for item in text.split(","):
        key, eq, name = (s.strip() for s in item.partition("="))
        if not eq or not key or not name:
            raise ValueError(
                f"--columns must be KEY=NAME pairs separated by commas, e.g. "
                f"t=time,f=force,x=pos; got {item.strip()!r} in {text!r}"
            )
        if key not in COLUMNS:
            raise ValueError(
                f"--columns: unknown key {key!r} (in {text!r}); the keys are {', '.join(COLUMNS)}"
            )
        if key in out:
            raise ValueError(f"--columns: the key {key!r} is given twice (in {text!r})")
        out[key] = name
    return out


def _read_log(args: argparse.Namespace):
    """The ContactLog of ``identify``'s arguments, every option checked first."""
    from .identify import ContactLog

    path = Path(args.log)
    if not path.exists():
        raise ValueError(f"LOG: no such file or folder {args.log!r}")
    fmt = _log_format(path, args.format)
    sign = None
    if args.sign is not None:
        if args.sign.strip() not in ("-1", "1", "+1"):
            raise ValueError(f"--sign must be -1 or 1, got {args.sign!r}")
        sign = -1.0 if args.sign.strip() == "-1" else 1.0
    if args.axis is not None and args.axis not in _AXES:
        raise ValueError(
            f"--axis must be one of {', '.join(_AXES)} (a negative one as --axis=-z), "
            f"got {args.axis!r}"
        )
    if fmt == "csv":
        for opt, value in (("--wrench-topic", args.wrench_topic),
                           ("--pose-topic", args.pose_topic)):  # fmt: skip
            if value is not None:
                raise ValueError(f"{opt} is for a bag, not a CSV log ({args.log!r})")
        if path.is_dir():
            raise ValueError(f"LOG {args.log!r} is a folder, not a CSV file (a bag: --format bag)")
        columns = None if args.columns is None else _parse_columns(args.columns)
        axis_sign = -1.0 if args.axis is not None and args.axis.startswith("-") else 1.0
        try:
            return ContactLog.from_csv(path, columns, axis_sign=axis_sign,
                                       sign=1.0 if sign is None else sign)  # fmt: skip
        except ValueError as exc:  # the library's hint names its parameter: give the option
            hint = "(map them with columns={'t': ..., 'f': ..., 'x': ...})"
            text = str(exc).replace(hint, "(map them with --columns t=...,f=...,x=...)")
            raise ValueError(text) from None
    if args.columns is not None:
        raise ValueError(f"--columns is for a CSV log, not a bag ({args.log!r})")
    wrench = _WRENCH_TOPIC if args.wrench_topic is None else args.wrench_topic
    pose = _POSE_TOPIC if args.pose_topic is None else args.pose_topic
    try:
        return ContactLog.from_bag(path, wrench, pose_topic=pose,
                                   axis=_AXES[args.axis or "z"],
                                   sign=-1.0 if sign is None else sign)  # fmt: skip
    except ValueError as exc:  # the library names the topics by its parameters
        text = str(exc)
        for param, opt in (("wrench_topic ", "--wrench-topic "), ("pose_topic ", "--pose-topic ")):
            if text.startswith(param):
                text = opt + text.removeprefix(param)
        raise ValueError(text) from None


def _round_out(v: float, digits: int, up: bool) -> float:
    """``v`` to ``digits`` significant digits, rounded outward (down, or ``up``): a
    range printed for a design never shrinks."""
    if v == 0.0 or not math.isfinite(v):
        return v
    q = 10.0 ** (math.floor(math.log10(abs(v))) - digits + 1)
    return float(f"{(math.ceil(v / q) if up else math.floor(v / q)) * q:.{digits}g}")


def _identify_report(args: argparse.Namespace, log, est) -> dict:
    """What ``identify`` prints: every number of the estimate, JSON-ready (None for an
    absent value or a NaN, "inf" for an infinity)."""
    from .design import json_number as _num

    c = est.confidence
    kv = est.kelvin_voigt

    def fit(obj, names):
        out = {}
        for name in names:
            out[name] = _num(getattr(obj, name))
            out[f"{name}_interval"] = [_num(v) for v in obj.interval(name, c)]
        return out

    hc = est.hunt_crossley
    sf = est.sensor_fit
    sensor = None
    if sf is not None:
        sensor = {
            "cutoff_hz": _num(sf.cutoff_hz),
            "cutoff_interval": [_num(v) for v in sf.cutoff_interval],
            "tau": _num(sf.tau), "tau_interval": [_num(v) for v in sf.tau_interval],
            "delay_samples": sf.delay_samples, "delay_determined": sf.delay_determined,
            "T": _num(sf.T), "notes": list(sf.notes),
        }  # fmt: skip
    inputs = est.design_inputs(c)
    lo, hi = inputs["ke_min"], inputs["ke_max"]
    lo_out, hi_out = _round_out(lo, 5, False), _round_out(hi, 5, True)
    cmd = ["fti-analysis design", f"--ke {lo_out:g}:{hi_out:g}"]
    py = f"ForceLoop(M, B, LAM{{}}).design({lo_out:g}, {hi_out:g})"
    extra = ""
    if inputs["sensor"] is not None:
        s = inputs["sensor"]
        cmd.append(f"--rate {1.0 / inputs['T']:.10g}")
        extra = f", T={inputs['T']:.10g}, sensor=Sensor("
        if s.cutoff_hz is not None:
            cmd.append(f"--sensor-cutoff {s.cutoff_hz:.4g}")
            extra += f"cutoff_hz={s.cutoff_hz:.4g}, "
        cmd.append(f"--sensor-delay {s.delay_samples}")
        extra += f"delay_samples={s.delay_samples})"
    return {
        "log": {"path": str(args.log), "source": log.source, "samples": len(log),
                "T": _num(log.dt), "columns": list(log.columns)},
        "model": est.model,
        "confidence": c,
        "kelvin_voigt": {**fit(kv, ("ke", "be", "surface")), "sigma": _num(kv.sigma),
                         "samples": kv.n, "aic": _num(kv.aic)},
        "hunt_crossley": None if hc is None else {
            **fit(hc, ("k", "n", "lam", "surface")), "sigma": _num(hc.sigma),
            "samples": hc.n_samples, "aic": _num(hc.aic)},
        "surface": _num(est.surface),
        "bias": _num(est.bias),
        "fd": _num(est.fd),
        "threshold": _num(est.threshold),
        "segment_count": len(est.segments),
        "segments": [{"start": s.start, "stop": s.stop, "t_onset": _num(s.t_onset),
                      "t_loss": _num(s.t_loss)} for s in est.segments],
        "sensor": sensor,
        "notes": list(est.notes),
        "design_inputs": {
            "ke_min": _num(lo), "ke_max": _num(hi),
            "cutoff_hz": None if inputs["sensor"] is None else _num(inputs["sensor"].cutoff_hz),
            "delay_samples": None if inputs["sensor"] is None
            else inputs["sensor"].delay_samples,
            "T": _num(inputs["T"]),
        },
        "design_command": " ".join(cmd),
        "python": "from fti_analysis.design import ForceLoop, Sensor; " + py.format(extra),
    }  # fmt: skip


def _fmt_iv(iv, unit: str, fmt: str = ".6g") -> str:
    lo, hi = (v if isinstance(v, str) else format(v, fmt) for v in iv)
    return f"[{lo}, {hi}] {unit}".rstrip()


def _print_identify(rep: dict, no_sensor: bool) -> None:
    pct = f"{100 * rep['confidence']:g} %"
    log = rep["log"]
    rate = "" if log["T"] is None else f" at {1.0 / log['T']:.6g} Hz"
    print(f"Contact identified from {log['source']} ({log['samples']} samples{rate}; "
          f"columns {', '.join(log['columns'])}):")  # fmt: skip
    kv, hc = rep["kelvin_voigt"], rep["hunt_crossley"]
    if rep["model"] == "kelvin-voigt":
        print("  model: Kelvin-Voigt, f = k_e (x - x_s) + b_e xd")
        print(f"  k_e = {kv['ke']:.6g} N/m   {_fmt_iv(kv['ke_interval'], 'N/m')} ({pct})")
        print(f"  b_e = {kv['be']:.6g} N s/m   {_fmt_iv(kv['be_interval'], 'N s/m')}")
        print(f"  x_s = {kv['surface']:.8g} m   {_fmt_iv(kv['surface_interval'], 'm', '.8g')}")
    else:
        print("  model: Hunt-Crossley, f = k d^n (1 + lam xd), d = x - x_s")
        print(f"  k   = {hc['k']:.6g} N/m^n   {_fmt_iv(hc['k_interval'], 'N/m^n')} ({pct})")
        print(f"  n   = {hc['n']:.5g}   {_fmt_iv(hc['n_interval'], '', '.5g')}")
        print(f"  lam = {hc['lam']:.6g} s/m   {_fmt_iv(hc['lam_interval'], 's/m')}")
        print(f"  x_s = {hc['surface']:.8g} m   {_fmt_iv(hc['surface_interval'], 'm', '.8g')}")
        print(f"  (Kelvin-Voigt beside it: k_e = {kv['ke']:.6g} N/m, b_e = {kv['be']:.6g} N s/m)")
    if rep["model"] == "kelvin-voigt" and hc is not None:
        print(f"  (Hunt-Crossley beside it: n = {hc['n']:.4g} "
              f"{_fmt_iv(hc['n_interval'], '', '.4g')}, not supported: see the notes)")  # fmt: skip
    print(f"  surface: x_s = {rep['surface']:.8g} m; force bias removed: {rep['bias']:.4g} N")
    s = rep["sensor"]
    if s is None:
        print(f"  sensor: not identified ({'--no-sensor' if no_sensor else 'see the notes'})")
    else:
        if s["cutoff_hz"] is None:
            cut = f"no filter (cut-off {_fmt_iv(s['cutoff_interval'], 'Hz', '.4g')})"
        else:
            cut = f"low-pass {s['cutoff_hz']:.4g} Hz {_fmt_iv(s['cutoff_interval'], 'Hz', '.4g')}"
        det = "determined" if s["delay_determined"] else "NOT determined"
        print(f"  sensor: {cut}, delay {s['delay_samples']} ticks ({det}), "
              f"tick T = {s['T']:.6g} s")  # fmt: skip
    first = rep["segments"][0]
    loss = "the log's end" if first["t_loss"] is None else f"t = {first['t_loss']:.6g} s"
    print(f"  contact: {rep['segment_count']} segment(s) above {rep['threshold']:.4g} N; the "
          f"first from t = {first['t_onset']:.6g} s to {loss}; median force {rep['fd']:.4g} N")
    if rep["notes"]:
        print("  notes:")
        for note in rep["notes"]:
            print(f"    - {note}")
    d = rep["design_inputs"]
    sensor = "none identified" if d["delay_samples"] is None else (
        ("no filter" if d["cutoff_hz"] is None else f"low-pass {d['cutoff_hz']:.4g} Hz")
        + f", {d['delay_samples']}-tick delay at {1.0 / d['T']:.6g} Hz")  # fmt: skip
    print(f"Design inputs ({pct}): ke = {d['ke_min']:.6g} .. {d['ke_max']:.6g} N/m, "
          f"sensor {sensor}:")  # fmt: skip
    print(f"  {rep['design_command']}")
    print(f"  {rep['python']}")
    print("  (with your target impedance: --m, --b, --lam on the command line; M, B, LAM in "
          "Python)")


def _cmd_identify(args: argparse.Namespace) -> int:
    import json

    from .identify import MAX_FIT_DELAY, identify

    c = args.confidence
    if not (math.isfinite(c) and 0.0 < c < 1.0):
        raise ValueError(f"--confidence must be in (0, 1), got {c!r}")
    if not 0 <= args.max_delay <= MAX_FIT_DELAY:
        raise ValueError(f"--max-delay must be 0 ... {MAX_FIT_DELAY} ticks, got {args.max_delay!r}")
    log = _read_log(args)
    est = identify(log, confidence=c, sensor=not args.no_sensor, max_delay=args.max_delay)
    rep = _identify_report(args, log, est)
    if args.json:
        print(json.dumps(_stable_digits(rep), indent=2))
    else:
        _print_identify(rep, args.no_sensor)
    return 0


# -- checks of the arguments, all made before any work --------------------------------


def _existing_ancestor(path: Path) -> Path:
    """``path`` or the nearest of its parents that exists."""
    while not path.exists() and path.parent != path:
        path = path.parent
    return path


def _probe_folder(folder: Path) -> str | None:
    """Create and remove a file in the existing ``folder``: None, or why it failed (a
    real write, which also catches what ``os.access`` misses: a read-only file system,
    /proc, or root on a read-only folder)."""
    import tempfile

    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".fti-analysis-check-"):
            return None
    except OSError as exc:
        return exc.strerror or str(exc)


def _out_folder(path: str, option: str) -> Path:
    """The output folder ``path`` of ``option``, checked before any work: a folder that
    exists and takes files, or one that can be created (it is not created here:
    :func:`_make_folder` does that once every check passed).  A ValueError naming the
    option otherwise."""
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"{option}: {path!r} is a file, not a folder")
    base = _existing_ancestor(folder)
    if not base.is_dir():
        raise ValueError(
            f"{option}: cannot create the folder {path!r}: {str(base)!r} is a file, not a folder"
        )
    why = _probe_folder(base)
    if why is not None:
        if base == folder:
            raise ValueError(f"{option}: cannot write in the folder {path!r} ({why})")
        raise ValueError(f"{option}: cannot create the folder {path!r} ({why})")
    return folder


def _make_folder(folder: Path, option: str) -> Path:
    """Create the folder checked by :func:`_out_folder`."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(
            f"{option}: cannot create the folder {str(folder)!r} ({exc.strerror})"
        ) from None
    return folder


def _out_file(path: str | None, option: str) -> None:
    """Check, before any work, that the file ``path`` of ``option`` can be written (its
    folder must exist)."""
    import os

    if path is None:
        return
    target = Path(path)
    if target.is_dir():
        raise ValueError(f"{option}: {path!r} is a folder, not a file")
    parent = target.parent
    base = _existing_ancestor(parent)
    if not base.is_dir():
        raise ValueError(f"{option}: {str(base)!r} is a file, not a folder (in {path!r})")
    if base != parent:
        raise ValueError(f"{option}: the folder of {path!r} does not exist")
    if target.exists():
        try:  # opened for appending and closed: the content is not touched
            os.close(os.open(target, os.O_WRONLY | os.O_APPEND))
        except OSError as exc:
            raise ValueError(f"{option}: {path!r} is not writable ({exc.strerror})") from None
        return
    why = _probe_folder(parent)
    if why is not None:
        raise ValueError(f"{option}: cannot write {path!r} in its folder ({why})")


def _readme_file(path: str | None, marker: str, option: str = "--readme") -> None:
    """Check, before any work, that the README ``path`` exists with the ``marker`` markers."""
    if path is None:
        return
    target = Path(path)
    if not target.is_file():
        raise ValueError(f"{option}: no such file {path!r}")
    _out_file(path, option)
    text = target.read_text(encoding="utf-8")
    for tag in (f"<!-- {marker}:start -->", f"<!-- {marker}:end -->"):
        if tag not in text:
            raise ValueError(f"{option}: {path!r} has no {tag} marker")


def _distinct(*paths: tuple[str, str | None]) -> None:
    """Refuse two options that name the same output file."""
    seen: dict[Path, str] = {}
    for option, path in paths:
        if path is None:
            continue
        key = Path(path).resolve()
        if key in seen:
            raise ValueError(f"{seen[key]} and {option} name the same file {path!r}")
        seen[key] = option


def _run_cache(args: argparse.Namespace):
    """The runs' cache of a command, checked: a RunCache in ``--cache`` (default
    ``$XDG_CACHE_HOME/fti-analysis`` or ``~/.cache/fti-analysis``), or a dict with
    ``--no-cache``."""
    import os

    from .paper.runs import RunCache

    if args.no_cache:
        return {}
    folder = args.cache
    option = "--cache"
    if folder is None:
        base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        folder = str(Path(base) / "fti-analysis")
        option = "the run cache (--cache's default)"
    return RunCache(_out_folder(folder, option))


def _store_file(path: str | None) -> None:
    """Check ``--store``: a file that can be written, and a sweep store if it exists."""
    if path is None:
        return
    _out_file(path, "--store")
    try:
        _sweep_store(path)  # refuses a file that is not a sweep store
    except ValueError as exc:  # the library says "store: ...": name the option as typed
        text = str(exc)
        raise ValueError("--" + text if text.startswith("store: ") else text) from None


# -- progress -------------------------------------------------------------------------


def _show_progress(args: argparse.Namespace) -> bool:
    """Progress bars: on stderr, only when it is a terminal, and not with --no-progress."""
    isatty = getattr(sys.stderr, "isatty", None)
    return not getattr(args, "no_progress", False) and bool(isatty and isatty())


def _bar(args: argparse.Namespace, total: int, desc: str, unit: str):
    """A tqdm bar on stderr (a disabled one when :func:`_show_progress` says no), cleared
    when it closes: the lines printed stay, the bar does not."""
    from tqdm import tqdm

    return tqdm(
        total=total,
        desc=desc,
        unit=unit,
        file=sys.stderr,
        disable=not _show_progress(args),
        leave=False,
        dynamic_ncols=True,
    )


def _say(line: str) -> None:
    """Print a line to stdout above any progress bar."""
    from tqdm import tqdm

    tqdm.write(line, file=sys.stdout)
    sys.stdout.flush()


def _results(names, args: argparse.Namespace, cache, log: bool = True) -> dict:
    """Run (or read from the cache) the runs ``names``, under a progress bar; with
    ``log`` one line each.  Returns the results and prints nothing else."""
    from .paper.runs import results_for

    out: dict = {}
    counts = {True: 0, False: 0}
    with _bar(args, len(names), "runs", "run") as bar:

        def say(name: str, cached: bool) -> None:
            counts[cached] += 1
            bar.set_postfix_str(f"{name} ({'cached' if cached else 'simulating'})")
            if log:
                _say(f"  run {name}: {'cached' if cached else 'simulating'}")

        for name in names:
            out.update(results_for([name], cache=cache, progress=say))
            bar.update(1)
    if not log:
        _say(f"{len(names)} runs: {counts[True]} from the cache, {counts[False]} simulated")
    return out


# -- the commands ---------------------------------------------------------------------


def _cmd_figures(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from .paper.figures import figure_names, runs_needed, save_figures

    names = args.names or figure_names()
    needed = runs_needed(names)  # refuses an unknown name
    _readme_file(args.readme, "gallery")
    if args.readme and args.format != "png":  # the gallery shows the NAME.png files
        raise ValueError(
            f"--readme writes a gallery of the PNG files: it needs --format png, got "
            f"--format {args.format}"
        )
    cache = _run_cache(args)
    out = _out_folder(args.out, "--out")

    _make_folder(out, "--out")
    results = _results(needed, args, cache)
    _say(f"writing {len(names)} figure(s) to {args.out}/")
    with _bar(args, len(names), "figures", "figure") as bar:

        def done(name: str, path) -> None:
            bar.update(1)
            _say(f"  {name}: {path}")

        save_figures(names, out, results=results, progress=done, format=args.format)
    if args.readme:
        from .paper.claims import write_readme_table
        from .paper.figures import gallery_markdown

        write_readme_table(args.readme, gallery_markdown(args.out), marker="gallery")
        _say(f"gallery written to {args.readme}")
    return 0


def _seed_rows(path: Path, option: str | None) -> list[dict]:
    """The seed distribution in ``path``, checked for the claims (a ValueError naming
    ``option``, or the default file, otherwise)."""
    from .paper.claims import EXPERIMENT_RUNS
    from .paper.experiments import read_sensitivity

    what = option or f"the seed distribution {str(path)!r} (--seeds' default)"
    hint = "write it with fti-analysis seeds"
    try:
        rows = read_sensitivity(path)
    except (ValueError, KeyError, UnicodeDecodeError) as exc:
        raise ValueError(f"{what}: not a CSV of fti-analysis seeds ({exc}; {hint})") from None
    for name in EXPERIMENT_RUNS:
        mine = [r for r in rows if r.get("experiment") == name and r.get("field") == "seed"]
        if not mine:
            raise ValueError(f"{what}: no seed rows of {name!r} in {str(path)!r} ({hint})")
        bad = [r.get("value") for r in mine if r.get("diverged")]
        if bad:
            raise ValueError(f"{what}: seed runs of {name!r} diverged: seeds {bad}")
    return rows


def _cmd_claims(args: argparse.Namespace) -> int:
    from .paper.claims import (
        CLAIM_RUNS,
        EXPERIMENT_RUNS,
        claims_markdown,
        claims_summary,
        claims_text,
        evaluate_claims,
        write_claims,
        write_readme_table,
    )

    path = Path(args.seeds) if args.seeds else Path("figures") / "seeds.csv"
    if args.seeds and not path.is_file():
        if path.is_dir():
            raise ValueError(f"--seeds: {args.seeds!r} is a folder, not a file")
        raise ValueError(f"--seeds: no such file {args.seeds!r} (write it with fti-analysis seeds)")
    seeds = _seed_rows(path, "--seeds" if args.seeds else None) if path.is_file() else None
    if seeds is None:
        import importlib.util

        if importlib.util.find_spec("distributed") is None:
            raise ImportError(
                f"{path} not found, and computing the seed distribution needs Dask "
                "distributed (pip install 'fti-analysis[dask]'): pass --seeds"
            )
    _out_file(args.out, "--out")
    _out_file(args.json, "--json")
    _readme_file(args.readme, "claims")
    _readme_file(args.summary, "claims-summary", "--summary")
    _distinct(
        ("--out", args.out),
        ("--json", args.json),
        ("--readme", args.readme),
        ("--summary", args.summary),
    )
    cache = _run_cache(args)

    if seeds is not None:
        _say(f"seed distribution of the experiments from {path}")
    else:
        from .paper.experiments import seed_distribution

        _say(f"{path} not found: computing the seed distribution (40 six-axis runs)")
        seeds = seed_distribution(EXPERIMENT_RUNS, progress=_show_progress(args))
    results = _results([*CLAIM_RUNS, *EXPERIMENT_RUNS], args, cache, log=False)
    rows = evaluate_claims(results, seeds=seeds)
    table = claims_markdown(rows)
    print(table if args.markdown else claims_text(rows))
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write(table + "\n")
    if args.json:
        write_claims(rows, args.json)
    if args.readme:
        write_readme_table(args.readme, table)
    if args.summary:
        write_readme_table(args.summary, claims_summary(rows), marker="claims-summary")
    print(claims_summary(rows))
    return 0


def _sweep_checks(args: argparse.Namespace) -> None:
    """The options every sweep command shares, checked before any work (no connection yet)."""
    import importlib.util
    import os

    from ._validation import as_count, positive_float

    if args.workers is not None:
        as_count("--workers", args.workers, 1)
    if positive_float("--connect-timeout", args.connect_timeout) > 86400.0:
        raise ValueError(
            f"--connect-timeout must be at most 86400 s (a day), got {args.connect_timeout!r}"
        )
    if args.scheduler is not None and not args.scheduler.strip():
        raise ValueError(
            f"--scheduler must be an address like tcp://host:8786, got {args.scheduler!r}"
        )
    address = args.scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS") or None
    if address and args.serial:
        raise ValueError("--serial and --scheduler (or DASK_SCHEDULER_ADDRESS) exclude each other")
    if not args.serial and importlib.util.find_spec("distributed") is None:
        raise ImportError(
            "the sweep needs Dask distributed (pip install 'fti-analysis[dask]'), or --serial"
        )
    _store_file(args.store)


def _sweep_client(args: argparse.Namespace):
    """The client of a sweep command, after :func:`_sweep_checks`: ``--scheduler`` (or
    ``DASK_SCHEDULER_ADDRESS``) connects at once, so that an unreachable scheduler fails
    before any work; ``--serial`` runs in this process; otherwise None (a local cluster of
    ``--workers`` processes)."""
    import os

    address = args.scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS") or None
    if address:
        from .sweep import connect

        return connect(address, timeout=args.connect_timeout)
    return "serial" if args.serial else None


def _sweep_store(path: str):
    from .sweep import SweepStore

    return SweepStore(path)


def _default_store(path: Path) -> None:
    """Check a store that a sweep would resume from in its output folder, if it exists."""
    if path.exists():
        _out_file(str(path), "the store (--store's default)")
        _sweep_store(str(path))


def _describe(client, workers) -> str:
    if client == "serial":
        return "in this process"
    if client is None:
        import os

        return f"on a local Dask cluster of {workers or os.cpu_count()} process(es)"
    return f"on the Dask scheduler {client.scheduler.address}"


def _close(client) -> None:
    if client is not None and client != "serial":
        client.close()


def _cmd_sensitivity(args: argparse.Namespace) -> int:
    from .paper.experiments import (
        read_sensitivity,
        sensitivity,
        sensitivity_markdown,
        write_sensitivity,
    )

    _sweep_checks(args)
    out = _out_folder(args.out, "--out")
    if out.is_dir():
        for name in ("sensitivity.csv", "sensitivity.md"):
            _out_file(str(out / name), "--out")
    _default_store(out / "sensitivity.store.csv")
    _distinct(("--store", args.store), ("--out", str(out / "sensitivity.csv")))
    client = _sweep_client(args)  # connects now: an unreachable scheduler fails before work
    try:
        _make_folder(out, "--out")
        store = _sweep_store(args.store or str(out / "sensitivity.store.csv"))
        _say(
            f"sensitivity sweep of the Sec. VIII experiments {_describe(client, args.workers)}; "
            f"rows stream to {store.path} (run again to resume)"
        )
        rows = sensitivity(
            client=client, workers=args.workers, store=store, progress=_show_progress(args)
        )
    finally:
        _close(client)
    write_sensitivity(rows, out / "sensitivity.csv")
    # the table from the CSV as written, so that both files show the same rounding
    table = sensitivity_markdown(read_sensitivity(out / "sensitivity.csv"))
    (out / "sensitivity.md").write_text(table + "\n", encoding="utf-8")
    _say(f"written {out / 'sensitivity.csv'} and {out / 'sensitivity.md'}")
    return _report_failed(rows)


def _report_failed(rows) -> int:
    """Exit status 1, with the errors, when a run of the sweep raised."""
    failed = [r for r in rows if r.get("status") == "failed"]
    for r in failed:
        print(f"fti-analysis: a run failed: {r.get('error')}", file=sys.stderr)
    return 1 if failed else 0


def _cmd_montecarlo(args: argparse.Namespace) -> int:
    from ._validation import as_count
    from .paper.experiments import EXPERIMENTS
    from .paper.montecarlo import FIELDS, montecarlo, montecarlo_figure, montecarlo_markdown
    from .sweep import parse_vary

    if args.experiment not in EXPERIMENTS:
        raise ValueError(
            f"EXPERIMENT must be one of {', '.join(EXPERIMENTS)}, got {args.experiment!r}"
        )
    n = as_count("--n", args.n, 1)
    seed = as_count("--seed", args.seed, 0)
    vary = {}
    for text in args.vary:
        field, dist = parse_vary(text, FIELDS)
        if field in vary:
            raise ValueError(f"--vary: {field!r} is given twice")
        vary[field] = dist
    _readme_file(args.readme, "montecarlo")
    _sweep_checks(args)
    out = _out_folder(args.out, "--out")
    stem = f"{args.experiment}_seed{seed}"  # a larger --n extends the same draws
    if out.is_dir():
        for suffix in (".md", ".png"):
            _out_file(str(out / f"{stem}{suffix}"), "--out")
    _default_store(out / f"{stem}.store.csv")
    _distinct(("--store", args.store), ("--out", str(out / f"{stem}.md")))
    client = _sweep_client(args)  # connects now: an unreachable scheduler fails before work
    try:
        _make_folder(out, "--out")
        store = _sweep_store(args.store or str(out / f"{stem}.store.csv"))
        _say(
            f"Monte Carlo of {args.experiment}: {n} runs {_describe(client, args.workers)}; "
            f"rows stream to {store.path} (run again to resume)"
        )
        res = montecarlo(
            args.experiment,
            vary,
            n,
            seed,
            client=client,
            workers=args.workers,
            store=store,
            progress=_show_progress(args),
        )
    finally:
        _close(client)
    table = montecarlo_markdown(res.rows, args.experiment, vary, seed)
    print(table)
    (out / f"{stem}.md").write_text(table + "\n", encoding="utf-8")
    from .paper.figures import DPI

    montecarlo_figure(res.rows).savefig(out / f"{stem}.png", dpi=DPI)  # as the figures
    _say(
        f"written {out / (stem + '.md')} and {out / (stem + '.png')} "
        f"({res.computed} runs computed, {res.reused} from the store)"
    )
    if args.readme:
        from .paper.claims import write_readme_table

        write_readme_table(args.readme, table, marker="montecarlo")
        _say(f"Monte Carlo table written to {args.readme}")
    return _report_failed(res.rows)


def _cmd_errata(args: argparse.Namespace) -> int:
    from .errata import errata_markdown

    _readme_file(args.readme, "errata")
    table = errata_markdown()
    print(table)
    if args.readme:
        from .paper.claims import write_readme_table

        write_readme_table(args.readme, table, marker="errata")
        print(f"errata table written to {args.readme}")
    return 0


def _cmd_seeds(args: argparse.Namespace) -> int:
    from ._validation import as_count
    from .paper.experiments import (
        SEEDS,
        read_sensitivity,
        seed_distribution,
        seeds_markdown,
        write_sensitivity,
    )

    seeds = tuple(range(as_count("--n", args.n, 1))) if args.n is not None else SEEDS
    _readme_file(args.readme, "seeds")
    _sweep_checks(args)
    folder = _out_folder(str(Path(args.out).parent), "--out")
    if folder.is_dir():
        _out_file(args.out, "--out")
    store_path = args.store or str(Path(args.out).with_suffix(".store.csv"))
    if args.store is None:
        _default_store(Path(store_path))
    _distinct(("--store", store_path), ("--out", args.out))
    client = _sweep_client(args)  # connects now: an unreachable scheduler fails before work
    try:
        _make_folder(folder, "--out")
        store = _sweep_store(store_path)
        _say(
            f"seed distribution of the Sec. VIII experiments: {len(seeds)} seeds each, "
            f"{_describe(client, args.workers)}; rows stream to {store.path}"
        )
        rows = seed_distribution(
            seeds=seeds,
            client=client,
            workers=args.workers,
            store=store,
            progress=_show_progress(args),
        )
    finally:
        _close(client)
    if _report_failed(rows):
        return 1
    out = Path(args.out)
    write_sensitivity(rows, out)
    _say(f"written {out}")
    table = seeds_markdown(read_sensitivity(out))  # as written, with the CSV's rounding
    print(table)
    if args.readme:
        from .paper.claims import write_readme_table

        write_readme_table(args.readme, table, marker="seeds")
        _say(f"seed table written to {args.readme}")
    return 0


# -- the parser -----------------------------------------------------------------------

_PROGRESS = (
    "progress bars go to stderr, only when it is a terminal (none in a pipe, a file or CI logs)"
)
_PROGRESS_SENTENCE = _PROGRESS[0].upper() + _PROGRESS[1:]

#: ``paper.figures.DPI``, for the figures' --help, which does not import matplotlib for
#: it (half a second on every command); tests/test_cli_rough_edges.py checks they agree.
_FIGURE_DPI = 150

#: ``stability.ZETA_OSCILLATORY``, the package's one threshold of "oscillatory", for the
#: --zeta-min defaults of design and export, which do not import scipy for it (half a
#: second on every command); tests/test_cli_rough_edges.py checks they agree.
_ZETA_OSCILLATORY = 0.2
_ZETA_DEFAULT = "(default: %(default)s, the package's threshold of 'oscillatory')"


def _loop_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--rate",
        type=float,
        default=None,
        metavar="HZ",
        help="controller rate 1/T [Hz]; lam/T must be a whole number (default: 1/lam, one "
        f"controller tick per adaptation period: {1 / LAM_PAPER:g} Hz at the default --lam "
        f"{LAM_PAPER:g} s)",
    )
    p.add_argument(
        "--sensor-cutoff",
        type=float,
        default=None,
        metavar="HZ",
        help="force sensor's low-pass cut-off frequency [Hz] (default: none, no filter)",
    )
    p.add_argument(
        "--sensor-delay",
        type=int,
        default=0,
        metavar="TICKS",
        help="force sensor's delay between sample and use [controller ticks], an integer "
        ">= 0 (default: 0)",
    )
    p.add_argument(
        "--update",
        default="literal",
        choices=("literal", "immediate"),
        help="when the force error enters Omega in the adaptive law (17): literal, the error "
        "of the previous update instant, as printed; immediate, the error at the update "
        "instant (default: literal)",
    )
    p.add_argument(
        "--inner",
        default="ideal",
        choices=("ideal", "tdc"),
        help="inner loop: ideal (the command realised exactly) or tdc, time-delay control (42) "
        "(default: ideal)",
    )
    p.add_argument(
        "--robot-mass",
        type=float,
        default=None,
        metavar="KG",
        help="with --inner tdc: the robot's effective inertia along the force axis at the pose "
        "[kg]",
    )
    p.add_argument(
        "--model-mass",
        type=float,
        default=None,
        metavar="KG",
        help="with --inner tdc: the controller's model of that inertia, the D-hat of (42) [kg] "
        "(default: --robot-mass)",
    )


def _approach_arguments(p: argparse.ArgumentParser, needs: str) -> None:
    p.add_argument(
        "--fd",
        type=float,
        default=None,
        metavar="N",
        help=f"with {needs}: the desired force f_d [N] the tool presses with after the "
        "impact, above --contact-threshold (default: 20, the paper's)",
    )
    p.add_argument(
        "--contact-threshold",
        type=float,
        default=None,
        metavar="N",
        help=f"with {needs}: the measured (filtered, delayed) force above which the "
        "controller is in contact, as ForceTrackingController decides it [N] (default: 1)",
    )


def _impedance_arguments(p: argparse.ArgumentParser, m: float, b: float, where: str) -> None:
    p.add_argument(
        "--m",
        type=float,
        default=m,
        help="target impedance inertia m of (41) in the force direction, not the robot's mass "
        f"[kg] (default: {m:g}, {where})",
    )
    p.add_argument(
        "--b",
        type=float,
        default=b,
        help=f"target impedance damping b of (41) [N s/m] (default: {b:g}, {where})",
    )
    p.add_argument(
        "--lam",
        type=float,
        default=LAM_PAPER,
        help="adaptation period lambda of (17): Omega is updated every lambda, the paper's "
        "sampling period [s] (default: %(default)s)",
    )


def _mc_fields() -> str:
    from .paper.montecarlo import FIELDS

    def unit(text: str) -> str:  # "(N/m)" at the end, not an equation's "(17)"
        return "" if re.search(r"\((?!\d+\))[^()]+\)$", text) else " (dimensionless)"

    return "; ".join(f"{k}: {v}{unit(v)}" for k, v in FIELDS.items())


def _readme_argument(
    p: argparse.ArgumentParser, marker: str, what: str = "replace the table"
) -> None:
    p.add_argument(
        "--readme",
        default=None,
        metavar="README",
        help=f"{what} between the {marker} markers of this README (it must have them)",
    )


def _cache_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--cache",
        default=None,
        metavar="DIR",
        help="keep the runs here between commands (default: $XDG_CACHE_HOME/fti-analysis or "
        "~/.cache/fti-analysis; a run is reused only by the same package code)",
    )
    p.add_argument("--no-cache", action="store_true", help="run everything afresh, keep nothing")


def _progress_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bar, even when stderr is a terminal (without this flag a bar is "
        "shown on stderr, and only when it is a terminal)",
    )


def _sweep_arguments(p: argparse.ArgumentParser, store_default: str) -> None:
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDR",
        help="a running Dask scheduler, e.g. tcp://host:8786 (default: "
        "$DASK_SCHEDULER_ADDRESS, else a local cluster)",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="processes of the local cluster [count] (default: one per CPU)",
    )
    p.add_argument("--serial", action="store_true", help="run in this process, without Dask")
    p.add_argument(
        "--store",
        default=None,
        metavar="PATH",
        help=f"CSV the finished runs stream to and resume from (default: {store_default})",
    )
    p.add_argument(
        "--connect-timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="how long to wait for --scheduler to answer [s] (default: %(default)s)",
    )
    _progress_argument(p)


def _export_parser(sub) -> None:
    """The ``export`` subcommand's parser."""
    p = sub.add_parser(
        "export",
        help="write the designed law as C99 and a ros2_control configuration, certified",
        description="Design the rate eta of the adaptive law (17) for the loop (or take "
        "--eta), certify it over the --ke range (eta below its certified bound, the loop "
        "stable on the range, the margins) and write into --out: fti_jung.h and fti_jung.c "
        "(the law (17)/(41) in C99: the contact detection, the update timing, the adaptation "
        "period; init refuses parameters outside the certificate), admittance_controller.yaml "
        "and fti_offset.h/.c (ros2_controllers' admittance controller with the smallest "
        "stiffness that gives it the damping b, and (17) as its wrench-reference offset, "
        "certified as that combination) and a README.md with the certificates.  Nothing is "
        "written on an error; an existing --out needs --force.  Takes a few seconds.",
    )
    p.add_argument("--m", type=float, required=True,
                   help="target impedance inertia m of (41) along the force axis [kg]")
    p.add_argument("--b", type=float, required=True,
                   help="target impedance damping b of (41) along the force axis [N s/m]")
    p.add_argument("--rate", type=float, required=True, metavar="HZ",
                   help="controller rate 1/T [Hz] (a whole number for ros2_control)")
    p.add_argument("--lam", type=float, default=None,
                   help="adaptation period lambda of (17), a whole multiple of 1/rate [s] "
                   "(default: 1/rate)")
    p.add_argument("--ke", required=True,
                   help="environment stiffness range to certify [N/m], LO:HI or a value")
    p.add_argument("--sensor-cutoff", type=float, default=None, metavar="HZ",
                   help="force sensor low-pass cut-off [Hz]; the admittance controller's "
                   "filter_coefficient realises it (default: none)")
    p.add_argument("--sensor-delay", type=int, default=0, metavar="TICKS",
                   help="force reading delay [controller ticks], an integer >= 0 (default: 0)")
    p.add_argument("--update", default="literal", choices=("literal", "immediate"),
                   help="the timing of (17) (default: literal)")
    p.add_argument("--eta", type=float, default=None,
                   help="the rate of (17) [dimensionless], below its certified bound "
                   "(default: designed with --zeta-min)")
    p.add_argument("--zeta-min", type=float, default=_ZETA_OSCILLATORY, metavar="ZETA",
                   help="least damping ratio of every pole over the range for the designed "
                   f"eta, 0 < zeta-min < 1 [dimensionless] {_ZETA_DEFAULT}")
    p.add_argument("--contact-threshold", type=float, default=1.0, metavar="N",
                   help="contact while the measured force exceeds it [N] (default: 1)")
    p.add_argument("--axis", type=int, default=2, metavar="N",
                   help="the admittance controller's force axis [integer] 0..5 (x, y, z, rx, "
                   "ry, rz; default: %(default)s, z)")
    p.add_argument("--no-ros2", action="store_true",
                   help="write the C law and the README only")
    p.add_argument("--out", required=True, metavar="DIR", help="the folder to write")
    p.add_argument("--force", action="store_true", help="replace an existing --out")
    p.set_defaults(func=_cmd_export)


def _identify_parser(sub) -> None:
    """The ``identify`` subcommand's parser."""
    p = sub.add_parser(
        "identify",
        help="identify the contact (k_e, the surface, the sensor) from a CSV log or a ROS 2 bag",
        description="Read a log of one contact (a CSV file, or a ROS 2 bag with a "
        "WrenchStamped and a PoseStamped topic), find the contact, fit a Kelvin-Voigt and a "
        "Hunt-Crossley contact through the force sensor's first-order low-pass and delay "
        "(fti_analysis.identify.identify) and print the model the data support, its "
        "parameters with their intervals, the surface, the force bias removed, the sensor's "
        "cut-off and delay, the contact segments, the notes, and the design inputs: the "
        "stiffness range and a design command line to paste.  Takes about a second.",
    )
    p.add_argument("log", metavar="LOG",
                   help="the log: a CSV file (a header row; the columns t [s], f [N, > 0 "
                   "pressing], x [m, into the wall], and optionally xd [m/s]) or a ROS 2 bag "
                   "(its folder, or its .db3 or .mcap file)")
    p.add_argument("--format", choices=("bag", "csv"), default=None,
                   help="the log's format (default: from LOG: a folder, .db3 or .mcap is a "
                   "bag, .csv a CSV file)")
    p.add_argument("--wrench-topic", default=None, metavar="TOPIC",
                   help=f"a bag's geometry_msgs/msg/WrenchStamped topic (default: "
                   f"{_WRENCH_TOPIC})")
    p.add_argument("--pose-topic", default=None, metavar="TOPIC",
                   help=f"a bag's geometry_msgs/msg/PoseStamped topic of the tool (default: "
                   f"{_POSE_TOPIC})")
    p.add_argument("--axis", default=None, metavar="AXIS",
                   help="the pressing direction, into the wall: x, y, z, -x, -y or -z (a "
                   "negative one written --axis=-z); a bag's position and force are taken "
                   "along it (default: z); a CSV's columns are along it already, and a "
                   "negative axis negates every one but t")
    p.add_argument("--sign", default=None, metavar="SIGN",
                   help="-1 or 1, a factor on the force: a bag's default -1 takes the sensor's "
                   "reading for the wall's reaction (pointing out of it while pressing); a "
                   "CSV's default 1 takes its force for the pressing force")
    p.add_argument("--columns", default=None, metavar="MAP",
                   help="a CSV's column for each log column, e.g. t=time,f=force,x=pos "
                   "(the keys t, f, x, xd, x_cmd, u; default: the log's own names)")
    p.add_argument("--confidence", type=float, default=0.95, metavar="LEVEL",
                   help="the level of the intervals and of the model choice, in (0, 1) "
                   "[dimensionless] (default: %(default)s)")
    p.add_argument("--max-delay", type=int, default=10, metavar="TICKS",
                   help="the largest sensor delay tried, in the log's ticks [integer] 0 ... "
                   "64 (default: %(default)s)")
    p.add_argument("--no-sensor", action="store_true",
                   help="fit no sensor: take the measured force for the contact's")
    p.add_argument("--json", action="store_true",
                   help='print the estimate as one JSON object (numbers to 10 significant '
                   'digits; null where absent, infinities as "inf")')
    p.set_defaults(func=_cmd_identify)


def _check_admittance_parser(sub) -> None:
    """The ``check-admittance`` subcommand's parser."""
    p = sub.add_parser(
        "check-admittance",
        help="check a ros2_controllers admittance controller's parameter file on one axis",
        description="Read a ros2_controllers admittance_controller parameter file (ROS 2 "
        "ros__parameters YAML, checked against the controller's parameter definition), "
        "take its admittance on one selected axis (the stock controller, the desired force "
        "as its wrench reference) and print the exact sampled loop's stiffness limit, "
        "whether the --ke range is stable, the delay margin at the range's least stable "
        "stiffness and the step response (overshoot, settling, steady error) at the range's "
        "ends and geometric mid; with stiffness 0 on the axis, the S = 0 warning: no "
        "damping whatever damping_ratio says, and the smallest stiffness that would damp "
        "the contact mode critically at the stiffest wall.  Exit status 0 when the range is "
        "stable, 1 when it is not.  Takes about a second.",
    )
    p.add_argument("params", metavar="PARAMS.yaml", help="the controller's parameter file")
    p.add_argument(
        "--rate",
        type=float,
        required=True,
        metavar="HZ",
        help="the controller's update rate 1/T [Hz] (the controller manager's update_rate)",
    )
    p.add_argument(
        "--ke",
        required=True,
        help="environment stiffness k_e [N/m] along the axis, a value or an interval LO:HI",
    )
    p.add_argument(
        "--axis",
        type=int,
        default=2,
        metavar="N",
        help="the axis [integer] 0..5: x, y, z, rx, ry, rz of the control frame "
        "(default: %(default)s, z)",
    )
    p.add_argument(
        "--node",
        default=None,
        metavar="NAME",
        help="the node whose ros__parameters to read, where the file has several",
    )
    p.add_argument(
        "--sensor-cutoff",
        type=float,
        default=None,
        metavar="HZ",
        help="a force sensor low-pass cut-off before the controller's own smoothing [Hz] "
        "(default: none)",
    )
    p.add_argument(
        "--sensor-delay",
        type=int,
        default=0,
        metavar="TICKS",
        help="the force reading's delay [controller ticks], an integer >= 0 (default: 0)",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help='print the numbers as JSON (to 10 significant digits; infinities as "inf")',
    )
    p.set_defaults(func=_cmd_check_admittance)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``fti-analysis`` with all subcommands."""
    parser = argparse.ArgumentParser(
        prog="fti-analysis",
        description=(
            "Analysis toolkit for the force-tracking impedance controller of "
            "Jung, Hsia & Bonitz (IEEE TCST 2004)."
        ),
        epilog=(
            "Every command checks all its arguments and output paths before it simulates or "
            "writes anything: a bad one is 'fti-analysis: error: ...' on stderr with exit "
            f"status 2.  The long commands (figures, claims, seeds, sensitivity, montecarlo) "
            f"show progress; {_PROGRESS}.  'fti-analysis COMMAND --help' for each."
        ),
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "bounds",
        help="print the Taylor bound (32) and the exact bounds on eta, for the loop as implemented",
        description="The Taylor bound (32) on the update rate eta of (17), beside the exact "
        "bounds without the Taylor step: of the sampled impedance (16), and of the digital "
        "loop as implemented (rate, sensor, inner loop).  Takes about a second.",
    )
    _impedance_arguments(p, M_SIM, _FIG3.b, "Fig. 3")
    p.add_argument(
        "--ke",
        default=f"{min(_FIG3.ke):g}:{max(_FIG3.ke):g}",
        help="environment stiffness k_e [N/m], a value or an interval LO:HI "
        "(default: %(default)s, Fig. 3's schedule (50))",
    )
    _loop_arguments(p)
    p.add_argument(
        "--paper", action="store_true", help="also list the bounds for every paper design point"
    )
    p.add_argument(
        "--eta",
        type=float,
        default=None,
        metavar="ETA",
        help="the update rate eta of (17) you mean to use [dimensionless], >= 0: also say "
        "whether the loop as implemented is stable at it and print its approach speed limit, "
        "the largest speed at which the tool can meet the wall without losing contact after "
        "the impact, over the --ke range (ForceLoop.approach_speed_limit: the exact one-axis "
        "loop on a wall that can only push, the free approach at K = 0 along the axis, the "
        "impact at mid adaptation period, the return at f_d/b; 9 stiffnesses scanned on a "
        "range, the least refined).  A second or two more (default: none, no approach)",
    )
    _approach_arguments(p, "--eta")
    p.set_defaults(func=_cmd_bounds)

    p = sub.add_parser(
        "design",
        help="a certified eta/b design of the loop as implemented, over a stiffness range",
        description="The update rate eta and the damping range certified stable over a "
        "stiffness interval for the loop as implemented, the exact bound eta* beside the "
        "Taylor bound (32).  Exit status 0 when an eta keeps every pole's damping >= "
        "--zeta-min over the interval; 1 when none does (the design is infeasible): then "
        "no eta is recommended, stderr says why and the report gives what would make it "
        "feasible, each searched alone: the smallest larger b, faster rate (T and lam "
        "together) and faster sensor cut-off.  With --approach-speed the design must also "
        "keep contact through the impact at that speed (its approach speed limit above it); "
        "with --b-range (--m-range) the target impedance is searched too.  Takes about a "
        "second, a few when infeasible or with --approach-speed, more with both (the "
        "remedies are searched for contact too).",
    )
    _impedance_arguments(p, M_EXPERIMENT, B_EXPERIMENT_Z, "Sec. VIII")
    p.add_argument(
        "--ke",
        default=f"{KE_EXPERIMENT[0]:g}:{KE_EXPERIMENT[1]:g}",
        help="environment stiffness k_e [N/m], an interval LO:HI or a value "
        "(default: %(default)s, assumed for Sec. VIII)",
    )
    _loop_arguments(p)
    p.add_argument(
        "--zeta-min",
        type=float,
        default=_ZETA_OSCILLATORY,
        metavar="ZETA",
        help="least damping ratio zeta that every pole must keep at the recommended eta, "
        f"0 < zeta-min < 1 [dimensionless] {_ZETA_DEFAULT}",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print the design as JSON (numbers to 10 significant digits: the bounds are "
        "accurate to 1e-9, and the digits past it change with the BLAS kernel)",
    )
    p.add_argument(
        "--approach-speed",
        type=float,
        default=None,
        metavar="V",
        help="the speed at which the tool meets the wall [m/s], > 0: the recommended eta must "
        "keep contact through the impact at it (ForceLoop.approach_speed_limit over the --ke "
        "range: the exact one-axis loop on a wall that can only push, the free approach at "
        "K = 0 along the axis, the impact at mid adaptation period, the return at f_d/b); "
        "the design prints its speed limit, or, infeasible, the remedies with a slower "
        "approach among them (default: none, the impact not checked)",
    )
    _approach_arguments(p, "--approach-speed")
    p.add_argument(
        "--b-range",
        default=None,
        metavar="LO:HI",
        help="search the target damping b of (41) too, on 7 log-spaced values in LO:HI "
        "[N s/m]: the feasible design of the grid with the fastest worst-case decay (contact "
        "kept at --approach-speed) is printed, with the b chosen (ForceLoop.design's "
        "b_range) (default: none, --b only)",
    )
    p.add_argument(
        "--m-range",
        default=None,
        metavar="LO:HI",
        help="search the target inertia m of (41) too, on 5 log-spaced values in LO:HI [kg] "
        "(with --b-range: every pair; default: none, --m only)",
    )
    p.set_defaults(func=_cmd_design)

    p = sub.add_parser(
        "figures",
        help="simulate and write the paper's Figs. 1-17 as PNG, SVG or PDF (one line per figure)",
        description="Simulate the runs the figures need (or read them from the cache) and "
        "write each figure as NAME.png (or .svg, .pdf: --format): about 20 s for all of "
        "them on 2 cores.  One line per run and per figure on stdout; " + _PROGRESS + ".",
    )
    p.add_argument("names", nargs="*", metavar="NAME", help="fig1 ... fig17 (default: all)")
    p.add_argument("--out", default="figures", help="output folder (default: figures/)")
    p.add_argument(
        "--format",
        default="png",
        choices=("png", "svg", "pdf"),
        help=f"file format: png at {_FIGURE_DPI} dots per inch, or svg or pdf (vector "
        "graphics) (default: %(default)s)",
    )
    _readme_argument(p, "gallery", "also write the gallery")
    _cache_arguments(p)
    _progress_argument(p)
    p.set_defaults(func=_cmd_figures)

    p = sub.add_parser(
        "claims",
        help="check the paper's claims on the simulated numbers; one row per claim",
        description="Check each claim of the paper on the simulated runs (about a minute "
        "without the cache) and print one row per claim: its number and figure, "
        "reproduced yes or no, the paper's claim, the measured numbers and, when not "
        "reproduced, why; then a one-line summary.  --markdown prints the full table "
        "instead (the one --out and --readme write).  " + _PROGRESS_SENTENCE + ".",
    )
    p.add_argument(
        "--markdown",
        action="store_true",
        help="print the markdown table (as --out and --readme write it) instead of the rows",
    )
    p.add_argument(
        "--out",
        default=None,
        metavar="FILE",
        help="also write the markdown table to this file (figures/claims.md)",
    )
    _readme_argument(p, "claims")
    p.add_argument(
        "--summary",
        default=None,
        metavar="README",
        help="replace the one-line summary between the claims-summary markers of this README "
        "(it must have them)",
    )
    p.add_argument(
        "--seeds",
        default=None,
        metavar="CSV",
        help="seed distribution of the experiments (a CSV of fti-analysis seeds; default: "
        "figures/seeds.csv, computed when that file is missing)",
    )
    p.add_argument(
        "--json",
        default=None,
        metavar="FILE",
        help="also write the claims as JSON to this file (figures/claims.json)",
    )
    _cache_arguments(p)
    _progress_argument(p)
    p.set_defaults(func=_cmd_claims)

    p = sub.add_parser(
        "errata",
        help="print the errata of Eqs. (17)-(33) as a markdown table",
        description="Compare each equation (17)-(33) as the paper prints it with the "
        "derivation redone in sympy (fti_analysis.derivation) and print a markdown table "
        "with one row per mismatch: the equation, the kind of error, whether it is a typo "
        "only (a misprint whose intended reading the paper's later equations use) and what "
        "is wrong.  Every row is recomputed on each call.  Takes a few seconds.",
    )
    _readme_argument(p, "errata")
    p.set_defaults(func=_cmd_errata)

    p = sub.add_parser(
        "seeds",
        help="run the Sec. VIII experiments over sensor-noise seeds (the claims' distribution)",
        description="Run both simulated Sec. VIII experiments once per sensor-noise seed "
        "(minutes; the rows stream to the store, run again to resume) and write the CSV "
        "the claims are decided on.  " + _PROGRESS_SENTENCE + ".",
    )
    p.add_argument(
        "--out", default="figures/seeds.csv", help="CSV file to write (default: %(default)s)"
    )
    p.add_argument(
        "--n", type=int, default=None, help="number of seeds, 0 .. n-1 [count] (default: 20)"
    )
    _readme_argument(p, "seeds")
    _sweep_arguments(p, "OUT with .store.csv for .csv")
    p.set_defaults(func=_cmd_seeds)

    p = sub.add_parser(
        "sensitivity",
        help="sweep the assumptions of the simulated Sec. VIII experiments (Figs. 15, 17)",
        description="Sweep the assumptions of the simulated Sec. VIII experiments (46 runs, "
        "minutes; the rows stream to the store, run again to resume) and write "
        "OUT/sensitivity.csv and OUT/sensitivity.md.  " + _PROGRESS_SENTENCE + ".",
    )
    p.add_argument("--out", default="figures", help="output folder (default: figures/)")
    _sweep_arguments(p, "OUT/sensitivity.store.csv")
    p.set_defaults(func=_cmd_sensitivity)

    p = sub.add_parser(
        "montecarlo",
        help="Monte Carlo of a Sec. VIII experiment under uncertain parameters, on Dask",
        description=(
            "Run EXPERIMENT --n times with the --vary parameters drawn at random (and a "
            "sensor-noise seed each), then write the distribution table (median and "
            "5-95 % range of the overshoot, settling time and traverse band; the shares "
            "of runs settled, unstable by the one-axis design bound, diverged, failed) "
            "and a histogram figure.  Fields, in their units: "
            + _mc_fields()
            + ".  Distributions: uniform:LO:HI, loguniform:LO:HI, normal:MEAN:STD (in the "
            "field's unit), lognormal:MEDIAN:SIGMA (MEDIAN in the field's unit, SIGMA of its "
            "logarithm, dimensionless).  " + _PROGRESS_SENTENCE + "."
        ),
    )
    p.add_argument("experiment", metavar="EXPERIMENT", help="exp_flat or exp_curved")
    p.add_argument(
        "--n", type=int, default=200, help="number of runs [count] (default: %(default)s)"
    )
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        help="seed of the random draws [integer] >= 0 (default: %(default)s)",
    )
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="FIELD=KIND:A:B",
        help="an uncertain parameter, A and B in the field's unit (above), e.g. "
        "ke=lognormal:1e5:0.5 (median 1e5 [N/m], sigma 0.5 [dimensionless]) or "
        "friction=uniform:0.5:2 (x the toolbox's friction); repeat for more",
    )
    p.add_argument("--out", default="montecarlo", help="output folder (default: %(default)s/)")
    _readme_argument(p, "montecarlo")
    _sweep_arguments(p, "OUT/EXPERIMENT_seedS.store.csv")
    p.set_defaults(func=_cmd_montecarlo)

    _check_admittance_parser(sub)
    _export_parser(sub)
    _identify_parser(sub)

    return parser


#: The exit status when stdout's reader goes away (``fti-analysis ... | head``): 128 +
#: SIGPIPE (13), what a shell reports for a C tool that SIGPIPE ends (``yes | head``),
#: so that ``set -o pipefail`` sees a cut-short command as it does any other, while
#: nothing is printed.  Returned rather than dying of the signal itself, so that
#: :func:`main` called from Python never kills its caller.
_EXIT_BROKEN_PIPE = 128 + 13


def _flush_stdout() -> None:
    """Write out stdout's buffered lines now, where a closed pipe is caught (at the
    interpreter's exit it would print "Exception ignored ... BrokenPipeError")."""
    if sys.stdout is not None:
        sys.stdout.flush()


def _stdout_closed() -> bool:
    """Whether stdout is a pipe (or socket) whose reader has gone.

    A BrokenPipeError in a command is stdout's in practice; this tells it from one of
    another pipe, which stays an error.  Linux's ``poll`` reports POLLERR on a pipe's
    write end once no reader is left; where ``poll`` is missing, stdout is assumed.
    """
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # an in-memory stdout: never a pipe
        return False
    try:
        import select

        poller = select.poll()
    except (ImportError, AttributeError):  # pragma: no cover - Windows
        return True
    poller.register(fd, select.POLLOUT)
    return any(ev & (select.POLLERR | select.POLLHUP) for _, ev in poller.poll(0))


def _quiet_exit_on_closed_stdout() -> int:
    """End the command quietly after stdout's reader left: point stdout at the null
    device (Python's exit would flush the rest into the closed pipe and complain),
    return :data:`_EXIT_BROKEN_PIPE`."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (AttributeError, OSError, ValueError):  # pragma: no cover - nothing to redirect
        pass
    return _EXIT_BROKEN_PIPE


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status.

    0 on success, 1 where a command's check fails (an infeasible design, an unstable
    range, failed runs), 2 for bad input or a file system failure, 130 on Ctrl-C, and
    :data:`_EXIT_BROKEN_PIPE` (141), silently, when stdout's reader goes away.
    """
    try:
        parser = build_parser()
        try:
            args = parser.parse_args(argv)
        finally:  # --help and --version print, then exit: their text too
            _flush_stdout()
        status = _run(args)
        _flush_stdout()
        return status
    except BrokenPipeError:
        if not _stdout_closed():
            raise
        return _quiet_exit_on_closed_stdout()


def _run(args: argparse.Namespace) -> int:
    """The parsed command, its errors as ``fti-analysis: error: ...`` and status 2."""
    try:
        return args.func(args)
    except (ValueError, TypeError) as exc:
        print(f"fti-analysis: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError as exc:
        if _stdout_closed():
            raise  # main ends quietly
        print(f"fti-analysis: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a file system failure past the checks: no traceback either
        print(f"fti-analysis: error: {exc}", file=sys.stderr)
        return 2
    except ImportError as exc:  # an optional part not installed (the dask extra)
        print(f"fti-analysis: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        if args.command in ("seeds", "sensitivity", "montecarlo"):
            kept = "; finished runs are kept in the store (run again to resume)"
        elif args.command in ("figures", "claims") and not args.no_cache:
            kept = "; finished runs are kept in the cache"
        else:
            kept = ""
        print(f"fti-analysis: interrupted{kept}", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
