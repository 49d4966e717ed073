"""The README is the front door, the guide (docs/guide/*.md) its long form: their Python
examples run, and the numbers they quote are current."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
GUIDE_PAGES = (
    "findings", "theory", "design", "laws", "identify", "export", "robots", "sweeps", "explorer",
    "paper", "claims", "library", "choices", "layout",
)  # fmt: skip
GUIDE = {
    name: (ROOT / "docs" / "guide" / f"{name}.md").read_text(encoding="utf-8")
    for name in GUIDE_PAGES
}
DOCS = "\n\n".join([README, *GUIDE.values()])  # the README and the whole guide
LANDING = (ROOT / "docs" / "index.md").read_text(encoding="utf-8")  # the site's front page
SOURCES = {"README.md": README, "docs/index.md": LANDING,
           **{f"docs/guide/{n}.md": g for n, g in GUIDE.items()}}  # fmt: skip
BLOCKS = [
    (name, block)
    for name, text in SOURCES.items()
    for block in re.findall(r"```python\n(.*?)```", text, flags=re.S)
]


def _page(name: str) -> str:
    """One guide page, whitespace folded to single spaces."""
    return " ".join(GUIDE[name].split())


def test_readme_has_python_examples():
    assert sum(name == "README.md" for name, _ in BLOCKS) >= 4 and len(BLOCKS) >= 10


def test_the_guide_has_every_page_and_the_readme_links_each():
    on_disk = {p.stem for p in (ROOT / "docs" / "guide").glob("*.md")} - {"index"}
    assert on_disk == set(GUIDE_PAGES)
    for name in GUIDE_PAGES:
        assert f"](docs/guide/{name}.md)" in README, name


def test_readme_reads_as_a_user_guide_in_order():
    # what it is for, set-up, quick starts, design your own loop, glossary, gallery, docs
    order = [
        "## Set up and run",
        "## Quick start",
        "### Explore",
        "### Call the bounds and the design",
        "### Trust: the tests and the claims",
        "## Design your own loop",
        "## Glossary",
        "## Figures and the paper's claims",
        "## Documentation",
        "## Choices made where the paper is silent",
    ]
    at = [README.index(h) for h in order]
    assert at == sorted(at)
    assert len(README.splitlines()) < 450  # the long results live in docs/guide


def test_readme_glossary_names_units_and_which_m_and_period():
    rows = {r[0]: r for r in _table_after("## Glossary")}
    for symbol, unit in (("m", "kg"), ("b", "N s/m"), ("k_e", "N/m"), ("η", "dimensionless"),
                         ("T", "s"), ("λ", "s"), ("Ω", "m/s"), ("f_d, f_e", "N")):  # fmt: skip
        assert rows[symbol][2] == unit, (symbol, rows[symbol])
    assert "not the robot's mass" in rows["m"][3]
    assert "controller period" in rows["T"][3] and "adaptation period" in rows["λ"][3]


def _readme_command(start: str) -> list[str]:
    """The arguments of the README's inline shell command that starts with ``start``."""
    m = re.search(r"`fti-analysis (" + re.escape(start) + r"[^`]*)`", README)
    assert m, start
    return m[1].split()


def test_readme_shell_commands_print_the_numbers_it_quotes(capsys):
    from fti_analysis.cli import main

    # the quick start's bounds command: the exact eta* of the block above it (0.0395)
    assert main(_readme_command("bounds --m 50 --b 1571")) == 0
    out = capsys.readouterr().out
    assert "eta* = 0.0395" in out and "# 0.0395: exact at k_e = 1e5 N/m" in README
    # "design your own loop": the shell form of the ForceLoop.design block
    assert main(_readme_command("design --m 50 --b 3142")) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "exact eta* over the range 0.1364" in out and "Taylor bound (32) 0.2391" in out
    assert "recommended eta 0.007841" in out and "worst damping 0.429 (required 0.2: met)" in out
    assert "round(eta_star, 4) == 0.1364" in README and "round(design.eta, 4) == 0.0078" in README
    # the command-line block's comment on the m = 5 loop at 500 Hz
    argv = "bounds --m 5 --b 800 --lam 0.002 --ke 2e5".split()
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "eta < 0.2424" in out and "eta* = 0.2288" in out and "NOT safe" in out
    assert "# Taylor 0.2424 beside the exact 0.2288 at 500 Hz: a warning" in README


def _readme_block_command(start: str) -> list[str]:
    """The arguments of the README's shell-block command line that starts with ``start``
    (continuation lines joined, comments dropped)."""
    lines = README.splitlines()
    i = next(n for n, ln in enumerate(lines) if ln.startswith(f"fti-analysis {start}"))
    words = []
    while True:
        text = lines[i].split("#")[0].strip()
        words += text.removesuffix("\\").split()
        if not text.endswith("\\"):
            return words[1:]
        i += 1


def test_readme_approach_commands_print_the_numbers_it_quotes(capsys):
    """The design section's approach paragraph and the command line block's bounds --eta:
    each number at the digits quoted, from the commands and the library."""
    from fti_analysis.cli import _one_blas_thread, main
    from fti_analysis.design import ForceLoop, Sensor

    flat = " ".join(README.split())
    argv = _readme_command("design --m 200 --b 6000")
    assert argv[argv.index("--approach-speed") + 1] == "0.04" and "at 40 mm/s:" in flat
    assert main([*argv, "--json"]) == 1  # infeasible
    import json

    got = json.loads(capsys.readouterr().out)
    slower, larger_b, rate, sensor = got["remedies"]
    assert got["reason"].startswith("no eta keeps contact at an approach speed of 40 mm/s")
    assert slower["value"] == got["approach_speed_limit"]
    assert rate["value"] is None and sensor["value"] is None
    loop = ForceLoop(200.0, 6000.0, 0.002, sensor=Sensor(31.25, 1))
    with _one_blas_thread():
        plain = loop.design(2e5, 2e5)
        own = loop.approach_speed_limit(plain.eta, 2e5, 2e5)
    assert (
        f"(the best keeps it up to {1e3 * got['approach_speed_limit']:.0f} mm/s, the damping's "
        f"own recommendation only up to {1e3 * own:.2g} mm/s)" in flat
    )
    assert own < got["approach_speed_limit"] < 0.04
    b_quoted = f"{larger_b['value']:.2g}".replace("e+0", "e")
    assert f"a larger b (b ≥ {b_quoted} N s/m)" in flat
    assert (
        f"no rate up to {rate['search'][1] / 1e3:g} kHz or sensor up to {sensor['search'][1]:g} "
        "Hz does" in flat
    )
    # the command line block: the approach speed limit at eta = 0.00337
    argv = _readme_block_command("bounds --m 200")
    assert main(argv) == 0
    out = capsys.readouterr().out
    with _one_blas_thread():
        limit = loop.approach_speed_limit(float(argv[argv.index("--eta") + 1]), 2e5, 2e5)
    assert f"approach speed limit: {1e3 * limit:.3g} mm/s" in out
    assert f"# eta: {1e3 * limit:.3g} mm/s (faster, the tool bounces off the wall)" in README


