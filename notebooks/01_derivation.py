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
# # 01 — The derivation of Eqs. (16)–(33), machine-checked
#
# Jung, Hsia & Bonitz (2004), Sections IV–V, derive the force-error dynamics of the
# adaptive impedance law (16)–(17), unroll its delay, take the Laplace transform,
# sum the delays into a quasi-polynomial, approximate it by a cubic and read the
# update-rate bound (32) off a Routh array.  `fti_analysis.derivation` redoes every
# step with sympy (substitution, differentiation, unrolling, Laplace transform,
# series, Routh array, `reduce_inequalities`, limits); nothing below is typed in.
# `fti_analysis.errata` transcribes the printed equations and lists where they differ.
#
# Symbols: $m, b$ target inertia and damping, $k_e$ environment stiffness, $\lambda$
# the sampling period, $\eta$ the update rate; $\epsilon = f_d - f_e$ the force error,
# $\mathcal{E} = f_d - \bar f_e$ its input, $\bar f_e = k_e\,\delta x_e$.

# %%
import sympy as sp
from IPython.display import Markdown, display

from fti_analysis import derivation as d
from fti_analysis import errata, routh
from fti_analysis.paper.figures import markdown_table
from fti_analysis.paper.parameters import DESIGN_POINTS

S = d.SYMBOLS
m, b, ke, lam, eta, s = (S[n] for n in ("m", "b", "ke", "lam", "eta", "s"))

# %% [markdown]
# ## Section IV: the adaptive impedance law
#
# (14) is the contact-space impedance with $e' = e + \delta x_e$; the adaptive law adds
# $b\,\Omega(t)$ (16), and $\Omega$ is updated once per sample (17).  The paper
# prints (17) divided by $h$; $b$ is meant (see the errata below).

# %%
d.eq16()

# %%
d.eq17()

# %% [markdown]
# ## (18): combining (16) and (17), with $f_e = k_e(x - x_e) = -k_e e$

# %%
d.eq18()

# %% [markdown]
# ## (19)–(21): the force error equation
#
# $x$ solved from $f_e = k_e(x - x_e)$ and differentiated (for a constant $k_e$):

# %%
d.eq19()

# %% [markdown]
# With a time-varying stiffness, as in the paper's own profiles (49)–(52), extra terms appear:

# %%
d.eq19(time_varying_ke=True).equation[1]

# %% [markdown]
# Substituting (19) into (18) (the paper says "into (19)"), with $e = x_e - x$ and
# $e' = e + \delta x_e$, and multiplying by $k_e$ gives (20); note the factor $k_e$ on
# $b\,\Omega(t-\lambda)$, which the printed (20) lacks:

# %%
d.eq20()

# %% [markdown]
# In $\epsilon = f_d - f_e$, (21):

# %%
d.eq21()

# %% [markdown]
# ## (22)–(24): the unrolled delay series
#
# Applying (17) (times $b$) $k-2$ times, explicitly for $k = 5$:

# %%
d.eq22(5)

# %% [markdown]
# and for symbolic $k$ (the closed form is proved by induction inside `eq22`: true for
# $k=2$, and its increase from $k$ to $k+1$ vanishes by (17)).  The last term is
# $\eta\,\epsilon(t-(k-1)\lambda)$; the paper prints $(k-2)$.

# %%
d.eq22()

# %% [markdown]
# (21) with (22) and the initial $\Omega(t-(k-1)\lambda) = 0$, (23), and in the input
# $\mathcal{E} = f_d - \bar f_e$, (24):

# %%
d.eq23()

# %%
d.eq24()

# %% [markdown]
# ## (25)–(28): Laplace transform and the infinite sum
#
# Zero initial conditions, $\mathcal{L}\{g^{(n)}(t-c)\} = s^n e^{-cs} G(s)$:

# %%
d.eq25()

# %%
d.eq26()

# %% [markdown]
# The delays form a geometric series of ratio $e^{-\lambda s}$; it converges exactly
# when $|e^{-\lambda s}| < 1$, i.e. $\operatorname{Re} s > 0$ (derived: with
# $s = \sigma + j\omega$, $|e^{-\lambda s}| = e^{-\lambda\sigma}$):

# %%
eq27 = d.eq27()
display(eq27)
eq27.conditions

# %%
d.eq28()

# %% [markdown]
# Cleared of its denominator, the characteristic quasi-polynomial (its zeros are the
# closed-loop poles; the exact bounds of `fti_analysis.stability` use it):

