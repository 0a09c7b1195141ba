"""The scorecard (skillpaper.scorecard) on tiny hand-made Results whose marks are known."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from skillpaper import scorecard as sc
from skillpaper.config import PaperConfig
from skillpaper.engine.protocol import METHODS
from skillpaper.results import Results
from skillpaper.stats import claim_checks

EPISODES = 300
TRIALS = 8


def make_results(levels, intrinsic=None, skill_lengths=None, episodes=EPISODES) -> Results:
    """Results in which method i, trial j takes ``levels[i][j]`` steps in every episode and
    the proposed method's r_int per episode of trial j is ``intrinsic[j]``."""
    levels = np.asarray(levels, dtype=np.int32)
    m, t = levels.shape
    steps = np.broadcast_to(levels[:, :, None, None], (m, t, 1, episodes)).copy()
    intr = np.full(steps.shape, np.nan)
    if intrinsic is not None:
        intr[METHODS.index("proposed"), :, 0, :] = intrinsic
    if skill_lengths is None:
        skill_lengths = np.full((t, 5), 8)
    skill_lengths = np.asarray(skill_lengths, dtype=np.int32)
    return Results(
        config=PaperConfig().replace(episodes=episodes),
        methods=METHODS,
        seed=0,
        steps=steps,
        returns=-0.1 * steps,
        collisions=np.zeros_like(steps),
        intrinsic=intr,
        executions=np.ones_like(steps),
        shortest_path=np.full(t, 28, dtype=np.int32),
        skill_lengths=skill_lengths,
        skill_M=np.ones(skill_lengths.shape),
    )


def ramp(plateau: float, episodes: int = EPISODES, trials: int = TRIALS) -> np.ndarray:
    """r_int rising linearly by about 0.5 until episode ``plateau``, flat after; a small
    per-trial offset and rise keep the paired tests defined."""
    e = np.arange(episodes)
    j = np.arange(trials)[:, None]
    return 1.0 + 0.01 * j + 0.5 * (1 + 0.05 * j) * np.minimum(e, plateau) / plateau


def paper_order(noise: int = 0) -> np.ndarray:
    """Q-learning 130, options 80, proposed 35 steps (+ a per-trial wobble)."""
    wobble = noise * (np.arange(TRIALS) % 3)
    return np.array([130 + wobble, 80 + 2 * wobble, 35 + wobble])


def marks(card: pd.DataFrame) -> dict[str, str]:
    return dict(zip(card["claim"], card["mark"], strict=True))


# --- Figs. 3-4 ---------------------------------------------------------------------------
FEATURE_CLAIMS = 6  # M1 = M2, three relations, printed signs, printed magnitudes


def test_feature_rows_relations_hold_and_printed_values_do_not():
    # |M1 - M3| = 2 > |M1 - M4| = 0.5; |M1 - M4| = 0.5 < |M3 - M4| = 1.5
    rows = pd.DataFrame(sc.feature_rows({"M1": 1.0, "M2": 1.0, "M3": 3.0, "M4": 1.5}))
    assert len(rows) == FEATURE_CLAIMS
    assert list(rows["mark"][:3]) == [sc.REPRODUCED] * 3
    assert rows["mark"][3] == sc.NOT_REPRODUCED  # the reversed second relation
    # M >= 0 cannot carry the printed negative signs; |M| is far below the printed 30-70.
    assert list(rows["mark"][4:]) == [sc.NOT_REPRODUCED] * 2


def test_feature_rows_fail_when_relations_fail():
    # |M1 - M3| = 0.2 < |M1 - M4| = 2; |M1 - M4| = 2 > |M3 - M4| = 1.8
    rows = pd.DataFrame(sc.feature_rows({"M1": 1.0, "M2": 1.1, "M3": 1.2, "M4": 3.0}))
    assert list(rows["mark"][:4]) == [sc.NOT_REPRODUCED] * 3 + [sc.REPRODUCED]


def test_feature_rows_printed_values_reproduce_themselves():
    rows = pd.DataFrame(sc.feature_rows(sc.PRINTED_M))
    # The paper's own numbers break its second inequality: |M1 - M4| = 30.62 > |M3 - M4| = 8.60
    expected = [sc.REPRODUCED, sc.REPRODUCED, sc.NOT_REPRODUCED, sc.REPRODUCED]
    assert list(rows["mark"]) == expected + [sc.REPRODUCED] * 2
    assert "30.62 and 8.60 (inconsistent)" in rows["paper_says"][2]
    assert "30.62 and 8.60 (consistent)" in rows["paper_says"][3]
    half = {k: v / 1.5 for k, v in sc.PRINTED_M.items()}  # right signs, magnitudes off by 1.5
    assert sc.feature_rows(half)[-1]["mark"] == sc.PARTLY


