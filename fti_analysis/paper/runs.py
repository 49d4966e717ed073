"""The catalogue's runs: every simulation that the figures and claims draw, run once.

Data flows one way: runs -> results -> figures and claims.  The figures
(:mod:`fti_analysis.paper.figures`) and the claims (:mod:`fti_analysis.paper.claims`)
take a mapping of results and never start a simulation; this module computes them.

* A run's name is a key of :data:`fti_analysis.paper.scenarios.SCENARIOS` (a Sec. VII
  scenario), of :data:`fti_analysis.paper.experiments.EXPERIMENTS` (a Sec. VIII
  experiment), or of :data:`VARIANTS` (a scenario with changed fields, e.g. Fig. 4's
  comparison at constant stiffness).
* :func:`run` computes one; :func:`results_for` those of a list, reusing what a cache
  holds.
* :class:`RunCache` keeps results on disk between commands (the CLI's ``figures`` and
  ``claims`` share it): a result is stored under its name, its overrides and a digest
  of the package's source code, so that a changed package never reuses a stale run.
"""

from __future__ import annotations

import hashlib
import pickle
from collections.abc import Callable, Iterable, MutableMapping
from pathlib import Path
from typing import Any

__all__ = ["VARIANTS", "run", "results_for", "RunCache", "code_digest", "run_names", "sweep"]

#: Named variants of scenarios: name -> (scenario, fields changed).
VARIANTS: dict[str, tuple[str, dict]] = {
    # Fig. 4's claim: the eta = 0.05 run of Fig. 3 against one at constant stiffness
    "fig3_eta0.05@ke40000": ("fig3_eta0.05", {"stiffness": "40000"}),
}


def run_names() -> list[str]:
    """Every name :func:`run` knows (scenarios, experiments, variants).

    Examples
    --------
    >>> names = run_names()
    >>> "fig8" in names, "exp_flat" in names, "fig3_eta0.05@ke40000" in names
    (True, True, True)
    """
    from .experiments import EXPERIMENTS
    from .scenarios import SCENARIOS

    return [*SCENARIOS, *EXPERIMENTS, *VARIANTS]


def run(name: str, **overrides: Any):
    """Simulate the run ``name`` (fields of its scenario or experiment changed by ``overrides``).

    Parameters
    ----------
    name : str
        One of :func:`run_names`.
    **overrides
        Passed on, e.g. ``T=0.005`` (a Sec. VII scenario at 200 Hz).

    Returns
    -------
    ScenarioResult or ExperimentResult

    Raises
    ------
    ValueError
        For an unknown name (the message lists the known ones) or a bad override.
    """
    from .experiments import EXPERIMENTS, run_experiment
    from .scenarios import SCENARIOS
    from .scenarios import run as run_scenario

    if not isinstance(name, str):
        raise TypeError(f"name must be a run name (str), got {name!r}")
    if name in EXPERIMENTS:
        return run_experiment(name, **overrides)
    if name in VARIANTS:
        base, changes = VARIANTS[name]
        return run_scenario(base, **{**changes, **overrides})
    if name in SCENARIOS:
        return run_scenario(name, **overrides)
    raise ValueError(f"unknown run {name!r}; known: {', '.join(run_names())}")


def results_for(
    names: Iterable[str],
    cache: MutableMapping | None = None,
    progress: Callable[[str, bool], None] | None = None,
    **overrides: Any,
) -> dict:
    """The results of the runs ``names``, computed once each.

    Parameters
    ----------
    names : iterable of str
        Run names (:func:`run_names`).
    cache : dict or RunCache, optional
        Results already computed: read first, and given the new ones.
    progress : callable, optional
        Called as ``progress(name, cached)`` for each run, before it runs.
    **overrides
        Passed to every run (and part of a :class:`RunCache` key).

    Returns
    -------
    dict
        Run name -> result, for ``names``.
    """
    cache = {} if cache is None else cache
    out = {}
    for name in names:
        key = name if not overrides else (name, tuple(sorted(overrides.items())))
        hit = key in cache
        if progress is not None:
            progress(name, hit)
        if not hit:
            cache[key] = run(name, **overrides)
        out[name] = cache[key]
    return out


def code_digest() -> str:
    """SHA-256 of the package's Python sources: a cached run is reused only with it.

    Examples
    --------
    >>> len(code_digest())
    64
    """
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


class RunCache(MutableMapping):
    """Results on disk, one pickle per run, keyed by name, overrides and :func:`code_digest`.

    Parameters
    ----------
    folder : str or Path
        Where the files live (created when the first result is stored).

    Notes
    -----
    Pickles are only read from the folder this process was given; a file whose code
    digest differs is never read (its name differs), so editing the package makes
    every run afresh.  ``clear()`` deletes this digest's files.

    Examples
    --------
    >>> import tempfile
    >>> cache = RunCache(tempfile.mkdtemp())
    >>> cache["fig8"] = {"a": 1}
    >>> "fig8" in cache, cache["fig8"], len(cache)
    (True, {'a': 1}, 1)
    """

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.digest = code_digest()[:16]

    def _path(self, key) -> Path:
        text = key if isinstance(key, str) else repr(key)
        tag = hashlib.sha256(text.encode()).hexdigest()[:16]
        safe = "".join(c if c.isalnum() or c in "._-" else "_" for c in str(text))[:60]
        return self.folder / f"{safe}-{tag}-{self.digest}.pkl"

    def __contains__(self, key) -> bool:
        return self._path(key).exists()

    def __getitem__(self, key):
        path = self._path(key)
        if not path.exists():
            raise KeyError(key)
        with path.open("rb") as fh:
            return pickle.load(fh)  # noqa: S301 (our own files, digest-checked names)

    def __setitem__(self, key, value) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        path = self._path(key)
        tmp = path.with_suffix(".tmp")
        with tmp.open("wb") as fh:
            pickle.dump(value, fh, protocol=pickle.HIGHEST_PROTOCOL)
        tmp.replace(path)  # atomic: an interrupted write leaves no half file

    def __delitem__(self, key) -> None:
        path = self._path(key)
        if not path.exists():
            raise KeyError(key)
        path.unlink()

    def _files(self) -> list[Path]:
        if not self.folder.exists():
            return []
        return sorted(self.folder.glob(f"*-{self.digest}.pkl"))

    def __iter__(self):
        # the keys are hashed into the names: iterate over the files' stems
        return iter(p.stem for p in self._files())

    def __len__(self) -> int:
        return len(self._files())

    def clear(self) -> None:
        for p in self._files():
            p.unlink()


def sweep(fn, params, **options):
    """:func:`fti_analysis.sweep.run_sweep` of a catalogue run function, its rows keyed by
    :func:`code_digest` (so that a store's rows of other code are not reused).

    Parameters
    ----------
    fn : callable
        A module-level run function (``experiments.sensitivity_row``,
        ``montecarlo.experiment_row``, :func:`run`).
    params : sequence of mapping
        Its keyword arguments, one mapping per run.
    **options
        ``client``, ``workers``, ``store``, ``progress`` ... of ``run_sweep``.

    Returns
    -------
    fti_analysis.sweep.SweepResult
    """
    from ..sweep import run_sweep

    return run_sweep(fn, params, version=code_digest()[:16], **options)
