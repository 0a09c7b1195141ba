"""The scorecard of the book's first chapter: one row per checkable claim of the paper.

Every row restates a claim (where the paper makes it), what the executed results show, and a
mark, one of ``"reproduced"``, ``"partly"`` or ``"not reproduced"``, computed from those
results by a rule written down in the function that makes the row. The scorecard reports: it
never raises because a claim does not hold.

Rows (the functions that make them)
    :func:`feature_rows`      Sec. II, Figs. 3-4: equal M for an affinely related pair, the
                              two inequalities, and the printed M values (signs, magnitudes).
    :func:`skill_rows`        Sec. IV-A: skills come from optimal policies of the sub-task.
    :func:`ordering_rows`     Sec. IV-B, Figs. 9-10: Q-learning slowest, proposed fastest,
                              options in between (trial mean steps, SPEC §8 [choice]).
    :func:`convergence_rows`  Sec. IV-B: the proposed method converged faster than Q-learning
                              and than options (episodes to converge, SPEC §8).
    :func:`significance_rows` Sec. IV-B: a paired t-test finds p < 0.001 for every pair.
    :func:`intrinsic_rows`    Sec. IV-B, Fig. 11: intrinsic reward rises with learning and
                              stagnates from around episode 200.
    :func:`search_rows`       Sec. III, IV-B: the proposed method explores less of the
                              state-action space than Q-learning and options.

The statistics come from :mod:`skillpaper.stats` (the paired unit is the trial, SPEC §8); the
arrays follow :class:`skillpaper.results.Results` (``[method, trial, experiment, episode]``).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Mapping

import numpy as np
import pandas as pd

from .paths import PAPER_M, figure_4_relations
from .stats import (
    converged,
    format_p,
    intrinsic_slopes,
    intrinsic_windows,
    paired_t,
    paired_tests,
    trial_statistic,
)

__all__ = [
    "REPRODUCED",
    "PARTLY",
    "NOT_REPRODUCED",
    "MARKS",
    "COLUMNS",
    "CHAPTERS",
    "LINKED_CHAPTERS",
    "PRINTED_M",
    "feature_rows",
    "skill_rows",
    "ordering_rows",
    "convergence_rows",
    "significance_rows",
    "intrinsic_rows",
    "search_rows",
    "intrinsic_trend",
    "scorecard",
    "executed_scorecard",
    "p_value_variants",
    "singular_skills",
    "mark_counts",
    "to_markdown",
]

REPRODUCED, PARTLY, NOT_REPRODUCED = "reproduced", "partly", "not reproduced"
#: The three marks, best first.
MARKS = (REPRODUCED, PARTLY, NOT_REPRODUCED)
#: Columns of a scorecard frame.
COLUMNS = ("claim", "source", "paper_says", "we_find", "mark", "chapter")

#: The book's chapters (file stem -> title), in reading order.
CHAPTERS = {
    "intro": "Introduction and scorecard",
    "gridworld": "Grid world and sensors",
    "invariant_feature": "The affine invariant feature",
    "skills_options": "Skills and options",
    "main_results": "Main results",
    "ablation_beta": "Ablation: bias intensity β",
    "ablation_intrinsic": "Ablation: the intrinsic reward",
    "sensitivity": "Sensitivity to the interpretations",
    "compute": "Compute",
    "data": "Data",
    "discussion": "Discussion",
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
    "discussion",
    "compute",
    "data",
)

#: M values printed in Sec. II for the paths of Figs. 3 (M1 = M2) and 4 (M3 longer, M4
#: shorter walk-around), as kept by :mod:`skillpaper.paths`.
PRINTED_M = PAPER_M

#: The paper's order of the methods, fastest first (Sec. IV-B, Figs. 9-10).
PAPER_ORDER = ("proposed", "options", "q_learning")
#: Significance level the paper reports for every pair (Sec. IV-B).
PAPER_P = 0.001
#: Level at which a difference in the paper's direction counts as significant here.
ALPHA = 0.05
#: Episode from which the paper sees the intrinsic reward stagnate (Sec. IV-B, Fig. 11), of
#: the paper's 300; scaled to the run's number of episodes.
PAPER_STAGNATION = 200
PAPER_EPISODES = 300

_NAMES = {"q_learning": "Q-learning", "options": "options", "proposed": "proposed"}


def _row(claim, source, paper_says, we_find, mark, chapter) -> dict:
    if mark not in MARKS:
        raise ValueError(f"mark {mark!r} is not one of {MARKS}")
    if chapter not in CHAPTERS:
        raise ValueError(f"chapter {chapter!r} is not one of {tuple(CHAPTERS)}")
    return dict(
        claim=claim, source=source, paper_says=paper_says, we_find=we_find, mark=mark,
        chapter=chapter,
    )  # fmt: skip


def _fmt_p(p: float) -> str:
    return format_p(p, undefined="p undefined")


# ---------------------------------------------------------------------------------------
# Sec. II, Figs. 3-4
# ---------------------------------------------------------------------------------------
def _relation_text(rel: str, main: bool, sweep) -> tuple[str, str]:
    """Mark and text for one Fig. 4 relation: on the constructed paths (``main``) and, if a
    :func:`skillpaper.paths.figure_4_sweep` frame is given, in its share of path variants.
    Reproduced if it holds on the constructed paths and in at least half of the variants,
    partly if only one of the two, not reproduced if neither (without a sweep: holds or
    not)."""
    text = "holds" if main else "fails"
    if sweep is None or len(sweep) == 0:
        return (REPRODUCED if main else NOT_REPRODUCED), text
    share = float(np.mean(sweep[rel].astype(bool)))
    text += f" on our paths; holds in {100 * share:.0f} % of {len(sweep)} path variants"
    most = share >= 0.5
    mark = REPRODUCED if main and most else PARTLY if main or most else NOT_REPRODUCED
    return mark, text


def feature_rows(M: Mapping[str, float], sweep=None, rtol: float = 1e-9) -> list[dict]:
    """Rows for the invariant-feature claims of Sec. II (Figs. 3-4).

    ``M`` maps ``"M1"``, ``"M2"`` (Fig. 3, the affinely related pair), ``"M3"`` (Fig. 4,
    longer walk-around) and ``"M4"`` (shorter walk-around) to the values of eq. (1) on the
    constructed paths of :mod:`skillpaper.paths`; ``sweep`` is optionally its
    :func:`~skillpaper.paths.figure_4_sweep` frame (the relations over path variants).

    Rows and marks: M1 = M2 up to ``rtol`` (reproduced or not); the first inequality, the
    second as printed (|M1 - M4| < |M3 - M4|, which the paper's own printed values break),
    and the second the other way round (|M1 - M4| > |M3 - M4|, what the printed values and the
    paper's sentence say), each by :func:`_relation_text`
    (:func:`skillpaper.paths.figure_4_relations`); the printed signs (reproduced only if
    every sign matches) and magnitudes (reproduced if every |M| is within 5 % of the printed
    one, partly if within a factor of 2, else not), SPEC §3.
    """
    m1, m2, m3, m4 = (float(M[k]) for k in ("M1", "M2", "M3", "M4"))
    pr = PRINTED_M
    rows = []
    equal = math.isclose(m1, m2, rel_tol=rtol, abs_tol=1e-12)
    rows.append(
        _row(
            "Affinely related paths have equal M",
            "Sec. II, Fig. 3",
            "M1 = M2",
            f"M1 = {m1:.4f}, M2 = {m2:.4f}",
            REPRODUCED if equal else NOT_REPRODUCED,
            "invariant_feature",
        )
    )
    ours = figure_4_relations(m1, m3, m4)
    printed = figure_4_relations(pr["M1"], pr["M3"], pr["M4"])

    def gap(a, b, values):
        return abs(values[a] - values[b])

    mine = {"M1": m1, "M3": m3, "M4": m4}
    relations = (
        (
            "first",
            "The shorter walk-around is closer to the straight path",
            "|M1 - M3| > |M1 - M4|",
            ("M1", "M3"),
            ("M1", "M4"),
        ),
        (
            "second_printed",
            "A walk-around matters more than its length, as printed",
            "|M1 - M4| < |M3 - M4|",
            ("M1", "M4"),
            ("M3", "M4"),
        ),
        (
            "second_numbers",
            "A walk-around matters more than its length, as the printed values have it",
            "|M1 - M4| > |M3 - M4|",
            ("M1", "M4"),
            ("M3", "M4"),
        ),
    )
    for key, claim, formula, (a, b), (c, d) in relations:
        says = (
            f"{formula}; the printed values give {gap(a, b, pr):.2f} and {gap(c, d, pr):.2f}"
            f" ({'consistent' if printed[key] else 'inconsistent'})"
        )
        mark, text = _relation_text(key, bool(ours[key]), sweep)
        rows.append(
            _row(
                claim,
                "Sec. II, Figs. 3-4",
                says,
                f"|{a} - {b}| = {gap(a, b, mine):.4f}, |{c} - {d}| = {gap(c, d, mine):.4f}: "
                + text,
                mark,
                "invariant_feature",
            )
        )
    ours_all = {k: float(M[k]) for k in pr}
    same_sign = all(np.sign(ours_all[k]) == np.sign(v) for k, v in pr.items())
    rows.append(
        _row(
            "Printed M values are negative",
            "Sec. II",
            "M1 = M2 = -70.47, M3 = -31.25, M4 = -39.85",
            "eq. (1) is a square root, so M >= 0; ours: "
            + ", ".join(f"{k} = {v:.2f}" for k, v in ours_all.items()),
            REPRODUCED if same_sign else NOT_REPRODUCED,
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
            "Printed magnitudes of M",
            "Sec. II",
            "|M| = 70.47, 70.47, 31.25, 39.85",
            "|M| ours / printed: " + ", ".join(f"{r:.3f}" for r in ratios),
            mark,
            "invariant_feature",
        )
    )
    return rows


# ---------------------------------------------------------------------------------------
# Sec. IV-A: skills
# ---------------------------------------------------------------------------------------
def skill_rows(results) -> list[dict]:
    """Row for "skill is acquired from execution of optimal policy for sub-task" (Sec. IV-A).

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
            "Skills are optimal paths of the sub-task",
            "Sec. IV-A, Fig. 7",
            f"skills from the optimal policy ({shortest} moves to ({n},{n}))",
            f"{100 * share:.1f} % of {lengths.size} skills have T = {shortest}; "
            f"longest T = {int(lengths.max())}",
            mark,
            "skills_options",
        )
    ]


