"""Build and open the compiled simulator's C with the system compiler, cached (private).

The flags are those under which the C gives CPython's floats bit for bit
(:data:`SIM_CFLAGS`):

* ``-ffp-contract=off``: no fused multiply-add (``a * b + c`` rounded twice, as in
  Python);
* ``-fno-builtin``: the library calls stay calls into the process's libm, the same
  ``sin``, ``cos``, ``pow``, ``tanh`` that CPython's :mod:`math` and ``**`` call.
  Without it gcc -O2 rewrites ``pow(x, 2.0)`` as ``x * x``, which differed from
  CPython's ``x ** 2`` on 155 of 200 000 arguments on this project's machine;
* ``-fno-fast-math`` (the default, stated), ``-O2``, C99.

A library's name holds a hash of its source, the compiler's path and version and the
flags, so an unchanged source is compiled once per machine (written to a temporary
name and renamed: concurrent builds, e.g. Dask workers, are safe), and opened once per
process.

Assumed: gcc or clang on a machine whose ``double`` arithmetic has no excess precision
(x86-64, aarch64; the source refuses to compile where ``FLT_EVAL_METHOD`` is not 0, e.g.
x87), and a ``long`` of at least 32 bits.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

__all__ = ["SIM_CFLAGS", "CompiledUnavailable", "BuildInfo", "build_library", "cache_dir"]

#: The compile flags of the simulator's C (see the module's notes), then ``-fPIC -shared``.
SIM_CFLAGS = ("-std=c99", "-O2", "-ffp-contract=off", "-fno-fast-math", "-fno-builtin")
_LINK = ("-fPIC", "-shared")


class CompiledUnavailable(RuntimeError):
    """The compiled simulator cannot run this case (why: the message)."""


@dataclass(frozen=True)
class BuildInfo:
    """How a library was obtained: ``cache`` is ``"process"`` (opened before in this
    process), ``"disk"`` (compiled before on this machine) or ``"compiled"``;
    ``compile_s`` the compiler's time (0 unless compiled), ``load_s`` the time to open it."""

    path: str
    cache: str
    compile_s: float
    load_s: float


def cache_dir() -> Path:
    """The per-user folder of compiled libraries (``$FTI_ANALYSIS_C_CACHE`` if set).

    Made with mode 0700; a folder that another user owns, or that others may write, is
    refused (CompiledUnavailable): its libraries would be loaded into this process.
    """
    env = os.environ.get("FTI_ANALYSIS_C_CACHE")
    if env:
        d = Path(env)
    else:
        uid = os.getuid() if hasattr(os, "getuid") else "user"
        d = Path(tempfile.gettempdir()) / f"fti-analysis-sim-{uid}"
    try:
        d.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = d.stat()
    except OSError as exc:
        raise CompiledUnavailable(
            f"the compiled simulator's cache folder {str(d)!r}: {exc}"
        ) from None
    if hasattr(os, "getuid") and (st.st_uid != os.getuid() or st.st_mode & 0o022):
        raise CompiledUnavailable(
            f"the compiled simulator's cache folder {str(d)!r} is another user's or writable by "
            "others (set FTI_ANALYSIS_C_CACHE to a folder of your own)"
        )
    return d


@lru_cache(maxsize=8)
def _compiler(cc: str | None) -> tuple[str, str]:
    from ..export._build import find_compiler

    try:
        path = find_compiler(cc)
    except RuntimeError as exc:
        raise CompiledUnavailable(str(exc)) from None
    proc = subprocess.run([path, "--version"], capture_output=True, text=True, check=False)
    return path, proc.stdout.splitlines()[0] if proc.stdout else ""


_OPEN: dict[str, tuple] = {}


def _compile(compiler: str, source: str, prefix: str, d: Path, lib_path: Path) -> None:
    """Compile into a private temporary folder, rename into place, remove the folder."""
    src_dir = Path(tempfile.mkdtemp(prefix=f"{prefix}-", dir=d))
    try:
        c_file = src_dir / f"{prefix}.c"
        c_file.write_text(source)
        tmp = src_dir / lib_path.name
        cmd = [compiler, *SIM_CFLAGS, *_LINK, "-o", str(tmp), str(c_file), "-lm"]
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            raise CompiledUnavailable(
                f"{' '.join(cmd)} failed with status {proc.returncode}:\n"
                f"{proc.stderr[-4000:]}{proc.stdout[-2000:]}"
            )
        os.replace(tmp, lib_path)
    finally:
        shutil.rmtree(src_dir, ignore_errors=True)


def build_library(source: str, cdef: str, prefix: str, *, cc: str | None = None) -> tuple:
    """Compile (or find) and open one C source; ``(ffi, lib, BuildInfo)``.

    Parameters
    ----------
    source : str
        The whole C translation unit.
    cdef : str
        The declarations cffi needs (the functions Python calls).
    prefix : str
        The start of the library's file name.
    cc : str, optional
        The compiler (default ``$CC``, ``gcc`` or ``cc``).

    Raises
    ------
    CompiledUnavailable
        Without cffi or a compiler, or when the compiler fails (its messages quoted).
    """
    try:
        import cffi
    except ImportError as exc:
        raise CompiledUnavailable(
            f"the compiled simulator needs cffi: pip install 'fti-analysis[fast]' ({exc})"
        ) from None
    compiler, version = _compiler(cc)
    key = hashlib.sha256(
        "\0".join([source, cdef, compiler, version, *SIM_CFLAGS, *_LINK]).encode()
    ).hexdigest()[:20]
    hit = _OPEN.get(key)
    if hit is not None:
        ffi, lib, info = hit
        return ffi, lib, BuildInfo(info.path, "process", 0.0, 0.0)
    d = cache_dir()
    lib_path = d / f"lib{prefix}-{key}.so"
    compile_s = 0.0
    cache = "disk"
    try:
        if not lib_path.exists():
            cache = "compiled"
            t0 = time.perf_counter()
            _compile(compiler, source, prefix, d, lib_path)
            compile_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        ffi = cffi.FFI()
        ffi.cdef(cdef)
        lib = ffi.dlopen(str(lib_path))
    except OSError as exc:
        raise CompiledUnavailable(f"the compiled simulator's library {lib_path}: {exc}") from None
    info = BuildInfo(str(lib_path), cache, compile_s, time.perf_counter() - t0)
    _OPEN[key] = (ffi, lib, info)
    return ffi, lib, info
