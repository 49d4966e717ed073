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
# # 07 — Bring your own robot
#
# The general machinery, with no PUMA 560 in it:
#
# * `fti_analysis.robot`: a `SerialArm` from a roboticstoolbox DH model
#   (`from_roboticstoolbox`) or a URDF (`from_urdf`, through pinocchio);
# * `fti_analysis.controller.ForceTrackingController`: the impedance (41) with the
#   adaptive law (17) along a unit force direction and time-delay control (42), for
#   n ≥ 6 joints on the pose task (a damped pseudo-inverse with null-space joint
#   damping for n > 6);
# * `fti_analysis.env.Wall` and `fti_analysis.sim.simulate`: the plant, the wall and
#   the JR3-like sensor of the Sec. VIII simulations;
# * `fti_analysis.analysis`: the (48) eigenvalues of time-delay control at the pose,
#   the force loop at the pose (`pose_force_loop`): a `ForceLoop` whose inner
#   loop is (42) on the robot's inertia along the force direction, and the whole
#   sampled loop linearized at its rest point (`robot_loop`).
#
# Two arms: the 7-joint Franka Panda of roboticstoolbox (modified DH) and the KUKA
# KR16-2 from its URDF in rtb-data.  Each carries a 0.5 kg tool that its controller's
# model lacks and is pressed down on a 1e5 N/m wall 1 cm below its tool, with the
# Sec. VIII gains (m = 50 kg, b = 1571 N s/m along the force), f_d = 20 N, at 200 Hz.

# %%
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import roboticstoolbox as rtb
import rtbdata
from IPython.display import Markdown, display

from fti_analysis.analysis import pose_force_loop, tdc_eigenvalues
from fti_analysis.controller import ApproachReference, ForceTrackingController
from fti_analysis.design import ForceLoop, Sensor
from fti_analysis.env import Wall
from fti_analysis.paper.figures import markdown_table
from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT
from fti_analysis.robot import Tool, from_roboticstoolbox, from_urdf
from fti_analysis.sensor import ForceSensor
from fti_analysis.sim import simulate

urdf = Path(rtbdata.__path__[0]) / "xacro/kuka_description/kuka_kr16/urdf/kr16_2.urdf"
models = {
    "Panda": from_roboticstoolbox(rtb.models.DH.Panda()),
    "KR16-2": from_urdf(urdf, "tool0"),
}
poses = {  # tool about down, well away from singularities
    "Panda": np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, math.pi / 4]),
    "KR16-2": np.array([0.0, -1.3, 1.6, 0.0, 1.27, 0.0]),
}
plants = {
    name: arm.replace(
        tool=Tool(mass=0.5, com=tuple(0.5 * np.array(arm.tool.tcp)), tcp=arm.tool.tcp, rotation=arm.tool.rotation),
        name=f"{arm.name} + 0.5 kg tool",
    )
    for name, arm in models.items()
}
panda_ref = rtb.models.DH.Panda()
q = poses["Panda"]
err = np.max(np.abs(models["Panda"].inertia(q) - panda_ref.inertia(q))) / np.max(np.abs(panda_ref.inertia(q)))
print(f"Panda: n = {models['Panda'].n}, D equal to roboticstoolbox's to 1e-12 relative: {err < 1e-12}")
print(f"KR16-2: n = {models['KR16-2'].n}, backend {models['KR16-2'].backend!r}")

# %% [markdown]
# ## 1. Pressed on a wall
#
# The reference approaches 1.5 cm along the force direction in 1.5 s; the wall is
# 1 cm below, so contact comes at about 1 s; η = 0.001 (Sec. VIII's flat surface).

# %%
down = np.array([0.0, 0.0, -1.0])


def press(name, eta, duration):
    """The library's pieces put together for one run (the notebook's only helper)."""
    plant, model, q0 = plants[name], models[name], poses[name]
    T0 = plant.fkine(q0)
    wall = Wall(-down, T0[:3, 3] + 0.01 * down, ke=1e5)
    ref = ApproachReference(T0[:3, 3], T0[:3, :3], tuple(down), 0.015, 1.5)
    ctrl = ForceTrackingController(model, IMPEDANCE_EXPERIMENT, ref, tuple(down), fd=20.0, T=0.005, eta=eta)
    return simulate(plant, ctrl, wall, q0, duration, sensor=ForceSensor(), n_sub=8)


