"""The experiments of Sec. VIII as simulation scenarios (Figs. 14-17): data and runner.

Section VIII reports two experiments on a PUMA 560 with a JR3 wrist sensor at
200 Hz: down onto a surface, then 25 cm along x in 15 s, pressing with 20 N, on "a
flat hard surface" (eta = 0.001, Figs. 14-15) and on "a stiff curved sheet of
galvanized steel" (eta = 0.02, Figs. 16-17), with "an initial overshoot of
approximately 60%", settling "to -20 N in approximately 2 s" and "the force ...
controlled to within +-20%" during the motion.  No data of the experiments exists;
these scenarios are their closest simulated counterparts, and every number the
paper does not give is an assumption stated here (:data:`ASSUMPTIONS`).

What comes from the paper: the impedance M, B, K, f_d, eta, the 200 Hz rate, the
25 cm / 15 s traverse along x, the approach in -z to a point beyond the surface, the
controller (41)/(17)/(42) (:class:`fti_analysis.controller.ForceTrackingController`
along -z, simulated by :func:`fti_analysis.sim.simulate`), the PUMA 560
(:func:`fti_analysis.paper.puma560.true_arm6`, a :class:`~fti_analysis.robot.SerialArm` of the
published parameters).  What is assumed: the tool,
the joint friction of the real arm (the toolbox's measured motor friction), the
surfaces' stiffness and shape (:mod:`fti_analysis.env`), the sensor
(:mod:`fti_analysis.sensor`), the start point, the approach and the estimate error.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .._validation import (
    as_count,
    as_finite,
    as_nonnegative,
    as_perturbation,
    as_positive,
    finite_float,
    nonnegative_float,
    positive_float,
)
from ..env import CurvedSheet, FlatSurface
from ..sensor import ForceSensor
from .parameters import (
    ETA_EXPERIMENT,
    FD_EXPERIMENT,
    IMPEDANCE_EXPERIMENT,
    T_EXPERIMENT,
    TRAVEL_EXPERIMENT,
)

if TYPE_CHECKING:
    from ..controller import ForceTrackingController
    from ..robot import SerialArm

__all__ = [
    "ExperimentResult",
    "experiment_metrics",
    "SETTLING_REASONS",
    "Experiment",
    "EXPERIMENTS",
    "ASSUMPTIONS",
    "PAPER_REPORTS",
    "experiment",
    "start_pose",
    "force_axis_inertia",
    "build",
    "run_experiment",
    "simulate_experiment",
    "experiment_result",
    "SWEEP",
    "variant",
    "sensitivity",
    "sensitivity_row",
    "ROW_METRICS",
    "SEEDS",
    "seed_distribution",
    "write_sensitivity",
    "read_sensitivity",
    "sensitivity_markdown",
    "seeds_markdown",
    "seed_statistics",
]

#: Tool-down orientation of the probe (frame 6 z axis along -z of the base), the
#: orientation of ``puma560.Q_NOMINAL6``.
R_DOWN = (-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0)

#: What Sec. VIII reports of both experiments (Figs. 15 and 17).
PAPER_REPORTS = {
    "overshoot_pct": 60.0,  # "the initial overshoot is approximately 60%"
    "settling_time": 2.0,  # "the force settles to -20 N in approximately 2 s"
    "band_motion_pct": 20.0,  # "During the motion the force is controlled to within +-20%"
}

#: Every number of the scenarios that the paper does not give, with its reason.
ASSUMPTIONS: dict[str, str] = {
    "start": "probe tip 1 cm above the surface at x = 0.45 m, y = -0.15 m (the toolbox's "
    "table-top pose qn with the tool pointing down, moved 0.15 m toward the base so the "
    "25 cm traverse ends at x = 0.70 m, well inside the reach)",
    "approach": "z reference from the start down to 5 mm beyond the true surface in 1.5 s "
    "(minimum jerk, peak 1.9 cm/s): 'commanded to move to a point beyond the surface'; "
    "the 5 mm is the controller's estimate error dz_e",
    "traverse": "minimum-jerk x reference from t = 4 s to 19 s (the paper: 25 cm in 15 s); "
    "run 20 s",
    "tool": "JR3 sensor + probe as a 1.0 kg point mass 0.10 m below the wrist centre; tip "
    "0.20 m below it; the controller's model knows the tip but not the mass",
    "friction": "the real arm's joint friction from the toolbox's motor data "
    "(viscous B G^2, Coulomb |G| Tc averaged over direction); the model has none",
    "flat": "flat hard surface: effective stiffness 1e5 N/m (surface in series with probe, "
    "JR3 and the arm's drive compliance, which the rigid model lacks), frictionless",
    "curved": "curved galvanized sheet: an arch of radius 0.5 m, crest at the middle of the "
    "traverse, effective stiffness 1e4 N/m (a tenth of the flat one: 'more compliant'), "
    "frictionless",
    "sensor": "JR3-like: first-order 31.25 Hz filter, one-sample delay, 0.1 N noise (seeded); "
    "it reads the contact force only (the tool's weight and inertia taken as compensated)",
    "contact": "contact declared above 1 N measured (10 x the noise; in the sweep 10 x the "
    "noise when that is larger)",
}


@dataclass
class ExperimentResult:
    """One six-axis run, sampled at the controller period.

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Sample times (s).
    q, qd, tau : numpy.ndarray, shape (N, 6)
        Joint angles (rad), velocities (rad/s), torque held over the next period (N m).
    x, x_ref : numpy.ndarray, shape (N, 3)
        Probe-tip position and its reference X_r (m), base frame (``x_ref[:, 2]`` is
        the estimated surface height z_e').
    eo : numpy.ndarray, shape (N, 3)
        Orientation error of the controller (rad, small-angle), base frame.
    f, f_meas : numpy.ndarray, shape (N, 3)
        True force the tip exerts on the surface and the sensor's reading (N).
    f_press, f_press_meas : numpy.ndarray, shape (N,)
        True and measured pressing force ``-f_z`` (N), the names of
        :class:`~fti_analysis.sim.SimulationResult`: the paper's force axis with its
        sign flipped (the paper plots f_z = -f_press_meas).
    fd : numpy.ndarray, shape (N,)
        Desired pressing force (N).
    omega : numpy.ndarray, shape (N,)
        Adaptive term Omega of (17) along u = -z (m/s).
    contact : numpy.ndarray of bool, shape (N,)
        The controller's contact flag.
    z_surface : numpy.ndarray, shape (N,)
        Surface height under the tip (m).
    params : dict
        The parameters of the run.
    diverged, t_diverged, reason
        Whether, when and why the run stopped early.
    metrics : dict
        Filled by the caller (see :func:`experiment_metrics`).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    x: np.ndarray
    x_ref: np.ndarray
    eo: np.ndarray
    f: np.ndarray
    f_meas: np.ndarray
    f_press: np.ndarray
    f_press_meas: np.ndarray
    fd: np.ndarray
    omega: np.ndarray
    contact: np.ndarray
    z_surface: np.ndarray
    params: dict
    diverged: bool = False
    t_diverged: float | None = None
    reason: str | None = None
    metrics: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Experiment:
    """One experiment of Sec. VIII as a simulation scenario.

    Attributes
    ----------
    name, figure : str
        Scenario key and the paper's figure of its measured force.
    surface : FlatSurface or CurvedSheet
        The environment (unknown to the controller).
    eta : float
        Update rate of (17) (Sec. VIII).
    sensor : ForceSensor
        The force-sensor model.
    x0, y0 : float
        Start of the traverse (probe tip, m).
    gap : float
        Start height of the tip above the surface (m).
    dze : float
        How far below the true surface the controller's estimate z_e' lies (m).
    t_approach, t_move, duration : float
        Approach time, traverse start and run length (s).
    tool_mass : float
        Mass of the tool on the real arm (kg).
    friction : float
        Scale of the real arm's joint friction (1 = the toolbox's data, 0 = none).
    contact_threshold : float
        Measured pressing force (N) above which the controller declares contact
        (default 1 N, ten times the default sensor noise).
    n_sub : int
        Runge-Kutta substeps per 5 ms control period (default 8, 0.625 ms).  With the
        joints' Coulomb friction the stick/slip events need them: on the flat surface
        the force held while the joints stick and the deviation once the traverse
        starts agree for 8 and 16 substeps and not for 2 or 4
        (``benchmarks/bench_experiments.py`` prints the study; a test holds 8 against
        16).
    """

    name: str
    figure: str
    surface: FlatSurface | CurvedSheet
    eta: float
    sensor: ForceSensor = ForceSensor()
    x0: float = 0.45
    y0: float = -0.15
    gap: float = 0.01
    dze: float = 0.005
    t_approach: float = 1.5
    t_move: float = 4.0
    duration: float = 20.0
    tool_mass: float = 1.0
    friction: float = 1.0
    contact_threshold: float = 1.0
    n_sub: int = 8

    def __post_init__(self) -> None:
        if not isinstance(self.surface, FlatSurface | CurvedSheet):
            raise TypeError(f"surface must be a FlatSurface or CurvedSheet, got {self.surface!r}")
        if not isinstance(self.sensor, ForceSensor):
            raise TypeError(f"sensor must be a ForceSensor, got {self.sensor!r}")
        as_positive("contact_threshold", self.contact_threshold)
        as_nonnegative("eta", self.eta)
        for name in ("x0", "y0"):
            as_finite(name, getattr(self, name))
        for name in ("gap", "t_approach", "duration"):
            as_positive(name, getattr(self, name))
        for name in ("dze", "t_move", "tool_mass", "friction"):
            as_nonnegative(name, getattr(self, name))
        as_count("n_sub", self.n_sub, 1)
        if self.t_move + TRAVEL_EXPERIMENT["duration"] > self.duration:
            raise ValueError(
                f"duration must cover the traverse: t_move={self.t_move!r} + 15 s > "
                f"duration={self.duration!r}"
            )

    @property
    def t_end(self) -> float:
        """End of the traverse (s)."""
        return self.t_move + TRAVEL_EXPERIMENT["duration"]


Z_SURFACE = 0.40  # height of the flat surface / of the sheet under the start point (m)
_R_SHEET = 0.5
_X_CREST = 0.45 + 0.5 * TRAVEL_EXPERIMENT["distance"]
_Z_CREST = Z_SURFACE + _R_SHEET - float(np.sqrt(_R_SHEET**2 - (0.45 - _X_CREST) ** 2))

#: The two experiments of Sec. VIII.
EXPERIMENTS: dict[str, Experiment] = {
    "exp_flat": Experiment(
        name="exp_flat",
        figure="Fig. 15",
        surface=FlatSurface(z0=Z_SURFACE, ke=1.0e5),
        eta=ETA_EXPERIMENT["flat"],
    ),
    "exp_curved": Experiment(
        name="exp_curved",
        figure="Fig. 17",
        surface=CurvedSheet(x_crest=_X_CREST, z_crest=_Z_CREST, radius=_R_SHEET, ke=1.0e4),
        eta=ETA_EXPERIMENT["curved"],
    ),
}


def experiment(name: str, **changes) -> Experiment:
    """The scenario ``name`` (``"exp_flat"`` or ``"exp_curved"``), with fields changed.

    Parameters
    ----------
    name : str
        A key of :data:`EXPERIMENTS`.
    **changes
        Fields of :class:`Experiment` to replace (e.g. ``eta=0.0``); a ``ke`` entry
        replaces the surface stiffness.

    Returns
    -------
    Experiment

    Raises
    ------
    ValueError
        For an unknown name or field.

    Examples
    --------
    >>> experiment("exp_curved").eta
    0.02
    >>> experiment("exp_flat", ke=2e5).surface.ke
    200000.0
    """
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}; known: {', '.join(EXPERIMENTS)}")
    exp = EXPERIMENTS[name]
    if "ke" in changes:
        changes["surface"] = dataclasses.replace(exp.surface, ke=changes.pop("ke"))
    fields = {f.name for f in dataclasses.fields(Experiment)}
    unknown = set(changes) - fields
    if unknown:
        raise ValueError(f"unknown Experiment field(s) {sorted(unknown)}; known: {sorted(fields)}")
    return dataclasses.replace(exp, **changes)


