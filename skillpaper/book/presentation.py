"""How the book shows its results: the methods' names, p-values, the chapters it links to,
the marks as icon, colour and word, the shared numbers as keyed spans, and the scorecard and
findings as Markdown tables.

Presentation only: the verdicts themselves (the rows, their marks and the shared numbers) are
computed by :mod:`skillpaper.book.verdicts`; the statistics by
:mod:`skillpaper.analysis.stats`.
"""

from __future__ import annotations

import html
import re
from collections.abc import Iterable

import numpy as np
import pandas as pd

from .spec_items import link_spec

__all__ = [
    "METHOD_LABELS",
    "METHOD_NAMES",
    "format_p",
    "format_p_value",
    "count_noun",
    "REPRODUCED",
    "PARTLY",
    "NOT_REPRODUCED",
    "BY_CONSTRUCTION",
    "MARKS",
    "CLAIM_MARKS",
    "CHAPTERS",
    "LINKED_CHAPTERS",
    "MARK_STYLE",
    "mark_html",
    "fact_html",
    "verdict_html",
    "to_markdown",
    "paper_says_markdown",
    "dropdown",
    "findings_markdown",
    "shown",
]

#: Display names of the methods (Sec. IV, Figs. 9-10 legends; tables' rows).
METHOD_LABELS = {
    "q_learning": "Q-learning",
    "options": "Option framework",
    "proposed": "Proposed method",
}
#: The methods' names inside a sentence ("... fewer steps than options").
METHOD_NAMES = {"q_learning": "Q-learning", "options": "options", "proposed": "proposed"}


def format_p(p: float, undefined: str = "p = n/a") -> str:
    """A p-value as the book prints it: ``"p = 1.2e-05"`` below 0.001 (the paper's level,
    Sec. IV-B), else ``"p = 0.123"``; ``"p < 1e-300"`` when p underflows to 0 (a t-test with
    a huge t); ``undefined`` when p is not finite."""
    if not np.isfinite(p):
        return undefined
    return "p " + format_p_value(p) if p == 0 else "p = " + format_p_value(p)


def count_noun(low: int, noun: str, high: int | None = None, plural: str | None = None) -> str:
    """A count with its noun in the right number: ``count_noun(1, "episode")`` is
    "1 episode", ``count_noun(10, "episode")`` "10 episodes", and a range
    ``count_noun(1, "neighbour", 2)`` "1 or 2 neighbours" (``high`` equal to ``low`` is one
    count). ``plural`` is the plural when it is not ``noun + "s"``."""
    many = plural if plural is not None else noun + "s"
    if high is None or high == low:
        return f"{low} {noun if low == 1 else many}"
    return f"{low} or {high} {many}"


def format_p_value(p: float) -> str:
    """The number of :func:`format_p` alone, for table cells: ``"1.2e-05"``, ``"0.123"``,
    ``"< 1e-300"`` (p underflowed to 0) or ``"n/a"``."""
    if not np.isfinite(p):
        return "n/a"
    if p == 0:
        return "< 1e-300"
    return f"{p:.1e}" if p < 1e-3 else f"{p:.3f}"


#: The words of the marks a verdict gives (the one home of the words; the rules of
#: :mod:`skillpaper.book.verdicts.rules` return them).
REPRODUCED, PARTLY, NOT_REPRODUCED = "reproduced", "partly", "not reproduced"
#: The mark of a claim no run can reproduce (numbered apart in the table).
BY_CONSTRUCTION = "cannot be reproduced"
#: The four marks of a claim of the paper, best first.
MARKS = (REPRODUCED, PARTLY, NOT_REPRODUCED, BY_CONSTRUCTION)
#: The marks of claims a run can decide (the counts of the summary).
CLAIM_MARKS = (REPRODUCED, PARTLY, NOT_REPRODUCED)

#: Icon and colour of each mark (the colour is never the only cue: icon and word go with it).
MARK_STYLE = {
    REPRODUCED: ("✔", "#007a5a"),
    PARTLY: ("◐", "#8a5a00"),
    NOT_REPRODUCED: ("✘", "#b3261e"),
    BY_CONSTRUCTION: ("⊘", "#555555"),
}

