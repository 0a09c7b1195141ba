"""skillpaper.book.verdicts.rooms_page: the four-rooms tables from a made-up study (the means
against the study's own arrays, one test row per case and skill set) and claim 5's table."""

from __future__ import annotations

import numpy as np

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