# ---------------------------------------------------------------------------------------
# Sec. IV-B: order of the methods, convergence, significance
# ---------------------------------------------------------------------------------------
def _pair(tests: pd.DataFrame, a: str, b: str) -> tuple[float, float, float]:
    """(mean of ``a``, mean of ``b``, p) from a :func:`skillpaper.stats.paired_tests` frame,
    whichever way round the pair is stored."""
    hit = tests[(tests["a"] == a) & (tests["b"] == b)]
    if len(hit):
        r = hit.iloc[0]
        return float(r["mean_a"]), float(r["mean_b"]), float(r["p"])
    hit = tests[(tests["a"] == b) & (tests["b"] == a)]
    if len(hit):
        r = hit.iloc[0]
        return float(r["mean_b"]), float(r["mean_a"]), float(r["p"])
    raise ValueError(f"no paired test of {a} and {b}")


def _faster(tests, fast: str, slow: str, alpha: float) -> tuple[bool, bool, str]:
    """Is ``fast`` faster (fewer steps) than ``slow``, and significantly so?"""
    m_fast, m_slow, p = _pair(tests, fast, slow)
    holds = m_fast < m_slow
    text = f"{_NAMES[fast]} {m_fast:.1f} vs {_NAMES[slow]} {m_slow:.1f} ({_fmt_p(p)})"
    return holds, bool(holds and p < alpha), text


