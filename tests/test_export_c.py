"""The exported C law: compiled with the strict flags, equal to the Python law bit for bit.

References: the Python laws (:class:`JungLaw`, :class:`AdmittanceLaw`) the code was
generated from, stepped on the same inputs and in the simulator's closed loop
(the Fig. 8 crack on the three-link arm, the curved-surface experiment of Sec. VIII on
the six-axis PUMA 560); the certificate's bound against :class:`ForceLoop`, a separate
construction of the paper's loop.  A missing compiler or cffi fails these tests.
"""

import math
import re
import subprocess

import numpy as np
import pytest

from fti_analysis.controller.laws import AdmittanceLaw, DuanLaw, JungLaw, stiffness_for_damping
from fti_analysis.design import ForceLoop, LawLoop, Sensor
from fti_analysis.export import (
    CFLAGS,
    ERRORS,
    c_controller,
    certify,
    compile_c,
    find_compiler,
    load_c,
)

SEC8 = dict(m=50.0, b=1571.0, T=0.005)
JR3 = Sensor(31.25, 1)


@pytest.fixture(scope="module")
def sec8_code():
    law = JungLaw(SEC8["m"], SEC8["b"], 0.02, SEC8["T"])
    return c_controller(LawLoop(law, JR3), 1e4, 3e4)


def _inputs(rng, n, fd=20.0, thr=1.0):
    """Seeded tick inputs: pressing forces around f_d, some below the threshold, some at it."""
    f = fd + 5.0 * rng.standard_normal(n)
    off = rng.random(n) < 0.25
    f[off] = rng.random(off.sum()) * thr
    f[rng.random(n) < 0.02] = thr  # exactly at the threshold: not in contact (f > thr)
    x = 1e-3 * rng.standard_normal(n)
    xd = 1e-2 * rng.standard_normal(n)
    return f, x, xd


# -- the build ------------------------------------------------------------------------------


def test_source_uses_math_h_only_and_no_globals(sec8_code, tmp_path):
    includes = set(re.findall(r"#include\s*[<\"]([^>\"]+)[>\"]", sec8_code.source))
    assert includes == {"math.h", "fti_jung.h"}
    assert set(re.findall(r"#include\s*<([^>]+)>", sec8_code.header)) == {"math.h"}
    lib = compile_c(sec8_code, tmp_path)
    defined = subprocess.run(["nm", "-D", "--defined-only", str(lib)], capture_output=True,
                             text=True, check=True).stdout.split("\n")  # fmt: skip
    syms = {ln.split()[-1]: ln.split()[-2] for ln in defined if ln.strip()}
    ours = {k: v for k, v in syms.items() if k.startswith("fti_jung")}
    # four functions in the text section, no data (no globals, no statics)
    assert ours == {f"fti_jung_{n}": "T" for n in ("default_params", "init", "reset", "step")}
    assert not [k for k, v in syms.items() if v in "BDdbRr" and not k.startswith("_")]
    undefined = subprocess.run(["nm", "-D", "--undefined-only", str(lib)], capture_output=True,
                               text=True, check=True).stdout  # fmt: skip
    for alloc in ("malloc", "calloc", "realloc", "free", "printf"):
        assert not re.search(rf"\b{alloc}\b", undefined), alloc


