"""Compile an exported law with the system C compiler and step it from Python (cffi).

:func:`compile_c` builds the generated source into a shared library with the flags
it is certified with (:data:`~fti_analysis.export.CFLAGS`: C99, every warning an
error, ``-ffp-contract=off``); :func:`load_c` opens it with :mod:`cffi` (ABI mode: no
Python headers needed).  The laws it gives are
:class:`~fti_analysis.controller.laws.ForceLaw` objects, so the simulator's
controller steps the compiled code in place of the Python law:

* :class:`CompiledJungLaw`: the C step of (17)/(41), for
  ``ForceTrackingController(law=...)`` and the scenario runs;
* :class:`CompiledAdmittance`: ros2_control's stock admittance law (the Python model
  of the controller, :class:`~fti_analysis.controller.laws.AdmittanceLaw` with
  ``eta=None``) driven by the C offset's ``wrench_reference``: the deployed
  combination, whose declared form is that of the analysed
  ``AdmittanceLaw(eta=...)``.
"""

from __future__ import annotations

import hashlib
import numbers
import os
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path

from .._validation import as_count
from ..controller.laws import AdmittanceLaw, ForceLaw, JungLaw
from ..controller.laws._base import LawForm
from ._c import CFLAGS, ERRORS, CCode

__all__ = ["compile_c", "load_c", "CLibrary", "CompiledJungLaw", "CompiledAdmittance",
           "find_compiler", "LINK_FLAGS"]  # fmt: skip

#: The flags added to :data:`~fti_analysis.export.CFLAGS` for a loadable library.
LINK_FLAGS = ("-O2", "-fPIC", "-shared")

_NAMES = {v: k for k, v in ERRORS.items()}


def find_compiler(cc: str | None = None) -> str:
    """The C compiler: ``cc``, else ``$CC``, else ``gcc``, else ``cc``, found on PATH.

    Parameters
    ----------
    cc : str, optional
        A compiler's name or path.

    Returns
    -------
    str
        Its full path.

    Raises
    ------
    RuntimeError
        If none is found (on Debian: ``apt-get install gcc``).
    """
    if cc is not None and not (isinstance(cc, str) and cc):
        raise TypeError(f"cc must be a compiler's name or path (a string), got {cc!r}")
    for name in ([cc] if cc else [os.environ.get("CC"), "gcc", "cc"]):
        if name and shutil.which(name):
            return shutil.which(name)
    raise RuntimeError(
        f"no C compiler found (tried {cc or '$CC, gcc, cc'}): install one, e.g. Debian's "
        "gcc (apt-get install gcc)"
    )


def _cache_dir() -> Path:
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    d = Path(tempfile.gettempdir()) / f"fti-analysis-c-{uid}"
    d.mkdir(parents=True, exist_ok=True)
    return d


