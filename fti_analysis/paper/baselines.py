"""The same benchmark for every law in the paper's two loops: Sec. VII's crack, Sec. VIII's z.

Each law of :mod:`fti_analysis.controller.laws` is given the paper's impedance on the
force axis, its rate and its sensor, then tuned by the toolkit's own design
(:meth:`fti_analysis.design.LawLoop.design`: the fastest worst-case decay keeping
``zeta_min`` over the stiffness range) and measured alike
(:func:`fti_analysis.design.compare_laws`).  The choices each law needs beyond the
paper's numbers are written next to it in :func:`laws`.

Examples
--------
>>> c = CASES["sec8"]
>>> c.m, c.b, c.T, c.ke
(50.0, 1571.0, 0.005, (10000.0, 30000.0))
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..controller.laws import (
    AdmittanceLaw,
    DuanLaw,
    FrankaForcePI,
    JungLaw,
    LaskyHsiaLaw,
    SerajiColbaughAdaptive,
    SerajiColbaughDirect,
    stiffness_for_damping,
)
from ..design import LawComparison, LawLoop, Sensor, compare_laws
from ..stability import ZETA_OSCILLATORY
from .parameters import B_EXPERIMENT_Z, IMPEDANCE_EXPERIMENT, LAM_PAPER, M_EXPERIMENT, M_SIM

__all__ = ["BaselineCase", "CASES", "robot_axis", "laws", "compare"]


@dataclass(frozen=True)
class BaselineCase:
    """One loop of the paper that every law is put in.

    Attributes
    ----------
    name, title : str
        Key and description.
    m, b, k : float
        The paper's target inertia (kg), damping (N s/m) and free-space stiffness
        (N/m) on the force axis.
    T, lam : float
        Controller and adaptation periods (s).
    sensor : Sensor
        The force measurement.
    ke : (float, float)
        The stiffness range (N/m) the laws are designed for.
    zeta_min : float
        The damping every design keeps over it: in both cases
        :data:`~fti_analysis.stability.ZETA_OSCILLATORY` (0.2), the package's threshold
        of "oscillatory".
    fd : float
        The desired force (N).
    crack : (float, float)
        The crack run's depth (m) and flank time (s).
    robot : str
        The arm whose inertia and viscous friction along the axis the force-commanding
        law (Franka's PI) acts on.
    source : str
        Where the numbers come from.
    """

    name: str
    title: str
    m: float
    b: float
    k: float
    T: float
    lam: float
    sensor: Sensor
    ke: tuple[float, float]
    zeta_min: float
    fd: float
    crack: tuple[float, float]
    robot: str
    source: str


#: The two loops.  Sec. VII (Fig. 8): B = 440 and K = 300 on x (the crack's gains,
#: ``paper.scenarios``), 1 kHz, λ = 5 ms, an ideal sensor, k_e from (51): 4e4 to 8e4.
#: Sec. VIII: the z row of ``IMPEDANCE_EXPERIMENT``, 200 Hz, the JR3-like sensor
#: (31.25 Hz, one tick) of ``design``'s examples, and the soft end of the assumed
#: KE_EXPERIMENT, 1e4 to 3e4 N/m: from 5e4 N/m on, no law but the paper's and the
#: direct one keeps ζ >= 0.2 at 200 Hz with that sensor (measured with this module).
#: The crack: the paper's (0.02 m, 1 s a flank) in Sec. VII; in Sec. VIII the same depth
#: over 4 s a flank, 5 mm/s: at 20 mm/s the error -b x_e' = -31 N exceeds f_d and every
#: law leaves the wall (measured), so the crack would say nothing about the laws.
CASES: dict[str, BaselineCase] = {
    "sec7": BaselineCase(
        "sec7", "Sec. VII crack loop (Fig. 8): 1 kHz, ideal sensor, k_e 4e4..8e4 N/m",
        M_SIM, 440.0, 300.0, 0.001, LAM_PAPER, Sensor(), (4.0e4, 8.0e4), ZETA_OSCILLATORY,
        20.0, (0.02, 1.0),
        "paper.arm.true_arm() at Q_READY along x (Sec. VII-A: 10 kg tool, 8 N m s/rad)",
        "Sec. VII-C, Fig. 8; paper.parameters.DESIGN_POINTS['fig8']",
    ),
    "sec8": BaselineCase(
        "sec8", "Sec. VIII z axis: 200 Hz, JR3-like sensor (31.25 Hz, 1 tick), k_e 1e4..3e4 N/m",
        M_EXPERIMENT, B_EXPERIMENT_Z, IMPEDANCE_EXPERIMENT.k[2], 0.005, LAM_PAPER,
        Sensor(31.25, 1), (1.0e4, 3.0e4), ZETA_OSCILLATORY, 20.0, (0.02, 4.0),
        "paper.puma560.true_arm6() at Q_NOMINAL6 along -z (toolbox motor friction)",
        "Sec. VIII: M, B, K of IMPEDANCE_EXPERIMENT; 200 Hz (T_EXPERIMENT)",
    ),
}  # fmt: skip


def robot_axis(case: BaselineCase) -> tuple[float, float]:
    """The robot's inertia (kg) and viscous damping (N s/m) along the case's force axis.

    m_r = 1/(dᵀ J D⁻¹ Jᵀ d) (:func:`fti_analysis.analysis.apparent_inertia`'s apparent
    mass, the other directions free) and b_r = 1/(dᵀ J B_v⁻¹ Jᵀ d) the same for the
    joints' viscous friction B_v: the published PUMA 560 data of
    :mod:`fti_analysis.paper.puma560` (Sec. VIII's six axes, the toolbox's motor
    friction through the gears) or Sec. VII-A's three-link plant (8 N m s/rad a joint).

    Parameters
    ----------
    case : BaselineCase
        The loop.

    Returns
    -------
    (float, float)

    Examples
    --------
    >>> mr, br = robot_axis(CASES["sec8"])
    >>> round(mr, 2), round(br, 1)
    (8.5, 17.0)
    """
    if case.name == "sec8":
        from .puma560 import Q_NOMINAL6, joint_friction6, true_arm6

        arm, q, d = true_arm6(), Q_NOMINAL6, np.array([0.0, 0.0, -1.0])
        J = np.asarray(arm.jacobian(q))[:3]
        viscous = joint_friction6()[1]
    else:
        from .arm import true_arm
        from .puma560 import Q_READY

        arm, q, d = true_arm(), Q_READY, np.array([1.0, 0.0, 0.0])
        J = np.asarray(arm.jacobian(q))
        viscous = np.full(3, arm.viscous)
    D = np.asarray(arm.inertia(q))
    w = J.T @ d
    mr = 1.0 / float(w @ np.linalg.solve(D, w))
    br = 1.0 / float(w @ (w / viscous))
    return mr, br


def laws(case: BaselineCase) -> dict[str, LawLoop]:
    """Every law in the case's loop, gains to be designed (set to 0 or a placeholder).

    The choices beyond the paper's numbers:

    * Lasky & Hsia, Seraji & Colbaugh: the target stiffness k of the case (their
      impedance keeps one in contact); Seraji & Colbaugh's direct law estimates
      the wall at the range's geometric mean (its steady error grows with the
      estimate's error), the adaptive one has k_p(0) = 0.5/k̂_e, w_p = 1, no
      derivative terms, and δ1 designed;
    * the stock admittance controller: M = m, damping_ratio 1 and the smallest S that
      gives D = b (:func:`~fti_analysis.controller.laws.stiffness_for_damping`;
      S = 0 would give D = 0), joint_damping and filter_coefficient at their
      defaults (5 1/s, 0.05); with (17): the same, η designed;
    * Franka's PI: k_p = 1 (the example's), k_i designed, on the case's robot
      (:func:`robot_axis`); the rate limit inactive.

    Parameters
    ----------
    case : BaselineCase
        The loop.

    Returns
    -------
    dict of str to LawLoop
    """
    m, b, k, T, lam, s = case.m, case.b, case.k, case.T, case.lam, case.sensor
    ke_est = math.sqrt(case.ke[0] * case.ke[1])
    S = stiffness_for_damping(b, m, 1.0)
    mr, br = robot_axis(case)
    return {
        "Jung (41)+(17)": LawLoop(JungLaw(m, b, 0.0, T, lam), s),
        "Duan 2018": LawLoop(DuanLaw(m, b, 0.0, T, lam), s),
        "Lasky-Hsia 1991": LawLoop(LaskyHsiaLaw(m, b, k, 0.0, T), s),
        "Seraji-Colbaugh direct": LawLoop(SerajiColbaughDirect(m, b, k, T, ke_est), s),
        "Seraji-Colbaugh adaptive": LawLoop(
            SerajiColbaughAdaptive(
                m, b, k, T, kp0=0.5 / ke_est, kv0=0.0, w_p=1.0, w_v=0.0, delta1=0.0, delta2=0.0
            ),
            s,
        ),  # fmt: skip
        "ros2 admittance (stock)": LawLoop(AdmittanceLaw(m, 1.0, S, T), s),
        "ros2 admittance + (17)": LawLoop(AdmittanceLaw(m, 1.0, S, T, eta=0.0, lam=lam), s),
        "Franka force PI": LawLoop(
            FrankaForcePI(1.0, 0.0, T), s, robot_mass=mr, robot_damping=br
        ),  # fmt: skip
    }


def compare(name: str) -> LawComparison:
    """The benchmark table of one case (:data:`CASES`): every law designed and measured.

    The approach run arrives at f_d/b, the free-space speed of the paper's (13) with
    K = 0 (45 mm/s in Sec. VII, 12.7 mm/s in Sec. VIII), every law from its rest state.

    Parameters
    ----------
    name : str
        ``"sec7"`` or ``"sec8"``.

    Returns
    -------
    LawComparison
    """
    if name not in CASES:
        raise ValueError(f"name must be one of {sorted(CASES)}, got {name!r}")
    case = CASES[name]
    return compare_laws(laws(case), *case.ke, case.zeta_min, fd=case.fd, depth=case.crack[0],
                        flank_time=case.crack[1], speed=case.fd / case.b)  # fmt: skip
