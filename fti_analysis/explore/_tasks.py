"""Robot tasks the explorer can run with its current loop settings.

A task holds a whole simulation set-up (arm, controller's model, reference,
environment, sensor, start pose) and runs it with the explorer's m, b, η, rate,
adaptation period, update timing and sensor, returning a :class:`RobotRun`: the
robot's force and the 1-D loop's prediction of it.  The tasks run the paper's law
(:class:`~fti_analysis.controller.ForceTrackingController`): settings with another
``law`` are refused (ValueError naming ``law``).

* :class:`ArmTask`: any serial arm of the general stack
  (:func:`fti_analysis.sim.simulate` with
  :class:`fti_analysis.controller.ForceTrackingController`), e.g. a Sec. VIII
  experiment (:meth:`ArmTask.from_experiment`) or your own
  :class:`~fti_analysis.robot.SerialArm` on a :class:`~fti_analysis.env.Wall`.
* :class:`ScenarioTask`: a Sec. VII scenario on the paper's three-link arm
  (:func:`fti_analysis.paper.scenarios.run`), e.g. Fig. 8's crack.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .._validation import as_callback, positive_float
from ._settings import LoopSettings

__all__ = ["RobotRun", "RobotTask", "ArmTask", "ScenarioTask"]


@dataclass(frozen=True)
class RobotRun:
    """One robot run with the explorer's settings, and the 1-D prediction of its force.

    Attributes
    ----------
    name : str
        The task.
    t, force, fd : numpy.ndarray
        Time (s), the true contact force along the force direction (N) and f_d.
    t_pred, f_pred : numpy.ndarray
        The 1-D loop's prediction of the force over the part it describes.
    label_pred : str
        What the prediction is (its legend entry).
    notes : tuple of str
        Settings the robot run could not honour, and other computed remarks.
    diverged : bool
    t_diverged : float or None
    reason : str or None
        As in the simulators' results.
    result : object
        The simulator's own result (all its signals).
    """

    name: str
    t: np.ndarray
    force: np.ndarray
    fd: np.ndarray
    t_pred: np.ndarray
    f_pred: np.ndarray
    label_pred: str
    notes: tuple[str, ...]
    diverged: bool
    t_diverged: float | None
    reason: str | None
    result: object = field(repr=False)


class RobotTask:
    """Base of the tasks: ``name``, ``duration`` and ``run(settings, progress)``."""

    name: str = "robot"
    duration: float = 0.0

    def run(self, settings: LoopSettings, progress=None) -> RobotRun:  # pragma: no cover
        """Simulate the robot with the settings (each subclass defines it).

        Parameters
        ----------
        settings : LoopSettings
            The loop to run (impedance, rates, update timing, sensor, η, f_d).
        progress : callable, optional
            ``progress(t, duration)``, called every control period.

        Returns
        -------
        RobotRun
        """
        raise NotImplementedError


def _check_settings(settings: object) -> LoopSettings:
    if not isinstance(settings, LoopSettings):
        raise TypeError(f"settings must be a LoopSettings, got {type(settings).__name__}")
    if settings.law != "jung":
        raise ValueError(
            f"the robot tasks run the paper's law only (ForceTrackingController), got "
            f"settings.law={settings.law!r}"
        )
    return settings


class ArmTask(RobotTask):
    """Any arm of the general stack pressing along a base axis; see the module.

    Parameters
    ----------
    plant
        The true arm (:class:`~fti_analysis.robot.SerialArm` or
        :func:`~fti_analysis.paper.puma560.true_arm6`).
    model
        The controller's model of it.
    impedance : fti_analysis.controller.Impedance6
        The target impedance; its entries on the force axis are replaced by the
        explorer's m and b.
    reference
        The controller's reference (e.g. :class:`~fti_analysis.controller.ApproachReference`).
    direction : array_like, shape (3,)
        The force direction: a base axis, ± x, y or z.
    environment
        ``force(t, p, v)``, e.g. a :class:`~fti_analysis.env.Wall`.
    q0 : array_like
        Start joint angles (rad).
    duration : float
        Simulated time (s), > 0.
    ke : float
        The environment's true stiffness (N/m), for the notes.
    sensor : fti_analysis.sensor.ForceSensor, optional
        The simulation's sensor; its cut-off and delay are replaced by the
        explorer's (its noise and seed are kept).  Default ideal.
    n_sub : int
        Runge-Kutta substeps per control period.
    contact_threshold : float
        As in :class:`~fti_analysis.controller.ForceTrackingController`.
    name : str
        Shown in the plot.
    """

    def __init__(
        self,
        plant,
        model,
        impedance,
        reference,
        direction,
        environment,
        q0,
        duration: float,
        ke: float,
        sensor=None,
        n_sub: int = 8,
        contact_threshold: float = 1.0,
        name: str = "arm",
    ) -> None:
        from ..controller import Impedance6, check_direction

        if not isinstance(impedance, Impedance6):
            raise TypeError(f"impedance must be an Impedance6, got {impedance!r}")
        n = check_direction("direction", direction)
        axis = int(np.argmax(np.abs(n)))
        if not math.isclose(abs(n[axis]), 1.0, abs_tol=1e-12):
            raise ValueError(
                "direction must be a base axis (the explorer sets m and b on it), "
                f"got {direction!r}"
            )
        self.plant, self.model, self.impedance = plant, model, impedance
        self.reference, self.direction, self.axis = reference, tuple(n), axis
        self.environment, self.q0 = environment, np.asarray(q0, float)
        self.duration = positive_float("duration", duration)
        self.ke = positive_float("ke", ke)
        self.sensor, self.n_sub = sensor, n_sub
        self.contact_threshold = positive_float("contact_threshold", contact_threshold)
        self.name = str(name)

    @classmethod
    def from_experiment(cls, name: str = "exp_flat", duration: float | None = None) -> ArmTask:
        """A Sec. VIII experiment on the general stack (its arm, surface, sensor, pose).

        ``duration`` shortens the run (default the experiment's 20 s).

        Parameters
        ----------
        name : str, optional
            A flat-surface experiment of :func:`fti_analysis.paper.experiments.experiment`;
            default ``"exp_flat"``.
        duration : float, optional
            Run length (s), > 0; default the experiment's.
        """
        from ..env import Wall
        from ..paper import experiments as ex

        exp = ex.experiment(name)
        plant, c6, q0 = ex.build(exp)
        surface = exp.surface
        if not hasattr(surface, "z0"):
            raise ValueError(f"from_experiment needs a flat surface, {name!r} has {surface!r}")
        wall = Wall((0.0, 0.0, 1.0), (0.0, 0.0, surface.z0), surface.ke)
        return cls(
            plant,
            c6.model,
            c6.impedance,
            c6.reference,
            (0.0, 0.0, -1.0),
            wall,
            q0,
            exp.duration if duration is None else duration,
            ke=surface.ke,
            sensor=exp.sensor,
            n_sub=exp.n_sub,
            contact_threshold=exp.contact_threshold,
            name=f"{name} (Sec. VIII, {exp.figure})",
        )

    def run(self, settings: LoopSettings, progress=None) -> RobotRun:
        """Simulate with the settings; ``progress(t, duration)`` every control period.

        Parameters
        ----------
        settings : LoopSettings
            The loop to run (impedance, rates, update timing, sensor, η, f_d).
        progress : callable, optional
            ``progress(t, duration)``, called every control period.

        Returns
        -------
        RobotRun
        """
        from ..controller import ForceTrackingController
        from ..sim import simulate

        s = _check_settings(settings)
        as_callback("progress", progress)
        m = list(self.impedance.m)
        b = list(self.impedance.b)
        m[self.axis], b[self.axis] = s.m, s.b
        imp = replace(self.impedance, m=tuple(m), b=tuple(b))
        ctrl = ForceTrackingController(
            self.model,
            imp,
            self.reference,
            self.direction,
            fd=s.fd,
            T=s.T,
            lam=s.lam,
            eta=s.eta,
            update=s.update,
            contact_threshold=self.contact_threshold,
        )
        sensor = None
        if self.sensor is not None:
            sensor = replace(self.sensor, cutoff_hz=s.cutoff_hz, delay_samples=s.delay)
        elif s.cutoff_hz is not None or s.delay:
            from ..sensor import ForceSensor

            sensor = ForceSensor(noise_std=0.0, cutoff_hz=s.cutoff_hz, delay_samples=s.delay)
        res = simulate(
            self.plant,
            ctrl,
            self.environment,
            self.q0,
            self.duration,
            sensor=sensor,
            n_sub=self.n_sub,
            progress=progress,
            backend="auto",  # the compiled loop where it runs: the same numbers, sooner
        )
        notes = []
        if not math.isclose(s.ke, self.ke, rel_tol=1e-9):
            notes.append(
                f"the robot's wall has k_e = {self.ke:.4g} N/m; the 1-D prediction uses the "
                f"nominal {s.ke:.4g} N/m"
            )
        force = res.f_press
        t_pred, f_pred = _step_prediction(s, res.t, res.contact, force)
        return RobotRun(
            name=self.name,
            t=res.t,
            force=force,
            fd=res.fd,
            t_pred=t_pred,
            f_pred=f_pred,
            label_pred="1-D loop: f_d x step response from first contact",
            notes=tuple(notes),
            diverged=res.diverged,
            t_diverged=res.t_diverged,
            reason=res.reason,
            result=res,
        )


def _step_prediction(s: LoopSettings, t, contact, force):
    """f_d times the 1-D step response, started at the first sample in contact."""
    on = np.nonzero(np.asarray(contact))[0]
    if on.size == 0 or len(t) < 2:
        return np.empty(0), np.empty(0)
    t0 = float(t[on[0]])
    span = float(t[-1]) - t0
    if span <= 0:
        return np.empty(0), np.empty(0)
    step = s.loop().step_response(s.eta, s.ke, duration=span)
    return t0 + step.t, s.fd * step.force


class ScenarioTask(RobotTask):
    """A Sec. VII scenario on the paper's three-link arm; see the module.

    The explorer's m and b replace the scenario's on the force axis (x), and its η,
    T, λ and f_d are used.  The Sec. VII controller has the literal timing of (17)
    and an ideal force measurement, and the stiffness follows the scenario's
    schedule: a setting that differs is noted in :attr:`RobotRun.notes`.

    Parameters
    ----------
    name : str
        A key of :data:`fti_analysis.paper.scenarios.SCENARIOS` (default ``"fig8"``).
    """

    def __init__(self, name: str = "fig8") -> None:
        from ..paper import scenarios

        self.scenario = scenarios.scenario(name)
        self.name = f"{name} (Sec. VII, {self.scenario.figure})"
        self.duration = self.scenario.duration
        self.schedule = scenarios.stiffness_schedule(self.scenario)

    def run(self, settings: LoopSettings, progress=None) -> RobotRun:
        """Simulate with the settings; ``progress(t, duration)`` every control period.

        Parameters
        ----------
        settings : LoopSettings
            The loop to run (impedance, rates, update timing, sensor, η, f_d).
        progress : callable, optional
            ``progress(t, duration)``, called every control period.

        Returns
        -------
        RobotRun
        """
        from ..paper import scenarios

        s = _check_settings(settings)
        sc = self.scenario
        g = sc.gains
        gains = replace(g, m=(s.m, *g.m[1:]), b=(s.b, *g.b[1:]))
        res = scenarios.run(
            sc, gains=gains, eta=s.eta, T=s.T, lam=s.lam, fd=s.fd, progress=progress,
            backend="auto",
        )  # fmt: skip
        notes = []
        if s.update != "literal":
            notes.append("the Sec. VII controller updates (17) literally; 'immediate' is ignored")
        if s.cutoff_hz is not None or s.delay:
            notes.append("the Sec. VII arm has an ideal force measurement; the sensor is ignored")
        if sc.shape == "crack":
            ke = float(self.schedule(sc.t_feature))
            crack = s.loop().crack_response(
                s.eta,
                ke,
                fd=s.fd,
                depth=sc.depth,
                flank_time=sc.feature_time,
                duration=min(3.0 * sc.feature_time, sc.duration - sc.t_feature),
            )
            t_pred, f_pred = sc.t_feature + crack.t, s.fd + crack.force_error
            label = f"1-D loop: crack response at k_e = {ke:.4g} N/m"
        else:
            t_pred, f_pred = _step_prediction(s, res.t, res.contact, res.f_press)
            label = "1-D loop: f_d x step response from first contact"
        return RobotRun(
            name=self.name,
            t=res.t,
            force=res.f_press,
            fd=res.fd,
            t_pred=t_pred,
            f_pred=f_pred,
            label_pred=label,
            notes=tuple(notes),
            diverged=res.diverged,
            t_diverged=res.t_diverged,
            reason=res.reason,
            result=res,
        )
