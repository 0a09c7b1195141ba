"""The book's one verdict engine: the scorecard, the findings beyond the paper, and the
numbers that more than one page quotes.

The scorecard has one row per distinct claim of the paper. Each row restates the claim (and
says which part of it is our reading rather than the paper's words), what the executed
results show, and a mark computed from those results by a rule written down in the
function that makes the row:

- ``"reproduced"``: the claim holds;
- ``"partly"``: part of it holds, or it holds without the paper's significance;
- ``"not reproduced"``: it fails;
- ``"cannot be reproduced"``: no run can reproduce it, whatever the implementation (for
  example a negative value of a square root). Counted apart from the claims that fail.

The scorecard reports; it never raises because a claim does not hold.
:func:`skillpaper.stats.claim_checks` is a view of the same rows.

Rows (the functions that make them, each row with a stable ``key``)
    :func:`feature_rows`      Sec. II, Figs. 3-4: equal M for an affinely related pair, the
                              two inequalities (the second scored once, with the contradiction
                              between its printed form and its printed values stated), the
                              printed signs and magnitudes of M.
    :func:`skill_rows`        Sec. IV-A: skills come from optimal policies of the sub-task.
    :func:`pair_rows`         Sec. IV-B, Figs. 9-10: each pair of methods in the paper's
                              order, with its paired t-test and the paper's p < 0.001, once.
    :func:`convergence_rows`  Sec. IV-B: the proposed method converged faster than Q-learning
                              and than options (episodes to converge).
    :func:`intrinsic_rows`    Sec. IV-B, Fig. 11: the intrinsic reward rises and stagnates
                              from around episode 200.
    :func:`exploration_rows`  Sec. III, IV-B: Q-learning explores exhaustively and
                              isotropically; the proposed method explores less, selectively.
    :func:`ill_fitting_rows`  Sec. IV-B: ill-fitting skills still help.

Findings (:data:`FINDINGS`) are what Main results, the ablation, sensitivity and stress-test
chapters find that the paper does not say (the stress tests' runs are those of
:mod:`skillpaper.stress`, read from the cache the chapter fills); each is a function registered with :func:`finding` that returns its sentence
and its number, so a chapter that adds one adds one function.

:func:`book_verdict` computes all of it once for a build (scale and seed) and
:meth:`BookVerdict.glue` glues every mark (``m_<key>``) and every shared number
(``f_<key>``) into a page, each wrapped in an HTML span carrying its key, so that a test of
the built book can check that a claim's mark and its numbers read the same on every page.

The statistics come from :mod:`skillpaper.stats` (the paired unit is the trial, SPEC §8);
the arrays follow :class:`skillpaper.results.Results` (``[method, trial, experiment,
episode]``). Episodes are numbered from 0 (SPEC §8, episode numbering).
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .paths import PAPER_M, figure_4_relations
from .presentation import (
    CHAPTERS,
    LINKED_CHAPTERS,
    fact_html,
    findings_markdown,
    mark_html,
    to_markdown,
)
from .stats import (
    converged,
    format_p,
    intrinsic_slopes,
    intrinsic_windows,
    paired_t,
    paired_tests,
    probability_of_improvement,
    trial_statistic,
)

__all__ = [
    "REPRODUCED",
    "PARTLY",
    "NOT_REPRODUCED",
    "BY_CONSTRUCTION",
    "MARKS",
    "CLAIM_MARKS",
    "COLUMNS",
    "CHAPTERS",
    "LINKED_CHAPTERS",
    "PRINTED_M",
    "Fact",
    "Finding",
    "FINDINGS",
    "finding",
    "feature_rows",
    "skill_rows",
    "pair_rows",
    "pair_improvement",
    "convergence_rows",
    "intrinsic_rows",
    "exploration_rows",
    "ill_fitting_rows",
    "intrinsic_trend",
    "scorecard",
    "executed_scorecard",
    "BookVerdict",
    "book_verdict",
    "p_value_variants",
    "singular_skills",
    "mark_counts",
    "mark_html",
    "fact_html",
    "to_markdown",
    "findings_markdown",
]

REPRODUCED, PARTLY, NOT_REPRODUCED = "reproduced", "partly", "not reproduced"
BY_CONSTRUCTION = "cannot be reproduced"
#: The four marks, best first.
MARKS = (REPRODUCED, PARTLY, NOT_REPRODUCED, BY_CONSTRUCTION)
#: The marks of claims a run can decide (the counts of the summary).
CLAIM_MARKS = (REPRODUCED, PARTLY, NOT_REPRODUCED)
#: Columns of a scorecard frame.
COLUMNS = ("key", "claim", "source", "reading", "paper_says", "we_find", "mark", "chapter")

#: M values printed in Sec. II for the paths of Figs. 3 (M1 = M2) and 4 (M3 longer, M4
#: shorter walk-around), as kept by :mod:`skillpaper.paths`.
PRINTED_M = PAPER_M

#: Significance level the paper reports for every pair (Sec. IV-B).
PAPER_P = 0.001
#: Level at which a difference in the paper's direction counts as significant here.
ALPHA = 0.05
#: Share of the path variants in which a relation of Fig. 4 must hold to count as reproduced.
ROBUST_SHARE = 0.9
#: Episode from which the paper sees the intrinsic reward stagnate (Sec. IV-B, Fig. 11), of
#: the paper's 300; scaled to the run's number of episodes.
PAPER_STAGNATION = 200
PAPER_EPISODES = 300

_NAMES = {"q_learning": "Q-learning", "options": "options", "proposed": "proposed"}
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


def _fmt_p(p: float) -> str:
    return format_p(p, undefined="p undefined")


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
    holds or not."""
    text = "holds" if main else "fails"
    if share is None:
        return (REPRODUCED if main else NOT_REPRODUCED), text
    text += f" on our paths; holds in {100 * share:.0f} % of the path variants"
    if main and share >= ROBUST_SHARE:
        return REPRODUCED, text
    if main or share >= 0.5:
        return PARTLY, text
    return NOT_REPRODUCED, text


