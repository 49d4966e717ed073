"""Bad-input cases of the robot, analysis, sensor, controller, environment and simulation
modules: the reproducers of the second survey for them, then the robot constructors,
SerialArm's methods, URDF parsing (small bad URDFs written to a temporary folder by
each snippet), from_roboticstoolbox, analysis, the sensor, the adaptive law, the
surfaces and simulate, against the checker's bad values.

Read by ``tools/check_bad_input.py`` (``cases(add)``); run only these with
``python tools/check_bad_input.py --only robot:``.
"""

from __future__ import annotations

from bad_input_cases._values import BAD

#: The ones a second path through the same check still meets: no 0, -inf or bool.
SOME = {k: v for k, v in BAD.items() if k not in ("0", "-inf", "bool")}

ROBOT = (
    "import numpy as np\n"
    "from fti_analysis.robot import DHLink, FrameLink, JointFriction, SerialArm, Tool\n"
)
#: A two-link planar arm with mass and inertia, and a state to evaluate it at.
ARM = ROBOT + (
    "LINK = dict(a=0.5, m=1.0, r=(-0.25, 0.0, 0.0), I=(0.01, 0.01, 0.01, 0.0, 0.0, 0.0))\n"
    "arm = SerialArm([DHLink(**LINK)] * 2, gravity=(0.0, -9.81, 0.0))\n"
    "q, qd, tau = [0.3, 0.5], [0.1, -0.2], [1.0, 2.0]\n"
)
#: Three links (so that a 2-list is the wrong length for q).
ARM3 = ROBOT + (
    "LINK = dict(a=0.4, m=1.0, r=(-0.2, 0.0, 0.0), I=(0.01, 0.01, 0.01, 0.0, 0.0, 0.0))\n"
    "arm = SerialArm([DHLink(**LINK)] * 3, gravity=(0.0, -9.81, 0.0))\n"
    "q, qd, tau = [0.3, 0.5, -0.4], [0.1, -0.2, 0.3], [1.0, 2.0, 0.5]\n"
)
EVAL = "_out = arm2.forward_dynamics(q, qd, tau).tolist() + [arm2.energy(q, qd)]\n"

URDF = (
    "import tempfile, pathlib, warnings\n"
    "from fti_analysis.robot import from_urdf, InertialDataWarning\n"
    "warnings.simplefilter('ignore', InertialDataWarning)\n"
    "OK_INERTIAL = '<mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" "
    "iyz=\"0\" ixz=\"0\"/>'\n"
    "OK_JOINT = '<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" "
    "velocity=\"1\"/>'\n"
    "def urdf(inertial=OK_INERTIAL, joint=OK_JOINT, jtype='revolute', text=None, data=None):\n"
    "    if text is None:\n"
    "        text = ('<robot name=\"t\"><link name=\"a\"/><link name=\"b\"><inertial>'\n"
    "                + inertial + '</inertial></link><joint name=\"j\" type=\"' + jtype\n"
    "                + '\"><parent link=\"a\"/><child link=\"b\"/>' + joint\n"
    "                + '</joint></robot>')\n"
    "    path = pathlib.Path(tempfile.mkdtemp()) / 't.urdf'\n"
    "    path.write_bytes(text.encode() if data is None else data)\n"
    "    return path\n"
)
URDF_EVAL = "_out = arm.forward_dynamics([0.2], [0.1], [1.0]).tolist()\n"

RTB = (
    "import warnings\n"
    "import roboticstoolbox as rtb\n"
    "from fti_analysis.robot import from_roboticstoolbox, InertialDataWarning\n"
    "warnings.simplefilter('ignore', InertialDataWarning)\n"
)

