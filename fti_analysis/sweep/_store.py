"""The sweep's store: one CSV file, one row per finished parameter set, appended as it
finishes.

Why CSV and not Parquet: a Parquet file is written whole (its footer indexes the row
groups), so streaming rows into it means one file per row or rewriting the file on
every row.  An append-only text file takes one ``write`` + ``fsync`` per row; a process
killed in the middle of a write leaves at most one unterminated last line, which the
next writer cuts off.  CSV also needs no pandas or pyarrow, opens in any tool, and
reads into pandas with ``pandas.read_csv`` where that is wanted.

Only the process that runs :func:`~fti_analysis.sweep.run_sweep` writes (workers
return their rows to it), so there is one writer per store.
"""

from __future__ import annotations

import csv
import io
import os
import re
from collections.abc import Iterable, Mapping
from pathlib import Path

__all__ = ["SweepStore", "RESERVED", "encode_value", "decode_value"]

#: The columns every row has, before its parameters and results.
RESERVED: tuple[str, ...] = ("key", "status", "error", "elapsed_s")

_INT = re.compile(r"^[+-]?\d+$")


def encode_value(value: object) -> str:
    """A scalar as the store writes it: floats by ``repr`` (they read back exactly).

    Examples
    --------
    >>> [encode_value(v) for v in (0.1, 3, True, None, "exp_flat", float("inf"))]
    ['0.1', '3', 'True', '', 'exp_flat', 'inf']
    """
    if value is None:
        return ""
    if isinstance(value, bool):
        return "True" if value else "False"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def decode_value(text: str) -> object:
    """Inverse of :func:`encode_value`: ``""`` is None, then bool, int, float, str.

    Examples
    --------
    >>> [decode_value(t) for t in ("0.1", "3", "True", "", "exp_flat", "inf")]
    [0.1, 3, True, None, 'exp_flat', inf]
    """
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    if _INT.match(text):
        return int(text)
    try:
        return float(text)
    except ValueError:
        return text


