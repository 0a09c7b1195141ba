"""The sweep runner: grids, the tidy frame, caching and resume, and a Dask cluster."""

from __future__ import annotations

import importlib

import numpy as np
import pytest
from scipy import stats

from skillpaper.analysis import sweep_stats
from skillpaper.config import PaperConfig
from skillpaper.runs.protocol import run_protocol
from skillpaper.runs.sweep import expand_grid, run_variant, sweep, variant_label

# The module itself (the package may export the function under the same name).
sweep_module = importlib.import_module("skillpaper.runs.sweep")

SMALL = dict(scale="smoke", trials=2, experiments=1, progress=False)
METHODS2 = ("q_learning", "proposed")


def leftovers(directory):
    return [p.name for p in directory.iterdir() if p.suffix != ".npz"]


@pytest.fixture
def count_runs(monkeypatch):
    """Count the calls of run_protocol made by the sweep."""
    calls = []

    def counting(*args, **kwargs):
        calls.append(args[0])
        return run_protocol(*args, **kwargs)

    monkeypatch.setattr(sweep_module, "run_protocol", counting)
    return calls


def test_expand_grid_product_and_list():
    assert expand_grid({"beta": [0, 1], "rho": [3, 10, 30]}) == [
        {"beta": 0, "rho": 3},
        {"beta": 0, "rho": 10},
        {"beta": 0, "rho": 30},
        {"beta": 1, "rho": 3},
        {"beta": 1, "rho": 10},
        {"beta": 1, "rho": 30},
    ]
    assert expand_grid([{}, {"r_p": 0.0}]) == [{}, {"r_p": 0.0}]
    assert variant_label({}) == "base"
    assert variant_label({"beta": 0.5, "rho": 3}) == "beta=0.5, rho=3"
    with pytest.raises(ValueError):
        expand_grid({"beta": []})
    with pytest.raises(ValueError):
        expand_grid([])


def test_unknown_field_is_rejected(tmp_path):
    with pytest.raises(ValueError, match="unknown config field"):
        sweep(grid={"betta": [0.1]}, directory=tmp_path, **SMALL)


def test_frame_matches_results(tmp_path):
    res = sweep(grid=[{}, {"r_p": 0.0, "rho": 3.0}], methods=METHODS2, directory=tmp_path, **SMALL)
    assert len(res) == 2 and res.labels == ["base", "r_p=0.0, rho=3.0"]
    assert res.fields == ["r_p", "rho"]
    f = res.frame
    assert len(f) == 2 * 2 * 2  # variants x methods x trials
    # the base row carries the base config's values of the varied fields
    assert set(f.loc[f.variant == 0, "r_p"]) == {PaperConfig().r_p}
    assert set(f.loc[f.variant == 1, "rho"]) == {3.0}
    r = res.results[1]
    assert r.config.r_p == 0.0 and r.config.episodes == 60  # the scale sets the episodes
    row = f[(f.variant == 1) & (f.method == "proposed") & (f.trial == 1)].iloc[0]
    assert row.mean_steps == r.steps[1, 1].mean()
    assert row.last50_steps == r.steps[1, 1, :, -50:].mean()
    assert row.mean_intrinsic == np.nanmean(r.intrinsic[1, 1])
    q_row = f[(f.variant == 1) & (f.method == "q_learning")].iloc[0]
    assert np.isnan(q_row.mean_intrinsic)
    assert res.curves("steps", "proposed").shape == (2, 2, 60)


def test_same_bits_as_run_protocol(tmp_path):
    res = sweep(grid={"beta": [0.25]}, methods=METHODS2, directory=tmp_path, **SMALL)
    cfg = PaperConfig(beta=0.25, episodes=60)
    assert res.results[0].equals(run_protocol(cfg, METHODS2, trials=2, experiments=1, workers=1))


def test_resume_recomputes_nothing_finished(tmp_path, count_runs):
    sweep(grid={"beta": [0.0]}, methods=METHODS2, directory=tmp_path, **SMALL)
    assert len(count_runs) == 1
    res = sweep(grid={"beta": [0.0, 1.0]}, methods=METHODS2, directory=tmp_path, **SMALL)
    assert len(count_runs) == 2 and count_runs[-1].beta == 1.0  # only the new variant
    assert res.computed == [False, True]
    assert [r.meta["from_cache"] for r in res.results] == [True, False]
    again = sweep(grid={"beta": [0.0, 1.0]}, methods=METHODS2, directory=tmp_path, **SMALL)
    assert len(count_runs) == 2 and again.computed == [False, False]
    assert all(a.equals(b) for a, b in zip(res.results, again.results, strict=True))
    assert leftovers(tmp_path) == []


def test_interrupt_leaves_no_partial_file_and_resumes(tmp_path, monkeypatch):
    calls = []

    def interrupted(config, *args, **kwargs):
        calls.append(config.beta)
        if config.beta == 1.0:
            raise KeyboardInterrupt
        return run_protocol(config, *args, **kwargs)

    monkeypatch.setattr(sweep_module, "run_protocol", interrupted)
    with pytest.raises(KeyboardInterrupt):
        sweep(grid={"beta": [0.0, 1.0, 2.0]}, methods=METHODS2, directory=tmp_path, **SMALL)
    assert len(list(tmp_path.glob("*.npz"))) == 1 and leftovers(tmp_path) == []
    monkeypatch.setattr(sweep_module, "run_protocol", run_protocol)
    res = sweep(grid={"beta": [0.0, 1.0, 2.0]}, methods=METHODS2, directory=tmp_path, **SMALL)
    assert res.computed == [False, True, True]


