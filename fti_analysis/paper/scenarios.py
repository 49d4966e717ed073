"""One frozen scenario per simulation figure of Section VII (Figs. 2-13), and how to run it.

Each :class:`Scenario` holds every number of one simulated run: the paper's gains,
update rate eta, position inaccuracy dxe, stiffness schedule, desired force, wall
profile and duration, plus the choices the paper leaves open.  The common choices
(documented once here, repeated per scenario only where they differ):

* **Robot and pose.**  The plant is ``true_arm()`` (10 kg tool, tau_f = 5 sgn(q') +
  8 q', Sec. VII-A) and the controller's model ``nominal_arm()``.  The arm starts at
  rest at ``puma560.Q_READY``, a well-conditioned pose (Jacobian condition number
  2.6) with the wrist centre 0.60 m in front of the base.
* **Wall location.**  The flat part of the wall is ``GAP = 0.05 m`` beyond the start
  position along x (the force axis, Sec. VII-A).  The paper gives no distance; 5 cm
  gives first contact after about 0.3-1.3 s, so that approach, impact and tracking
  all show in the 6-s window of Eqs. (49)/(51).
* **Travel.**  After ``T_TRAVEL = 1 s`` (contact has settled) the reference moves
  along -z at ``V_TRAVEL = 0.05 m/s`` (0.2-s parabolic blend).  With it, a 2-cm-deep
  crack whose flanks are each 0.05 m long is crossed in 1 s per flank, so the wall
  moves at ``xe' = 0.02 m/s`` along each flank: the value behind the paper's
  deviation estimate ``b xe' = 440 * 0.02 = 8.8 N`` (Sec. VII-C).
* **Desired force.**  ``f_d = 20 N`` (the value given in Sec. VII-D; Secs. VII-A to
  VII-C give none, we use the same).
* **Controller period.**  The impedance law (41) and the time-delay inner loop (42)
  run at ``T = 1 ms`` (1 kHz); the adaptive law (17) keeps the paper's
  ``lam = 5 ms``.  Reason: with the acceleration command held for a period, the
  force axis' velocity feedback alone gives the discrete pole ``1 - bT/m`` (the
  ``"digital"`` model of :mod:`fti_analysis.stability`), which is -2 for b = 600 at
  the paper's 200 Hz: the paper's gains (m = 1, b = 440...600) need ``T < 2m/b``
  = 3.3 ms.  At 1 kHz the pole is 0.4 and the contact pole pair stays far inside the
  unit circle for ke up to 80 000 N/m.  Halving T (2 kHz) changes the force traces
  by about 0.1 N RMS (0.5 % of f_d) and the flank metrics by < 2 % (checked in
  ``tests/test_scenarios.py``).  :func:`run` accepts ``T=0.005`` to reproduce
  the whole controller at 200 Hz.
* **Adaptation.**  Omega of (16)/(17) starts at 0 and is updated and used in contact
  only: (16) is the contact-space law.
* **Integration.**  RK4, one substep per 1-ms period (see :mod:`fti_analysis.sim`).

A run is the general machinery with the catalogue's pieces: the three-link arm
(:func:`fti_analysis.paper.arm.true_arm`), :class:`fti_analysis.controller.ForceTrackingController`
on the position task with the force along x, the wall as an environment
(:class:`fti_analysis.paper.environment.Environment`) and :func:`fti_analysis.sim.simulate`;
:func:`scenario_result` turns the general result into the Sec. VII
:class:`ScenarioResult` (the force along x, the wall's position, the estimate x_e').
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike

from .._validation import (
    as_perturbation,
    finite_float,
    nonnegative_float,
    positive_float,
)
from ..controller import (
    BurrForceStep,
    ConstantForce,
    ForceTrackingController,
    ImpedanceGains,
    TravelReference,
)
from ..sim import RecordFields, SimulationResult, simulate, window_metrics
from .environment import (
    _SHAPES,
    KE_BURR,
    KE_CRACK,
    KE_FIG2,
    KE_FIG3,
    Environment,
    StepStiffness,
    Wall,
)

__all__ = [
    "Scenario",
    "ScenarioResult",
    "scenario_result",
    "SCENARIOS",
    "scenario",
    "run",
    "stiffness_schedule",
    "GAP",
    "V_TRAVEL",
    "T_TRAVEL",
    "T_CONTROL",
    "LAM",
]

#: Distance from the start position to the flat wall along x (m).
GAP = 0.05
#: Travel speed along z (m/s), toward -z.
V_TRAVEL = 0.05
#: Time at which travel starts (s).
T_TRAVEL = 1.0
#: Controller period of the impedance law and the inner loop (s).
T_CONTROL = 0.001
#: Adaptation period lambda of Eq. (17) (s), Sec. VII-B "(600*0.005)".
LAM = 0.005
#: Desired force (N), Sec. VII-D.
FD = 20.0


@dataclass(frozen=True)
class Scenario:
    """A complete description of one simulated run of Section VII.

    Attributes
    ----------
    name : str
        Key, e.g. ``"fig8"`` or ``"fig3_eta0.2"``.
    figure : str
        The paper's figure.
    label : str
        Legend entry of the curve in the figure.
    gains : ImpedanceGains
        M, B, K and K at contact.
    eta : float
        Update rate of (17); 0: no adaptation.
    dxe : float
        Inaccuracy of the environment position, ``x_e' = x_e + dxe`` (m), Sec. IV.
    stiffness : str
        ``"49"``, ``"50"``, ``"51"`` or ``"52"``: the schedule's equation number;
        ``"40000"``: a constant 40 000 N/m, for comparisons.
    shape : str
        Wall profile (``"flat"``, ``"sine"``, ``"crack"``, ``"burr"``).
    depth : float
        Sine: peak-to-peak variation; crack depth; burr height (m).
    t_feature : float
        Time (s) at which the travelling tool reaches the start of the crack or burr
        (sine: phase zero), converted to a z coordinate of the wall.
    feature_time : float
        Crack/burr: time to cross one flank (s); sine: temporal period (s).
    fd : float
        Desired force (N).
    fd_step : float or None
        Fig. 13: desired force after the burr is detected (N).
    inner : str
        ``"tdc"`` (Eq. (42)) or ``"ct"`` (computed torque on the nominal model, Eq. (4)).
    duration : float
        Simulated time (s).
    T, lam : float
        Controller and adaptation periods (s).
    notes : str
        The scenario's own choices and their reasons.
    """

    name: str
    figure: str
    label: str
    gains: ImpedanceGains
    eta: float = 0.0
    dxe: float = 0.03
    stiffness: str = "49"
    shape: str = "flat"
    depth: float = 0.0
    t_feature: float = 0.0
    feature_time: float = 1.0
    fd: float = FD
    fd_step: float | None = None
    inner: str = "tdc"
    duration: float = 6.0
    T: float = T_CONTROL
    lam: float = LAM
    notes: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        # each field checked under its own name (an override such as run("fig8", dxe=nan)
        # is blamed on dxe, not on the controller's x_e' it becomes)
        if not isinstance(self.gains, ImpedanceGains):
            raise TypeError(f"gains must be an ImpedanceGains, got {self.gains!r}")
        for name in ("dxe", "t_feature"):
            object.__setattr__(self, name, finite_float(name, getattr(self, name)))
        for name in ("eta", "depth", "fd", "t_feature"):
            object.__setattr__(self, name, nonnegative_float(name, getattr(self, name)))
        for name in ("feature_time", "duration", "T", "lam"):
            object.__setattr__(self, name, positive_float(name, getattr(self, name)))
        if self.fd_step is not None:
            object.__setattr__(self, "fd_step", nonnegative_float("fd_step", self.fd_step))
        if self.shape not in _SHAPES:
            raise ValueError(f"shape must be one of {', '.join(_SHAPES)}, got {self.shape!r}")
        if self.inner not in ("tdc", "ct"):
            raise ValueError(f"inner must be 'tdc' or 'ct', got {self.inner!r}")

    def wall(self, x0: float, z_start: float) -> Wall:
        """The wall for a start position ``(x0 - GAP, ., z_start)``.

        Parameters
        ----------
        x0 : float
            The flat part of the wall along x (m), :data:`GAP` beyond the start.
        z_start : float
            The start's travel coordinate z (m).
        """
        z_feat = _z_ref(self.t_feature, z_start)
        length = V_TRAVEL * self.feature_time
        if self.shape == "flat":
            return Wall(x0=x0)
        if self.shape == "sine":
            # phase zero at z_feat; travelling toward -z the tool meets, in time,
            # xe = x0 - (depth/2) sin(2 pi (t - t_feature) / feature_time)
            return Wall(x0=x0, shape="sine", depth=self.depth, z0=z_feat, length=length)
        # crack/burr triangle from z_feat down to z_feat - 2 length (travel toward -z)
        return Wall(
            x0=x0, shape=self.shape, depth=self.depth, z0=z_feat - 2 * length, length=length
        )


@dataclass
class ScenarioResult:
    """One simulation run, sampled at the controller period.

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Sample times (s).
    q, qd : numpy.ndarray, shape (N, 3)
        Joint angles (rad) and velocities (rad/s).
    x, xd : numpy.ndarray, shape (N, 3)
        Tool position (m) and velocity (m/s) in the base frame.
    f_press, fd : numpy.ndarray, shape (N,)
        True and desired contact force along x (N), the paper's f_e and f_d (the
        Sec. VII runs have an ideal sensor: the controller reads ``f_press``).
    omega : numpy.ndarray, shape (N,)
        Adaptive term Omega of Eqs. (16)/(17) (m/s).
    contact : numpy.ndarray of bool, shape (N,)
        Contact flag (f_press > 0) at each sample.
    tau : numpy.ndarray, shape (N, 3)
        Joint torque applied over the period starting at each sample (N m).
    xe, xe_est : numpy.ndarray, shape (N,)
        Surface position at the tool's z and the controller's estimate x_e' (m).
    params : dict
        The parameters of the run (scenario name, periods, gains, ...).
    diverged : bool
        True when the run stopped early; ``t_diverged`` and ``reason`` say when/why.
    t_diverged : float or None
        When the run diverged (s); None if it did not.
    reason : str or None
        Why the run diverged; None if it did not.
    metrics : dict
        Filled by :func:`run` (see :func:`fti_analysis.sim.window_metrics`).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    f_press: np.ndarray
    fd: np.ndarray
    omega: np.ndarray
    contact: np.ndarray
    tau: np.ndarray
    xe: np.ndarray
    xe_est: np.ndarray
    params: dict
    diverged: bool = False
    t_diverged: float | None = None
    reason: str | None = None
    metrics: dict = field(default_factory=dict)


