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
# # 09 — Explore live: the design explorer
#
# `fti_analysis.explore.Explorer` puts the loop of notebook 08 on sliders: the
# target impedance $m$, $b$; the stiffness range and its nominal value; the
# controller rate, $\lambda$ (as a whole number of ticks), the update timing of (17);
# the sensor's low-pass and delay; $\eta$ and $f_d$.  Every move recomputes and
# redraws together:
#
# * the z-plane poles at the chosen $\eta$ and nominal $k_e$ (dots: across the range),
# * $\eta^*(k_e)$ with the Taylor bound (32), the range shaded and the chosen $\eta$,
# * the exact discrete force step response and the response to a crack of the
#   paper's size (Sec. VII-C: 2 cm deep, 1 s a flank),
# * the verdict (stable / oscillatory / unstable) and the margins: $\eta^*/\eta$,
#   the stiffness limit, the delay margin.
#
# The button *simulate on the robot* runs the whole arm with the current settings in a
# background thread (a progress bar moves) and draws its force next to the 1-D
# prediction.  In a live JupyterLab session the sliders work; a static rendering of
# this notebook shows the widget state saved with it, and the PNG below each explorer.
# Everything the page shows is also in `.state`, which this notebook reads
# (`tests/test_explore.py` and `tests/test_notebook_checks.py` check it).

# %%
import math

import numpy as np
from IPython.display import Image

from fti_analysis.design import ForceLoop
from fti_analysis.explore import Explorer

# %% [markdown]
# ## Sec. VII-C, Fig. 8: the crack with the adaptive law
#
# The preset reads the scenario: $m = 1$, $b = 440$ on the force axis, a 1 kHz
# controller with $\lambda = 5$ ms, $\eta = 0.3$, $f_d = 20$ N, and the stiffness range
# of (51), 40 000 to 80 000 N/m (nominal: 80 000, the stiffness while the crack is
# crossed).

# %%
# NBVAL_IGNORE_OUTPUT
ex8 = Explorer.preset("fig8")
ex8

# %%
st = ex8.state
print(f"verdict: {st['verdict']} ({st['reason']})")
print(f"eta* over the range {st['eta_bound']:.4f} at k_e = {st['ke_worst']:.0f} N/m; "
      f"Taylor (32) {st['taylor_bound']:.4f}")
print(f"eta margin {st['eta_margin']:.2f}x, k_e limit {st['ke_limit']:.4g} N/m, "
      f"delay margin {st['delay_margin']} ticks")

# %%
Image(ex8.png())

# %% [markdown]
# Scripts drive the explorer through `.controls`, as the browser does.  Doubling the
# damping raises $\eta^*$; the page's number is `ForceLoop`'s.

# %%
ex8.controls["b"].value = 880.0
b = ex8.controls["b"].value
loop = ForceLoop(1.0, b, 0.005, T=0.001)
print(f"b = {b:.1f} N s/m: eta* {ex8.state['eta_bound']:.4f}, Taylor {ex8.state['taylor_bound']:.4f}")
print("the page's eta* is ForceLoop's:", ex8.state["eta_bound"] == loop.eta_bound_over(4e4, 8e4)[0])
ex8.controls["b"].value = 440.0

# %% [markdown]
# Pushing $\eta$ past $\eta^*$ turns the verdict; the reason is computed.

# %%
ex8.controls["eta"].value = 0.85
past = dict(ex8.state)
print(past["verdict"], "--", past["reason"])
ex8.controls["eta"].value = 0.3

# %% [markdown]
# **On the robot.**  The three-link arm of Sec. VII runs the whole Fig. 8 scenario
# with these settings; over the crack (from 3.5 s, after the stiffness switch of (51))
# its contact force follows the 1-D crack response.

# %%
run = ex8.run_robot(wait=True)
i0 = int(np.searchsorted(run.t, run.t_pred[0] - 1e-9))
d = run.force[i0 : i0 + len(run.t_pred)] - run.f_pred
rms = math.sqrt(float(np.mean(d**2)))
peak = float(np.max(np.abs(run.f_pred - 20.0)))
print(f"over the crack: robot vs 1-D prediction {rms:.1f} N rms; 1-D peak deviation {peak:.0f} N")

# %%
Image(ex8.png(robot=True))

# %% [markdown]
# ## Sec. VIII: the flat-surface experiment
#
# The $z$ axis of the experiments: $m = 50$ kg, $b = 1571$ N s/m, 200 Hz with
# $\lambda = T$, the JR3-like sensor (31.25 Hz low-pass, one tick of delay) and
# time-delay control on the PUMA 560's inertia along $z$ at the start pose.  The range
# spans Sec. VIII's two surfaces, $10^4$ (the curved sheet) to $10^5$ N/m (flat).  The
# experiment's $\eta = 0.001$ sits a hundred times inside $\eta^*$.

# %%
# NBVAL_IGNORE_OUTPUT
exf = Explorer.preset("exp_flat")
exf

# %%
stf = exf.state
print(f"verdict: {stf['verdict']}; eta* {stf['eta_bound']:.4f} (worst k_e {stf['ke_worst']:.0f} N/m), "
      f"Taylor {stf['taylor_bound']:.4f}; eta margin {stf['eta_margin']:.0f}x")

# %%
Image(exf.png())

# %% [markdown]
# The robot run of the experiment (20 s of the six-axis arm, about 7 s here) shows
# progress every 0.2 s while it runs.

# %%
runf = exf.run_robot(wait=True)
gaps = np.diff([t for t, _ in exf.progress_log])
late = runf.force[runf.t >= 5.0] - runf.fd[runf.t >= 5.0]
print(f"progress updates none more than 1 s apart: {bool(gaps.max() < 1.0)}")
print(f"after 5 s the force stays within 2 N of f_d: {bool(np.max(np.abs(late)) < 2.0)}")

# %%
Image(exf.png(robot=True))

# %% [markdown]
# ## All statements of this notebook, checked
# The notebook's one check; `tests/test_explore.py` and `tests/test_notebook_checks.py`
# check each statement on their own explorers.

# %%
statements = {
    "Fig. 8: stable, with the Taylor bound 0.6875 below the exact η*":
        st["verdict"] == "stable" and abs(st["taylor_bound"] - 0.6875) < 1e-12 and st["taylor_bound"] < st["eta_bound"],
    "η = 0.85 is unstable": past["verdict"] == "unstable",
    "the robot follows the 1-D crack response (< 0.25 N rms of a > 15 N deviation)": rms < 0.25 and peak > 15.0,
    "Sec. VIII flat: stable, η margin 50..500, η* below the Taylor bound":
        stf["verdict"] == "stable" and 50 < stf["eta_margin"] < 500 and stf["eta_bound"] < stf["taylor_bound"],
    "the robot run reports progress and holds f_d within 2 N after 5 s":
        gaps.max() < 1.0 and not runf.diverged and np.max(np.abs(late)) < 2.0,
}
assert all(statements.values()), [k for k, v in statements.items() if not v]
print(f"all {len(statements)} statements reproduce as stated")