def test_readme_claims_summary_is_the_committed_claims():
    from fti_analysis.paper.claims import claims_summary, read_claims

    committed = read_claims(ROOT / "figures" / "claims.json")
    assert _section("claims-summary") == claims_summary(committed)


def test_readme_gallery_is_generated():
    from fti_analysis.paper.figures import gallery_markdown

    assert _section("gallery") == gallery_markdown("figures")


@pytest.mark.parametrize("index", range(len(BLOCKS)), ids=lambda i: f"{BLOCKS[i][0]}-{i}")
def test_readme_python_example_runs(index, tmp_path, monkeypatch):
    from fti_analysis.cli import _one_blas_thread

    monkeypatch.chdir(tmp_path)  # a block that writes a file (a sweep's store) writes it here
    name, block = BLOCKS[index]
    # on one BLAS thread, as the command line runs the approach (the same numbers; the
    # contact transition's thousands of small matrix exponentials run several times faster)
    with _one_blas_thread():
        exec(compile(block, f"{name} python block {index}", "exec"), {})


def test_readme_quoted_numbers_match_the_library():
    from fti_analysis import closed_loop as cl
    from fti_analysis.paper.scenarios import run
    from fti_analysis.stability import exact_eta_bound, taylor_eta_bound

    assert "# 0.75, the bound (32)" in README and "# 0.0395: exact at k_e = 1e5 N/m" in README
    assert round(taylor_eta_bound(m=1.0, b=600.0, lam=0.005), 4) == 0.75
    assert "# 0.7931, no Taylor step" in README
    assert round(exact_eta_bound(1.0, 600.0, 40_000.0, 0.005), 4) == 0.7931
    assert exact_eta_bound(1.0, 600.0, 40_000.0, 0.005, model="digital") == 0.0
    assert "exact η* of the robot loop: 0.782" in GUIDE["paper"]
    op = cl.operating_point("fig8", T=0.001)
    assert round(cl.closed_loop_eta_bound(cl.linearize(op)), 3) == 0.782
    assert "# ≈ 0.15 N" in GUIDE["paper"]
    assert abs(run("fig8").metrics["mean_err_flank1"] - 0.15) < 0.01


def _section(marker: str) -> str:
    start, end = f"<!-- {marker}:start -->\n", f"\n<!-- {marker}:end -->"
    return DOCS[DOCS.index(start) + len(start) : DOCS.index(end)]


def test_readme_errata_table_is_generated_from_errata():
    from fti_analysis.errata import errata, errata_markdown

    section = _section("errata")
    assert section == errata_markdown()
    assert section.count("\n| (") == len(errata())  # one row per erratum


def test_readme_seed_table_is_generated_from_the_committed_seeds():
    from fti_analysis.paper.experiments import read_sensitivity, seeds_markdown

    assert _section("seeds") == seeds_markdown(read_sensitivity(ROOT / "figures" / "seeds.csv"))


def test_readme_experiment_numbers_are_the_committed_results():
    # every number quoted in the prose of the Sec. VIII section, at the digits quoted,
    # from the committed sweep, seeds and claims (which the tests check against fresh runs)
    import math

    from fti_analysis.paper.claims import read_claims
    from fti_analysis.paper.experiments import EXPERIMENTS, read_sensitivity
    from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT

    rows = read_sensitivity(ROOT / "figures" / "sensitivity.csv")
    seeds = read_sensitivity(ROOT / "figures" / "seeds.csv")
    claims = read_claims(ROOT / "figures" / "claims.json")

    def row(name, field, value):
        (r,) = [
            r for r in rows if (r["experiment"], r["field"], r["value"]) == (name, field, value)
        ]
        return r

    m, b = IMPEDANCE_EXPERIMENT.m[2], IMPEDANCE_EXPERIMENT.b[2]
    zeta = {n: b / (2 * math.sqrt(m * e.surface.ke)) for n, e in EXPERIMENTS.items()}
    (hold,) = [c for c in claims if c.figure == "Fig. 17 (sim.)" and "settles" in c.claim]
    frictionless = row("exp_curved", "friction", 0.0)
    quoted = {
        f"has damping ratio {zeta['exp_flat']:.2f}:": True,
        f"the mode is over-damped ({zeta['exp_curved']:.2f})": True,
        f"({row('exp_flat', 't_approach', 0.75)['overshoot_pct']:.0f} % at 0.75 s, "
        f"{row('exp_flat', 't_approach', 6.0)['overshoot_pct']:.0f} % at 6 s)": True,
        f"(× 0.3 … × 3: {row('exp_flat', 'ke', 0.3)['overshoot_pct']:.0f} % … "
        f"{row('exp_flat', 'ke', 3.0)['overshoot_pct']:.0f} %)": True,
        f"the {row('exp_curved', 'nominal', None)['overshoot_pct']:.0f} % overshoot": True,
        f"({row('exp_curved', 'eta', 0.0)['overshoot_pct']:.0f} % without adaptation)": True,
        f"holds the arm {hold.values['hold_error']:.1f} N short of f_d": True,
        f"without friction it settles in {frictionless['settling_time']:.2f} s": bool(
            frictionless["settled"]
        ),
        f"reaches {row('exp_curved', 'eta', 0.0)['band_motion_pct']:.0f} %": True,
        f"dips it by up to "
        f"{max(r['band_motion_pct'] for r in seeds if r['experiment'] == 'exp_flat'):.0f} %": True,
        f"{len(rows)}-run sweep": True,
        f"over {len(seeds) // 2} noise seeds": True,
    }  # fmt: skip
    for text, holds in quoted.items():
        assert holds and text in _page("paper"), text


def test_readme_front_page_numbers_are_computed():
    # the summary bullets at the top of the README, each from the library or the
    # committed claims (which the claims tests check against fresh runs)
    import numpy as np

    from fti_analysis import closed_loop as cl
    from fti_analysis.errata import errata
    from fti_analysis.paper.claims import read_claims
    from fti_analysis.paper.experiments import read_sensitivity
    from fti_analysis.paper.parameters import DESIGN_POINTS
    from fti_analysis.stability import exact_eta_bound, taylor_eta_bound

    text = _page("findings")
    assert f"with {len(errata())} printed slips" in text
    margins = []
    for key in ("fig3", "fig8", "fig10_b200", "fig11_12"):
        p = DESIGN_POINTS[key]
        kes = np.linspace(min(p.ke), max(p.ke), 11)
        star = min(float(exact_eta_bound(p.m, p.b, ke, p.lam)) for ke in kes)
        margins.append(100.0 * (star / taylor_eta_bound(p.m, p.b, p.lam) - 1.0))
    assert f"is safe, {min(margins):.0f}–{max(margins):.0f} % conservative" in text
    lin = cl.linearize(cl.operating_point("fig8", T=0.005, ke=80_000.0))
    taylor8 = taylor_eta_bound(1.0, 440.0, 0.005)
    assert f"the true bound ({cl.closed_loop_eta_bound(lin):.2f}) is below" in text
    assert f"below the Taylor bound ({taylor8:.4f})" in text
    claims = read_claims(ROOT / "figures" / "claims.json")
    sec7 = [c for c in claims if "(sim.)" not in c.figure]
    n_ok = sum(c.passed for c in sec7)
    assert f"{n_ok} of the {len(sec7)} simulation claims of Figs. 2–13 reproduce" in text
    n_seeds = len(read_sensitivity(ROOT / "figures" / "seeds.csv")) // 2
    assert f"decided on {n_seeds} sensor-noise seeds" in text


