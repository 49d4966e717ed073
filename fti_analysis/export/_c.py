"""The analysed law as plain C99: a header and a source, no allocation, no globals.

Two exports, each written from the law object the design engine analysed:

* :func:`c_controller` for the paper's law (:class:`~fti_analysis.controller.laws.JungLaw`):
  the contact detection, the adaptive law (17) with its adaptation period and update
  timing, and the impedance (41) along the force axis, as the command of an
  admittance (position-based) interface: the acceleration, and the velocity and
  position the analysed plant reaches at the tick's end;
* the same function for ros2_control's admittance controller with (17)
  (:class:`~fti_analysis.controller.laws.AdmittanceLaw` with ``eta``): the piece the
  stock controller lacks, (17) turning the force error into the ``wrench_reference``
  offset f_d + b_eff Ω (:func:`fti_analysis.export.ros2_admittance` writes the rest).

The C performs the Python law's floating-point operations in the same order, so that
with ``-ffp-contract=off`` (no fused multiply-add) the two give the same doubles:
the tests run the compiled step in the simulator's closed loop in place of the
Python law and compare bit for bit.
"""

from __future__ import annotations

import re
import textwrap
from dataclasses import dataclass
from pathlib import Path

from ._certificate import Certificate, certify, wrap_lines

__all__ = ["CCode", "c_controller", "ERRORS", "CFLAGS"]

#: The compiler flags the generated code is tested with (C99, every warning an
#: error, no contraction of a*b+c into a fused multiply-add).
CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-ffp-contract=off")

#: The return codes of the generated functions (the same for every export).
ERRORS = {
    "OK": 0,
    "ERR_NULL": -1,        # a NULL pointer
    "ERR_UNINIT": -2,      # step or reset before a successful init
    "ERR_RATE": -3,        # T is not the certified period
    "ERR_ADAPTATION": -4,  # N = lambda/T is not the certified one
    "ERR_IMPEDANCE": -5,   # m or b (the offset: b_eff) is not the certified one
    "ERR_GAIN": -6,        # eta outside [0, eta*) of the certificate
    "ERR_THRESHOLD": -7,   # the contact threshold not a finite number >= 0
    "ERR_INPUT": -8,       # a non-finite input to step (the state is left unchanged)
}  # fmt: skip

#: ``ready`` of an initialised state.
_MAGIC = 0x46544931

_SOURCE_TITLE = ("{p}.c: see {p}.h.  C99, <math.h> only (no other header or library), no "
                 "allocation, no globals.")

_PREFIX = re.compile(r"[a-z][a-z0-9_]{0,30}")


@dataclass(frozen=True)
class CCode:
    """A generated C99 export: the header, the source and what they certify.

    Attributes
    ----------
    prefix : str
        The C names' prefix (``<prefix>_step``, ``<PREFIX>_OK``, the files
        ``<prefix>.h`` and ``<prefix>.c``).
    kind : str
        ``"jung"`` (the law (17)/(41)) or ``"offset"`` (the wrench-reference offset of
        ros2_control's admittance controller).
    header, source : str
        The files' texts.
    cdef : str
        The header's declarations alone, for :mod:`cffi` (``ffi.cdef``).
    certificate : Certificate
        What was analysed and what holds for it (also in the files' comments).
    """

    prefix: str
    kind: str
    header: str
    source: str
    cdef: str
    certificate: Certificate

    @property
    def files(self) -> dict[str, str]:
        """File name -> text."""
        return {f"{self.prefix}.h": self.header, f"{self.prefix}.c": self.source}

    def write(self, directory: str | Path) -> list[Path]:
        """Write the header and the source into an existing ``directory``; their paths.

        Parameters
        ----------
        directory : str or Path
            An existing folder.

        Returns
        -------
        list of Path
        """
        d = Path(directory)
        if not d.is_dir():
            raise ValueError(f"directory must be an existing folder, got {str(directory)!r}")
        out = []
        for name, text in self.files.items():
            (d / name).write_text(text, encoding="utf-8")
            out.append(d / name)
        return out


def _c(v: float) -> str:
    """A double as a C literal that reads back to the same double."""
    if float(v) == float("inf"):
        return "HUGE_VAL"  # <math.h>: an infinite bound (no gain destabilises the range)
    r = repr(float(v))
    return r if any(ch in r for ch in ".en") else r + ".0"


