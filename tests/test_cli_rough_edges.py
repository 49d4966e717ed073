"""The rough edges a new user met: a closed stdout pipe, --rate's default, --zeta-min's
default, the commands' descriptions, run_sweep's bar in pipes, the figures' resolution and
file formats."""

import os
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from fti_analysis.cli import build_parser, main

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


# -- --rate's default -------------------------------------------------------------------


def _subparsers(parser):
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    return sub.choices


@pytest.mark.parametrize("command", ["bounds", "design"])
def test_the_rate_help_says_it_defaults_to_one_over_lam(command):
    text = " ".join(_subparsers(build_parser())[command].format_help().split())
    assert "--rate HZ controller rate 1/T [Hz]" in text
    assert "(default: 1/lam, one controller tick per adaptation period: 200 Hz at the " \
           "default --lam 0.005 s)" in text  # fmt: skip


def test_bounds_says_when_the_rate_is_the_default_one_over_lam(capsys):
    assert main(["bounds"]) == 0
    assert "the loop as implemented: 200 Hz (1/lam: --rate not given), update" in (
        capsys.readouterr().out
    )
    assert main(["bounds", "--rate", "200"]) == 0  # the same rate, given: no note
    out = capsys.readouterr().out
    assert "the loop as implemented: 200 Hz, update" in out and "--rate not given" not in out


# -- --zeta-min's default ---------------------------------------------------------------


@pytest.mark.parametrize("command", ["design", "export"])
def test_the_zeta_min_default_is_the_one_threshold_and_its_help_says_so(command):
    """design and export default to stability.ZETA_OSCILLATORY (0.2; 0.3 before), as
    ForceLoop.design and design_bundle do, through a copy in the CLI that does not import
    scipy for --help."""
    import inspect

    from fti_analysis.cli import _ZETA_OSCILLATORY
    from fti_analysis.export import design_bundle, ros2_admittance
    from fti_analysis.stability import ZETA_OSCILLATORY

    parser = _subparsers(build_parser())[command]
    (action,) = [a for a in parser._actions if a.dest == "zeta_min"]
    assert action.default == _ZETA_OSCILLATORY == ZETA_OSCILLATORY == 0.2
    for func in (design_bundle, ros2_admittance):
        assert inspect.signature(func).parameters["zeta_min"].default == ZETA_OSCILLATORY
    text = " ".join(parser.format_help().split())
    assert "(default: 0.2, the package's threshold of 'oscillatory')" in text


