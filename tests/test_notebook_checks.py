"""The numbers the notebooks state, checked on the same library computations.

The notebooks (01-09) read as narratives: each ends with one cell that
checks its statements together.  Here each statement is a test of its own, with the
notebook's thresholds, on the same calls with the same arguments.  Where an existing
test already asserts the same number with the same or a stricter threshold it is not
repeated (its file is named in the comment of each section).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from fti_analysis.paper.experiments import EXPERIMENTS, SWEEP, read_sensitivity

ROOT = Path(__file__).resolve().parents[1]
SWEEP_ROWS = read_sensitivity(ROOT / "figures" / "sensitivity.csv")
SEEDS = read_sensitivity(ROOT / "figures" / "seeds.csv")


def _row(name: str, field: str, value: float | None = None) -> dict:
    (r,) = [
        r
        for r in SWEEP_ROWS + SEEDS
        if r["experiment"] == name
        and r["field"] == field
        and (value is None or r["value"] == value)
    ]
    return r


# --- 01: the bound (32); eq. (20), (32), (33) and the errata: tests/test_derivation.py,
# tests/test_errata.py ----------------------------------------------------------------
def test_01_derived_bound_is_taylor_eta_bound_to_1e_12_and_gives_the_printed_values():
    import sympy as sp

    from fti_analysis import derivation as d
    from fti_analysis.paper.parameters import DESIGN_POINTS
    from fti_analysis.stability import taylor_eta_bound

    m, b, lam = (d.SYMBOLS[n] for n in ("m", "b", "lam"))
    bound = sp.lambdify((m, b, lam), d.eta_bound_expr())
    printed = {"fig3": 0.75, "fig8": 0.6875, "fig11_12": 0.667}
    for name, p in DESIGN_POINTS.items():
        value = bound(p.m, p.b, p.lam)
        assert abs(value - taylor_eta_bound(p.m, p.b, p.lam)) < 1e-12, name
        if name in printed:
            assert abs(value - printed[name]) < 5e-4, name
    assert printed.keys() <= DESIGN_POINTS.keys()


# --- 03: the PUMA 560 arm (tests/test_arm.py holds every term to 1e-9 on 100 states;
# the notebook states 1e-13 on its 200) ------------------------------------------------
def test_03_reflected_armature_inertias_sum_to_3_6857():
    from fti_analysis.paper import puma560

    assert np.isclose(puma560.motor_inertia().sum(), 3.6857, atol=1e-4)


def test_03_arm_equals_roboticstoolbox_to_1e_13_on_the_notebooks_200_states():
    from fti_analysis.paper.arm import toolbox_errors

    worst = toolbox_errors(n_states=200, seed=20260412)
    assert list(worst) == ["D(q)", "C(q, qd) qd", "g(q)", "X(q)", "J(q)", "J'(q, qd) qd"]
    assert max(worst.values()) < 1e-13, worst


def test_03_tool_adds_exactly_mt_jt_j_to_the_inertia_at_q_ready():
    from fti_analysis.paper import puma560
    from fti_analysis.paper.arm import nominal_arm, true_arm

    arm, q0 = nominal_arm(), puma560.Q_READY
    dD = true_arm().inertia(q0) - arm.inertia(q0)
    J0 = arm.jacobian(q0)
    assert np.allclose(dD, 10.0 * J0.T @ J0, rtol=1e-12, atol=1e-12)


def test_03_energy_drifts_less_than_1e_10_in_the_notebooks_2_s_swing():
    from scipy.integrate import solve_ivp

    from fti_analysis.paper import puma560
    from fti_analysis.paper.arm import nominal_arm

    arm, zero = nominal_arm(), np.zeros(3)

    def rhs(_t, x):
        return np.concatenate([x[3:], arm.forward_dynamics(x[:3], x[3:], zero)])

    x0 = np.concatenate([puma560.Q_READY, [0.5, -0.3, 0.8]])
    sol = solve_ivp(
        rhs, (0.0, 2.0), x0, method="DOP853", rtol=1e-12, atol=1e-12,
        t_eval=np.linspace(0.0, 2.0, 401),
    )  # fmt: skip
    assert sol.success
    energy = np.array([arm.energy(x[:3], x[3:]) for x in sol.y.T])
    assert np.max(np.abs(energy - energy[0])) / abs(energy[0]) < 1e-10


# --- 04: the figures of Sec. VII (Fig. 11's contact losses: tests/test_claims.py; the
# 200-Hz exact-model divergence: tests/test_sim_sec7.py) --------------------------------
FLANKS = ("mean_err_flank1", "mean_err_flank2")


def test_04_fig7_flanks_deviate_by_b_times_wall_speed_within_10_percent(section7_runs):
    m7 = section7_runs["fig7"].metrics
    assert all(abs(abs(m7[k]) - 8.8) < 0.88 for k in FLANKS), [m7[k] for k in FLANKS]


def test_04_fig8_adaptive_law_removes_the_flank_deviation_below_1_n(section7_runs):
    m8 = section7_runs["fig8"].metrics
    assert all(abs(m8[k]) < 1.0 for k in FLANKS), [m8[k] for k in FLANKS]


def test_04_every_figure_is_committed():
    from fti_analysis.paper import figures

    missing = [n for n in figures.figure_names() if not (ROOT / "figures" / f"{n}.png").exists()]
    assert not missing


def test_04_at_200_hz_only_the_exact_model_run_of_fig3_diverges():
    from fti_analysis.paper.scenarios import run, scenario

    sc = scenario("fig3_eta0.2")
    fast = run(sc, T=0.001, model="exact", duration=2.0)
    slow = run(sc, T=0.005, model="exact", duration=2.0)
    nominal = run(sc, T=0.005, duration=2.0)
    assert slow.diverged and not fast.diverged and not nominal.diverged


def test_04_at_200_hz_nothing_diverges_and_fewer_claims_reproduce():
    from fti_analysis.paper.claims import CLAIM_RUNS, evaluate_claims, read_claims
    from fti_analysis.paper.runs import results_for

    at200 = results_for(CLAIM_RUNS, T=0.005)
    assert not any(r.diverged for r in at200.values())
    sec7 = [c for c in read_claims(ROOT / "figures" / "claims.json") if "(sim.)" not in c.figure]
    claims200 = evaluate_claims(at200, experiments=False)
    assert sum(c.passed for c in claims200) < sum(c.passed for c in sec7)


# --- 06: the experiments of Sec. VIII (runs without divergence or contact loss, the
# seed-0 and nominal rows against fresh runs: tests/test_experiments.py,
# tests/test_claims.py) ----------------------------------------------------------------
def test_06_force_axis_gains_are_sec_viii_and_both_etas_far_inside_the_taylor_bound():
    from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT, T_EXPERIMENT
    from fti_analysis.stability import taylor_eta_bound

    m, b, k = IMPEDANCE_EXPERIMENT.m, IMPEDANCE_EXPERIMENT.b, IMPEDANCE_EXPERIMENT.k
    assert (m[2], b[2], k[2]) == (50.0, 1571.0, 11844.0)
    bound = taylor_eta_bound(m[2], b[2], T_EXPERIMENT)
    assert round(bound, 4) == 0.1358
    assert all(exp.eta < 0.15 * bound for exp in EXPERIMENTS.values())


def test_06_time_delay_loop_48_is_stable_at_both_start_poses():
    from fti_analysis.paper.experiments import start_pose
    from fti_analysis.paper.puma560 import nominal_arm6, true_arm6

    plant, model = true_arm6(), nominal_arm6()
    for name, exp in EXPERIMENTS.items():
        q0 = start_pose(exp, plant)
        D, Dh = plant.inertia(q0), model.inertia(q0)
        rho = np.abs(np.linalg.eigvals(np.eye(6) - np.linalg.solve(D, Dh))).max()
        assert rho < 1.0, name


def test_06_committed_claims_median_overshoot_is_the_seed_median_exactly():
    from fti_analysis.paper.claims import read_claims

    claims = [c for c in read_claims(ROOT / "figures" / "claims.json") if "(sim.)" in c.figure]
    for name, fig in (("exp_flat", "Fig. 15 (sim.)"), ("exp_curved", "Fig. 17 (sim.)")):
        (c,) = [c for c in claims if c.figure == fig and "overshoot" in c.claim]
        ov = sorted(r["overshoot_pct"] for r in SEEDS if r["experiment"] == name)
        assert c.values["overshoot_pct"]["median"] == float(np.median(ov))


def test_06_committed_sweep_overshoot_flat_is_the_impact_and_the_sheets_the_adaptation():
    assert _row("exp_curved", "eta", 0.0)["overshoot_pct"] < 5.0
    assert _row("exp_flat", "eta", 0.0)["overshoot_pct"] > 50.0


def test_06_hold_error_and_b_omega_of_fresh_runs_agree_with_the_committed_claims(experiment_runs):
    from fti_analysis.paper.claims import read_claims
    from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT
    from fti_analysis.spread import read_spread, within

    spread = read_spread(ROOT / "figures" / "spread.json")
    claims = [c for c in read_claims(ROOT / "figures" / "claims.json") if "(sim.)" in c.figure]
    b = IMPEDANCE_EXPERIMENT.b[2]
    for name, fig in (("exp_flat", "Fig. 15 (sim.)"), ("exp_curved", "Fig. 17 (sim.)")):
        res, exp = experiment_runs[name], EXPERIMENTS[name]
        (c,) = [c for c in claims if c.figure == fig and "settles" in c.claim]
        hold = (res.t >= exp.t_move - 0.5) & (res.t < exp.t_move)
        short, b_omega = (res.fd[hold] - res.f_press_meas[hold]).mean(), b * res.omega[hold][-1]
        key = f"claim/{fig}: {c.claim}/"
        assert within(spread, key + "hold_error", short, c.values["hold_error"]), name
        assert within(spread, key + "b_omega", b_omega, c.values["b_omega"]), name


def test_06_flat_settles_the_sheet_does_not_and_17_winds_omega_up(experiment_runs):
    from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT

    flat, curved = experiment_runs["exp_flat"], experiment_runs["exp_curved"]
    assert bool(flat.metrics["settled"]) and not curved.metrics["settled"]
    hold = (curved.t >= 3.5) & (curved.t < 4.0)
    b = IMPEDANCE_EXPERIMENT.b[2]
    assert b * (curved.omega[hold][-1] - curved.omega[hold][0]) > 1.0
    assert bool(_row("exp_curved", "friction", 0.0)["settled"])


def test_06_committed_band_sheet_needs_adaptation_flat_p90_inside():
    assert _row("exp_curved", "eta", 0.0)["band_motion_pct"] > 20.0
    flat = [r["band_motion_pct"] for r in SEEDS if r["experiment"] == "exp_flat"]
    assert max(flat) > max(10.0, 2.5 * np.median(flat))
    assert np.percentile(flat, 90) < 20.0


def test_06_committed_sweep_ranks_approach_and_stiffness_flat_and_eta_sheet():
    spread = {}
    for name in EXPERIMENTS:
        for field in SWEEP:
            vals = [
                r["overshoot_pct"]
                for r in SWEEP_ROWS
                if r["experiment"] == name and r["field"] in (field, "nominal")
            ]
            spread[(name, field)] = max(vals) - min(vals)
    assert sorted(SWEEP, key=lambda f: -spread[("exp_flat", f)])[:2] == ["t_approach", "ke"]
    assert sorted(SWEEP, key=lambda f: -spread[("exp_curved", f)])[0] == "eta"


def test_06_committed_sweep_slower_approach_strictly_less_overshoot():
    app = sorted(
        (
            r["value"] if r["field"] == "t_approach" else EXPERIMENTS["exp_flat"].t_approach,
            r["overshoot_pct"],
        )
        for r in SWEEP_ROWS
        if r["experiment"] == "exp_flat" and r["field"] in ("t_approach", "nominal")
    )
    ov = [o for _, o in app]
    assert len(ov) >= 4 and ov == sorted(set(ov), reverse=True)


# --- 07: bring your own robot (the notebook's set-up: a 0.5 kg tool the model lacks,
# a 1e5 N/m wall 1 cm below the tool, Sec. VIII gains, f_d = 20 N, 200 Hz) -------------
DOWN = np.array([0.0, 0.0, -1.0])


@pytest.fixture(scope="module")
def robots():
    """The Panda (Gaz et al. 2019's data, passes the inertial-data check) and the UR10
    (UR's published data; the check flags link 6, Ixx = 0 as published)."""
    import warnings

    import roboticstoolbox as rtb

    from fti_analysis.robot import InertialDataWarning, Tool, from_roboticstoolbox

    with warnings.catch_warnings():
        warnings.simplefilter("error", InertialDataWarning)
        panda = from_roboticstoolbox(rtb.models.DH.Panda())
    with pytest.warns(InertialDataWarning, match=r"placeholder.*'link6' \(principal moments 0,"):
        ur10 = from_roboticstoolbox(rtb.models.DH.UR10())
    models = {"Panda": panda, "UR10": ur10}
    poses = {
        "Panda": np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, math.pi / 4]),
        "UR10": np.array([0.0, -1.2, 1.5, -1.87, -1.5708, 0.0]),
    }
    plants = {
        name: arm.replace(
            tool=Tool(
                mass=0.5,
                com=tuple(0.5 * np.array(arm.tool.tcp)),
                tcp=arm.tool.tcp,
                rotation=arm.tool.rotation,
            ),
            name=f"{arm.name} + 0.5 kg tool",
        )  # fmt: skip
        for name, arm in models.items()
    }
    return models, plants, poses


