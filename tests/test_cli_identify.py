"""``fti-analysis identify``: the contact and the sensor from a CSV log or a ROS 2 bag, as
text or JSON, and every bad input a clear one-line error with exit status 2."""

import json
import math

import numpy as np
import pytest

from fti_analysis.cli import main

#: The synthetic log's truth: a Kelvin-Voigt wall seen through a first-order sensor.
KE, BE, XS = 4e4, 100.0, 0.01  # N/m, N s/m, m
CUTOFF, DELAY, T = 30.0, 2, 1e-3  # Hz, ticks, s (1 kHz)
NOISE, SEED = 0.05, 0  # N
COLUMNS = "t=time,f=force,x=pos,xd=vel"


def _press(n=1500, sub=200, v=0.05, depth=5e-4, wobble=1e-4, f_wobble=10.0, tc=0.2):
    """A free approach at ``v`` that meets the wall at ``tc``, then a press that settles
    ``depth`` into it (exponentially, the velocity continuous) with a ``f_wobble`` Hz
    wobble of ``wobble``; the true force through the sensor on a grid of ``sub`` points
    a tick (the filter exact there, scipy.signal.lfilter), sampled at the ticks,
    ``DELAY`` ticks late, plus white noise.  (t, f, x, xd) at the ticks."""
    from scipy.signal import lfilter

    tf = np.arange(n * sub) * (T / sub)
    s = np.clip(tf - tc, 0.0, None)
    e = np.exp(-s * v / depth)
    w = 2.0 * math.pi * f_wobble
    x = np.where(tf < tc, XS - v * (tc - tf),
                 XS + depth * (1 - e) + wobble * np.sin(w * s) * (1 - e) ** 2)  # fmt: skip
    xd = np.where(tf < tc, v, v * e + wobble * (w * np.cos(w * s) * (1 - e) ** 2
                                                + np.sin(w * s) * 2 * (1 - e) * e * v / depth))
    true = np.where(x > XS, np.maximum(KE * (x - XS) + BE * xd, 0.0), 0.0)
    a = math.exp(-(T / sub) * 2.0 * math.pi * CUTOFF)
    y = lfilter([1.0 - a], [1.0, -a], true)[::sub]
    f = np.r_[np.zeros(DELAY), y[:-DELAY]]
    f = f + NOISE * np.random.default_rng(SEED).standard_normal(n)
    return tf[::sub], f, x[::sub], xd[::sub]


@pytest.fixture(scope="module")
def csv_log(tmp_path_factory):
    path = tmp_path_factory.mktemp("identify") / "press.csv"
    with path.open("w") as fh:
        fh.write("time,force,pos,vel\n")
        for row in zip(*_press(), strict=True):
            fh.write(",".join(repr(float(v)) for v in row) + "\n")
    return path


@pytest.fixture(scope="module")
def bag_log(tmp_path_factory):
    """The same log as a ROS 2 bag, pressing along -z (write_bag: no velocity)."""
    from fti_analysis.identify import ContactLog, write_bag

    t, f, x, xd = _press()
    path = tmp_path_factory.mktemp("identify") / "press_bag"
    return write_bag(path, ContactLog.from_arrays(t, f, x, xd), axis=(0, 0, -1))