def test_feature_rows_grade_the_relations_over_path_variants():
    M = {"M1": 1.0, "M2": 1.0, "M3": 3.0, "M4": 1.5}  # first relation holds on our paths
    sweep = pd.DataFrame(
        {
            "first": [True, False, False],
            "second_printed": [True, True, False],
            "second_numbers": [False, False, False],
        }
    )
    first, printed, numbers = sc.feature_rows(M, sweep)[1:4]
    assert first["mark"] == sc.PARTLY and "33 % of 3 path variants" in first["we_find"]
    assert printed["mark"] == sc.REPRODUCED
    assert numbers["mark"] == sc.NOT_REPRODUCED
    sweep["second_numbers"] = True
    assert sc.feature_rows(M, sweep)[3]["mark"] == sc.PARTLY  # fails on ours, holds in most


# --- skills ------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "share, mark", [(1.0, sc.REPRODUCED), (0.6, sc.PARTLY), (0.2, sc.NOT_REPRODUCED)]
)
def test_skill_rows_share_of_shortest_skills(share, mark):
    lengths = np.full((TRIALS, 5), 10)
    lengths.flat[: int(round(share * lengths.size))] = 8  # 2 (5 - 1) moves: optimal
    res = make_results(paper_order(), skill_lengths=lengths)
    (row,) = sc.skill_rows(res)
    assert row["mark"] == mark


# --- order, convergence and significance -----------------------------------------------
def test_paper_order_is_reproduced():
    res = make_results(paper_order(noise=3), intrinsic=ramp(200))
    card = sc.scorecard(res)
    got = marks(card)
    for claim in (
        "Q-learning is the slowest",
        "The proposed method is the fastest",
        "Options lie between the two",
    ):
        assert got[claim] == sc.REPRODUCED
    sig = card[card["claim"].str.startswith("Paired t-test")]
    assert len(sig) == 3 and (sig["mark"] == sc.REPRODUCED).all()
    assert list(card.columns) == list(sc.COLUMNS)


def test_reversed_order_is_not_reproduced_and_does_not_raise():
    res = make_results(paper_order(noise=3)[::-1], intrinsic=ramp(200))
    got = marks(sc.scorecard(res))
    assert got["Q-learning is the slowest"] == sc.NOT_REPRODUCED
    assert got["The proposed method is the fastest"] == sc.NOT_REPRODUCED
    assert got["Options lie between the two"] == sc.NOT_REPRODUCED
    # still significantly different: the p < 0.001 rows do not care about the direction
    sig = [m for c, m in got.items() if c.startswith("Paired t-test")]
    assert sig == [sc.REPRODUCED] * 3


def test_right_order_without_significance_is_partly():
    # proposed vs options: mean difference 0.5 steps, trial differences +3 / -2
    levels = paper_order()
    levels[2] = levels[1] + np.where(np.arange(TRIALS) % 2, 2, -3)
    got = marks(sc.scorecard(make_results(levels, intrinsic=ramp(200))))
    assert got["The proposed method is the fastest"] == sc.PARTLY
    assert got["Options lie between the two"] == sc.PARTLY
    assert got["Q-learning is the slowest"] == sc.REPRODUCED
    assert got["Paired t-test options vs proposed: p < 0.001"] == sc.NOT_REPRODUCED


def test_significance_between_the_thresholds_is_partly():
    # options vs proposed: differences 4 +- 4 over 8 trials -> 0.001 < p < 0.05
    levels = paper_order()
    levels[2] = levels[1] - 4 - 4 * np.where(np.arange(TRIALS) % 2, 1, -1)
    levels[2, 0] += 1
    rows = sc.significance_rows(make_results(levels))
    p = {r["claim"]: r for r in rows}["Paired t-test options vs proposed: p < 0.001"]
    assert p["mark"] == sc.PARTLY


def test_convergence_rows_follow_episodes_to_converge():
    # the shortest path is 28: proposed at 30 steps converges at once, the others never
    levels = paper_order()
    levels[2] = 30 + np.arange(TRIALS) % 2
    rows = sc.convergence_rows(make_results(levels))
    assert [r["mark"] for r in rows] == [sc.REPRODUCED, sc.REPRODUCED]
    levels[2] = 100  # nobody converges: no difference
    rows = sc.convergence_rows(make_results(levels))
    assert [r["mark"] for r in rows] == [sc.NOT_REPRODUCED, sc.NOT_REPRODUCED]


# --- Fig. 11 -----------------------------------------------------------------------------
def _intrinsic_marks(intrinsic) -> tuple[str, str]:
    rise, stag = sc.intrinsic_rows(make_results(paper_order(), intrinsic=intrinsic))
    return rise["mark"], stag["mark"]


def test_intrinsic_rise_then_plateau_at_200_is_reproduced():
    assert _intrinsic_marks(ramp(200)) == (sc.REPRODUCED, sc.REPRODUCED)