def _grade(checks: list[tuple[bool, bool, str]]) -> str:
    """Reproduced if every comparison holds significantly; partly if at least one holds
    (significantly or not); not reproduced if none holds."""
    if all(sig for _, sig, _ in checks):
        return REPRODUCED
    if any(holds for holds, _, _ in checks):
        return PARTLY
    return NOT_REPRODUCED


def ordering_rows(results, which: str = "all", alpha: float = ALPHA) -> list[dict]:
    """Rows for the order of the three methods in mean steps per episode (Figs. 9-10).

    The statistic is :func:`skillpaper.stats.trial_statistic` ``which`` (default: a trial's
    mean steps over all episodes, SPEC §8 [choice]); each comparison is the paired test of
    :func:`skillpaper.stats.paired_tests`. A comparison *holds* if the mean over trials is in
    the paper's direction and is *significant* if, in addition, p < ``alpha``. Mark:
    reproduced if every comparison of the claim holds significantly, partly if at least one
    holds, not reproduced if none does.
    """
    tests = paired_tests(results, which=which)
    label = "mean steps per episode" if which == "all" else f"steps ({which})"
    claims = [
        (
            "Q-learning is the slowest",
            "Q-learning needs the most steps (Figs. 9-10)",
            [("options", "q_learning"), ("proposed", "q_learning")],
        ),
        (
            "The proposed method is the fastest",
            "proposed converged faster than Q-learning and options (Figs. 9-10)",
            [("proposed", "q_learning"), ("proposed", "options")],
        ),
        (
            "Options lie between the two",
            "options faster than Q-learning, slower than proposed (Figs. 9-10)",
            [("options", "q_learning"), ("proposed", "options")],
        ),
    ]
    rows = []
    for claim, says, pairs in claims:
        checks = [_faster(tests, f, s, alpha) for f, s in pairs]
        rows.append(
            _row(
                claim,
                "Sec. IV-B, Figs. 9-10",
                says,
                f"{label}: " + "; ".join(c[2] for c in checks),
                _grade(checks),
                "main_results",
            )
        )
    return rows


