"""The one-axis bounce prediction (ForceLoop.approach_response) against the full robot.

The full nonlinear simulation (:func:`fti_analysis.sim.simulate`: every joint, the
plant's own dynamics with the tool its controller's model lacks, the
:class:`~fti_analysis.controller.ForceTrackingController` with time-delay control, the
JR3-like :class:`~fti_analysis.sensor.ForceSensor`) presses a robot onto a
:class:`~fti_analysis.env.Wall`; the one-axis loop of the same robot at the same pose
(:func:`fti_analysis.analysis.pose_force_loop`) is given the impact the simulation
measured and says whether the tip leaves the wall, how often, and how hard it hits.

What is measured in the full simulation: the wall is wrapped (``_TrueContact``) so that
every evaluation of its force, at every Runge-Kutta stage, records the true penetration
and the tip's speed along the force axis.  The impact is the first crossing of the
wall (linear interpolation between the two records around it), the impact speed the
tip's speed there, a contact loss a crossing back out (from the true penetration, not
the controller's flag), the peak force k_e times the largest penetration.  The
one-axis loop is called with that speed, the same f_d, contact threshold, eta and k_e,
and the impact's phase against the adaptation clock (t = 0 is an update instant in
both): the phase moves the peak by some percent (the KR210's 182.3 N at phase 0.5,
175.9 N at its phase 0.27 against 176.3 N simulated).

The robots, each with its source:

* **PUMA 560**, six axes, the arm of Sec. VIII (:mod:`fti_analysis.paper.puma560`:
  Armstrong, Khatib & Burdick 1986 as reconciled by Corke & Armstrong-Helouvry 1994,
  through roboticstoolbox's ``Puma560``): the plant ``true_arm6()`` (1 kg tool, the
  motor friction reflected to the joints, Coulomb included), the model
  ``nominal_arm6()``; pose ``Q_NOMINAL6``, force along -z; Sec. VIII's loop: 200 Hz,
  lam = 5 ms, m = 50 kg, b = 1571 N s/m, k_e = 1e5 N/m.
* **Panda** (roboticstoolbox ``DH.Panda``: Gaz et al., IEEE RA-L 4(4) 2019), 7 joints,
  a 0.5 kg tool its model lacks, notebook 07's pose, force along -z; 1 kHz (Franka's
  control rate), lam = 5 ms, m = 50, b = 1571, k_e = 5e4 N/m.
* **UR10** (roboticstoolbox ``DH.UR10``: Universal Robots' published masses, centres of
  mass and inertias; link 6 has I_xx = 0 as published, which the inertial-data check
  flags), a 0.5 kg tool, notebook 07's pose, force along **+x** (a wall ahead);
  500 Hz (UR's control rate), lam = 2 ms, m = 50, b = 1571, k_e = 2e5 N/m.
* **KUKA KR210 L150** from rtb-data's ``kr210l150.urdf`` (tip ``tool0``): **its
  inertial data are placeholders for this test** -- plausible (1385.5 ... 6.3 kg) but
  the file does not say where they come from, and no published source is known to
  this test; the numbers below describe this model, not the real KR210.  The case of
  the bounce report: a 5 kg tool the model lacks, q0 = (0, 0.2, 0.1, 0, 1.27, 0),
  along -z, m = 200, b = 6000, 500 Hz, lam = 2 ms, the JR3-like sensor with 0.1 N
  noise, an ApproachReference of 10 mm in 0.5 s onto a wall 5 mm below, f_d = 20 N,
  k_e = 2e5, eta = 0.00337.

The impedance off the force axis is Sec. VIII's (x, y: b = 3142, K = 31583; rotation
1 kg m^2, 31.4, 237) for every arm: a target, not a property of the robot.  Along the
force axis K = 0 in free space, the free-space law of the one-axis model ((13) with
K = 0 along the axis), except in the KR210 runs that show what a K along the axis does.

Two references.  ``_HeldRamp`` is the one-axis model's own: a constant speed
``speed - f_d/b`` along the axis from t = 0, held once the controller has seen contact
(the model's ``return_speed`` default f_d/b; the reference reads the controller's flag
one tick late, but in contact the force line replaces it along the axis anyway).
ApproachReference (minimum jerk, put beyond the wall) is the library's; the wall is
half-way, where its speed is greatest and its acceleration zero, and it is still moving
when the tip first leaves the wall, so it brings the tip back faster than the model's
f_d/b: the full robot then loses contact more often, never less (measured: PUMA 5
against 2, Panda 1 and 1, UR10 1 and 1).

Found while writing this test, and checked below:

* with the model's own reference, the one-axis loop predicts the number of contact
  losses exactly on the three published arms (PUMA 2, Panda 1, UR10 1, at 1.3 times
  the speed limit), the first loss to within 7 ms and the peak to within 7 % (the
  one-axis loop's is always the higher, by 2.3-6.6 % over the nine held-ramp runs;
  not traced here: the one-axis loop reduces the arm to its apparent mass along the
  axis, the full robot's other task directions move too);
* bisected while writing this test (7 runs each, noise 0, the held ramp): the full
  robot's own speed limit lies 0.6 % (PUMA, eta = 0.05), 7.9 % (Panda, eta = 0.075) and
  10.4 % (UR10, eta = 0.065) above the one-axis ``approach_speed_limit`` (at phase 0.5),
  which is on the safe side there; hence the margins of 1.3 and 0.75 below;
* Coulomb friction, which the one-axis loop has not, can lose contact where it predicts
  none: the PUMA at eta = 0.1 (0.51 eta*) and 0.75 times the limit leaves the wall
  0.40 s after the impact, by stick-slip (without Coulomb friction it does not);
* the KR210's persistent bounce comes from K along the force axis in free space, not
  from noise, the unmodelled tool or time-delay control: at each loss the controller
  goes back to (13), whose spring pulls the tip toward the reference 5 mm beyond the
  wall, so it comes back at about (f_d + K_z 5 mm)/b instead of f_d/b.  The one-axis
  loop with that ``return_speed`` bounces as the full robot does.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from fti_analysis.analysis import pose_force_loop
from fti_analysis.controller import ApproachReference, ForceTrackingController, Impedance6
from fti_analysis.design import Sensor
from fti_analysis.env import Wall
from fti_analysis.robot import InertialDataWarning, Tool
from fti_analysis.sensor import ForceSensor
from fti_analysis.sim import simulate

FD = 20.0
#: the JR3-like sensor's filter and delay, for the one-axis loop
JR3 = Sensor(31.25, 1)
#: Sec. VIII's impedance off the force axis: x, y (K, B) and the rotation (M, B, K)
OFF_AXIS = (31583.0, 3142.0)
ROTATION = (1.0, 31.4, 237.0)
#: the approaches, as multiples of the one-axis speed limit at eta_loses
FAST, SLOW = 1.3, 0.75
#: distance from the start to the wall (m) for the held-ramp runs: at least 0.19 s of
#: free approach, six time constants m/b of the free-space law, to reach the steady speed
GAP = 0.015
#: the KR210's free-space stiffness along the axis of Sec. VIII (N/m) and one that makes
#: the bounce last
KZ_SEC8, KZ_PERSISTENT = 11844.0, 20000.0


@dataclass(frozen=True)
class Case:
    """One robot's loop: plant and model, pose, force axis, target, rate, wall, etas."""

    name: str
    plant: object
    model: object
    q0: np.ndarray
    direction: tuple
    m: float
    b: float
    T: float
    lam: float
    ke: float
    n_sub: int
    eta_loses: float = 0.0
    eta_keeps: float = 0.0

    def loop(self):
        return pose_force_loop(self.plant, self.q0, self.direction, self.m, self.b, self.lam,
                               T=self.T, sensor=JR3, model=self.model)  # fmt: skip


