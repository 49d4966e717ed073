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
# # 12 — Know your wall: the round trip from a logged touch to a certified η
#
# The paper's premise is an **unknown environment** (Jung, Hsia & Bonitz 2004, the
# title and Sec. I: "Environment stiffness knowledge is not required by the
# algorithm"; Sec. VIII: "The exact location and stiffness of each surface is
# unknown").  The impedance law (41) with the adaptive law (17) indeed runs without
# k_e, and the paper's Taylor bound (32), η < bλ/(bλ + m), holds none.  The loop's
# stability does depend on it: the exact bound η* of notebooks 02 and 08 varies with the
# wall's stiffness and shrinks with the force sensor's lag, so the design
# (`ForceLoop.design`) asks for a **stiffness range** and a **sensor** (cut-off and
# delay).  Identification reads both off a log of one touch
# (`fti_analysis.identify.identify`): the contact model (Kelvin–Voigt or Hunt–Crossley)
# with 95 % intervals, the surface, the free-space bias, and the sensor's first-order
# cut-off and delay, fitted through the contact model (the impact is the transient
# that tells the sensor's lag from the wall's stiffness).
#
# The round trip, `fti_analysis.paper.identification.round_trip("kv-soft", 0)`, on a
# wall whose truth is known:
#
# 1. the six-axis PUMA 560 of Sec. VIII (200 Hz, the paper's impedance, f_d = 20 N)
#    touches a Kelvin–Voigt floor of 2e4 N/m with η = 0, through a JR3-like sensor
#    (31.25 Hz first-order low-pass, one tick late, 0.1 N noise);
# 2. the log is written to a ROS 2 bag (wrench and tool pose) and read back;
# 3. `identify` on the log read back;
# 4. the design on the identified range and sensor, at the pose in contact, for the
#    production approach speed;
# 5. the production run with the designed η, on the same wall and sensor (new noise).

# %%
import matplotlib.pyplot as plt
from IPython.display import Markdown, display

from fti_analysis.paper.figures import markdown_table
from fti_analysis.paper.identification import CONFIGS, round_trip, settled

truth = CONFIGS["kv-soft"]  # the wall ("kv", k_e), the sensor's cut-off and delay
rt = round_trip("kv-soft", 0)
est, fit = rt.estimate, rt.estimate.sensor_fit
print(f"touch peak speed {1e3 * rt.touch_speed:.3g} mm/s, production approach {1e3 * rt.speed:.3g} mm/s")
print(f"log read back: {rt.log.source}, {len(rt.log)} samples at {1e3 * rt.log.dt:.3g} ms")

# %% [markdown]
# ## The logged touch
#
# The log holds what the sensor measured (left: the impact and the press).  The true
# pressing force is the simulator's; the dashed line is the identified Kelvin–Voigt
# force k_e (x − x_s) + b_e ẋ from the logged position alone.  Right: the impact,
# tick by tick: the measured force trails the true one by the filter and the tick of
# delay, which is what the sensor fit reads.

# %%
t_on = rt.touch.t[rt.touch.contact][0]  # the first sample in contact (s)
model_force = est.kelvin_voigt.predict(rt.log.x, rt.log.velocity())
fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
for ax, (t0, t1), marker in zip(axes, [(t_on - 0.05, rt.touch.t[-1]), (t_on - 0.02, t_on + 0.1)], ["", "."], strict=True):
    ax.plot(rt.touch.t, rt.touch.f_press, marker=marker, lw=2.5, label="true force")
    ax.plot(rt.log.t, rt.log.f, marker=marker, label="measured (the log)")
    ax.plot(rt.log.t, model_force, "k--", lw=1, label="identified Kelvin–Voigt")
    ax.set_xlim(t0, t1)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("pressing force (N)")
    ax.grid(True, alpha=0.3)
axes[0].set_title("the touch (η = 0): impact and press")
axes[1].set_title("the impact, sample by sample")
axes[0].legend()
fig.tight_layout()
print(f"impact peak: true {rt.touch.f_press.max():.3g} N, measured {rt.log.f.max():#.3g} N")

# %% [markdown]
# ## The estimate beside the truth
#
# The surface is along the axis into the wall (x = −z); its error is the estimate
# minus the true floor.  The bias is the free-space reading the fit removed (none was
# added here).  Each interval is the 95 % one.

# %%
kv = est.kelvin_voigt
ke_true, cut_true, delay_true = truth["wall"][1], truth["cutoff"], truth["delay"]
ke_lo, ke_hi = est.ke_range()
be_lo, be_hi = kv.interval("be")
xs_lo, xs_hi = kv.interval("surface")
c_lo, c_hi = fit.cutoff_interval
rows = [
    ("k_e (N/m)", f"{ke_true:#.3g}", f"{kv.ke:#.3g} ({100 * (kv.ke / ke_true - 1):+#.3g} %)",
     f"{100 * (ke_lo / ke_true - 1):+#.3g} … {100 * (ke_hi / ke_true - 1):+#.3g} % of the truth", ke_lo <= ke_true <= ke_hi),
    ("b_e (N s/m)", "0", f"{kv.be:.3g}", f"{be_lo:.3g} … {be_hi:.3g}", be_lo <= 0.0 <= be_hi),
    ("surface error (µm)", "0", f"{1e6 * (est.surface - rt.surface):+.3g}",
     f"{1e6 * (xs_lo - rt.surface):+.3g} … {1e6 * (xs_hi - rt.surface):+.3g}", xs_lo <= rt.surface <= xs_hi),
    ("cut-off (Hz)", f"{cut_true:.4g}", f"{fit.cutoff_hz:.3g} ({100 * (fit.cutoff_hz / cut_true - 1):+#.3g} %)",
     f"{c_lo:.3g} … {c_hi:.3g}", c_lo <= cut_true <= c_hi),
    ("delay (ticks)", f"{delay_true}", f"{fit.delay_samples}",
     "determined" if fit.delay_determined else "not determined", fit.delay_samples == delay_true),
    ("model", "kelvin-voigt", est.model, "", est.model == "kelvin-voigt"),
    ("bias (N)", f"{truth['bias']:g}", f"{est.bias:.3g}", "", None),
]
display(Markdown(markdown_table(["quantity", "truth", "estimate", "95 % interval", "holds the truth"], rows)))
print(f"the design's inputs: k_e {ke_lo:#.3g} … {ke_hi:#.3g} N/m, "
      f"sensor {est.sensor().cutoff_hz:.3g} Hz, {est.sensor().delay_samples} tick(s)")

