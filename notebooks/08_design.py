# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %%
# %matplotlib inline

# %% [markdown]
# # 08 — Design your own loop: the Sec. VIII force loop as implemented
#
# The exact bounds of notebook 02 are for the paper's idealised loop: an ideal force
# measurement and (17) at the controller's rate.  `fti_analysis.design.ForceLoop`
# is the loop as a user implements it:
#
# * the impedance law (41) with $K = 0$ in contact, evaluated at every controller
#   tick $T$ from $x$, $\dot x$ and the **sensor's reading**, its acceleration
#   command held over the tick and realised exactly (an ideal inner loop), or by
#   time-delay control (42) on a robot of given inertia (`inner="tdc"`);
# * $\Omega$ updated by (17) every $\lambda = N T$, with the error of the previous
#   update instant (`"literal"`, Eq. (17) as printed) or of the current one
#   (`"immediate"`);
# * a `Sensor`: a first-order low-pass on the true force, sampled at each tick and
#   used `delay_samples` ticks later;
# * a stiffness known only as a range: `eta_bound_over(ke_min, ke_max)` is certified
#   over the interval, not only on grid points.
#
# Here: the Sec. VIII $z$ axis ($m = 50$, $b = 1571$, 200 Hz, $\lambda = T$), with the
# JR3-like sensor the simulations of notebook 06 use (31.25 Hz low-pass, one tick of
# delay), on the assumed stiffness range $10^4 \ldots 10^6$ N/m.  Throughout, $m$
# and $b$ are the **target impedance** of (41), not the robot's mass.

# %%
import matplotlib.pyplot as plt
import numpy as np

from fti_analysis.design import ForceLoop, Sensor, eta_chart
from fti_analysis.paper.experiments import force_axis_inertia, read_sensitivity
from fti_analysis.paper.parameters import (
    B_EXPERIMENT_Z,
    EXPERIMENT_POINTS,
    KE_EXPERIMENT,
    LAM_PAPER,
    M_EXPERIMENT,
)
from fti_analysis.sensor import ForceSensor

m, b, lam = M_EXPERIMENT, B_EXPERIMENT_Z, LAM_PAPER
jr3 = Sensor.from_force_sensor(ForceSensor())
sensors = {
    "ideal": Sensor(),
    "filter only": Sensor(cutoff_hz=jr3.cutoff_hz),
    "delay only": Sensor(delay_samples=jr3.delay_samples),
    "JR3-like": jr3,
}
loops = {name: ForceLoop(m, b, lam, sensor=s) for name, s in sensors.items()}
print(jr3, "| Taylor bound (32):", f"{loops['ideal'].taylor_bound():.4f}")

# %% [markdown]
# ## 1. How much the filter and the delay shrink η*

# %%
kes = (1e4, 3e4, 1e5)
print(f"{'sensor':<12}" + "".join(f"  ke={k:>7.0e}" for k in kes) + "   over 1e4..1e5 (worst ke)")
for name, loop in loops.items():
    eta = loop.eta_bound(np.array(kes))
    over, ke_w = loop.eta_bound_over(1e4, 1e5)
    print(f"{name:<12}" + "".join(f"  {e:11.4f}" for e in eta) + f"   {over:.4f} ({ke_w:.3g})")
ideal, real = loops["ideal"].eta_bound(1e5), loops["JR3-like"].eta_bound(1e5)
print(f"at 1e5 N/m the JR3-like sensor leaves {100 * real / ideal:.0f} % of the ideal eta*")
assert real < loops["filter only"].eta_bound(1e5) < ideal
assert real < loops["delay only"].eta_bound(1e5) < ideal

# %% [markdown]
# ## 2. Are the paper's η = 0.02 (curved sheet) and η = 0.001 (flat) safe?
#
# `ke_limit(eta)` is the stiffness up to which the loop stays stable.  With the ideal
# inner loop, over the assumed range $10^4 \ldots 10^6$ N/m neither is safe with the
# JR3-like sensor: above a stiffness the loop is unstable **for every η** (the
# impedance loop itself, with the filter's and the delay's lag, loses stability; the
# adaptation cannot help).

# %%
etas = {name: EXPERIMENT_POINTS[name].etas[0] for name in ("exp_curved", "exp_flat")}
for name, loop in loops.items():
    limits = {k: loop.ke_limit(e) for k, e in etas.items()}
    print(f"{name:<12}" + "  ".join(f"{k} (eta={etas[k]:g}): stable up to {v:9.4g} N/m" for k, v in limits.items()))
