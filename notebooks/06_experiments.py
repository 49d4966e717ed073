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
from fti_analysis.paper.claims import read_claims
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
from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT, T_EXPERIMENT
from fti_analysis.paper.puma560 import nominal_arm6, true_arm6
from fti_analysis.spread import read_spread, within
from fti_analysis.stability import exact_eta_bound, taylor_eta_bound

ROOT = Path.cwd().parent if Path.cwd().name == "notebooks" else Path.cwd()
# committed results: the seed distribution, the sweep, the claims, and the measured
# numerical spread of every number that comes from a stick-slip run
SEEDS = read_sensitivity(ROOT / "figures" / "seeds.csv")
rows = read_sensitivity(ROOT / "figures" / "sensitivity.csv")
CLAIMS = [c for c in read_claims(ROOT / "figures" / "claims.json") if "(sim.)" in c.figure]
SPREAD = read_spread(ROOT / "figures" / "spread.json")


def row(name, field, value=None):
    (r,) = [r for r in rows + SEEDS if r["experiment"] == name and r["field"] == field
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
for key, text in ASSUMPTIONS.items():
    print(f"{key:>9}: {text}")
m, b, k = IMPEDANCE_EXPERIMENT.m, IMPEDANCE_EXPERIMENT.b, IMPEDANCE_EXPERIMENT.k
print(f"\nimpedance z: m = {m[2]:g}, b = {b[2]:g}, k = {k[2]:g} (free space), T = lam = "
      f"{T_EXPERIMENT * 1e3:g} ms")
assert (m[2], b[2], k[2]) == (50.0, 1571.0, 11844.0)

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
print(f"{'ke (N/m)':>9} {'eta* sampled':>13} {'eta* digital':>13}")
for ke in (1e4, 1e5, 6e5):
    print(f"{ke:9.0e} {exact_eta_bound(m[2], b[2], ke, lam):13.4f} "
          f"{exact_eta_bound(m[2], b[2], ke, lam, model='digital'):13.4f}")
print(f"digital loop needs ke < 2 b / lam = {2 * b[2] / lam:,.0f} N/m")
assert round(taylor_eta_bound(m[2], b[2], lam), 4) == 0.1358
assert all(exp.eta < 0.15 * taylor_eta_bound(m[2], b[2], lam) for exp in EXPERIMENTS.values())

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
for name, exp in EXPERIMENTS.items():
    q0 = start_pose(exp, plant)
    D, Dh = plant.inertia(q0), model.inertia(q0)
    rho = np.abs(np.linalg.eigvals(np.eye(6) - np.linalg.solve(D, Dh))).max()
    tip = plant.fkine(q0)[:3, 3]
    cond = np.linalg.cond(plant.jacobian(q0))
    print(f"{name}: q0 = {np.round(q0, 3)}, tip = {np.round(tip, 3)} m, cond(J) = "
          f"{cond:.1f}, (48) spectral radius = {rho:.4f}")
    assert rho < 1.0  # (48) is stable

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
# is checked against them within three times that measured spread.

# %%
runs = {name: run_experiment(name) for name in EXPERIMENTS}
for res in runs.values():
    assert not res.diverged, res.reason
    assert res.metrics["contact_losses"] == 0

# %%
figures.fig15(runs)
plt.show()

# %%
figures.fig17(runs)
plt.show()

# %%
print(f"{'':>11} {'overshoot':>10} {'settling':>9} {'band in motion':>15}")
print(f"{'paper':>11} {PAPER_REPORTS['overshoot_pct']:9.0f}% "
      f"{PAPER_REPORTS['settling_time']:8.1f}s {PAPER_REPORTS['band_motion_pct']:13.0f} %")
for name, res in runs.items():
    mt = row(name, "seed", 0.0)  # committed seed-0 run
    for key in ("overshoot_pct", "settling_time", "band_motion_pct", "rms_motion"):
        assert within(SPREAD, f"run/{name}/{key}", res.metrics[key], mt[key]), (name, key)
    assert bool(mt["settled"]) == bool(res.metrics["settled"])
    flag = "" if mt["settled"] else "*"
    print(f"{name:>11} {mt['overshoot_pct']:9.0f}% {mt['settling_time']:8.2f}s{flag} "
          f"{mt['band_motion_pct']:13.1f} %")
print("* not settled into +-5 % before the traverse starts")
print("fresh runs agree with the committed ones within 3 x the measured spread")

# %% [markdown]
# The claims table (`fti-analysis claims`, rows of Figs. 15 and 17; `tests/test_claims.py`
# re-runs them and checks the committed values within the measured spread) decides
# each claim on the distribution over 20 sensor-noise seeds (`fti-analysis seeds`,
# `figures/seeds.csv`): the median for the "approximately" claims, the 90th percentile
# for the ±20 % band.

# %%
table = (ROOT / "figures" / "claims.md").read_text(encoding="utf-8").splitlines()
sim_rows = table[:2] + [line for line in table if "(sim.)" in line]
display(Markdown("\n".join(sim_rows)))
for name, fig in (("exp_flat", "Fig. 15 (sim.)"), ("exp_curved", "Fig. 17 (sim.)")):
    (c,) = [c for c in CLAIMS if c.figure == fig and "overshoot" in c.claim]
    ov = sorted(r["overshoot_pct"] for r in SEEDS if r["experiment"] == name)
    assert c.values["overshoot_pct"]["median"] == float(np.median(ov))  # table is current
print(sum(c.passed for c in CLAIMS), "of", len(CLAIMS), "reproduced")
assert sum(line.endswith("| reproduced |") for line in sim_rows) == sum(c.passed for c in CLAIMS)

# %% [markdown]
# ## 5. The contact transient: two different mechanisms
# The force axis in contact is m ü + b u̇ + k_e u = f_d (+ bΩ) with m = 50, b = 1571:
# on the flat surface (k_e = 10⁵ N/m) its damping ratio is 0.35 — the impact rings
# once, and the peak is set by the arrival speed; on the sheet (k_e = 10⁴ N/m) it is
# 1.11 — over-damped, the force creeps up to f_d and the overshoot comes from the
# adaptive law, which integrates the positive error of that slow rise (without
# adaptation the sheet's overshoot is ~1 %, sweep row η × 0).

# %%
for name, exp in EXPERIMENTS.items():
    zeta = b[2] / (2.0 * np.sqrt(m[2] * exp.surface.ke))
    print(f"{name}: k_e = {exp.surface.ke:.0e} N/m, contact damping ratio {zeta:.2f}, "
          f"overshoot {row(name, 'seed', 0.0)['overshoot_pct']:.0f} %")
assert row("exp_curved", "eta", 0.0)["overshoot_pct"] < 5.0
assert row("exp_flat", "eta", 0.0)["overshoot_pct"] > 50.0  # the flat peak is the impact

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
for name, fig in (("exp_flat", "Fig. 15 (sim.)"), ("exp_curved", "Fig. 17 (sim.)")):
    res, exp = runs[name], EXPERIMENTS[name]
    (c,) = [c for c in CLAIMS if c.figure == fig and "settles" in c.claim]
    hold = (res.t >= exp.t_move - 0.5) & (res.t < exp.t_move)
    short, b_omega = (res.fd[hold] - res.f[hold]).mean(), b[2] * res.omega[hold][-1]
    key = f"claim/{fig}: {c.claim}/"
    assert within(SPREAD, key + "hold_error", short, c.values["hold_error"])
    assert within(SPREAD, key + "b_omega", b_omega, c.values["b_omega"])
    print(f"{name}: over the last 0.5 s of the hold f_d - f = {c.values['hold_error']:+.2f} N "
          f"on average; b*Omega = {c.values['b_omega']:+.2f} N at its end "
          f"(the force line at rest: f_d - f = -b*Omega); settled in "
          f"{c.values['n_settled']} of {c.values['settling_time']['n']} seeds")
flat, curved = runs["exp_flat"], runs["exp_curved"]
assert flat.metrics["settled"] == 1.0 and curved.metrics["settled"] == 0.0
hold = (curved.t >= 3.5) & (curved.t < 4.0)
assert b[2] * (curved.omega[hold][-1] - curved.omega[hold][0]) > 1.0  # (17) winding up
assert row("exp_curved", "friction", 0.0)["settled"] == 1.0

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
for name in EXPERIMENTS:
    bands = np.array([r["band_motion_pct"] for r in SEEDS if r["experiment"] == name])
    print(f"{name}: band in motion over {bands.size} noise seeds: median "
          f"{np.median(bands):.1f} %, 90th percentile {np.percentile(bands, 90):.1f} %, "
          f"range {bands.min():.1f}-{bands.max():.1f} %; without adaptation "
          f"{row(name, 'eta', 0.0)['band_motion_pct']:.1f} %, "
          f"friction x 2 {row(name, 'friction', 2.0)['band_motion_pct']:.1f} %")
assert row("exp_curved", "eta", 0.0)["band_motion_pct"] > 20.0
flat_bands = [r["band_motion_pct"] for r in SEEDS if r["experiment"] == "exp_flat"]
assert max(flat_bands) > max(10.0, 2.5 * np.median(flat_bands))  # single seeds break away
assert np.percentile(flat_bands, 90) < 20.0

# %% [markdown]
# ## 7. Which assumption moves the result most: the sensitivity sweep
# `fti-analysis sensitivity` re-runs both experiments with one assumption changed at
# a time (46 runs; committed as
# `figures/sensitivity.csv` and `figures/sensitivity.md`).  The nominal rows are the
# runs above, checked here within the measured spread; `tests/test_experiments.py`
# re-runs the rows behind the ranking below.

# %%
for name, res in runs.items():
    nom = row(name, "nominal")
    for key in ("overshoot_pct", "settling_time", "band_motion_pct"):
        assert within(SPREAD, f"run/{name}/{key}", res.metrics[key], nom[key])
display(Markdown(sensitivity_markdown(rows)))

# %%
spread = {}
for name in EXPERIMENTS:
    for field in SWEEP:
        vals = [r["overshoot_pct"] for r in rows if r["experiment"] == name
                and r["field"] in (field, "nominal")]
        spread[(name, field)] = max(vals) - min(vals)
for name in EXPERIMENTS:
    ranked = sorted(SWEEP, key=lambda f: -spread[(name, f)])
    print(f"{name}: overshoot range by assumption (percentage points): "
          + ", ".join(f"{f} {spread[(name, f)]:.0f}" for f in ranked[:4]))
assert sorted(SWEEP, key=lambda f: -spread[("exp_flat", f)])[:2] == ["t_approach", "ke"]
assert sorted(SWEEP, key=lambda f: -spread[("exp_curved", f)])[0] == "eta"

# %%
app = sorted(
    (r["value"] if r["field"] == "t_approach" else EXPERIMENTS["exp_flat"].t_approach,
     r["overshoot_pct"])
    for r in rows
    if r["experiment"] == "exp_flat" and r["field"] in ("t_approach", "nominal")
)
print("exp_flat: approach time (s) -> overshoot: "
      + ", ".join(f"{t:g} s: {o:.0f} %" for t, o in app))
ov = [o for _, o in app]
assert ov == sorted(set(ov), reverse=True)  # slower approach, less overshoot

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
