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
# # 10 — The contact transition: a certified η that leaves the wall at the impact
#
# The bounds of notebooks 02-08 are about the loop **in contact**: a linear loop,
# stable or not at a given η.  The arm first has to get there.  It approaches in free
# space, hits the wall, and a wall can only push: if the impact throws the tool
# back, the contact force is zero for a while, the controller goes back to its
# free-space law, and the loop is no longer the one the bound speaks of.
# `ForceLoop.approach_response` runs the one-axis loop through that transition
# exactly (free space and contact as two linear modes, the switches inside a tick
# located in closed form), `ForceLoop.approach_speed_limit` gives the largest
# approach speed without contact loss, and `ForceLoop.design(..., approach_speed=)`
# designs for it.
#
# The case is a bounce report on a large arm:
#
# * **KUKA KR210 L150**, the URDF `kr210l150.urdf` of rtb-data, tip `tool0`, with a
#   5 kg tool its controller's model lacks, at q0 = (0, 0.2, 0.1, 0, 1.27, 0), force
#   along −z.  **Its inertial data are PLACEHOLDERS**: plausible masses (1385.5 kg
#   for link 1 down to 6.3 kg for link 6) but the file does not say where they come
#   from and no published source is known to this project.  Every number below
#   describes this model, not the real KR210;
# * the target impedance along the force m = 200 kg, b = 6000 N s/m, 500 Hz,
#   λ = T = 2 ms, update `"literal"`, the JR3-like sensor (31.25 Hz low-pass, one
#   tick late), f_d = 20 N, time-delay control (42) as the inner loop
#   (`pose_force_loop`);
# * the wall's stiffness is known only as a range, 2e4 … 2e5 N/m;
# * the approach: 10 mm in 0.5 s (a minimum-jerk reference) onto a wall 5 mm below,
#   so the tool meets the wall at about 40 mm/s (the full-robot simulation of
#   `tests/test_approach_robot.py` measures 39.6 mm/s, a peak of 176 N, and contact
#   lost and regained at about 7 Hz).
#
# This notebook stays on the one-axis loop; `tests/test_approach_robot.py` checks its
# predictions against the full nonlinear robot.

# %%
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import rtbdata
from IPython.display import Markdown, display

from fti_analysis.analysis import pose_force_loop
from fti_analysis.design import ForceLoop, Sensor
from fti_analysis.paper.figures import markdown_table
from fti_analysis.robot import Tool, from_urdf

KR210_URDF = Path(rtbdata.__path__[0]) / "xacro/kuka_description/kuka_kr210/urdf/kr210l150.urdf"
Q0 = np.array([0.0, 0.2, 0.1, 0.0, 1.27, 0.0])  # the contact pose of the report (rad)
DOWN = (0.0, 0.0, -1.0)  # the force direction
M, B, LAM = 200.0, 6000.0, 0.002  # target impedance (kg, N s/m) and lam = T (s): 500 Hz
JR3 = Sensor(cutoff_hz=31.25, delay_samples=1)  # JR3-like: 31.25 Hz low-pass, 1 tick late
FD = 20.0  # desired force (N)
KE_MIN, KE_MAX = 2e4, 2e5  # the assumed wall stiffness range (N/m)
V_IMPACT = 0.04  # the report's impact speed (m/s): 10 mm in 0.5 s, the wall half-way
V_SLOW = 0.012  # a slower approach (m/s), below the designed eta's speed limit

model = from_urdf(KR210_URDF, "tool0")  # the controller's model: PLACEHOLDER inertias
tool = Tool(mass=5.0, com=tuple(0.5 * np.array(model.tool.tcp)), tcp=model.tool.tcp,
            rotation=model.tool.rotation)
plant = model.replace(tool=tool, name="KR210 + 5 kg tool")
loop = pose_force_loop(plant, Q0, DOWN, M, B, LAM, T=LAM, sensor=JR3, model=model)
print(f"links' masses (kg, placeholders): {', '.join(f'{L.m:g}' for L in model.links)}")
print(f"apparent inertia along -z at q0: {loop.robot_mass:.1f} kg (the model's: {loop.model_mass:.1f} kg)")

# %% [markdown]
# ## 1. The linear design certifies η
#
# `design(ke_min, ke_max)` (notebook 08) picks the η with the fastest worst-case decay
# whose poles all keep a damping ratio ≥ `zeta_min` over the whole range (by default
# `stability.ZETA_OSCILLATORY`, 0.2, the package's threshold of "oscillatory").

