"""fti-analysis: the force-tracking impedance controller of Jung, Hsia & Bonitz (2004).

Analysis, design and simulation of the controller of S. Jung, T. C. Hsia and
R. G. Bonitz, "Force Tracking Impedance Control of Robot Manipulators Under
Unknown Environment", IEEE Trans. Control Systems Technology 12(3), 2004.

The public names live in the subpackages and modules, each with its own explicit
``__all__`` (scikit-learn style): the general machinery

* :mod:`fti_analysis.robot` (any serial arm: DH tables, roboticstoolbox models, URDFs),
* :mod:`fti_analysis.controller` (the force-tracking controller on n joints),
* :mod:`fti_analysis.env` (environments), :mod:`fti_analysis.sensor` (force sensors),
* :mod:`fti_analysis.sim` (one simulator, one result type, the metrics),
* :mod:`fti_analysis.analysis`, :mod:`fti_analysis.design` (the loop as implemented),
* :mod:`fti_analysis.explore` (the JupyterLab explorer);

the paper's mathematics (:mod:`~fti_analysis.derivation`, :mod:`~fti_analysis.routh`,
:mod:`~fti_analysis.errata`, :mod:`~fti_analysis.stability`,
:mod:`~fti_analysis.closed_loop`); and the paper's catalogue, :mod:`fti_analysis.paper`
(the PUMA 560, the Sec. VII scenarios, the Sec. VIII experiments, the figures and
claims).

Only a few headline names are re-exported here (:data:`HEADLINES`).  Modules and
headline names are imported on first use (PEP 562), so ``import fti_analysis`` loads
neither sympy nor python-control.

Examples
--------
>>> import fti_analysis
>>> fti_analysis.SerialArm is fti_analysis.robot.SerialArm
True
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

#: The modules and subpackages reachable as attributes, e.g. ``fti_analysis.sim``.
MODULES: tuple[str, ...] = (
    "robot",
    "controller",
    "env",
    "sensor",
    "sim",
    "analysis",
    "design",
    "export",
    "identify",
    "sweep",
    "explore",
    "derivation",
    "routh",
    "errata",
    "stability",
    "closed_loop",
    "spread",
    "paper",
    "cli",
)

#: Headline names: the entry points of the README, each the module's own public name.
HEADLINES: dict[str, str] = {
    "SerialArm": "robot",
    "from_roboticstoolbox": "robot",
    "from_urdf": "robot",
    "ForceTrackingController": "controller",
    "simulate": "sim",
    "SimulationResult": "sim",
    "SimulationDiverged": "sim",
    "ForceLoop": "design",
    "Sensor": "design",
    "Explorer": "explore",
    "taylor_eta_bound": "stability",
    "exact_eta_bound": "stability",
    "run_sweep": "sweep",
}

__all__ = sorted(HEADLINES) + list(MODULES)


def __getattr__(name: str) -> Any:
    if name in HEADLINES:
        return getattr(importlib.import_module(f".{HEADLINES[name]}", __name__), name)
    if name in MODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
