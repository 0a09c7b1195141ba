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
        assert f"share {f[f'poi_{key}']} of the trials" in card.loc[key, "we_find"], key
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


# --- the findings table ------------------------------------------------------------------
def test_every_finding_has_a_number_and_a_link_to_its_chapter(verdict):
    from skillpaper.presentation import LINKED_CHAPTERS

    table = verdict.findings
    assert list(table["key"]) == [f.key for f in sc.FINDINGS] and table["key"].is_unique
    for r in table.itertuples(index=False):
        assert re.search(r"\d", r.number), (r.key, r.number)
        assert r.chapter in LINKED_CHAPTERS, r.key
        assert r.anchor is None or isinstance(r.anchor, str), (r.key, r.anchor)
        if r.anchor:  # the label the row links to is defined in its chapter
            page = "".join(_source(c) for c in _cells(BOOK / f"{r.chapter}.ipynb"))
            assert f"({r.anchor})=" in page, (r.key, r.anchor)
    md = sc.findings_markdown(table)
    assert "<nan>" not in md and "<None>" not in md
    for key in ("macro_gap", "no_interruption", "goal_off_skills", "squared_feature",
                "room_size"):  # fmt: skip
        anchor = table.set_index("key").loc[key, "anchor"]
        assert f"<{anchor}>`" in md, key
    for key in ("acceptance_options", "improvement_certain"):
        assert key in set(table["key"])


def test_stress_findings_quote_the_stress_runs(verdict):
    """The stress-test rows read the runs of skillpaper.stress (the chapter's)."""
    from skillpaper import stress

    head = stress.headline("smoke")
    row = verdict.findings.set_index("key")
    gap = (
        100 * (head["q_learning"] - head["macro_actions"]) / (head["q_learning"] - head["proposed"])
    )
    assert row.loc["macro_gap", "number"] == f"{gap:.0f} % of the gap"
    rel = 100 * (head["squared"] - head["proposed"]) / head["proposed"]
    assert row.loc["squared_feature", "number"] == f"{rel:+.1f} % mean steps"
    assert "a hypothesis about the paper" in row.loc["squared_feature", "we_find"]
    big = f"{head['ratio_big_q_learning'] / head['ratio_big_proposed']:.1f}"
    assert row.loc["room_size", "number"].endswith(big)


def test_skill_displacement_is_that_of_the_acquired_skills():
    import numpy as np

    from skillpaper import prepare_trial, stress

    cfg = PaperConfig()
    moves = np.array([(0, 1), (1, 0), (0, -1), (-1, 0)])  # UP, RIGHT, DOWN, LEFT
    for sk in prepare_trial(cfg, seed=0, trial=0).skills:
        assert tuple(moves[sk.actions].sum(axis=0)) == stress.skill_displacement(cfg)
    assert stress.goal_angle(cfg, (1, 1), (15, 15)) == pytest.approx(0.0, abs=1e-6)
    assert stress.goal_angle(cfg, (1, 1), (15, 1)) == pytest.approx(45.0)
    assert stress.goal_angle(cfg, (15, 15), (1, 1)) == pytest.approx(180.0)
    with pytest.raises(ValueError, match="same cell"):
        stress.goal_angle(cfg, (3, 3), (3, 3))
    with pytest.raises(ValueError, match="skill_source"):
        stress.skill_displacement(cfg.replace(skill_source="random"))


def test_a_run_with_macro_actions_is_read_back_from_the_cache(tmp_path):
    """The cache keeps the stress tests' runs of four learners (read back, not recomputed)."""
    import warnings

    from skillpaper.cache import cached_protocol

    kw = dict(methods=("q_learning", "macro_actions"), scale="smoke", trials=2, experiments=1)
    first = cached_protocol(directory=tmp_path, **kw)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        again = cached_protocol(directory=tmp_path, **kw)
    assert again.methods == first.methods and (again.steps == first.steps).all()
