"""The tables, figures, numbers and verdicts of the chapter "The options framework on its home
ground", computed from :class:`skillpaper.book.verdicts.runs.RoomsRuns` (the chapter only draws and
glues them). Its verdict sentences are the registry's ``"rooms"`` entries
(:mod:`skillpaper.book.verdicts.rooms_claims`), rendered by :func:`rooms_verdict`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from .registry import REGISTRY, Verdict, fill, group_entries, templates
from .runs import RoomsRuns

__all__ = ["RoomsVerdict", "rooms_verdict", "TABLE_WORDS", "table_words", "iteration_shown",
           "claim_numbers", "claim_frame", "claim_shown", "readings_shown",
           "margins_shown", "four_rooms_means", "four_rooms_tests", "four_rooms_means_shown",
           "four_rooms_tests_shown", "intra_shown",
           "chapter_numbers", "stronger_text", "figure_g1", "figure_g2", "figure_learning",
           "figure_four_rooms"]  # fmt: skip


@dataclass
class RoomsVerdict:
    """The rooms entries of the registry rendered from one :class:`RoomsRuns`."""

    runs: RoomsRuns
    verdicts: dict[str, Verdict]

    def glue(self, glue=None) -> None:
        """Glue every entry as ``v_<id>``, ``v_<id>_title``, ... (see
        :func:`skillpaper.book.verdicts.book.glue_verdicts`)."""
        from .book import glue_verdicts

        glue_verdicts(self.verdicts.values(), glue)


def rooms_verdict(scale=None, runs: RoomsRuns | None = None) -> RoomsVerdict:
    """Every ``"rooms"`` entry of the registry computed from the chapter's runs at ``scale``."""
    from . import rooms_claims as _rooms_claims  # noqa: F401  (registers the entries)

    runs = runs or RoomsRuns(scale)
    return RoomsVerdict(runs, {k: e.compute(runs) for k, e in group_entries("rooms").items()})


def _plain(df: pd.DataFrame):
    return df.style.hide(axis="index")


#: The words of the chapter's claim tables and of its yes/no cells (read with the parser of
#: ``templates.md``, :func:`skillpaper.book.verdicts.registry.templates`).
TABLE_WORDS = Path(__file__).with_name("rooms_tables.md")


def table_words() -> dict[str, dict[str, str]]:
    """The blocks of :data:`TABLE_WORDS`: ``{"words": {...}, "rx_claim1": {...}, ...}``."""
    return templates(TABLE_WORDS)


def _word(flag) -> str:
    return table_words()["words"]["yes" if flag else "no"]


def iteration_shown(runs: RoomsRuns, option_set: str, goal: str, rows: int = 8):
    """:func:`skillpaper.analysis.rooms_example.iteration_table` of a pinned run, its first ``rows``
    iterations, without the index; whether the greedy policy is optimal as yes or no."""
    from skillpaper.analysis.rooms_example import iteration_table

    table = iteration_table(runs.pinned["runs"][option_set, goal]).iloc[:rows]
    return _plain(table.assign(**{"greedy optimal": table["greedy optimal"].map(_word)}))


#: The condition keys of each claim table, in its rows' order.
_CLAIM_KEYS = {"1": "C1_KEYS", "2": "C2_KEYS", "3": "C3_KEYS", "4": "C4_KEYS"}


def claim_numbers(runs: RoomsRuns, claim: str) -> dict:
    """The numbers of claim ``claim``'s table: those of its registry entry ``rx_claim<claim>``
    and, for claim 4, ``g1_decades`` (the mean steps per decade at G1, "A / H / A∪H; ...")."""
    from . import rooms_claims as _rooms_claims  # noqa: F401  (registers the entries)

    numbers = dict(REGISTRY[f"rx_claim{claim}"].compute(runs).numbers)
    if claim == "4":
        dec = runs.claim4["mean steps by decade"]
        numbers["g1_decades"] = "; ".join(
            f"{a:.0f} / {h:.0f} / {ah:.0f}"
            for a, h, ah in zip(dec["A", "G1"], dec["H", "G1"], dec["A∪H", "G1"], strict=True)
        )
    return numbers