#: The book's chapters (file stem -> title), in reading order.
CHAPTERS = {
    "intro": "Introduction and scorecard",
    "gridworld": "Grid world and sensors",
    "invariant_feature": "The affine invariant feature",
    "skills_options": "Skills and options",
    "main_results": "Main results",
    "ablation_beta": "Ablation: bias intensity β",
    "ablation_intrinsic": "Ablation: intrinsic reward",
    "sensitivity": "Sensitivity to the unstated choices",
    "stress_tests": "Stress tests",
    "failure_remedy": "When the skills do not fit: the failure and a remedy",
    "four_rooms": "The options framework on its home ground",
    "discussion": "Discussion",
    "compute": "Compute",
    "data": "Data",
    "interpretations": "Interpretations",
}
#: Chapters a scorecard row may link to (those in the table of contents). A row whose chapter
#: is not listed here shows the chapter's title without a link.
LINKED_CHAPTERS = (
    "gridworld",
    "invariant_feature",
    "skills_options",
    "main_results",
    "ablation_beta",
    "ablation_intrinsic",
    "sensitivity",
    "stress_tests",
    "failure_remedy",
    "four_rooms",
    "discussion",
    "compute",
    "data",
    "interpretations",
)


def _slug(mark: str) -> str:
    return mark.replace(" ", "-")


def mark_html(mark: str, key: str | None = None) -> str:
    """A mark as the book shows it: icon, colour and word in one span (class ``sp-mark``,
    ``data-claim`` the row's key)."""
    if mark not in MARK_STYLE:
        raise ValueError(f"mark {mark!r} is not one of {tuple(MARK_STYLE)}")
    icon, colour = MARK_STYLE[mark]
    claim = f' data-claim="{html.escape(key)}"' if key else ""
    return (
        f'<span class="sp-mark sp-mark-{_slug(mark)}"{claim} '
        f'style="color:{colour};font-weight:600">{icon}&nbsp;{mark}</span>'
    )


def fact_html(fact) -> str:
    """A shared number as the book shows it: a span (class ``sp-fact``, ``data-fact`` its
    key) around its text."""
    return (
        f'<span class="sp-fact" data-fact="{html.escape(fact.key)}">{html.escape(fact.text)}</span>'
    )


def _strong(text: str) -> str:
    """``**bold**`` of a template as ``<strong>`` (the span holds HTML, not Markdown)."""
    return re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", text)


def verdict_html(key: str, part: str, text: str) -> str:
    """A rendered registry entry as the book shows it: a span (class ``sp-verdict``,
    ``data-verdict`` its key and ``data-part`` the part) around its Markdown text."""
    return (
        f'<span class="sp-verdict" data-verdict="{html.escape(key)}" '
        f'data-part="{html.escape(part)}">{_strong(html.escape(text))}</span>'
    )


def _cell(text) -> str:
    return link_spec(str(text).replace("|", "\\|").replace("\n", " "))


def _chapter_link(stem: str, linked: Iterable[str], anchor: str | None = None) -> str:
    """A link to chapter ``stem`` (to its section ``anchor`` if given) whose text is the
    chapter's own title (a ``{doc}`` role takes it from the page)."""
    title = CHAPTERS[stem]
    if stem not in set(linked):
        return title
    if isinstance(anchor, str) and anchor:  # a frame holds a missing anchor as None or NaN
        return f"{{ref}}`{title} <{anchor}>`"
    return f"{{doc}}`{stem}`"


