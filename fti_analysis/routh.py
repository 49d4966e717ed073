"""Routh-Hurwitz arrays for symbolic or numeric polynomials, as used for Eqs. (30)-(31).

This module is written by hand: neither sympy nor python-control offers a Routh
array with the two textbook degeneracies handled, so it is implemented here
following the standard construction (e.g. Ogata, *Modern Control Engineering*,
Sec. 5-6; Dorf & Bishop, *Modern Control Systems*, Sec. 6.2):

* row ``i`` entry ``j`` is ``(r[i-1][0] r[i-2][j+1] - r[i-2][0] r[i-1][j+1]) / r[i-1][0]``;
* **zero in the first column** (rest of the row not all zero): the zero is
  replaced by a positive symbol ε and the construction goes on; the signs of the
  later entries are read in the limit ε → 0+ (the symbol is kept in the array);
* **all-zero row**: the row is replaced by the coefficients of the derivative of
  the auxiliary polynomial formed from the row above it (the auxiliary polynomial
  holds the roots placed symmetrically about the origin, e.g. on the imaginary axis).

The number of sign changes of the first column (ε → 0+) is the number of roots
in the open right half plane -- except that the ε method can miscount when
imaginary-axis roots hide behind a zero pivot.  :func:`routh_count` therefore
first splits off the factor gcd(p(s), p(-s)) that carries every root pair
symmetric about the origin (the factor that makes all-zero rows), counts the
rest by sign changes, and counts the symmetric factor's imaginary-axis roots
exactly.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy as sp

__all__ = [
    "EPSILON",
    "RouthTable",
    "RouthCount",
    "routh_table",
    "routh_array",
    "routh_conditions",
    "routh_count",
    "routh_rhp_count",
]

#: The symbol that replaces a zero in the first column (ε method); positive, so ε → 0+.
EPSILON = sp.Symbol("epsilon", positive=True)


@dataclass(frozen=True)
class RouthTable:
    """A Routh array together with the degeneracies met while building it.

    Attributes
    ----------
    array : sympy.Matrix
        ``degree + 1`` rows, ``degree // 2 + 1`` columns; row ``i`` belongs to
        the power ``s**(degree - i)``.  May contain :data:`EPSILON`.
    s : sympy.Symbol
        The polynomial variable.
    degree : int
        Degree of the polynomial.
    epsilon_rows : tuple of int
        Rows whose first entry was zero (rest not all zero) and was replaced by ε.
    auxiliary : tuple of (int, sympy.Expr)
        For each all-zero row ``i``: ``(i, A(s))`` with ``A`` the auxiliary
        polynomial built from row ``i - 1``; row ``i`` holds the coefficients of A'.
    """

    array: sp.Matrix
    s: sp.Symbol
    degree: int
    epsilon_rows: tuple[int, ...]
    auxiliary: tuple[tuple[int, sp.Expr], ...]

    @property
    def first_column(self) -> list[sp.Expr]:
        """The first column, top to bottom."""
        return [self.array[i, 0] for i in range(self.degree + 1)]

    def sign_changes(self) -> int:
        """Sign changes of the first column as ε → 0+ (numeric coefficients only).

        Equal to the number of right-half-plane roots except when imaginary-axis
        roots hide behind a zero pivot; :func:`routh_count` handles that case.
        """
        return sum(_sign_changes(self))


@dataclass(frozen=True)
class RouthCount:
    """Root location counts read off a numeric Routh array.

    Attributes
    ----------
    rhp : int
        Roots with positive real part (sign changes of the first column, ε → 0+).
    imaginary_axis : int
        Roots on the imaginary axis, zero included (from the first auxiliary polynomial).
    lhp : int
        The remaining roots, with negative real part.
    """

    rhp: int
    imaginary_axis: int
    lhp: int


def _rational(c: Any) -> sp.Expr:
    """Sympify, turning floats into the rationals their decimal form shows (0.1 -> 1/10)."""
    if isinstance(c, complex | np.complexfloating):
        raise TypeError(f"complex coefficient {c!r}")
    c = sp.sympify(c)
    if not isinstance(c, sp.Expr):  # None, a boolean, a sympy container, ...
        raise TypeError(f"not a number or expression: {c!r}")
    return sp.nsimplify(c, rational=True) if c.has(sp.Float) else c


def _is_scalar(c: Any) -> bool:
    """True unless ``c`` is a sequence or array (a row of a 2-D or ragged input)."""
    if isinstance(c, sp.Basic | str | bytes):
        return not isinstance(c, sp.MatrixBase | sp.NDimArray | sp.Tuple)
    if isinstance(c, list | tuple | set | frozenset | dict):
        return False
    try:
        return np.ndim(c) == 0
    except ValueError:  # a ragged nested sequence
        return False


def _coefficients(
    poly: sp.Expr | sp.Poly | Sequence, s: sp.Symbol | None
) -> tuple[list, sp.Symbol]:
    """Highest-power-first coefficients of ``poly`` and the variable."""
    if isinstance(poly, sp.Poly):
        var = poly.gen if s is None else s
        coeffs = sp.Poly(poly.as_expr(), var).all_coeffs()
    elif isinstance(poly, sp.Basic):
        if s is None:
            raise TypeError("s must be given when poly is a sympy expression")
        try:
            coeffs = sp.Poly(sp.expand(poly), s).all_coeffs()
        except sp.PolynomialError as exc:
            raise TypeError(f"poly must be a polynomial in {s}, got {poly!r}") from exc
        var = s
    else:
        try:
            coeffs = list(poly)
        except TypeError as exc:
            raise TypeError(
                f"poly must be a sympy polynomial or a coefficient sequence, got {poly!r}"
            ) from exc
        var = sp.Symbol("s") if s is None else s
        for c in coeffs:
            if not _is_scalar(c):
                raise ValueError(
                    "poly must be a flat (1-D) sequence of coefficients, got the entry "
                    f"{c!r} in {poly!r}"
                )
    try:
        coeffs = [_rational(c) for c in coeffs]
    except (TypeError, sp.SympifyError) as exc:
        raise TypeError(
            f"poly must have real, sympy-compatible coefficients, got {poly!r} ({exc})"
        ) from exc
    for c in coeffs:
        if c.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
            raise ValueError(
                f"poly must have finite coefficients (no NaN or infinity), got {poly!r}"
            )
        if c.is_real is False:
            raise TypeError(f"poly must have real coefficients, got {c} in {poly!r}")
    while coeffs and coeffs[0] == 0:
        coeffs.pop(0)
    if len(coeffs) < 2:
        raise ValueError(f"poly must have degree >= 1 in {var}, got {poly!r}")
    return coeffs, var


def _is_zero(expr: sp.Expr) -> bool:
    return sp.cancel(expr) == 0


def routh_table(poly: sp.Expr | sp.Poly | Sequence, s: sp.Symbol | None = None) -> RouthTable:
    """Build the Routh array of ``poly``, recording ε substitutions and auxiliary polynomials.

    Parameters
    ----------
    poly : sympy expression, sympy.Poly or sequence of coefficients
        The polynomial; a sequence is read highest power first (as ``numpy.roots``).
        Coefficients may be symbolic; floats become the rationals their decimal
        form shows (0.1 -> 1/10), so that the arithmetic is exact.
    s : sympy.Symbol, optional
        The variable; required for a sympy expression.

    Returns
    -------
    RouthTable
        The array and the degeneracies met.

    Raises
    ------
    TypeError
        If ``poly`` is not a polynomial in ``s``, or has a coefficient that is not
        real (``1j``).
    ValueError
        If its degree is below 1, a coefficient is NaN or infinite, or a sequence
        ``poly`` is not flat (a nested, 2-D or ragged sequence).

    Examples
    --------
    >>> import sympy as sp
    >>> s = sp.Symbol("s")
    >>> t = routh_table(s**3 + s**2 + s + 1, s)     # roots -1, +-j
    >>> t.auxiliary
    ((2, s**2 + 1),)
    >>> t.first_column
    [1, 1, 2, 1]
    """
    coeffs, var = _coefficients(poly, s)
    n = len(coeffs) - 1
    ncol = n // 2 + 1
    rows: list[list[sp.Expr]] = [
        coeffs[0::2] + [sp.S.Zero] * (ncol - len(coeffs[0::2])),
        coeffs[1::2] + [sp.S.Zero] * (ncol - len(coeffs[1::2])),
    ]
    eps_rows: list[int] = []
    aux: list[tuple[int, sp.Expr]] = []

    def fix(i: int) -> None:
        row = rows[i]
        if all(_is_zero(c) for c in row):
            # All-zero row: derivative of the auxiliary polynomial of row i-1.
            power = n - (i - 1)
            above = rows[i - 1]
            a_poly = sum(
                (above[j] * var ** (power - 2 * j) for j in range(ncol) if power - 2 * j >= 0),
                sp.S.Zero,
            )
            aux.append((i, sp.expand(a_poly)))
            d = [above[j] * (power - 2 * j) for j in range(ncol) if power - 2 * j - 1 >= 0]
            rows[i] = [sp.expand(c) for c in d] + [sp.S.Zero] * (ncol - len(d))
        if _is_zero(rows[i][0]):
            rows[i][0] = EPSILON
            eps_rows.append(i)

    fix(1)
    for i in range(2, n + 1):
        a, b = rows[i - 2], rows[i - 1]
        new = [sp.cancel((b[0] * a[j + 1] - a[0] * b[j + 1]) / b[0]) for j in range(ncol - 1)] + [
            sp.S.Zero
        ]
        rows.append(new)
        fix(i)
    return RouthTable(sp.Matrix(rows), var, n, tuple(eps_rows), tuple(aux))


def routh_array(poly: sp.Expr | sp.Poly | Sequence, s: sp.Symbol | None = None) -> sp.Matrix:
    """The Routh array of ``poly`` as a sympy Matrix, Eq. (30) for the cubic (29).

    A zero in the first column is replaced by the positive symbol :data:`EPSILON`
    (ε method, read as ε → 0+); an all-zero row by the derivative of the auxiliary
    polynomial of the row above.  See :func:`routh_table` for the bookkeeping.

    Parameters
    ----------
    poly : sympy expression, sympy.Poly or sequence of coefficients
        The polynomial (a sequence is highest power first).
    s : sympy.Symbol, optional
        The variable; required for a sympy expression.

    Returns
    -------
    sympy.Matrix
        Row ``i`` belongs to ``s**(degree - i)``; trailing entries are zero.

    Raises
    ------
    TypeError
        If ``poly`` is not a polynomial in ``s``, or has a coefficient that is not
        real (``1j``).
    ValueError
        If its degree is below 1, a coefficient is NaN or infinite, or a sequence
        ``poly`` is not flat (a nested, 2-D or ragged sequence).

    Examples
    --------
    >>> import sympy as sp
    >>> a3, a2, a1, a0, s = sp.symbols("a3 a2 a1 a0 s")
    >>> routh_array(a3*s**3 + a2*s**2 + a1*s + a0, s)
    Matrix([
    [                 a3, a1],
    [                 a2, a0],
    [(-a0*a3 + a1*a2)/a2,  0],
    [                 a0,  0]])
    """
    return routh_table(poly, s).array


def _sign_condition(entry: sp.Expr) -> sp.Basic:
    """``entry > 0`` for all small ε > 0: the lowest-order ε coefficients' ratio is > 0."""
    entry = sp.cancel(entry)
    if EPSILON not in entry.free_symbols:
        return entry > 0
    num, den = sp.fraction(entry)
    # Lowest-order non-zero coefficients in ε decide the sign for small ε > 0.
    lead_num = sp.Poly(num, EPSILON).terms()[-1][1]
    lead_den = sp.Poly(den, EPSILON).terms()[-1][1]
    return sp.cancel(lead_num / lead_den) > 0