def claim_frame(claim: str, numbers: dict) -> pd.DataFrame:
    """The table of claim ``claim`` ("1" ... "4") from its ``numbers`` (:func:`claim_numbers`):
    one row per condition, Sutton, Precup & Singh's statement, our number and the verdict,
    in the words of :data:`TABLE_WORDS`."""
    from . import rooms_claims

    if claim not in _CLAIM_KEYS:
        raise ValueError(f"claim={claim!r} is not one of {tuple(_CLAIM_KEYS)}")
    words, block = table_words()["words"], table_words()[f"rx_claim{claim}"]
    rows = []
    for key in getattr(rooms_claims, _CLAIM_KEYS[claim]):
        ours = block.get(f"ours:{key}") or block[f"ours:{key}:{'yes' if numbers[key] else 'no'}"]
        rows.append([block[f"said:{key}"], fill(ours, numbers, f"rx_claim{claim}"),
                     words["holds" if numbers[key] else "fails"]])  # fmt: skip
    return pd.DataFrame(rows, columns=["Sutton, Precup & Singh (1999)", "ours", "verdict"])


def claim_shown(runs: RoomsRuns, claim: str):
    """The table of claim ``claim`` ("1" ... "4") under the pinned reading (:func:`claim_frame`),
    without the index."""
    return _plain(claim_frame(claim, claim_numbers(runs, claim)))


def readings_shown(runs: RoomsRuns):
    """:func:`skillpaper.analysis.rooms_example.readings_table` of every reading."""
    from skillpaper.analysis.rooms_example import readings_table

    return _plain(readings_table(runs.readings))


def margins_shown(runs: RoomsRuns):
    """:func:`skillpaper.analysis.rooms_example.margins_table` of every setting."""
    from skillpaper.analysis.rooms_example import margins_table

    return _plain(margins_table(runs.margins))


#: Short names of the learners and skill sets in the four-rooms tables.
_SHORT = {"down_right": "↘", "up_right": "↗"}


def _case(c: dict) -> str:
    from skillpaper.analysis.rooms_example import moves_label

    return f"{c['goal']}, {moves_label(c['p'])}"


def four_rooms_means(runs: RoomsRuns) -> pd.DataFrame:
    """Mean steps per episode (mean over trials of a trial's mean) per case (goal, moves):
    Q-learning, the hallway options, and per skill set the macro-actions and the proposed
    method (↘: skills for the task's direction; ↗: the paper's skills)."""
    rows: dict[str, dict] = {}
    for c in runs.orderings:
        m, k = c["means"], _SHORT[c["skills"]]
        row = rows.setdefault(_case(c), {"Q-learning": m["q_learning"], "options": m["options"]})
        row[f"macro {k}"] = m["macro_actions"]
        row[f"proposed {k}"] = m["proposed"]
    out = pd.DataFrame(rows).T
    out.index.name = "goal, moves"
    return out[["Q-learning", "options", "macro ↘", "proposed ↘", "macro ↗", "proposed ↗"]]


def four_rooms_tests(runs: RoomsRuns) -> pd.DataFrame:
    """Per case and skill set: the paper's ordering (:func:`skillpaper.analysis.rooms_example.paper_ordering`)
    and its Holm-adjusted paired p-values, and whether the proposed method leads the
    macro-actions (paired t-test over trials, :func:`skillpaper.analysis.rival.rival_comparison`)."""
    from skillpaper.book.presentation import format_p

    rows = []
    for c in runs.orderings:
        res, lead = c["ordering"], c["macro"]
        pa = res["p (proposed-options, options-Q, proposed-Q)"]
        rows.append({"goal, moves": _case(c), "skills": _SHORT[c["skills"]],
                     "paper's ordering": "holds" if res["holds"] else "does not hold",
                     "p proposed vs options": format_p(pa[0]),
                     "p options vs Q": format_p(pa[1]),
                     "leads macro": "yes" if lead["lead_holds"] else "no",
                     "p vs macro": format_p(lead["p"])})  # fmt: skip
    return pd.DataFrame(rows).set_index(["goal, moves", "skills"])