# %%
design = loop.design(KE_MIN, KE_MAX)
print(f"eta* over {KE_MIN:g}..{KE_MAX:g} N/m = {design.eta_star:.4f} (worst at {design.ke_worst:.3g} N/m)")
print(f"recommended eta = {design.eta:.5f}, worst damping {design.zeta:.3f}: zeta >= {design.zeta_min:g} met = {design.zeta_met}")

# %% [markdown]
# ## 2. At the impact speed it leaves the wall
#
# The same η, the loop run from the free approach at 40 mm/s through the impact.  On
# the stiffest wall the impact's peak force is about nine times f_d and the tool is
# thrown back off the wall; on the softest it stays on.  The η is not unstable: the
# loop comes back and settles, but the force was zero for a while, which the linear
# bound cannot say.

# %%
eta = design.eta
hit = loop.approach_response(eta, KE_MAX, speed=V_IMPACT)
soft = loop.approach_response(eta, KE_MIN, speed=V_IMPACT)
for name, r in (("2e5 N/m", hit), ("2e4 N/m", soft)):
    print(f"{name}: peak {r.peak_force:.1f} N, contact losses {r.contact_losses}, "
          f"off the wall {1e3 * r.time_off_wall:.1f} ms, outcome {r.outcome!r}")
first_loss = hit.contact_loss_times[0] - hit.impact_time
print(f"on 2e5 N/m the tool leaves the wall {1e3 * first_loss:.1f} ms after the impact")

# %% [markdown]
# ## 3. The approach speed limit at that η
#
# `approach_speed_limit(eta, ke_min, ke_max)` is the largest approach speed with no
# contact loss over the range (its search and its blind spots are in its docstring).
# Just below it the loop keeps contact, just above it does not.

# %%
limit = loop.approach_speed_limit(eta, KE_MIN, KE_MAX, full_output=True)
print(f"approach speed limit at eta = {eta:.5f}: {1e3 * limit.speed:.2f} mm/s, "
      f"worst at {limit.ke:.3g} N/m (the report's approach: {1e3 * V_IMPACT:.0f} mm/s)")
around = {f: loop.approach_response(eta, limit.ke, speed=f * limit.speed) for f in (0.9, 1.1)}
for f, r in around.items():
    print(f"{f:.1f} x the limit: contact losses {r.contact_losses}, peak {r.peak_force:.1f} N")

# %% [markdown]
# ## 4. Designing for the approach
#
# `design(..., approach_speed=0.04)` asks the design to keep contact at that speed too.
# With b = 6000 none of the damped η it tries does: the design is infeasible, and it says what would make
# it feasible, each change alone: a slower approach (the largest limit of the η it
# tried, here a very slow adaptation), or a larger b.  A faster controller or sensor
# does not help within 16 times the present ones.

# %%
infeasible = loop.design(KE_MIN, KE_MAX, approach_speed=V_IMPACT)
infeasible

# %% [markdown]
# With `b_range` the design searches the target damping too, on a 7-point log grid:
# the b with the fastest worst-case decay among those that keep ζ ≥ 0.2 and contact at
# 40 mm/s.  The speed limits are computed from the fastest-decaying b down, until no
# b left can decay faster than the one found (the empty cells): b = 4932 and 7746 keep
# the damping but not contact (their limits are below 40 mm/s), and the grid's next b,
# the first above the remedy's, is chosen.  At 40 mm/s on the stiffest wall its response
# keeps contact.

# %%
redesign = loop.design(KE_MIN, KE_MAX, approach_speed=V_IMPACT, b_range=(2000.0, 30000.0))
rows = [
    (r["b"], r["feasible"], r["eta"] if r["feasible"] else None,
     1e3 * r["approach_speed_limit"] if r["approach_speed_limit"] > 0 else None)  # nan: not tried
    for r in redesign.impedance_search
]
display(Markdown(markdown_table(["b (N s/m)", f"ζ ≥ {redesign.zeta_min:g}", "η (damping only)", "speed limit (mm/s)"],
                                rows, [".4g", "", ".4g", ".3g"])))
kept = redesign.loop.approach_response(redesign.eta, redesign.approach_ke, speed=V_IMPACT)
print(f"chosen b = {redesign.loop.b:.4g} N s/m, eta = {redesign.eta:.5f}, "
      f"speed limit {1e3 * redesign.approach_speed_limit:.1f} mm/s")