def _table_after(heading: str) -> list[list[str]]:
    """Cells of the first markdown table after the line starting with ``heading``."""
    lines = DOCS[DOCS.index(heading) :].splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("|"))
    rows = []
    for ln in lines[start + 2 :]:
        if not ln.startswith("|"):
            break
        rows.append([c.strip() for c in ln.strip("|").split("|")])
    return rows


def test_readme_stability_table_is_computed():
    import numpy as np

    from fti_analysis.paper.parameters import DESIGN_POINTS
    from fti_analysis.stability import exact_eta_bound, stability_verdict, taylor_eta_bound

    short = {"stable": "st", "oscillatory": "osc", "unstable": "unst"}
    rows = _table_after("What it shows (notebook `notebooks/02_exact_stability.ipynb`)")
    assert len(rows) == len(DESIGN_POINTS)
    for cells, p in zip(rows, DESIGN_POINTS.values(), strict=True):
        assert cells[0] == p.figure.replace("Figs. 10-13", "Figs. 11–12")
        kes = np.linspace(*p.ke, 11)
        assert cells[1] == f"{p.b:.0f}"
        assert cells[2] == f"{taylor_eta_bound(p.m, p.b, p.lam):.4f}"
        assert cells[3] == f"{float(np.min(exact_eta_bound(p.m, p.b, kes, p.lam))):.4f}"
        ed = float(np.min(exact_eta_bound(p.m, p.b, kes, p.lam, model="digital")))
        assert cells[4] in ((f"{ed:.4f}",) if ed > 0 else ("0", "0 (marginal)"))
        for eta in p.etas:
            vs = short[stability_verdict(eta, p.m, p.b, kes, p.lam)]
            vd = short[stability_verdict(eta, p.m, p.b, kes, p.lam, model="digital")]
            assert f"{eta:g} " in cells[5]
            entry = cells[5].split(f"{eta:g} ", 1)[1].split(";")[0].replace("*", "")
            assert entry.split("/")[1:] == [vs, vd], (p.name, eta, entry)


def test_readme_robot_loop_table_is_computed():
    from fti_analysis import closed_loop as cl
    from fti_analysis.paper.parameters import DESIGN_POINTS
    from fti_analysis.stability import exact_eta_bound, taylor_eta_bound

    rows = _table_after("(notebook `notebooks/05_puma_closed_loop.ipynb`):")
    points = {"Fig. 3": "fig3", "Fig. 8": "fig8_crack", "Fig. 12": "fig12_eta0.2"}
    design = {"Fig. 3": "fig3", "Fig. 8": "fig8", "Fig. 12": "fig11_12"}
    assert [r[0] for r in rows] == list(points)
    for cells in rows:
        p = DESIGN_POINTS[design[cells[0]]]
        sc = {"Fig. 3": "fig3_eta0.2", "Fig. 8": "fig8", "Fig. 12": "fig12_eta0.2"}[cells[0]]
        assert cells[1] == f"{p.b:.0f}"
        assert cells[2] == " / ".join(f"{ke / 1e3:.0f}k" for ke in p.ke)
        for col, T in ((3, 0.005), (4, 0.001), (5, 0.0001)):
            stars = [
                cl.closed_loop_eta_bound(cl.linearize(cl.operating_point(sc, T=T, ke=ke)))
                for ke in p.ke
            ]
            assert cells[col].replace("*", "") == " / ".join(f"{s:.3f}" for s in stars), (
                cells[0], T)  # fmt: skip
        taylor = taylor_eta_bound(p.m, p.b, p.lam)
        assert cells[6] in (f"{taylor:.3f}", f"{taylor:.4f}")
        sampled = [float(exact_eta_bound(p.m, p.b, ke, p.lam)) for ke in p.ke]
        assert cells[7] == " / ".join(f"{s:.3f}" for s in sampled)


def test_readme_robot_loop_prose_numbers_are_computed():
    import numpy as np

    from fti_analysis import closed_loop as cl
    from fti_analysis.paper.parameters import DESIGN_POINTS
    from fti_analysis.stability import exact_eta_bound, taylor_eta_bound

    text = " ".join(DOCS.split())
    op8 = cl.operating_point("fig8", T=0.001)
    ev = cl.tdc_eigenvalues(op8.q)
    assert ", ".join(f"{e:.3f}" for e in np.sort(ev.eigenvalues)) + " for the" in text
    assert f"0 < s < {ev.stable_scales[1]:.2f}" in text
    under = cl.closed_loop_eta_bound(cl.linearize(cl.operating_point("fig8", b=100.0)))
    assert f"η* = {under:.3f} below its Taylor bound {taylor_eta_bound(1, 100, 0.005):.3f}" in text
    # robot vs 1-D sampled at 10 kHz (within 1 %) and 1 kHz (4-7 % higher)
    pts = {"fig3_eta0.2": "fig3", "fig8": "fig8", "fig12_eta0.2": "fig11_12"}
    d10, d1 = [], []
    for sc, key in pts.items():
        p = DESIGN_POINTS[key]
        for ke in p.ke:
            one_d = float(exact_eta_bound(p.m, p.b, ke, p.lam))
            for T, out in ((0.0001, d10), (0.001, d1)):
                lin = cl.linearize(cl.operating_point(sc, T=T, ke=ke))
                out.append(100.0 * (cl.closed_loop_eta_bound(lin) / one_d - 1.0))
    assert max(abs(v) for v in d10) < 1.0 and "(within 1 %)" in text
    assert f"η* is {min(d1):.0f}–{max(d1):.0f} % higher" in text


def test_readme_simulation_numbers_are_computed():
    import numpy as np

    from fti_analysis.paper.claims import CLAIM_RUNS, evaluate_claims, read_claims
    from fti_analysis.paper.scenarios import run, scenario

    text = " ".join(DOCS.split())
    # RK4 substeps: the largest change of the force over the crack scenario, 1 -> 4 substeps
    dfe = np.max(np.abs(run("fig8").f_press - run("fig8", n_sub=4).f_press))
    assert f"1 → 4 substeps changes the force by ≤ {np.ceil(dfe * 100) / 100:.2f} N" in text
    b = scenario("fig3_eta0.2").gains.b[0]
    assert f"the discrete pole 1 − bT/m = {1 - b * 0.005:g} for b = {b:g}".replace("-", "−") in text
    slow = run("fig3_eta0.2", T=0.005, model="exact")
    assert slow.diverged and f"that run diverges at {slow.t_diverged:.3f} s" in text
    sec7 = [c for c in read_claims(ROOT / "figures" / "claims.json") if "(sim.)" not in c.figure]
    from fti_analysis.paper.runs import results_for

    at200 = evaluate_claims(results_for(CLAIM_RUNS, T=0.005), experiments=False)
    n1, n200 = sum(c.passed for c in sec7), sum(c.passed for c in at200)
    assert (
        f"{n1} of the {len(sec7)} claims reproduce at 1 kHz, {n200} of {len(at200)} at 200 Hz"
        in (text)
    )


