"""The paper's designs as explorer starting points, read from its scenarios."""

from __future__ import annotations

from ._settings import LoopSettings
from ._tasks import ArmTask, ScenarioTask

__all__ = ["preset", "PRESETS", "IMPACT_SPEEDS"]

#: The presets of :meth:`Explorer.preset`.
PRESETS = ("fig8", "exp_flat")

#: The tool's speed toward the wall just before the first contact of each preset's own
#: robot run (m/s), the approach speed its 1-D approach view starts from: Fig. 8's
#: three-link arm 66.0 mm/s along x (``scenarios.run("fig8")``, the last sample before
#: contact), Sec. VIII's six-axis PUMA 560 18.7 mm/s along -z (the flat-surface
#: experiment's first 1.6 s, ``experiments.build("exp_flat")``).  Measured from the
#: runs; ``tests/test_explore.py`` measures both again.
IMPACT_SPEEDS = {"fig8": 0.066, "exp_flat": 0.0187}


def preset(name: str) -> tuple[LoopSettings, object, dict]:
    """(settings, task, explorer options) of a preset; the numbers come from the scenarios.

    ``"fig8"``: the scenario's force-axis m and b (Sec. VII-C: M = I, B = diag[440, 40,
    440]), its T and λ, η = 0.3 and f_d; the stiffness range is (51)'s two values, the
    nominal one is the stiffness while the crack is crossed; the approach speed is
    the arm's at its first contact (:data:`IMPACT_SPEEDS`).  ``"exp_flat"``: the z
    axis of Sec. VIII's impedance (m = 50 kg, b = 1571 N s/m), T = λ = 5 ms, the
    experiment's η and JR3-like sensor (cut-off, delay), and time-delay control on
    the PUMA 560's inertia along z at the start pose; the range spans the two
    surfaces of Sec. VIII (the curved sheet's 1e4 and the flat surface's 1e5 N/m), the
    approach speed the arm's at its first contact.

    Examples
    --------
    >>> s, task, opts = preset("fig8")
    >>> s.m, s.b, s.ke_min, s.ke_max, s.ke, s.rate_hz, s.n_lam, s.eta
    (1.0, 440.0, 40000.0, 80000.0, 80000.0, 1000.0, 5, 0.3)
    """
    if name == "fig8":
        from ..paper import scenarios

        sc = scenarios.scenario("fig8")
        ke = scenarios.stiffness_schedule(sc)
        n_lam = int(round(sc.lam / sc.T))
        settings = LoopSettings(
            m=sc.gains.m[0],
            b=sc.gains.b[0],
            ke_min=min(ke.values),
            ke_max=max(ke.values),
            ke=float(ke(sc.t_feature)),
            rate_hz=1.0 / sc.T,
            n_lam=n_lam,
            eta=sc.eta,
            fd=sc.fd,
            approach_speed=IMPACT_SPEEDS["fig8"],
        )
        opts = dict(
            response_time=1.0,
            crack_depth=sc.depth,
            crack_flank=sc.feature_time,
            title="Sec. VII-C, Fig. 8: the crack with the adaptive law",
        )
        return settings, ScenarioTask("fig8"), opts
    if name == "exp_flat":
        from ..paper import experiments as ex
        from ..paper.parameters import FD_EXPERIMENT, IMPEDANCE_EXPERIMENT, T_EXPERIMENT

        exp = ex.experiment("exp_flat")
        sheet = ex.experiment("exp_curved")
        m_r, m_hat = ex.force_axis_inertia(exp)
        kes = (sheet.surface.ke, exp.surface.ke)
        settings = LoopSettings(
            m=IMPEDANCE_EXPERIMENT.m[2],
            b=IMPEDANCE_EXPERIMENT.b[2],
            ke_min=min(kes),
            ke_max=max(kes),
            ke=exp.surface.ke,
            rate_hz=1.0 / T_EXPERIMENT,
            n_lam=1,
            cutoff_hz=exp.sensor.cutoff_hz,
            delay=exp.sensor.delay_samples,
            eta=exp.eta,
            fd=-FD_EXPERIMENT[2],
            inner="tdc",
            robot_mass=m_r,
            model_mass=m_hat,
            approach_speed=IMPACT_SPEEDS["exp_flat"],
        )
        opts = dict(
            response_time=2.0,
            title="Sec. VIII: the flat-surface experiment (z axis, JR3-like sensor)",
        )
        return settings, ArmTask.from_experiment("exp_flat"), opts
    raise ValueError(f"name must be one of {PRESETS}, got {name!r}")