def start_pose(exp: Experiment, arm: SerialArm | None = None) -> np.ndarray:
    """Joint angles with the probe tip ``exp.gap`` above the surface at ``(x0, y0)``.

    Parameters
    ----------
    exp : Experiment
    arm : fti_analysis.robot.SerialArm, optional
        The arm whose TCP is placed (default the real arm of :func:`build`).

    Returns
    -------
    numpy.ndarray, shape (6,)
        From ``SerialArm.ikine`` seeded with ``puma560.Q_NOMINAL6`` (tool pointing down).
    """
    from .puma560 import Q_NOMINAL6, true_arm6

    arm = true_arm6() if arm is None else arm
    z = float(exp.surface.height(exp.x0, exp.y0)) + exp.gap
    T = np.eye(4)
    T[:3, :3] = np.array(R_DOWN).reshape(3, 3)
    T[:3, 3] = (exp.x0, exp.y0, z)
    try:
        return arm.ikine(T, Q_NOMINAL6)
    except ValueError as exc:  # name the experiment's fields, not the solver's target
        if "out of reach" not in str(exc):
            raise
        raise ValueError(
            f"x0, y0 = ({exp.x0!r}, {exp.y0!r}): the start point above the surface is out of "
            f"the arm's reach ({exc})"
        ) from None