def scenario_result(sim: SimulationResult, wall: Wall, xe_est: float) -> ScenarioResult:
    """The Sec. VII view of a general run: the force along x, the wall, x_e'.

    Parameters
    ----------
    sim : fti_analysis.sim.SimulationResult
        A run of a three-joint arm pressing along x that recorded the controller's
        tool velocity (``record=`` returning ``controller.xd``, as :func:`run` does).
    wall : fti_analysis.paper.environment.Wall
        The wall of the run (its ``xe(z)`` is evaluated at the tool's z).
    xe_est : float
        The controller's estimate x_e' (m).

    Returns
    -------
    ScenarioResult

    Raises
    ------
    ValueError
        If ``sim`` did not record 3 columns (the tool velocity) or presses along
        another direction than x.
    """
    if sim.extra is None or sim.extra.shape[1] != 3:
        raise ValueError("sim must have recorded the tool velocity xd: 3 columns of extra")
    if tuple(sim.direction) != (1.0, 0.0, 0.0):
        raise ValueError(f"sim must press along x, got direction {sim.direction!r}")
    x = np.array(sim.x)
    return ScenarioResult(
        t=np.array(sim.t),
        q=np.array(sim.q),
        qd=np.array(sim.qd),
        x=x,
        xd=np.array(sim.extra),
        f_press=np.array(sim.f[:, 0]),
        fd=np.array(sim.fd),
        omega=np.array(sim.omega),
        contact=np.array(sim.contact),
        tau=np.array(sim.tau),
        xe=np.array([wall.xe(z) for z in x[:, 2].tolist()]).reshape(-1),
        xe_est=np.full(len(sim.t), float(xe_est)),
        params=dict(sim.params),
        diverged=sim.diverged,
        t_diverged=sim.t_diverged,
        reason=sim.reason,
    )


