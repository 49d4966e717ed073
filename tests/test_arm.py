"""The Arm model against roboticstoolbox-python, its structure, its physics and bad input.

The reference is Corke's Robotics Toolbox for Python (an independent implementation):
a 3-link ``DHRobot`` made of ``Puma560().links[:3]`` (friction removed, its armature
inertia G^2 Jm kept as in our default), with the tool transform ``SE3.Tz(d4)`` so that
its end point is the wrist centre.  The toolbox's ``gravity`` is the acceleration
vector ``[0, 0, -9.81]`` and its ``gravload`` / ``rne`` return the torque that holds
the arm, which is the g(q) of Eq. (1) with the same sign.

Relative error of an array ``a`` against a reference ``b``: ``max|a - b| / max|b|``.
"""

from __future__ import annotations

import numpy as np
import pytest

from fti_analysis import puma560
from fti_analysis.arm import nominal_arm

rtb = pytest.importorskip("roboticstoolbox")
SE3 = pytest.importorskip("spatialmath").SE3

N_SAMPLES = 100
REL_TOL = 1e-9


def rel_err(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b)))


@pytest.fixture(scope="module")
def rtb_arm():
    puma = rtb.models.DH.Puma560()
    arm3 = rtb.DHRobot(puma.links[:3], tool=SE3.Tz(puma.links[3].d), name="puma3")
    return arm3.nofriction(coulomb=True, viscous=True)


@pytest.fixture(scope="module")
def samples():
    rng = np.random.default_rng(20260412)
    qlim = puma560.qlim()
    q = rng.uniform(qlim[:, 0], qlim[:, 1], size=(N_SAMPLES, 3))
    qd = rng.uniform(-2.0, 2.0, size=(N_SAMPLES, 3))
    return q, qd


@pytest.fixture(scope="module")
def arm():
    return nominal_arm()


def test_toolbox_model_is_the_one_we_transcribed(rtb_arm):
    # the reference really is the PUMA 560 with the same numbers and gravity
    assert np.allclose(rtb_arm.gravity, [0.0, 0.0, -puma560.GRAVITY])
    for ours, theirs in zip(puma560.LINKS, rtb_arm.links, strict=True):
        assert (ours.a, ours.d, ours.alpha, ours.m) == (theirs.a, theirs.d, theirs.alpha, theirs.m)
        assert np.allclose(ours.r, theirs.r) and ours.G == theirs.G and ours.Jm == theirs.Jm
        assert np.all(theirs.B == 0) and np.all(theirs.Tc == 0)  # friction removed
    assert np.allclose(puma560.qlim(), rtb_arm.qlim.T)
    assert rtb.models.DH.Puma560().links[3].d == puma560.D4


def test_inertia_matches_toolbox(arm, rtb_arm, samples):
    q, _ = samples
    err = max(rel_err(arm.inertia(qi), rtb_arm.inertia(qi)) for qi in q)
    assert err < REL_TOL


def test_coriolis_matches_toolbox(arm, rtb_arm, samples):
    q, qd = samples
    zero = np.zeros(3)
    err = max(
        rel_err(arm.coriolis(qi, vi), rtb_arm.rne(qi, vi, zero, gravity=zero))
        for qi, vi in zip(q, qd, strict=True)
    )
    assert err < REL_TOL


def test_gravity_matches_toolbox(arm, rtb_arm, samples):
    q, _ = samples
    err = max(rel_err(arm.gravity(qi), rtb_arm.gravload(qi)) for qi in q)
    assert err < REL_TOL


def test_full_inverse_dynamics_matches_toolbox_rne(arm, rtb_arm, samples):
    # D q'' + C q' + g against rne(q, q', q'') with gravity, one random q'' per sample
    q, qd = samples
    rng = np.random.default_rng(7)
    qdd = rng.uniform(-3.0, 3.0, size=q.shape)
    err = max(
        rel_err(arm.inertia(qi) @ ai + arm.h(qi, vi), rtb_arm.rne(qi, vi, ai))
        for qi, vi, ai in zip(q, qd, qdd, strict=True)
    )
    assert err < REL_TOL


def test_wrist_centre_kinematics_match_toolbox(arm, rtb_arm, samples):
    q, _ = samples
    six = rtb.models.DH.Puma560()
    err_fk = max(rel_err(arm.fkine(qi), rtb_arm.fkine(qi).t) for qi in q)
    # the same point of the 6-link robot: origin of its frame 4 (the wrist centre)
    err_fk6 = max(
        rel_err(arm.fkine(qi), six.fkine(np.r_[qi, 0.0, 0.0, 0.0], end=six.links[3]).t) for qi in q
    )
    err_j = max(rel_err(arm.jacobian(qi), rtb_arm.jacob0(qi)[:3]) for qi in q)
    assert err_fk < REL_TOL and err_fk6 < REL_TOL and err_j < REL_TOL


def test_jdot_qdot_matches_toolbox(arm, rtb_arm, samples):
    q, qd = samples
    err = max(
        rel_err(arm.jdot_qdot(qi, vi), rtb_arm.jacob0_dot(qi, vi)[:3] @ vi)
        for qi, vi in zip(q, qd, strict=True)
    )
    assert err < REL_TOL


def test_ready_pose_constant_is_the_toolbox_nominal_pose(arm, rtb_arm):
    six = rtb.models.DH.Puma560()
    assert np.allclose(puma560.Q_READY, six.qn[:3])
    assert rel_err(arm.fkine(puma560.Q_READY), rtb_arm.fkine(puma560.Q_READY).t) < REL_TOL
    assert rel_err(puma560.X_READY, rtb_arm.fkine(puma560.Q_READY).t) < REL_TOL
    assert 0.5 < puma560.X_READY[0] < 0.65
    assert np.linalg.cond(arm.jacobian(puma560.Q_READY)) < 5.0
    arm.check_limits(puma560.Q_READY)