def force_axis_inertia(exp: Experiment | str) -> tuple[float, float]:
    """The robot's inertia along the force axis (z) at the start pose, and the TDC's model of it.

    For :class:`fti_analysis.design.ForceLoop` with ``inner="tdc"``: a one-axis
    picture of the six-axis loop.  With (42), τ_k = τ_{k-1} + D̂ (u_k - q̈_{k-1}),
    the task acceleration along z obeys
    ẍ_k ≈ ẍ_{k-1} + (J D⁻¹ D̂ J⁻¹)_zz (V_k - ẍ_{k-1}) - (J D⁻¹ Jᵀ)_zz Δf_k, whose
    one-axis model m_r ẍ = τ - f_e with τ_k = τ_{k-1} + m̂ (V_k - ẍ_{k-1}) has
    m_r = 1/(J D⁻¹ Jᵀ)_zz and m̂ = m_r (J D⁻¹ D̂ J⁻¹)_zz (the cross-coupling to the
    other axes, held by their own impedance, is left out); computed by
    :func:`fti_analysis.analysis.apparent_inertia`.

    Parameters
    ----------
    exp : Experiment or str
        The experiment (its tool mass and start pose).

    Returns
    -------
    (float, float)
        ``(robot_mass, model_mass)`` in kg: the real arm with the tool, and the
        controller's nominal model.

    Examples
    --------
    >>> mr, mhat = force_axis_inertia("exp_flat")
    >>> round(mr, 2), round(mhat, 2)
    (15.78, 14.78)
    """
    from ..analysis import apparent_inertia
    from .puma560 import nominal_arm6, true_arm6

    exp = experiment(exp) if isinstance(exp, str) else exp
    plant = true_arm6(tool_mass=exp.tool_mass)
    return apparent_inertia(plant, start_pose(exp, plant), (0.0, 0.0, -1.0), nominal_arm6())


