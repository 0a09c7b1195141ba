"""skillpaper.book.verdict_figures: the one-screen verdict's bars (proposed over Q-learning per
goal placement, ordered by angle) and the robust-statistics panels (IQM learning curves), drawn
from made-up tables and hand-made Results and read back off the axes."""

from __future__ import annotations

import matplotlib.colors as mcolors
import numpy as np
import pandas as pd
import pytest
from conftest import make_results, paper_order
from scipy import stats as sps

from skillpaper.book.figures import METHOD_COLORS
from skillpaper.book.presentation import METHOD_LABELS
from skillpaper.book.verdict_figures import figure_robust, figure_verdict
from skillpaper.book.verdicts.stress_tables import LABELS


def test_the_verdict_bars_are_the_ratios_in_angle_order():
    table = pd.DataFrame(
        {LABELS["proposed"]: [30.0, 200.0, 90.0], LABELS["q_learning"]: [120.0, 100.0, 90.0],
         "angle (°)": [0.0, 90.0, 45.0]},
        index=["paper: corner (15,15)", "corner (1,1)", "corner (15,1)"],
    )  # fmt: skip
    fig, alt = figure_verdict(table)
    (ax,) = fig.axes
    bars = sorted(ax.patches, key=lambda b: -b.get_y())  # top to bottom
    ratios = [0.25, 1.0, 2.0]  # by angle: 0°, 45°, 90°
    assert [b.get_x() + b.get_width() for b in bars] == pytest.approx(ratios)
    faster, slower = mcolors.to_rgba(METHOD_COLORS["proposed"]), mcolors.to_rgba("#b3261e")
    assert [b.get_facecolor() for b in bars] == [faster, slower, slower]
    ticks = zip(ax.get_yticks(), ax.get_yticklabels(), strict=True)
    labels = [t.get_text() for _, t in sorted(ticks, key=lambda yt: -yt[0])]  # top to bottom
    assert labels == ["corner (15,15) (0°)", "corner (15,1) (45°)", "corner (1,1) (90°)"]
    assert alt == "one panel"


def test_the_iqm_curves_are_the_iqm_of_the_trials():
    levels = paper_order(noise=3) + np.array([0, 9, 1, 7, 2, 6, 3, 5])
    fig, _ = figure_robust(make_results(levels, episodes=20))
    _, ax_c = fig.axes
    assert [ln.get_label() for ln in ax_c.lines] == list(METHOD_LABELS.values())
    for ln, row in zip(ax_c.lines, levels, strict=True):
        np.testing.assert_allclose(ln.get_ydata(), sps.trim_mean(row, 0.25), rtol=1e-12)