runs = {name: press(name, 0.001, 4.0) for name in models}
keys = ("t_contact", "overshoot_pct", "mean_abs_error")
rows = [(name, res.diverged, *(res.metrics()[k] for k in keys)) for name, res in runs.items()]
header = ["arm", "diverged", "contact at (s)", "overshoot (%)", "mean |f - f_d| over the last second (N)"]
display(Markdown(markdown_table(header, rows, ["", "", ".2f", ".0f", ".2f"])))
fig, ax = plt.subplots(figsize=(8, 3.2))
for name, res in runs.items():
    ax.plot(res.t, -res.f[:, 2], label=name)
ax.axhline(20.0, color="k", lw=0.5)
ax.set(xlabel="t (s)", ylabel="pressing force (N)", title="f_d = 20 N, 200 Hz, JR3-like sensor")
_ = ax.legend()

# %% [markdown]
# ## 2. Time-delay control at the pose: the eigenvalues of (48)
#
# (42) is stable when every eigenvalue of $I - D^{-1}(q)\hat D(q)$ lies inside the
# unit circle; here $\hat D$ is the model without the tool.

# %%
evs = {name: tdc_eigenvalues(plants[name], models[name], poses[name]) for name in models}
rows = [(name, ev.eigenvalues, ev.stable, ev.stable_scales[1]) for name, ev in evs.items()]
header = ["arm", "eigenvalues of I - D⁻¹D̂", "stable", "stable for D̂ scaled by (0, s), s ="]
display(Markdown(markdown_table(header, rows, ["", ".3f", "", ".2f"])))

# %% [markdown]
# ## 3. The robot's force loop at the pose, against the 1-D bounds
#
# `pose_force_loop` reduces the robot to its inertia along the force direction at the
# pose, $m_r = 1/(d^T J_v D^{-1} J_v^T d)$, and the controller's model of it, and
# gives the `ForceLoop` with (42) on that inertia, the same rate, update timing and
# sensor.  The 1-D bounds beside it: the Taylor bound (32), and the exact bound of
# the same digital loop with an ideal inner loop.

# %%
jr3 = Sensor(31.25, 1)
ideal = ForceLoop(50.0, 1571.0, 0.005, sensor=jr3)
loops = {name: pose_force_loop(plants[name], poses[name], down, 50.0, 1571.0, 0.005, sensor=jr3, model=models[name])
         for name in models}
print(f"Taylor (32): {ideal.taylor_bound():.4f};  ideal inner loop at 1e5 N/m: {ideal.eta_bound(1e5):.4f}")
rows = [(name, loop.robot_mass, loop.model_mass, loop.eta_bound(1e5)) for name, loop in loops.items()]
header = ["arm", "m_r (kg)", "model's m̂ (kg)", "η* at 1e5 N/m, (42) on m_r"]
display(Markdown(markdown_table(header, rows, ["", ".2f", ".2f", ".4f"])))

# %% [markdown]
# ## 4. Checked by the nonlinear simulation on both sides of η*
#
# The whole robot (all joints, the real dynamics, the tool the model lacks, the
# sensor's noise) at 0.9 η* and 1.1 η* of the one-axis loop: below, the force
# settles; above, it oscillates with growing amplitude.

# %%
sides = {(name, factor): press(name, factor * loop.eta_bound(1e5), 6.0) for name, loop in loops.items() for factor in (0.9, 1.1)}
late = {}
fig, axes = plt.subplots(1, 2, figsize=(11, 3.2), sharey=True)
for ax, name in zip(axes, loops, strict=True):
    for factor in (0.9, 1.1):
        res = sides[(name, factor)]
        e = np.abs(-res.f[:, 2] - 20.0)
        late[(name, factor)] = (e[(res.t > 2) & (res.t < 3)].max(), e[res.t > 5].max())
        ax.plot(res.t, -res.f[:, 2], label=f"eta = {factor} eta* = {factor * loops[name].eta_bound(1e5):.3f}")
    ax.set(title=name, xlabel="t (s)")
    ax.legend(fontsize=8)