# %% [markdown]
# The k_e interval is narrow (±0.14 %), and on this seed its lower end lies 0.02 % above
# the truth: a 95 % interval misses on about one seed in twenty.  Over the 100 committed
# seeds of this configuration (`figures/identify/validation.jsonl`, the validation of
# the guide's page "know your wall"), it holds the truth on:

# %%
from pathlib import Path

from fti_analysis.paper.identification import read_rows, summary

ROOT = Path.cwd().parent if Path.cwd().name == "notebooks" else Path.cwd()
kv_soft = summary(read_rows(ROOT / "figures" / "identify" / "validation.jsonl", "kv-soft"))["kv-soft"]
print(f"k_e: {kv_soft['ke_covered']} of {kv_soft['seeds']} seeds; the cut-off: "
      f"{kv_soft['cutoff_covered']} of {kv_soft['seeds']}; the delay exact on {kv_soft['delay_exact']}")

# %% [markdown]
# ## The design and the production run
#
# `ForceLoop.design` over the identified range, with the identified sensor, at the
# production approach speed; then the production run with that η (the same wall and
# sensor, a fresh noise seed).

# %%
d = rt.design
print(f"feasible: {d.feasible}; eta = {d.eta:.3g}, eta* = {d.eta_star:.3g} "
      f"(the Taylor bound (32): {d.taylor:.3g}); worst damping ratio {d.zeta:.3g} >= {d.zeta_min:g}")
print(f"approach {1e3 * d.approach_speed:.3g} mm/s, the design's approach speed limit {1e3 * d.approach_speed_limit:.3g} mm/s")
ok, lost = settled(rt.run)
fd = 20.0  # the desired force of the Sec. VIII runs (N)
fig, ax = plt.subplots(figsize=(11, 3.5))
ax.plot(rt.run.t, rt.run.f_press, label=f"true force, η = {d.eta:.3g}")
ax.axhline(fd, color="k", ls=":", label="f_d = 20 N")
ax.set_xlabel("t (s)")
ax.set_ylabel("pressing force (N)")
ax.set_title("the production run with the designed η")
ax.grid(True, alpha=0.3)
ax.legend()
fig.tight_layout()
print(f"settled within 2 % of f_d: {ok}, samples without contact after the first touch: {lost}, "
      f"peak {rt.run.f_press.max():.3g} N")

# %% [markdown]
# ## All statements of this notebook, checked
# The notebook's one check, against the truth of `CONFIGS["kv-soft"]`.

# %%
ke_err = kv.ke / ke_true - 1
cut_err = fit.cutoff_hz / cut_true - 1
print(f"delay {fit.delay_samples} (truth {delay_true}), cut-off {fit.cutoff_hz:.3g} Hz ({100 * cut_err:+#.3g} %), "
      f"k_e {kv.ke:#.3g} N/m ({100 * ke_err:+#.3g} %), settled {settled(rt.run)}")
statements = {
    "the delay is the truth's, one tick": fit.delay_samples == delay_true == 1,
    "the cut-off is within 10 % of 31.25 Hz": abs(cut_err) < 0.10,
    "k_e is within 3 % of 2e4 N/m": abs(ke_err) < 0.03,
    "its 95 % interval is within 0.2 % of the estimate and within 0.05 % of the truth":
        ke_hi / kv.ke - 1 < 0.002 and 1 - ke_lo / kv.ke < 0.002 and ke_lo / ke_true - 1 < 0.0005,
    "over the 100 committed seeds the k_e and cut-off intervals hold the truth on at least 90":
        kv_soft["seeds"] == 100 and kv_soft["ke_covered"] >= 90 and kv_soft["cutoff_covered"] >= 90,
    "the model is Kelvin-Voigt and the surface within 5 um": est.model == "kelvin-voigt" and abs(est.surface - rt.surface) < 5e-6,
    "the design is feasible with 0 < eta < eta*": d.feasible and 0 < d.eta < d.eta_star,
    "the touch's impact peaks at 50..60 N (true force)": 50 < rt.touch.f_press.max() < 60,
    "the production run settles with no contact loss, its peak below 1.1 f_d": settled(rt.run) == (True, 0) and rt.run.f_press.max() < 1.1 * fd,
}
assert all(statements.values()), [k for k, v in statements.items() if not v]
print(f"all {len(statements)} statements reproduce as stated")
