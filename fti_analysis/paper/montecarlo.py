"""Monte Carlo of the Sec. VIII experiments: uncertain stiffness, friction, tool mass and
sensor, on :mod:`fti_analysis.sweep`.

:func:`experiment_row` is the sweep function (one 20-s six-axis run, its Sec. VIII
metrics and the one-axis design bound at its stiffness); :func:`montecarlo` draws the
parameter sets and runs them on Dask; :func:`montecarlo_markdown` and
:func:`montecarlo_figure` give the distribution table and the histograms.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from pathlib import Path

__all__ = [
    "FIELDS",
    "METRICS",
    "LABELS",
    "experiment_row",
    "design_bound",
    "montecarlo_params",
    "montecarlo",
    "montecarlo_markdown",
    "montecarlo_figure",
]

#: What a Monte Carlo may vary, with units (absolute values, unlike the factors of
#: ``experiments.SWEEP``).
FIELDS: dict[str, str] = {
    "ke": "surface stiffness k_e (N/m)",
    "eta": "update rate eta of (17)",
    "friction": "joint friction (x the toolbox's data)",
    "tool_mass": "tool mass (kg)",
    "dze": "estimate beyond the surface dz_e (m)",
    "noise_std": "sensor noise (N)",
    "cutoff_hz": "sensor filter cut-off (Hz)",
}

#: The metrics the distribution table and the figure report.
METRICS: tuple[str, ...] = ("overshoot_pct", "settling_time", "band_motion_pct")

#: Their labels, with units.
LABELS: dict[str, str] = {
    "overshoot_pct": "overshoot at contact (%)",
    "settling_time": "settling into ±5 % (s)",
    "band_motion_pct": "largest deviation in the traverse (%)",
}


def _experiment_of(experiment: str, seed: int, fields: Mapping[str, float]):
    from . import experiments as ex

    if experiment not in ex.EXPERIMENTS:
        raise ValueError(f"unknown experiment {experiment!r}; known: {', '.join(ex.EXPERIMENTS)}")
    unknown = sorted(set(fields) - set(FIELDS))
    if unknown:
        raise ValueError(f"unknown field(s) {unknown}; known: {', '.join(FIELDS)}")
    base = ex.EXPERIMENTS[experiment]
    sensor = {k: fields[k] for k in ("noise_std", "cutoff_hz") if k in fields}
    changes = {k: v for k, v in fields.items() if k not in sensor}
    if "noise_std" in sensor:  # the contact threshold stays at ten times the noise, >= 1 N
        changes["contact_threshold"] = max(base.contact_threshold, 10.0 * sensor["noise_std"])
    sens = dataclasses.replace(base.sensor, seed=seed, **sensor)
    return ex.experiment(experiment, sensor=sens, **changes)


def design_bound(exp) -> float:
    """η* of the one-axis loop as implemented (:class:`~fti_analysis.design.ForceLoop`,
    TDC inner loop on the arm's inertia along z at the start pose) at the experiment's
    stiffness, sensor and tool.

    Parameters
    ----------
    exp : experiments.Experiment

    Returns
    -------
    float

    Examples
    --------
    >>> from fti_analysis.paper.experiments import experiment
    >>> round(design_bound(experiment("exp_flat")), 4)
    0.1407
    """
    from ..design import ForceLoop, Sensor
    from .experiments import force_axis_inertia
    from .parameters import IMPEDANCE_EXPERIMENT, T_EXPERIMENT

    mr, mhat = force_axis_inertia(exp)
    cut = exp.sensor.cutoff_hz
    loop = ForceLoop(
        IMPEDANCE_EXPERIMENT.m[2],
        IMPEDANCE_EXPERIMENT.b[2],
        T_EXPERIMENT,
        T=T_EXPERIMENT,
        sensor=Sensor(
            cutoff_hz=None if math.isinf(cut) else cut, delay_samples=exp.sensor.delay_samples
        ),
        inner="tdc",
        robot_mass=mr,
        model_mass=mhat,
    )
    return float(loop.eta_bound(exp.surface.ke))


def experiment_row(experiment: str, seed: int = 0, **fields: float) -> dict:
    """One Monte Carlo run: the experiment with ``fields`` changed and noise seed ``seed``.

    A sweep function for :func:`fti_analysis.sweep.run_sweep`.

    Parameters
    ----------
    experiment : str
        ``"exp_flat"`` or ``"exp_curved"``.
    seed : int
        The sensor noise seed (>= 0).
    **fields : float
        Keys of :data:`FIELDS`, absolute values.

    Returns
    -------
    dict
        The metrics of :func:`~fti_analysis.paper.experiments.experiment_metrics`, as
        it types them: ``overshoot_pct``, ``settling_time`` (None when the force does
        not settle before the traverse), ``settled`` (bool), ``settling_reason`` (None
        when settled, else why not), ``band_motion_pct``, ``rms_motion``,
        ``diverged`` (bool, with ``t_diverged`` and ``reason``: the metrics are then
        those of the part that ran), ``eta_bound`` (:func:`design_bound`) and
        ``unstable`` (bool: the run's η is at or above it).

    Raises
    ------
    ValueError
        For an unknown experiment or field, or a value its field refuses.
    """
    from .experiments import run_experiment

    exp = _experiment_of(experiment, seed, fields)
    # the compiled loop where it runs (fti_analysis.sim.simulate, backend="auto"): the
    # same floats as the Python loop, so the rows do not depend on which ran
    res = run_experiment(exp, backend="auto")
    m = res.metrics
    out = {
        "overshoot_pct": m["overshoot_pct"],
        "settling_time": m["settling_time"],
        "settled": m["settled"],
        "settling_reason": m["settling_reason"],
        "band_motion_pct": m["band_motion_pct"],
        "rms_motion": m["rms_motion"],
        "diverged": bool(res.diverged),
    }
    if res.diverged:
        out["t_diverged"] = float(res.t_diverged)
        out["reason"] = str(res.reason)
    bound = design_bound(exp)
    out["eta_bound"] = bound
    out["unstable"] = bool(exp.eta >= bound)
    return out


def montecarlo_params(experiment: str, vary: Mapping, n: int, seed: int) -> list[dict]:
    """The parameter sets of a Monte Carlo: ``n`` draws of ``vary`` and a noise seed each.

    Parameters
    ----------
    experiment : str
    vary : mapping of str to fti_analysis.sweep.Distribution
        Keys of :data:`FIELDS`.
    n : int
        Runs (>= 1).
    seed : int
        Seed of the draws (>= 0); the same seed gives the same sets on every machine.

    Returns
    -------
    list of dict
        Keyword arguments of :func:`experiment_row`.

    Examples
    --------
    >>> from fti_analysis.sweep import Distribution
    >>> ps = montecarlo_params("exp_flat", {"friction": Distribution("uniform", 0.5, 2.0)}, 2, 7)
    >>> sorted(ps[0]), ps[0]["experiment"]
    (['experiment', 'friction', 'seed'], 'exp_flat')
    """
    from ..sweep import sample_params
    from .experiments import EXPERIMENTS

    if experiment not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {experiment!r}; known: {', '.join(EXPERIMENTS)}")
    unknown = sorted(set(vary) - set(FIELDS))
    if unknown:
        raise ValueError(f"unknown field(s) {unknown}; known: {', '.join(FIELDS)}")
    return sample_params(vary, n, seed, base={"experiment": experiment}, seed_field="seed")


def montecarlo(
    experiment: str,
    vary: Mapping,
    n: int,
    seed: int,
    *,
    client: object = None,
    workers: int | None = None,
    store: str | Path | None = None,
    progress: bool | Callable[[dict], None] = False,
):
    """Run a Monte Carlo of an experiment on Dask (:func:`fti_analysis.sweep.run_sweep`).

    Parameters
    ----------
    experiment, vary, n, seed
        As :func:`montecarlo_params` takes them.
    client, workers, store, progress
        As :func:`fti_analysis.sweep.run_sweep` takes them.

    Returns
    -------
    fti_analysis.sweep.SweepResult
    """
    from .runs import sweep

    params = montecarlo_params(experiment, vary, n, seed)
    _build_before_the_workers(experiment)
    return sweep(
        experiment_row, params, client=client, workers=workers, store=store, progress=progress
    )


def _build_before_the_workers(experiment: str) -> None:
    """Compile the run's C once here (a 10-ms run) so that the workers find it on disk and
    only open it, instead of compiling it each, at once; nothing where it cannot compile."""
    from .experiments import experiment as named
    from .experiments import simulate_experiment

    simulate_experiment(named(experiment), 0.01, backend="auto")


def montecarlo_markdown(rows, experiment: str, vary: Mapping, seed: int) -> str:
    """The distribution table of a Monte Carlo, as markdown.

    Parameters
    ----------
    rows : sequence of dict
        The sweep's rows.
    experiment : str
    vary : mapping of str to Distribution
    seed : int

    Returns
    -------
    str
        What varied, then one line per metric (median, 5-95 % range, runs counted)
        and the shares of runs that settled, that the linear design calls unstable,
        that diverged and that failed.
    """
    from ..sweep import summarize

    s = summarize(rows, METRICS, flags=("settled", "unstable"))
    runs = s["runs"]
    varied = ", ".join(f"{k} ~ {d}" for k, d in vary.items()) or "nothing (noise seeds only)"
    lines = [
        f"Monte Carlo of {experiment}: {runs['n']} runs, seed {seed}; varied: {varied}",
        "",
        "| metric | median | 5-95 % range | runs |",
        "|---|---|---|---|",
    ]
    for m in METRICS:
        st = s[m]
        note = " (settled runs)" if m == "settling_time" else ""
        lines.append(
            f"| {LABELS[m]} | {st['median']:.3g} | {st['p5']:.3g} - {st['p95']:.3g} | "
            f"{st['n']}{note} |"
        )
    lines += [
        "",
        "| share of runs | |",
        "|---|---|",
        f"| settled before the traverse | {100 * runs['settled']:.0f} % |",
        f"| unstable by the one-axis design bound (eta >= eta*) | {100 * runs['unstable']:.0f} % |",
        f"| diverged | {100 * runs['diverged']:.0f} % |",
        f"| failed (raised) | {100 * runs['failed']:.0f} % |",
    ]
    return "\n".join(lines)


def montecarlo_figure(rows):
    """Histograms of :data:`METRICS` over a Monte Carlo's rows.

    Parameters
    ----------
    rows : sequence of dict

    Returns
    -------
    matplotlib.figure.Figure
    """
    from ..sweep import histogram_figure

    return histogram_figure(rows, METRICS, LABELS)
