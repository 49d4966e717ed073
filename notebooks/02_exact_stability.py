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
# # 02 — Exact stability of the adaptive law, without the Taylor step
#
# The paper's bound $0 < \eta < b\lambda/(b\lambda + m)$ (32) comes from replacing
# $e^{-\lambda s}$ by $1 - \lambda s$ in the quasi-polynomial (28).  Here the loop
# "impedance (16) + adaptive law (17)" on the flat wall of (15) is analysed exactly,
# in three models (`fti_analysis.stability`):
#
# * **(28) taken literally** — a neutral delay equation in continuous time;
# * **"sampled"** — the impedance acts in continuous time; $\Omega$ is updated at
#   $t_k = k\lambda$ by (17) from $f_e(t_{k-1})$ and held (exact zero-order-hold
#   discretization);
# * **"digital"** — the impedance law (41) is also evaluated only at $t_k$, from
#   $x(t_k), \dot x(t_k), f_e(t_k)$, and its acceleration command is held (what a
#   200 Hz controller does), with the same $\Omega$ update.
#
# The z-plane poles of both discrete models depend only on $\eta$ and the groups
# $\beta = b\lambda/m$ and $\kappa = k_e\lambda^2/m$.  The characteristic polynomial
# is affine in $\eta$, which gives the exact bound $\eta^*$ in closed form (crossings
# of the unit circle); it is checked against brute-force bisection in the tests.
#
# **Verdicts.** *unstable*: spectral radius $\ge 1$ (marginal included);
# *oscillatory*: stable, but a pole $z$ mapped to $s = \ln z/\lambda$ has damping ratio
# $\zeta < 0.2$ (a 53 % overshoot for a second-order mode; a negative real pole
# $z < -0.53$, sample-to-sample ringing, falls here too); *stable* otherwise.
# With $\eta = 0$ the frozen $\Omega$'s pole at $z = 1$ is left out.

# %%
import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Markdown, display

from fti_analysis.paper.figures import (
    eta_bound_curves_figure,
    markdown_table,
    quasipolynomial_roots_figure,
    root_locus_figure,
    stability_chart_figure,
)
from fti_analysis.paper.parameters import DESIGN_POINTS, EXPERIMENT_POINTS
from fti_analysis.stability import (
    ZETA_OSCILLATORY,
    chain_root_estimate,
    exact_eta_bound,
    quasipolynomial_roots,
    spectral_radius,
    stability_chart,
    stability_verdict,
    stable_periods,
    taylor_eta_bound,
)

print(f"oscillatory threshold: zeta < {ZETA_OSCILLATORY}")

# %% [markdown]
# ## 1. The paper's design points
#
# Simulations (Section VII, $m = 1$, $\lambda = 5$ ms): Fig. 3 ($b = 600$, $k_e$ from
# (50)), Fig. 8 ($b = 440$, $k_e$ from (51)), Figs. 10–12 ($b = 200$ and $400$,
# $k_e$ from (52)).  $\eta^*$ is the smallest over 11 stiffnesses spanning the
# schedule; a verdict is the worst over them.  The experiments (Section VIII,
# $M = 50$, $B_z = 1571$, 200 Hz) give no stiffness: three values of an assumed
# range $10^4$–$10^6$ N/m are shown separately (`parameters.KE_EXPERIMENT`).

# %%
bounds = {}  # design -> (Taylor (32), eta* sampled, eta* digital), the worst over the schedule
for p in DESIGN_POINTS.values():
    kes = np.linspace(*p.ke, 11)
    bounds[p.name] = (
        taylor_eta_bound(p.m, p.b, p.lam),
        float(exact_eta_bound(p.m, p.b, kes, p.lam).min()),
        float(exact_eta_bound(p.m, p.b, kes, p.lam, model="digital").min()),
    )
rows = [(n, DESIGN_POINTS[n].b, *v, 100 * (v[1] / v[0] - 1)) for n, v in bounds.items()]
header = ["design", "b", "Taylor (32)", "η* sampled", "η* digital", "sampled vs Taylor (%)"]
display(Markdown(markdown_table(header, rows, ["", ".0f", ".4f", ".4f", ".4f", "+.1f"])))

# %%
verdicts = {}  # (design, eta) -> (paper, sampled, digital)
for p in DESIGN_POINTS.values():
    kes = np.linspace(*p.ke, 11)
    for eta in p.etas or (0.0,):
        verdicts[(p.name, eta)] = (
            p.paper_verdict.get(eta, "chattering" if p.name == "fig10_b200" else "-"),
            stability_verdict(eta, p.m, p.b, kes, p.lam),
            stability_verdict(eta, p.m, p.b, kes, p.lam, model="digital"),
        )