SIX = (
    "import numpy as np\n"
    "from fti_analysis.paper.puma560 import nominal_arm6, true_arm6, Q_NOMINAL6\n"
    "from fti_analysis.analysis import apparent_inertia, pose_force_loop, tdc_eigenvalues\n"
    "plant, model = true_arm6(), nominal_arm6()\n"
)
STRETCHED = ROBOT + (
    "from fti_analysis.analysis import apparent_inertia, pose_force_loop\n"
    "arm = SerialArm([DHLink(a=0.5, m=1.0, r=(-0.25, 0, 0), I=(0.01,)*3 + (0,)*3)]*2)\n"
)
LOOP = (
    "from fti_analysis.analysis import robot_loop\n"
    "from fti_analysis.controller import ForceTrackingController, ImpedanceGains\n"
    "from fti_analysis.controller import TravelReference\n"
    "from fti_analysis.paper.arm import nominal_arm, true_arm\n"
    "from fti_analysis.paper.environment import Environment, StepStiffness, Wall\n"
    "from fti_analysis.paper.puma560 import Q_READY\n"
    "x, y, z = true_arm().fkine(Q_READY)\n"
    "gains = ImpedanceGains(b=(440, 40, 440), k=(300, 100, 300), k_contact=(0, 100, 100))\n"
    "ref = TravelReference(xe_est=x + 0.05, y=y, z0=z)\n"
    "ctrl = ForceTrackingController(nominal_arm(), gains, ref, (1, 0, 0), 20.0, 0.001,\n"
    "                               0.005, eta=0.3, contact_threshold=0.0)\n"
    "wall = Environment(Wall(x0=x + 0.05), StepStiffness(values=(4e4,), switch_times=()))\n"
    "q_guess = true_arm().ikine([x + 0.05, y, z], Q_READY)\n"
)
SENSOR = "from fti_analysis.sensor import ForceSensor\n"
SIM = (
    "import numpy as np\n"
    "from fti_analysis.controller import ApproachReference, ForceTrackingController\n"
    "from fti_analysis.env import Wall\n"
    "from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT\n"
    "from fti_analysis.paper.puma560 import LINKS6, Q_NOMINAL6\n"
    "from fti_analysis.robot import SerialArm, Tool\n"
    "from fti_analysis.sim import simulate\n"
    "arm = SerialArm(LINKS6, tool=Tool(tcp=(0.0, 0.0, 0.2)))\n"
    "T0 = arm.fkine(Q_NOMINAL6)\n"
    "wall = Wall((0, 0, 1), T0[:3, 3] - (0, 0, 0.005), ke=1e5)\n"
    "ref = ApproachReference(T0[:3, 3], T0[:3, :3], (0, 0, -1), 0.01, 0.5)\n"
    "ctrl = ForceTrackingController(arm, IMPEDANCE_EXPERIMENT, ref, (0, 0, -1), fd=20.0)\n"
)


def cases(add) -> None:
    """Every case of these modules: ``add(id, code, *expectation)``."""
    _reproducers(add)
    _constructors(add)
    _methods(add)
    _urdf(add)
    _toolbox(add)
    _analysis(add)
    _sensor_controller_env_sim(add)


def _each(add, cid: str, code: str, name: str, expect=None, values=BAD) -> None:
    """One case per bad value, put where ``code`` says ``@BAD@``; expected
    ``("prop", name)``: a clear error naming ``name``, or a legal call with a sane result."""
    for label, bad in values.items():
        add(f"robot: {cid}{label}", code.replace("@BAD@", bad), *(expect or ("prop", name)))


