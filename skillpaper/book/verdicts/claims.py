"""Scorecard rows of Sec. IV-B: the pairs of methods (Figs. 9-10), convergence and the
intrinsic reward of Fig. 11.

Each row's mark comes from a rule of :mod:`skillpaper.book.verdicts.rules` with the thresholds of
:mod:`skillpaper.book.verdicts.rows`."""

from __future__ import annotations

import numpy as np
import pandas as pd

from skillpaper.analysis.stats import (
    converged,
    intrinsic_slopes,
    intrinsic_windows,
    nanmean,
    paired_tests,
    probability_of_improvement,
    trial_statistic,
)

from . import rules
from .rows import (
    ALPHA,
    FLAT,
    ONSET_TOLERANCE,
    PAPER_EPISODES,
    PAPER_P,
    PAPER_STAGNATION,
    _fmt_p,
    _paired_p,
    claim_row,
)

__all__ = ["PAIRS", "pair_improvement", "pair_rows", "convergence_rows", "intrinsic_trend",
           "intrinsic_rows"]  # fmt: skip


# ---------------------------------------------------------------------------------------
# Sec. IV-B: the pairs of methods, convergence
# ---------------------------------------------------------------------------------------
def _pair(tests: pd.DataFrame, a: str, b: str) -> tuple[float, float, float, pd.Series]:
    """(mean of ``a``, mean of ``b``, p, row) from a :func:`skillpaper.analysis.stats.paired_tests`
    frame, whichever way round the pair is stored."""
    hit = tests[(tests["a"] == a) & (tests["b"] == b)]
    if len(hit):
        r = hit.iloc[0]
        return float(r["mean_a"]), float(r["mean_b"]), float(r["p"]), r
    hit = tests[(tests["a"] == b) & (tests["b"] == a)]
    if len(hit):
        r = hit.iloc[0]
        return float(r["mean_b"]), float(r["mean_a"]), float(r["p"]), r
    raise ValueError(f"no paired test of {a} and {b}")


#: The three comparisons of the paper's order (fast, slow, key), fastest pair first.
PAIRS = (
    ("options", "q_learning", "options_vs_q_learning"),
    ("proposed", "q_learning", "proposed_vs_q_learning"),
    ("proposed", "options", "proposed_vs_options"),
)


def pair_improvement(results, fast: str, slow: str, which: str = "all") -> float:
    """The paired probability of improvement of ``fast`` over ``slow`` on
    :func:`skillpaper.analysis.stats.trial_statistic` ``which``: the share of trials in which ``fast``
    needs fewer steps (ties one half; :func:`skillpaper.analysis.stats.probability_of_improvement`,
    the ``paired`` column of :func:`skillpaper.analysis.stats.improvement_table`)."""
    values = trial_statistic(results, which)
    return probability_of_improvement(
        values[results.index(fast)], values[results.index(slow)], paired=True
    )


def pair_rows(results, which: str = "all", threshold: float = PAPER_P) -> list[dict]:
    """One row per pair of methods for the order of Figs. 9-10 together with "the
    significant difference was found between every two methods (p < 0.001)" (Sec. IV-B).

    The statistic is :func:`skillpaper.analysis.stats.trial_statistic` ``which`` (default: a trial's
    mean steps over all episodes, SPEC §8 [choice]); the test is the paired t-test over
    trials of :func:`skillpaper.analysis.stats.paired_tests`. Each t-test appears once, with the
    robust statistic of the main results beside it (:func:`pair_improvement`, the paired
    probability of improvement; it does not enter the mark). Mark:
    reproduced if the faster method of the paper's order needs fewer steps and p <
    ``threshold`` (the paper's 0.001); partly if it needs fewer steps with a larger p; not
    reproduced if it does not need fewer steps. That the proposed method is faster than both
    others is the paper's; that options lie between it and Q-learning is our reading of the
    figures (the paper's text only says every two methods differ).
    """
    tests = paired_tests(results, which=which)
    rows = []
    for fast, slow, key in PAIRS:
        m_fast, m_slow, p, r = _pair(tests, fast, slow)
        poi = pair_improvement(results, fast, slow, which)
        mark = rules.fewer_significant(dict(fast=m_fast, slow=m_slow, p=p), alpha=threshold)
        numbers = dict(m_fast=m_fast, m_slow=m_slow, df=int(r["df"]), t=abs(float(r["t"])),
                       p_text=_fmt_p(p), poi=poi)  # fmt: skip
        rows.append(claim_row(key, numbers, mark, "main_results"))
    return rows


def convergence_rows(results, alpha: float = ALPHA) -> list[dict]:
    """Rows ``converge_vs_q_learning`` and ``converge_vs_options`` for "proposed method
    converged significantly faster than Q-learning" and "also converged faster than option
    framework" (Sec. IV-B).

    The statistic is :func:`skillpaper.analysis.stats.trial_statistic` ``"to_converge"`` (episodes to
    reach within 10 % of the trial's shortest path, SPEC §8; a trial that never gets there
    counts the number of episodes, a censored value). Mark: reproduced if the proposed
    method's mean is lower with paired p < ``alpha``; partly if lower without significance;
    not reproduced otherwise.
    """
    tests = paired_tests(results, which="to_converge")
    reached = converged(results).sum(axis=1)
    n = results.trials

    def share(m):
        return f"{int(reached[results.index(m)])}/{n}"

    rows = []
    for slow in ("q_learning", "options"):
        m_fast, m_slow, p, _ = _pair(tests, "proposed", slow)
        mark = rules.fewer_significant(dict(fast=m_fast, slow=m_slow, p=p), alpha=alpha)
        numbers = dict(m_fast=m_fast, m_slow=m_slow, share_fast=share("proposed"),
                       share_slow=share(slow), episodes=results.episodes, p_text=_fmt_p(p))  # fmt: skip
        rows.append(claim_row(f"converge_vs_{slow}", numbers, mark, "main_results"))
    return rows