def _press(robots, name, eta, duration, gap=0.01):
    from fti_analysis.controller import ApproachReference, ForceTrackingController
    from fti_analysis.env import Wall
    from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT
    from fti_analysis.sensor import ForceSensor
    from fti_analysis.sim import simulate

    models, plants, poses = robots
    plant, model, q0 = plants[name], models[name], poses[name]
    T0 = plant.fkine(q0)
    wall = Wall(-DOWN, T0[:3, 3] + gap * DOWN, ke=1e5)
    ref = ApproachReference(T0[:3, 3], T0[:3, :3], tuple(DOWN), 0.015, 1.5)
    ctrl = ForceTrackingController(
        model, IMPEDANCE_EXPERIMENT, ref, tuple(DOWN), fd=20.0, T=0.005, eta=eta
    )
    return simulate(plant, ctrl, wall, q0, duration, sensor=ForceSensor(), n_sub=8)


def _pose_loops(robots):
    from fti_analysis.analysis import pose_force_loop
    from fti_analysis.design import Sensor

    models, plants, poses = robots
    jr3 = Sensor(31.25, 1)
    return {
        name: pose_force_loop(
            plants[name], poses[name], DOWN, 50.0, 1571.0, 0.005, sensor=jr3, model=models[name]
        )
        for name in models
    }


