"""The compiled simulator's environment force and force sensor, as C text (private).

Two builders for :mod:`fti_analysis.sim._compiled`, each returning C source (a string)
and the parameters it reads at run time (a tuple of floats, ``P``), so that a Monte
Carlo over stiffnesses, frictions or sensor settings reuses one compiled library: the
text holds no parameter value, only the structure (which class, ``mu == 0`` or not, a
wall's shape).

* :func:`c_environment` -> :class:`CEnvironment`, defining::

      static int env_force(const double *P, double t, const double *p, const double *v,
                           double *F);

  exactly the floats of ``fti_analysis.env.fast_force(environment)(t, p, v)`` for
  :class:`~fti_analysis.env.Wall` (plain and damped),
  :class:`~fti_analysis.env.HuntCrossleyWall`, :class:`~fti_analysis.env.FlatSurface`
  and :class:`~fti_analysis.env.CurvedSheet` (with and without friction, bare or in a
  :class:`~fti_analysis.env.SurfaceEnvironment`), dispatched by exact type (a subclass
  may override the force), and for any object with a duck-typed ``_c_force()`` method
  returning ``(source, P)`` (the catalogue's Sec. VII environment has one: this module
  does not import the catalogue).  ``P``:

  ===================  ===========================================================
  Wall                 ``n0 n1 n2 c0 c1 c2 ke damping`` (normal, point)
  HuntCrossleyWall     ``n0 n1 n2 c0 c1 c2 k n lam``
  FlatSurface          ``z0 ke mu v_eps TANH_SMALL``
  CurvedSheet          ``x_crest z_axis radius ke mu v_eps TANH_SMALL``
  paper Environment    ``x0`` (flat) or ``x0 z0 length depth``, then
                       ``m t_1..t_m ke_0..ke_m`` (StepStiffness) or ``k0 k1 w``
  ===================  ===========================================================

  The text's branches: ``damping == 0``, ``lam == 0``, ``mu == 0``, the wall's shape,
  the schedule's class.  ``F`` is undefined after a nonzero return.
* :func:`c_sensor` -> :class:`CSensor`, defining::

      static int sensor_advance(const double *P, double *S, const double *f);
      static int sensor_read(const double *P, double *S, const double *noise, long k,
                             double *Fm);

  exactly :meth:`fti_analysis.sensor.SensorState.advance` (with ``h = T / n_sub``) and
  :meth:`~fti_analysis.sensor.SensorState.read`, the noise pre-drawn here from (a copy
  of) the state's own generator, in the blocks the Python reads would draw.

Each function returns 0, or nonzero where the Python would raise (ZeroDivisionError,
ValueError from :mod:`math`, OverflowError from ``**`` or ``round``, the sensor's own
ValueError) or where the result is not finite; the caller then redoes the run in
Python, which gives the reference's own exception.  The C mirrors the Python token
for token: the same operations in the same order, Python's ``max`` (the first
argument unless a later one is strictly greater: ``max(0.0, nan)`` is 0.0),
``round`` as ``nearbyint`` (ties to even) plus ``0.0`` (``round`` gives the int 0 for
-0.3, read back as +0.0), ``**`` as libm's ``pow`` with CPython's ``errno`` test.  It
is written by hand: no library translates this Python to C bit for bit.
"""

from __future__ import annotations

import copy
import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ..env._environment import SurfaceEnvironment, Wall, fast_force
from ..env._hunt_crossley import HuntCrossleyWall
from ..env._surfaces import TANH_SMALL, CurvedSheet, FlatSurface
from ..sensor import MAX_DELAY_SAMPLES, NOISE_BLOCK, SensorState
from ._cbuild import CompiledUnavailable

__all__ = [
    "CEnvironment",
    "c_environment",
    "CSensor",
    "c_sensor",
    "ENV_HELPERS_C",
    "SENSOR_C",
    "SENSOR_S_HEAD",
]