class _TrueContact:
    """A Wall whose force evaluations record (t, penetration, speed into the wall)."""

    def __init__(self, wall: Wall) -> None:
        self.wall = wall
        self.log: list[tuple[float, float, float]] = []

    def force(self, t, p, v):
        return self.wall.force(t, p, v)

    def fast(self):
        inner, log = self.wall.fast(), self.log
        (n0, n1, n2), (c0, c1, c2) = self.wall.normal, self.wall.point

        def force(t, p, v):
            d = n0 * (c0 - p[0]) + n1 * (c1 - p[1]) + n2 * (c2 - p[2])
            log.append((t, d, -(n0 * v[0] + n1 * v[1] + n2 * v[2])))
            return inner(t, p, v)

        return force

    def track(self) -> np.ndarray:
        """The records by time, one per instant: the last evaluation there (a substep's
        first stage, the accepted state, comes after the previous substep's last)."""
        last = {round(row[0], 12): row for row in self.log}
        return np.array([last[k] for k in sorted(last)])


class _HeldRamp:
    """The one-axis model's reference: speed ``vr`` along ``n`` from ``p0`` until the
    controller has seen contact, then held there (``return_speed`` = f_d/b)."""

    def __init__(self, p0, R0, n, vr) -> None:
        self.p0, self.n, self.vr = tuple(float(v) for v in p0), tuple(n), float(vr)
        self.R0 = tuple(float(v) for v in np.ravel(R0))
        self.controller = None
        self.t_hold = None

    def floats(self, t):
        if self.t_hold is None and self.controller is not None and self.controller.contact:
            self.t_hold = t
        s, v = (t, self.vr) if self.t_hold is None else (self.t_hold, 0.0)
        n, p = self.n, self.p0
        return (tuple(p[i] + self.vr * s * n[i] for i in range(3)),
                tuple(v * n[i] for i in range(3)), (0.0, 0.0, 0.0))  # fmt: skip


