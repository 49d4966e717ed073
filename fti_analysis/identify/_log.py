"""ContactLog: time, pressing force and tool position along the force axis, from a user's log.

The input side of contact identification: :class:`ContactLog` holds the samples
(``t``, ``f``, ``x`` and, where logged, ``xd``, ``x_cmd`` and ``u``) checked once, and reads
them from NumPy arrays (:meth:`ContactLog.from_arrays`), a CSV file
(:meth:`ContactLog.from_csv`), a pandas DataFrame (:meth:`ContactLog.from_dataframe`)
or a ROS 2 bag (:meth:`ContactLog.from_bag`: ``geometry_msgs/msg/WrenchStamped`` with
a ``geometry_msgs/msg/PoseStamped`` topic, or with ``sensor_msgs/msg/JointState``
through a robot model's forward kinematics).  :func:`write_bag` writes a log as such a
bag (the validation's path: simulate, write a bag, identify).

Conventions
-----------
* The *axis* is the pressing direction, pointing into the wall.  ``x`` is the tool's
  position along it (m, growing as the tool goes into the wall), ``f`` the pressing
  force along it (N, > 0 while pressing; the paper's f_e).  ``u``, where logged, is the
  actuation force along it (N, > 0 pushing into the wall): the controller's force
  command, or the joint efforts projected by the user; with it the robot's effective
  mass along the axis is identifiable (``effective_mass``).
* A force/torque sensor publishes the wrench the environment exerts on it: while the
  tool presses, the wall pushes back out of the wall, so the reading's component along
  the axis is negative.  :meth:`ContactLog.from_bag` therefore takes
  ``f = sign * (force . axis)`` with ``sign = -1`` by default; pass ``sign = +1`` for a
  topic that carries the force the tool exerts on the wall (as the simulator's
  :attr:`~fti_analysis.sim.SimulationResult.f` does).
* Bag times are the message header stamps, ``sec + nanosec * 1e-9`` computed from the
  integer nanosecond count; the position (and command) streams are interpolated
  linearly onto the wrench stamps, and the wrench samples outside the position
  stream's span are dropped (the log's :attr:`~ContactLog.source` says how many).

The pure-Python ``rosbags`` package reads and writes the bags (no ROS install); it and
pandas are optional (the ``identify`` extra) and imported only when used.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import _as_real_array

__all__ = ["ContactLog", "write_bag", "MIN_SAMPLES", "COLUMNS"]

#: The fewest samples a log may hold (a central difference needs three; fewer than a
#: handful cannot carry a contact transient).
MIN_SAMPLES = 5

#: The columns of a log, in order: the required ``t``, ``f``, ``x``, then the optional
#: ``xd``, ``x_cmd`` and ``u``.
COLUMNS: tuple[str, ...] = ("t", "f", "x", "xd", "x_cmd", "u")
_REQUIRED = ("t", "f", "x")

_WRENCH = "geometry_msgs/msg/WrenchStamped"
_POSE = "geometry_msgs/msg/PoseStamped"
_JOINTS = "sensor_msgs/msg/JointState"
_NS = 1_000_000_000


# --- checks -------------------------------------------------------------------------
def _first_bad(arr: np.ndarray) -> int | None:
    """Index of the first non-finite entry of ``arr``, or None."""
    bad = ~np.isfinite(arr)
    return int(np.argmax(bad)) if bad.any() else None


def _column(name: str, value: ArrayLike) -> np.ndarray:
    """``value`` as a read-only 1-D float array, or an error naming the column."""
    label = f"column {name!r}"
    try:
        arr = _as_real_array(label, value)
    except ValueError:  # NaN or infinity (or an int past the float range): find where
        try:
            arr = np.array(value, dtype=float)
        except OverflowError as exc:
            raise ValueError(f"{label} holds a number beyond the float range") from exc
    arr = np.array(arr, dtype=float)  # an own copy, made read-only below
    if arr.ndim != 1:
        raise ValueError(f"{label} must be 1-D (one value per sample), got shape {arr.shape}")
    i = _first_bad(arr)
    if i is not None:
        count = int(np.count_nonzero(~np.isfinite(arr)))
        raise ValueError(
            f"{label} is not finite at index {i} ({arr[i]}); {count} NaN or infinite "
            f"value(s) in all: drop or fill them before building the log"
        )
    arr.flags.writeable = False
    return arr


def _path(value: object) -> Path:
    """``value`` as a Path: a str or an os.PathLike, or a TypeError naming ``path``."""
    if isinstance(value, str | os.PathLike):
        return Path(value)
    raise TypeError(
        f"path must be a file path (a str or an os.PathLike), got {type(value).__name__}: {value!r}"
    )


def _unit_sign(name: str, value: object) -> float:
    """``value`` as +1.0 or -1.0, or an error naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"{name} must be +1 or -1, got {value!r}")
    if value not in (1, -1):
        raise ValueError(f"{name} must be +1 or -1, got {value!r}")
    return float(value)


def _unit(name: str, value: object) -> np.ndarray:
    """An axis, given as an index 0..2 or a 3-vector, as a unit 3-vector."""
    if isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_):
        if not 0 <= value <= 2:
            raise ValueError(f"{name} must be an index 0..2 (x, y, z) or a 3-vector, got {value!r}")
        out = np.zeros(3)
        out[int(value)] = 1.0
        return out
    arr = _as_real_array(name, value)
    if arr.shape != (3,):
        raise ValueError(f"{name} must be an index 0..2 or a 3-vector, got {value!r}")
    norm = float(np.linalg.norm(arr))
    if not norm > 0.0 or not np.isfinite(norm):
        raise ValueError(f"{name} must be a nonzero 3-vector, got {value!r}")
    return arr / norm


def _topic(name: str, value: object) -> str:
    if not isinstance(value, str) or not value:
        raise TypeError(f"{name} must be a topic name (a non-empty string), got {value!r}")
    return value


