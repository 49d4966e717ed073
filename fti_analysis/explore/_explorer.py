"""Explorer: sliders for the force loop, and every 1-D view redrawn on each move."""

from __future__ import annotations

import html
import math
import threading
import time
from contextlib import contextmanager

import numpy as np

from ..design import UPDATES
from ..stability import ZETA_OSCILLATORY
from ._controls import CountSlider, LogSlider, NumberBox
from ._evaluate import DELAY_SEARCH, _check_options, evaluate
from ._settings import (
    GAIN_NAMES,
    GAIN_SYMBOLS,
    INNERS,
    LAW_LABELS,
    LAWS,
    PERIODIC_LAWS,
    LoopSettings,
)
from ._tasks import RobotTask
from ._views import LoopViews, RobotView

__all__ = ["Explorer", "PROGRESS_INTERVAL"]

#: Seconds between two progress-bar updates of a robot run (at most).
PROGRESS_INTERVAL = 0.2

_VERDICT_COLOUR = {"stable": "#1a7f37", "oscillatory": "#9a6700", "unstable": "#cf222e"}


def _fmt(v: float, unit: str = "", digits: int = 4) -> str:
    if v == math.inf:
        return "∞"
    return f"{v:.{digits}g}{unit}"


def _step_text(r) -> str:
    if r.diverged_at is not None:
        return f"diverges (cut at {r.diverged_at:.3g} s)"
    settle = "not within the window" if r.settling == math.inf else f"{r.settling:.3g} s"
    return f"overshoot {r.overshoot:.1f} %, 2 % settling {settle}"


def _crack_text(r) -> str:
    if r.diverged_at is not None:
        return f"diverges (cut at {r.diverged_at:.3g} s)"
    lost = (
        "stays in contact"
        if r.contact_lost_at is None
        else f"<b>contact lost</b> at {r.contact_lost_at:.3g} s"
    )
    return (
        f"{r.depth * 100:.3g} cm, {r.flank_time:.3g} s a flank: peak |f_e - f_d| "
        f"{r.peak:.3g} N, {lost}"
    )


def _duration(t: float) -> str:
    return f"{t * 1e3:.3g} ms" if t < 1.0 else f"{t:.3g} s"


def _approach_text(st: dict) -> str:
    """The approach row: the impact, the contact losses and the outcome, the speed limit."""
    s, r = st["settings"], st["approach"]
    if r is None:
        return f"not computed: {html.escape(st['approach_error'])}"
    v = f"at {_fmt(1e3 * s.approach_speed, ' mm/s', 3)}"
    if r.outcome == "diverges":
        return f"{v}: diverges (cut at {r.diverged_at:.3g} s)"
    if r.contact_losses:
        first = r.contact_loss_times[0] - r.impact_time
        lost = (
            f"<b>contact lost</b> {r.contact_losses}× (first {_duration(first)} after the "
            f"impact, {_duration(r.time_off_wall)} off the wall)"
        )
    else:
        lost = "stays in contact"
    out = f"{v}: peak {r.peak_force:.4g} N, {lost}, {r.outcome}"
    if r.outcome == "bounces":
        if r.cycle is not None:
            c = r.cycle
            out += f" (cycle of {c.period:.3g} s, {'stable' if c.stable else 'unstable'})"
        elif r.bounce_interval is not None:
            out += f" (every {r.bounce_interval:.3g} s)"
    lim = st["approach_limit"]
    if lim == 0.0:
        limit = "none: contact is lost at every speed"
    elif lim == math.inf:
        limit = "∞ (no speed the search tries loses contact)"
    else:
        limit = (
            f"{_fmt(1e3 * lim, ' mm/s', 4)} ({_fmt(st['approach_margin'], '× the approach', 3)})"
        )
    return f"{out}; speed limit at k_e {limit}"


class _Cancelled(Exception):
    pass


