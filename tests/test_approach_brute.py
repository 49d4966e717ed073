"""ForceLoop.approach_response against a brute-force reference written from its spec alone.

``reference``: the hybrid (unilateral-contact) loop integrated in continuous time with
scipy's DOP853 (rtol 1e-12, steps of at most T/16) over each controller tick, with an
event on p = 0 that switches the right-hand side between contact and free space at the
located crossing and restarts the integration there in the new mode; the controller runs
tick by tick in plain Python (the delay line a list, Eq. (17) with an explicit stored
error).  Events on v = 0 give the extrema of p: the peaks of the contact force, a check
that no pair of crossings was stepped over (an extremum of p on the wrong side of the wall
for the mode: the piece is integrated again with a finer step), and the grazes (an
extremum within GRAZE_TOL of the wall) after which the trajectory is ill-conditioned.

What a reference cannot decide is not compared, and is counted: after a graze, after a
reading within FLAG_TOL of the contact threshold, and after the time at which a second
run of the reference (rtol 1e-11, steps of T/4) parts from the first by a tenth of a
tolerance (repeated bounces amplify any rounding, by about 10 per bounce in some unstable
loops: there the hybrid trajectory is chaotic and only its start is defined to 1e-9).

The cases: 32 random loops and approaches (``random_cases``: 15 of them lose contact; one,
random25, bounces chaotically and is compared up to 0.5 s of its 0.94 s), two of them again
with a ``return_speed``, and one that diverges (time-delay control with m_hat > 2 m_r).

Measured against approach_response at commit 801ec83: the impact and the contact losses
within 2e-11 s, the peak force within 3e-9 relative, the traces within 3e-8 of
max(fd, peak) and 3e-10 m, the time off the wall within 1.3e-10 s; the larger of these in
bouncing unstable loops where the two reference runs differ by as much (1e-14 elsewhere).

``quadratic_reference``: for the ideal inner loop without a filter the tip's motion over a
tick is the quadratic p_k + v_k t + V_k t^2/2, so the ticks, the crossings (its roots) and
the peaks (its vertices) follow exactly, in floats or in rationals; it checks the ODE
reference and gives the hand-checkable case its exact numbers.
"""

from __future__ import annotations

import math
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fti_analysis.design import ForceLoop, Sensor

RTOL = 1e-12
#: ticks are split into steps of at most T / FINE
FINE = 16
#: the second run that measures how well the first one determines the trajectory
CHECK_RTOL, CHECK_FINE = 1e-11, 4
#: an extremum of p this close to the wall (m) makes the hybrid trajectory ill-conditioned
GRAZE_TOL = 1e-10
#: a reading this close to the contact threshold (N) makes the contact flag ill-conditioned
FLAG_TOL = 1e-9

TOL_EVENT = 1e-9  # s: the impact and the contact losses
TOL_PEAK = 1e-6  # relative
TOL_TRACE = 1e-6  # force and measured force, of max(fd, peak)
TOL_POSITION = 1e-9  # m
TOL_OFF = 1e-8  # s: the time off the wall


@dataclass
class Reference:
    t: np.ndarray
    force: np.ndarray
    measured: np.ndarray
    position: np.ndarray
    contact: np.ndarray
    raw: np.ndarray  # the signed quantity behind each reading: s, or ke p without a filter
    flag_sure: np.ndarray  # the contact flag is determined (its reading not at the threshold)
    impact_time: float | None
    contact_loss_times: list
    recontact_times: list
    peak_force: float
    t_end: float
    diverged: bool
    time_off_wall: float
    outcome: str
    settling_time: float
    #: from this time on the reference does not determine the trajectory (inf: never)
    ambiguous_from: float = math.inf
    ambiguous_why: str = ""
    off_intervals: list = field(default_factory=list)
    steps: int = 0
    seconds: float = 0.0

    @property
    def contact_losses(self) -> int:
        return len(self.contact_loss_times)


def _rhs(contact: bool, u: float, ke: float, tau_f: float | None, tdc: bool, mr: float):
    """The plant in one mode with the tick's held command u (V, or tau for tdc): the mode
    picks the contact force, no max() inside the integrator."""
    if tau_f is None:
        if not tdc:
            return lambda t, y: np.array([y[1], u])
        if contact:
            return lambda t, y: np.array([y[1], (u - ke * y[0]) / mr])
        return lambda t, y: np.array([y[1], u / mr])
    if not tdc:
        if contact:
            return lambda t, y: np.array([y[1], u, (ke * y[0] - y[2]) / tau_f])
        return lambda t, y: np.array([y[1], u, -y[2] / tau_f])
    if contact:
        return lambda t, y: np.array([y[1], (u - ke * y[0]) / mr, (ke * y[0] - y[2]) / tau_f])
    return lambda t, y: np.array([y[1], u / mr, -y[2] / tau_f])


