"""The analysis layer at a pose: (48) for any arm, the apparent inertia, the one-axis loop."""

import numpy as np
import pytest
import roboticstoolbox as rtb

from fti_analysis.analysis import apparent_inertia, pose_force_loop, tdc_eigenvalues
from fti_analysis.robot import SerialArm, from_roboticstoolbox


@pytest.fixture(scope="module")
def panda():
    return from_roboticstoolbox(rtb.models.DH.Panda())


def test_tdc_eigenvalues_of_a_seven_joint_arm_are_those_of_i_minus_dinv_dhat(panda):
    q = np.array([0.1, -0.4, 0.2, -1.8, 0.3, 1.6, 0.7])
    model = SerialArm(panda.links, armature=np.asarray(panda.armature) * 1.3, name="model")
    ev = tdc_eigenvalues(panda, model, q, scale=0.8)
    ref = np.linalg.eigvals(np.eye(7) - np.linalg.solve(panda.inertia(q), 0.8 * model.inertia(q)))
    np.testing.assert_allclose(ev.eigenvalues, np.sort(ref.real), atol=1e-12)
    assert np.max(np.abs(ref.imag)) < 1e-12
    mu = np.linalg.eigvals(np.linalg.solve(panda.inertia(q), model.inertia(q))).real
    assert ev.stable_scales[1] == pytest.approx(2.0 / mu.max(), rel=1e-12)


@pytest.mark.parametrize("direction", [(0.0, 0.0, -1.0), (1.0, 1.0, -1.0), (0.0, 1.0, 0.0)])
def test_apparent_inertia_is_what_forward_dynamics_feels(panda, direction):
    """A 1 N push along d at the TCP, at rest with gravity held: the TCP accelerates
    along d by 1/m_r (the other directions free)."""
    d = np.asarray(direction) / np.linalg.norm(direction)
    q = np.array([0.1, -0.4, 0.2, -1.8, 0.3, 1.6, 0.7])
    m_r, m_hat = apparent_inertia(panda, q, d)
    wrench = np.concatenate([-d, np.zeros(3)])  # the robot exerts -d: the wall pushes +d
    qdd = panda.forward_dynamics(q, np.zeros(7), panda.gravity(q), wrench=wrench)
    assert d @ (panda.jacobian(q)[:3] @ qdd) == pytest.approx(1.0 / m_r, rel=1e-9)
    assert m_hat == pytest.approx(m_r, rel=1e-9)  # the plant as its own model: c = 1


def test_pose_force_loop_carries_the_apparent_inertia_and_the_experiment_delegates():
    from fti_analysis.arm6 import nominal_arm6, true_arm6
    from fti_analysis.experiments import experiment, force_axis_inertia, start_pose

    exp = experiment("exp_flat")
    plant = true_arm6(tool_mass=exp.tool_mass)
    q = start_pose(exp, plant)
    loop = pose_force_loop(plant, q, (0, 0, -1), 50.0, 1571.0, 0.005, model=nominal_arm6())
    assert (loop.robot_mass, loop.model_mass) == force_axis_inertia(exp)
    assert loop.inner == "tdc" and loop.eta_bound(3e5) > 0.1


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"direction": (0, 0, -2)}, "direction must be a unit vector"),
        ({"direction": (0, -1)}, "direction must be a 3-vector"),
        ({"q": np.zeros(6)}, "q must be a 7-vector"),
        ({"plant": "panda"}, "plant must be an arm"),
    ],
)
def test_bad_pose_input_raises_naming_it(panda, kwargs, name):
    args = {"plant": panda, "q": np.zeros(7), "direction": (0, 0, -1)} | kwargs
    with pytest.raises((ValueError, TypeError), match=name):
        apparent_inertia(**args)
