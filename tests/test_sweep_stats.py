"""The statistics of a sweep (skillpaper.analysis.sweep_stats) on hand-made sweeps whose
answers are known: per-variant means and intervals, each variant against a reference (paired,
Holm-adjusted), and the paper's ordering in every variant."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SWEEP_WOBBLE as WOBBLE
from conftest import fake_sweep
from scipy import stats as sps

from skillpaper.analysis.stats import bootstrap_ci, holm
from skillpaper.analysis.sweep_stats import ordering, summary, versus

TRIALS = 6


def test_summary_means_and_intervals_per_variant_and_method():
    sw = fake_sweep([(100, 50, 20), (100, 60, 40)])
    table = summary(sw, n_resamples=999)
    assert list(table.columns) == [
        "variant", "label", "beta", "method", "n", "mean", "ci_low", "ci_high",
    ]  # fmt: skip
    assert len(table) == 6 and (table["n"] == TRIALS).all()
    row = table[(table.variant == 1) & (table.method == "options")].iloc[0]
    assert row["mean"] == pytest.approx(60 + 2 * WOBBLE.mean())
    assert row["ci_low"] < row["mean"] < row["ci_high"]
    assert row["label"] == "beta=1.5" and row["beta"] == 1.5


def test_summary_intervals_are_the_books_one_ci_method():
    """A sweep's interval is the one every other page shows for the same trials: the
    percentile bootstrap of stats.bootstrap_ci, so one mean never has two CIs."""
    sw = fake_sweep([(100, 50, 20)])
    rng = np.random.default_rng(3)
    sw.frame["mean_steps"] += rng.normal(0, 5, len(sw.frame))
    table = summary(sw, n_resamples=999, seed=4)
    for _, row in table.iterrows():
        data = sw.frame.query(f"method == '{row['method']}'")["mean_steps"].to_numpy()
        lo, hi = bootstrap_ci(data, n_resamples=999, seed=4)
        assert (row["ci_low"], row["ci_high"]) == (lo, hi)


def test_summary_of_a_constant_statistic_is_a_point():
    sw = fake_sweep([(100, 50, 20)])
    sw.frame["mean_steps"] = 7.0
    table = summary(sw, n_resamples=99)
    assert (table["ci_low"] == 7.0).all() and (table["ci_high"] == 7.0).all()


def test_versus_is_paired_against_the_reference_and_holm_adjusted():
    sw = fake_sweep([(100, 50, 20), (100, 50, 21), (100, 50, 30)])
    table = versus(sw, reference=0, method="proposed")
    assert table["diff"].tolist() == pytest.approx([0.0, 1.0, 10.0])
    # the reference against itself: difference 0 (p = 1), left out of the Holm family
    assert table.loc[0, "p"] == 1.0 and np.isnan(table.loc[0, "p_holm"])
    # common random numbers: every trial moves by the same amount, so p = 0 (t infinite)
    assert table.loc[1, "p"] == 0.0 and table.loc[2, "p"] == 0.0
    noisy = fake_sweep([(100, 50, 20), (100, 50, 20)])
    noisy.frame.loc[(noisy.frame.variant == 1) & (noisy.frame.method == "proposed"),
                    "mean_steps"] += np.array([1.0, -1.0, 2.0, 0.0, 1.0, 3.0])  # fmt: skip
    t = versus(noisy)
    x = noisy.frame.query("variant == 1 and method == 'proposed'")["mean_steps"].to_numpy()
    y = noisy.frame.query("variant == 0 and method == 'proposed'")["mean_steps"].to_numpy()
    assert t.loc[1, "p"] == pytest.approx(sps.ttest_rel(x, y).pvalue)
    assert t.loc[1, "p_holm"] == pytest.approx(t.loc[1, "p"])  # one comparison: unchanged


def test_versus_refuses_a_method_the_sweep_did_not_run():
    sw = fake_sweep([(100, 50, 20)])
    with pytest.raises(ValueError, match=r"variant 'beta=0.5' has no runs of 'macro_actions'"):
        versus(sw, method="macro_actions")


def test_ordering_holds_only_when_ordered_and_every_pair_significant():
    # means (level + (i + 1) 2.5): variant 1 has options below proposed; variant 2 is in
    # order (32.5 > 31 > 27.5) but options - proposed = 5 - wobble varies too much for p < 0.001
    sw = fake_sweep([(100, 50, 20), (100, 20, 50), (30, 26, 20)])
    table = ordering(sw)
    assert table["ordered"].tolist() == [True, False, True]
    assert table["holds"].tolist() == [True, False, False]
    pcols = ["p_proposed_options", "p_proposed_q_learning", "p_options_q_learning"]
    assert set(pcols) <= set(table.columns)
    adjusted = holm(table[pcols].to_numpy())
    np.testing.assert_allclose(
        table[[f"p_holm_{c[2:]}" for c in pcols]].to_numpy(), adjusted, equal_nan=True
    )
    assert table["holds_holm"].tolist() == [True, False, False]


def test_ordering_refuses_a_variant_without_a_method():
    sw = fake_sweep([(100, 50, 20)])
    sw.frame = sw.frame[sw.frame["method"] != "options"]
    with pytest.raises(ValueError, match=r"variant 'beta=0.5' has no runs of \['options'\]"):
        ordering(sw)
