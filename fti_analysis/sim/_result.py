"""SimulationResult: one run of the general simulator, with named signals; its metrics.

One frozen result type for every arm (after python-control's ``TimeResponseData``):
named signals sampled at the control period, the divergence report, ``to_dict()``,
``to_pandas()`` and ``plot()``; :func:`force_metrics` measures the force tracking.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validation import positive_float

__all__ = ["SimulationResult", "SimulationDiverged", "force_metrics", "window_metrics"]


class SimulationDiverged(RuntimeError):
    """Raised by :func:`simulate` with ``raise_on_divergence=True`` when a run diverges.

    Parameters
    ----------
    t : float
        When the run diverged (s).
    reason : str
        Why (the limit that was crossed).
    """

    def __init__(self, t: float, reason: str) -> None:
        super().__init__(f"simulation diverged at t = {t:.4f} s: {reason}")
        self.t = t
        self.reason = reason


@dataclass(frozen=True)
class SimulationResult:
    """One run, sampled at the controller period (the part that ran, if it diverged).

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Sample times (s).
    q, qd, tau : numpy.ndarray, shape (N, n)
        Joint angles (rad), velocities (rad/s), torque held over the next period (N m).
    x : numpy.ndarray, shape (N, 3)
        TCP position (m), base frame.
    f : numpy.ndarray, shape (N, 3)
        True force the robot exerts on the environment at the TCP (N), base frame.
    f_meas : numpy.ndarray, shape (N, 3)
        The sensor's reading the controller used (N).
    fd : numpy.ndarray, shape (N,)
        Desired pressing force along ``direction`` (N).
    omega : numpy.ndarray, shape (N,)
        Adaptive term Omega of (17) (m/s).
    contact : numpy.ndarray of bool, shape (N,)
        The controller's contact flag.
    direction : tuple of 3 float
        The controller's unit force direction.
    diverged : bool
        Whether the run stopped early.
    t_diverged : float or None
        When (s): the first bad sample.
    reason : str or None
        Why.
    params : dict
        Whatever the caller stored.
    extra : numpy.ndarray or None, shape (N, k)
        What ``record=`` of :func:`~fti_analysis.sim.simulate` returned at each
        sample; None without it.
    backend : dict
        Which loop ran: ``{"name": "python"}`` (with ``"fallback"``, the reason, where
        the compiled loop was asked for and could not run), or ``{"name":
        "compiled", "cache", "compile_s", "load_s", "setup_s", "run_s"}``; ``{}`` for a
        result made otherwise.

    Notes
    -----
    The arrays are read-only.  ``f_press`` and ``f_press_meas`` are the true and
    measured pressing forces ``f . direction``.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    x: np.ndarray
    f: np.ndarray
    f_meas: np.ndarray
    fd: np.ndarray
    omega: np.ndarray
    contact: np.ndarray
    direction: tuple = (0.0, 0.0, -1.0)
    diverged: bool = False
    t_diverged: float | None = None
    reason: str | None = None
    params: dict = field(default_factory=dict)
    extra: np.ndarray | None = None
    backend: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        names = ["t", "q", "qd", "tau", "x", "f", "f_meas", "fd", "omega", "contact"]
        for name in names + ([] if self.extra is None else ["extra"]):
            arr = np.array(getattr(self, name))
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    def __repr__(self) -> str:
        status = (
            f"diverged at t = {self.t_diverged:.4g} s: {self.reason}"
            if self.diverged
            else "completed"
        )
        n = self.q.shape[1] if self.q.ndim == 2 else 0
        end = float(self.t[-1]) if self.t.size else 0.0
        return f"SimulationResult(n={n}, samples={self.t.size}, t_end={end:g}, {status})"

    @property
    def f_press(self) -> np.ndarray:
        """True pressing force ``f . direction`` (N), shape (N,)."""
        return self.f @ np.array(self.direction)

    @property
    def f_press_meas(self) -> np.ndarray:
        """Measured pressing force ``f_meas . direction`` (N), shape (N,)."""
        return self.f_meas @ np.array(self.direction)

    def metrics(self, **kwargs: Any) -> dict[str, float | bool | str | None]:
        """:func:`force_metrics` of this run (keyword arguments passed on).

        Parameters
        ----------
        **kwargs
            Passed on to :func:`force_metrics`.
        """
        return force_metrics(self, **kwargs)

    def to_dict(self) -> dict[str, np.ndarray]:
        """The signals as flat named columns (``q0``.., ``x_x``.., ``f_z`` ...).

        Returns
        -------
        dict of str to numpy.ndarray
            One 1-D array per column, all of length N.
        """
        out: dict[str, np.ndarray] = {"t": self.t}
        n = self.q.shape[1] if self.q.ndim == 2 else 0
        for name in ("q", "qd", "tau"):
            arr = getattr(self, name)
            for j in range(n):
                out[f"{name}{j}"] = arr[:, j]
        for name in ("x", "f", "f_meas"):
            arr = getattr(self, name)
            for j, ax in enumerate("xyz"):
                out[f"{name}_{ax}"] = arr[:, j]
        out["f_press"] = self.f_press
        out["f_press_meas"] = self.f_press_meas
        out["fd"] = self.fd
        out["omega"] = self.omega
        out["contact"] = self.contact
        return out

    def to_pandas(self):
        """The signals as a ``pandas.DataFrame`` indexed by time (columns of :meth:`to_dict`).

        Returns
        -------
        pandas.DataFrame

        Raises
        ------
        ImportError
            If pandas is not installed (it is not a dependency of fti-analysis; use
            :meth:`to_dict` for the same columns as numpy arrays).
        """
        try:
            import pandas as pd
        except ImportError as exc:
            raise ImportError(
                "SimulationResult.to_pandas needs pandas, which is not installed "
                "(pip install pandas); to_dict() gives the same columns as numpy arrays"
            ) from exc
        d = self.to_dict()
        t = d.pop("t")
        return pd.DataFrame(d, index=pd.Index(t, name="t"))

    def plot(self, ax=None, *, fig=None):
        """Pressing force (true, measured, desired), Omega and TCP motion along the force.

        As python-control's plots: draws into ``ax``, else into ``fig``, else into
        pyplot's current figure (``plt.gcf()``), so that ``plt.savefig`` and
        ``plt.show`` see it.  A figure without axes gets three stacked ones; a figure
        with exactly three axes is drawn over (to compare runs); a current figure
        with other axes is left alone and a new pyplot figure (7 x 6 in) is made.
        Every curve is labelled and in its panel's legend.

        Parameters
        ----------
        ax : sequence of 3 matplotlib Axes, optional
            Where to draw: pressing force, Omega, TCP position.
        fig : matplotlib.figure.Figure, optional
            The figure to draw in, when ``ax`` is not given: one without axes, or
            with exactly three.

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn in (the current pyplot figure unless ``ax`` or ``fig``
            says otherwise).

        Raises
        ------
        ValueError
            If ``ax`` is not three Axes, or ``fig`` has axes but not three.

        Examples
        --------
        >>> import matplotlib.pyplot as plt
        >>> t = np.linspace(0.0, 1.0, 11)
        >>> z3 = np.zeros((11, 3))
        >>> res = SimulationResult(t, z3, z3, z3, z3, z3, z3, 20.0 + 0 * t, 0 * t, t > 0.5)
        >>> fig = res.plot()
        >>> fig is plt.gcf(), len(fig.axes)      # plt.savefig(...) now writes it
        (True, 3)
        >>> plt.close(fig)
        """
        fig, ax = _figure_axes(ax, fig, 3, figsize=(7.0, 6.0), sharex=True)
        t = self.t
        ax[0].plot(t, self.f_press, label="true")
        ax[0].plot(t, self.f_press_meas, lw=0.7, alpha=0.7, label="measured")
        ax[0].plot(t, self.fd, "k--", lw=1.0, label="$f_d$")
        ax[0].set_ylabel("pressing force (N)")
        ax[1].plot(t, self.omega, label=r"$\Omega$")
        ax[1].set_ylabel(r"$\Omega$ (m/s)")
        ax[2].plot(t, 1e3 * (self.x @ np.array(self.direction)), label="TCP along n")
        ax[2].set_ylabel("TCP along n (mm)")
        ax[2].set_xlabel("t (s)")
        for a in ax:
            a.legend(loc="best", fontsize=8)
        if self.diverged:
            ax[0].set_title(f"diverged at t = {self.t_diverged:.4g} s: {self.reason}")
        return fig