print(f"at {1e3 * V_IMPACT:.0f} mm/s on {redesign.approach_ke:.3g} N/m: contact losses {kept.contact_losses}, "
      f"peak {kept.peak_force:.1f} N, 2 % settling {kept.settling_time:.2f} s")

# %% [markdown]
# ## 5. Above η*: it bounces, and does not blow up
#
# At 1.2 η* the contact equilibrium on the stiffest wall is unstable (a spectral
# radius above 1), but the linear loop's growing oscillation cannot grow past the
# wall: each time the force would go negative the tool leaves, the controller returns
# to free space and comes back.  Approached at 12 mm/s, slowly enough to keep contact
# at the designed η, the loop bounces to the end of an 8 s run with a
# force of about 2 f_d at the hits.  When the response's tail is close to a periodic
# orbit of the sampled loop, `cycle` is that orbit (a `BounceCycle`: period, Floquet
# multipliers, stable or not); here the bounce drifts against the controller's clock
# and only its mean interval describes it.

# %%
eta_high = 1.2 * design.eta_star
rho_high = loop.spectral_radius(eta_high, design.ke_worst)
bounce = loop.approach_response(eta_high, design.ke_worst, speed=V_SLOW, duration=8.0)
print(f"eta = 1.2 eta* = {eta_high:.4f}: spectral radius {rho_high:.4f} at {design.ke_worst:.3g} N/m")
print(f"outcome {bounce.outcome!r}, {bounce.contact_losses} contact losses in {bounce.t[-1]:.0f} s, "
      f"largest force in the last quarter {bounce.bounce_peak:.0f} N")
if bounce.cycle is not None:
    c = bounce.cycle
    print(f"bounce cycle: period {c.period:.3f} s, |multipliers| {np.round(np.abs(c.multipliers[:3]), 3)}, stable {c.stable}")
else:
    print(f"no periodic orbit: mean time between losses {bounce.bounce_interval:.2f} s")

# %% [markdown]
# A bounce can also last **below** η*, beside a stable contact equilibrium.  The
# free-space law is what brings the tool back after a loss: with K = 0 along the axis
# (as above) at f_d/b = 3.3 mm/s.  A controller that keeps a spring K_z along the axis
# in free space pulls it back toward its reference, held 5 mm beyond the wall, at
# about (f_d + K_z · 5 mm)/b (the `return_speed`): with K_z = 20000 N/m that is
# 20 mm/s, above the speed limit, so every return is another impact that throws the
# tool off again.  The loop then has two attractors, and the approach decides which one
# it ends in.

# %%
K_Z = 20000.0  # a free-space stiffness along the axis (N/m) that keeps the bounce going
spring = loop.approach_response(eta, KE_MAX, speed=V_IMPACT, return_speed=(FD + K_Z * 0.005) / B, duration=6.0)
orbit = spring.cycle
print(f"return at {1e3 * (FD + K_Z * 0.005) / B:.0f} mm/s: outcome {spring.outcome!r}, "
      f"two attractors (coexists) {spring.coexists}")
print(f"bounce cycle: period {orbit.period:.3f} s, {orbit.contact_losses} loss per period, peak {orbit.peak_force:.1f} N, "
      f"|multipliers| {np.round(np.abs(orbit.multipliers[:3]), 3)}, stable {orbit.stable}")

# %% [markdown]
# ## 6. The force at the impact
#
# The true contact force of each run (the first 2 s; the whole 8 s of the bounce); the
# dashed lines mark where the tool leaves the wall (`contact_loss_times`).

# %%
runs = {
    f"designed eta, {1e3 * V_IMPACT:.0f} mm/s, b = {B:g}": hit,
    f"designed eta, 0.9 x the limit ({0.9e3 * limit.speed:.1f} mm/s)": around[0.9],
    f"designed eta, 1.1 x the limit ({1.1e3 * limit.speed:.1f} mm/s)": around[1.1],
    f"b = {redesign.loop.b:.4g} from the search, {1e3 * V_IMPACT:.0f} mm/s": kept,
    f"1.2 eta*, {1e3 * V_SLOW:.0f} mm/s": bounce,
}
fig, axes = plt.subplots(len(runs), 1, figsize=(10, 11))
for ax, (label, r) in zip(axes, runs.items(), strict=True):
    ax.plot(r.t, r.force, lw=1)
    for tl in r.contact_loss_times:
        ax.axvline(tl, color="r", ls="--", lw=0.8)
    ax.axhline(FD, color="0.6", lw=0.8)
    ax.set(ylabel="f_e (N)", xlim=(0.0, r.t[-1] if r is bounce else 2.0),
           title=f"{label}: contact losses {r.contact_losses}, {r.outcome}")
    ax.title.set_fontsize(9)
