"""One folder with everything to deploy: the C law, the ros2_control files, a README.

:func:`export_bundle` designs (or takes) the rate of (17), computes every file in
memory, and only then writes them: into a fresh temporary folder beside ``out``,
renamed into place at the end, so an error leaves nothing half-written and an
existing folder is replaced only with ``force``.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from .._validation import as_count, nonnegative_float, positive_float
from ..stability import ZETA_OSCILLATORY
from ._c import CFLAGS, ERRORS, CCode, c_controller
from ._ros2 import Ros2Admittance, ros2_admittance

__all__ = ["Bundle", "export_bundle", "design_bundle"]


@dataclass(frozen=True)
class Bundle:
    """What :func:`export_bundle` writes.

    Attributes
    ----------
    c : CCode
        The paper's law (17)/(41) as C (``fti_jung.h``, ``fti_jung.c``).
    ros2 : Ros2Admittance or None
        The admittance controller's YAML and its C offset (None without it).
    readme : str
        The folder's README.md.
    eta_designed : bool
        Whether η was designed (else given).
    files : dict
        File name -> text: everything the folder holds.
    """

    c: CCode
    ros2: Ros2Admittance | None
    readme: str
    eta_designed: bool = False
    files: dict = field(default_factory=dict)


def design_bundle(
    m: float,
    b: float,
    T: float,
    ke_min: float,
    ke_max: float,
    *,
    lam: float | None = None,
    update: str = "literal",
    eta: float | None = None,
    zeta_min: float = ZETA_OSCILLATORY,
    sensor_cutoff: float | None = None,
    sensor_delay: int = 0,
    contact_threshold: float = 1.0,
    ros2: bool = True,
    axis: int = 2,
) -> Bundle:
    """Every file of the export, in memory (nothing written); :func:`export_bundle` writes it.

    Parameters
    ----------
    m, b : float
        The target impedance of (41) along the force axis: inertia (kg), damping
        (N s/m).
    T : float
        The controller period (s).
    ke_min, ke_max : float
        The stiffness range to certify (N/m).
    lam : float, optional
        The adaptation period λ of (17), a whole multiple of T; default T.
    update : {"literal", "immediate"}
        The timing of (17).
    eta : float, optional
        The rate of (17); default designed
        (:meth:`~fti_analysis.design.LawLoop.design` with ``zeta_min``, for each of the
        two loops: the law, and the admittance controller with the offset).
    zeta_min : float, optional
        The least damping ratio of every pole over the range for a designed η (default
        :data:`~fti_analysis.stability.ZETA_OSCILLATORY`, 0.2, the package's threshold
        of "oscillatory"; 0.3 before), 0 < zeta_min < 1.
    sensor_cutoff : float, optional
        The force sensor's low-pass cut-off (Hz); default none.
    sensor_delay : int, optional
        The force reading's delay (ticks); default 0.
    contact_threshold : float, optional
        Contact while the measured pressing force exceeds it (N); default 1.
    ros2 : bool, optional
        Also the ros2_control files (default True).
    axis : int, optional
        The admittance controller's force axis 0..5 (default 2, z).

    Returns
    -------
    Bundle

    Raises
    ------
    ValueError
        For a bad argument (named), an infeasible design, or an ``eta`` not below its
        certified bound.
    """
    from ..controller.laws import JungLaw
    from ..design import LawLoop, Sensor

    m, b, T = positive_float("m", m), positive_float("b", b), positive_float("T", T)
    if not isinstance(ros2, bool):
        raise TypeError(f"ros2 must be True or False, got {ros2!r}")
    if isinstance(axis, bool):
        raise TypeError(f"axis must be an integer 0..5, got {axis!r}")
    if as_count("axis", axis, minimum=0) > 5:
        raise ValueError(f"axis must be 0..5 (x, y, z, rx, ry, rz), got {axis!r}")
    if sensor_cutoff is not None:
        positive_float("sensor_cutoff", sensor_cutoff)
    thr = nonnegative_float("contact_threshold", contact_threshold)
    zeta_min = positive_float("zeta_min", zeta_min)
    if zeta_min >= 1.0:
        raise ValueError(f"zeta_min must be below 1, got {zeta_min!r}")
    sensor = Sensor(sensor_cutoff, as_count("sensor_delay", sensor_delay, minimum=0))
    law = JungLaw(m, b, 0.0, T, lam, update)
    designed = eta is None
    if designed:
        d = LawLoop(law, sensor).design(ke_min, ke_max, zeta_min)
        if not d.feasible:
            raise ValueError(
                f"no eta of (17) keeps zeta_min={zeta_min!r} over ke = {ke_min:g} .. "
                f"{ke_max:g} N/m with this sensor and rate: {d.reason} (pass eta, or a "
                "smaller zeta_min)"
            )
        eta = d.gain
    code = c_controller(LawLoop(law.with_gain(eta), sensor), ke_min, ke_max,
                        contact_threshold=thr)  # fmt: skip
    r2 = None
    if ros2:
        r2 = ros2_admittance(m, b, T, ke_min, ke_max, eta=None if designed else eta, lam=lam,
                             update=update, zeta_min=zeta_min, sensor_cutoff=sensor_cutoff,
                             sensor_delay=sensor_delay, axis=axis,
                             contact_threshold=thr)  # fmt: skip
    readme = _readme(code, r2, designed, zeta_min)
    files = {**code.files, **({} if r2 is None else r2.files), "README.md": readme}
    return Bundle(code, r2, readme, designed, files)


def export_bundle(out: str | os.PathLike, *, force: bool = False, **kwargs) -> Bundle:
    """Design and write the deployable files into the folder ``out``.

    Writes ``fti_jung.h``/``fti_jung.c`` (the law (17)/(41),
    :func:`~fti_analysis.export.c_controller`), with ``ros2``
    ``admittance_controller.yaml`` and ``fti_offset.h``/``fti_offset.c``
    (:func:`~fti_analysis.export.ros2_admittance`), and ``README.md`` with both
    certificates and how to use the files.

    Parameters
    ----------
    out : str or os.PathLike
        The folder to create.  An existing one is an error unless ``force``.
    force : bool
        Replace an existing ``out`` (only after every file is computed).
    **kwargs
        :func:`design_bundle`'s: ``m``, ``b``, ``T``, ``ke_min``, ``ke_max`` and the
        options ``lam``, ``update``, ``eta`` (default designed with ``zeta_min``),
        ``sensor_cutoff``, ``sensor_delay``, ``contact_threshold``, ``ros2``, ``axis``.

    Returns
    -------
    Bundle

    Raises
    ------
    FileExistsError
        If ``out`` exists and ``force`` is false (checked before any work).
    ValueError
        As :func:`design_bundle`, or for an ``out`` that cannot be created (under a file,
        in a folder not writable); nothing is written then.
    TypeError
        For an ``out`` that is not a path, a ``force`` that is not a bool.
    """
    if not isinstance(out, (str, os.PathLike)):
        raise TypeError(f"out must be a path, got {out!r}")
    if not isinstance(force, bool):
        raise TypeError(f"force must be True or False, got {force!r}")
    dest = Path(out)
    if dest.exists() and not force:
        raise FileExistsError(f"out exists: {str(dest)!r} (pass force=True, --force, to "
                              "replace it)")  # fmt: skip
    if dest.exists() and not dest.is_dir():
        raise ValueError(f"out exists and is not a folder: {str(dest)!r}")
    base = dest.resolve().parent
    while not base.exists() and base.parent != base:
        base = base.parent
    if not base.is_dir() or not os.access(base, os.W_OK | os.X_OK):
        raise ValueError(
            f"out: cannot create the folder {str(dest)!r}: {str(base)!r} is "
            + ("not a folder" if not base.is_dir() else "not writable")
        )
    bundle = design_bundle(**kwargs)
    parent = dest.resolve().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{dest.name}.tmp-", dir=parent))
    except OSError as exc:
        raise ValueError(f"out: cannot create the folder {str(dest)!r} ({exc.strerror})") from None
    try:
        for name, text in bundle.files.items():
            (tmp / name).write_text(text, encoding="utf-8")
        if dest.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{dest.name}.old-", dir=parent))
            os.replace(dest, old / dest.name)
            os.replace(tmp, dest)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, dest)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return bundle


def _readme(code: CCode, r2: Ros2Admittance | None, designed: bool, zeta_min: float) -> str:
    c = code.certificate
    how = (f"designed: of the rates below the certified bound that keep every pole's damping "
           f"ratio >= {zeta_min:g} over the range, the one with the fastest worst-case decay"
           if designed else "given")  # fmt: skip
    flags = " ".join(CFLAGS)
    codes = ", ".join(f"{v} {k}" for k, v in ERRORS.items())
    parts = [
        "# Force-tracking control: the deployable files",
        "",
        f"Generated by fti-analysis {c.version} from the law it analysed: Jung, Hsia & "
        "Bonitz (2004), the impedance (41) with K = 0 in contact and the adaptive law (17) "
        f"on one force axis.  eta = {c.gain:.6g} ({how}).",
        "",
        "## fti_jung.h, fti_jung.c: the law in C99",
        "",
        "Plain C99, `<math.h>` only, no allocation, no globals.  Build it with the flags it "
        f"was checked with: `gcc {flags} -c fti_jung.c` (keep `-ffp-contract=off`: a fused "
        "multiply-add changes the last bits).",
        "",
        "```c",
        '#include "fti_jung.h"',
        "fti_jung_params p;",
        "fti_jung_state s;",
        "fti_jung_command cmd;",
        "fti_jung_default_params(&p);          /* the certified values */",
        "if (fti_jung_init(&s, &p) != FTI_JUNG_OK) { /* outside the certificate */ }",
        "/* every tick T, along the force axis (x into the wall): */",
        "fti_jung_step(&s, f_meas, f_d, x, xd, &cmd);",
        "/* cmd.acc: the acceleration command (an impedance/TDC inner loop realises it);",
        "   cmd.vel, cmd.pos: the analysed plant's velocity and position at the tick's",
        "   end, for a velocity or position interface (admittance control) */",
        "```",
        "",
        f"Return codes: {codes}.  `init` refuses a period, adaptation period, m or b other "
        "than the certified ones and an eta outside [0, eta*); `step` refuses a "
        "non-finite input and leaves the state unchanged.",
        "",
        "Certificate:",
        "",
        "```",
        *c.lines(),
        "```",
    ]
    if r2 is not None:
        rc = r2.certificate
        parts += [
            "",
            "## admittance_controller.yaml, fti_offset.h, fti_offset.c: ros2_control",
            "",
            "The stock `admittance_controller` of ros2_controllers with the parameters of the "
            "YAML (its robot-specific names are placeholders: set them for your robot), and "
            "the adaptive law (17) it lacks, as C: every tick, "
            "`fti_offset_step(&s, f_meas, f_d, &cmd)` and publish `cmd.wrench_reference` "
            "(f_d + b_eff Omega, along the force axis) on the controller's "
            "`~/wrench_reference` topic (ros2_controllers >= 4.18).  The controller's "
            "stiffness S > 0 gives its damping D = damping_ratio 2 sqrt(M S) = b (with S = 0 "
            "it would be 0); (17) removes the steady error S f_d/(S + ke) that S costs.  "
            "The certificate is for that combination: the stock law with these parameters "
            "plus the offset.",
            "",
            "Certificate:",
            "",
            "```",
            *rc.lines(),
            "```",
        ]
    return "\n".join(parts) + "\n"
