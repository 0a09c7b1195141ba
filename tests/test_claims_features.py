"""skillpaper.book.verdicts.claims_features: the rows of Figs. 3-4 (the invariant feature's
relations, the printed values) and of the acquired skills, on numbers whose marks are known."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import TRIALS, make_results, marks, paper_order

from skillpaper.analysis.paths import PAPER_M
from skillpaper.book.presentation import (
    BY_CONSTRUCTION,
    NOT_REPRODUCED,
    PARTLY,
    REPRODUCED,
)
from skillpaper.book.verdicts.claims_features import feature_rows, skill_rows

# --- Figs. 3-4 ---------------------------------------------------------------------------
FEATURE_CLAIMS = 5  # M1 = M2, the two relations (the second once), printed signs, magnitudes


def feature_marks(M, sweep=None) -> dict[str, str]:
    return marks(pd.DataFrame(feature_rows(M, sweep)))


def test_feature_rows_relations_and_printed_values():
    # |M1 - M3| = 2 > |M1 - M4| = 0.5; |M1 - M4| = 0.5 < |M3 - M4| = 1.5
    rows = pd.DataFrame(feature_rows({"M1": 1.0, "M2": 1.0, "M3": 3.0, "M4": 1.5}))
    assert len(rows) == FEATURE_CLAIMS and rows["key"].is_unique
    got = marks(rows)
    assert got["equal_M"] == got["first_inequality"] == REPRODUCED
    # scored in the direction of the printed values and the sentence: fails here
    assert got["second_inequality"] == NOT_REPRODUCED
    # M >= 0 cannot carry the printed negative signs (counted apart); |M| is far too small
    assert got["printed_sign"] == BY_CONSTRUCTION
    assert got["printed_magnitude"] == NOT_REPRODUCED


def test_the_second_inequality_is_scored_once_with_its_contradiction():
    rows = pd.DataFrame(feature_rows(PAPER_M)).set_index("key")
    second = rows.loc["second_inequality"]
    assert "30.62 > 8.60" in second["paper_says"] and "contradicts" in second["paper_says"]
    assert second["mark"] == REPRODUCED  # the printed values satisfy their own reading
    assert rows.loc["printed_sign", "mark"] == REPRODUCED  # the printed values are negative
    half = {k: v / 1.5 for k, v in PAPER_M.items()}  # right signs, magnitudes off by 1.5
    assert feature_marks(half)["printed_magnitude"] == PARTLY


def test_feature_rows_fail_when_relations_fail():
    # |M1 - M3| = 0.2 < |M1 - M4| = 2; |M1 - M4| = 2 > |M3 - M4| = 1.8
    got = feature_marks({"M1": 1.0, "M2": 1.1, "M3": 1.2, "M4": 3.0})
    assert got["equal_M"] == got["first_inequality"] == NOT_REPRODUCED
    assert got["second_inequality"] == REPRODUCED


@pytest.mark.parametrize(
    "share, mark", [(1.0, REPRODUCED), (0.9, REPRODUCED), (0.6, PARTLY), (0.2, PARTLY)]
)
def test_a_relation_must_hold_in_most_path_variants(share, mark):
    M = {"M1": 1.0, "M2": 1.0, "M3": 3.0, "M4": 1.5}  # the first relation holds on our paths
    n = 10
    sweep = pd.DataFrame({"first": np.arange(n) < round(share * n), "second_numbers": False})
    assert feature_marks(M, sweep)["first_inequality"] == mark
    # failing on our paths: partly only if it holds in most variants
    M_fail = {"M1": 1.0, "M2": 1.0, "M3": 1.2, "M4": 3.0}
    expected = PARTLY if share >= 0.5 else NOT_REPRODUCED
    assert feature_marks(M_fail, sweep)["first_inequality"] == expected


# --- skills ------------------------------------------------------------------------------
@pytest.mark.parametrize("share, mark", [(1.0, REPRODUCED), (0.6, PARTLY), (0.2, NOT_REPRODUCED)])
def test_skill_rows_share_of_shortest_skills(share, mark):
    lengths = np.full((TRIALS, 5), 10)
    lengths.flat[: int(round(share * lengths.size))] = 8  # 2 (5 - 1) moves: optimal
    res = make_results(paper_order(), skill_lengths=lengths)
    (row,) = skill_rows(res)
    assert row["mark"] == mark
