"""The ros2_control export and the CLI's ``export``: names, values, round trip, atomic writes.

References: the admittance controller's parameter definition
(:data:`ADMITTANCE_PARAMETERS`, ros2_controllers 94e74de, the fixture
``tests/data/admittance_test_params.yaml`` citing it) through
:func:`read_admittance_params` (strict: every required parameter); ``check-admittance``
reading the file back; mpmath for the filter coefficient.
"""

import json
import math
from pathlib import Path

import mpmath
import pytest
import yaml

from fti_analysis.cli import main
from fti_analysis.controller.laws import ADMITTANCE_PARAMETERS, AdmittanceLaw
from fti_analysis.controller.laws._ros2_params import read_admittance_params
from fti_analysis.design import LawLoop, Sensor
from fti_analysis.export import filter_coefficient, ros2_admittance

SEC8 = dict(m=50.0, b=1571.0, T=0.005)
DATA = Path(__file__).parent / "data"


def _flat(d, prefix=""):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def test_filter_coefficient_against_mpmath():
    mpmath.mp.dps = 40
    for fc, T in ((31.25, 0.005), (5.0, 0.001), (400.0, 0.002), (1e-3, 0.001)):
        ref = 1 - mpmath.exp(-2 * mpmath.pi * mpmath.mpf(fc) * mpmath.mpf(T))
        assert filter_coefficient(fc, T) == pytest.approx(float(ref), rel=4e-16)
    assert filter_coefficient(None, 0.005) == 1.0
    with pytest.raises(ValueError, match="cutoff_hz"):
        filter_coefficient(-1.0, 0.005)


def test_yaml_names_and_values_against_the_parameter_definition():
    r = ros2_admittance(**SEC8, ke_min=1e4, ke_max=3e4, eta=0.02, sensor_cutoff=31.25, axis=2)
    doc = yaml.safe_load(r.yaml)
    assert set(doc) == {"controller_manager", "admittance_controller"}
    cm = doc["controller_manager"]["ros__parameters"]
    assert cm["update_rate"] == 200
    assert cm["admittance_controller"]["type"] == "admittance_controller/AdmittanceController"
    flat = _flat(doc["admittance_controller"]["ros__parameters"])
    # every key a parameter of the definition, every required one there
    assert set(flat) <= set(ADMITTANCE_PARAMETERS)
    required = {k for k, v in ADMITTANCE_PARAMETERS.items() if v["required"]}
    assert required - {"robot_description"} <= set(flat)
    p = read_admittance_params(r.yaml, axis=2, node="admittance_controller", strict=True)
    # the S = 0 trap: S = b^2/(4 zeta^2 M), so that D = zeta 2 sqrt(M S) = b
    S = 1571.0**2 / (4.0 * 50.0)
    assert p["stiffness"] == pytest.approx(S, rel=1e-15)
    assert 1.0 * 2.0 * math.sqrt(50.0 * p["stiffness"]) == pytest.approx(1571.0, rel=1e-15)
    assert p["mass"] == 50.0 and p["damping_ratio"] == 1.0 and p["joint_damping"] == 0.0
    assert p["filter_coefficient"] == filter_coefficient(31.25, 0.005)
    assert p["selected_axes"] == (False, False, True, False, False, False)
    # the law analysed is the file's law plus the offset
    law = r.law
    assert law.params() == {**{k: p[k] for k in ("mass", "damping_ratio", "stiffness",
                                                 "joint_damping", "filter_coefficient")},
                            "T": 0.005, "eta": 0.02, "lam": 0.005, "update": "literal"}  # fmt: skip
    # its certificate, in the YAML's comments, is that combination's
    c = r.certificate
    ref, _ = LawLoop(law, Sensor()).gain_bound_over(1e4, 3e4)
    assert c.gain_bound == pytest.approx(ref, rel=1e-12)
    assert f"eta* = {c.gain_bound:.6g}" in r.yaml
    assert r.offset.kind == "offset" and "wrench_reference" in r.offset.header


def test_yaml_names_are_the_upstream_fixtures():
    """The names against ros2_controllers' own test fixture (94e74de,
    admittance_controller/test/test_params.yaml, tests/data/ citing it): the same keys,
    less its legacy ones, plus joint_damping (defaulted there)."""
    fixture = yaml.safe_load((DATA / "admittance_test_params.yaml").read_text())
    upstream = _flat(fixture["test_admittance_controller"]["ros__parameters"])
    upstream = {k for k in upstream if k != "kinematics.group_name" and
                not k.endswith(".external")}  # fmt: skip
    r = ros2_admittance(**SEC8, ke_min=1e4, ke_max=3e4, eta=0.02)
    ours = set(_flat(yaml.safe_load(r.yaml)["admittance_controller"]["ros__parameters"]))
    # left at their defaults (the definition has one for each): the IK damping alpha and the
    # chainable interfaces
    left = {"chainable_command_interfaces", "kinematics.alpha"}
    assert ours == (upstream - left) | {"admittance.joint_damping"}
    assert all(ADMITTANCE_PARAMETERS[k]["default"] is not None for k in left)


