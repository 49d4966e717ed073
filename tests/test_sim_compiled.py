"""The compiled simulator (``simulate(..., backend="compiled")``) against the Python loop.

The reference is the pure-Python loop: every array of every run is compared as its bit
pattern (``view(np.uint64)``: -0.0 against 0.0 and NaN count), for

* the 19 Sec. VII runs the claims use, with their metrics and parameters;
* both 20-s Sec. VIII experiments, JR3-like sensor with noise;
* a seven-joint URDF robot (roboticstoolbox's Panda written as a URDF and read back with
  the code-generating backend) with asymmetric Coulomb friction, a sensor with noise, a
  three-sample delay and quantisation, null-space damping and the computed-torque inner
  loop.

The session's shared runs (``section7_runs``, ``experiment_runs`` in ``conftest.py``) are
compiled runs (``backend="auto"``), so the Python references here are run here.

A run the C cannot finish as Python would (a divergence) is made again by the Python
loop, which gives its reason; a case the C does not cover runs the Python loop with a
warning that says why.  The tests fail (never skip) without cffi or a compiler: both are
in the ``dev`` extra and on CI.
"""

from __future__ import annotations

import dataclasses
import re
import warnings

import numpy as np
import pytest

from fti_analysis.controller import ForceTrackingController
from fti_analysis.env import Wall
from fti_analysis.paper import experiments as ex
from fti_analysis.paper.claims import CLAIM_RUNS
from fti_analysis.paper.runs import run
from fti_analysis.sensor import ForceSensor
from fti_analysis.sim import CompiledFallbackWarning, RecordFields, simulate


@pytest.fixture
def compiled_runs(monkeypatch):
    """How each simulate() of the test ended: "compiled", or the reason the Python loop ran
    (a catalogue result does not say which loop made it)."""
    from fti_analysis.sim import _simulate

    seen = []
    real = _simulate._try_compiled

    def spy(*args, **kwargs):
        out = real(*args, **kwargs)
        seen.append(out if isinstance(out, str) else "compiled")
        return out

    monkeypatch.setattr(_simulate, "_try_compiled", spy)
    return seen


def _bits(a) -> np.ndarray:
    a = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
    return a.view(np.uint64)


def _same(a, b, what: str) -> None:
    """Every array field of two results equal bit for bit, the rest equal."""
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if f.name in ("backend", "sim"):
            continue
        if isinstance(x, np.ndarray):
            assert x.shape == y.shape, (what, f.name)
            if x.dtype == bool:
                assert np.array_equal(x, y), (what, f.name)
            else:
                bad = np.nonzero(_bits(x) != _bits(y))
                assert bad[0].size == 0, (what, f.name, bad[0][:5])
        else:
            assert x == y, (what, f.name)


def test_every_section7_run_is_the_python_run_bit_for_bit(section7_runs, compiled_runs):
    for name in CLAIM_RUNS:
        with warnings.catch_warnings():
            warnings.simplefilter("error", CompiledFallbackWarning)
            res = run(name, backend="compiled")
        assert compiled_runs[-1] == "compiled", (name, compiled_runs[-1])
        _same(res, run(name, backend="python"), name)
        _same(section7_runs[name], res, name)  # the session's runs are these


def test_both_section8_experiments_are_the_python_runs_bit_for_bit(experiment_runs,
                                                                   compiled_runs):  # fmt: skip
    for name in ("exp_flat", "exp_curved"):
        with warnings.catch_warnings():
            warnings.simplefilter("error", CompiledFallbackWarning)
            res = ex.run_experiment(name, backend="compiled")
        assert compiled_runs[-1] == "compiled", (name, compiled_runs[-1])
        _same(res, ex.run_experiment(name, backend="python"), name)
        _same(experiment_runs[name], res, name)


def _panda(tmp_path):
    import roboticstoolbox as rtb

    from fti_analysis.robot import JointFriction, Tool, from_roboticstoolbox
    from fti_analysis.robot.interop import from_urdf, to_urdf

    dh = from_roboticstoolbox(rtb.models.DH.Panda())
    dh = dh.replace(tool=Tool(tcp=(0.0, 0.0, 0.1), mass=0.5))
    arm = from_urdf(to_urdf(dh, tmp_path / "panda.urdf"), "tcp", backend="codegen",
                    armature=dh.armature)  # fmt: skip
    friction = [JointFriction(1.0 + 0.2 * j, 0.3, 0.7 + 0.1 * j) for j in range(7)]
    return arm.replace(friction=friction)