axes[-1].set_xlabel("t (s)")
fig.tight_layout()

# %% [markdown]
# ## 7. With an ideal inner loop
#
# The same target impedance with the command realised exactly (no robot in it:
# `ForceLoop(200, 6000, 0.002, sensor=JR3)`), the loop of `ForceLoop`'s own examples.
# Time-delay control on the KR210's placeholder inertia moves the numbers by a few
# per cent, not the story.

# %%
ideal = ForceLoop(M, B, LAM, sensor=JR3)
d_ideal = ideal.design(KE_MIN, KE_MAX)
hit_ideal = ideal.approach_response(d_ideal.eta, KE_MAX, speed=V_IMPACT)
limit_ideal = ideal.approach_speed_limit(d_ideal.eta, KE_MIN, KE_MAX)
rows = [
    ("time-delay control on the KR210 model", design.eta, hit.peak_force, hit.contact_losses, 1e3 * limit.speed),
    ("ideal inner loop", d_ideal.eta, hit_ideal.peak_force, hit_ideal.contact_losses, 1e3 * limit_ideal),
]
header = ["inner loop", "recommended η", "peak at 40 mm/s (N)", "contact losses", "speed limit (mm/s)"]
display(Markdown(markdown_table(header, rows, ["", ".5f", ".1f", "", ".2f"])))

# %% [markdown]
# ## All statements of this notebook, checked
# The notebook's one check; `tests/test_notebook_checks.py` checks each statement on
# its own.

# %%
remedy = {r.parameter: r for r in infeasible.remedies}
statements = {
    "the linear design certifies eta 0.0033..0.0035 with zeta >= 0.2 over 2e4..2e5 N/m":
        design.zeta_min == 0.2 and design.zeta_met and 0.0033 < design.eta < 0.0035 and design.eta < design.eta_star,
    "at 40 mm/s on 2e5 N/m it leaves the wall within 0.2 s of the impact, peak 175..190 N":
        hit.contact_losses >= 1 and 0 < first_loss < 0.2 and 175 < hit.peak_force < 190 and hit.outcome == "settles",
    "on 2e4 N/m the same approach keeps contact": soft.contact_losses == 0,
    "its approach speed limit is 12..15 mm/s, at the stiffest wall": 0.012 < limit.speed < 0.015 and limit.ke == KE_MAX,
    "0.9 x the limit keeps contact, 1.1 x loses it": around[0.9].contact_losses == 0 and around[1.1].contact_losses >= 1,
    "at 40 mm/s the design is infeasible; a slower approach or a larger b would do, a faster rate or sensor would not":
        not infeasible.feasible and infeasible.eta is None and remedy["approach_speed"].value < V_IMPACT
        and remedy["b"].value > B and remedy["rate_hz"].value is None and remedy["cutoff_hz"].value is None,
    "the b search keeps contact at 40 mm/s with its first grid b above the remedy's":
        redesign.feasible and redesign.loop.b >= remedy["b"].value > max(r["b"] for r in redesign.impedance_search if r["b"] < redesign.loop.b)
        and redesign.approach_speed_limit > V_IMPACT and kept.contact_losses == 0,
    "at 1.2 eta* the equilibrium is unstable and the loop, approached below the speed limit, bounces, its force bounded by 3 f_d":
        V_SLOW < limit.speed and rho_high > 1 and not bounce.equilibrium_stable and bounce.outcome == "bounces" and bounce.bounce_peak < 3 * FD,
    "a free-space spring of 20000 N/m makes a stable bounce beside the stable equilibrium":
        spring.coexists and orbit.stable and orbit.contact_losses == 1 and 0.1 < orbit.period < 0.15,
    "an ideal inner loop moves the eta and the limit by less than 10 %":
        abs(d_ideal.eta / design.eta - 1) < 0.1 and abs(limit_ideal / limit.speed - 1) < 0.1
        and hit_ideal.contact_losses >= 1,
}
assert all(statements.values()), [k for k, v in statements.items() if not v]
print(f"all {len(statements)} statements reproduce as stated")