def routh_conditions(poly: sp.Expr | sp.Poly | Sequence, s: sp.Symbol | None = None) -> list:
    """First-column positivity conditions of the Routh array, Eq. (31) for the cubic (29).

    ``poly`` has all roots in the open left half plane iff every returned
    condition holds (a negative numeric leading coefficient is first changed in
    sign; a symbolic one is taken positive, as in the textbook conditions).  An
    entry that is exactly zero (replaced by ε, or an all-zero row) contributes
    ``False``: a Hurwitz polynomial never has one.  An entry that depends on ε
    contributes the condition that it is positive as ε → 0+, i.e. that the ratio
    of its lowest-order coefficients in ε is positive.

    Parameters
    ----------
    poly : sympy expression, sympy.Poly or sequence of coefficients
        The polynomial (a sequence is highest power first).
    s : sympy.Symbol, optional
        The variable; required for a sympy expression.

    Returns
    -------
    list
        One sympy relational (``expr > 0``) or boolean per row, top to bottom;
        conditions that sympy can decide from the symbols' assumptions are
        already ``True``/``False``.

    Raises
    ------
    TypeError
        If ``poly`` is not a polynomial in ``s``, or has a coefficient that is not
        real (``1j``).
    ValueError
        If its degree is below 1, a coefficient is NaN or infinite, or a sequence
        ``poly`` is not flat (a nested, 2-D or ragged sequence).

    Examples
    --------
    >>> import sympy as sp
    >>> a3, a2, a1, a0, s = sp.symbols("a3 a2 a1 a0 s")
    >>> routh_conditions(a3*s**3 + a2*s**2 + a1*s + a0, s)
    [a3 > 0, a2 > 0, (-a0*a3 + a1*a2)/a2 > 0, a0 > 0]
    >>> routh_conditions([1, 0, 1], sp.Symbol("s"))    # s**2 + 1: roots +-j
    [True, False, True]
    """
    coeffs, var = _coefficients(poly, s)
    if coeffs[0].is_number and coeffs[0] < 0:  # same roots, positive leading coefficient
        coeffs = [-c for c in coeffs]
    table = routh_table(coeffs, var)
    zero_rows = set(table.epsilon_rows) | {i for i, _ in table.auxiliary}
    out: list = []
    for i, entry in enumerate(table.first_column):
        out.append(sp.S.false if i in zero_rows else _sign_condition(entry))
    return out