def _mapping(columns: object) -> dict[str, str]:
    """The column map ``{log column: table column}``, checked."""
    if columns is None:
        return {}
    if not isinstance(columns, Mapping):
        raise TypeError(
            f"columns must be a mapping such as {{'t': 'time', 'f': 'force_z'}}, got {columns!r}"
        )
    out: dict[str, str] = {}
    for key, value in columns.items():
        if key not in COLUMNS:
            raise ValueError(
                f"columns has the unknown key {key!r}; the keys are {', '.join(COLUMNS)}"
            )
        if not isinstance(value, str):
            raise TypeError(f"columns[{key!r}] must be a column name (str), got {value!r}")
        out[key] = value
    return out


def _resolve(available: Sequence[str], columns: object, where: str) -> dict[str, str]:
    """The table column of each log column present: ``{log column: table column}``."""
    mapping = _mapping(columns)
    out: dict[str, str] = {}
    for key in COLUMNS:
        name = mapping.get(key, key)
        if name in available:
            out[key] = name
        elif key in _REQUIRED or key in mapping:
            looked = f"column {key!r}" + (f" (mapped to {name!r})" if name != key else "")
            listed = ", ".join(repr(c) for c in available) or "none"
            raise ValueError(
                f"{looked} is not in {where}; its columns are: {listed} "
                f"(map them with columns={{'t': ..., 'f': ..., 'x': ...}})"
            )
    return out


def _signed(values: dict[str, np.ndarray], axis_sign: float, sign: float) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, arr in values.items():
        factor = 1.0 if key == "t" else axis_sign * sign if key == "f" else axis_sign
        out[key] = arr if factor == 1.0 else factor * arr
    return out