def _reproducers(add) -> None:
    # bad URDF inertia: refused naming the attribute (it was dropped silently)
    add("robot: survey: urdf mass nan", URDF + "arm = from_urdf(urdf('<mass value=\"nan\"/>"
        "<inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" iyz=\"0\" ixz=\"0\"/>'), 'b')\n"
        + URDF_EVAL, "error", "<mass value=...>")  # fmt: skip
    add("robot: survey: urdf ixx abc", URDF + "arm = from_urdf(urdf(OK_INERTIAL.replace("
        "'ixx=\"1\"', 'ixx=\"abc\"')), 'b')\n" + URDF_EVAL, "error", "ixx")  # fmt: skip
    add("robot: survey: DHLink negative inertia", ROBOT + "_out = SerialArm([DHLink(a=0.5, "
        "m=1.0, I=(-1, -1, -1, 0, 0, 0))]).inertia([0.0])", "error", "field I")  # fmt: skip
    add("robot: survey: urdf not UTF-8", URDF + "arm = from_urdf(urdf(data='<robot "
        "name=\"t\\xe9\"/>'.encode('latin-1')), 'b')\n" + URDF_EVAL, "error", "UTF-8",
        "t.urdf")  # fmt: skip
    six = "from fti_analysis.paper.puma560 import nominal_arm6, Q_NOMINAL6\n"
    for qd in ("1e200", "1e160"):
        add(f"robot: survey: SerialArm.forward_dynamics qd={qd}", six + "_out = nominal_arm6()."
            f"forward_dynamics(Q_NOMINAL6, [{qd}] * 6, [0.0] * 6)", "error",
            rf"re:overflows.*qd = \[{qd[0]}e\+{qd[2:]}")  # fmt: skip
    add("robot: survey: apparent_inertia stretched", STRETCHED + "_out = apparent_inertia(arm, "
        "[0.0, 0.0], (1, 0, 0))", "error", "direction")  # fmt: skip
    add("robot: survey: pose_force_loop stretched", STRETCHED + "_out = pose_force_loop(arm, "
        "[0.0, 0.0], (1, 0, 0), 50.0, 1571.0, 0.005).eta_bound(1e5)", "error", "direction")
    for fn in ("apparent_inertia(arm0, [0.3, 0.5], (0, 1, 0))",
               "pose_force_loop(arm0, [0.3, 0.5], (0, 1, 0), 50.0, 1571.0, 0.005).eta_bound(1e5)"):
        add(f"robot: survey: {fn.split('(')[0]} zero mass", STRETCHED + "arm0 = SerialArm([DHLink("
            "a=0.5)] * 2)\n_out = " + fn, "error", r"re:D\(q\) .* is singular")  # fmt: skip
    add("robot: survey: ForceSensor NaN force", SENSOR + "s = ForceSensor().start((0.0, 0.0, 0.0), "
        "0.005)\ns.advance((0.0, 0.0, float('nan')), 0.005)\ns.read()\n_out = s.read()",
        "error", "force")  # fmt: skip
    add("robot: survey: ForceSensor NaN force, quantised", SENSOR + "s = ForceSensor("
        "resolution=0.01, delay_samples=0).start((0.0, 0.0, 0.0), 0.005)\n"
        "s.advance((float('nan'),) * 3, 0.005)\n_out = s.read()", "error", "force")  # fmt: skip
    env = "from fti_analysis.env import FlatSurface, CurvedSheet\n"
    for v in ("1e154", "1e155", "1e300"):
        add(f"robot: survey: FlatSurface friction at {v} m/s", env + "s = FlatSurface(z0=0.0, "
            f"ke=2e4, mu=0.5)\n_out = s.fast()(0.0, 0.0, -0.001, {v}, 0.0, 0.0)[0]",
            "value", 10.0)  # fmt: skip
        add(f"robot: survey: FlatSurface.force friction at {v} m/s", env + "s = FlatSurface("
            f"z0=0.0, ke=2e4, mu=0.5)\n_out = s.force([0.0, 0.0, -0.001], [{v}, 0.0, 0.0])[0]",
            "value", 10.0)  # fmt: skip
        add(f"robot: survey: CurvedSheet friction at {v} m/s", env + "s = CurvedSheet(x_crest=0.5, "
            f"z_crest=0.1, radius=1.0, ke=2e4, mu=0.5)\n_out = s.fast()(0.5, 0.0, 0.099, {v},"
            " 0.0, 0.0)[0]", "value", 10.0)  # fmt: skip
    add("robot: survey: adaptive_update eta=-1", "from fti_analysis.controller import "
        "adaptive_update\n_out = adaptive_update(0.0, 20.0, -1.0, 440.0)", "error", "eta")


