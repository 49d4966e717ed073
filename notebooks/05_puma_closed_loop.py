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
# # 05 — Exact stability of the whole PUMA-model force loop
#
# Notebook 02 analysed the adaptive law (17) on a one-dimensional mass–damper.  The
# loop that the simulations of Sec. VII actually run is bigger: the PUMA 560 links 1–3
# with the 10 kg tool the controller does not know and viscous friction, the wall of
# stiffness $k_e$, and the sampled controller — impedance law (41) with $K = 0$ along
# the force axis $x$, adaptive law (17) every $\lambda = 5$ ms, time-delay inner loop
# (42) every controller period $T$ (1 ms in the scenarios, 5 ms = 200 Hz in the paper).
#
# `fti_analysis.closed_loop` linearizes that loop around the contact rest point (wrist
# centre pressing the flat wall with $f_e = f_d = 20$ N, $\Omega = 0$, holding torque in
# the time-delay memory).  The state at a controller sample has 14 entries:
# $q, \dot q$, the torque $\tau_{k-1}$ and velocity $\dot q_{k-1}$ that (42) remembers,
# $\Omega$, and the force error that (17) will use next.  The Jacobians of one period
# are central differences of the nonlinear map (plant integrated by RK4); the map over
# one $\lambda$ is a python-control `StateSpace` with `dt` $=\lambda$.
#
# **Coulomb friction** ($5\,\mathrm{sgn}(\dot q)$) is not differentiable at rest: the
# linearization keeps the viscous part only.  While a joint slips the Coulomb torque is
# constant (no Jacobian), while it sticks it is a bounded torque; the simulator checks
# below measure rates without it and verdicts with it.

# %%
import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Markdown, display
from scipy.optimize import brentq

from fti_analysis import closed_loop as cl
from fti_analysis import stability as st
from fti_analysis.paper.figures import (
    eta_bound_rate_figure,
    loop_poles_figure,
    markdown_table,
    validation_figure,
)
from fti_analysis.paper.parameters import DESIGN_POINTS

POINTS = {  # operating point -> stiffnesses of its schedule (N/m)
    "fig3_eta0.2": (35_000.0, 45_000.0),  # Fig. 3: b = 600, ke from (50)
    "fig8": (40_000.0, 80_000.0),  # Fig. 8: b = 440, ke from (51)
    "fig12_eta0.2": (35_000.0, 45_000.0),  # Fig. 12: b = 400, ke from (52)
}
PERIODS = {"200 Hz": 0.005, "1 kHz": 0.001, "10 kHz": 0.0001}

# %% [markdown]
# ## The linear model at the Fig. 8 operating point

# %%
op8 = cl.operating_point("fig8")
lin8 = cl.linearize(op8)
print(lin8.sys.nstates, "states:", ", ".join(lin8.sys.state_labels))
print(f"dt = {lin8.sys.dt} s, inputs {lin8.sys.input_labels}, outputs {lin8.sys.output_labels}")
print(
    f"wrist centre {np.round(op8.plant.fkine(op8.q), 4)} m, holding torque {np.round(op8.tau, 2)} N m"
)
z = lin8.poles()
print("poles per lambda, |z|:", np.round(np.abs(z), 4))
print("visible in the force error:", np.round(lin8.force_poles(), 3))
rho8 = lin8.spectral_radius()
z_axis = np.exp(-op8.k[2] / op8.b[2] * op8.lam)  # the z position axis in contact
print(f"spectral radius at eta = 0.3: {rho8:.5f}; exp(-k_z lam / b_z) = {z_axis:.5f}")

# %% [markdown]
# The largest pole, 0.99886, is not the force loop: it is the $z$ position axis in
# contact ($b_z = 440$, $k_z = 100$: $s = -k/b = -0.227$ s$^{-1}$,
# $e^{s\lambda} = 0.99886$), which the force error hardly sees.  The force loop's poles
# are the pair near $0.81 \pm 0.30j$ (the 1-D "sampled" model has $0.82 \pm 0.30j$).