#: Helpers every environment text starts with: Python's ``max`` of two floats,
#: ``x ** y`` (CPython's ``float_pow`` for a finite ``x > 0``), ``_unit`` of
#: :mod:`fti_analysis.env._surfaces`, the all-finite test of a force.
ENV_HELPERS_C = r"""#include <math.h>
#include <errno.h>

/* Python's max(a, b): a unless b is strictly greater (max(0.0, nan) is 0.0,
   max(0.0, -0.0) is 0.0) */
static double env_pymax(double a, double b)
{
    return (b > a) ? b : a;
}

/* Python's x ** y for a finite x > 0 and a finite y (CPython float_pow: libm pow, then
   OverflowError when errno is set, _Py_ADJUST_ERANGE1); nonzero where Python raises or
   where x or y is outside that range (the force that follows is then not finite) */
static int env_pow(double x, double y, double *r)
{
    if (!(x > 0.0) || !isfinite(x) || !isfinite(y))
        return 1;
    errno = 0;
    *r = pow(x, y);
    if (errno == 0) {
        if (*r == HUGE_VAL || *r == -HUGE_VAL)
            errno = ERANGE;
    } else if (errno == ERANGE && *r == 0.0) {
        errno = 0;
    }
    return errno != 0;
}

/* fti_analysis.env._surfaces._unit(x, y, z) into u; nonzero where Python raises */
static int env_unit(double x, double y, double z, double *u)
{
    double m = env_pymax(env_pymax(fabs(x), fabs(y)), fabs(z));
    double h;
    if (m == 0.0)
        return 1;
    x = x / m;
    y = y / m;
    z = z / m;
    h = x * x + y * y + z * z;
    if (h < 0.0)
        return 1;
    h = sqrt(h);
    if (h == 0.0)
        return 1;
    u[0] = x / h;
    u[1] = y / h;
    u[2] = z / h;
    return 0;
}

/* 0 when the three components are finite, else 1 */
static int env_finite3(const double *F)
{
    return (isfinite(F[0]) && isfinite(F[1]) && isfinite(F[2])) ? 0 : 1;
}

static int env_zero3(double *F)
{
    F[0] = 0.0;
    F[1] = 0.0;
    F[2] = 0.0;
    return 0;
}
"""

_HEAD = (
    "static int env_force(const double *P, double t, const double *p, const double *v, double *F)"
)

# -- fti_analysis.env.Wall.fast(): P = n0 n1 n2 c0 c1 c2 ke c ---------------------------

_WALL_DEPTH = "    double d = P[0] * (P[3] - p[0]) + P[1] * (P[4] - p[1]) + P[2] * (P[5] - p[2]);\n"

_WALL_C = (
    _HEAD
    + "\n{\n"
    + _WALL_DEPTH
    + r"""    double fn;
    (void)t;
    (void)v;
    if (d <= 0.0)
        return env_zero3(F);
    fn = P[6] * d;
    F[0] = -fn * P[0];
    F[1] = -fn * P[1];
    F[2] = -fn * P[2];
    return env_finite3(F);
}
"""
)

_WALL_DAMPED_C = (
    _HEAD
    + "\n{\n"
    + _WALL_DEPTH
    + r"""    double fn;
    (void)t;
    if (d <= 0.0)
        return env_zero3(F);
    fn = P[6] * d - P[7] * (P[0] * v[0] + P[1] * v[1] + P[2] * v[2]);
    if (fn <= 0.0)
        return env_zero3(F);
    F[0] = -fn * P[0];
    F[1] = -fn * P[1];
    F[2] = -fn * P[2];
    return env_finite3(F);
}
"""
)

# -- HuntCrossleyWall.fast(): P = n0 n1 n2 c0 c1 c2 k n lam -------------------------------

_HC_C = (
    _HEAD
    + "\n{\n"
    + _WALL_DEPTH
    + r"""    double fn, w;
    (void)t;
    (void)v;
    if (d <= 0.0)
        return env_zero3(F);
    if (env_pow(d, P[7], &w))
        return 1;
    fn = P[6] * w;
    F[0] = -fn * P[0];
    F[1] = -fn * P[1];
    F[2] = -fn * P[2];
    return env_finite3(F);
}
"""
)

