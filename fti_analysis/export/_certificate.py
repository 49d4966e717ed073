"""The certificate an exported law carries: what was analysed, and what holds for it.

A :class:`Certificate` is computed by :func:`certify` from a
:class:`~fti_analysis.design.LawLoop` (the law with its gains, the sensor, the plant)
and a stiffness range, and checked before it is returned: the law's gain below the
gain's certified bound over the range, and the period map's spectral radius below 1
at every stiffness of a grid over the range and at the bound's worst stiffness.  The
exported C and YAML state it in their comments; :mod:`fti_analysis.export._c` also
compiles its ranges into the C ``init``'s checks.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .._validation import positive_float

__all__ = ["Certificate", "certify", "GRID", "wrap_lines"]

#: The stiffnesses (log-spaced over the range, ends included) at which the
#: certificate checks the loop's spectral radius at the law's gain.
GRID = 65


@dataclass(frozen=True)
class Certificate:
    """What an exported law was analysed as, and the margins that hold for it.

    Attributes
    ----------
    law : str
        The law's name (``"jung"``, ``"admittance"``).
    params : dict
        The law's parameters (:meth:`~fti_analysis.controller.laws.ForceLaw.params`).
    T, rate_hz : float
        The controller period (s) and its rate 1/T (Hz).
    lam : float or None
        The adaptation period λ of (17) (s); None for a law without one.
    N : int
        λ/T, the ticks per adaptation period (1 without (17)).
    update : str or None
        The timing of (17) (``"literal"``, ``"immediate"``); None without (17).
    sensor : str
        The force measurement analysed (:meth:`~fti_analysis.design.Sensor.describe`).
    sensor_cutoff_hz : float or None
        Its low-pass cut-off (Hz), None without a filter.
    sensor_delay : int
        Its delay in ticks.
    plant : str
        What the command drives in the analysis (``"ideal acceleration"``, ...).
    ke_min, ke_max : float
        The stiffness range (N/m) certified.
    gain_name : str or None
        The law's gain (``"eta"``), None for a law without one.
    gain : float or None
        Its value in the export.
    gain_bound : float
        The gain's certified bound over the range (the loop is stable for every gain in
        (0, gain_bound) at every stiffness of the range; nan without a gain).  A gain of 0
        is refused: the idle integrator of (17) is then a pole on z = 1.
        :meth:`~fti_analysis.design.LawLoop.gain_bound_over`: checked a posteriori at
        bound (1 - 1e-9) on a grid four times finer than its scan.
    ke_worst : float
        The stiffness at which the bound is reached (nan without a gain).
    gain_margin : float
        gain_bound / gain (inf at gain 0, nan without a gain).
    spectral_radius : float
        The largest spectral radius per adaptation period over :data:`GRID` stiffnesses
        of the range and ``ke_worst``, at the export's gain (< 1: checked).
    ke_limit : float
        The largest stiffness up to which the loop is stable at the gain (N/m; inf
        when stable to the top of the search).
    delay_margin : int
        The extra whole ticks of sensor delay the loop tolerates at ``ke_max`` and the
        gain (:meth:`~fti_analysis.design.LawLoop.delay_margin`, at most 64 checked).
    version : str
        The toolkit's version that computed it.
    """

    law: str
    params: dict
    T: float
    rate_hz: float
    lam: float | None
    N: int
    update: str | None
    sensor: str
    sensor_cutoff_hz: float | None
    sensor_delay: int
    plant: str
    ke_min: float
    ke_max: float
    gain_name: str | None
    gain: float | None
    gain_bound: float
    ke_worst: float
    gain_margin: float
    spectral_radius: float
    ke_limit: float
    delay_margin: int
    version: str

    def as_dict(self) -> dict:
        """The fields as a plain dict (``params`` copied)."""
        out = asdict(self)
        out["params"] = dict(self.params)
        return out

    def lines(self) -> list[str]:
        """The certificate as lines of text, for the exported files' comments.

        Numbers to 6 significant digits (the bound and the worst stiffness come out of
        a search: their last digits are not reproducible to the bit across machines).
        """
        par = ", ".join(f"{k} = {_g(v)}" for k, v in self.params.items())
        out = [
            f"Certificate computed by fti-analysis {self.version} (the exact sampled-data "
            "loop as implemented):",
            f"  law: {self.law} ({par})",
            f"  rate: {_g(self.rate_hz)} Hz (T = {_g(self.T)} s)",
        ]
        if self.lam is not None:
            ticks = f"{self.N} tick" + ("s" if self.N > 1 else "")
            out.append(f"  adaptation (17): lambda = {_g(self.lam)} s ({ticks}), "
                       f"update timing '{self.update}'")  # fmt: skip
        out += [
            f"  sensor assumed: {self.sensor}",
            f"  plant analysed: {self.plant}",
            f"  stiffness range: {_g(self.ke_min)} .. {_g(self.ke_max)} N/m",
        ]
        if self.gain_name is not None:
            out += [
                f"  {self.gain_name} = {_g(self.gain)}; certified bound {self.gain_name}* = "
                f"{_g(self.gain_bound)} over the range (reached at ke = {_g(self.ke_worst)} "
                f"N/m): stable for 0 < {self.gain_name} < {self.gain_name}*",
                f"  gain margin {self.gain_name}* / {self.gain_name} = {_g(self.gain_margin)}",
            ]
        lim = "none below the search's top" if math.isinf(self.ke_limit) else \
            f"{_g(self.ke_limit)} N/m"  # fmt: skip
        dm = f"{self.delay_margin}" + (" or more" if self.delay_margin >= 64 else "")
        out += [
            f"  largest spectral radius over the range: {self.spectral_radius:.6f} per "
            f"{'adaptation period' if self.N > 1 else 'tick'} (< 1: stable)",
            f"  stiffness limit at this gain: {lim}",
            f"  delay margin at ke = {_g(self.ke_max)} N/m: {dm} extra ticks of sensor delay",
        ]
        return out


def wrap_lines(lines: list[str], width: int = 86) -> list[str]:
    """Lines wrapped to ``width``, continuations indented 4 more than their line."""
    import textwrap

    out: list[str] = []
    for ln in lines:
        indent = " " * (len(ln) - len(ln.lstrip()))
        out += textwrap.wrap(ln, width, subsequent_indent=indent + "    ") or [""]
    return out


def _g(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _plant(loop) -> str:
    if loop.inner == "tdc":
        return (f"time-delay control (42) of a robot axis of mass {_g(loop.robot_mass)} kg "
                f"(model mass {_g(loop.model_mass)} kg), the law's acceleration its "
                "reference")  # fmt: skip
    kind = loop.law.command
    if kind == "acceleration":
        return "ideal acceleration: the commanded acceleration held over each tick"
    if kind == "position":
        return "a position interface: the tool at the commanded position at each tick's end"
    return (f"a force on a robot axis of mass {_g(loop.robot_mass)} kg and damping "
            f"{_g(loop.robot_damping)} N s/m")  # fmt: skip


def certify(loop, ke_min: float, ke_max: float) -> Certificate:
    """Certify a law's loop over a stiffness range, checked before it is returned.

    Parameters
    ----------
    loop : fti_analysis.design.LawLoop
        The law with its gains, the sensor and the plant.
    ke_min, ke_max : float
        The stiffness range (N/m), 0 < ke_min <= ke_max.

    Returns
    -------
    Certificate

    Raises
    ------
    TypeError
        If ``loop`` is not a LawLoop.
    ValueError
        If the range is not valid, or the law's gain is 0 or not below its certified
        bound over the range, or the loop is unstable somewhere on the range (the message
        gives the numbers).

    Examples
    --------
    >>> from fti_analysis.controller.laws import JungLaw
    >>> from fti_analysis.design import LawLoop, Sensor
    >>> c = certify(LawLoop(JungLaw(50.0, 1571.0, 0.02, 0.005), Sensor(31.25, 1)), 1e4, 1e5)
    >>> round(c.gain_bound, 4), round(c.gain_margin, 2), c.delay_margin
    (0.0395, 1.97, 0)
    """
    from .. import __version__
    from ..design import LawLoop

    if not isinstance(loop, LawLoop):
        raise TypeError(f"loop must be a fti_analysis.design.LawLoop, got {loop!r}")
    lo = positive_float("ke_min", ke_min)
    hi = positive_float("ke_max", ke_max)
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise ValueError(f"need 0 < ke_min <= ke_max < inf, got ke_min={ke_min!r}, "
                         f"ke_max={ke_max!r}")  # fmt: skip
    law = loop.law
    gain = law.gain
    grid = np.array([lo]) if lo == hi else np.geomspace(lo, hi, GRID)
    if law.gain_name is not None and gain == 0.0:
        raise ValueError(
            f"{law.gain_name} = 0 has no certificate: without adaptation the idle integrator of "
            f"(17) is a pole on z = 1 (marginal); certify a positive {law.gain_name} (the C "
            f"init still accepts {law.gain_name} = 0 at run time, to turn (17) off)"
        )
    if law.gain_name is not None:
        bound, worst = loop.gain_bound_over(lo, hi)
        if not gain < bound:
            raise ValueError(
                f"{law.gain_name} = {gain!r} is not below its certified bound "
                f"{law.gain_name}* = {bound:.6g} over ke = {lo:g} .. {hi:g} N/m (reached at "
                f"ke = {worst:.6g} N/m): no certificate for it"
            )
        margin = math.inf if gain == 0.0 else bound / gain
        grid = np.append(grid, worst)
    else:
        bound = worst = margin = math.nan
    radii = np.atleast_1d(loop.spectral_radius(grid))
    rho = float(np.max(radii))
    if not rho < 1.0:
        k = float(grid[int(np.argmax(radii))])
        raise ValueError(
            f"the loop is unstable at ke = {k:.6g} N/m of the range {lo:g} .. {hi:g} N/m "
            f"(spectral radius {rho:.6g}): no certificate for it"
        )
    adaptive = getattr(law, "lam", None) is not None
    sensor = loop.sensor
    return Certificate(
        law=law.name, params=dict(law.params()), T=float(law.T), rate_hz=1.0 / law.T,
        lam=float(law.lam) if adaptive else None, N=int(getattr(law, "N", 1)),
        update=getattr(law, "update", None) if adaptive else None, sensor=sensor.describe(),
        sensor_cutoff_hz=sensor.cutoff_hz, sensor_delay=int(sensor.delay_samples),
        plant=_plant(loop), ke_min=lo, ke_max=hi, gain_name=law.gain_name,
        gain=None if gain is None else float(gain), gain_bound=float(bound),
        ke_worst=float(worst), gain_margin=float(margin), spectral_radius=rho,
        ke_limit=float(loop.ke_limit()), delay_margin=int(loop.delay_margin(hi)),
        version=__version__,
    )  # fmt: skip
