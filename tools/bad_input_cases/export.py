"""Bad-input cases of the deployment export, ``fti_analysis.export`` ("export: ...").

Every parameter of ``certify``, ``c_controller``, ``ros2_admittance``,
``filter_coefficient``, ``design_bundle``, ``export_bundle``, ``compile_c``,
``load_c`` and ``CLibrary.law`` (and ``CLibrary.admittance``) against the checker's bad
values, then the export's own refusals: an eta at or above its certified bound, a law
that has no C export, a non-adaptive AdmittanceLaw, bad C prefixes, a period whose rate
is not a whole number of Hz, axis 6, a joint_damping that leaves no stiffness, robot
entries that are not the controller's, node names that are not ROS names, the C init's
refusals, and the ``export`` command's options (exit status 2, "fti-analysis export:
error: ...").

The loop is the cheap one of the guide's example (JungLaw m = 50, b = 1571, 200 Hz,
eta = 0.02, the JR3-like sensor) over ke = 1e4 .. 3e4 N/m, so that each case is short;
the bundle cases pass ``eta`` (no design) except where the design is the point, and
write into a fresh temporary folder (each case's process starts in one).  A numerical
file that is accepted must hold no ``nan`` or ``inf`` outside its comments.

Second paths through a check already met (the bundle's and the CLI's, the stiffness
range through ``c_controller``) take fewer values (:data:`FEW`).
"""

from __future__ import annotations

from bad_input_cases._values import BAD

#: The values a second path through the same check still meets.
FEW = {k: BAD[k] for k in ("nan", "-1", "str", "None")}

IMPORT = (
    "import os, re, tempfile, pathlib\n"
    "os.chdir(tempfile.mkdtemp())  # a relative path the library writes stays in here\n"
    "tmp = pathlib.Path(tempfile.mkdtemp())\n"
    "from fti_analysis.controller.laws import *\n"
    "from fti_analysis.design import *\n"
    "from fti_analysis.export import *\n"
)
#: nan where a written file holds a non-finite number outside its comments (C: /* */,
#: YAML: #), 0.0 otherwise: a text that is accepted must not carry a NaN silently.
CLEAN = IMPORT + r'''
def clean(text, c=True):
    if c:
        text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    else:
        text = "\n".join(ln.split("#", 1)[0] for ln in text.splitlines())
    return float("nan") if re.search(r"\b(nan|inf|infinity)\b", text, re.I) else 0.0
'''
JUNG = "JungLaw(50.0, 1571.0, 0.02, 0.005)"
LOOP = CLEAN + f"loop = LawLoop({JUNG}, Sensor(31.25, 1))\n"

#: what an accepted certificate must give (ke_limit may be inf: stable to the top)
CERT = "[_c.gain_bound, _c.spectral_radius, _c.delay_margin, _c.ke_min, _c.ke_max, _c.T]"
#: ... an accepted C export
CODE = (
    "_c = _k.certificate\n"
    f"_out = [clean(_k.header), clean(_k.source), len(_k.header)] + {CERT}"
)
#: ... an accepted ros2 export
ROS2 = (
    "_c = _r.certificate\n"
    "_out = [clean(_r.yaml, c=False), clean(_r.offset.header), clean(_r.offset.source), "
    "_r.law.stiffness, _r.law.filter_coefficient, _r.law.eta, _r.law.damping, _r.axis] + "
    f"{CERT}"
)
#: ... an accepted bundle
BUNDLE = (
    "_c = _b.c.certificate\n"
    "_out = [clean(t, c=not n.endswith(('.yaml', '.md'))) for n, t in _b.files.items() "
    f"if not n.endswith('.md')] + [_c.gain] + {CERT}\n"
    "if _b.ros2 is not None:\n"
    "    _out += [_b.ros2.certificate.gain_bound, _b.ros2.law.stiffness]"
)
#: ... an accepted compiled law: two ticks (one in contact, one out) and its state
STEP = (
    "_out = [_law.step(10.0, 20.0, 0.001, 0.0, True), _law.step(0.0, 20.0, -0.001, 0.01, "
    "False), _law.step(30.0, 20.0, 0.002, 0.0, True)] + list(_law.state())"
)

