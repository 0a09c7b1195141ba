"""skillpaper.book.verdicts.beta_page: the β chapter's numbers and tables from a made-up β sweep
(every learner flat at a level per β): the means and the best β against the levels, one row
per β, and the check that β = 0 is Q-learning."""

from __future__ import annotations

import re
from types import SimpleNamespace

import pytest
from conftest import SWEEP_WOBBLE, fake_results, fake_sweep

from skillpaper.book.sweep_grids import BETA_GRID
from skillpaper.book.verdicts.beta_page import beta_page
from skillpaper.runs.scale import Scale

BETAS = [v["beta"] for v in BETA_GRID]
#: The proposed method's level at each β (the lowest at β = 1).
LEVEL = {b: 40 + round(20 * abs(b - 1.0)) for b in BETAS}
EPISODES = 60


def _book_runs(base=None):
    sweep = fake_sweep([[130, 80, LEVEL[b]] for b in BETAS], field="beta", values=BETAS,
                       episodes=EPISODES)  # fmt: skip
    base = base or sweep.results[BETAS.index(0.0)]  # β = 0 is Q-learning: the shared run's
    return SimpleNamespace(results=base, sweep={"beta": sweep}.__getitem__,
                           scale=Scale("tiny", len(SWEEP_WOBBLE), 1, EPISODES))  # fmt: skip


def test_the_numbers_are_the_sweeps_levels():
    out, figures, tables = beta_page(_book_runs())
    proposed = {b: LEVEL[b] + 3 * SWEEP_WOBBLE.mean() for b in BETAS}  # third learner's wobble
    assert out["beta_n_variants"] == len(BETAS)
    assert out["best_beta"] == out["best_beta_last"] == "1"
    for key, beta in (("steps_b05", 0.5), ("steps_b0", 0.0), ("steps_bneg", -0.5),
                      ("steps_b4", 4.0), ("last_b025", 0.25), ("early_b2", 2.0)):  # fmt: skip
        assert out[key] == pytest.approx(proposed[beta]), key
    assert re.fullmatch(rf"\d+ of {len(SWEEP_WOBBLE)}", out["conv_n_b05"])
    assert set(figures) == {"fig_beta_curves", "fig_beta_ci", "fig_beta_visits"}
    assert list(tables["beta"].index) == [f"β = {b:g}" for b in sorted(BETAS)]
    assert tables["visits"].index[-1] == f"after {EPISODES} episodes"


def test_beta_zero_must_be_q_learning():
    sweep_base = _book_runs().results
    other = fake_results(sweep_base.steps + 1, config=sweep_base.config)
    with pytest.raises(RuntimeError, match="β = 0 is not Q-learning: the steps differ"):
        beta_page(_book_runs(base=other))