class SweepStore:
    """The CSV file of a sweep's finished rows.

    Parameters
    ----------
    path : str or pathlib.Path
        The file (created on the first row).  Its folder must exist.

    Raises
    ------
    ValueError
        If ``path`` is a folder, its folder does not exist, or an existing file is not
        a sweep store (no ``key`` column) or has a malformed line before its last.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> s = SweepStore(pathlib.Path(tempfile.mkdtemp()) / "runs.csv")
    >>> s.append([{"key": "a1", "status": "ok", "error": None, "elapsed_s": 0.5, "x": 2.0}])
    >>> s.rows()[0]["x"], len(s)
    (2.0, 1)
    """

    def __init__(self, path: str | os.PathLike) -> None:
        if not isinstance(path, str | os.PathLike):
            raise TypeError(f"store must be a path or a SweepStore, got {path!r}")
        self.path = Path(path)
        if self.path.is_dir():
            raise ValueError(f"store: {str(path)!r} is a folder, not a file")
        parent = self.path.parent if str(self.path.parent) else Path(".")
        if not parent.is_dir():
            raise ValueError(f"store: the folder of {str(path)!r} does not exist")
        self._tail: tuple[list[str], int] | None = None  # (header, size) after our append
        self._read()  # refuse a file that is not a store now, not after the first run

    # -- reading ---------------------------------------------------------------------
    def _read(self) -> tuple[list[str] | None, list[list[str]], int]:
        """(header, complete rows, byte length of the complete part)."""
        if not self.path.exists():
            return None, [], 0
        data = self.path.read_bytes()
        end = data.rfind(b"\n") + 1  # an unterminated last line is a write cut short
        lines = list(csv.reader(io.StringIO(data[:end].decode("utf-8"), newline="")))
        if not lines:
            return None, [], end
        header = lines[0]
        if header[: len(RESERVED)] != list(RESERVED):
            raise ValueError(
                f"store: {str(self.path)!r} is not a sweep store (its header is {header[:4]!r})"
            )
        for i, row in enumerate(lines[1:], start=2):
            if len(row) != len(header):
                raise ValueError(
                    f"store: line {i} of {str(self.path)!r} has {len(row)} fields, "
                    f"the header {len(header)}"
                )
        return header, lines[1:], end

    def columns(self) -> list[str]:
        """The header (empty before the first row)."""
        header, _, _ = self._read()
        return [] if header is None else header

    def rows(self) -> list[dict]:
        """Every complete row, in the order written, values decoded.

        ``key``, ``status`` and ``error`` stay strings (``error`` None when empty);
        an empty field is None (also in a column added after the row was written).
        """
        header, lines, _ = self._read()
        out = []
        for line in lines:
            row = {}
            for name, text in zip(header, line, strict=True):
                if name in ("key", "status"):
                    row[name] = text
                elif name == "error":
                    row[name] = text or None
                else:
                    row[name] = decode_value(text)
            out.append(row)
        return out

    def latest(self) -> dict[str, dict]:
        """The last row written for each key."""
        return {r["key"]: r for r in self.rows()}

    def __len__(self) -> int:
        return len(self._read()[1])

    # -- writing ---------------------------------------------------------------------
    def append(self, rows: Iterable[Mapping]) -> None:
        """Write finished rows, durably (flushed and fsync'd before returning).

        A row with a column the header lacks rewrites the file with the longer header,
        atomically (a temporary file renamed over it); otherwise the rows are appended.
        A cut-short last line left by a killed writer is removed first.

        Parameters
        ----------
        rows : iterable of mapping
            The finished rows, each with the :data:`RESERVED` columns.
        """
        rows = [dict(r) for r in rows]
        if not rows:
            return
        for r in rows:
            missing = [k for k in RESERVED if k not in r]
            if missing:
                raise ValueError(f"a store row needs the columns {missing}, got {sorted(r)}")
        # the fast path: the file is as our last append left it, and no new column
        size = self.path.stat().st_size if self.path.exists() else -1
        if self._tail is not None and self._tail[1] == size:
            header = self._tail[0]
            if all(k in header for r in rows for k in r):
                self._write_at(header, size, rows)
                return
        header, lines, end = self._read()
        cols = list(RESERVED) if header is None else list(header)
        for r in rows:
            cols += [k for k in r if k not in cols]

        if header is None or cols != header:
            buf = io.StringIO(newline="")
            w = csv.writer(buf, lineterminator="\n")
            w.writerow(cols)
            for old in lines:
                w.writerow(old + [""] * (len(cols) - len(old)))
            tmp = self.path.with_name(self.path.name + ".tmp")
            with open(tmp, "w", encoding="utf-8", newline="") as fh:
                fh.write(buf.getvalue() + _csv_lines(cols, rows))
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.path)
            self._tail = (cols, self.path.stat().st_size)
            return
        self._write_at(cols, end, rows)

    def _write_at(self, cols: list[str], end: int, rows: list[dict]) -> None:
        """Append ``rows`` at byte ``end`` (cutting off anything after it), durably."""
        data = _csv_lines(cols, rows).encode("utf-8")
        with open(self.path, "r+b") as fh:
            fh.truncate(end)  # drop a cut-short last line
            fh.seek(end)
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        self._tail = (cols, end + len(data))


def _csv_lines(cols: list[str], rows: list[dict]) -> str:
    """``rows`` as CSV lines in the order of ``cols`` (a missing value is empty)."""
    buf = io.StringIO(newline="")
    w = csv.writer(buf, lineterminator="\n")
    for r in rows:
        w.writerow([_one_line(encode_value(r.get(c))) for c in cols])
    return buf.getvalue()


def _one_line(text: str) -> str:
    """A field without line breaks (a row is one line, so a cut-short write is seen)."""
    return text.replace("\r", " ").replace("\n", " | ")