#: The CLI called in the case's process, in a fresh temporary folder: an error line
#: "fti-analysis export: error: ..." with exit status 2 (argparse's own too) becomes a
#: ValueError, as the checker's "cli:" cases; another line with status 2 is a crash.
CLI = IMPORT + r'''
import contextlib, io
from fti_analysis.cli import main
def cli(*argv):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse's own errors
            rc = exc.code
    if rc == 2:
        line = (err.getvalue().strip().splitlines() or [""])[-1]
        if not re.match(r"fti-analysis( \w+)?: error: ", line):
            raise RuntimeError("status 2 without an error line: " + line)
        raise ValueError(line)
    return rc
'''
#: the export command's options: legal values (eta given: no design)
CLI_ARGS = {
    "--m": "50", "--b": "1571", "--rate": "200", "--ke": "1e4:3e4", "--eta": "0.02",
    "--lam": None, "--sensor-cutoff": "31.25", "--sensor-delay": "1", "--update": "literal",
    "--zeta-min": "0.3", "--contact-threshold": "1.0", "--axis": "2",
}  # fmt: skip

#: ros2_admittance's arguments (the first five positional); eta given: no design
ROS2_ARGS = {
    "m": "50.0", "b": "1571.0", "T": "0.005", "ke_min": "1e4", "ke_max": "3e4",
    "eta": "0.02", "lam": "None", "update": "'literal'", "zeta_min": "0.3",
    "sensor_cutoff": "31.25", "sensor_delay": "1", "damping_ratio": "1.0",
    "joint_damping": "0.0", "axis": "2", "contact_threshold": "1.0",
    "node": "'admittance_controller'", "robot": "None",
}  # fmt: skip
#: the ones that only pass through to a check met on a first path elsewhere
ROS2_PASSED = ("ke_min", "ke_max", "lam", "update", "contact_threshold", "sensor_cutoff",
               "sensor_delay")

BUNDLE_ARGS = {
    "m": "50.0", "b": "1571.0", "T": "0.005", "ke_min": "1e4", "ke_max": "3e4",
    "lam": "None", "update": "'literal'", "eta": "0.02", "zeta_min": "0.3",
    "sensor_cutoff": "31.25", "sensor_delay": "1", "contact_threshold": "1.0",
    "ros2": "True", "axis": "2",
}  # fmt: skip
BOOLS = ("ros2", "force")

#: Laws other than the two exported (LawLoop with the JR3-like sensor; force laws on
#: a robot axis of 3 kg)
OTHER_LAWS = {
    "DuanLaw": "DuanLaw(50.0, 1571.0, 0.02, 0.005)",
    "LaskyHsiaLaw": "LaskyHsiaLaw(50.0, 1571.0, 11844.0, 1e-4, 0.005)",
    "SerajiColbaughDirect": "SerajiColbaughDirect(50.0, 1571.0, 11844.0, 0.005, 2e4, 0.0)",
    "FrankaForcePI": "FrankaForcePI(1.0, 2.0, 0.005)",
    "AdmittanceLaw eta=None": "AdmittanceLaw(50.0, 1.0, 12340.0, 0.005)",
}
FORCE_LAWS = ("FrankaForcePI",)


def _args(args: dict, npos: int, name: str, bad: str) -> str:
    parts = []
    for i, (k, v) in enumerate(args.items()):
        text = bad if k == name else v
        parts.append(text if i < npos else f"{k}={text}")
    return ", ".join(parts)


def _other_loop(label: str, law: str) -> str:
    extra = ", robot_mass=3.0, robot_damping=30.0" if label in FORCE_LAWS else ""
    return f"lp = LawLoop({law}, Sensor(31.25, 1){extra})\n"


