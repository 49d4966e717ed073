"""Design your own loop: exact η bounds for the force loop as it is implemented.

The exact analysis of :mod:`fti_analysis.stability` covers the paper's idealised
loop (an ideal force measurement, (17) at the controller's rate).  This subpackage
covers the loop as a user implements it:

* the controller period T and the adaptation period λ = N T;
* the update timing of (17): ``"literal"`` or ``"immediate"``;
* the force sensor's first-order low-pass and its delay (:class:`Sensor`);
* a stiffness known only as an interval.

:class:`ForceLoop` gives the poles, η* (per stiffness and certified over an
interval), the stiffness limit, the delay margin and the step response; on a wall
that can only push, the approach and impact with contact loss and bouncing
(:meth:`ForceLoop.approach_response`, :class:`ApproachResponse`,
:class:`BounceCycle`) and the largest approach speed that keeps contact
(:meth:`ForceLoop.approach_speed_limit`);
:meth:`ForceLoop.design` returns a :class:`Design` report: the recommended η, or,
where no η keeps the damping asked for, why not and what would (:class:`Remedy`).
:class:`LawLoop` is the same exact analysis for any force-axis law of
:mod:`fti_analysis.controller.laws` (the paper's, its competitors, ros2_control's
admittance controller, Franka's force PI): the bound of its gain, its stiffness limit,
its delay margin and its step response, from the law's own declared tick.
Throughout, ``m`` and ``b`` are the target impedance of (41) in the force direction,
not the robot's mass.
"""

from ._approach import OUTCOMES, ApproachResponse, BounceCycle, SpeedLimit
from ._chart import MAX_CHART_POINTS, eta_chart
from ._compare import LawComparison, compare_laws
from ._forceloop import (
    ACCURACY,
    ETA_MAX,
    GROUP_RANGE,
    MAX_POINTS,
    MAX_TICKS_PER_PERIOD,
    UPDATES,
    CrackResponse,
    ForceLoop,
    StepResponse,
    minimise_over,
)
from ._lawapproach import LawApproach
from ._lawdesign import LawDesign
from ._lawloop import LawLoop
from ._report import Design, Remedy, json_number
from ._sensor import MAX_DELAY_SAMPLES, Sensor

__all__ = [
    "Sensor",
    "ForceLoop",
    "LawLoop",
    "LawDesign",
    "LawApproach",
    "LawComparison",
    "compare_laws",
    "Design",
    "Remedy",
    "eta_chart",
    "StepResponse",
    "CrackResponse",
    "ApproachResponse",
    "BounceCycle",
    "SpeedLimit",
    "OUTCOMES",
    "UPDATES",
    "MAX_DELAY_SAMPLES",
    "MAX_TICKS_PER_PERIOD",
    "GROUP_RANGE",
    "ETA_MAX",
    "MAX_POINTS",
    "ACCURACY",
    "MAX_CHART_POINTS",
    "minimise_over",
    "json_number",
]