def build(exp: Experiment, law=None) -> tuple[SerialArm, ForceTrackingController, np.ndarray]:
    """The plant, controller and start pose of a scenario.

    Parameters
    ----------
    exp : Experiment
    law : fti_analysis.controller.laws.ForceLaw, optional
        An acceleration-commanding force-axis law for the controller's force line
        (``ForceTrackingController(law=...)``, x = n . p = -z); ``exp.eta`` is then
        unused.  Default: the paper's (41)/(17) with ``exp.eta``, λ = T.

    Returns
    -------
    tuple
        ``(plant, controller, q0)``: the real arm (tool, friction), the general
        :class:`~fti_analysis.controller.ForceTrackingController` on the nominal model
        (the impedance of Sec. VIII, force along -z, literal (17), time-delay control,
        a :class:`~fti_analysis.controller.TraverseReference`), and the start joint
        angles.
    """
    from ..controller import ForceTrackingController, TraverseReference
    from .puma560 import joint_friction6, nominal_arm6, true_arm6

    coulomb, viscous = joint_friction6()
    plant = true_arm6(
        tool_mass=exp.tool_mass, coulomb=exp.friction * coulomb, viscous=exp.friction * viscous
    )
    q0 = start_pose(exp, plant)
    z_s = float(exp.surface.height(exp.x0, exp.y0))
    ref = TraverseReference(
        x0=exp.x0,
        y0=exp.y0,
        z_start=z_s + exp.gap,
        z_est=z_s - exp.dze,
        R0=R_DOWN,
        t_approach=exp.t_approach,
        distance=TRAVEL_EXPERIMENT["distance"],
        duration=TRAVEL_EXPERIMENT["duration"],
        t_move=exp.t_move,
    )
    ctrl = ForceTrackingController(
        nominal_arm6(),
        IMPEDANCE_EXPERIMENT,
        ref,
        (0.0, 0.0, -1.0),
        fd=-FD_EXPERIMENT[2],
        T=T_EXPERIMENT,
        **({"lam": T_EXPERIMENT, "eta": exp.eta} if law is None else {"law": law}),
        contact_threshold=exp.contact_threshold,
    )
    return plant, ctrl, q0




def run_experiment(
    exp: Experiment | str,
    *,
    q0_perturbation: ArrayLike | None = None,
    law=None,
    backend: str = "auto",
    **changes,
) -> ExperimentResult:
    """Simulate a scenario and attach the metrics of Sec. VIII.

    Parameters
    ----------
    exp : Experiment or str
        The scenario or its name.
    q0_perturbation : float or array_like of 6 float, optional
        Added to the start joint angles (rad): a perturbation of the initial state
        only, for measuring how far last-bit differences grow
        (``benchmarks/bench_spread.py``).
    law : fti_analysis.controller.laws.ForceLaw, optional
        The controller's force-axis law (see :func:`build`).
    backend : {"auto", "python", "compiled"}
        The simulator's loop (:func:`fti_analysis.sim.simulate`), the same numbers:
        default the compiled loop where it runs.
    **changes
        Fields to change (see :func:`experiment`), only with a name.

    Returns
    -------
    ExperimentResult
        With ``metrics`` from :func:`experiment_metrics` and ``params`` naming the
        scenario and its fields.
    """
    if isinstance(exp, str):
        exp = experiment(exp, **changes)
    elif changes:
        raise ValueError("changes are accepted only with a scenario name")
    res = simulate_experiment(exp, q0_perturbation=q0_perturbation, law=law, backend=backend)
    res.metrics = experiment_metrics(res, exp.t_move, exp.t_end)
    return res


def simulate_experiment(
    exp: Experiment,
    duration: float | None = None,
    *,
    q0_perturbation: ArrayLike | None = None,
    law=None,
    backend: str = "auto",
) -> ExperimentResult:
    """Simulate a scenario (no metrics): the general controller and simulator of
    :func:`build`, recording X_r and e_o; ``duration`` shortens the run (s, > 0).

    Parameters
    ----------
    exp : Experiment
        The experiment.
    duration : float, optional
        Run length (s), > 0; default the experiment's.
    q0_perturbation : float or array_like of 6 float, optional
        Added to the initial joint angles (rad).
    law : fti_analysis.controller.laws.ForceLaw, optional
        The controller's force-axis law (see :func:`build`); ``params`` then records
        it, and None for ``eta`` and ``lam``.
    backend : {"auto", "python", "compiled"}
        The simulator's loop (:func:`fti_analysis.sim.simulate`), the same numbers:
        default the compiled loop where it runs.

    Returns
    -------
    ExperimentResult
        Without metrics.

    Examples
    --------
    >>> res = simulate_experiment(experiment("exp_flat"), 0.5)
    >>> float(res.t[-1]), bool(res.contact.any())     # still in the air at 0.5 s
    (0.5, False)
    """
    from ..sim import RecordFields, simulate

    if not isinstance(exp, Experiment):
        raise TypeError(f"exp must be an Experiment, got {exp!r}")
    duration = exp.duration if duration is None else positive_float("duration", duration)
    plant, ctrl, q0 = build(exp, law)
    if q0_perturbation is not None:
        q0 = q0 + as_perturbation("q0_perturbation", q0_perturbation, 6)
    params = {
        "scenario": exp.name,
        "figure": exp.figure,
        "eta": exp.eta,
        "ke": exp.surface.ke,
        "t_move": exp.t_move,
        "t_end": exp.t_end,
        "b": IMPEDANCE_EXPERIMENT.b[2],
        "lam": T_EXPERIMENT,
    }
    if law is not None:
        params.update(eta=None, lam=None, law=repr(law))
    sim = simulate(
        plant,
        ctrl,
        exp.surface,
        q0,
        duration,
        sensor=exp.sensor,
        n_sub=exp.n_sub,
        params=params,
        record=RecordFields("xr", "eo"),  # X_r and e_o
        backend=backend,
    )
    return experiment_result(sim, exp.surface)