def test_intrinsic_plateau_much_earlier_is_partly():
    assert _intrinsic_marks(ramp(60)) == (sc.REPRODUCED, sc.PARTLY)


def test_intrinsic_rising_to_the_end_does_not_stagnate():
    assert _intrinsic_marks(ramp(EPISODES)) == (sc.REPRODUCED, sc.NOT_REPRODUCED)


def test_flat_intrinsic_reward_does_not_rise():
    flat = np.ones((TRIALS, EPISODES)) + 0.01 * np.arange(TRIALS)[:, None]
    assert _intrinsic_marks(flat) == (sc.NOT_REPRODUCED, sc.NOT_REPRODUCED)


# --- search space ------------------------------------------------------------------------
def visited(levels, checkpoints=(10, EPISODES)) -> pd.DataFrame:
    """A visited_fraction-like frame: method i, trial j has tried ``levels[i][j]`` of the
    pairs at the last checkpoint (and half of that before)."""
    rows = [
        (m, j, 0, e, 1.0, levels[i][j] * (1 if e == max(checkpoints) else 0.5))
        for i, m in enumerate(METHODS)
        for j in range(len(levels[i]))
        for e in checkpoints
    ]
    return pd.DataFrame(
        rows, columns=["method", "trial", "experiment", "episodes", "cells", "pairs"]
    )


def test_search_rows():
    wobble = 0.01 * (np.arange(TRIALS) % 3)
    (row,) = sc.search_rows(visited([0.99 + wobble / 2, 0.96 + wobble, 0.6 + wobble]))
    assert row["mark"] == sc.REPRODUCED and f"after {EPISODES} episodes" in row["we_find"]
    (row,) = sc.search_rows(visited([0.5 + wobble, 0.96 + wobble, 0.6 + wobble]))
    assert row["mark"] == sc.PARTLY  # fewer than options, more than Q-learning
    (row,) = sc.search_rows(visited([0.5 + wobble, 0.4 + wobble, 0.6 + wobble]))
    assert row["mark"] == sc.NOT_REPRODUCED


# --- agreement with stats.claim_checks ---------------------------------------------------
@pytest.mark.parametrize("plateau", [60, 200, EPISODES])
@pytest.mark.parametrize("flip", [False, True])
def test_marks_refine_claim_checks(plateau, flip):
    levels = paper_order(noise=3)
    res = make_results(levels[::-1] if flip else levels, intrinsic=ramp(plateau))
    card = sc.scorecard(res)
    checks = claim_checks(res)
    holds = dict(zip(checks["claim"], checks["holds"], strict=True))
    got = marks(card)
    pairs = [c for c in got if c.startswith("Paired t-test")]
    pair_holds = [h for c, h in holds.items() if c.endswith("p < 0.001")]
    assert [got[c] == sc.REPRODUCED for c in pairs] == pair_holds
    rises = holds["intrinsic reward per skill execution rises with learning"]
    assert (got["Intrinsic reward rises with learning"] == sc.REPRODUCED) == rises
    stagnates = holds["intrinsic reward stagnates from around episode 200"]
    stag = got["Intrinsic reward stagnates from around episode 200"]
    assert (stag != sc.NOT_REPRODUCED) == stagnates
    for claim, key in (
        ("Q-learning is the slowest", "Q-learning is slowest"),
        ("The proposed method is the fastest", "proposed is fastest"),
        ("Options lie between the two", "options between the two"),
    ):
        if got[claim] == sc.REPRODUCED:
            assert holds[key]
        if not holds[key]:
            assert got[claim] != sc.REPRODUCED


# --- the table ----------------------------------------------------------------------------
def test_counts_and_markdown():
    res = make_results(paper_order(noise=3), intrinsic=ramp(200))
    card = sc.scorecard(res, feature_values={"M1": 1.0, "M2": 1.0, "M3": 3.0, "M4": 1.5})
    counts = sc.mark_counts(card)
    assert set(counts) == {*sc.MARKS, "total"}
    assert sum(counts[m] for m in sc.MARKS) == counts["total"] == len(card)
    text = sc.to_markdown(card)
    lines = text.strip().splitlines()
    assert len(lines) == 2 + len(card)
    assert all(line.count(" | ") == 5 for line in lines[2:])  # no stray pipes in cells
    assert "[Main results](main_results.ipynb)" in text
    assert "[The affine invariant feature](invariant_feature.ipynb)" in text
    unlinked = sc.to_markdown(card, linked=())
    assert "](" not in unlinked and "Main results" in unlinked


def test_rows_reject_unknown_marks_and_chapters():
    with pytest.raises(ValueError, match="mark"):
        sc._row("c", "s", "p", "w", "maybe", "main_results")
    with pytest.raises(ValueError, match="chapter"):
        sc._row("c", "s", "p", "w", sc.REPRODUCED, "appendix")
