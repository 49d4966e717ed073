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

import math

import numpy as np
import pytest
import roboticstoolbox as rtb  # a reference: missing must fail, not skip
from hypothesis import given, settings
from hypothesis import strategies as st
from spatialmath import SE3

from fti_analysis.paper import puma560
from fti_analysis.paper.arm import nominal_arm, true_arm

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


# --- the true plant: the tool as a point mass on link 3 ------------------------------
def _link3_with_tool(puma, tool_mass: float, offset: np.ndarray):
    """The toolbox's link 3 with a point mass rigidly added (parallel-axis theorem)."""
    link = puma.links[2].copy()
    m3, r3 = link.m, np.asarray(link.r, dtype=float)
    m = m3 + tool_mass
    rc = (m3 * r3 + tool_mass * offset) / m
    inertia = np.asarray(link.I, dtype=float)  # about link 3's own centre of mass
    for mass, r in ((m3, r3), (tool_mass, offset)):
        d = r - rc  # shift to the combined centre of mass
        inertia = inertia + mass * (d @ d * np.eye(3) - np.outer(d, d))
    link.m, link.r, link.I = m, rc, inertia
    return link


@pytest.mark.parametrize(
    "offset", [None, (0.05, -0.02, 0.5)], ids=["tool-at-wrist-centre", "tool-offset"]
)
def test_true_plant_matches_toolbox_with_tool_added_to_link_3(samples, offset):
    # independent check of the tool model: the toolbox arm whose link 3 carries the
    # 10 kg point mass (its mass, centre and inertia recomputed), friction removed
    puma = rtb.models.DH.Puma560()
    off = np.array([0.0, 0.0, puma560.D4]) if offset is None else np.array(offset)
    links = [puma.links[0], puma.links[1], _link3_with_tool(puma, 10.0, off)]
    ref = rtb.DHRobot(links, tool=SE3.Tz(puma560.D4)).nofriction(coulomb=True, viscous=True)
    ours = true_arm(tool_offset=offset)
    q, qd = samples
    zero = np.zeros(3)
    err_d = max(rel_err(ours.inertia(qi), ref.inertia(qi)) for qi in q)
    err_g = max(rel_err(ours.gravity(qi), ref.gravload(qi)) for qi in q)
    err_c = max(
        rel_err(ours.coriolis(qi, vi), ref.rne(qi, vi, zero, gravity=zero))
        for qi, vi in zip(q, qd, strict=True)
    )
    assert max(err_d, err_g, err_c) < REL_TOL


def test_true_minus_nominal_inertia_is_exactly_the_tool_term(samples):
    nominal = nominal_arm()
    for offset in (None, (0.05, -0.02, 0.5)):
        true = true_arm(tool_offset=offset)
        for qi in samples[0][:20]:
            # J_t by central differences of the tool position, independent of the code's J_t
            eps = 1e-6
            jt = np.column_stack(
                [
                    (true.tool_position(qi + eps * e) - true.tool_position(qi - eps * e))
                    / (2 * eps)
                    for e in np.eye(3)
                ]
            )
            delta = true.inertia(qi) - nominal.inertia(qi)
            assert np.allclose(delta, 10.0 * jt.T @ jt, rtol=1e-7, atol=1e-8)
            if offset is None:  # tool at the wrist centre: J_t = J, up to rounding
                jac = nominal.jacobian(qi)
                assert np.allclose(delta, 10.0 * jac.T @ jac, rtol=1e-13, atol=1e-13)


# --- structure ---------------------------------------------------------------------
@pytest.mark.parametrize("make", [nominal_arm, true_arm], ids=["nominal", "true"])
def test_inertia_symmetric_positive_definite(make, samples):
    arm = make()
    for qi in samples[0]:
        d = arm.inertia(qi)
        assert np.array_equal(d, d.T)
        assert np.linalg.eigvalsh(d).min() > 0.1  # armature inertia alone exceeds 0.57


@pytest.mark.parametrize("make", [nominal_arm, true_arm], ids=["nominal", "true"])
def test_ddot_minus_2c_is_skew_symmetric(make, samples):
    arm = make()
    eps = 1e-6
    for qi, vi in zip(*samples, strict=True):
        d_dot = (arm.inertia(qi + eps * vi) - arm.inertia(qi - eps * vi)) / (2 * eps)
        n = d_dot - 2.0 * arm.coriolis_matrix(qi, vi)
        assert np.max(np.abs(n + n.T)) < 1e-7 * np.max(np.abs(d_dot))
        assert np.allclose(arm.coriolis_matrix(qi, vi) @ vi, arm.coriolis(qi, vi), atol=1e-12)


_OFFSET_ARM = true_arm(tool_offset=(0.05, -0.02, 0.5))
angles = st.floats(-2 * math.pi, 2 * math.pi)
rates = st.floats(-5.0, 5.0)


