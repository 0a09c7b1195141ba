"""skillpaper.book.verdicts.book: the one verdict of the book at smoke scale: the headline
ranks by consequence, every p-value names its test, the shared counts are the card's, the
glued values carry their keys, and the scorecard rows quote the shared numbers."""

from __future__ import annotations

import re

import pytest

from skillpaper.book.presentation import (
    BY_CONSTRUCTION,
    NOT_REPRODUCED,
    PARTLY,
    REPRODUCED,
)
from skillpaper.book.verdicts import rules as R
from skillpaper.book.verdicts.book import book_verdict
from skillpaper.book.verdicts.claims import PAIRS
from skillpaper.book.verdicts.claims_exploration import mark_counts
from skillpaper.book.verdicts.registry import group_entries, templates


@pytest.fixture(scope="module")
def verdict():
    return book_verdict("smoke")


def test_headline_ranks_by_consequence_and_fits_six_sentences(verdict):
    head = verdict.headline
    ranked = [v for v in verdict.verdicts.values() if v.consequence < 3]
    assert {v.id for v in ranked if v.consequence == 1} == {
        "goal_fit",
        "failure_mechanism",
        "remedy",
        "macro_gap",
    }
    positions = [head.index(v.headline) for v in sorted(ranked, key=lambda v: v.consequence)]
    assert positions == sorted(positions)
    assert all(v.headline in head for v in ranked)
    assert len(re.findall(r"[.!?](?:\s|$)", re.sub(r"\d\.\d|e\.g\.|eq\.|Sec\.", "", head))) <= 6
    goal = verdict.verdicts["goal_fit"].numbers
    for number in (goal["c151_proposed"], goal["c151_q"], goal["random_proposed"],
                   goal["random_q_learning"]):  # fmt: skip
        assert f"{number:.1f}" in head
    assert f"{goal['n_slower']} of {goal['n']}" in head
    assert f"{verdict.verdicts['macro_gap'].numbers['gap_pct']:.0f} %" in head


def test_every_p_value_says_its_test_runs_and_adjustment(verdict):
    texts = [*(v.text for v in verdict.verdicts.values()), verdict.headline,
             *(f.text for k, f in verdict.facts.items() if k.startswith("p_"))]  # fmt: skip
    for text in texts:
        for m in re.finditer(r"\bp (=|<|≤) ", text):
            rest = text[m.end() : m.end() + 120]
            assert "paired t-test over" in rest and re.search("unadjusted|Holm", rest), text


def test_one_ci_method_is_named(verdict):
    assert verdict.facts["ci_method"].text == "95 % percentile bootstrap CI over trials"


def test_glue_wraps_every_mark_fact_and_verdict_in_a_keyed_span(verdict):
    glued = {}
    verdict.glue(lambda key, value, display: glued.__setitem__(key, value))
    for key, mark in zip(verdict.card["key"], verdict.card["mark"], strict=True):
        assert f'data-claim="{key}"' in glued[f"m_{key}"].data and mark in glued[f"m_{key}"].data
        assert glued[f"w_{key}"] == mark
    for key in verdict.facts:
        assert f'data-fact="{key}"' in glued[f"f_{key}"].data
    for key in verdict.verdicts:
        assert f'data-verdict="{key}"' in glued[f"v_{key}"].data
    assert 'data-verdict="headline"' in glued["v_headline"].data


def test_counts_are_the_cards(verdict):
    """The shared counts are the card's marks counted here, row by row; the claims a run can
    decide are the rows less those no run can reproduce; each list names its rows."""
    marks = verdict.card["mark"].tolist()
    facts = verdict.facts
    assert set(marks) <= set(R.MARKS)
    for key, mark in (("n_reproduced", R.REPRODUCED), ("n_partly", R.PARTLY),
                      ("n_not", R.NOT_REPRODUCED), ("n_construction", R.BY_CONSTRUCTION)):  # fmt: skip
        assert facts[key].value == marks.count(mark), key
    assert facts["n_rows"].value == len(marks)
    assert facts["n_claims"].value == len(marks) - marks.count(R.BY_CONSTRUCTION)
    for key, mark in (("partly_list", R.PARTLY), ("not_list", R.NOT_REPRODUCED),
                      ("construction_list", R.BY_CONSTRUCTION)):  # fmt: skip
        claims = verdict.card.loc[verdict.card["mark"] == mark, "claim"].tolist()
        assert facts[key].value == ("; ".join(claims) if claims else "none"), key
    counts = mark_counts(verdict.card)
    facts = verdict.facts
    assert facts["n_claims"].value == counts["claims"]
    assert facts["n_reproduced"].value == counts[REPRODUCED]
    assert facts["n_partly"].value == counts[PARTLY]
    assert facts["n_not"].value == counts[NOT_REPRODUCED]
    assert facts["n_construction"].value == counts[BY_CONSTRUCTION]
    assert verdict.card["key"].is_unique
    assert len(verdict.findings) == len(group_entries("findings"))
    claim_blocks = {k[len("claim:") :] for k in templates() if k.startswith("claim:")}
    assert claim_blocks == set(verdict.card["key"]) | {"relation"}


def test_scorecard_rows_quote_the_shared_numbers(verdict):
    card = verdict.card.set_index("key")
    f = {k: v.text for k, v in verdict.facts.items()}
    assert f"episode {f['onset']}" in card.loc["stagnation", "we_find"]
    assert f["rint_early"] in card.loc["intrinsic_rises", "we_find"]
    for _, _, key in PAIRS:
        assert f"share {f[f'poi_{key}']} of the trials" in card.loc[key, "we_find"], key
    assert f["pairs_q_learning"] in card.loc["q_exhaustive", "we_find"]
    assert f["skill_shortest_share"] in card.loc["skills_optimal", "we_find"]
    assert f"{f['steps_q_learning']}" in card.loc["ill_fitting", "we_find"]


def test_a_strict_build_stores_the_verdict_and_reads_back_the_same(verdict, monkeypatch, tmp_path):
    """In strict mode the verdict goes through the store (here in an empty directory, the
    runs read where the fixture's verdict read them): computed once, then read back, and
    both glue exactly what the verdict computed outside strict mode glues."""
    import skillpaper.book.verdicts.verdict_store as vs

    def glued(v):
        out = {}
        v.glue(
            lambda key, value, display=False: out.__setitem__(key, getattr(value, "data", value))
        )
        return out

    computed = []
    real = vs.stored
    monkeypatch.setenv("SKILLPAPER_BOOK_RUNS_STRICT", "1")
    monkeypatch.setattr("skillpaper.runs.cache._STRICT_CHECKS", [lambda *a: None])
    monkeypatch.setattr(vs, "stored", lambda d, s, seed, compute: real(
        tmp_path, s, seed, lambda: computed.append(1) or compute()))  # fmt: skip
    first, second = book_verdict("smoke"), book_verdict("smoke")
    assert len(computed) == 1 and len(list(tmp_path.glob("verdict-smoke-*.pkl"))) == 1
    expected = glued(verdict)
    assert glued(first) == expected and glued(second) == expected and len(expected) > 100
    assert second.card.equals(verdict.card) and second.findings.equals(verdict.findings)
