"""Know your wall, validated: the Sec. VIII PUMA 560 touching walls whose truth is known.

Each run is the six-axis PUMA 560 of Sec. VIII (at 200 Hz or 1 kHz, the paper's impedance and
f_d = 20 N, the tool 0.2 m below the flange) approaching a floor 20 mm below its tool
(the reference a minimum-jerk move 40 mm down whose peak speed, at the surface, is
seeded) and pressing it for 1.5 s more.  The touch that is logged has no adaptation
(η = 0) and a brisk peak speed, :data:`TOUCH_SPEED` (50-150 mm/s): the impact is the
transient that tells the sensor's lag from the wall's stiffness and surface (a slow
first-order loading does not: a lag Δ reads as k_e (x(t - Δ) - x_s), which a loading
x_f - x ∝ ẋ turns into another stiffness and surface).  Its log goes through a ROS 2 bag
(:func:`fti_analysis.identify.write_bag`, read back by
:meth:`~fti_analysis.identify.ContactLog.from_bag`: the wrench with the pose topic, or
with the joint states and the arm's kinematics) and is identified
(:func:`fti_analysis.identify.identify`).  Then the round trip: the identified range
and sensor design η (:func:`fti_analysis.analysis.pose_force_loop` at the pose in
contact, :meth:`~fti_analysis.design.ForceLoop.design` with the production approach
speed, :data:`RUN_SPEED`, 20-50 mm/s), and the production run with that η must settle
with no contact loss.

:data:`CONFIGS` are the walls and sensors (soft and hard Kelvin–Voigt, Hunt–Crossley,
noise 0.05-0.5 N, quantisation and a bias); :func:`round_trip` is one seed of one,
every stage kept, and :func:`validation_row` its numbers beside the truth;
:func:`validate` runs them (``python -m fti_analysis.paper.identification``) and
:func:`summary` gives the accuracy and coverage table committed under
``figures/identify/``.
"""

from __future__ import annotations

import json
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = [
    "CONFIGS", "TARGETS", "SHORT_OF_TARGETS", "TOUCH_SPEED", "RUN_SPEED", "RoundTrip",
    "round_trip", "settled", "validation_row", "validate", "read_rows", "summary",
    "target_misses", "summary_markdown", "with_table",
]  # fmt: skip

#: The validation's walls and sensors.  ``wall``: ("kv", k_e) or ("hc", k, n, λ);
#: ``rate``: the controller's (Hz); the sensor: noise (N), cut-off (Hz), delay (ticks),
#: resolution (N); ``bias``: the reading added in free space (N); ``via``: the bag's
#: position, "pose" or "joints".
CONFIGS: dict[str, dict] = {
    "kv-soft": {"wall": ("kv", 2e4), "rate": 200, "noise": 0.1, "cutoff": 31.25, "delay": 1,
                "resolution": 0.0, "bias": 0.0, "via": "pose"},
    "kv-hard": {"wall": ("kv", 2e5), "rate": 200, "noise": 0.1, "cutoff": 31.25, "delay": 1,
                "resolution": 0.0, "bias": 0.0, "via": "joints"},
    "kv-noisy": {"wall": ("kv", 5e4), "rate": 200, "noise": 0.5, "cutoff": 50.0, "delay": 2,
                 "resolution": 0.05, "bias": 0.3, "via": "pose"},
    "kv-1khz": {"wall": ("kv", 5e4), "rate": 1000, "noise": 0.05, "cutoff": 20.0, "delay": 3,
                "resolution": 0.0, "bias": -0.2, "via": "joints"},
    "hc-1khz": {"wall": ("hc", 1.36e6, 1.5, 0.5), "rate": 1000, "noise": 0.1, "cutoff": 31.25,
                "delay": 1, "resolution": 0.0, "bias": 0.0, "via": "pose"},
    "hc-200hz": {"wall": ("hc", 1.36e6, 1.5, 0.5), "rate": 200, "noise": 0.1, "cutoff": 31.25,
                 "delay": 1, "resolution": 0.0, "bias": 0.0, "via": "pose"},
}  # fmt: skip