def test_the_cli_imports_neither_scipy_nor_stability():
    code = (
        "import sys, fti_analysis.cli; "
        "print(sorted(m for m in ('scipy', 'fti_analysis.stability') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_design_at_the_default_zeta_min_is_the_librarys_default_design(capsys):
    import json

    from fti_analysis.design import ForceLoop, Sensor
    from fti_analysis.stability import ZETA_OSCILLATORY

    argv = ["design", "--m", "50", "--b", "3142", "--lam", "0.005", "--ke", "1e4:1e5",
            "--sensor-cutoff", "31.25", "--sensor-delay", "1", "--json"]  # fmt: skip
    assert main(argv) == 0
    got = json.loads(capsys.readouterr().out)
    d = ForceLoop(50.0, 3142.0, 0.005, sensor=Sensor(31.25, 1)).design(1e4, 1e5)
    assert got["zeta_min"] == d.zeta_min == ZETA_OSCILLATORY
    assert got["eta"] == pytest.approx(d.eta, rel=1e-9)


# -- descriptions -----------------------------------------------------------------------


def _description(help_text: str) -> str:
    """The paragraph of a --help between the usage and the first argument group."""
    blocks = help_text.split("\n\n")
    text = blocks[1].strip() if len(blocks) > 1 else ""
    return "" if text.endswith(":") or text.split("\n")[0].endswith(":") else text


def test_the_description_check_sees_a_missing_description():
    import argparse

    p = argparse.ArgumentParser(prog="made-up")
    p.add_argument("--x", help="an option")
    assert _description(p.format_help()) == ""
    p.description = "What it does."
    assert _description(p.format_help()) == "What it does."


def test_every_command_help_has_a_description(capsys):
    commands = list(_subparsers(build_parser()))
    assert len(commands) >= 11 and "errata" in commands
    missing = []
    for command in commands:
        with pytest.raises(SystemExit) as info:
            main([command, "--help"])
        assert info.value.code == 0
        if not _description(capsys.readouterr().out):
            missing.append(command)
    assert missing == []


def test_the_errata_help_says_what_the_table_is(capsys):
    with pytest.raises(SystemExit):
        main(["errata", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "Compare each equation (17)-(33) as the paper prints it with the derivation" in text


# -- run_sweep's progress bar -----------------------------------------------------------

PARAMS = [{"m": 1.0, "b": b, "lam": 0.005} for b in (200.0, 600.0)]


from _terminal import Terminal as _Terminal  # noqa: E402  (shared by the CLI tests)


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


# -- the figures' resolution and formats ------------------------------------------------


def _png_chunks(data: bytes) -> dict[bytes, bytes]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    chunks, i = {}, 8
    while i < len(data):
        (n,) = struct.unpack(">I", data[i : i + 4])
        chunks.setdefault(data[i + 4 : i + 8], data[i + 8 : i + 8 + n])
        i += 12 + n
    return chunks


def test_figures_write_png_at_150_dpi(tmp_path, capsys):
    from fti_analysis.cli import _FIGURE_DPI
    from fti_analysis.paper.figures import DPI, make_figure

    assert DPI == _FIGURE_DPI == 150  # the --help's number is the library's
    assert main(["figures", "fig1", "--out", str(tmp_path), "--no-cache"]) == 0
    chunks = _png_chunks((tmp_path / "fig1.png").read_bytes())
    x_ppm, y_ppm, unit = struct.unpack(">IIB", chunks[b"pHYs"])
    assert unit == 1 and x_ppm == y_ppm and round(x_ppm * 0.0254) == 150  # per metre
    width, height = struct.unpack(">II", chunks[b"IHDR"][:8])
    w_in, h_in = make_figure("fig1").get_size_inches()
    assert (width, height) == (round(150 * w_in), round(150 * h_in))


def test_figures_format_svg_writes_svg_files_that_parse(tmp_path, capsys):
    argv = ["figures", "fig1", "--out", str(tmp_path), "--no-cache", "--format", "svg"]
    assert main(argv) == 0
    assert f"  fig1: {tmp_path / 'fig1.svg'}" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig1.svg"]
    root = ET.parse(tmp_path / "fig1.svg").getroot()
    assert root.tag in ("svg", "{http://www.w3.org/2000/svg}svg")
    first = (tmp_path / "fig1.svg").read_bytes()
    assert main(argv) == 0
    assert (tmp_path / "fig1.svg").read_bytes() == first  # no date, no random ids


def test_figures_format_pdf_writes_pdf_files(tmp_path, capsys):
    argv = ["figures", "fig1", "--out", str(tmp_path), "--no-cache", "--format", "pdf"]
    assert main(argv) == 0
    assert (tmp_path / "fig1.pdf").read_bytes()[:5] == b"%PDF-"


def test_figures_bad_format_is_an_error_naming_it(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        main(["figures", "fig1", "--out", str(tmp_path), "--format", "gif"])
    assert info.value.code == 2
    assert "argument --format: invalid choice: 'gif'" in capsys.readouterr().err
    from fti_analysis.paper.figures import save_figures

    with pytest.raises(ValueError, match="format must be one of png, svg, pdf, got 'gif'"):
        save_figures(["fig1"], tmp_path, format="gif")
    assert list(tmp_path.iterdir()) == []


def test_the_gallery_needs_png_figures(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text("<!-- gallery:start -->\n<!-- gallery:end -->\n")
    out = tmp_path / "out"
    argv = ["figures", "fig1", "--out", str(out), "--no-cache", "--readme", str(readme)]
    assert main([*argv, "--format", "svg"]) == 2
    assert "it needs --format png, got --format svg" in capsys.readouterr().err
    assert not out.exists()  # refused before anything is written
