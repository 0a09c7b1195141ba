"""The Interpretations page's tables, built by :mod:`skillpaper.book.interpretations` from constructed
settings, fixed settings and effects (the page only shows them)."""

from __future__ import annotations

import pandas as pd
import pytest

from skillpaper.book import interpretations as I


def _settings():
    return pd.DataFrame(
        [
            dict(section=1, field="room_size", doc="side | cells, SPEC §1", default="17",
                 source="[paper]", alternatives="``25``", swept=""),
            dict(section=1, field="n_obstacles", doc="obstacles", default="60",
                 source="[choice]", alternatives="30, 90", swept="sensitivity"),
            dict(section=3, field="feature_form", doc="eq. (1)", default="sqrt",
                 source="[choice]", alternatives="squared", swept=""),
        ]
    )  # fmt: skip


def _fixed():
    return pd.DataFrame(
        [dict(section=1, setting="walls", default="a | border", source="[choice]",
              alternatives="none", why="see SPEC §2")]
    )  # fmt: skip


def _effects():
    return pd.DataFrame(
        [
            dict(sweep="sensitivity", label="n_obstacles=30", fields=("n_obstacles",),
                 proposed=40.04, base=50.0, p=1e-5, ordering=True),
            dict(sweep="sensitivity", label="n_obstacles=90, beta=2", fields=("n_obstacles", "beta"),
                 proposed=70.0, base=50.0, p=0.2, ordering=False),
            dict(sweep="beta", label="beta=2", fields=("beta",), proposed=1.0, base=2.0, p=0.5,
                 ordering=None),
        ]
    )  # fmt: skip


def test_page_numbers_count_fields_choices_and_fixed_settings():
    assert I.page_numbers(_settings(), _fixed()) == {"i_fields": 3, "i_choices": 2, "i_fixed": 1}


def test_table_cell_escapes_pipes_and_links_spec_items():
    assert I.table_cell("a | b ``x``") == "a \\| b `x`"
    assert I.table_cell("SPEC §1") == "{ref}`SPEC §1 <spec-1>`"
    assert I.table_cell(3) == "3"


def test_effect_text_reports_every_alternative_and_the_ordering():
    text = I.effect_text("n_obstacles", _effects())
    assert text.startswith("default 50.0; 30 → 40.0 (p ")
    assert "; ordering holds)" in text and "n_obstacles=90, beta=2 → 70.0" in text
    assert "ordering **fails**" in text
    assert "ordering" not in I.effect_text("beta", _effects().iloc[[2]])
    assert I.effect_text("room_size", _effects()) == "not swept"


def test_where_swept_links_each_chapter_once():
    assert I.where_swept("") == "—"
    one = I.where_swept("sensitivity")
    assert one.count("](") == 1 and one.endswith("(sensitivity.ipynb)")
    assert I.where_swept("sensitivity, sensitivity") == one


def test_section_markdown_lists_the_sections_settings_and_effects():
    md = I.section_markdown(1, _settings(), _fixed(), _effects())
    lines = md.splitlines()
    assert lines[0] == "| Setting | Default | Source | Alternatives |"
    assert (
        "| `room_size`: side \\| cells, {ref}`SPEC §1 <spec-1>` | `17` | [paper] | `25` |" in lines
    )
    assert any(ln.startswith("| `n_obstacles`") and "; run in [" in ln for ln in lines)
    assert (
        "| walls (not a field) | a \\| border | [choice] | none; see {ref}`SPEC §2 <spec-2>` |"
        in lines
    )
    assert "**Measured effect**" in md and "- `n_obstacles`: default 50.0; 30 → 40.0" in md
    assert "feature_form" not in md
    md3 = I.section_markdown(3, _settings(), _fixed(), _effects())
    assert "feature_form" in md3 and "Measured effect" not in md3
    with pytest.raises(ValueError, match="section"):
        I.section_markdown(99, _settings(), _fixed(), _effects())


def test_beyond_paper_lists_the_varied_settings_under_their_items():
    md = I.beyond_paper_markdown(_settings())
    assert "| `feature_form`: eq. (1) | `sqrt` | {ref}`§3 <spec-3>` | `squared` |" in md
    assert "room_size" not in md and "macro-actions" in md


def test_values_cell_sets_each_alternative_as_code():
    assert I.values_cell("False") == "`False`"
    assert I.values_cell("-0.5, 0, 0.1") == "`-0.5`, `0`, `0.1`"
    assert I.values_cell("any valid value") == "any valid value"
    assert I.values_cell("``25``") == "`25`"  # already code: as table_cell gives it
    md = I.section_markdown(1, _settings(), _fixed(), _effects())
    assert any(ln.startswith("| `n_obstacles`") and "| `30`, `90`; run in [" in ln
               for ln in md.splitlines())  # fmt: skip