#: The targets: at 0.1 N of noise and below, k_e within 3 % and the cut-off within 10 %
#: on every seed; Hunt-Crossley's n within 0.05; the delay exact; the 95 % intervals
#: (k_e, n, the cut-off) covering the truth on at least 90 % of the seeds; every round
#: trip settled with no contact loss.
TARGETS = {"ke_rel": 0.03, "n_abs": 0.05, "cutoff_rel": 0.10, "coverage": 0.90}

#: The configurations the validation finds short of :data:`TARGETS`: the targets missed
#: and the cause measured (tests/test_identify_validation.py holds both: a change that
#: meets a target, or misses another, fails it).
SHORT_OF_TARGETS: dict[str, dict] = {
    "kv-hard": {
        "misses": ("ke_covered", "cutoff_covered"),
        "why": "a 2e5 N/m wall at 200 Hz: the impact spans two or three ticks, and the "
               "position between ticks is the log's cubic spline (a bag carries no "
               "velocity), which cannot follow the kinks of the torque held over each "
               "tick.  The touches below 80 mm/s are covered on 26 of 26 seeds for both "
               "k_e and the cut-off; the faster ones on 63 and 60 of 74.  k_e is within 0.18 % "
               "where Kelvin-Voigt is chosen (98 seeds); the 2 read as Hunt-Crossley with "
               "n = 1.02 give a tangent stiffness 2.2-2.3 % low.",
    },
    "hc-200hz": {
        "misses": ("ke_rel", "cutoff_rel", "ke_covered", "cutoff_covered", "n_covered", "n_abs"),
        "why": "Hunt-Crossley at 200 Hz: the impact spans a few ticks, and λ (a lead: the "
               "damping grows with the force) and τ (a lag) trade along a ridge that those "
               "ticks do not resolve (n off by up to 0.64, the cut-off by up to 54 %, the "
               "intervals covering on 66-67 of 100); at 1 kHz (hc-1khz) the same wall and "
               "sensor meet the targets.",
    },
}  # fmt: skip


def target_misses(name: str, s: dict) -> tuple[str, ...]:
    """The :data:`TARGETS` a configuration's :func:`summary` row misses, by name."""
    c = CONFIGS[name]
    n = s["seeds"]
    need = math.ceil(TARGETS["coverage"] * n)
    out = []
    if c["noise"] <= 0.1 and s["ke_rel_worst"] > TARGETS["ke_rel"]:
        out.append("ke_rel")
    if c["noise"] <= 0.1 and s["cutoff_rel_worst"] > TARGETS["cutoff_rel"]:
        out.append("cutoff_rel")
    if s["delay_exact"] < n:
        out.append("delay_exact")
    for key in ("ke_covered", "cutoff_covered", "n_covered"):
        if key in s and s[key] < need:
            out.append(key)
    if "n_abs_worst" in s and s["n_abs_worst"] > TARGETS["n_abs"]:
        out.append("n_abs")
    if s["round_trips_ok"] < n:
        out.append("round_trips_ok")
    return tuple(out)

_FD, _T, _DEPTH, _DISTANCE, _HOLD = 20.0, 0.005, 0.02, 0.04, 1.5
_LAM = 0.005  # the adaptation period λ of (17): 5 ms, one tick at 200 Hz, five at 1 kHz
#: The touch's peak speed (m/s) and the production run's, each uniform over the range.
TOUCH_SPEED, RUN_SPEED = (0.05, 0.15), (0.02, 0.05)


def _approach_time(speed: float) -> float:
    """The minimum-jerk move of _DISTANCE whose peak speed, at its midpoint (the surface,
    _DEPTH = _DISTANCE / 2 away), is ``speed``: 15/8 distance / time."""
    return 1.875 * _DISTANCE / speed


