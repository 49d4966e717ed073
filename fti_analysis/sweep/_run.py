"""``run_sweep``: run a function over parameter sets on Dask distributed, streaming each
finished row into a store, resuming where a store already holds rows."""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import logging
import math
import os
import pickle
import sys
import time
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path

import numpy as np

from ._store import RESERVED, SweepStore, _one_line, encode_value

__all__ = [
    "run_sweep",
    "SweepResult",
    "SchedulerUnreachable",
    "StoreWriteError",
    "connect",
    "row_key",
    "evaluate",
    "STATUSES",
    "TARGET_TASK_S",
    "MIN_TASKS_PER_WORKER",
]

#: A row's ``status``: the function returned (``"ok"``), returned a run that diverged
#: (``"diverged"``: its metrics cover the part that ran), or raised (``"failed"``:
#: ``error`` holds the exception).
STATUSES: tuple[str, ...] = ("ok", "diverged", "failed")


class SchedulerUnreachable(ValueError):
    """No Dask scheduler answered at the given address within the timeout."""


class StoreWriteError(OSError):
    """The store could not be written in the middle of a sweep (a full disk, a file made
    read-only); the sweep stopped, and no finished row is lost: ``result`` holds them.

    Parameters
    ----------
    message : str
        What failed, naming the store's path.
    result : SweepResult
        Every row finished, stored or not, in the order of the parameter sets (the
        sets not run yet have none); ``computed`` counts the rows this call computed.
    """

    def __init__(self, message: str, result: SweepResult) -> None:
        super().__init__(message)
        self.result = result


def _fn_name(fn: Callable) -> str:
    """A stable name of a sweep function (part of each row's key)."""
    if isinstance(fn, functools.partial):
        kw = ", ".join(f"{k}={v!r}" for k, v in sorted(fn.keywords.items()))
        return f"{_fn_name(fn.func)}({', '.join(map(repr, fn.args))}; {kw})"
    name = getattr(fn, "__qualname__", None) or type(fn).__qualname__
    return f"{getattr(fn, '__module__', type(fn).__module__)}.{name}"


#: How deep tuples of values may nest in a parameter or a result.
MAX_DEPTH = 16