def _comment(cert: Certificate, title: str) -> str:
    """A C block comment: the title wrapped, the certificate's lines (no "*/" inside)."""
    body = textwrap.wrap(title, 86) + [""] + wrap_lines(cert.lines())
    text = "\n".join((" * " + ln).rstrip() for ln in body)
    return "/*\n" + text.replace("*/", "* /").replace("/*", "/ *") + "\n */\n"


def c_controller(loop, ke_min: float, ke_max: float, *, contact_threshold: float = 1.0,
                 prefix: str | None = None) -> CCode:  # fmt: skip
    """The analysed law as C99, its certificate computed and checked first.

    Parameters
    ----------
    loop : fti_analysis.design.LawLoop
        The law with its gains (a :class:`~fti_analysis.controller.laws.JungLaw`, or
        an :class:`~fti_analysis.controller.laws.AdmittanceLaw` with ``eta``), the
        sensor and the plant it was designed on.
    ke_min, ke_max : float
        The stiffness range (N/m) to certify (:func:`~fti_analysis.export.certify`).
    contact_threshold : float, optional
        Contact while the measured pressing force exceeds it (N), >= 0; default 1 (as
        :class:`~fti_analysis.controller.ForceTrackingController`'s).
    prefix : str, optional
        The C names' prefix, lower case, ``[a-z][a-z0-9_]*``; default ``"fti_jung"`` or
        ``"fti_offset"``.

    Returns
    -------
    CCode

    Raises
    ------
    TypeError
        For a law that has no C export.
    ValueError
        For a gain not below its certified bound, a loop unstable on the range, or a
        bad argument (named).

    Notes
    -----
    The JungLaw export's API (``fti_jung`` prefix):

    * ``void fti_jung_default_params(fti_jung_params *p)``: the certified values;
    * ``int fti_jung_init(fti_jung_state *s, const fti_jung_params *p)``: 0, or a
      negative code (:data:`ERRORS`) for parameters outside the certificate: T, N,
      m and b must be the certified ones, 0 <= η < η* and the threshold >= 0;
    * ``int fti_jung_reset(fti_jung_state *s)``: Ω = 0, the stored error 0, the
      adaptation phase 0 (as at init);
    * ``int fti_jung_step(fti_jung_state *s, double f_meas, double f_d, double x,
      double xd, fti_jung_command *out)``: one tick.  ``f_meas`` the measured
      pressing force (N, > 0 pressing), ``f_d`` the desired one, ``x`` and ``xd``
      the tool's position (m) and velocity (m/s) along the force axis, into the
      wall.  ``out->acc`` is the law's command ẍ (m/s²), exactly
      :meth:`JungLaw.step <fti_analysis.controller.laws.JungLaw.step>`'s;
      ``out->vel = xd + acc T`` and ``out->pos = x + xd T + acc T²/2`` are where the
      analysed plant (the acceleration held over the tick) is at the tick's end: the
      commands of a position or velocity interface.  ``out->contact`` is the
      detection (f_meas > threshold), ``out->omega`` Ω after the tick.

    Examples
    --------
    >>> from fti_analysis.controller.laws import JungLaw
    >>> from fti_analysis.design import LawLoop, Sensor
    >>> code = c_controller(LawLoop(JungLaw(50.0, 1571.0, 0.02, 0.005), Sensor(31.25, 1)),
    ...                     1e4, 1e5)
    >>> sorted(code.files)
    ['fti_jung.c', 'fti_jung.h']
    >>> "#define FTI_JUNG_ETA_MAX" in code.header
    True
    """
    from .._validation import nonnegative_float
    from ..controller.laws import AdmittanceLaw, JungLaw
    from ..design import LawLoop

    if not isinstance(loop, LawLoop):
        raise TypeError(f"loop must be a fti_analysis.design.LawLoop, got {loop!r}")
    law = loop.law
    if isinstance(law, JungLaw):
        kind = "jung"
    elif isinstance(law, AdmittanceLaw) and law.eta is not None:
        kind = "offset"
    else:
        raise TypeError(
            f"c_controller exports the paper's law (JungLaw) and the admittance controller's "
            f"adaptive wrench offset (AdmittanceLaw with eta); got {law!r}"
        )
    thr = nonnegative_float("contact_threshold", contact_threshold)
    if thr == float("inf"):
        raise ValueError(f"contact_threshold must be finite, got {contact_threshold!r}")
    if prefix is None:
        prefix = "fti_jung" if kind == "jung" else "fti_offset"
    if not isinstance(prefix, str) or not _PREFIX.fullmatch(prefix):
        raise ValueError(f"prefix must match [a-z][a-z0-9_]{{0,30}}, got {prefix!r}")
    cert = certify(loop, ke_min, ke_max)
    if kind == "jung":
        header, source, cdef = _jung(law, cert, thr, prefix)
    else:
        header, source, cdef = _offset(law, cert, thr, prefix)
    return CCode(prefix, kind, header, source, cdef, cert)