def _constructors(add) -> None:
    # DHLink: each field, in an arm that is then evaluated
    for f in ("d", "a", "alpha", "offset", "m", "Jm", "G", "convention", "joint", "flip",
              "name", "r", "I", "qlim"):  # fmt: skip
        _each(add, f"DHLink {f}=", ARM + f"arm2 = SerialArm([DHLink(**(LINK | {{'{f}': @BAD@}}"
              ")), DHLink(**LINK)])\n" + EVAL, f)  # fmt: skip
    for f, n in (("r", 3), ("I", 6)):
        _each(add, f"DHLink {f}=[bad]*{n}:", ARM + f"arm2 = SerialArm([DHLink(**(LINK | {{'{f}':"
              f" [@BAD@] * {n}}})), DHLink(**LINK)])\n" + EVAL, f)  # fmt: skip
    _each(add, "DHLink qlim=(bad, 1):", ARM + "arm2 = SerialArm([DHLink(**(LINK | {'qlim': "
          "(@BAD@, 1.0)})), DHLink(**LINK)])\n" + EVAL, "qlim")  # fmt: skip
    # FrameLink
    frame = ARM + ("FLINK = dict(translation=(0.5, 0.0, 0.0), m=1.0, r=(0.25, 0.0, 0.0), "
                   "I=(0.01, 0.01, 0.01, 0.0, 0.0, 0.0))\n")  # fmt: skip
    for f in ("rotation", "translation", "axis", "m", "r", "I", "Jm", "G", "qlim", "inertial",
              "name"):  # fmt: skip
        _each(add, f"FrameLink {f}=", frame + f"arm2 = SerialArm([FrameLink(**(FLINK | {{'{f}': "
              "@BAD@})), FrameLink(**FLINK)])\n" + EVAL, f)  # fmt: skip
    for f in ("translation", "axis", "r"):
        _each(add, f"FrameLink {f}=[bad]*3:", frame + f"arm2 = SerialArm([FrameLink(**(FLINK | "
              f"{{'{f}': [@BAD@] * 3}})), FrameLink(**FLINK)])\n" + EVAL, f)  # fmt: skip
    # Tool
    for f in ("mass", "com", "tcp", "inertia", "rotation"):
        mass = "" if f == "mass" else "mass=0.5, "
        _each(add, f"Tool {f}=", ARM + f"arm2 = SerialArm([DHLink(**LINK)] * 2, tool=Tool("
              f"{mass}{f}=@BAD@))\n" + EVAL, f)  # fmt: skip
    for f in ("com", "tcp"):
        _each(add, f"Tool {f}=[bad]*3:", ARM + f"arm2 = SerialArm([DHLink(**LINK)] * 2, "
              f"tool=Tool(mass=0.5, {f}=[@BAD@] * 3))\n" + EVAL, f)  # fmt: skip
    # JointFriction
    for f in ("coulomb", "viscous", "coulomb_neg"):
        _each(add, f"JointFriction {f}=", ARM + f"arm2 = SerialArm([DHLink(**LINK)] * 2, "
              f"friction=[JointFriction({f}=@BAD@)] * 2)\n" + EVAL, f)  # fmt: skip
    # SerialArm's own arguments
    for f in ("links", "tool", "friction", "armature", "gravity", "base", "name", "backend"):
        _each(add, f"SerialArm {f}=", ARM + f"arm2 = arm.replace({f}=@BAD@)\n" + EVAL, f)
    for f, n in (("armature", 2), ("gravity", 3)):
        _each(add, f"SerialArm {f}=[bad]*{n}:", ARM + f"arm2 = arm.replace({f}=[@BAD@] * {n})\n"
              + EVAL, f)  # fmt: skip
    _each(add, "SerialArm.replace colour=", ARM + "arm2 = arm.replace(colour=@BAD@)\n" + EVAL,
          "colour")


def _methods(add) -> None:
    calls = {
        "fkine": "arm.fkine({q})",
        "frames": "arm.frames({q})",
        "jacobian": "arm.jacobian({q})",
        "jdot_qdot": "arm.jdot_qdot({q}, {qd})",
        "inertia": "arm.inertia({q})",
        "coriolis": "arm.coriolis({q}, {qd})",
        "gravity": "arm.gravity({q})",
        "h": "arm.h({q}, {qd})",
        "friction": "arm.friction({qd})",
        "inverse_dynamics": "arm.inverse_dynamics({q}, {qd}, {qdd})",
        "forward_dynamics": "arm.forward_dynamics({q}, {qd}, {tau}, {wrench})",
        "potential_energy": "arm.potential_energy({q})",
        "energy": "arm.energy({q}, {qd})",
        "check_limits": "arm.check_limits({q})",
    }
    good = {"q": "q", "qd": "qd", "qdd": "[0.5, -0.5, 0.2]", "tau": "tau",
            "wrench": "[0.0, 0.0, -20.0, 0.0, 0.0, 0.0]"}  # fmt: skip
    for method, call in calls.items():
        for arg in ("q", "qd", "qdd", "tau", "wrench"):
            if "{" + arg + "}" not in call:
                continue
            n = 6 if arg == "wrench" else 3
            full = method in ("forward_dynamics", "inverse_dynamics")  # the others: SOME
            for form, bad in (("", "@BAD@"), ("[bad]*n:", f"[@BAD@] * {n}")):
                code = ARM3 + "_out = " + call.format(**(good | {arg: bad}))
                _each(add, f"SerialArm.{method} {arg}={form}", code, arg,
                      values=BAD if full else SOME)  # fmt: skip
    ik = ARM3 + "T = arm.fkine(q)\n"
    for arg, call in (("T", "arm.ikine(@BAD@, q)"), ("q0", "arm.ikine(T, @BAD@)"),
                      ("tol", "arm.ikine(T, q, tol=@BAD@)"),
                      ("check_limits", "arm.ikine(T, q, check_limits=@BAD@)")):  # fmt: skip
        _each(add, f"SerialArm.ikine {arg}=", ik + "_out = " + call, arg)