rows = [(*key, *v) for key, v in verdicts.items()]
header = ["design", "η", "paper", "sampled", "digital"]
display(Markdown(markdown_table(header, rows, ["", ".2f", "", "", ""])))

# %% [markdown]
# **Reading.** In the *sampled* model the exact bound is 5–15 % *above* the Taylor
# bound, so (32) is conservative there; the verdicts match the paper for Fig. 3
# ($\eta = 0.75$ oscillatory, $0.2$ and $0.05$ stable), Fig. 8 and Fig. 12; for
# Fig. 11 the paper's $\eta = 0.8$ ("oscillatory") is beyond $\eta^* \approx 0.72$:
# the linear loop diverges (spectral radius 1.018 a sample, an e-fold every 0.28 s).
# Fig. 10's "chattering" at $b = 200$ is not a property of the linear loop (damping
# ratio $b/(2\sqrt{k_e m}) = 0.5$).
#
# In the *digital* model, the velocity feedback $b\dot x/m$ computed once a sample
# gives a pole near $1 - b\lambda/m$; Jury's condition at $z = -1$ reads
# $b\lambda/m < 2$ **for every $\eta$**.  Fig. 3 ($b\lambda/m = 3$) and Fig. 8 ($2.2$)
# are unstable for all $\eta$; Figs. 11–12 ($b\lambda/m = 2$) have a pole exactly on
# $z = -1$.  The paper's simulations therefore cannot have run the impedance law (41)
# itself at 200 Hz; their behaviour matches the sampled model.

# %% [markdown]
# ### Section VIII experiments (assumed stiffness)

# %%
experiments = {}  # (experiment, ke) -> (Taylor, eta* sampled, eta* digital, eta, verdicts)
for p in EXPERIMENT_POINTS.values():
    eta = p.etas[0]
    for ke in (1e4, 1e5, 1e6):
        experiments[(p.name, ke)] = (
            taylor_eta_bound(p.m, p.b, p.lam),
            float(exact_eta_bound(p.m, p.b, ke, p.lam)),
            float(exact_eta_bound(p.m, p.b, ke, p.lam, model="digital")),
            eta,
            stability_verdict(eta, p.m, p.b, ke, p.lam),
            stability_verdict(eta, p.m, p.b, ke, p.lam, model="digital"),
        )
rows = [(*key, *v) for key, v in experiments.items()]
header = ["experiment", "k_e (N/m)", "Taylor (32)", "η* sampled", "η* digital", "η", "sampled", "digital"]
display(Markdown(markdown_table(header, rows, ["", ".0e", ".4f", ".4f", ".4f", ".3f", "", ""])))
ke_crit = 2 * 1571.0 / 0.005
edge = [float(exact_eta_bound(50.0, 1571.0, f * ke_crit, 0.005, model="digital")) for f in (0.99, 1.01)]
print(f"digital model needs ke*lam < 2b: ke < {ke_crit:,.0f} N/m at 200 Hz")
print(f"eta* digital at 0.99 and 1.01 times that: {edge[0]:.4f}, {edge[1]:.4f}")

# %% [markdown]
# The experiments' rates $\eta = 0.001$ and $0.02$ are far inside every bound up to
# $10^5$ N/m ($\eta^* \ge 0.126$); what limits the 200 Hz digital loop is the
# stiffness: at $\eta \to 0$, $D(0) = 1 - \beta + \kappa/2$ must stay below 1, i.e.
# $k_e\lambda < 2b$, $k_e < 628\,400$ N/m.  A stiffer contact would make the loop
# ring at the Nyquist frequency regardless of $\eta$.  At the high-stiffness end the
# impedance itself is lightly damped ($b/(2\sqrt{k_e m}) = 0.11$ at $10^6$ N/m),
# hence "oscillatory"; the paper's 60 % contact overshoot corresponds to
# $\zeta \approx 0.16$, i.e. $k_e \approx 5\cdot10^5$ N/m if it came from this mode.

# %% [markdown]
# ## 2. Which controller period makes the paper's gains stable?
#
# Digital model with the controller period $T$ also the adaptation period
# ($\lambda = T$), stable for every stiffness of the schedule (11 samples).  With
# $\eta$ fixed, $T \to 0$ is unstable too (the integral gain $\eta/T$ of (17) grows),
# so the answer is an interval.  The sampled model with $\lambda = 5$ ms is also
# listed (its stable periods start at the value shown and extend beyond 100 ms).