def reference(
    loop: ForceLoop,
    eta: float,
    ke: float,
    *,
    speed: float,
    fd: float = 20.0,
    duration: float,
    contact_threshold: float = 1.0,
    phase: float = 0.5,
    return_speed: float | None = None,
    fine: int = FINE,
    rtol: float = RTOL,
) -> Reference:
    """The hybrid loop of the spec, integrated with a fine step and event location."""
    start = time.process_time()
    m, b, T, N, lam = loop.m, loop.b, loop.T, loop.N, loop.lam
    tau_f = None if loop.sensor.cutoff_hz is None else loop.sensor.tau
    d = loop.sensor.delay_samples
    tdc = loop.inner == "tdc"
    mr = loop.robot_mass if tdc else 1.0
    mh = loop.model_mass if tdc else 1.0
    rs = fd / b if return_speed is None else return_speed
    K = math.ceil(duration / T)
    n = 2 if tau_f is None else 3
    p_scale = max(speed * lam, fd / ke)
    atol = np.array([1e-15 * p_scale, 1e-15 * max(speed, fd / b), 1e-15 * fd][:n])

    y = np.zeros(n)
    y[0] = -speed * phase * lam
    y[1] = speed
    contact = y[0] > 0 or (y[0] == 0 and y[1] > 0)
    impact = 0.0 if contact else None
    losses: list[float] = []
    recontacts: list[float] = []
    peak = 0.0
    omega = e_prev = tau_prev = 0.0
    v_prev = speed
    touched = False
    raws: list[float] = []
    decays: list[bool] = []
    sure: list[bool] = []
    out_f, out_meas, out_p, out_c = [], [], [], []
    amb = [math.inf, ""]
    diverged = False
    t_end = K * T
    steps = 0
    last_cross = -math.inf

    def ambiguous(t, why):
        if t < amb[0]:
            amb[:] = [t, why]

    def ev_p(t, y):
        return y[0]

    def ev_v(t, y):
        return y[1]

    ev_p.terminal = True
    ev_v.terminal = False
    ev_v.direction = 0.0

    for k in range(K + 1):
        tk = k * T
        p, v = float(y[0]), float(y[1])
        fe = ke * p if p > 0 else 0.0
        raws.append(float(y[2]) if tau_f is not None else ke * p)
        out_f.append(fe)
        out_p.append(p)
        if contact:
            peak = max(peak, fe)
        # a filter's reading is determined to its relative rounding where it is 0 until
        # the impact or decays off the wall (s' = -s/tau): that it is above 0 is sure
        decays.append(
            tau_f is not None and not contact and (y[2] > 1e-290 or (impact is None and y[2] == 0))
        )
        # 1. the reading of d ticks ago, 2. the flag
        j = k - d
        if j >= 0:
            f_k = out_f[j] if tau_f is None else raws[j]
            near = abs(raws[j] - contact_threshold) <= FLAG_TOL
            if near and contact_threshold == 0.0 and decays[j]:
                near = False
            sure.append(not near)
            if near:
                ambiguous(tk, f"reading {raws[j]!r} at the threshold, tick {k}")
        else:
            f_k = 0.0
            sure.append(True)
        c_k = f_k > contact_threshold
        out_meas.append(f_k)
        out_c.append(c_k)
        if abs(fe) > 1e6 * fd:
            diverged = True
            t_end = tk
            break
        if k == K:
            break
        if c_k:
            touched = True
        vr = (rs if touched else speed) - fd / b
        # 3. the update of Omega
        if k % N == 0:
            if loop.update == "literal":
                if c_k and eta > 0:
                    omega += eta * e_prev / b
                e_prev = fd - f_k
            elif c_k:
                omega += eta * (fd - f_k) / b
        # 4. the command
        if c_k:
            V = (fd - f_k + b * (omega - v)) / m
        else:
            V = (fd + b * (vr - v)) / m
        # 5. the inner loop
        if tdc:
            u = tau_prev + mh * (V - (v - v_prev) / T)
            tau_prev, v_prev = u, v
        else:
            u = V
        # the plant over [tk, tk + T], piece by piece
        t0, t1 = tk, (k + 1) * T
        while t1 - t0 > 1e-15 * T:
            max_step = T / fine
            for _attempt in range(5):
                ev_p.direction = -1.0 if contact else 1.0
                sol = solve_ivp(
                    _rhs(contact, u, ke, tau_f, tdc, mr),
                    (t0, t1),
                    y,
                    method="DOP853",
                    rtol=rtol,
                    atol=atol,
                    max_step=max_step,
                    first_step=min(max_step, t1 - t0),
                    events=(ev_p, ev_v),
                )
                assert sol.status in (0, 1), sol.message
                # an extremum on the wrong side of the wall: two crossings stepped over
                if not any((pv[0] < 0) == contact for pv in sol.y_events[1]):
                    break
                max_step /= 16
            else:
                raise AssertionError(f"crossings stepped over at t = {t0!r}")
            steps += sol.t.size - 1
            for te, ye in zip(sol.t_events[1], sol.y_events[1], strict=True):
                if abs(ye[0]) < GRAZE_TOL:
                    ambiguous(te, f"graze: p = {ye[0]:.3g} m at t = {te!r}")
                if contact:
                    peak = max(peak, ke * ye[0])
            if contact:
                peak = max(peak, ke * float(np.max(sol.y[0])))
            if sol.status == 1:  # a crossing: switch the mode there
                te = float(sol.t_events[0][0])
                y = np.array(sol.y_events[0][0], dtype=float)
                y[0] = 0.0
                if te - last_cross < 1e-7:
                    ambiguous(last_cross, f"graze: crossings at {last_cross!r} and {te!r}")
                last_cross = te
                if contact:
                    losses.append(te)
                elif impact is None:
                    impact = te
                else:
                    recontacts.append(te)
                contact = not contact
                t0 = te
            else:
                y = sol.y[:, -1].copy()
                t0 = t1

    t = np.arange(len(out_f)) * T
    force = np.array(out_f)
    position = np.array(out_p)
    losses = [x for x in losses if x <= t_end]
    off = []  # the off-wall intervals after the impact, up to the end
    if impact is not None:
        ons = [impact, *recontacts]
        for i, tl in enumerate(losses):
            off.append((tl, min(ons[i + 1] if i + 1 < len(ons) else math.inf, t_end)))
    if diverged:
        outcome = "diverges"
    elif any(b_ > 0.75 * t_end for _, b_ in off):
        outcome = "bounces"
    else:
        outcome = "settles"
    settling = math.inf
    if impact is not None:
        good = (position > 0) & (np.abs(force - fd) <= 0.02 * fd)
        if good[-1]:
            bad = np.nonzero(~good)[0]
            settling = float(t[int(bad[-1]) + 1 if bad.size else 0]) - impact
    return Reference(
        t=t,
        force=force,
        measured=np.array(out_meas),
        position=position,
        contact=np.array(out_c, dtype=bool),
        raw=np.array(raws),
        flag_sure=np.array(sure, dtype=bool),
        impact_time=impact,
        contact_loss_times=losses,
        recontact_times=recontacts,
        peak_force=peak,
        t_end=t_end,
        diverged=diverged,
        time_off_wall=sum(b_ - a_ for a_, b_ in off),
        outcome=outcome,
        settling_time=settling,
        ambiguous_from=amb[0],
        ambiguous_why=amb[1],
        off_intervals=off,
        steps=steps,
        seconds=time.process_time() - start,
    )


