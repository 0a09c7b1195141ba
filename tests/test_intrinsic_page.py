"""skillpaper.book.verdicts.intrinsic_page: the intrinsic-reward chapter at smoke scale (the
book's own runs, read from the cache): its counts and mean steps against the sweeps' own
arrays, one table row per ablation and one per number of skills and learner."""

from __future__ import annotations

import numpy as np
import pytest

from skillpaper.book.sweep_grids import INTRINSIC_GRID, SKILLS_GRID
from skillpaper.book.verdicts.intrinsic_page import intrinsic_page
from skillpaper.book.verdicts.runs import BookRuns


@pytest.fixture(scope="module")
def page():
    runs = BookRuns("smoke")
    return runs, intrinsic_page(runs)


def _proposed_mean(res) -> float:
    """Mean over trials of each trial's mean steps, written out from the steps array."""
    return float(res.steps[res.index("proposed")].mean(axis=(1, 2)).mean())


def test_the_numbers_are_the_sweeps_means(page):
    runs, (out, _, _) = page
    sweep = runs.sweep("intrinsic")
    assert out["intrinsic_n_variants"] == len(INTRINSIC_GRID) + len(SKILLS_GRID)
    assert out["n_ablations"] == len(INTRINSIC_GRID) - 1
    assert 0 <= out["n_sig_holm"] <= out["n_sig_raw"] <= out["n_ablations"]
    for key, changes in (("s_base", {}), ("s_rp0", {"r_p": 0.0}), ("s_rho100", {"rho": 100.0}),
                         ("s_random", {"skill_source": "random"})):  # fmt: skip
        expected = _proposed_mean(sweep.results[sweep.index(**changes)])
        assert out[key] == pytest.approx(expected, rel=1e-12), key
    base = runs.results
    assert out["q_mean"] == pytest.approx(base.steps[base.index("q_learning")].mean())
    assert out["intrinsic_skill_M"] == pytest.approx(np.mean(base.skill_M))


def test_the_tables_have_a_row_per_variant(page):
    _, (_, figures, tables) = page
    assert len(tables["ablations"]) == len(INTRINSIC_GRID)
    assert len(tables["skills"]) == 2 * len(SKILLS_GRID)  # options and proposed
    assert {"fig_intrinsic_ablation", "fig_fig11_variants"} <= set(figures)