_HC_DAMPED_C = (
    _HEAD
    + "\n{\n"
    + _WALL_DEPTH
    + r"""    double fn, g, w;
    (void)t;
    if (d <= 0.0)
        return env_zero3(F);
    g = 1.0 - P[8] * (P[0] * v[0] + P[1] * v[1] + P[2] * v[2]);
    if (g <= 0.0)
        return env_zero3(F);
    if (env_pow(d, P[7], &w))
        return 1;
    fn = P[6] * w * g;
    F[0] = -fn * P[0];
    F[1] = -fn * P[1];
    F[2] = -fn * P[2];
    return env_finite3(F);
}
"""
)

# -- FlatSurface.fast(): P = z0 ke mu v_eps TANH_SMALL ------------------------------------

_FLAT_C = (
    _HEAD
    + r"""
{
    double d = P[0] - p[2];
    (void)t;
    (void)v;
    if (d <= 0.0)
        return env_zero3(F);
    F[0] = 0.0;
    F[1] = 0.0;
    F[2] = -P[1] * d;
    return env_finite3(F);
}
"""
)

_FLAT_MU_C = (
    _HEAD
    + r"""
{
    double d = P[0] - p[2];
    double vx = v[0], vy = v[1];
    double fn, q, s, c, den, u[3];
    (void)t;
    if (d <= 0.0)
        return env_zero3(F);
    fn = P[1] * d;
    q = vx * vx + vy * vy;
    if (q < 0.0 || P[3] == 0.0)
        return 1;
    s = sqrt(q) / P[3];
    if (s < P[4]) {
        c = P[2] * fn / P[3];
    } else if (s < HUGE_VAL) {
        den = s * P[3];
        if (den == 0.0)
            return 1;
        c = P[2] * fn * tanh(s) / den;
    } else {
        if (env_unit(vx, vy, 0.0, u))
            return 1;
        F[0] = P[2] * fn * u[0];
        F[1] = P[2] * fn * u[1];
        F[2] = -fn;
        return env_finite3(F);
    }
    F[0] = c * vx;
    F[1] = c * vy;
    F[2] = -fn;
    return env_finite3(F);
}
"""
)

# -- CurvedSheet.fast(): P = x_crest z_axis radius ke mu v_eps TANH_SMALL -----------------

_CURVED_START = (
    _HEAD
    + r"""
{
    double dx = p[0] - P[0];
    double dz = p[2] - P[1];
    double q = dx * dx + dz * dz;
    double dist, d, nx, nz, fn;
    (void)t;
    if (q < 0.0)
        return 1;
    dist = sqrt(q);
    d = P[2] - dist;
    if (d <= 0.0)
        return env_zero3(F);
    if (dist == 0.0)
        return 1;
    nx = dx / dist;
    nz = dz / dist;
    fn = P[3] * d;
"""
)

_CURVED_C = (
    _CURVED_START
    + r"""    (void)v;
    F[0] = -fn * nx;
    F[1] = 0.0;
    F[2] = -fn * nz;
    return env_finite3(F);
}
"""
)

_CURVED_MU_C = (
    _CURVED_START
    + r"""    {
        double vn = v[0] * nx + v[2] * nz;
        double tx = v[0] - vn * nx;
        double tz = v[2] - vn * nz;
        double s, c, den, u[3];
        q = tx * tx + v[1] * v[1] + tz * tz;
        if (q < 0.0 || P[5] == 0.0)
            return 1;
        s = sqrt(q) / P[5];
        if (s < P[6]) {
            c = P[4] * fn / P[5];
        } else if (s < HUGE_VAL) {
            den = s * P[5];
            if (den == 0.0)
                return 1;
            c = P[4] * fn * tanh(s) / den;
        } else {
            if (env_unit(tx, v[1], tz, u))
                return 1;
            F[0] = P[4] * fn * u[0] - fn * nx;
            F[1] = P[4] * fn * u[1];
            F[2] = P[4] * fn * u[2] - fn * nz;
            return env_finite3(F);
        }
        F[0] = c * tx - fn * nx;
        F[1] = c * v[1];
        F[2] = c * tz - fn * nz;
        return env_finite3(F);
    }
}
"""
)


