"""Desired-force profiles for the force-tracking controller: constant, or stepped on a burr.

A profile has ``reset()`` and ``fd(t, x, contact) -> float``: the desired pressing force
(N) at time ``t`` with the TCP at ``x`` along the force direction and the controller's
contact flag (:class:`~fti_analysis.controller.ForceTrackingController` calls it once
per period).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .._validation import as_nonnegative, as_positive

__all__ = ["ConstantForce", "BurrForceStep"]


@dataclass
class ConstantForce:
    """Constant desired force f_d (N) (Sec. VII-D: 20 N).

    Parameters
    ----------
    fd : float, optional
        The desired force (N), >= 0; default 20.
    """

    fd: float = 20.0

    def __post_init__(self) -> None:
        as_nonnegative("fd", self.fd)

    def reset(self) -> None:
        """Nothing to reset (kept for the common interface)."""

    def __call__(self, t: float, x: float, contact: bool) -> float:
        return self.fd


@dataclass
class BurrForceStep:
    """Desired force that steps from ``f0`` to ``f1`` when a burr is detected (Fig. 13).

    Detection: while in contact after ``t_arm``, the controller records the largest
    measured tool position x along the force direction (the flat surface pushed to
    f0); a burr pushes the tool back, and once x has retreated by more than ``drop``
    from that record the burr is declared detected and f_d becomes ``f1`` for the
    rest of the run.

    Parameters
    ----------
    f0, f1 : float, optional
        Desired force before and after the detection (N), >= 0; default 20 and 40.
    drop : float, optional
        Retreat of the tool that declares the burr (m), > 0; default 0.002.
    t_arm : float, optional
        Time from which detection is armed (s), >= 0; default 1.
    t_detected : float or None, optional
        Time of the detection (s), set by the profile; None (default) until then.

    Examples
    --------
    >>> fd = BurrForceStep(f0=20.0, f1=40.0, drop=0.002, t_arm=1.0)
    >>> fd(1.5, 0.5005, True), fd(2.0, 0.4990, True), fd(2.1, 0.4980, True)
    (20.0, 20.0, 40.0)
    """

    f0: float = 20.0
    f1: float = 40.0
    drop: float = 0.002
    t_arm: float = 1.0
    _xmax: float = field(default=-math.inf, repr=False)
    t_detected: float | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        as_nonnegative("f0", self.f0)
        as_nonnegative("f1", self.f1)
        as_positive("drop", self.drop)
        as_nonnegative("t_arm", self.t_arm)

    def reset(self) -> None:
        """Forget the recorded contact position and the detection."""
        self._xmax = -math.inf
        self.t_detected = None

    def __call__(self, t: float, x: float, contact: bool) -> float:
        if self.t_detected is not None:
            return self.f1
        if contact and t >= self.t_arm:
            if x > self._xmax:
                self._xmax = x
            elif x < self._xmax - self.drop:
                self.t_detected = t
                return self.f1
        return self.f0