@settings(max_examples=100, deadline=None)
@given(q=st.tuples(angles, angles, angles), qd=st.tuples(rates, rates, rates))
def test_skew_symmetry_and_positive_inertia_everywhere(q, qd):
    # D' - 2C skew and D > 0 at any state, not only within the limits (tool offset)
    arm = _OFFSET_ARM
    q, qd = np.array(q), np.array(qd)
    eps = 1e-6
    d_dot = (arm.inertia(q + eps * qd) - arm.inertia(q - eps * qd)) / (2 * eps)
    n = d_dot - 2.0 * arm.coriolis_matrix(q, qd)
    assert np.max(np.abs(n + n.T)) < 1e-7 * max(1.0, float(np.max(np.abs(d_dot))))
    assert np.linalg.eigvalsh(arm.inertia(q)).min() > 0.1


@pytest.mark.parametrize("offset", [None, (0.05, -0.02, 0.5)], ids=["wrist", "offset"])
def test_terms_agree_with_the_separate_functions(samples, offset):
    # at the wrist centre terms/h use the specialised code (J_t = J), else the general one
    arm = true_arm(tool_offset=offset)
    for qi, vi in zip(*samples, strict=True):
        d, h, jac, jdq = arm.terms(qi, vi)
        assert np.allclose(d, arm.inertia(qi), rtol=1e-14, atol=1e-14)
        assert np.allclose(h, arm.coriolis(qi, vi) + arm.gravity(qi), rtol=1e-13, atol=1e-12)
        assert np.allclose(jac, arm.jacobian(qi), rtol=1e-14, atol=1e-14)
        assert np.allclose(jdq, arm.jdot_qdot(qi, vi), rtol=1e-13, atol=1e-13)


def test_forward_dynamics_solves_equation_1_with_friction_and_external_torque(samples):
    arm = true_arm()
    rng = np.random.default_rng(3)
    for qi, vi in zip(*samples, strict=True):
        tau, tau_ext = rng.normal(0, 50, 3), rng.normal(0, 10, 3)
        qdd = arm.forward_dynamics(qi, vi, tau, tau_ext)
        lhs = arm.inertia(qi) @ qdd + arm.h(qi, vi) + arm.friction(vi)
        assert np.allclose(lhs, tau - tau_ext, rtol=1e-12, atol=1e-10)
        # tau_f = 5.0 sgn(q') + 8.0 q' of Sec. VII-A
        assert np.array_equal(arm.friction(vi), 5.0 * np.sign(vi) + 8.0 * vi)
    assert np.array_equal(nominal_arm().friction([1.0, -2.0, 3.0]), np.zeros(3))


def test_jdot_qdot_is_the_velocity_derivative_of_j_qdot(samples):
    # d/dt (J q') at q'' = 0 equals J' q': central difference along the motion
    arm = nominal_arm()
    eps = 1e-6
    for qi, vi in zip(*samples, strict=True):
        fd = (arm.jacobian(qi + eps * vi) - arm.jacobian(qi - eps * vi)) @ vi / (2 * eps)
        assert np.allclose(arm.jdot_qdot(qi, vi), fd, rtol=1e-6, atol=1e-8)


# --- physics -----------------------------------------------------------------------
@pytest.mark.parametrize(
    "arm",
    [nominal_arm(), true_arm(coulomb=0.0, viscous=0.0, tool_offset=(0.05, -0.02, 0.5))],
    ids=["nominal", "with-tool"],
)
def test_energy_is_conserved_without_friction_or_torque(arm):
    from scipy.integrate import solve_ivp

    zero = np.zeros(3)

    def rhs(_t, x):
        return np.concatenate([x[3:], arm.forward_dynamics(x[:3], x[3:], zero)])

    x0 = np.concatenate([puma560.Q_READY, [0.5, -0.3, 0.8]])
    sol = solve_ivp(
        rhs,
        (0.0, 2.0),
        x0,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        dense_output=False,
        t_eval=np.linspace(0.0, 2.0, 201),
    )
    assert sol.success
    energy = np.array([arm.energy(x[:3], x[3:]) for x in sol.y.T])
    kinetic = np.array([arm.kinetic_energy(x[:3], x[3:]) for x in sol.y.T])
    drift = np.max(np.abs(energy - energy[0]))
    assert kinetic.max() > 10.0  # the arm really falls and swings
    assert drift / abs(energy[0]) < 1e-6
    assert drift / kinetic.max() < 1e-6


