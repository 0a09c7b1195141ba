"""skillpaper.book.verdicts.discussion: the p-value of every pair under other readings of the
paired t-test, against scipy on the hand-made levels, and the Discussion's table of them."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import make_results, paper_order
from scipy import stats as sps

from skillpaper.book.presentation import METHOD_LABELS
from skillpaper.book.verdicts.discussion import p_value_table, p_value_variants
from skillpaper.engine.protocol import METHODS

LEVELS = paper_order(noise=3) + np.array([0, 1, 3, 0, 2, 5, 1, 4])  # [method, trial]


def test_p_value_variants_are_the_tests_on_the_trial_means():
    v = p_value_variants(make_results(LEVELS))
    assert list(zip(v.a, v.b, strict=True)) == [(METHODS[0], METHODS[1]), (METHODS[0], METHODS[2]),
                                                (METHODS[1], METHODS[2])]  # fmt: skip
    for row in v.itertuples(index=False):
        a, b = LEVELS[METHODS.index(row.a)], LEVELS[METHODS.index(row.b)]
        paired = sps.ttest_rel(a, b).pvalue
        assert row._2 == pytest.approx(paired, rel=1e-9)  # "trial, all"
        assert row[v.columns.get_loc("Welch, unpaired")] == pytest.approx(
            sps.ttest_ind(a, b, equal_var=False).pvalue, rel=1e-9
        )
        # one experiment per trial: pairing the experiments is pairing the trials
        assert row[v.columns.get_loc("experiment, all")] == pytest.approx(paired, rel=1e-9)


def test_p_value_table_names_each_pair_and_reading():
    table = p_value_table(make_results(LEVELS))
    assert list(table.index) == [
        f"{METHOD_LABELS[a]} vs {METHOD_LABELS[b]}"
        for a, b in ((METHODS[0], METHODS[1]), (METHODS[0], METHODS[2]), (METHODS[1], METHODS[2]))
    ]
    assert table.columns[0] == "p, trials paired, mean steps (unadjusted)"
    assert "p, Welch, unpaired (unadjusted)" in table.columns and table.shape[1] == 6