class Explorer:
    """An interactive design explorer for the force loop (ipywidgets).

    Every change of a control recomputes :func:`~fti_analysis.explore.evaluate` for the
    new :class:`LoopSettings` and redraws, together, the z-plane poles, η*(k_e) over
    the range with the Taylor bound (32) and the chosen η, the exact discrete force
    step and crack responses, the approach and impact at the chosen approach speed
    (the contact force with its contact losses marked, the outcome, the peak and the
    speed limit), and the verdict with its margins.  A button runs the
    robot task (if any) in a background thread with a progress bar, then plots its
    force next to the 1-D prediction.

    A dropdown (:attr:`law_control`) selects the force-axis law (:data:`LAWS`): for a
    law other than the paper's the same views come from its
    :class:`~fti_analysis.design.LawLoop` (:func:`evaluate`), the η slider is the law's
    gain (σ, K_I, δ1, η, k_i) and its labels say so, the Taylor line and the approach
    view are left out (the paper's law's), the ``n_lam`` and ``update`` controls are
    disabled for the laws without an adaptation period, and the robot button says
    that the robot run covers the paper's law only.  Each law keeps its own gain: a
    law selected for the first time starts at its design
    (:meth:`LawLoop.design <fti_analysis.design.LawLoop.design>` over the range at
    ``zeta_min``; half the bound where no gain meets ``zeta_min``; the slider's value
    where the bound is 0 or infinite), and a law selected again at the gain it was
    left at.

    Parameters
    ----------
    settings : LoopSettings
        The starting point (see :meth:`preset` for the paper's), with η > 0 (the η
        slider is logarithmic).
    task : RobotTask, "puma560" or None
        What "simulate on the robot" runs (:class:`ArmTask` or :class:`ScenarioTask`).
        Default ``"puma560"``: the six-axis PUMA 560 of Sec. VIII pressing on the flat
        surface (:meth:`ArmTask.from_experiment`, built at the first run); None: no
        robot (the button is disabled).
    zeta_min : float
        Damping below which a stable setting is "oscillatory", 0 < zeta_min < 1
        (default :data:`~fti_analysis.stability.ZETA_OSCILLATORY`, 0.2, as
        :func:`~fti_analysis.stability.stability_verdict` and
        :meth:`fti_analysis.design.ForceLoop.design`; 0.3 before).
    response_time : float
        Length of the step response (s), > 0.
    crack_depth, crack_flank : float
        The crack of the crack response, > 0: default the paper's, 0.02 m and 1 s a
        flank.
    approach_time : float
        Length of the approach response (s), > 0, beyond the impact (default 2).
    title : str, optional
        A heading.

    Attributes
    ----------
    controls : dict
        Name -> widget: ``m``, ``b``, ``ke_min``, ``ke_max``, ``ke``, ``rate_hz``,
        ``n_lam``, ``update``, ``filter``, ``cutoff_hz``, ``delay``, ``eta``, ``fd``,
        ``inner``, ``approach_speed`` (m/s) and the button ``simulate`` (the law's
        dropdown is :attr:`law_control`).  Setting a
        ``value`` updates the views, from a script as from the browser.  A value is
        never clamped nor truncated:
        a number the parameter can take but outside a slider's range is kept exactly
        and widens that slider's range; what a control cannot hold (a string, a
        bool, NaN, infinity, a number <= 0 on the logarithmic sliders, a
        non-integer, ``n_lam`` below 1 or ``delay`` below 0) is refused with
        a ValueError or TypeError naming the parameter, and the control keeps its
        value; a setting the loop refuses (``ke_min`` above ``ke_max``, ``fd <= 0``,
        a rate beyond :class:`~fti_analysis.design.ForceLoop`'s range, ...) is shown
        as "setting refused" with ``state["error"]`` and the views keep the last
        good numbers.  (In the browser the front end itself keeps a value typed
        into a slider's readout within the slider's range: type a value beyond it
        from a script, or into the f_d box, which has no range.)
    state : dict
        The current numbers: everything :func:`evaluate` returns (``eta_bound``,
        ``poles``, ``verdict``, ``step``, ``crack``, ``approach``, ``approach_limit``,
        ...), plus ``error`` (None, or
        the message of a setting the loop refuses), ``message`` (the HTML shown) and
        ``robot`` (the last :class:`RobotRun`, or None).
    law_control : ipywidgets.Dropdown
        The law (a value of :data:`LAWS`; the options' labels are
        :data:`LAW_LABELS`).  Setting its ``value`` updates the views as a control does.
    widget : ipywidgets.Widget
        The whole app (displaying the explorer displays it).

    Examples
    --------
    >>> ex = Explorer.preset("fig8")
    >>> round(ex.state["eta_bound"], 4), ex.state["verdict"]
    (0.7879, 'stable')
    >>> ex.controls["eta"].value = 0.9
    >>> ex.state["verdict"]
    'unstable'
    """

    def __init__(
        self,
        settings: LoopSettings,
        task: RobotTask | str | None = "puma560",
        *,
        zeta_min: float = ZETA_OSCILLATORY,
        response_time: float = 1.0,
        crack_depth: float = 0.02,
        crack_flank: float = 1.0,
        approach_time: float = 2.0,
        title: str | None = None,
    ) -> None:
        import ipywidgets as w

        if not isinstance(settings, LoopSettings):
            raise TypeError(f"settings must be a LoopSettings, got {type(settings).__name__}")
        if task is not None and task != "puma560" and not isinstance(task, RobotTask):
            raise TypeError(
                f"task must be a RobotTask, 'puma560' or None, got {type(task).__name__}: {task!r}"
            )
        if title is not None and not isinstance(title, str):
            raise TypeError(f"title must be a str or None, got {type(title).__name__}: {title!r}")
        # zeta_min in (0, 1), the others positive: each refused by its name
        self._opts = _check_options(
            zeta_min, response_time, crack_depth, crack_flank, approach_time
        )
        if settings.eta == 0.0:
            raise ValueError(
                "eta must be > 0 in the explorer (its η slider is logarithmic and cannot "
                "show 0), got settings.eta=0.0; evaluate(settings) computes η = 0"
            )
        evaluate(settings, **self._opts)  # refuse a bad start at once (ValueError)
        self.task = task
        self._base = settings
        self._hold = False
        self._views = LoopViews()
        self._robot_view = RobotView()
        self._thread: threading.Thread | None = None
        self._cancel = False
        self.progress_log: list[tuple[float, float]] = []
        s = settings
        style = {"description_width": "7.5em"}
        layout = w.Layout(width="25em")

        def logs(name, value, decades, desc, fmt=".4g"):
            c = math.log10(value)
            return LogSlider(
                name,
                value=value,
                base=10,
                min=c - decades,
                max=c + decades,
                step=0.005,
                description=desc,
                readout_format=fmt,
                continuous_update=False,
                style=style,
                layout=layout,
            )

        def ints(name, value, lo, hi, desc):
            return CountSlider(
                name,
                lo,
                value=value,
                min=lo,
                max=hi,
                description=desc,
                continuous_update=False,
                style=style,
                layout=layout,
            )

        ctl = {
            "m": logs("m", s.m, 1.0, "m (kg)"),
            "b": logs("b", s.b, 1.5, "b (N s/m)"),
            "ke_min": logs("ke_min", s.ke_min, 1.5, "k_e min", ".3s"),
            "ke_max": logs("ke_max", s.ke_max, 1.5, "k_e max", ".3s"),
            "ke": logs("ke", s.ke, 1.5, "k_e nominal", ".3s"),
            "rate_hz": logs("rate_hz", s.rate_hz, 1.0, "rate (Hz)", ".3s"),
            "n_lam": ints("n_lam", s.n_lam, 1, max(20, 4 * s.n_lam), "λ / T"),
            "update": w.ToggleButtons(
                options=list(UPDATES), value=s.update, description="update", style=style
            ),
            "filter": w.Checkbox(value=s.cutoff_hz is not None, description="sensor filter"),
            "cutoff_hz": logs(
                "cutoff_hz", s.cutoff_hz or min(31.25, 0.25 * s.rate_hz), 1.0, "cut-off (Hz)"
            ),
            "delay": ints("delay", s.delay, 0, max(8, 2 * s.delay), "delay (ticks)"),
            "eta": LogSlider(
                "eta",
                value=s.eta,
                base=10,
                min=-4,
                max=0.5,
                step=0.005,
                description="η",
                readout_format=".4g",
                continuous_update=False,
                style=style,
                layout=layout,
            ),
            "approach_speed": logs(
                "approach_speed", s.approach_speed, 1.5, "v approach (m/s)", ".3g"
            ),
            "fd": NumberBox(
                "fd",
                value=s.fd,
                description="f_d (N)",
                style=style,
                layout=w.Layout(width="16em"),
            ),
            "inner": w.ToggleButtons(
                options=list(INNERS),
                value=s.inner,
                description="inner loop",
                style=style,
                disabled=s.robot_mass is None,
            ),
            "simulate": w.Button(
                description="simulate on the robot",
                icon="play",
                disabled=task is None,
                layout=w.Layout(width="16em"),
            ),
        }
        self.controls = ctl
        for name, c in ctl.items():
            if name != "simulate":
                c.observe(self._on_change, names="value")
        self.law_control = w.Dropdown(
            options=[(LAW_LABELS[name], name) for name in LAWS],
            value=s.law,
            description="force law",
            style=style,
            layout=layout,
        )
        self.law_control.observe(self._on_law, names="value")
        #: each law's gain, as it was left (a law selected again gets it back)
        self._gains = {s.law: s.eta}
        self._law_controls(s.law)
        ctl["simulate"].on_click(lambda _: self.run_robot())
        self._image = w.Image(format="png", layout=w.Layout(width="100%", max_width="768px"))
        self._message = w.HTML()
        self._message.add_class("fti-verdict")
        self._bar = w.FloatProgress(value=0.0, min=0.0, max=1.0, description="robot run")
        self._robot_status = w.HTML()
        self._robot_status.add_class("fti-robot-status")
        self._robot_image = w.Image(format="png", layout=w.Layout(width="100%", max_width="768px"))
        self._robot_run = None  # the last RobotRun (written by the worker thread)
        self.state: dict = {"robot": None, "error": None}
        head = [w.HTML(f"<h3>{html.escape(title)}</h3>")] if title else []
        left = w.VBox(
            [
                w.HTML("<b>law</b>"),
                self.law_control,
                w.HTML("<b>impedance</b>"),
                ctl["m"],
                ctl["b"],
                w.HTML("<b>environment</b>"),
                ctl["ke_min"],
                ctl["ke_max"],
                ctl["ke"],
                w.HTML("<b>implementation</b>"),
                ctl["rate_hz"],
                ctl["n_lam"],
                ctl["update"],
                ctl["filter"],
                ctl["cutoff_hz"],
                ctl["delay"],
                ctl["inner"],
                w.HTML("<b>adaptation</b>"),
                ctl["eta"],
                ctl["fd"],
                w.HTML("<b>approach</b>"),
                ctl["approach_speed"],
            ]
        )
        left.layout = w.Layout(flex="0 0 auto", min_width="26em")
        right = w.VBox([self._message, self._image], layout=w.Layout(flex="1 1 auto"))
        robot = w.VBox(
            [w.HBox([ctl["simulate"], self._bar]), self._robot_status, self._robot_image]
        )
        self.widget = w.VBox([*head, w.HBox([left, right]), robot])
        self.update()

    # ------------------------------------------------------------------ presets
    @classmethod
    def preset(cls, name: str, **kwargs) -> Explorer:
        """The explorer on one of the paper's designs, with its robot task.

        ``"fig8"``: Sec. VII-C, Fig. 8 (the crack, (51), η = 0.3, 1 kHz, λ = 5 ms) on
        the three-link arm.  ``"exp_flat"``: Sec. VIII's flat-surface experiment
        (the z axis, 200 Hz, the JR3-like sensor) on the six-axis PUMA 560.

        Parameters
        ----------
        name : {"fig8", "exp_flat"}
            The design (:data:`PRESETS`).
        **kwargs
            Passed on to :class:`Explorer`, over the preset's own options
            (``task=None``: no robot run).
        """
        from ._presets import preset

        settings, task, opts = preset(name)
        task = kwargs.pop("task", task)
        opts.update(kwargs)
        return cls(settings, task, **opts)

    # ------------------------------------------------------------------ reading
    def settings(self) -> LoopSettings:
        """The :class:`LoopSettings` the controls show now (raises if they are refused)."""
        c = self.controls
        return self._base.replace(
            m=c["m"].value,
            b=c["b"].value,
            ke_min=c["ke_min"].value,
            ke_max=c["ke_max"].value,
            ke=c["ke"].value,
            rate_hz=c["rate_hz"].value,
            n_lam=c["n_lam"].value,
            update=c["update"].value,
            cutoff_hz=c["cutoff_hz"].value if c["filter"].value else None,
            delay=c["delay"].value,
            eta=c["eta"].value,
            fd=c["fd"].value,
            inner=c["inner"].value,
            approach_speed=c["approach_speed"].value,
            law=self.law_control.value,
        )

    @contextmanager
    def hold(self):
        """Change several controls with one update at the end.

        Examples
        --------
        >>> ex = Explorer.preset("fig8")
        >>> with ex.hold():
        ...     ex.controls["ke_min"].value = 1e4
        ...     ex.controls["ke_max"].value = 2e5
        >>> round(ex.state["eta_bound"], 4)        # down from 0.7879 over 4e4..8e4
        0.7509
        """
        self._hold = True
        try:
            yield self
        finally:
            self._hold = False
            self.update()

    # ------------------------------------------------------------------ updating
    def _on_change(self, change) -> None:
        if not self._hold:
            self.update()

    def _law_controls(self, law: str) -> None:
        """The gain slider's name and the period controls' state for the law."""
        c = self.controls
        c["eta"].description = GAIN_SYMBOLS[GAIN_NAMES[law]]
        periodic = law in PERIODIC_LAWS
        c["n_lam"].disabled = not periodic
        c["update"].disabled = not periodic

    def _start_gain(self, law: str) -> float | None:
        """A law's first gain: its design over the range, else half its bound (None:
        keep the slider's value, or the setting is refused and the page will say why)."""
        lo, hi = self.controls["ke_min"].value, self.controls["ke_max"].value
        zeta_min = self._opts["zeta_min"]
        try:
            # built at gain 0: LawLoop.design searches up to GAIN_CAP times the law's own
            # gain (1 at 0), so the slider's value, another law's gain, must not set it
            s = self.settings().replace(law=law, eta=0.0)
            if law == "jung":  # ForceLoop's design (its inner loop may be "tdc")
                d = s.loop().design(lo, hi, zeta_min)
                gain, bound = d.eta, d.eta_star
            else:
                d = s.law_loop().design(lo, hi, zeta_min)
                gain, bound = d.gain, d.gain_bound
        except (ValueError, TypeError):
            return None
        if d.feasible and gain is not None and gain > 0:
            return float(gain)
        if 0.0 < bound < math.inf:
            return 0.5 * float(bound)
        return None

    def _on_law(self, change) -> None:
        old, new = change["old"], change["new"]
        self._gains[old] = self.controls["eta"].value
        held = self._hold
        self._hold = True  # one update for the law, its gain and its controls
        try:
            self._law_controls(new)
            gain = self._gains.get(new)
            if gain is None:
                gain = self._start_gain(new)
            if gain is not None:
                self.controls["eta"].value = gain
        finally:
            self._hold = held
        if not held:
            self.update()

    def update(self) -> None:
        """Recompute every number and redraw every 1-D view from the controls."""
        try:
            s = self.settings()
            st = evaluate(s, **self._opts)
        except (ValueError, TypeError) as exc:
            self.state["error"] = str(exc)
            self._message.value = (
                f'<div style="color:#cf222e"><b>setting refused:</b> {html.escape(str(exc))}</div>'
            )
            self.state["message"] = self._message.value
            return
        self.state = dict(st, error=None, robot=self._robot_run)
        self._image.value = self._views.update(st)
        self._message.value = self._verdict_html(st)
        self.state["message"] = self._message.value

    @staticmethod
    def _verdict_html(st: dict) -> str:
        s = st["settings"]
        if st.get("law", "jung") != "jung":
            return Explorer._law_verdict_html(st)
        dm = st["delay_margin"]
        if dm < 0:
            delay = "none (unstable)"
        elif dm >= DELAY_SEARCH:
            delay = f"≥ {DELAY_SEARCH} ticks"
        else:
            delay = f"{dm} ticks ({dm * s.T * 1e3:.3g} ms)"
        rows = [
            (
                "η* over the range",
                f'<span class="fti-eta-star">{st["eta_bound"]:.4f}</span>'
                f" (worst k_e {st['ke_worst']:.4g} N/m)",
            ),
            ("Taylor bound (32)", f"{st['taylor_bound']:.4f}"),
            ("η margin η*/η", _fmt(st["eta_margin"], "×", 3)),
            (
                "k_e limit at η",
                f"{_fmt(st['ke_limit'], ' N/m')} ({_fmt(st['ke_margin'], '× k_e max', 3)})",
            ),
            ("delay margin", delay),
            ("least damping ζ", f"{st['damping']:.3f}"),
            ("force step", _step_text(st["step"])),
            ("crack", _crack_text(st["crack"])),
            ("approach", f'<span class="fti-approach">{_approach_text(st)}</span>'),
        ]
        return Explorer._page(st, rows)

    @staticmethod
    def _page(st: dict, rows) -> str:
        col = _VERDICT_COLOUR[st["verdict"]]
        table = "".join(f"<tr><td>{k}</td><td>{v}</td></tr>" for k, v in rows)
        return (
            f'<div><span class="fti-verdict-word" style="color:{col};font-weight:bold">'
            f"{st['verdict']}</span>: {html.escape(st['reason'])}"
            f"<table>{table}</table></div>"
        )

    @staticmethod
    def _law_verdict_html(st: dict) -> str:
        """The verdict of a law other than the paper's: its gain's name, no Taylor bound."""
        s = st["settings"]
        g = GAIN_SYMBOLS.get(st["gain_name"], st["gain_name"])
        rows = [
            ("law", html.escape(LAW_LABELS[st["law"]])),
            (
                f"{g}* over the range",
                f'<span class="fti-eta-star">{st["eta_bound"]:.4g}</span>'
                f" (worst k_e {st['ke_worst']:.4g} N/m)",
            ),
            ("Taylor bound (32)", "n/a (the paper's law's)"),
            (f"{g} margin {g}*/{g}", _fmt(st["eta_margin"], "×", 3)),
            (
                f"k_e limit at {g}",
                f"{_fmt(st['ke_limit'], ' N/m')} ({_fmt(st['ke_margin'], '× k_e max', 3)})",
            ),
            ("delay margin", Explorer._delay_text(st["delay_margin"], s.T)),
            ("least damping ζ", f"{st['damping']:.3f}"),
            ("force step", _step_text(st["step"])),
            ("crack", _crack_text(st["crack"])),
            (
                "approach",
                f'<span class="fti-approach">n/a: {html.escape(st["approach_error"])}</span>',
            ),
        ]
        return Explorer._page(st, rows)

    @staticmethod
    def _delay_text(dm: int, T: float) -> str:
        if dm < 0:
            return "none (unstable)"
        if dm >= DELAY_SEARCH:
            return f"≥ {DELAY_SEARCH} ticks"
        return f"{dm} ticks ({dm * T * 1e3:.3g} ms)"

    # ------------------------------------------------------------------ robot
    def run_robot(self, wait: bool = False):
        """Run the robot task with the current settings in a background thread.

        The progress bar moves at least every :data:`PROGRESS_INTERVAL` s of wall
        time; when the run ends its force is drawn next to the 1-D prediction and
        ``state["robot"]`` holds the :class:`RobotRun`.  With ``wait=True`` the call
        returns the run when it is done (scripts and tests).

        Parameters
        ----------
        wait : bool, optional
            Whether to wait for the run and return it; default False (return at once).
        """
        if self.task is None:
            self._robot_status.value = "no robot task: pass task= to the Explorer"
            return None
        law = self.law_control.value
        if law != "jung":
            self._robot_status.value = (
                f"the robot run covers the paper's law only: {html.escape(LAW_LABELS[law])} "
                "is analysed in the 1-D views; select the paper's law to run the robot"
            )
            return None
        if self.task == "puma560":
            from ._tasks import ArmTask

            self.task = ArmTask.from_experiment("exp_flat")
        if self._thread is not None and self._thread.is_alive():
            self._robot_status.value = "a robot run is in progress"
            return None
        try:
            s = self.settings()
        except (ValueError, TypeError) as exc:
            self._robot_status.value = f"setting refused: {html.escape(str(exc))}"
            return None
        self.controls["simulate"].disabled = True
        self._bar.value = 0.0
        self.progress_log = []
        self._robot_status.value = f"running {html.escape(self.task.name)} ..."
        self._thread = threading.Thread(target=self._robot_worker, args=(s,), daemon=True)
        self._thread.start()
        if wait:
            self._thread.join()
            return self._robot_run
        return self._thread

    def _robot_worker(self, s: LoopSettings) -> None:
        last = [-math.inf]
        t0 = time.monotonic()

        def progress(t: float, duration: float) -> None:
            now = time.monotonic()
            if now - last[0] >= PROGRESS_INTERVAL or t >= duration:
                last[0] = now
                frac = min(1.0, t / duration)
                self._bar.value = frac
                self.progress_log.append((now - t0, frac))
            if self._cancel:
                raise _Cancelled

        try:
            run = self.task.run(s, progress)
        except _Cancelled:
            self._robot_status.value = "robot run cancelled"
            return
        except (ValueError, TypeError) as exc:
            self._robot_status.value = f"robot run refused: {html.escape(str(exc))}"
            return
        finally:
            self.controls["simulate"].disabled = False
        self._robot_run = run
        self.state["robot"] = run
        self._robot_image.value = self._robot_view.update(run)
        dev = np.abs(run.force - run.fd)
        notes = "".join(f"<li>{html.escape(n)}</li>" for n in run.notes)
        status = (
            f"diverged at {run.t_diverged:.3g} s: {html.escape(run.reason or '')}"
            if run.diverged
            else f"done in {time.monotonic() - t0:.1f} s; max |f_e - f_d| over the last second "
            f"{float(np.max(dev[run.t >= run.t[-1] - 1.0])):.3g} N"
        )
        self._robot_status.value = f"{status}<ul>{notes}</ul>" if notes else status

    def cancel(self) -> None:
        """Stop a robot run in progress (at its next control period)."""
        if self._thread is not None and self._thread.is_alive():
            self._cancel = True
            self._thread.join()
            self._cancel = False

    # ------------------------------------------------------------------ display
    def png(self, robot: bool = False) -> bytes:
        """The PNG the page shows now: the 1-D views, or (``robot=True``) the last
        robot run (empty bytes before the first).

        Parameters
        ----------
        robot : bool, optional
            Whether to return the robot run's image instead of the 1-D views.
        """
        return bytes(self._robot_image.value if robot else self._image.value)

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)

    def __repr__(self) -> str:
        return f"Explorer({self.settings()!r})"
