"""The rough edges a new user met: run_sweep's bar in pipes."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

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