def _certify(add) -> None:
    for name in ("loop", "ke_min", "ke_max"):
        for label, bad in BAD.items():
            args = {"loop": "loop", "ke_min": "1e4", "ke_max": "3e4"}
            args[name] = bad
            add(f"export: certify {name}={label}",
                LOOP + f"_c = certify({', '.join(args.values())})\n_out = {CERT}",
                "prop", name)  # fmt: skip
    # a gain at and above its certified bound (eta ~0.0940 over 1e4 .. 3e4)
    at = LOOP + "bound = loop.gain_bound_over(1e4, 3e4)[0]\n"
    for label, eta in (("eta=bound", "bound"), ("eta=bound*(1+1e-9)", "bound * (1 + 1e-9)"),
                       ("eta=0.5", "0.5"), ("eta=10", "10.0")):  # fmt: skip
        add(f"export: certify {label}",
            at + f"_c = certify(LawLoop(loop.law.with_gain({eta}), loop.sensor), 1e4, 3e4)\n"
            f"_out = {CERT}", "error", "eta")  # fmt: skip
    add("export: certify eta=bound*(1-1e-6)",
        at + "_c = certify(LawLoop(loop.law.with_gain(bound * (1 - 1e-6)), loop.sensor), 1e4, "
        f"3e4)\n_out = {CERT}", "ok")  # fmt: skip
    # eta = 0 (the C init and the certificate's "0 <= eta < eta*" take it)
    add("export: certify eta=0",
        LOOP + "_c = certify(LawLoop(loop.law.with_gain(0.0), loop.sensor), 1e4, 3e4)\n"
        f"_out = {CERT}", "prop", "eta")  # fmt: skip
    add("export: certify ke_min=ke_max", LOOP + f"_c = certify(loop, 2e4, 2e4)\n_out = {CERT}",
        "ok")  # fmt: skip
    add("export: certify ke_min>ke_max", LOOP + f"_c = certify(loop, 3e4, 1e4)\n_out = {CERT}",
        "error", "ke_min")  # fmt: skip
    add("export: certify loop=ForceLoop",
        CLEAN + "_c = certify(ForceLoop(50.0, 1571.0, 0.005), 1e4, 3e4)", "error", "loop")
    add("export: certify loop=law",
        CLEAN + f"_c = certify({JUNG}, 1e4, 3e4)", "error", "loop")
    # the other laws: certified (with or without a gain), or a clear refusal
    for label, law in OTHER_LAWS.items():
        add(f"export: certify loop={label}",
            CLEAN + _other_loop(label, law) + "_c = certify(lp, 1e4, 3e4)\n"
            "_out = [_c.spectral_radius, _c.delay_margin] + "
            "([_c.gain_bound] if _c.gain_name else [])", "prop", "loop",
            "re:unstable|not below")  # fmt: skip


def _c_controller(add) -> None:
    base = {"loop": "loop", "ke_min": "1e4", "ke_max": "3e4", "contact_threshold": "1.0",
            "prefix": "None"}  # fmt: skip
    for name in base:
        values = FEW if name in ("ke_min", "ke_max") else BAD
        for label, bad in values.items():
            add(f"export: c_controller {name}={label}",
                LOOP + f"_k = c_controller({_args(base, 3, name, bad)})\n" + CODE,
                "prop", name)  # fmt: skip
    for label, prefix in (("'Fti'", "'Fti'"), ("'1x'", "'1x'"), ("'a-b'", "'a-b'"),
                          ("''", "''"), ("32 chars", "'a' * 32"), ("'fti jung'", "'fti jung'"),
                          ("'x\\n'", "'x\\n'"), ("'é'", "'\\u00e9'"), ("'_x'", "'_x'"),
                          ("b'fti'", "b'fti'")):  # fmt: skip
        add(f"export: c_controller prefix={label}",
            LOOP + f"_k = c_controller(loop, 1e4, 3e4, prefix={prefix})\n" + CODE,
            "error", "prefix")  # fmt: skip
    add("export: c_controller prefix=31 chars",
        LOOP + "_k = c_controller(loop, 1e4, 3e4, prefix='a' * 31)\n" + CODE, "ok")
    add("export: c_controller eta above bound",
        CLEAN + "_k = c_controller(LawLoop(JungLaw(50.0, 1571.0, 0.5, 0.005), Sensor(31.25, "
        "1)), 1e4, 3e4)\n" + CODE, "error", "eta")  # fmt: skip
    add("export: c_controller eta=0",
        CLEAN + "_k = c_controller(LawLoop(JungLaw(50.0, 1571.0, 0.0, 0.005), Sensor(31.25, "
        "1)), 1e4, 3e4)\n" + CODE, "prop", "eta")  # fmt: skip
    add("export: c_controller unstable range",
        CLEAN + "_k = c_controller(LawLoop(JungLaw(50.0, 1571.0, 0.02, 0.005), Sensor(31.25, "
        "1)), 1e4, 1e9)\n" + CODE, "error", "re:unstable|not below")  # fmt: skip
    for label, law in OTHER_LAWS.items():
        want = "re:AdmittanceLaw with eta" if "Admittance" in label else "JungLaw"
        add(f"export: c_controller loop={label}",
            CLEAN + _other_loop(label, law) + "_k = c_controller(lp, 1e4, 3e4)\n" + CODE,
            "error", want)  # fmt: skip
    add("export: c_controller AdmittanceLaw eta=0.02 (the offset)",
        CLEAN + "lp = LawLoop(AdmittanceLaw(50.0, 1.0, 12340.205, 0.005, joint_damping=0.0, "
        "filter_coefficient=1.0, eta=0.02), Sensor(None, 1))\n"
        "_k = c_controller(lp, 1e4, 3e4)\n" + CODE, "ok")  # fmt: skip
    add("export: c_controller tdc loop",
        CLEAN + f"lp = LawLoop({JUNG}, Sensor(31.25, 1), inner='tdc', robot_mass=8.5, "
        "robot_damping=0.0, model_mass=7.5)\n_k = c_controller(lp, 1e4, 3e4)\n" + CODE,
        "prop", "re:unstable|not below")  # fmt: skip
    add("export: c_controller immediate lam=2T",
        CLEAN + "lp = LawLoop(JungLaw(50.0, 1571.0, 0.01, 0.005, 0.01, 'immediate'), "
        "Sensor(31.25, 1))\n_k = c_controller(lp, 1e4, 3e4)\n" + CODE, "ok")  # fmt: skip