@dataclass(frozen=True)
class CEnvironment:
    """An environment's force as C: ``source`` defines ``env_force`` (see the module).

    Attributes
    ----------
    source : str
        The C text (its own ``#include`` lines first; helpers ``static``, prefixed
        ``env_``).
    P : tuple of float
        The parameters ``env_force`` reads.
    needs_velocity : bool
        The ``velocity`` attribute of the Python fast force (default True): when False,
        ``env_force`` does not read ``v``.
    """

    source: str
    P: tuple
    needs_velocity: bool


def _floats(values) -> tuple[float, ...]:
    return tuple(float(x) for x in values)


def _surface(surface) -> tuple[str, tuple[float, ...]]:
    if type(surface) is FlatSurface:
        P = _floats((surface.z0, surface.ke, surface.mu, surface.v_eps, TANH_SMALL))
        return (_FLAT_C if surface.mu == 0.0 else _FLAT_MU_C), P
    if type(surface) is CurvedSheet:
        P = _floats(
            (
                surface.x_crest,
                surface.z_axis,
                surface.radius,
                surface.ke,
                surface.mu,
                surface.v_eps,
                TANH_SMALL,
            )
        )
        return (_CURVED_C if surface.mu == 0.0 else _CURVED_MU_C), P
    raise CompiledUnavailable(
        "the compiled simulator covers the surfaces FlatSurface and CurvedSheet themselves "
        f"(a subclass may change the force); got a {type(surface).__qualname__}"
    )


def c_environment(environment: object) -> CEnvironment:
    """The C twin of ``fast_force(environment)``.

    Parameters
    ----------
    environment
        A :class:`~fti_analysis.env.Wall`, :class:`~fti_analysis.env.HuntCrossleyWall`,
        :class:`~fti_analysis.env.FlatSurface`, :class:`~fti_analysis.env.CurvedSheet`,
        :class:`~fti_analysis.env.SurfaceEnvironment` (these classes exactly), or an
        object with ``_c_force() -> (source, P)`` (the catalogue's Sec. VII
        environment).

    Returns
    -------
    CEnvironment

    Raises
    ------
    CompiledUnavailable
        For any other environment (a subclass of the classes above included), naming it.
    """
    env = environment
    kind = type(env)
    if isinstance(env, FlatSurface | CurvedSheet):  # fast_force wraps it
        source, P = _surface(env)
    elif kind is SurfaceEnvironment:
        source, P = _surface(env.surface)
    elif kind is Wall:
        P = _floats((*env.normal, *env.point, env.ke, env.damping))
        source = _WALL_C if env.damping == 0.0 else _WALL_DAMPED_C
    elif kind is HuntCrossleyWall:
        P = _floats((*env.normal, *env.point, env.k, env.n, env.lam))
        source = _HC_C if env.lam == 0.0 else _HC_DAMPED_C
    else:
        hook = getattr(env, "_c_force", None)
        if not callable(hook):
            raise CompiledUnavailable(
                "the compiled simulator covers the environments Wall, HuntCrossleyWall, "
                "FlatSurface, CurvedSheet, SurfaceEnvironment and the Sec. VII "
                f"paper.environment.Environment; got a {kind.__qualname__}"
            )
        text, P = hook()
        return CEnvironment(str(text), _floats(P), bool(getattr(fast_force(env), "velocity", True)))
    needs_velocity = bool(getattr(fast_force(env), "velocity", True))
    return CEnvironment(ENV_HELPERS_C + source, P, needs_velocity)


# -- the sensor -------------------------------------------------------------------------