def convergence_rows(results, alpha: float = ALPHA) -> list[dict]:
    """Rows for "proposed method converged significantly faster than Q-learning" and "also
    converged faster than option framework" (Sec. IV-B).

    The statistic is :func:`skillpaper.stats.trial_statistic` ``"to_converge"`` (episodes to
    reach within 10 % of the trial's shortest path, SPEC §8); marks as in
    :func:`ordering_rows`, one comparison per row.
    """
    tests = paired_tests(results, which="to_converge")
    reached = converged(results).sum(axis=1)
    n = results.trials

    def share(m):
        return f"{int(reached[results.index(m)])}/{n}"

    rows = []
    for slow in ("q_learning", "options"):
        m_fast, m_slow, p = _pair(tests, "proposed", slow)
        holds = m_fast < m_slow
        check = (holds, bool(holds and p < alpha), "")
        rows.append(
            _row(
                f"The proposed method converges faster than {_NAMES[slow]}",
                "Sec. IV-B",
                f"proposed converged (significantly) faster than {_NAMES[slow]}",
                f"episodes to converge: proposed {m_fast:.1f} ({share('proposed')} trials "
                f"converge) vs {_NAMES[slow]} {m_slow:.1f} ({share(slow)}; a trial that "
                f"never converges counts {results.episodes}) ({_fmt_p(p)})",
                _grade([check]),
                "main_results",
            )
        )
    return rows


def significance_rows(
    results, which: str = "all", threshold: float = PAPER_P, alpha: float = ALPHA
) -> list[dict]:
    """One row per pair of methods for "significant difference between every two methods
    (p < 0.001)" (Sec. IV-B): paired t-test over trials (SPEC §8) of
    :func:`skillpaper.stats.paired_tests` ``which``. Mark: reproduced if p < ``threshold``,
    partly if p < ``alpha``, else not reproduced."""
    tests = paired_tests(results, which=which)
    rows = []
    for _, r in tests.iterrows():
        p = float(r["p"])
        if p < threshold:
            mark = REPRODUCED
        elif p < alpha:
            mark = PARTLY
        else:
            mark = NOT_REPRODUCED
        a, b = _NAMES.get(r["a"], r["a"]), _NAMES.get(r["b"], r["b"])
        rows.append(
            _row(
                f"Paired t-test {a} vs {b}: p < 0.001",
                "Sec. IV-B",
                "p < 0.001",
                f"t({int(r['df'])}) = {float(r['t']):.2f}, {_fmt_p(p)}, "
                f"mean difference {float(r['mean_diff']):.1f} steps",
                mark,
                "main_results",
            )
        )
    return rows