def _filter(add) -> None:
    for name in ("cutoff_hz", "T"):
        for label, bad in BAD.items():
            args = {"cutoff_hz": "31.25", "T": "0.005"}
            args[name] = bad
            add(f"export: filter_coefficient {name}={label}",
                IMPORT + f"_out = filter_coefficient({args['cutoff_hz']}, {args['T']})",
                "prop", name)  # fmt: skip
    add("export: filter_coefficient 1e300 Hz at 1e-300 s",
        IMPORT + "_out = filter_coefficient(1e300, 1e-300)", "prop", "cutoff_hz")


def _ros2(add) -> None:
    for name in ROS2_ARGS:
        values = FEW if name in ROS2_PASSED else BAD
        for label, bad in values.items():
            args = dict(ROS2_ARGS)
            if name == "zeta_min":
                args["eta"] = "None"  # zeta_min sets the design
            add(f"export: ros2_admittance {name}={label}",
                CLEAN + f"_r = ros2_admittance({_args(args, 5, name, bad)})\n" + ROS2,
                "prop", name)  # fmt: skip

    def one(label, name, value, *expect):
        add(f"export: ros2_admittance {label}",
            CLEAN + f"_r = ros2_admittance({_args(ROS2_ARGS, 5, name, value)})\n" + ROS2,
            *expect)  # fmt: skip

    # the rate: a whole number of Hz, at least 1
    for T in ("0.003", "0.0075", "2.0"):
        one(f"T={T}", "T", T, "error", "T")
    for T in ("0.001", "1.0"):
        one(f"T={T}", "T", T, "prop", "T", "re:unstable|not below|lam")
    # the gain at and above its bound (~0.222), and infeasible designs
    one("eta=0.222 (above bound)", "eta", "0.222", "error", "eta")
    one("eta=5", "eta", "5.0", "error", "eta")
    for z in ("0.99", "1.0", "1.5"):
        add(f"export: ros2_admittance zeta_min={z} designed",
            CLEAN + f"_r = ros2_admittance({_args(ROS2_ARGS | {'eta': 'None'}, 5, 'zeta_min', z)})"
            "\n" + ROS2, "error", "zeta_min")  # fmt: skip
    one("lam=0.0075 (not a multiple of T)", "lam", "0.0075", "error", "lam")
    one("lam=0.01", "lam", "0.01", "ok")
    one("update='immediate'", "update", "'immediate'", "ok")
    one("update='Literal'", "update", "'Literal'", "error", "update")
    for ax in ("6", "7", "2.5", "'2'"):
        one(f"axis={ax}", "axis", ax, "error", "axis")
    for ax in ("0", "5"):
        one(f"axis=int {ax}", "axis", ax, "ok")
    # M joint_damping >= b leaves no stiffness to give the damping
    for jd in ("31.42", "40.0", "1e6"):
        one(f"joint_damping={jd}", "joint_damping", jd, "error", "joint_damping")
    one("joint_damping=5", "joint_damping", "5.0", "ok")
    one("damping_ratio=1e-300", "damping_ratio", "1e-300", "prop", "damping_ratio")
    one("sensor_delay=1.5", "sensor_delay", "1.5", "error", "sensor_delay")
    # node: a ROS name (ASCII letters, digits and _, not starting with a digit)
    for node in ("'admittance controller'", "''", "'a/b'", "'1abc'", "'n\\u00f6de'",
                 "'a' * 256", "b'node'"):  # fmt: skip
        one(f"node={node}", "node", node, "error", "node")
    one("node='my_controller_2'", "node", "'my_controller_2'", "ok")
    # robot: the controller's entries only, names non-empty, numbers finite
    for label, robot, want in (
        ("unknown key", "{'joint': ['a']}", "joint"),
        ("empty joints", "{'joints': []}", "joints"),
        ("joints a string", "{'joints': 'joint1'}", "joints"),
        ("joints with ''", "{'joints': ['a', '']}", "joints"),
        ("joints with a number", "{'joints': ['a', 1]}", "joints"),
        ("empty tip", "{'kinematics.tip': ''}", "kinematics.tip"),
        ("tip a number", "{'kinematics.tip': 5}", "kinematics.tip"),
        ("CoG.pos a string", "{'gravity_compensation.CoG.pos': 'abc'}", "CoG.pos"),
        ("CoG.pos 2 numbers", "{'gravity_compensation.CoG.pos': (0.1, 0.0)}", "CoG.pos"),
        ("CoG.pos nan", "{'gravity_compensation.CoG.pos': (float('nan'), 0.0, 0.0)}",
         "CoG.pos"),
        ("CoG.force 'x'", "{'gravity_compensation.CoG.force': 'x'}", "CoG.force"),
        ("CoG.force nan", "{'gravity_compensation.CoG.force': float('nan')}", "CoG.force"),
        ("CoG.force inf", "{'gravity_compensation.CoG.force': float('inf')}", "CoG.force"),
        ("not a dict", "[('joints', ['a'])]", "robot"),
    ):  # fmt: skip
        one(f"robot {label}", "robot", robot, "error", want)
    one("robot joints of a 3-axis arm", "robot", "{'joints': ('j1', 'j2', 'j3'), "
        "'kinematics.tip': 'flange'}", "ok")  # fmt: skip