def test_07_panda_inertia_equals_roboticstoolbox_to_1e_12(robots):
    import roboticstoolbox as rtb

    models, _, poses = robots
    ref, q = rtb.models.DH.Panda(), poses["Panda"]
    err = np.max(np.abs(models["Panda"].inertia(q) - ref.inertia(q))) / np.max(
        np.abs(ref.inertia(q))
    )
    assert err < 1e-12


@pytest.mark.parametrize("name", ["Panda", "UR10"])
def test_07_arm_pressed_on_the_wall_settles_within_half_a_newton(robots, name):
    res = _press(robots, name, 0.001, 4.0)
    assert not res.diverged and res.metrics()["mean_abs_error"] < 0.5


def test_07_time_delay_loop_48_is_stable_at_both_poses(robots):
    from fti_analysis.analysis import tdc_eigenvalues

    models, plants, poses = robots
    for name in models:
        assert tdc_eigenvalues(plants[name], models[name], poses[name]).stable, name


def test_07_pose_force_loop_eta_star_exceeds_the_ideal_inner_loops(robots):
    from fti_analysis.design import ForceLoop, Sensor

    ideal = ForceLoop(50.0, 1571.0, 0.005, sensor=Sensor(31.25, 1))
    for name, loop in _pose_loops(robots).items():
        assert loop.eta_bound(1e5) > ideal.eta_bound(1e5), name


@pytest.mark.parametrize("name", ["Panda", "UR10"])
def test_07_nonlinear_robot_settles_at_0_9_eta_star_and_oscillates_at_1_1(robots, name):
    eta = _pose_loops(robots)[name].eta_bound(1e5)
    late = {}
    for factor in (0.9, 1.1):
        res = _press(robots, name, factor * eta, 6.0)
        e = np.abs(-res.f[:, 2] - 20.0)
        late[factor] = (e[(res.t > 2) & (res.t < 3)].max(), e[res.t > 5].max())
    assert late[0.9][1] < late[0.9][0] and late[0.9][1] < 1.5, late
    assert late[1.1][1] > 5.0, late


def test_07_whole_ur10_loop_eta_star_is_5_to_10_percent_above_the_one_axis_ones(robots):
    from fti_analysis.analysis import pose_force_loop, robot_loop
    from fti_analysis.controller import ApproachReference, ForceTrackingController
    from fti_analysis.env import Wall
    from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT

    models, plants, poses = robots
    plant, model, q0 = plants["UR10"], models["UR10"], poses["UR10"]
    T0 = plant.fkine(q0)
    wall = Wall(-DOWN, T0[:3, 3] + 0.0002 * DOWN, ke=1e5)
    ref = ApproachReference(T0[:3, 3], T0[:3, :3], tuple(DOWN), 0.015, 1.5)
    ctrl = ForceTrackingController(
        model, IMPEDANCE_EXPERIMENT, ref, tuple(DOWN), fd=20.0, T=0.005, eta=0.1
    )
    whole = robot_loop(plant, ctrl, wall, q0)
    one_axis = pose_force_loop(plant, whole.q, DOWN, 50.0, 1571.0, 0.005, model=model)
    assert 1.05 < whole.eta_bound() / one_axis.eta_bound(1e5) < 1.10  # the one-axis: safe side


def test_07_panda_passes_the_inertial_check_and_the_ur10_flags_only_link_6():
    import roboticstoolbox as rtb

    from fti_analysis.robot import check_inertial_data

    def found(robot):
        links = robot.links
        return check_inertial_data([L.m for L in links], [L.r for L in links],
                                   [L.I for L in links], [L.name for L in links])  # fmt: skip

    assert found(rtb.models.DH.Panda()) == []
    ur10 = found(rtb.models.DH.UR10())
    assert [(f.criterion, f.links) for f in ur10] == [
        ("not_positive_definite", ("link6",)),
        ("triangle", ("link6",)),
    ]


