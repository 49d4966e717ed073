"""Tuple-based access to an arm's compiled functions for the simulation hot loop.

:class:`fti_analysis.arm.Arm` validates its inputs and returns numpy arrays, which
costs more than the dynamics themselves when called a hundred thousand times per
simulated run.  The simulator and the controller therefore call the generated
functions directly with tuples of floats, through :func:`raw_functions`; any other
object with the public ``terms``/``fkine`` methods (e.g. a test plant) is wrapped.
The 3 x 3 solves on tuples here also serve :meth:`fti_analysis.arm.Arm.forward_dynamics`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["raw_functions", "solve3", "inv3"]


def raw_functions(arm) -> tuple[Callable, Callable]:
    """``(terms(q, qd) -> 24 floats, fkine(q) -> 3 floats)`` for ``arm``.

    ``terms`` returns D (row major, 9), h (3), J (row major, 9), J' q' (3).  An
    :class:`~fti_analysis.arm.Arm` gives its unchecked generated functions
    (:meth:`~fti_analysis.arm.Arm.unchecked_functions`); any other object with
    ``terms``/``fkine`` methods is wrapped (slower).
    """
    unchecked = getattr(arm, "unchecked_functions", None)
    if unchecked is not None:
        terms, fkine = unchecked()
        terms.fast = fkine.fast = True
        return terms, fkine

    def terms_wrapped(q, qd):
        D, h, J, jdqd = arm.terms(np.array(q), np.array(qd))
        parts = (D, h, J, jdqd)
        return tuple(v for p in parts for v in np.ravel(np.asarray(p, dtype=float)).tolist())

    def fkine_wrapped(q):
        return tuple(np.asarray(arm.fkine(np.array(q)), dtype=float).tolist())

    terms_wrapped.fast = fkine_wrapped.fast = False
    return terms_wrapped, fkine_wrapped


def inv3(A) -> tuple[float, ...]:
    """Inverse of a 3 x 3 matrix given as 9 row-major floats (adjugate / determinant)."""
    a, b, c, d, e, f, g, h, i = A
    c1 = e * i - f * h
    c2 = f * g - d * i
    c3 = d * h - e * g
    s = 1.0 / (a * c1 + b * c2 + c * c3)
    return (
        c1 * s,
        (c * h - b * i) * s,
        (b * f - c * e) * s,
        c2 * s,
        (a * i - c * g) * s,
        (c * d - a * f) * s,
        c3 * s,
        (b * g - a * h) * s,
        (a * e - b * d) * s,
    )


def solve3(A, v) -> tuple[float, float, float]:
    """Solve ``A x = v`` for 9 row-major floats A and 3 floats v."""
    m = inv3(A)
    v1, v2, v3 = v
    return (
        m[0] * v1 + m[1] * v2 + m[2] * v3,
        m[3] * v1 + m[4] * v2 + m[5] * v3,
        m[6] * v1 + m[7] * v2 + m[8] * v3,
    )
