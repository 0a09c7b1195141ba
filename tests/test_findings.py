"""skillpaper.book.verdicts.findings: a finding follows its input (the certainty of the
improvement on hand-made Results), and the p-value labels every page prints."""

from __future__ import annotations

from conftest import make_results, paper_order

from skillpaper.book.presentation import format_p
from skillpaper.book.verdicts.findings import p_label, p_short
from skillpaper.book.verdicts.registry import REGISTRY


class _Runs:
    def __init__(self, results):
        self.results = results


def _compute(key, runs):
    v = REGISTRY[key].compute(runs)
    return v.text, v.number


def test_improvement_finding_follows_its_input():
    levels = paper_order(noise=1)
    text, number = _compute("improvement_certain", _Runs(make_results(levels)))
    assert number == "P ≥ 1.00"
    levels[2, 0] = 200  # one trial in which the proposed method is the slowest
    text, number = _compute("improvement_certain", _Runs(make_results(levels)))
    assert number != "P ≥ 1.00" and "0.88" in text  # 7 of 8 trials


def test_every_p_value_label_names_its_test_runs_and_adjustment():
    for label in (p_label, p_short):
        assert label(0.0123, 8) == f"{format_p(0.0123)}, paired t-test over 8 trials, unadjusted"
        assert label(1e-9, 30, "Holm") == f"{format_p(1e-9)}, paired t-test over 30 trials, Holm"