def feature_rows(M: Mapping[str, float], sweep=None, rtol: float = 1e-9) -> list[dict]:
    """Rows for the invariant-feature claims of Sec. II (Figs. 3-4).

    ``M`` maps ``"M1"``, ``"M2"`` (Fig. 3, the affinely related pair), ``"M3"`` (Fig. 4,
    longer walk-around) and ``"M4"`` (shorter walk-around) to the values of eq. (1) on the
    constructed paths of :mod:`skillpaper.paths`; ``sweep`` is optionally its
    :func:`~skillpaper.paths.figure_4_sweep` frame (the relations over path variants).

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
    pr = PRINTED_M
    rows = []
    equal = math.isclose(m1, m2, rel_tol=rtol, abs_tol=1e-12)
    rows.append(
        _row(
            "equal_M",
            "Affinely related paths have equal M",
            "Sec. II, Fig. 3",
            "M1 = M2",
            f"M1 = {m1:.4f}, M2 = {m2:.4f}",
            REPRODUCED if equal else NOT_REPRODUCED,
            "invariant_feature",
            reading="the two paths are ours, built in the spirit of Fig. 3",
        )
    )
    mine = {"M1": m1, "M3": m3, "M4": m4}

    def gap(a, b, values):
        return abs(values[a] - values[b])

    ours = figure_4_relations(m1, m3, m4)
    mark, text = _relation_mark(bool(ours["first"]), _share(sweep, "first"))
    rows.append(
        _row(
            "first_inequality",
            "The shorter walk-around is closer to the straight path",
            "Sec. II, Figs. 3-4",
            f"|M1 - M3| > |M1 - M4| (printed values: {gap('M1', 'M3', pr):.2f} > "
            f"{gap('M1', 'M4', pr):.2f})",
            f"|M1 - M3| = {gap('M1', 'M3', mine):.4f}, |M1 - M4| = "
            f"{gap('M1', 'M4', mine):.4f}: {text}",
            mark,
            "invariant_feature",
            reading="the paths and their variants are ours",
        )
    )
    printed_ok = figure_4_relations(pr["M1"], pr["M3"], pr["M4"])["second_printed"]
    mark, text = _relation_mark(bool(ours["second_numbers"]), _share(sweep, "second_numbers"))
    contradiction = (
        ""
        if printed_ok
        else f": the printed values give {gap('M1', 'M4', pr):.2f} > "
        f"{gap('M3', 'M4', pr):.2f}, which contradicts the printed inequality and agrees with "
        "the sentence"
    )
    rows.append(
        _row(
            "second_inequality",
            "A walk-around matters more than its length",
            "Sec. II, Figs. 3-4",
            f'printed: |M1 - M4| < |M3 - M4|; the sentence: the walk-around "makes greater '
            f'distinction than the difference of length"{contradiction}',
            f"scored as |M1 - M4| > |M3 - M4|: |M1 - M4| = {gap('M1', 'M4', mine):.4f}, "
            f"|M3 - M4| = {gap('M3', 'M4', mine):.4f}: {text}",
            mark,
            "invariant_feature",
            reading="we score the direction of the printed values and the sentence, not the "
            "printed inequality",
        )
    )
    ours_all = {k: float(M[k]) for k in pr}
    same_sign = all(np.sign(ours_all[k]) == np.sign(v) for k, v in pr.items())
    rows.append(
        _row(
            "printed_sign",
            "The printed M values are negative",
            "Sec. II",
            "M1 = M2 = -70.47, M3 = -31.25, M4 = -39.85",
            "eq. (1) is a square root, so M ≥ 0 on any path; ours: "
            + ", ".join(f"{k} = {v:.2f}" for k, v in ours_all.items()),
            REPRODUCED if same_sign else BY_CONSTRUCTION,
            "invariant_feature",
        )
    )
    ratios = [abs(ours_all[k]) / abs(v) for k, v in pr.items()]
    if all(abs(r - 1) <= 0.05 for r in ratios):
        mark = REPRODUCED
    elif all(0.5 <= r <= 2 for r in ratios):
        mark = PARTLY
    else:
        mark = NOT_REPRODUCED
    rows.append(
        _row(
            "printed_magnitude",
            "The printed magnitudes of M",
            "Sec. II",
            "|M| = 70.47, 70.47, 31.25, 39.85",
            "|M| ours / printed: " + ", ".join(f"{r:.3f}" for r in ratios),
            mark,
            "invariant_feature",
            reading="the paper does not give its paths, so ours stand in for them",
        )
    )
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
    n = results.config.skill_room_size
    shortest = 2 * (n - 1)
    share = float(np.mean(lengths == shortest))
    mark = REPRODUCED if share == 1 else PARTLY if share >= 0.5 else NOT_REPRODUCED
    return [
        _row(
            "skills_optimal",
            "Skills are optimal paths of the sub-task",
            "Sec. IV-A, Fig. 7",
            f"skills from the optimal policy ({shortest} moves to ({n},{n}))",
            f"{100 * share:.1f} % of {lengths.size} skills have T = {shortest}; "
            f"longest T = {int(lengths.max())}",
            mark,
            "skills_options",
            reading=_ACCEPTANCE_READING[results.config.skill_acceptance],
        )
    ]


#: Our reading of "optimal policy" for each acquisition rule (``skill_acceptance``).
_ACCEPTANCE_READING = {
    "optimal": "acquisition runs until the greedy policy is optimal, checked against the "
    "acquisition room's BFS distances (SPEC §4)",
    "no_revisit": "acquisition stops at the first greedy rollout without a revisit (SPEC §4)",
    "shortest": "acquisition stops at the first greedy rollout along a shortest path (SPEC §4)",
}


# ---------------------------------------------------------------------------------------
# Sec. IV-B: the pairs of methods, convergence
# ---------------------------------------------------------------------------------------
def _pair(tests: pd.DataFrame, a: str, b: str) -> tuple[float, float, float, pd.Series]:
    """(mean of ``a``, mean of ``b``, p, row) from a :func:`skillpaper.stats.paired_tests`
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
    :func:`skillpaper.stats.trial_statistic` ``which``: the share of trials in which ``fast``
    needs fewer steps (ties one half; :func:`skillpaper.stats.probability_of_improvement`,
    the ``paired`` column of :func:`skillpaper.stats.improvement_table`)."""
    values = trial_statistic(results, which)
    return probability_of_improvement(
        values[results.index(fast)], values[results.index(slow)], paired=True
    )


def pair_rows(results, which: str = "all", threshold: float = PAPER_P) -> list[dict]:
    """One row per pair of methods for the order of Figs. 9-10 together with "the
    significant difference was found between every two methods (p < 0.001)" (Sec. IV-B).

    The statistic is :func:`skillpaper.stats.trial_statistic` ``which`` (default: a trial's
    mean steps over all episodes, SPEC §8 [choice]); the test is the paired t-test over
    trials of :func:`skillpaper.stats.paired_tests`. Each t-test appears once, with the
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
        holds = m_fast < m_slow
        mark = REPRODUCED if holds and p < threshold else PARTLY if holds else NOT_REPRODUCED
        reading = "the direction is read from Figs. 9-10" if fast == "options" else ""
        rows.append(
            _row(
                key,
                f"{_SUBJECT[fast]} needs fewer steps than {_NAMES[slow]}",
                "Sec. IV-B, Figs. 9-10",
                f"{_NAMES[fast]} below {_NAMES[slow]} in Figs. 9-10; paired t-test p < 0.001",
                f"mean steps per episode {m_fast:.1f} vs {m_slow:.1f}; t({int(r['df'])}) = "
                f"{abs(float(r['t'])):.1f}, {_fmt_p(p)}; {_NAMES[fast]} better in a share "
                f"{poi:.2f} of the trials (paired probability of improvement)",
                mark,
                "main_results",
                reading="the test's unit and statistic are ours (SPEC §8)"
                + (f"; {reading}" if reading else ""),
            )
        )
    return rows