def _urdf(add) -> None:
    bad_mass = {
        "mass nan": ("<mass value=\"nan\"/>", "<mass value=...>"),
        "mass inf": ("<mass value=\"inf\"/>", "<mass value=...>"),
        "mass word": ("<mass value=\"2 kg\"/>", "<mass value=...>"),
        "mass 1e400": ("<mass value=\"1e400\"/>", "<mass value=...>"),
        "mass -1": ("<mass value=\"-1\"/>", "<mass value=...>"),
        "mass missing": ("", "<mass>"),
    }
    inertia = "<inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" iyz=\"0\" ixz=\"0\"/>"
    for label, (mass, name) in bad_mass.items():
        add(f"robot: urdf {label}", URDF + f"arm = from_urdf(urdf({mass + inertia!r}), 'b')\n"
            + URDF_EVAL, "error", name)  # fmt: skip
    for attr in ("ixx", "iyy", "izz", "ixy", "iyz", "ixz"):
        for text in ("nan", "abc", "inf", "1e400"):
            bad = "<mass value=\"1\"/>" + inertia.replace(f'{attr}="1"', f'{attr}="{text}"')
            bad = bad.replace(f'{attr}="0"', f'{attr}="{text}"')
            add(f"robot: urdf {attr}={text}", URDF + f"arm = from_urdf(urdf({bad!r}), 'b')\n"
                + URDF_EVAL, "error", attr)  # fmt: skip
        bad = "<mass value=\"1\"/>" + inertia.replace(f' {attr}="1"', "").replace(
            f' {attr}="0"', "")
        add(f"robot: urdf {attr} missing", URDF + f"arm = from_urdf(urdf({bad!r}), 'b')\n"
            + URDF_EVAL, "error", attr)  # fmt: skip
    add("robot: urdf negative moment", URDF + "arm = from_urdf(urdf(OK_INERTIAL.replace("
        "'ixx=\"1\"', 'ixx=\"-5\"')), 'b')\n" + URDF_EVAL, "error", "<inertia>")  # fmt: skip
    add("robot: urdf negative moment turned, codegen", URDF + "arm = from_urdf(urdf("
        "OK_INERTIAL.replace('ixy=\"0\"', 'ixy=\"3\"')), 'b', backend='codegen')\n"
        + URDF_EVAL, "error", "<inertia>")  # fmt: skip
    add("robot: urdf point mass", URDF + "arm = from_urdf(urdf('<origin xyz=\"0.3 0 0\"/>"
        "<mass value=\"1\"/><inertia ixx=\"0\" iyy=\"0\" izz=\"0\" ixy=\"0\" iyz=\"0\" "
        "ixz=\"0\"/>', jtype='continuous', joint='<axis xyz=\"0 1 0\"/>'), 'b')\n"
        + URDF_EVAL, "ok")  # fmt: skip
    for attr, text in (("xyz", "0 0"), ("xyz", "nan 0 0"), ("rpy", "x 0 0"), ("rpy", "0 inf 0")):
        add(f"robot: urdf inertial origin {attr}={text}", URDF + "arm = from_urdf(urdf("
            f"'<origin {attr}=\"{text}\"/>' + OK_INERTIAL), 'b')\n" + URDF_EVAL, "error",
            f"<origin {attr}=...>")  # fmt: skip
    lim = "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"
    ax = "<axis xyz=\"0 0 1\"/>"
    joint = {
        "origin xyz nan": ("<origin xyz=\"nan 0 0\"/>" + ax + lim, "<origin xyz=...>"),
        "origin xyz 2": ("<origin xyz=\"0 0\"/>" + ax + lim, "<origin xyz=...>"),
        "origin rpy word": ("<origin rpy=\"a 0 0\"/>" + ax + lim, "<origin rpy=...>"),
        "axis zero": ("<axis xyz=\"0 0 0\"/>" + lim, "<axis xyz=...>"),
        "axis nan": ("<axis xyz=\"nan 0 1\"/>" + lim, "<axis xyz=...>"),
        "limit lower nan": (ax + lim.replace("lower=\"-1\"", "lower=\"nan\""), "<limit lower=...>"),
        "limit upper word": (ax + lim.replace("upper=\"1\"", "upper=\"x\""), "<limit upper=...>"),
        "limit swapped": (ax + "<limit lower=\"1\" upper=\"-1\" effort=\"1\" velocity=\"1\"/>",
                          "lower <= upper"),
        "limit missing": (ax, "<limit>"),
        "limit no effort": (ax + lim.replace(" effort=\"1\"", ""), "effort"),
        "limit velocity -1": (ax + lim.replace("velocity=\"1\"", "velocity=\"-1\""), "velocity"),
        "damping -1": (ax + lim + "<dynamics damping=\"-1\"/>", "damping"),
        "damping nan": (ax + lim + "<dynamics damping=\"nan\"/>", "damping"),
        "friction -1": (ax + lim + "<dynamics friction=\"-1\"/>", "friction"),
        "friction word": (ax + lim + "<dynamics friction=\"x\"/>", "friction"),
    }  # fmt: skip
    for label, (body, name) in joint.items():
        add(f"robot: urdf joint {label}", URDF + f"arm = from_urdf(urdf(joint={body!r}), 'b')\n"
            + URDF_EVAL, "error", name)  # fmt: skip
    add("robot: urdf joint type hinge", URDF + "arm = from_urdf(urdf(jtype='hinge'), 'b')\n"
        + URDF_EVAL, "error", "type")  # fmt: skip
    add("robot: urdf prismatic", URDF + "arm = from_urdf(urdf(jtype='prismatic'), 'b')\n"
        + URDF_EVAL, "error", "prismatic")  # fmt: skip
    add("robot: urdf continuous", URDF + "arm = from_urdf(urdf(jtype='continuous', joint="
        "'<axis xyz=\"0 1 0\"/>'), 'b')\n" + URDF_EVAL, "ok")  # fmt: skip
    for label, text, name in (
        ("not XML", "<robot", "not valid XML"),
        ("root not robot", "<model name=\"t\"/>", "not a URDF"),
        ("xacro", "<robot xmlns:xacro=\"x\"><xacro:macro name=\"m\"/></robot>", "xacro"),
        ("empty", "", "not valid XML"),
    ):
        add(f"robot: urdf {label}", URDF + f"arm = from_urdf(urdf(text={text!r}), 'b')\n"
            + URDF_EVAL, "error", name)  # fmt: skip
    add("robot: urdf UTF-16", URDF + "arm = from_urdf(urdf(data='<robot name=\"t\"/>'"
        ".encode('utf-16')), 'b')\n" + URDF_EVAL, "error", "UTF-8")  # fmt: skip
    not_paths = {k: v for k, v in BAD.items() if k != "str"}  # 'x' is a path: see below
    _each(add, "from_urdf path=", URDF + "arm = from_urdf(@BAD@, 'b')\n" + URDF_EVAL, "path",
          values=not_paths)  # fmt: skip
    # a missing file ('x') is a FileNotFoundError by design: "from_urdf missing file" below
    _each(add, "from_urdf tip=", URDF + "arm = from_urdf(urdf(), @BAD@)\n" + URDF_EVAL, "tip")
    for f in ("tool", "friction", "armature", "gravity", "base", "name", "backend"):
        _each(add, f"from_urdf {f}=", URDF + f"arm = from_urdf(urdf(), 'b', {f}=@BAD@)\n"
              + URDF_EVAL, f, values=SOME)  # fmt: skip
    _each(add, "to_urdf path=", ARM + "import os, tempfile\nos.chdir(tempfile.mkdtemp())  # "
          "'x' is written there\nfrom fti_analysis.robot import to_urdf\n"
          "_out = str(to_urdf(arm, @BAD@))", "path")  # fmt: skip
    add("robot: from_urdf missing file", URDF + "import os\nos.chdir(tempfile.mkdtemp())\n"
        "try:\n    from_urdf('x', 'b')\nexcept FileNotFoundError as exc:  # by design; the "
        "checker counts ValueError and TypeError as errors\n    raise ValueError(str(exc)) "
        "from None\n_out = 0.0", "error", "path")  # fmt: skip
    _each(add, "to_urdf name=", ARM + "import tempfile, pathlib\nfrom fti_analysis.robot "
          "import to_urdf\n_out = str(to_urdf(arm, pathlib.Path(tempfile.mkdtemp()) / "
          "'a.urdf', name=@BAD@))", "name")  # fmt: skip