@dataclass(frozen=True)
class Run:
    """What the full simulation measured, and the one-axis loop's answer to it."""

    impact_time: float
    speed: float
    phase: float
    losses: np.ndarray  # times of the contact losses after the impact (s)
    peak: float
    final_error: float  # largest |f - f_d| over the last 0.2 s (N)
    late_peak: float  # the largest contact force over the last second (N)
    predicted: object  # ApproachResponse


def _simulate(case: Case, eta: float, reference: str, *, speed=None, t_approach=None,
              gap=GAP, duration, kz=0.0, noise=0.0, seed=0, return_speed=None,
              cycle=False) -> Run:  # fmt: skip
    d = np.array(case.direction, float)
    axis = int(np.argmax(np.abs(d)))
    k, b = [OFF_AXIS[0]] * 3, [OFF_AXIS[1]] * 3
    k[axis], b[axis] = kz, case.b
    mo, bo, ko = ROTATION
    imp = Impedance6(m=(case.m,) * 3 + (mo,) * 3, b=(*b, bo, bo, bo), k=(*k, ko, ko, ko))
    T0 = case.plant.fkine(case.q0)
    wall = _TrueContact(Wall(tuple(-d), T0[:3, 3] + gap * d, ke=case.ke))
    if reference == "held ramp":
        ref = _HeldRamp(T0[:3, 3], T0[:3, :3], tuple(d), speed - FD / case.b)
    else:  # the wall half-way
        ref = ApproachReference(T0[:3, 3], T0[:3, :3], tuple(d), 2 * gap, t_approach)
    ctrl = ForceTrackingController(case.model, imp, ref, tuple(d), fd=FD, T=case.T,
                                   lam=case.lam, eta=eta)  # fmt: skip
    if reference == "held ramp":
        ref.controller = ctrl
    res = simulate(case.plant, ctrl, wall, case.q0, duration,
                   sensor=ForceSensor(noise_std=noise, seed=seed), n_sub=case.n_sub)  # fmt: skip
    assert not res.diverged, res.reason
    t, depth, v = wall.track().T
    inside = depth > 0.0
    i = int(np.argmax(inside))
    assert i > 0 and inside[i], "the tip never reached the wall"
    s = -depth[i - 1] / (depth[i] - depth[i - 1])
    t_impact = t[i - 1] + s * (t[i] - t[i - 1])
    speed_in = v[i - 1] + s * (v[i] - v[i - 1])
    losses = t[1:][np.diff(inside.astype(int)) < 0] - t_impact
    phase = (t_impact % case.lam) / case.lam
    predicted = case.loop().approach_response(
        eta,
        case.ke,
        speed=speed_in,
        fd=FD,
        duration=duration - t_impact,
        phase=phase,
        return_speed=return_speed,
        cycle=cycle,
    )
    final = float(np.max(np.abs(res.f_press[res.t > duration - 0.2] - FD)))
    late = case.ke * float(depth[t > duration - 1.0].max())
    return Run(t_impact, speed_in, phase, losses, case.ke * float(depth.max()), final, late,
               predicted)  # fmt: skip


