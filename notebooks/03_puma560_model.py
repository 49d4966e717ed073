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
# # 03 — The PUMA 560 three-link arm of the simulations
#
# Jung, Hsia & Bonitz simulate "a three link rotary robot manipulator whose parameters
# are taken from the first three links of PUMA 560 arm" (Sec. VII-A), with the
# dynamics of Eq. (1),
#
# $$D(q)\ddot q + C(q,\dot q)\dot q + g(q) + \tau_f(\dot q) = \tau - \tau_e ,$$
#
# and as model uncertainty "a 10 Kg mechanical tool attached to the third link" and the
# friction $\tau_f = 5.0\,\mathrm{sgn}(\dot q) + 8.0\,\dot q$.  The paper lists no link
# parameters; `fti_analysis.paper.puma560` takes them from Corke's Robotics Toolbox
# (Armstrong, Khatib & Burdick 1986, as reconciled by Corke & Armstrong-Hélouvry 1994),
# and `fti_analysis.paper.arm` derives the model symbolically and evaluates cached generated
# code.  This notebook shows the parameters, a few derived equations, the cross-check
# against roboticstoolbox-python, and the arm in the poses of the wall-tracking runs.

# %%
import matplotlib.pyplot as plt
import numpy as np
import sympy as sp
from IPython.display import Markdown, display

from fti_analysis.paper import puma560
from fti_analysis.paper.arm import (
    display_equations,
    nominal_arm,
    plot_arm,
    toolbox_errors,
    true_arm,
)
from fti_analysis.paper.figures import markdown_table

print(puma560.SOURCE)

# %% [markdown]
# ## Parameters (standard DH, SI units)
# Centre of mass `r` and inertia `I = (Ixx, Iyy, Izz)` about it are in link frame *i*
# (products of inertia are zero); `G²Jm` is the armature inertia reflected to the
# joint, included on the diagonal of *D* (as the toolbox does).  The end point is the
# wrist centre, `d4` along *z₃* from frame 3.

# %%
header = ["link", "d (m)", "a (m)", "α (deg)", "m (kg)", "r (m)", "Ixx, Iyy, Izz (kg m²)", "G²Jm (kg m²)", "limits (deg)"]
rows = [
    (link.name, link.d, link.a, np.degrees(link.alpha), link.m, link.r, link.I[:3], im, np.degrees(link.qlim))
    for link, im in zip(puma560.LINKS, puma560.motor_inertia(), strict=True)
]
display(Markdown(markdown_table(header, rows, ["", ".5f", ".4f", ".1f", ".1f", ".4f", ".4f", ".4f", ".0f"])))
print(f"wrist offset d4 = {puma560.D4} m, gravity g0 = {puma560.GRAVITY} m/s^2 along -z")

# %% [markdown]
# ## Derived equations (compact)
# A few entries of the nominal model (no tool) in trigonometric form, rounded to four
# digits; `im1..3` are the armature inertias, `g0` gravity.  *D* does not depend on
# the waist angle q1, $D_{33}$ is constant and $g_1 = 0$, as the geometry requires.

# %%
eq = display_equations(digits=4)
for key in ("D11", "D12", "D22", "D23", "D33", "g2", "g3"):
    display(sp.Eq(sp.Symbol(key), eq[key]))
display(sp.Eq(sp.Symbol("X_z"), eq["X"][2]))

# %% [markdown]
# ## Cross-check against roboticstoolbox-python
# The reference is an independent implementation: a 3-link `DHRobot` of
# `Puma560().links[:3]` with friction removed and the tool transform `Tz(d4)`, so its
# end point is the wrist centre.  Its `gravload`/`rne` give the torque that *holds*
# the arm (gravity vector `[0, 0, -9.81]`), which is *g(q)* of Eq. (1) with the same
# sign (`fti_analysis.paper.arm.toolbox_errors`).  200 random states within the joint
# limits, velocities in ±2 rad/s;
# relative error = max |ours − toolbox| / max |toolbox|.  `tests/test_arm.py` requires
# 1e-9 of every term; `tests/test_notebook_checks.py` holds these 200 states to the
# 1e-13 printed here.