# --- 08: design your own loop ----------------------------------------------------------
@pytest.fixture(scope="module")
def sec8_loops():
    from fti_analysis.design import ForceLoop, Sensor
    from fti_analysis.paper.parameters import B_EXPERIMENT_Z, LAM_PAPER, M_EXPERIMENT
    from fti_analysis.sensor import ForceSensor

    m, b, lam = M_EXPERIMENT, B_EXPERIMENT_Z, LAM_PAPER
    jr3 = Sensor.from_force_sensor(ForceSensor())
    sensors = {
        "ideal": Sensor(),
        "filter only": Sensor(cutoff_hz=jr3.cutoff_hz),
        "delay only": Sensor(delay_samples=jr3.delay_samples),
        "JR3-like": jr3,
    }
    return (m, b, lam), sensors, {n: ForceLoop(m, b, lam, sensor=s) for n, s in sensors.items()}


def _etas():
    from fti_analysis.paper.parameters import EXPERIMENT_POINTS

    return {n: EXPERIMENT_POINTS[n].etas[0] for n in ("exp_curved", "exp_flat")}


def _tdc(sec8_loops):
    from fti_analysis.design import ForceLoop
    from fti_analysis.paper.experiments import force_axis_inertia

    (m, b, lam), sensors, _ = sec8_loops
    mr, mhat = force_axis_inertia("exp_flat")
    return ForceLoop(
        m, b, lam, sensor=sensors["JR3-like"], inner="tdc", robot_mass=mr, model_mass=mhat
    )


def test_08_filter_and_delay_each_shrink_eta_star_the_jr3_like_sensor_most(sec8_loops):
    loops = sec8_loops[2]
    ideal, real = loops["ideal"].eta_bound(1e5), loops["JR3-like"].eta_bound(1e5)
    assert real < loops["filter only"].eta_bound(1e5) < ideal
    assert real < loops["delay only"].eta_bound(1e5) < ideal


def test_08_jr3_like_ideal_inner_loop_unstable_for_every_eta_from_1_3e5_to_1_45e5(sec8_loops):
    from fti_analysis.paper.parameters import KE_EXPERIMENT

    jr3 = sec8_loops[2]["JR3-like"]
    eta_over, ke_zero = jr3.eta_bound_over(*KE_EXPERIMENT)
    assert eta_over == 0.0 and 1.3e5 < ke_zero < 1.45e5
    for e in _etas().values():
        assert jr3.spectral_radius(e, 1e5) < 1


def test_08_tdc_makes_both_etas_safe_where_the_simulation_settles(sec8_loops):
    from fti_analysis.paper.parameters import KE_EXPERIMENT

    row = _row("exp_flat", "ke", 3.0)
    assert row["settled"] and not row["diverged"]
    assert sec8_loops[2]["JR3-like"].eta_bound(3e5) == 0.0
    tdc, etas = _tdc(sec8_loops), _etas()
    eta_tdc, _ = tdc.eta_bound_over(*KE_EXPERIMENT)
    assert tdc.eta_bound(3e5) > etas["exp_flat"] and all(e < eta_tdc for e in etas.values())


def test_08_the_sensor_widens_the_chart_region_where_the_taylor_bound_is_unsafe(sec8_loops):
    from fti_analysis.design import eta_chart

    lam, sensors = sec8_loops[0][2], sec8_loops[1]
    beta, kappa = np.geomspace(0.02, 2.5, 64), np.geomspace(1e-3, 3.0, 64)
    unsafe = {}
    for name in ("ideal", "JR3-like"):
        c = eta_chart(beta, kappa, lam=lam, sensor=sensors[name])
        unsafe[name] = float(np.mean(c.taylor[None, :] > c.eta_star))
    assert unsafe["JR3-like"] > unsafe["ideal"]


def test_08_immediate_update_helps_the_ideal_sensor_at_200_hz_not_the_jr3_like(sec8_loops):
    from fti_analysis.design import ForceLoop

    (m, b, lam), sensors, _ = sec8_loops
    raised = {}
    for sname in ("ideal", "JR3-like"):
        s = sensors[sname]
        lit, imm = (ForceLoop(m, b, lam, update=u, sensor=s) for u in ("literal", "immediate"))
        raised[sname] = imm.eta_bound(1e5) > lit.eta_bound(1e5)
    assert raised == {"ideal": True, "JR3-like": False}


def test_08_damping_of_0_3_needs_b_3142_or_tdc_and_b_1571_says_what_would_do(sec8_loops):
    from fti_analysis.design import ForceLoop
    from fti_analysis.paper.parameters import KE_EXPERIMENT

    (m, b, lam), sensors, _ = sec8_loops
    designs = {
        bz: ForceLoop(m, bz, lam, sensor=sensors["JR3-like"]).design(1e4, 1e5, zeta_min=0.3)
        for bz in (b, 2 * b)
    }
    assert not designs[b].feasible and designs[b].eta is None and designs[2 * b].feasible
    assert designs[2 * b].eta_star > designs[b].eta_star
    assert _tdc(sec8_loops).design(*KE_EXPERIMENT, zeta_min=0.3).feasible
    # only a larger b makes b = 1571 feasible, and the remedy's b, re-designed, is
    remedy = {r.parameter: r for r in designs[b].remedies}
    assert remedy["rate_hz"].value is None and remedy["cutoff_hz"].value is None
    assert 2500 < remedy["b"].value < 2600
    fixed = ForceLoop(m, remedy["b"].value, lam, sensor=sensors["JR3-like"])
    assert fixed.design(1e4, 1e5, zeta_min=0.3).feasible


# --- 09: the explorer (Fig. 8's verdict and bounds, the crack run, the flat preset's
# margin: tests/test_explore.py) -------------------------------------------------------
def test_09_fig8_page_eta_star_at_b_880_is_forceloops_and_eta_0_85_is_unstable():
    from fti_analysis.design import ForceLoop
    from fti_analysis.explore import Explorer

    ex8 = Explorer.preset("fig8")
    ex8.controls["b"].value = 880.0
    loop = ForceLoop(1.0, ex8.controls["b"].value, 0.005, T=0.001)
    assert ex8.state["eta_bound"] == loop.eta_bound_over(4e4, 8e4)[0]
    ex8.controls["b"].value = 440.0
    ex8.controls["eta"].value = 0.85
    assert ex8.state["verdict"] == "unstable"