# ---------------------------------------------------------------------------- the robots


def _with_tool(arm, mass, name):
    t = arm.tool
    tool = Tool(mass=mass, com=tuple(0.5 * np.array(t.tcp)), tcp=t.tcp, rotation=t.rotation)
    return arm.replace(tool=tool, name=name)


@pytest.fixture(scope="module")
def cases() -> dict[str, Case]:
    return _cases()


def _cases() -> dict[str, Case]:
    import roboticstoolbox as rtb
    import rtbdata

    from fti_analysis.paper.puma560 import Q_NOMINAL6, nominal_arm6, true_arm6
    from fti_analysis.robot import from_roboticstoolbox, from_urdf

    with warnings.catch_warnings():
        warnings.simplefilter("error", InertialDataWarning)  # Gaz et al.'s data pass
        panda = from_roboticstoolbox(rtb.models.DH.Panda())
    with pytest.warns(InertialDataWarning, match="'link6'"):  # I_xx = 0, as published
        ur10 = from_roboticstoolbox(rtb.models.DH.UR10())
    urdf = Path(rtbdata.__path__[0]) / "xacro/kuka_description/kuka_kr210/urdf/kr210l150.urdf"
    kr210 = from_urdf(urdf, "tool0")
    sec8 = dict(m=50.0, b=1571.0)
    return {
        "PUMA 560": Case("PUMA 560", true_arm6(), nominal_arm6(), np.array(Q_NOMINAL6),
                         (0.0, 0.0, -1.0), T=0.005, lam=0.005, ke=1e5, n_sub=8,
                         eta_loses=0.05, eta_keeps=0.01, **sec8),
        "Panda": Case("Panda", _with_tool(panda, 0.5, "Panda + 0.5 kg tool"), panda,
                      np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, math.pi / 4]), (0.0, 0.0, -1.0),
                      T=0.001, lam=0.005, ke=5e4, n_sub=2, eta_loses=0.075, eta_keeps=0.015,
                      **sec8),
        "UR10": Case("UR10", _with_tool(ur10, 0.5, "UR10 + 0.5 kg tool"), ur10,
                     np.array([0.0, -1.2, 1.5, -1.87, -1.5708, 0.0]), (1.0, 0.0, 0.0),
                     T=0.002, lam=0.002, ke=2e5, n_sub=4, eta_loses=0.065, eta_keeps=0.013,
                     **sec8),
        "KR210": Case("KR210", _with_tool(kr210, 5.0, "KR210 + 5 kg tool"), kr210,
                      np.array([0.0, 0.2, 0.1, 0.0, 1.27, 0.0]), (0.0, 0.0, -1.0), m=200.0,
                      b=6000.0, T=0.002, lam=0.002, ke=2e5, n_sub=2, eta_loses=0.00337),
    }  # fmt: skip


PUBLISHED = ["PUMA 560", "Panda", "UR10"]


