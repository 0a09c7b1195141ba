"""skillpaper.book.verdicts.main_page: the Main results tables of hand-made Results (every
method flat at a level per trial), their rows and numbers against the levels themselves."""

from __future__ import annotations

import re

import numpy as np
from conftest import make_results, paper_order

from skillpaper.book.presentation import METHOD_LABELS
from skillpaper.book.verdicts.main_page import paired_shown, robust_shown, summary_shown
from skillpaper.engine.protocol import METHODS

LEVELS = paper_order(noise=3)  # [method, trial], METHODS order


def test_summary_shown_gives_each_methods_mean_and_trials():
    shown = summary_shown(make_results(LEVELS))
    assert list(shown.index) == [METHOD_LABELS[m] for m in METHODS]
    for i, m in enumerate(METHODS):
        cell = shown.loc[METHOD_LABELS[m], "mean steps, all episodes (95 % CI)"]
        assert cell.startswith(f"{LEVELS[i].mean():.1f} ("), (m, cell)
        low, high = map(float, re.findall(r"\((\S+)–(\S+)\)", cell)[0])
        assert low <= LEVELS[i].mean() <= high
        assert re.fullmatch(rf"\d+ of {LEVELS.shape[1]}", shown.loc[METHOD_LABELS[m],
                            "trials converged"])  # fmt: skip


def test_paired_shown_is_one_row_per_pair_with_its_mean_difference():
    shown = paired_shown(make_results(LEVELS), "all")
    pairs = [(0, 1), (0, 2), (1, 2)]
    assert list(shown.index) == [f"{METHOD_LABELS[METHODS[a]]} − {METHOD_LABELS[METHODS[b]]}"
                                 for a, b in pairs]  # fmt: skip
    for row, (a, b) in zip(shown.itertuples(index=False), pairs, strict=True):
        assert row[0] == f"{(LEVELS[a] - LEVELS[b]).mean():.1f}"
        assert row[3] == str(LEVELS.shape[1] - 1)  # df = trials - 1


def test_robust_shown_quotes_the_mean_steps():
    shown = robust_shown(make_results(LEVELS))
    assert list(shown.index) == [METHOD_LABELS[m] for m in METHODS]
    assert shown["mean steps"].tolist() == [f"{x:.1f}" for x in LEVELS.mean(axis=1)]
    assert np.all([c.count("(") == 1 for c in shown["IQM steps (95 % CI)"]])