def _setup():
    from ..robot import SerialArm, Tool
    from .puma560 import LINKS6, Q_NOMINAL6

    arm = SerialArm(LINKS6, tool=Tool(tcp=(0.0, 0.0, 0.2)))
    return arm, Q_NOMINAL6


def _wall(spec, z0):
    from ..env import HuntCrossleyWall, Wall

    if spec[0] == "kv":
        return Wall((0, 0, 1), (0, 0, z0), ke=spec[1])
    return HuntCrossleyWall((0, 0, 1), (0, 0, z0), k=spec[1], n=spec[2], lam=spec[3])


def _run(arm, q0, wall, speed, eta, sensor, T=_T):
    from ..controller import ApproachReference, ForceTrackingController
    from ..sim import simulate
    from .parameters import IMPEDANCE_EXPERIMENT

    T0 = arm.fkine(q0)
    ta = _approach_time(speed)
    ref = ApproachReference(T0[:3, 3], T0[:3, :3], (0, 0, -1), _DISTANCE, ta)
    ctrl = ForceTrackingController(arm, IMPEDANCE_EXPERIMENT, ref, (0, 0, -1), fd=_FD, T=T,
                                   lam=_LAM, eta=eta)  # fmt: skip
    return simulate(arm, ctrl, wall, q0, 0.5 * ta + _HOLD, sensor=sensor, backend="auto")


@dataclass(frozen=True)
class RoundTrip:
    """One seed of one of :data:`CONFIGS`, every stage kept (:func:`round_trip`).

    Attributes
    ----------
    config : str
    seed : int
    touch_speed, speed : float
        The touch's and the production run's peak approach speeds (m/s).
    surface : float
        The true surface along the axis, x_s = -z0 (m).
    touch : SimulationResult
        The logged touch (η = 0).
    log : ContactLog
        The touch as read back from its ROS 2 bag.
    estimate : ContactEstimate
    design : Design
        :meth:`~fti_analysis.design.ForceLoop.design` on the estimate, at ``speed``.
    run : SimulationResult or None
        The production run with the designed η (None where the design found none).
    """

    config: str
    seed: int
    touch_speed: float
    speed: float
    surface: float
    touch: object = field(repr=False)
    log: object = field(repr=False)
    estimate: object = field(repr=False)
    design: object = field(repr=False)
    run: object = field(repr=False)


