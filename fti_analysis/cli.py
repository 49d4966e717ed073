"""Command-line entry point ``fti-analysis``: bounds, figures, claims, sweeps."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence

import numpy as np

from .paper.parameters import (
    B_EXPERIMENT_Z,
    DESIGN_POINTS,
    KE_EXPERIMENT,
    LAM_PAPER,
    M_EXPERIMENT,
    M_SIM,
)

__all__ = ["main", "build_parser"]

_FIG3 = DESIGN_POINTS["fig3"]


def _parse_ke(text: str) -> tuple[float, float]:
    """``--ke``: one stiffness ``4e4`` or an interval ``1e4:1e6`` (N/m)."""
    parts = text.split(":")
    if len(parts) not in (1, 2):
        raise ValueError(f"--ke must be a value or LO:HI, got {text!r}")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise ValueError(f"--ke must be a number or LO:HI of numbers, got {text!r}") from None
    lo, hi = vals[0], vals[-1]
    if not all(math.isfinite(v) and v > 0 for v in vals):
        raise ValueError(f"--ke must be positive and finite, got {text!r}")
    if lo > hi:
        raise ValueError(f"--ke: LO must not exceed HI, got {text!r}")
    return lo, hi


def _loop_from_args(args: argparse.Namespace):
    from ._validation import as_count, positive_float
    from .design import ForceLoop, Sensor

    for opt in ("m", "b", "lam"):  # named as the user typed them
        positive_float(f"--{opt}", getattr(args, opt))
    if args.sensor_cutoff is not None:
        positive_float("--sensor-cutoff", args.sensor_cutoff)
    as_count("--sensor-delay", args.sensor_delay, 0)

    if args.rate is not None and not (math.isfinite(args.rate) and args.rate > 0):
        raise ValueError(f"--rate must be a positive frequency in Hz, got {args.rate!r}")
    T = None if args.rate is None else 1.0 / args.rate
    sensor = Sensor(cutoff_hz=args.sensor_cutoff, delay_samples=args.sensor_delay)
    if args.inner == "ideal" and (args.robot_mass is not None or args.model_mass is not None):
        raise ValueError("--robot-mass and --model-mass need --inner tdc")
    tdc = (
        {}
        if args.inner == "ideal"
        else {"robot_mass": args.robot_mass, "model_mass": args.model_mass}
    )
    try:
        return ForceLoop(
            args.m,
            args.b,
            args.lam,
            T=T,
            update=args.update,
            sensor=sensor,
            inner=args.inner,
            **tdc,
        )
    except ValueError as exc:  # the period T is the user's --rate
        if T is None or "T" not in str(exc):
            raise
        raise ValueError(f"--rate {args.rate!r} Hz with --lam {args.lam!r} s: {exc}") from None


def _exact_lines(m: float, b: float, lam: float, ke: tuple[float, float], loop) -> list:
    """(label, eta*, worst ke, note) for the "sampled" model and the loop as implemented."""
    from .design._forceloop import _minimise_over
    from .stability import exact_eta_bound

    lo, hi = ke
    if lo == hi:
        sampled = (float(exact_eta_bound(m, b, lo, lam, "sampled")), lo)
    else:
        grid = np.geomspace(lo, hi, 65)
        sampled = _minimise_over(
            lambda k: np.asarray(exact_eta_bound(m, b, k, lam, "sampled")), grid
        )
    digital = loop.eta_bound_over(lo, hi)
    rate = 1.0 / loop.T
    return [
        ("sampled", "impedance (16) in continuous time, Omega updated every lam", *sampled),
        (
            "digital",
            f"the loop as implemented: {rate:g} Hz, update {loop.update}, "
            f"sensor {loop.sensor.describe()}"
            + (
                ""
                if loop.inner == "ideal"
                else f", TDC inner loop on {loop.robot_mass:g} kg (model {loop.model_mass:g} kg)"
            ),
            *digital,
        ),
    ]


def _fmt_eta(eta: float, ke_w: float) -> str:
    if eta == 0.0:
        return (
            f"eta* = 0: unstable for every eta > 0 at ke = {ke_w:.4g} N/m "
            "(the softest such stiffness of the range)"
        )
    if math.isinf(eta):
        return "no bound: stable for every eta > 0"
    return f"eta* = {eta:.4f}  (worst at ke = {ke_w:.4g} N/m)"


def _cmd_bounds(args: argparse.Namespace) -> int:
    from .stability import taylor_eta_bound

    ke = _parse_ke(args.ke)
    loop = _loop_from_args(args)
    eta = taylor_eta_bound(args.m, args.b, args.lam)
    lines = _exact_lines(args.m, args.b, args.lam, ke, loop)
    print("Taylor bound (32): eta < b*lam/(b*lam + m)   [it sees no rate, sensor or ke]")
    print(f"  m = {args.m:g} kg, b = {args.b:g} N s/m, lam = {args.lam:g} s")
    print(f"  eta < {eta:.4f}")
    span = f"ke = {ke[0]:g} N/m" if ke[0] == ke[1] else f"ke = {ke[0]:g} .. {ke[1]:g} N/m"
    print(f"Exact bounds (no Taylor step) over {span}:")
    for name, what, eta_x, ke_w in lines:
        print(f"  {name:<8} ({what}):")
        print(f"           {_fmt_eta(eta_x, ke_w)}")
    for name, _, eta_x, _ in lines:
        if eta > eta_x:
            print(
                f"warning: the Taylor bound {eta:.4f} exceeds the exact {name} bound "
                f"{eta_x:.4f}: it is NOT safe for the {name} loop"
            )
    if args.paper:
        print()
        print("Paper design points (m, b, lam) -> Taylor bound, eta used:")
        for point in DESIGN_POINTS.values():
            bound = taylor_eta_bound(point.m, point.b, point.lam)
            etas = ", ".join(f"{e:g}" for e in point.etas) or "-"
            print(
                f"  {point.figure:<12} m={point.m:g} b={point.b:g} lam={point.lam:g}"
                f"  ->  eta < {bound:.4f}   (paper used eta = {etas})"
            )
            from .design import ForceLoop

            pl = ForceLoop(point.m, point.b, point.lam)
            ex = _exact_lines(point.m, point.b, point.lam, (min(point.ke), max(point.ke)), pl)
            print(
                f"  {'':<12} exact over ke {min(point.ke):g} .. {max(point.ke):g}: "
                f"sampled {ex[0][2]:.4f}, digital at {1 / point.lam:g} Hz {ex[1][2]:.4f}"
            )
    return 0


def _cmd_design(args: argparse.Namespace) -> int:
    import json

    ke = _parse_ke(args.ke)
    loop = _loop_from_args(args)
    design = loop.design(ke[0], ke[1], zeta_min=args.zeta_min)
    if args.json:
        print(json.dumps(design.as_dict(), indent=2))
    else:
        print(design)
    return 0


def _out_folder(path: str, option: str):
    """The output folder ``path`` of ``option``, created and writable, checked before any
    work (a ValueError naming the option otherwise)."""
    import os
    from pathlib import Path

    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"{option}: {path!r} is a file, not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"{option}: cannot create the folder {path!r} ({exc.strerror})") from None
    if not os.access(folder, os.W_OK):
        raise ValueError(f"{option}: the folder {path!r} is not writable")
    return folder


def _out_file(path: str | None, option: str) -> None:
    """Check, before any work, that the file ``path`` of ``option`` can be written."""
    import os
    from pathlib import Path

    if path is None:
        return
    target = Path(path)
    if target.is_dir():
        raise ValueError(f"{option}: {path!r} is a folder, not a file")
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.is_dir():
        raise ValueError(f"{option}: the folder of {path!r} does not exist")
    if not os.access(parent, os.W_OK) or (target.exists() and not os.access(target, os.W_OK)):
        raise ValueError(f"{option}: {path!r} is not writable")


def _readme_file(path: str | None, marker: str, option: str = "--readme") -> None:
    """Check, before any work, that the README ``path`` exists with the ``marker`` markers."""
    from pathlib import Path

    if path is None:
        return
    target = Path(path)
    if not target.is_file():
        raise ValueError(f"{option}: no such file {path!r}")
    _out_file(path, option)
    text = target.read_text(encoding="utf-8")
    for tag in (f"<!-- {marker}:start -->", f"<!-- {marker}:end -->"):
        if tag not in text:
            raise ValueError(f"{option}: {path!r} has no {tag} marker")


def _run_cache(args: argparse.Namespace):
    """The runs' cache of a command: a RunCache in ``--cache`` (default
    ``$XDG_CACHE_HOME/fti-analysis`` or ``~/.cache/fti-analysis``), or a dict with
    ``--no-cache``."""
    import os
    from pathlib import Path

    from .paper.runs import RunCache

    if args.no_cache:
        return {}
    folder = args.cache
    if folder is None:
        base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        folder = str(Path(base) / "fti-analysis")
    return RunCache(folder)


def _results(names, args: argparse.Namespace) -> dict:
    """Run (or read from the cache) the runs ``names``, one line each."""
    from .paper.runs import results_for

    def say(name: str, cached: bool) -> None:
        print(f"  run {name}: {'cached' if cached else 'simulating'}", flush=True)

    return results_for(names, cache=_run_cache(args), progress=say)


def _cmd_figures(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from .paper.figures import figure_names, runs_needed, save_figures

    names = args.names or figure_names()
    needed = runs_needed(names)  # (unknown names refused first)
    _readme_file(args.readme, "gallery")
    _out_folder(args.out, "--out")
    results = _results(needed, args)
    print(f"writing {len(names)} figure(s) to {args.out}/")
    save_figures(
        names,
        args.out,
        results=results,
        progress=lambda name, path: print(f"  {name}: {path}", flush=True),
    )
    if args.readme:
        from .paper.claims import write_readme_table
        from .paper.figures import gallery_markdown

        write_readme_table(args.readme, gallery_markdown(args.out), marker="gallery")
        print(f"gallery written to {args.readme}")
    return 0


def _cmd_claims(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .paper.claims import (
        CLAIM_RUNS,
        EXPERIMENT_RUNS,
        claims_markdown,
        claims_summary,
        evaluate_claims,
        write_claims,
        write_readme_table,
    )
    from .paper.experiments import read_sensitivity, seed_distribution

    seeds = None
    path = Path(args.seeds) if args.seeds else Path("figures") / "seeds.csv"
    if args.seeds and not path.exists():
        raise ValueError(f"--seeds: no such file {args.seeds!r} (write it with fti-analysis seeds)")
    _out_file(args.out, "--out")
    _out_file(args.json, "--json")
    _readme_file(args.readme, "claims")
    if path.exists():
        seeds = read_sensitivity(path)
        print(f"seed distribution of the experiments from {path}")
    else:
        print(f"{path} not found: computing the seed distribution (40 six-axis runs)")
        seeds = seed_distribution(EXPERIMENT_RUNS)
    results = _results([*CLAIM_RUNS, *EXPERIMENT_RUNS], args)
    rows = evaluate_claims(results, seeds=seeds)
    table = claims_markdown(rows)
    print(table)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write(table + "\n")
    if args.json:
        write_claims(rows, args.json)
    if args.readme:
        write_readme_table(args.readme, table)
    print(claims_summary(rows))
    return 0


def _sweep_client(args: argparse.Namespace):
    """The client of a sweep command, checked before any work: ``--scheduler`` (or
    ``DASK_SCHEDULER_ADDRESS``) connects at once; ``--serial`` runs in this process;
    otherwise None (a local cluster of ``--workers`` processes)."""
    import os

    from ._validation import as_count

    if args.workers is not None:
        as_count("--workers", args.workers, 1)
    address = args.scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS") or None
    if address and args.serial:
        raise ValueError("--serial and --scheduler (or DASK_SCHEDULER_ADDRESS) exclude each other")
    if address:
        from .sweep import connect

        return connect(address, timeout=args.connect_timeout)
    return "serial" if args.serial else None


def _sweep_store(path: str):
    from .sweep import SweepStore

    return SweepStore(path)


def _describe(client, workers) -> str:
    if client == "serial":
        return "in this process"
    if client is None:
        import os

        return f"on a local Dask cluster of {workers or os.cpu_count()} process(es)"
    return f"on the Dask scheduler {client.scheduler.address}"


def _close(client) -> None:
    if client is not None and client != "serial":
        client.close()


def _cmd_sensitivity(args: argparse.Namespace) -> int:
    from .paper.experiments import (
        read_sensitivity,
        sensitivity,
        sensitivity_markdown,
        write_sensitivity,
    )

    if args.store:
        _sweep_store(args.store)
    client = _sweep_client(args)  # connects now: an unreachable scheduler fails before work
    try:
        out = _out_folder(args.out, "--out")
        store = _sweep_store(args.store or str(out / "sensitivity.store.csv"))
        print(
            f"sensitivity sweep of the Sec. VIII experiments {_describe(client, args.workers)}; "
            f"rows stream to {store.path} (run again to resume)"
        )
        rows = sensitivity(
            client=client, workers=args.workers, store=store, progress=not args.no_progress
        )
    finally:
        _close(client)
    write_sensitivity(rows, out / "sensitivity.csv")
    # the table from the CSV as written, so that both files show the same rounding
    table = sensitivity_markdown(read_sensitivity(out / "sensitivity.csv"))
    (out / "sensitivity.md").write_text(table + "\n", encoding="utf-8")
    print(f"written {out / 'sensitivity.csv'} and {out / 'sensitivity.md'}")
    return _report_failed(rows)


def _report_failed(rows) -> int:
    """Exit status 1, with the errors, when a run of the sweep raised."""
    failed = [r for r in rows if r.get("status") == "failed"]
    for r in failed:
        print(f"fti-analysis: a run failed: {r.get('error')}", file=sys.stderr)
    return 1 if failed else 0


def _cmd_montecarlo(args: argparse.Namespace) -> int:
    from ._validation import as_count
    from .paper.experiments import EXPERIMENTS
    from .paper.montecarlo import FIELDS, montecarlo, montecarlo_figure, montecarlo_markdown
    from .sweep import parse_vary

    if args.experiment not in EXPERIMENTS:
        raise ValueError(
            f"EXPERIMENT must be one of {', '.join(EXPERIMENTS)}, got {args.experiment!r}"
        )
    n = as_count("--n", args.n, 1)
    seed = as_count("--seed", args.seed, 0)
    vary = {}
    for text in args.vary:
        field, dist = parse_vary(text, FIELDS)
        if field in vary:
            raise ValueError(f"--vary: {field!r} is given twice")
        vary[field] = dist
    _readme_file(args.readme, "montecarlo")
    if args.store:
        _sweep_store(args.store)
    client = _sweep_client(args)  # connects now: an unreachable scheduler fails before work
    try:
        out = _out_folder(args.out, "--out")
        stem = f"{args.experiment}_seed{seed}"  # a larger --n extends the same draws
        store = _sweep_store(args.store or str(out / f"{stem}.store.csv"))
        print(
            f"Monte Carlo of {args.experiment}: {n} runs {_describe(client, args.workers)}; "
            f"rows stream to {store.path} (run again to resume)"
        )
        res = montecarlo(
            args.experiment,
            vary,
            n,
            seed,
            client=client,
            workers=args.workers,
            store=store,
            progress=not args.no_progress,
        )
    finally:
        _close(client)
    table = montecarlo_markdown(res.rows, args.experiment, vary, seed)
    print(table)
    (out / f"{stem}.md").write_text(table + "\n", encoding="utf-8")
    montecarlo_figure(res.rows).savefig(out / f"{stem}.png", dpi=120)
    print(
        f"written {out / (stem + '.md')} and {out / (stem + '.png')} "
        f"({res.computed} runs computed, {res.reused} from the store)"
    )
    if args.readme:
        from .paper.claims import write_readme_table

        write_readme_table(args.readme, table, marker="montecarlo")
        print(f"Monte Carlo table written to {args.readme}")
    return _report_failed(res.rows)


def _cmd_errata(args: argparse.Namespace) -> int:
    from .errata import errata_markdown

    _readme_file(args.readme, "errata")
    table = errata_markdown()
    print(table)
    if args.readme:
        from .paper.claims import write_readme_table

        write_readme_table(args.readme, table, marker="errata")
        print(f"errata table written to {args.readme}")
    return 0


def _cmd_seeds(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ._validation import as_count
    from .paper.experiments import (
        SEEDS,
        read_sensitivity,
        seed_distribution,
        seeds_markdown,
        write_sensitivity,
    )

    seeds = tuple(range(as_count("--n", args.n, 1))) if args.n is not None else SEEDS
    if args.workers is not None:
        as_count("--workers", args.workers, 1)
    _readme_file(args.readme, "seeds")
    _out_folder(str(Path(args.out).parent), "--out")
    _out_file(args.out, "--out")
    store = _sweep_store(args.store or str(Path(args.out).with_suffix(".store.csv")))
    client = _sweep_client(args)  # connects now: an unreachable scheduler fails before work
    try:
        print(
            f"seed distribution of the Sec. VIII experiments: {len(seeds)} seeds each, "
            f"{_describe(client, args.workers)}; rows stream to {store.path}"
        )
        rows = seed_distribution(
            seeds=seeds,
            client=client,
            workers=args.workers,
            store=store,
            progress=not args.no_progress,
        )
    finally:
        _close(client)
    if _report_failed(rows):
        return 1
    out = Path(args.out)
    write_sensitivity(rows, out)
    print(f"written {out}")
    table = seeds_markdown(read_sensitivity(out))  # as written, with the CSV's rounding
    print(table)
    if args.readme:
        from .paper.claims import write_readme_table

        write_readme_table(args.readme, table, marker="seeds")
        print(f"seed table written to {args.readme}")
    return 0


def _loop_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--rate", type=float, default=None, help="controller rate 1/T in Hz (default: 1/lam)"
    )
    p.add_argument(
        "--sensor-cutoff", type=float, default=None, help="sensor low-pass cut-off in Hz (none)"
    )
    p.add_argument(
        "--sensor-delay", type=int, default=0, help="sensor delay in controller ticks (0)"
    )
    p.add_argument(
        "--update",
        default="literal",
        choices=("literal", "immediate"),
        help="error timing of the adaptive law (17) (default: literal, as printed)",
    )
    p.add_argument(
        "--inner",
        default="ideal",
        choices=("ideal", "tdc"),
        help="inner loop: ideal (the command realised exactly) or tdc, time-delay control (42)",
    )
    p.add_argument(
        "--robot-mass",
        type=float,
        default=None,
        help="with --inner tdc: the robot's inertia along the force axis in kg",
    )
    p.add_argument(
        "--model-mass",
        type=float,
        default=None,
        help="with --inner tdc: the controller's model of it (default: --robot-mass)",
    )


def _mc_fields() -> dict[str, str]:
    from .paper.montecarlo import FIELDS

    return FIELDS


def _readme_argument(
    p: argparse.ArgumentParser, marker: str, what: str = "replace the table"
) -> None:
    p.add_argument(
        "--readme",
        default=None,
        metavar="README",
        help=f"{what} between the {marker} markers of this README",
    )


def _cache_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--cache",
        default=None,
        metavar="DIR",
        help="keep the runs here between commands (default: $XDG_CACHE_HOME/fti-analysis or "
        "~/.cache/fti-analysis; a run is reused only by the same package code)",
    )
    p.add_argument("--no-cache", action="store_true", help="run everything afresh, keep nothing")


def _sweep_arguments(p: argparse.ArgumentParser, store_default: str) -> None:
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDR",
        help="a running Dask scheduler, e.g. tcp://host:8786 (default: "
        "$DASK_SCHEDULER_ADDRESS, else a local cluster)",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="processes of the local cluster (default: one per CPU)",
    )
    p.add_argument("--serial", action="store_true", help="run in this process, without Dask")
    p.add_argument(
        "--store",
        default=None,
        metavar="PATH",
        help=f"CSV the finished runs stream to and resume from (default: {store_default})",
    )
    p.add_argument(
        "--connect-timeout",
        type=float,
        default=10.0,
        help="seconds to wait for --scheduler (default: %(default)s)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``fti-analysis`` with all subcommands."""
    parser = argparse.ArgumentParser(
        prog="fti-analysis",
        description=(
            "Analysis toolkit for the force-tracking impedance controller of "
            "Jung, Hsia & Bonitz (IEEE TCST 2004)."
        ),
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "bounds",
        help="print the Taylor bound (32) and the exact bounds on eta, for the loop as implemented",
    )
    p.add_argument("--m", type=float, default=M_SIM, help="target inertia m (default: 1, Fig. 3)")
    p.add_argument(
        "--b", type=float, default=_FIG3.b, help="target damping b (default: 600, Fig. 3)"
    )
    p.add_argument(
        "--lam",
        type=float,
        default=LAM_PAPER,
        help="adaptation period lambda in s (default: 0.005)",
    )
    p.add_argument(
        "--ke",
        default=f"{min(_FIG3.ke):g}:{max(_FIG3.ke):g}",
        help="stiffness in N/m, a value or LO:HI (default: %(default)s, Fig. 3's schedule (50))",
    )
    _loop_arguments(p)
    p.add_argument(
        "--paper", action="store_true", help="also list the bound for every paper design point"
    )
    p.set_defaults(func=_cmd_bounds)

    p = sub.add_parser(
        "design",
        help="a certified eta/b design of the loop as implemented, over a stiffness range",
    )
    p.add_argument("--m", type=float, default=M_EXPERIMENT, help="target inertia m (default: 50)")
    p.add_argument(
        "--b", type=float, default=B_EXPERIMENT_Z, help="target damping b (default: 1571)"
    )
    p.add_argument(
        "--lam", type=float, default=LAM_PAPER, help="adaptation period in s (default: 0.005)"
    )
    p.add_argument(
        "--ke",
        default=f"{KE_EXPERIMENT[0]:g}:{KE_EXPERIMENT[1]:g}",
        help="stiffness range LO:HI in N/m (default: %(default)s, assumed for Sec. VIII)",
    )
    _loop_arguments(p)
    p.add_argument("--zeta-min", type=float, default=0.3, help="least damping of every pole (0.3)")
    p.add_argument("--json", action="store_true", help="print the design as JSON")
    p.set_defaults(func=_cmd_design)

    p = sub.add_parser(
        "figures", help="simulate and write the paper's Figs. 1-17 as PNG (one line per figure)"
    )
    p.add_argument("names", nargs="*", metavar="NAME", help="fig1 ... fig17 (default: all)")
    p.add_argument("--out", default="figures", help="output folder (default: figures/)")
    _readme_argument(p, "gallery", "also write the gallery")
    _cache_arguments(p)
    p.set_defaults(func=_cmd_figures)

    p = sub.add_parser("claims", help="check the paper's simulation claims; print the table")
    p.add_argument("--out", default=None, help="also write the markdown table to this file")
    _readme_argument(p, "claims")
    p.add_argument(
        "--seeds",
        default=None,
        help="seed distribution of the experiments (a CSV of fti-analysis seeds; default: "
        "figures/seeds.csv, computed when that file is missing)",
    )
    p.add_argument("--json", default=None, help="also write the claims as JSON to this file")
    _cache_arguments(p)
    p.set_defaults(func=_cmd_claims)

    p = sub.add_parser("errata", help="print the errata of Eqs. (17)-(33) as a markdown table")
    _readme_argument(p, "errata")
    p.set_defaults(func=_cmd_errata)

    p = sub.add_parser(
        "seeds",
        help="run the Sec. VIII experiments over sensor-noise seeds (the claims' distribution)",
    )
    p.add_argument("--out", default="figures/seeds.csv", help="CSV file (default: %(default)s)")
    p.add_argument("--n", type=int, default=None, help="seeds 0 .. n-1 (default: 20)")
    _readme_argument(p, "seeds")
    _sweep_arguments(p, "OUT with .store.csv for .csv")
    p.set_defaults(func=_cmd_seeds)

    p = sub.add_parser(
        "sensitivity",
        help="sweep the assumptions of the simulated Sec. VIII experiments (Figs. 15, 17)",
    )
    p.add_argument("--out", default="figures", help="output folder (default: figures/)")
    _sweep_arguments(p, "OUT/sensitivity.store.csv")
    p.set_defaults(func=_cmd_sensitivity)

    p = sub.add_parser(
        "montecarlo",
        help="Monte Carlo of a Sec. VIII experiment under uncertain parameters, on Dask",
        description=(
            "Run EXPERIMENT --n times with the --vary parameters drawn at random (and a "
            "sensor-noise seed each), then write the distribution table (median and "
            "5-95 % range of the overshoot, settling time and traverse band; the shares "
            "of runs settled, unstable by the one-axis design bound, diverged, failed) "
            "and a histogram figure.  Fields: "
            + "; ".join(f"{k}: {v}" for k, v in _mc_fields().items())
            + ".  Distributions: uniform:LO:HI, loguniform:LO:HI, normal:MEAN:STD, "
            "lognormal:MEDIAN:SIGMA."
        ),
    )
    p.add_argument("experiment", metavar="EXPERIMENT", help="exp_flat or exp_curved")
    p.add_argument("--n", type=int, default=200, help="runs (default: %(default)s)")
    p.add_argument(
        "--seed", type=int, default=0, help="seed of the random draws (default: %(default)s)"
    )
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="FIELD=KIND:A:B",
        help="an uncertain parameter, e.g. ke=lognormal:1e5:0.5 (N/m) or "
        "friction=uniform:0.5:2 (x the toolbox's friction); repeat for more",
    )
    p.add_argument("--out", default="montecarlo", help="output folder (default: %(default)s/)")
    _readme_argument(p, "montecarlo")
    _sweep_arguments(p, "OUT/EXPERIMENT_seedS.store.csv")
    p.set_defaults(func=_cmd_montecarlo)

    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, TypeError) as exc:
        print(f"fti-analysis: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a file system failure past the checks: no traceback either
        print(f"fti-analysis: error: {exc}", file=sys.stderr)
        return 2
    except ImportError as exc:  # an optional part not installed (the dask extra)
        print(f"fti-analysis: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("fti-analysis: interrupted; finished runs are kept in the store", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
