"""skillpaper.book.verdicts.ablation_page: the β table of a made-up sweep (the means against
the sweep's own steps, one row per β in order, the CI around the mean) and the words of the
converge cells."""

from __future__ import annotations

import math
import re

import numpy as np
from conftest import SWEEP_WOBBLE, fake_sweep

from skillpaper.book.verdicts.ablation_page import (
    beta_shown,
    beta_table,
    converge_cell,
    converge_change,
)

#: Proposed-method levels of three β variants, given out of β order.
LEVELS = {1.5: 40, 0.5: 60, -0.5: 90}


def _sweep():
    betas = list(LEVELS)
    return fake_sweep(
        [[130, 80, LEVELS[b]] for b in betas], field="beta", values=betas, episodes=60
    )


def test_beta_table_means_are_the_sweeps_steps_in_beta_order():
    table = beta_table(_sweep())
    assert table.index.name == "beta" and list(table.index) == sorted(LEVELS)
    for beta, level in LEVELS.items():
        expected = level + 3 * SWEEP_WOBBLE.mean()  # the proposed method is the third learner
        row = table.loc[beta]
        assert math.isclose(row["mean"], expected, rel_tol=1e-12), beta
        assert math.isclose(row["mean_last50"], expected, rel_tol=1e-12), beta
        assert row["ci_low"] <= row["mean"] <= row["ci_high"] and row["ci_low"] < row["ci_high"]
        assert re.fullmatch(rf"\d+ of {len(SWEEP_WOBBLE)}", row["converged"]), row["converged"]


def test_beta_shown_is_one_text_row_per_beta():
    sweep = _sweep()
    shown, table = beta_shown(sweep), beta_table(sweep)
    assert list(shown.index) == ["β = -0.5", "β = 0.5", "β = 1.5"]
    assert shown.shape == (3, 4)
    for label, (_, row) in zip(shown.index, table.iterrows(), strict=True):
        cell = shown.loc[label, "mean steps, all episodes (95 % percentile CI)"]
        assert cell == f"{row['mean']:.1f} ({row['ci_low']:.1f}–{row['ci_high']:.1f})"
        assert shown.loc[label, "trials converged"] == row["converged"]


def test_converge_cell_and_change():
    assert converge_cell(12.4) == "12" and converge_cell(np.nan) == "not computed"
    assert converge_change(10.4, 10.6) == "grow"
    assert converge_change(20.0, 3.0) == "fall"
    assert converge_change(12.0, 12.2) == "stay the same"