# --- the log ------------------------------------------------------------------------
@dataclass(frozen=True, eq=False, repr=False)
class ContactLog:
    """A log of one contact: time, pressing force and tool position along the axis.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times (s), strictly increasing.
    f : array_like, shape (N,)
        The measured pressing force along the axis (N), > 0 while pressing (the
        paper's f_e as the sensor gave it).
    x : array_like, shape (N,)
        The tool's position along the axis (m), growing into the wall.
    xd : array_like, shape (N,), optional
        The tool's velocity along the axis (m/s) where it was logged; without it
        :meth:`velocity` estimates it from ``x``.
    x_cmd : array_like, shape (N,), optional
        The commanded position along the axis (m) where it was logged.
    source : str, optional
        Where the samples came from (a file, a bag and its topics); default
        ``"arrays"``.
    u : array_like, shape (N,), optional
        The actuation force along the axis (N, > 0 pushing into the wall) where it was
        logged: the controller's force command, or the joint efforts projected onto
        the axis by the user.  It is the last field so that the positional order of
        the others (``source`` sixth) stays as it was.  Not read from or written to a
        ROS 2 bag.

    Attributes
    ----------
    t, f, x : numpy.ndarray
        Read-only float copies.
    xd, x_cmd, u : numpy.ndarray or None
        Read-only float copies, or None where not logged.
    source : str

    Raises
    ------
    ValueError
        A column that is not 1-D, columns of different lengths, fewer than
        :data:`MIN_SAMPLES` samples, a NaN or infinity (naming the column and the
        first bad index), or a time that does not increase (naming the first index).
    TypeError
        A column that is not numbers, or a ``source`` that is not a string.

    Notes
    -----
    The log holds what was measured; whether it holds a contact at all is for the
    identification to judge.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(6) * 0.001
    >>> log = ContactLog(t, f=[0, 0, 1, 2, 3, 4], x=[0, 1e-4, 2e-4, 3e-4, 4e-4, 5e-4])
    >>> len(log), log.dt, log.xd is None
    (6, 0.001, True)
    >>> log.velocity().round(6)          # the derivative of the cubic spline through x
    array([0.1, 0.1, 0.1, 0.1, 0.1, 0.1])
    >>> ContactLog(t[::-1], f=np.zeros(6), x=np.zeros(6))
    Traceback (most recent call last):
        ...
    ValueError: t must be strictly increasing: t[1] = 0.004 does not follow t[0] = 0.005
    """

    t: np.ndarray
    f: np.ndarray
    x: np.ndarray
    xd: np.ndarray | None = None
    x_cmd: np.ndarray | None = None
    source: str = "arrays"
    u: np.ndarray | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.source, str):
            raise TypeError(f"source must be a string, got {self.source!r}")
        cols: dict[str, np.ndarray] = {}
        for name in COLUMNS:
            value = getattr(self, name)
            if value is None:
                if name in _REQUIRED:
                    raise TypeError(f"column {name!r} is required, got None")
                continue
            cols[name] = _column(name, value)
        n = cols["t"].size
        for name, arr in cols.items():
            if arr.size != n:
                raise ValueError(
                    f"column {name!r} has {arr.size} samples but t has {n}: every column "
                    f"needs one value per time"
                )
        if n < MIN_SAMPLES:
            raise ValueError(f"a contact log needs at least {MIN_SAMPLES} samples, got {n}")
        t = cols["t"]
        bad = np.diff(t) <= 0.0
        if bad.any():
            i = int(np.argmax(bad)) + 1
            raise ValueError(
                f"t must be strictly increasing: t[{i}] = {float(t[i])!r} does not follow "
                f"t[{i - 1}] = {float(t[i - 1])!r}"
            )
        for name, arr in cols.items():
            object.__setattr__(self, name, arr)

    def __len__(self) -> int:
        return int(self.t.size)

    def __repr__(self) -> str:
        names = ", ".join(self.columns)
        return (
            f"ContactLog(samples={len(self)}, t={self.t[0]:g}..{self.t[-1]:g} s, "
            f"dt={self.dt:g} s, columns=({names}), source={self.source!r})"
        )

    @property
    def columns(self) -> tuple[str, ...]:
        """The logged columns, in the order of :data:`COLUMNS`."""
        return tuple(c for c in COLUMNS if getattr(self, c) is not None)

    @property
    def dt(self) -> float:
        """The median sample period (s): robust to a few dropped or late samples."""
        return float(np.median(np.diff(self.t)))

    def velocity(self) -> np.ndarray:
        """The velocity along the axis (m/s): the logged ``xd``, else an estimate.

        Returns
        -------
        numpy.ndarray, shape (N,)
            ``xd`` where it was logged; otherwise the derivative of the cubic spline
            through ``x`` over ``t`` (:class:`scipy.interpolate.CubicSpline`,
            not-a-knot ends), fourth-order accurate at the samples of a uniform log:
            motion at ω rad/s sampled every Δt is off by about (ωΔt)⁴/180 where
            central differences are off by (ωΔt)²/6 (17 % at six samples a period,
            the ringing of a stiff wall at 200 Hz, where the spline is off by 0.8 %).
            The estimate differentiates the position's noise too: filter it, or log
            ``xd``, where that matters.

        Notes
        -----
        Choice: the spline, not central differences.  On the validation's 2e5-N/m
        wall at 200 Hz (``fti_analysis.paper.identification``, "kv-hard", 100
        seeds) the 95 % intervals of k_e and the cut-off covered the truth on 73 and
        60 seeds through central differences, and the wall read as Hunt–Crossley on
        11; through the spline on 89 and 86, and on 2.
        """
        if self.xd is not None:
            return np.array(self.xd)
        from scipy.interpolate import CubicSpline

        return CubicSpline(self.t, self.x)(self.t, 1)

    def slice(self, t0: float | None = None, t1: float | None = None) -> ContactLog:
        """The samples with ``t0 <= t <= t1``, as a new log.

        Parameters
        ----------
        t0, t1 : float, optional
            The window (s); default the log's first and last time.

        Returns
        -------
        ContactLog
            Its ``source`` names the window.

        Raises
        ------
        ValueError
            ``t0 > t1``, or a window holding fewer than :data:`MIN_SAMPLES` samples.

        Examples
        --------
        >>> log = ContactLog.from_arrays(np.arange(10) * 0.1, np.ones(10), np.zeros(10))
        >>> log.slice(0.25, 0.75).t
        array([0.3, 0.4, 0.5, 0.6, 0.7])
        """
        lo = float(self.t[0]) if t0 is None else _finite_scalar("t0", t0)
        hi = float(self.t[-1]) if t1 is None else _finite_scalar("t1", t1)
        if lo > hi:
            raise ValueError(f"t0 must not exceed t1, got t0={t0!r} and t1={t1!r}")
        keep = (self.t >= lo) & (self.t <= hi)
        k = int(np.count_nonzero(keep))
        if k < MIN_SAMPLES:
            raise ValueError(
                f"the window [{lo:g}, {hi:g}] s holds {k} of the log's {len(self)} samples "
                f"(t = {self.t[0]:g} .. {self.t[-1]:g} s); a log needs at least {MIN_SAMPLES}"
            )
        cols = {c: getattr(self, c)[keep] for c in self.columns}
        return ContactLog(**cols, source=f"{self.source} [{lo:g}, {hi:g}] s")

    def to_dict(self) -> dict[str, np.ndarray]:
        """The logged columns as ``{name: array}`` (those of :attr:`columns`, read-only)."""
        return {c: getattr(self, c) for c in self.columns}

    def to_csv(self, path: str | Path, *, digits: int = 17) -> Path:
        """Write the log as a CSV file that :meth:`from_csv` reads back.

        Parameters
        ----------
        path : str or pathlib.Path
            The file to write (overwritten).
        digits : int, optional
            Significant digits per value (``%.{digits}g``); the default 17 writes every
            float64 so that it reads back exactly.

        Returns
        -------
        pathlib.Path
            ``path``.
        """
        if isinstance(digits, bool) or not isinstance(digits, int | np.integer):
            raise TypeError(f"digits must be an integer 1..17, got {digits!r}")
        if not 1 <= digits <= 17:
            raise ValueError(f"digits must be 1..17, got {digits!r}")
        path = Path(path)
        data = np.column_stack([getattr(self, c) for c in self.columns])
        np.savetxt(
            path,
            data,
            fmt=f"%.{int(digits)}g",
            delimiter=",",
            header=",".join(self.columns),
            comments="",
        )
        return path

    def to_pandas(self):
        """The log as a ``pandas.DataFrame`` indexed by ``t`` (the other columns).

        Returns
        -------
        pandas.DataFrame
            :meth:`from_dataframe` reads it back.

        Raises
        ------
        ImportError
            If pandas is not installed (:meth:`to_dict` gives the same columns).
        """
        pd = _pandas("ContactLog.to_pandas", "to_dict() gives the same columns as numpy arrays")
        d = self.to_dict()
        t = d.pop("t")
        return pd.DataFrame(d, index=pd.Index(t, name="t"))

    # --- readers --------------------------------------------------------------------
    @classmethod
    def from_arrays(
        cls,
        t: ArrayLike,
        f: ArrayLike,
        x: ArrayLike,
        xd: ArrayLike | None = None,
        x_cmd: ArrayLike | None = None,
        u: ArrayLike | None = None,
        *,
        source: str = "arrays",
    ) -> ContactLog:
        """A log from NumPy arrays (or sequences) already in the log's conventions.

        Parameters
        ----------
        t, f, x : array_like, shape (N,)
            Times (s, strictly increasing), pressing force (N, > 0 pressing) and
            position along the axis (m, into the wall).
        xd, x_cmd : array_like, shape (N,), optional
            Velocity (m/s) and commanded position (m) along the axis, where logged.
        u : array_like, shape (N,), optional
            The actuation force along the axis (N, > 0 into the wall), where logged.
        source : str, optional
            Where they came from; default ``"arrays"``.

        Returns
        -------
        ContactLog

        Examples
        --------
        >>> log = ContactLog.from_arrays([0, 1, 2, 3, 4], [0, 0, 1, 2, 2], [0, 1, 2, 3, 3])
        >>> log.columns, log.f.dtype
        (('t', 'f', 'x'), dtype('float64'))
        """
        return cls(t, f, x, xd=xd, x_cmd=x_cmd, source=source, u=u)

    @classmethod
    def from_csv(
        cls,
        path: str | Path,
        columns: Mapping[str, str] | None = None,
        *,
        axis_sign: float = 1.0,
        sign: float = 1.0,
        delimiter: str = ",",
    ) -> ContactLog:
        """A log from a CSV file with a header row (no pandas needed).

        Parameters
        ----------
        path : str or pathlib.Path
            The file.  Lines beginning with ``#`` before the header and blank lines are
            skipped; an empty cell reads as NaN (and is refused, naming its line).
        columns : mapping, optional
            The file's column for each log column, e.g. ``{"t": "time", "f":
            "force_z", "x": "z"}``; a log column not mapped is looked up under its own
            name (``t``, ``f``, ``x``, and ``xd``, ``x_cmd`` and ``u`` where present).
        axis_sign : {1, -1}, optional
            -1 when the file's axis points out of the wall (e.g. z up while pressing
            down): every column but ``t`` is negated.  Default 1.
        sign : {1, -1}, optional
            A further factor on the measured force ``f`` only: -1 when the file's force
            is the sensor's reaction (negative while pressing along the file's axis).
            Default 1: the file's force is the pressing force.  The actuation force
            ``u`` is not a sensor reading and takes ``axis_sign`` alone.
        delimiter : str, optional
            The field separator; default ``","``.

        Returns
        -------
        ContactLog
            ``f = sign * axis_sign * f_file``, ``x = axis_sign * x_file`` (likewise
            ``xd``, ``x_cmd`` and ``u``).

        Raises
        ------
        ValueError
            A missing column (named, with the file's columns listed), a row with the
            wrong number of fields, a cell that is not a number, a NaN or infinity
            (naming the column and line), a file that is not text (binary), and what
            :class:`ContactLog` refuses.
        TypeError
            A ``path`` that is not a str or an os.PathLike.

        Examples
        --------
        >>> import pathlib, tempfile
        >>> with tempfile.TemporaryDirectory() as tmp:
        ...     p = pathlib.Path(tmp) / "log.csv"
        ...     _ = p.write_text("time,fz,z\\n0,-1,-1\\n1,-2,-2\\n2,-3,-3\\n3,-4,-4\\n4,-4,-4\\n")
        ...     log = ContactLog.from_csv(p, {"t": "time", "f": "fz", "x": "z"}, axis_sign=-1)
        >>> log.f, log.x
        (array([1., 2., 3., 4., 4.]), array([1., 2., 3., 4., 4.]))
        """
        path = _path(path)
        axis_sign = _unit_sign("axis_sign", axis_sign)
        sign = _unit_sign("sign", sign)
        if not isinstance(delimiter, str) or len(delimiter) != 1:
            raise TypeError(f"delimiter must be a single character, got {delimiter!r}")
        with path.open(newline="") as fh:
            try:
                rows = [
                    (i + 1, row)
                    for i, row in enumerate(csv.reader(fh, delimiter=delimiter))
                    if row and any(cell.strip() for cell in row)
                ]
            except UnicodeDecodeError as exc:  # a binary file
                raise ValueError(
                    f"{path} is not a text CSV file: byte {exc.start} "
                    f"({exc.object[exc.start : exc.start + 1]!r}) is not {exc.encoding} text"
                ) from None
            except csv.Error as exc:
                raise ValueError(f"{path} is not a readable CSV file: {exc}") from None
        while rows and rows[0][1][0].lstrip().startswith("#"):
            rows.pop(0)
        if not rows:
            raise ValueError(f"{path} has no header row (and no data)")
        header = [c.strip() for c in rows[0][1]]
        used = _resolve(header, columns, str(path))
        for key, name in used.items():
            if header.count(name) > 1:
                raise ValueError(f"{path} has the column {name!r} (for {key!r}) more than once")
        index = {key: header.index(name) for key, name in used.items()}
        data = rows[1:]
        values = {key: np.empty(len(data)) for key in used}
        for j, (line, row) in enumerate(data):
            if len(row) != len(header):
                raise ValueError(
                    f"{path}, line {line}: {len(row)} fields, but the header has {len(header)}"
                )
            for key, k in index.items():
                cell = row[k].strip()
                try:
                    values[key][j] = float(cell) if cell else np.nan
                except ValueError:
                    raise ValueError(
                        f"{path}, line {line}, column {used[key]!r}: {cell!r} is not a number"
                    ) from None
        for key, arr in values.items():
            j = _first_bad(arr)
            if j is not None:
                raise ValueError(
                    f"{path}, line {data[j][0]}: column {used[key]!r} (for {key!r}) is "
                    f"{'empty' if not data[j][1][index[key]].strip() else arr[j]}; a log "
                    f"holds no NaN or infinity"
                )
        return cls(**_signed(values, axis_sign, sign), source=f"CSV {path}")

    @classmethod
    def from_dataframe(
        cls,
        df: Any,
        columns: Mapping[str, str] | None = None,
        *,
        axis_sign: float = 1.0,
        sign: float = 1.0,
    ) -> ContactLog:
        """A log from a pandas DataFrame (pandas imported only here).

        Parameters
        ----------
        df : pandas.DataFrame
            One row per sample.  The time may be a column or the index (by its name,
            as :meth:`to_pandas` writes it).
        columns : mapping, optional
            The frame's column for each log column, as for :meth:`from_csv`.
        axis_sign, sign : {1, -1}, optional
            As for :meth:`from_csv`.

        Returns
        -------
        ContactLog

        Raises
        ------
        ImportError
            If pandas is not installed.
        TypeError
            ``df`` not a DataFrame, or a used column that is not numeric.
        ValueError
            A missing column (named, with the frame's columns listed), and what
            :class:`ContactLog` refuses (a missing value is a NaN).
        """
        pd = _pandas("ContactLog.from_dataframe", "ContactLog.from_arrays takes numpy arrays")
        if not isinstance(df, pd.DataFrame):
            raise TypeError(f"df must be a pandas DataFrame, got {type(df).__name__}")
        axis_sign = _unit_sign("axis_sign", axis_sign)
        sign = _unit_sign("sign", sign)
        labels = {str(c): c for c in df.columns}
        available = list(labels)
        index_name = None if df.index.name is None else str(df.index.name)
        if index_name is not None and index_name not in labels:
            available.append(index_name)
        used = _resolve(available, columns, "the DataFrame")
        values: dict[str, np.ndarray] = {}
        for key, name in used.items():
            if name in labels:
                series = df[labels[name]]
                if isinstance(series, pd.DataFrame):
                    raise ValueError(f"the DataFrame has the column {name!r} more than once")
            else:
                series = df.index.to_series()
            if pd.api.types.is_bool_dtype(series) or not pd.api.types.is_numeric_dtype(series):
                raise TypeError(
                    f"column {name!r} (for {key!r}) must be numeric, got dtype {series.dtype}"
                )
            values[key] = series.to_numpy(dtype=float, na_value=np.nan)
        return cls(**_signed(values, axis_sign, sign), source="DataFrame")

    @classmethod
    def from_bag(
        cls,
        path: str | Path,
        wrench_topic: str,
        *,
        pose_topic: str | None = None,
        joint_topic: str | None = None,
        robot: Any = None,
        joint_names: Sequence[str] | None = None,
        command_topic: str | None = None,
        axis: int | ArrayLike = (0.0, 0.0, 1.0),
        force_axis: int | ArrayLike | None = None,
        sign: float = -1.0,
        stamps: str = "header",
        zero_time: bool = False,
    ) -> ContactLog:
        """A log from a ROS 2 bag: a wrench topic and a pose or joint-state topic.

        Read with the pure-Python ``rosbags`` package (no ROS install); message types
        come from the bag's own definitions, else from ROS 2 Humble's.

        Parameters
        ----------
        path : str or pathlib.Path
            The bag (its directory).
        wrench_topic : str
            A ``geometry_msgs/msg/WrenchStamped`` topic: the force.
        pose_topic : str, optional
            A ``geometry_msgs/msg/PoseStamped`` topic: the tool position.  Give it or
            ``joint_topic``, not both.
        joint_topic : str, optional
            A ``sensor_msgs/msg/JointState`` topic, turned into the tool position by
            ``robot``.
        robot : object, optional
            With ``joint_topic`` (required then): anything with ``fkine(q)`` returning
            a 4x4 homogeneous transform (:meth:`fti_analysis.robot.SerialArm.fkine`)
            or an object with the position in ``.t`` (a spatialmath ``SE3``, as the
            Robotics Toolbox gives).
        joint_names : sequence of str, optional
            The bag's names of the robot's joints, base first.  Without it the joints
            are matched by the robot's names where every one is in the message (its
            ``joint_names`` attribute, else the names of its ``links``), else by order
            when the message has as many positions as the robot has joints.
        command_topic : str, optional
            A ``geometry_msgs/msg/PoseStamped`` topic of the commanded pose: gives
            ``x_cmd``.
        axis : int or array_like, shape (3,), optional
            The pressing direction (into the wall) in the position's frame: an index
            0..2 (+x, +y, +z) or a vector (normalised); default ``(0, 0, 1)``.
            ``x = position . axis``.
        force_axis : int or array_like, shape (3,), optional
            The pressing direction in the wrench's frame (a sensor frame that moves
            with the tool, say); default ``axis`` (the wrench in the position's
            frame).
        sign : {-1, 1}, optional
            ``f = sign * (force . force_axis)``.  Default -1: the sensor reads the
            reaction of the wall, which points out of it while the tool presses.
        stamps : {"header", "bag"}, optional
            The message times: the header stamps (default), or the times the bag
            recorded the messages (for publishers that leave the stamp empty).
        zero_time : bool, optional
            Count ``t`` from the first kept wrench sample (exactly, in integer
            nanoseconds) rather than from the stamps' epoch: wall-clock stamps near
            1.7e9 s keep only about 0.2 us in a float.  Default False.

        Returns
        -------
        ContactLog
            At the wrench stamps that lie within the position stream (and the command
            stream): ``x`` (and ``x_cmd``) interpolated linearly onto them, the wrench
            samples outside dropped; its ``source`` names the bag, the topics and how
            many were dropped.  ``xd`` is not read (:meth:`velocity` estimates it), nor
            ``u`` (no standard message carries it: add it through :meth:`from_arrays`,
            :meth:`from_csv` or :meth:`from_dataframe`).

        Raises
        ------
        ValueError
            A topic not in the bag (named, with the bag's topics and their types
            listed) or of another type, neither or both of ``pose_topic`` and
            ``joint_topic``, ``joint_topic`` without ``robot`` (or ``robot`` without
            it), stamps that do not increase (naming the topic and message), a NaN in
            a message, joints that match neither by name nor by count, streams that
            overlap in fewer than :data:`MIN_SAMPLES` wrench samples, a path that is
            not a bag.
        TypeError
            A ``path`` that is not a str or an os.PathLike.
        FileNotFoundError
            No bag at ``path``.
        ImportError
            If ``rosbags`` is not installed.

        Examples
        --------
        >>> import pathlib, tempfile
        >>> log = ContactLog.from_arrays(np.arange(5) * 0.01, [1, 2, 3, 4, 5], [0, 1, 2, 3, 4])
        >>> with tempfile.TemporaryDirectory() as tmp:
        ...     bag = write_bag(pathlib.Path(tmp) / "run", log)   # /ft_sensor/wrench, /tool_pose
        ...     back = ContactLog.from_bag(bag, "/ft_sensor/wrench", pose_topic="/tool_pose")
        >>> back.t, back.f
        (array([0.  , 0.01, 0.02, 0.03, 0.04]), array([1., 2., 3., 4., 5.]))
        """
        try:
            from rosbags.highlevel import AnyReader, AnyReaderError
            from rosbags.typesys import Stores, get_typestore
        except ImportError as exc:
            raise ImportError(
                "ContactLog.from_bag needs the rosbags package, which could not be imported "
                f"({exc}; pip install rosbags, or pip install 'fti-analysis[identify]')"
            ) from exc
        path = _path(path)
        wrench_topic = _topic("wrench_topic", wrench_topic)
        if (pose_topic is None) == (joint_topic is None):
            raise ValueError(
                "give the position as exactly one of pose_topic (PoseStamped) and joint_topic "
                f"(JointState with robot), got pose_topic={pose_topic!r} and "
                f"joint_topic={joint_topic!r}"
            )
        if joint_topic is not None and robot is None:
            raise ValueError(
                f"joint_topic={joint_topic!r} needs robot (an object with fkine(q)) to turn "
                "the joint positions into the tool position"
            )
        if robot is not None and joint_topic is None:
            raise ValueError("robot is used only with joint_topic; with pose_topic leave it out")
        if joint_names is not None and joint_topic is None:
            raise ValueError("joint_names is used only with joint_topic")
        if robot is not None and not callable(getattr(robot, "fkine", None)):
            raise TypeError(f"robot must have a method fkine(q), got {robot!r}")
        if command_topic is not None:
            command_topic = _topic("command_topic", command_topic)
        u = _unit("axis", axis)
        uf = u if force_axis is None else _unit("force_axis", force_axis)
        sign = _unit_sign("sign", sign)
        if stamps not in ("header", "bag"):
            raise ValueError(f"stamps must be 'header' or 'bag', got {stamps!r}")
        if not isinstance(zero_time, bool):
            raise TypeError(f"zero_time must be True or False, got {zero_time!r}")
        names = None if joint_names is None else _joint_names(joint_names, robot)
        if not path.exists():
            raise FileNotFoundError(f"no bag at {path}")
        try:
            reader = AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
            reader.open()
        except (AnyReaderError, FileNotFoundError) as exc:  # no metadata.yaml: not a bag
            raise ValueError(f"{path} is not a readable bag: {exc}") from exc
        try:
            bag = _Bag(reader, path, stamps)
            ns_w, force = bag.read("wrench_topic", wrench_topic, _WRENCH, _force)
            if pose_topic is not None:
                pose_topic = _topic("pose_topic", pose_topic)
                ns_p, pos = bag.read("pose_topic", pose_topic, _POSE, _pose_position)
                how = pose_topic
            else:
                joint_topic = _topic("joint_topic", joint_topic)
                kin = _Kinematics(robot, names, joint_topic)
                ns_p, pos = bag.read("joint_topic", joint_topic, _JOINTS, kin)
                how = f"{joint_topic} ({kin.how})"
            streams = [("x", ns_p, pos @ u)]
            if command_topic is not None:
                ns_c, cmd = bag.read("command_topic", command_topic, _POSE, _pose_position)
                streams.append(("x_cmd", ns_c, cmd @ u))
        finally:
            reader.close()
        f = sign * (force @ uf)
        keep = np.ones(ns_w.size, dtype=bool)
        for _, ns, _ in streams:
            keep &= (ns_w >= ns[0]) & (ns_w <= ns[-1])
        kept = int(np.count_nonzero(keep))
        spans = "; ".join(
            f"{key} from {ns[0] / _NS:.9g} to {ns[-1] / _NS:.9g} s" for key, ns, _ in streams
        )
        if kept < MIN_SAMPLES:
            raise ValueError(
                f"only {kept} of the {ns_w.size} wrench samples ({ns_w[0] / _NS:.9g} to "
                f"{ns_w[-1] / _NS:.9g} s) lie within the position stream ({spans}); a log "
                f"needs at least {MIN_SAMPLES}"
            )
        ns_k = ns_w[keep]
        origin = ns_k[0]
        cols: dict[str, np.ndarray] = {"f": f[keep]}
        for key, ns, values in streams:
            cols[key] = np.interp((ns_k - origin) / _NS, (ns - origin) / _NS, values)
        t = (ns_k - origin) / _NS if zero_time else ns_k / _NS
        dropped = ns_w.size - kept
        source = f"bag {path.name}: {wrench_topic} + {how}"
        if command_topic is not None:
            source += f", command {command_topic}"
        if dropped:
            source += f"; {dropped} of {ns_w.size} wrench samples outside the position span dropped"
        if zero_time:
            source += f"; t from stamp {int(origin)} ns"
        return cls(t, **cols, source=source)