def _bundles(add) -> None:
    for name in BUNDLE_ARGS:
        for label, bad in FEW.items():
            args = dict(BUNDLE_ARGS)
            if name == "zeta_min":
                args["eta"] = "None"
            expect = ("error", name) if name in BOOLS else ("prop", name)
            add(f"export: design_bundle {name}={label}",
                CLEAN + f"_b = design_bundle({_args(args, 5, name, bad)})\n" + BUNDLE,
                *expect)  # fmt: skip
    for label, bad in BAD.items():  # a bool: True or False only (as ForceLoop's cycle)
        if label not in FEW:
            expect = ("ok",) if label == "bool" else ("error", "ros2")
            add(f"export: design_bundle ros2={label}",
                CLEAN + f"_b = design_bundle({_args(BUNDLE_ARGS, 5, 'ros2', bad)})\n" + BUNDLE,
                *expect)  # fmt: skip
    add("export: design_bundle ros2=False axis=nan",
        CLEAN + "_b = design_bundle(50.0, 1571.0, 0.005, 1e4, 3e4, eta=0.02, ros2=False, "
        "axis=float('nan'))\n" + BUNDLE, "error", "axis")  # fmt: skip
    add("export: design_bundle zeta_min=1",
        CLEAN + "_b = design_bundle(50.0, 1571.0, 0.005, 1e4, 3e4, zeta_min=1.0)\n" + BUNDLE,
        "error", "zeta_min")  # fmt: skip
    add("export: design_bundle zeta_min=0.99 (infeasible)",
        CLEAN + "_b = design_bundle(50.0, 1571.0, 0.005, 1e4, 3e4, zeta_min=0.99)\n" + BUNDLE,
        "error", "zeta_min")  # fmt: skip
    add("export: design_bundle designed",
        CLEAN + "_b = design_bundle(50.0, 1571.0, 0.005, 1e4, 3e4, sensor_cutoff=31.25, "
        "sensor_delay=1)\n" + BUNDLE, "ok")  # fmt: skip
    add("export: design_bundle eta above bound",
        CLEAN + "_b = design_bundle(50.0, 1571.0, 0.005, 1e4, 3e4, eta=0.5)\n" + BUNDLE,
        "error", "eta")  # fmt: skip
    add("export: design_bundle T=0.003 ros2=False",
        CLEAN + "_b = design_bundle(50.0, 1571.0, 0.003, 1e4, 3e4, eta=0.01, ros2=False)\n"
        + BUNDLE, "prop", "T")  # fmt: skip
    add("export: design_bundle T=0.003 (ros2: not a whole rate)",
        CLEAN + "_b = design_bundle(50.0, 1571.0, 0.003, 1e4, 3e4, eta=0.01)\n" + BUNDLE,
        "error", "T")  # fmt: skip

    kw = "m=50.0, b=1571.0, T=0.005, ke_min=1e4, ke_max=3e4, eta=0.02, sensor_cutoff=31.25"
    #: an existing folder and file, for out and force
    made = CLEAN + "(tmp / 'old').mkdir()\n(tmp / 'old' / 'keep').write_text('x')\n" \
        "(tmp / 'file').write_text('x')\n"  # fmt: skip
    # FileExistsError (documented) is re-raised as ValueError for the checker
    fe = "except FileExistsError as exc:\n    raise ValueError(str(exc)) from None\n"
    for label, bad in BAD.items():
        add(f"export: export_bundle out={label}",
            made + f"_b = export_bundle({bad}, {kw})\n" + BUNDLE, "prop", "out")
        expect = ("ok",) if label == "bool" else ("error", "force")
        add(f"export: export_bundle force={label}",
            made + f"try:\n    _b = export_bundle(tmp / 'old', force={bad}, {kw})\n" + fe
            + BUNDLE, *expect)  # fmt: skip
    add("export: export_bundle out exists",
        made + f"try:\n    _b = export_bundle(tmp / 'old', {kw})\n" + fe + BUNDLE,
        "error", "out")  # fmt: skip
    add("export: export_bundle out is a file, force",
        made + f"_b = export_bundle(tmp / 'file', force=True, {kw})\n" + BUNDLE,
        "error", "out")  # fmt: skip
    add("export: export_bundle out under a file",
        made + f"_b = export_bundle(tmp / 'file' / 'sub', {kw})\n" + BUNDLE,
        "error", "out")  # fmt: skip
    add("export: export_bundle out under /proc",
        made + f"_b = export_bundle('/proc/fti_export', {kw})\n" + BUNDLE,
        "error", "out")  # fmt: skip
    add("export: export_bundle unknown option",
        made + f"_b = export_bundle(tmp / 'new', {kw}, colour=1)\n" + BUNDLE,
        "error", "colour")  # fmt: skip
    add("export: export_bundle no ke_max",
        made + "_b = export_bundle(tmp / 'new', m=50.0, b=1571.0, T=0.005, ke_min=1e4)\n"
        + BUNDLE, "error", "ke_max")  # fmt: skip
    # an error leaves nothing: neither the folder nor a temporary one beside it
    add("export: export_bundle eta above bound writes nothing",
        made + f"try:\n    _b = export_bundle(tmp / 'new', {kw.replace('0.02', '0.5')})\n"
        "except ValueError:\n"
        "    assert sorted(p.name for p in tmp.iterdir()) == ['file', 'old'], list(tmp.iterdir())\n"
        "    raise\n" + BUNDLE, "error", "eta")  # fmt: skip
    add("export: export_bundle force with an error keeps the old folder",
        made + f"try:\n    _b = export_bundle(tmp / 'old', force=True, "
        f"{kw.replace('0.02', '0.5')})\n"
        "except ValueError:\n"
        "    assert (tmp / 'old' / 'keep').read_text() == 'x'\n"
        "    assert sorted(p.name for p in tmp.iterdir()) == ['file', 'old'], list(tmp.iterdir())\n"
        "    raise\n" + BUNDLE, "error", "eta")  # fmt: skip
    add("export: export_bundle force replaces",
        made + f"_b = export_bundle(tmp / 'old', force=True, {kw})\n"
        "assert not (tmp / 'old' / 'keep').exists()\n" + BUNDLE, "ok")  # fmt: skip