# %%
periods = {}  # (design, eta) -> (digital: stable T from, to; sampled: T_min), in s
for p in list(DESIGN_POINTS.values()) + list(EXPERIMENT_POINTS.values()):
    kes = np.linspace(*p.ke, 11) if p.name.startswith("fig") else np.geomspace(*p.ke, 21)
    for eta in p.etas:
        ((lo, hi),) = stable_periods(eta, p.m, p.b, kes, model="digital").intervals
        smp = stable_periods(eta, p.m, p.b, kes, model="sampled")
        periods[(p.name, eta)] = (lo, hi, smp.intervals[0][0])
rows = [(*key, *(1e3 * t for t in v)) for key, v in periods.items()]
header = ["design", "η", "digital: stable from T (ms)", "to T (ms)", "sampled: T_min (ms)"]
display(Markdown(markdown_table(header, rows, ["", ".3f", ".4f", ".4f", ".4f"])))

# %% [markdown]
# For the simulations the binding limit is $T < 2m/b$: 3.33 ms (b = 600, Fig. 3),
# 4.55 ms (b = 440, Fig. 8), 5 ms exclusive (b = 400, Figs. 11–12): a 300 Hz digital
# controller runs Fig. 3's gains, 250 Hz those of Fig. 8 and anything above 200 Hz
# those of Figs. 11–12.  For the experiments over $10^4$–$10^6$ N/m it is
# $k_e T < 2b$ at the stiff end (3.1 ms, 2.3 ms).

# %% [markdown]
# ## 3. The chart $\eta^*(\beta, \kappa)$

# %%
beta = np.geomspace(0.02, 4.0, 200)
kappa = np.geomspace(1e-3, 4.0, 200)
charts = {mdl: stability_chart(beta, kappa, mdl) for mdl in ("sampled", "digital")}
stability_chart_figure(charts)
plt.show()

# %%
eta_bound_curves_figure(charts)
plt.show()

# %% [markdown]
# Both bounds approach the Taylor curve as $\beta, \kappa \to 0$ (fast sampling:
# $\eta^*/\eta_{\rm Taylor} - 1 \approx \kappa/2$ for "sampled", $O(\beta)$ for
# "digital"; white contours: ratio to the Taylor bound).  For the sampled model the
# Taylor bound is below $\eta^*$ over the whole chart — safe, and very conservative
# for stiff contacts ($\kappa \gg \beta^2$).  The digital model is below it on 60 %
# of the chart and collapses to 0 for $\beta \ge 2$ or $\kappa \ge 2\beta$, where
# the Taylor bound is simply wrong.

# %%
ratios = {mdl: ch.eta_star / ch.taylor[None, :] for mdl, ch in charts.items()}
rows = [(mdl, r.min(), r.max(), np.mean(r < 1)) for mdl, r in ratios.items()]
header = ["model", "η*/Taylor: min", "max", "share of the chart below Taylor"]
display(Markdown(markdown_table(header, rows, ["", ".3f", ".3f", ".3f"])))
ch_d = charts["digital"]
collapsed = (ch_d.beta[None, :] >= 2) | (ch_d.kappa[:, None] >= 2 * ch_d.beta[None, :])

# %% [markdown]
# ## 4. Root locus in $\eta$ of the z-domain poles, Fig. 3 parameters
#
# $1 + \eta L(z) = 0$ with $L(z) = N(z)/((z-1)D(z))$ from `loop_transfer`
# (python-control `root_locus_map`), $k_e = 40\,000$ N/m.

# %%
p = DESIGN_POINTS["fig3"]
ke3 = 40_000.0
root_locus_figure(p.m, p.b, ke3, p.lam, etas=(0.05, 0.2, 0.75))
plt.show()
eta3 = float(exact_eta_bound(p.m, p.b, ke3, p.lam))
rho3 = {mdl: spectral_radius(e, p.m, p.b, ke3, p.lam, mdl) for mdl, e in (("sampled", 0.75), ("digital", 0.0))}
print(f"sampled: eta* = {eta3:.3f}, rho at eta = 0.75 is {rho3['sampled']:.4f}")
print(f"digital: rho at eta = 0 is {rho3['digital']:.4f} (pole near 1 - b*lam/m = -2)")

# %% [markdown]
# In the sampled model the $\Omega$ pole leaves $z = 1$ inward ($z \approx 1 - \eta$),
# meets the slower impedance pole, and the pair crosses the unit circle at
# $\eta^* = 0.793$ ($k_e = 40\,000$); $\eta = 0.75$ sits just inside — hence the
# oscillation the paper saw.  In the digital model one pole starts at $z \approx -2.19$
# and stays outside.

