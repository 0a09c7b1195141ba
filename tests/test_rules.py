"""skillpaper.book.verdicts.rules: every decision rule gives each of its outcomes on numbers
made up for the test."""

from __future__ import annotations

import pytest

from skillpaper.book.verdicts import rules as R


def test_rules_give_every_outcome():
    assert R.fewer_significant(dict(fast=1, slow=2, p=1e-5), alpha=1e-3) == R.REPRODUCED
    assert R.fewer_significant(dict(fast=1, slow=2, p=0.5), alpha=1e-3) == R.PARTLY
    assert R.fewer_significant(dict(fast=3, slow=2, p=1e-5), alpha=1e-3) == R.NOT_REPRODUCED
    assert R.share_at_least(dict(share=0.96), full=0.95, part=0.8) == R.REPRODUCED
    assert R.share_at_least(dict(share=0.9), full=0.95, part=0.8) == R.PARTLY
    assert R.share_at_least(dict(share=0.5), full=0.95, part=0.8) == R.NOT_REPRODUCED
    assert R.ratios_near_one(dict(ratios=[1.01, 0.99]), close=0.05, factor=2) == R.REPRODUCED
    assert R.ratios_near_one(dict(ratios=[1.5, 0.99]), close=0.05, factor=2) == R.PARTLY
    assert R.ratios_near_one(dict(ratios=[0.1]), close=0.05, factor=2) == R.NOT_REPRODUCED
    assert (
        R.relation(dict(holds=True, share=None), robust_share=0.9, partial_share=0.5)
        == R.REPRODUCED
    )
    assert R.relation(dict(holds=False, share=0.6), robust_share=0.9, partial_share=0.5) == R.PARTLY
    assert (
        R.relation(dict(holds=False, share=0.1), robust_share=0.9, partial_share=0.5)
        == R.NOT_REPRODUCED
    )
    assert R.same_sign(dict(same=False)) == R.BY_CONSTRUCTION
    st = dict(slope_early=1.0, slope_late=0.05, p=1e-4, onset=190, paper_onset=200, episodes=300)
    assert R.stagnates(st, alpha=0.05, flat=0.1, tolerance=50) == R.REPRODUCED
    assert R.stagnates({**st, "onset": 60}, alpha=0.05, flat=0.1, tolerance=50) == R.PARTLY
    assert R.stagnates({**st, "p": 0.5}, alpha=0.05, flat=0.1, tolerance=50) == R.NOT_REPRODUCED
    assert R.every_trial(dict(fewer=8, more=8, trials=8), most=0.5) == R.REPRODUCED
    assert R.every_trial(dict(fewer=6, more=7, trials=8), most=0.5) == R.PARTLY
    assert R.every_trial(dict(fewer=2, more=7, trials=8), most=0.5) == R.NOT_REPRODUCED
    assert R.all_significant(dict(checks=[(True, 0.01), (True, 0.2)]), alpha=0.05) == R.PARTLY
    assert R.both_and_every(dict(r2_q=0.1, lower=3, trials=8), r2=0.5) == R.NOT_REPRODUCED
    assert R.grows(dict(q_over_p=[1, 2, 3], o_over_p=[1, 1.5, 2])) == "grows"
    assert R.grows(dict(q_over_p=[1, 2, 3], o_over_p=[1, 0.5, 2])) == "mixed"
    assert R.all_true(dict(a=True, b=1), keys=("a", "b")) == "yes"
    assert R.all_true(dict(a=True, b=0), keys=("a", "b")) == "no"
    rem = dict(picked=True, keeps_gain=True, no_worse_than_q=True)
    assert R.how_many(dict(k=3, n=3), hits="k", total="n") == "all"
    assert R.how_many(dict(k=1, n=3), hits="k", total="n") == "some"
    assert R.how_many(dict(k=0, n=3), hits="k", total="n") == "none"
    with pytest.raises(ValueError, match="between 0 and"):
        R.how_many(dict(k=4, n=3), hits="k", total="n")
    assert R.remedy_outcome(rem) == "fixes"
    assert R.remedy_outcome({**rem, "keeps_gain": False}) == "loses_gain"
    assert R.remedy_outcome({**rem, "no_worse_than_q": False}) == "still_worse"
    assert R.remedy_outcome({**rem, "keeps_gain": False, "no_worse_than_q": False}) == "neither"
    assert R.remedy_outcome({**rem, "picked": False}) == "no_pick"