@pytest.fixture(scope="module")
def limits(cases) -> dict[str, tuple[float, float]]:
    """approach_speed_limit at eta_loses and eta_keeps (phase 0.5), per robot."""
    out = {}
    for name in PUBLISHED:
        c = cases[name]
        loop = c.loop()
        out[name] = tuple(loop.approach_speed_limit(eta, c.ke, c.ke, fd=FD)
                          for eta in (c.eta_loses, c.eta_keeps))  # fmt: skip
    return out


@pytest.fixture(scope="module")
def runs(cases, limits):
    """The full runs, each simulated once: ``runs(name, which)``."""
    done: dict = {}

    def get(name, which):
        if (name, which) not in done:
            c, (v_limit, _) = cases[name], limits[name]
            if which == "fast":  # eta_loses at 1.3 times its speed limit
                done[name, which] = _held(c, c.eta_loses, FAST * v_limit)
            elif which == "slow":  # the design by speed: 0.75 times the limit
                done[name, which] = _held(c, c.eta_loses, SLOW * v_limit)
            elif which == "eta":  # the design by eta: the fast approach, eta_keeps
                done[name, which] = _held(c, c.eta_keeps, FAST * v_limit)
            else:  # ApproachReference, the wall half-way: fast (eta_loses, eta_keeps)
                eta = c.eta_loses if which == "min-jerk loses" else c.eta_keeps
                ta = round(1.875 * 2 * GAP / (FAST * v_limit - FD / c.b), 2)
                done[name, which] = _simulate(c, eta, "approach", t_approach=ta,
                                              duration=ta + 0.6)  # fmt: skip
        return done[name, which]

    return get


def _held(case, eta, speed):
    return _simulate(case, eta, "held ramp", speed=speed, duration=GAP / speed + 0.6)


# ------------------------------------------------- the published arms, the model's reference


@pytest.mark.parametrize("name", PUBLISHED)
def test_the_one_axis_loop_predicts_the_full_robots_contact_losses_and_peak(runs, limits, name):
    """1.3 times the speed limit, the model's own reference: both lose contact, as often
    (measured: PUMA 2 and 2, Panda 1 and 1, UR10 1 and 1), the first loss within 10 ms
    (measured 0.7, 6.3 and 6.5 ms apart), the peak within 10 % (the one-axis loop's is
    the higher, by 2.3, 3.6 and 6.0 %)."""
    r = runs(name, "fast")
    p = r.predicted
    assert r.speed == pytest.approx(FAST * limits[name][0], rel=0.01)  # the steady speed
    assert p.contact_losses >= 1
    assert r.losses.size == p.contact_losses
    assert abs(r.losses[0] - (p.contact_loss_times[0] - p.impact_time)) < 0.010
    assert r.peak == pytest.approx(p.peak_force, rel=0.10)
    assert p.peak_force > r.peak
    assert p.outcome == "settles"


@pytest.mark.parametrize("name", PUBLISHED)
def test_an_approach_below_the_speed_limit_keeps_contact_on_the_full_robot(runs, limits, name):
    """The design by speed: 0.75 times approach_speed_limit, the same eta: no loss in
    either; the peak within 10 % (measured 2.7, 3.6 and 6.6 %)."""
    r = runs(name, "slow")
    assert r.speed < limits[name][0]
    assert r.predicted.contact_losses == 0 and r.losses.size == 0
    assert r.peak == pytest.approx(r.predicted.peak_force, rel=0.10)


@pytest.mark.parametrize("name", PUBLISHED)
def test_an_eta_whose_speed_limit_exceeds_the_impact_speed_keeps_contact(runs, limits, name):
    """The design by eta: the approach that lost contact, with the eta whose limit lies
    above its impact speed (PUMA 0.01: 191 mm/s, Panda 0.015: 122, UR10 0.013: 97,
    against impacts of 79, 62 and 47 mm/s): no loss in either, the peak within 10 %."""
    fast, r = runs(name, "fast"), runs(name, "eta")
    assert r.speed == pytest.approx(fast.speed, rel=1e-3)
    assert limits[name][1] > r.speed / SLOW  # a margin the full robot needs (see the next)
    assert r.predicted.contact_losses == 0 and r.losses.size == 0
    assert r.peak == pytest.approx(r.predicted.peak_force, rel=0.10)


