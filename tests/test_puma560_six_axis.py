"""The six-axis PUMA 560 (``puma560.nominal_arm6``/``true_arm6``, SerialArm objects)
against roboticstoolbox-python, the three-link model, and physics.

The reference is Corke's Robotics Toolbox for Python (an independent implementation):
its full ``Puma560()`` with friction removed (armature inertia G^2 Jm kept as in our
default), with the tool transform ``SE3.Tz(TOOL_LENGTH)`` so that its end frame is our
TCP.  The toolbox's ``gravload`` / ``rne`` return the torque that holds the arm, the
g(q) of Eq. (1) with the same sign.  The point-mass tool is checked against the
toolbox's ``payload(m, p)`` (``p`` in the frame of link 6, combined with link 6's mass,
centre of mass and inertia by the parallel-axis theorem) and against link 6 rebuilt
by hand.

Relative error of an array ``a`` against a reference ``b``: ``max|a - b| / max|b|``;
every comparison with an independent implementation must be below ``REL_TOL = 1e-9``
(the implementations agree to about 1e-15; the margin covers other BLAS/libm builds).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import roboticstoolbox as rtb  # a reference: missing must fail, not skip
from spatialmath import SE3

from fti_analysis.paper import puma560
from fti_analysis.paper.arm import Arm
from fti_analysis.paper.puma560 import TOOL_COM_Z, TOOL_LENGTH, TOOL_MASS, nominal_arm6, true_arm6
from fti_analysis.robot import SerialArm, Tool


def Arm6(links=puma560.LINKS6, tool_mass=0.0, tool_com=(0.0, 0.0, 0.0), tcp=(0.0, 0.0, 0.0)):  # noqa: N802
    """A PUMA 560 SerialArm with a point-mass tool (the arguments of the former Arm6)."""
    return SerialArm(links, tool=Tool(tool_mass, tuple(tool_com), tuple(tcp)))


def _coulomb(arm):
    return np.array([f.coulomb for f in arm.joint_friction])


def _viscous(arm):
    return np.array([f.viscous for f in arm.joint_friction])


N_SAMPLES = 100
REL_TOL = 1e-9
ZERO6 = np.zeros(6)
OFF_AXIS_COM = (0.03, -0.02, 0.12)  # a tool whose mass is off the z6 axis


def rel_err(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b)))


def toolbox_puma(tool_mass: float = 0.0, tool_com=(0.0, 0.0, 0.0), tcp: float = TOOL_LENGTH):
    robot = rtb.models.DH.Puma560()
    if tool_mass:
        # before nofriction(): the copy it makes keeps ee_links pointing at the original
        # robot's links, so payload() on the copy would change the original instead
        robot.payload(tool_mass, tool_com)
        assert robot.links[5].m == pytest.approx(0.09 + tool_mass)
    robot = robot.nofriction(coulomb=True, viscous=True)
    robot.tool = SE3.Tz(tcp)
    return robot


@pytest.fixture(scope="module")
def samples():
    rng = np.random.default_rng(20261213)
    qlim = puma560.qlim(puma560.LINKS6)
    q = rng.uniform(qlim[:, 0], qlim[:, 1], size=(N_SAMPLES, 6))
    qd = rng.uniform(-2.0, 2.0, size=(N_SAMPLES, 6))
    qdd = rng.uniform(-3.0, 3.0, size=(N_SAMPLES, 6))
    tau = rng.normal(0.0, 30.0, size=(N_SAMPLES, 6))
    wrench = rng.normal(0.0, 20.0, size=(N_SAMPLES, 6))
    return q, qd, qdd, tau, wrench


@pytest.fixture(scope="module")
def rtb6():
    return toolbox_puma()


# --- the data are the toolbox's -----------------------------------------------------
def test_links_friction_and_limits_are_the_toolbox_puma560():
    puma = rtb.models.DH.Puma560()
    assert len(puma560.LINKS6) == 6 and puma560.LINKS6[:3] == puma560.LINKS
    for ours, theirs in zip(puma560.LINKS6, puma.links, strict=True):
        assert (ours.a, ours.d, ours.alpha, ours.m) == (theirs.a, theirs.d, theirs.alpha, theirs.m)
        assert np.array_equal(ours.r, theirs.r) and ours.G == theirs.G and ours.Jm == theirs.Jm
        i_ours = np.array(ours.I)
        i_theirs = np.array(theirs.I)  # the toolbox stores the 3x3 tensor
        assert np.array_equal(np.diag(i_theirs), i_ours[:3])
        assert (i_theirs[0, 1], i_theirs[1, 2], i_theirs[0, 2]) == tuple(i_ours[3:])
    for ours, theirs in zip(puma560.FRICTION6, puma.links, strict=True):
        assert (ours.B, ours.tc_pos, ours.tc_neg) == (theirs.B, theirs.Tc[0], theirs.Tc[1])
    assert np.allclose(puma560.qlim(puma560.LINKS6), puma.qlim.T, rtol=1e-15)
    assert np.allclose(toolbox_puma().gravity, [0.0, 0.0, -puma560.GRAVITY])


def test_joint_friction_is_the_toolbox_friction_with_coulomb_averaged():
    # toolbox: tau_fric(qd) = -|G| (B |G| qd + Tc(sgn qd)); its odd part is our
    # coulomb sgn(qd) + viscous qd, its asymmetry (even part) is what we average away
    puma = rtb.models.DH.Puma560()
    coulomb, viscous = puma560.joint_friction6()
    for j, link in enumerate(puma.links):
        for v in (0.3, 1.7):
            odd = -(link.friction(v) - link.friction(-v)) / 2.0
            assert odd == pytest.approx(coulomb[j] + viscous[j] * v, rel=1e-12)
        assert -link.friction(1.0, coulomb=False) == pytest.approx(viscous[j], rel=1e-12)
    assert np.array_equal(_coulomb(true_arm6()), coulomb)
    assert np.array_equal(_viscous(true_arm6()), viscous)


def test_nominal_pose_points_the_tool_straight_down():
    arm = nominal_arm6()
    q = puma560.Q_NOMINAL6
    puma = rtb.models.DH.Puma560()
    assert np.array_equal(q, puma.qn * [1, 1, 1, 1, -1, 1])
    T = arm.fkine(q)
    assert np.allclose(T[:3, 2], [0.0, 0.0, -1.0], atol=1e-15)
    assert rel_err(arm.frames(q)[6], puma560.X_READY) < REL_TOL
    assert np.allclose(T[:3, 3], puma560.X_READY - [0.0, 0.0, TOOL_LENGTH], atol=1e-15)
    arm.check_limits(q)
    assert not q.flags.writeable


# --- against the toolbox -------------------------------------------------------------
def test_inertia_coriolis_gravity_match_toolbox(rtb6, samples):
    arm = nominal_arm6()
    q, qd, qdd = samples[:3]
    err_d = max(rel_err(arm.inertia(qi), rtb6.inertia(qi)) for qi in q)
    err_c = max(
        rel_err(arm.coriolis(qi, vi), rtb6.rne(qi, vi, ZERO6, gravity=np.zeros(3)))
        for qi, vi in zip(q, qd, strict=True)
    )
    err_g = max(rel_err(arm.gravity(qi), rtb6.gravload(qi)) for qi in q)
    err_h = max(
        rel_err(arm.h(qi, vi), rtb6.rne(qi, vi, ZERO6)) for qi, vi in zip(q, qd, strict=True)
    )
    err_id = max(
        rel_err(arm.inertia(qi) @ ai + arm.h(qi, vi), rtb6.rne(qi, vi, ai))
        for qi, vi, ai in zip(q, qd, qdd, strict=True)
    )
    assert max(err_d, err_c, err_g, err_h, err_id) < REL_TOL, (err_d, err_c, err_g, err_h, err_id)


def test_kinematics_match_toolbox(rtb6, samples):
    arm = nominal_arm6()
    q, qd = samples[:2]
    err_t = max(rel_err(arm.fkine(qi), rtb6.fkine(qi).A) for qi in q)
    err_j = max(rel_err(arm.jacobian(qi), rtb6.jacob0(qi)) for qi in q)
    err_jd = max(
        rel_err(arm.jdot_qdot(qi, vi), rtb6.jacob0_dot(qi, vi) @ vi)
        for qi, vi in zip(q[:30], qd[:30], strict=True)
    )
    six = rtb.models.DH.Puma560()
    err_w = max(rel_err(arm.frames(qi)[6], six.fkine(qi, end=six.links[3]).t) for qi in q)
    assert max(err_t, err_j, err_jd, err_w) < REL_TOL, (err_t, err_j, err_jd, err_w)


def test_forward_dynamics_matches_toolbox_accel_with_a_contact_wrench(rtb6, samples):
    arm = nominal_arm6()
    q, qd, _, tau, wrench = samples
    err = max(
        rel_err(
            arm.forward_dynamics(qi, vi, ti, wi),
            rtb6.accel(qi, vi, ti - rtb6.jacob0(qi).T @ wi),
        )
        for qi, vi, ti, wi in zip(q[:30], qd[:30], tau[:30], wrench[:30], strict=True)
    )
    assert err < REL_TOL


def _link6_with_tool(puma, tool_mass: float, com: np.ndarray):
    """The toolbox's link 6 with a point mass rigidly added (parallel axis, by hand)."""
    link = puma.links[5].copy()
    m6, r6 = link.m, np.asarray(link.r, dtype=float)
    m = m6 + tool_mass
    rc = (m6 * r6 + tool_mass * com) / m
    inertia = np.asarray(link.I, dtype=float)
    for mass, r in ((m6, r6), (tool_mass, com)):
        d = r - rc
        inertia = inertia + mass * (d @ d * np.eye(3) - np.outer(d, d))
    link.m, link.r, link.I = m, rc, inertia
    return link