def test_a_seven_joint_urdf_arm_with_friction_sensor_and_null_space_is_bit_for_bit(tmp_path):
    from fti_analysis.controller import ApproachReference
    from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT

    arm = _panda(tmp_path)
    assert arm.n == 7 and type(arm.links[0]).__name__ == "FrameLink"  # read from the URDF
    q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    T0 = arm.fkine(q0)
    wall = Wall((0, 0, 1), T0[:3, 3] - (0, 0, 0.004), ke=3e4)
    ref = ApproachReference(T0[:3, 3], T0[:3, :3], (0, 0, -1), 0.008, 0.4)
    sensor = ForceSensor(noise_std=0.2, delay_samples=3, resolution=0.01, seed=11)
    runs = []
    for backend in ("python", "compiled"):
        ctrl = ForceTrackingController(arm, IMPEDANCE_EXPERIMENT, ref, (0, 0, -1), fd=10.0,
                                       eta=0.02, inner="ct", damping=0.01)  # fmt: skip
        runs.append(simulate(arm, ctrl, wall, q0, 1.2, sensor=sensor, n_sub=4,
                             record=RecordFields("xr", "eo", "xd"), backend=backend))  # fmt: skip
        runs[-1] = (runs[-1], ctrl.state())
    (py, py_state), (cc, cc_state) = runs
    assert cc.backend["name"] == "compiled", cc.backend
    assert py.contact.any() and not py.diverged
    _same(cc, py, "panda")
    # the controller left as the Python steps leave it, bit for bit
    assert _bits(np.hstack([np.ravel(v) for v in cc_state])).tolist() == _bits(
        np.hstack([np.ravel(v) for v in py_state])).tolist()  # fmt: skip


def test_a_diverging_run_is_made_again_by_python_with_its_reason():
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = ex.build(exp)
    wall = Wall((0, 0, 1), (0, 0, 0.4), 1e10)
    res = simulate(plant, ctrl, wall, q0, 2.0, backend="compiled")
    plant, ctrl, q0 = ex.build(exp)
    ref = simulate(plant, ctrl, wall, q0, 2.0)
    assert res.diverged and res.reason == ref.reason and res.t_diverged == ref.t_diverged
    assert res.backend["name"] == "python" and "stopped" in res.backend["fallback"]
    _same(res, ref, "diverged")


def test_an_uncovered_case_warns_and_runs_python_and_auto_is_silent():
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = ex.build(exp)
    with pytest.warns(CompiledFallbackWarning, match="RecordFields"):
        res = simulate(plant, ctrl, exp.surface, q0, 0.05, record=lambda t, c: (t,),
                       backend="compiled")  # fmt: skip
    assert res.backend["name"] == "python"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = simulate(plant, ctrl, exp.surface, q0, 0.05, record=lambda t, c: (t,),
                       backend="auto")  # fmt: skip
    assert res.backend["name"] == "python" and "RecordFields" in res.backend["fallback"]
    with pytest.raises(ValueError, match="backend must be one of"):
        simulate(plant, ctrl, exp.surface, q0, 0.05, backend="numba")


def test_progress_sees_every_sample_once_and_a_second_run_opens_the_same_library():
    exp = ex.experiment("exp_flat")
    seen = []
    plant, ctrl, q0 = ex.build(exp)
    a = simulate(plant, ctrl, exp.surface, q0, 1.0, sensor=exp.sensor, backend="compiled",
                 progress=lambda t, d: seen.append(t))  # fmt: skip
    assert a.backend["name"] == "compiled"
    assert seen == [k * 0.005 for k in range(201)]
    plant, ctrl, q0 = ex.build(exp)
    b = simulate(plant, ctrl, exp.surface, q0, 1.0, sensor=exp.sensor)
    _same(a, b, "python")
    assert b.backend == {"name": "python"}
    plant, ctrl, q0 = ex.build(exp)
    c = simulate(plant, ctrl, exp.surface, q0, 1.0, sensor=exp.sensor, backend="compiled")
    assert c.backend["cache"] == "process" and c.backend["compile_s"] == 0.0
    # a run the C stops after reporting 256 samples: the Python rerun reports the rest only
    seen.clear()
    plant, ctrl, q0 = ex.build(exp)
    wall = Wall((0, 0, 1), plant.fkine(q0)[:3, 3] - (0, 0, 0.015), 1e9)  # diverges at 1.4 s
    d = simulate(plant, ctrl, wall, q0, 4.0, backend="compiled",
                 progress=lambda t, d: seen.append(t))  # fmt: skip
    assert d.diverged and d.backend["name"] == "python" and len(d.t) > 256
    assert seen == list(d.t)


def test_record_fields_are_what_the_callbacks_recorded():
    rec = RecordFields("xr", "eo")
    assert rec.width == 6 and rec == RecordFields("xr", "eo")
    with pytest.raises(ValueError, match="names must be among"):
        RecordFields("x")
    with pytest.raises(ValueError, match="must not repeat"):
        RecordFields("xd", "xd")
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = ex.build(exp)
    res = simulate(plant, ctrl, exp.surface, q0, 0.2, record=rec, backend="compiled")
    plant, ctrl, q0 = ex.build(exp)
    old = simulate(plant, ctrl, exp.surface, q0, 0.2,
                   record=lambda t, c: (*c.reference.floats(t)[0], *c.eo))  # fmt: skip
    assert res.backend["name"] == "compiled" and old.backend["name"] == "python"
    assert np.array_equal(_bits(res.extra), _bits(old.extra))


class _Counting(Wall):
    """A wall that counts its calls: a state the fallback must not disturb."""

    calls = 0

    def force(self, t, p, v):
        type(self).calls += 1
        return Wall.fast(self)(t, p, v)

    fast = None  # the simulator then calls force()