@pytest.mark.parametrize("name", PUBLISHED)
def test_with_the_minimum_jerk_reference_the_full_robot_loses_contact_at_least_as_often(runs, name):
    """ApproachReference, the wall half-way: the prediction of a loss holds (and of
    none); the reference still moving after the first loss returns the tip faster than
    the model's f_d/b, so the full robot loses contact as often or more often (measured
    PUMA 5 against 2, Panda 1 and 1, UR10 1 and 1); the peak within 10 % (measured
    1.3-5.7 %)."""
    loses, keeps = runs(name, "min-jerk loses"), runs(name, "min-jerk keeps")
    assert loses.predicted.contact_losses >= 1
    assert loses.losses.size >= loses.predicted.contact_losses
    assert keeps.predicted.contact_losses == 0 and keeps.losses.size == 0
    for r in (loses, keeps):
        assert r.peak == pytest.approx(r.predicted.peak_force, rel=0.10)


def test_coulomb_friction_loses_contact_where_the_one_axis_loop_keeps_it(cases, limits):
    """The one-axis loop's blind spot, and why the PUMA's eta_loses is 0.05, not 0.1:
    at eta = 0.1 (0.51 eta*) and 0.75 times its limit the PUMA with the toolbox's joint
    friction leaves the wall 0.40 s after the impact (stick-slip); with its Coulomb
    friction taken out it does not, and the one-axis loop predicts no loss."""
    from fti_analysis.paper.puma560 import true_arm6

    c = cases["PUMA 560"]
    v = SLOW * c.loop().approach_speed_limit(0.1, c.ke, c.ke, fd=FD)
    with_friction = _held(c, 0.1, v)
    no_coulomb = _held(replace(c, plant=true_arm6(coulomb=np.zeros(6))), 0.1, v)
    assert with_friction.predicted.contact_losses == 0
    assert with_friction.losses.size >= 1 and 0.3 < with_friction.losses[0] < 0.5
    assert no_coulomb.losses.size == 0 and no_coulomb.predicted.contact_losses == 0


# ------------------------------------------------------------------- the KR210 (placeholder)


def _kr210(cases, kz, *, t_approach=0.5, duration=6.0, noise=0.0, seed=0, spring_return=False,
           cycle=False):  # fmt: skip
    """The bounce report's run: 10 mm in ``t_approach`` onto a wall 5 mm below; with
    ``spring_return`` the one-axis loop comes back at (f_d + K_z 5 mm)/b, the free-space
    law's speed at the wall with the reference held 5 mm beyond it."""
    c = cases["KR210"]
    ret = (FD + kz * 0.005) / c.b if spring_return else None
    return _simulate(c, c.eta_loses, "approach", t_approach=t_approach, gap=0.005,
                     duration=duration, kz=kz, noise=noise, seed=seed, return_speed=ret,
                     cycle=cycle)  # fmt: skip