@pytest.mark.parametrize("com", [(0.0, 0.0, TOOL_COM_Z), OFF_AXIS_COM], ids=["on-axis", "off-axis"])
def test_point_mass_tool_matches_toolbox_payload(samples, com):
    ours = Arm6(tool_mass=TOOL_MASS, tool_com=com, tcp=(0.0, 0.0, TOOL_LENGTH))
    ref = toolbox_puma(TOOL_MASS, com)
    puma = rtb.models.DH.Puma560()
    by_hand = rtb.DHRobot(
        [*puma.links[:5], _link6_with_tool(puma, TOOL_MASS, np.array(com))],
        tool=SE3.Tz(TOOL_LENGTH),
    ).nofriction(coulomb=True, viscous=True)
    q, qd, qdd = samples[:3]
    for other in (ref, by_hand):
        err_d = max(rel_err(ours.inertia(qi), other.inertia(qi)) for qi in q)
        err_g = max(rel_err(ours.gravity(qi), other.gravload(qi)) for qi in q)
        err_id = max(
            rel_err(ours.inertia(qi) @ ai + ours.h(qi, vi), other.rne(qi, vi, ai))
            for qi, vi, ai in zip(q, qd, qdd, strict=True)
        )
        assert max(err_d, err_g, err_id) < REL_TOL, (err_d, err_g, err_id)


