"""PUMA 560 data against the toolbox's source, and the cached generated code against a fresh one."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest
import roboticstoolbox as rtb  # a reference: missing must fail, not skip

from fti_analysis._generated import puma560_arm3 as cached
from fti_analysis.paper import puma560


def test_links_are_the_toolbox_puma560_links_1_to_3():
    # every field of the transcription equals the toolbox's own value
    theirs = rtb.models.DH.Puma560().links[:3]
    for ours, link in zip(puma560.LINKS, theirs, strict=True):
        assert ours.d == link.d and ours.a == link.a and ours.alpha == link.alpha
        assert ours.m == link.m
        assert np.array_equal(ours.r, link.r)
        inertia = np.array(
            [
                [ours.I[0], ours.I[3], ours.I[5]],
                [ours.I[3], ours.I[1], ours.I[4]],
                [ours.I[5], ours.I[4], ours.I[2]],
            ]
        )
        assert np.array_equal(inertia, link.I)
        assert ours.Jm == link.Jm and ours.G == link.G
        assert np.allclose(ours.qlim, link.qlim, rtol=1e-15, atol=0)


def test_wrist_offset_and_gravity_are_the_toolbox_values():
    puma = rtb.models.DH.Puma560()
    assert puma560.D4 == puma.links[3].d
    assert np.array_equal(puma.gravity, [0.0, 0.0, -puma560.GRAVITY])
    assert puma560.LINKS[0].d == pytest.approx(26.45 * 0.0254, abs=1e-15)


def test_motor_inertia_is_gear_ratio_squared_times_armature_inertia():
    # e.g. joint 2: 107.815^2 * 200e-6 = 2.32481... kg m^2
    assert puma560.motor_inertia()[1] == pytest.approx(107.815**2 * 200e-6, rel=1e-15)
    assert np.all(puma560.motor_inertia() > 0.5)


def test_joint_limits_in_radians():
    lim = puma560.qlim()
    assert lim.shape == (3, 2)
    assert np.allclose(lim[1], [-math.pi / 4, 5 * math.pi / 4])
    assert np.all(lim[:, 0] < lim[:, 1])


def test_ready_pose_closed_form_is_consistent():
    assert np.all(np.isfinite(puma560.X_READY))
    assert puma560.X_READY[1] == -puma560.LINKS[2].d
    with pytest.raises(ValueError):
        puma560.Q_READY[0] = 1.0  # read-only constant


def test_links_are_frozen_and_the_digest_tracks_them():
    with pytest.raises(dataclasses.FrozenInstanceError):
        puma560.LINKS[1].m = 1.0  # type: ignore[misc]
    heavier = dataclasses.replace(puma560.LINKS[1], m=17.5)
    changed = (puma560.LINKS[0], heavier, puma560.LINKS[2])
    assert puma560.parameter_digest() == cached.PARAMETER_DIGEST
    assert puma560.parameter_digest(changed) != cached.PARAMETER_DIGEST


def test_regenerated_code_equals_the_committed_module():
    # a fresh derivation gives the same numbers; and the same text with the same sympy
    import sympy

    from fti_analysis.paper import arm

    source = arm.generate_source()
    if sympy.__version__ == cached.SYMPY_VERSION:
        assert source == arm.GENERATED_PATH.read_text()
    fresh: dict = {}
    exec(compile(source, "<fresh>", "exec"), fresh)
    rng = np.random.default_rng(5)
    for _ in range(20):
        q, qd = tuple(rng.uniform(-3, 3, 3)), tuple(rng.uniform(-2, 2, 3))
        p = (10.0, *rng.uniform(-0.5, 0.5, 3), 0.7, 2.3, 0.6, 9.81)
        for name in ("terms", "coriolis_matrix", "energy", "frames"):
            args = (q, qd, p) if name in ("terms", "coriolis_matrix", "energy") else (q, p)
            assert fresh[name](*args) == getattr(cached, name)(*args)


def test_generated_functions_compute_nothing_twice():
    # the alias pass of the generator: no right-hand side evaluated twice in a function
    # (``x0 = sin(q3)`` after ``s3 = sin(q3)``), no copies of a bare name (``dl12 = x11``),
    # no identically zero entry (``j31 = 0.0``) multiplied out, and the symmetric entries
    # of D computed once; in the old generated code each of these occurred
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(cached))
    functions = [node for node in tree.body if isinstance(node, ast.FunctionDef)]
    assert len(functions) == 17
    for fn in functions:
        rhs = [
            ast.unparse(node.value)
            for node in fn.body
            if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name)
        ]
        assert len(rhs) == len(set(rhs)), fn.name
        assert not [r for r in rhs if r.isidentifier() or r == "0.0"], fn.name
        (ret,) = [node for node in fn.body if isinstance(node, ast.Return)]
        atoms = ast.Name | ast.Constant
        work = [ast.unparse(e) for e in ret.value.elts if not isinstance(e, atoms)]
        assert len(work) == len(set(work)), fn.name


@pytest.mark.parametrize("offset", [None, (0.05, -0.02, 0.5)], ids=["wrist", "offset"])
def test_the_simulators_kernel_gives_terms_and_fkine_bit_for_bit(offset):
    # unchecked_functions evaluates D, h, J, J'q' and the wrist centre in one kernel
    # (terms_fkine): the same floats as the checked terms() and fkine(), and D exactly
    # symmetric
    from fti_analysis.paper.arm import true_arm

    arm = true_arm(tool_offset=offset)
    terms, kin = arm.unchecked_functions()
    rng = np.random.default_rng(11)
    for _ in range(300):
        q, qd = rng.uniform(-3.0, 3.0, 3), rng.uniform(-4.0, 4.0, 3)
        D, h, J, jdqd = arm.terms(q, qd)
        Du, hu = terms(q.tolist(), qd.tolist())
        p, _, Ju, jdu = kin(q.tolist(), qd.tolist())
        assert list(Du) == D.ravel().tolist() and list(hu) == h.tolist()
        assert list(Ju) == J.ravel().tolist() and list(jdu) == jdqd.tolist()
        assert list(p) == arm.fkine(q).tolist()
        assert np.array_equal(D, D.T)


def test_other_link_parameters_are_derived_at_run_time():
    # the toolbox's link 3 carrying 10 kg at the wrist centre, as data: equals true_arm's D
    from fti_analysis.paper.arm import Arm, true_arm

    l3 = puma560.LINKS[2]
    m = l3.m + 10.0
    rc = (l3.m * np.array(l3.r) + 10.0 * np.array([0.0, 0.0, puma560.D4])) / m
    inertia = np.diag(l3.I[:3])
    for mass, r in ((l3.m, np.array(l3.r)), (10.0, np.array([0.0, 0.0, puma560.D4]))):
        d = r - rc
        inertia = inertia + mass * (d @ d * np.eye(3) - np.outer(d, d))
    heavy3 = dataclasses.replace(
        l3,
        m=m,
        r=tuple(rc.tolist()),
        I=(*np.diag(inertia).tolist(), inertia[0, 1], inertia[1, 2], inertia[0, 2]),
    )
    arm = Arm((puma560.LINKS[0], puma560.LINKS[1], heavy3))
    q = np.array([0.3, 0.9, -2.1])
    assert np.allclose(arm.inertia(q), true_arm().inertia(q), rtol=1e-12, atol=1e-12)
    assert np.allclose(arm.gravity(q), true_arm().gravity(q), rtol=1e-12, atol=1e-12)


def test_importing_the_arm_does_not_import_sympy():
    code = "import sys, fti_analysis.paper.arm; print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