# ---------------------------------------------------------------------------------------
# Sec. III, IV-B: active reduction of the search space
# ---------------------------------------------------------------------------------------
def search_rows(visited: pd.DataFrame, alpha: float = ALPHA) -> list[dict]:
    """Row for "proposed method does not explore entire state-action space" while Q-learning
    "requires exhaustive exploration" and options do "not bias exploration in state-action
    space" (Sec. IV-B).

    ``visited`` is a :func:`skillpaper.sweep.visited_fraction` frame (columns method, trial,
    experiment, episodes, pairs); its last checkpoint is used, each trial's value the mean
    of its experiments. Comparisons as in :func:`ordering_rows` (fewer pairs tried is the
    paper's direction; paired t-test over trials).
    """
    last = visited[visited["episodes"] == visited["episodes"].max()]
    share = last.groupby(["method", "trial"], observed=True)["pairs"].mean().unstack("trial")
    checks = []
    for other in ("q_learning", "options"):
        x, y = share.loc["proposed"].to_numpy(), share.loc[other].to_numpy()
        p = _paired_p(x, y)
        holds = bool(x.mean() < y.mean())
        checks.append(
            (
                holds,
                bool(holds and p < alpha),
                f"proposed {100 * x.mean():.1f} % vs {_NAMES[other]} {100 * y.mean():.1f} % "
                f"({_fmt_p(p)})",
            )
        )
    e = int(last["episodes"].iloc[0])
    return [
        _row(
            "The proposed method explores less of the state-action space",
            "Sec. III, IV-B",
            "proposed does not explore the entire state-action space; Q-learning needs "
            "exhaustive exploration; options do not bias it",
            f"state-action pairs tried after {e} episodes: " + "; ".join(c[2] for c in checks),
            _grade(checks),
            "main_results",
        )
    ]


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
    """The numbers behind the Fig. 11 rows, for the proposed method.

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
        onset: first episode (window centre) at which the smoothed mean curve has made 90 %
        of its rise from its first to its last point (NaN if it does not rise);
        paper_onset: 200 scaled to the run's episodes; episodes: E.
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
    )


def intrinsic_rows(results, alpha: float = ALPHA) -> list[dict]:
    """Rows for Fig. 11 (Sec. IV-B): "intrinsic reward ... increased in accordance with
    progress of learning" and "stagnation from around 200 episode" (numbers of
    :func:`intrinsic_trend`).

    Rising: reproduced if the last window's mean exceeds the first's with paired p <
    ``alpha`` (the rule of :func:`skillpaper.stats.claim_checks`), partly if it exceeds
    without significance, else not reproduced.
    Stagnation: not reproduced unless the slope after episode 200 is below the slope before
    with paired p < ``alpha`` (the rule of :func:`skillpaper.stats.claim_checks`); then
    reproduced if, in addition, the curve is flat after 200 (late slope at most a tenth of
    the early one) and the plateau begins around 200 (the 90 % point within 50 episodes of
    it, both scaled to the run's episodes), partly if either refinement fails.
    """
    if "proposed" not in results.methods or results.trials < 2:
        return []
    tr = intrinsic_trend(results)
    w, e = tr["window"], tr["episodes"]
    up = tr["late"] > tr["early"]
    sig = bool(up and tr["p_rise"] < alpha)
    rows = [
        _row(
            "Intrinsic reward rises with learning",
            "Sec. IV-B, Fig. 11",
            "intrinsic reward increased in accordance with progress of learning",
            f"mean r_int per skill execution {tr['early']:.3f} in episodes 0-{w - 1}, "
            f"{tr['late']:.3f} in {e - w}-{e - 1} ({_fmt_p(tr['p_rise'])})",
            REPRODUCED if sig else PARTLY if up else NOT_REPRODUCED,
            "main_results",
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
    onset = f"{tr['onset']:.0f}" if np.isfinite(tr["onset"]) else "never (no rise)"
    rows.append(
        _row(
            "Intrinsic reward stagnates from around episode 200",
            "Sec. IV-B, Fig. 11",
            "stagnation from around 200 episode",
            f"slope per 100 episodes {100 * s0:.3f} over 0-{b - 1}, {100 * s1:.3f} over "
            f"{b}-{e - 1} ({_fmt_p(tr['p_slopes'])}); 90 % of the rise reached at episode "
            f"{onset}",
            mark,
            "main_results",
        )
    )
    return rows


# ---------------------------------------------------------------------------------------
# The table
# ---------------------------------------------------------------------------------------
def scorecard(
    results,
    feature_values: Mapping[str, float] | None = None,
    feature_sweep=None,
    visited=None,
) -> pd.DataFrame:
    """The scorecard: one row per checkable claim, columns :data:`COLUMNS`.

    ``results`` is a :class:`skillpaper.results.Results` with all three methods;
    ``feature_values`` the M1..M4 of the constructed Figs. 3-4 paths (rows omitted if None)
    and ``feature_sweep`` optionally :func:`skillpaper.paths.figure_4_sweep` (see
    :func:`feature_rows`); ``visited`` optionally a :func:`skillpaper.sweep.visited_fraction`
    frame (:func:`search_rows`).
    """
    rows: list[dict] = []
    if feature_values is not None:
        rows += feature_rows(feature_values, feature_sweep)
    rows += skill_rows(results)
    rows += ordering_rows(results)
    rows += convergence_rows(results)
    rows += significance_rows(results)
    rows += intrinsic_rows(results)
    if visited is not None:
        rows += search_rows(visited)
    return pd.DataFrame(rows, columns=list(COLUMNS))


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


def executed_scorecard(scale=None, seed: int = 0) -> pd.DataFrame:
    """The book's scorecard at ``scale`` (default :func:`skillpaper.scale.current_scale`):
    the shared protocol run (:func:`skillpaper.cache.cached_protocol`), the constructed
    paths of Figs. 3-4 and their variants with the pseudo-inverse (:mod:`skillpaper.paths`),
    and the state-action
    pairs tried by the end of learning (:func:`skillpaper.sweep.visited_fraction`, same
    trials, experiments and seed)."""
    from . import paths
    from .cache import cached_protocol
    from .sweep import visited_fraction

    results = cached_protocol(scale=scale, seed=seed)
    _, red, blue = paths.figure_3_paths()
    _, shorter, longer = paths.figure_4_paths()
    M = {"M1": red.M(), "M2": blue.M(), "M3": longer.M(), "M4": shorter.M()}
    visited = visited_fraction(
        results.config,
        trials=results.trials,
        experiments=results.experiments,
        seed=seed,
        checkpoints=(results.episodes,),
    )
    sweep = paths.figure_4_sweep()
    sweep = sweep[sweep["inverse"] == "pinv"]  # the default inverse of eq. (1), SPEC §3
    return scorecard(results, M, sweep, visited)


def mark_counts(card: pd.DataFrame) -> dict[str, int]:
    """Rows per mark, every mark present (zero if unused), plus ``"total"``."""
    counts = {m: int((card["mark"] == m).sum()) for m in MARKS}
    counts["total"] = int(len(card))
    return counts


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _chapter_link(stem: str, linked: Iterable[str]) -> str:
    title = CHAPTERS[stem]
    return f"[{title}]({stem}.ipynb)" if stem in set(linked) else title


_BADGE = {REPRODUCED: "reproduced", PARTLY: "*partly*", NOT_REPRODUCED: "**not reproduced**"}


def to_markdown(card: pd.DataFrame, linked: Iterable[str] = LINKED_CHAPTERS) -> str:
    """The scorecard as a Markdown (MyST) pipe table. The chapter column links to the
    chapter's notebook (a cross-reference Sphinx resolves) when the chapter is in
    ``linked``, else shows its title."""
    linked = tuple(linked)
    head = "| # | Claim | Paper | We find | Mark | Shown in |\n|---|---|---|---|---|---|\n"
    lines = [
        f"| {i} | {_cell(r.claim)} ({_cell(r.source)}) | {_cell(r.paper_says)} | "
        f"{_cell(r.we_find)} | {_BADGE[r.mark]} | {_chapter_link(r.chapter, linked)} |"
        for i, r in enumerate(card.itertuples(index=False), start=1)
    ]
    return head + "\n".join(lines) + "\n"
