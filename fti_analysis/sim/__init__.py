"""One simulator for any serial arm: :func:`simulate` and its :class:`SimulationResult`.

The public names live here; the implementation is in private modules
(:mod:`~fti_analysis.sim._simulate`, :mod:`~fti_analysis.sim._plant`,
:mod:`~fti_analysis.sim._result`).

* :func:`simulate`: the sampled-data loop of Fig. 1 for n joints -- RK4 substeps per
  control period on ``D q'' + h + tau_f = tau - J^T F``, Coulomb stick/slip, the
  environment (:mod:`fti_analysis.env`) and a sensor
  (:class:`fti_analysis.sensor.ForceSensor`, or ideal);
* :class:`SimulationResult`: named signals, the divergence report, ``to_dict()``,
  ``to_pandas()``, ``plot()``; :class:`SimulationDiverged`; the metrics
  :func:`force_metrics` (settling in a fraction of f_d, the final window) and
  :func:`window_metrics` (errors in newtons over named windows, Sec. VII's);
* ``simulate(..., backend="compiled")``: the same loop in C, the same floats bit for
  bit (:mod:`~fti_analysis.sim._compiled`; :class:`CompiledFallbackWarning` where it
  cannot run), and :class:`RecordFields`, the ``record=`` both loops record;
* :class:`Plant`, :func:`coulomb_torque`, :func:`plant_friction`: the plant's
  right-hand side and its friction.

It replaced both simulators the package had, with the same operations in the same
order: the six-axis one of Sec. VIII (bit for bit on both 20-s experiments) and the
three-link one of Sec. VII (bit for bit on every scenario):
:func:`fti_analysis.paper.experiments.run_experiment` and :func:`fti_analysis.paper.scenarios.run`
are this simulator with :class:`fti_analysis.controller.ForceTrackingController`.

Examples
--------
>>> from fti_analysis.sim import QD_MAX, simulate
>>> QD_MAX
20.0
"""

from ._plant import Plant, coulomb_torque, plant_friction
from ._record import RecordFields
from ._result import SimulationDiverged, SimulationResult, force_metrics, window_metrics
from ._simulate import BACKENDS, F_MAX, MAX_SUBSTEPS, QD_MAX, CompiledFallbackWarning, simulate

__all__ = [
    "simulate",
    "SimulationResult",
    "SimulationDiverged",
    "force_metrics",
    "window_metrics",
    "Plant",
    "coulomb_torque",
    "plant_friction",
    "QD_MAX",
    "F_MAX",
    "MAX_SUBSTEPS",
    "BACKENDS",
    "CompiledFallbackWarning",
    "RecordFields",
]