def _design_section() -> str:
    return GUIDE["design"]


def test_guide_bound_accuracy_is_what_the_package_states_and_the_tests_check():
    """The design guide's accuracy sentence: the package's ACCURACY, the domain and the
    tolerance below it that tests/test_bound_accuracy.py asserts, and its loop counts."""
    import ast

    from fti_analysis.design import ACCURACY

    flat = " ".join(GUIDE["design"].split())
    assert "accurate to 1e-9 relative" in flat and ACCURACY == 1e-9
    src = (ROOT / "tests" / "test_bound_accuracy.py").read_text(encoding="utf-8")
    tree = ast.parse(src)
    assigned = {
        t.id: node.value
        for node in tree.body
        if isinstance(node, ast.Assign)
        for t in node.targets
        if isinstance(t, ast.Name)
    }
    loops = assigned["LOOPS"]  # _random_loops(200, seed=...)
    assert ast.literal_eval(loops.args[0]) == 200 and "on 200 random loops" in flat
    assert "κ = k_e λ²/m is at least 1e-5" in flat and "log_kappa=(-5.0, 0.0)" in src
    assert "to 1e-14/κ below it" in flat and "max(ACCURACY, 1e-14 / kappa)" in src
    assert "confirmed in 30-digit mpmath" in flat and "_DPS = 30" in src
    assert "one to three ticks of delay" in flat and "rng.integers(1, 4)) if tdc_delay" in src


def test_readme_design_numbers_are_computed():
    """Every number of the design section and of its front-page bullet, at the digits quoted."""
    import numpy as np

    from fti_analysis.design import ForceLoop, Sensor, eta_chart

    text = _design_section()
    front = GUIDE["findings"]
    jr3 = Sensor(31.25, 1)
    loops = {
        ("ideal", "literal"): ForceLoop(50.0, 1571.0, 0.005),
        ("ideal", "immediate"): ForceLoop(50.0, 1571.0, 0.005, update="immediate"),
        ("JR3-like", "literal"): ForceLoop(50.0, 1571.0, 0.005, sensor=jr3),
        ("JR3-like", "immediate"): ForceLoop(50.0, 1571.0, 0.005, update="immediate", sensor=jr3),
    }
    for (sensor, upd), loop in loops.items():
        e = loop.eta_bound(np.array([1e4, 1e5]))
        zero = loop.eta_bound_over(1e4, 1e6)
        assert zero[0] == 0.0
        row = (
            f"| {sensor} | 200 Hz, {upd} | {e[0]:.4f} | {e[1]:.4f} | {loop.taylor_bound():.4f} "
            f"| {zero[1] / 1e5:.3f}e5 N/m |"
        )
        assert row in text, row
    real = loops[("JR3-like", "literal")]
    ideal = loops[("ideal", "literal")]
    assert f"# {real.taylor_bound():.4f}: the bound (32)" in text
    assert f"# {real.eta_bound(1e5):.4f}: exact" in text
    assert f"# {ideal.eta_bound(1e5):.4f} with an ideal sensor" in text
    eta0, ke0 = real.eta_bound_over(1e4, 1e6)
    assert (
        f"# ({eta0:.1f}, {ke0 / 1e5:.3f}e5): unstable for every eta from {ke0 / 1e3:.1f} kN/m"
        in text
    )
    assert f"# {real.ke_limit(0.02) / 1e5:.3f}e5 N/m: where the curved sheet's eta" in text
    assert (
        "loop the Sec. VIII loop at 200 Hz is unstable for every η above "
        f"{ke0 / 1e5:.3f}e5 N/m, and at 1e5 N/m its η* is {real.eta_bound(1e5):.4f} "
        f"where the Taylor bound says {real.taylor_bound():.4f}"
    ) in " ".join(front.split())
    # filter and delay costs
    cost = {
        name: round(
            100
            * (1 - ForceLoop(50.0, 1571.0, 0.005, sensor=s).eta_bound(1e5) / ideal.eta_bound(1e5))
        )
        for name, s in (("filter", Sensor(31.25)), ("delay", Sensor(None, 1)), ("both", jr3))
    }
    flat = " ".join(text.split())
    assert (
        f"the filter alone costs {cost['filter']} % of η*, the delay alone {cost['delay']} %, "
        f"both together {cost['both']} %"
    ) in flat
    beta, kappa = np.geomspace(0.02, 2.5, 64), np.geomspace(1e-3, 3.0, 64)
    share = {
        n: round(100 * float(np.mean(c.taylor[None, :] > c.eta_star)))
        for n, c in (
            ("jr3", eta_chart(beta, kappa, lam=0.005, sensor=jr3)),
            ("ideal", eta_chart(beta, kappa, lam=0.005)),
        )
    }
    assert share["jr3"] == 100 and f"({share['ideal']} % of it with an ideal one)" in flat
    l5 = ForceLoop(5.0, 800.0, 0.002)
    assert (
        f"Taylor says {l5.taylor_bound():.4f} and the exact bound is {l5.eta_bound(2e5):.4f}"
        in flat
    )
    assert f"η = 0.02 (curved sheet) is stable up to {real.ke_limit(0.02) / 1e5:.3f}e5 N/m" in flat
    assert f"η = 0.001 (flat) up to {real.ke_limit(0.001) / 1e5:.3f}e5 N/m" in flat
    assert f"Above {ke0 / 1e5:.3f}e5 N/m no η helps" in flat
    imm = loops[("ideal", "immediate")].eta_bound(1e5) > ideal.eta_bound(1e5)
    imm_jr3 = loops[("JR3-like", "immediate")].eta_bound(1e5) < real.eta_bound(1e5)
    assert imm and imm_jr3 and "raises η* with an ideal sensor but lowers it slightly" in flat
    from fti_analysis.paper.experiments import force_axis_inertia

    mr, mhat = force_axis_inertia("exp_flat")
    tdc = ForceLoop(50.0, 1571.0, 0.005, sensor=jr3, inner="tdc", robot_mass=mr, model_mass=mhat)
    eta_tdc = tdc.eta_bound_over(1e4, 1e6)
    # the worst stiffness comes out of a numerical search: compared with a tolerance, and
    # the bound there against the soft end's own bound
    assert abs(eta_tdc[1] / 1e4 - 1.0) < 1e-6 and 0.02 < eta_tdc[0]
    assert abs(eta_tdc[0] / tdc.eta_bound(1e4) - 1.0) < 1e-9
    assert (
        f"(`experiments.force_axis_inertia`: {mr:.2f} kg, the controller's model "
        f"{mhat:.2f} kg without the 1 kg tool) gives η* = {tdc.eta_bound(3e5):.4f} at "
        f"3e5 N/m and {eta_tdc[0]:.4f} over the whole 1e4–1e6 N/m, worst at the soft end"
    ) in flat
    assert (
        "with the time-delay inner loop (42) the simulations run, η* is "
        f"{eta_tdc[0]:.4f} over the whole assumed 1e4–1e6 N/m"
    ) in " ".join(front.split())
    d1, d2 = real.design(1e4, 1e5), ForceLoop(50.0, 3142.0, 0.005, sensor=jr3).design(1e4, 1e5)
    assert not d1.feasible and d1.eta is None and int(np.argmax(d1.zeta_grid)) == 0
    assert f"the best worst case is {d1.zeta_best:.3f}, at the smallest η scanned" in flat
    rb, rr, rc = d1.remedies
    assert f"# '{rb.describe()}': what would make it feasible" in text
    assert f"(with b = 1571 here: b ≥ {rb.rounded:.4g} N s/m, see" in " ".join(README.split())
    tau = jr3.tau  # the continuous-time loop m s^2 + b s + ke/(tau s + 1) at 1e5 N/m
    s = np.roots([50.0 * tau, 50.0 + 1571.0 * tau, 1571.0, 1e5])
    zeta_ct = float(np.min(-s.real / np.abs(s)))
    # a fast enough rate approaches the continuous loop, damped above the default zeta_min
    # (0.2) but below 0.3, where no rate does
    assert d1.zeta_min == 0.2 < zeta_ct < 0.3
    assert rr.value is not None and rc.value is None and rb.tol == rr.tol == 1e-3
    zmin = f"{d1.zeta_min:g}"
    b_03, rate_03, cut_03 = real.design(1e4, 1e5, 0.3).remedies  # notebook 08's requirement
    assert rate_03.value is None and rate_03.search == (200.0, 100 * 200.0)
    assert cut_03.value is None and b_03.value is not None
    assert (
        f"its smallest value to {100 * rb.tol:g} %: b ≥ {rb.rounded:.4g} N s/m; a rate "
        f"1/T ≥ {rr.rounded:.4g} Hz (T and λ together, the tick of delay kept: in continuous "
        f"time the loop with the filter is damped {zeta_ct:.3f} at 1e5 N/m, above {zmin}; with "
        f"`zeta_min=0.3`, as notebook 08 asks, only b ≥ {b_03.rounded:.4g} N s/m does, no rate "
        f"up to {rate_03.search[1] / 1e3:g} kHz) and no cut-off up to {rc.search[1] / 1e3:g} kHz"
    ) in flat
    assert "designs = {bz: ForceLoop(m, bz, lam, sensor=jr3).design(1e4, 1e5, zeta_min=0.3)" in (
        ROOT / "notebooks" / "08_design.py"
    ).read_text(encoding="utf-8")
    assert f"damping ≥ {zmin} (the default `zeta_min`, `stability.ZETA_OSCILLATORY`;" in flat
    assert rb.search[0] == 1571.0 and rr.search[0] == 200.0 and rr.search[1] <= 100 * 200.0
    assert rc.search == (31.25, 1000 * 31.25)
    assert "(to 1000× for b and the cut-off, 100× for the rate)" in flat
    at = rb.loop.design(1e4, 1e5)
    assert at.feasible and at.eta < 2 * at.eta_star / 200  # only the smallest eta keep it
    assert (
        d2.zeta_met
        and (
            f"η* = {d2.eta_star:.4f}, the recommended η = {d2.eta:.4f} keeps damping {d2.zeta:.3f}"
        )
        in flat
    )