def test_true_plant_is_the_tool_and_friction_on_the_nominal_model(samples):
    true, nominal = true_arm6(), nominal_arm6()
    assert true.tool.mass == TOOL_MASS and list(true.tool.com) == [0.0, 0.0, TOOL_COM_Z]
    assert true.tool.tcp == nominal.tool.tcp
    q, qd = samples[:2]
    eps = 1e-6
    for qi in q[:20]:
        # the tool adds m J_c^T J_c, J_c by central differences of the tool position
        pos = [
            Arm6(tcp=(0.0, 0.0, TOOL_COM_Z)).fkine(qi + s * eps * e)[:3, 3]
            for e in np.eye(6)
            for s in (1, -1)
        ]
        jc = np.column_stack([(pos[2 * k] - pos[2 * k + 1]) / (2 * eps) for k in range(6)])
        delta = true.inertia(qi) - nominal.inertia(qi)
        assert np.allclose(delta, TOOL_MASS * jc.T @ jc, rtol=1e-7, atol=1e-9)
    for vi in qd[:20]:
        f = true.friction(vi)
        assert np.array_equal(f, _coulomb(true) * np.sign(vi) + _viscous(true) * vi)
        assert np.all(f * vi > 0)  # friction dissipates at every moving joint
    assert np.array_equal(nominal.friction(qd[0]), ZERO6)
    assert np.array_equal(true.friction(ZERO6), ZERO6)