def _codes(P: str) -> str:
    return "".join(f"#define {P}_{k} ({v})\n" if v < 0 else f"#define {P}_{k} {v}\n"
                   for k, v in ERRORS.items())  # fmt: skip


_JUNG_TYPES = """\
typedef struct {{
    double m;                 /* target inertia of (41) along the axis (kg) */
    double b;                 /* target damping of (41) along the axis (N s/m) */
    double eta;               /* update rate of (17), 0 <= eta < eta* */
    double T;                 /* controller period (s) */
    long N;                   /* adaptation period lambda = N T */
    double contact_threshold; /* contact while f_meas > this (N) */
}} {p}_params;

typedef struct {{
    double acc;   /* the command: the acceleration along the axis (m/s^2) */
    double vel;   /* xd + acc T: the velocity at the tick's end (m/s) */
    double pos;   /* x + xd T + acc T^2/2: the position at the tick's end (m) */
    double omega; /* Omega of (17) after this tick (m/s) */
    int contact;  /* f_meas > contact_threshold */
}} {p}_command;

typedef struct {{
    {p}_params p;
    double omega;     /* Omega of (17) (m/s) */
    double err_prev;  /* f_d - f_meas stored at the last adaptation instant (N) */
    long phase;       /* ticks since the last adaptation instant, 0 .. N - 1 */
    unsigned long ticks;
    int ready;
}} {p}_state;
"""

_JUNG_PROTOS = """\
void {p}_default_params({p}_params *p);
int {p}_init({p}_state *s, const {p}_params *p);
int {p}_reset({p}_state *s);
int {p}_step({p}_state *s, double f_meas, double f_d, double x, double xd,
    {p}_command *out);
"""