def four_rooms_means_shown(runs: RoomsRuns):
    """:func:`four_rooms_means` as the page shows it: the case a column of its own (no index
    name row), one decimal."""
    return _plain(four_rooms_means(runs).reset_index()).format(precision=1)


def four_rooms_tests_shown(runs: RoomsRuns):
    """:func:`four_rooms_tests` as the page shows it: the case and the skill set as columns
    (no index name row)."""
    return _plain(four_rooms_tests(runs).reset_index())


def intra_shown(runs: RoomsRuns):
    """Claim 5's run: the relative error of the learned option values at each checkpoint."""
    run = runs.intra
    return _plain(pd.DataFrame({
        "steps of random behaviour": [f"{v:,}" for v in run["steps"]],
        "relative error to the exact option values": [f"{100 * v:.1f} %" for v in run["errors"]],
    }))  # fmt: skip


def stronger_text(stronger: dict) -> str:
    """The claims whose wording is stronger than their numbers
    (:func:`skillpaper.analysis.rooms_example.wording_stronger`), as a phrase: "claims 1, 2 and 3"."""
    names = [c for c in ("1", "2", "3") if stronger[c]]
    if not names:
        return "no claim"
    if len(names) == 1:
        return f"claim {names[0]}"
    return "claims " + ", ".join(names[:-1]) + " and " + names[-1]


def chapter_numbers(runs: RoomsRuns) -> dict:
    """The numbers (and names) of the chapter's prose that no registry entry holds."""
    from skillpaper.analysis.rooms_example import (
        INTRA_STEPS,
        LEARNING_SCALES,
        MACRO_VARIANT,
        iteration_table,
        wording_stronger,
    )

    pinned = runs.pinned["runs"]
    h = iteration_table(pinned["H", "G1"])
    ah = iteration_table(pinned["A∪H", "G2"])
    n_runs, episodes = LEARNING_SCALES[runs.scale.name]
    longest = max(int(v.max()) for v in runs.curves.values())
    return {"rx_runs": n_runs, "rx_episodes": f"{episodes:,}", "rx_longest": f"{longest:,}",
            "rx_stronger_claims": stronger_text(wording_stronger(runs.margins)),
            "rx_h_g1_1pct_2": int(h["within 1 %"][2]), "rx_h_g1_5pct_2": int(h["within 5 %"][2]),
            "rx_ah_g2_5pct_4": int(ah["within 5 %"][4]), "rx_macro_variant": MACRO_VARIANT,
            "rx_c5_steps": f"{INTRA_STEPS[runs.scale.name]:,}"}  # fmt: skip


def figure_g1(runs: RoomsRuns):
    """Value iteration at G1 with A (top) and H (bottom), iterations 1-4."""
    from ..rooms_figures import value_panels

    r = runs.pinned["runs"]
    return value_panels([("A", r["A", "G1"], [1, 2, 3, 4]), ("H", r["H", "G1"], [1, 2, 3, 4])])


def figure_g2(runs: RoomsRuns):
    """Value iteration at G2 with A ∪ H (top) and A (bottom), iterations 0-4."""
    from ..rooms_figures import value_panels

    r = runs.pinned["runs"]
    its = [0, 1, 2, 3, 4]
    return value_panels([("A∪H", r["A∪H", "G2"], its), ("A", r["A", "G2"], its)])


def figure_learning(runs: RoomsRuns):
    """SMDP Q-learning curves, one panel per goal."""
    from ..rooms_figures import learning_panels

    return learning_panels(runs.curves)


def figure_four_rooms(runs: RoomsRuns, skills: str):
    """The paper's methods in four rooms with the skill set ``skills`` ("down_right" or
    "up_right"): one panel per (goal, moves), four curves each."""
    from ..rooms_figures import four_rooms_curves

    return four_rooms_curves(runs.study, skills)