def test_kr210_the_reported_run_and_what_the_one_axis_loop_says(cases):
    """K_z = 11844 N/m along the axis in free space (Sec. VIII's), 0.1 N noise, seed 0:
    impact at 39.6 mm/s, peak 176.3 N (reported: 176 N), contact lost and regained at
    6.9 Hz (reported: about 7 Hz), 5 times (seeds 1, 2: 5 and 6), then it stays on the
    wall.  The one-axis loop with its default return (f_d/b): the peak to 1 %, but one
    loss (0.4 ms before the full robot's first) and it settles; with the spring's return
    speed, 13.2 mm/s, it bounces 4 times."""
    r = _kr210(cases, KZ_SEC8, noise=0.1, duration=3.0)
    assert r.speed == pytest.approx(0.0396, abs=0.0005)
    assert r.peak == pytest.approx(176.3, abs=1.0)
    assert r.peak == pytest.approx(r.predicted.peak_force, rel=0.01)
    assert r.losses.size >= 4
    assert 6.5 < 1.0 / np.mean(np.diff(r.losses)) < 7.5  # Hz
    assert r.impact_time + r.losses[-1] < 1.5 and r.final_error < 2.0  # then on the wall
    p = r.predicted
    assert abs(r.losses[0] - (p.contact_loss_times[0] - p.impact_time)) < 0.002
    assert p.contact_losses == 1 and p.outcome == "settles"
    spring = _kr210(cases, KZ_SEC8, noise=0.1, duration=3.0, spring_return=True)
    assert 3 <= spring.predicted.contact_losses <= r.losses.size


def test_kr210_bounces_for_the_whole_run_when_its_free_space_spring_returns_it_fast(cases):
    """K_z = 20000 N/m: the full robot bounces for the whole 6 s (45 losses, every 0.126 s
    at the end, the last at 5.94 s).  The one-axis loop with the spring's return speed
    (f_d + K_z 5 mm)/b = 20 mm/s, above its 13.5 mm/s speed limit, bounces the same
    (44 losses) and finds the stable bouncing orbit, period 0.130 s (the full robot's
    0.126 s, 3.2 % apart; its peak 33.5 N against the full robot's 33.8 N in the last
    second), beside a stable contact equilibrium: the two attractors the linear bound
    cannot see.  With K_z = 0 the full robot loses contact twice (the second at 0.52 s,
    after a return at the speed of the reference, which moves until 0.5 s) and settles;
    the one-axis loop once; the peaks 181.3 and 180.7 N."""
    r = _kr210(cases, KZ_PERSISTENT, spring_return=True, cycle=True)
    p = r.predicted
    assert r.losses.size > 40 and np.any(r.impact_time + r.losses > 5.0)
    interval = float(np.mean(np.diff(r.losses[-10:])))
    assert p.outcome == "bounces" and p.contact_losses > 40 and p.coexists
    assert p.cycle is not None and p.cycle.stable and p.cycle.contact_losses == 1
    assert p.cycle.period == pytest.approx(interval, rel=0.05)
    assert p.cycle.peak_force == pytest.approx(r.late_peak, rel=0.05)
    assert p.bounce_interval == pytest.approx(interval, rel=0.05)
    assert (
        cases["KR210"].loop().approach_speed_limit(cases["KR210"].eta_loses, 2e5, 2e5, fd=FD)
        < (FD + KZ_PERSISTENT * 0.005) / 6000.0
    )
    free = _kr210(cases, 0.0, duration=2.0)
    assert free.losses.size == 2 and free.impact_time + free.losses[-1] < 0.6
    assert free.predicted.contact_losses == 1 and free.predicted.outcome == "settles"
    assert free.peak == pytest.approx(free.predicted.peak_force, rel=0.02)


def test_kr210_an_approach_below_the_speed_limit_removes_the_bounce(cases):
    """The design by speed: 10 mm in 2 s instead of 0.5 s, K_z = 20000 N/m, 0.1 N noise
    (seed 1): the impact at 9.3 mm/s is below the 13.5 mm/s limit, and neither the
    full robot nor the one-axis loop leaves the wall."""
    c = cases["KR210"]
    limit = c.loop().approach_speed_limit(c.eta_loses, c.ke, c.ke, fd=FD)
    assert limit == pytest.approx(0.0135, abs=1e-4)
    r = _kr210(cases, KZ_PERSISTENT, t_approach=2.0, duration=3.0, noise=0.1, seed=1)
    assert r.speed < SLOW * limit
    assert r.losses.size == 0 and r.predicted.contact_losses == 0
    assert r.peak == pytest.approx(r.predicted.peak_force, rel=0.02)
    assert r.final_error < 1.0
