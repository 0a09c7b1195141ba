"""skillpaper.analysis.rival: the strongest macro-action variant over the goal placements, the
comparison of the proposed method with its rival, and the four variants of the two open
details (SPEC §10)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from skillpaper import PaperConfig
from skillpaper.analysis import rival


# --- the strongest rival ----------------------------------------------------------------
def test_strongest_variant_is_the_lowest_mean_over_the_placements():
    table = pd.DataFrame(
        {"a": [40.0, 200.0], "b": [37.0, 260.0], "c": [60.0, 150.0]}, index=["room", "far"]
    )
    table.loc["all placements"] = table.mean(axis=0)
    assert rival.strongest_variant(table) == "c"  # the best in the room is not the strongest
    table.loc["all placements", "a"] = 105.0
    assert rival.strongest_variant(table) == "a"  # ties go to the earlier column
    table.loc["all placements", "b"] = np.nan
    with pytest.raises(ValueError, match="no mean"):
        rival.strongest_variant(table)


def test_rival_comparison():
    proposed = np.array([30.0, 32.0, 35.0, 31.0])
    out = rival.rival_comparison(proposed, proposed + [5.0, 6.0, 5.5, 6.5], proposed + 100)
    assert out["diff"] == pytest.approx(5.75) and out["poi"] == 1.0
    assert out["lead_holds"] and out["gap_closed"] == pytest.approx((100 - 5.75) / 100)
    out = rival.rival_comparison(proposed, proposed + [1.0, -1.0, 0.5, -0.5])
    assert not out["lead_holds"]


def test_the_variants_cover_both_details_in_every_combination():
    combos = {
        (
            PaperConfig().replace(**c).macro_max_over_macros,
            PaperConfig().replace(**c).macro_primitive_updates,
        )
        for c in rival.MACRO_VARIANTS.values()
    }
    assert len(combos) == 4
    assert rival.MACRO_VARIANTS[rival.DEFAULT_VARIANT] == {}
