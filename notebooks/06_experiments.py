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
# # 06 · The experiments of Section VIII in simulation (Figs. 14–17)
#
# Section VIII runs the controller on a real PUMA 560 with a JR3 wrist force sensor at
# 200 Hz, pressing with 20 N and sliding 25 cm along x in 15 s, on a flat hard surface
# (η = 0.001) and on a curved galvanized-steel sheet (η = 0.02).  It reports, for both:
# **an initial overshoot of about 60 %, settling to −20 N in about 2 s, and the force
# within ±20 % during the motion.**
#
# No data of the experiments exist.  This notebook runs their closest honest
# counterpart — **a simulation, labelled as such everywhere** — and compares its
# numbers with the reported ones: the six-axis PUMA 560 from the same published
# parameters as the three-link model (`fti_analysis.paper.puma560.true_arm6`, a `SerialArm`), the 6 × 6 impedance of
# Section VIII with (41)/(17) along z and the time-delay inner loop (42)
# (the general `fti_analysis.controller` and `fti_analysis.sim`), surface and sensor models (`fti_analysis.env`,
# `fti_analysis.sensor`), and the scenarios (`fti_analysis.paper.experiments`).
# Where the simulation cannot match, the last sections say why and show which
# assumption moves the result most.

# %%
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Markdown, display

from fti_analysis.paper import figures
from fti_analysis.paper.claims import claims_markdown, claims_summary, read_claims
from fti_analysis.paper.experiments import (
    ASSUMPTIONS,
    EXPERIMENTS,
    PAPER_REPORTS,
    SWEEP,
    read_sensitivity,
    run_experiment,
    sensitivity_markdown,
    start_pose,
)
from fti_analysis.paper.figures import markdown_table
from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT, T_EXPERIMENT
from fti_analysis.paper.puma560 import nominal_arm6, true_arm6
from fti_analysis.spread import read_spread, within
from fti_analysis.stability import exact_eta_bound, taylor_eta_bound

ROOT = Path.cwd().parent if Path.cwd().name == "notebooks" else Path.cwd()
# committed results: the seed distribution, the sweep, the claims, and the measured
# numerical spread of every number that comes from a stick-slip run
SEEDS = read_sensitivity(ROOT / "figures" / "seeds.csv")
SWEEP_ROWS = read_sensitivity(ROOT / "figures" / "sensitivity.csv")
CLAIMS = [c for c in read_claims(ROOT / "figures" / "claims.json") if "(sim.)" in c.figure]
SPREAD = read_spread(ROOT / "figures" / "spread.json")


def row(name, field, value=None):
    (r,) = [r for r in SWEEP_ROWS + SEEDS if r["experiment"] == name and r["field"] == field
            and (value is None or r["value"] == value)]
    return r

# %% [markdown]
# ## 1. What comes from the paper, what is assumed
# From Section VIII: M = diag{50 50 50 1 1 1}, B = diag{3142 3142 1571 31.4 31.4 31.4},
# K = diag{31583 31583 11844 237 237 237}, f_d = −20 N along z, η = 0.001 (flat) and
# 0.02 (curved), 200 Hz (Sec. VI), the approach in −z "to a point beyond the surface",
# the 25-cm, 15-s traverse along x.  Everything else is an assumption, each with its
# reason:

# %%
display(Markdown(markdown_table(["assumption", "what and why"], ASSUMPTIONS.items())))
m, b, k = IMPEDANCE_EXPERIMENT.m, IMPEDANCE_EXPERIMENT.b, IMPEDANCE_EXPERIMENT.k
print(f"impedance z: m = {m[2]:g}, b = {b[2]:g}, k = {k[2]:g} (free space), T = lam = "
      f"{T_EXPERIMENT * 1e3:g} ms")

# %% [markdown]
# **Text errata of Section VIII** (no equation involved, so they are listed here and
# not in `fti_analysis.errata`):
# * the text says the flat surface is "shown in Fig. 14" and the curved sheet "in
#   Fig. 16", while the captions read "Fig. 14. Experimental setup—curved environment
#   surface" and "Fig. 16. Experimental setup—flat environment surface"; Figs. 15 and
#   17 (flat, curved) follow the text, so the text's numbering is used here;
# * "f_d = [0 0 −20N 0 0]" has five entries for a six-axis wrench (the moments are 0);
# * "K = diag{31583 31 583 11 844 …}": the spaces are thousands separators
#   (31 583 and 11 844, as in B's 3142 … 1571).