def convergence_rows(results, alpha: float = ALPHA) -> list[dict]:
    """Rows ``converge_vs_q_learning`` and ``converge_vs_options`` for "proposed method
    converged significantly faster than Q-learning" and "also converged faster than option
    framework" (Sec. IV-B).

    The statistic is :func:`skillpaper.stats.trial_statistic` ``"to_converge"`` (episodes to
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
        holds = m_fast < m_slow
        mark = REPRODUCED if holds and p < alpha else PARTLY if holds else NOT_REPRODUCED
        rows.append(
            _row(
                f"converge_vs_{slow}",
                f"The proposed method converges faster than {_NAMES[slow]}",
                "Sec. IV-B",
                f"proposed converged {'significantly ' if slow == 'q_learning' else ''}"
                f"faster than {_NAMES[slow]}",
                f"episodes to converge: proposed {m_fast:.1f} ({share('proposed')} trials "
                f"converge) vs {_NAMES[slow]} {m_slow:.1f} ({share(slow)}; a trial that "
                f"never converges counts {results.episodes}) ({_fmt_p(p)})",
                mark,
                "main_results",
                reading='"converged" as within 10 % of the shortest path (SPEC §8)',
            )
        )
    return rows


# ---------------------------------------------------------------------------------------
# Sec. IV-B, Fig. 11: intrinsic reward
# ---------------------------------------------------------------------------------------
def _nanmean(a, axis=None):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmean(a, axis=axis)


def _paired_p(x: np.ndarray, y: np.ndarray) -> float:
    """Two-sided paired t-test p of ``x[trial]`` vs ``y[trial]`` with NaN pairs dropped
    (:func:`skillpaper.stats.paired_t`: NaN if fewer than two pairs; 0 if every difference
    is the same, 1 if it is 0)."""
    ok = np.isfinite(x) & np.isfinite(y)
    return paired_t(x[ok], y[ok])[1]


def intrinsic_trend(results) -> dict:
    """The numbers behind the Fig. 11 rows, for the proposed method (the one definition of
    them the book uses).

    From :func:`skillpaper.stats.intrinsic_windows` (mean r_int per skill execution in the
    first and last sixth of the episodes, per trial) and
    :func:`skillpaper.stats.intrinsic_slopes` (least-squares slope of each trial's curve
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
    mean = pd.Series(_nanmean(curves, axis=0)).interpolate(limit_direction="both").to_numpy()
    w2 = max(1, n_ep // 15)
    smooth = np.convolve(mean, np.ones(w2) / w2, mode="valid")
    centre = np.arange(len(smooth)) + (w2 - 1) / 2
    rise = float(smooth[-1] - smooth[0])
    onset = float(centre[np.argmax(smooth >= smooth[0] + 0.9 * rise)]) if rise > 0 else np.nan
    r_p = results.config.r_p
    return dict(
        window=int(w),
        early=float(_nanmean(early)),
        late=float(_nanmean(late)),
        p_rise=_paired_p(late, early),
        boundary=int(boundary),
        slope_early=float(_nanmean(s0)),
        slope_late=float(_nanmean(s1)),
        p_slopes=_paired_p(s1, s0),
        onset=onset,
        paper_onset=PAPER_STAGNATION * n_ep / PAPER_EPISODES,
        episodes=int(n_ep),
        peak_share=float(_nanmean(mean)) / r_p if r_p > 0 else float("nan"),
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
    up = tr["late"] > tr["early"]
    sig = bool(up and tr["p_rise"] < alpha)
    rows = [
        _row(
            "intrinsic_rises",
            "The intrinsic reward rises with learning",
            "Sec. IV-B, Fig. 11",
            "intrinsic reward increased in accordance with progress of learning",
            f"mean r_int per skill execution {tr['early']:.3f} in episodes 0-{w - 1}, "
            f"{tr['late']:.3f} in {e - w}-{e - 1} ({_fmt_p(tr['p_rise'])})",
            REPRODUCED if sig else PARTLY if up else NOT_REPRODUCED,
            "main_results",
            reading='"per one skill execution" as the mean over an episode\'s executions',
        )
    ]
    b = tr["boundary"]
    s0, s1 = tr["slope_early"], tr["slope_late"]
    slower = bool(s1 < s0 and tr["p_slopes"] < alpha)
    flat = bool(s0 > 0 and s1 <= 0.1 * s0)
    tol = 50 * e / PAPER_EPISODES
    on_time = bool(np.isfinite(tr["onset"]) and abs(tr["onset"] - tr["paper_onset"]) <= tol)
    if not slower:
        mark = NOT_REPRODUCED
    elif flat and on_time:
        mark = REPRODUCED
    else:
        mark = PARTLY
    rows.append(
        _row(
            "stagnation",
            "The intrinsic reward stagnates from around episode 200",
            "Sec. IV-B, Fig. 11",
            "stagnation from around 200 episode",
            f"slope per 100 episodes {100 * s0:.3f} over 0-{b - 1}, {100 * s1:.3f} over "
            f"{b}-{e - 1} ({_fmt_p(tr['p_slopes'])}); 90 % of the rise reached at episode "
            f"{_onset_text(tr['onset'])}",
            mark,
            "main_results",
            reading='"around" as within 50 episodes of 200',
        )
    )
    return rows


# ---------------------------------------------------------------------------------------
# Sec. III, IV-B: where the learners explore
# ---------------------------------------------------------------------------------------
def _grade(checks: list[tuple[bool, bool]]) -> str:
    """Reproduced if every comparison holds significantly; partly if at least one holds
    (significantly or not); not reproduced if none holds."""
    if all(sig for _, sig in checks):
        return REPRODUCED
    if any(holds for holds, _ in checks):
        return PARTLY
    return NOT_REPRODUCED


def exploration_rows(explore: pd.DataFrame, alpha: float = ALPHA) -> list[dict]:
    """Rows for Sec. IV-B's account of the ranking, from a
    :func:`skillpaper.exploration.exploration_table` frame (one row per method and trial).

    ``q_exhaustive``, "[Q-learning] requires exhaustive exploration": reproduced if
    Q-learning tries at least 95 % of the state-action pairs in an experiment (mean over
    trials), partly if at least 80 %, else not.
    ``q_isotropic``, "explored isotropically centering around initial state in Q-learning":
    reproduced if the BFS distance from the start explains at least half of the variance of
    Q-learning's log counts (R² ≥ 0.5) and more than it does for the proposed method in every
    trial; partly if one of the two; else not.
    ``explores_less``, "proposed method does not explore entire state-action space" (and the
    option framework "does not bias exploration in state-action space"): fewer pairs tried
    than Q-learning and than options, paired t-test over trials (reproduced if both
    significantly at ``alpha``, partly if one holds, else not).
    ``selective``, "the agent explores in accordance with skills": half of the proposed
    method's actions fall in fewer cells than Q-learning's, and a larger share of them in the
    band along the start-goal diagonal, in every trial (reproduced), in most trials (partly),
    else not.
    """
    wide = {
        c: explore.pivot(index="trial", columns="method", values=c)
        for c in ("pairs", "start_r2", "half_cells", "band_share")
    }
    mean = explore.groupby("method", observed=True).mean(numeric_only=True)
    q, p = mean.loc["q_learning"], mean.loc["proposed"]
    rows = []
    share = float(q["pairs"])
    rows.append(
        _row(
            "q_exhaustive",
            "Q-learning explores exhaustively",
            "Sec. IV-B",
            'Q-learning "requires exhaustive exploration"',
            f"Q-learning tries {100 * share:.1f} % of the state-action pairs in an experiment",
            REPRODUCED if share >= 0.95 else PARTLY if share >= 0.8 else NOT_REPRODUCED,
            "main_results",
            reading='"exhaustive" as at least 95 % of the pairs tried',
        )
    )
    r2 = wide["start_r2"]
    every = bool((r2["proposed"] < r2["q_learning"]).all())
    strong = bool(q["start_r2"] >= 0.5)
    rows.append(
        _row(
            "q_isotropic",
            "Q-learning explores isotropically around the start",
            "Sec. IV-B",
            '"explored isotropically centering around initial state in Q-learning"',
            f"distance from the start explains R² = {q['start_r2']:.2f} of Q-learning's log "
            f"counts (proposed {p['start_r2']:.2f}; lower for the proposed method in "
            f"{int((r2['proposed'] < r2['q_learning']).sum())} of {len(r2)} trials)",
            REPRODUCED if strong and every else PARTLY if strong or every else NOT_REPRODUCED,
            "main_results",
            reading="isotropy measured as the R² of the counts on the distance from the start",
        )
    )
    checks, parts = [], []
    pairs = wide["pairs"]
    for other in ("q_learning", "options"):
        x, y = pairs["proposed"].to_numpy(), pairs[other].to_numpy()
        pv = _paired_p(x, y)
        holds = bool(x.mean() < y.mean())
        checks.append((holds, bool(holds and pv < alpha)))
        parts.append(
            f"proposed {100 * x.mean():.1f} % vs {_NAMES[other]} {100 * y.mean():.1f} % "
            f"({_fmt_p(pv)})"
        )
    rows.append(
        _row(
            "explores_less",
            "The proposed method explores less of the state-action space",
            "Sec. III, IV-B",
            'the proposed method "does not explore entire state-action space"; options do '
            '"not bias exploration in state-action space"',
            "state-action pairs tried in an experiment: " + "; ".join(parts),
            _grade(checks),
            "main_results",
        )
    )
    half, band = wide["half_cells"], wide["band_share"]
    n = len(half)
    fewer = int((half["proposed"] < half["q_learning"]).sum())
    more = int((band["proposed"] > band["q_learning"]).sum())
    if fewer == n and more == n:
        mark = REPRODUCED
    elif fewer > n / 2 and more > n / 2:
        mark = PARTLY
    else:
        mark = NOT_REPRODUCED
    rows.append(
        _row(
            "selective",
            "The proposed method explores selectively, along its skills",
            "Sec. III, IV-B",
            '"the agent explores in accordance with skills"',
            f"half of its actions in {100 * p['half_cells']:.1f} % of the free cells "
            f"(Q-learning {100 * q['half_cells']:.1f} %; fewer in {fewer} of {n} trials); "
            f"{100 * p['band_share']:.1f} % in the diagonal band (Q-learning "
            f"{100 * q['band_share']:.1f} %; more in {more} of {n} trials)",
            mark,
            "main_results",
            reading="selectivity as concentration and as the share near the start-goal diagonal",
        )
    )
    return rows


# ---------------------------------------------------------------------------------------
# Sec. IV-B: ill-fitting skills
# ---------------------------------------------------------------------------------------
def ill_fitting_rows(q_learning: np.ndarray, variants: Mapping[str, np.ndarray]) -> list[dict]:
    """Row ``ill_fitting`` for "Available skills may not be perfectly appropriate ... it can
    be helpful to accelerate learning. Because ill-fitting skills would provide negative
    biases to the agent, they contribute to reduce search space" (Sec. IV-B).

    ``q_learning[trial]`` is Q-learning's per-trial mean steps and ``variants`` maps a kind of
    ill-fitting skill (``"random"``: random action sequences of the acquired lengths;
    ``"other_goal"``: skills acquired for another goal, SPEC §4) to the proposed method's
    per-trial mean steps with those skills (same trials, common random numbers). A kind
    *helps* if it needs fewer steps than Q-learning with paired p < 0.05. Mark: reproduced
    if every kind helps, partly if at least one does, else not reproduced.
    """
    q = np.asarray(q_learning, dtype=np.float64)
    checks, parts = [], []
    names = {"random": "random action sequences", "other_goal": "skills for another goal"}
    for kind, x in variants.items():
        x = np.asarray(x, dtype=np.float64)
        pv = _paired_p(x, q)
        holds = bool(x.mean() < q.mean())
        checks.append((holds, bool(holds and pv < ALPHA)))
        parts.append(f"{names.get(kind, kind)} {x.mean():.1f} ({_fmt_p(pv)})")
    return [
        _row(
            "ill_fitting",
            "Ill-fitting skills still help",
            "Sec. IV-B",
            'ill-fitting skills "can be helpful to accelerate learning" and "contribute to '
            'reduce search space"',
            f"mean steps per episode against Q-learning's {q.mean():.1f}: " + "; ".join(parts),
            _grade(checks),
            "ablation_intrinsic",
            reading='"ill-fitting" as random or other-goal skills (SPEC §4)',
        )
    ]


# ---------------------------------------------------------------------------------------
# The table
# ---------------------------------------------------------------------------------------
def scorecard(
    results,
    feature_values: Mapping[str, float] | None = None,
    feature_sweep=None,
    explore: pd.DataFrame | None = None,
    ill_fitting: tuple | None = None,
) -> pd.DataFrame:
    """The scorecard: one row per distinct claim, columns :data:`COLUMNS`.

    ``results`` is a :class:`skillpaper.results.Results` with all three methods;
    ``feature_values`` the M1..M4 of the constructed Figs. 3-4 paths (rows omitted if None)
    and ``feature_sweep`` optionally :func:`skillpaper.paths.figure_4_sweep` (see
    :func:`feature_rows`); ``explore`` optionally a
    :func:`skillpaper.exploration.exploration_table` frame (:func:`exploration_rows`);
    ``ill_fitting`` optionally the arguments of :func:`ill_fitting_rows`.
    """
    rows: list[dict] = []
    if feature_values is not None:
        rows += feature_rows(feature_values, feature_sweep)
    rows += skill_rows(results)
    rows += pair_rows(results)
    rows += convergence_rows(results)
    rows += intrinsic_rows(results)
    if explore is not None:
        rows += exploration_rows(explore)
    if ill_fitting is not None:
        rows += ill_fitting_rows(*ill_fitting)
    return pd.DataFrame(rows, columns=list(COLUMNS))


def mark_counts(card: pd.DataFrame) -> dict[str, int]:
    """Rows per mark, every mark present (zero if unused), plus ``"total"`` (every row) and
    ``"claims"`` (the rows a run can decide, :data:`CLAIM_MARKS`)."""
    counts = {m: int((card["mark"] == m).sum()) for m in MARKS}
    counts["total"] = int(len(card))
    counts["claims"] = sum(counts[m] for m in CLAIM_MARKS)
    return counts


# ---------------------------------------------------------------------------------------
# Findings beyond the paper
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Finding:
    """A finding of a chapter that the paper does not state: ``compute(runs)`` returns
    ``(sentence, number)`` for a :class:`BookRuns`; ``anchor`` is a label in ``chapter``."""

    key: str
    title: str
    chapter: str
    anchor: str | None
    compute: Callable


#: Every finding, in the order of the table. :func:`finding` appends to it.
FINDINGS: list[Finding] = []


def finding(key: str, title: str, chapter: str, anchor: str | None = None):
    """Register a finding: decorate a function ``f(runs) -> (sentence, number)``."""
    if chapter not in CHAPTERS:
        raise ValueError(f"chapter {chapter!r} is not one of {tuple(CHAPTERS)}")

    def register(fn):
        if any(f.key == key for f in FINDINGS):
            raise ValueError(f"finding {key!r} is registered twice")
        FINDINGS.append(Finding(key, title, chapter, anchor, fn))
        return fn

    return register


class BookRuns:
    """The runs of one build (``scale``, ``seed``) that the verdicts read, each loaded once:
    the shared protocol run and the book's sweeps (:mod:`skillpaper.interpretations`), from
    the on-disk cache the chapters share."""

    def __init__(self, scale=None, seed: int = 0):
        from .cache import cached_protocol
        from .scale import current_scale

        self.scale = current_scale(scale) if scale is None or isinstance(scale, str) else scale
        self.seed = seed
        self.results = cached_protocol(scale=self.scale, seed=seed)
        self.sweeps: dict = {}

    def sweep(self, name: str):
        """The sweep ``name`` of :data:`skillpaper.interpretations.SWEEPS` (cached)."""
        from .interpretations import SWEEPS
        from .sweep import sweep

        if name not in self.sweeps:
            sw = SWEEPS[name]
            self.sweeps[name] = sweep(
                grid=sw.grid, methods=sw.methods, scale=self.scale, seed=self.seed,
                progress=False,
            )  # fmt: skip
        return self.sweeps[name]

    @functools.cached_property
    def visits(self) -> np.ndarray:
        """:func:`skillpaper.exploration.experiment_visits` of the shared run's experiments,
        ``[method, trial, experiment, state, action]`` (checked: they add up to its steps)."""
        from .exploration import experiment_visits

        r = self.results
        visits = experiment_visits(r.config, r.methods, r.trials, r.experiments, seed=r.seed)
        if not np.array_equal(visits.sum(axis=(3, 4)), r.steps.sum(axis=3)):
            raise RuntimeError("the visit counts are not those of the shared run")
        return visits

    @functools.cached_property
    def explore(self) -> pd.DataFrame:
        """:func:`skillpaper.exploration.exploration_table` of :attr:`visits`."""
        from .exploration import exploration_table, trial_rooms

        r = self.results
        rooms = trial_rooms(r.config, r.trials, seed=r.seed)
        return exploration_table(self.visits, rooms, r.methods)


def _variant(runs: BookRuns, name: str, **changes):
    sw = runs.sweep(name)
    return sw.results[sw.index(**changes)]


def _mean_steps(res, method: str = "proposed", last: int | None = None) -> float:
    curves = res.trial_curves("steps")[res.index(method)]
    return float((curves if last is None else curves[:, -last:]).mean())


@finding("constant_bonus", "The intrinsic reward acts as a near-constant bonus",
         "ablation_intrinsic")  # fmt: skip
def _constant_bonus(runs: BookRuns):
    tr = intrinsic_trend(runs.results)
    base = _mean_steps(_variant(runs, "intrinsic"))
    blind = _mean_steps(_variant(runs, "intrinsic", rho=100.0))
    sharp = _mean_steps(_variant(runs, "intrinsic", rho=1.0))
    text = (
        f"r_int stays at {100 * tr['peak_share']:.0f} % of its peak r_p on average; an r_int "
        f"blind to reproducibility (ρ = 100) gives {blind:.1f} mean steps against {base:.1f} "
        f"with the paper's ρ = 10, a sharply selective one (ρ = 1) {sharp:.1f}"
    )
    return text, f"{100 * tr['peak_share']:.0f} % of r_p"


@finding("head_start", "The head start comes from skills that point at the goal",
         "main_results")  # fmt: skip
def _head_start(runs: BookRuns):
    r = runs.results
    first = r.trial_curves("steps")[:, :, 0].mean(axis=1)
    other = _variant(runs, "intrinsic", skill_source="other_goal")
    other_first = float(other.trial_curves("steps")[0, :, 0].mean())
    p, q = first[r.index("proposed")], first[r.index("q_learning")]
    text = (
        f"in the first episode, before any learning, the proposed method needs {p:.1f} steps "
        f"against {q:.1f} for Q-learning; with skills acquired for another goal it needs "
        f"{other_first:.1f}, and still {_mean_steps(other):.1f} over all episodes"
    )
    return text, f"{p:.1f} vs {other_first:.1f} steps"


@finding("options_rise", "The option framework gets worse before it gets better",
         "main_results")  # fmt: skip
def _options_rise(runs: BookRuns):
    r = runs.results
    curve = r.trial_curves("steps")[r.index("options")].mean(axis=0)
    peak = int(curve.argmax())
    text = (
        f"its mean curve starts at {curve[0]:.1f} steps and climbs to {curve[peak]:.1f} at "
        f"episode {peak} before it falls"
    )
    return text, f"{curve[0]:.1f} → {curve[peak]:.1f} steps"


@finding("extrinsic_essential", "The extrinsic part R_Λ of eq. (5) is essential, the "
         "bootstrap term is not", "ablation_intrinsic")  # fmt: skip
def _extrinsic(runs: BookRuns):
    r = runs.results
    q50 = _mean_steps(r, "q_learning", last=50)
    noext = _mean_steps(_variant(runs, "intrinsic", skill_value_extrinsic=False), last=50)
    noboot = _mean_steps(_variant(runs, "intrinsic", skill_value_bootstrap=False))
    base = _mean_steps(_variant(runs, "intrinsic"))
    text = (
        f"without R_Λ the last 50 episodes take {noext:.1f} steps, worse than Q-learning's "
        f"{q50:.1f}; without the bootstrap term the mean steps are {noboot:.1f} "
        f"(base {base:.1f})"
    )
    return text, f"{noext:.1f} vs {q50:.1f} steps"


@finding("one_skill", "One skill does almost as well as ten", "ablation_intrinsic")
def _one_skill(runs: BookRuns):
    sk = runs.sweep("skills")
    one, ten = (_mean_steps(sk.results[sk.index(n_skills=n)]) for n in (1, 10))
    text = f"the proposed method needs {one:.1f} mean steps with one skill, {ten:.1f} with ten"
    return text, f"{one:.1f} vs {ten:.1f} steps"


@finding("beta_saturates", "The benefit of β saturates at about the paper's 0.5",
         "ablation_beta")  # fmt: skip
def _beta(runs: BookRuns):
    b = runs.sweep("beta")
    means = {v["beta"]: _mean_steps(res) for v, res in zip(b.variants, b.results, strict=True)}
    last = {
        v["beta"]: _mean_steps(res, last=50) for v, res in zip(b.variants, b.results, strict=True)
    }
    best = min(means, key=means.get)
    text = (
        f"every positive β beats β = 0 (Q-learning, {means[0.0]:.1f} mean steps); the lowest "
        f"mean is at β = {best:g}; β = 4 settles on longer paths (last 50 episodes "
        f"{last[4.0]:.1f} against {last[0.5]:.1f} at β = 0.5)"
    )
    return text, f"best β = {best:g}"


@finding("obstacles_60", "The paper's ordering breaks at 60 obstacles", "sensitivity")
def _obstacles(runs: BookRuns):
    s = runs.sweep("sensitivity")
    order = s.ordering("mean_steps").set_index("label")
    dense = order.loc["n_obstacles=60"]
    held = [n for n in (0, 15, 45) if order.loc[f"n_obstacles={n}", "holds"]]
    held = ([30] if order.loc["base", "holds"] else []) + held
    text = (
        f"with 60 obstacles the proposed method needs {dense['proposed']:.1f} mean steps "
        f"against {dense['options']:.1f} for the options "
        f"({format_p(dense['p_proposed_options'])}); the ordering holds with "
        + ", ".join(str(n) for n in sorted(held))
        + " obstacles"
    )
    return text, f"{dense['proposed']:.1f} vs {dense['options']:.1f} steps"


@finding("deviation_stuck", "A skill that ends at its first deviation gets the agent stuck",
         "sensitivity")  # fmt: skip
def _deviation(runs: BookRuns):
    res = _variant(runs, "sensitivity", skill_execution="until_deviation")
    steps = res.steps[res.index("proposed")]
    stuck = int((steps[:, :, -1] == res.config.max_steps).sum())
    holds50 = runs.sweep("sensitivity").ordering("last50_steps").set_index("label")
    ok = bool(holds50.loc["skill_execution=until_deviation", "holds"])
    text = (
        f"in {stuck} of {steps[:, :, -1].size} experiments the last episode still ends at the "
        f"step limit; over the last 50 episodes the paper's ordering "
        f"{'holds' if ok else 'does not hold'}"
    )
    return text, f"{stuck} of {steps[:, :, -1].size} experiments"


@finding("robust", "The ordering survives every other unstated choice", "sensitivity")
def _robust(runs: BookRuns):
    s = runs.sweep("sensitivity")
    order = s.ordering("mean_steps")
    n, total = int(order["holds"].sum()), len(order)
    fails = order.loc[~order["holds"], "label"].tolist()
    text = f"the ordering holds with every p < 0.001 in {n} of {total} variants" + (
        f" (fails: {', '.join(fails)})" if fails else ""
    )
    return text, f"{n} of {total} variants"


@finding("acceptance_options", "Acquisition stopped early costs the option framework",
         "sensitivity")  # fmt: skip
def _acceptance(runs: BookRuns):
    s = runs.sweep("sensitivity")
    order = s.ordering("mean_steps").set_index("label")
    early, base = order.loc["skill_acceptance=no_revisit"], order.loc["base"]
    cost = float(early["options"] - base["options"])
    text = (
        f"when acquisition stops at the first greedy rollout that reaches the goal without "
        f"revisiting a cell, the options need {early['options']:.1f} mean steps against "
        f"{base['options']:.1f} with optimal policies ({cost:+.1f}); the proposed method "
        f"{early['proposed']:.1f} against {base['proposed']:.1f}"
    )
    return text, f"{cost:+.1f} steps (options)"


@finding("improvement_certain", "The faster method of every pair wins in every trial "
         "(probability of improvement)", "main_results", "sec-robust-statistics")  # fmt: skip
def _improvement(runs: BookRuns):
    from .stats import improvement_table

    t = improvement_table(runs.results)
    paired, mw = float(t["paired"].min()), float(t["mann_whitney"].min())
    text = (
        f"in each of the {len(t)} pairs the faster method of the paper's order beats the other "
        f"in a share of at least {paired:.2f} of the trials (paired) and with probability at "
        f"least {mw:.2f} over all pairs of trials (Mann-Whitney)"
    )
    return text, f"P ≥ {min(paired, mw):.2f}"


def _stress_means(res, method: str) -> np.ndarray:
    """A method's mean steps per trial (over experiments and episodes)."""
    return res.trial_curves("steps")[res.index(method)].mean(axis=-1)


@finding("macro_gap", "Skills as macro-actions close most of the gap, the proposed method "
         "still wins", "stress_tests", "sec-macro-actions")  # fmt: skip
def _macro(runs: BookRuns):
    from .cache import cached_protocol

    r = runs.results
    macro = cached_protocol(methods=("macro_actions",), scale=runs.scale, seed=runs.seed)
    q, p = _mean_steps(r, "q_learning"), _mean_steps(r, "proposed")
    m = _mean_steps(macro, "macro_actions")
    gap = 100 * (q - m) / (q - p)
    pv = paired_t(_stress_means(macro, "macro_actions"), _stress_means(r, "proposed"))[1]
    text = (
        f"with the trial's skills as open-loop macro-actions (SMDP Q-learning) the agent needs "
        f"{m:.1f} mean steps against Q-learning's {q:.1f} and the proposed method's {p:.1f} "
        f"({_fmt_p(pv)} against the proposed method): the proposed method "
        f"{'still wins' if p < m else 'does not win'}"
    )
    return text, f"{gap:.0f} % of the gap"


@finding("no_interruption", "Options without interruption are worse than Q-learning",
         "stress_tests", "sec-macro-actions")  # fmt: skip
def _no_interruption(runs: BookRuns):
    from .cache import cached_protocol
    from .stress import NO_INTERRUPTION

    r = runs.results
    noint = cached_protocol(
        r.config.replace(**NO_INTERRUPTION), ("options",), runs.scale, seed=runs.seed
    )
    n, o, q = _mean_steps(noint, "options"), _mean_steps(r, "options"), _mean_steps(r, "q_learning")
    pv = paired_t(_stress_means(noint, "options"), _stress_means(r, "q_learning"))[1]
    text = (
        f"an option that always runs until its area ends or its local goal is reached needs "
        f"{n:.1f} mean steps, against {o:.1f} with interruption and {q:.1f} for Q-learning "
        f"({'worse than' if n > q else 'not worse than'} Q-learning, {_fmt_p(pv)})"
    )
    return text, f"{n:.1f} vs {q:.1f} steps"


#: Angle (degrees) between the skills' direction and the goal's from which the goal-placement
#: finding counts a goal as off the skills' direction.
OFF_ANGLE = 45.0


@finding("goal_off_skills", "The proposed method fails when the goal lies 45° or more off "
         "the skills' direction", "stress_tests", "sec-goal-placement")  # fmt: skip
def _goal_off(runs: BookRuns):
    from .cache import cached_protocol
    from .stress import GOAL_PLACEMENTS, LEARNERS4, goal_angle

    r = runs.results
    off, near = [], []
    for changes in GOAL_PLACEMENTS.values():
        if changes.get("goal_placement", "fixed") != "fixed":
            continue  # a random goal has no one angle
        cfg = r.config.replace(**changes)
        res = r if not changes else cached_protocol(cfg, LEARNERS4, runs.scale, seed=runs.seed)
        slower = _mean_steps(res, "proposed") > _mean_steps(res, "q_learning")
        (off if goal_angle(cfg, cfg.start, cfg.goal) >= OFF_ANGLE else near).append(slower)
    text = (
        f"with the paper's skills (acquired towards the upper right) and the test goal moved, "
        f"the proposed method needs more mean steps than Q-learning for {sum(off)} of the "
        f"{len(off)} fixed goals {OFF_ANGLE:.0f}° or more off the skills' direction and for "
        f"{sum(near)} of the {len(near)} nearer ones"
    )
    return text, f"slower at {sum(off)} of {len(off)} goals ≥ {OFF_ANGLE:.0f}°"


@finding("squared_feature", "If the paper squared eq. (1), as its printed magnitudes suggest, "
         "its conclusion would not change", "stress_tests", "sec-printed-magnitude")  # fmt: skip
def _squared(runs: BookRuns):
    from .cache import cached_protocol

    r = runs.results
    sq = cached_protocol(
        r.config.replace(feature_form="squared"), ("proposed",), runs.scale, seed=runs.seed
    )
    s, p = _mean_steps(sq, "proposed"), _mean_steps(r, "proposed")
    o, q = _mean_steps(r, "options"), _mean_steps(r, "q_learning")
    rel = 100 * (s - p) / p
    text = (
        f"a hypothesis about the paper, not a fix: with M as the quadratic form (no square "
        f"root) the proposed method needs {s:.1f} mean steps against {p:.1f} with eq. (1) as "
        f"printed ({rel:+.1f} %), {'still below' if s < min(o, q) else 'not below'} the "
        f"options' {o:.1f} and Q-learning's {q:.1f}"
    )
    return text, f"{rel:+.1f} % mean steps"


@finding("room_size", "The advantage grows with the room", "stress_tests", "sec-room-size")
def _room_size(runs: BookRuns):
    from .cache import cached_protocol
    from .stress import LEARNERS4, ROOM_SIDES, size_config, size_scale

    r = runs.results
    q_over_p, o_over_p = [], []
    for side in ROOM_SIDES:
        cfg = size_config(r.config, side)
        res = (
            r
            if side == r.config.room_size
            else cached_protocol(cfg, LEARNERS4, size_scale(runs.scale, cfg), seed=runs.seed)
        )
        sp = res.shortest_path.astype(float)
        ratio = {m: float((_stress_means(res, m) / sp).mean()) for m in r.methods}
        q_over_p.append(ratio["q_learning"] / ratio["proposed"])
        o_over_p.append(ratio["options"] / ratio["proposed"])
    # the chapter's rule: both ratios rise from each side to the next
    grows = bool(np.all(np.diff(q_over_p) > 0) and np.all(np.diff(o_over_p) > 0))
    sides = ", ".join(str(n) for n in ROOM_SIDES)
    text = (
        f"in rooms of side {sides} (the paper's obstacle density, episodes scaled with the "
        f"area), Q-learning's mean steps relative to the shortest path are "
        + ", ".join(f"{x:.1f}" for x in q_over_p)
        + " times the proposed method's, the options' "
        + ", ".join(f"{x:.1f}" for x in o_over_p)
        + ": the advantage "
        + ("grows" if grows else "does not grow steadily")
        + " with the room"
    )
    return text, "Q-learning / proposed " + " → ".join(f"{x:.1f}" for x in q_over_p)


def findings_table(runs: BookRuns, findings: Iterable[Finding] | None = None) -> pd.DataFrame:
    """One row per finding: key, finding, we_find, number, chapter, anchor."""
    rows = []
    for f in FINDINGS if findings is None else findings:
        text, number = f.compute(runs)
        rows.append(
            dict(key=f.key, finding=f.title, we_find=text, number=number, chapter=f.chapter,
                 anchor=f.anchor)
        )  # fmt: skip
    frame = pd.DataFrame(rows, columns=["key", "finding", "we_find", "number", "chapter", "anchor"])
    frame["anchor"] = frame["anchor"].astype(object).where(frame["anchor"].notna(), None)
    return frame


# ---------------------------------------------------------------------------------------
# Shared numbers and the verdict of a build
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Fact:
    """A number (or short text) that more than one page quotes: its ``value`` and the
    ``text`` every page shows."""

    key: str
    value: object
    text: str


def _facts(runs: BookRuns, card: pd.DataFrame) -> dict[str, Fact]:
    r = runs.results
    out: dict[str, Fact] = {}

    def put(key, value, fmt="{}"):
        text = fmt.format(value) if not isinstance(value, str) else value
        out[key] = Fact(key, value, text)

    put("n_trials", r.trials)
    put("n_experiments", r.experiments)
    put("n_episodes", r.episodes)
    put("last_episode", r.episodes - 1)
    steps = trial_statistic(r, "all").mean(axis=1)
    first = r.trial_curves("steps")[:, :, 0].mean(axis=1)
    reached = converged(r).sum(axis=1)
    for m in r.methods:
        i = r.index(m)
        put(f"steps_{m}", float(steps[i]), "{:.1f}")
        put(f"first_{m}", float(first[i]), "{:.1f}")
        put(f"converged_{m}", int(reached[i]))
    tests = paired_tests(r, "all")
    for fast, slow, key in PAIRS:
        p = _pair(tests, fast, slow)[2]
        put(f"p_{key}", _fmt_p(p))
        put(f"poi_{key}", pair_improvement(r, fast, slow), "{:.2f}")
    tr = intrinsic_trend(r)
    put("rint_early", tr["early"], "{:.3f}")
    put("rint_late", tr["late"], "{:.3f}")
    put("rint_window", tr["window"])
    put("rint_late_start", tr["episodes"] - tr["window"])
    put("rint_peak_share", 100 * tr["peak_share"], "{:.0f} %")
    put("onset", tr["onset"], _onset_text(tr["onset"]))
    put("slope_early", 100 * tr["slope_early"], "{:.3f}")
    put("slope_late", 100 * tr["slope_late"], "{:.3f}")
    put("slope_boundary", tr["boundary"])
    lengths = np.asarray(r.skill_lengths)
    if lengths.size:
        shortest = 2 * (r.config.skill_room_size - 1)
        put("skill_T", shortest)
        put("skill_shortest_share", 100 * float(np.mean(lengths == shortest)), "{:.1f} %")
        put("skill_longest", int(lengths.max()))
        put("skill_total", int(lengths.size))
    ex = runs.explore.groupby("method", observed=True).mean(numeric_only=True)
    for m in r.methods:
        put(f"pairs_{m}", 100 * float(ex.loc[m, "pairs"]), "{:.1f} %")
    counts = mark_counts(card)
    put("n_claims", counts["claims"])
    put("n_rows", counts["total"])
    put("n_reproduced", counts[REPRODUCED])
    put("n_partly", counts[PARTLY])
    put("n_not", counts[NOT_REPRODUCED])
    put("n_construction", counts[BY_CONSTRUCTION])
    other = _variant(runs, "intrinsic", skill_source="other_goal")
    put("other_first", float(other.trial_curves("steps")[0, :, 0].mean()), "{:.1f}")
    put("other_steps", _mean_steps(other), "{:.1f}")
    dense = runs.sweep("sensitivity").ordering("mean_steps").set_index("label")
    put("obst_proposed_60", float(dense.loc["n_obstacles=60", "proposed"]), "{:.1f}")
    put("obst_options_60", float(dense.loc["n_obstacles=60", "options"]), "{:.1f}")
    dev = _variant(runs, "sensitivity", skill_execution="until_deviation")
    last = dev.steps[dev.index("proposed")][:, :, -1]
    put("dev_stuck", int((last == dev.config.max_steps).sum()))
    put("dev_experiments", int(last.size))
    return out


@dataclass
class BookVerdict:
    """Everything the book decides, computed once per build: the scorecard ``card``, the
    ``findings`` table and the shared numbers ``facts`` (key -> :class:`Fact`)."""

    runs: BookRuns
    card: pd.DataFrame
    findings: pd.DataFrame
    facts: dict = field(default_factory=dict)

    def mark(self, key: str) -> str:
        """The mark of the scorecard row ``key``."""
        hit = self.card[self.card["key"] == key]
        if hit.empty:
            raise KeyError(f"no scorecard row {key!r}; rows: {list(self.card['key'])}")
        return str(hit["mark"].iloc[0])

    def glue(self, glue=None) -> None:
        """Glue every mark as ``m_<row key>`` and every fact as ``f_<fact key>`` (Markdown
        with a span naming the key; paste with ``{glue:md}``), and the mark's plain word
        as ``w_<row key>``."""
        if glue is None:
            from myst_nb import glue
        from IPython.display import Markdown

        for r in self.card.itertuples(index=False):
            glue(f"m_{r.key}", Markdown(mark_html(r.mark, r.key)), display=False)
            glue(f"w_{r.key}", r.mark, display=False)
        for key, f in self.facts.items():
            glue(f"f_{key}", Markdown(fact_html(f)), display=False)


def executed_scorecard(scale=None, seed: int = 0, runs: BookRuns | None = None) -> pd.DataFrame:
    """The book's scorecard at ``scale`` (default :func:`skillpaper.scale.current_scale`):
    the shared protocol run (:func:`skillpaper.cache.cached_protocol`), the constructed
    paths of Figs. 3-4 and their variants with the pseudo-inverse (:mod:`skillpaper.paths`),
    the exploration measures of the shared run's experiments
    (:func:`skillpaper.exploration.exploration_table`) and the ill-fitting-skill runs of the
    intrinsic-reward ablation (:data:`skillpaper.interpretations.INTRINSIC_GRID`)."""
    from . import paths

    runs = runs or BookRuns(scale, seed)
    results = runs.results
    _, red, blue = paths.figure_3_paths()
    _, shorter, longer = paths.figure_4_paths()
    M = {"M1": red.M(), "M2": blue.M(), "M3": longer.M(), "M4": shorter.M()}
    sweep = paths.figure_4_sweep()
    sweep = sweep[sweep["inverse"] == "pinv"]  # the default inverse of eq. (1), SPEC §3
    q = trial_statistic(results, "all")[results.index("q_learning")]
    ill = {
        kind: trial_statistic(_variant(runs, "intrinsic", skill_source=kind), "all")[0]
        for kind in ("random", "other_goal")
    }
    return scorecard(results, M, sweep, runs.explore, (q, ill))


def book_verdict(scale=None, seed: int = 0) -> BookVerdict:
    """The scorecard, the findings and the shared numbers of a build at ``scale``."""
    runs = BookRuns(scale, seed)
    card = executed_scorecard(runs=runs)
    return BookVerdict(runs, card, findings_table(runs), _facts(runs, card))


# ---------------------------------------------------------------------------------------
# The Discussion's numbers
# ---------------------------------------------------------------------------------------
def p_value_variants(results) -> pd.DataFrame:
    """The p-value of every pair of methods under other readings of Sec. IV-B's "paired
    t-test" (SPEC §8 [choice]), for the Discussion.

    One row per pair (a, b); columns, each a two-sided p:
        ``trial, all`` the SPEC default (paired over trials, mean steps over all episodes);
        ``trial, last50`` and ``trial, to_converge`` the other statistics of
        :func:`skillpaper.stats.trial_statistic`; ``Wilcoxon`` the signed-rank test on the
        default statistic; ``Welch, unpaired`` ignores the pairing; ``experiment, all`` pairs
        the experiments (``trials * experiments`` pairs, each experiment's mean steps; the
        methods share every experiment's seeds, SPEC §8).
    """
    from scipy import stats as sps

    base = paired_tests(results, "all")
    per_experiment = results.steps.astype(np.float64).mean(axis=-1)  # [method, trial, exp]
    default = trial_statistic(results, "all")
    rows = []
    for r in base.itertuples():
        ia, ib = results.index(r.a), results.index(r.b)
        row = {"a": r.a, "b": r.b, "trial, all": r.p}
        for which in ("last50", "to_converge"):
            t = paired_tests(results, which)
            row[f"trial, {which}"] = float(t[(t["a"] == r.a) & (t["b"] == r.b)]["p"].iloc[0])
        row["Wilcoxon"] = r.wilcoxon_p
        welch = sps.ttest_ind(default[ia], default[ib], equal_var=False)
        row["Welch, unpaired"] = float(welch.pvalue)
        row["experiment, all"] = _paired_p(
            per_experiment[ia].reshape(-1), per_experiment[ib].reshape(-1)
        )
        rows.append(row)
    return pd.DataFrame(rows)


def singular_skills(config, trials: int, seed: int = 0) -> tuple[int, int]:
    """How many of the skills of ``trials`` trials have a singular Sigma_a + Sigma_b (eq. (1))
    along their acquisition walk: ``(singular, total)``. Singular means the smallest
    eigenvalue is at most ``config.pinv_rcond`` times the largest, the pseudo-inverse's cut-off
    (SPEC §3 [choice]); the skills are those of :func:`skillpaper.engine.protocol.prepare_trial`."""
    from .engine.invariant_feature import half_split
    from .engine.protocol import prepare_trial

    singular = total = 0
    for t in range(trials):
        for sk in prepare_trial(config, seed, t).skills:
            _, xi = sk.room.walk(sk.actions, metric=config.odometer_metric)
            k = half_split(len(xi), config.feature_split)  # as the skill's M (SPEC §3)
            if k < 1:
                continue
            a, b = xi[:k], xi[k:]
            S = np.cov(a.T, bias=True).reshape(2, 2) + np.cov(b.T, bias=True).reshape(2, 2)
            w = np.linalg.eigvalsh(S)
            singular += bool(w[0] <= config.pinv_rcond * w[-1])
            total += 1
    return singular, total
