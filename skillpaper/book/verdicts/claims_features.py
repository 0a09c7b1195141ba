"""Scorecard rows of Sec. II (Figs. 3-4, the invariant feature) and Sec. IV-A (skills).

Each row's mark comes from a rule of :mod:`skillpaper.book.verdicts.rules` with the thresholds of
:mod:`skillpaper.book.verdicts.rows`."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from skillpaper.analysis.paths import PAPER_M, figure_4_relations

from . import rules
from .rows import (
    MAGNITUDE_CLOSE,
    MAGNITUDE_FACTOR,
    PARTIAL_SHARE,
    ROBUST_SHARE,
    claim_row,
    phrase,
)

__all__ = ["feature_rows", "skill_rows"]


# ---------------------------------------------------------------------------------------
# Sec. II, Figs. 3-4
# ---------------------------------------------------------------------------------------
def _share(sweep, rel: str) -> float | None:
    if sweep is None or len(sweep) == 0:
        return None
    return float(np.mean(sweep[rel].astype(bool)))


def _relation_mark(main: bool, share: float | None) -> tuple[str, str]:
    """Mark and text for one Fig. 4 relation on the constructed paths (``main``) and in a
    ``share`` of the path variants: reproduced if it holds on the constructed paths and in
    at least :data:`ROBUST_SHARE` (90 %) of the variants; partly if it holds on one of the
    two (on our paths, or in most variants); not reproduced otherwise. Without variants:
    holds or not. The text is the block ``claim:relation`` of templates.md."""
    variant = ("holds" if main else "fails") + ("" if share is None else "_variants")
    text = phrase("relation", "item", {"share_pct": 100 * (share or 0.0)}, variant)
    mark = rules.relation(dict(holds=main, share=share), robust_share=ROBUST_SHARE,
                          partial_share=PARTIAL_SHARE)  # fmt: skip
    return mark, text


def feature_rows(M: Mapping[str, float], sweep=None, rtol: float = 1e-9) -> list[dict]:
    """Rows for the invariant-feature claims of Sec. II (Figs. 3-4).

    ``M`` maps ``"M1"``, ``"M2"`` (Fig. 3, the affinely related pair), ``"M3"`` (Fig. 4,
    longer walk-around) and ``"M4"`` (shorter walk-around) to the values of eq. (1) on the
    constructed paths of :mod:`skillpaper.analysis.paths`; ``sweep`` is optionally its
    :func:`~skillpaper.analysis.paths.figure_4_sweep` frame (the relations over path variants).

    Rows and marks:
        ``equal_M``: M1 = M2 up to ``rtol`` (reproduced or not);
        ``first_inequality``: |M1 - M3| > |M1 - M4| (:func:`_relation_mark`);
        ``second_inequality``: one row. The paper prints |M1 - M4| < |M3 - M4|, but its own
        printed values (30.62 against 8.60) and its sentence ("existence of walk around
        movement makes greater distinction than the difference of length") say
        |M1 - M4| > |M3 - M4|; the row states this contradiction and scores the reading the
        values and the sentence agree on (:func:`_relation_mark`);
        ``printed_sign``: the printed values are negative, which eq. (1), a square root,
        cannot give: cannot be reproduced, by construction, unless our M had those signs;
        ``printed_magnitude``: reproduced if every |M| is within 5 % of the printed one,
        partly if within a factor of 2, else not (SPEC §3).
    """
    m1, m2, m3, m4 = (float(M[k]) for k in ("M1", "M2", "M3", "M4"))
    pr = PAPER_M
    rows = [claim_row("equal_M", dict(m1=m1, m2=m2), rules.equal(dict(a=m1, b=m2), rtol=rtol),
                      "invariant_feature")]  # fmt: skip
    mine = {"M1": m1, "M3": m3, "M4": m4}

    def gap(a, b, values):
        return abs(values[a] - values[b])

    ours = figure_4_relations(m1, m3, m4)
    mark, text = _relation_mark(bool(ours["first"]), _share(sweep, "first"))
    first = dict(pr13=gap("M1", "M3", pr), pr14=gap("M1", "M4", pr), g13=gap("M1", "M3", mine),
                 g14=gap("M1", "M4", mine), relation=text)  # fmt: skip
    rows.append(claim_row("first_inequality", first, mark, "invariant_feature"))
    printed_ok = figure_4_relations(pr["M1"], pr["M3"], pr["M4"])["second_printed"]
    mark, text = _relation_mark(bool(ours["second_numbers"]), _share(sweep, "second_numbers"))
    second = dict(pr14=gap("M1", "M4", pr), pr34=gap("M3", "M4", pr), g14=gap("M1", "M4", mine),
                  g34=gap("M3", "M4", mine), relation=text)  # fmt: skip
    rows.append(claim_row("second_inequality", second, mark, "invariant_feature",
                          variants={"paper_says": "consistent" if printed_ok else "contradiction"}))  # fmt: skip
    ours_all = {k: float(M[k]) for k in pr}
    same_sign = all(np.sign(ours_all[k]) == np.sign(v) for k, v in pr.items())
    rows.append(claim_row("printed_sign",
                          dict(ours=", ".join(f"{k} = {v:.2f}" for k, v in ours_all.items())),
                          rules.same_sign(dict(same=same_sign)), "invariant_feature"))  # fmt: skip
    ratios = [abs(ours_all[k]) / abs(v) for k, v in pr.items()]
    mark = rules.ratios_near_one(dict(ratios=ratios), close=MAGNITUDE_CLOSE,
                                 factor=MAGNITUDE_FACTOR)  # fmt: skip
    rows.append(claim_row("printed_magnitude", dict(ratios=", ".join(f"{r:.3f}" for r in ratios)),
                          mark, "invariant_feature"))  # fmt: skip
    return rows


# ---------------------------------------------------------------------------------------
# Sec. IV-A: skills
# ---------------------------------------------------------------------------------------
def skill_rows(results) -> list[dict]:
    """Row ``skills_optimal`` for "skill is acquired from execution of optimal policy for
    sub-task" (Sec. IV-A).

    ``results.skill_lengths[trial, skill]`` holds T_Lambda. In the acquisition room the
    cells along the wall are never obstacles (SPEC §1), so a shortest path from (1, 1) to
    (n, n) has 2 (n - 1) moves. Mark: reproduced if every skill has that length, partly if at
    least half do, else not reproduced.
    """
    lengths = np.asarray(results.skill_lengths)
    if lengths.size == 0:
        return []
    n, shortest = results.config.skill_room_size, results.config.skill_length
    share = float(np.mean(lengths == shortest))
    mark = rules.share_at_least(dict(share=share), full=1.0, part=PARTIAL_SHARE)
    numbers = dict(shortest=shortest, n=n, share_pct=100 * share, total=lengths.size,
                   longest=int(lengths.max()))  # fmt: skip
    return [
        claim_row(
            "skills_optimal",
            numbers,
            mark,
            "skills_options",
            variants={"reading": results.config.skill_acceptance},
        )
    ]