def experiment_result(sim, surface) -> ExperimentResult:
    """The Sec. VIII signals of a general :class:`~fti_analysis.sim.SimulationResult`.

    ``sim`` must have recorded X_r and e_o (``record=`` of
    :func:`fti_analysis.sim.simulate`, as :func:`run_experiment` does); the pressing
    forces are -f_z, the surface height is taken under the tip.

    Parameters
    ----------
    sim : fti_analysis.sim.SimulationResult
        The run, with X_r and e_o recorded.
    surface : fti_analysis.env.FlatSurface or fti_analysis.env.CurvedSheet
        The experiment's surface.

    Returns
    -------
    ExperimentResult
    """
    extra = sim.extra
    if extra is None or extra.shape[1] != 6:
        raise ValueError("sim must have recorded (X_r, e_o): 6 columns of extra")
    x = np.array(sim.x)
    z_surface = np.array([surface.height(px, py) for px, py in x[:, :2].tolist()], dtype=float)
    return ExperimentResult(
        t=np.array(sim.t),
        q=np.array(sim.q),
        qd=np.array(sim.qd),
        tau=np.array(sim.tau),
        x=x,
        x_ref=np.array(extra[:, :3]),
        eo=np.array(extra[:, 3:]),
        f=np.array(sim.f),
        f_meas=np.array(sim.f_meas),
        f_press=-sim.f[:, 2],
        f_press_meas=-sim.f_meas[:, 2],
        fd=np.array(sim.fd),
        omega=np.array(sim.omega),
        contact=np.array(sim.contact),
        z_surface=z_surface,
        params=dict(sim.params),
        diverged=sim.diverged,
        t_diverged=sim.t_diverged,
        reason=sim.reason,
    )


#: The assumptions the sensitivity sweep varies, each to a lower and a higher value:
#: field -> (label, values).  ``ke`` and the sensor fields are handled specially.
SWEEP: dict[str, tuple[str, tuple]] = {
    "ke": ("surface stiffness k_e (x nominal)", (0.3, 3.0)),
    "t_approach": ("approach time (s)", (0.75, 3.0, 6.0)),
    "dze": ("estimate beyond the surface dz_e (m)", (0.002, 0.01)),
    "cutoff_hz": ("sensor filter cut-off (Hz)", (7.81, 125.0, float("inf"))),
    "delay_samples": ("sensor delay (samples)", (0, 2)),
    "noise_std": ("sensor noise (N)", (0.0, 0.5)),
    "tool_mass": ("tool mass (kg)", (0.0, 3.0)),
    "friction": ("joint friction (x toolbox)", (0.0, 2.0)),
    "eta": ("update rate eta (x paper)", (0.0, 5.0)),
    "seed": ("sensor noise seed", (1, 2)),
}


def variant(name: str, field: str, value: float) -> Experiment:
    """Scenario ``name`` with one assumption of :data:`SWEEP` changed.

    Parameters
    ----------
    name : str
        ``"exp_flat"`` or ``"exp_curved"``.
    field : str
        A key of :data:`SWEEP`; ``ke`` and ``eta`` values are factors of the nominal;
        a longer ``t_approach`` delays the traverse and the end of the run by as much.
    value
        The new value (or factor).

    Returns
    -------
    Experiment

    Raises
    ------
    ValueError
        For an unknown field.

    Examples
    --------
    >>> variant("exp_flat", "cutoff_hz", 125.0).sensor.cutoff_hz
    125.0
    >>> variant("exp_curved", "eta", 5.0).eta
    0.1
    """
    if field not in SWEEP:
        raise ValueError(f"unknown sweep field {field!r}; known: {', '.join(SWEEP)}")
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(
            f"value must be a real number (the new {field} or its factor), got {value!r}"
        )
    base = experiment(name)
    if field == "ke":
        return experiment(name, ke=base.surface.ke * value)
    if field == "eta":
        return experiment(name, eta=round(base.eta * value, 12))
    if field == "noise_std":  # the contact threshold stays at ten times the noise, >= 1 N
        return experiment(
            name,
            sensor=dataclasses.replace(base.sensor, noise_std=value),
            contact_threshold=max(base.contact_threshold, 10.0 * value),
        )
    if field in ("cutoff_hz", "delay_samples", "seed"):
        return experiment(name, sensor=dataclasses.replace(base.sensor, **{field: value}))
    if field == "t_approach":  # keep the hold after contact and the traverse as long
        shift = value - base.t_approach
        return experiment(
            name, t_approach=value, t_move=base.t_move + shift, duration=base.duration + shift
        )
    return experiment(name, **{field: value})


#: The metrics of a sweep row (:func:`sensitivity_row`), the columns of ``sensitivity.csv``.
ROW_METRICS: tuple[str, ...] = (
    "overshoot_pct",
    "settling_time",
    "settled",
    "settling_reason",
    "band_motion_pct",
    "rms_motion",
)


def _row_metrics(res: ExperimentResult) -> dict:
    m = res.metrics
    out = {k: m[k] for k in ROW_METRICS}
    out["diverged"] = bool(res.diverged)
    if res.diverged:
        out["t_diverged"] = float(res.t_diverged)
        out["reason"] = str(res.reason)
    return out


def sensitivity_row(experiment: str, field: str, value: float | None = None) -> dict:
    """One run of the sensitivity sweep: the experiment with one assumption changed.

    A sweep function for :func:`fti_analysis.sweep.run_sweep` (module level, keyword
    arguments, scalars out).

    Parameters
    ----------
    experiment : str
        ``"exp_flat"`` or ``"exp_curved"``.
    field : str
        ``"nominal"``, or a key of :data:`SWEEP` (see :func:`variant`).
    value : float, optional
        The changed value or factor (None for the nominal run).

    Returns
    -------
    dict
        :data:`ROW_METRICS` and ``diverged`` (with ``t_diverged`` and ``reason`` when
        the run diverged: its metrics are those of the part that ran).
    """
    if experiment not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {experiment!r}; known: {', '.join(EXPERIMENTS)}")
    if field == "nominal":
        exp = EXPERIMENTS[experiment]
    else:
        exp = variant(experiment, field, value)
    return _row_metrics(run_experiment(exp))


