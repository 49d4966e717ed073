"""The paper's design points: the force-direction gains, stiffnesses and update rates it used.

Each number carries its source in the paper (equation, figure or section).  These
are data only; the mechanisms that use them live in other modules.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..controller import Impedance6

__all__ = [
    "DesignPoint",
    "DESIGN_POINTS",
    "EXPERIMENT_POINTS",
    "KE_EXPERIMENT",
    "LAM_PAPER",
    "M_EXPERIMENT",
    "B_EXPERIMENT_Z",
    "M_SIM",
    "IMPEDANCE_EXPERIMENT",
    "FD_EXPERIMENT",
    "T_EXPERIMENT",
    "ETA_EXPERIMENT",
    "TRAVEL_EXPERIMENT",
]

#: Sampling period of the controller, Section VII text after (50): "(600*0.005)".
LAM_PAPER = 0.005
#: Target inertia in the simulations, Section VII-A: "M = I".
M_SIM = 1.0
#: Target inertia of the experiments, Section VIII: "M = diag{50 50 50 1 1 1}".
M_EXPERIMENT = 50.0
#: Target damping of the experiments in the force (z) direction, Section VIII:
#: "B = diag{3142 3142 1571 ...}", "Damping in the z direction was reduced".
B_EXPERIMENT_Z = 1571.0
#: Environment stiffness range ASSUMED for the experiments (N/m); the paper gives
#: none ("The exact location and stiffness of each surface is unknown", Sec. VIII).
#: Two decades, 1e4 to 1e6, bracketing the simulations' "stiff" 4e4-8e4 of (49)-(52):
#: the lower end is a compliant sheet, the upper end a hard surface seen through a
#: wrist force sensor, whose own stiffness (order 1e6 N/m for a JR3-class sensor)
#: caps what the loop can see.  Both surfaces get the same range; the analysis
#: reports how the verdict changes across it.
KE_EXPERIMENT = (1.0e4, 1.0e6)


@dataclass(frozen=True)
class DesignPoint:
    """One force-direction design of the paper.

    Attributes
    ----------
    name : str
        Short key, e.g. ``"fig3"``.
    figure : str
        The figure(s) of the paper that use it.
    m, b : float
        Target inertia and damping in the force-controlled direction.
    lam : float
        Adaptation/sampling period λ in seconds.
    ke : tuple of float
        Environment stiffnesses the design meets (N/m): the extremes of the
        stiffness schedule the paper gives for that figure.
    etas : tuple of float
        Update rates η the paper used with this design (empty: no adaptation).
    paper_verdict : dict
        What the paper reports for each η in ``etas``: "stable", "oscillatory".
    source : str
        Where in the paper the numbers come from.
    """

    name: str
    figure: str
    m: float
    b: float
    lam: float
    ke: tuple[float, ...]
    etas: tuple[float, ...]
    paper_verdict: dict
    source: str


DESIGN_POINTS: dict[str, DesignPoint] = {
    "fig3": DesignPoint(
        name="fig3",
        figure="Fig. 3",
        m=M_SIM,
        b=600.0,
        lam=LAM_PAPER,
        ke=(35_000.0, 45_000.0),
        etas=(0.75, 0.2, 0.05),
        paper_verdict={0.75: "oscillatory", 0.2: "stable", 0.05: "stable"},
        source="Sec. VII-B: B = diag[600, 20, 20], k_e from (50), eta = 0.75, 0.2, 0.05",
    ),
    "fig8": DesignPoint(
        name="fig8",
        figure="Fig. 8",
        m=M_SIM,
        b=440.0,
        lam=LAM_PAPER,
        ke=(40_000.0, 80_000.0),
        etas=(0.3,),
        paper_verdict={0.3: "stable"},
        source="Sec. VII-C: B = diag[440, 40, 440], k_e from (51), eta = 0.3 < 0.6875",
    ),
    "fig10_b200": DesignPoint(
        name="fig10_b200",
        figure="Fig. 10",
        m=M_SIM,
        b=200.0,
        lam=LAM_PAPER,
        ke=(35_000.0, 45_000.0),
        etas=(),
        paper_verdict={},
        source="Sec. VII-D: b = 200 < 2*sqrt(40000), k_e from (52), no adaptation; 'chattering'",
    ),
    "fig11_12": DesignPoint(
        name="fig11_12",
        figure="Figs. 10-13",
        m=M_SIM,
        b=400.0,
        lam=LAM_PAPER,
        ke=(35_000.0, 45_000.0),
        etas=(0.8, 0.67, 0.2),
        paper_verdict={0.8: "oscillatory", 0.67: "oscillatory", 0.2: "stable"},
        source="Sec. VII-D: b = diag[400, 20, 20], k_e from (52), eta = 0.67, 0.8 (Fig. 11), "
        "0.2 best (Fig. 12)",
    ),
}

#: The experiments of Section VIII (PUMA 560 with a JR3 sensor, 200 Hz, Sec. VI text
#: after (48)), force direction z.  Not in DESIGN_POINTS because k_e is assumed.
EXPERIMENT_POINTS: dict[str, DesignPoint] = {
    "exp_flat": DesignPoint(
        name="exp_flat",
        figure="Fig. 15",
        m=M_EXPERIMENT,
        b=B_EXPERIMENT_Z,
        lam=LAM_PAPER,
        ke=KE_EXPERIMENT,
        etas=(0.001,),
        paper_verdict={0.001: "stable"},
        source="Sec. VIII: M = 50, B_z = 1571, flat hard surface, eta = 0.001; 200 Hz (Sec. VI); "
        "k_e assumed (KE_EXPERIMENT)",
    ),
    "exp_curved": DesignPoint(
        name="exp_curved",
        figure="Fig. 17",
        m=M_EXPERIMENT,
        b=B_EXPERIMENT_Z,
        lam=LAM_PAPER,
        ke=KE_EXPERIMENT,
        etas=(0.02,),
        paper_verdict={0.02: "stable"},
        source="Sec. VIII: M = 50, B_z = 1571, curved steel sheet, eta = 0.02; 200 Hz (Sec. VI); "
        "k_e assumed (KE_EXPERIMENT)",
    ),
}


#: The impedance of the experiments, Section VIII: "M = diag{50 50 50 1 1 1},
#: B = diag{3142 3142 1571 31.4 31.4 31.4}, and K = diag{31583 31583 11844 237 237 237}"
#: (the printed "31 583" and "11 844" are thousands separators).
IMPEDANCE_EXPERIMENT = Impedance6(
    m=(50.0, 50.0, 50.0, 1.0, 1.0, 1.0),
    b=(3142.0, 3142.0, 1571.0, 31.4, 31.4, 31.4),
    k=(31583.0, 31583.0, 11844.0, 237.0, 237.0, 237.0),
)

#: Desired force of the experiments, Section VIII: "f_d = [0 0 -20N 0 0]" (printed with
#: five entries; the sixth, a moment, is 0 too): 20 N pressing down (-z).
FD_EXPERIMENT = (0.0, 0.0, -20.0, 0.0, 0.0, 0.0)

#: Control period of the experiments: "our experiments with PUMA 560 arm have achieved a
#: sampling rate of 200 Hz" (Sec. VI, after (48)).  The adaptation period is the same.
T_EXPERIMENT = 0.005

#: Update rates of the experiments, Section VIII: "For the flat hard surface, eta was
#: chosen as 0.001 and for the curved stiff surface eta was increased to 0.02".
ETA_EXPERIMENT = {"flat": 0.001, "curved": 0.02}

#: The motion of the experiments, Section VIII: "moving in the negative z direction onto
#: a surface, and then moving 25 cm along the surface in the x direction in 15 s".
TRAVEL_EXPERIMENT = {"distance": 0.25, "duration": 15.0}