def compile_c(code: CCode, directory: str | Path | None = None, *, cc: str | None = None,
              flags: Sequence[str] = CFLAGS) -> Path:  # fmt: skip
    """Compile a generated export into a shared library; its path.

    The header and source are written next to the library; the library's name holds a
    hash of the texts, the compiler and the flags, so an unchanged export is compiled
    once (written to a temporary name and renamed: concurrent builds are safe).

    Parameters
    ----------
    code : CCode
        From :func:`~fti_analysis.export.c_controller`.
    directory : str or Path, optional
        Where to build; default a per-user folder under the temporary directory.
    cc : str, optional
        The compiler (default ``$CC``, ``gcc`` or ``cc``).
    flags : sequence of str
        The compile flags; default :data:`~fti_analysis.export.CFLAGS` (plus
        :data:`LINK_FLAGS` and ``-lm``).

    Raises
    ------
    RuntimeError
        Without a compiler, or when the compiler fails (its messages quoted).
    TypeError, ValueError
        For a bad argument (named).
    """
    if not isinstance(code, CCode):
        raise TypeError(f"code must be a fti_analysis.export.CCode, got {code!r}")
    if isinstance(flags, str) or not (
        isinstance(flags, Sequence) and all(isinstance(f, str) for f in flags)
    ):
        raise TypeError(f"flags must be a sequence of strings (not one string), got {flags!r}")
    if directory is not None and not isinstance(directory, (str, os.PathLike)):
        raise TypeError(f"directory must be a path or None, got {directory!r}")
    compiler = find_compiler(cc)
    flags = tuple(flags)
    d = _cache_dir() if directory is None else Path(directory)
    if d.exists() and not d.is_dir():
        raise ValueError(f"directory must be a folder, got the file {str(directory)!r}")
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"directory: cannot create {str(directory)!r} ({exc.strerror})") from None
    key = hashlib.sha256("\0".join([code.header, code.source, compiler, *flags]).encode())
    lib = d / f"lib{code.prefix}-{key.hexdigest()[:16]}.so"
    if lib.exists():
        return lib
    src_dir = Path(tempfile.mkdtemp(prefix=f"{code.prefix}-", dir=d))
    code.write(src_dir)
    tmp = src_dir / lib.name
    cmd = [compiler, *flags, *LINK_FLAGS, "-o", str(tmp), str(src_dir / f"{code.prefix}.c"),
           "-lm"]  # fmt: skip
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise RuntimeError(
            f"{' '.join(cmd)} failed with status {proc.returncode}:\n{proc.stderr}{proc.stdout}"
        )
    os.replace(tmp, lib)
    return lib


class CLibrary:
    """A compiled export opened with cffi: its ``ffi``, ``lib`` and the laws it steps.

    Parameters
    ----------
    code : CCode
        The export.
    path : Path
        Its shared library (:func:`compile_c`).

    Attributes
    ----------
    code : CCode
    path : Path
        The shared library.
    ffi, lib
        cffi's FFI and the opened library (``lib.<prefix>_step`` ...).
    """

    def __init__(self, code: CCode, path: Path) -> None:
        import cffi

        self.code, self.path = code, Path(path)
        self.ffi = cffi.FFI()
        self.ffi.cdef(code.cdef)
        self.lib = self.ffi.dlopen(str(self.path))

    def __repr__(self) -> str:
        return f"CLibrary({self.code.prefix!r})"

    def fn(self, name: str):
        """The library's ``<prefix>_<name>`` function.

        Parameters
        ----------
        name : str
            ``"default_params"``, ``"init"``, ``"reset"`` or ``"step"``.
        """
        return getattr(self.lib, f"{self.code.prefix}_{name}")

    def law(self, **params) -> CompiledJungLaw:
        """A new :class:`CompiledJungLaw` (its own state).

        Parameters
        ----------
        **params
            Overrides of the export's defaults (:class:`CompiledJungLaw`).
        """
        if self.code.kind != "jung":
            raise TypeError(f"law() steps a JungLaw export; this is a {self.code.kind!r} export")
        return CompiledJungLaw(self, **params)

    def admittance(self, **params) -> CompiledAdmittance:
        """A new :class:`CompiledAdmittance`: the stock law driven by this C offset.

        Parameters
        ----------
        **params
            Overrides of the offset's defaults (:class:`CompiledAdmittance`).
        """
        if self.code.kind != "offset":
            raise TypeError(
                f"admittance() steps an offset export; this is a {self.code.kind!r} export"
            )
        return CompiledAdmittance(self, **params)