def test_round_trip_through_check_admittance(tmp_path, capsys):
    r = ros2_admittance(**SEC8, ke_min=1e4, ke_max=3e4, eta=0.02, sensor_cutoff=31.25,
                        sensor_delay=1)  # fmt: skip
    path = tmp_path / r.yaml_name
    path.write_text(r.yaml, encoding="utf-8")
    status = main(["check-admittance", str(path), "--rate", "200", "--ke", "1e4:3e4",
                   "--node", "admittance_controller", "--sensor-delay", "1", "--json"])  # fmt: skip
    rep = json.loads(capsys.readouterr().out)
    law = r.law
    assert rep["mass"] == law.mass and rep["damping_ratio"] == law.damping_ratio
    assert float(rep["stiffness"]) == pytest.approx(law.stiffness, rel=1e-9)
    assert float(rep["damping"]) == pytest.approx(1571.0, rel=1e-9)
    assert float(rep["filter_coefficient"]) == pytest.approx(law.filter_coefficient, rel=1e-9)
    assert rep["trap"] is None  # S > 0: no S = 0 warning
    # the stock part alone (no offset), as check-admittance analyses it
    stock = AdmittanceLaw(law.mass, law.damping_ratio, law.stiffness, law.T, joint_damping=0.0,
                          filter_coefficient=law.filter_coefficient)  # fmt: skip
    sl = LawLoop(stock, Sensor(None, 1))
    assert float(rep["ke_limit"]) == pytest.approx(sl.ke_limit(), rel=1e-8)
    assert rep["range_stable"] is True and status == 0


def test_ros2_refusals():
    with pytest.raises(ValueError, match="whole update_rate"):
        ros2_admittance(50.0, 1571.0, 1 / 333.3, 1e4, 3e4, eta=0.02)
    with pytest.raises(ValueError, match="joint_damping"):
        ros2_admittance(50.0, 1571.0, 0.005, 1e4, 3e4, eta=0.02, joint_damping=40.0)
    with pytest.raises(ValueError, match="axis"):
        ros2_admittance(50.0, 1571.0, 0.005, 1e4, 3e4, eta=0.02, axis=6)
    with pytest.raises(ValueError, match="not below its certified bound"):
        ros2_admittance(50.0, 1571.0, 0.005, 1e4, 3e4, eta=5.0)
    with pytest.raises(ValueError, match="robot"):
        ros2_admittance(50.0, 1571.0, 0.005, 1e4, 3e4, eta=0.02, robot={"joints": []})
    with pytest.raises(ValueError, match="has no design"):
        ros2_admittance(50.0, 1571.0, 0.005, 1e4, 1e5, sensor_delay=1, zeta_min=0.3)


# -- the CLI ----------------------------------------------------------------------------


ARGS = ["export", "--m", "50", "--b", "1571", "--rate", "200", "--ke", "1e4:3e4",
        "--sensor-cutoff", "31.25", "--sensor-delay", "1"]  # fmt: skip


def test_cli_export_writes_the_bundle_and_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "deploy"
    assert main([*ARGS, "--out", str(out)]) == 0
    said = capsys.readouterr().out
    names = sorted(p.name for p in out.iterdir())
    assert names == ["README.md", "admittance_controller.yaml", "fti_jung.c", "fti_jung.h",
                     "fti_offset.c", "fti_offset.h"]  # fmt: skip
    readme = (out / "README.md").read_text()
    header = (out / "fti_jung.h").read_text()
    # the designed eta: below its bound, the same number in the header and the README
    eta = float(header.split("#define FTI_JUNG_ETA ")[1].split()[0])
    bound = float(header.split("#define FTI_JUNG_ETA_MAX ")[1].split()[0])
    assert 0.0 < eta < bound
    assert f"eta = {eta:.6g}" in readme and f"eta = {eta:.6g} (designed)" in said
    # an existing folder: refused, untouched
    (out / "keep.txt").write_text("x")
    assert main([*ARGS, "--out", str(out)]) == 2
    assert "pass --force" in capsys.readouterr().err
    assert (out / "keep.txt").exists()
    # --force replaces it whole
    assert main([*ARGS, "--eta", "0.01", "--out", str(out), "--force"]) == 0
    assert not (out / "keep.txt").exists()
    assert "#define FTI_JUNG_ETA 0.01\n" in (out / "fti_jung.h").read_text()


def test_cli_export_error_writes_nothing(tmp_path, capsys):
    out = tmp_path / "deploy"
    assert main([*ARGS, "--eta", "3.0", "--out", str(out)]) == 2
    assert "not below its certified bound" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # no folder, no temporary left behind
    # --force on an existing folder and a failing design: the old folder stays whole
    out.mkdir()
    (out / "old.txt").write_text("x")
    assert main([*ARGS, "--eta", "3.0", "--out", str(out), "--force"]) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["deploy"]
    assert (out / "old.txt").read_text() == "x"
    for bad, msg in ((["--rate", "-5"], "--rate"), (["--zeta-min", "1.5"], "--zeta-min"),
                     (["--lam", "0"], "--lam"), (["--ke", "3e4:1e4"], "--ke")):  # fmt: skip
        assert main([*ARGS, *bad, "--out", str(out / "x")]) == 2
        assert msg in capsys.readouterr().err
    capsys.readouterr()