# %%
qp = d.quasi_polynomial()
qp

# %% [markdown]
# ## (29)–(32): Taylor cubic, Routh array, bound
#
# $e^{-\lambda s} \approx 1 - \lambda s$ in (28), times $\lambda s$:

# %%
d.eq29()

# %% [markdown]
# The Routh array (30) (`fti_analysis.routh.routh_array`) and its first-column
# conditions (31); the rows $s^3, s^2$ are positive since $m, b, \lambda > 0$:

# %%
d.eq30()

# %%
d.eq31()

# %% [markdown]
# `reduce_inequalities` on (31) gives the bound (32):

# %%
d.eq32()

# %% [markdown]
# ### The bound at the paper's design points
#
# The paper's numbers: 0.75 (b = 600), 0.6875 (b = 440), 0.667 (b = 400), with
# m = 1, λ = 0.005 s.  Also shown: $\lambda\omega$ at the imaginary roots of the cubic
# when $\eta$ sits at the bound, $\omega = \sqrt{k_e/(b\lambda + m)}$ (from the Routh
# auxiliary polynomial) — the Taylor step $e^{-\lambda s}\approx 1-\lambda s$ is only
# good for $|\lambda s| \ll 1$.

# %%
bound = sp.lambdify((m, b, lam), d.eta_bound_expr())
wc = d.taylor_crossing_frequency()
lam_wc = sp.lambdify((m, b, lam, ke), lam * wc)
display(sp.Eq(sp.Symbol(r"\omega_c"), wc))
rows = [
    (p.figure, p.b, bound(p.m, p.b, p.lam), p.etas or "-", [lam_wc(p.m, p.b, p.lam, k) for k in p.ke])
    for p in DESIGN_POINTS.values()
]
header = ["figure", "b (N s/m)", "bound (32): η <", "η used", "λω_c over the k_e range"]
display(Markdown(markdown_table(header, rows, ["", ".0f", ".4f", "g", ".3f"])))

# %% [markdown]
# The check: the derived bound gives the three values the paper prints
# (`tests/test_derivation.py` checks the same expression against
# `stability.taylor_eta_bound` at every design point).

# %%
printed = {"fig3": 0.75, "fig8": 0.6875, "fig11_12": 0.667}  # Secs. VII-B to VII-D
worst = max(abs(bound(p.m, p.b, p.lam) - printed[n]) for n, p in DESIGN_POINTS.items() if n in printed)
assert worst < 5e-4
print(f"(32) reproduces all {len(printed)} bounds the paper prints, to their printed digits")

# %% [markdown]
# ## (33)–(34): steady state for a step input
#
# With $\mathcal{E}(s) = 1/s$: the force error's final value $\lim s\,\epsilon(s)$ is 0;
# $\lim s(\epsilon(s) - \mathcal{E}(s)) = -1$ is what (33) prints.  The final-value
# theorem holds only if all zeros of the quasi-polynomial lie in $\operatorname{Re} s < 0$
# — under the Taylor approximation, the bound (32):

# %%
eq33 = d.eq33()
display(eq33)
eq33.conditions

# %% [markdown]
# ## The Routh routine on degenerate polynomials
#
# A zero in the first column is replaced by $\varepsilon$ (read as $\varepsilon\to0^+$),
# an all-zero row by the derivative of the auxiliary polynomial:

# %%
x = sp.Symbol("s")
display(routh.routh_array(x**4 + x**3 + 2 * x**2 + 2 * x + 1, x))
print(routh.routh_count(x**4 + x**3 + 2 * x**2 + 2 * x + 1, x))
display(routh.routh_array(x**5 + 2 * x**4 + 2 * x**3 + 4 * x**2 + x + 2, x))
print(routh.routh_count(x**5 + 2 * x**4 + 2 * x**3 + 4 * x**2 + x + 2, x))

# %% [markdown]
# ## Errata
#
# Every printed equation (17)–(33), transcribed from the paper, compared with its derivation:

# %%
checks = [(c.equation, c.status, c.detail) for c in errata.check_printed()]
display(Markdown(markdown_table(["Eq.", "printed form", "compared by"], checks)))

# %% [markdown]
# The errata (`tests/test_errata.py` checks each record and that every non-typo
# printed form really differs from its derivation):

# %%
records = errata.errata()
display(Markdown(errata.errata_markdown()))

# %% [markdown]
# Printed and derived forms side by side:

# %%
for rec in records:
    display(rec)