#: What a Sec. VII run records beside the general signals: the controller's TCP velocity.
_TOOL_VELOCITY = RecordFields("xd")


def _z_ref(t: float, z_start: float) -> float:
    return TravelReference(xe_est=0.0, y=0.0, z0=z_start, v=-V_TRAVEL, t_start=T_TRAVEL).z_at(t)


#: Stiffness schedules by equation number; "40000" is a constant 40 000 N/m (the mean of
#: (50) and (52)), used to separate the effect of a varying stiffness (Fig. 4's claim).
_KE = {
    "49": KE_FIG2,
    "50": KE_FIG3,
    "51": KE_CRACK,
    "52": KE_BURR,
    "40000": StepStiffness(values=(40_000.0,), switch_times=()),
}

_G_FIG2 = ImpedanceGains(b=(500, 40, 500), k=(300, 100, 300), k_contact=(0, 100, 100))
_G_FIG3 = ImpedanceGains(b=(600, 20, 20), k=(500, 100, 100), k_contact=(0, 100, 100))
_G_CRACK = ImpedanceGains(b=(440, 40, 440), k=(300, 100, 300), k_contact=(0, 100, 100))


def _g_burr(b: float) -> ImpedanceGains:
    return ImpedanceGains(b=(b, 20, 20), k=(300, 100, 100), k_contact=(0, 100, 100))