def round_trip(config: str, seed: int) -> RoundTrip:
    """Touch, bag, identify, design, run again: one seed of one of :data:`CONFIGS`.

    Parameters
    ----------
    config : str
        A key of :data:`CONFIGS`.
    seed : int
        The seed of the two approach speeds (:data:`TOUCH_SPEED`, :data:`RUN_SPEED`)
        and of the sensor's noise (the production run's is ``seed + 10000``).

    Returns
    -------
    RoundTrip
    """
    from ..analysis import pose_force_loop
    from ..identify import ContactLog, identify, write_bag
    from ..sensor import ForceSensor

    if config not in CONFIGS:
        raise ValueError(f"config must be one of {sorted(CONFIGS)}, got {config!r}")
    c = CONFIGS[config]
    arm, q0 = _setup()
    z0 = float(arm.fkine(q0)[2, 3]) - _DEPTH
    wall = _wall(c["wall"], z0)
    rng = np.random.default_rng(seed)
    touch, speed = float(rng.uniform(*TOUCH_SPEED)), float(rng.uniform(*RUN_SPEED))
    sensor = ForceSensor(noise_std=c["noise"], cutoff_hz=c["cutoff"], delay_samples=c["delay"],
                         resolution=c["resolution"], seed=seed)  # fmt: skip
    T = 1.0 / c["rate"]
    res = _run(arm, q0, wall, touch, 0.0, sensor, T)
    if res.diverged:
        raise RuntimeError(f"{config} seed {seed}: the touch diverged: {res.reason}")
    f = res.f_press_meas + c["bias"]
    log = ContactLog.from_arrays(res.t, f, -res.x[:, 2])
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "touch"
        if c["via"] == "pose":
            write_bag(bag, log, axis=(0, 0, -1))
            back = ContactLog.from_bag(bag, "/ft_sensor/wrench", pose_topic="/tool_pose",
                                       axis=(0, 0, -1))  # fmt: skip
        else:
            write_bag(bag, log, pose_topic=None, command_topic=None, joint_positions=res.q,
                      axis=(0, 0, -1))  # fmt: skip
            back = ContactLog.from_bag(bag, "/ft_sensor/wrench", joint_topic="/joint_states",
                                       robot=arm, axis=(0, 0, -1))  # fmt: skip
    est = identify(back)
    lo, hi = est.ke_range()
    # the design on the estimate at the pose in contact, for the production approach
    k_on = int(np.flatnonzero(res.contact)[-1])
    loop = pose_force_loop(arm, res.q[k_on], (0, 0, -1), 50.0, 1571.0, _LAM, T=T,
                           sensor=est.sensor())  # fmt: skip
    design = loop.design(lo, hi, approach_speed=speed)
    run = None
    if design.eta is not None:
        sensor2 = ForceSensor(noise_std=c["noise"], cutoff_hz=c["cutoff"],
                              delay_samples=c["delay"], resolution=c["resolution"],
                              seed=seed + 10000)  # fmt: skip
        run = _run(arm, q0, wall, speed, design.eta, sensor2, T)
    return RoundTrip(config, int(seed), touch, speed, -z0, res, back, est, design, run)


def settled(run) -> tuple[bool, int]:
    """A production run's outcome: (the last 0.5 s's mean true force within 2 % of f_d,
    the samples without contact after the first touch); (False, -1) for none."""
    if run is None or run.diverged:
        return False, -1
    on = np.flatnonzero(run.f_press > 0.0)
    if not on.size:
        return False, -1
    lost = int((run.f_press[on[0]:] <= 0.0).sum())
    tail = run.f_press[run.t > run.t[-1] - 0.5]
    return bool(abs(float(tail.mean()) - _FD) <= 0.02 * _FD), lost


def validation_row(config: str, seed: int) -> dict:
    """One seed of one of :data:`CONFIGS` (:func:`round_trip`), as the truth beside the estimate.

    Parameters
    ----------
    config : str
        A key of :data:`CONFIGS`.
    seed : int
        As :func:`round_trip`.

    Returns
    -------
    dict
        ``ke`` / ``ke_lo`` / ``ke_hi`` (the design range at 95 %, the tangent
        stiffness at the median press for Hunt–Crossley) and ``ke_true``; ``n`` /
        ``n_lo`` / ``n_hi`` (Hunt–Crossley's, None where not fitted); ``cutoff`` /
        ``cutoff_lo`` / ``cutoff_hi`` and ``delay`` with ``delay_determined``;
        ``surface_err`` (m), ``bias`` (N); the model; the production run's ``eta``,
        ``settled`` and ``lost`` (:func:`settled`).
    """
    rt = round_trip(config, seed)
    c = CONFIGS[config]
    est = rt.estimate
    lo, hi = est.ke_range()
    if c["wall"][0] == "kv":
        ke_true, n_true = c["wall"][1], None
        ke = (est.kelvin_voigt.ke if est.model == "kelvin-voigt"
              else est.hunt_crossley.stiffness_at(est.fd))  # fmt: skip
    else:
        k, n_true = c["wall"][1], c["wall"][2]
        ke_true = n_true * k * (est.fd / k) ** ((n_true - 1.0) / n_true)
        ke = est.hunt_crossley.stiffness_at(est.fd) if est.hunt_crossley else est.kelvin_voigt.ke
    hc = est.hunt_crossley
    n_lo, n_hi = hc.interval("n") if hc is not None else (None, None)
    sf = est.sensor_fit
    clo, chi = sf.cutoff_interval
    ok, lost = settled(rt.run)
    return {
        "config": config, "seed": int(seed), "touch_speed": rt.touch_speed, "speed": rt.speed,
        "impact_speed": est.approach_speed, "model": est.model,
        "ke": float(ke), "ke_lo": float(lo), "ke_hi": float(hi), "ke_true": float(ke_true),
        "n": None if hc is None else float(hc.n), "n_lo": n_lo, "n_hi": n_hi,
        "n_true": n_true,
        "cutoff": sf.cutoff_hz, "cutoff_lo": clo, "cutoff_hi": chi,
        "cutoff_true": c["cutoff"], "delay": sf.delay_samples, "delay_true": c["delay"],
        "delay_determined": sf.delay_determined,
        "surface_err": float(est.surface - rt.surface), "bias": est.bias,
        "bias_true": c["bias"], "eta": rt.design.eta, "settled": ok, "lost": lost,
    }  # fmt: skip