def quadratic_reference(
    loop, eta, ke, *, speed, fd, duration, contact_threshold, phase, return_speed=None, num=float
):
    """The ideal inner loop without a filter, exactly: over each tick p is the quadratic
    p_k + v_k t + V_k t^2/2.  ``num``: float or Fraction (then the ticks and the peak are
    exact rationals of the binary inputs; the crossing times are rounded)."""
    assert loop.inner == "ideal" and loop.sensor.cutoff_hz is None
    m, b, T, lam, ke, fd, speed = (
        num(x) for x in (loop.m, loop.b, loop.T, loop.lam, ke, fd, speed)
    )
    eta, thr = num(eta), num(contact_threshold)
    rs = fd / b if return_speed is None else num(return_speed)
    d, N = loop.sensor.delay_samples, loop.N
    K = math.ceil(float(duration) / float(T))
    p, v = -speed * num(phase) * lam, speed
    omega = e_prev = num(0)
    touched = False
    forces, positions, measured, flags, crossings = [], [], [], [], []
    peak = num(0)
    for k in range(K + 1):
        fe = ke * p if p > 0 else num(0)
        forces.append(fe)
        positions.append(p)
        peak = max(peak, fe)
        f_k = forces[k - d] if k >= d else num(0)
        c_k = f_k > thr
        measured.append(f_k)
        flags.append(c_k)
        if k == K:
            break
        touched = touched or c_k
        vr = (rs if touched else speed) - fd / b
        if k % N == 0:
            if loop.update == "literal":
                if c_k and eta > 0:
                    omega += eta * e_prev / b
                e_prev = fd - f_k
            elif c_k:
                omega += eta * (fd - f_k) / b
        V = (fd - f_k + b * (omega - v)) / m if c_k else (fd + b * (vr - v)) / m
        # the roots of p + v t + V t^2/2 in (0, T]: crossings where p changes sign
        roots = []
        if V == 0:
            if v != 0 and 0 < -p / v <= T:
                roots.append(float(-p / v))
        else:
            disc = v * v - 2 * V * p
            if disc > 0:
                sq = math.sqrt(disc) if num is float else Fraction(math.sqrt(float(disc)))
                q = -(v + (sq if v >= 0 else -sq)) / 2
                for r in ((q / (V / 2)) if q != 0 else None, (p / q) if q != 0 else None):
                    if r is not None and 0 < r <= T:
                        roots.append(float(r))
            vertex = -v / V
            if V < 0 and 0 < vertex < T:
                peak = max(peak, ke * (p - v * v / (2 * V)))
        for r in sorted(roots):
            tc = k * float(T) + r
            vel = float(v) + float(V) * r
            crossings.append((tc, vel > 0))
        p, v = p + v * T + V * T * T / 2, v + V * T
    return dict(
        force=forces,
        position=positions,
        measured=measured,
        contact=flags,
        crossings=crossings,
        peak=peak,
    )


