"""skillpaper.book.verdicts.sensitivity_page: the sensitivity chapter at smoke scale (the book's
own sweep, read from the cache): its mean steps against the sweep's own arrays and one row of
the choices table per choice tried."""

from __future__ import annotations

import pytest

from skillpaper.book.sweep_grids import SENSITIVITY_GRID
from skillpaper.book.verdicts.runs import BookRuns
from skillpaper.book.verdicts.sensitivity_page import sensitivity_page


@pytest.fixture(scope="module")
def page():
    runs = BookRuns("smoke")
    return runs, sensitivity_page(runs)


def _mean(res, method) -> float:
    """Mean over trials of each trial's mean steps, written out from the steps array."""
    return float(res.steps[res.index(method)].mean(axis=(1, 2)).mean())


def test_the_numbers_are_the_sweeps_means(page):
    runs, (out, figures, _) = page
    sweep = runs.sweep("sensitivity")
    assert out["sens_n_variants"] == len(SENSITIVITY_GRID)
    base = sweep.results[sweep.index()]
    assert out["base_prop"] == pytest.approx(_mean(base, "proposed"), rel=1e-12)
    assert out["opt_base"] == pytest.approx(_mean(base, "options"), rel=1e-12)
    exit_only = sweep.results[sweep.index(option_termination="area_exit")]
    assert out["opt_termination"] == pytest.approx(_mean(exit_only, "options"), rel=1e-12)
    assert out["prop_min"] <= out["base_prop"] <= out["prop_max"]
    assert "fig_choices" in figures


def test_the_choices_table_has_a_row_per_choice(page):
    _, (_, _, tables) = page
    others = [v for v in SENSITIVITY_GRID if v and "n_obstacles" not in v]
    assert len(tables["choices"]) == 1 + len(others)
