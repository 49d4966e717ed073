"""Runs -> results -> figures and claims: the catalogue's runs, their cache, and figures and
claims that never start a simulation."""

import numpy as np
import pytest

from fti_analysis.paper import runs
from fti_analysis.paper.figures import make_figure, runs_needed, save_figures


def test_run_knows_scenarios_experiments_and_variants_and_refuses_others():
    res = runs.run("fig3_eta0.05@ke40000", duration=0.5)
    assert res.params["scenario"] == "fig3_eta0.05" and res.params["stiffness"] == "40000"
    with pytest.raises(ValueError, match="unknown run 'fig99'; known: .*fig8.*exp_flat"):
        runs.run("fig99")
    with pytest.raises(TypeError, match="name must be a run name"):
        runs.run(8)


def test_results_for_runs_each_once_and_reuses_the_cache():
    seen = []
    cache: dict = {}
    first = runs.results_for(["fig7", "fig7"], cache=cache, progress=lambda n, c: seen.append(c),
                             duration=0.3)  # fmt: skip
    again = runs.results_for(["fig7"], cache=cache, progress=lambda n, c: seen.append(c),
                             duration=0.3)  # fmt: skip
    assert seen == [False, True, True] and again["fig7"] is first["fig7"]
    assert first["fig7"].t[-1] == pytest.approx(0.3)


def test_the_disk_cache_round_trips_a_result_and_keys_it_by_the_code(tmp_path, monkeypatch):
    res = runs.run("fig8", duration=0.2)
    cache = runs.RunCache(tmp_path)
    assert "fig8" not in cache and len(cache) == 0
    cache["fig8"] = res
    back = runs.RunCache(tmp_path)["fig8"]
    assert np.array_equal(back.f_press, res.f_press)
    np.testing.assert_equal(back.metrics, res.metrics)  # (NaN where undefined)
    assert not list(tmp_path.glob("*.tmp"))  # written atomically
    monkeypatch.setattr(runs, "code_digest", lambda: "f" * 64)  # another package version
    assert "fig8" not in runs.RunCache(tmp_path)
    with pytest.raises(KeyError):
        runs.RunCache(tmp_path)["fig8"]


def test_figures_draw_results_and_never_run_what_is_missing(tmp_path):
    with pytest.raises(ValueError, match=r"fig7 draws the runs \['fig7'\].*results_for"):
        make_figure("fig7", {})
    with pytest.raises(ValueError, match="fig15 draws the runs"):
        save_figures(["fig1", "fig15"], tmp_path, results={})
    assert not list(tmp_path.iterdir())  # checked before anything is written
    assert runs_needed(["fig2", "fig5", "fig8"]) == ["fig2_tdc", "fig2_ct", "fig8"]
    assert make_figure("fig1").axes  # a diagram: no run


def test_claims_need_their_runs_and_the_seed_distribution(section7_runs):
    from fti_analysis.paper.claims import evaluate_claims

    with pytest.raises(ValueError, match="the claims need the runs .*fig2_tdc"):
        evaluate_claims({}, experiments=False)
    with pytest.raises(ValueError, match="seeds: pass the experiments' seed distribution"):
        evaluate_claims({**section7_runs, "exp_flat": 0, "exp_curved": 0})
    mixed = dict(section7_runs, fig8=runs.run("fig8", T=0.005, duration=0.2))
    with pytest.raises(ValueError, match="one controller period"):
        evaluate_claims(mixed, experiments=False)


def test_the_cli_keeps_runs_between_commands(tmp_path, capsys):
    from fti_analysis.cli import main

    args = ["figures", "fig7", "--out", str(tmp_path / "a"), "--cache", str(tmp_path / "c")]
    assert main(args) == 0
    assert "run fig7: simulating" in capsys.readouterr().out
    args[3] = str(tmp_path / "b")
    assert main(args) == 0
    assert "run fig7: cached" in capsys.readouterr().out
    assert (tmp_path / "a" / "fig7.png").read_bytes() == (tmp_path / "b" / "fig7.png").read_bytes()
    assert main(["figures", "fig7", "--out", str(tmp_path / "d"), "--no-cache"]) == 0
    assert "run fig7: simulating" in capsys.readouterr().out