def _figure_axes(ax, fig, n: int, figsize: tuple[float, float], **subplots: Any):
    """:func:`fti_analysis._plotting.figure_axes`, stacked in a column."""
    from .._plotting import figure_axes

    return figure_axes(ax, fig, n, figsize, stacked=True, layout="constrained", **subplots)


def force_metrics(
    result: SimulationResult,
    *,
    band: float = 0.05,
    window: float = 1.0,
    peak_window: float = 1.0,
    measured: bool = False,
) -> dict[str, float | bool | str | None]:
    """Force-tracking numbers of a run, on the part that ran.

    Parameters
    ----------
    result : SimulationResult
    band : float
        Settling band, a fraction of f_d in (0, 1) (default 5 %).
    window : float
        Length (s), > 0, of the final window of the errors (default 1 s).
    peak_window : float
        Window (s), > 0, after first contact in which the peak is taken.
    measured : bool
        Measure the sensor's reading instead of the true force.

    Returns
    -------
    dict
        ``t_end`` (last sample, s); ``t_contact`` (first contact, s);
        ``overshoot_pct`` = 100 (peak - f_d) / f_d within ``peak_window``;
        ``settled`` (bool: the force is inside ``band f_d`` at the last sample);
        ``settling_time`` (float, s from contact to the first sample after which
        ``|f - f_d| <= band f_d`` to the end of the run; None when not settled, never
        a number then); ``settling_reason`` (None when settled, else why not: ``"no
        contact"``, ``"no sample"`` or ``"outside the band at the end of the run"``);
        ``mean_abs_error``, ``max_abs_error``, ``rms_error`` (N) of ``|f - f_d|``
        over the last ``window`` s of the part that ran (in contact or not);
        ``peak_force`` (N, the largest pressing force); ``contact_losses``;
        ``t_diverged`` for a diverged run.  NaN where undefined (the contact numbers
        of a run that never touched; everything for a run without a sample).

    Raises
    ------
    ValueError
        For parameters out of range.
    """
    band = positive_float("band", band)
    if band >= 1.0:
        raise ValueError(f"band must be a fraction of f_d in (0, 1), got {band!r}")
    window = positive_float("window", window)
    peak_window = positive_float("peak_window", peak_window)
    nan = math.nan
    out = dict(
        t_end=nan,
        t_contact=nan,
        overshoot_pct=nan,
        settling_time=None,
        settled=False,
        settling_reason="no sample",
        mean_abs_error=nan,
        max_abs_error=nan,
        rms_error=nan,
        peak_force=nan,
        contact_losses=nan,
    )
    if result.diverged:
        out["t_diverged"] = float(result.t_diverged)
    t = result.t
    if t.size == 0:
        return out
    out["t_end"] = float(t[-1])
    f = result.f_press_meas if measured else result.f_press
    fd = result.fd
    e = np.abs(f - fd)
    last = t >= t[-1] - window
    out["mean_abs_error"] = float(np.mean(e[last]))
    out["max_abs_error"] = float(np.max(e[last]))
    out["rms_error"] = float(np.sqrt(np.mean(e[last] ** 2)))
    out["peak_force"] = float(np.max(f))
    idx = np.nonzero(result.contact)[0]
    if idx.size == 0:
        out["settling_reason"] = "no contact"
        return out
    i0 = int(idx[0])
    tc = float(t[i0])
    fd0 = float(fd[i0])
    out["t_contact"] = tc
    if fd0 > 0.0:
        w = (t >= tc) & (t <= tc + peak_window)
        out["overshoot_pct"] = float(100.0 * (np.max(f[w]) - fd0) / fd0)
    after = np.arange(t.size) >= i0
    outside = np.nonzero(after & (e > band * fd0))[0]
    if outside.size == 0 or outside[-1] + 1 < t.size:
        back = float(t[outside[-1] + 1]) if outside.size else tc
        out.update(settling_time=back - tc, settled=True, settling_reason=None)
    else:
        out["settling_reason"] = "outside the band at the end of the run"
    c = result.contact[i0:].astype(int)
    out["contact_losses"] = float(np.sum(np.diff(c) < 0))
    return out


