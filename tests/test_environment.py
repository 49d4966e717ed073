"""Wall profiles, stiffness schedules (49)-(52) and the contact force of Sec. VII."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fti_analysis.paper.environment import (
    KE_BURR,
    KE_CRACK,
    KE_FIG2,
    KE_FIG3,
    Environment,
    SineStiffness,
    StepStiffness,
    Wall,
    contact_force,
)


def test_stiffness_schedule_49_switches_at_2_and_4_s():
    assert [KE_FIG2(t) for t in (0.0, 1.999, 2.0, 3.999, 4.0, 6.0)] == [
        40_000.0,
        40_000.0,
        80_000.0,
        80_000.0,
        40_000.0,
        40_000.0,
    ]


def test_stiffness_schedule_51_switches_at_3_s():
    assert (KE_CRACK(2.999), KE_CRACK(3.0)) == (40_000.0, 80_000.0)


def test_stiffness_50_and_52_are_40000_plus_5000_sin_pi_t_over_2():
    for t in (0.0, 0.3, 1.0, 2.0, 3.0, 5.5):
        expected = 40_000 + 5_000 * math.sin(math.pi * t / 2)
        assert KE_FIG3(t) == pytest.approx(expected, rel=1e-14)
        assert KE_BURR(t) == pytest.approx(expected, rel=1e-14)


@given(
    x=st.floats(-1, 1),
    xe=st.floats(-1, 1),
    ke=st.floats(1.0, 1e6),
)
def test_contact_force_never_pulls_and_is_linear_in_penetration(x, xe, ke):
    f = contact_force(x, xe, ke)
    assert f >= 0.0
    if x <= xe:
        assert f == 0.0
    else:
        assert f == pytest.approx(ke * (x - xe), rel=1e-12)


def test_crack_is_a_triangle_2cm_deep_with_constant_flank_slopes():
    wall = Wall(x0=0.6, shape="crack", depth=0.02, z0=0.1, length=0.05)
    z = np.linspace(0.1, 0.2, 201)
    xe = wall.xe_array(z)
    assert xe.max() == pytest.approx(0.62, abs=1e-12)  # the crack recedes: xe grows
    assert wall.xe(0.0) == wall.xe(0.3) == 0.6
    assert wall.slope(0.12) == pytest.approx(0.4)  # 0.02 m over 0.05 m
    assert wall.slope(0.17) == pytest.approx(-0.4)
    # slope agrees with a finite difference of the profile
    assert (wall.xe(0.1201) - wall.xe(0.1199)) / 2e-4 == pytest.approx(0.4, rel=1e-9)


def test_burr_protrudes_toward_the_tool():
    wall = Wall(x0=0.6, shape="burr", depth=0.01, z0=0.1, length=0.05)
    assert wall.xe(0.15) == pytest.approx(0.59)
    assert wall.slope(0.12) == pytest.approx(-0.2)


def test_sine_wall_varies_2cm_peak_to_peak():
    wall = Wall(x0=0.6, shape="sine", depth=0.02, z0=0.0, length=0.2)
    xe = wall.xe_array(np.linspace(0, 0.2, 2001))
    assert xe.max() - xe.min() == pytest.approx(0.02, rel=1e-6)
    assert wall.slope(0.0) == pytest.approx(math.pi * 0.02 / 0.2)


def test_environment_force_uses_the_profile_at_the_tool_z_and_the_schedule_at_t():
    env = Environment(Wall(x0=0.6, shape="crack", depth=0.02, z0=0.0, length=0.05), KE_CRACK)
    # at z = 0.05 the surface is at 0.62: 1 mm penetration at 0.621
    v = (0.0, 0.0, -0.05)
    assert env.force(1.0, (0.621, 0.0, 0.05), v) == pytest.approx([40.0, 0.0, 0.0])
    assert env.force(3.5, (0.621, 0.0, 0.05), v) == pytest.approx([80.0, 0.0, 0.0])
    assert env.force(1.0, (0.615, 0.0, 0.05), v).tolist() == [0.0, 0.0, 0.0]
    # the simulator's closure gives the same floats, and says it ignores the velocity
    fast = env.fast()
    assert fast(3.5, (0.621, 0.0, 0.05), None) == tuple(env.force(3.5, (0.621, 0.0, 0.05)))
    assert fast.velocity is False
    with pytest.raises(ValueError, match="^t must be finite"):
        env.force(float("nan"), (0.621, 0.0, 0.05))
    with pytest.raises(ValueError, match="^p must have 3 entries"):
        env.force(1.0, (0.621, 0.0))


def test_bad_walls_and_schedules_raise_value_error_naming_the_parameter():
    with pytest.raises(ValueError, match="shape"):
        Wall(x0=0.6, shape="wavy")
    with pytest.raises(ValueError, match="length"):
        Wall(x0=0.6, shape="crack", length=0.0)
    with pytest.raises(ValueError, match="depth"):
        Wall(x0=0.6, shape="crack", depth=-0.01)
    with pytest.raises(ValueError, match="^values must be positive"):
        StepStiffness(values=(40_000.0, -1.0), switch_times=(1.0,))
    with pytest.raises(ValueError, match="switch_times"):
        StepStiffness(values=(40_000.0, 1.0), switch_times=())
    with pytest.raises(ValueError, match="k1"):
        SineStiffness(k0=1000.0, k1=2000.0)


@pytest.mark.parametrize(
    "x, xe, ke, name",
    [
        (0.6, 0.5, -40_000.0, "ke"),  # a wall that would pull
        (0.6, 0.5, 0.0, "ke"),
        (math.nan, 0.5, 40_000.0, "x"),
        (0.6, math.inf, 40_000.0, "xe"),
        (0.6, 0.5, math.nan, "ke"),
    ],
)
def test_contact_force_rejects_pulling_walls_and_non_finite_positions(x, xe, ke, name):
    with pytest.raises(ValueError, match=rf"^{name} must"):
        contact_force(x, xe, ke)


@pytest.mark.parametrize(
    "values, switch_times, name",
    [
        ((), (), "values"),
        ((40_000.0, 0.0), (1.0,), "values"),  # the parameter's own name
        ((40_000.0, 80_000.0), (math.nan,), "switch_times"),
        ((40_000.0, 80_000.0, 40_000.0), (2.0, 2.0), "switch_times"),
        ((40_000.0, 80_000.0, 40_000.0), (4.0, 2.0), "switch_times"),
        ((40_000.0, 80_000.0), (1.0, 2.0), "switch_times"),
    ],
)
def test_step_stiffness_rejects_bad_schedules_naming_the_field(values, switch_times, name):
    with pytest.raises(ValueError, match=name):
        StepStiffness(values=values, switch_times=switch_times)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"w": math.nan}, "w"),
        ({"w": math.inf}, "w"),
        ({"k0": 0.0}, "k0"),
        ({"k0": math.nan}, "k0"),
        ({"k1": -1.0}, "k1"),
    ],
)
def test_sine_stiffness_rejects_bad_fields_naming_them(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name} must"):
        SineStiffness(**kwargs)
