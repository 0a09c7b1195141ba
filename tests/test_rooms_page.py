"""skillpaper.book.verdicts.rooms_page: the four-rooms tables from a made-up study (the means
against the study's own arrays, one test row per case and skill set) and claim 5's table."""

from __future__ import annotations

import numpy as np
import pytest

from skillpaper.analysis import rooms_example as rx
from skillpaper.book.verdicts import rooms_page as rp
from skillpaper.book.verdicts.runs import RoomsRuns

LEVEL = {"proposed": 10, "options": 20, "q_learning": 30, "macro_actions": 15}


def _runs_with_study(seed=3):
    rng = np.random.default_rng(seed)
    study = {
        (g, p, m, k): LEVEL[m] + rng.normal(0, 0.5, (12, 2, 5))
        for g, p in rx.FOUR_ROOMS_CASES for m, k in rx.FOUR_ROOMS_LEARNERS
    }  # fmt: skip
    runs = RoomsRuns("smoke")
    runs.__dict__["study"] = study  # fills the cached property
    return runs, study


def test_four_rooms_means_are_the_studys_means():
    runs, study = _runs_with_study()
    means = rp.four_rooms_means(runs)
    assert list(means.columns) == ["Q-learning", "options", "macro ↘", "proposed ↘", "macro ↗",
                                   "proposed ↗"]  # fmt: skip
    assert len(means) == len(rx.FOUR_ROOMS_CASES)
    columns = {("q_learning", None): "Q-learning", ("options", None): "options",
               ("macro_actions", "down_right"): "macro ↘", ("proposed", "down_right"): "proposed ↘",
               ("macro_actions", "up_right"): "macro ↗", ("proposed", "up_right"): "proposed ↗"}  # fmt: skip
    for row, (g, p) in enumerate(rx.FOUR_ROOMS_CASES):
        assert means.index[row].startswith(g)
        for (m, k), col in columns.items():
            expected = study[g, p, m, k].mean(axis=(1, 2)).mean()
            np.testing.assert_allclose(means.iloc[row][col], expected, rtol=1e-12)


def test_four_rooms_tests_one_row_per_case_and_skill_set():
    runs, _ = _runs_with_study()
    tests = rp.four_rooms_tests(runs)
    assert len(tests) == len(rx.FOUR_ROOMS_CASES) * len(rx.SKILL_SETS)
    assert set(tests.index.get_level_values("skills")) == {"↘", "↗"}
    assert (tests["paper's ordering"] == "holds").all() and (tests["leads macro"] == "yes").all()


def test_intra_shown_formats_the_steps_and_errors():
    runs = RoomsRuns("smoke")
    runs.__dict__["intra"] = {"errors": np.array([0.5, 0.061]), "steps": np.array([5000, 10000])}
    table = rp.intra_shown(runs).data
    assert table.iloc[:, 0].tolist() == ["5,000", "10,000"]
    assert table.iloc[:, 1].tolist() == ["50.0 %", "6.1 %"]


# --- the chapter's claim tables: words from rooms_tables.md, numbers from the entries --------
def _claim_table_numbers(claim: str, outcome: str) -> dict:
    from skillpaper.book.verdicts.registry import REGISTRY

    numbers = dict(REGISTRY[f"rx_claim{claim}"].examples[outcome])
    if claim == "4":
        numbers["g1_decades"] = "505 / 42 / 51; 61 / 31 / 36"
    return numbers


@pytest.mark.parametrize("claim", ["1", "2", "3", "4"])
@pytest.mark.parametrize("outcome", ["yes", "no"])
def test_claim_tables_say_each_condition_in_words_and_numbers(claim, outcome):
    """One row per condition of the entry, in its order; the verdict is the condition's; the
    "ours" cell is words and numbers (never True/False or a list) holding the entry's numbers."""
    from skillpaper.book.verdicts import rooms_claims
    from skillpaper.book.verdicts import rooms_page as rp

    numbers = _claim_table_numbers(claim, outcome)
    keys = getattr(rooms_claims, f"C{claim}_KEYS")
    table = rp.claim_frame(claim, numbers)
    assert list(table.columns) == ["Sutton, Precup & Singh (1999)", "ours", "verdict"]
    assert len(table) == len(keys)
    for key, row in zip(keys, table.itertuples(index=False), strict=True):
        assert row.verdict == ("holds" if numbers[key] else "does not hold"), (claim, key)
        assert row.ours not in ("True", "False") and "[" not in row.ours, (claim, key)
        assert "{" not in row.ours and row.ours.strip(), (claim, key)
    ours = " ".join(table["ours"])
    n = numbers
    checks = {"1": lambda: [f"in {n['n_one']} of the {n['n_steps']}"],
              "2": lambda: [f"{n['all_n']} of the {n['n_free']} states"],
              "3": lambda: [f"{n['close_n']} of the {n['n_free']} states",
                            f"V₃ = {n['corner_v3']:.3f}"],
              "4": lambda: [f"{n['last_h']:.1f}", "505 / 42 / 51"]}  # fmt: skip
    for text in checks[claim]():
        assert text in ours, (claim, text)


def test_claim_table_words_cover_every_condition_and_no_other():
    from skillpaper.book.verdicts import rooms_claims
    from skillpaper.book.verdicts import rooms_page as rp

    words = rp.table_words()
    assert {"yes", "no", "holds", "fails"} <= set(words["words"])
    for claim in "1234":
        block = words[f"rx_claim{claim}"]
        keys = set(getattr(rooms_claims, f"C{claim}_KEYS"))
        assert {p.split(":")[1] for p in block} == keys, claim
        for key in keys:
            assert f"said:{key}" in block, (claim, key)
            assert f"ours:{key}" in block or {f"ours:{key}:yes", f"ours:{key}:no"} <= set(block)
    with pytest.raises(ValueError, match="claim='5'"):
        rp.claim_frame("5", {})


def test_the_shown_four_rooms_tables_have_no_index_name_row():
    """The page's tables name every column, the case and the skill set included, and have
    no pandas index-name row."""
    runs, _ = _runs_with_study()
    means = rp.four_rooms_means_shown(runs)
    tests = rp.four_rooms_tests_shown(runs)
    assert list(means.data.columns[:2]) == ["goal, moves", "Q-learning"]
    assert list(tests.data.columns[:2]) == ["goal, moves", "skills"]
    for table in (means, tests):
        html = table.to_html()
        assert "index_name" not in html and "blank level0" not in html