def sensitivity(
    names: tuple[str, ...] = ("exp_flat", "exp_curved"),
    fields: tuple[str, ...] | None = None,
    *,
    client: object = None,
    workers: int | None = None,
    store: str | Path | None = None,
    progress: bool | Callable[[dict], None] = False,
) -> list[dict]:
    """Metrics of each experiment with one assumption changed at a time.

    Runs :func:`sensitivity_row` through :func:`fti_analysis.sweep.run_sweep` (Dask).

    Parameters
    ----------
    names : tuple of str
        Experiments to sweep.
    fields : tuple of str, optional
        Keys of :data:`SWEEP` (default all).
    client, workers, store, progress
        As :func:`fti_analysis.sweep.run_sweep` takes them (default: a local cluster
        of one process per CPU, rows kept in memory, no progress bar).  With a
        ``store`` an interrupted sweep resumes where it stopped.

    Returns
    -------
    list of dict
        One row per run, the nominal first for each experiment: ``experiment``,
        ``field`` (``"nominal"`` for the nominal run), ``value``, the metrics
        ``overshoot_pct``, ``settling_time`` (None when not settled), ``settled``
        (bool), ``settling_reason`` (None when settled, else why not: see
        :func:`experiment_metrics`), ``band_motion_pct``, ``rms_motion``, ``diverged``,
        and the sweep's ``status`` and ``error`` (a run that raised is a
        ``"failed"`` row, its metrics None).  The rows do not
        depend on the client or the number of workers.
    """
    fields = tuple(SWEEP) if fields is None else tuple(fields)
    for f in fields:
        if f not in SWEEP:
            raise ValueError(f"unknown sweep field {f!r}; known: {', '.join(SWEEP)}")
    for name in names:
        if name not in EXPERIMENTS:
            raise ValueError(f"unknown experiment {name!r}; known: {', '.join(EXPERIMENTS)}")
    params = []
    for name in names:
        params.append({"experiment": name, "field": "nominal", "value": None})
        params += [
            {"experiment": name, "field": f, "value": v} for f in fields for v in SWEEP[f][1]
        ]
    return _sweep_rows(params, client, workers, store, progress)


def _sweep_rows(params, client, workers, store, progress) -> list[dict]:
    from .runs import sweep

    res = sweep(
        sensitivity_row, params, client=client, workers=workers, store=store, progress=progress
    )
    return [{c: r.get(c) for c in (*_COLUMNS, "status", "error")} for r in res.rows]


#: The sensor-noise seeds of the distributions on which the claims of Figs. 15 and 17
#: are decided (seed 0 is the nominal run).
SEEDS: tuple[int, ...] = tuple(range(20))


def seed_distribution(
    names: tuple[str, ...] = ("exp_flat", "exp_curved"),
    seeds: tuple[int, ...] = SEEDS,
    *,
    client: object = None,
    workers: int | None = None,
    store: str | Path | None = None,
    progress: bool | Callable[[dict], None] = False,
) -> list[dict]:
    """Metrics of each experiment over sensor-noise seeds (everything else nominal).

    The stick/slip of the joints' friction makes some metrics depend on the noise
    realization (and on last-bit differences, ``figures/spread.json``), so the claims
    of Figs. 15 and 17 are decided on this distribution, not on one run.  Runs through
    :func:`fti_analysis.sweep.run_sweep`.

    Parameters
    ----------
    names : tuple of str
        Experiments.
    seeds : tuple of int
        Sensor-noise seeds, each >= 0 (default :data:`SEEDS`, 20 seeds).
    client, workers, store, progress
        As :func:`sensitivity` takes them.

    Returns
    -------
    list of dict
        Rows as :func:`sensitivity` gives them, ``field = "seed"``, ``value`` the seed.
    """
    seeds = tuple(as_count("seeds", k, 0) for k in seeds)
    if not seeds:
        raise ValueError("seeds must name at least one seed, got ()")
    for name in names:
        if name not in EXPERIMENTS:
            raise ValueError(f"unknown experiment {name!r}; known: {', '.join(EXPERIMENTS)}")
    params = [{"experiment": name, "field": "seed", "value": k} for name in names for k in seeds]
    return _sweep_rows(params, client, workers, store, progress)


_COLUMNS = ("experiment", "field", "value", *ROW_METRICS, "diverged")


def write_sensitivity(rows: list[dict], path: str | Path) -> None:
    """Write the rows of :func:`sensitivity` as CSV (floats with 6 significant digits).

    The flags ``settled`` and ``diverged`` are written ``True``/``False``; a None (the
    settling time and reason of a run that did not settle, the metrics of a failed
    run) is an empty field; a column a row lacks is empty too.

    Parameters
    ----------
    rows : list of dict
    path : str or pathlib.Path
    """
    import csv

    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(_COLUMNS)
        for r in rows:
            vals = [r.get(c) for c in _COLUMNS]
            w.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in vals])


def read_sensitivity(path: str | Path) -> list[dict]:
    """Read a CSV written by :func:`write_sensitivity`.

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    list of dict
        Numbers as floats; ``settled`` and ``diverged`` as bool (``True``/``False``,
        and ``1``/``0`` as files written before the flags were bools hold them);
        ``settling_reason`` as str; an empty field as None (also a flag's: a failed
        run's).

    Raises
    ------
    ValueError
        For a flag that is neither ``True``/``False`` nor ``1``/``0``.
    """
    import csv

    def conv(key, text):
        if key in ("experiment", "field"):
            return text
        if text in ("", "None"):
            return None
        if key in ("settled", "diverged"):
            if text in ("True", "False", "1", "0", "1.0", "0.0"):
                return text in ("True", "1", "1.0")
            raise ValueError(f"{path}: {key} must be True or False, got {text!r}")
        return text if key == "settling_reason" else float(text)

    with open(path, newline="", encoding="utf-8") as fh:
        return [{k: conv(k, v) for k, v in row.items()} for row in csv.DictReader(fh)]