# %% [markdown]
# ## 2. The force axis of the experiment against the stability analysis
# The impedance in z is the one-dimensional force loop of Sections IV–V with m = 50,
# b = 1571 and λ = 5 ms.  The paper chose M = 50 for "a lower bound requirement which
# results from digital implementation": with it bλ/m = 0.157, far below the limit 2
# beyond which a 200 Hz digital impedance is unstable for every η (notebook 02).

# %%
lam = T_EXPERIMENT
print(f"b lam / m = {b[2] * lam / m[2]:.3f}   Taylor bound (32): eta < "
      f"{taylor_eta_bound(m[2], b[2], lam):.4f}")
rows = [(ke, exact_eta_bound(m[2], b[2], ke, lam), exact_eta_bound(m[2], b[2], ke, lam, model="digital")) for ke in (1e4, 1e5, 6e5)]
display(Markdown(markdown_table(["k_e (N/m)", "η* sampled", "η* digital"], rows, [".0e", ".4f", ".4f"])))
print(f"digital loop needs ke < 2 b / lam = {2 * b[2] / lam:,.0f} N/m")

# %% [markdown]
# Both update rates are far inside every bound (0.02 is 15 % of the Taylor bound, 0.001 under
# 1 %): what the experiments test is not the
# η bound but the transient at contact and the tracking during the slide.  The
# surfaces assumed here (k_e = 10⁵ and 10⁴ N/m) are below the 628 400 N/m at which
# the 200 Hz loop would ring regardless of η.

# %% [markdown]
# ## 3. The six-axis arm and its inner loop
# `true_arm6()` is the plant (1 kg tool, the toolbox's joint friction),
# `nominal_arm6()` the controller's model (no tool, no friction).  The time-delay
# loop is stable when the eigenvalues of I − D⁻¹D̂ of (48) lie inside the unit circle.

# %%
plant, model = true_arm6(), nominal_arm6()
rows, rho = [], {}
for name, exp in EXPERIMENTS.items():
    q0 = start_pose(exp, plant)
    rho[name] = np.abs(np.linalg.eigvals(np.eye(6) - np.linalg.solve(plant.inertia(q0), model.inertia(q0)))).max()
    rows.append((name, q0, plant.fkine(q0)[:3, 3], np.linalg.cond(plant.jacobian(q0)), rho[name]))
header = ["experiment", "start pose q0 (rad)", "tip (m)", "cond(J)", "(48) spectral radius"]
display(Markdown(markdown_table(header, rows, ["", ".3f", ".3f", ".1f", ".4f"])))

# %% [markdown]
# The unknown tool makes D̂ < D, and (48) contracts by a factor of about 0.26 per
# period: the inner loop is stable, as Sec. VI requires.  Figs. 14 and 16 — photographs in the paper — are drawn
# here from the model: the arm at the start and at the end of the traverse.

# %%
figures.fig14()
plt.show()

# %%
figures.fig16()
plt.show()

# %% [markdown]
# ## 4. The simulated experiments (Figs. 15 and 17)
# Each run is 20 s of the six-axis loop at 200 Hz (RK4 with 8 substeps a period),
# a few seconds of computing.  The joints' stick/slip friction makes some of the
# numbers sensitive: a 1e-12 rad change of the start pose moves them
# (`benchmarks/bench_spread.py` measures it, `figures/spread.json`).  So the tables
# below show the committed results (seed 0 of `figures/seeds.csv`), and each fresh run
# is compared with them within three times that measured spread.

# %%
runs = {name: run_experiment(name) for name in EXPERIMENTS}

# %%
figures.fig15(runs)
plt.show()

# %%
figures.fig17(runs)
plt.show()

# %%
keys = ("overshoot_pct", "settling_time", "band_motion_pct", "rms_motion")
rows = [("paper", PAPER_REPORTS["overshoot_pct"], PAPER_REPORTS["settling_time"], True, PAPER_REPORTS["band_motion_pct"])]
for name in EXPERIMENTS:
    mt = row(name, "seed", 0.0)  # the committed seed-0 run
    settling = mt["settling_time"] if mt["settled"] else mt.get("settling_reason") or "not settled"
    rows.append((f"{name} (sim.)", mt["overshoot_pct"], settling, mt["settled"], mt["band_motion_pct"]))
header = ["", "overshoot (%)", "settling into ±5 % (s), or why not", "settled before the traverse", "band in motion (%)"]
display(Markdown(markdown_table(header, rows, ["", ".0f", ".2f", "", ".1f"])))
agree = all(within(SPREAD, f"run/{n}/{k}", res.metrics[k], row(n, "seed", 0.0)[k]) for n, res in runs.items() for k in keys)
print("fresh runs agree with the committed ones within 3 x the measured spread:", agree)