# ---------------------------------------------------------------------- the cases
SEED = 20261224
N_CASES = 32


def random_cases(n: int = N_CASES, seed: int = SEED) -> list[dict]:
    """m in [1, 300] kg, b/m in [5, 100] 1/s, 200 Hz .. 2 kHz, N in {1, 2, 5}, both update
    timings, both inner loops (tdc: m_r in [0.5, 3] m, m_hat in [0.7, 1.3] m_r), no filter
    (a third) or 20 .. 200 Hz, a delay of 0 .. 2 ticks, ke in [1e3, 1e6] N/m, fd in
    [5, 50] N, threshold 0 or 1 N, speed in [1e-3, 0.2] m/s, phase in [0, 1), eta a
    fraction in [0, 1.2] of eta* (of the Taylor bound where eta* is 0 or inf),
    0.5 .. 1 s (the durations are short of 1.5 s for the run time)."""
    rng = np.random.default_rng(seed)
    cases = []

    def logu(lo, hi):
        return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))

    for i in range(n):
        m = logu(1.0, 300.0)
        b = m * rng.uniform(5.0, 100.0)
        T = 1.0 / logu(200.0, 2000.0)
        N = int(rng.choice([1, 2, 5]))
        update = str(rng.choice(["literal", "immediate"]))
        kw = {}
        if rng.uniform() < 0.5:
            mr = m * rng.uniform(0.5, 3.0)
            kw = dict(inner="tdc", robot_mass=mr, model_mass=mr * rng.uniform(0.7, 1.3))
        cutoff = None if rng.uniform() < 0.35 else rng.uniform(20.0, 200.0)
        delay = int(rng.integers(0, 3))
        loop = ForceLoop(m, b, N * T, T=T, update=update, sensor=Sensor(cutoff, delay), **kw)
        ke = logu(1e3, 1e6)
        eb = float(loop.eta_bound(ke))
        frac = rng.uniform(0.0, 1.2)
        eta = frac * (eb if 0.0 < eb < math.inf else loop.taylor_bound())
        cases.append(
            dict(
                name=f"random{i}",
                loop=loop,
                eta=eta,
                eta_frac=frac,
                eta_bound=eb,
                ke=ke,
                speed=logu(1e-3, 0.2),
                fd=rng.uniform(5.0, 50.0),
                duration=rng.uniform(0.5, 1.0),
                contact_threshold=float(rng.choice([0.0, 1.0])),
                phase=rng.uniform(0.0, 1.0),
            )
        )
    # two that come back at another speed after a loss (return_speed), from bouncing ones
    for i, factor in ((22, 0.3), (7, 2.5)):
        c = dict(cases[i], name=f"return{i}")
        c["return_speed"] = factor * c["fd"] / c["loop"].b
        cases.append(c)
    # one that diverges: time-delay control with m_hat > 2 m_r (the inner loop unstable)
    loop = ForceLoop(5.0, 200.0, 0.002, T=0.001, inner="tdc", robot_mass=4.0, model_mass=9.0)
    cases.append(
        dict(
            name="diverging",
            loop=loop,
            eta=0.05,
            eta_frac=math.nan,
            eta_bound=math.nan,
            ke=2e4,
            speed=0.02,
            fd=20.0,
            duration=0.5,
            contact_threshold=1.0,
            phase=0.4,
        )
    )
    return cases


CASES = random_cases()


def call_kwargs(case: dict) -> dict:
    keys = ("speed", "fd", "duration", "contact_threshold", "phase", "return_speed")
    return {k: case[k] for k in keys if k in case}


def _parting(a: Reference, b: Reference, fd: float) -> tuple[float, str]:
    """The time from which two runs of the reference disagree by a tenth of a tolerance."""
    T = a.t[1] - a.t[0]
    n = min(len(a.t), len(b.t))
    scale = max(fd, a.peak_force)
    far = (
        (np.abs(a.position[:n] - b.position[:n]) > 0.1 * TOL_POSITION)
        | (np.abs(a.force[:n] - b.force[:n]) > 0.1 * TOL_TRACE * scale)
        | (np.abs(a.measured[:n] - b.measured[:n]) > 0.1 * TOL_TRACE * scale)
        | (a.contact[:n] != b.contact[:n])
    )
    out = (math.inf, "")
    if np.any(far):
        k = int(np.argmax(far))
        out = ((k - 1) * T, f"two runs of the reference part at tick {k}")
    ea = sorted([a.impact_time or 0.0, *a.contact_loss_times, *a.recontact_times])
    eb = sorted([b.impact_time or 0.0, *b.contact_loss_times, *b.recontact_times])
    for i in range(max(len(ea), len(eb))):
        if i >= len(ea) or i >= len(eb) or abs(ea[i] - eb[i]) > 0.1 * TOL_EVENT:
            te = min(x[i] for x in (ea, eb) if i < len(x))
            if te < out[0]:
                out = (te, f"two runs of the reference part at the crossing near {te:.6g} s")
            break
    return out