# %% [markdown]
# ## 5. The quasi-polynomial (28) taken literally, Fig. 3 parameters
#
# All roots with $|{\rm Im}\, s| \le 10\cdot 2\pi/\lambda$, certified by the argument
# principle (count = roots found), in a strip proven to contain every root.

# %%
qps = {eta: quasipolynomial_roots(eta, p.m, p.b, ke3, p.lam) for eta in p.etas}
rows = [
    (
        eta, qp.count, qp.roots.size, qp.strip[0], qp.strip[1],
        np.sort_complex(qp.roots[np.abs(qp.roots.imag) < np.pi / p.lam]),
        qp.rightmost.real, qp.rightmost.imag / (2 * np.pi),
    )
    for eta, qp in qps.items()
]  # fmt: skip
header = ["η", "roots counted", "found", "strip: Re s from (1/s)", "to (1/s)",
          "low-frequency roots (1/s)", "rightmost Re s (1/s)", "its frequency (Hz)"]  # fmt: skip
display(Markdown(markdown_table(header, rows, [".2f", "d", "d", ".0f", ".0f", ".2f", ".4f", ".1f"])))

# %% [markdown]
# The chain of roots near $s = j2\pi n/\lambda$, against the first-order estimate
# `chain_root_estimate` ($k_e\eta(\omega^2 - \kappa)/\ldots$):

# %%
chain = {
    (eta, n): (
        qp.roots[np.argmin(np.abs(qp.roots - 2j * np.pi * n / p.lam))].real,
        complex(chain_root_estimate(n, eta, p.m, p.b, ke3, p.lam)).real,
    )
    for eta, qp in qps.items()
    for n in (1, 2, 5, 10)
}
rows = [(*key, *v) for key, v in chain.items()]
header = ["η", "n", "Re s of the root (1/s)", "estimate (1/s)"]
display(Markdown(markdown_table(header, rows, [".2f", "d", ".5f", ".5f"])))

# %% [markdown]
# The same for every design point and rate of the paper (simulations at the middle
# of their stiffness schedule, experiments at an assumed $k_e = 10^5$ N/m):

# %%
every = {}  # (design, eta, ke) -> roots of (28)
for q in list(DESIGN_POINTS.values()) + list(EXPERIMENT_POINTS.values()):
    kq = float(np.mean(q.ke)) if q.name.startswith("fig") else 1e5
    for eta in q.etas or (0.0,):
        every[(q.name, eta, kq)] = quasipolynomial_roots(eta, q.m, q.b, kq, q.lam)
rows = [(*key, r.rightmost.real, r.rightmost.imag, r.stable) for key, r in every.items()]
header = ["design", "η", "k_e (N/m)", "rightmost root of (28): Re s (1/s)", "Im s (1/s)", "(28) stable"]
display(Markdown(markdown_table(header, rows, ["", ".3f", ".0f", ".4f", ".2f", ""])))

# %%
qp = qps[0.2]
quasipolynomial_roots_figure(qp, title=r"roots of (28), Fig. 3, $\eta$ = 0.2")
plt.show()

# %% [markdown]
# The low-frequency roots are in the left half-plane, but for every $\eta > 0$ the
# chain near $s = j2\pi n/\lambda$ (200 Hz and its multiples) lies in the **right**
# half-plane, ${\rm Re}\, s_n \approx k_e\eta\lambda/(m(2\pi n)^2)$ (first order in
# $1/n^2$; $0.84$ s$^{-1}$ for $n = 1$, $\eta = 0.2$) and tends to the axis as
# $n \to \infty$: (28) read as a neutral delay equation is **unstable for every
# $\eta > 0$**, not only for $\eta$ above (32).  The final-value argument (33)
# needs all poles of $s\,\epsilon(s)$ in the open left half-plane, so it does not
# follow from (28); the series step (27) is itself valid only for
# ${\rm Re}\,s > 0$ ($|e^{-\lambda s}| < 1$).  The right-half-plane chain is an
# artefact of writing a sampled update as a continuous-time difference equation:
# the sampled model (section 4) has no such modes, and its $z = 1$ pole structure
# (the $\Omega$ integrator) gives zero steady-state force error on a flat wall
# whenever $\eta < \eta^*$.

