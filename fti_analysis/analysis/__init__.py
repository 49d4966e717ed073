"""Analysis of a robot's force loop built from objects (an arm, a controller, an environment).

* :func:`robot_loop`: the whole sampled loop (plant, environment, the controller
  object itself) linearized at its contact rest point, for any arm with as many
  joints as task rows; :class:`RobotLoop` gives its poles and its eta*
  (:func:`eta_bound_scan`), :class:`LoopMap` one period of it;
* :func:`tdc_eigenvalues`: the (48) eigenvalues of time-delay control for any arm;
* :func:`apparent_inertia`: the inertia a force feels along a task direction at a pose;
* :func:`pose_force_loop`: the one-axis :class:`fti_analysis.design.ForceLoop` of a
  robot at a pose with the time-delay inner loop (redundant arms too).

The paper's three-link loop (:mod:`fti_analysis.closed_loop`) is this analysis on the
catalogue's operating points.
"""

from ._loop import (
    LoopMap,
    RobotLoop,
    eta_bound_scan,
    loop_jacobian,
    loop_state_names,
    loop_state_scales,
    robot_loop,
)
from ._pose import TdcEigenvalues, apparent_inertia, pose_force_loop, tdc_eigenvalues

__all__ = [
    "robot_loop",
    "RobotLoop",
    "LoopMap",
    "eta_bound_scan",
    "loop_state_names",
    "loop_state_scales",
    "loop_jacobian",
    "TdcEigenvalues",
    "tdc_eigenvalues",
    "apparent_inertia",
    "pose_force_loop",
]