def sensitivity_markdown(rows: list[dict]) -> str:
    """The sweep as a markdown table: what each assumption does to the reported numbers.

    Parameters
    ----------
    rows : list of dict
        From :func:`sensitivity` or :func:`read_sensitivity`.

    Returns
    -------
    str
    """
    lines = [
        "| experiment | assumption | value | overshoot (%) | settling (s) | band in motion (%) |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        label = "nominal" if r["field"] == "nominal" else SWEEP[r["field"]][0]
        value = "" if r["value"] is None else f"{r['value']:g}"
        if r["overshoot_pct"] is None:  # a run that raised (its error is in the store)
            lines.append(f"| {r['experiment']} | {label} | {value} | failed | | |")
            continue
        if r["settled"]:
            ts = f"{r['settling_time']:.2f}"
        else:
            reason = r.get("settling_reason")
            ts = "not settled" + (f" ({reason})" if reason else "")
        if r["diverged"]:
            ts = "diverged"
        lines.append(
            f"| {r['experiment']} | {label} | {value} | {r['overshoot_pct']:.0f} | {ts} | "
            f"{r['band_motion_pct']:.1f} |"
        )
    return "\n".join(lines)


def seed_statistics(rows: list[dict], key: str) -> dict:
    """Median, 90th percentile (linear interpolation), range and count of one metric.

    For ``key = "settling_time"`` a run that did not settle before the traverse
    (``settled`` False, ``settling_time`` None) counts as never settling (infinite),
    so half the seeds unsettled make the median infinite.

    Parameters
    ----------
    rows : list of dict
        Rows of one experiment (:func:`seed_distribution`).
    key : str
        A metric column.

    Returns
    -------
    dict
        ``median``, ``p90`` (not for the settling time), ``min``, ``max``, ``n``.

    Examples
    --------
    >>> rows = [{"settling_time": t, "settled": t is not None} for t in (1.0, 2.0, None)]
    >>> st = seed_statistics(rows, "settling_time")
    >>> st["median"], st["max"]
    (2.0, inf)
    """
    if key == "settling_time":
        x = np.array(
            [r[key] if r["settled"] and r[key] is not None else np.inf for r in rows],
            dtype=float,
        )
    else:
        x = np.array([float(r[key]) for r in rows], dtype=float)
    if not x.size:
        raise ValueError(f"rows hold no runs for {key!r}")
    out = {"median": float(np.median(x))}
    if key != "settling_time":  # a percentile between infinite settling times is undefined
        out["p90"] = float(np.percentile(x, 90))
    return {**out, "min": float(np.min(x)), "max": float(np.max(x)), "n": int(x.size)}


def seeds_markdown(rows: list[dict]) -> str:
    """The seed distribution against what the paper reports, as a markdown table.

    Parameters
    ----------
    rows : list of dict
        From :func:`seed_distribution` or :func:`read_sensitivity` of
        ``figures/seeds.csv``.

    Returns
    -------
    str
        One row for the paper, one per experiment: median and range of the overshoot,
        of the settling time (seeds that do not settle before the traverse counted),
        and the 90th percentile, median and range of the band during the traverse.

    Raises
    ------
    ValueError
        If an experiment has no seed rows.
    """
    lines = [
        "| | overshoot at contact | settling into ±5 % | largest deviation during the traverse |",
        "|---|---|---|---|",
        "| paper (both surfaces, measured) | ≈ 60 % | ≈ 2 s | within ±20 % |",
    ]
    for name, label in (("exp_flat", "flat"), ("exp_curved", "curved")):
        rs = [r for r in rows if r["experiment"] == name and r["field"] == "seed"]
        if not rs:
            raise ValueError(f"rows hold no seed runs of {name!r}")
        exp = EXPERIMENTS[name]
        ov = seed_statistics(rs, "overshoot_pct")
        band = seed_statistics(rs, "band_motion_pct")
        med = seed_statistics(rs, "settling_time")["median"]
        settled = [r for r in rs if r["settled"]]
        if settled:
            fin = seed_statistics(settled, "settling_time")
            settle = (f"median {med:.2f} s" if np.isfinite(med) else "median: not settled") + (
                f" ({fin['min']:.2f}-{fin['max']:.2f} s; {len(settled)} of {len(rs)} seeds settle)"
            )
        else:
            settle = f"not before the traverse (0 of {len(rs)} seeds settle)"
        lines.append(
            f"| simulated, {label}, k_e = {exp.surface.ke:.0e} N/m, η = {exp.eta:g} "
            f"({len(rs)} noise seeds) | median {ov['median']:.0f} % ({ov['min']:.0f}-"
            f"{ov['max']:.0f} %) | {settle} | 90th percentile {band['p90']:.1f} %, "
            f"median {band['median']:.1f} % ({band['min']:.1f}-{band['max']:.1f} %) |"
        )
    return "\n".join(lines)


#: Why a Sec. VIII run did not settle (:func:`experiment_metrics`' ``settling_reason``),
#: by precedence; ``{hold}`` is ``hold_in_band``.  A settled run's reason is None.
SETTLING_REASONS: dict[str, str] = {
    "no_contact": "no contact",
    "stopped": "the run stopped before the traverse",
    "late_contact": "first contact less than {hold:g} s before the traverse",
    "outside": "outside the band when the traverse starts",
    "late": "back inside the band less than {hold:g} s before the traverse",
}


def experiment_metrics(
    res: ExperimentResult,
    t_move: float,
    t_end: float,
    band: float = 0.05,
    peak_window: float = 1.0,
    hold_in_band: float = 0.5,
) -> dict[str, float | bool | str | None]:
    """The numbers Sec. VIII reports, measured on a run's sensor reading ``f_press_meas``.

    Parameters
    ----------
    res : ExperimentResult or fti_analysis.sim.SimulationResult
        The run: its ``t``, ``f_press_meas``, ``fd``, ``contact`` and ``diverged``.
    t_move, t_end : float
        Start and end of the traverse (s).
    band : float
        Settling band, a fraction of f_d (default 5 %).
    peak_window : float
        Window after first contact in which the impact peak is taken (s), > 0.
    hold_in_band : float
        How long (s), >= 0, the force must have stayed inside the band before the
        traverse starts for the run to count as settled.

    Returns
    -------
    dict
        ``t_contact`` (s); ``overshoot_pct`` = 100 (peak f - f_d) / f_d within
        ``peak_window`` of contact (the paper: "approximately 60%"); ``settled``
        (bool: the force is back inside ``band`` f_d at least ``hold_in_band`` before
        ``t_move`` and stays there until ``t_move``); ``settling_time`` (float, s from
        contact to the first sample after which ``|f - f_d|`` stays within ``band`` f_d
        until the traverse starts, the paper: "approximately 2 s"; None when the run
        did not settle, never a number then); ``settling_reason`` (None when settled,
        else why not, one of :data:`SETTLING_REASONS`: no contact, the run stopped
        before the traverse, first contact too late, outside the band when the
        traverse starts, back inside too late); ``band_motion_pct`` = 100 max
        ``|f - f_d|`` / f_d during the traverse (the paper: "within +-20%");
        ``rms_motion`` (N); ``contact_losses`` after first contact; ``t_diverged`` for
        a diverged run; NaN where a number is undefined (no contact, no traverse).

    Raises
    ------
    ValueError
        For ``band`` outside (0, 1), a non-positive ``peak_window``, a negative
        ``hold_in_band``, ``t_end < t_move`` or a desired force that is not positive
        at first contact.
    """
    band = positive_float("band", band)
    if band >= 1.0:
        raise ValueError(f"band must be a fraction of f_d in (0, 1), got {band!r}")
    peak_window = positive_float("peak_window", peak_window)
    hold_in_band = nonnegative_float("hold_in_band", hold_in_band)
    t_move = finite_float("t_move", t_move)
    t_end = finite_float("t_end", t_end)
    if t_end < t_move:
        raise ValueError(f"t_end must not be before t_move, got t_move={t_move!r}, t_end={t_end!r}")
    out: dict[str, float | bool | str | None] = {}
    t, f, fd = res.t, res.f_press_meas, res.fd
    idx = np.nonzero(res.contact)[0]
    nan = math.nan
    if idx.size == 0:
        out = dict(
            t_contact=nan,
            overshoot_pct=nan,
            settling_time=None,
            settled=False,
            settling_reason=SETTLING_REASONS["no_contact"],
            band_motion_pct=nan,
            rms_motion=nan,
            contact_losses=nan,
        )
        if res.diverged:
            out["t_diverged"] = float(res.t_diverged)
        return out
    tc = float(t[idx[0]])
    fd0 = float(fd[idx[0]])
    if not fd0 > 0.0:
        raise ValueError(f"the desired force at first contact must be positive, got {fd0!r}")
    out["t_contact"] = tc
    w = (t >= tc) & (t <= tc + peak_window)
    out["overshoot_pct"] = float(100.0 * (np.max(f[w]) - fd0) / fd0)
    hold = (t >= tc) & (t < t_move)
    outside = np.nonzero(hold & (np.abs(f - fd) > band * fd0))[0]
    # the first sample back inside (inf: the run stopped out of the band, during the hold)
    if outside.size and outside[-1] + 1 >= t.size:
        back = math.inf
    else:
        back = float(t[outside[-1] + 1]) if outside.size else tc
    # a run that stopped before the traverse has not shown that it stays in the band
    if bool(res.diverged) and float(t[-1]) < t_move:
        why = "stopped"
    elif tc > t_move - hold_in_band:
        why = "late_contact"
    elif back >= t_move:
        why = "outside"
    elif back > t_move - hold_in_band:
        why = "late"
    else:
        why = None
    out["settled"] = why is None
    out["settling_time"] = back - tc if why is None else None
    out["settling_reason"] = (
        None if why is None else SETTLING_REASONS[why].format(hold=hold_in_band)
    )
    m = (t >= t_move) & (t <= t_end)
    if m.any():
        e = f[m] - fd[m]
        out["band_motion_pct"] = float(100.0 * np.max(np.abs(e)) / fd0)
        out["rms_motion"] = float(np.sqrt(np.mean(e**2)))
    else:
        out["band_motion_pct"] = out["rms_motion"] = nan
    c = res.contact[idx[0] :].astype(int)
    out["contact_losses"] = float(np.sum(np.diff(c) < 0))
    if res.diverged:
        out["t_diverged"] = float(res.t_diverged)
    return out