def _row(args):
    return validation_row(*args)


def validate(configs=None, seeds=range(100), jobs: int = 1, out: str | Path | None = None):
    """Every seed of every config (:func:`validation_row`); rows written as they finish.

    Parameters
    ----------
    configs : sequence of str, optional
        Default: all of :data:`CONFIGS`.
    seeds : iterable of int
        Default 0 ... 99.
    jobs : int
        Processes.
    out : path, optional
        A JSON-lines file: each finished row appended at once (an interrupted run loses
        none), the rows already there skipped.

    Returns
    -------
    list of dict
    """
    configs = list(CONFIGS) if configs is None else list(configs)
    todo = [(c, int(s)) for c in configs for s in seeds]
    rows = []
    if out is not None:
        out = Path(out)
        if out.exists():
            rows = [json.loads(line) for line in out.read_text().splitlines() if line]
        done = {(r["config"], r["seed"]) for r in rows}
        todo = [a for a in todo if a not in done]
    if jobs > 1:
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(jobs) as pool:
            it = pool.imap_unordered(_row, todo)
            for r in it:
                rows.append(r)
                if out is not None:
                    with out.open("a") as fh:
                        fh.write(json.dumps(r) + "\n")
    else:
        for a in todo:
            r = _row(a)
            rows.append(r)
            if out is not None:
                with out.open("a") as fh:
                    fh.write(json.dumps(r) + "\n")
    return sorted(rows, key=lambda r: (r["config"], r["seed"]))


def read_rows(path: str | Path, config: str | None = None) -> list[dict]:
    """The rows of a validation file (JSON lines), in (config, seed) order; one config's
    only with ``config``."""
    rows = [json.loads(s) for s in Path(path).read_text().splitlines() if s]
    rows = [r for r in rows if config is None or r["config"] == config]
    return sorted(rows, key=lambda r: (r["config"], r["seed"]))