def reference_for(case: dict) -> Reference:
    """The reference of a case, with the time from which it does not determine the
    trajectory (a graze, a reading at the threshold, or where a second run parts)."""
    args = (case["loop"], case["eta"], case["ke"])
    ref = reference(*args, **call_kwargs(case))
    check = reference(*args, **call_kwargs(case), fine=CHECK_FINE, rtol=CHECK_RTOL)
    t, why = _parting(ref, check, case["fd"])
    if t < ref.ambiguous_from:
        ref.ambiguous_from, ref.ambiguous_why = t, why
    ref.seconds += check.seconds
    return ref


# ---------------------------------------------------------------------- the comparison
def compare(r, ref: Reference, case: dict) -> tuple[dict, list[str]]:
    """The disagreements of a response ``r`` with the reference (measured, each relative
    to its tolerance's scale) and the failures (naming the quantity and both numbers)."""
    loop, fd = case["loop"], case["fd"]
    T = loop.T
    fails: list[str] = []
    worst: dict[str, float] = {}

    def note(name, value):
        worst[name] = max(worst.get(name, 0.0), float(value))

    cut = ref.ambiguous_from
    whole = math.isinf(cut)  # the reference determines the whole response
    n = len(ref.t)
    if not whole:
        n = min(n, int(math.floor(cut / T + 1e-9)) + 1)
    if ref.diverged:
        n -= 1  # not the tick where the force passed 1e6 fd
    t = np.asarray(r.t, float)
    if whole and not ref.diverged and len(t) != len(ref.t):
        fails.append(f"{len(t)} ticks, reference {len(ref.t)}")
    if ref.diverged and not len(ref.t) - 2 <= len(t) <= len(ref.t) + 1:
        fails.append(f"cut after {len(t)} ticks, reference {len(ref.t)} (diverging)")
    n = max(min(n, len(t)), 0)
    if not np.allclose(t[:n], ref.t[:n], rtol=0.0, atol=1e-12):
        fails.append("the tick times differ")
    scale = max(fd, float(np.max(ref.force[:n], initial=0.0)))
    if whole and not ref.diverged:
        scale = max(fd, ref.peak_force)
    for name, tol in (
        ("force", TOL_TRACE * scale),
        ("measured", TOL_TRACE * scale),
        ("position", TOL_POSITION),
    ):
        a = np.asarray(getattr(r, name), float)[:n]
        e = np.abs(a - getattr(ref, name)[:n])
        if n:
            note(name, float(np.max(e)) / (1.0 if name == "position" else scale))
        if n and np.max(e) > tol:
            k = int(np.argmax(e > tol))
            fails.append(
                f"{name}[{k}] (t = {ref.t[k]:.9g} s) = {a[k]!r}, reference "
                f"{getattr(ref, name)[k]!r}"
            )
    # the flags, except where the reading is within FLAG_TOL of the threshold
    if np.asarray(r.contact).dtype != bool:
        fails.append(f"contact is not a bool array ({np.asarray(r.contact).dtype})")
    c = np.asarray(r.contact, bool)[:n]
    bad = np.nonzero((c != ref.contact[:n]) & ref.flag_sure[:n])[0]
    if bad.size:
        k = int(bad[0])
        fails.append(f"contact[{k}] (t = {ref.t[k]:.9g} s) = {c[k]}, reference {ref.contact[k]}")
    # the events
    if ref.impact_time is not None and ref.impact_time < cut:
        e = abs(r.impact_time - ref.impact_time)
        note("impact_time", e)
        if not e <= TOL_EVENT:
            fails.append(f"impact_time {r.impact_time!r}, reference {ref.impact_time!r}")
    mine = [x for x in ref.contact_loss_times if x < cut - TOL_EVENT]
    theirs = [x for x in r.contact_loss_times if x < cut - TOL_EVENT]
    if whole and r.contact_losses != ref.contact_losses:
        fails.append(f"contact_losses {r.contact_losses}, reference {ref.contact_losses}")
    elif len(r.contact_loss_times) != r.contact_losses:
        fails.append(f"contact_losses {r.contact_losses} but {len(r.contact_loss_times)} times")
    if len(theirs) != len(mine):
        fails.append(f"contact_loss_times {theirs}, reference {mine}")
    else:
        for x, y in zip(theirs, mine, strict=True):
            note("contact_loss_times", abs(x - y))
            if not abs(x - y) <= TOL_EVENT:
                fails.append(f"a contact loss at {x!r}, reference {y!r}")
    if ref.diverged:
        if r.outcome != "diverges":
            fails.append(f"outcome {r.outcome!r}, reference 'diverges'")
        return worst, fails
    if not whole:  # what the determined part implies
        if r.outcome == "diverges":
            fails.append("outcome 'diverges', the reference's force stays below 1e6 fd")
        before = float(np.max(ref.force[:n], initial=0.0))
        if not r.peak_force >= before * (1 - TOL_PEAK):
            fails.append(
                f"peak_force {r.peak_force!r} below the reference's {before!r} by t = {cut:.6g} s"
            )
        return worst, fails
    e = abs(r.peak_force - ref.peak_force) / ref.peak_force
    note("peak_force", e)
    if not e <= TOL_PEAK:
        fails.append(f"peak_force {r.peak_force!r}, reference {ref.peak_force!r}")
    e = abs(r.time_off_wall - ref.time_off_wall)
    note("time_off_wall", e)
    if not e <= TOL_OFF:
        fails.append(f"time_off_wall {r.time_off_wall!r}, reference {ref.time_off_wall!r}")
    # "the last quarter": of t_K or of the duration, the same unless an off interval ends
    # between them
    q = sorted((0.75 * ref.t_end, 0.75 * case["duration"]))
    if not any(q[0] - 1e-9 <= b_ <= q[1] + 1e-9 for _, b_ in ref.off_intervals):
        if r.outcome != ref.outcome:
            fails.append(f"outcome {r.outcome!r}, reference {ref.outcome!r}")
    # the settling time, where no tick sits at the band's edge or at the wall
    f, p = ref.force, ref.position
    if not np.any(np.abs(np.abs(f - fd) - 0.02 * fd) < 1e-6 * fd) and np.all(np.abs(p) > 1e-12):
        a, b_ = r.settling_time, ref.settling_time
        if math.isfinite(b_) and math.isfinite(a):
            note("settling_time", abs(a - b_))
        if not ((math.isinf(a) and math.isinf(b_)) or abs(a - b_) <= TOL_EVENT):
            fails.append(f"settling_time {a!r}, reference {b_!r}")
    return worst, fails