# --- wrist locked: the three-link model ---------------------------------------------
def test_wrist_locked_six_axis_model_is_the_three_link_model(samples):
    # massless wrist links and the tool as a point mass at the wrist centre (the origin
    # of frame 6): the first three joints see exactly Arm(tool_mass=...), whose end point
    # is the wrist centre; joints 1-3 have the same armature G^2 Jm in both models
    massless = tuple(
        dataclasses.replace(link, m=0.0, I=(0.0,) * 6, r=(0.0, 0.0, 0.0))
        for link in puma560.WRIST_LINKS
    )
    six = Arm6(links=puma560.LINKS + massless, tool_mass=4.0)
    three = Arm(tool_mass=4.0)
    assert np.array_equal(six.armature[:3], puma560.motor_inertia())
    q, qd = samples[:2]
    for qi, vi in zip(q, qd, strict=True):
        vi = np.r_[vi[:3], 0.0, 0.0, 0.0]
        errs = (
            rel_err(six.inertia(qi)[:3, :3], three.inertia(qi[:3])),
            rel_err(six.h(qi, vi)[:3], three.h(qi[:3], vi[:3])),
            rel_err(six.gravity(qi)[:3], three.gravity(qi[:3])),
            rel_err(six.coriolis(qi, vi)[:3], three.coriolis(qi[:3], vi[:3])),
            rel_err(six.frames(qi)[6], three.fkine(qi[:3])),  # frame 6's origin
            rel_err(six.fkine(qi)[:3, 3], three.fkine(qi[:3])),  # tcp at the wrist centre
            rel_err(six.jacobian(qi)[:3, :3], three.jacobian(qi[:3])),
            rel_err(six.jdot_qdot(qi, vi)[:3], three.jdot_qdot(qi[:3], vi[:3])),
        )
        assert max(errs) < REL_TOL, errs


# --- structure and physics -----------------------------------------------------------
@pytest.mark.parametrize("make", [nominal_arm6, true_arm6], ids=["nominal", "true"])
def test_inertia_symmetric_positive_definite(make, samples):
    arm = make()
    for qi in samples[0]:
        d = arm.inertia(qi)
        assert np.array_equal(d, d.T)
        # the smallest armature, G^2 Jm = 0.17 kg m^2 of joint 5, bounds the spectrum
        assert np.linalg.eigvalsh(d).min() > 0.17


@pytest.mark.parametrize("make", [nominal_arm6, true_arm6], ids=["nominal", "true"])
def test_power_identity_qd_ddot_minus_2c_qd_vanishes(make, samples):
    # q'^T (D' - 2C) q' = 0 for every q' (D' - 2C skew for the Christoffel C), with
    # D' = dD/dt along the motion by central differences
    arm = make()
    eps = 1e-6
    for qi, vi in zip(*samples[:2], strict=True):
        d_dot = (arm.inertia(qi + eps * vi) - arm.inertia(qi - eps * vi)) / (2 * eps)
        power = vi @ d_dot @ vi - 2.0 * vi @ arm.coriolis(qi, vi)
        assert abs(power) < 1e-7 * abs(vi @ d_dot @ vi) + 1e-9


def test_jdot_qdot_is_the_time_derivative_of_j_along_the_motion(samples):
    arm = true_arm6()
    eps = 1e-6
    for qi, vi in zip(*samples[:2], strict=True):
        fd = (arm.jacobian(qi + eps * vi) - arm.jacobian(qi - eps * vi)) @ vi / (2 * eps)
        assert np.allclose(arm.jdot_qdot(qi, vi), fd, rtol=1e-6, atol=1e-8)