def test_api_from_a_c_program_compiled_with_the_strict_flags(sec8_code, tmp_path):
    """A user's translation unit: init refuses what is outside the certificate."""
    sec8_code.write(tmp_path)
    main = tmp_path / "main.c"
    main.write_text(
        "#include <stdio.h>\n#include \"fti_jung.h\"\n"
        "static int init_with(fti_jung_params p)\n"
        "{ fti_jung_state s; return fti_jung_init(&s, &p); }\n"
        "int main(void) {\n"
        "    fti_jung_params p, q; fti_jung_state s; fti_jung_command c;\n"
        "    fti_jung_default_params(&p);\n"
        "    printf(\"ok %d\\n\", init_with(p));\n"
        "    q = p; q.eta = FTI_JUNG_ETA_MAX; printf(\"eta_max %d\\n\", init_with(q));\n"
        "    q = p; q.eta = -1e-300; printf(\"eta_neg %d\\n\", init_with(q));\n"
        "    q = p; q.eta = 0.0; printf(\"eta_zero %d\\n\", init_with(q));\n"
        "    q = p; q.T = 0.001; printf(\"rate %d\\n\", init_with(q));\n"
        "    q = p; q.N = 2; printf(\"lam %d\\n\", init_with(q));\n"
        "    q = p; q.b = 1570.0; printf(\"b %d\\n\", init_with(q));\n"
        "    q = p; q.contact_threshold = -1.0; printf(\"thr %d\\n\", init_with(q));\n"
        "    printf(\"null %d\\n\", fti_jung_init(0, &p));\n"
        "    fti_jung_init(&s, &p);\n"
        "    printf(\"step %d\\n\", fti_jung_step(&s, 10.0, 20.0, 0.0, 0.0, &c));\n"
        "    printf(\"acc %.17g\\n\", c.acc);\n"
        "    return 0;\n}\n",
        encoding="utf-8",
    )
    exe = tmp_path / "main"
    subprocess.run([find_compiler(), *CFLAGS, "-O2", "-o", str(exe), str(main),
                    str(tmp_path / "fti_jung.c"), "-lm"], check=True)  # fmt: skip
    out = dict(ln.split() for ln in subprocess.run([str(exe)], capture_output=True, text=True,
                                                    check=True).stdout.splitlines())  # fmt: skip
    e = ERRORS
    assert {k: int(v) for k, v in out.items() if k != "acc"} == {
        "ok": e["OK"], "eta_max": e["ERR_GAIN"], "eta_neg": e["ERR_GAIN"], "eta_zero": e["OK"],
        "rate": e["ERR_RATE"], "lam": e["ERR_ADAPTATION"], "b": e["ERR_IMPEDANCE"],
        "thr": e["ERR_THRESHOLD"], "null": e["ERR_NULL"], "step": e["OK"],
    }  # fmt: skip
    assert float(out["acc"]) == JungLaw(50.0, 1571.0, 0.02, 0.005).step(10.0, 20.0, 0.0, 0.0)


def test_compile_failure_and_missing_compiler_are_clear_errors(sec8_code, tmp_path):
    with pytest.raises(RuntimeError, match="no C compiler found"):
        find_compiler("no-such-compiler-xyz")
    with pytest.raises(RuntimeError, match="failed with status"):
        compile_c(sec8_code, tmp_path, flags=(*CFLAGS, "-DFTI_JUNG_H", "-Dfti_jung_params=int"))


# -- the step, tick by tick --------------------------------------------------------------


@pytest.mark.parametrize("update,N", [("literal", 1), ("literal", 5), ("immediate", 1),
                                      ("immediate", 4)])  # fmt: skip
def test_step_equals_the_python_law(update, N):
    T = 0.001
    law = JungLaw(1.0, 440.0, 0.3, T, N * T, update)
    lib = load_c(c_controller(LawLoop(law), 4e4, 8e4, contact_threshold=1.0))
    claw = lib.law()
    rng = np.random.default_rng([29, N, len(update)])
    f, x, xd = _inputs(rng, 3000)
    ref = JungLaw(1.0, 440.0, 0.3, T, N * T, update)
    n_contact = 0
    for i in range(f.size):
        contact = bool(f[i] > 1.0)
        n_contact += contact
        a = ref.step(f[i], 20.0, x[i], xd[i], contact)
        assert claw.step(f[i], 20.0, x[i], xd[i], contact) == a
        assert claw.omega == ref.omega
        if update == "literal":
            assert claw.err_prev == ref.err_prev
        last = claw.last
        assert last["contact"] is contact
        assert last["vel"] == xd[i] + a * T
        assert last["pos"] == x[i] + xd[i] * T + 0.5 * a * T * T
    assert claw.contact_mismatches == 0
    assert 0 < n_contact < f.size and claw.omega != 0.0
    # state round trip: set_state, then the same next command
    st = ref.state()
    claw.set_state(st)
    assert claw.state() == st
    assert claw.step(21.0, 20.0, 0.0, 0.01) == ref.step(21.0, 20.0, 0.0, 0.01)


