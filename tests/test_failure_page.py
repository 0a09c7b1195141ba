"""skillpaper.book.verdicts.failure_page: the rival's table with the learners' development
means in front (against the made-up runs' own means), and the mechanism tables of a tiny
diagnostic run as the page shows them."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from skillpaper.analysis import failure
from skillpaper.analysis.stress import GOAL_PLACEMENTS
from skillpaper.book.verdicts.failure_page import mechanism_shown, variant_shown
from skillpaper.runs.scale import Scale

TINY = Scale("smoke", trials=2, experiments=2, episodes=30)


def test_variant_shown_puts_the_development_means_first():
    places = list(GOAL_PLACEMENTS)
    dev = {p: {"proposed": np.array([10.0, 12.0]) + i, "q_learning": np.array([100.0, 90.0]) - i}
           for i, p in enumerate(places)}  # fmt: skip
    rival = pd.DataFrame({"a": np.arange(len(places) + 1.0)}, index=[*places, "all placements"])
    shown = variant_shown(SimpleNamespace(development=dev, macro_variant_table=rival))
    assert list(shown.columns) == ["Q-learning", "proposed", "a"]
    proposed = [11.0 + i for i in range(len(places))]
    assert shown["proposed"].tolist() == pytest.approx([*proposed, np.mean(proposed)])
    q = [95.0 - i for i in range(len(places))]
    assert shown["Q-learning"].tolist() == pytest.approx([*q, np.mean(q)])
    assert shown["a"].tolist() == rival["a"].tolist()  # the rival's own columns unchanged


def test_mechanism_shown_is_both_tables_as_text(tmp_path):
    diag = failure.diagnostic_run(scale=TINY, directory=tmp_path)
    runs = SimpleNamespace(diagnostics={"paper": diag, "control": diag})
    shown = mechanism_shown(runs)
    table = failure.mechanism_table(diag)
    assert list(shown.columns) == list(table.index) and shown.columns.name == "episodes"
    paper, control = "peak intrinsic reward 2 (paper)", "peak intrinsic reward 0 (control)"
    assert len(shown.loc[paper]) == 10 and len(shown.loc[control]) == 5
    assert shown.loc[(paper, "steps")].tolist() == [f"{x:.0f}" for x in table["steps"]]
    assert shown.loc[(control, "corner")].tolist() == [f"{x:.1%}" for x in table["corner"]]
    assert shown.loc[(paper, "b / τ")].tolist() == [f"{x:.2f}" for x in table["b / tau"]]