def to_markdown(
    card: pd.DataFrame, linked: Iterable[str] = LINKED_CHAPTERS, paper_says: bool = True
) -> str:
    """The scorecard as a Markdown (MyST) pipe table of five columns: #, the mark
    (:func:`mark_html`, second so that a narrow screen shows it), the claim with its source
    (a link to the chapter that shows it when the chapter is in ``linked``), what the paper
    says (and, in italics, which part of the claim is our reading) and what we find. With
    ``paper_says=False`` the fourth column is left out (the page shows it apart,
    :func:`paper_says_markdown`). Rows that cannot be reproduced by construction are
    numbered apart (C1, C2, ...), after the claims."""
    linked = tuple(linked)
    says_head = " The paper says |" if paper_says else ""
    head = f"| # | Mark | Claim |{says_head} We find |\n|---|---|---|{'---|' * paper_says}---|\n"
    lines = []
    for number, r in _numbered(card):
        title = _cell(r.claim)
        if r.chapter in linked:
            title = f"{{doc}}`{title} <{r.chapter}>`"
        says = f" {_says(r)} |" if paper_says else ""
        lines.append(
            f"| {number} | {mark_html(r.mark, r.key)} | {title} ({_cell(r.source)}) |{says} "
            f"{_cell(r.we_find)} |"
        )
    return head + "\n".join(lines) + "\n"


def paper_says_markdown(card: pd.DataFrame) -> str:
    """What the paper says for each row of the scorecard, numbered as in :func:`to_markdown`:
    #, the claim, the paper's words and, in italics, the part of the claim that is our
    reading."""
    head = "| # | Claim | The paper says |\n|---|---|---|\n"
    lines = [f"| {number} | {_cell(r.claim)} | {_says(r)} |" for number, r in _numbered(card)]
    return head + "\n".join(lines) + "\n"


def dropdown(title: str, markdown: str) -> str:
    """``markdown`` inside a collapsed MyST dropdown (sphinx-design) whose bar reads ``title``:
    a long table the reader opens when needed, shown in the HTML without code."""
    if "\n" in title or not title.strip():
        raise ValueError(f"a dropdown's title is one non-empty line, not {title!r}")
    fence = ":" * max(
        4, max((len(m) for m in re.findall(r"^:{3,}", markdown, re.M)), default=0) + 1
    )
    return f"{fence}{{dropdown}} {title}\n{markdown.strip()}\n{fence}\n"


def _numbered(card: pd.DataFrame):
    """``(number, row)`` of the scorecard: the claims 1, 2, ..., then the rows that cannot be
    reproduced by construction, C1, C2, ..."""
    for prefix, part in (
        ("", card[card["mark"] != BY_CONSTRUCTION]),
        ("C", card[card["mark"] == BY_CONSTRUCTION]),
    ):
        for i, r in enumerate(part.itertuples(index=False), start=1):
            yield f"{prefix}{i}", r


def _says(r) -> str:
    says = _cell(r.paper_says)
    if r.reading:
        says += f"; *our reading: {_cell(r.reading)}*"
    return says


def findings_markdown(findings: pd.DataFrame, linked: Iterable[str] = LINKED_CHAPTERS) -> str:
    """The findings as a Markdown pipe table, most consequential first: #, class (1 changes
    whether to use the method, 2 how much it helps, 3 detail), finding, what we find, the
    number, the chapter (a link)."""
    linked = tuple(linked)
    head = "| # | Class | Finding | We find | Number | Shown in |\n|---|---|---|---|---|---|\n"
    ranked = findings.sort_values("consequence", kind="stable")
    lines = [
        f"| {i} | {r.consequence} | {_cell(r.finding)} | {_cell(r.we_find)} | "
        f"{_cell(r.number)} | {_chapter_link(r.chapter, linked, r.anchor)} |"
        for i, r in enumerate(ranked.itertuples(index=False), start=1)
    ]
    return head + "\n".join(lines) + "\n"


def shown(table: pd.DataFrame, digits: int = 1, empty: str = "not reached") -> pd.DataFrame:
    """``table`` as the book shows it: numbers with ``digits`` decimals (integers as they
    are), a column whose name starts with ``p`` as p-values
    (:func:`format_p_value`), a missing value as ``empty``."""

    def cell(x, is_p):
        if isinstance(x, bool) or not isinstance(x, int | float):
            return str(x)
        if x != x:  # NaN
            return empty
        if is_p:
            return format_p_value(float(x))
        if isinstance(x, int):
            return str(x)
        return f"{float(x):.{digits}f}"

    out = table.copy()
    for col in out.columns:
        is_p = str(col).startswith("p")
        out[col] = [cell(x, is_p) for x in out[col].tolist()]
    return out