def _build() -> dict[str, Scenario]:
    out: list[Scenario] = []
    # Fig. 2, Sec. VII-A: flat wall, ke (49), no adaptation; TDC vs computed torque.
    for inner, label in (("tdc", "compensated"), ("ct", "uncompensated")):
        out.append(
            Scenario(
                name=f"fig2_{inner}",
                figure="Fig. 2",
                label=label,
                gains=_G_FIG2,
                stiffness="49",
                inner=inner,
                notes="Sec. VII-A gains; no adaptation (eta = 0), as the adaptive law is "
                "introduced only in Sec. VII-B; dxe = 0.03 m as in Sec. VII-C.",
            )
        )
    # Figs. 3-4, Sec. VII-B: sinusoidal wall, ke (50), eta = 0.75, 0.2, 0.05.
    for eta in (0.75, 0.2, 0.05):
        out.append(
            Scenario(
                name=f"fig3_eta{eta:g}",
                figure="Fig. 3",
                label=f"eta = {eta:g}",
                gains=_G_FIG3,
                eta=eta,
                stiffness="50",
                shape="sine",
                depth=0.02,
                t_feature=T_TRAVEL,
                feature_time=4.0,
                notes="Sine of 2 cm peak to peak, wavelength 0.2 m: at 0.05 m/s a 4-s period "
                "(the period of ke in (50)), so xe' peaks at 0.016 m/s, b xe' = 9.4 N.",
            )
        )
    # Fig. 6, Sec. VII-C: flat wall, ke (51), dxe = 0.03, 0.06, 0.1 m.
    for dxe in (0.03, 0.06, 0.1):
        out.append(
            Scenario(
                name=f"fig6_dxe{dxe:g}",
                figure="Fig. 6",
                label=f"dxe = {dxe:g} m",
                gains=_G_CRACK,
                dxe=dxe,
                stiffness="51",
                notes="Flat wall (the crack task is introduced after Fig. 6 as 'another "
                "task'); Sec. VII-C gains, no adaptation.",
            )
        )
    # Figs. 5, 7, 8, Sec. VII-C: triangular crack 2 cm deep, ke (51).
    for name, fig, eta in (("fig7", "Fig. 7", 0.0), ("fig8", "Fig. 8", 0.3)):
        out.append(
            Scenario(
                name=name,
                figure=fig,
                label="without adaptation" if eta == 0 else f"eta = {eta:g}",
                gains=_G_CRACK,
                eta=eta,
                stiffness="51",
                shape="crack",
                depth=0.02,
                t_feature=3.5,
                feature_time=1.0,
                notes="Crack from t = 3.5 s to 5.5 s, after the stiffness switch of (51) at "
                "3 s so that the two effects stay apart; 1 s per flank gives xe' = 0.02 m/s.",
            )
        )
    # Figs. 9-13, Sec. VII-D: burr, ke (52).
    burr = dict(
        stiffness="52",
        shape="burr",
        depth=0.01,
        t_feature=3.0,
        feature_time=0.5,
        notes="Burr 1 cm high with 0.5-s flanks (xe' = 0.02 m/s, as on the crack), "
        "reached at t = 3 s; free-space K = 300 along x (not printed for this task; the "
        "value of Secs. VII-A/C).",
    )
    for b in (200.0, 400.0):
        out.append(
            Scenario(
                name=f"fig10_b{b:g}",
                figure="Fig. 10",
                label=f"b = {b:g}",
                gains=_g_burr(b),
                **burr,
            )
        )
    for eta in (0.67, 0.8):
        out.append(
            Scenario(
                name=f"fig11_eta{eta:g}",
                figure="Fig. 11",
                label=f"eta = {eta:g}",
                gains=_g_burr(400.0),
                eta=eta,
                **burr,
            )
        )
    for eta in (0.05, 0.2, 0.5):
        out.append(
            Scenario(
                name=f"fig12_eta{eta:g}",
                figure="Fig. 12",
                label=f"eta = {eta:g}",
                gains=_g_burr(400.0),
                eta=eta,
                **{
                    **burr,
                    "notes": burr["notes"] + " The paper does not print the rates of Fig. 12 "
                    "('inside the stability bound', 0.2 best); we use 0.05, 0.2 and 0.5 "
                    "(below the Taylor bound 0.67).",
                },
            )
        )
    out.append(
        Scenario(
            name="fig13",
            figure="Fig. 13",
            label="fd 20 N -> 40 N on burr detection",
            gains=_g_burr(400.0),
            eta=0.2,
            fd_step=40.0,
            **{
                **burr,
                "notes": burr["notes"] + " eta = 0.2 (the best rate of Fig. 12).  Burr "
                "detection: once in contact after 1 s, the controller records the largest "
                "measured x; when x has retreated more than BURR_DROP = 2 mm from it (the "
                "burr pushes the tool back), f_d steps from 20 N to 40 N for the rest of "
                "the run.",
            },
        )
    )
    return {s.name: s for s in out}