def _numeric_sign(entry: sp.Expr) -> int:
    cond = _sign_condition(entry)
    if cond not in (sp.S.true, sp.S.false):
        raise TypeError(f"poly must have numeric coefficients, got first-column entry {entry!r}")
    return 1 if cond == sp.S.true else -1


def _sign_changes(table: RouthTable) -> list[int]:
    signs = [_numeric_sign(e) for e in table.first_column]
    return [int(signs[i] != signs[i + 1]) for i in range(table.degree)]


def _imaginary_axis_roots(g: sp.Poly) -> int:
    """Roots of ``g`` on the imaginary axis, with multiplicity (exact)."""
    w = sp.Dummy("omega", real=True)
    gw = sp.expand(g.as_expr().subs(g.gen, sp.I * w))
    re_part, im_part = (sp.Poly(part, w) for part in gw.as_real_imag())
    common = sp.gcd(re_part, im_part) if not im_part.is_zero else re_part
    if common.degree() < 1:
        return 0
    return len(sp.real_roots(common))


def routh_count(poly: sp.Expr | sp.Poly | Sequence, s: sp.Symbol | None = None) -> RouthCount:
    """Count roots right of, on and left of the imaginary axis with the Routh array.

    Exact rational arithmetic is used (floats become the rationals their decimal
    form shows), so
    exact degeneracies in integer polynomials are detected.  The ε method can
    miscount when imaginary-axis roots hide behind an earlier zero pivot (no
    all-zero row appears, e.g. for ``3s^7-3s^6-s^5-3s^4-3s^3-s^2+s-1``, which has
    roots ±j), so the symmetric factor ``g = gcd(p(s), p(-s))`` -- the factor
    that produces all-zero rows -- is split off first: the Routh array of
    ``p/g`` (no symmetric roots, so no all-zero row) gives its right-half-plane
    roots by sign changes, and ``g``, whose roots come in pairs ``±r``, has
    ``(deg g - n_axis)/2`` of them, ``n_axis`` being the real roots of
    ``gcd(Re g(jω), Im g(jω))`` counted exactly.

    Parameters
    ----------
    poly : sympy expression, sympy.Poly or sequence of numbers
        A polynomial with real numeric coefficients, highest power first for a sequence.
    s : sympy.Symbol, optional
        The variable; required for a sympy expression.

    Returns
    -------
    RouthCount
        ``rhp``, ``imaginary_axis`` (zero included) and ``lhp``, with multiplicity.

    Raises
    ------
    TypeError
        If a coefficient is not a real number.
    ValueError
        If the degree is below 1, a coefficient is NaN or infinite, or a sequence
        ``poly`` is not flat (a nested, 2-D or ragged sequence).

    Examples
    --------
    >>> routh_count([1, 1, 2, 2, 1])        # s^4+s^3+2s^2+2s+1, zero in first column
    RouthCount(rhp=2, imaginary_axis=0, lhp=2)
    >>> routh_count([1, 2, 2, 4, 1, 2])     # (s+2)(s^2+1)^2, two all-zero rows
    RouthCount(rhp=0, imaginary_axis=4, lhp=1)
    """
    coeffs, var = _coefficients(poly, s)
    if not all(c.is_number and c.is_real for c in coeffs):
        raise TypeError(f"poly must have real numeric coefficients, got {coeffs!r}")
    p = sp.Poly(coeffs, var)
    g = sp.gcd(p, p.compose(sp.Poly(-var, var)))
    q = sp.quo(p, g)
    rhp = sum(_sign_changes(routh_table(q))) if q.degree() >= 1 else 0
    imag = 0
    if g.degree() >= 1:
        imag = _imaginary_axis_roots(g)
        rhp += (g.degree() - imag) // 2
    return RouthCount(rhp=rhp, imaginary_axis=imag, lhp=p.degree() - rhp - imag)


def routh_rhp_count(poly: sp.Expr | sp.Poly | Sequence, s: sp.Symbol | None = None) -> int:
    """Number of roots with positive real part: sign changes of the Routh first column.

    Parameters
    ----------
    poly : sympy expression, sympy.Poly or sequence of numbers
        A polynomial with numeric coefficients (sequence: highest power first).
    s : sympy.Symbol, optional
        The variable; required for a sympy expression.

    Returns
    -------
    int
        Sign changes of the first column in the limit ε → 0+.

    Raises
    ------
    TypeError
        If a coefficient is not a real number.
    ValueError
        If the degree is below 1, a coefficient is NaN or infinite, or a sequence
        ``poly`` is not flat (a nested, 2-D or ragged sequence).

    Examples
    --------
    >>> routh_rhp_count([1, -1, 2])      # s^2 - s + 2: roots 0.5 +- 1.32j
    2
    """
    return routh_count(poly, s).rhp
