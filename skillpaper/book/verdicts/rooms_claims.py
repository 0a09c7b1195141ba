"""The claims of Sutton, Precup & Singh (1999) on their rooms example, and the paper's ordering
in four rooms, as entries of :mod:`skillpaper.book.verdicts.registry` (group ``"rooms"``): each a
statistic read from :class:`skillpaper.book.verdicts.runs.RoomsRuns`, a rule of
:mod:`skillpaper.book.verdicts.rules` over conditions decided by the pure functions of
:mod:`skillpaper.analysis.rooms_example` (``claim1_holds`` ... ``claim5_holds``, ``paper_ordering``),
constructed numbers for every outcome, and the prose in ``templates.md``.

They are scored apart from the paper's claims, in the chapter "The options framework on its
home ground" (:func:`skillpaper.book.verdicts.rooms_page.rooms_verdict`), and are detail for a
user of the paper's method (consequence class 3): the four-rooms ordering corroborates, in
another layout, what the class-1 entries ``goal_fit`` and ``macro_gap`` already state."""

from __future__ import annotations

import numpy as np

from . import rules
from .registry import entry
from .runs import RoomsRuns

__all__ = ["C1_KEYS", "C2_KEYS", "C3_KEYS", "C4_KEYS", "C5_KEYS"]

C1_KEYS = ("grows_by_one",)
C2_KEYS = ("near_after_1", "everywhere_after_2", "optimal_after_2")
C3_KEYS = ("dominates", "close_by_4", "a_within_3", "corner_overwritten")
C4_KEYS = ("sooner", "g1_throughout", "g2_h_worst", "g2_shrinks")
C5_KEYS = ("falls", "within_tol")


def _default(fn, name: str):
    """The default of the parameter ``name`` of ``fn`` (the threshold a rule applies)."""
    import inspect

    return inspect.signature(fn).parameters[name].default


def _claim(id: str, source: str, keys: tuple[str, ...], example: dict, no: str, anchor: str,
           **no_changes):  # fmt: skip
    """Register a claim of Sutton, Precup & Singh as a rooms entry (chapter "four_rooms",
    consequence class 3): it holds ("yes") when every condition of ``keys`` does
    (:func:`rules.all_true`); ``example`` gives "yes", and the same with condition ``no``
    False and ``no_changes`` gives "no"."""
    return entry(id, "four_rooms", source=_SOURCE + source, consequence=3, rule=rules.all_true,
                 keys=keys, outcomes=("yes", "no"), group="rooms", anchor=anchor,
                 examples={"yes": example, "no": {**example, no: False, **no_changes}})  # fmt: skip


_SOURCE = "Sutton, Precup & Singh (1999), the rooms example: "


_C1_EX = dict(grows_by_one=True, n_one=5, n_steps=5, radii="0, 1, 2, 3, 4, 5")


@_claim("rx_claim1", "value iteration with the primitive actions A at G1 (pinned reading)",
        C1_KEYS, _C1_EX, "grows_by_one", "sec-rx-g1", n_one=0)  # fmt: skip
def _claim1(runs: RoomsRuns):
    c1 = runs.pinned["claim1"]
    return dict(grows_by_one=c1["holds"], n_one=sum(s == 1 for s in c1["steps"]),
                n_steps=len(c1["steps"]), radii=", ".join(map(str, c1["radii"][:8])))  # fmt: skip


_C2_EX = dict(near_after_1=True, everywhere_after_2=True, optimal_after_2=True, near_n=56,
              near_of=56, all_n=104, n_free=104)  # fmt: skip


@_claim("rx_claim2", "value iteration with the hallway options H at G1 (pinned reading)",
        C2_KEYS, _C2_EX, "everywhere_after_2", "sec-rx-g1", all_n=49)  # fmt: skip
def _claim2(runs: RoomsRuns):
    from skillpaper.analysis.rooms_example import G1, adjacent_rooms_mask, run_accurate

    c2, run = runs.pinned["claim2"], runs.pinned["runs"]["H", "G1"]
    acc, f = run_accurate(run), run.free
    near = adjacent_rooms_mask(G1) & f
    return dict(near_after_1=c2["rooms next to the goal after 1"],
                everywhere_after_2=c2["every state after 2"],
                optimal_after_2=c2["greedy optimal after 2"], near_n=int(acc[1][near].sum()),
                near_of=int(near.sum()), all_n=int(acc[2][f].sum()), n_free=int(f.sum()))  # fmt: skip


_C3_EX = dict(dominates=True, close_by_4=True, a_within_3=True, corner_overwritten=True,
              share_pct=79.0, close_n=104, n_free=104, corner_v3=0.311, corner_v4=0.378)  # fmt: skip


@_claim("rx_claim3", "value iteration with A ∪ H at G2 (pinned reading)", C3_KEYS, _C3_EX,
        "close_by_4", "sec-rx-g2", close_n=3)  # fmt: skip