eta_over, ke_zero = loops["JR3-like"].eta_bound_over(*KE_EXPERIMENT)
print(f"JR3-like over {KE_EXPERIMENT[0]:g}..{KE_EXPERIMENT[1]:g}: eta* = {eta_over:g}, "
      f"unstable for every eta from ke = {ke_zero:.4g} N/m")
assert eta_over == 0.0 and 1.3e5 < ke_zero < 1.45e5
for e in etas.values():  # both are safe at the nominal 1e5 N/m of the simulations
    assert loops["JR3-like"].spectral_radius(e, 1e5) < 1

# %% [markdown]
# **But the simulated experiments do not lose stability there.**  The sensitivity
# sweep of notebook 06 (committed in `figures/sensitivity.csv`) runs the flat
# experiment at three times the nominal stiffness, 3e5 N/m, and it settles.  The
# difference is the inner loop: the analysis above realises the command exactly
# ($\ddot x = V$), while the simulations use time-delay control (42),
# $\tau = \tau(t - T) + \hat D(u - \ddot q(t - T))$, whose torque memory carries the
# previous tick's contact force.  `ForceLoop(inner="tdc")` models (42) on one axis: a
# robot of inertia $m_r$ pressed on the wall, $m_r \ddot x = \tau - f_e$, with the
# controller's model $\hat m$.  `experiments.force_axis_inertia` gives both for the
# PUMA 560 at the experiments' start pose: $m_r = 1/(J D^{-1} J^T)_{zz}$, and
# $\hat m$ from the nominal model, which lacks the 1 kg tool.

# %%
rows = read_sensitivity("../figures/sensitivity.csv")
row = next(r for r in rows if r["experiment"] == "exp_flat" and r["field"] == "ke" and r["value"] == 3.0)
mr, mhat = force_axis_inertia("exp_flat")
tdc = ForceLoop(m, b, lam, sensor=jr3, inner="tdc", robot_mass=mr, model_mass=mhat)
print(f"six-axis simulation, flat, ke x 3 = 3e5 N/m: settled = {bool(row['settled'])}, "
      f"band = {row['band_motion_pct']:.1f} %, diverged = {row['diverged']}")
print(f"apparent inertia along z: m_r = {mr:.2f} kg, controller's model {mhat:.2f} kg")
print(f"eta* at 3e5 N/m: ideal inner loop {loops['JR3-like'].eta_bound(3e5):g}, "
      f"TDC {tdc.eta_bound(3e5):.4f}")
eta_tdc, ke_tdc = tdc.eta_bound_over(*KE_EXPERIMENT)
print(f"TDC over {KE_EXPERIMENT[0]:g}..{KE_EXPERIMENT[1]:g}: eta* = {eta_tdc:.4f} (worst at {ke_tdc:.3g} N/m); "
      + ", ".join(f"{k} eta = {e:g} {'safe' if e < eta_tdc else 'NOT safe'}" for k, e in etas.items()))
assert row["settled"] and not row["diverged"] and loops["JR3-like"].eta_bound(3e5) == 0.0
assert tdc.eta_bound(3e5) > etas["exp_flat"] and all(e < eta_tdc for e in etas.values())

# %% [markdown]
# So for the loop the simulations actually run, both of the paper's η are safe over
# the whole assumed range.  The one-axis picture leaves out the coupling to the other
# axes; the whole robot loop, `analysis.robot_loop` (notebook 07, section 5), takes it
# in.

# %% [markdown]
# ## 3. The chart η*(β, κ) with and without the filter and the delay
#
# β = bλ/m and κ = k_eλ²/m; the white line is where the Taylor bound (32),
# β/(β + 1), equals η*: above it (a stiffer contact for the same β) the Taylor
# bound is **not safe**.  With the JR3-like sensor there is no such line: the Taylor
# bound is above η* on the whole chart.  The dots mark the Sec. VIII loop over the
# assumed stiffness range.

# %%
beta = np.geomspace(0.02, 2.5, 64)
kappa = np.geomspace(1e-3, 3.0, 64)
charts = {name: eta_chart(beta, kappa, lam=lam, sensor=sensors[name]) for name in ("ideal", "JR3-like")}
fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
for ax, (name, chart) in zip(axes, charts.items(), strict=True):
    mesh = ax.pcolormesh(beta, kappa, chart.eta_star, shading="auto", vmin=0, vmax=0.8)
    ax.contour(beta, kappa, chart.taylor[None, :] - chart.eta_star, [0.0], colors="w")
    ax.plot([b * lam / m] * 2, [k * lam**2 / m for k in KE_EXPERIMENT], "ro-")
    ax.set(xscale="log", yscale="log", xlabel="beta = b lam / m", title=f"eta*, {name} sensor")
