"""skillpaper.book.verdicts.rows: the scorecard rows' words are templates; every part and
variant renders from constructed numbers, and the skills row states the acquisition rule in
force."""

from __future__ import annotations

import string

import pytest

from skillpaper.book.verdicts.registry import templates
from skillpaper.config import PaperConfig


def test_the_skills_row_states_the_acquisition_rule_in_force():
    """The skills row's "our reading" follows ``skill_acceptance``: one text per allowed
    value, and the default's text is the optimality check, not an earlier stopping rule."""
    from skillpaper.book.verdicts.rows import phrase
    from skillpaper.config import CHOICES

    texts = {v: phrase("skills_optimal", "reading", {}, v) for v in CHOICES["skill_acceptance"]}
    assert "optimal" in texts[PaperConfig().skill_acceptance]
    assert len(set(texts.values())) == len(texts) and all(texts.values())
    with pytest.raises(KeyError, match="skills_optimal"):
        phrase("skills_optimal", "reading", {}, "random")


def test_every_claim_row_renders_every_variant_from_constructed_numbers():
    """The scorecard rows' words are templates (``## claim:<key>``): each part and variant
    renders from constructed numbers, every row part is there, and a field the numbers lack
    names its block."""
    from skillpaper.book.verdicts.rows import ROW_PARTS, phrase

    blocks = {k[len("claim:") :]: v for k, v in templates().items() if k.startswith("claim:")}
    assert len(blocks) >= 18
    for block, parts in blocks.items():
        heads = {part.split(":")[0] for part in parts}
        if block != "relation":
            assert heads >= set(ROW_PARTS) - {"reading"}, (block, heads)
        for part, text in parts.items():
            fields = {f.split(".")[0] for _, f, _, _ in string.Formatter().parse(text) if f}
            head, _, variant = part.partition(":")
            out = phrase(block, head, dict.fromkeys(fields, 1.5), variant or None)
            assert out.strip() and "{" not in out and "}" not in out, (block, part)
            if fields:
                with pytest.raises(KeyError, match=f"claim:{block}"):
                    phrase(block, head, {}, variant or None)