#: Every scenario, by name.
SCENARIOS: dict[str, Scenario] = _build()

#: Burr detection threshold of Fig. 13: retreat of the tool along x (m).
BURR_DROP = 0.002


def scenario(name: str) -> Scenario:
    """The scenario called ``name``.

    Parameters
    ----------
    name : str
        A key of :data:`SCENARIOS`, e.g. ``"fig8"`` or ``"fig3_eta0.2"``.

    Returns
    -------
    Scenario
        The frozen scenario (use :func:`dataclasses.replace` to vary it).

    Raises
    ------
    ValueError
        For an unknown name; the message lists the known ones.

    Examples
    --------
    >>> scenario("fig8").eta
    0.3
    """
    if not isinstance(name, str):
        raise TypeError(f"name must be a scenario name (str), got {name!r}")
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ValueError(
            f"unknown scenario {name!r}; known: {', '.join(sorted(SCENARIOS))}"
        ) from None


def stiffness_schedule(name_or_scenario: str | Scenario):
    """The environment stiffness k_e(t) of a scenario: its equation's schedule.

    Parameters
    ----------
    name_or_scenario : str or Scenario
        The scenario or its name.

    Returns
    -------
    StepStiffness or SineStiffness
        Callable, ``ke(t)`` (N/m).

    Examples
    --------
    >>> ke = stiffness_schedule("fig8")          # Eq. (51)
    >>> ke(2.9), ke(3.5)
    (40000.0, 80000.0)
    """
    sc = scenario(name_or_scenario) if isinstance(name_or_scenario, str) else name_or_scenario
    if sc.stiffness not in _KE:
        raise ValueError(f"stiffness must be one of {', '.join(_KE)}, got {sc.stiffness!r}")
    return _KE[sc.stiffness]