axes[0].set_ylabel("kappa = ke lam^2 / m")
fig.colorbar(mesh, ax=axes, label="eta*")
unsafe = {n: float(np.mean(c.taylor[None, :] > c.eta_star)) for n, c in charts.items()}
print("share of the chart where the Taylor bound exceeds eta*:",
      ", ".join(f"{n} {100 * u:.0f} %" for n, u in unsafe.items()))
assert unsafe["JR3-like"] > unsafe["ideal"]

# %% [markdown]
# ## 4. "literal" against "immediate" update timing, and a faster controller
#
# Using the error of the current update instant removes one period of delay from
# (17), but it also feeds that error straight into the same tick's command.  Running
# the impedance at 1 kHz while (17) still adapts every 5 ms ($N = 5$) moves the
# stability limit in stiffness.

# %%
cases = {}
for sname in ("ideal", "JR3-like"):
    s = sensors[sname]
    slow = Sensor(s.cutoff_hz, 5 * s.delay_samples)  # the same 5 ms of delay at 1 kHz
    for upd in ("literal", "immediate"):
        cases[(sname, "200 Hz", upd)] = ForceLoop(m, b, lam, update=upd, sensor=s)
        cases[(sname, "1 kHz", upd)] = ForceLoop(m, b, lam, T=0.001, update=upd, sensor=slow)
table = {key: loop.eta_bound(np.array([1e4, 1e5])) for key, loop in cases.items()}
print(f"{'sensor':<9} {'rate':<7} {'update':<10} eta*(1e4)  eta*(1e5)  Taylor  eta*=0 from ke")
for key, loop in cases.items():
    over, k0 = loop.eta_bound_over(1e4, 1e6)
    print(f"{key[0]:<9} {key[1]:<7} {key[2]:<10} {table[key][0]:9.4f}  {table[key][1]:9.4f}  "
          f"{'UNSAFE' if loop.taylor_bound() > table[key][1] else 'safe':<6}  "
          + (f"{k0:.4g}" if over == 0 else "-"))
better = [key for key in cases if key[2] == "immediate"
          and table[key][1] > table[(key[0], key[1], "literal")][1]]
print("immediate raises eta*(1e5) for:", ", ".join(f"{k[0]} {k[1]}" for k in better))
assert ("ideal", "200 Hz", "immediate") in better
assert ("JR3-like", "200 Hz", "immediate") not in better  # the fresh error does not help there

# %% [markdown]
# ## 5. A certified design over the nominal range
#
# `design(ke_min, ke_max)` recommends the η that maximises the worst-case decay rate
# over the range while every pole keeps a damping ratio ≥ ζ_min, the b range that
# keeps it stable at that η, and the predicted force step at the slowest and the
# fastest stiffness (exact discrete response).  With the ideal inner loop and the
# paper's $b_z = 1571$ no η reaches ζ ≥ 0.3 with the JR3-like sensor: the impedance
# poles themselves ring.  The paper's $b = 3142$ of the $x$ and $y$ axes does; so does
# $b_z = 1571$ with the TDC inner loop, over the whole assumed range.

# %%
designs = {bz: ForceLoop(m, bz, lam, sensor=jr3).design(1e4, 1e5, zeta_min=0.3) for bz in (b, 2 * b)}
for bz, d in designs.items():
    print(f"b = {bz:g}: eta* = {d.eta_star:.4f}, recommended eta = {d.eta:.4f}, worst damping "
          f"{d.zeta:.3f} ({'met' if d.zeta_met else 'not met'}), slowest step overshoot "
          f"{d.step_slowest.overshoot:.0f} %, settling {d.step_slowest.settling:.2f} s")
assert not designs[b].zeta_met and designs[2 * b].zeta_met
assert designs[2 * b].eta_star > designs[b].eta_star
design_tdc = tdc.design(*KE_EXPERIMENT, zeta_min=0.3)
print(f"TDC, b = {b:g}, over {KE_EXPERIMENT[0]:g}..{KE_EXPERIMENT[1]:g}: eta* = {design_tdc.eta_star:.4f}, "
      f"recommended eta = {design_tdc.eta:.4f}, worst damping {design_tdc.zeta:.3f} "
      f"({'met' if design_tdc.zeta_met else 'not met'})")
assert design_tdc.zeta_met
design = designs[2 * b]
design

# %%
fig = design.plot()
