"""The registry of the book's verdicts: every finding beyond the paper as data, one rule each.

An :class:`Entry` has

- ``id``, ``chapter`` and ``anchor`` (the section that shows it) and ``source`` (the runs,
  by the names of :class:`skillpaper.book.verdicts.runs.BookRuns`, that produce it);
- ``consequence``: 1 if it changes whether to use the method, 2 if it changes how much the
  method helps, 3 if it is detail (the one-screen verdict states every class 1 and 2 entry);
- ``group``: ``"findings"`` (the book's findings beyond the paper, computed for every page by
  :func:`skillpaper.book.verdicts.book_verdict` and listed in the findings table) or ``"rooms"``
  (the claims of Sutton, Precup & Singh (1999) and the paper's ordering in four rooms, scored
  apart in the chapter "The options framework on its home ground" and computed, from that
  chapter's own runs, by :func:`skillpaper.book.verdicts.rooms_page.rooms_verdict`);
- ``statistic(runs) -> dict``: the numbers it reads from the named cached runs;
- ``rule(numbers, **params) -> outcome``: a pure function of :mod:`skillpaper.book.verdicts.rules`
  with its thresholds as the named ``params`` of the entry;
- ``outcomes``: every outcome the rule can give, and ``examples``: constructed numbers that
  give each one (a unit test renders every entry for every outcome from them);
- its prose in ``templates.md`` (next to this module), which a writer edits without touching
  Python: per entry a ``statement`` and, per outcome, a ``title``, a ``text``, a short
  ``number`` and (class 1 and 2) a ``headline`` sentence, each a :meth:`str.format` template
  over the numbers.

How to add an entry (for example a new rival or remedy of the stress tests):

1. write its rule in :mod:`skillpaper.book.verdicts.rules` if none fits (a pure function
   ``rule(numbers, *, threshold...) -> outcome``) and a unit test for each outcome;
2. write its statistic, a function of :class:`BookRuns` returning a dict of numbers (read the
   runs through :meth:`BookRuns.run`; add a run name there if the run is new), and register
   it with :func:`entry` (``findings.py`` holds the book's entries);
3. add a ``## <id>`` block to ``templates.md`` with ``### statement`` and, for each outcome,
   ``### title: <outcome>``, ``### text: <outcome>``, ``### number: <outcome>`` (a block
   without ``: <outcome>`` serves every outcome) and, for class 1 and 2, ``### headline:``.

``tests/test_verdict.py`` then renders it for every outcome and the pages show it wherever
they glue its key (``v_<id>``, ``v_<id>_title``, ``v_<id>_number``).
"""

from __future__ import annotations

import re
import string
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

__all__ = [
    "Entry",
    "Verdict",
    "REGISTRY",
    "entry",
    "prose",
    "templates",
    "TEMPLATE_FILE",
    "CLASSES",
    "GROUPS",
    "group_entries",
]

TEMPLATE_FILE = Path(__file__).with_name("templates.md")
#: The consequence classes.
CLASSES = {1: "changes whether to use the method", 2: "changes how much the method helps",
           3: "detail"}  # fmt: skip
#: The groups of entries (see the module's docstring).
GROUPS = ("findings", "rooms")
#: The parts of an entry's prose.
PARTS = ("title", "text", "number", "headline")


@cache
def templates(path: Path = TEMPLATE_FILE) -> dict[str, dict[str, str]]:
    """``{id: {"statement": ..., "title:<outcome>": ..., "text": ..., ...}}`` from the
    templates file: ``## <id>`` opens an entry, ``### <part>`` or ``### <part>: <outcome>``
    a template; the text up to the next heading (stripped, lines joined) is the template.
    A ``# `` heading opens a part of the file whose text belongs to no entry. The blocks
    ``claim:<key>`` are the scorecard's rows (:func:`skillpaper.book.verdicts.rows.claim_row`)."""
    out: dict[str, dict[str, str]] = {}
    current, part, lines = None, None, []

    def close():
        if current is not None and part is not None:
            out[current][part] = " ".join(s.strip() for s in lines if s.strip())

    for raw in path.read_text(encoding="utf-8").splitlines():
        if raw.startswith("# "):  # a part of the file: its text belongs to no entry
            close()
            current, part, lines = None, None, []
        elif raw.startswith("## "):
            close()
            current, part, lines = raw[3:].strip(), None, []
            if current in out:
                raise ValueError(f"{path.name}: entry {current!r} appears twice")
            out[current] = {}
        elif raw.startswith("### "):
            close()
            part, lines = re.sub(r"\s*:\s*", ":", raw[4:].strip()), []
        elif part is not None:
            lines.append(raw)
    close()
    return out


