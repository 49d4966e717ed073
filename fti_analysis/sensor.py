"""A JR3-like wrist force sensor for the experiments of Section VIII (Figs. 15, 17).

Section VIII measures the contact force with "a JR3 wrist force sensor" read through
"a force sensor interface card" by a controller running at 200 Hz.  The paper gives
no sensor characteristics, so :class:`ForceSensor` models the three effects that a
sampled force loop is sensitive to, each a parameter with a stated default:

* **bandwidth**: a first-order low-pass on the true force, standing for the JR3
  receiver's DSP filters (cascaded low-pass stages at 500, 125, 31.25, 7.81 ... Hz);
* **sample delay**: the reading used at control instant k was latched
  ``delay_samples`` control periods earlier;
* **noise and resolution**: white Gaussian noise on each axis, and an optional
  quantisation step of the reading.

The simulator owns a :class:`SensorState` (from :meth:`ForceSensor.start`) and calls
:meth:`SensorState.advance` with the true contact force at every integration substep
and :meth:`SensorState.read` once per control period.  Both are plain-float code,
cheap enough for the inner loop.  The force convention is that of
:mod:`fti_analysis.env`: the force the robot exerts on the environment.  The
sensor reads the contact force only: a real wrist sensor also carries the weight and
inertia of the tool below it, which is taken here as compensated (gravity and bias
removed by the controller), so the reading is zero in free space up to noise.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._validation import (
    as_count,
    as_finite,
    nonnegative_float,
    positive_float,
)

__all__ = ["ForceSensor", "SensorState", "MAX_DELAY_SAMPLES", "MIN_RESOLUTION", "NOISE_BLOCK"]

#: Longest delay of a reading (control periods): the design layer's limit too.
MAX_DELAY_SAMPLES = 256
#: Smallest non-zero quantisation step (N): a reading divided by a smaller one overflows.
MIN_RESOLUTION = 1e-9

#: Noise is drawn from the Generator in blocks of this many 3-axis samples.  Fixed, so
#: that a seed and a number of reads determine the readings (the compiled loop of
#: :mod:`fti_analysis.sim` draws the same blocks).
NOISE_BLOCK = 1024


@dataclass(frozen=True)
class ForceSensor:
    """A JR3-like wrist force sensor: first-order filter, sample delay, noise, quantisation.

    The reading returned at control instant k is::

        quantise(y((k - delay_samples) T) + noise_k)

    with ``y`` the low-pass filtered true force, ``dy/dt = (f - y) / tau``,
    ``tau = 1 / (2 pi cutoff_hz)``, and ``y(t) = f0`` for ``t <= 0`` (the sensor had
    been reading ``f0`` before the start).

    Parameters
    ----------
    noise_std : float, optional
        Standard deviation (N) of the white Gaussian noise added to each axis of each
        reading, >= 0.  Default 0.1 N: a few counts of a JR3 reading (its force
        resolution is of the order of 1/4000 of full scale, about 0.025-0.05 N for
        the 100-200 N ranges of a PUMA-sized wrist sensor), i.e. 0.5 % of the
        20 N set-point, small against the +-20 % band the paper reports.
    cutoff_hz : float, optional
        Cut-off (Hz) of the first-order low-pass, > 0, or ``math.inf`` for no
        filter.  Default 31.25 Hz, one of the JR3 receiver's filter stages: the
        500 and 125 Hz stages lie above the 100 Hz Nyquist frequency of the 200 Hz
        controller and would pass aliased noise; 31.25 Hz is the first stage below
        it, with ``tau = 5.1 ms`` (about one control period) and a phase lag of
        about 9 degrees at 5 Hz, the order of the force loop's natural frequency
        ``sqrt(ke / m)``; the next stage, 7.81 Hz, would lag by 33 degrees there.
    delay_samples : int, optional
        Delay (control periods) of a reading, 0 ... :data:`MAX_DELAY_SAMPLES` (256).
        Default 1: the controller reads the sensor card at the start of a control
        period and the value it gets was latched by the card at the previous period,
        so the force used at instant k is that of instant k - 1.
    resolution : float, optional
        Quantisation step (N) of a reading: 0 (default) for none, the noise being
        larger than a count, or at least :data:`MIN_RESOLUTION` (1e-9 N).
    seed : int, optional
        Seed of the :func:`numpy.random.default_rng` that draws the noise, >= 0.

    Raises
    ------
    ValueError, TypeError
        For a parameter outside its range (the message names it).

    Examples
    --------
    >>> sensor = ForceSensor(noise_std=0.0)
    >>> round(sensor.tau * 1e3, 3)  # ms
    5.093
    >>> state = sensor.start((0.0, 0.0, 0.0), T=0.005)
    >>> state.advance((0.0, 0.0, -20.0), 0.005)
    >>> state.read()  # latched now, returned at the next read (one-sample delay)
    (0.0, 0.0, 0.0)
    >>> [round(c, 6) for c in state.read()]  # -20 (1 - exp(-T / tau))
    [0.0, 0.0, -12.506885]
    """

    noise_std: float = 0.1
    cutoff_hz: float = 31.25
    delay_samples: int = 1
    resolution: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "noise_std", nonnegative_float("noise_std", self.noise_std))
        if isinstance(self.cutoff_hz, int | float | np.integer | np.floating) and not isinstance(
            self.cutoff_hz, bool | np.bool_
        ):
            if self.cutoff_hz == math.inf:
                object.__setattr__(self, "cutoff_hz", math.inf)
            else:
                object.__setattr__(
                    self, "cutoff_hz", positive_float("cutoff_hz", self.cutoff_hz)
                )
        else:
            raise TypeError(f"cutoff_hz must be a real number, got {self.cutoff_hz!r}")
        object.__setattr__(
            self, "delay_samples", as_count("delay_samples", self.delay_samples, minimum=0)
        )
        if self.delay_samples > MAX_DELAY_SAMPLES:
            raise ValueError(
                f"delay_samples must be at most {MAX_DELAY_SAMPLES} (MAX_DELAY_SAMPLES, the "
                f"design layer's limit), got {self.delay_samples!r}"
            )
        object.__setattr__(self, "resolution", nonnegative_float("resolution", self.resolution))
        if 0.0 < self.resolution < MIN_RESOLUTION:
            raise ValueError(
                f"resolution must be 0 (none) or at least {MIN_RESOLUTION:g} N (a reading "
                f"divided by it must stay finite), got {self.resolution!r}"
            )
        object.__setattr__(self, "seed", as_count("seed", self.seed, minimum=0))

    @property
    def tau(self) -> float:
        """Filter time constant ``1 / (2 pi cutoff_hz)`` (s); 0 for no filter."""
        return 0.0 if self.cutoff_hz == math.inf else 1.0 / (2.0 * math.pi * self.cutoff_hz)

    def start(self, f0: ArrayLike, T: float) -> SensorState:
        """A fresh stateful sensor, filter and delay line at the force ``f0``.

        Parameters
        ----------
        f0 : array_like, shape (3,)
            The true force (N) before the start (zero in free space).
        T : float
            Control period (s), > 0: :meth:`SensorState.read` is called once per T.

        Returns
        -------
        SensorState

        Raises
        ------
        ValueError, TypeError
            For ``f0`` not a finite 3-vector or ``T`` not positive.
        """
        f = as_finite("f0", f0)
        if f.shape != (3,):
            raise ValueError(f"f0 must be a 3-vector (Fx, Fy, Fz), got shape {f.shape}: {f0!r}")
        T_ = positive_float("T", T)
        return SensorState(self, (float(f[0]), float(f[1]), float(f[2])), T_)

    def describe(self) -> str:
        """One line with the sensor model, for captions.

        Examples
        --------
        >>> ForceSensor().describe()
        'force sensor: first-order low-pass 31.25 Hz, 1-sample delay, noise 0.1 N rms per axis'
        """
        filt = (
            "no filter"
            if self.cutoff_hz == math.inf
            else f"first-order low-pass {self.cutoff_hz:g} Hz"
        )
        text = (
            f"force sensor: {filt}, {self.delay_samples}-sample delay, "
            f"noise {self.noise_std:g} N rms per axis"
        )
        if self.resolution > 0.0:
            text += f", resolution {self.resolution:g} N"
        return text


class SensorState:
    """The running sensor: filter state, delay line and noise stream (see :class:`ForceSensor`).

    Made by :meth:`ForceSensor.start`.  :meth:`advance` does not validate its input
    (it runs in the simulator's inner loop); :meth:`read`, once per control period,
    refuses a filter output that is not finite (a NaN or infinite true force is a
    simulation that diverged, never a reading).

    Parameters
    ----------
    sensor : ForceSensor
        The parameters.
    f0 : tuple of 3 float
        The force (N) at the start: the filter's state and the delay line's contents.
    T : float
        Control period (s).

    Attributes
    ----------
    sensor : ForceSensor
        The parameters.
    T : float
        Control period (s).
    reads : int
        Number of :meth:`read` calls so far.
    """

    __slots__ = (
        "sensor",
        "T",
        "reads",
        "_y0",
        "_y1",
        "_y2",
        "_tau",
        "_h_last",
        "_a_last",
        "_line",
        "_rng",
        "_noise",
        "_i_noise",
        "_std",
        "_res",
    )

    def __init__(self, sensor: ForceSensor, f0: tuple[float, float, float], T: float) -> None:
        self.sensor = sensor
        self.T = T
        self.reads = 0
        self._y0, self._y1, self._y2 = f0
        self._tau = sensor.tau
        self._h_last = -1.0  # cache of the filter gain for the last substep length
        self._a_last = 1.0
        d = sensor.delay_samples
        self._line: deque[tuple[float, float, float]] = deque([f0] * d)
        self._rng = np.random.default_rng(sensor.seed)
        self._noise: list[list[float]] = []
        self._i_noise = NOISE_BLOCK
        self._std = sensor.noise_std
        self._res = sensor.resolution

    @property
    def filtered(self) -> tuple[float, float, float]:
        """The current filter output (N), noise-free and undelayed, for plots."""
        return (self._y0, self._y1, self._y2)

    def advance(self, f: tuple[float, float, float], h: float) -> None:
        """Drive the filter with the true force ``f`` (N) held over ``h`` seconds.

        Exact first-order update ``y += (1 - exp(-h / tau)) (f - y)``; with no filter
        ``y = f``.  Call it at every integration substep, before :meth:`read`.

        Parameters
        ----------
        f : tuple of 3 float
            The true force (N), finite: not checked here (the inner loop), a NaN or
            infinite one makes the next :meth:`read` raise ValueError.
        h : float
            The substep length (s).
        """
        if h != self._h_last:
            self._h_last = h
            self._a_last = 1.0 if self._tau == 0.0 else -math.expm1(-h / self._tau)
        a = self._a_last
        self._y0 += a * (f[0] - self._y0)
        self._y1 += a * (f[1] - self._y1)
        self._y2 += a * (f[2] - self._y2)

    def read(self) -> tuple[float, float, float]:
        """The reading (N) at a control instant.

        Latches the filter output now (plus noise, then quantisation) and returns the
        value latched ``delay_samples`` reads ago; the first ``delay_samples`` reads
        return ``f0`` itself (noise-free).  Quantisation rounds to the nearest
        multiple of ``resolution``.

        Raises
        ------
        ValueError
            The filter output is not finite: :meth:`advance` was given a NaN or
            infinite true force (a simulation that diverged; the simulator stops at
            the sample before it reads).  Or a reading divided by ``resolution``
            exceeds the float range.
        """
        y = (self._y0, self._y1, self._y2)
        if y[0] - y[0] or y[1] - y[1] or y[2] - y[2]:  # NaN for NaN or infinity, else 0.0
            raise ValueError(
                f"the sensor's true force f is not finite: the filtered force is {y!r} N "
                "(advance() was given a NaN or infinite force, a simulation that diverged); "
                "a sensor reads finite forces only"
            )
        std = self._std
        if std > 0.0:
            if self._i_noise == NOISE_BLOCK:
                self._noise = (std * self._rng.standard_normal((NOISE_BLOCK, 3))).tolist()
                self._i_noise = 0
            e = self._noise[self._i_noise]
            self._i_noise += 1
            y = (y[0] + e[0], y[1] + e[1], y[2] + e[2])
        res = self._res
        if res > 0.0:
            try:
                y = (res * round(y[0] / res), res * round(y[1] / res), res * round(y[2] / res))
            except OverflowError:  # a count beyond the float range
                raise ValueError(
                    f"the reading {y!r} N divided by the resolution {res!r} N exceeds the "
                    "float range"
                ) from None
        self.reads += 1
        line = self._line
        if not line:
            return y
        line.append(y)
        return line.popleft()