def _scalar(where: str, value: object, depth: int = 0) -> object:
    """``value`` as a value a store row holds exactly (a Python scalar, or a tuple of
    them), or a TypeError/ValueError naming ``where``."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, str):
        if "\n" in value or "\r" in value:
            raise ValueError(f"{where} must be one line, got {value!r:.80}")
        try:
            value.encode("utf-8")
        except UnicodeEncodeError:
            raise ValueError(
                f"{where} must be text UTF-8 can write (no lone surrogate), got {value!r:.80}"
            ) from None
        return value
    if isinstance(value, bool) or value is None:
        return value
    if isinstance(value, int):
        if not -(2**63) <= value < 2**63:
            raise ValueError(f"{where} must fit in 64 bits (a store's int column), got {value}")
        return int(value)
    if isinstance(value, float):
        return float(value)
    if isinstance(value, tuple):
        if depth >= MAX_DEPTH:
            raise ValueError(f"{where}: tuples may nest {MAX_DEPTH} deep at most")
        return tuple(_scalar(f"{where}[{i}]", v, depth + 1) for i, v in enumerate(value))
    raise TypeError(
        f"{where} must be a number, bool, str, None or a tuple of them (one value per row), "
        f"got {type(value).__name__} {value!r:.80}"
    )


def _has_nan(value: object) -> bool:
    if isinstance(value, float):
        return math.isnan(value)
    return isinstance(value, tuple) and any(_has_nan(v) for v in value)


def _check_params(params: object) -> list[dict]:
    if isinstance(params, Mapping | str | bytes) or not isinstance(params, Iterable):
        raise TypeError(
            f"params must be a sequence of mappings, one per run, got {type(params).__name__}"
        )
    out = []
    for i, p in enumerate(params):
        if not isinstance(p, Mapping):
            raise TypeError(f"params[{i}] must be a mapping of keyword arguments, got {p!r:.80}")
        row = {}
        for k, v in p.items():
            if not isinstance(k, str) or not k.isidentifier():
                raise TypeError(f"params[{i}]: a key must be a keyword name, got {k!r}")
            if k in RESERVED:
                raise ValueError(
                    f"params[{i}]: {k!r} is a column of every row ({', '.join(RESERVED)}); "
                    "rename the parameter"
                )
            v = _scalar(f"params[{i}][{k!r}]", v)
            if _has_nan(v):
                raise ValueError(f"params[{i}][{k!r}] is NaN or holds a NaN, got {v!r:.80}")
            row[k] = v
        out.append(row)
    return out


def row_key(fn: Callable, params: Mapping, version: str | None = None) -> str:
    """The key of one row: a digest of the function's name, the parameters and ``version``.

    Parameters
    ----------
    fn : callable
    params : mapping
        Keyword arguments of one run (scalars).
    version : str, optional
        Anything else the result depends on (for example a digest of the code), so that
        rows of an older version are not reused.

    Returns
    -------
    str
        16 hexadecimal digits.

    Examples
    --------
    >>> from fti_analysis.stability import taylor_eta_bound as f
    >>> row_key(f, {"m": 1.0}) == row_key(f, {"m": 1.0})
    True
    >>> row_key(f, {"m": 1.0}) == row_key(f, {"m": 1.0}, version="2")
    False
    """
    return _key(_fn_name(fn), params, version)


def _key(name: str, params: Mapping, version: str | None) -> str:
    text = json.dumps(
        {
            "fn": name,
            "params": {k: encode_value(v) for k, v in sorted(params.items())},
            "version": version,
        },
        sort_keys=True,
    )
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _normalise(row: dict) -> dict:
    """A row as the store reads it back (so stored and fresh rows compare equal): every
    value reads back as itself, type included; only ``error`` changes, to one line
    (None when empty)."""
    out = dict(row)
    out["error"] = _one_line(row["error"]) if row.get("error") else None
    return out


def evaluate(fn: Callable, params: Mapping, key: str = "") -> dict:
    """One row of a sweep: ``fn(**params)``, its results, status and time.

    ``fn`` may return a mapping of scalars (its columns); an object with a ``metrics``
    mapping (and optionally ``diverged``, ``t_diverged``, ``reason``), as the
    simulators' results have; or a single scalar (column ``result``).  A ``diverged``
    that is true makes the status ``"diverged"``.  An exception makes a ``"failed"``
    row with the error; it is never raised.

    Parameters
    ----------
    fn : callable
    params : mapping
        Keyword arguments.
    key : str
        The row's key.

    Returns
    -------
    dict
        ``key``, ``status``, ``error``, ``elapsed_s``, the parameters, the results.

    Examples
    --------
    >>> from fti_analysis.stability import taylor_eta_bound
    >>> r = evaluate(taylor_eta_bound, {"m": 1.0, "b": 600.0, "lam": 0.005})
    >>> r["status"], r["result"]
    ('ok', 0.75)
    >>> evaluate(taylor_eta_bound, {"m": -1.0, "b": 600.0, "lam": 0.005})["error"]
    'ValueError: m must be positive, got -1.0'
    """
    t0 = time.perf_counter()
    row = {"key": key, "status": "ok", "error": None, "elapsed_s": 0.0, **params}
    try:
        out = fn(**params)
        if hasattr(out, "metrics") and isinstance(out.metrics, Mapping):
            res = dict(out.metrics)
            for name in ("diverged", "t_diverged", "reason"):
                if hasattr(out, name):
                    res[name] = getattr(out, name)
        elif isinstance(out, Mapping):
            res = dict(out)
        else:
            res = {"result": out}
        clash = sorted(set(res) & set(row))
        if clash:
            raise ValueError(f"the result's names {clash} repeat a parameter or a column")
        res = {str(k): _scalar(f"result {k!r}", v) for k, v in res.items()}
        if res.get("diverged"):
            row["status"] = "diverged"
        row.update(res)
    except Exception as exc:  # a failed run is a row, never the end of the sweep
        row["status"] = "failed"
        row["error"] = f"{type(exc).__name__}: {exc}"
    row["elapsed_s"] = time.perf_counter() - t0
    return row


def _evaluate_batch(fn: Callable, batch: list[tuple[str, dict]]) -> bytes:
    """The rows of a batch of parameter sets (one Dask task), pickled as one object.

    Returned as a list, Dask would serialize each row's dict on its own on the
    worker's event loop (measured: a third of the worker's time for 0.3-ms tasks).
    """
    return pickle.dumps([evaluate(fn, p, key) for key, p in batch])


@dataclasses.dataclass(frozen=True)
class SweepResult:
    """The rows of a sweep, in the order of its parameter sets.

    Attributes
    ----------
    rows : tuple of dict
        One per parameter set: ``key``, ``status`` (:data:`STATUSES`), ``error``,
        ``elapsed_s``, the parameters and the function's results.
    computed : int
        Rows computed by this call.
    reused : int
        Rows found in the store and not computed again.
    store : pathlib.Path or None
        The store's file.
    """

    rows: tuple[dict, ...]
    computed: int
    reused: int
    store: Path | None

    def count(self, status: str) -> int:
        """How many rows have ``status``.

        Parameters
        ----------
        status : str
            One of :data:`STATUSES`.
        """
        if status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {status!r}")
        return sum(r["status"] == status for r in self.rows)

    def column(self, name: str) -> np.ndarray:
        """One column as floats (NaN where a row lacks it or holds None; bools as 0 and 1).

        Parameters
        ----------
        name : str
            The column.

        Raises
        ------
        ValueError
            If no row has ``name``.
        TypeError
            If a row holds a string or a tuple there (no float: read ``rows``).
        """
        if not any(name in r for r in self.rows):
            raise ValueError(f"no row has a column {name!r}")
        for i, r in enumerate(self.rows):
            if isinstance(r.get(name), str | tuple):
                raise TypeError(
                    f"column {name!r} holds {type(r[name]).__name__} {r[name]!r:.60} in row {i}, "
                    "not a number; read the rows instead"
                )
        return np.array([_as_float(r.get(name)) for r in self.rows], dtype=float)


def _as_float(v: object) -> float:
    if v is None:
        return math.nan
    return float(v)


def connect(address: str, timeout: float = 10.0):
    """A ``distributed.Client`` of the scheduler at ``address``, or a clear error.

    Anything at ``address`` that is not a Dask scheduler fails within ``timeout`` (and
    a fraction of a second) with :class:`SchedulerUnreachable`: nothing listening, a
    socket that accepts and stays silent, an HTTP server (the dashboard's port), a
    service that answers other bytes, a Dask worker.

    How: ``distributed.Client(address, timeout=...)`` bounds only the opening of the
    TCP connection; Dask's handshake that follows (``distributed.comm.connect``) reads
    the peer's first message without a time limit, so a peer that accepts and never
    answers blocks it forever, and one that answers other bytes has their first eight
    read as a message length (an allocation of exabytes, a MemoryError).  So a probe
    goes first: in a thread of its own with its own event loop, under
    ``asyncio.wait_for(..., timeout)``, it makes Dask's own connection (so tls:// and
    the configured security work as for the client) and asks the peer its
    ``identity``; it must answer as a scheduler.  The thread, rather than a subprocess
    (a second or more to import distributed) or a check of the wire format before the
    handshake (Dask's framing is private and differs by scheme), keeps the probe to
    milliseconds and to Dask's public ``comm.connect``, and is what keeps the deadline:
    the caller waits for the probe's answer at most ``timeout``, even where a name
    lookup holds the probe's loop longer.  Only then is the client made, with the time
    left.

    Parameters
    ----------
    address : str
        For example ``"tcp://10.0.0.5:8786"``.
    timeout : float
        Seconds to wait for the scheduler (> 0, at most a day).

    Returns
    -------
    distributed.Client

    Raises
    ------
    SchedulerUnreachable
        If no Dask scheduler answers at ``address`` within ``timeout`` (a ValueError
        whose message names the address).
    TypeError, ValueError
        For an ``address`` that is not a non-empty string, or a bad ``timeout``.
    """
    if not isinstance(address, str):
        raise TypeError(f"scheduler address must be a string like tcp://host:8786, got {address!r}")
    if not address.strip():
        raise ValueError(f"scheduler address must be like tcp://host:8786, got {address!r}")
    timeout = _check_timeout(timeout)
    distributed = _distributed()
    t0 = time.monotonic()
    _probe_scheduler(address, timeout)
    left = max(timeout - (time.monotonic() - t0), 0.25 * timeout)
    try:
        return distributed.Client(address, timeout=left)
    except (OSError, TimeoutError, ValueError, MemoryError) as exc:
        raise SchedulerUnreachable(
            f"no Dask scheduler answered at {address!r} within {timeout:g} s ({exc})"
        ) from None


#: The longest ``timeout`` of :func:`connect` and :func:`run_sweep` (s): a day.
MAX_TIMEOUT_S = 86400.0


def _check_timeout(timeout: object) -> float:
    from .._validation import positive_float

    timeout = positive_float("timeout", timeout)
    if timeout > MAX_TIMEOUT_S:
        raise ValueError(f"timeout must be at most {MAX_TIMEOUT_S:g} s (a day), got {timeout!r}")
    return timeout


#: Seconds past ``timeout`` that :func:`connect` waits for its probe's thread to report
#: (the probe's own ``wait_for`` ends it at ``timeout``; this is the backstop).
_PROBE_GRACE_S = 1.0


def _probe_scheduler(address: str, timeout: float) -> None:
    """Return if a Dask scheduler answers at ``address`` within ``timeout``; otherwise
    raise :class:`SchedulerUnreachable` saying what answered (see :func:`connect`)."""
    import asyncio
    import threading

    distributed = _distributed()
    from distributed.comm import connect as comm_connect
    from distributed.comm import parse_address
    from distributed.comm.registry import get_backend

    try:  # a malformed address is refused at once
        get_backend(parse_address(address)[0])
    except (ValueError, ImportError) as exc:
        raise SchedulerUnreachable(
            f"{address!r} is not a Dask scheduler address like tcp://host:8786 ({exc})"
        ) from None
    box: dict = {}
    done = threading.Event()

    async def ask() -> object:
        args = distributed.Security().get_connection_args("client")
        comm = await comm_connect(address, timeout=timeout, **args)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    async def guarded() -> None:
        try:
            box["reply"] = await asyncio.wait_for(ask(), timeout)
        except BaseException as exc:  # anything but an answer: a refusal, a timeout, garbage
            box["error"] = exc
        finally:
            done.set()  # the caller goes on now; the loop may still be cleaning up

    thread = threading.Thread(
        target=asyncio.run, args=(guarded(),), name="fti-analysis scheduler probe", daemon=True
    )
    thread.start()
    where = f"no Dask scheduler answered at {address!r} within {timeout:g} s"
    if not done.wait(timeout + _PROBE_GRACE_S):
        raise SchedulerUnreachable(f"{where} (the probe did not return)")
    exc = box.get("error")
    if isinstance(exc, asyncio.TimeoutError | TimeoutError):
        raise SchedulerUnreachable(
            f"{where}: nothing answered, or what accepted the connection does not speak "
            "Dask's protocol (a silent service, an HTTP server such as the dashboard)"
        )
    if isinstance(exc, OSError):
        raise SchedulerUnreachable(f"{where}: {exc}")
    if exc is not None:
        raise SchedulerUnreachable(
            f"{where}: what answered does not speak Dask's protocol (its answer read as "
            f"a Dask message gives {type(exc).__name__}: {str(exc)[:100]})"
        )
    reply = box.get("reply")
    kind = reply.get("type") if isinstance(reply, dict) else None
    if not (isinstance(kind, str) and "Scheduler" in kind):
        what = f"a Dask {kind}" if isinstance(kind, str) else f"{reply!r:.60}"
        raise SchedulerUnreachable(f"{where}: it answered as {what}, not a scheduler")


def _distributed():
    try:
        import distributed
    except ImportError:  # pragma: no cover - the dask extra is part of dev
        raise ImportError(
            "run_sweep needs Dask distributed: pip install 'fti-analysis[dask]'"
        ) from None
    return distributed


def _local_cluster(workers: int | None):
    distributed = _distributed()
    n = (os.cpu_count() or 1) if workers is None else workers
    cluster = distributed.LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=logging.ERROR,
    )
    return distributed.Client(cluster), cluster


def run_sweep(
    fn: Callable,
    params: Iterable[Mapping],
    *,
    client: object = None,
    store: str | os.PathLike | SweepStore | None = None,
    progress: bool | Callable[[dict], None] | None = None,
    workers: int | None = None,
    batch_size: int | None = None,
    version: str | None = None,
    retry_failed: bool = False,
    timeout: float = 10.0,
) -> SweepResult:
    """Run ``fn(**p)`` for every parameter set ``p``, on Dask distributed.

    Each finished row goes into ``store`` at once (see
    :class:`~fti_analysis.sweep.SweepStore`), so an interrupted sweep (Ctrl-C, a killed
    process) loses no finished row, and running the same sweep again computes only
    the rows the store lacks.  A worker lost mid-task has its task re-run by Dask.  A
    run that raises is a ``"failed"`` row with its error; the sweep goes on.

    Parameters
    ----------
    fn : callable
        Any function of keyword arguments that Dask can send to its workers (a
        module-level function, or a :func:`functools.partial` of one).  It returns a
        mapping of scalar results, an object with a ``metrics`` mapping (a simulation
        result), or one scalar; see :func:`evaluate`.
    params : iterable of mapping
        One mapping of keyword arguments per run; values are numbers, bools, strings,
        None or tuples of them.  Repeated sets are computed once; sets are the same
        only when their values are of the same types too (``"3"`` is not ``3``, ``True``
        not ``"True"``, None not ``""``), and every value reads back from the store as
        it was given, type included.
    client : distributed.Client, str or None
        None (default): a ``LocalCluster`` of ``workers`` processes on this machine,
        closed at the end; a ``distributed.Client``; a scheduler address such as
        ``"tcp://host:8786"``; or ``"serial"`` to run in this process without Dask.
    store : path, SweepStore or None
        Where rows stream to, and are resumed from (default: kept in memory only).
        When there is anything to compute, it is written to once, as a probe, before
        the first run.
    progress : bool, callable or None
        None (default): a progress bar (count, rate, ETA) on stderr when stderr is a
        terminal, none in a pipe, a file or a CI log.  True: the bar even there;
        False: none.  A callable: called with each finished row, and no bar.
    workers : int, optional
        Processes of the default ``LocalCluster`` (default: the CPU count).
    batch_size : int, optional
        Parameter sets per Dask task (>= 1).  Default: automatic.  The first set of
        each worker goes alone; the time of the first to finish sets the batch of the
        rest, so that a task holds about :data:`TARGET_TASK_S` of work (Dask's
        overhead is a few ms a task, ``benchmarks/bench_sweep.py``) and each worker
        still gets at least :data:`MIN_TASKS_PER_WORKER` tasks.  Heavy runs go one a
        task.
    version : str, optional
        Part of each row's key: rows stored under another version are not reused.
    retry_failed : bool
        Compute again the rows the store holds as ``"failed"``.
    timeout : float
        Seconds to wait for a scheduler given by its address (> 0, at most a day).

    Returns
    -------
    SweepResult

    Raises
    ------
    TypeError, ValueError
        For malformed ``params``, ``batch_size``, ``workers``, ``client`` or ``store``
        (also a store that cannot be written), before any run;
        :class:`SchedulerUnreachable` (a ValueError) for an address where no Dask
        scheduler answers.
    StoreWriteError
        If the store cannot be written later in the sweep (an OSError): the sweep stops,
        and the error's ``result`` holds every row finished.

    Examples
    --------
    The Taylor bound (32) at two target dampings, in this process:

    >>> from fti_analysis.stability import taylor_eta_bound
    >>> ps = [{"m": 1.0, "b": b, "lam": 0.005} for b in (200.0, 600.0)]
    >>> res = run_sweep(taylor_eta_bound, ps, client="serial", progress=False)
    >>> [r["result"] for r in res.rows], res.computed
    ([0.5, 0.75], 2)
    """
    from .._validation import as_count

    if not callable(fn):
        raise TypeError(f"fn must be callable, got {fn!r}")
    plist = _check_params(params)
    if batch_size is not None:
        batch_size = as_count("batch_size", batch_size, 1)
    if workers is not None:
        workers = as_count("workers", workers, 1)
    if not (client is None or isinstance(client, str) or hasattr(client, "submit")):
        raise TypeError(
            f"client must be None, 'serial', a scheduler address or a distributed.Client, "
            f"got {client!r}"
        )
    if not (progress is None or isinstance(progress, bool) or callable(progress)):
        raise TypeError(f"progress must be a bool, None or a callable, got {progress!r}")
    if store is not None and not isinstance(store, SweepStore):
        store = SweepStore(store)
    if version is not None and not isinstance(version, str):
        raise TypeError(f"version must be a string, got {version!r}")
    if not isinstance(retry_failed, bool):
        raise TypeError(f"retry_failed must be a bool, got {retry_failed!r}")
    timeout = _check_timeout(timeout)

    name = _fn_name(fn)
    keys = [_key(name, p, version) for p in plist]
    known: dict[str, dict] = {}
    if store is not None:
        known = {
            k: r
            for k, r in store.latest().items()
            if not (retry_failed and r["status"] == "failed")
        }
    todo: dict[str, dict] = {}
    for k, p in zip(keys, plist, strict=True):
        if k not in known and k not in todo:
            todo[k] = p
    reused = len({k for k in keys if k in known})

    if todo and store is not None:
        store.check_writable()  # before any run, not after the first
    fresh: dict[str, dict] = {}
    stored: set[str] = set()

    def finished(rows: list[dict]) -> None:
        rows = [_normalise(r) for r in rows]
        for r in rows:  # kept first: a failed write below loses none of them
            fresh[r["key"]] = r
        if store is not None:
            try:
                store.append(rows)
            except (OSError, ValueError) as exc:
                raise _StoreFailed(exc) from exc
            stored.update(r["key"] for r in rows)
        for r in rows:
            if callable(progress) and not isinstance(progress, bool):
                progress(r)
        bar.update(len(rows))

    bar = _bar(len(todo), _stderr_is_terminal() if progress is None else progress is True)
    try:
        if todo and client == "serial":
            for k, p in todo.items():
                finished([evaluate(fn, p, k)])
        elif todo:
            _distributed_run(fn, todo, client, workers, batch_size, timeout, finished)
    except _StoreFailed as failed:
        exc = failed.__cause__
        partial = _result(keys, fresh, known, reused, store)
        raise StoreWriteError(
            f"store: writing {str(store.path)!r} failed ({type(exc).__name__}: {exc}); the "
            f"sweep stopped after {len(fresh)} of {len(todo)} runs, {len(fresh) - len(stored)} "
            "of them not in the store: every finished row is in this error's .result",
            partial,
        ) from exc
    finally:
        bar.close()
    return _result(keys, fresh, known, reused, store)


class _StoreFailed(Exception):
    """A store's write failed inside a sweep (raised through the run loop, which cancels
    what is pending, then turned into :class:`StoreWriteError`)."""


def _result(keys, fresh, known, reused, store) -> SweepResult:
    rows = [fresh[k] if k in fresh else known[k] for k in keys if k in fresh or k in known]
    cols = list(dict.fromkeys(c for r in rows for c in r))  # every row gets every column
    rows = tuple({c: r.get(c) for c in cols} for r in rows)
    return SweepResult(
        rows=rows,
        computed=len(fresh),
        reused=reused,
        store=None if store is None else store.path,
    )


#: Work per Dask task (s) that the automatic batch size aims at: Dask's overhead is a
#: few ms a task (``benchmarks/bench_sweep.py``), so tasks of this length keep it under
#: about 10 %.
TARGET_TASK_S = 1.0


#: The least number of tasks a worker gets from the automatic batch size, so that the
#: last tasks, which leave the other workers idle, are short against the whole sweep.
MIN_TASKS_PER_WORKER = 16


def _auto_batch(t_first: float, remaining: int, n_workers: int) -> int:
    """Sets per task: enough for :data:`TARGET_TASK_S` of work, but at least
    :data:`MIN_TASKS_PER_WORKER` tasks a worker."""
    want = math.ceil(TARGET_TASK_S / max(t_first, 1e-9))
    cap = max(1, math.ceil(remaining / (MIN_TASKS_PER_WORKER * n_workers)))
    return max(1, min(want, cap))


def _distributed_run(fn, todo, client, workers, batch_size, timeout, finished) -> None:
    distributed = _distributed()
    items = list(todo.items())
    try:
        import cloudpickle

        cloudpickle.dumps(fn)
    except Exception as exc:
        raise TypeError(f"fn cannot be sent to Dask workers ({exc})") from None
    cluster = None
    own = False
    if client is None:
        client, cluster = _local_cluster(workers)
        own = True
    elif isinstance(client, str):
        client = connect(client, timeout)
        own = True
    futures: dict = {}
    run = functools.partial(_evaluate_batch, fn)

    def submit(batches) -> list:
        new = client.map(run, batches, pure=False)
        futures.update(zip(new, batches, strict=True))
        return new

    try:
        if batch_size is None:  # one set per worker first; their time sets the batch
            n_workers = max(1, len(client.scheduler_info().get("workers", {})))
            head, items = items[:n_workers], items[n_workers:]
            queue = distributed.as_completed(submit([[it] for it in head]))
        else:
            queue = distributed.as_completed(
                submit([items[i : i + batch_size] for i in range(0, len(items), batch_size)])
            )
            items = []
        for fut in queue:
            try:
                rows = pickle.loads(fut.result())
            except Exception as exc:  # the task itself was lost (KilledWorker, ...)
                rows = [
                    {
                        "key": k,
                        "status": "failed",
                        "error": f"{type(exc).__name__}: {exc}",
                        "elapsed_s": math.nan,
                        **p,
                    }
                    for k, p in futures[fut]
                ]
            if items:  # the first timed set decides the batch size of the rest
                t = rows[0]["elapsed_s"] if math.isfinite(rows[0]["elapsed_s"]) else 0.0
                b = _auto_batch(t, len(items), n_workers)
                queue.update(submit([items[i : i + b] for i in range(0, len(items), b)]))
                items = []
            finished(rows)
    finally:
        pending = [f for f in futures if not f.done()]
        if pending:
            client.cancel(pending)
        if own:
            client.close()
        if cluster is not None:
            cluster.close()


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass


def _stderr_is_terminal() -> bool:
    """Whether stderr is a terminal (where a progress bar can redraw itself in place)."""
    isatty = getattr(sys.stderr, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:  # a closed stderr
        return False


def _bar(total: int, show: bool):
    if not show or total == 0:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, unit="run", desc="sweep", file=sys.stderr, dynamic_ncols=True)