def load_c(code: CCode, directory: str | Path | None = None, *, cc: str | None = None) -> CLibrary:
    """Compile (:func:`compile_c`) and open an export.

    Parameters
    ----------
    code : CCode
        From :func:`~fti_analysis.export.c_controller`.
    directory : str or Path, optional
        Where to build (:func:`compile_c`).
    cc : str, optional
        The compiler.

    Returns
    -------
    CLibrary

    Raises
    ------
    RuntimeError
        Without a compiler, or when compiling fails.

    Examples
    --------
    >>> from fti_analysis.controller.laws import JungLaw
    >>> from fti_analysis.design import LawLoop
    >>> from fti_analysis.export import c_controller
    >>> lib = load_c(c_controller(LawLoop(JungLaw(50.0, 1571.0, 0.02, 0.005)), 1e4, 1e5))
    >>> law = lib.law()
    >>> law.step(10.0, 20.0, 0.0, 0.0, True)   # as JungLaw(...).step: 10 N short, 10/50
    0.2
    """
    return CLibrary(code, compile_c(code, directory, cc=cc))


def _check(rc: int, what: str) -> None:
    if rc != 0:
        raise ValueError(f"{what} returned {rc} ({_NAMES.get(rc, 'unknown code')})")


class _Compiled(ForceLaw):
    """Common parts: the C state and params structs, init with overrides."""

    _fields: tuple[str, ...] = ()

    def __init__(self, clib: CLibrary, **params) -> None:
        self._clib = clib
        ffi = clib.ffi
        p = clib.code.prefix
        self._p = ffi.new(f"{p}_params *")
        clib.fn("default_params")(self._p)
        for k, v in params.items():
            if k not in self._fields:
                raise TypeError(f"unknown parameter {k!r}; the export's are {self._fields}")
            if k == "N":
                v = as_count("N", v, minimum=1)
                if v > 2**31 - 1:
                    raise ValueError(f"N must be at most 2**31 - 1, got {params[k]!r}")
            elif isinstance(v, bool) or not isinstance(v, numbers.Real):
                raise TypeError(f"{k} must be a real number, got {v!r}")
            setattr(self._p, k, v)
        self._s = ffi.new(f"{p}_state *")
        self._out = ffi.new(f"{p}_command *")
        _check(clib.fn("init")(self._s, self._p), f"{p}_init")
        self.T = float(self._p.T)
        #: ticks at which the C contact detection differed from the caller's flag
        self.contact_mismatches = 0

    def reset(self) -> None:
        _check(self._clib.fn("reset")(self._s), f"{self._clib.code.prefix}_reset")
        self.contact_mismatches = 0

    def params(self) -> dict:
        """``clib`` and the C parameters: ``type(law)(**law.params())`` is the same law."""
        return {"clib": self._clib, **{k: getattr(self._p, k) for k in self._fields}}


class CompiledJungLaw(_Compiled):
    """The C step of :class:`~fti_analysis.controller.laws.JungLaw` as a ForceLaw.

    ``step`` calls ``<prefix>_step`` and returns its acceleration; the C decides the
    contact itself (f_meas > threshold) and a caller's different flag is counted in
    :attr:`contact_mismatches`.  :attr:`last` holds the tick's whole command.
    ``form()`` is the Python law's: the code is what was analysed.

    Parameters
    ----------
    clib : CLibrary
    **params
        Overrides of the export's defaults (``eta``, ``contact_threshold``; the others
        must stay the certified values, or init refuses them).
    """

    name = "jung (C)"
    command = "acceleration"
    gain_name = None
    _fields = ("m", "b", "eta", "T", "N", "contact_threshold")

    def __init__(self, clib: CLibrary, **params) -> None:
        super().__init__(clib, **params)
        self._step = clib.fn("step")
        cert = clib.code.certificate
        self._update = cert.update
        self.lam = cert.lam
        self.last: dict | None = None

    @property
    def omega(self) -> float:
        """Ω of (17) (m/s), the C state's."""
        return float(self._s.omega)

    @property
    def err_prev(self) -> float:
        return float(self._s.err_prev)

    def step(self, f_meas: float, fd: float, x: float, xd: float, contact: bool = True) -> float:
        out = self._out
        rc = self._step(self._s, f_meas, fd, x, xd, out)
        if rc != 0:
            _check(rc, f"{self._clib.code.prefix}_step")
        if bool(out.contact) != bool(contact):
            self.contact_mismatches += 1
        self.last = {"acc": out.acc, "vel": out.vel, "pos": out.pos, "omega": out.omega,
                     "contact": bool(out.contact)}  # fmt: skip
        return out.acc

    def state(self) -> tuple[float, ...]:
        s = self._s
        if self._update == "literal":
            return (s.omega, s.err_prev, int(s.ticks))
        return (s.omega, int(s.ticks))

    def set_state(self, values: Sequence[float]) -> None:
        s = self._s
        s.omega = float(values[0])
        if self._update == "literal":
            s.err_prev = float(values[1])
        k = int(values[-1])
        s.ticks, s.phase = k, k % int(self._p.N)

    def reference(self) -> JungLaw:
        """The Python law this code was generated from (with this object's eta)."""
        c = self._clib.code.certificate.params
        return JungLaw(c["m"], c["b"], float(self._p.eta), c["T"], c["lam"], c["update"])

    def form(self) -> LawForm:
        return self.reference().form()