def window_metrics(
    res: Any,
    settle: float = 0.5,
    band: float = 2.0,
    windows: dict[str, tuple[float, float]] | None = None,
) -> dict[str, float | bool | str | None]:
    """Force-tracking metrics of a run along one force axis, with named time windows.

    The metrics of the Sec. VII simulations (:func:`fti_analysis.paper.scenarios.run`):
    where :func:`force_metrics` reports the settling in a fraction of f_d and the
    final window, these report the error ``fd - fe`` in newtons over windows the
    caller names (the flat part, the flanks of a crack or burr, the last 2 s).

    Parameters
    ----------
    res
        A result with the arrays ``t``, ``fd``, ``f_press`` (the true pressing force, the
        paper's f_e), ``contact`` and ``diverged``/``t_diverged``, e.g. a
        :class:`SimulationResult` or :class:`fti_analysis.paper.scenarios.ScenarioResult`.
    settle : float
        Time after first contact after which the error counts as steady (s).
    band : float
        Error band (N) for the settling time.
    windows : dict, optional
        Named time windows ``(t0, t1)``; for each, ``max_dev_<name>`` (largest
        ``|fd - fe|``), ``mean_err_<name>`` (mean of ``fd - fe``), ``osc_<name>``
        (half the peak-to-peak of the error) and ``rms_<name>`` are reported.

    Returns
    -------
    dict
        ``t_contact`` (first contact, s), ``overshoot`` (peak ``fe - fd`` in the
        first 0.5 s of contact, N), ``settled`` (bool: the error is within ``band`` at
        the last sample), ``settling_time`` (float, s after contact until the error
        stays within ``band``; None when not settled, never a number then),
        ``settling_reason`` (None when settled, else ``"no contact"`` or ``"outside
        the band at the end of the run"``), ``rms_error`` (RMS of ``fd - fe`` from
        ``t_contact + settle`` on, N), ``max_error`` (largest ``|fd - fe|`` there),
        ``contact_losses`` (how often contact was lost after first contact), plus the
        window metrics.  NaN where undefined (no contact).
    """
    out: dict[str, float | bool | str | None] = {}
    t, err = res.t, res.fd - res.f_press
    idx = np.nonzero(res.contact)[0]
    if idx.size == 0:
        out.update(
            t_contact=math.nan,
            overshoot=math.nan,
            settling_time=None,
            settled=False,
            settling_reason="no contact",
            rms_error=math.nan,
            max_error=math.nan,
            contact_losses=math.nan,
        )
    else:
        tc = float(t[idx[0]])
        out["t_contact"] = tc
        w = (t >= tc) & (t < tc + 0.5)
        out["overshoot"] = float(np.max(res.f_press[w] - res.fd[w]))
        outside = np.nonzero((t >= tc) & (np.abs(err) > band))[0]
        if outside.size and outside[-1] == t.size - 1:
            out.update(
                settling_time=None,
                settled=False,
                settling_reason="outside the band at the end of the run",
            )
        else:
            ts = float(t[outside[-1]] - tc) if outside.size else 0.0
            out.update(settling_time=ts, settled=True, settling_reason=None)
        s = t >= tc + settle
        out["rms_error"] = float(np.sqrt(np.mean(err[s] ** 2))) if s.any() else math.nan
        out["max_error"] = float(np.max(np.abs(err[s]))) if s.any() else math.nan
        c = res.contact[idx[0] :].astype(int)
        out["contact_losses"] = float(np.sum(np.diff(c) < 0))
    for name, (t0, t1) in (windows or {}).items():
        w = (t >= t0) & (t < t1)
        if not w.any():
            for key in ("max_dev", "mean_err", "osc", "rms"):
                out[f"{key}_{name}"] = math.nan
            continue
        e = err[w]
        out[f"max_dev_{name}"] = float(np.max(np.abs(e)))
        out[f"mean_err_{name}"] = float(np.mean(e))
        out[f"osc_{name}"] = float(0.5 * (np.max(e) - np.min(e)))
        out[f"rms_{name}"] = float(np.sqrt(np.mean(e**2)))
    if res.diverged:
        out["t_diverged"] = float(res.t_diverged)
    return out