def test_guide_contact_transition_numbers_are_computed():
    """The design guide's section on the contact transition: its prose numbers from the
    library (its Python blocks run in test_readme_python_example_runs), its constants the
    ones the code uses."""
    import inspect
    import re

    from fti_analysis.cli import _one_blas_thread
    from fti_analysis.design import ForceLoop, Sensor, _approach, _report

    text = _design_section()
    section = " ".join(text[text.index("## The contact transition") :].split())
    loop = ForceLoop(200.0, 6000.0, 0.002, sensor=Sensor(31.25, 1))
    with _one_blas_thread():
        sprung = loop.approach_response(0.00337, 2e5, speed=0.04, return_speed=0.018)
        plain = loop.design(2e5, 2e5)
        own = loop.approach_speed_limit(plain.eta, 2e5, 2e5)
        d = loop.design(2e5, 2e5, approach_speed=0.04)
        ok = loop.design(2e5, 2e5, approach_speed=0.01)
    # the bounce: the return speed as a spring K_n pulling toward a reference 5 mm beyond
    k_n = (0.018 * loop.b - 20.0) / 0.005
    c = sprung.cycle
    assert (
        f"a return at 18 mm/s (a free-space spring of {k_n:,.0f} N/m toward a reference 5 mm "
        f"beyond the wall) ends in a stable bounce, one loss every {c.periods} periods "
        f"({c.period:.2f} s), at an η whose contact equilibrium is stable"
    ).replace(",", " ", 1) in section
    assert c.stable and c.contact_losses == 1 and c.equilibrium_stable
    # the design at 40 and 10 mm/s
    eta_best = float(re.search(r"\(eta = ([0-9.e-]+),", d.reason)[1])
    assert (
        f"The slower approach's {1e3 * d.remedies[0].value:.0f} mm/s is reached at "
        f"η = {eta_best:.2g}, far below the damping's recommendation ({plain.eta:.2g}, whose "
        f"limit is {1e3 * own:.2g} mm/s): a slow adaptation; at 10 mm/s the design keeps "
        f"η = {ok.eta:.2g}."
    ) in section
    assert eta_best < plain.eta / 10
    # the constants the prose names
    assert "bracketed from f_d/b by factors of 4" in section and _approach.BRACKET_FACTOR == 4.0
    assert _approach.SCAN_RATIO == 2.0 ** (1.0 / 8.0) and "on the ratio 2^(1/8)" in section
    assert f"the scan's step ({100 * (_approach.SCAN_RATIO - 1):.1f} %)" in section
    assert _approach.SPEED_RTOL == 1e-4 and "bisected to 1e-4 relative" in section
    assert _approach.CHECK_SPEEDS == 4 and "four speeds below it, halving" in section
    assert _approach.SPEED_RANGE[1] == 100.0 and "no speed up to 100 m/s" in section
    assert inspect.signature(ForceLoop.approach_speed_limit).parameters["num"].default == 9
    assert _approach.SETTLE_BAND == 0.02 and "within ±2 % of f_d" in section
    assert _report._APPROACH_ETAS == 4 and "four more η spread over" in section
    assert _report._APPROACH_SPAN == 16.0 and "up to 16 times the present value" in section
    assert 2 ** (1 / 2**_report._APPROACH_BISECT) == 2 ** (1 / 8) and "factor 2^(1/8)" in section
    assert (_report._B_SEARCH, _report._M_SEARCH) == (7, 5)
    assert "on a 7-point (and 5-point) log grid" in section


