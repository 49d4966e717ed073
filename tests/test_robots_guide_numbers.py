"""The robots' numbers of docs/guide/robots.md and the README's quick start: each recomputed
at the conditions the text states (pose, force axis, tool, data source, sensor), and the two
places agree (the Panda's m_r without and with notebook 07's tool)."""

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
README = " ".join((ROOT / "README.md").read_text(encoding="utf-8").split())
GUIDE = " ".join((ROOT / "docs" / "guide" / "robots.md").read_text(encoding="utf-8").split())
NOTEBOOK = "".join(
    "".join(cell["source"])
    for cell in json.loads((ROOT / "notebooks" / "07_your_robot.ipynb").read_text("utf-8"))["cells"]
)
DOWN = (0.0, 0.0, -1.0)
POSES = {  # notebook 07's poses, as the guide's caption writes them
    "Panda": ([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, math.pi / 4], "(0, −0.3, 0, −2.2, 0, 2.0, π/4)"),
    "UR10": ([0.0, -1.2, 1.5, -1.87, -1.5708, 0.0], "(0, −1.2, 1.5, −1.87, −1.5708, 0)"),
}


def _arm(name: str):
    import roboticstoolbox as rtb

    from fti_analysis.robot import InertialDataWarning, from_roboticstoolbox

    if name == "UR10":
        with pytest.warns(InertialDataWarning, match="'link6'"):  # UR's link 6: Ixx = 0
            return from_roboticstoolbox(rtb.models.DH.UR10())
    return from_roboticstoolbox(rtb.models.DH.Panda())


def _with_tool(arm):
    """Notebook 07's plant: a 0.5 kg point mass halfway to the TCP, unknown to the model."""
    from fti_analysis.robot import Tool

    t = arm.tool
    com = tuple(0.5 * np.array(t.tcp))
    return arm.replace(tool=Tool(mass=0.5, com=com, tcp=t.tcp, rotation=t.rotation))


def test_the_guides_conditions_are_notebook_07s():
    for q, _ in POSES.values():
        assert f"np.array({q!r})".replace("0.7853981633974483", "math.pi / 4") in NOTEBOOK
    assert "Tool(mass=0.5, com=tuple(0.5 * np.array(arm.tool.tcp))" in NOTEBOOK
    assert "jr3 = Sensor(31.25, 1)" in NOTEBOOK and "50.0, 1571.0, 0.005, sensor=jr3" in NOTEBOOK
    for _, text in POSES.values():
        assert text in GUIDE, text
    panda, ur10 = _arm("Panda"), _arm("UR10")
    assert panda.tool.tcp == pytest.approx((0.0, 0.0, 0.103)) and ur10.tool.tcp == (0.0, 0.0, 0.0)
    assert f"{50 * panda.tool.tcp[2]:.2f} cm along the Panda's flange axis" in GUIDE
    assert f"the toolbox's TCP is {100 * panda.tool.tcp[2]:.1f} cm beyond the flange" in GUIDE
    assert "on the UR10's flange (its model's TCP)" in GUIDE
    assert "m = 50 kg, b = 1571 N s/m, λ = T = 5 ms, the JR3-like sensor (31.25 Hz" in GUIDE


def test_the_panda_mass_of_the_readme_is_the_bare_arm_and_the_guides_is_with_the_tool():
    from fti_analysis.analysis import apparent_inertia

    panda = _arm("Panda")
    q = POSES["Panda"][0]
    bare, bare_model = apparent_inertia(panda, q, DOWN)
    tooled, model = apparent_inertia(_with_tool(panda), q, DOWN, panda)
    assert bare == bare_model  # the plant is its own model
    assert f"round(loop.robot_mass, 2) == {bare:.2f}" in README  # the quick start's plant
    assert f"the bare arm ({tooled:.2f} with a 0.5 kg tool)" in README
    assert f"{bare:.2f} kg for the Panda (the README's quick start)" in GUIDE
    assert f"| {tooled:.2f} kg | {model:.2f} kg |" in GUIDE  # the table's Panda row
    assert round(bare, 2) != round(model, 2)  # the model column is not the bare arm's m_r


def test_the_bare_ur10_mass_and_the_tool_it_adds():
    from fti_analysis.analysis import apparent_inertia

    ur10 = _arm("UR10")
    q = POSES["UR10"][0]
    bare, _ = apparent_inertia(ur10, q, DOWN)
    tooled, model = apparent_inertia(_with_tool(ur10), q, DOWN, ur10)
    assert f"and {bare:.2f} kg for the UR10" in GUIDE
    assert f"| {tooled:.2f} kg | {model:.2f} kg |" in GUIDE
    # a point mass on the TCP of a square Jacobian: m^ = m_r - 0.5 kg exactly (not bare + 0.5:
    # with the other directions free, the tool's mass also loads them)
    assert tooled - model == pytest.approx(0.5, abs=1e-9) and tooled - bare > 0.5


def test_the_ur10_one_axis_loop_with_the_ideal_and_the_jr3_like_sensor():
    """The robot_loop sentence's 0.6816 (ideal sensor, as robot_loop assumes; at the rest
    point in tests/test_readme.py, at the table's pose here) against the table's JR3 column."""
    from fti_analysis.analysis import pose_force_loop
    from fti_analysis.design import Sensor

    ur10 = _arm("UR10")
    plant, q = _with_tool(ur10), POSES["UR10"][0]
    ideal = pose_force_loop(plant, q, DOWN, 50.0, 1571.0, 0.005, model=ur10).eta_bound(1e5)
    jr3 = pose_force_loop(
        plant, q, DOWN, 50.0, 1571.0, 0.005, sensor=Sensor(31.25, 1), model=ur10
    ).eta_bound(1e5)
    assert f"against {ideal:.4f} for the one-axis loop with the same ideal sensor" in GUIDE
    assert f"{ideal:.4f} at the table's pose too" in GUIDE
    assert f"The table's {jr3:.4f} is that one-axis loop with the JR3-like sensor" in GUIDE
    row = re.search(r"\| UR10 \(roboticstoolbox[^|]*\|[^|]*\|[^|]*\| ([0-9.]+) \|", GUIDE)
    assert row is not None and row[1] == f"{jr3:.4f}"
