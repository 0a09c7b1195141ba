"""skillpaper.book.verdicts.claims: the scorecard rows of the pairs of methods, convergence and
Fig. 11's intrinsic reward, on tiny hand-made Results whose marks are known."""

from __future__ import annotations

import numpy as np
from conftest import EPISODES, TRIALS, make_results, marks, paper_order, ramp

from skillpaper.analysis.stats import paired_tests
from skillpaper.book.presentation import (
    NOT_REPRODUCED,
    PARTLY,
    REPRODUCED,
    format_p,
)
from skillpaper.book.verdicts.claims import (
    convergence_rows,
    intrinsic_rows,
    pair_improvement,
    pair_rows,
)
from skillpaper.book.verdicts.claims_exploration import (
    scorecard,
)
from skillpaper.book.verdicts.rows import COLUMNS

# --- the pairs of methods and convergence ---------------------------------------------------
PAIR_KEYS = ("options_vs_q_learning", "proposed_vs_q_learning", "proposed_vs_options")


def test_paper_order_is_reproduced_with_each_test_once():
    res = make_results(paper_order(noise=3), intrinsic=ramp(200))
    card = scorecard(res)
    got = marks(card)
    assert [got[k] for k in PAIR_KEYS] == [REPRODUCED] * 3
    assert card["key"].is_unique
    assert list(card.columns) == list(COLUMNS)
    # every paired test of the paper's statistic is quoted in exactly one row
    for t in paired_tests(res, "all").itertuples():
        text = format_p(t.p)
        assert sum(text in w for w in card["we_find"]) == 1, text


def test_reversed_order_is_not_reproduced_and_does_not_raise():
    res = make_results(paper_order(noise=3)[::-1], intrinsic=ramp(200))
    got = marks(scorecard(res))
    assert [got[k] for k in PAIR_KEYS] == [NOT_REPRODUCED] * 3


def test_right_order_without_significance_is_partly():
    # proposed vs options: mean difference 0.5 steps, trial differences +3 / -2
    levels = paper_order()
    levels[2] = levels[1] + np.where(np.arange(TRIALS) % 2, 2, -3)
    levels[2] -= 1  # proposed slightly below options on average
    got = marks(scorecard(make_results(levels, intrinsic=ramp(200))))
    assert got["proposed_vs_options"] == PARTLY
    assert got["proposed_vs_q_learning"] == got["options_vs_q_learning"] == REPRODUCED


def test_significance_above_the_papers_level_is_partly():
    # options vs proposed: differences 4 +- 4 over 8 trials -> 0.001 < p < 0.05
    levels = paper_order()
    levels[2] = levels[1] - 4 - 4 * np.where(np.arange(TRIALS) % 2, 1, -1)
    levels[2, 0] += 1
    rows = {r["key"]: r for r in pair_rows(make_results(levels))}
    assert rows["proposed_vs_options"]["mark"] == PARTLY


def test_convergence_rows_follow_episodes_to_converge():
    # the shortest path is 28: proposed at 30 steps converges at once, the others never
    levels = paper_order()
    levels[2] = 30 + np.arange(TRIALS) % 2
    rows = convergence_rows(make_results(levels))
    assert [r["mark"] for r in rows] == [REPRODUCED, REPRODUCED]
    levels[2] = 100  # nobody converges: no difference
    rows = convergence_rows(make_results(levels))
    assert [r["mark"] for r in rows] == [NOT_REPRODUCED, NOT_REPRODUCED]


# --- Fig. 11 -----------------------------------------------------------------------------
def _intrinsic_marks(intrinsic) -> tuple[str, str]:
    rise, stag = intrinsic_rows(make_results(paper_order(), intrinsic=intrinsic))
    return rise["mark"], stag["mark"]


def test_intrinsic_rise_then_plateau_at_200_is_reproduced():
    assert _intrinsic_marks(ramp(200)) == (REPRODUCED, REPRODUCED)


def test_intrinsic_plateau_much_earlier_is_partly():
    assert _intrinsic_marks(ramp(60)) == (REPRODUCED, PARTLY)


def test_intrinsic_rising_to_the_end_does_not_stagnate():
    assert _intrinsic_marks(ramp(EPISODES)) == (REPRODUCED, NOT_REPRODUCED)


def test_flat_intrinsic_reward_does_not_rise():
    flat = np.ones((TRIALS, EPISODES)) + 0.01 * np.arange(TRIALS)[:, None]
    assert _intrinsic_marks(flat) == (NOT_REPRODUCED, NOT_REPRODUCED)


def test_pair_rows_show_the_probability_of_improvement_beside_the_t_test():
    levels = paper_order(noise=1)
    rows = {r["key"]: r for r in pair_rows(make_results(levels))}
    assert "share 1.00 of the trials" in rows["proposed_vs_options"]["we_find"]
    levels[2, :2] = 90  # the proposed method slower than the options in 2 of 8 trials
    rows = {r["key"]: r for r in pair_rows(make_results(levels))}
    assert "share 0.75 of the trials" in rows["proposed_vs_options"]["we_find"]
    assert pair_improvement(make_results(levels), "proposed", "options") == 0.75
