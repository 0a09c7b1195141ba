"""skillpaper.book.verdicts.rooms_claims: the registry's four-rooms entries read their runs: the
ordering entry counts the cases where the paper's ordering holds, the planning entries give
the pinned decisions, claim 5 follows its errors."""

from __future__ import annotations

import numpy as np
from conftest import synthetic_rooms_study

from skillpaper.analysis import rooms_example as rx
from skillpaper.book.verdicts import rooms_claims
from skillpaper.book.verdicts.registry import group_entries


def test_the_ordering_entry_counts_the_cases_where_the_ordering_holds():
    from skillpaper.book.verdicts import rooms_page as rp
    from skillpaper.book.verdicts.registry import REGISTRY
    from skillpaper.book.verdicts.runs import RoomsRuns

    rng = np.random.default_rng(1)
    runs = RoomsRuns("smoke")
    level = {"proposed": 10, "options": 20, "q_learning": 30, "macro_actions": 15}
    runs.__dict__["study"] = synthetic_rooms_study(rng, level)  # fills the cached property
    e = REGISTRY["rx_ordering"]
    v = e.compute(runs)
    assert (v.outcome, v.numbers["n_hold"], v.numbers["n_lead"]) == ("all", 8, 8)
    assert "8 of the 8 cases" in v.text
    means, tests = rp.four_rooms_means(runs), rp.four_rooms_tests(runs)
    assert means.shape == (4, 6) and len(tests) == 8
    assert (tests["paper's ordering"] == "holds").all()
    runs = RoomsRuns("smoke")
    study = synthetic_rooms_study(rng, level)
    for g, p in rx.FOUR_ROOMS_CASES:  # options now beat the method, except at G2 deterministic
        if (g, p) != ("G2", 1.0):
            for k in rx.SKILL_SETS:
                study[g, p, "proposed", k] += 15.0
    runs.__dict__["study"] = study
    v = e.compute(runs)
    assert (v.outcome, v.numbers["n_hold"]) == ("some", 2)
    assert v.numbers["hold_cases"] == "G2, deterministic, ↘ skills; G2, deterministic, ↗ skills"


def test_the_planning_entries_read_the_pinned_decisions():
    """Claims 1-3 as entries give the decisions of claim1_holds ... claim3_holds and the
    counts the pinned test above fixes (within 1 %: 49 of 104 after iteration 2 with H)."""
    from skillpaper.book.verdicts.registry import REGISTRY
    from skillpaper.book.verdicts.runs import RoomsRuns

    runs = RoomsRuns("smoke")
    pinned = rx.planning_claims(rx.READINGS["pinned"])
    runs.__dict__["readings"] = {"pinned": pinned}
    for claim in ("1", "2", "3"):
        v = REGISTRY[f"rx_claim{claim}"].compute(runs)
        assert v.outcome == ("yes" if pinned[f"claim{claim}"]["holds"] else "no"), claim
    c2 = REGISTRY["rx_claim2"].compute(runs).numbers
    assert (c2["all_n"], c2["n_free"]) == (49, 104)
    c3 = REGISTRY["rx_claim3"].compute(runs).numbers
    assert c3["close_n"] == int(rx.iteration_table(pinned["runs"]["A∪H", "G2"])["within 1 %"][4])


def test_claim5_entry_and_its_conditions():
    from skillpaper.book.verdicts.registry import REGISTRY
    from skillpaper.book.verdicts.runs import RoomsRuns

    e = REGISTRY["rx_claim5"]
    for errors, outcome in (([0.5, 0.2, 0.1, 0.04], "yes"), ([0.5, 0.2, 0.1, 0.06], "no"),
                            ([0.5, 0.6, 0.1, 0.2, 0.04], "no")):  # fmt: skip
        runs = RoomsRuns("smoke")
        runs.__dict__["intra"] = {
            "errors": np.array(errors),
            "steps": np.arange(1, len(errors) + 1),
        }
        v = e.compute(runs)
        assert v.outcome == outcome, errors
        assert f"{100 * errors[-1]:.1f} %" in v.text


def test_the_rooms_entries_are_the_four_rooms_chapters():
    """Importing the module registers the six entries of the rooms group, all of the four-rooms
    chapter, and no finding of the paper's own chapters."""
    entries = group_entries("rooms")
    assert rooms_claims.__name__ == "skillpaper.book.verdicts.rooms_claims"
    assert list(entries) == [*(f"rx_claim{i}" for i in range(1, 6)), "rx_ordering"]
    assert {e.chapter for e in entries.values()} == {"four_rooms"}
    assert not set(entries) & set(group_entries("findings"))
