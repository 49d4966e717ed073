"""The rough edges a new user met: a closed stdout pipe and run_sweep's bar in pipes."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from fti_analysis.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _env(unbuffered: bool) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    if unbuffered:
        env["PYTHONUNBUFFERED"] = "1"
    return env


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "fti_analysis.cli", *args]


# -- a closed stdout pipe ---------------------------------------------------------------


def test_bounds_piped_into_head_prints_two_lines_and_no_error():
    """``fti-analysis bounds --paper | head -2``: the reader takes two lines and goes; the
    command ends without a word on stderr, with 0 (all written before the reader left)
    or 141 (128 + SIGPIPE, the pipe closed under it)."""
    proc = subprocess.Popen(
        _cli("bounds", "--paper"), cwd=ROOT, env=_env(unbuffered=True),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    lines = [proc.stdout.readline(), proc.stdout.readline()]
    proc.stdout.close()  # what head -2 does after its two lines
    err = proc.stderr.read()
    assert proc.wait(timeout=60) in (0, 141)
    assert err == ""
    assert lines == [
        "Taylor bound (32): eta < b*lam/(b*lam + m)   [it sees no rate, sensor or ke]\n",
        "  m = 1 kg, b = 600 N s/m, lam = 0.005 s\n",
    ]


def test_bounds_piped_into_head_in_a_shell_is_quiet():
    """The user's own command line, through a shell and the real head."""
    cmd = " ".join(_cli("bounds", "--paper")) + " | head -2"
    proc = subprocess.run(
        ["bash", "-c", cmd], cwd=ROOT, env=_env(unbuffered=True), capture_output=True,
        text=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 0  # head's status
    assert proc.stderr == ""
    assert proc.stdout.splitlines() == [
        "Taylor bound (32): eta < b*lam/(b*lam + m)   [it sees no rate, sensor or ke]",
        "  m = 1 kg, b = 600 N s/m, lam = 0.005 s",
    ]


@pytest.mark.parametrize("unbuffered", [True, False], ids=["unbuffered", "buffered"])
@pytest.mark.parametrize("args", [("bounds",), ("errata",)])
def test_a_stdout_pipe_closed_before_the_first_line_exits_141_silently(args, unbuffered):
    """The reader gone before anything is written: every write fails, deterministically;
    the exit status is 141 (128 + SIGPIPE) with nothing on stderr, buffered (the lines
    flushed at the end) or not (each line at once)."""
    assert _closed_pipe_run(args, unbuffered) == (141, "")


@pytest.mark.parametrize("unbuffered", [True, False], ids=["unbuffered", "buffered"])
def test_help_into_a_closed_pipe_is_silent(unbuffered):
    """--help into a closed pipe: nothing on stderr.  Unbuffered, argparse itself drops
    the failed write (its _print_message ignores OSError) and exits 0; buffered, the
    text fails at the flush and the status is 141."""
    assert _closed_pipe_run(("bounds", "--help"), unbuffered) == (0 if unbuffered else 141, "")


def _closed_pipe_run(args, unbuffered: bool) -> tuple[int, str]:
    """(exit status, stderr) of the command with stdout a pipe whose reader is gone."""
    r, w = os.pipe()
    os.close(r)
    try:
        proc = subprocess.run(
            _cli(*args), cwd=ROOT, env=_env(unbuffered), stdout=w, stderr=subprocess.PIPE,
            text=True, timeout=60,
        )  # fmt: skip
    finally:
        os.close(w)
    return proc.returncode, proc.stderr


def test_a_broken_pipe_that_is_not_stdout_stays_an_error(monkeypatch, capsys):
    """Only stdout's closed pipe ends quietly: a BrokenPipeError from elsewhere (stdout
    here is fine) is the usual error line and status 2."""
    import fti_analysis.cli as cli

    def broken(args):
        raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(cli, "_cmd_errata", broken)
    assert main(["errata"]) == 2
    assert capsys.readouterr().err == "fti-analysis: error: [Errno 32] Broken pipe\n"


# -- run_sweep's progress bar -----------------------------------------------------------

PARAMS = [{"m": 1.0, "b": b, "lam": 0.005} for b in (200.0, 600.0)]


class _Terminal:
    """A stderr that says it is a terminal and keeps what is written."""

    def __init__(self):
        import io

        self.buffer = io.StringIO()

    def write(self, text):
        return self.buffer.write(text)

    def flush(self):
        pass

    def isatty(self):
        return True


def test_run_sweep_shows_no_bar_when_stderr_is_not_a_terminal(capsys):
    from fti_analysis.stability import taylor_eta_bound
    from fti_analysis.sweep import run_sweep

    res = run_sweep(taylor_eta_bound, PARAMS, client="serial")
    assert [r["result"] for r in res.rows] == [0.5, 0.75]
    assert capsys.readouterr().err == ""


def test_run_sweep_shows_no_bar_in_a_real_pipe():
    code = (
        "from fti_analysis.stability import taylor_eta_bound as f\n"
        "from fti_analysis.sweep import run_sweep\n"
        f"print(len(run_sweep(f, {PARAMS!r}, client='serial').rows))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60
    )
    assert (proc.returncode, proc.stdout, proc.stderr) == (0, "2\n", "")


def test_run_sweep_shows_its_bar_on_a_terminal_or_when_forced(monkeypatch, capsys):
    from fti_analysis.stability import taylor_eta_bound
    from fti_analysis.sweep import run_sweep

    run_sweep(taylor_eta_bound, PARAMS, client="serial", progress=True)  # forced on
    assert "sweep" in capsys.readouterr().err
    tty = _Terminal()
    monkeypatch.setattr("sys.stderr", tty)
    run_sweep(taylor_eta_bound, PARAMS, client="serial")
    assert "sweep" in tty.buffer.getvalue() and "2/2" in tty.buffer.getvalue()
    off = _Terminal()
    monkeypatch.setattr("sys.stderr", off)
    run_sweep(taylor_eta_bound, PARAMS, client="serial", progress=False)  # forced off
    assert off.buffer.getvalue() == ""