# %%
arm = nominal_arm()
zero = np.zeros(3)
worst = toolbox_errors(n_states=200, seed=20260412)
print(f"{', '.join(worst)}: max relative error below 1e-13 over 200 states:",
      max(worst.values()) < 1e-13)

# %% [markdown]
# ## Nominal model and true plant
# The true plant adds the 10 kg tool as a point mass at the wrist centre and the
# friction of Sec. VII-A.  Its inertia exceeds the nominal one by exactly
# $m_t J^T J$ (tool at the end point), and gravity by $m_t g_0 \partial z/\partial q$.

# %%
true = true_arm()
q0 = puma560.Q_READY
dD = true.inertia(q0) - arm.inertia(q0)
J0 = arm.jacobian(q0)
print("Q_READY =", np.round(q0, 4), "rad,  X_READY =", np.round(puma560.X_READY, 4), "m")
print("D nominal at Q_READY:\n", np.round(arm.inertia(q0), 4))
print("D true - D nominal = 10 J^T J:\n", np.round(dD, 4))
print(
    "g nominal:",
    np.round(arm.gravity(q0), 3) + 0.0,
    " g true:",
    np.round(true.gravity(q0), 3) + 0.0,
    "N m",
)
print("tau_f at qd = (1, -0.5, 0):", true.friction([1.0, -0.5, 0.0]), "N m")
print(f"condition number of J at Q_READY: {np.linalg.cond(J0):.2f}")

# %% [markdown]
# ## Energy conservation
# Without friction and torque the arm, released from `Q_READY` with
# $\dot q = (0.5, -0.3, 0.8)$ rad/s, falls and swings for 2 s (DOP853,
# `rtol = atol = 1e-12`); kinetic plus potential energy stays constant.

# %%
from scipy.integrate import solve_ivp


def rhs(_t, x):
    return np.concatenate([x[3:], arm.forward_dynamics(x[:3], x[3:], zero)])


t_eval = np.linspace(0.0, 2.0, 401)
x0 = np.concatenate([q0, [0.5, -0.3, 0.8]])
sol = solve_ivp(rhs, (0.0, 2.0), x0, method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t_eval)
energy = np.array([arm.energy(x[:3], x[3:]) for x in sol.y.T])
kinetic = np.array([arm.kinetic_energy(x[:3], x[3:]) for x in sol.y.T])
drift = np.max(np.abs(energy - energy[0])) / abs(energy[0])
print(f"E(0) = {energy[0]:.3f} J, max kinetic energy {kinetic.max():.2f} J")
print(f"max |E(t) - E(0)| / E(0) below 1e-10: {drift < 1e-10}")

fig, ax = plt.subplots(figsize=(7, 3))
ax.plot(sol.t, kinetic, label="kinetic")
ax.plot(sol.t, energy - kinetic, label="potential")
ax.plot(sol.t, energy, "k--", label="total")
ax.set_xlabel("t (s)")
ax.set_ylabel("energy (J)")
ax.legend()
plt.show()

# %% [markdown]
# ## The arm in the poses of the simulations
# The force-controlled direction is the base *x* axis (Sec. VII-A: "in this case the
# x axis"); the wrist centre travels along *z* in front of the wall.  `Q_READY` (the
# toolbox's nominal pose `qn`) puts it 0.60 m in front of the base; the inverse
# kinematics from that seed gives the poses 0.15 m above and below.

# %%
heights = (0.15, 0.0, -0.15)
poses = [arm.ikine(puma560.X_READY + [0.0, 0.0, dz], q0) for dz in heights]
for q in poses:
    arm.check_limits(q)  # raises, naming the joint, outside the limits
rows = [(dz, q, arm.fkine(q)) for dz, q in zip(heights, poses, strict=True)]
display(Markdown(markdown_table(["dz (m)", "q (rad)", "X (m)"], rows, ["+.2f", ".4f", ".4f"])))
ax = plot_arm(
    arm,
    [np.zeros(3), *poses],
    labels=["zero pose", "wrist +0.15 m", "Q_READY", "wrist -0.15 m"],
    wall_x=float(puma560.X_READY[0]),
)
ax.view_init(elev=15, azim=-60)
plt.show()