# %%
z1 = st.closed_loop_poles(0.3, 1.0, 440.0, 40_000.0, 0.005)
pair_gap = max(np.min(np.abs(lin8.force_poles() - zp)) for zp in z1[np.abs(z1.imag) > 0])
loop_poles_figure(
    lin8,
    etas=(0.3, 0.78, 0.9),
    reference=("1-D sampled, $\\eta$ = 0.3", z1),
    title="Fig. 8 point: robot-loop poles per lambda",
)
plt.show()

# %% [markdown]
# ## η bounds at the operating points of Figs. 3, 8 and 12
#
# Robot-loop η* (spectral radius < 1 for all $0 < \eta < \eta^*$, scan + bisection to a
# relative $10^{-6}$) at three controller periods, next to the Taylor bound (32) and the
# exact bounds of the one-dimensional models of `fti_analysis.stability` ("sampled":
# continuous impedance, Ω held; "digital": the law (41) held over λ as well).

# %%
bound_rows = []
for name, kes in POINTS.items():
    op = cl.operating_point(name)
    b = op.b[0]
    for ke in kes:
        robot = {
            label: cl.closed_loop_eta_bound(cl.linearize(cl.replace_point(op, ke=ke, T=T)))
            for label, T in PERIODS.items()
        }
        bound_rows.append(
            dict(
                point=name,
                b=b,
                ke=ke,
                **robot,
                taylor=float(st.taylor_eta_bound(1.0, b, op.lam)),
                sampled=float(st.exact_eta_bound(1.0, b, ke, op.lam, model="sampled")),
                digital=float(st.exact_eta_bound(1.0, b, ke, op.lam, model="digital")),
            )
        )
header = ["point", "b", "k_e (N/m)", "η* 200 Hz", "η* 1 kHz", "η* 10 kHz",
          "Taylor (32)", "1-D sampled", "1-D digital"]  # fmt: skip
formats = ["", ".0f", ".0f", ".3f", ".3f", ".3f", ".4f", ".4f", ".4f"]
display(Markdown(markdown_table(header, [r.values() for r in bound_rows], formats)))
above = {  # robot-loop eta* relative to a reference, over the six rows
    (robot, ref): [r[robot] / r[ref] - 1 for r in bound_rows]
    for robot, ref in (("10 kHz", "sampled"), ("10 kHz", "taylor"), ("1 kHz", "sampled"))
}
display(Markdown(markdown_table(
    ["robot loop", "relative to", "from (%)", "to (%)"],
    [(robot, {"sampled": "1-D sampled", "taylor": "Taylor (32)"}[ref], 100 * min(v), 100 * max(v))
     for (robot, ref), v in above.items()],
    ["", "", ".1f", ".1f"],
)))  # fmt: skip

# %% [markdown]
# **Which bound the robot loop follows.**
#
# * With fast sampling (10 kHz) it follows the one-dimensional **"sampled"** model to
#   within 1 % at every point, 6–16 % above the Taylor bound (32): the time-delay
#   loop removes the tool and friction, and the Taylor step is what is conservative.
# * At the scenarios' 1 kHz the bound is 4–7 % above the sampled model's (the held
#   acceleration command and the one-period delay of (42) shift it), converging to it
#   as $O(T)$ (next section).
# * At the paper's 200 Hz the **"digital"** model, which assumes the inner loop realizes
#   the commanded acceleration exactly, predicts instability for every η ($b\lambda/m
#   = 2 \ldots 3 > 2$).  The robot loop is stable nonetheless, because the unknown tool
#   makes $\hat D < D$: the time-delay loop realizes only part of each new command per
#   sample (eigenvalues of $I - D^{-1}\hat D$ between 0.28 and 0.76, below), which
#   damps the velocity feedback at the Nyquist frequency.  Its bound then depends
#   strongly on $k_e$: at $k_e = 80\,000$ N/m (Fig. 8's stiff half) η* = 0.45, *below*
#   the Taylor bound 0.6875 — the paper's η = 0.3 is still safe, the Taylor bound is not.
#   With the exact model ($\hat D = D$, `tests/test_closed_loop.py`) the 200 Hz loop is
#   unstable for every η, as the digital model says.

# %% [markdown]
# ### The paper's update rates, classified on the robot loop
#
# The rule of `stability.stability_verdict` ("oscillatory": a force pole with damping
# ratio below 0.2), applied to the robot loop's poles visible in the force error, at the
# worst stiffness of each schedule.