def _build(add) -> None:
    code = LOOP + "code = c_controller(loop, 1e4, 3e4)\n"
    for label, bad in BAD.items():
        add(f"export: compile_c code={label}",
            code + f"_out = str(compile_c({bad}, tmp))", "prop", "code")  # fmt: skip
    for label, bad in FEW.items():
        add(f"export: load_c code={label}",
            code + f"_law = load_c({bad}, tmp).law()\n" + STEP, "prop", "code")  # fmt: skip
    # no compiler, or the compiler failing, is a RuntimeError (documented): re-raised as
    # ValueError for the checker, its message to name what was at fault
    rt = "except RuntimeError as exc:\n    raise ValueError(str(exc)) from None\n"
    names = {"directory": ("directory",), "cc": ("cc", "C compiler"), "flags": ("flags",)}
    for name in ("directory", "cc", "flags"):
        for label, bad in FEW.items():
            args = {"directory": "tmp / 'build'", "cc": "None", "flags": "CFLAGS"}
            args[name] = bad
            call = f"compile_c(code, {args['directory']}, cc={args['cc']}, flags={args['flags']})"
            add(f"export: compile_c {name}={label}",
                code + f"try:\n    _p = {call}\n" + rt + "_out = [_p.stat().st_size]",
                "prop", *names[name])  # fmt: skip
    add("export: compile_c cc=missing",
        code + "try:\n    _p = compile_c(code, tmp, cc='no-such-cc')\n" + rt + "_out = 0",
        "error", "cc", "C compiler")  # fmt: skip
    add("export: compile_c flags=--no-such-option",
        code + "try:\n    _p = compile_c(code, tmp, flags=('--no-such-option',))\n" + rt
        + "_out = 0", "error", "flags", "--no-such-option")  # fmt: skip
    add("export: compile_c flags=-O3 (a string)",
        code + "try:\n    _p = compile_c(code, tmp, flags='-O3')\n" + rt
        + "_out = [_p.stat().st_size]", "prop", "flags")  # fmt: skip
    add("export: compile_c directory=file",
        code + "(tmp / 'f').write_text('x')\n_out = str(compile_c(code, tmp / 'f'))",
        "error", "directory")  # fmt: skip
    add("export: compile_c twice", code + "_out = [compile_c(code, tmp) == compile_c(code, tmp)]",
        "ok")  # fmt: skip

    lib = code + "lib = load_c(code, tmp)\n"
    for name, err in (("eta", "ERR_GAIN"), ("contact_threshold", "ERR_THRESHOLD")):
        for label, bad in BAD.items():
            add(f"export: CLibrary.law {name}={label}",
                lib + f"_law = lib.law({name}={bad})\n" + STEP, "prop", name, err)
    for label, kw, err in (
        ("eta=bound", "eta=code.certificate.gain_bound", "ERR_GAIN"),
        ("m=60", "m=60.0", "ERR_IMPEDANCE"),
        ("b=1500", "b=1500.0", "ERR_IMPEDANCE"),
        ("T=0.001", "T=0.001", "ERR_RATE"),
        ("N=2", "N=2", "ERR_ADAPTATION"),
        ("N=2.5", "N=2.5", "N"),
        ("N=1e30", "N=10**30", "N"),
        ("unknown", "K=1.0", "K"),
    ):  # fmt: skip
        add(f"export: CLibrary.law {label}", lib + f"_law = lib.law({kw})\n" + STEP,
            "error", err)  # fmt: skip
    add("export: CLibrary.law eta below bound",
        lib + "_law = lib.law(eta=code.certificate.gain_bound * (1 - 1e-12))\n" + STEP, "ok")
    for arg, i in (("f_meas", 0), ("fd", 1), ("x", 2), ("xd", 3)):
        for label in ("nan", "inf"):
            args = ["10.0", "20.0", "0.001", "0.0"]
            args[i] = BAD[label]
            add(f"export: CLibrary.law step {arg}={label}",
                lib + f"_law = lib.law()\n_out = _law.step({', '.join(args)}, True)",
                "error", "ERR_INPUT")  # fmt: skip
    add("export: CLibrary.law on an offset export",
        CLEAN + "lp = LawLoop(AdmittanceLaw(50.0, 1.0, 12340.205, 0.005, joint_damping=0.0, "
        "filter_coefficient=1.0, eta=0.02), Sensor(None, 1))\n"
        "lib = load_c(c_controller(lp, 1e4, 3e4), tmp)\n_law = lib.law()\n" + STEP,
        "error", "JungLaw")  # fmt: skip
    offset = (CLEAN + "r = ros2_admittance(50.0, 1571.0, 0.005, 1e4, 3e4, eta=0.02)\n"
              "lib = load_c(r.offset, tmp)\n")  # fmt: skip
    for label, bad in FEW.items():
        add(f"export: CLibrary.admittance eta={label}",
            offset + f"_law = lib.admittance(eta={bad})\n" + STEP, "prop", "eta", "ERR_GAIN")
    add("export: CLibrary.admittance b_eff=1000",
        offset + "_law = lib.admittance(b_eff=1000.0)\n" + STEP, "error", "ERR_IMPEDANCE")
    add("export: CLibrary.admittance on a JungLaw export",
        lib + "_law = lib.admittance()\n" + STEP, "error", "re:offset")