def test_init_and_step_refusals_through_cffi(sec8_code):
    lib = load_c(sec8_code)
    cert = sec8_code.certificate
    with pytest.raises(ValueError, match=r"returned -6 \(ERR_GAIN\)"):
        lib.law(eta=cert.gain_bound)
    with pytest.raises(ValueError, match="ERR_GAIN"):
        lib.law(eta=math.nan)
    with pytest.raises(ValueError, match="ERR_THRESHOLD"):
        lib.law(contact_threshold=math.inf)
    with pytest.raises(TypeError, match="unknown parameter 'lam'"):
        lib.law(lam=0.01)
    law = lib.law(eta=0.5 * cert.gain_bound)
    law.step(25.0, 20.0, 0.0, 0.0)
    law.step(25.0, 20.0, 0.0, 0.0)
    before = law.state()
    for bad in (math.nan, math.inf):
        with pytest.raises(ValueError, match="ERR_INPUT"):
            law.step(bad, 20.0, 0.0, 0.0)
    assert law.state() == before  # a refused tick leaves the state unchanged
    # a zeroed state (never initialised) is refused
    s = lib.ffi.new("fti_jung_state *")
    out = lib.ffi.new("fti_jung_command *")
    assert lib.fn("step")(s, 1.0, 2.0, 0.0, 0.0, out) == ERRORS["ERR_UNINIT"]
    assert lib.fn("reset")(s) == ERRORS["ERR_UNINIT"]


# -- the certificate ------------------------------------------------------------------------


def test_certificate_bound_against_forceloop_and_refusals():
    for update, lam in (("literal", 0.005), ("immediate", 0.025)):
        loop = LawLoop(JungLaw(50.0, 1571.0, 0.01, 0.005, lam, update), JR3)
        c = certify(loop, 1e4, 3e4)
        ref, _ = ForceLoop(50.0, 1571.0, lam, T=0.005, update=update,
                           sensor=JR3).eta_bound_over(1e4, 3e4)  # fmt: skip
        assert c.gain_bound == pytest.approx(ref, rel=1e-9)
        assert c.gain_margin == pytest.approx(ref / 0.01, rel=1e-9)
        assert 0.0 < c.spectral_radius < 1.0 and c.N == round(lam / 0.005)
        # the bound is what init checks: the literal in the header reads back to it
        code = c_controller(loop, 1e4, 3e4)
        m = re.search(r"#define FTI_JUNG_ETA_MAX (\S+)", code.header)
        assert float(m.group(1)) == c.gain_bound
        with pytest.raises(ValueError, match="not below its certified bound"):
            c_controller(LawLoop(loop.law.with_gain(1.001 * ref), JR3), 1e4, 3e4)
    with pytest.raises(TypeError, match="exports the paper's law"):
        c_controller(LawLoop(DuanLaw(50.0, 1571.0, 0.01, 0.005)), 1e4, 3e4)
    with pytest.raises(TypeError, match="exports the paper's law"):
        c_controller(LawLoop(AdmittanceLaw(50.0, 1.0, 100.0, 0.005)), 1e4, 3e4)
    with pytest.raises(ValueError, match="prefix"):
        c_controller(LawLoop(JungLaw(50.0, 1571.0, 0.01, 0.005)), 1e4, 3e4, prefix="Bad-name")


