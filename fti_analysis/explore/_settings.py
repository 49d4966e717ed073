"""LoopSettings: the numbers one explorer view is computed from."""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

from .._validation import as_count, nonnegative_float, positive_float
from ..design import UPDATES, ForceLoop, Sensor

__all__ = ["LoopSettings", "INNERS"]

#: The 1-D inner loops the explorer offers (see :class:`fti_analysis.design.ForceLoop`).
INNERS = ("ideal", "tdc")


@dataclass(frozen=True)
class LoopSettings:
    """One setting of the force loop: what every view of the explorer is computed from.

    Attributes
    ----------
    m, b : float
        Target inertia (kg) and damping (N s/m) of (41) along the force axis, > 0.
    ke_min, ke_max : float
        The stiffness range the design must cover (N/m), 0 < ke_min <= ke_max.
    ke : float
        The nominal stiffness (N/m) of the poles and the responses, > 0 (it may lie
        outside the range).
    rate_hz : float
        Controller rate 1/T (Hz), > 0.
    n_lam : int
        Controller ticks per adaptation period, >= 1: λ = n_lam T.  The explorer
        sets λ this way so that λ/T is always the whole number the loop needs.
    update : {"literal", "immediate"}
        The update timing of (17).
    cutoff_hz : float or None
        The force sensor's first-order low-pass (Hz); None: no filter.
    delay : int
        The sensor's delay in controller ticks, >= 0.
    eta : float
        Update rate η of (17), >= 0.
    fd : float
        Desired force (N), > 0 (for the crack's contact check and the robot run).
    inner : {"ideal", "tdc"}
        The 1-D inner loop; ``"tdc"`` needs ``robot_mass``.
    robot_mass, model_mass : float or None
        For ``"tdc"``: the robot's inertia along the force axis and the model's (kg),
        > 0 where given (also with ``"ideal"``, which keeps them for a switch to
        ``"tdc"``).
    approach_speed : float
        The tool's speed toward the wall before the impact (m/s), > 0, for the
        approach view (:meth:`~fti_analysis.design.ForceLoop.approach_response` at the
        nominal stiffness); default 0.01 (10 mm/s).  The robot run keeps its own
        scenario's approach.

    Raises
    ------
    ValueError, TypeError
        For a field out of its range or of the wrong type; the message names it and
        the value.

    Examples
    --------
    >>> s = LoopSettings(m=1.0, b=440.0, ke_min=4e4, ke_max=8e4, ke=8e4, rate_hz=1000.0,
    ...                  n_lam=5, eta=0.3, fd=20.0)
    >>> s.T, s.lam
    (0.001, 0.005)
    >>> round(s.loop().eta_bound(8e4), 4), round(s.loop().eta_bound_over(4e4, 8e4)[0], 4)
    (0.8349, 0.7879)
    """

    m: float
    b: float
    ke_min: float
    ke_max: float
    ke: float
    rate_hz: float
    n_lam: int = 1
    update: str = "literal"
    cutoff_hz: float | None = None
    delay: int = 0
    eta: float = 0.0
    fd: float = 20.0
    inner: str = "ideal"
    robot_mass: float | None = None
    model_mass: float | None = None
    approach_speed: float = 0.01

    def __post_init__(self) -> None:
        for name in ("m", "b", "ke_min", "ke_max", "ke", "rate_hz", "fd", "approach_speed"):
            object.__setattr__(self, name, positive_float(name, getattr(self, name)))
        if self.ke_min > self.ke_max:
            raise ValueError(
                f"ke_min must not exceed ke_max, got ke_min={self.ke_min!r}, ke_max={self.ke_max!r}"
            )
        object.__setattr__(self, "n_lam", as_count("n_lam", self.n_lam, minimum=1))
        object.__setattr__(self, "delay", as_count("delay", self.delay, minimum=0))
        object.__setattr__(self, "eta", nonnegative_float("eta", self.eta))
        if self.cutoff_hz is not None:
            object.__setattr__(self, "cutoff_hz", positive_float("cutoff_hz", self.cutoff_hz))
        if not isinstance(self.update, str) or self.update not in UPDATES:
            raise ValueError(f"update must be one of {UPDATES}, got {self.update!r}")
        if not isinstance(self.inner, str) or self.inner not in INNERS:
            raise ValueError(f"inner must be one of {INNERS}, got {self.inner!r}")
        for name in ("robot_mass", "model_mass"):  # kept for "tdc" while "ideal" is shown
            if getattr(self, name) is not None:
                object.__setattr__(self, name, positive_float(name, getattr(self, name)))
        if self.inner == "tdc" and self.robot_mass is None:
            raise ValueError("inner='tdc' needs robot_mass, the robot's inertia (kg) on the axis")

    @property
    def T(self) -> float:
        """Controller period (s)."""
        return 1.0 / self.rate_hz

    @property
    def lam(self) -> float:
        """Adaptation period λ = n_lam T (s)."""
        return self.n_lam / self.rate_hz

    @property
    def sensor(self) -> Sensor:
        """The sensor of the 1-D loop."""
        return Sensor(cutoff_hz=self.cutoff_hz, delay_samples=self.delay)

    def loop(self) -> ForceLoop:
        """The :class:`~fti_analysis.design.ForceLoop` of these settings.

        Raises
        ------
        ValueError
            What ForceLoop refuses; where its message speaks of T or lam, it says
            that T = 1/rate_hz and lam = n_lam T, with their values.
        """
        tdc = self.inner == "tdc"
        try:
            return self._loop(tdc)
        except ValueError as exc:
            if re.search(r"\b(T|lam)\b", str(exc)):
                raise ValueError(
                    f"{exc} (T = 1/rate_hz, lam = n_lam T: rate_hz={self.rate_hz!r} Hz, "
                    f"n_lam={self.n_lam!r})"
                ) from exc
            raise

    def _loop(self, tdc: bool) -> ForceLoop:
        return ForceLoop(
            self.m,
            self.b,
            self.lam,
            T=self.T,
            update=self.update,
            sensor=self.sensor,
            inner=self.inner,
            robot_mass=self.robot_mass if tdc else None,
            model_mass=self.model_mass if tdc else None,
        )

    def replace(self, **changes) -> LoopSettings:
        """A copy with some fields changed (checked again).

        Parameters
        ----------
        **changes
            Field name -> new value.
        """
        return replace(self, **changes)