def summary(rows) -> dict:
    """Per config: the worst errors and the coverage counts of the 95 % intervals.

    Returns
    -------
    dict
        ``{config: {"seeds", "ke_rel_worst", "ke_covered", "n_abs_worst",
        "n_covered", "cutoff_rel_worst", "cutoff_covered", "delay_exact",
        "delay_determined", "surface_um_worst", "model_right", "round_trips_ok"}}``.
    """
    out = {}
    for name in sorted({r["config"] for r in rows}):
        rs = [r for r in rows if r["config"] == name]
        kv = CONFIGS[name]["wall"][0] == "kv"
        s = {"seeds": len(rs)}
        s["ke_rel_worst"] = max(abs(r["ke"] / r["ke_true"] - 1.0) for r in rs)
        s["ke_covered"] = sum(r["ke_lo"] <= r["ke_true"] <= r["ke_hi"] for r in rs)
        if not kv:
            s["n_abs_worst"] = max(abs(r["n"] - r["n_true"]) for r in rs)
            s["n_covered"] = sum(r["n_lo"] <= r["n_true"] <= r["n_hi"] for r in rs)
        s["cutoff_rel_worst"] = max(math.inf if r["cutoff"] is None else
                                    abs(r["cutoff"] / r["cutoff_true"] - 1.0) for r in rs)
        s["cutoff_covered"] = sum(r["cutoff_lo"] <= r["cutoff_true"] <= r["cutoff_hi"]
                                  for r in rs)  # fmt: skip
        s["delay_exact"] = sum(r["delay"] == r["delay_true"] for r in rs)
        s["delay_determined"] = sum(bool(r["delay_determined"]) for r in rs)
        s["surface_um_worst"] = 1e6 * max(abs(r["surface_err"]) for r in rs)
        s["model_right"] = sum(r["model"] == ("kelvin-voigt" if kv else "hunt-crossley")
                               for r in rs)  # fmt: skip
        s["round_trips_ok"] = sum(r["settled"] and r["lost"] == 0 for r in rs)
        s["misses"] = target_misses(name, s)
        out[name] = s
    return out


def summary_markdown(rows) -> str:
    """:func:`summary` as a markdown table (3 significant digits)."""
    s = summary(rows)
    head = ("| config | wall | sensor | seeds | k_e worst | k_e covered | n worst | n covered "
            "| cut-off worst | cut-off covered | delay exact | surface worst (µm) "
            "| model right | round trips | targets |")  # fmt: skip
    lines = [head, "|" + "---|" * 15]
    for name, v in s.items():
        c = CONFIGS[name]
        w = c["wall"]
        wall = f"KV {w[1]:.3g} N/m" if w[0] == "kv" else f"HC k {w[1]:.3g}, n {w[2]:g}, λ {w[3]:g}"
        sen = f"{c['rate']:g} Hz loop; {c['cutoff']:g} Hz, {c['delay']} tick(s), {c['noise']:g} N"
        if c["resolution"]:
            sen += f", {c['resolution']:g} N steps"
        if c["bias"]:
            sen += f", bias {c['bias']:g} N"
        n = v["seeds"]
        nw = f"{v['n_abs_worst']:.3g}" if "n_abs_worst" in v else "–"
        nc = f"{v['n_covered']}/{n}" if "n_covered" in v else "–"
        lines.append(
            f"| {name} | {wall} | {sen} | {n} | {100 * v['ke_rel_worst']:.3g} % | "
            f"{v['ke_covered']}/{n} | {nw} | {nc} | {100 * v['cutoff_rel_worst']:.3g} % | "
            f"{v['cutoff_covered']}/{n} | {v['delay_exact']}/{n} | "
            f"{v['surface_um_worst']:.3g} | {v['model_right']}/{n} | {v['round_trips_ok']}/{n} | "
            f"{'missed: ' + ', '.join(v['misses']) if v['misses'] else 'met'} |"
        )
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python -m fti_analysis.paper.identification",
                                description="The identification's validation runs.")  # fmt: skip
    p.add_argument("--seeds", type=int, default=100)
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--config", action="append")
    p.add_argument("--out", default="figures/identify")
    p.add_argument("--guide", default=None,
                   help="a page whose identify-validation block gets the table")  # fmt: skip
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = validate(a.config, range(a.seeds), a.jobs, out / "validation.jsonl")
    table = summary_markdown(rows)
    (out / "validation.md").write_text(table)
    if a.guide:
        page = Path(a.guide)
        page.write_text(with_table(page.read_text(), table))
    print(table)
    return 0


_START, _END = "<!-- identify-validation:start -->", "<!-- identify-validation:end -->"


def with_table(text: str, table: str) -> str:
    """``text`` with the block between the identify-validation markers replaced by ``table``."""
    i, j = text.index(_START) + len(_START), text.index(_END)
    return text[:i] + "\n" + table + text[j:]


if __name__ == "__main__":
    raise SystemExit(main())
