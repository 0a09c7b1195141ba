"""skillpaper.book.verdicts.claims_exploration: the exploration and ill-fitting-skill rows, and
the whole scorecard counted and rendered as markdown, on hand-made numbers."""

from __future__ import annotations

import numpy as np
import pandas as pd
from conftest import TRIALS, make_results, marks, paper_order, ramp

from skillpaper.book.presentation import (
    BY_CONSTRUCTION,
    MARKS,
    NOT_REPRODUCED,
    PARTLY,
    REPRODUCED,
    mark_html,
    to_markdown,
)
from skillpaper.book.verdicts.claims_exploration import (
    exploration_rows,
    ill_fitting_rows,
    mark_counts,
    scorecard,
)
from skillpaper.engine.protocol import METHODS


# --- exploration and ill-fitting skills --------------------------------------------------
def explore_frame(pairs, r2, half, band) -> pd.DataFrame:
    """An exploration_table-like frame: per method (Q-learning, options, proposed) the value of
    each measure in every trial, plus a small per-trial wobble."""
    rows = []
    for i, m in enumerate(METHODS):
        for t in range(TRIALS):
            w = 0.001 * (t % 3)
            rows.append(dict(method=m, trial=t, cells=1.0, pairs=pairs[i] + w, cells_any=1.0,
                             pairs_any=1.0, half_cells=half[i] + w, start_r2=r2[i] + w,
                             band_share=band[i] + w, band_cells=0.3))  # fmt: skip
    frame = pd.DataFrame(rows)
    frame["method"] = pd.Categorical(frame["method"], categories=list(METHODS))
    return frame


def test_exploration_rows():
    got = marks(pd.DataFrame(exploration_rows(
        explore_frame(pairs=(0.99, 0.96, 0.6), r2=(0.7, 0.5, 0.2), half=(0.4, 0.3, 0.1),
                      band=(0.3, 0.4, 0.6)))))  # fmt: skip
    assert set(got.values()) == {REPRODUCED}
    got = marks(pd.DataFrame(exploration_rows(
        explore_frame(pairs=(0.7, 0.5, 0.6), r2=(0.1, 0.5, 0.2), half=(0.1, 0.3, 0.3),
                      band=(0.5, 0.4, 0.3)))))  # fmt: skip
    assert got["q_exhaustive"] == got["q_isotropic"] == got["selective"] == NOT_REPRODUCED
    assert got["explores_less"] == PARTLY  # fewer pairs than Q-learning, more than options


def test_ill_fitting_rows():
    q = 130 + np.arange(TRIALS) % 3
    good, bad = 60 + np.arange(TRIALS) % 2, 200 + np.arange(TRIALS) % 2
    (row,) = ill_fitting_rows(q, {"random": good, "other_goal": good})
    assert row["mark"] == REPRODUCED
    (row,) = ill_fitting_rows(q, {"random": bad, "other_goal": good})
    assert row["mark"] == PARTLY
    (row,) = ill_fitting_rows(q, {"random": bad, "other_goal": bad})
    assert row["mark"] == NOT_REPRODUCED


# --- the table ----------------------------------------------------------------------------
def test_counts_and_markdown():
    res = make_results(paper_order(noise=3), intrinsic=ramp(200))
    card = scorecard(res, feature_values={"M1": 1.0, "M2": 1.0, "M3": 3.0, "M4": 1.5})
    counts = mark_counts(card)
    assert set(counts) == {*MARKS, "total", "claims"}
    assert sum(counts[m] for m in MARKS) == counts["total"] == len(card)
    assert counts[BY_CONSTRUCTION] == 1  # the printed signs
    assert counts["claims"] == counts["total"] - 1
    text = to_markdown(card)
    lines = text.strip().splitlines()
    assert len(lines) == 2 + len(card)
    assert all(line.count(" | ") == 4 for line in lines[2:])  # no stray pipes in cells
    assert lines[-1].startswith("| C1 |")  # counted apart, after the claims
    assert " <main_results>` (Sec. IV-B" in text
    assert "{doc}`Affinely related paths have equal M <invariant_feature>`" in text
    # every mark is an icon, a colour and a word, naming its row
    for r in card.itertuples():
        assert mark_html(r.mark, r.key) in text
    assert 'data-claim="printed_sign"' in text and "⊘" in text
    unlinked = to_markdown(card, linked=())
    assert "{doc}" not in unlinked and "Affinely related paths" in unlinked