def test_09_flat_preset_eta_star_below_taylor_and_its_robot_run_holds_fd(monkeypatch):
    """The notebook's robot run of the flat preset: progress at most 1 s apart, no
    divergence, f_d held within 2 N after 5 s.

    The explorer times its progress reports with ``time.monotonic`` (wall time), which
    on a loaded machine also counts the time other processes hold the cores (a gap of
    1.009 s was seen on 2 shared cores).  Here its clock is the worker thread's own CPU
    time, so the 1-s bound checks how often the run reports per second of its own
    computing, whatever else the machine does.
    """
    import time
    import types

    from fti_analysis.explore import Explorer, _explorer

    monkeypatch.setattr(_explorer, "time", types.SimpleNamespace(monotonic=time.thread_time))
    exf = Explorer.preset("exp_flat")
    assert exf.state["eta_bound"] < exf.state["taylor_bound"]  # the sensor's lag
    run = exf.run_robot(wait=True)
    gaps = np.diff([t for t, _ in exf.progress_log])
    late = run.force[run.t >= 5.0] - run.fd[run.t >= 5.0]
    # the start and the end reported, never a second without a report (the run is compiled
    # where it can be, a fraction of a second: then the two reports are all there is)
    assert exf.progress_log[0][1] == 0.0 and exf.progress_log[-1][1] == 1.0
    assert gaps.max() < 1.0, gaps.max()
    assert not run.diverged and np.max(np.abs(late)) < 2.0


# --- 02: exact stability of the adaptive law (the digital model's limit k_e lam < 2b at
# M = 50, B_z = 1571, 200 Hz: tests/test_stability.py::
# test_digital_eta0_stability_needs_ke_lam_below_two_b; Fig. 3's verdicts per stiffness,
# the experiments' rates inside both bounds: tests/test_stability.py) -------------------
def _schedule(p):
    return np.linspace(*p.ke, 11)


def test_02_exact_sampled_bound_is_5_to_15_percent_above_taylor_at_every_design_point():
    from fti_analysis.paper.parameters import DESIGN_POINTS
    from fti_analysis.stability import exact_eta_bound, taylor_eta_bound

    for name, p in DESIGN_POINTS.items():
        es = float(exact_eta_bound(p.m, p.b, _schedule(p), p.lam).min())
        taylor = taylor_eta_bound(p.m, p.b, p.lam)
        assert es > taylor, name
        assert 0.05 < es / taylor - 1 < 0.15, (name, es / taylor - 1)


def test_02_digital_bound_is_zero_over_the_schedules_of_b_600_440_and_400():
    from fti_analysis.paper.parameters import DESIGN_POINTS
    from fti_analysis.stability import exact_eta_bound, stability_verdict

    for name in ("fig3", "fig8", "fig11_12"):
        p = DESIGN_POINTS[name]
        ed = exact_eta_bound(p.m, p.b, _schedule(p), p.lam, model="digital")
        assert np.all(ed == 0.0), name
        for eta in p.etas:
            assert stability_verdict(eta, p.m, p.b, _schedule(p), p.lam, model="digital") == (
                "unstable"
            ), (name, eta)


def test_02_sampled_verdicts_are_the_papers_except_fig11_eta_0_8_unstable():
    from fti_analysis.paper.parameters import DESIGN_POINTS
    from fti_analysis.stability import stability_verdict

    # the notebook's former assert, with its literal arguments
    assert stability_verdict(0.8, 1.0, 400.0, np.linspace(35e3, 45e3, 11), 0.005) == "unstable"
    for name in ("fig3", "fig8", "fig11_12"):
        p = DESIGN_POINTS[name]
        for eta in p.etas:
            got = stability_verdict(eta, p.m, p.b, _schedule(p), p.lam)
            want = "unstable" if (name, eta) == ("fig11_12", 0.8) else p.paper_verdict[eta]
            assert got == want, (name, eta, got)


def test_02_largest_stable_digital_period_of_every_simulated_design_is_2m_over_b_to_1e_9():
    from fti_analysis.paper.parameters import DESIGN_POINTS
    from fti_analysis.stability import stable_periods

    seen = set()
    for name, p in DESIGN_POINTS.items():
        for eta in p.etas:
            ((_lo, hi),) = stable_periods(eta, p.m, p.b, _schedule(p), model="digital").intervals
            assert abs(hi - 2 * p.m / p.b) < 1e-9, (name, eta, hi)
            seen.add((name, eta))
    assert {("fig3", 0.2), ("fig8", 0.3)} <= seen  # the notebook's former asserts


def test_02_chart_taylor_safe_for_sampled_digital_zero_where_beta_ge_2_or_kappa_ge_2beta():
    from fti_analysis.stability import stability_chart

    beta, kappa = np.geomspace(0.02, 4.0, 200), np.geomspace(1e-3, 4.0, 200)
    ch_s = stability_chart(beta, kappa, "sampled")
    assert (ch_s.eta_star / ch_s.taylor[None, :]).min() >= 1.0 - 1e-9
    ch_d = stability_chart(beta, kappa, "digital")
    collapsed = (ch_d.beta[None, :] >= 2) | (ch_d.kappa[:, None] >= 2 * ch_d.beta[None, :])
    assert collapsed.any() and np.all(ch_d.eta_star[collapsed] == 0.0)
    below = float(np.mean(ch_d.eta_star / ch_d.taylor[None, :] < 1))
    assert abs(below - 0.60) < 0.005, below  # "below it on 60 % of the chart"


def test_02_fig3_at_40000_eta_star_0_793_with_eta_0_75_inside_and_digital_outside_at_0():
    from fti_analysis.paper.parameters import DESIGN_POINTS
    from fti_analysis.stability import exact_eta_bound, spectral_radius

    p = DESIGN_POINTS["fig3"]
    assert abs(exact_eta_bound(p.m, p.b, 40_000.0, p.lam) - 0.793) < 5e-4
    assert spectral_radius(0.75, p.m, p.b, 40_000.0, p.lam, "sampled") < 1
    assert spectral_radius(0.0, p.m, p.b, 40_000.0, p.lam, "digital") > 1


def test_02_quasipolynomial_roots_of_fig3_certified_with_the_rightmost_in_the_rhp():
    from fti_analysis.paper.parameters import DESIGN_POINTS
    from fti_analysis.stability import quasipolynomial_roots

    p = DESIGN_POINTS["fig3"]
    for eta in p.etas:
        qp = quasipolynomial_roots(eta, p.m, p.b, 40_000.0, p.lam)
        assert qp.count == qp.roots.size and qp.max_residual < 1e-12, eta
        assert qp.rightmost.real > 0, eta
        if eta == 0.2:  # "0.84 1/s for n = 1, eta = 0.2"
            n1 = qp.roots[np.argmin(np.abs(qp.roots - 2j * np.pi / p.lam))]
            assert abs(n1.real - 0.84) < 0.005


