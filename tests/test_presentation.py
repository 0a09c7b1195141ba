"""How the book shows its verdicts (skillpaper.book.presentation): mark spans, keyed spans,
the scorecard and findings tables, the chapters and the shown numbers."""

from __future__ import annotations

import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from skillpaper.book.presentation import (
    CHAPTERS,
    LINKED_CHAPTERS,
    MARK_STYLE,
    MARKS,
    fact_html,
    findings_markdown,
    mark_html,
    shown,
    to_markdown,
    verdict_html,
)

ROOT = Path(__file__).resolve().parent.parent


def card_row(key, mark, chapter="main_results", reading=""):
    return dict(
        key=key, mark=mark, claim=f"claim {key}", chapter=chapter, source="Sec. IV-B",
        paper_says="a | b", reading=reading, we_find="line one\nline two",
    )  # fmt: skip


def test_chapters_are_the_books_chapters_in_order():
    toc = (ROOT / "_toc.yml").read_text(encoding="utf-8")
    in_toc = re.findall(r"(?:file|root):\s*book/([\w-]+)", toc)
    assert [s for s in in_toc if s in CHAPTERS] == list(CHAPTERS)
    assert set(LINKED_CHAPTERS) <= set(CHAPTERS)
    for stem in CHAPTERS:
        assert (ROOT / "book" / f"{stem}.ipynb").exists(), stem


def test_mark_html_has_icon_colour_word_and_key():
    for mark, (icon, colour) in MARK_STYLE.items():
        span = mark_html(mark, key="a&b")
        assert f"{icon}&nbsp;{mark}</span>" in span and f"color:{colour}" in span
        assert f"sp-mark-{mark.replace(' ', '-')}" in span and 'data-claim="a&amp;b"' in span
    assert "data-claim" not in mark_html("partly")
    with pytest.raises(ValueError, match=r"mark 'maybe' is not one of \('reproduced',"):
        mark_html("maybe")


def test_fact_and_verdict_spans_escape_their_text():
    fact = SimpleNamespace(key="k<1>", text="p < 0.001")
    assert fact_html(fact) == '<span class="sp-fact" data-fact="k&lt;1&gt;">p &lt; 0.001</span>'
    span = verdict_html("v", "says", "**bold** & <i>")
    assert span == (
        '<span class="sp-verdict" data-verdict="v" data-part="says">'
        "<strong>bold</strong> &amp; &lt;i&gt;</span>"
    )


def test_to_markdown_numbers_the_unreproducible_rows_apart():
    card = pd.DataFrame(
        [
            card_row("a", "reproduced"),
            card_row("b", "cannot be reproduced"),
            card_row("c", "not reproduced", chapter="intro", reading="the sign"),
        ]
    )
    text = to_markdown(card)
    lines = text.splitlines()
    assert lines[0] == "| # | Mark | Claim | The paper says | We find |"
    assert len(lines) == 5  # head, rule, three rows
    assert lines[2].startswith("| 1 | ") and 'data-claim="a"' in lines[2]
    assert lines[3].startswith("| 2 | ") and 'data-claim="c"' in lines[3]
    assert lines[4].startswith("| C1 | ") and 'data-claim="b"' in lines[4]
    # a linked chapter is a {doc} link; intro is not linked; pipes and newlines escaped
    assert "{doc}`claim a <main_results>` (Sec. IV-B)" in lines[2]
    assert "| claim c (Sec. IV-B) |" in lines[3] and "{doc}" not in lines[3]
    assert "a \\| b; *our reading: the sign*" in lines[3]
    assert "line one line two" in lines[2]


def test_findings_markdown_ranks_by_consequence_and_links_the_chapter():
    findings = pd.DataFrame(
        [
            dict(consequence=3, finding="f3", we_find="w", number="1", chapter="data",
                 anchor=None),
            dict(consequence=1, finding="f1 SPEC §4", we_find="w", number="2",
                 chapter="sensitivity", anchor="sec-x"),
            dict(consequence=1, finding="f1b", we_find="w", number="3", chapter="intro",
                 anchor=np.nan),
        ]
    )  # fmt: skip
    lines = findings_markdown(findings).splitlines()[2:]
    assert [ln.split(" | ")[2] for ln in lines] == [
        "f1 {ref}`SPEC §4 <spec-4>`", "f1b", "f3",
    ]  # fmt: skip
    assert lines[0].startswith("| 1 | 1 |") and lines[2].startswith("| 3 | 3 |")
    assert lines[0].endswith("{ref}`Sensitivity to the unstated choices <sec-x>` |")
    assert lines[1].endswith(f"| {CHAPTERS['intro']} |")  # not linked: the title only
    assert lines[2].endswith("| {doc}`data` |")


def test_shown_formats_numbers_p_values_and_gaps():
    table = pd.DataFrame(
        {"mean": [1.25, np.nan], "n": [3, 4], "p_ab": [1e-5, 0.5], "name": ["x", True]},
        dtype=object,
    )
    out = shown(table, digits=2, empty="—")
    assert out["mean"].tolist() == ["1.25", "—"]
    assert out["n"].tolist() == ["3", "4"]
    assert out["name"].tolist() == ["x", "True"]
    assert out["p_ab"][0] != "0.00" and "e-05" in out["p_ab"][0]
    assert table["mean"][0] == 1.25  # the input is not changed


def test_every_mark_has_an_icon_and_a_colour():
    from skillpaper.book.presentation import MARK_STYLE

    assert set(MARK_STYLE) == set(MARKS)
    assert len({icon for icon, _ in MARK_STYLE.values()}) == len(MARKS)
    with pytest.raises(ValueError, match="not one of"):
        mark_html("maybe")