_ = axes[0].set_ylabel("pressing force (N)")
rows = [(name, f"{factor} η*", *errs) for (name, factor), errs in late.items()]
header = ["arm", "η", "largest |f - f_d| in 2-3 s (N)", "in 5-6 s (N)"]
display(Markdown(markdown_table(header, rows, ["", "", ".1f", ".1f"])))

# %% [markdown]
# The one-axis picture predicts the boundary of the full nonlinear loop to within
# ±10 % on both arms, and both lie far above the ideal-inner-loop bound: light arms
# ($m_r$ of a few kg against the 50 kg target inertia) pressed through (42) feel the
# contact force's change one tick late in the torque memory, which changes the loop.
# The design of such a loop is then `loops[name].design(ke_min, ke_max)` (notebook 08).

# %% [markdown]
# ## 5. The whole loop, linearized
#
# `robot_loop` linearizes the whole sampled loop at its contact rest point: every
# joint, the plant's dynamics with the tool the model lacks (viscous friction; Coulomb
# is left out at rest), the controller object itself (impedance, adaptation, (42)),
# the wall, and an ideal sensor.  Its η* is that of the monodromy over one adaptation
# period.  A redundant arm such as the Panda has a neutral self-motion at rest and is
# refused, with the one-axis loop named instead.

# %%
from fti_analysis.analysis import robot_loop  # noqa: E402


def whole_loop(name):
    """The robot loop of `name` pressing f_d = 20 N on a wall touching its pose."""
    plant, model, q0 = plants[name], models[name], poses[name]
    T0 = plant.fkine(q0)
    wall = Wall(-down, T0[:3, 3] + 0.0002 * down, ke=1e5)
    ref = ApproachReference(T0[:3, 3], T0[:3, :3], tuple(down), 0.015, 1.5)
    ctrl = ForceTrackingController(model, IMPEDANCE_EXPERIMENT, ref, tuple(down), fd=20.0, T=0.005, eta=0.1)
    return robot_loop(plant, ctrl, wall, q0)


whole = whole_loop("KR16-2")
one_axis = pose_force_loop(plants["KR16-2"], whole.q, down, 50.0, 1571.0, 0.005, model=models["KR16-2"])
print(f"KR16-2: {whole.x0.size} states; eta* of the whole loop {whole.eta_bound():.4f}, "
      f"of the one-axis loop {one_axis.eta_bound(1e5):.4f} (ideal sensor, 1e5 N/m)")
try:
    whole_loop("Panda")
except ValueError as exc:
    print(f"Panda: {exc}")

# %% [markdown]
# ## All statements of this notebook, checked
# The notebook's one check; `tests/test_notebook_checks.py` runs the same set-up and
# checks each statement on its own.

# %%
statements = {
    "the Panda's D is roboticstoolbox's (1e-12 relative)": err < 1e-12,
    "both arms settle on the wall (mean |f - f_d| < 0.5 N over the last second)":
        all(not r.diverged and r.metrics()["mean_abs_error"] < 0.5 for r in runs.values()),
    "(48) is stable at both poses": all(ev.stable for ev in evs.values()),
    "(42) on m_r raises η* above the ideal inner loop's": all(lp.eta_bound(1e5) > ideal.eta_bound(1e5) for lp in loops.values()),
    "at 0.9 η* the force settles (below 1.5 N, decreasing)":
        all(late[(n, 0.9)][1] < min(late[(n, 0.9)][0], 1.5) for n in loops),
    "at 1.1 η* it oscillates (above 5 N in 5-6 s)": all(late[(n, 1.1)][1] > 5.0 for n in loops),
    "the whole KR16-2 loop's η* is the one-axis one within 2 %": abs(whole.eta_bound() / one_axis.eta_bound(1e5) - 1) < 0.02,
}
assert all(statements.values()), [k for k, v in statements.items() if not v]
print(f"all {len(statements)} statements reproduce as stated")