# %%
verdicts = {}  # (point, eta) -> (paper, robot at 200 Hz, robot at 1 kHz, 1-D sampled)
for name, dp in (("fig3_eta0.2", "fig3"), ("fig8", "fig8"), ("fig12_eta0.2", "fig11_12")):
    d = DESIGN_POINTS[dp]
    lins = {
        T: [cl.linearize(cl.operating_point(name, T=T, ke=k)) for k in POINTS[name]]
        for T in (0.005, 0.001)
    }
    for eta in d.etas:
        robot = {T: cl.worst_verdict(ls, eta) for T, ls in lins.items()}
        ref = st.stability_verdict(eta, d.m, d.b, list(POINTS[name]), d.lam)
        verdicts[(name, eta)] = (d.paper_verdict[eta], robot[0.005], robot[0.001], ref)
header = ["point", "η", "paper", "robot 200 Hz", "robot 1 kHz", "1-D sampled"]
rows = [(*key, *v) for key, v in verdicts.items()]
display(Markdown(markdown_table(header, rows, ["", ".2f", "", "", "", ""])))

# %% [markdown]
# At 1 kHz the robot loop classifies every η the paper used exactly as the 1-D sampled
# model does, and agrees with the paper except η = 0.8 (Fig. 11), which the paper calls
# oscillatory and which is linearly unstable (the simulated oscillation is bounded by
# contact loss).  At 200 Hz Fig. 8's η = 0.3 comes out lightly damped (ζ < 0.2), where
# the paper shows a well-damped response — one more sign that the paper's traces are
# not those of a 200 Hz controller with these gains.

# %% [markdown]
# ## The bound against the controller period (λ = 5 ms fixed)

# %%
Ts = [0.005 / n for n in (1, 2, 3, 4, 5, 10, 20, 50)]
sweeps, refs = {}, {}
for name, kes in POINTS.items():
    op = cl.operating_point(name, ke=kes[0])
    label = f"{name}, ke = {kes[0]:.0f}"
    sweeps[label] = cl.closed_loop_sweep(op, "T", Ts, eta_bound=True)
    refs[label] = st.exact_eta_bound(1.0, op.b[0], kes[0], op.lam)
header = ["1/T (Hz)", *(f"η* {label}" for label in sweeps)]
rows = [(1 / T, *(sw.eta_star[i] for sw in sweeps.values())) for i, T in enumerate(Ts)]
rows.append(("1-D sampled", *refs.values()))
display(Markdown(markdown_table(header, rows, [".0f", ".3f", ".3f", ".3f"])))
eta_bound_rate_figure(Ts, sweeps, refs)
plt.show()

# %% [markdown]
# ## The bound against the wall stiffness

# %%
kes = [1e4, 2e4, 4e4, 8e4, 1.6e5, 3.2e5]
by_ke = {
    f"robot, T = {T * 1e3:g} ms": cl.closed_loop_sweep(
        cl.operating_point("fig8", T=T), "ke", kes, eta_bound=True
    ).eta_star
    for T in (0.001, 0.005)
}
by_ke["1-D sampled"] = [float(st.exact_eta_bound(1, 440, k, 0.005)) for k in kes]
header = ["Fig. 8 point, k_e (N/m)", *(f"η* {k}" for k in by_ke)]
rows = zip(kes, *by_ke.values(), strict=True)
display(Markdown(markdown_table(header, rows, [".3g", ".3f", ".3f", ".3f"])))

# %%
bs = [100.0, 200.0, 400.0, 600.0, 800.0, 1000.0]
by_b = {
    "robot, 1 kHz": cl.closed_loop_sweep(cl.operating_point("fig8"), "b", bs, eta_bound=True).eta_star,
    "1-D sampled": [float(st.exact_eta_bound(1, b, 4e4, 0.005)) for b in bs],
    "Taylor (32)": [float(st.taylor_eta_bound(1, b, 0.005)) for b in bs],
}
header = ["b (k_e = 40 000 N/m)", *(f"η* {k}" if k != "Taylor (32)" else k for k in by_b)]
rows = zip(bs, *by_b.values(), strict=True)
display(Markdown(markdown_table(header, rows, [".0f", ".3f", ".3f", ".3f"])))