def test_readme_design_benchmark_numbers_are_the_committed_benchmark_output():
    out = (ROOT / "benchmarks" / "results" / "bench_design.txt").read_text(encoding="utf-8")
    flat = " ".join(_design_section().split())
    rows = {line.split("  ")[0].strip(): line.split() for line in out.splitlines() if "ms" in line}
    one, per = rows["eta_bound, one k_e"], rows["eta_bound, per k_e of 40"]
    assert (
        f"`eta_bound` {one[3].removesuffix('ms')} ms for one k_e and {per[5].removesuffix('ms')} ms"
        in flat
    )
    over = rows["eta_bound_over 1e4..1e5"]
    assert f"`eta_bound_over` {float(over[2].removesuffix('ms')):.0f} ms" in flat
    des = rows["design 1e4..1e5"]
    assert f"`design` {float(des[2].removesuffix('ms')):.0f} ms" in flat
    chart = rows["eta_chart 128 x 128"]
    assert f"`eta_chart` {float(chart[4].removesuffix('ms')) / 1e3:.1f} s" in flat
    ratios = [int(r[-2].removesuffix("x")) for k, r in rows.items() if k.startswith("eta_bound,")]
    assert f"{min(ratios)}–{max(ratios)}× slower, and agrees to {one[-1]}" in flat
    assert (
        f"naive bisection on eigenvalues takes {float(one[-3].removesuffix('ms')):.1f} ms a value"
        in flat
    )


def test_readme_robot_benchmark_numbers_are_the_committed_benchmark_output():
    out = (ROOT / "benchmarks" / "results" / "bench_robot.txt").read_text(encoding="utf-8")
    flat = _page("robots")

    def value(label: str, after: str = "") -> str:
        text = out[out.index(after) :] if after else out
        line = next(x for x in text.splitlines() if x.strip().startswith(label))
        return line.split()[-2] if line.split()[-1] == "us" else line.split()[-1]

    puma = "PUMA 560 (6 dof"
    toolbox = value("ratio roboticstoolbox inertia+rne", puma)
    assert f"`inertia` + `rne` is {toolbox}× slower" in flat
    panda = "Panda DH (7 dof"
    assert (
        f"take {value('ours: terms + kin', panda)} µs generated and "
        f"{value('SerialArm(backend=', panda)} µs with the pinocchio backend, against "
        f"{value('pinocchio rnea + crba', panda)} µs"
    ) in flat
    backend = float(value("ratio backend=", panda))
    verdict = "met" if backend <= 3.0 else "missed"
    assert (
        f"{value('ratio ours terms+kin / pinocchio rnea', panda)}× and "
        f"{value('ratio backend=', panda)}×, so the goal of 3× is {verdict} with the pinocchio"
    ) in flat
    assert f"backend='pinocchio': {verdict}" in out and "generated code: MISSED" in out
    for arm, label in (("Panda URDF (7 dof", "Panda URDF"), ("KR16-2 URDF (6 dof", "KR16-2")):
        assert f"{value('ratio backend=', arm)}× for the {label}" in flat, label
    backend_full = float(value("SerialArm(backend=", panda)) / float(
        value("pinocchio + frame J", panda)
    )
    assert (
        f"{value('ratio ours terms+kin / pinocchio full', panda)}× and {backend_full:.2f}×"
    ) in flat


def test_guide_arm_benchmark_numbers_are_the_committed_benchmark_output():
    out = (ROOT / "benchmarks" / "results" / "bench_arm.txt").read_text(encoding="utf-8")
    flat = _page("paper")

    def num(pattern: str) -> str:
        return re.search(pattern, out)[1]

    terms = num(r"terms \(D, h, J, J'q'\) +([0-9.]+) us")
    checked = num(r"our terms \(checked, nominal arm\) +([0-9.]+) us")
    toolbox = num(r"roboticstoolbox inertia \+ rne +([0-9.]+) us")
    ratio = num(r"ratio toolbox / our terms +([0-9.]+)")
    pair = num(r"ratio toolbox / our unchecked pair +([0-9.]+)")
    verdict = "met" if "inertia + rne >= 8 x our terms: met" in out else "missed"
    assert f"`terms` (D, h, J, J̇q̇) {terms} µs a call on the true plant" in flat
    assert f"{checked} µs checked, against {toolbox} µs for the toolbox's `inertia` + `rne`" in flat
    assert f"{ratio}×, so the goal of 8× is {verdict}" in flat
    assert f"the unchecked pair the simulator calls is {pair}× faster" in flat
    cold = num(r"code generation .*? ([0-9.]+) s")
    warm = num(r"nominal_arm\(\) +([0-9.]+) s")
    assert f"code generation {cold} s" in flat and f"`nominal_arm()` {warm} s" in flat


def test_readme_your_robot_table_is_computed():
    import math

    import numpy as np
    import roboticstoolbox as rtb

    from fti_analysis.analysis import pose_force_loop
    from fti_analysis.design import ForceLoop, Sensor
    from fti_analysis.robot import InertialDataWarning, Tool, from_roboticstoolbox

    text = GUIDE["robots"]
    with pytest.warns(InertialDataWarning, match="'link6'"):  # UR's link 6: Ixx = 0
        ur10 = from_roboticstoolbox(rtb.models.DH.UR10())
    arms = {
        "Panda (roboticstoolbox, 7 joints; Gaz et al. 2019's data)": (
            from_roboticstoolbox(rtb.models.DH.Panda()),
            [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, math.pi / 4],
        ),
        "UR10 (roboticstoolbox, 6 joints; UR's published data)": (
            ur10,
            [0.0, -1.2, 1.5, -1.87, -1.5708, 0.0],
        ),
    }
    jr3 = Sensor(31.25, 1)
    ideal = ForceLoop(50.0, 1571.0, 0.005, sensor=jr3)
    for label, (model, q) in arms.items():
        t = model.tool
        plant = model.replace(
            tool=Tool(mass=0.5, com=tuple(0.5 * np.array(t.tcp)), tcp=t.tcp, rotation=t.rotation)
        )
        loop = pose_force_loop(plant, q, (0, 0, -1), 50.0, 1571.0, 0.005, sensor=jr3, model=model)
        row = (
            f"| {label} | {loop.robot_mass:.2f} kg | {loop.model_mass:.2f} kg | "
            f"{loop.eta_bound(1e5):.4f} | {ideal.eta_bound(1e5):.4f} | {ideal.taylor_bound():.4f} |"
        )
        assert row in text, row


def _explore_section() -> str:
    return _page("explorer")


def test_readme_explorer_numbers_are_computed():
    import math

    import numpy as np

    from fti_analysis.explore import Explorer, ScenarioTask

    text = _explore_section()
    ex = Explorer.preset("fig8")
    st = ex.state
    assert f"the exact η* is {st['eta_bound']:.4f} where (32) says {st['taylor_bound']:.4f}" in text
    ex.controls["b"].value = 880.0
    assert f"# ({ex.state['eta_bound']:.4f}, '{ex.state['verdict']}')" in text
    run = ScenarioTask("fig8").run(Explorer.preset("fig8").settings())
    i0 = int(np.searchsorted(run.t, run.t_pred[0] - 1e-9))
    d = run.force[i0 : i0 + len(run.t_pred)] - run.f_pred
    rms = math.sqrt(float(np.mean(d**2)))
    peak = float(np.max(np.abs(run.f_pred - run.fd[0])))
    assert f"to {rms:.1f} N rms (against a {peak:.1f} N peak deviation" in text