def _finite_scalar(name: str, value: object) -> float:
    arr = _as_real_array(name, value)
    if arr.ndim != 0:
        raise TypeError(f"{name} must be a single number, got {value!r}")
    return float(arr)


def _pandas(who: str, instead: str):
    try:
        import pandas as pd
    except ImportError as exc:
        raise ImportError(
            f"{who} needs pandas, which is not installed (pip install pandas, or pip install "
            f"'fti-analysis[identify]'); {instead}"
        ) from exc
    return pd


# --- bags ---------------------------------------------------------------------------
def _force(msg: Any) -> tuple[float, float, float]:
    v = msg.wrench.force
    return (v.x, v.y, v.z)


def _pose_position(msg: Any) -> tuple[float, float, float]:
    p = msg.pose.position
    return (p.x, p.y, p.z)


class _Bag:
    """One open reader: a topic's messages as integer-nanosecond times and rows."""

    def __init__(self, reader: Any, path: Path, stamps: str) -> None:
        self.reader = reader
        self.path = path
        self.stamps = stamps
        self.types = {c.topic: c.msgtype for c in reader.connections}

    def _listing(self) -> str:
        return ", ".join(f"{t} ({m})" for t, m in sorted(self.types.items())) or "none"

    def read(
        self, role: str, topic: str, msgtype: str, extract: Callable[[Any], Sequence[float]]
    ) -> tuple[np.ndarray, np.ndarray]:
        if topic not in self.types:
            raise ValueError(
                f"{role} {topic!r} is not in the bag {self.path}; its topics are: {self._listing()}"
            )
        if self.types[topic] != msgtype:
            raise ValueError(
                f"{role} {topic!r} carries {self.types[topic]}, not {msgtype}; the bag's "
                f"topics are: {self._listing()}"
            )
        conns = [c for c in self.reader.connections if c.topic == topic]
        ns: list[int] = []
        rows: list[Sequence[float]] = []
        for i, (conn, stamp, raw) in enumerate(self.reader.messages(connections=conns)):
            msg = self.reader.deserialize(raw, conn.msgtype)
            if self.stamps == "header":
                st = msg.header.stamp
                stamp = int(st.sec) * _NS + int(st.nanosec)
            row = extract(msg)
            if not np.all(np.isfinite(row)):
                raise ValueError(
                    f"{role} {topic!r}: message {i} (t = {stamp / _NS:.9g} s) holds a NaN "
                    f"or infinity: {tuple(row)}"
                )
            ns.append(int(stamp))
            rows.append(row)
        if not ns:
            raise ValueError(f"{role} {topic!r} has no messages in the bag {self.path}")
        times = np.array(ns, dtype=np.int64)
        bad = np.diff(times) <= 0
        if bad.any():
            i = int(np.argmax(bad)) + 1
            what = "header stamps" if self.stamps == "header" else "recording times"
            hint = " (stamps='bag' uses the recording times)" if self.stamps == "header" else ""
            raise ValueError(
                f"{role} {topic!r}: the {what} do not increase at message {i}: "
                f"{times[i] / _NS:.9f} s after {times[i - 1] / _NS:.9f} s{hint}"
            )
        return times, np.array(rows, dtype=float).reshape(len(rows), 3)