def _files(cert: Certificate, p: str, *, title: str, held: str, own: list[tuple[str, str, float]],
           state: str, update: str, N: int, eta: float, thr: float, types: str, protos: str,
           inputs: tuple[str, ...], locals_: str, adapt: str,
           result: str) -> tuple[str, str, str]:  # fmt: skip
    """The header and the source of an export: the parts every export shares.

    ``own`` holds the law's certified parameters (field, macro, value) checked by init
    as ERR_IMPEDANCE, ``state`` the adapted state's field (reset with the stored
    error), ``inputs`` the step's inputs after ``f_meas`` and ``f_d`` (checked
    finite), ``adapt`` the body of the adaptation instant, ``result`` the lines
    filling ``out``.
    """
    P = p.upper()
    header = (
        _comment(cert, title)
        + f"#ifndef {P}_H\n#define {P}_H\n\n#include <math.h>\n\n"
        + _codes(P)
        + "\n/* the certified values: init refuses others.  eta: 0 < eta < ETA_MAX is\n"
        + f"   certified; eta = 0 turns (17) off ({held} held) */\n"
        + "".join(f"#define {P}_{macro} {_c(v)}\n" for _, macro, v in own)
        + f"#define {P}_ETA {_c(eta)}\n#define {P}_ETA_MAX {_c(cert.gain_bound)}\n"
        + f"#define {P}_T {_c(cert.T)}\n#define {P}_N {N}L\n"
        + f"#define {P}_CONTACT_THRESHOLD {_c(thr)}\n"
        + f"#define {P}_UPDATE_{update.upper()} 1\n\n"
        + types + "\n" + protos + f"\n#endif /* {P}_H */\n"
    )
    args = "".join(f", double {name}" for name in inputs)
    finite = " && ".join(f"isfinite({name})" for name in ("f_meas", "f_d", *inputs))
    impedance = " || ".join(f"p->{field} != {P}_{macro}" for field, macro, _ in own)
    sig = f"int {p}_step({p}_state *s, double f_meas, double f_d{args}, {p}_command *out)"
    if len(sig) > 86:
        sig = f"int {p}_step({p}_state *s, double f_meas, double f_d{args},\n    {p}_command *out)"
    source = (
        _comment(cert, _SOURCE_TITLE.format(p=p))
        + f'#include <math.h>\n\n#include "{p}.h"\n\n'
        + f"#define {P}_MAGIC {_MAGIC}\n\n"
        + f"void {p}_default_params({p}_params *p)\n{{\n"
        + "    if (p == 0) {\n        return;\n    }\n"
        + "".join(f"    p->{field} = {P}_{macro};\n" for field, macro, _ in own)
        + f"    p->eta = {P}_ETA;\n    p->T = {P}_T;\n"
        + f"    p->N = {P}_N;\n    p->contact_threshold = {P}_CONTACT_THRESHOLD;\n}}\n\n"
        + f"int {p}_reset({p}_state *s)\n{{\n"
        + f"    if (s == 0) {{\n        return {P}_ERR_NULL;\n    }}\n"
        + f"    if (s->ready != {P}_MAGIC) {{\n        return {P}_ERR_UNINIT;\n    }}\n"
        + f"    s->{state} = 0.0;\n    s->err_prev = 0.0;\n    s->phase = 0;\n    s->ticks = 0;\n"
        + f"    return {P}_OK;\n}}\n\n"
        + f"int {p}_init({p}_state *s, const {p}_params *p)\n{{\n"
        + f"    if (s == 0 || p == 0) {{\n        return {P}_ERR_NULL;\n    }}\n"
        + "    s->ready = 0;\n"
        + f"    if (p->T != {P}_T) {{\n        return {P}_ERR_RATE;\n    }}\n"
        + f"    if (p->N != {P}_N) {{\n        return {P}_ERR_ADAPTATION;\n    }}\n"
        + f"    if ({impedance}) {{\n        return {P}_ERR_IMPEDANCE;\n    }}\n"
        + f"    if (!(p->eta >= 0.0 && p->eta < {P}_ETA_MAX)) {{\n"
        + f"        return {P}_ERR_GAIN;\n    }}\n"
        + "    if (!(p->contact_threshold >= 0.0 && isfinite(p->contact_threshold))) {\n"
        + f"        return {P}_ERR_THRESHOLD;\n    }}\n"
        + f"    s->p = *p;\n    s->ready = {P}_MAGIC;\n    return {p}_reset(s);\n}}\n\n"
        + sig + "\n{\n"
        + locals_
        + f"    if (s == 0 || out == 0) {{\n        return {P}_ERR_NULL;\n    }}\n"
        + f"    if (s->ready != {P}_MAGIC) {{\n        return {P}_ERR_UNINIT;\n    }}\n"
        + f"    if (!({finite})) {{\n"
        + f"        return {P}_ERR_INPUT;\n    }}\n"
        + "    contact = f_meas > s->p.contact_threshold;\n"
        + "    if (s->phase == 0) {\n" + adapt + "    }\n"
        + "    s->phase = (s->phase + 1 == s->p.N) ? 0 : s->phase + 1;\n"
        + "    s->ticks += 1;\n"
        + result
        + f"    return {P}_OK;\n}}\n"
    )
    return header, source, types + protos


def _jung(law, cert: Certificate, thr: float, p: str) -> tuple[str, str, str]:
    title = (f"{p}.h: the force-tracking law of Jung, Hsia & Bonitz (2004), the impedance "
             f"(41) with K = 0 in contact and the adaptive law (17), on one force axis, as "
             f"analysed by fti-analysis.  Generated: do not edit; regenerate with "
             f"fti_analysis.export.c_controller or `fti-analysis export`.")  # fmt: skip
    if law.update == "literal":
        adapt = (
            "        /* (17), literal: Omega(t) = Omega(t - lambda) + eta e(t - lambda)/b,\n"
            "           the error stored one adaptation period earlier (stored out of\n"
            "           contact too) */\n"
            "        if (s->p.eta > 0.0 && contact) {\n"
            "            s->omega = s->omega + s->p.eta * s->err_prev / s->p.b;\n"
            "        }\n"
            "        s->err_prev = f_d - f_meas;\n"
        )
    else:
        adapt = (
            "        /* (17), immediate: Omega <- Omega + eta (f_d - f_meas)/b */\n"
            "        if (s->p.eta > 0.0 && contact) {\n"
            "            s->omega = s->omega + s->p.eta * (f_d - f_meas) / s->p.b;\n"
            "        }\n"
        )
    result = (
        "    if (contact) {\n"
        "        /* (41) with K = 0 and x_e'' = x_e' = 0 along the axis */\n"
        "        acc = (f_d - f_meas + s->p.b * (-xd + s->omega)) / s->p.m;\n"
        "    } else {\n"
        "        /* free space: (13) with K = 0, the approach at f_d/b */\n"
        "        acc = (f_d - s->p.b * xd) / s->p.m;\n"
        "    }\n"
        "    out->acc = acc;\n"
        "    out->vel = xd + acc * s->p.T;\n"
        "    out->pos = x + xd * s->p.T + 0.5 * acc * s->p.T * s->p.T;\n"
        "    out->omega = s->omega;\n"
        "    out->contact = contact;\n"
    )
    return _files(cert, p, title=title, held="Omega", own=[("m", "M", law.m), ("b", "B", law.b)],
                  state="omega", update=law.update, N=law.N, eta=law.eta, thr=thr,
                  types=_JUNG_TYPES.format(p=p), protos=_JUNG_PROTOS.format(p=p),
                  inputs=("x", "xd"), locals_="    double acc;\n    int contact;\n",
                  adapt=adapt, result=result)  # fmt: skip