# %% [markdown]
# ## 6. Conclusion: when is the Taylor bound safe, conservative or wrong?
#
# * **Continuous impedance, sampled adaptation ("sampled")**: the Taylor bound is
#   **safe**: below $\eta^*$ everywhere on the chart ($0.02 \le \beta \le 4$,
#   $10^{-3} \le \kappa \le 4$), 5–15 % below it at the paper's design points and
#   very conservative for stiff contacts; as $\lambda \to 0$ the two agree
#   ($\eta^*/\eta_{\rm Taylor} \approx 1 + \kappa/2$, $\kappa = k_e\lambda^2/m$).  But a bound is not a design value: running *at* the Taylor
#   bound (the paper's $\eta = 0.75$, $0.67$) leaves a barely damped pair
#   ($\zeta < 0.05$), and Fig. 11's $\eta = 0.8$ is unstable, not just oscillatory.
# * **Digital impedance at the controller rate ("digital")**: the Taylor bound is
#   **wrong** whenever $b\lambda/m \ge 2$ or $k_e\lambda \ge 2b$ — the loop is then
#   unstable for every $\eta$.  This is the case for Figs. 3, 8 and (marginally)
#   11–12 at 200 Hz; those gains need $T < 2m/b$ (3.33 ms for b = 600, 4.55 ms for
#   b = 440).  Below those limits (32) can still be optimistic: the exact digital
#   bound is below it on 60 % of the chart, e.g. $0.127 < 0.136$ for the Section VIII
#   gains at $k_e = 10^5$ N/m.
# * **(28) as a delay equation**: unstable for every $\eta > 0$; (32) and (33) cannot
#   rest on it.

# %% [markdown]
# ## All statements of this notebook, checked
# The notebook's one check; `tests/test_notebook_checks.py` (and `tests/test_stability.py`)
# check each statement on its own.

# %%
sim_fig = [k for k in periods if k[0].startswith("fig")]
statements = {
    "sampled: η* is 5–15 % above the Taylor bound at every simulated design point":
        all(0.05 < s / t - 1 < 0.15 for t, s, _ in bounds.values()),
    "sampled verdicts are the paper's, except Fig. 11's η = 0.8 (unstable) and Fig. 10":
        all(v[1] == v[0] for k, v in verdicts.items() if k[0] != "fig10_b200" and k != ("fig11_12", 0.8))
        and verdicts[("fig11_12", 0.8)][1] == "unstable",
    "digital at 200 Hz: η* = 0 and unstable for b = 600, 440, 400":
        all(bounds[n][2] == 0.0 for n in ("fig3", "fig8", "fig11_12"))
        and all(v[2] == "unstable" for k, v in verdicts.items() if k[0] != "fig10_b200"),
    "the experiments' η are far inside every bound up to 1e5 N/m (η* ≥ 0.126)":
        all(min(v[:3]) >= 0.126 and v[3] < 0.2 * min(v[:3]) for k, v in experiments.items() if k[1] <= 1e5),
    "digital: stable at η → 0 only for ke λ < 2b": edge[0] > 0 and edge[1] == 0.0,
    "digital: the simulations' largest stable period is 2m/b":
        all(abs(periods[k][1] - 2 * DESIGN_POINTS[k[0]].m / DESIGN_POINTS[k[0]].b) < 1e-9 for k in sim_fig),
    "chart: the Taylor bound is below the sampled η* everywhere": ratios["sampled"].min() >= 1.0 - 1e-9,
    "chart: the digital η* is below the Taylor bound on 60 % of the chart":
        abs(np.mean(ratios["digital"] < 1) - 0.60) < 0.005,
    "chart: the digital η* is 0 where β ≥ 2 or κ ≥ 2β": bool(np.all(ch_d.eta_star[collapsed] == 0.0)),
    "Fig. 3 at 40 000 N/m: η* = 0.793, η = 0.75 inside, digital outside at η = 0":
        round(eta3, 3) == 0.793 and rho3["sampled"] < 1 < rho3["digital"],
    "(28): every Fig. 3 root certified (residual < 1e-12), the rightmost in the right half-plane":
        all(q.count == q.roots.size and q.max_residual < 1e-12 and q.rightmost.real > 0 for q in qps.values()),
    "(28): the chain's n = 1 root at η = 0.2 has Re s = 0.84 1/s": round(chain[(0.2, 1)][0], 2) == 0.84,
    "(28) is unstable exactly when η > 0, at every point of the paper":
        all(r.count == r.roots.size and (r.rightmost.real > 0) == (k[1] > 0) for k, r in every.items()),
}
assert all(statements.values()), [k for k, v in statements.items() if not v]
print(f"all {len(statements)} statements reproduce as stated")