def _cli(add) -> None:
    def argv(**over):
        args = dict(CLI_ARGS)
        for k, v in over.items():
            args[k] = v
        out = ["export"]
        for k, v in args.items():
            if v is not None:
                out += [k, v]
        return out + ["--out", "@OUT"]

    def call(label, argv_, *expect):
        text = ", ".join("str(tmp / 'deploy')" if a == "@OUT" else repr(a) for a in argv_)
        add(f"export: cli export {label}", CLI + f"_out = cli({text})", *expect)

    for opt in ("--m", "--b", "--rate", "--lam", "--eta", "--sensor-cutoff", "--zeta-min",
                "--contact-threshold"):  # fmt: skip
        for text in ("nan", "-1", "0", "x"):
            over = {opt: text}
            if opt == "--zeta-min":
                over["--eta"] = None  # zeta_min sets the design
            param = opt[2:].replace("-", "_")
            call(f"{opt} {text}", argv(**over), "prop", opt, rf"re:\b{param}\b")
    for text in ("x", "3e4:1e4", "0", "nan", "-1:1e4", "1e4:inf", "1e4:3e4:5e4"):
        call(f"--ke {text}", argv(**{"--ke": text}), "error", "--ke")
    for text in ("-1", "1.5", "x"):
        call(f"--sensor-delay {text}", argv(**{"--sensor-delay": text}), "error",
             "--sensor-delay", r"re:\bsensor_delay\b")  # fmt: skip
    for text in ("6", "-1", "x", "2.5"):
        call(f"--axis {text}", argv(**{"--axis": text}), "error", "--axis", r"re:\baxis\b")
    call("--update x", argv(**{"--update": "x"}), "error", "--update")
    call("--eta above bound", argv(**{"--eta": "0.5"}), "error", "--eta", r"re:\beta\b")
    call("--lam 0.0075", argv(**{"--lam": "0.0075"}), "error", "--lam", r"re:\blam\b")
    call("--rate 333 (T not exact)", argv(**{"--rate": "333"}), "ok")
    call("--rate 200.5", argv(**{"--rate": "200.5"}), "error", "--rate")
    call("--rate 200.5 --no-ros2", argv(**{"--rate": "200.5"}) + ["--no-ros2"], "ok")
    call("--zeta-min 0.99 (infeasible)", argv(**{"--zeta-min": "0.99", "--eta": None}),
         "error", "--zeta-min", r"re:\bzeta_min\b")  # fmt: skip
    call("designed", argv(**{"--eta": None}), "ok")
    call("no --m", [a for a in argv() if a not in ("--m", "50")], "error", "--m")
    call("--eta twice", argv() + ["--eta", "x"], "error", "--eta")
    # --out: an existing folder needs --force; a file or an unwritable place is an error
    exist = "(tmp / 'deploy').mkdir()\n(tmp / 'f').write_text('x')\n"
    text = ", ".join("str(tmp / 'deploy')" if a == "@OUT" else repr(a) for a in argv())
    add("export: cli export --out exists", CLI + exist + f"_out = cli({text})",
        "error", "--out")  # fmt: skip
    add("export: cli export --out exists --force",
        CLI + exist + f"_out = cli({text}, '--force')", "ok")
    for label, where in (("a file --force", "str(tmp / 'f')"),
                         ("under a file", "str(tmp / 'f' / 'sub')"),
                         ("under /proc", "'/proc/fti_export'")):  # fmt: skip
        text = ", ".join(where if a == "@OUT" else repr(a) for a in argv())
        add(f"export: cli export --out {label}", CLI + exist + f"_out = cli({text}, '--force')",
            "error", "--out", r"re:\bout\b")  # fmt: skip


def cases(add) -> None:
    """Add every case, each id prefixed "export: " (``--only "export: "`` runs them)."""
    _certify(add)
    _c_controller(add)
    _filter(add)
    _ros2(add)
    _bundles(add)
    _build(add)
    _cli(add)