def test_readme_explorer_benchmark_numbers_are_the_committed_benchmark_output():
    import numpy as np

    out = (ROOT / "benchmarks" / "results" / "bench_explore.txt").read_text(encoding="utf-8")
    rows = [ln.split() for ln in out.splitlines() if ln.startswith(("fig8 ", "exp_flat "))]
    medians = [float(r[2]) for r in rows]
    worst = max(rows, key=lambda r: float(r[2]))
    text = _explore_section()
    rest = sorted(medians)[:-1]
    assert f"A slider move takes {min(rest):.0f}–{max(rest):.0f} ms (median per control)" in text
    assert f"and {float(worst[2]):.1f} ms for the rate on `exp_flat`" in text
    assert worst[0] == "exp_flat" and worst[1] == "rate_hz"
    full = np.median([float(r[-2].removesuffix("x")) for r in rows])
    fresh = np.median([float(r[-1].removesuffix("x")) for r in rows])
    assert f"a full redraw is a median {full:.0f}× slower, a fresh figure {fresh:.0f}×" in text
    robot_out = (ROOT / "benchmarks" / "results" / "bench_explore_robot.txt").read_text(
        encoding="utf-8"
    )  # the robot run measured alone (compiled), after the slider moves
    robot = re.search(r"(\d+\.\d) s wall, \d+ progress updates, largest gap (\d\.\d\d) s",
                      robot_out)  # fmt: skip
    assert (
        f"takes about {float(robot[1]):.1f} s with a progress update at least every "
        f"{robot[2]} s" in text
    )
    assert "(target <= 1 s): met" in robot_out
    assert "target <= 150 ms): met" in out and "(target <= 1 s): met" in out


def test_readme_main_job_time_is_the_committed_benchmark_output():
    out = (ROOT / "benchmarks" / "results" / "bench_figures.txt").read_text(encoding="utf-8")
    new = float(re.search(r"new \w+:\s+([0-9.]+) s", out)[1])
    ratio = re.search(r"ratio new / old: ([0-9.]+)", out)[1]
    flat = " ".join(DOCS.split())
    assert f"(about {new:.0f} s on this project's 2-core machine," in flat
    assert "same files written (17): True" in out
    runs = {k: [float(v) for v in re.search(rf"{k} \w+:.*runs: ([0-9., ]+)\)", out)[1].split(",")]
            for k in ("old", "new")}  # fmt: skip
    # the README's verdict is the one the runs give (the benchmark's own rule, 3 % for
    # timing noise): "slower" / "faster" than the old runs' best, else "within the spread"
    if min(runs["new"]) > 1.03 * min(runs["old"]):
        assert "MISSED" in out
        assert f"new / old {ratio}, slower than the old runs' best" in flat
    elif min(runs["new"]) < min(runs["old"]) / 1.03:
        assert "met" in out
        assert f"new / old {ratio}, faster than the old runs' best" in flat
    else:
        assert min(runs["old"]) <= min(runs["new"]) <= max(runs["old"])
        assert f"new / old {ratio}, within the run-to-run spread" in flat


def test_readme_simulation_benchmark_numbers_are_the_committed_benchmark_output():
    out = (ROOT / "benchmarks" / "results" / "bench_simulation.txt").read_text(encoding="utf-8")
    flat = " ".join(DOCS.split())
    one = re.search(r"one 6-s scenario .*?: ([0-9.]+) s", out)[1]
    every = re.search(r"all figures, Figs. 1-13 .*?: ([0-9.]+) s", out)[1]
    rtb_rate = re.search(r"PD hold: ([0-9.]+) s per simulated s", out)[1]
    ratio = re.search(r"-> ([0-9]+) x faster", out)[1]
    old_new = re.search(r"ratio new/old ([0-9.]+)", out)[1]
    assert f"adaptation {one} s (target ≤ 1 s); all figures {every} s (≤ 60 s)" in flat
    assert f"needs ≈ {rtb_rate} s per simulated second here in steady state" in flat
    assert f"≈ {ratio}× slower" in flat
    verdict = "met" if int(ratio) >= 3000 else "missed"
    goal_line = "fdyn: met" if verdict == "met" else "fdyn: MISSED"
    assert f"the goal of 3000× is {verdict}" in flat and goal_line in out
    assert f"new / old {old_new} in that run" in flat


def test_readme_robot_loop_numbers_are_computed():
    """The UR10 sentence: robot_loop against pose_force_loop (notebook 07, section 5)."""
    import numpy as np
    import roboticstoolbox as rtb

    from fti_analysis.analysis import pose_force_loop, robot_loop
    from fti_analysis.controller import ApproachReference, ForceTrackingController
    from fti_analysis.env import Wall
    from fti_analysis.paper.parameters import IMPEDANCE_EXPERIMENT
    from fti_analysis.robot import InertialDataWarning, Tool, from_roboticstoolbox

    with pytest.warns(InertialDataWarning, match="'link6'"):  # UR's link 6: Ixx = 0
        model = from_roboticstoolbox(rtb.models.DH.UR10())
    t = model.tool
    plant = model.replace(tool=Tool(mass=0.5, com=tuple(0.5 * np.array(t.tcp)), tcp=t.tcp,
                                    rotation=t.rotation))  # fmt: skip
    q0 = np.array([0.0, -1.2, 1.5, -1.87, -1.5708, 0.0])
    down = (0.0, 0.0, -1.0)
    T0 = plant.fkine(q0)
    wall = Wall((0, 0, 1), T0[:3, 3] - (0, 0, 0.0002), ke=1e5)
    ref = ApproachReference(T0[:3, 3], T0[:3, :3], down, 0.015, 1.5)
    ctrl = ForceTrackingController(model, IMPEDANCE_EXPERIMENT, ref, down, fd=20.0, T=0.005,
                                   eta=0.1)  # fmt: skip
    whole = robot_loop(plant, ctrl, wall, q0)
    one = pose_force_loop(plant, whole.q, down, 50.0, 1571.0, 0.005, model=model)
    flat = " ".join(DOCS.split())
    assert (
        f"the whole loop's η* is {whole.eta_bound():.4f} against {one.eta_bound(1e5):.4f} "
        "for the one-axis loop" in flat
    )


MC_VARY = {"ke": ("lognormal", 1e5, 0.5), "friction": ("uniform", 0.5, 2.0),
           "tool_mass": ("uniform", 0.5, 2.0)}  # fmt: skip
MC_STORE = ROOT / "figures" / "montecarlo" / "exp_flat_seed1.store.csv"


def test_readme_montecarlo_table_is_computed_from_the_committed_store():
    from fti_analysis.paper.montecarlo import montecarlo_markdown, montecarlo_params
    from fti_analysis.sweep import Distribution, SweepStore

    vary = {k: Distribution(*v) for k, v in MC_VARY.items()}
    rows = SweepStore(MC_STORE).rows()
    table = montecarlo_markdown(rows, "exp_flat", vary, 1)
    assert _section("montecarlo") == table
    md = (ROOT / "figures" / "montecarlo" / "exp_flat_seed1.md").read_text(encoding="utf-8")
    assert md == table + "\n"
    # the store holds exactly the 40 draws of seed 1 (the same on every machine)
    params = montecarlo_params("exp_flat", vary, 40, 1)
    cols = ("ke", "friction", "tool_mass", "seed")
    assert [tuple(r[c] for c in cols) for r in rows] == [tuple(p[c] for c in cols) for p in params]
    assert all(r["status"] == "ok" for r in rows)