# %% [markdown]
# At 1 kHz the bound grows with $k_e$ like the sampled model's; at 200 Hz it falls with
# $k_e$ — a stiff wall is where the paper's 200 Hz controller runs out of margin.
# Against the damping, the robot loop's bound falls faster than the sampled model's at
# small $b$: for the under-damped $b = 100$ ($< 2\sqrt{k_e m} = 400$) it is 0.254,
# **below** the Taylor bound 0.333 (validated in the simulator below), so (32) is not a
# safe bound for an under-damped design on the real loop.
#
# ## The time-delay controller's own stability, Eq. (48)
#
# (48) is stable when the eigenvalues of $I - D^{-1}(q)\hat D$ lie inside the unit
# circle.  $D^{-1}\hat D$ has real positive eigenvalues $\mu$ (generalized eigenvalues of
# the symmetric pair), so for $\hat D = s\,D_{\rm nominal}(q)$ the condition is
# $0 < s < 2/\mu_{\max}$.

# %%
tdc = {name: cl.tdc_eigenvalues(cl.operating_point(name).q) for name in POINTS}
header = ["point", "eig(I - D⁻¹D̂)", "(48) stable for 0 < s <"]
rows = [(name, ev.eigenvalues, ev.stable_scales[1]) for name, ev in tdc.items()]
display(Markdown(markdown_table(header, rows, ["", ".4f", ".4f"])))

# %% [markdown]
# The three points share the pose (same wall, same $f_d/k_e$); across the travel range:

# %%
arm = op8.plant
travel = {
    dz: cl.tdc_eigenvalues(arm.ikine(arm.fkine(op8.q) + np.array([0.0, 0.0, dz]), op8.q))
    for dz in (-0.3, -0.2, -0.1, 0.0, 0.1)
}
header = ["wrist centre moved along z (m)", "eig(I - D⁻¹D̂)", "(48) stable for 0 < s <"]
rows = [(dz, ev.eigenvalues, ev.stable_scales[1]) for dz, ev in travel.items()]
display(Markdown(markdown_table(header, rows, ["+.1f", ".4f", ".4f"])))

# %%
scales = [0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 2.25, 2.5, 2.75]
s48 = cl.tdc_eigenvalues(op8.q).stable_scales[1]
by_s = {
    T: cl.closed_loop_sweep(cl.operating_point("fig8", T=T), "dhat_scale", scales, eta_bound=True)
    for T in (0.001, 0.005)
}
header = ["D̂ = s D_nominal, s", *(f"{c}, T = {T * 1e3:g} ms" for T in by_s for c in ("η*", "ρ at η = 0.3"))]
rows = [(s, *(v for sw in by_s.values() for v in (sw.eta_star[i], sw.rho[i]))) for i, s in enumerate(scales)]
display(Markdown(markdown_table(header, rows, [".2f", ".3f", ".4f", ".3f", ".4f"])))
grid = np.linspace(2.25, 2.5, 11)
s_first = grid[np.argmax(cl.closed_loop_sweep(cl.operating_point("fig8", T=0.001), "dhat_scale", grid).rho >= 1)]
print(f"(48) alone allows s < {s48:.4f}")
print(f"T = 1 ms: first unstable s on the grid (eta = 0.3): {s_first:.3f}")

# %% [markdown]
# At 200 Hz the stable window in $s$ (η = 0.3, $k_e = 40\,000$ N/m): its two ends, where
# the spectral radius crosses 1, by Brent's method (`scipy.optimize.brentq`, to $10^{-3}$)
# inside the brackets of the sweep above ($s = 0.25$ unstable, 0.5 and 1.0 stable, 1.5
# unstable).

# %%
op200 = cl.operating_point("fig8", T=0.005)


def rho_minus_1(s):
    return cl.closed_loop_sweep(op200, "dhat_scale", [s]).rho[0] - 1.0


s_lo = brentq(rho_minus_1, 0.25, 0.5, xtol=1e-3)
s_hi = brentq(rho_minus_1, 1.0, 1.5, xtol=1e-3)
print(f"T = 5 ms, eta = 0.3: stable for {s_lo:.2f} < s < {s_hi:.2f}")