#: Number of doubles of the sensor state ``S`` before its delay line (see :data:`SENSOR_C`).
SENSOR_S_HEAD = 6

#: The sensor's C text.  ``P``: ``[0]`` the filter gain ``a``, ``[1]`` ``noise_std``,
#: ``[2]`` ``resolution``, ``[3]`` the delay ``d`` (reads), ``[4]`` the noise rows.
#: ``S``: ``[0..2]`` the filter outputs ``y``, ``[3]`` the delay line's head (the index
#: of its oldest entry), ``[4]`` the reads made, ``[5]`` 1.0 once ``sensor_advance``
#: ran, ``[6 .. 6 + 3 d)`` the delay line, a ring of ``d`` readings (x, y, z).
SENSOR_C = r"""#include <math.h>

/* SensorState.advance(f, h): y += a (f - y), the gain a = -expm1(-h / tau) (1.0 with no
   filter) computed in Python for h = T / n_sub */
static int sensor_advance(const double *P, double *S, const double *f)
{
    double a = P[0];
    S[0] += a * (f[0] - S[0]);
    S[1] += a * (f[1] - S[1]);
    S[2] += a * (f[2] - S[2]);
    S[5] = 1.0;
    return 0;
}

/* SensorState.read(): latch y (+ noise row k, then the quantisation), return the
   reading latched d reads ago; nonzero (S unchanged) where Python raises ValueError (the
   filter output or a count not finite) or the reading is not finite */
static int sensor_read(const double *P, double *S, const double *noise, long k, double *Fm)
{
    double y0 = S[0], y1 = S[1], y2 = S[2];
    double res = P[2];
    long d = (long)P[3];
    if (!(isfinite(y0) && isfinite(y1) && isfinite(y2)))
        return 1;
    if (P[1] > 0.0) {
        const double *e;
        if (k < 0 || (double)k >= P[4])
            return 1;
        e = noise + 3 * k;
        y0 = y0 + e[0];
        y1 = y1 + e[1];
        y2 = y2 + e[2];
    }
    if (res > 0.0) {
        double q0 = y0 / res, q1 = y1 / res, q2 = y2 / res;
        if (!(isfinite(q0) && isfinite(q1) && isfinite(q2)))
            return 1;
        y0 = res * (nearbyint(q0) + 0.0);
        y1 = res * (nearbyint(q1) + 0.0);
        y2 = res * (nearbyint(q2) + 0.0);
    }
    if (!(isfinite(y0) && isfinite(y1) && isfinite(y2)))
        return 1;
    S[4] += 1.0;
    if (d <= 0) {
        Fm[0] = y0;
        Fm[1] = y1;
        Fm[2] = y2;
        return 0;
    }
    {
        long h = (long)S[3];
        double *r = S + 6 + 3 * h;
        Fm[0] = r[0];
        Fm[1] = r[1];
        Fm[2] = r[2];
        r[0] = y0;
        r[1] = y1;
        r[2] = y2;
        h += 1;
        if (h >= d)
            h = 0;
        S[3] = (double)h;
    }
    return 0;
}
"""