@pytest.mark.parametrize("index", [0, 17])
def test_committed_montecarlo_rows_agree_with_fresh_runs(index):
    """Two rows re-run: the overshoot within 0.1 percentage points (above the largest
    spread of an overshoot in ``figures/spread.json``, 0.03), the design bound to 1e-9."""
    from fti_analysis.paper.montecarlo import experiment_row
    from fti_analysis.sweep import SweepStore

    row = SweepStore(MC_STORE).rows()[index]
    fresh = experiment_row("exp_flat", seed=row["seed"],
                           **{k: row[k] for k in ("ke", "friction", "tool_mass")})  # fmt: skip
    assert abs(fresh["overshoot_pct"] - row["overshoot_pct"]) < 0.1
    assert fresh["eta_bound"] == pytest.approx(row["eta_bound"], rel=1e-9)
    assert fresh["unstable"] == row["unstable"] and fresh["diverged"] == row["diverged"]


def test_readme_sweep_benchmark_numbers_are_the_committed_benchmark_output():
    out = (ROOT / "benchmarks" / "results" / "bench_sweep.txt").read_text(encoding="utf-8")
    flat = " ".join(DOCS.split())
    serial = re.search(r"3\. .*?serial: ([0-9]+) s \(46 runs\)", out, flags=re.S)[1]
    dist = re.search(r"2-worker LocalCluster \(start-up included\): ([0-9]+) s", out)[1]
    ratio, verdict = re.search(r"speed-up ([0-9.]+) \(target >= 1.7: (met|MISSED)\)", out).groups()
    assert "same rows: True" in out.split("3. ")[1]
    task_ms = re.search(r"1\. .*?serial: [0-9.]+ s, ([0-9.]+) ms a set", out, flags=re.S)[1]
    alone = re.search(r"batch    1 .*?overhead +([0-9.]+) ms a set", out)[1]
    auto = re.search(r"batch auto .*?overhead +([0-9.]+) ms a set", out)[1]
    w1 = re.search(r"1 worker\(s\): serial .*?= ([0-9]+) %", out)[1]
    w2 = re.search(r"2 worker\(s\): serial .*?= ([0-9]+) %", out)[1]
    rate1 = re.search(r"1 worker\(s\): +[0-9.]+ s .*?([0-9.]+) runs/s,", out)[1]
    rate2 = re.search(r"2 worker\(s\): +[0-9.]+ s .*?([0-9.]+) runs/s,", out)[1]
    proj, hours = re.search(r"= ([0-9.]+) min, against ([0-9.]+) h on one core", out).groups()
    assert (float(ratio) >= 1.7) == (verdict == "met")
    assert (
        f"the 46-run sensitivity sweep takes {serial} s serially and {dist} s on a 2-worker "
        f"LocalCluster, start-up included: speed-up {ratio} (target ≥ 1.7: {verdict})" in flat
    )
    pool, pool_ratio = re.search(
        r"ProcessPoolExecutor: ([0-9]+) s; Dask / pool ([0-9.]+); metrics as serial: True", out
    ).groups()
    assert f"a 2-process `ProcessPoolExecutor`, took {pool} s (Dask / pool {pool_ratio})" in flat
    assert f"(`ForceLoop.eta_bound`, {task_ms} ms) costs Dask {alone} ms a task alone" in flat
    assert f"batched automatically, {auto} ms a set" in flat
    assert f"the overhead is {w1} % on 1 worker and {w2} % on 2 workers" in flat
    met = int(w1) < 10 and int(w2) < 10
    assert ("the aim of under 10 % is met" in flat) == met
    assert ("the aim of under 10 % is not met in this run" in flat) == (not met)
    assert f"{rate1} runs/s on 1 worker and {rate2} on 2" in flat
    assert f"about {proj} min, against {hours} h on one core" in flat


def test_readme_bad_input_counts_are_the_committed_checker_output():
    out = (ROOT / "benchmarks" / "results" / "check_bad_input.txt").read_text(encoding="utf-8")
    n = re.search(r"^(\d+) cases", out)[1]
    clear = re.search(r"\| clear error naming the parameter \| (\d+) \|", out)[1]
    legal = re.search(r"\| legal, fine \| (\d+) \|", out)[1]
    bad = re.search(r"not as expected: (\d+) of", out)[1]
    assert int(clear) + int(legal) + int(bad) <= int(n)
    flat = " ".join(DOCS.split())
    assert f"`tools/check_bad_input.py` runs {n} bad and extreme inputs" in flat
    assert f"{clear} clear errors naming the parameter, {legal} legal results, {bad} not as" in flat


def test_readme_export_command_prints_the_numbers_it_quotes(tmp_path, capsys):
    """The quick start's export: the designed eta and the certified eta* at the digits
    quoted (a design's gain comes out of a search: compared within half its last digit)."""
    from fti_analysis.cli import main

    argv = _readme_block_command("export --m 50 --b 1571 --rate 200 --ke 1e4:3e4 --sensor")
    argv[argv.index("--out") + 1] = str(tmp_path / "deploy")
    assert main(argv) == 0
    out = capsys.readouterr().out
    eta = float(re.search(r"fti_jung: eta = (\S+) \(designed\)", out)[1])
    bound = float(re.search(r"certified bound eta\* = (\S+) over", out)[1])
    assert "# eta 0.0154 designed, certified eta* 0.0940" in README
    assert abs(eta - 0.0154) <= 0.5e-4 and abs(bound - 0.0940) <= 0.5e-4
    assert sorted(p.name for p in (tmp_path / "deploy").iterdir()) == [
        "README.md", "admittance_controller.yaml", "fti_jung.c", "fti_jung.h", "fti_offset.c",
        "fti_offset.h"]  # fmt: skip


def test_guide_export_benchmark_numbers_are_the_committed_benchmark_output():
    text = (ROOT / "benchmarks" / "results" / "bench_export.txt").read_text(encoding="utf-8")
    row = next(ln for ln in text.splitlines() if ln.startswith("Jung literal, lam = T"))
    c_ns, _, passed, py_ns, cffi_ns, ratio = row.split()[5:11]
    assert passed == "PASS" and float(c_ns.removesuffix("ns")) <= 100.0
    page = _page("export")
    assert f"{c_ns.removesuffix('ns')} ns per tick timed inside C" in page
    py = round(float(py_ns.removesuffix("ns")))
    assert f"{ratio.replace('x', '×')} faster than the Python law's {py} ns" in page
    assert f"a call costs {round(float(cffi_ns.removesuffix('ns')))} ns" in page
    assert "same doubles: the harness's" in text and text.count("C: yes, cffi: yes") == 2
