"""What every scorecard row shares: its columns, its thresholds (named once, passed to the
rules of :mod:`skillpaper.book.verdicts.rules`) and a few helpers of the row makers."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from skillpaper.analysis.stats import paired_t
from skillpaper.book.presentation import CHAPTERS, format_p

from .rules import BY_CONSTRUCTION, CLAIM_MARKS, MARKS, NOT_REPRODUCED, PARTLY, REPRODUCED

__all__ = ["COLUMNS", "PAPER_P", "ALPHA", "ROBUST_SHARE", "PARTIAL_SHARE",
           "MAGNITUDE_CLOSE", "MAGNITUDE_FACTOR", "PAPER_STAGNATION", "PAPER_EPISODES",
           "FLAT", "ONSET_TOLERANCE", "EXHAUSTIVE", "MOSTLY_EXHAUSTIVE", "ISOTROPIC_R2",
           "MOST", "REPRODUCED", "PARTLY", "NOT_REPRODUCED", "BY_CONSTRUCTION", "MARKS",
           "CLAIM_MARKS", "ROW_PARTS", "phrase", "claim_row"]  # fmt: skip

#: Columns of a scorecard frame.
COLUMNS = ("key", "claim", "source", "reading", "paper_says", "we_find", "mark", "chapter")
#: Significance level the paper reports for every pair (Sec. IV-B).
PAPER_P = 0.001
#: Level at which a difference in the paper's direction counts as significant here.
ALPHA = 0.05
#: Share of the path variants in which a relation of Fig. 4 must hold to count as reproduced,
#: and the share that makes it partly reproduced.
ROBUST_SHARE, PARTIAL_SHARE = 0.9, 0.5
#: |M| ours / printed: reproduced within 5 %, partly within a factor of 2 (SPEC §3).
MAGNITUDE_CLOSE, MAGNITUDE_FACTOR = 0.05, 2.0
#: Episode from which the paper sees the intrinsic reward stagnate (Sec. IV-B, Fig. 11), of
#: the paper's 300; scaled to the run's number of episodes.
PAPER_STAGNATION = 200
PAPER_EPISODES = 300
#: "Flat" after episode 200: the late slope at most this share of the early one; "around
#: 200": within this many episodes (of 300).
FLAT, ONSET_TOLERANCE = 0.1, 50
#: "Exhaustive": at least this share of the state-action pairs tried (partly: the second).
EXHAUSTIVE, MOSTLY_EXHAUSTIVE = 0.95, 0.8
#: "Isotropic around the start": the start distance explains at least this R² of the counts.
ISOTROPIC_R2 = 0.5
#: "Most trials" (partly reproduced for the selective-exploration row).
MOST = 0.5

_SUBJECT = {"options": "The option framework", "proposed": "The proposed method"}


def _row(key, claim, source, paper_says, we_find, mark, chapter, reading="") -> dict:
    if mark not in MARKS:
        raise ValueError(f"mark {mark!r} is not one of {MARKS}")
    if chapter not in CHAPTERS:
        raise ValueError(f"chapter {chapter!r} is not one of {tuple(CHAPTERS)}")
    return dict(
        key=key, claim=claim, source=source, reading=reading, paper_says=paper_says,
        we_find=we_find, mark=mark, chapter=chapter,
    )  # fmt: skip


#: The parts of a scorecard row whose words are templates (``## claim:<key>`` in templates.md).
ROW_PARTS = ("claim", "source", "paper_says", "we_find", "reading")


def phrase(block: str, part: str, numbers: Mapping, variant: str | None = None) -> str:
    """The template ``part`` (``part: variant`` if the block has it) of the block
    ``claim:<block>`` of templates.md, filled with ``numbers``; a missing ``reading`` is ""."""
    from .registry import prose, templates

    parts = templates().get(f"claim:{block}")
    if parts is not None and part == "reading" and variant is None and "reading" not in parts:
        return ""  # a row without a reading of ours
    return prose(f"claim:{block}", part, numbers, variant)


def claim_row(key: str, numbers: Mapping, mark: str, chapter: str,
              variants: Mapping[str, str] | None = None) -> dict:  # fmt: skip
    """A scorecard row ``key`` whose words are the block ``claim:<key>`` of templates.md
    filled with ``numbers`` (``variants`` picks ``part: variant`` templates), its ``mark``
    decided by a rule of :mod:`skillpaper.book.verdicts.rules`."""
    v = variants or {}
    text = {p: phrase(key, p, numbers, v.get(p)) for p in ROW_PARTS}
    return _row(key, text["claim"], text["source"], text["paper_says"], text["we_find"], mark,
                chapter, reading=text["reading"])  # fmt: skip


def _fmt_p(p: float, n: int | None = None) -> str:
    """A p-value with its test (paired t-test over ``n`` trials, unadjusted)."""
    text = format_p(p, undefined="p undefined")
    return text if n is None else f"{text}, paired t-test over {n} trials, unadjusted"


def _paired_p(x: np.ndarray, y: np.ndarray) -> float:
    """Two-sided paired t-test p of ``x[trial]`` vs ``y[trial]`` with NaN pairs dropped
    (:func:`skillpaper.analysis.stats.paired_t`: NaN if fewer than two pairs)."""
    ok = np.isfinite(x) & np.isfinite(y)
    return paired_t(x[ok], y[ok])[1]