def _toolbox(add) -> None:
    _each(add, "from_roboticstoolbox robot=", RTB + "_out = from_roboticstoolbox(@BAD@)"
          ".inertia([0.0] * 6)", "robot")  # fmt: skip
    _each(add, "from_roboticstoolbox backend=", RTB + "_out = from_roboticstoolbox("
          "rtb.models.DH.Puma560(), backend=@BAD@).inertia([0.0] * 6)", "backend")
    made = RTB + ("links = [rtb.RevoluteDH(a=0.3, m=2.0, r=[-0.15, 0, 0], "
                  "I=[0.01, 0.02, 0.02, 0, 0, 0]) for _ in range(2)]\n")  # fmt: skip
    some = {k: BAD[k] for k in ("nan", "inf", "-1", "1e300")}
    for f in ("a", "d", "alpha", "offset", "m", "Jm", "G", "B"):
        _each(add, f"from_roboticstoolbox link {f}=", made + f"links[1].{f} = @BAD@\n"
              "_out = from_roboticstoolbox(rtb.DHRobot(links)).forward_dynamics([0.1, 0.2], "
              "[0.0, 0.0], [1.0, 1.0])", f, values=some)  # fmt: skip
    add("robot: from_roboticstoolbox negative moment", made + "links[0].I = [-0.01, 0.02, "
        "0.02, 0, 0, 0]\n_out = from_roboticstoolbox(rtb.DHRobot(links)).inertia([0.1, 0.2])",
        "error", "field I")  # fmt: skip