# -- the closed loop: the C law in place of the Python law -------------------------------


def _same_run(a, b, names=("t", "q", "qd", "tau", "omega", "f_press", "contact")):
    for name in names:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and np.array_equal(x, y), name


def test_fig8_crack_bit_for_bit(section7_runs):
    from fti_analysis.paper import scenarios

    sc = scenarios.SCENARIOS["fig8"]
    law = JungLaw(sc.gains.m[0], sc.gains.b[0], sc.eta, sc.T, sc.lam)
    # certified over the run's stiffnesses (51): 4e4 N/m, then 8e4 N/m
    claw = load_c(c_controller(LawLoop(law), 4e4, 8e4)).law()
    res = scenarios.run("fig8", law=claw)
    ref = section7_runs["fig8"]  # the paper's controller, its own (41)/(17) path
    _same_run(ref, res)
    assert claw.contact_mismatches == 0
    assert np.abs(ref.omega).max() > 1e-3  # the adaptation acted
    assert res.metrics == ref.metrics


def test_sec8_six_axis_experiment_bit_for_bit(experiment_runs):
    from fti_analysis.paper import experiments

    exp = experiments.experiment("exp_curved")
    _, ctrl, _ = experiments.build(exp)
    law = ctrl.law  # the controller's own JungLaw: m, b, eta, T, lam of the experiment
    assert isinstance(law, JungLaw) and law.eta == 0.02
    claw = load_c(c_controller(LawLoop(law, Sensor.from_force_sensor(exp.sensor)),
                               1e4, 3e4)).law()  # fmt: skip
    res = experiments.run_experiment(exp, law=claw)
    ref = experiment_runs["exp_curved"]
    _same_run(ref.sim if hasattr(ref, "sim") else ref, res.sim if hasattr(res, "sim") else res,
              ("t", "q", "qd", "tau", "omega", "f", "f_meas", "contact"))  # fmt: skip
    assert claw.contact_mismatches == 0


# -- the ros2 offset: the stock law driven by the C offset --------------------------------


@pytest.mark.parametrize("update", ["literal", "immediate"])
def test_offset_with_stock_law_equals_the_analysed_combination(update):
    T, m, b = 0.005, 50.0, 1571.0
    S = stiffness_for_damping(b, m, 1.0)
    analysed = AdmittanceLaw(m, 1.0, S, T, joint_damping=0.0, filter_coefficient=0.6,
                             eta=0.05, lam=2 * T, update=update)  # fmt: skip
    loop = LawLoop(analysed, Sensor(None, 1))
    lib = load_c(c_controller(loop, 1e4, 3e4))
    deployed = lib.admittance()
    assert deployed.stock.eta is None and deployed.form().states == analysed.form().states
    # tick by tick on seeded inputs
    rng = np.random.default_rng([30, len(update)])
    f, x, xd = _inputs(rng, 2000)
    ref = AdmittanceLaw(**analysed.params())
    for i in range(f.size):
        c = bool(f[i] > 1.0)
        assert deployed.step(f[i], 20.0, x[i], xd[i], c) == ref.step(f[i], 20.0, x[i], xd[i], c)
        assert deployed.offset == ref.offset
    assert deployed.contact_mismatches == 0 and ref.offset != 0.0
    assert deployed.state() == ref.state()  # the analysed law's state layout
    deployed.set_state(ref.state())
    assert deployed.step(25.0, 20.0, 0.0, 0.0) == ref.step(25.0, 20.0, 0.0, 0.0)
    # and in the closed loop from the approach through the impact
    deployed.reset()
    a = loop.approach_response(2e4, duration=1.0)
    b_ = LawLoop(deployed, Sensor(None, 1)).approach_response(2e4, duration=1.0)
    for name in ("t", "force", "measured", "position", "contact"):
        assert np.array_equal(getattr(a, name), getattr(b_, name)), name
    assert a.outcome == b_.outcome