# ---------------------------------------------------------------------------------------
# Sec. IV-B, Fig. 11: intrinsic reward
# ---------------------------------------------------------------------------------------
def intrinsic_trend(results) -> dict:
    """The numbers behind the Fig. 11 rows, for the proposed method (the one definition of
    them the book uses).

    From :func:`skillpaper.analysis.stats.intrinsic_windows` (mean r_int per skill execution in the
    first and last sixth of the episodes, per trial) and
    :func:`skillpaper.analysis.stats.intrinsic_slopes` (least-squares slope of each trial's curve
    before and after episode 200 of 300), plus the onset of the plateau read off the mean
    curve over trials, smoothed over E // 15 episodes (20 of 300).

    Returns a dict with
        window: episodes per window; early, late: means over trials of the two windows;
        p_rise: paired t-test p of late vs early (trials);
        boundary: the episode splitting the slopes (200 of 300); slope_early, slope_late:
        mean slopes per episode; p_slopes: paired t-test p of late vs early slopes;
        onset: first episode (window centre, episodes from 0) at which the smoothed mean
        curve has made 90 % of its rise from its first to its last point (NaN if it does
        not rise); paper_onset: 200 scaled to the run's episodes; episodes: E;
        peak_share: the mean curve's mean over all episodes as a share of r_p.
    """
    early, late, w = intrinsic_windows(results)
    s0, s1, boundary = intrinsic_slopes(results)
    curves = results.trial_curves("intrinsic")[results.index("proposed")]
    n_ep = curves.shape[1]
    mean = pd.Series(nanmean(curves, axis=0)).interpolate(limit_direction="both").to_numpy()
    w2 = max(1, n_ep // 15)
    smooth = np.convolve(mean, np.ones(w2) / w2, mode="valid")
    centre = np.arange(len(smooth)) + (w2 - 1) / 2
    rise = float(smooth[-1] - smooth[0])
    onset = float(centre[np.argmax(smooth >= smooth[0] + 0.9 * rise)]) if rise > 0 else np.nan
    r_p = results.config.r_p
    return dict(
        window=int(w),
        early=float(nanmean(early)),
        late=float(nanmean(late)),
        p_rise=_paired_p(late, early),
        boundary=int(boundary),
        slope_early=float(nanmean(s0)),
        slope_late=float(nanmean(s1)),
        p_slopes=_paired_p(s1, s0),
        onset=onset,
        paper_onset=PAPER_STAGNATION * n_ep / PAPER_EPISODES,
        episodes=int(n_ep),
        peak_share=float(nanmean(mean)) / r_p if r_p > 0 else float("nan"),
    )


def _onset_text(onset: float) -> str:
    return f"{onset:.0f}" if np.isfinite(onset) else "never (no rise)"


def intrinsic_rows(results, alpha: float = ALPHA) -> list[dict]:
    """Rows ``intrinsic_rises`` and ``stagnation`` for Fig. 11 (Sec. IV-B): "intrinsic
    reward ... increased in accordance with progress of learning" and "stagnation from
    around 200 episode" (numbers of :func:`intrinsic_trend`).

    Rising: reproduced if the last window's mean exceeds the first's with paired p <
    ``alpha``, partly if it exceeds without significance, else not reproduced.
    Stagnation: not reproduced unless the slope after episode 200 is below the slope before
    with paired p < ``alpha``; then reproduced if, in addition, the curve is flat after 200
    (late slope at most a tenth of the early one) and the plateau begins around 200 (the
    90 % point within 50 episodes of it, both scaled to the run's episodes), partly if either
    refinement fails.
    """
    if "proposed" not in results.methods or results.trials < 2:
        return []
    tr = intrinsic_trend(results)
    w, e = tr["window"], tr["episodes"]
    rises = dict(early=tr["early"], late=tr["late"], w_last=w - 1, late_first=e - w,
                 last=e - 1, p_text=_fmt_p(tr["p_rise"]))  # fmt: skip
    rows = [claim_row("intrinsic_rises", rises,
                      rules.rises(dict(late=tr["late"], early=tr["early"], p=tr["p_rise"]),
                                  alpha=alpha), "main_results")]  # fmt: skip
    b = tr["boundary"]
    s0, s1 = tr["slope_early"], tr["slope_late"]
    mark = rules.stagnates(
        dict(slope_early=s0, slope_late=s1, p=tr["p_slopes"], onset=tr["onset"],
             paper_onset=tr["paper_onset"], episodes=e),
        alpha=alpha, flat=FLAT, tolerance=ONSET_TOLERANCE,
    )  # fmt: skip
    stag = dict(s0=100 * s0, s1=100 * s1, b_last=b - 1, b=b, last=e - 1,
                p_text=_fmt_p(tr["p_slopes"]), onset=_onset_text(tr["onset"]))  # fmt: skip
    rows.append(claim_row("stagnation", stag, mark, "main_results"))
    return rows