@dataclass(frozen=True)
class CSensor:
    """A :class:`~fti_analysis.sensor.SensorState` as C: ``source`` defines
    ``sensor_advance`` and ``sensor_read`` (see :data:`SENSOR_C` for ``P`` and ``S``).

    Attributes
    ----------
    source : str
        The C text.
    P : tuple of float
        ``(a, noise_std, resolution, delay, rows)``.
    S0 : tuple of float
        The state now (``6 + 3 delay`` doubles).
    noise : numpy.ndarray, shape (reads, 3)
        Row k: the noise the k-th read from now adds (zeros when ``noise_std`` is 0:
        the Python draws none then).
    """

    source: str
    P: tuple
    S0: tuple
    noise: np.ndarray
    _h: float = field(repr=False, compare=False)
    _reads0: int = field(repr=False, compare=False)
    _i_noise0: int = field(repr=False, compare=False)
    _rng0: object = field(repr=False, compare=False)

    def write_back(self, state: SensorState, S) -> None:
        """Leave on ``state`` (the one given to :func:`c_sensor`) what the Python
        ``advance`` and ``read`` calls would have left after the C run that ended in
        ``S``: filter outputs, delay line, ``reads``, the gain cache, the noise block
        and the generator's position.

        Parameters
        ----------
        state : SensorState
        S : sequence of float
            The final C state.
        """
        S = [float(x) for x in S]
        state._y0, state._y1, state._y2 = S[0], S[1], S[2]
        if S[5] != 0.0:
            a = self.P[0]
            state._h_last, state._a_last = self._h, a
        d = int(self.P[3])
        head = int(S[3])
        base = SENSOR_S_HEAD
        line = []
        for j in range(d):
            i = base + 3 * ((head + j) % d)
            line.append((S[i], S[i + 1], S[i + 2]))
        state._line = deque(line)
        n = int(S[4])
        state.reads = self._reads0 + n
        std = self.P[1]
        if std > 0.0 and n > 0:
            avail = NOISE_BLOCK - self._i_noise0
            if n <= avail:
                state._i_noise = self._i_noise0 + n
            else:
                extra = n - avail
                blocks = -(-extra // NOISE_BLOCK)
                rng = copy.deepcopy(self._rng0)
                for _ in range(blocks):
                    block = std * rng.standard_normal((NOISE_BLOCK, 3))
                state._rng.bit_generator.state = rng.bit_generator.state
                state._noise = block.tolist()
                state._i_noise = extra - (blocks - 1) * NOISE_BLOCK


def c_sensor(state: SensorState, T: float, n_sub: int, reads: int) -> CSensor:
    """The C twin of a running :class:`~fti_analysis.sensor.SensorState`.

    Parameters
    ----------
    state : SensorState
        The Python sensor now (not changed: its generator is copied).
    T : float
        The control period (s); ``advance`` is called with ``h = T / n_sub``.
    n_sub : int
        Substeps per period.
    reads : int
        The most reads the C run makes (the noise rows drawn).

    Returns
    -------
    CSensor

    Raises
    ------
    CompiledUnavailable
        For a sensor state that is not a :class:`~fti_analysis.sensor.SensorState`.
    """
    if type(state) is not SensorState:
        raise CompiledUnavailable(
            "the compiled simulator covers the sensor fti_analysis.sensor.ForceSensor "
            f"(its SensorState); got a {type(state).__qualname__}"
        )
    reads = int(reads)
    h = float(T / n_sub)
    if h != state._h_last:
        a = 1.0 if state._tau == 0.0 else -math.expm1(-h / state._tau)
    else:
        a = state._a_last
    line = list(state._line)
    d = len(line)
    if d > MAX_DELAY_SAMPLES:
        raise CompiledUnavailable(
            f"the compiled sensor holds at most {MAX_DELAY_SAMPLES} delayed readings; got {d}"
        )
    std = float(state._std)
    i0 = int(state._i_noise)
    rng0 = copy.deepcopy(state._rng)
    if std > 0.0 and reads > 0:
        parts = []
        have = 0
        if i0 < NOISE_BLOCK:
            rest = np.array(state._noise[i0:], dtype=float).reshape(-1, 3)
            parts.append(rest)
            have = len(rest)
        rng = copy.deepcopy(rng0)
        while have < reads:
            block = std * rng.standard_normal((NOISE_BLOCK, 3))
            parts.append(block)
            have += NOISE_BLOCK
        noise = np.ascontiguousarray(np.concatenate(parts)[:reads], dtype=np.float64)
    else:
        noise = np.zeros((max(reads, 0), 3))
    S0 = [float(state._y0), float(state._y1), float(state._y2), 0.0, 0.0, 0.0]
    for y in line:
        S0.extend(float(c) for c in y)
    P = (float(a), std, float(state._res), float(d), float(len(noise)))
    return CSensor(SENSOR_C, P, tuple(S0), noise, h, int(state.reads), i0, rng0)
