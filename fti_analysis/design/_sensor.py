"""The force sensor as the design layer sees it: a first-order low-pass and a sample delay."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._validation import as_count, as_positive
from ..sensor import MAX_DELAY_SAMPLES

__all__ = ["Sensor", "MAX_DELAY_SAMPLES"]

# MAX_DELAY_SAMPLES is one limit with fti_analysis.sensor.ForceSensor: a tick of delay is
# one state of the loop map, so the bound keeps an eigenvalue problem of at most about
# 260 x 260; a real wrist sensor is a few ticks late.


@dataclass(frozen=True)
class Sensor:
    """The force measurement of the loop: filter, then sample, then delay.

    A first-order continuous-time low-pass, time constant τ = 1/(2π ``cutoff_hz``),
    acts on the true contact force; its output is sampled at each controller tick
    and the controller uses the sample taken ``delay_samples`` ticks earlier.  The
    reading used at tick k is y((k - d) T), with dy/dt = (f_e - y)/τ.

    Parameters
    ----------
    cutoff_hz : float or None, optional
        Cut-off frequency (Hz) of the low-pass, > 0; ``None`` (default) for no
        filter (the force itself is sampled).
    delay_samples : int, optional
        Whole controller ticks between the sample and its use, 0 ≤ d ≤
        :data:`MAX_DELAY_SAMPLES`.  Default 0.

    Raises
    ------
    ValueError, TypeError
        For a cut-off that is not a positive finite number, or a delay that is not
        a whole number in range; the message names the parameter.

    Examples
    --------
    >>> s = Sensor(cutoff_hz=31.25, delay_samples=1)   # the JR3-like sensor of Sec. VIII
    >>> round(s.tau * 1e3, 3)   # ms
    5.093
    >>> Sensor().is_ideal
    True
    """

    cutoff_hz: float | None = None
    delay_samples: int = 0

    def __post_init__(self) -> None:
        if self.cutoff_hz is not None:
            cut = as_positive("cutoff_hz", self.cutoff_hz)
            if cut.ndim:
                raise TypeError(f"cutoff_hz must be a number or None, got {self.cutoff_hz!r}")
            object.__setattr__(self, "cutoff_hz", float(cut))
        d = as_count("delay_samples", self.delay_samples, minimum=0)
        if d > MAX_DELAY_SAMPLES:
            raise ValueError(
                f"delay_samples must be at most {MAX_DELAY_SAMPLES} ticks, "
                f"got {self.delay_samples!r}"
            )
        object.__setattr__(self, "delay_samples", d)

    @property
    def tau(self) -> float:
        """The filter's time constant 1/(2π f_c) in seconds; 0.0 without a filter."""
        return 0.0 if self.cutoff_hz is None else 1.0 / (2.0 * math.pi * self.cutoff_hz)

    @property
    def is_ideal(self) -> bool:
        """True without filter and delay: the controller reads f_e(kT) itself."""
        return self.cutoff_hz is None and self.delay_samples == 0

    @classmethod
    def from_force_sensor(cls, sensor) -> Sensor:
        """The filter and delay of a simulation's :class:`fti_analysis.sensor.ForceSensor`.

        Noise and quantisation do not enter the linear analysis; an infinite cut-off
        becomes ``None``.

        Parameters
        ----------
        sensor : fti_analysis.sensor.ForceSensor
            The simulation's sensor.

        Examples
        --------
        >>> from fti_analysis.sensor import ForceSensor
        >>> Sensor.from_force_sensor(ForceSensor())
        Sensor(cutoff_hz=31.25, delay_samples=1)
        """
        cut = None if sensor.cutoff_hz == math.inf else float(sensor.cutoff_hz)
        return cls(cutoff_hz=cut, delay_samples=int(sensor.delay_samples))

    def describe(self) -> str:
        """One line for tables and captions.

        Examples
        --------
        >>> Sensor(31.25, 1).describe()
        'low-pass 31.25 Hz, 1-tick delay'
        >>> Sensor().describe()
        'ideal (no filter, no delay)'
        """
        if self.is_ideal:
            return "ideal (no filter, no delay)"
        filt = "no filter" if self.cutoff_hz is None else f"low-pass {self.cutoff_hz:g} Hz"
        return f"{filt}, {self.delay_samples}-tick delay"