def test_unchecked_functions_agree_with_the_checked_methods(samples):
    arm = true_arm6()
    terms, kin = arm.unchecked_functions()
    for qi, vi in zip(*samples[:2], strict=True):
        qt, vt = tuple(qi.tolist()), tuple(vi.tolist())
        d, h = terms(qt, vt)
        p, rot, jac, jdq = kin(qt, vt)
        assert len(d) == 36 and len(h) == 6 and len(p) == 3 and len(rot) == 9
        assert np.array_equal(np.reshape(d, (6, 6)), arm.inertia(qi))
        # terms' h (gravity baked in) against the general Newton-Euler function
        assert np.allclose(h, arm.coriolis(qi, vi) + arm.gravity(qi), rtol=1e-13, atol=1e-12)
        T = arm.fkine(qi)
        assert np.array_equal(p, T[:3, 3]) and np.array_equal(np.reshape(rot, (3, 3)), T[:3, :3])
        assert np.array_equal(np.reshape(jac, (6, 6)), arm.jacobian(qi))
        assert np.array_equal(jdq, arm.jdot_qdot(qi, vi))


def test_forward_dynamics_solves_equation_1_with_friction_and_wrench(samples):
    arm = true_arm6()
    q, qd, _, tau, wrench = samples
    for qi, vi, ti, wi in zip(q, qd, tau, wrench, strict=True):
        qdd = arm.forward_dynamics(qi, vi, ti, wi)
        lhs = arm.inertia(qi) @ qdd + arm.h(qi, vi) + arm.friction(vi)
        assert np.allclose(lhs, ti - arm.jacobian(qi).T @ wi, rtol=1e-12, atol=1e-10)


def test_a_downward_push_at_the_tip_is_what_the_joints_must_hold():
    # static: to press the surface with 20 N (wrench (0, 0, -20) on the environment),
    # tau = g + J^T w gives q'' = 0; J^T w from the virtual work of a vertical force
    arm = true_arm6()
    q = puma560.Q_NOMINAL6
    w = np.array([0.0, 0.0, -20.0, 0.0, 0.0, 0.0])
    tau = arm.gravity(q) + arm.jacobian(q).T @ w
    assert np.allclose(arm.forward_dynamics(q, ZERO6, tau, w), 0.0, atol=1e-12)
    eps = 1e-7
    for k in range(6):
        dz = (arm.fkine(q + eps * np.eye(6)[k])[2, 3] - arm.fkine(q - eps * np.eye(6)[k])[2, 3]) / (
            2 * eps
        )
        assert (arm.jacobian(q).T @ w)[k] == pytest.approx(-20.0 * dz, abs=1e-6)


def test_energy_is_conserved_in_free_motion():
    from scipy.integrate import solve_ivp

    arm = true_arm6(coulomb=ZERO6, viscous=ZERO6)
    terms, _ = arm.unchecked_functions()

    def rhs(_t, x):
        d, h = terms(tuple(x[:6].tolist()), tuple(x[6:].tolist()))
        return np.concatenate([x[6:], np.linalg.solve(np.reshape(d, (6, 6)), -np.array(h))])

    x0 = np.concatenate([puma560.Q_NOMINAL6, [0.5, -0.3, 0.8, 1.0, -0.7, 2.0]])
    t = np.linspace(0.0, 1.0, 101)
    sol = solve_ivp(rhs, (0.0, 1.0), x0, method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t)
    assert sol.success
    energy = np.array([arm.energy(x[:6], x[6:]) for x in sol.y.T])
    kinetic = energy - np.array([arm.potential_energy(x[:6]) for x in sol.y.T])
    assert kinetic.max() > 5.0  # the arm really falls and swings
    drift = np.max(np.abs(energy - energy[0]))
    assert drift / abs(energy[0]) < 1e-6 and drift / kinetic.max() < 1e-6


def test_potential_energy_gradient_is_the_gravity_torque(samples):
    arm = true_arm6()
    eps = 1e-6
    for qi in samples[0][:20]:
        grad = [
            (arm.potential_energy(qi + eps * e) - arm.potential_energy(qi - eps * e)) / (2 * eps)
            for e in np.eye(6)
        ]
        assert np.allclose(grad, arm.gravity(qi), rtol=1e-7, atol=1e-7)


# --- limits and inverse kinematics -------------------------------------------------
def test_ikine_round_trip_around_the_nominal_pose():
    arm = nominal_arm6()
    rng = np.random.default_rng(5)
    for _ in range(20):
        q = puma560.Q_NOMINAL6 + rng.uniform(-0.3, 0.3, 6)
        T = arm.fkine(q)
        sol = arm.ikine(T, puma560.Q_NOMINAL6)
        assert np.max(np.abs(arm.fkine(sol) - T)) < 1e-10
        assert np.allclose(sol, q, atol=1e-7)  # the same branch as the seed