def test_interrupted_save_leaves_no_temp_file(tmp_path, monkeypatch):
    """Ctrl-C while the file is being written: Results.save removes its temporary file."""

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(np, "savez", boom)
    with pytest.raises(KeyboardInterrupt):
        sweep(grid={"beta": [0.0]}, methods=("q_learning",), directory=tmp_path, **SMALL)
    assert list(tmp_path.iterdir()) == []


def test_run_variant_is_plain_data():
    res = run_variant(PaperConfig(episodes=20).to_dict(), ["q_learning"], 1, 1, 0)
    assert res.steps.shape == (1, 1, 1, 20) and res.meta["elapsed_seconds"] >= 0


def test_ordering_uses_paired_t_tests(tmp_path):
    res = sweep(grid=[{}], directory=tmp_path, scale="smoke", trials=3, experiments=1)
    table = sweep_stats.ordering(res)
    wide = res.frame.pivot(index="trial", columns="method", values="mean_steps")
    p = stats.ttest_rel(wide["proposed"], wide["options"]).pvalue
    assert table.loc[0, "p_proposed_options"] == pytest.approx(p)
    assert table.loc[0, "holds"] == (
        table.loc[0, "ordered"]
        and max(
            table.loc[0, ["p_proposed_options", "p_proposed_q_learning", "p_options_q_learning"]]
        )
        < 0.001
    )
    summ = sweep_stats.summary(res, n_resamples=200)
    assert list(summ.columns[-4:]) == ["n", "mean", "ci_low", "ci_high"]
    assert (summ.ci_low <= summ["mean"]).all() and (summ["mean"] <= summ.ci_high).all()


def test_dask_cluster_gives_the_same_bits(tmp_path):
    distributed = pytest.importorskip("distributed")
    grid = {"beta": [0.0, 2.0], "n_obstacles": [15, 30]}
    local = sweep(grid=grid, methods=METHODS2, directory=tmp_path / "local", **SMALL)
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=40,
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = sweep(
            grid=grid,
            methods=METHODS2,
            directory=tmp_path / "dask",
            executor=client.get_executor(),
            **SMALL,
        )
    assert remote.computed == [True] * 4
    assert all(a.equals(b) for a, b in zip(local.results, remote.results, strict=True))
    cols = [c for c in local.frame.columns]
    assert local.frame[cols].equals(remote.frame[cols])
    assert leftovers(tmp_path / "dask") == [] and len(list((tmp_path / "dask").iterdir())) == 4


def test_progress_silent_when_not_interactive(tmp_path, capsys):
    kwargs = {**SMALL, "progress": None}
    sweep(grid={"beta": [0.5]}, methods=("q_learning",), directory=tmp_path, **kwargs)
    assert capsys.readouterr().err == ""


def test_versus_is_paired_against_the_reference(tmp_path):
    res = sweep(grid={"beta": [0.5, 2.0]}, methods=("proposed",), directory=tmp_path, **SMALL)
    table = sweep_stats.versus(res, reference=0)
    assert table.loc[0, "diff"] == 0 and table.loc[0, "p"] == 1.0
    x = res.frame[res.frame.variant == 1].sort_values("trial").mean_steps.to_numpy()
    y = res.frame[res.frame.variant == 0].sort_values("trial").mean_steps.to_numpy()
    assert table.loc[1, "diff"] == pytest.approx((x - y).mean())


def test_visited_fraction_grows_and_is_a_fraction():
    from skillpaper.analysis.exploration import visited_fraction

    run = run_protocol(
        PaperConfig(episodes=20), ("q_learning", "proposed"), trials=1, experiments=1, workers=1
    )
    frame = visited_fraction(run, checkpoints=(1, 5, 20))
    assert len(frame) == 2 * 3
    assert ((frame.pairs >= 0) & (frame.pairs <= frame.cells) & (frame.cells <= 1)).all()
    for _, g in frame.groupby("method", observed=True):
        assert (
            np.diff(g.sort_values("episodes")[["cells", "pairs"]].to_numpy(), axis=0) >= 0
        ).all()


def test_holm_columns_of_ordering_and_versus(tmp_path):
    from skillpaper.analysis.stats import holm

    res = sweep(grid={"beta": [0.5, 2.0, 0.0]}, directory=tmp_path, **SMALL)
    table = sweep_stats.ordering(res)
    pcols = ["p_proposed_options", "p_proposed_q_learning", "p_options_q_learning"]
    adjusted = holm(table[pcols].to_numpy())  # one family: every pair of every variant
    np.testing.assert_allclose(table[[f"p_holm_{c[2:]}" for c in pcols]].to_numpy(), adjusted)
    assert (table[[f"p_holm_{c[2:]}" for c in pcols]].to_numpy() >= table[pcols].to_numpy()).all()
    expect = table["ordered"] & (table[[f"p_holm_{c[2:]}" for c in pcols]] < 0.001).all(axis=1)
    assert table["holds_holm"].tolist() == expect.tolist()
    vs = sweep_stats.versus(res, reference=0)
    assert np.isnan(vs.loc[0, "p_holm"])
    np.testing.assert_allclose(vs.loc[1:, "p_holm"], holm(vs.loc[1:, "p"].to_numpy()))