# %% [markdown]
# The claims table (`fti-analysis claims`, rows of Figs. 15 and 17; `tests/test_claims.py`
# re-runs them and checks the committed values within the measured spread) decides
# each claim on the distribution over 20 sensor-noise seeds (`fti-analysis seeds`,
# `figures/seeds.csv`): the median for the "approximately" claims, the 90th percentile
# for the ±20 % band.

# %%
display(Markdown(claims_markdown(CLAIMS)))
print(claims_summary(CLAIMS))

# %% [markdown]
# ## 5. The contact transient: two different mechanisms
# The force axis in contact is m ü + b u̇ + k_e u = f_d (+ bΩ) with m = 50, b = 1571:
# on the flat surface (k_e = 10⁵ N/m) its damping ratio is 0.35 — the impact rings
# once, and the peak is set by the arrival speed; on the sheet (k_e = 10⁴ N/m) it is
# 1.11 — over-damped, the force creeps up to f_d and the overshoot comes from the
# adaptive law, which integrates the positive error of that slow rise (without
# adaptation the sheet's overshoot is ~1 %, sweep row η × 0).

# %%
rows = [
    (name, exp.surface.ke, b[2] / (2.0 * np.sqrt(m[2] * exp.surface.ke)), row(name, "seed", 0.0)["overshoot_pct"], row(name, "eta", 0.0)["overshoot_pct"])
    for name, exp in EXPERIMENTS.items()
]
header = ["experiment", "k_e (N/m)", "contact damping ratio", "overshoot (%)", "without adaptation (%)"]
display(Markdown(markdown_table(header, rows, ["", ".0e", ".2f", ".0f", ".0f"])))

# %% [markdown]
# **Settling.**  On the flat surface the force is back within ±5 % in about a second
# (the median over the seeds, in the claims table above; the paper: about 2 s); the
# distribution is bimodal, as a stick/slip event during the hold takes the force out
# of the band or not.  On the sheet it stays off: with the arm at rest the force line
# (41) would put the force at f = f_d + bΩ, but the force stays short of f_d while bΩ
# sweeps through zero and grows — the joints' Coulomb friction holds the arm while
# (17) keeps winding Ω up.  Without joint friction the sheet settles (sweep row
# friction × 0).

# %%
settles = {name: next(c for c in CLAIMS if c.figure == fig and "settles" in c.claim) for name, fig in (("exp_flat", "Fig. 15 (sim.)"), ("exp_curved", "Fig. 17 (sim.)"))}
rows = [(name, c.values["hold_error"], c.values["b_omega"], f"{c.values['n_settled']} of {c.values['settling_time']['n']}") for name, c in settles.items()]
header = ["experiment", "f_d - f over the last 0.5 s of the hold (N)", "bΩ at its end (N)", "seeds that settle"]
display(Markdown(markdown_table(header, rows, ["", "+.2f", "+.2f", ""])))
curved = runs["exp_curved"]
hold = (curved.t >= 3.5) & (curved.t < 4.0)
print(f"exp_curved: b*Omega grows by {b[2] * (curved.omega[hold][-1] - curved.omega[hold][0]):.1f} N over 3.5-4 s "
      f"(the force line at rest: f_d - f = -b*Omega); without joint friction settled: {bool(row('exp_curved', 'friction', 0.0)['settled'])}")

# %% [markdown]
# ## 6. The band during the motion
# On the sheet the adaptive law is what keeps the force in the ±20 % band: without it
# (η = 0) the error is b times the sheet's vertical speed under the tip (tested in
# `tests/test_experiments.py`).  On the flat surface the force stays within a few
# percent once sliding — but as the traverse starts from rest the joints stick and
# break away, and the size of that stick-slip dip depends on the noise realization
# (and on last-bit differences): single seeds leave the band, the 90th percentile
# stays inside it.

# %%
rows = []
for name in EXPERIMENTS:
    bands = np.array([r["band_motion_pct"] for r in SEEDS if r["experiment"] == name])
    rows.append((name, bands.size, np.median(bands), np.percentile(bands, 90), (bands.min(), bands.max()),
                 row(name, "eta", 0.0)["band_motion_pct"], row(name, "friction", 2.0)["band_motion_pct"]))
header = ["experiment", "noise seeds", "median (%)", "90th percentile (%)", "min, max (%)", "without adaptation (%)", "friction × 2 (%)"]
display(Markdown(markdown_table(header, rows, ["", "d", ".1f", ".1f", ".1f", ".1f", ".1f"])))

# %% [markdown]
# ## 7. Which assumption moves the result most: the sensitivity sweep
# `fti-analysis sensitivity` re-runs both experiments with one assumption changed at
# a time (46 runs; committed as
# `figures/sensitivity.csv` and `figures/sensitivity.md`).  The nominal rows are the
# runs above; `tests/test_experiments.py` checks them against fresh runs within the
# measured spread and re-runs the rows behind the ranking below.