def describe(case: dict) -> str:
    lp = case["loop"]
    inner = (
        "" if lp.inner == "ideal" else f", tdc m_r={lp.robot_mass:.6g} m_hat={lp.model_mass:.6g}"
    )
    return (
        f"{case['name']}: ForceLoop(m={lp.m!r}, b={lp.b!r}, lam={lp.lam!r}, T={lp.T!r}, "
        f"N={lp.N}, {lp.update}, Sensor({lp.sensor.cutoff_hz!r}, {lp.sensor.delay_samples})"
        f"{inner}); eta={case['eta']!r} ({case['eta_frac']:.3g} eta*={case['eta_bound']:.4g}), "
        f"ke={case['ke']!r}, speed={case['speed']!r}, fd={case['fd']!r}, "
        f"duration={case['duration']!r}, threshold={case['contact_threshold']}, "
        f"phase={case['phase']!r}, return_speed={case.get('return_speed')!r}"
    )


# ---------------------------------------------------------------------- the references, on 2 cores
@pytest.fixture(scope="module")
def references():
    """The references of CASES, computed in two worker processes (about 40 s of CPU)."""
    ctx = multiprocessing.get_context(
        "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    )
    with ProcessPoolExecutor(max_workers=2, mp_context=ctx) as pool:
        futures = [pool.submit(reference_for, c) for c in CASES]
        yield [f.result() for f in futures]


WORST: dict[str, float] = {}


def _has_approach():
    return hasattr(ForceLoop, "approach_response")


def test_the_cases_lose_contact_often_enough(references):
    """At least a third of the random cases lose contact (in the determined part), and
    most are determined throughout."""
    rand = [(c, r) for c, r in zip(CASES, references, strict=True) if c["name"][:6] == "random"]
    lose = [r for _, r in rand if any(x < r.ambiguous_from for x in r.contact_loss_times)]
    whole = [r for _, r in rand if math.isinf(r.ambiguous_from)]
    print(
        f"\n{len(lose)} of {len(rand)} random cases lose contact; {len(whole)} determined "
        f"throughout; reference CPU {sum(r.seconds for r in references):.1f} s"
    )
    for c, r in rand:
        if not math.isinf(r.ambiguous_from):
            print(
                f"  {c['name']}: compared up to {r.ambiguous_from:.6g} s of {r.t_end:.6g} "
                f"({r.ambiguous_why})"
            )
    assert len(lose) >= len(rand) / 3
    assert len(whole) >= 0.6 * len(rand)
    assert references[-1].diverged  # the diverging case does


@pytest.mark.parametrize("index", range(len(CASES)), ids=[c["name"] for c in CASES])
def test_approach_response_matches_the_reference(references, index):
    case, ref = CASES[index], references[index]
    r = case["loop"].approach_response(case["eta"], case["ke"], **call_kwargs(case))
    worst, fails = compare(r, ref, case)
    for k, v in worst.items():
        WORST[k] = max(WORST.get(k, 0.0), v)
    assert not fails, describe(case) + "\n" + "\n".join(fails)


def test_worst_disagreements():
    """The measured worst disagreements over the cases (printed; -s shows them)."""
    if not WORST:
        pytest.skip("no comparison ran")
    print("\nworst disagreements: " + ", ".join(f"{k} {v:.2g}" for k, v in sorted(WORST.items())))


# ---------------------------------------------------------------------- the reference's own checks
def test_the_reference_keeps_the_steady_approach(references):
    """Before the impact every loop approaches steadily (V = 0, tau = 0, s = 0): the ticks
    lie on p = speed (t - phase lam) and the impact is at phase lam."""
    for case, ref in zip(CASES, references, strict=True):
        lam, v = case["loop"].lam, case["speed"]
        assert ref.impact_time == pytest.approx(case["phase"] * lam, abs=1e-14)
        before = ref.t < ref.impact_time
        line = v * (ref.t[before] - case["phase"] * lam)
        assert np.max(np.abs(ref.position[before] - line)) <= 1e-15 * max(1.0, v * lam) + 1e-18
        assert not np.any(ref.contact[before]) and np.all(ref.force[before] == 0)


def test_the_reference_moves_on_the_exact_quadratic():
    """The ideal inner loop without a filter: the ODE reference's ticks, crossings and peak
    against the exact quadratic motion over each tick (its roots and vertices)."""
    rng = np.random.default_rng(20261225)
    worst = {"position": 0.0, "force": 0.0, "crossing": 0.0, "peak": 0.0}
    for _ in range(6):
        m = float(np.exp(rng.uniform(0.0, math.log(300.0))))
        T = 1.0 / rng.uniform(200.0, 2000.0)
        N = int(rng.choice([1, 2, 5]))
        loop = ForceLoop(
            m,
            m * rng.uniform(5.0, 100.0),
            N * T,
            T=T,
            update=str(rng.choice(["literal", "immediate"])),
            sensor=Sensor(None, int(rng.integers(0, 3))),
        )
        ke = float(np.exp(rng.uniform(math.log(1e3), math.log(1e6))))
        eb = float(loop.eta_bound(ke))
        eta = rng.uniform(0.0, 1.2) * (eb if 0.0 < eb < math.inf else loop.taylor_bound())
        kw = dict(
            speed=float(np.exp(rng.uniform(math.log(1e-3), math.log(0.2)))),
            fd=rng.uniform(5.0, 50.0),
            duration=0.25,
            contact_threshold=float(rng.choice([0.0, 1.0])),
            phase=rng.uniform(),
        )
        ref = reference(loop, eta, ke, **kw)
        q = quadratic_reference(loop, eta, ke, **kw)
        assert math.isinf(ref.ambiguous_from), ref.ambiguous_why
        scale = max(kw["fd"], ref.peak_force)
        worst["position"] = max(worst["position"], np.max(np.abs(q["position"] - ref.position)))
        worst["force"] = max(worst["force"], np.max(np.abs(q["force"] - ref.force)) / scale)
        assert np.array_equal(q["contact"], ref.contact)
        mine = sorted([ref.impact_time, *ref.contact_loss_times, *ref.recontact_times])
        assert len(q["crossings"]) == len(mine)
        for (tc, inward), te in zip(q["crossings"], mine, strict=True):
            worst["crossing"] = max(worst["crossing"], abs(tc - te))
            assert inward == (te == ref.impact_time or te in ref.recontact_times)
        worst["peak"] = max(worst["peak"], abs(q["peak"] - ref.peak_force) / ref.peak_force)
    print("\nODE reference vs the exact quadratic:", {k: f"{v:.2g}" for k, v in worst.items()})
    assert worst["position"] <= 1e-12 and worst["force"] <= 1e-10
    assert worst["crossing"] <= 1e-12 and worst["peak"] <= 1e-10


# ---------------------------------------------------------------------- a hand-checkable case
def test_hand_checkable_case():
    """Ideal inner loop, no filter, no delay, N = 1, threshold 0, eta = 0: the impact is at
    phase lam; at tick 1 the tip is speed (1 - phase) T in, so f_1 = ke speed (1 - phase) T,
    and the command V_1 = (fd - f_1 - b speed)/m moves it to p_2 = p_1 + speed T + V_1 T^2/2;
    the peak of the first contact is the largest vertex p_k - v_k^2/(2 V_k) of the per-tick
    quadratics, an exact rational (Fraction arithmetic on the binary inputs), and so are the
    ticks; the first loss is a root of one of them."""
    if not _has_approach():
        pytest.fail("ForceLoop.approach_response does not exist")
    m, b, T, ke, fd, speed, phase = 2.0, 100.0, 0.002, 1e4, 20.0, 0.05, 0.25
    loop = ForceLoop(m, b, T)
    kw = dict(speed=speed, fd=fd, contact_threshold=0.0, phase=phase)
    # no loss at this speed: the peak is the first contact's
    q = quadratic_reference(loop, 0.0, ke, duration=0.5, num=Fraction, **kw)
    assert len(q["crossings"]) == 1
    r = loop.approach_response(0.0, ke, duration=0.5, **kw)
    assert r.impact_time == pytest.approx(phase * T, abs=1e-15)
    p1 = speed * (1 - phase) * T
    V1 = (fd - ke * p1 - b * speed) / m
    assert r.position[1] == pytest.approx(p1, rel=1e-14)
    assert r.force[1] == pytest.approx(ke * p1, rel=1e-14)
    assert r.measured[1] == pytest.approx(ke * p1, rel=1e-14) and r.contact[1]
    assert r.position[2] == pytest.approx(p1 + speed * T + V1 * T * T / 2, rel=1e-13)
    assert r.contact_losses == 0 and len(r.contact_loss_times) == 0
    assert r.peak_force == pytest.approx(float(q["peak"]), rel=1e-12)
    assert np.allclose(r.position, [float(x) for x in q["position"]], rtol=0, atol=1e-15)
    # faster: the tip comes off the wall; up to the end of the first flight
    kw["speed"], ke = 0.5, 3e4
    q = quadratic_reference(loop, 0.0, ke, duration=0.2, num=Fraction, **kw)
    (t_in, _), (t_off, out), (t_back, _) = q["crossings"][:3]
    assert not out and t_in == phase * T
    dur = 0.5 * (t_off + t_back)
    q = quadratic_reference(loop, 0.0, ke, duration=dur, num=Fraction, **kw)
    assert len(q["crossings"]) == 2
    r = loop.approach_response(0.0, ke, duration=dur, **kw)
    assert np.allclose(r.position, [float(x) for x in q["position"]], rtol=0, atol=1e-15)
    assert r.impact_time == pytest.approx(phase * T, abs=1e-15)
    assert r.contact_losses == 1
    assert r.contact_loss_times[0] == pytest.approx(t_off, abs=1e-12)
    assert r.peak_force == pytest.approx(float(q["peak"]), rel=1e-12)
    assert r.time_off_wall == pytest.approx(r.t[-1] - t_off, abs=1e-12)
    assert r.outcome == "bounces"


# ---------------------------------------------------------------------- the approach speed limit
SPEED_LOOPS = [  # (name, loop, ke_min, ke_max); eta: half the certified eta* over the range
    ("sec8", ForceLoop(50.0, 1571.0, 0.005), 1e4, 1e5),
    ("sec8-jr3", ForceLoop(50.0, 1571.0, 0.005, sensor=Sensor(31.25, 1)), 1e4, 1e5),
    ("tdc", ForceLoop(5.0, 800.0, 0.002, inner="tdc", robot_mass=8.0, model_mass=7.0), 3e4, 3e5),
    (
        "immediate",
        ForceLoop(10.0, 400.0, 0.004, T=0.002, update="immediate", sensor=Sensor(100.0, 0)),
        5e3,
        5e4,
    ),
]


def _losses(args) -> tuple[int, float, str]:
    loop, eta, ke, speed = args
    ref = reference(
        loop, eta, ke, speed=speed, fd=20.0, duration=2.0, contact_threshold=1.0, phase=0.5
    )
    return ref.contact_losses, ref.ambiguous_from, ref.ambiguous_why


def test_approach_speed_limit_against_the_reference():
    """At the stiffness where the limit is attained, the reference (2 s, fd = 20 N, threshold
    1 N, phase 0.5) keeps contact at 0.9 times the limit and loses it at 1.1 times."""
    if not hasattr(ForceLoop, "approach_speed_limit"):
        pytest.fail("ForceLoop.approach_speed_limit does not exist")
    jobs, rows = [], []
    for name, loop, lo, hi in SPEED_LOOPS:
        eta = 0.5 * loop.eta_bound_over(lo, hi)[0]
        res = loop.approach_speed_limit(eta, lo, hi, full_output=True)
        assert lo * (1 - 1e-9) <= res.ke <= hi * (1 + 1e-9), (name, res.ke)
        assert 0 < res.speed < math.inf, (name, res.speed)
        rows.append((name, eta, res.speed, res.ke))
        jobs += [(loop, eta, res.ke, 0.9 * res.speed), (loop, eta, res.ke, 1.1 * res.speed)]
    name, loop, lo, hi = SPEED_LOOPS[0]
    assert loop.approach_speed_limit(rows[0][1], lo, hi) == rows[0][2]
    ctx = multiprocessing.get_context(
        "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    )
    with ProcessPoolExecutor(max_workers=2, mp_context=ctx) as pool:
        out = list(pool.map(_losses, jobs))
    fails = []
    for i, (name, eta, speed, ke) in enumerate(rows):
        (n09, a09, w09), (n11, _, _) = out[2 * i], out[2 * i + 1]
        print(
            f"\n{name}: eta={eta:.6g} limit {speed:.6g} m/s at ke={ke:.6g}: reference losses "
            f"{n09} at 0.9x, {n11} at 1.1x"
        )
        assert math.isinf(a09) or n09 > 0, w09
        if n09 != 0 or n11 == 0:
            fails.append(
                f"{name}: eta={eta!r}, limit {speed!r} m/s at ke={ke!r}: reference "
                f"losses {n09} at 0.9x, {n11} at 1.1x"
            )
    assert not fails, "\n".join(fails)
