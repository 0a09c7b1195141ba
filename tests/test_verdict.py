"""One verdict for the whole book: the notebooks glue every mark and every shared number from
:func:`skillpaper.scorecard.book_verdict`, and the scorecard's rows quote the same numbers.

The checks read the notebooks' sources and one smoke-scale verdict; the built book is checked
by ``tests_browser/test_verdicts.py``."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from skillpaper import interpretations as I
from skillpaper import scorecard as sc
from skillpaper.config import PaperConfig, field_names

BOOK = Path(__file__).resolve().parent.parent / "book"
NOTEBOOKS = sorted(BOOK.glob("*.ipynb"))
REF = re.compile(r"\{glue:md\}`([mfw])_([A-Za-z0-9_]+)`")


def _cells(path: Path):
    return json.loads(path.read_text())["cells"]


def _source(cell) -> str:
    s = cell["source"]
    return s if isinstance(s, str) else "".join(s)


@pytest.fixture(scope="module")
def verdict():
    return sc.book_verdict("smoke")


def test_every_glued_mark_and_number_exists(verdict):
    keys = {"m": set(verdict.card["key"]), "w": set(verdict.card["key"]), "f": set(verdict.facts)}
    used = 0
    for path in NOTEBOOKS:
        for cell in _cells(path):
            if cell["cell_type"] != "markdown":
                continue
            for kind, key in REF.findall(_source(cell)):
                used += 1
                assert key in keys[kind], f"{path.name}: {kind}_{key} is not in the verdict"
    assert used > 50  # the pages do quote the verdict


def test_pages_glue_the_verdict_and_never_their_own_copy():
    own = re.compile(r"""glue\(\s*f?["'][mfw]_""")
    for path in NOTEBOOKS:
        code = "\n".join(_source(c) for c in _cells(path) if c["cell_type"] == "code")
        md = "\n".join(_source(c) for c in _cells(path) if c["cell_type"] == "markdown")
        assert not own.search(code), f"{path.name} glues an m_/f_/w_ key itself"
        if REF.search(md):
            assert "book_verdict(" in code and ".glue()" in code, path.name


def test_scorecard_rows_quote_the_shared_numbers(verdict):
    card = verdict.card.set_index("key")
    f = {k: v.text for k, v in verdict.facts.items()}
    assert f"episode {f['onset']}" in card.loc["stagnation", "we_find"]
    assert f["rint_early"] in card.loc["intrinsic_rises", "we_find"]
    assert f["rint_late"] in card.loc["intrinsic_rises", "we_find"]
    for _, _, key in sc.PAIRS:
        assert f[f"p_{key}"] in card.loc[key, "we_find"], key
    for m in ("q_learning", "options", "proposed"):
        assert f"{f[f'pairs_{m}']}" in card.loc["explores_less", "we_find"] or m == "q_learning"
    assert f["pairs_q_learning"] in card.loc["q_exhaustive", "we_find"]
    assert f["skill_shortest_share"] in card.loc["skills_optimal", "we_find"]
    assert f"{f['steps_q_learning']}" in card.loc["ill_fitting", "we_find"]


def test_counts_are_the_cards(verdict):
    counts = sc.mark_counts(verdict.card)
    facts = verdict.facts
    assert facts["n_claims"].value == counts["claims"]
    assert facts["n_reproduced"].value == counts[sc.REPRODUCED]
    assert facts["n_partly"].value == counts[sc.PARTLY]
    assert facts["n_not"].value == counts[sc.NOT_REPRODUCED]
    assert facts["n_construction"].value == counts[sc.BY_CONSTRUCTION]
    assert verdict.card["key"].is_unique
    assert len(verdict.findings) == len(sc.FINDINGS)


def test_glue_wraps_every_mark_and_fact_in_a_keyed_span(verdict):
    glued = {}
    verdict.glue(lambda key, value, display: glued.__setitem__(key, value))
    for key, mark in zip(verdict.card["key"], verdict.card["mark"], strict=True):
        html = glued[f"m_{key}"].data
        assert f'data-claim="{key}"' in html and mark in html
        assert glued[f"w_{key}"] == mark
    for key, fact in verdict.facts.items():
        assert (
            f'data-fact="{key}"' in glued[f"f_{key}"].data and fact.text in glued[f"f_{key}"].data
        )


# --- the interpretations page --------------------------------------------------------------
def test_settings_table_lists_every_field_once():
    table = I.settings_table()
    assert list(table["field"]) == field_names()
    assert set(table["section"]) <= set(I.SECTIONS)
    src = dict(zip(table["field"], table["source"], strict=True))
    assert src["n_obstacles"] == "[choice]" and src["alpha"] == "[paper]"
    assert src["skill_value_extrinsic"] == "ablation"
    default = PaperConfig()
    swept = dict(zip(table["field"], table["swept"], strict=True))
    assert "sensitivity" in swept["n_obstacles"] and "beta" in swept["beta"]
    assert str(default.n_obstacles) == table.set_index("field").loc["n_obstacles", "default"]


def test_every_string_choice_is_swept_somewhere():
    swept = dict(zip(*(I.settings_table()[c] for c in ("field", "swept")), strict=True))
    for name in ("reward_rule", "odometer_origin", "odometer_metric", "singular_handling",
                 "feature_split", "skill_execution", "cut_short_intrinsic", "skill_acceptance",
                 "option_termination", "skill_source"):  # fmt: skip
        assert swept[name], name


def test_link_spec():
    assert (
        I.link_spec("the unit (SPEC §8 [choice])") == "the unit ({ref}`SPEC §8 <spec-8>` [choice])"
    )
    assert I.link_spec("SPEC §3", style="rst") == ":ref:`SPEC §3 <spec-3>`"
    assert I.link_spec("SPEC §42") == "SPEC §42"  # not an item: left alone
    with pytest.raises(ValueError, match="style"):
        I.link_spec("x", style="html")


def test_every_spec_item_the_book_cites_has_a_section():
    page = BOOK / "interpretations.ipynb"
    labels = set(re.findall(r"\(spec-(\d+)\)=", "".join(_source(c) for c in _cells(page))))
    cited = set()
    for path in [*NOTEBOOKS, *BOOK.glob("*.md")]:
        cited |= set(re.findall(r"<spec-(\d+)>", path.read_text()))
    assert cited and cited <= labels
    assert labels == {str(n) for n in I.SECTIONS}