# --- limits and inverse kinematics -------------------------------------------------
def test_ikine_round_trip_from_nearby_seeds():
    arm = nominal_arm()
    rng = np.random.default_rng(11)
    lo, hi = arm.qlim[:, 0] + 0.2, arm.qlim[:, 1] - 0.2
    solved = 0
    while solved < 30:
        q = rng.uniform(lo, hi)
        if np.linalg.cond(arm.jacobian(q)) > 50:
            continue
        x = arm.fkine(q)
        sol = arm.ikine(x, q + rng.uniform(-0.1, 0.1, 3))
        assert np.allclose(sol, q, atol=1e-8)
        assert np.linalg.norm(arm.fkine(sol) - x) < 1e-10
        solved += 1


def test_ikine_reaches_a_vertical_travel_from_the_ready_pose():
    arm = nominal_arm()
    q = puma560.Q_READY
    for dz in np.linspace(-0.2, 0.2, 9):
        x = puma560.X_READY + [0.0, 0.0, dz]
        q = arm.ikine(x, q)
        assert np.linalg.norm(arm.fkine(q) - x) < 1e-10


@pytest.mark.parametrize(
    ("x", "reason"),
    [
        ((2.0, 0.0, 0.7), "out of reach"),
        ((0.05, 0.05, 0.9), "waist axis"),
        ((0.1, -0.15005, 0.67183 + 0.87), "out of reach"),  # above the stretched arm
        # on the cylinder of radius d3 about the waist axis: shoulder singularity
        ((0.0, -0.15005, 0.67183 - 0.3), "singular"),
    ],
)
def test_ikine_rejects_unreachable_or_singular_points(x, reason):
    with pytest.raises(ValueError, match=reason):
        nominal_arm().ikine(x, puma560.Q_READY)


def test_ikine_rejects_the_stretched_singular_configuration():
    arm = nominal_arm()
    link3 = puma560.LINKS[2]
    q_stretched = np.array([0.0, 0.3, -math.atan2(puma560.D4, link3.a)])
    x = arm.fkine(q_stretched)
    with pytest.raises(ValueError, match="singular configuration"):
        arm.ikine(x, puma560.Q_READY)


def test_ikine_rejects_a_solution_outside_the_joint_limits():
    arm = nominal_arm()
    q_out = np.array([0.0, 4.2, -1.0])  # shoulder at 240.6 deg > 225 deg
    with pytest.raises(ValueError, match="joint 2 .*outside its limits"):
        arm.ikine(arm.fkine(q_out), q_out)


def test_check_limits_names_the_joint():
    arm = nominal_arm()
    arm.check_limits(puma560.Q_READY)
    assert arm.within_limits(puma560.Q_READY)
    for j, bad in ((0, 3.0), (1, -1.0), (2, 1.0)):
        q = np.array(puma560.Q_READY)
        q[j] = bad
        assert not arm.within_limits(q)
        with pytest.raises(ValueError, match=f"joint {j + 1} "):
            arm.check_limits(q)


# --- bad input ---------------------------------------------------------------------
BAD_VECTORS = [
    ([0.0, 0.0], "shape"),
    ([[0.0, 0.0, 0.0]], "shape"),
    (np.zeros(4), "shape"),
    ([0.0, math.nan, 0.0], "finite"),
    ([0.0, 0.0, math.inf], "finite"),
]


@pytest.mark.parametrize(("bad", "reason"), BAD_VECTORS)
@pytest.mark.parametrize(
    "call",
    [
        lambda a, v: a.fkine(v),
        lambda a, v: a.jacobian(v),
        lambda a, v: a.inertia(v),
        lambda a, v: a.gravity(v),
        lambda a, v: a.coriolis(v, np.zeros(3)),
        lambda a, v: a.coriolis(np.zeros(3), v),
        lambda a, v: a.terms(np.zeros(3), v),
        lambda a, v: a.h(v, np.zeros(3)),
        lambda a, v: a.friction(v),
        lambda a, v: a.forward_dynamics(np.zeros(3), np.zeros(3), v),
        lambda a, v: a.forward_dynamics(np.zeros(3), np.zeros(3), np.zeros(3), v),
        lambda a, v: a.ikine(v, puma560.Q_READY),
        lambda a, v: a.ikine(puma560.X_READY, v),
        lambda a, v: a.check_limits(v),
    ],
)
def test_bad_vectors_raise_value_error_with_reason(call, bad, reason):
    with pytest.raises(ValueError, match=reason):
        call(nominal_arm(), bad)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"tool_mass": -1.0}, "tool_mass"),
        ({"coulomb": math.nan}, "coulomb"),
        ({"viscous": -8.0}, "viscous"),
        ({"tool_offset": (0.0, 0.0)}, "tool_offset"),
    ],
)
def test_bad_plant_parameters_raise_naming_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        true_arm(**kwargs)


def test_non_numeric_input_raises_type_error():
    with pytest.raises(TypeError, match="q"):
        nominal_arm().fkine(["a", "b", "c"])