def test_ikine_follows_the_experiment_path_along_x():
    # the Sec. VIII motion: 25 cm along x with the tool pointing down
    arm = nominal_arm6()
    T0 = arm.fkine(puma560.Q_NOMINAL6)
    q = puma560.Q_NOMINAL6
    for dx in np.linspace(-0.125, 0.125, 6):
        T = T0.copy()
        T[0, 3] += dx
        q = arm.ikine(T, q)
        assert np.max(np.abs(arm.fkine(q) - T)) < 1e-10


def test_ikine_reports_unreachable_and_out_of_limit_poses():
    arm = nominal_arm6()
    T = arm.fkine(puma560.Q_NOMINAL6)
    T[:3, 3] = (2.0, 0.0, 0.7)
    with pytest.raises(ValueError, match="out of reach: 2.119 m from joint 1"):
        arm.ikine(T, puma560.Q_NOMINAL6)
    q_out = np.array([0.0, 0.8, -2.5, 0.3, 1.9, 0.2])  # wrist pitch 108.9 deg > 100 deg
    with pytest.raises(ValueError, match="joint 5 .*outside its limits"):
        arm.ikine(arm.fkine(q_out), q_out)
    with pytest.raises(ValueError, match="rotation"):
        arm.ikine(np.diag([2.0, 1.0, 1.0, 1.0]), puma560.Q_NOMINAL6)


def test_check_limits_names_the_joint():
    arm = nominal_arm6()
    for j in range(6):
        q = np.array(puma560.Q_NOMINAL6)
        q[j] = arm.qlim[j, 1] + 0.01
        with pytest.raises(ValueError, match=f"joint {j + 1} "):
            arm.check_limits(q)


# --- bad input ---------------------------------------------------------------------
BAD = [
    (np.zeros(5), "shape"),
    (np.zeros((1, 6)), "shape"),
    ([0.0, 0.0, math.nan, 0.0, 0.0, 0.0], "finite"),
    ([0.0, 0.0, 0.0, math.inf, 0.0, 0.0], "finite"),
]


@pytest.mark.parametrize(("bad", "reason"), BAD)
@pytest.mark.parametrize(
    ("name", "call"),
    [
        ("q", lambda a, v: a.fkine(v)),
        ("q", lambda a, v: a.jacobian(v)),
        ("q", lambda a, v: a.inertia(v)),
        ("q", lambda a, v: a.gravity(v)),
        ("q", lambda a, v: a.check_limits(v)),
        ("qd", lambda a, v: a.coriolis(ZERO6, v)),
        ("qd", lambda a, v: a.h(ZERO6, v)),
        ("qd", lambda a, v: a.jdot_qdot(ZERO6, v)),
        ("qd", lambda a, v: a.friction(v)),
        ("tau", lambda a, v: a.forward_dynamics(ZERO6, ZERO6, v)),
        ("wrench", lambda a, v: a.forward_dynamics(ZERO6, ZERO6, ZERO6, v)),
        ("q0", lambda a, v: a.ikine(np.eye(4), v)),
    ],
)
def test_bad_vectors_raise_value_error_naming_the_argument(bad, reason, name, call):
    with pytest.raises(ValueError, match=rf"^{name} .*{reason}"):
        call(nominal_arm6(), bad)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"tool_mass": -1.0}, "mass"),
        ({"coulomb": -np.ones(6)}, "coulomb"),
        ({"viscous": np.ones(5)}, "viscous"),
    ],
)
def test_bad_plant_raises_value_error_naming_the_parameter(kwargs, match):
    with pytest.raises(ValueError, match=match):
        true_arm6(**kwargs)


def test_bad_pose_shape_raises():
    with pytest.raises(ValueError, match="T must be a 4x4"):
        nominal_arm6().ikine(np.eye(3), puma560.Q_NOMINAL6)
    with pytest.raises(TypeError, match="q must be a real number"):
        nominal_arm6().fkine("abc")