class CompiledAdmittance(_Compiled):
    """The deployed ros2_control combination: the stock admittance law, the C offset.

    At every tick the C offset (17) gives ``wrench_reference = f_d + q`` and the stock
    controller's law (:class:`~fti_analysis.controller.laws.AdmittanceLaw`,
    ``eta=None``: the Python model of ``admittance_controller``) takes it as its
    desired force: the same operations as ``AdmittanceLaw(eta=...)``, the law
    analysed, whose form this one declares.

    Parameters
    ----------
    clib : CLibrary
    **params
        Overrides of the offset's defaults (``eta``, ``contact_threshold``).
    """

    name = "admittance + C offset"
    command = "position"
    gain_name = None
    _fields = ("b_eff", "eta", "T", "N", "contact_threshold")

    def __init__(self, clib: CLibrary, **params) -> None:
        super().__init__(clib, **params)
        self._step = clib.fn("step")
        cert = clib.code.certificate
        par = dict(cert.params)
        self._analysed = AdmittanceLaw(**{**par, "eta": float(self._p.eta)})
        stock = {k: v for k, v in par.items() if k not in ("eta", "lam", "update")}
        #: the stock controller's law (no adaptation): the wrench reference is its f_d
        self.stock = AdmittanceLaw(**stock)
        self.m = self.stock.mass
        self.last: dict | None = None

    @property
    def offset(self) -> float:
        """The C offset q = b_eff Ω (N)."""
        return float(self._s.offset)

    def reset(self) -> None:
        super().reset()
        self.stock.reset()

    def step(self, f_meas: float, fd: float, x: float, xd: float, contact: bool = True) -> float:
        out = self._out
        rc = self._step(self._s, f_meas, fd, out)
        if rc != 0:
            _check(rc, f"{self._clib.code.prefix}_step")
        if bool(out.contact) != bool(contact):
            self.contact_mismatches += 1
        ref = out.wrench_reference
        self.last = {"wrench_reference": ref, "offset": out.offset, "contact": bool(out.contact)}
        return self.stock.step(f_meas, ref, x, xd, contact)

    def state(self) -> tuple[float, ...]:
        """As the analysed ``AdmittanceLaw(eta=...)``'s: the offset (and, literal, the
        stored error), the stock law's states, the tick count."""
        s = self._s
        own = (s.offset, s.err_prev) if self._analysed.update == "literal" else (s.offset,)
        return own + self.stock.state()[:-1] + (int(s.ticks),)

    def set_state(self, values: Sequence[float]) -> None:
        s = self._s
        n = 2 if self._analysed.update == "literal" else 1
        s.offset = float(values[0])
        if n == 2:
            s.err_prev = float(values[1])
        k = int(values[-1])
        s.ticks, s.phase = k, k % int(self._p.N)
        self.stock.set_state(list(values[n:-1]) + [k])

    def form(self) -> LawForm:
        return self._analysed.form()