def _json(capsys, *argv):
    assert main(["identify", *map(str, argv), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_identify_json_recovers_the_wall_and_the_sensor_from_a_csv_log(csv_log, capsys):
    got = _json(capsys, csv_log, "--columns", COLUMNS)
    kv = got["kelvin_voigt"]
    assert got["model"] == "kelvin-voigt" and got["confidence"] == 0.95
    assert abs(kv["ke"] / KE - 1.0) < 0.03
    lo, hi = kv["ke_interval"]
    assert lo < kv["ke"] < hi
    assert abs(got["surface"] - XS) < 1e-5
    s = got["sensor"]
    assert s["delay_samples"] == DELAY and s["delay_determined"] is True
    assert abs(s["cutoff_hz"] / CUTOFF - 1.0) < 0.10
    assert s["cutoff_interval"][0] < s["cutoff_hz"] < s["cutoff_interval"][1]
    assert s["T"] == T and got["log"]["samples"] == 1500
    assert got["log"]["columns"] == ["t", "f", "x", "xd"]
    assert got["segment_count"] == 1 == len(got["segments"])
    assert got["segments"][0]["t_loss"] is None  # in contact to the log's end: null
    assert abs(got["bias"]) < 0.05 and isinstance(got["notes"], list)
    d = got["design_inputs"]
    assert (d["ke_min"], d["ke_max"]) == (lo, hi) and d["delay_samples"] == DELAY
    assert d["cutoff_hz"] == s["cutoff_hz"] and d["T"] == T
    hc = got["hunt_crossley"]
    assert hc is not None and hc["n_interval"][0] < hc["n"] < hc["n_interval"][1]


def test_identify_json_is_the_library_estimate(csv_log, capsys):
    from fti_analysis.identify import ContactLog, identify

    got = _json(capsys, csv_log, "--columns", COLUMNS, "--confidence", "0.9", "--max-delay", "6")
    log = ContactLog.from_csv(csv_log, {"t": "time", "f": "force", "x": "pos", "xd": "vel"})
    est = identify(log, confidence=0.9, max_delay=6)
    assert got["confidence"] == 0.9
    assert got["kelvin_voigt"]["ke"] == pytest.approx(est.kelvin_voigt.ke, rel=1e-9)
    assert got["design_inputs"]["ke_max"] == pytest.approx(est.ke_range(0.9)[1], rel=1e-9)
    assert got["sensor"]["delay_samples"] == est.sensor_fit.delay_samples
    assert got["notes"] == list(est.notes)


def test_identify_prints_every_part_and_a_design_command_that_runs(csv_log, capsys):
    assert main(["identify", str(csv_log), "--columns", COLUMNS]) == 0
    out = capsys.readouterr().out
    for text in ("model: Kelvin-Voigt", "k_e = ", "(95 %)", "b_e = ", "surface: x_s = ",
                 "force bias removed: ", "sensor: low-pass ", "delay 2 ticks (determined)",
                 "contact: 1 segment(s)", "notes:", "Design inputs (95 %): ke = ",
                 "fti-analysis design --ke ", "ForceLoop(M, B, LAM, T=0.001, sensor=Sensor("):
        assert text in out, text
    line = next(ln.strip() for ln in out.splitlines() if "fti-analysis design " in ln)
    argv = line.split()[1:]
    assert argv[argv.index("--sensor-delay") + 1] == "2"
    assert argv[argv.index("--rate") + 1] == "1000"
    lo, hi = (float(v) for v in argv[argv.index("--ke") + 1].split(":"))
    assert abs(lo / KE - 1) < 0.03 and abs(hi / KE - 1) < 0.03
    assert main(argv) == 0  # pastes as it is printed (the design's default impedance)
    assert "stiffness range" in capsys.readouterr().out


def test_identify_no_sensor_prints_a_design_without_one(csv_log, capsys):
    got = _json(capsys, csv_log, "--columns", COLUMNS, "--no-sensor")
    assert got["sensor"] is None and got["design_inputs"]["delay_samples"] is None
    assert "--sensor" not in got["design_command"] and "--rate" not in got["design_command"]
    assert main(["identify", str(csv_log), "--columns", COLUMNS, "--no-sensor"]) == 0
    assert "sensor: not identified (--no-sensor)" in capsys.readouterr().out


def test_identify_reads_a_bag_written_by_write_bag(bag_log, csv_log, capsys):
    from fti_analysis.identify import ContactLog, identify

    got = _json(capsys, bag_log, "--axis=-z")
    assert got["log"]["source"].startswith("bag press_bag: /ft_sensor/wrench + /tool_pose")
    assert abs(got["kelvin_voigt"]["ke"] / KE - 1.0) < 0.03
    assert got["sensor"]["delay_samples"] == DELAY
    assert abs(got["sensor"]["cutoff_hz"] / CUTOFF - 1.0) < 0.10
    ref = identify(ContactLog.from_bag(bag_log, "/ft_sensor/wrench", pose_topic="/tool_pose",
                                       axis=(0, 0, -1)))  # fmt: skip
    assert got["kelvin_voigt"]["ke"] == pytest.approx(ref.kelvin_voigt.ke, rel=1e-9)
    # the topics named, the .db3 file for the folder, --format bag: the same log
    db3 = next(bag_log.glob("*.db3"))
    again = _json(capsys, db3, "--format", "bag", "--wrench-topic", "/ft_sensor/wrench",
                  "--pose-topic", "/tool_pose", "--axis=-z", "--sign", "-1")  # fmt: skip
    assert again["kelvin_voigt"] == got["kelvin_voigt"]


@pytest.mark.parametrize(
    "argv, text",
    [
        (["@DIR/missing.csv"], "no such file or folder '@DIR/missing.csv'"),
        (["@DIR/press.txt"], "LOG '@DIR/press.txt': cannot tell its format"),
        (["@CSV", "--columns", "t=time,f"], "got 'f' in 't=time,f'"),
        (["@CSV", "--columns", "t=time,q=force"], "unknown key 'q'"),
        (["@CSV", "--columns", "t=time,t=force"], "the key 't' is given twice"),
        (["@CSV", "--columns", "t=time,f=forcez,x=pos"],
         "column 'f' (mapped to 'forcez') is not in"),
        # the file's names are time, force, ...: the hint names the option
        (["@CSV"], "column 't' is not in @CSV; its columns are: 'time', 'force', 'pos', "
         "'vel' (map them with --columns t=...,f=...,x=...)"),
        (["@CSV", "--columns", COLUMNS, "--axis=w"], "got 'w'"),
        (["@CSV", "--columns", COLUMNS, "--sign", "2"], "--sign must be -1 or 1, got '2'"),
        (["@CSV", "--columns", COLUMNS, "--confidence", "1.5"],
         "--confidence must be in (0, 1), got 1.5"),
        (["@CSV", "--columns", COLUMNS, "--max-delay", "65"],
         "--max-delay must be 0 ... 64 ticks, got 65"),
        (["@CSV", "--wrench-topic", "/w"], "--wrench-topic is for a bag"),
        (["@BAG", "--columns", COLUMNS], "--columns is for a CSV log"),
        (["@BAG", "--axis=-z", "--wrench-topic", "/wrench"],
         "--wrench-topic '/wrench' is not in the bag"),
        (["@BAG", "--axis=-z", "--pose-topic", "/pose"], "--pose-topic '/pose' is not in the bag"),
        (["@BAG", "--format", "csv"], "is a folder, not a CSV file"),
        (["@CSV", "--format", "bag"], "is not a readable bag"),
    ],
)  # fmt: skip
def test_identify_bad_input_is_one_line_naming_the_value_with_status_2(
    argv, text, csv_log, bag_log, capsys
):
    txt = csv_log.parent / "press.txt"
    txt.write_text(csv_log.read_text())

    def fill(a):
        return (a.replace("@CSV", str(csv_log)).replace("@BAG", str(bag_log))
                .replace("@DIR", str(csv_log.parent)))  # fmt: skip

    assert main(["identify", *map(fill, argv)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("fti-analysis: error: ") and err.count("\n") == 1, err
    assert fill(text) in err


@pytest.mark.parametrize(
    "argv, text",
    [
        (["--format", "xyz"], "invalid choice: 'xyz'"),
        (["--max-delay", "x"], "invalid int value: 'x'"),
        (["--confidence", "high"], "invalid float value: 'high'"),
    ],
)
def test_identify_option_types_are_argparse_errors_with_status_2(argv, text, csv_log, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["identify", str(csv_log), *argv])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("fti-analysis identify: error: ") and text in err