_OFFSET_TYPES = """\
typedef struct {{
    double b_eff;             /* D + M joint_damping of the admittance (N s/m) */
    double eta;               /* update rate of (17), 0 <= eta < eta* */
    double T;                 /* controller period (s) */
    long N;                   /* adaptation period lambda = N T */
    double contact_threshold; /* contact while f_meas > this (N) */
}} {p}_params;

typedef struct {{
    double wrench_reference;  /* f_d + offset: the ~/wrench_reference along the axis (N) */
    double offset;            /* b_eff Omega of (17) after this tick (N) */
    int contact;              /* f_meas > contact_threshold */
}} {p}_command;

typedef struct {{
    {p}_params p;
    double offset;    /* q = b_eff Omega (N) */
    double err_prev;  /* f_d - f_meas stored at the last adaptation instant (N) */
    long phase;       /* ticks since the last adaptation instant, 0 .. N - 1 */
    unsigned long ticks;
    int ready;
}} {p}_state;
"""

_OFFSET_PROTOS = """\
void {p}_default_params({p}_params *p);
int {p}_init({p}_state *s, const {p}_params *p);
int {p}_reset({p}_state *s);
int {p}_step({p}_state *s, double f_meas, double f_d, {p}_command *out);
"""


def _offset(law, cert: Certificate, thr: float, p: str) -> tuple[str, str, str]:
    title = (f"{p}.h: the adaptive law (17) of Jung, Hsia & Bonitz (2004) as the wrench "
             f"reference of ros2_controllers' admittance_controller, on its selected axis: "
             f"~/wrench_reference = f_d + b_eff Omega, the rest of the loop the stock "
             f"controller with the parameters of the YAML exported with it.  Sign: f_meas "
             f"is the pressing force (the sensor's wrench along the axis is -f_meas).  "
             f"Generated: do not edit; regenerate with fti_analysis.export.ros2_admittance "
             f"or `fti-analysis export`.")  # fmt: skip
    if law.update == "literal":
        adapt = (
            "        /* (17), literal, times b_eff: q(t) = q(t - lambda) + eta e(t - lambda) */\n"
            "        if (s->p.eta > 0.0 && contact) {\n"
            "            s->offset = s->offset + s->p.eta * s->err_prev;\n"
            "        }\n"
            "        s->err_prev = f_d - f_meas;\n"
        )
    else:
        adapt = (
            "        /* (17), immediate, times b_eff: q <- q + eta (f_d - f_meas) */\n"
            "        if (s->p.eta > 0.0 && contact) {\n"
            "            s->offset = s->offset + s->p.eta * (f_d - f_meas);\n"
            "        }\n"
        )
    result = (
        "    out->wrench_reference = f_d + s->offset;\n"
        "    out->offset = s->offset;\n"
        "    out->contact = contact;\n"
    )
    return _files(cert, p, title=title, held="the offset",
                  own=[("b_eff", "B_EFF", law.b_eff)], state="offset", update=law.update,
                  N=law.N, eta=law.eta, thr=thr, types=_OFFSET_TYPES.format(p=p),
                  protos=_OFFSET_PROTOS.format(p=p), inputs=(), locals_="    int contact;\n",
                  adapt=adapt, result=result)  # fmt: skip
