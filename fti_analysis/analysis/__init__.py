"""Analysis of a robot's force loop built from objects (an arm, a model, a pose).

The first pieces of the architecture's ``analysis`` layer: the (48) eigenvalues of
time-delay control for any arm, the inertia a force feels along a task direction
at a pose, and the one-axis :class:`fti_analysis.design.ForceLoop` of a robot at a
pose with the time-delay inner loop.  The full robot-loop linearization of the
paper's three-link arm is still :mod:`fti_analysis.closed_loop`.
"""

from ._pose import TdcEigenvalues, apparent_inertia, pose_force_loop, tdc_eigenvalues

__all__ = ["TdcEigenvalues", "tdc_eigenvalues", "apparent_inertia", "pose_force_loop"]