def _analysis(add) -> None:
    fl = "_out = pose_force_loop(plant, Q_NOMINAL6, (0, 0, -1), {m}, {b}, {lam}, {rest})" \
         ".eta_bound(1e5)"  # fmt: skip
    good = {"m": "50.0", "b": "1571.0", "lam": "0.005", "rest": "model=model"}
    for f in ("m", "b", "lam"):
        _each(add, f"pose_force_loop {f}=", SIX + fl.format(**(good | {f: "@BAD@"})), f)
    for f in ("T", "update", "sensor", "model"):
        _each(add, f"pose_force_loop {f}=", SIX + fl.format(**(good | {"rest": f"{f}=@BAD@"})),
              f, values=SOME)  # fmt: skip
    ai = "_out = apparent_inertia({plant}, {q}, {d}, {model})"
    good = {"plant": "plant", "q": "Q_NOMINAL6", "d": "(0, 0, -1)", "model": "model"}
    for f, name in (("plant", "plant"), ("q", "q"), ("d", "direction"), ("model", "model")):
        _each(add, f"apparent_inertia {name}=", SIX + ai.format(**(good | {f: "@BAD@"})), name)
    for f, name, n in (("q", "q", 6), ("d", "direction", 3)):
        _each(add, f"apparent_inertia {name}=[bad]*{n}:",
              SIX + ai.format(**(good | {f: f"[@BAD@] * {n}"})), name)  # fmt: skip
    _each(add, "tdc_eigenvalues scale=", SIX + "_out = tdc_eigenvalues(plant, model, "
          "Q_NOMINAL6, scale=@BAD@).eigenvalues", "scale")  # fmt: skip
    _each(add, "tdc_eigenvalues q=", SIX + "_out = tdc_eigenvalues(plant, model, @BAD@)"
          ".eigenvalues", "q")  # fmt: skip
    rl = LOOP + "_out = robot_loop(true_arm(), ctrl, wall, {q}, t_ref={t}, n_sub={n})" \
         ".spectral_radius()"  # fmt: skip
    good = {"q": "q_guess", "t": "None", "n": "None"}
    few = {k: BAD[k] for k in ("nan", "inf", "-1", "1e300", "str", "None", "complex", "list")}
    for f, name in (("q", "q_guess"), ("t", "t_ref"), ("n", "n_sub")):
        values = {k: v for k, v in few.items() if not (f != "q" and k == "None")}  # the default
        _each(add, f"robot_loop {name}=", rl.format(**(good | {f: "@BAD@"})), name,
              values=values)  # fmt: skip
    _each(add, "robot_loop controller=", LOOP + "_out = robot_loop(true_arm(), @BAD@, wall, "
          "q_guess)", "controller", values={k: BAD[k] for k in ("nan", "str", "None")})


