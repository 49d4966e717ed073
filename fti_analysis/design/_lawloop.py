"""LawLoop: any force-axis law on one axis, as implemented, with its exact sampled-data bounds.

Mechanism: the loop's period map is built tick by tick from the law's declared
linear form (:meth:`fti_analysis.controller.laws.ForceLaw.form`), the plant of the
command's kind, the sensor's first-order filter and its delay line, all exact
(matrix exponentials of the held command; no fixed-step integration).  The state at
a period's first tick (the law's update tick) is, in physical units,

    X = (x, ẋ, [s], w_1..w_d, ξ),

x the tool's position into the wall from the equilibrium (m), ẋ its velocity, s the
filter's state (a length: the filtered force is k_e s), w_i the delay line (N, w_1
the newest reading), ξ the law's states.  One tick:

1. the reading ρ = w_d (ρ = k_e s, or k_e x without a filter, when d = 0);
2. the law: u = C ξ + D w, ξ⁺ = A ξ + B w with w = (ρ, f_d, x, ẋ);
3. the plant over the tick with u held: ``"acceleration"`` ẍ = u; ``"position"``
   ẋ = (u - x_k)/T (the commanded position reached at the tick's end);
   ``"force"`` m_r ẍ = u - k_e x - b_r ẋ; the filter s' = (x - s)/τ;
4. the sensor samples: w_1 ⁺ = k_e s (or k_e x), w_{i+1}⁺ = w_i.

A gain γ of the law that multiplies one state or reading at the update tick only
enters one period as a rank-one term, M(γ) = M_0 + γ g e_jᵀ, the structure of
:mod:`fti_analysis.design._loopmap`, whose exact crossing search and polish are used
unchanged.  The engine finds g and j from the law's forms at two gains and refuses a
law whose gain enters otherwise.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import expm

from .._validation import as_count, as_positive, nonnegative_float, positive_float, scalar_or_array
from ..controller.laws._base import ForceLaw, LawForm, TickForm
from . import _loopmap
from ._forceloop import (
    GROUP_RANGE,
    CrackResponse,
    StepResponse,
    _min_damping_batch,
    _step_metrics,
    certified_minimum,
    doubling_limit,
)
from ._sensor import MAX_DELAY_SAMPLES, Sensor

__all__ = ["LawLoop", "LawStructure"]

#: A column of the gain's derivative counts as zero below this fraction of its largest
#: entry (the forms at two gains are the same floats elsewhere: exactly zero there).
_COLUMN_TOL = 1e-13

#: The law's forms at gains 0, s and 2s must be affine in the gain to this, relative.
_AFFINE_TOL = 1e-10

#: Ascending coefficients of D and N below this fraction of the polynomial's largest are
#: the noise of structural zeros (a state the loop overwrites) and are set to zero; a
#: true coefficient that small moves a root near z = 0 only, and the crossing is then
#: polished on the period map itself.
_DEFLATE_RTOL = 1e-12

#: Most ticks of a step response.
MAX_TICKS = 2_000_000

#: The deepest crack (m) a crack response takes.
MAX_DEPTH = 1.0e3


class LawStructure:
    """The period map of a law's loop: M(γ) = M_0 + γ g e_jᵀ, batched over stiffness.

    Duck-types :class:`fti_analysis.design._loopmap.Structure` for
    :func:`~fti_analysis.design._loopmap.eta_bounds`: ``period_maps(_, ke)``,
    ``polynomials`` and ``r``.  The gain is measured in units of ``scale`` (the law's
    own gain where positive), so that the search sees numbers near 1.
    """

    def __init__(self, law: ForceLaw, a: float | None, tau: float | None, d: int,
                 robot_mass: float | None, robot_damping: float,
                 model_mass: float | None = None) -> None:  # fmt: skip
        self.law = law
        self.T = law.T
        self.tau = tau
        self.d = d
        self.robot_mass, self.robot_damping = robot_mass, robot_damping
        form = law.form()
        self.command = form.command
        #: time-delay control (42) under an acceleration law: its model inertia m̂
        self.model_mass = model_mass
        #: what the plant's flow is driven by: the command, or TDC's force τ
        self.plant = "force" if model_mass is not None else self.command
        self.N = form.period
        self.n_l = form.update.n
        self.n_z = 2 + (0 if tau is None else 1)
        self.i_w = self.n_z
        self.i_xi = self.n_z + d
        self.i_tdc = self.i_xi + self.n_l  # τ_{k-1}, ẋ_{k-1} (TDC only)
        self.n = self.i_tdc + (2 if model_mass is not None else 0)
        self.states = (
            ("x", "xd")
            + (("s",) if tau is not None else ())
            + tuple(f"w{i + 1}" for i in range(d))
            + form.states
            + (("tau_prev", "xd_prev") if model_mass is not None else ())
        )
        self.form = form
        if law.gain_name is None:
            self.scale = None
            self.j = None
            self.r = None
            return
        g0 = law.gain
        self.scale = g0 if g0 is not None and g0 > 0 else 1.0
        f0 = law.with_gain(0.0).form()
        f1 = law.with_gain(self.scale).form()
        f2 = law.with_gain(2.0 * self.scale).form()
        self._f0, self._f1 = f0, f1
        for part in ("update", "ordinary"):
            for name in ("A", "B", "C", "D"):
                a0 = getattr(getattr(f0, part), name)
                a1 = getattr(getattr(f1, part), name)
                a2 = getattr(getattr(f2, part), name)
                if not np.allclose(
                    a2 - a1,
                    a1 - a0,
                    rtol=0.0,
                    atol=_AFFINE_TOL * max(1.0, np.max(np.abs(a2), initial=0.0)),
                ):
                    raise NotImplementedError(  # fmt: skip
                        f"the {law.name} law's {part} tick is not affine in its gain "
                        f"{law.gain_name}: the exact bound needs M(gain) = M0 + gain G"
                    )
        if self.N > 1:
            for name in ("A", "B", "C", "D"):
                if not np.array_equal(getattr(f0.ordinary, name), getattr(f1.ordinary, name)):
                    raise NotImplementedError(
                        f"the {law.name} law's gain {law.gain_name} enters its ordinary ticks "
                        "too: the exact bound needs it at the update tick only"
                    )
        # the column the gain multiplies: the same at every stiffness (checked per batch)
        probe = np.array([1.0])
        dT = self._tick(f1.update, probe)[0] - self._tick(f0.update, probe)[0]
        cols = np.nonzero(np.max(np.abs(dT), axis=0) > _COLUMN_TOL * np.max(np.abs(dT)))[0]
        if cols.size != 1:
            raise NotImplementedError(
                f"the {law.name} law's gain {law.gain_name} multiplies {cols.size} states of "
                f"the loop ({[self.states[c] for c in cols]}): the exact bound needs one "
                "(realise the law so that the gain multiplies one state or reading)"
            )
        self.j = int(cols[0])
        self.r = np.zeros(self.n)
        self.r[self.j] = 1.0

    # ------------------------------------------------------------------ tick maps
    def _flow(self, ke: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """ZOH (Φ, Γ) of the plant and filter over one tick, shapes (K, n_z, n_z), (K, n_z).

        Only a force-commanding robot's flow depends on the stiffness; the others' is
        computed once and broadcast.
        """
        nz, T = self.n_z, self.T
        K = ke.shape[0]
        if self.plant != "force" and getattr(self, "_flow0", None) is not None:
            phi, gam = self._flow0
            return np.broadcast_to(phi, (K, nz, nz)), np.broadcast_to(gam, (K, nz))
        cont = np.zeros((K, nz + 1, nz + 1))
        cont[:, 0, 1] = 1.0
        if self.plant == "acceleration":
            cont[:, 1, nz] = 1.0
        elif self.plant == "force":
            mr = self.robot_mass
            cont[:, 1, 0] = -ke / mr
            cont[:, 1, 1] = -self.robot_damping / mr
            cont[:, 1, nz] = 1.0 / mr
        if self.tau is not None:
            cont[:, 2, 0] = 1.0 / self.tau
            cont[:, 2, 2] = -1.0 / self.tau
        cont *= T
        if self.plant == "force":
            ez = _loopmap.expm_batched(cont)
            return ez[:, :nz, :nz], ez[:, :nz, nz]
        ez = expm(cont[0])
        self._flow0 = (ez[:nz, :nz], ez[:nz, nz])
        return self._flow(ke)

    def _tick(self, tf: TickForm, ke: np.ndarray, flow=None) -> np.ndarray:
        """The tick map (K, n, n) of one tick form at the stiffnesses ``ke`` (K,)."""
        ke = np.asarray(ke, float).reshape(-1)
        K, n, nz, d = ke.shape[0], self.n, self.n_z, self.d
        eye = np.eye(n)
        raw = np.zeros((K, n))
        raw[:, 2 if self.tau is not None else 0] = ke
        rho = np.broadcast_to(eye[self.i_w + d - 1], (K, n)) if d > 0 else raw
        W = np.stack([rho, np.zeros((K, n)), np.broadcast_to(eye[0], (K, n)),
                      np.broadcast_to(eye[1], (K, n))], axis=1)  # fmt: skip
        Xi = eye[self.i_xi : self.i_tdc]
        U = (tf.C @ Xi)[None, :] + np.einsum("j,kjn->kn", tf.D, W)
        xi_next = (tf.A @ Xi)[None] + np.einsum("ij,kjn->kin", tf.B, W)
        zp = np.broadcast_to(eye[:nz], (K, nz, n)).copy()
        if self.command == "position":
            zp[:, 1, :] = (U - eye[0]) / self.T
        P = self.plant_input(U, eye)
        phi, gam = self._flow(ke) if flow is None else flow
        out = np.zeros((K, n, n))
        out[:, :nz, :] = np.einsum("kij,kjn->kin", phi, zp)
        if self.command != "position":
            out[:, :nz, :] += gam[:, :, None] * P[:, None, :]
        if d > 0:
            out[:, self.i_w, :] = raw
            for i in range(1, d):
                out[:, self.i_w + i, self.i_w + i - 1] = 1.0
        out[:, self.i_xi : self.i_tdc, :] = xi_next
        if self.model_mass is not None:
            out[:, self.i_tdc, :] = P  # τ_{k-1} <- τ_k
            out[:, self.i_tdc + 1, :] = eye[1]  # ẋ_{k-1} <- ẋ_k
        return out

    def plant_input(self, U: np.ndarray, eye: np.ndarray) -> np.ndarray:
        """The plant's held input as rows over the state: the law's command, or, under
        time-delay control (42), τ_k = τ_{k-1} + m̂ (u_k - (ẋ_k - ẋ_{k-1})/T)."""
        if self.model_mass is None:
            return U
        it = self.i_tdc
        return eye[it] + self.model_mass * (U - (eye[1] - eye[it + 1]) / self.T)

    def _period(self, f: LawForm, ke: np.ndarray, flow=None):
        """(T_ord^(N-1), T_upd) at the stiffnesses ``ke``."""
        flow = self._flow(ke) if flow is None else flow
        tu = self._tick(f.update, ke, flow)
        if self.N == 1:
            return None, tu
        to = self._tick(f.ordinary, ke, flow)
        return np.linalg.matrix_power(to, self.N - 1), tu

    def period_matrix_at(self, law: ForceLaw, ke: np.ndarray) -> np.ndarray:
        """M of ``law`` (this structure's law at some gain) at the stiffnesses ``ke``."""
        po, tu = self._period(law.form(), ke)
        return tu if po is None else po @ tu

    def period_maps(self, _beta, ke) -> tuple[np.ndarray, np.ndarray]:
        """(M_0, g): M(t) = M_0 + t g e_jᵀ with t the gain in units of :attr:`scale`."""
        ke = np.asarray(ke, float).reshape(-1)
        flow = self._flow(ke)
        po, t0 = self._period(self._f0, ke, flow)
        t1 = self._tick(self._f1.update, ke, flow)
        dT = t1 - t0
        colmax = np.max(np.abs(dT), axis=1)  # (K, n)
        others = np.delete(colmax, self.j, axis=1)
        if others.size and np.any(others > _COLUMN_TOL * colmax[:, self.j : self.j + 1]):
            raise NotImplementedError(
                f"the {self.law.name} law's gain enters more than one state at some stiffness"
            )
        c = dT[:, :, self.j]
        m0 = t0 if po is None else po @ t0
        g = c if po is None else np.einsum("kij,kj->ki", po, c)
        return m0, g

    def polynomials(self, m0: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ascending D (monic, n + 1) and N (n) of det(zI - M0 - t g e_jᵀ) = D + t N, deflated."""
        dasc, nasc = _loopmap.Structure.polynomials(_NoZeros(self), m0, g)
        for c in (dasc, nasc):
            scale = np.max(np.abs(c), axis=-1, keepdims=True)
            tiny = np.abs(c) <= _DEFLATE_RTOL * scale
            # only the lowest run of tiny coefficients (a factor z^k)
            run = np.cumprod(tiny, axis=-1).astype(bool)
            c[run] = 0.0
        return dasc, nasc


class _NoZeros:
    """The attributes :meth:`Structure.polynomials` reads, with no declared zeros."""

    def __init__(self, st: LawStructure) -> None:
        self.n, self.r = st.n, st.r

    @staticmethod
    def structural_zeros() -> tuple[int, int]:
        return 0, 0


def _crossing_polynomial_rows(dc: np.ndarray, nc: np.ndarray) -> np.ndarray:
    """:func:`_loopmap._crossing_polynomial` with the correlation of D and N per row.

    q_k = Σ_{i-l=k} d_i n_l is ``np.convolve(d, n[::-1])`` (compiled, no BLAS): one
    call per row instead of (n + 1) n array operations, the same polynomial.
    """
    n = dc.shape[-1] - 1
    corr = np.array([np.convolve(d, m[::-1]) for d, m in zip(dc, nc, strict=True)])
    coef = np.zeros((dc.shape[0], max(n, 1)))
    u_prev = np.zeros(n + 1)
    u_cur = np.zeros(n + 1)
    u_cur[0] = 1.0
    for k in range(1, n + 1):
        qk = corr[:, k + n - 1] - (corr[:, -k + n - 1] if k <= n - 1 else 0.0)
        coef = coef + qk[:, None] * u_cur[:n]
        u_next = np.zeros(n + 1)
        u_next[1:] = 2.0 * u_cur[:-1]
        u_next -= u_prev
        u_prev, u_cur = u_cur, u_next
    return coef


def crossings_with_one(dc: np.ndarray, nc: np.ndarray) -> list[np.ndarray]:
    """:func:`_loopmap.crossing_etas`, plus z = +1 where D(1) is not zero.

    For the paper's law z = 1 is the Ω integrator's pole at η = 0 only; a general law
    may have a real pole leave the circle through +1 at a positive gain.
    """
    out = _loopmap.crossing_etas(dc, nc, poly=_crossing_polynomial_rows)
    dcf = dc.reshape(-1, dc.shape[-1])
    ncf = nc.reshape(-1, nc.shape[-1])
    for i in range(len(out)):
        d1, n1 = float(np.sum(dcf[i])), float(np.sum(ncf[i]))
        if abs(d1) > 1e-9 * float(np.sum(np.abs(dcf[i]))) and n1 != 0.0:
            eta = -d1 / n1
            if math.isfinite(eta) and eta > _loopmap.ETA_ZERO_TOL:
                out[i] = np.sort(np.append(out[i], eta))
    return out


class LawLoop:
    """Any force-axis law on one axis, as implemented: exact bounds, limits and responses.

    The loop of :class:`ForceLoop` with the law as a parameter: the law's tick as it
    declares it (:meth:`~fti_analysis.controller.laws.ForceLaw.form`, checked against
    its :meth:`~fti_analysis.controller.laws.ForceLaw.step` in the tests), the plant of
    its command's kind, the sensor's filter and delay, on the flat wall f_e = k_e x in
    contact.  The controller period is the law's ``T``.

    Parameters
    ----------
    law : ForceLaw
        The law with its gains (the gain named ``law.gain_name`` is the one
        :meth:`gain_bound` bounds; the others stay as set).
    sensor : Sensor, optional
        The force measurement; default ideal.
    robot_mass : float, optional
        For a law whose command is a force: the robot's effective inertia along the
        axis (kg), > 0.
    robot_damping : float, optional
        For a force command, or under time-delay control: the robot's own viscous
        damping along the axis (N s/m), >= 0 (default 0).
    inner : {"ideal", "tdc"}, optional
        For an acceleration command, the inner loop that realises it: ``"ideal"``
        (default), ẍ = u over the tick; ``"tdc"``, time-delay control (42) on a robot of
        inertia ``robot_mass``, τ_k = τ_{k-1} + m̂ (u_k - (ẋ_k - ẋ_{k-1})/T) held over
        the tick, m_r ẍ = τ - f_e - b_r ẋ (:class:`ForceLoop`'s ``inner="tdc"``).
    model_mass : float, optional
        For ``"tdc"``: the controller's model m̂ of the robot's inertia (kg); default
        ``robot_mass``.

    Raises
    ------
    TypeError, ValueError
        For a law that is not a ForceLaw, a sensor that is not a Sensor, a missing or
        superfluous ``robot_mass``, or a filter outside the group range.

    Examples
    --------
    >>> from fti_analysis.controller.laws import JungLaw
    >>> loop = LawLoop(JungLaw(m=50.0, b=1571.0, eta=0.02, T=0.005))
    >>> round(loop.gain_bound(1e5), 4)            # ForceLoop(50, 1571, 0.005).eta_bound(1e5)
    0.1267
    """

    def __init__(
        self,
        law: ForceLaw,
        sensor: Sensor | None = None,
        robot_mass: float | None = None,
        robot_damping: float = 0.0,
        inner: str = "ideal",
        model_mass: float | None = None,
    ) -> None:
        if not isinstance(law, ForceLaw):
            raise TypeError(
                f"law must be a fti_analysis.controller.laws.ForceLaw, got {type(law).__name__}: "
                f"{law!r}"
            )
        if sensor is None:
            sensor = Sensor()
        if not isinstance(sensor, Sensor):
            raise TypeError(
                f"sensor must be a fti_analysis.design.Sensor, got {type(sensor).__name__}: "
                f"{sensor!r}"
            )
        self.law, self.sensor, self.T = law, sensor, law.T
        if not isinstance(inner, str) or inner not in ("ideal", "tdc"):
            raise ValueError(f"inner must be 'ideal' or 'tdc', got {inner!r}")
        if inner == "tdc" and law.command != "acceleration":
            raise ValueError(
                f"inner='tdc' realises an acceleration command; the {law.name} law commands "
                f"{law.command!r}"
            )
        if inner == "ideal" and model_mass is not None:
            raise ValueError(
                f"model_mass is time-delay control's model: pass inner='tdc' with it, got "
                f"model_mass={model_mass!r}"
            )
        self.inner = inner
        self.model_mass = None
        if inner == "tdc":
            if robot_mass is None:
                raise ValueError(
                    "inner='tdc' needs robot_mass, the robot's inertia along the force axis (kg)"
                )
            self.robot_mass = positive_float("robot_mass", robot_mass)
            self.robot_damping = nonnegative_float("robot_damping", robot_damping)
            self.model_mass = (
                self.robot_mass if model_mass is None else positive_float("model_mass", model_mass)
            )
        elif law.command == "force":
            if robot_mass is None:
                raise ValueError(
                    f"the {law.name} law commands a force: pass robot_mass, the robot's "
                    "inertia along the force axis (kg)"
                )
            self.robot_mass = positive_float("robot_mass", robot_mass)
            self.robot_damping = nonnegative_float("robot_damping", robot_damping)
        else:
            if robot_mass is not None or robot_damping != 0.0:
                raise ValueError(
                    f"robot_mass and robot_damping describe a force-commanding law; the "
                    f"{law.name} law commands {law.command!r} (got robot_mass={robot_mass!r}, "
                    f"robot_damping={robot_damping!r})"
                )
            self.robot_mass, self.robot_damping = None, 0.0
        if sensor.cutoff_hz is not None:
            lo, hi = GROUP_RANGE
            a = self.T / sensor.tau
            if not lo <= a <= hi:
                raise ValueError(
                    f"cutoff_hz = {sensor.cutoff_hz:g} Hz gives T/tau = {a:.3g} outside "
                    f"[{lo:g}, {hi:g}] at T = {self.T:g} s (pass cutoff_hz=None for no filter)"
                )
        self._st = self._structure(sensor.delay_samples)

    def _structure(self, d: int, law: ForceLaw | None = None) -> LawStructure:
        tau = None if self.sensor.cutoff_hz is None else self.sensor.tau
        a = None if tau is None else self.T / tau
        return LawStructure(self.law if law is None else law, a, tau, d, self.robot_mass,
                            self.robot_damping, self.model_mass)  # fmt: skip

    def __repr__(self) -> str:
        extra = "" if self.robot_mass is None else f", robot_mass={self.robot_mass:g}"
        if self.inner == "tdc":
            extra += f", inner='tdc', model_mass={self.model_mass:g}"
        return f"LawLoop({self.law!r}, sensor={self.sensor!r}{extra})"

    @property
    def states(self) -> tuple[str, ...]:
        """The names of the period map's states."""
        return self._st.states

    # ------------------------------------------------------------------ checks
    def _ke(self, ke: ArrayLike) -> np.ndarray:
        arr = as_positive("ke", ke)
        top = GROUP_RANGE[1] * self._mass_scale() / self.T**2
        if np.any(arr > top):
            raise ValueError(f"ke must be at most {top:.4g} N/m for this loop, got {ke!r}")
        return arr

    def _mass_scale(self) -> float:
        """A mass for the stiffness range's top: the law's m, else the robot's, else 1 kg."""
        for v in (getattr(self.law, "m", None), self.robot_mass):
            if v is not None:
                return float(v)
        return 1.0

    def _law_at(self, gain) -> ForceLaw:
        if gain is None:
            return self.law
        if self.law.gain_name is None:
            raise ValueError(f"the {self.law.name} law has no gain: pass gain=None, got {gain!r}")
        if np.ndim(gain):
            raise TypeError(f"gain must be a number, got {gain!r}")
        g = nonnegative_float(f"gain ({self.law.gain_name})", gain)
        try:
            return self.law.with_gain(g)
        except ValueError as exc:
            raise ValueError(f"gain={gain!r}: {exc}") from None

    def _ke_named(self, name: str, value) -> float:
        """One stiffness, checked and refused under its own parameter name."""
        if np.ndim(value):
            raise TypeError(f"{name} must be a number, got {value!r}")
        try:
            return float(self._ke(positive_float(name, value)))
        except ValueError as exc:
            raise ValueError(f"{name} = {value!r}: {exc}") from None

    def _matrices(self, ke: np.ndarray, gain=None) -> np.ndarray:
        return self._st.period_matrix_at(self._law_at(gain), ke.reshape(-1)).reshape(
            ke.shape + (self._st.n, self._st.n)
        )

    # ------------------------------------------------------------------ analysis
    def poles(self, ke: ArrayLike, gain: float | None = None) -> np.ndarray:
        """Eigenvalues of the period map (one per state), shape ke.shape + (n,).

        Parameters
        ----------
        ke : float or array_like
            Stiffness (N/m), > 0.
        gain : float, optional
            The law's gain; default the law's own.

        Returns
        -------
        numpy.ndarray
        """
        ke_ = self._ke(ke)
        return np.linalg.eigvals(self._matrices(ke_, gain))

    def spectral_radius(self, ke: ArrayLike, gain: float | None = None) -> float | np.ndarray:
        """max |pole| of the period map (< 1: stable).

        Parameters
        ----------
        ke : float or array_like
            Stiffness (N/m), > 0.
        gain : float, optional
            The law's gain; default the law's own.

        Returns
        -------
        float or numpy.ndarray
        """
        return scalar_or_array(np.max(np.abs(self.poles(ke, gain)), axis=-1))

    def damping(self, ke: ArrayLike, gain: float | None = None) -> float | np.ndarray:
        """ζ of the least damped pole (s = ln z over one period).

        Parameters
        ----------
        ke : float or array_like
            Stiffness (N/m), > 0.
        gain : float, optional
            The law's gain; default the law's own.

        Returns
        -------
        float or numpy.ndarray
        """
        return scalar_or_array(_min_damping_batch(self.poles(ke, gain)))

    def gain_bound(self, ke: ArrayLike) -> float | np.ndarray:
        """The exact bound of the law's gain: every pole inside |z| = 1 for 0 < gain < bound.

        The method and its a posteriori checks are :meth:`ForceLoop.eta_bound`'s: the
        candidates from the crossing polynomial of D + γN (plus z = +1), the first
        polished on the period map's spectral radius to 1e-12 and checked stable below
        it and at half of it.  0.0 where the loop is unstable for every small gain,
        ``inf`` where it is stable for every gain.

        **Accuracy**: 1e-9 relative (:data:`ACCURACY`), checked in the tests against
        :meth:`ForceLoop.eta_bound` for the paper's law and against an independent
        brute-force simulation of each law (decay at 0.9, growth at 1.1 of the bound).

        Parameters
        ----------
        ke : float or array_like
            Stiffness (N/m), > 0; the result has its shape.

        Returns
        -------
        float or numpy.ndarray

        Raises
        ------
        ValueError
            For a law without a gain.

        Examples
        --------
        >>> from fti_analysis.controller.laws import JungLaw
        >>> loop = LawLoop(JungLaw(5.0, 800.0, 0.1, 0.002))
        >>> round(loop.gain_bound(2e5), 4)        # ForceLoop(5, 800, 0.002).eta_bound(2e5)
        0.2288
        """
        if self.law.gain_name is None:
            raise ValueError(f"the {self.law.name} law has no gain to bound (gain_name is None)")
        ke_ = self._ke(ke)
        out = _loopmap.eta_bounds(self._st, np.zeros(ke_.size), ke_.reshape(-1),
                                  crossings=crossings_with_one)  # fmt: skip
        return scalar_or_array(out.reshape(ke_.shape) * self._st.scale)

    def gain_bound_over(self, ke_min: float, ke_max: float, num: int = 65) -> tuple[float, float]:
        """The gain's bound certified over [ke_min, ke_max], and the worst stiffness.

        :meth:`ForceLoop.eta_bound_over`'s scan, Brent and a posteriori check (the
        loop stable at bound (1 - 1e-9) on a grid four times finer than the scan), with
        two shortcuts: a minimum at an end of the range that rises inward (probed 1e-6
        inside, in log k_e) is taken at the end, whose value is exact, without Brent on
        the end cell; a stiffness from which the bound is 0 is located to 1e-8 in
        log k_e (Brent's accuracy) rather than 1e-12.  The worst stiffness comes out of
        a search: compare it with a tolerance.

        Parameters
        ----------
        ke_min, ke_max : float
            The stiffness interval (N/m), 0 < ke_min <= ke_max.
        num : int
            Scan points, >= 3 (default 65).

        Returns
        -------
        (float, float)
            The bound over the interval and the stiffness where it is reached.

        Examples
        --------
        >>> from fti_analysis.controller.laws import JungLaw
        >>> bound, ke = LawLoop(JungLaw(50.0, 1571.0, 0.02, 0.005)).gain_bound_over(1e4, 1e5)
        >>> round(bound, 4), round(ke)
        (0.1267, 100000)
        """
        lo, hi = _interval(ke_min, ke_max)
        lo, hi = self._ke_named("ke_min", lo), self._ke_named("ke_max", hi)
        num = as_count("num", num, minimum=3)
        if lo == hi:
            return float(self.gain_bound(lo)), lo
        func = lambda k: np.asarray(self.gain_bound(k))  # noqa: E731
        rho = lambda g, k: np.asarray(self.spectral_radius(k, g))  # noqa: E731
        return certified_minimum(func, rho, lo, hi, num, ztol=1e-8, end_probe=True)

    def ke_limit(self, gain: float | None = None, ke_start: float | None = None) -> float:
        """The largest stiffness up to which the loop is stable (doubling, then bisection to 1e-12).

        0.0 if unstable at ``ke_start`` (default 1e-4 m/T², a very soft wall for the
        law's mass scale), ``inf`` if stable to the top of the group range.  Accurate
        to 1e-9 relative as :meth:`ForceLoop.ke_limit` (the same search, which assumes
        no stable island beyond a factor-2 gap).

        Parameters
        ----------
        gain : float, optional
            The law's gain; default the law's own.
        ke_start : float, optional
            Stiffness the search starts from (N/m), > 0.

        Returns
        -------
        float

        Examples
        --------
        >>> from fti_analysis.controller.laws import JungLaw
        >>> round(LawLoop(JungLaw(50.0, 1571.0, 0.02, 0.005)).ke_limit())
        558767
        """
        law = self._law_at(gain)
        if ke_start is None:
            k = float(self._ke(1e-4 * self._mass_scale() / self.T**2))
        else:
            k = self._ke_named("ke_start", ke_start)
        top = GROUP_RANGE[1] * self._mass_scale() / self.T**2

        def stable(ke: float) -> bool:
            m = self._st.period_matrix_at(law, np.array([ke]))
            return bool(_loopmap.spectral_radius_of(m)[0] < 1.0)

        return doubling_limit(stable, k, top)

    def delay_margin(self, ke: float, gain: float | None = None, max_extra: int = 64) -> int:
        """Extra whole ticks of sensor delay that keep the loop stable (-1: unstable already).

        Parameters
        ----------
        ke : float
            Stiffness (N/m), > 0.
        gain : float, optional
            The law's gain; default the law's own.
        max_extra : int, optional
            Most extra ticks tried (default 64; the result when still stable there).

        Returns
        -------
        int

        Examples
        --------
        >>> from fti_analysis.controller.laws import JungLaw
        >>> LawLoop(JungLaw(50.0, 1571.0, 0.02, 0.005)).delay_margin(1e5)
        2
        """
        if np.ndim(ke):
            raise TypeError(f"ke must be a number, got {ke!r}")
        ke_ = self._ke(ke).reshape(1)
        law = self._law_at(gain)
        extra = as_count("max_extra", max_extra, minimum=0)
        d0 = self.sensor.delay_samples
        if d0 + extra > MAX_DELAY_SAMPLES:
            raise ValueError(
                f"max_extra must keep the delay within {MAX_DELAY_SAMPLES} ticks, got {max_extra!r}"
            )
        for j in range(extra + 1):
            st = self._structure(d0 + j, law)
            if not _loopmap.spectral_radius_of(st.period_matrix_at(law, ke_))[0] < 1.0:
                return j - 1
        return extra

    def step_response(self, ke: float, gain: float | None = None,
                      duration: float | None = None) -> StepResponse:  # fmt: skip
        """The contact force after a unit step of f_d at an update instant, normalised.

        The loop rests at equilibrium; f_d steps by 1 at t = 0.  ``force`` is the true
        contact force's change divided by its final change (the steady state of the
        period map with the step held: 1 for a law that tracks, less for one with a
        steady error), so the overshoot is in % of the final change; a loop without a
        final value (not asymptotically stable, with a ``duration``) is given in
        fractions of the set-point's step.  A diverging run is cut where it passes 1e12
        (settling inf, ``diverged_at`` the time).

        Parameters
        ----------
        ke : float
            Stiffness (N/m), > 0.
        gain : float, optional
            The law's gain; default the law's own.
        duration : float, optional
            Length (s); default until the slowest pole has decayed by 1e-4 (at most
            200 000 ticks).

        Returns
        -------
        StepResponse

        Examples
        --------
        >>> from fti_analysis.controller.laws import JungLaw
        >>> r = LawLoop(JungLaw(50.0, 1571.0, 0.02, 0.005)).step_response(1e5)
        >>> round(r.overshoot, 1), round(r.settling, 3)     # ForceLoop's step_response
        (48.7, 0.39)
        """
        if np.ndim(ke):
            raise TypeError(f"ke must be a number, got {ke!r}")
        ke_ = self._ke(ke).reshape(1)
        law = self._law_at(gain)
        st = self._st if law is self.law else self._structure(self.sensor.delay_samples, law)
        f = law.form()
        flow = st._flow(ke_)
        tu, hu = _tick_with_fd(st, f.update, ke_, flow)
        to, ho = (tu, hu) if st.N == 1 else _tick_with_fd(st, f.ordinary, ke_, flow)
        m = tu if st.N == 1 else np.linalg.matrix_power(to, st.N - 1) @ tu
        rho = float(_loopmap.spectral_radius_of(m[None])[0])
        if duration is None:
            if rho >= 1.0:
                raise ValueError(
                    f"the loop is unstable at ke={float(ke_[0]):g} (spectral radius {rho:.6g} "
                    "per period): pass a duration to see it diverge"
                )
            periods = 200 if rho <= 0 else math.log(1e-4) / math.log(min(rho, 1 - 1e-9))
            ticks = int(min(max(periods, 20) * st.N, 200_000))
        else:
            ticks = int(math.ceil(positive_float("duration", duration) / self.T))
            if ticks > MAX_TICKS:
                raise ValueError(f"duration {duration!r} s is more than {MAX_TICKS} ticks")
        # the final value: the period map's fixed point with the step held
        h = hu
        if st.N > 1:
            acc = hu
            for _ in range(st.N - 1):
                acc = to @ acc + ho
            h = acc
        final = None
        if rho < 1.0:
            xinf = np.linalg.solve(np.eye(st.n) - m, h)
            final = float(ke_[0] * xinf[0])
        x = np.zeros(st.n)
        fvals = np.empty(ticks + 1)
        k_end = ticks
        for k in range(ticks):
            fvals[k] = ke_[0] * x[0]
            if not abs(fvals[k]) < 1e12:
                k_end = k
                break
            if k % st.N == 0:
                x = tu @ x + hu
            else:
                x = to @ x + ho
        else:
            fvals[ticks] = ke_[0] * x[0]
        fvals = fvals[: k_end + 1]
        t = np.arange(fvals.size) * self.T
        if final is None or not final > 0:
            # no final value (unstable, or marginal): in fractions of the set-point's step
            out = _step_metrics(t, fvals)
            return StepResponse(out.t, out.force, out.overshoot, math.inf, float(t[-1]))
        out = _step_metrics(t, fvals / final)
        if k_end < ticks:
            return StepResponse(out.t, out.force, out.overshoot, math.inf, float(t[-1]))
        return out

    def crack_response(
        self,
        ke: float,
        gain: float | None = None,
        fd: float | None = None,
        depth: float = 0.02,
        flank_time: float = 1.0,
        duration: float | None = None,
    ) -> CrackResponse:
        """The force error while the tool crosses a triangular crack (Figs. 5, 7, 8).

        :meth:`ForceLoop.crack_response` for any law: the wall recedes by ``depth``
        in ``flank_time`` and comes back as fast, unknown to the controller, with the
        loop resting at its equilibrium in contact before it.  The wall's speed is
        held over each tick and changes at the ticks nearest the kinks; the law, the
        plant, the filter and the delay are the exact tick of :meth:`gain_bound`'s
        period map, with the wall's position as one more state.

        Parameters
        ----------
        ke : float
            Stiffness (N/m), > 0.
        gain : float, optional
            The law's gain; default the law's own.
        fd : float, optional
            The desired force (N), > 0: with it, the first tick at which the tool
            would leave the wall is reported.
        depth : float
            Crack depth (m), > 0 (default 0.02).
        flank_time : float
            Time to cross one flank (s), at least one tick (default 1.0).
        duration : float, optional
            Length (s) from the crack's start; default 3 ``flank_time``.

        Returns
        -------
        CrackResponse
            As :meth:`ForceLoop.crack_response`'s; for a diverging loop ``peak`` is the
            largest error before the cut at ``diverged_at``.

        Examples
        --------
        >>> from fti_analysis.controller.laws import JungLaw
        >>> loop = LawLoop(JungLaw(1.0, 440.0, 0.3, 0.001, lam=0.005))   # Fig. 8
        >>> r = loop.crack_response(4e4, fd=20.0)
        >>> round(r.peak, 1), r.contact_lost_at is None      # ForceLoop's: 14.0, True
        (14.0, True)
        """
        if np.ndim(ke):
            raise TypeError(f"ke must be a number, got {ke!r}")
        ke_ = float(self._ke(ke))
        law = self._law_at(gain)
        fd_ = None if fd is None else positive_float("fd", fd)
        depth_ = positive_float("depth", depth)
        if depth_ > MAX_DEPTH:
            raise ValueError(f"depth must be at most {MAX_DEPTH:g} m, got {depth!r}")
        flank = positive_float("flank_time", flank_time)
        k1 = int(round(flank / self.T))
        if k1 < 1:
            raise ValueError(
                f"flank_time must be at least one tick T={self.T:g} s, got {flank_time!r}"
            )
        dur = 3.0 * flank if duration is None else positive_float("duration", duration)
        ticks = int(math.ceil(dur / self.T - 1e-9))
        if ticks > MAX_TICKS:
            raise ValueError(f"duration {dur!r} s is more than {MAX_TICKS} ticks of T={self.T:g}")
        st = self._st if law is self.law else self._structure(self.sensor.delay_samples, law)
        f = law.form()
        tu, eu, _ = wall_tick(st, f.update, ke_)
        to, eo, _ = (tu, eu, None) if st.N == 1 else wall_tick(st, f.ordinary, ke_)
        speed = depth_ / (k1 * self.T)
        x = np.zeros(st.n + 1)
        err = np.empty(ticks + 1)
        end = ticks
        for k in range(ticks):
            err[k] = ke_ * (x[0] - x[-1])
            if not abs(err[k]) < 1e12:
                end = k
                break
            e = speed if k < k1 else (-speed if k < 2 * k1 else 0.0)
            x = (tu @ x + eu * e) if k % st.N == 0 else (to @ x + eo * e)
        else:
            err[ticks] = ke_ * (x[0] - x[-1])
        err = err[: end + 1]
        t = np.arange(err.size) * self.T
        diverged = float(t[-1]) if end < ticks else None
        lost = None
        if fd_ is not None:
            off = np.nonzero(fd_ + err <= 0.0)[0]
            lost = float(t[off[0]]) if off.size else None
        peak = float(np.max(np.abs(err)))  # a diverging run: the largest before the cut
        return CrackResponse(t, err, depth_, k1 * self.T, peak, lost, diverged)

    def approach_response(
        self,
        ke: float,
        gain: float | None = None,
        *,
        gap: float = 0.005,
        v0: float = 0.0,
        fd: float = 20.0,
        duration: float = 2.0,
        contact_threshold: float = 1.0,
    ):
        """The law from the free approach through the impact, on a wall that can only push.

        The tool starts at rest ``gap`` before the wall with the law reset, and the law's
        own free-space command (its step with the contact flag off) brings it there: the
        impact speed is the law's.  The law is stepped by its own ``step`` (nonlinear
        parts included); between ticks each mode's flow is exact and a switch inside a
        tick is located from the tool's motion (:mod:`fti_analysis.design._lawapproach`).
        The controller is in contact while the measured force (filtered, delayed) is
        above ``contact_threshold``, as :class:`ForceTrackingController` decides it.

        Parameters
        ----------
        ke : float
            Wall stiffness (N/m), > 0.
        gain : float, optional
            The law's gain; default the law's own.
        gap : float, optional
            The start's distance to the wall (m), > 0; default 5 mm.
        v0 : float, optional
            The tool's speed toward the wall at the start (m/s), >= 0; default 0.
        fd : float, optional
            Desired force (N), > ``contact_threshold``; default 20.
        duration : float, optional
            Length (s), > 0; default 2.
        contact_threshold : float, optional
            Measured force (N), >= 0, above which the law is in contact; default 1.

        Returns
        -------
        LawApproach

        Examples
        --------
        >>> from fti_analysis.controller.laws import JungLaw
        >>> loop = LawLoop(JungLaw(50.0, 1571.0, 0.02, 0.005), Sensor(31.25, 1))
        >>> r = loop.approach_response(2e4, duration=1.0)
        >>> r.outcome, round(r.impact_speed * 1e3, 1)     # mm/s: (13) tends to f_d/b
        ('settles', 12.7)
        """
        from ._lawapproach import law_approach

        if np.ndim(ke):
            raise TypeError(f"ke must be a number, got {ke!r}")
        ke_ = float(self._ke(ke))
        law = self._law_at(gain)
        law = type(law)(**law.params())  # a fresh copy: the approach steps it
        gap_ = positive_float("gap", gap)
        v0_ = nonnegative_float("v0", v0)
        thr = nonnegative_float("contact_threshold", contact_threshold)
        fd_ = positive_float("fd", fd)
        if not fd_ > thr:
            raise ValueError(
                f"fd must exceed contact_threshold (the law would never press past it), got "
                f"fd={fd!r}, contact_threshold={contact_threshold!r}"
            )
        dur = positive_float("duration", duration)
        ticks = int(math.ceil(dur / self.T - 1e-9))
        if ticks > MAX_TICKS:
            raise ValueError(
                f"duration {duration!r} s is more than {MAX_TICKS} ticks of T={self.T:g}"
            )
        return law_approach(self, law, ke_, gap_, v0_, fd_, thr, ticks)

    def design(self, ke_min: float, ke_max: float, zeta_min: float):
        """The law's gain for a stiffness range: :meth:`ForceLoop.design`'s rule.

        Of the gains on (0, γ*) (γ* certified over the range) that keep every pole's
        damping ratio >= ``zeta_min`` over the range, the one with the fastest
        worst-case decay; a law without a gain is assessed as it stands.

        Parameters
        ----------
        ke_min, ke_max : float
            The stiffness range (N/m), 0 < ke_min <= ke_max.
        zeta_min : float
            The damping every pole must keep, in (0, 1).

        Returns
        -------
        LawDesign

        Examples
        --------
        >>> from fti_analysis.controller.laws import JungLaw
        >>> d = LawLoop(JungLaw(50.0, 1571.0, 0.02, 0.005)).design(1e4, 1e5, 0.2)
        >>> d.feasible, round(d.gain, 5), round(d.gain_bound, 4)   # ForceLoop.design's eta
        (True, 0.01655, 0.1267)
        """
        from ._lawdesign import design_law

        return design_law(self, ke_min, ke_max, zeta_min)


def _tick_with_fd(st: LawStructure, tf: TickForm, ke: np.ndarray, flow):
    """The tick map (n, n) and the state's response (n,) to a unit f_d held over the tick."""
    return st._tick(tf, ke, flow)[0], _fd_column(st, tf, flow)


def _fd_column(st: LawStructure, tf: TickForm, flow) -> np.ndarray:
    """The state's response over one tick to f_d = 1: the law's f_d column, through the plant."""
    n, nz = st.n, st.n_z
    u = float(tf.D[1])
    p = u if st.model_mass is None else st.model_mass * u  # the plant input's f_d part
    phi, gam = flow
    col = np.zeros(n)
    if st.command == "position":
        zp = np.zeros(nz)
        zp[1] = u / st.T
        col[:nz] = phi[0] @ zp
    else:
        col[:nz] = gam[0] * p
    col[st.i_xi : st.i_tdc] = tf.B[:, 1]
    if st.model_mass is not None:
        col[st.i_tdc] = p
    return col


def _interval(ke_min, ke_max) -> tuple[float, float]:
    for name, value in (("ke_min", ke_min), ("ke_max", ke_max)):
        if np.ndim(value):
            raise TypeError(f"{name} must be a number, got {value!r}")
    lo = positive_float("ke_min", ke_min)
    hi = positive_float("ke_max", ke_max)
    if lo > hi:
        raise ValueError(f"ke_min must not exceed ke_max, got ke_min={ke_min!r}, ke_max={ke_max!r}")
    return lo, hi


def wall_tick(st: LawStructure, tf: TickForm, ke: float):
    """One tick with the wall's position x_e as one more state (last), single stiffness.

    Returns (A, c_e, c_fd): the (n + 1)-square tick map, the state's response to the
    wall moving at unit speed (m/s) over the tick, and to a unit f_d.  The force is
    k_e (x - x_e); the filter follows it; a force-commanding robot feels it; the law
    sees the tool's own x and ẋ.
    """
    n, nz, d, T = st.n, st.n_z, st.d, st.T
    ne = n + 1
    ie = n  # x_e
    eye = np.eye(ne)
    raw = ke * (eye[2] if st.tau is not None else eye[0] - eye[ie])
    rho = eye[st.i_w + d - 1] if d > 0 else raw
    W = np.stack([rho, np.zeros(ne), eye[0], eye[1]])
    Xi = eye[st.i_xi : st.i_xi + st.n_l]
    U = tf.C @ Xi + tf.D @ W
    u_fd = float(tf.D[1])
    P = st.plant_input(U, eye)
    p_fd = u_fd if st.model_mass is None else st.model_mass * u_fd
    # the flow's state c = (x, ẋ, [s], x_e) and inputs (u, e)
    nc = nz + 1
    cont = np.zeros((nc + 2, nc + 2))
    cont[0, 1] = 1.0
    if st.plant == "acceleration":
        cont[1, nc] = 1.0
    elif st.plant == "force":
        mr = st.robot_mass
        cont[1, 0] = -ke / mr
        cont[1, nz] = ke / mr
        cont[1, 1] = -st.robot_damping / mr
        cont[1, nc] = 1.0 / mr
    if st.tau is not None:
        cont[2, 0] = 1.0 / st.tau
        cont[2, nz] = -1.0 / st.tau
        cont[2, 2] = -1.0 / st.tau
    cont[nz, nc + 1] = 1.0  # x_e' = e
    ez = expm(cont * T)
    phi, g_u, g_e = ez[:nc, :nc], ez[:nc, nc], ez[:nc, nc + 1]
    cp = np.zeros((nc, ne))  # the flow's start, as rows over the state
    cp[:nz] = eye[:nz]
    cp[nz] = eye[ie]
    cp_fd = np.zeros(nc)
    if st.command == "position":
        cp[1] = (U - eye[0]) / T
        cp_fd[1] = u_fd / T
    out = np.zeros((ne, ne))
    c_fd = np.zeros(ne)
    flowed = phi @ cp
    flowed_fd = phi @ cp_fd
    if st.command != "position":
        flowed = flowed + np.outer(g_u, P)
        flowed_fd = flowed_fd + g_u * p_fd
    out[:nz] = flowed[:nz]
    out[ie] = flowed[nz]
    c_fd[:nz] = flowed_fd[:nz]
    c_fd[ie] = flowed_fd[nz]
    c_e = np.zeros(ne)
    c_e[:nz] = g_e[:nz]
    c_e[ie] = g_e[nz]
    if d > 0:
        out[st.i_w] = raw
        for i in range(1, d):
            out[st.i_w + i, st.i_w + i - 1] = 1.0
    out[st.i_xi : st.i_xi + st.n_l] = tf.A @ Xi + tf.B @ W
    c_fd[st.i_xi : st.i_xi + st.n_l] = tf.B[:, 1]
    if st.model_mass is not None:
        out[st.i_tdc] = P
        out[st.i_tdc + 1] = eye[1]
        c_fd[st.i_tdc] = p_fd
    return out, c_e, c_fd