def test_02_quasipolynomial_28_is_unstable_exactly_when_eta_is_positive_at_every_paper_point():
    from fti_analysis.paper.parameters import DESIGN_POINTS, EXPERIMENT_POINTS
    from fti_analysis.stability import quasipolynomial_roots

    points = list(DESIGN_POINTS.values()) + list(EXPERIMENT_POINTS.values())
    n = 0
    for q in points:
        kq = float(np.mean(q.ke)) if q.name.startswith("fig") else 1e5
        for eta in q.etas or (0.0,):
            r = quasipolynomial_roots(eta, q.m, q.b, kq, q.lam)
            assert r.count == r.roots.size, (q.name, eta)
            assert (r.rightmost.real > 0) == (eta > 0), (q.name, eta)
            n += 1
    assert n == 10


# --- 05: the whole PUMA-model force loop (the simulator's rate and verdict on both sides
# of the bound, the same seven cases with 1e-3 for the notebook's 5 %:
# tests/test_closed_loop.py::test_simulated_rate_and_verdict_match_on_both_sides_of_the_bound;
# the Coulomb verdict at the Fig. 8 point: ::test_verdict_with_coulomb_friction; the
# 200-Hz window to 2 decimals: ::test_200_hz_window_of_the_dhat_scale) -----------------
POINTS_05 = {
    "fig3_eta0.2": (35_000.0, 45_000.0),
    "fig8": (40_000.0, 80_000.0),
    "fig12_eta0.2": (35_000.0, 45_000.0),
}


def test_05_fig8_point_is_stable_at_eta_0_3_and_its_largest_pole_is_the_z_axis():
    from fti_analysis import closed_loop as cl
    from fti_analysis import stability as st

    op8 = cl.operating_point("fig8")
    lin8 = cl.linearize(op8)
    rho = lin8.spectral_radius()
    assert rho < 1
    assert abs(rho - np.exp(-op8.k[2] / op8.b[2] * op8.lam)) < 1e-5
    z1 = st.closed_loop_poles(0.3, 1.0, 440.0, 40_000.0, 0.005)
    pair = z1[np.abs(z1.imag) > 0]
    assert pair.size == 2
    assert max(np.min(np.abs(lin8.force_poles() - zp)) for zp in pair) < 0.02


@pytest.fixture(scope="module")
def bounds_05():
    from fti_analysis import closed_loop as cl
    from fti_analysis import stability as st

    rows = []
    for name, kes in POINTS_05.items():
        op = cl.operating_point(name)
        b = op.b[0]
        for ke in kes:
            robot = {
                T: cl.closed_loop_eta_bound(cl.linearize(cl.replace_point(op, ke=ke, T=T)))
                for T in (0.005, 0.001, 0.0001)
            }
            rows.append(
                dict(
                    point=name, ke=ke, robot=robot,
                    taylor=float(st.taylor_eta_bound(1.0, b, op.lam)),
                    sampled=float(st.exact_eta_bound(1.0, b, ke, op.lam, model="sampled")),
                    digital=float(st.exact_eta_bound(1.0, b, ke, op.lam, model="digital")),
                )
            )  # fmt: skip
    return rows


def test_05_at_10_khz_eta_star_is_within_1_percent_of_sampled_and_6_to_16_above_taylor(bounds_05):
    assert len(bounds_05) == 6
    for r in bounds_05:
        fast = r["robot"][0.0001]
        # the notebook's former assert: 1.5 %; its text: "within 1 %"
        assert abs(fast / r["sampled"] - 1) < 0.01, r
        assert 0.055 < fast / r["taylor"] - 1 < 0.165, r
        assert 0.035 < r["robot"][0.001] / r["sampled"] - 1 < 0.075, r  # 1 kHz: 4-7 %


def test_05_at_200_hz_the_digital_model_is_never_stable_and_the_robot_loop_is(bounds_05):
    for r in bounds_05:
        assert r["digital"] == 0.0 and r["robot"][0.005] > 0.4, r
    (stiff,) = [r for r in bounds_05 if r["point"] == "fig8" and r["ke"] == 80_000.0]
    assert abs(stiff["robot"][0.005] - 0.45) < 0.005 and stiff["robot"][0.005] < stiff["taylor"]


def test_05_robot_loop_verdicts_at_1_khz_over_each_schedule_equal_the_sampled_models():
    from fti_analysis import closed_loop as cl
    from fti_analysis import stability as st
    from fti_analysis.paper.parameters import DESIGN_POINTS

    got = {}
    for name, dp in (("fig3_eta0.2", "fig3"), ("fig8", "fig8"), ("fig12_eta0.2", "fig11_12")):
        d = DESIGN_POINTS[dp]
        lins = {
            T: [cl.linearize(cl.operating_point(name, T=T, ke=k)) for k in POINTS_05[name]]
            for T in (0.005, 0.001)
        }
        for eta in d.etas:
            robot = {T: cl.worst_verdict(ls, eta) for T, ls in lins.items()}
            ref = st.stability_verdict(eta, d.m, d.b, list(POINTS_05[name]), d.lam)
            assert robot[0.001] == ref, (name, eta)
            assert (robot[0.001] == d.paper_verdict[eta]) == ((name, eta) != ("fig12_eta0.2", 0.8))
            got[(name, eta)] = robot
    assert got[("fig12_eta0.2", 0.8)][0.001] == "unstable"
    assert got[("fig8", 0.3)][0.005] == "oscillatory"


def test_05_eta_star_at_t_0_1_ms_is_within_1_5_percent_of_the_sampled_model():
    from fti_analysis import closed_loop as cl
    from fti_analysis import stability as st

    Ts = [0.005 / n for n in (1, 2, 3, 4, 5, 10, 20, 50)]
    for name, kes in POINTS_05.items():
        op = cl.operating_point(name, ke=kes[0])
        sw = cl.closed_loop_sweep(op, "T", Ts, eta_bound=True)
        ref = st.exact_eta_bound(1.0, op.b[0], kes[0], op.lam)
        assert abs(sw.eta_star[-1] / ref - 1) < 0.015, name