def _sensor_controller_env_sim(add) -> None:
    _each(add, "ForceSensor.start f0=", SENSOR + "_out = ForceSensor().start(@BAD@, 0.005)"
          ".read()", "f0")  # fmt: skip
    _each(add, "ForceSensor.start f0=[bad]*3:", SENSOR + "_out = ForceSensor().start([@BAD@] "
          "* 3, 0.005).read()", "f0")  # fmt: skip
    _each(add, "ForceSensor.start T=", SENSOR + "_out = ForceSensor().start((0.0, 0.0, 0.0), "
          "@BAD@).read()", "T")  # fmt: skip
    add("robot: ForceSensor reading overflow", SENSOR + "s = ForceSensor(noise_std=0.0, "
        "delay_samples=0, resolution=1e-9).start((0.0,) * 3, 0.005)\ns.advance((1e300, 0.0, "
        "0.0), 0.005)\n_out = s.read()", "error", "resolution")  # fmt: skip
    law = "from fti_analysis.controller import adaptive_update\n"
    args = {"omega": "0.0", "err": "20.0", "eta": "0.3", "b": "440.0"}
    for f in args:
        call = "_out = adaptive_update({omega}, {err}, {eta}, {b})".format(**(args | {f: "@BAD@"}))
        _each(add, f"adaptive_update {f}=", law + call, f)
    env = "from fti_analysis.env import FlatSurface, CurvedSheet, Wall\n"
    surf = {"z0": "0.0", "ke": "2e4", "mu": "0.5", "v_eps": "1e-3"}
    for f in surf:
        call = "_out = FlatSurface({z0}, {ke}, {mu}, {v_eps})".format(**(surf | {f: "@BAD@"}))
        _each(add, f"FlatSurface {f}=", env + call + ".force([0.0, 0.0, -0.001], [0.1, 0, 0])", f)
    sheet = {"x_crest": "0.5", "z_crest": "0.1", "radius": "1.0", "ke": "2e4", "mu": "0.5",
             "v_eps": "1e-3"}  # fmt: skip
    for f in sheet:
        call = "_out = CurvedSheet({x_crest}, {z_crest}, {radius}, {ke}, {mu}, {v_eps})".format(
            **(sheet | {f: "@BAD@"}))
        _each(add, f"CurvedSheet {f}=", env + call + ".force([0.5, 0, 0.099], [0.1, 0, 0])", f)
    for arg, call in (("p", "s.force([@BAD@] * 3)"), ("v", "s.force([0, 0, -1e-3], [@BAD@] * 3)")):
        _each(add, f"FlatSurface.force {arg}=[bad]*3:", env + "s = FlatSurface(0.0, 2e4, 0.5)\n"
              "_out = " + call, arg)  # fmt: skip
    wall = {"normal": "(0, 0, 1)", "point": "(0, 0, 0)", "ke": "1e5", "damping": "0.0"}
    for f in wall:
        call = "_out = Wall({normal}, {point}, {ke}, damping={damping})".format(
            **(wall | {f: "@BAD@"}))
        _each(add, f"Wall {f}=", env + call + ".force(0.0, (0.0, 0.0, -0.001), (0, 0, 0))", f)
    sim = {"duration": "0.05", "n_sub": "2", "qd_max": "20.0", "f_max": "5000.0",
           "max_substeps": "2000000"}  # fmt: skip
    most = {k: v for k, v in BAD.items() if k != "bool"}
    for f in sim:
        call = ("_out = simulate(arm, ctrl, wall, Q_NOMINAL6, {duration}, n_sub={n_sub}, "
                "qd_max={qd_max}, f_max={f_max}, max_substeps={max_substeps}).f").format(
            **(sim | {f: "@BAD@"}))  # fmt: skip
        _each(add, f"simulate {f}=", SIM + call, f, values=most)
    _each(add, "simulate q0=", SIM + "_out = simulate(arm, ctrl, wall, @BAD@, 0.05).f", "q0",
          values={k: BAD[k] for k in ("nan", "str", "None", "list")})
    _each(add, "simulate q0=[bad]*6:", SIM + "_out = simulate(arm, ctrl, wall, [@BAD@] * 6, "
          "0.05).f", "q0", values={k: BAD[k] for k in ("nan", "inf", "1e300", "str", "None",
                                                       "complex")})  # fmt: skip
    _each(add, "simulate sensor=", SIM + "_out = simulate(arm, ctrl, wall, Q_NOMINAL6, 0.05, "
          "sensor=@BAD@).f", "sensor", values={k: BAD[k] for k in ("nan", "str", "list")})
    _each(add, "simulate backend=", SIM + "_out = simulate(arm, ctrl, wall, Q_NOMINAL6, 0.05, "
          "backend=@BAD@).f", "backend", values={k: BAD[k] for k in ("nan", "str", "None", "list")})
    for f in ("duration", "n_sub", "f_max"):  # the compiled loop's input: checked first, the same
        call = ("_out = simulate(arm, ctrl, wall, Q_NOMINAL6, {duration}, n_sub={n_sub}, "
                "f_max={f_max}, backend='compiled').f").format(**(sim | {f: "@BAD@"}))
        _each(add, f"simulate compiled {f}=", SIM + call, f, values=most)
    _each(add, "RecordFields names=", "from fti_analysis.sim import RecordFields\n"
          "_out = RecordFields(@BAD@).width", "names",
          values={k: BAD[k] for k in ("nan", "str", "None", "list")})  # fmt: skip