def _robot_names(robot: Any) -> list[str] | None:
    names = getattr(robot, "joint_names", None)
    if names is None:
        links = getattr(robot, "links", None)
        try:
            names = [getattr(link, "name", "") for link in links]  # type: ignore[union-attr]
        except TypeError:
            return None
    names = [str(n) for n in names]
    if not names or not all(names) or len(set(names)) != len(names):
        return None
    return names


def _joint_names(value: object, robot: Any) -> list[str]:
    if isinstance(value, str) or not isinstance(value, Sequence):
        raise TypeError(f"joint_names must be a sequence of strings, got {value!r}")
    names = list(value)
    if not names or not all(isinstance(n, str) and n for n in names):
        raise TypeError(f"joint_names must be non-empty strings, got {value!r}")
    if len(set(names)) != len(names):
        raise ValueError(f"joint_names has a name more than once: {value!r}")
    n = getattr(robot, "n", None)
    if isinstance(n, int) and len(names) != n:
        raise ValueError(f"joint_names must name the robot's {n} joints, got {len(names)}: {names}")
    return names


class _Kinematics:
    """JointState message -> tool position through ``robot.fkine``."""

    def __init__(self, robot: Any, names: list[str] | None, topic: str) -> None:
        self.robot = robot
        self.names = names
        self.robot_names = _robot_names(robot)
        n = getattr(robot, "n", None)
        self.n = n if isinstance(n, int) else None
        self.topic = topic
        self.how = ""
        self._index: dict[tuple[str, ...], tuple[np.ndarray, str]] = {}

    def _match(self, names: tuple[str, ...], count: int) -> tuple[np.ndarray, str]:
        if names and len(names) != count:
            raise ValueError(
                f"joint_topic {self.topic!r}: a message has {len(names)} names but {count} "
                f"positions"
            )
        if self.names is not None:
            missing = [w for w in self.names if w not in names]
            if missing:
                raise ValueError(
                    f"joint_names {missing} are not among the names in joint_topic "
                    f"{self.topic!r}: {list(names)}"
                )
            return np.array([names.index(w) for w in self.names]), "joints by joint_names"
        if self.robot_names and names and all(w in names for w in self.robot_names):
            return np.array([names.index(w) for w in self.robot_names]), "joints by name"
        if self.n is None or count == self.n:
            return np.arange(count), "joints by order"
        raise ValueError(
            f"joint_topic {self.topic!r} has {count} positions named {list(names)}; the robot "
            f"has {self.n} joints named {self.robot_names}: they match neither by name nor by "
            f"count (pass joint_names: the bag's names of the robot's joints, base first)"
        )

    def __call__(self, msg: Any) -> tuple[float, float, float]:
        q_all = np.asarray(msg.position, dtype=float)
        key = tuple(str(n) for n in msg.name)
        if key not in self._index:
            self._index[key] = self._match(key, q_all.size)
        index, self.how = self._index[key]
        q = q_all[index]
        if not np.all(np.isfinite(q)):
            return (np.nan, np.nan, np.nan)  # named by _Bag.read
        return _position(self.robot.fkine(q))