@dataclass(frozen=True)
class Verdict:
    """An entry rendered from its numbers."""

    id: str
    outcome: str
    consequence: int
    title: str
    text: str
    number: str
    headline: str
    numbers: Mapping = field(repr=False, default_factory=dict)


@dataclass(frozen=True)
class Entry:
    id: str
    chapter: str
    anchor: str | None
    source: str
    consequence: int
    statistic: Callable
    rule: Callable
    params: Mapping = field(default_factory=dict)
    outcomes: tuple[str, ...] = ()
    examples: Mapping = field(default_factory=dict)
    group: str = "findings"

    def decide(self, numbers: Mapping) -> str:
        """The outcome of the rule for ``numbers``."""
        out = self.rule(numbers, **self.params)
        if out not in self.outcomes:
            raise ValueError(f"entry {self.id!r}: rule gave {out!r}, not one of {self.outcomes}")
        return out

    @property
    def statement(self) -> str:
        return templates()[self.id]["statement"]

    def template(self, part: str, outcome: str) -> str:
        t = templates().get(self.id, {})
        if f"{part}:{outcome}" in t:
            return t[f"{part}:{outcome}"]
        if part in t:
            return t[part]
        if part == "headline" and self.consequence == 3:
            return ""
        raise KeyError(f"templates.md: entry {self.id!r} has no {part!r} for {outcome!r}")

    def render(self, numbers: Mapping) -> Verdict:
        """The entry's verdict: the outcome of its rule and its templates filled in."""
        outcome = self.decide(numbers)
        text = {p: fill(self.template(p, outcome), numbers, self.id) for p in PARTS}
        return Verdict(self.id, outcome, self.consequence, numbers=dict(numbers), **text)

    def compute(self, runs) -> Verdict:
        return self.render(self.statistic(runs))


def fill(template: str, numbers: Mapping, key: str) -> str:
    """``template`` formatted with ``numbers``; a field not in ``numbers`` names the entry ``key``."""
    names = {f for _, f, _, _ in string.Formatter().parse(template) if f}
    missing = {n.split(".")[0].split("[")[0] for n in names} - set(numbers)
    if missing:
        raise KeyError(f"templates.md: entry {key!r} uses {sorted(missing)}, not in its numbers")
    return template.format(**numbers)


def prose(block: str, part: str, numbers: Mapping, variant: str | None = None) -> str:
    """The template ``part`` of the block ``block`` of templates.md (``part: variant`` when
    the block has one for ``variant``), filled with ``numbers``: the words of a page that are
    no entry's (``page:<name>`` blocks) and of the scorecard's rows (``claim:<key>``)."""
    t = templates().get(block)
    if t is None:
        raise KeyError(f"templates.md has no block {block!r}")
    if variant is not None and f"{part}:{variant}" in t:
        text = t[f"{part}:{variant}"]
    elif part in t:
        text = t[part]
    else:
        raise KeyError(f"templates.md: block {block!r} has no {part!r} ({variant=})")
    return fill(text, numbers, block)


#: Every entry, in the order of the findings table.
REGISTRY: dict[str, Entry] = {}


def entry(id: str, chapter: str, *, source: str, consequence: int, rule: Callable,
          outcomes: tuple[str, ...], examples: Mapping, anchor: str | None = None,
          group: str = "findings", **params):  # fmt: skip
    """Register the decorated statistic ``f(runs) -> numbers`` as entry ``id``."""
    from skillpaper.book.presentation import CHAPTERS

    if chapter not in CHAPTERS:
        raise ValueError(f"chapter {chapter!r} is not one of {tuple(CHAPTERS)}")
    if consequence not in CLASSES:
        raise ValueError(f"consequence {consequence!r} is not one of {tuple(CLASSES)}")
    if group not in GROUPS:
        raise ValueError(f"group {group!r} is not one of {GROUPS}")
    if set(examples) != set(outcomes):
        raise ValueError(f"entry {id!r}: examples for {sorted(examples)}, outcomes {outcomes}")

    def register(fn):
        if id in REGISTRY:
            raise ValueError(f"entry {id!r} is registered twice")
        REGISTRY[id] = Entry(id, chapter, anchor, source, consequence, fn, rule, params,
                             tuple(outcomes), examples, group)  # fmt: skip
        return fn

    return register


def group_entries(group: str = "findings") -> dict[str, Entry]:
    """The entries of ``group`` (one of :data:`GROUPS`), in registry order."""
    if group not in GROUPS:
        raise ValueError(f"group {group!r} is not one of {GROUPS}")
    return {k: e for k, e in REGISTRY.items() if e.group == group}