# %%
display(Markdown(sensitivity_markdown(SWEEP_ROWS)))

# %%
spread = {}
for name in EXPERIMENTS:
    for field in SWEEP:
        vals = [r["overshoot_pct"] for r in SWEEP_ROWS if r["experiment"] == name
                and r["field"] in (field, "nominal")]
        spread[(name, field)] = max(vals) - min(vals)
ranked = {name: sorted(SWEEP, key=lambda f, n=name: -spread[(n, f)])[:4] for name in EXPERIMENTS}
rows = [(name, *((f, spread[(name, f)]) for f in top)) for name, top in ranked.items()]
header = ["experiment", "moves the overshoot most (assumption, range in % points)", "second", "third", "fourth"]
display(Markdown(markdown_table(header, rows, ["", ".0f", ".0f", ".0f", ".0f"])))

# %%
app = sorted(
    (r["value"] if r["field"] == "t_approach" else EXPERIMENTS["exp_flat"].t_approach, r["overshoot_pct"])
    for r in SWEEP_ROWS
    if r["experiment"] == "exp_flat" and r["field"] in ("t_approach", "nominal")
)
display(Markdown(markdown_table(["exp_flat: approach time (s)", "overshoot (%)"], app, ["g", ".0f"])))

# %% [markdown]
# **On the flat surface the overshoot is set by how fast the tool arrives and how stiff
# the contact is — neither of which the paper gives**: the approach time moves it most
# (a slow approach brings it down through the reported 60 %), the stiffness next.  On
# the sheet the update rate η moves it most — it is the adaptive law's wind-up; η is
# the paper's, so what remains unknown there is again the stiffness and the approach.
# Tool mass and sensor noise hardly matter for the overshoot; the sensor's filter and
# delay do, by tens of percent.  The band during the motion is most sensitive to the
# joints' friction, the stiffness and — on the sheet — the adaptation.
#
# What the simulation cannot contain, and why the measured plots may differ:
# the unknown surface stiffness and location (swept here), the sensor dynamics
# (swept), the arm's structural and drive compliance (lumped into k_e; a rigid
# model cannot show a separate resonance), amplifier dynamics and stiction of the
# real drives (Coulomb friction only here).

# %% [markdown]
# ## All statements of this notebook, checked
# The notebook's one check, on the committed results and the runs above;
# `tests/test_notebook_checks.py`, `tests/test_experiments.py` and
# `tests/test_claims.py` check each statement on their own runs.

# %%
flat_bands = [r["band_motion_pct"] for r in SEEDS if r["experiment"] == "exp_flat"]
statements = {
    "both η are below 15 % of the Taylor bound (32)": all(e.eta < 0.15 * taylor_eta_bound(m[2], b[2], lam) for e in EXPERIMENTS.values()),
    "(48) is stable at both start poses": all(v < 1.0 for v in rho.values()),
    "no run diverges or loses contact": all(not r.diverged and r.metrics["contact_losses"] == 0 for r in runs.values()),
    "the flat peak is the impact (> 50 % without adaptation), the sheet's is the adaptation's (< 5 %)":
        row("exp_flat", "eta", 0.0)["overshoot_pct"] > 50.0 and row("exp_curved", "eta", 0.0)["overshoot_pct"] < 5.0,
    "the flat run settles, the sheet does not; without joint friction the sheet settles":
        bool(runs["exp_flat"].metrics["settled"]) and not runs["exp_curved"].metrics["settled"]
        and bool(row("exp_curved", "friction", 0.0)["settled"]),
    "on the sheet (17) keeps winding Ω up while the arm sticks (bΩ grows > 1 N in 3.5-4 s)":
        b[2] * (curved.omega[hold][-1] - curved.omega[hold][0]) > 1.0,
    "the sheet leaves the ±20 % band without adaptation": row("exp_curved", "eta", 0.0)["band_motion_pct"] > 20.0,
    "flat: single seeds break away, the 90th percentile stays in the band":
        max(flat_bands) > max(10.0, 2.5 * np.median(flat_bands)) and np.percentile(flat_bands, 90) < 20.0,
    "the overshoot moves most with the approach and k_e (flat), with η (sheet)":
        ranked["exp_flat"][:2] == ["t_approach", "ke"] and ranked["exp_curved"][0] == "eta",
    "slower approach, less overshoot": [o for _, o in app] == sorted({o for _, o in app}, reverse=True),
}
assert all(statements.values()), [k for k, v in statements.items() if not v]
print(f"all {len(statements)} statements reproduce as stated")