def _position(T: Any) -> tuple[float, float, float]:
    """The translation of what ``fkine`` returned: a 4x4 transform or an object with ``.t``."""
    if hasattr(T, "t"):
        p = np.asarray(T.t, dtype=float).reshape(-1)
    else:
        arr = np.asarray(T, dtype=float)
        if arr.shape != (4, 4):
            raise TypeError(
                "robot.fkine(q) must return a 4x4 homogeneous transform or an object with "
                f"the position in .t, got {type(T).__name__} of shape {arr.shape}"
            )
        p = arr[:3, 3]
    if p.shape != (3,):
        raise TypeError(f"robot.fkine(q).t must be a 3-vector, got shape {p.shape}")
    return (float(p[0]), float(p[1]), float(p[2]))


def _stamp_ns(t: np.ndarray) -> list[int]:
    """Times (s) as integer nanoseconds, checked for a ROS stamp."""
    if t[0] < 0.0 or t[-1] >= 2.0**31:
        raise ValueError(
            f"a ROS stamp holds times 0 <= t < 2**31 s; the log runs from {float(t[0])!r} to "
            f"{float(t[-1])!r} s"
        )
    ns = [round(float(v) * _NS) for v in t]
    for i in range(1, len(ns)):
        if ns[i] <= ns[i - 1]:
            raise ValueError(
                f"the log's t[{i - 1}] and t[{i}] round to the same nanosecond: a stamp "
                f"cannot keep them apart"
            )
    return ns