def run(
    name_or_scenario: str | Scenario,
    raise_on_divergence: bool = False,
    n_sub: int = 1,
    model: str = "nominal",
    *,
    q0_perturbation: ArrayLike | None = None,
    progress=None,
    law=None,
    backend: str = "auto",
    **overrides,
) -> ScenarioResult:
    """Simulate one scenario and attach its metrics.

    Parameters
    ----------
    name_or_scenario : str or Scenario
        A key of :data:`SCENARIOS` or a scenario object.
    raise_on_divergence : bool
        Raise :class:`fti_analysis.sim.SimulationDiverged` if the run diverges.
    n_sub : int
        Runge-Kutta substeps per control period.
    model : {"nominal", "exact"}
        The controller's robot model: the paper's nominal model (Sec. VII-A), or the
        plant's own inertia and gravity (tool included, friction excluded), which
        makes the inner loop realize V almost exactly -- the assumption of the
        ``"digital"`` model of :mod:`fti_analysis.stability`.
    q0_perturbation : float or array_like of 3 float, optional
        Added to the start joint angles (rad) after the wall has been placed: a
        perturbation of the initial state only, for measuring how far last-bit
        differences grow (``benchmarks/bench_spread.py``).
    progress : callable, optional
        Passed to :func:`fti_analysis.sim.simulate`: ``progress(t, duration)``
        after every control period.
    law : fti_analysis.controller.laws.ForceLaw, optional
        An acceleration-commanding force-axis law for the controller's force line
        (``ForceTrackingController(law=...)``, x = n . p the tool's x); the scenario's
        ``eta`` and ``lam`` are then unused (the law has its own; ``params`` records
        the law and None for them).  Default: the paper's (41)/(17) with the
        scenario's ``eta`` and ``lam``.
    backend : {"auto", "python", "compiled"}
        The simulator's loop (:func:`fti_analysis.sim.simulate`), the same numbers:
        default the compiled loop where it runs.
    **overrides
        Fields of :class:`Scenario` to replace, e.g. ``T=0.005`` or ``eta=0.1``.

    Returns
    -------
    ScenarioResult
        With ``metrics`` from :func:`fti_analysis.sim.window_metrics` and the
        windows ``flat`` (steady contact before the feature), ``flank1``/``flank2``
        (crack/burr flanks) and ``late`` (the last 2 s).

    Raises
    ------
    ValueError
        For an unknown scenario name, ``model`` or ``stiffness`` (the message lists
        the valid values), or an override that the controller, the environment or the
        simulator rejects.
    """
    from .arm import nominal_arm, true_arm
    from .puma560 import Q_READY

    if isinstance(name_or_scenario, Scenario):
        sc = name_or_scenario
    else:
        sc = scenario(name_or_scenario)  # a TypeError for anything but a name
    if overrides:
        sc = replace(sc, **overrides)
    if model not in ("nominal", "exact"):
        raise ValueError(f"model must be 'nominal' or 'exact', got {model!r}")
    if sc.stiffness not in _KE:
        raise ValueError(f"stiffness must be one of {', '.join(_KE)}, got {sc.stiffness!r}")
    plant = true_arm()
    ctrl_model = nominal_arm() if model == "nominal" else true_arm(coulomb=0.0, viscous=0.0)
    q0 = np.array(Q_READY, dtype=float)
    X0 = plant.fkine(q0)
    if q0_perturbation is not None:
        q0 = q0 + as_perturbation("q0_perturbation", q0_perturbation, 3)
    x_wall = float(X0[0]) + GAP
    wall = sc.wall(x_wall, float(X0[2]))
    env = Environment(wall, _KE[sc.stiffness])
    ref = TravelReference(
        xe_est=x_wall + sc.dxe, y=float(X0[1]), z0=float(X0[2]), v=-V_TRAVEL, t_start=T_TRAVEL
    )
    if sc.fd_step is None:
        fd = ConstantForce(sc.fd)
    else:
        fd = BurrForceStep(f0=sc.fd, f1=sc.fd_step, drop=BURR_DROP, t_arm=T_TRAVEL)
    ctrl = ForceTrackingController(
        ctrl_model,
        sc.gains,
        ref,
        direction=(1.0, 0.0, 0.0),
        fd=fd,
        T=sc.T,
        **({"lam": sc.lam, "eta": sc.eta} if law is None else {"law": law}),
        inner=sc.inner,
        contact_threshold=0.0,
    )
    params = {
        "scenario": sc.name,
        "figure": sc.figure,
        "label": sc.label,
        "T": sc.T,
        "lam": sc.lam,
        "eta": sc.eta,
        "dxe": sc.dxe,
        "b": sc.gains.b,
        "k": sc.gains.k,
        "k_contact": sc.gains.k_contact,
        "stiffness": sc.stiffness,
        "inner": sc.inner,
        "model": model,
        "x_wall": x_wall,
    }
    if law is not None:
        params.update(eta=None, lam=None, law=repr(law))
    sim = simulate(
        plant,
        ctrl,
        env,
        q0,
        sc.duration,
        n_sub=n_sub,
        params=params,
        raise_on_divergence=raise_on_divergence,
        progress=progress,
        record=_TOOL_VELOCITY,
        backend=backend,
    )
    res = scenario_result(sim, wall, ref.xe_est)
    if sc.fd_step is not None:
        res.params["t_burr_detected"] = fd.t_detected
    tf, ft = sc.t_feature, sc.feature_time
    windows = {"late": (sc.duration - 2.0, sc.duration)}
    if sc.shape in ("crack", "burr"):
        windows.update(
            flat=(T_TRAVEL + 0.5, tf), flank1=(tf, tf + ft), flank2=(tf + ft, tf + 2 * ft)
        )
    res.metrics = window_metrics(res, windows=windows)
    return res