def _claim3(runs: RoomsRuns):
    from skillpaper.analysis.rooms_example import run_accurate

    c3, ah = runs.pinned["claim3"], runs.pinned["runs"]["A∪H", "G2"]
    return dict(dominates=c3["room-to-room dominates by 3"],
                close_by_4=c3["close everywhere by 4"],
                a_within_3=c3["A: non-zero at 4 = within 3 moves"],
                corner_overwritten=c3["corner overwritten at 4"],
                share_pct=100 * c3["multi-step share at 3"],
                close_n=int(run_accurate(ah)[4][ah.free].sum()), n_free=int(ah.free.sum()),
                corner_v3=c3["corner V3"], corner_v4=c3["corner V4"])  # fmt: skip


_C4_EX = dict(sooner=True, g1_throughout=True, g2_h_worst=True, g2_shrinks=True,
              h_g1=0.13, ah_g1=0.19, h_g2=0.33, ah_g2=0.19, last_a=37.9, last_h=65.4,
              last_ah=37.4, r_first=0.18, r_last=0.99, runs=20, episodes=10_000)  # fmt: skip


@_claim("rx_claim4", "SMDP Q-learning with A, H and A ∪ H at G1 and G2", C4_KEYS, _C4_EX,
        "g2_h_worst", "sec-rx-learning", last_h=30.0)  # fmt: skip
def _claim4(runs: RoomsRuns):
    from skillpaper.analysis.rooms_example import LEARNING_SCALES

    c4 = runs.claim4
    rf, dec = c4["first-episode ratio to A"], c4["mean steps by decade"]
    r0, r1 = c4["G2: A∪H/A ratio, first and last decade"]
    n_runs, episodes = LEARNING_SCALES[runs.scale.name]
    return dict(sooner=c4["much sooner in the first episode"],
                g1_throughout=c4["G1: advantage throughout"],
                g2_h_worst=c4["G2: H worst in the long term"],
                g2_shrinks=c4["G2: A∪H's advantage shrinks"],
                h_g1=rf["H", "G1"], ah_g1=rf["A∪H", "G1"], h_g2=rf["H", "G2"],
                ah_g2=rf["A∪H", "G2"], last_a=dec["A", "G2"][-1], last_h=dec["H", "G2"][-1],
                last_ah=dec["A∪H", "G2"][-1], r_first=r0, r_last=r1, runs=n_runs,
                episodes=episodes)  # fmt: skip


_C5_EX = dict(falls=True, within_tol=True, first_pct=42.5, final_pct=2.1, rises=0,
              steps=300_000, tol_pct=5)  # fmt: skip


@_claim("rx_claim5", "intra-option learning of the option values of A ∪ H at G2 under random "
        "behaviour", C5_KEYS, _C5_EX, "within_tol", "sec-rx-intra", final_pct=9.0)  # fmt: skip
def _claim5(runs: RoomsRuns):
    from skillpaper.analysis.rooms_example import claim5_holds

    c5, run = runs.claim5, runs.intra
    tol = _default(claim5_holds, "tol")
    return dict(falls=c5["falls"], within_tol=c5["ends within tol"],
                first_pct=100 * float(run["errors"][0]), final_pct=100 * c5["final error"],
                rises=c5["rises"], steps=int(run["steps"][-1]), tol_pct=100 * tol)  # fmt: skip


_ORD_EX = dict(n_hold=1, n_cases=8, hold_cases="G2, deterministic, ↘ skills", n_lead=0,
               n_trials=30, alpha="0.001")  # fmt: skip


@entry("rx_ordering", "four_rooms", source="the paper's methods in four rooms: goals G1 and "
       "G2, deterministic moves and the 2/3 slip, two skill sets (30 × 10 × 300)",
       consequence=3, rule=rules.how_many, hits="n_hold", total="n_cases",
       outcomes=("all", "some", "none"), group="rooms", anchor="sec-rx-four-rooms",
       examples={"all": {**_ORD_EX, "n_hold": 8, "hold_cases": "every case"},
                 "some": _ORD_EX, "none": {**_ORD_EX, "n_hold": 0, "hold_cases": "none"}})  # fmt: skip
def _ordering(runs: RoomsRuns):
    from skillpaper.analysis.rooms_example import moves_label, paper_ordering

    cases = runs.orderings
    short = {"down_right": "↘ skills", "up_right": "↗ skills"}
    held = [c for c in cases if c["ordering"]["holds"]]
    trials = next(iter(runs.study.values())).shape[0]
    return dict(n_hold=len(held), n_cases=len(cases), n_trials=int(trials),
                alpha=f"{_default(paper_ordering, 'alpha'):g}",
                hold_cases="; ".join(f"{c['goal']}, {moves_label(c['p'])}, {short[c['skills']]}"
                                     for c in held) or "none",
                n_lead=int(np.sum([bool(c["macro"]["lead_holds"]) for c in cases])))  # fmt: skip