def test_what_the_compiled_loop_does_not_cover_runs_python_untouched():
    """A custom environment, a step set on the controller, a RecordFields subclass, a tiny
    f_max: each is refused before anything starts, and the Python run is the plain one."""
    exp = ex.experiment("exp_flat")

    class MilliFields(RecordFields):
        def __call__(self, t, controller):
            return tuple(1e3 * v for v in super().__call__(t, controller))

    cases = {
        "wall": dict(environment=_Counting((0, 0, 1), (0, 0, exp.surface.z0), 1e5)),
        "step": dict(patch=True),
        "record": dict(record=MilliFields("xd")),
        "f_max": dict(f_max=1e-300),
    }
    for what, case in cases.items():
        out = []
        for backend in ("python", "compiled"):
            plant, ctrl, q0 = ex.build(exp)
            if case.get("patch"):
                step = ctrl.step
                ctrl.step = lambda t, q, qd, F, _s=step: tuple(0.9 * v for v in _s(t, q, qd, F))
            _Counting.calls = 0
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                res = simulate(plant, ctrl, case.get("environment", exp.surface), q0, 0.3,
                               record=case.get("record"), f_max=case.get("f_max", 5000.0),
                               backend=backend)  # fmt: skip
            out.append((res, _Counting.calls, caught))
        (py, py_calls, _), (cc, cc_calls, caught) = out
        assert cc.backend["name"] == "python", what
        assert [type(w.message) for w in caught] == [CompiledFallbackWarning], what
        assert py_calls == cc_calls, what
        _same(cc, py, what)


def _bench_table(out: str) -> str:
    """The sweeps guide's table of benchmarks/results/bench_compiled.txt."""
    rows = ["| run | Python | compiled | speed-up | target |", "|---|---|---|---|---|"]
    pat = r"{}: python ([0-9.]+) s \(median [0-9.]+\), compiled ([0-9.]+) ms .*?; ([0-9.]+)x"
    for label, what, target in (
        ("exp_flat, 20 s, six-axis (simulate_experiment)", "a 20-s Sec. VIII run (six axes)",
         20),
        ("fig8, 6 s, three-link (simulate)", "a 6-s Sec. VII run, `simulate`", 20),
        ("fig8, 6 s, three-link (scenarios.run, with its metrics)",
         "the same, `scenarios.run` (metrics included)", 20),
    ):  # fmt: skip
        py, cc, x = re.search(pat.format(re.escape(label)), out).groups()
        rows.append(f"| {what} | {float(py):.2f} s | {float(cc):.1f} ms | {x}× | ≥ {target}× |")
    py, cc, x = re.search(
        r"end to end: python ([0-9.]+) s, compiled ([0-9.]+) s; ([0-9.]+)x", out
    ).groups()
    rows.append(f"| a 40-run Monte Carlo of `exp_flat` on 2 workers, end to end | {py} s | "
                f"{cc} s | {x}× | ≥ 15× |")  # fmt: skip
    cold = dict(re.findall(r"cold: (\w+) \(\d joints\): compiled, compile ([0-9.]+) s", out))
    warm = re.findall(r"warm: \w+ \(\d joints\): disk, compile 0.00 s, open ([0-9.]+) ms", out)
    return "\n".join(rows) + (
        f"\n\nCompiling is apart: {cold['exp_flat']} s for the six-axis library and "
        f"{cold['fig8']} s for the three-link one on an empty cache; a library on disk opens in "
        f"{min(map(float, warm)):.0f}–{max(map(float, warm)):.0f} ms. Libraries are kept in "
        "`$TMPDIR/fti-analysis-sim-<uid>` (or `$FTI_ANALYSIS_C_CACHE`), named by a hash of "
        "their source, the compiler and the flags; the parameters are data, so a Monte Carlo "
        "shares one library, which `montecarlo` builds before its workers start."
    )


def test_the_sweeps_guide_quotes_the_committed_benchmark():
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    out = (root / "benchmarks" / "results" / "bench_compiled.txt").read_text(encoding="utf-8")
    guide = (root / "docs" / "guide" / "sweeps.md").read_text(encoding="utf-8")
    block = guide.split("<!-- compiled-bench:start -->\n")[1]
    block = block.split("<!-- compiled-bench:end -->")[0]
    assert block.strip() == _bench_table(out)
    # the targets of the table, met on the committed run
    speedups = [float(x) for x in re.findall(r"; ([0-9.]+)x", out)]
    assert len(speedups) == 4 and min(speedups[:3]) >= 20 and speedups[3] >= 15


def test_without_cffi_the_message_names_the_extra(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "cffi", None)  # import cffi raises ImportError
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = ex.build(exp)
    with pytest.warns(CompiledFallbackWarning, match=r"pip install 'fti-analysis\[fast\]'"):
        res = simulate(plant, ctrl, exp.surface, q0, 0.05, backend="compiled")
    assert res.backend["name"] == "python" and "cffi" in res.backend["fallback"]