def test_05_eta_star_grows_with_ke_at_1_khz_and_falls_at_200_hz_and_b_100_is_below_taylor():
    from fti_analysis import closed_loop as cl
    from fti_analysis import stability as st

    kes = [1e4, 2e4, 4e4, 8e4, 1.6e5, 3.2e5]
    by_T = {
        T: cl.closed_loop_sweep(cl.operating_point("fig8", T=T), "ke", kes, eta_bound=True)
        for T in (0.001, 0.005)
    }
    assert np.all(np.diff(by_T[0.001].eta_star) > 0)
    assert np.all(np.diff(by_T[0.005].eta_star) <= 0)
    bs = [100.0, 200.0, 400.0, 600.0, 800.0, 1000.0]
    sw = cl.closed_loop_sweep(cl.operating_point("fig8"), "b", bs, eta_bound=True)
    assert abs(sw.eta_star[0] - 0.254) < 5e-4
    assert sw.eta_star[0] < st.taylor_eta_bound(1, 100.0, 0.005)


def test_05_time_delay_loop_48_is_stable_at_the_three_points_and_along_the_travel():
    from fti_analysis import closed_loop as cl

    eig = []
    for name in POINTS_05:
        ev = cl.tdc_eigenvalues(cl.operating_point(name).q)
        assert ev.stable and np.all(ev.eigenvalues > 0), name
        eig.extend(ev.eigenvalues)
    assert (round(min(eig), 2), round(max(eig), 2)) == (0.28, 0.76)
    op8 = cl.operating_point("fig8")
    arm = op8.plant
    for dz in (-0.3, -0.2, -0.1, 0.0, 0.1):
        q = arm.ikine(arm.fkine(op8.q) + np.array([0.0, 0.0, dz]), op8.q)
        assert cl.tdc_eigenvalues(q).stable, dz


def test_05_at_1_khz_the_loop_is_unstable_from_dhat_scale_2_3_before_the_48_limit_2_77():
    from fti_analysis import closed_loop as cl

    op8 = cl.operating_point("fig8")
    s48 = cl.tdc_eigenvalues(op8.q).stable_scales[1]
    grid = np.linspace(2.25, 2.5, 11)
    sw = cl.closed_loop_sweep(cl.operating_point("fig8", T=0.001), "dhat_scale", grid)
    assert sw.rho[0] < 1 and np.any(sw.rho >= 1)
    s_first = grid[np.argmax(sw.rho >= 1)]
    assert abs(s_first - 2.3) < 1e-9 and abs(s48 - 2.77) < 0.005


def test_05_brent_finds_the_200_hz_dhat_window_ends_inside_0_3_0_5_and_1_25_1_35():
    from scipy.optimize import brentq

    from fti_analysis import closed_loop as cl

    op200 = cl.operating_point("fig8", T=0.005)

    def rho_minus_1(s):
        return cl.closed_loop_sweep(op200, "dhat_scale", [s]).rho[0] - 1.0

    s_lo = brentq(rho_minus_1, 0.25, 0.5, xtol=1e-3)
    s_hi = brentq(rho_minus_1, 1.0, 1.5, xtol=1e-3)
    assert 0.3 < s_lo < 0.5 and 1.25 < s_hi < 1.35, (s_lo, s_hi)


@pytest.mark.parametrize("name", ["fig3_eta0.2", "fig12_eta0.2"])
def test_05_verdict_with_coulomb_friction_at_the_fig3_and_fig12_points(name):
    from fti_analysis import closed_loop as cl

    op = cl.operating_point(name)
    lin = cl.linearize(op)
    eta_star = cl.closed_loop_eta_bound(lin)
    for f in (0.9, 1.1):
        v = cl.validate(op, f * eta_star, lin=lin, coulomb=True, dx=2e-5, duration=2.0)
        assert v.predicted_stable == v.simulated_stable == (f < 1), f
        if f < 1:
            assert v.final_amplitude < 0.25 * op.fd
        else:
            assert not v.contact_kept


# --- 10: the contact transition (the KR210 of the bounce report, placeholder inertias;
# the one-axis loop against the full robot: tests/test_approach_robot.py) ---------------
KE_10 = (2e4, 2e5)
V_IMPACT_10, V_SLOW_10, FD_10 = 0.04, 0.012, 20.0


@pytest.fixture(scope="module")
def kr210_loop():
    """The notebook's loop: pose_force_loop of the KR210 + 5 kg tool at q0, along -z,
    m = 200, b = 6000, 500 Hz, lam = T, the JR3-like sensor."""
    import rtbdata

    from fti_analysis.analysis import pose_force_loop
    from fti_analysis.design import Sensor
    from fti_analysis.robot import Tool, from_urdf

    urdf = Path(rtbdata.__path__[0]) / "xacro/kuka_description/kuka_kr210/urdf/kr210l150.urdf"
    model = from_urdf(urdf, "tool0")
    t = model.tool
    tool = Tool(mass=5.0, com=tuple(0.5 * np.array(t.tcp)), tcp=t.tcp, rotation=t.rotation)
    plant = model.replace(tool=tool, name="KR210 + 5 kg tool")
    q0 = np.array([0.0, 0.2, 0.1, 0.0, 1.27, 0.0])
    return pose_force_loop(plant, q0, (0.0, 0.0, -1.0), 200.0, 6000.0, 0.002, T=0.002,
                           sensor=Sensor(31.25, 1), model=model)  # fmt: skip


@pytest.fixture(scope="module")
def kr210_design(kr210_loop):
    return kr210_loop.design(*KE_10)


@pytest.fixture(scope="module")
def kr210_limit(kr210_loop, kr210_design):
    return kr210_loop.approach_speed_limit(kr210_design.eta, *KE_10, full_output=True)


@pytest.fixture(scope="module")
def kr210_infeasible(kr210_loop):
    return kr210_loop.design(*KE_10, approach_speed=V_IMPACT_10)


def test_10_linear_design_certifies_eta_0_0033_to_0_0035_with_damping_met(kr210_design):
    d = kr210_design
    assert d.zeta_min == 0.2 and d.zeta_met and d.zeta >= d.zeta_min
    assert 0.0033 < d.eta < 0.0035 and d.eta < d.eta_star