# %% [markdown]
# (48) is necessary, not sufficient: at 1 kHz the whole loop loses stability near
# $s = 2.3$, before (48)'s limit 2.77, because the time-delay error interacts with the
# force and position loops.  At 200 Hz the window is much narrower, $0.36 < s < 1.33$:
# $\hat D$ must under-estimate the inertia (the 10 kg tool does it for the nominal
# $\hat D$) for the held velocity feedback to be damped, and a too small $\hat D$
# ($s \le 0.35$) is unstable too.
#
# ## Validation against the nonlinear simulator
#
# `closed_loop.validate` runs the general simulator `fti_analysis.sim.simulate` (with the
# general controller and the simulator's RK4 plant, flat wall, no travel) from rest with the wrist centre 1 µm
# deeper than the equilibrium and the torque memory at the holding torque, fits the force
# error at the adaptation samples (an order-2 linear predictor after 0.2 s, or 0.3 s at
# 200 Hz) and compares the fitted rate per λ with the linear prediction, just inside
# (0.9 η*) and just outside (1.1 η*) the bound.  `rho` is the spectral radius (the
# verdict), `rho_f` the largest pole visible in the force error.

# %%
CASES = [
    ("fig3_eta0.2", {}),
    ("fig8", {}),
    ("fig12_eta0.2", {}),
    ("fig8", {"T": 0.005}),
    ("fig8", {"T": 0.005, "ke": 80_000.0}),
    ("fig8", {"dhat_scale": 2.0}),
    ("fig8", {"b": 100.0}),
]
examples = {}  # (case, fraction of eta*) -> validation
for name, kw in CASES:
    op = cl.operating_point(name, **kw)
    lin = cl.linearize(op)
    eta_star = cl.closed_loop_eta_bound(lin)
    label = name + "".join(f" {k}={v:g}" for k, v in kw.items())
    for f in (0.9, 1.1):
        examples[(label, f)] = cl.validate(op, f * eta_star, lin=lin, skip=0.3 if op.T == op.lam else 0.2)
VERDICT = {True: "stable", False: "unstable"}
header = ["case", "η", "ρ", "ρ_f", "simulated", "|diff| (%)", "predicted", "simulated verdict"]
rows = [
    (label, v.eta, v.rho, v.rho_force, v.rho_measured, abs(100 * v.rel_diff),
     VERDICT[v.predicted_stable], VERDICT[v.simulated_stable])
    for (label, _), v in examples.items()
]  # fmt: skip
display(Markdown(markdown_table(header, rows, ["", ".3f", ".4f", ".4f", ".4f", ".3f", "", ""])))

# %%
validation_figure(
    {
        f"Fig. 8 point, eta = {examples[('fig8', f)].eta:.3f} ({f} eta*)": examples[("fig8", f)]
        for f in (0.9, 1.1)
    }
)
plt.show()

# %% [markdown]
# ### With the Coulomb friction

# %%
coulomb = {}  # (point, fraction of eta*) -> validation with the Coulomb term
for name in POINTS:
    op = cl.operating_point(name)
    lin = cl.linearize(op)
    eta_star = cl.closed_loop_eta_bound(lin)
    for f in (0.9, 1.1):
        coulomb[(name, f)] = cl.validate(op, f * eta_star, lin=lin, coulomb=True, dx=2e-5, duration=2.0)
header = ["point", "η", "predicted", "simulated", "contact kept", "final |f_d - f_e| ≤ (N)"]
rows = [
    (name, v.eta, VERDICT[v.predicted_stable], VERDICT[v.simulated_stable], v.contact_kept, v.final_amplitude)
    for (name, _), v in coulomb.items()
]
display(Markdown(markdown_table(header, rows, ["", ".3f", "", "", "", ".2f"])))

# %% [markdown]
# With the Coulomb term the verdict still matches: below the bound the error stays
# bounded (the joints stick, or a small stick–slip oscillation of a few newtons remains,
# since the time-delay memory integrates against the stiction); above it the oscillation
# grows until the tool leaves the wall.

# %% [markdown]
# ## All statements of this notebook, checked
# The notebook's one check; `tests/test_notebook_checks.py` (and `tests/test_closed_loop.py`)
# check each statement on its own.

