"""skillpaper.book.verdicts.registry: an entry is registered once, in a known chapter, with an
example per outcome; every entry renders every outcome from its constructed numbers; every
template belongs to an entry and names only its numbers."""

from __future__ import annotations

import re
import string

import pytest

from skillpaper.book.presentation import (
    findings_markdown,
)
from skillpaper.book.verdicts import REGISTRY
from skillpaper.book.verdicts.book import findings_table
from skillpaper.book.verdicts.registry import PARTS, templates


def test_a_finding_is_one_registered_entry():
    from skillpaper.book.verdicts import registry as R
    from skillpaper.book.verdicts import rules

    with pytest.raises(ValueError, match="twice"):
        R.entry("goal_fit", "stress_tests", source="x", consequence=1, rule=rules.grows,
                outcomes=("grows", "mixed"), examples={"grows": {}, "mixed": {}})(len)  # fmt: skip
    with pytest.raises(ValueError, match="chapter"):
        R.entry("other", "nowhere", source="x", consequence=1, rule=rules.grows,
                outcomes=("grows",), examples={"grows": {}})  # fmt: skip
    with pytest.raises(ValueError, match="consequence"):
        R.entry("other", "sensitivity", source="x", consequence=4, rule=rules.grows,
                outcomes=("grows",), examples={"grows": {}})  # fmt: skip
    with pytest.raises(ValueError, match="examples"):
        R.entry("other", "sensitivity", source="x", consequence=3, rule=rules.grows,
                outcomes=("grows", "mixed"), examples={"grows": {}})  # fmt: skip
    verdicts = {k: e.render(e.examples[e.outcomes[0]]) for k, e in R.REGISTRY.items()}
    table = findings_table(verdicts)
    text = findings_markdown(table)
    assert "{doc}`sensitivity`" in text and "](" not in text
    assert list(table.sort_values("consequence", kind="stable")["key"])[:4] == [
        "goal_fit",
        "failure_mechanism",
        "remedy",
        "macro_gap",
    ]


# --- the registry -------------------------------------------------------------------------
@pytest.mark.parametrize("key", list(REGISTRY))
def test_every_entry_renders_every_outcome_from_constructed_numbers(key):
    e = REGISTRY[key]
    assert e.consequence in (1, 2, 3) and e.source and e.statement
    assert set(e.examples) == set(e.outcomes) and len(e.outcomes) >= 2
    titles = set()
    for outcome in e.outcomes:
        assert e.decide(e.examples[outcome]) == outcome, (key, outcome)
        v = e.render(e.examples[outcome])
        for part in PARTS:
            text = getattr(v, part)
            assert "{" not in text and "}" not in text, (key, outcome, part)
            if part != "headline" or e.consequence < 3:
                assert text.strip(), (key, outcome, part)
        assert re.search(r"\d", v.number), (key, outcome)
        titles.add(v.title)
    assert len(titles) == len(e.outcomes), f"{key}: one title per outcome"


def test_every_template_belongs_to_an_entry_and_names_only_its_numbers():
    blocks = {k: v for k, v in templates().items() if not k.startswith(("claim:", "page:"))}
    assert set(blocks) == set(REGISTRY) | {"headline_counts"}
    for key, e in REGISTRY.items():
        fields = set()
        for part, text in blocks[key].items():
            head = part.split(":")[0]
            assert head in (*PARTS, "statement"), (key, part)
            if ":" in part:
                assert part.split(":")[1] in e.outcomes, (key, part)
            fields |= {f.split(":")[0] for _, f, _, _ in string.Formatter().parse(text) if f}
        for outcome in e.outcomes:
            assert fields <= set(e.examples[outcome]), (key, fields - set(e.examples[outcome]))


def test_every_page_block_renders_every_variant_and_names_a_missing_number():
    """The pages' own words (``## page:<name>``) render from constructed numbers in every
    variant, and a number the page does not give names the block."""
    from skillpaper.book.verdicts.registry import prose

    blocks = {k: v for k, v in templates().items() if k.startswith("page:")}
    assert "page:dev_cycle" in blocks
    for block, parts in blocks.items():
        for part, text in parts.items():
            head, _, variant = part.partition(":")
            fields = {f.split(":")[0] for _, f, _, _ in string.Formatter().parse(text) if f}
            numbers = {f: 7 for f in fields}
            out = prose(block, head, numbers, variant or None)
            assert out and "{" not in out and "7" in out, (block, part)
            if fields:
                with pytest.raises(KeyError, match=re.escape(block)):
                    prose(block, head, dict(list(numbers.items())[1:]), variant or None)