def write_bag(
    path: str | Path,
    log: ContactLog,
    wrench_topic: str = "/ft_sensor/wrench",
    pose_topic: str | None = "/tool_pose",
    *,
    command_topic: str | None = "/tool_pose_command",
    joint_positions: ArrayLike | None = None,
    joint_names: Sequence[str] | None = None,
    joint_topic: str = "/joint_states",
    axis: int | ArrayLike = (0.0, 0.0, 1.0),
    force_axis: int | ArrayLike | None = None,
    sign: float = -1.0,
    frame_id: str = "world",
) -> Path:
    """Write a log as a ROS 2 bag that :meth:`ContactLog.from_bag` reads back.

    One message per sample on each topic, stamped (header and recording time) with
    ``t`` rounded to the nanosecond: ``WrenchStamped`` with the force
    ``sign * f * force_axis`` (no torque), ``PoseStamped`` with the position
    ``x * axis`` (identity orientation), and, where the log has ``x_cmd``, a
    ``PoseStamped`` of the command; the log's ``xd`` and ``u`` are not written.
    Written with ``rosbags`` (the sqlite3 storage, the message definitions of ROS 2
    Humble embedded).

    Parameters
    ----------
    path : str or pathlib.Path
        The bag directory to create (it must not exist).
    log : ContactLog
        The samples; ``t`` within ``0 <= t < 2**31`` s.
    wrench_topic : str, optional
        Default ``"/ft_sensor/wrench"``.
    pose_topic : str or None, optional
        Default ``"/tool_pose"``; None writes no pose.
    command_topic : str or None, optional
        Where ``x_cmd`` goes when the log has it; default ``"/tool_pose_command"``;
        None writes none.
    joint_positions : array_like, shape (N, n), optional
        Joint angles (rad) per sample, written as ``sensor_msgs/msg/JointState`` on
        ``joint_topic`` (as given: they are not checked against ``x``).
    joint_names : sequence of str, optional
        The n names in the messages; default ``joint_1`` .. ``joint_n``.
    joint_topic : str, optional
        Default ``"/joint_states"``; used with ``joint_positions``.
    axis, force_axis, sign : optional
        As for :meth:`ContactLog.from_bag`, which then inverts the writing (exactly
        for an axis along x, y or z).
    frame_id : str, optional
        The headers' frame; default ``"world"``.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        An existing ``path``, repeated topics, a ``t`` a stamp cannot hold, joint
        positions of the wrong shape or not finite.
    ImportError
        If ``rosbags`` is not installed.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> log = ContactLog.from_arrays(np.arange(5) * 0.01, [0, 1, 2, 3, 4], [0, 1, 2, 3, 4])
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     bag = write_bag(pathlib.Path(tmp) / "run", log, axis=(0, 0, -1))
    ...     back = ContactLog.from_bag(bag, "/ft_sensor/wrench", pose_topic="/tool_pose",
    ...                                axis=(0, 0, -1))
    >>> back.x
    array([0., 1., 2., 3., 4.])
    """
    try:
        from rosbags.rosbag2 import Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError as exc:
        raise ImportError(
            "write_bag needs the rosbags package, which could not be imported "
            f"({exc}; pip install rosbags, or pip install 'fti-analysis[identify]')"
        ) from exc
    if not isinstance(log, ContactLog):
        raise TypeError(f"log must be a ContactLog, got {type(log).__name__}")
    topics = {"wrench_topic": _topic("wrench_topic", wrench_topic)}
    if pose_topic is not None:
        topics["pose_topic"] = _topic("pose_topic", pose_topic)
    if command_topic is not None and log.x_cmd is not None:
        topics["command_topic"] = _topic("command_topic", command_topic)
    q = None
    if joint_positions is not None:
        topics["joint_topic"] = _topic("joint_topic", joint_topic)
        q = _as_real_array("joint_positions", joint_positions)
        if q.ndim != 2 or q.shape[0] != len(log) or q.shape[1] < 1:
            raise ValueError(
                f"joint_positions must have shape ({len(log)}, n): one row per sample, got "
                f"shape {q.shape}"
            )
        if joint_names is None:
            names = [f"joint_{i + 1}" for i in range(q.shape[1])]
        else:
            names = _joint_names(joint_names, None)
            if len(names) != q.shape[1]:
                raise ValueError(
                    f"joint_names must name the {q.shape[1]} columns of joint_positions, got "
                    f"{len(names)}: {names}"
                )
    elif joint_names is not None:
        raise ValueError("joint_names is used only with joint_positions")
    seen: dict[str, str] = {}
    for role, topic in topics.items():
        if topic in seen:
            raise ValueError(f"{role} and {seen[topic]} are both {topic!r}: one topic each")
        seen[topic] = role
    u = _unit("axis", axis)
    uf = u if force_axis is None else _unit("force_axis", force_axis)
    sign = _unit_sign("sign", sign)
    if not isinstance(frame_id, str):
        raise TypeError(f"frame_id must be a string, got {frame_id!r}")
    path = Path(path)
    if path.exists():
        raise ValueError(f"path {str(path)!r} exists already: write_bag creates a new bag")
    ns = _stamp_ns(log.t)

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    Header, Time = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"]
    Vector3, Point = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Point"]
    Quaternion, Pose = T["geometry_msgs/msg/Quaternion"], T["geometry_msgs/msg/Pose"]

    def header(k: int) -> Any:
        return Header(stamp=Time(sec=ns[k] // _NS, nanosec=ns[k] % _NS), frame_id=frame_id)

    def pose(k: int, p: np.ndarray) -> Any:
        return T[_POSE](
            header=header(k),
            pose=Pose(
                position=Point(x=float(p[0]), y=float(p[1]), z=float(p[2])),
                orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0),
            ),
        )

    force = np.outer(sign * log.f, uf)  # f = sign * (force . uf) with |uf| = 1, sign = +-1
    zero = Vector3(x=0.0, y=0.0, z=0.0)
    messages: dict[str, tuple[str, Callable[[int], Any]]] = {
        "wrench_topic": (
            _WRENCH,
            lambda k: T[_WRENCH](
                header=header(k),
                wrench=T["geometry_msgs/msg/Wrench"](
                    force=Vector3(x=float(force[k, 0]), y=float(force[k, 1]), z=float(force[k, 2])),
                    torque=zero,
                ),
            ),
        ),
    }
    if "pose_topic" in topics:
        x_pos = np.outer(log.x, u)
        messages["pose_topic"] = (_POSE, lambda k: pose(k, x_pos[k]))
    if "command_topic" in topics:
        x_cmd = np.outer(log.x_cmd, u)
        messages["command_topic"] = (_POSE, lambda k: pose(k, x_cmd[k]))
    if q is not None:
        empty = np.zeros(0)
        messages["joint_topic"] = (
            _JOINTS,
            lambda k: T[_JOINTS](
                header=header(k), name=names, position=np.array(q[k]), velocity=empty, effort=empty
            ),
        )
    # rosbags >= 0.11 asks for the format version, 0.10 writes its only one (8)
    version = getattr(Writer, "VERSION_LATEST", None)
    writer = Writer(path) if version is None else Writer(path, version=version)
    with writer:
        for role, (msgtype, make) in messages.items():
            conn = writer.add_connection(topics[role], msgtype, typestore=ts)
            for k in range(len(log)):
                writer.write(conn, ns[k], ts.serialize_cdr(make(k), msgtype))
    return path