def test_10_at_40_mm_s_the_stiff_wall_throws_the_tool_off_at_the_impact_the_soft_does_not(
    kr210_loop, kr210_design
):
    hit = kr210_loop.approach_response(kr210_design.eta, KE_10[1], speed=V_IMPACT_10)
    first = hit.contact_loss_times[0] - hit.impact_time
    assert hit.contact_losses >= 1 and 0 < first < 0.2 and hit.outcome == "settles"
    assert 175 < hit.peak_force < 190
    soft = kr210_loop.approach_response(kr210_design.eta, KE_10[0], speed=V_IMPACT_10)
    assert soft.contact_losses == 0


def test_10_speed_limit_12_to_15_mm_s_at_the_stiff_wall_kept_at_0_9x_lost_at_1_1x(
    kr210_loop, kr210_design, kr210_limit
):
    lim = kr210_limit
    assert 0.012 < lim.speed < 0.015 and lim.ke == KE_10[1]
    r = {f: kr210_loop.approach_response(kr210_design.eta, lim.ke, speed=f * lim.speed)
         for f in (0.9, 1.1)}  # fmt: skip
    assert r[0.9].contact_losses == 0 and r[1.1].contact_losses >= 1


def test_10_design_at_40_mm_s_infeasible_a_slower_approach_or_larger_b_would_do(
    kr210_infeasible,
):
    d = kr210_infeasible
    remedy = {r.parameter: r for r in d.remedies}
    assert not d.feasible and d.eta is None
    assert remedy["approach_speed"].value < V_IMPACT_10 and remedy["b"].value > 6000.0
    assert remedy["rate_hz"].value is None and remedy["cutoff_hz"].value is None


def test_10_b_search_keeps_contact_at_40_mm_s_with_the_first_grid_b_above_the_remedys(
    kr210_loop, kr210_infeasible
):
    d = kr210_loop.design(*KE_10, approach_speed=V_IMPACT_10, b_range=(2000.0, 30000.0))
    b_remedy = {r.parameter: r for r in kr210_infeasible.remedies}["b"].value
    below = max(r["b"] for r in d.impedance_search if r["b"] < d.loop.b)
    assert d.feasible and d.loop.b >= b_remedy > below
    assert d.approach_speed_limit > V_IMPACT_10
    kept = d.loop.approach_response(d.eta, d.approach_ke, speed=V_IMPACT_10)
    assert kept.contact_losses == 0


def test_10_above_eta_star_the_loop_bounces_with_its_force_below_3_fd(
    kr210_loop, kr210_design, kr210_limit
):
    d = kr210_design
    eta = 1.2 * d.eta_star
    assert V_SLOW_10 < kr210_limit.speed and kr210_loop.spectral_radius(eta, d.ke_worst) > 1
    r = kr210_loop.approach_response(eta, d.ke_worst, speed=V_SLOW_10, duration=8.0)
    assert r.outcome == "bounces" and not r.equilibrium_stable and r.bounce_peak < 3 * FD_10


def test_10_a_free_space_spring_of_20000_makes_a_stable_bounce_beside_the_equilibrium(
    kr210_loop, kr210_design
):
    ret = (FD_10 + 20000.0 * 0.005) / 6000.0
    r = kr210_loop.approach_response(kr210_design.eta, KE_10[1], speed=V_IMPACT_10,
                                     return_speed=ret, duration=6.0)  # fmt: skip
    c = r.cycle
    assert r.coexists and c is not None and c.stable and c.contact_losses == 1
    assert 0.1 < c.period < 0.15


def test_10_an_ideal_inner_loop_moves_eta_and_the_limit_by_less_than_10_percent(
    kr210_design, kr210_limit
):
    from fti_analysis.design import ForceLoop, Sensor

    ideal = ForceLoop(200.0, 6000.0, 0.002, sensor=Sensor(31.25, 1))
    d = ideal.design(*KE_10)
    lim = ideal.approach_speed_limit(d.eta, *KE_10)
    assert abs(d.eta / kr210_design.eta - 1) < 0.1
    assert abs(lim / kr210_limit.speed - 1) < 0.1
    assert ideal.approach_response(d.eta, KE_10[1], speed=V_IMPACT_10).contact_losses >= 1


# --- 11: the laws on the paper's loops.  Duan = Jung, the designs' damping, the Franka
# row's reason, the figure's data: tests/test_baselines.py.  Here the S = 0 trap and the
# stock admittance's crack, each against a reference of its own.


def test_11_the_s_zero_trap_limit_holds_in_a_brute_force_run():
    """The stock admittance with S = 0 (D = 0) at 1 kHz: a brute-force run of its own step
    on an ideal position interface decays at 0.9 of its stiffness limit (290 N/m) and
    grows at 1.1; with the S for D = b the limit is over 100 times higher."""
    from _brute import growth_per_period, simulate

    from fti_analysis.controller.laws import AdmittanceLaw, stiffness_for_damping
    from fti_analysis.design import LawLoop
    from fti_analysis.paper.baselines import CASES

    c = CASES["sec7"]
    law = AdmittanceLaw(c.m, 1.0, 0.0, c.T)
    lim = LawLoop(law).ke_limit()
    assert 280.0 < lim < 300.0
    for factor, grows in ((0.9, False), (1.1, True)):
        rate = growth_per_period(simulate(law, factor * lim, 20.0, 20_000), 1)
        assert (rate > 1.0) == grows, factor
    damped = AdmittanceLaw(c.m, 1.0, stiffness_for_damping(c.b, c.m, 1.0), c.T)
    assert LawLoop(damped).ke_limit() > 100 * lim


def test_11_the_stock_admittance_loses_the_crack_by_its_springs_share_of_the_wall():
    """On the Sec. VII crack the stock admittance's spring S toward the reference takes its
    share of the wall's 0.02 m: quasi-statically f drops by S k_e/(S + k_e) x 0.02 m
    (603 N at 8e4 N/m), far beyond f_d = 20 N; the table's peak is within 5 % of it."""
    from fti_analysis.controller.laws import stiffness_for_damping
    from fti_analysis.paper import baselines

    c = baselines.CASES["sec7"]
    S, ke = stiffness_for_damping(c.b, c.m, 1.0), c.ke[1]
    quasi = S * ke / (S + ke) * c.crack[0]
    row = next(
        r for r in baselines.compare("sec7").table if r["label"] == "ros2 admittance (stock)"
    )
    assert abs(row["crack_peak"] / quasi - 1.0) < 0.05
    assert row["crack_lost_at"] > 0.0