# %%
stiff8 = next(r for r in bound_rows if r["point"] == "fig8" and r["ke"] == 80_000.0)
eig = np.concatenate([ev.eigenvalues for ev in tdc.values()])
statements = {
    "Fig. 8 point, η = 0.3: stable, its largest pole the z axis exp(-k_z λ / b_z)":
        rho8 < 1 and abs(rho8 - z_axis) < 1e-5,
    "the force pair is within 0.02 of the 1-D sampled model's 0.82 ± 0.30j": pair_gap < 0.02,
    "10 kHz: η* within 1 % of the 1-D sampled one at every point":
        max(abs(x) for x in above[("10 kHz", "sampled")]) < 0.01,
    "10 kHz: η* 6–16 % above the Taylor bound":
        0.055 < min(above[("10 kHz", "taylor")]) and max(above[("10 kHz", "taylor")]) < 0.165,
    "1 kHz: η* 4–7 % above the 1-D sampled one":
        0.035 < min(above[("1 kHz", "sampled")]) and max(above[("1 kHz", "sampled")]) < 0.075,
    "200 Hz: the 1-D digital model is never stable, the robot loop is, η* > 0.4":
        all(r["digital"] == 0.0 and r["200 Hz"] > 0.4 for r in bound_rows),
    "200 Hz, Fig. 8 at 80 000 N/m: η* = 0.45, below the Taylor bound":
        round(stiff8["200 Hz"], 2) == 0.45 and stiff8["200 Hz"] < stiff8["taylor"],
    "1 kHz: the robot loop's verdicts are the 1-D sampled model's": all(v[2] == v[3] for v in verdicts.values()),
    "1 kHz: the verdicts are the paper's but for Fig. 11's η = 0.8, unstable":
        all((v[2] == v[0]) == (k != ("fig12_eta0.2", 0.8)) for k, v in verdicts.items())
        and verdicts[("fig12_eta0.2", 0.8)][2] == "unstable",
    "200 Hz: Fig. 8's η = 0.3 is oscillatory": verdicts[("fig8", 0.3)][1] == "oscillatory",
    "T = 0.1 ms: η* within 1.5 % of the 1-D sampled one":
        all(abs(sw.eta_star[-1] / refs[k] - 1) < 0.015 for k, sw in sweeps.items()),
    "k_e: η* grows with it at 1 kHz and falls with it at 200 Hz":
        bool(np.all(np.diff(by_ke["robot, T = 1 ms"]) > 0) and np.all(np.diff(by_ke["robot, T = 5 ms"]) <= 0)),
    "b = 100: the robot loop's η* = 0.254 is below the Taylor bound 0.333":
        round(by_b["robot, 1 kHz"][0], 3) == 0.254 < round(by_b["Taylor (32)"][0], 3) == 0.333,
    "(48): eigenvalues between 0.28 and 0.76 at the points, stable along the travel":
        all(ev.stable for ev in (*tdc.values(), *travel.values()))
        and (round(eig.min(), 2), round(eig.max(), 2)) == (0.28, 0.76),
    "1 kHz: the whole loop is unstable from s = 2.3, before (48)'s 2.77":
        round(s_first, 3) == 2.3 and round(s48, 2) == 2.77,
    "200 Hz: stable for 0.36 < s < 1.33":
        0.3 < s_lo < 0.5 and 1.25 < s_hi < 1.35 and (round(s_lo, 2), round(s_hi, 2)) == (0.36, 1.33),
    "simulator: the rate within 5 %, the verdict as predicted on both sides of η*":
        all(abs(v.rel_diff) < 0.05 and v.predicted_stable == v.simulated_stable == (f < 1)
            for (_, f), v in examples.items()),
    "with Coulomb friction: the verdict as predicted, below η* a few newtons, above it no contact":
        all(v.predicted_stable == v.simulated_stable == (f < 1)
            and (v.final_amplitude < 0.25 * op8.fd if f < 1 else not v.contact_kept)
            for (_, f), v in coulomb.items()),
}  # fmt: skip
assert all(statements.values()), [k for k, v in statements.items() if not v]
print(f"all {len(statements)} statements reproduce as stated")
