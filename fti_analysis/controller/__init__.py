"""The force-tracking controller on any serial arm: the pose (n >= 6) or position (n >= 3) task.

The public names live here; the implementation is in private modules
(:mod:`~fti_analysis.controller._laws`, :mod:`~fti_analysis.controller._reference`,
:mod:`~fti_analysis.controller._force_tracking`).

* the laws as small plain-float functions: :func:`impedance_command` (13)/(41),
  :func:`adaptive_update` (17), :func:`resolve_acceleration` (``J^{-1}``, or a
  pseudo-inverse with null-space joint damping for n > 6), :func:`tdc_torque` (42),
  :func:`computed_torque` (4), :func:`orientation_error`, :func:`check_direction`;
* :class:`ForceTrackingController`, which calls them once per period, with an
  :class:`Impedance6` (the pose task) or an :class:`ImpedanceGains` (the position task);
* :class:`ApproachReference` (and :func:`minimum_jerk`): hold a pose, move along the
  force direction to a point beyond the environment; :class:`TraverseReference`: down
  onto a surface, then along x (Sec. VIII); :class:`TravelReference`: hold x_e' along
  x, travel along z (Sec. VII);
* desired-force profiles: :class:`ConstantForce`, :class:`BurrForceStep` (Fig. 13).

With the six-axis PUMA 560, the Sec. VIII impedance, a :class:`TraverseReference` and
``direction=(0, 0, -1)`` it is the controller of the Sec. VIII experiments
(:func:`fti_analysis.paper.experiments.build`); with the three-link arm, an
:class:`ImpedanceGains`, a :class:`TravelReference` and
``direction=(1, 0, 0)`` that of the Sec. VII simulations
(:func:`fti_analysis.paper.scenarios.run`).

Examples
--------
>>> from fti_analysis.controller import adaptive_update, check_direction
>>> check_direction("direction", (1, 0, 0))
(1.0, 0.0, 0.0)
>>> round(adaptive_update(0.0, 20.0, 0.001, 1571.0), 10)
1.27307e-05
"""

from ._force_tracking import INNER_LOOPS, TASKS, UPDATES, ForceTrackingController
from ._impedance import Impedance6, ImpedanceGains
from ._laws import (
    adaptive_update,
    check_direction,
    computed_torque,
    impedance_command,
    orientation_error,
    resolve_acceleration,
    tdc_torque,
)
from ._profiles import BurrForceStep, ConstantForce
from ._reference import ApproachReference, TravelReference, TraverseReference, minimum_jerk

__all__ = [
    "ForceTrackingController",
    "Impedance6",
    "ImpedanceGains",
    "ApproachReference",
    "TraverseReference",
    "TravelReference",
    "ConstantForce",
    "BurrForceStep",
    "UPDATES",
    "INNER_LOOPS",
    "TASKS",
    "impedance_command",
    "adaptive_update",
    "resolve_acceleration",
    "tdc_torque",
    "computed_torque",
    "orientation_error",
    "check_direction",
    "minimum_jerk",
]
