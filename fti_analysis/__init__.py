"""fti-analysis: the force-tracking impedance controller of Jung, Hsia & Bonitz (2004).

Analysis, design and simulation of the controller of S. Jung, T. C. Hsia and
R. G. Bonitz, "Force Tracking Impedance Control of Robot Manipulators Under
Unknown Environment", IEEE Trans. Control Systems Technology 12(3), 2004.

Submodules are imported lazily (PEP 562) so that ``import fti_analysis`` stays
fast; ``fti_analysis.stability`` and the public names listed in ``__all__``
load their module on first use.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

# Public name -> private or public submodule that defines it.  Each module adds
# its own lines here (one line per public name) when it lands.
_PUBLIC: dict[str, str] = {
    "taylor_eta_bound": "stability",
    "MODELS": "stability",
    "BETA_RANGE": "stability",
    "KAPPA_RANGE": "stability",
    "QP_BETA_RANGE": "stability",
    "QP_KAPPA_RANGE": "stability",
    "ZETA_OSCILLATORY": "stability",
    "closed_loop_poles": "stability",
    "spectral_radius": "stability",
    "exact_eta_bound": "stability",
    "stability_chart": "stability",
    "StabilityChart": "stability",
    "stability_verdict": "stability",
    "loop_transfer": "stability",
    "stable_periods": "stability",
    "StablePeriods": "stability",
    "quasipolynomial_roots": "stability",
    "QuasiPolynomialRoots": "stability",
    "chain_root_estimate": "stability",
    "DesignPoint": "parameters",
    "DESIGN_POINTS": "parameters",
    "EXPERIMENT_POINTS": "parameters",
    "routh_array": "routh",
    "routh_conditions": "routh",
    "routh_count": "routh",
    "Erratum": "errata",
    "derivation_steps": "derivation",
    "DerivedEquation": "derivation",
    "quasi_polynomial": "derivation",
    "taylor_polynomial": "derivation",
    "Arm": "arm",
    "nominal_arm": "arm",
    "true_arm": "arm",
    "nominal_arm6": "puma560",
    "true_arm6": "puma560",
    "Wall": "environment",
    "Environment": "environment",
    "contact_force": "environment",
    "ForceTrackingController": "controller",
    "ImpedanceGains": "parameters",
    "SimulationResult": "sim",
    "SimulationDiverged": "sim",
    "Scenario": "scenarios",
    "SCENARIOS": "scenarios",
    "run_scenario": "scenarios",
    "save_figures": "figures",
    "evaluate_claims": "claims",
    "ClosedLoopPoint": "closed_loop",
    "LoopLinearization": "closed_loop",
    "closed_loop_eta_bound": "closed_loop",
    "closed_loop_sweep": "closed_loop",
    "tdc_eigenvalues": "closed_loop",
    "loop_verdict": "closed_loop",
    "FlatSurface": "surfaces",
    "CurvedSheet": "surfaces",
    "ForceSensor": "sensor",
    "SensorState": "sensor",
    "Impedance6": "parameters",
    "IMPEDANCE_EXPERIMENT": "parameters",
    "TraverseReference": "controller",
    "orientation_error": "controller",
    "ExperimentResult": "experiments",
    "experiment_metrics": "experiments",
    "simulate_experiment": "experiments",
    "Experiment": "experiments",
    "EXPERIMENTS": "experiments",
    "run_experiment": "experiments",
    "sensitivity": "experiments",
    "ForceLoop": "design",
    "Sensor": "design",
    "SerialArm": "robot",
    "Explorer": "explore",
}

# Submodules reachable as attributes, e.g. ``fti_analysis.stability``.
_SUBMODULES: tuple[str, ...] = (
    "routh",
    "derivation",
    "errata",
    "arm",
    "puma560",
    "cli",
    "parameters",
    "stability",
    "environment",
    "scenarios",
    "figures",
    "claims",
    "closed_loop",
    "surfaces",
    "sensor",
    "controller",
    "env",
    "sim",
    "experiments",
    "design",
    "robot",
    "analysis",
    "explore",
)

__all__ = sorted(_PUBLIC) + list(_SUBMODULES)


def __getattr__(name: str) -> Any:
    if name in _PUBLIC:
        module = importlib.import_module(f".{_PUBLIC[name]}", __name__)
        return getattr(module, name)
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
