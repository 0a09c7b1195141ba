"""Statistics of Sec. IV-B: per-trial statistics, paired tests, bootstrap CIs and claim checks.

The paper reports one test: "Paired t-test is performed, and the significant difference was
found between every two methods (p < 0.001)" (Sec. IV-B, Figs. 9-10). SPEC §8 [choice] fixes
what it is computed on: the paired unit is the *trial* (the three methods share its layout,
skills, options and learning seeds), and the statistic is a trial's mean steps over all
episodes, where a trial's curve is the mean of its experiments. As secondary statistics SPEC §8
adds the mean over the last 50 episodes, the episodes needed to come within 10% of the
trial's shortest path, bootstrap 95% CIs and effect sizes.

Array conventions (as in :class:`skillpaper.runs.results.Results`):
    ``results.steps[method, trial, experiment, episode]``;
    ``results.trial_curves(name)[method, trial, episode]`` (mean over experiments);
    every per-trial statistic here has shape ``[method, trial]``.

Bootstrap CIs are percentile intervals (scipy.stats.bootstrap, ``method="percentile"``)
with a fixed seed, so the book prints the same numbers on every build.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
from scipy import stats as sps

from skillpaper.engine.protocol import METHODS
from skillpaper.runs.results import Results

__all__ = [
    "STATISTICS",
    "trial_statistic",
    "converged",
    "convergence_episode",
    "paired_t",
    "paired_tests",
    "bootstrap_ci",
    "bootstrap_band",
    "summary_table",
    "intrinsic_windows",
    "intrinsic_slopes",
    "nanmean",
    "iqm",
    "iqm_ci",
    "probability_of_improvement",
    "probability_of_improvement_ci",
    "run_score_distribution",
    "performance_profile",
    "iqm_curve",
    "holm",
    "robust_table",
    "improvement_table",
]

#: The per-trial statistics of :func:`trial_statistic` (SPEC §8).
STATISTICS = ("all", "last50", "to_converge")

#: Convergence rule of SPEC §8 [choice]: within ``CONVERGENCE_TOLERANCE`` of the shortest path,
#: judged on a moving average of ``CONVERGENCE_WINDOW`` episodes.
CONVERGENCE_TOLERANCE = 0.1
CONVERGENCE_WINDOW = 10

_SEED = 0
_RESAMPLES = 9999


# --- per-trial statistics ----------------------------------------------------------------
def convergence_episode(
    curves: np.ndarray,
    shortest_path: np.ndarray,
    tolerance: float = CONVERGENCE_TOLERANCE,
    window: int = CONVERGENCE_WINDOW,
) -> tuple[np.ndarray, np.ndarray]:
    """Episodes to converge, for curves of shape ``[..., trial, episode]`` (SPEC §8 [choice]).

    Definition: with ``m_e = mean(curve[e : e + window])`` the moving average of ``window``
    episodes starting at episode ``e`` (0-based), the value is the first ``e`` with
    ``m_e <= (1 + tolerance) * shortest_path[trial]``, i.e. the number of episodes played
    before the first ``window`` episodes whose mean steps are within ``tolerance`` of the
    trial's BFS shortest path. A curve that never gets there is given the number of
    episodes (a lower bound: the value is right-censored) and flagged.

    Returns ``(episodes, reached)``: float array and bool array, both shaped like
    ``curves[..., 0]`` (``[..., trial]``).
    """
    curves = np.asarray(curves, dtype=np.float64)
    n = curves.shape[-1]
    window = int(window)
    if window < 1:
        raise ValueError(f"window={window} must be >= 1")
    if n < window:
        raise ValueError(f"{n} episodes are fewer than the window of {window}")
    threshold = (1.0 + tolerance) * np.asarray(shortest_path, dtype=np.float64)
    moving = np.lib.stride_tricks.sliding_window_view(curves, window, axis=-1).mean(axis=-1)
    below = moving <= threshold[..., None]
    reached = below.any(axis=-1)
    first = np.where(reached, below.argmax(axis=-1), n).astype(np.float64)
    return first, reached


def converged(
    results: Results,
    tolerance: float = CONVERGENCE_TOLERANCE,
    window: int = CONVERGENCE_WINDOW,
) -> np.ndarray:
    """Bool ``[method, trial]``: did the trial's steps curve come within ``tolerance`` of
    its shortest path (see :func:`convergence_episode`)? ``False`` means the
    ``"to_converge"`` statistic is censored at the number of episodes."""
    curves = results.trial_curves("steps")
    return convergence_episode(curves, results.shortest_path, tolerance, window)[1]


def trial_statistic(
    results: Results,
    which: str = "all",
    last: int = 50,
    tolerance: float = CONVERGENCE_TOLERANCE,
    window: int = CONVERGENCE_WINDOW,
) -> np.ndarray:
    """One number per method and trial, shape ``[method, trial]`` (SPEC §8).

    The trial's curve is the mean of its experiments (Sec. IV-B), ``[method, trial, episode]``.
        ``"all"``: its mean steps over all episodes (the paired statistic of SPEC §8).
        ``"last50"``: its mean steps over the last ``last`` episodes (all if fewer).
        ``"to_converge"``: episodes to reach within ``tolerance`` (10%) of the trial's shortest
        path, on a ``window``-episode moving average; the number of episodes if never
        reached (censored, see :func:`convergence_episode` and :func:`converged`).
    """
    if which not in STATISTICS:
        raise ValueError(f"which={which!r} is not one of {STATISTICS}")
    if which == "all":
        return results.trial_means("steps")
    if which == "last50":
        return results.trial_means("steps", last)
    curves = results.trial_curves("steps")
    return convergence_episode(curves, results.shortest_path, tolerance, window)[0]


# --- bootstrap ---------------------------------------------------------------------------
def bootstrap_ci(
    x: np.ndarray,
    y: np.ndarray | None = None,
    confidence: float = 0.95,
    n_resamples: int = _RESAMPLES,
    seed: int = _SEED,
) -> tuple[float, float]:
    """Percentile bootstrap CI of ``mean(x)``, or of the paired ``mean(x - y)`` when ``y`` is
    given (scipy.stats.bootstrap, ``paired=True``). ``x`` and ``y`` have shape ``[trial]``.

    Fewer than two trials give ``(nan, nan)``; constant data give the constant twice."""
    x = np.asarray(x, dtype=np.float64)
    data = (x,) if y is None else (x, np.asarray(y, dtype=np.float64))
    diff = x if y is None else data[0] - data[1]
    if diff.size < 2:
        return float("nan"), float("nan")
    if np.all(diff == diff[0]):
        return float(diff[0]), float(diff[0])
    if y is None:

        def statistic(a, axis):
            return np.mean(a, axis=axis)
    else:

        def statistic(a, b, axis):
            return np.mean(a - b, axis=axis)

    res = sps.bootstrap(
        data,
        statistic,
        paired=y is not None,
        vectorized=True,
        confidence_level=confidence,
        n_resamples=n_resamples,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def bootstrap_band(
    curves: np.ndarray,
    confidence: float = 0.95,
    n_resamples: int = 2000,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Per-episode percentile bootstrap band of the mean over trials (Fig. 10's band).

    ``curves`` has shape ``[trial, episode]``; returns ``(low, high)``, each ``[episode]``.
    The trials are resampled once per bootstrap replicate and the same resample is used for
    every episode (a multinomial count matrix ``[replicate, trial]`` times the curves), so
    the band is one matrix product. NaN entries (e.g. episodes without a skill execution
    in the intrinsic-reward curve) are left out of the mean they fall in; an episode with no
    finite value in a replicate is NaN there and ignored by the quantiles.
    """
    curves = np.asarray(curves, dtype=np.float64)
    if curves.ndim != 2:
        raise ValueError(f"curves must have shape [trial, episode], got {curves.shape}")
    n = curves.shape[0]
    alpha = (1.0 - confidence) / 2.0
    rng = np.random.default_rng(seed)
    counts = rng.multinomial(n, np.full(n, 1.0 / n), size=n_resamples).astype(np.float64)
    finite = np.isfinite(curves)
    sums = counts @ np.where(finite, curves, 0.0)
    weights = counts @ finite.astype(np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        means = sums / weights
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN episodes stay NaN
        low, high = np.nanquantile(means, [alpha, 1.0 - alpha], axis=0)
    return low, high


# --- paired tests ------------------------------------------------------------------------
def _pairs(methods) -> list[tuple[str, str]]:
    present = [m for m in METHODS if m in methods]
    return [(a, b) for i, a in enumerate(present) for b in present[i + 1 :]]


def paired_t(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Paired t-test of ``x[trial]`` against ``y[trial]``: ``(t, p)``, p two-sided
    (scipy.stats.ttest_rel) — the test of Sec. IV-B.

    Edge cases in the open: fewer than two pairs give ``(nan, nan)``; if every difference
    is the same, t is +-inf and p is 0 (t is nan and p is 1 when the difference is 0).
    NaN pairs are not dropped (they make t and p NaN)."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    d = x - y
    if d.size < 2:
        return float("nan"), float("nan")
    if np.all(d == d[0]):
        return (float(np.sign(d[0]) * np.inf), 0.0) if d[0] != 0 else (float("nan"), 1.0)
    res = sps.ttest_rel(x, y)
    return float(res.statistic), float(res.pvalue)


def _paired(x: np.ndarray, y: np.ndarray, seed: int = _SEED) -> dict:
    """Paired t-test (:func:`paired_t`), Cohen's d_z, bootstrap CI of the mean difference
    and Wilcoxon signed-rank test for ``x[trial]`` against ``y[trial]``.

    Edge cases in the open: if every difference is the same, t and d_z are +-inf (nan when
    the difference is 0) and p is 0 (1 when the difference is 0); if every difference is 0
    the Wilcoxon p is 1."""
    d = x - y
    n = d.size
    t, p = paired_t(x, y)
    if n < 2:
        dz = float("nan")
    elif np.all(d == d[0]):
        dz = t
    else:
        dz = float(d.mean()) / float(d.std(ddof=1))
    if n < 2:
        w = float("nan")
    elif np.all(d == 0):
        w = 1.0
    else:
        w = float(sps.wilcoxon(x, y).pvalue)
    low, high = bootstrap_ci(x, y, seed=seed)
    return {
        "t": float(t),
        "df": n - 1,
        "p": float(p),
        "dz": float(dz),
        "ci_low": low,
        "ci_high": high,
        "wilcoxon_p": w,
    }


def paired_tests(results: Results, which: str = "all", seed: int = _SEED) -> pd.DataFrame:
    """Paired comparison of every two methods on :func:`trial_statistic` ``which``.

    One row per pair, in METHODS order: (q_learning, options), (q_learning, proposed),
    (options, proposed) (only the methods present in ``results``). Columns:
        a, b: the two methods; n: trials (the paired unit, SPEC §8);
        mean_a, mean_b: mean of the statistic over trials; mean_diff = mean(a - b);
        t, df, p: paired t-test (scipy.stats.ttest_rel, two-sided) — Sec. IV-B's test;
        dz: Cohen's d_z = mean difference / sd of the differences (ddof=1);
        ci_low, ci_high: 95% percentile bootstrap CI of the mean difference (trials
        resampled in pairs, fixed seed);
        wilcoxon_p: Wilcoxon signed-rank test (scipy.stats.wilcoxon), a non-parametric check.
    """
    values = trial_statistic(results, which)
    rows = []
    for a, b in _pairs(results.methods):
        x, y = values[results.index(a)], values[results.index(b)]
        row = {
            "statistic": which,
            "a": a,
            "b": b,
            "n": x.size,
            "mean_a": float(x.mean()),
            "mean_b": float(y.mean()),
            "mean_diff": float((x - y).mean()),
        }
        row.update(_paired(x, y, seed))
        rows.append(row)
    columns = ["statistic", "a", "b", "n", "mean_a", "mean_b", "mean_diff", "t", "df", "p"]
    columns += ["dz", "ci_low", "ci_high", "wilcoxon_p"]
    return pd.DataFrame(rows, columns=columns)


# --- summary -----------------------------------------------------------------------------
def summary_table(results: Results, seed: int = _SEED) -> pd.DataFrame:
    """Per method (index, METHODS order): the SPEC §8 statistics, each the mean over trials
    with a 95% percentile bootstrap CI over trials.

    Columns: steps_all, steps_all_low, steps_all_high (mean steps per episode over
    all episodes); steps_last50 (+ _low, _high); to_converge (+ _low, _high; episodes,
    censored at the number of episodes); converged (trials that converged) and trials;
    collisions (mean collisions per episode); final_steps (steps in the final episode,
    mean over trials of the trial curve).
    """
    stats = {w: trial_statistic(results, w) for w in STATISTICS}
    names = {"all": "steps_all", "last50": "steps_last50", "to_converge": "to_converge"}
    reached = converged(results)
    collisions = results.trial_means("collisions")
    final = results.trial_curves("steps")[..., -1]
    rows = {}
    for m in results.methods:
        i = results.index(m)
        row = {}
        for w, name in names.items():
            x = stats[w][i]
            low, high = bootstrap_ci(x, seed=seed)
            row.update({name: float(x.mean()), f"{name}_low": low, f"{name}_high": high})
        row["converged"] = int(reached[i].sum())
        row["trials"] = results.trials
        row["collisions"] = float(collisions[i].mean())
        row["final_steps"] = float(final[i].mean())
        rows[m] = row
    frame = pd.DataFrame.from_dict(rows, orient="index")
    frame.index.name = "method"
    return frame


# --- intrinsic reward (Fig. 11) --------------------------------------------------------
def nanmean(a: np.ndarray, axis=None) -> np.ndarray:
    """:func:`numpy.nanmean` without the warning of an all-NaN slice (NaN there)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmean(a, axis=axis)


def intrinsic_windows(results: Results, fraction: float = 1 / 6) -> tuple[np.ndarray, ...]:
    """Mean r_int per skill execution of the proposed method in the first and the last
    ``fraction`` of the episodes, per trial: ``(early[trial], late[trial], width)``.

    At the paper's 300 episodes the windows are episodes 0-49 and 250-299 (Fig. 11)."""
    curve = results.trial_curves("intrinsic")[results.index("proposed")]
    width = max(1, int(round(results.episodes * fraction)))
    return nanmean(curve[:, :width], 1), nanmean(curve[:, -width:], 1), width


def _slope(y: np.ndarray) -> float:
    x = np.arange(y.size, dtype=np.float64)
    ok = np.isfinite(y)
    if ok.sum() < 2:
        return float("nan")
    return float(sps.linregress(x[ok], y[ok]).slope)


def intrinsic_slopes(results: Results, split: float = 2 / 3) -> tuple[np.ndarray, ...]:
    """Least-squares slope (per episode) of each trial's Fig. 11 curve before and after
    episode ``split * episodes`` (200 of 300): ``(early[trial], late[trial], boundary)``."""
    curve = results.trial_curves("intrinsic")[results.index("proposed")]
    b = int(round(results.episodes * split))
    early = np.array([_slope(c[:b]) for c in curve])
    late = np.array([_slope(c[b:]) for c in curve])
    return early, late, b


# --- claims of Sec. IV-B -----------------------------------------------------------------
# --- robust statistics (Agarwal et al. 2021) -------------------------------------------------
# "Deep reinforcement learning at the edge of the statistical precipice" (NeurIPS 2021)
# recommends, beside (or instead of) a test of means: the interquartile mean with stratified
# bootstrap CIs, the probability of improvement, run-score distributions (performance profiles)
# with confidence bands, and IQM curves. Here there is one task, so the stratified bootstrap is
# the ordinary percentile bootstrap over the runs. The unit of resampling is the caller's
# axis 0 (the book uses trials, the paired unit of SPEC §8). Lower is better for steps.

#: Trimmed share on each side for the interquartile mean.
IQM_TRIM = 0.25

#: Bootstrap resamples that :func:`iqm_curve` trims in one call.
_IQM_CHUNK = 64


def iqm(x: np.ndarray, axis: int | None = 0) -> np.ndarray | float:
    """Interquartile mean: the mean of the middle 50% of ``x`` along ``axis``
    (``scipy.stats.trim_mean(x, 0.25)``; with n values, floor(n/4) are cut at each end).

    Agarwal et al. 2021: robust to outlying runs (unlike the mean) and less noisy than the
    median. ``axis=None`` pools every value. NaN values raise ``ValueError``."""
    x = np.asarray(x, dtype=np.float64)
    if np.isnan(x).any():
        raise ValueError("iqm: x contains NaN")
    if x.size == 0:
        raise ValueError("iqm: x is empty")
    out = sps.trim_mean(x, IQM_TRIM, axis=axis)
    return float(out) if np.ndim(out) == 0 else out


def iqm_ci(
    x: np.ndarray,
    confidence: float = 0.95,
    n_resamples: int = _RESAMPLES,
    seed: int = _SEED,
) -> tuple[float, float, float]:
    """``(iqm, low, high)`` of ``x[run]``: the IQM and its percentile bootstrap CI
    (scipy.stats.bootstrap, runs resampled with replacement, fixed seed).

    Fewer than two runs give ``(iqm, nan, nan)``; constant data give the constant thrice."""
    x = np.asarray(x, dtype=np.float64).ravel()
    centre = iqm(x)
    if x.size < 2:
        return centre, float("nan"), float("nan")
    if np.all(x == x[0]):
        return centre, centre, centre
    res = sps.bootstrap(
        (x,),
        lambda a, axis: sps.trim_mean(a, IQM_TRIM, axis=axis),
        vectorized=True,
        confidence_level=confidence,
        n_resamples=n_resamples,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    return centre, float(res.confidence_interval.low), float(res.confidence_interval.high)


def probability_of_improvement(
    x: np.ndarray, y: np.ndarray, paired: bool = False, lower_is_better: bool = True
) -> float:
    """P(X improves on Y), ties counting one half (Agarwal et al. 2021, Sec. 4.3).

    ``paired=False`` (Mann-Whitney form): over all n·m pairs (x_i, y_j),
    ``mean(1[x_i < y_j] + 0.5·1[x_i == y_j])`` for ``lower_is_better`` — the Mann-Whitney U of
    ``y`` against ``x`` divided by n·m (``scipy.stats.mannwhitneyu(y, x).statistic / (n·m)``).
    ``paired=True``: the share of trials i where x_i beats y_i (ties one half); needs equal
    lengths. With ``lower_is_better=False`` "beats" means larger."""
    x = np.asarray(x, dtype=np.float64).ravel()
    y = np.asarray(y, dtype=np.float64).ravel()
    if x.size == 0 or y.size == 0:
        raise ValueError("probability_of_improvement: x and y must not be empty")
    if np.isnan(x).any() or np.isnan(y).any():
        raise ValueError("probability_of_improvement: x or y contains NaN")
    if not lower_is_better:
        x, y = -x, -y
    if paired:
        if x.shape != y.shape:
            raise ValueError(
                f"paired probability of improvement needs equal lengths, got {x.size} and {y.size}"
            )
        return float(np.mean((x < y) + 0.5 * (x == y)))
    diff = x[:, None] - y[None, :]
    return float(np.mean((diff < 0) + 0.5 * (diff == 0)))


def probability_of_improvement_ci(
    x: np.ndarray,
    y: np.ndarray,
    paired: bool = False,
    lower_is_better: bool = True,
    confidence: float = 0.95,
    n_resamples: int = 2000,
    seed: int = _SEED,
) -> tuple[float, float, float]:
    """``(P, low, high)``: :func:`probability_of_improvement` and its percentile bootstrap CI.

    Paired: the trials are resampled in pairs. Unpaired: ``x`` and ``y`` are resampled
    independently (Agarwal et al.'s bootstrap of the Mann-Whitney form)."""
    x = np.asarray(x, dtype=np.float64).ravel()
    y = np.asarray(y, dtype=np.float64).ravel()
    p = probability_of_improvement(x, y, paired, lower_is_better)
    if min(x.size, y.size) < 2:
        return p, float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    alpha = (1.0 - confidence) / 2.0
    ix = rng.integers(0, x.size, size=(n_resamples, x.size))
    iy = ix if paired else rng.integers(0, y.size, size=(n_resamples, y.size))
    sx, sy = x[ix], y[iy]
    if not lower_is_better:
        sx, sy = -sx, -sy
    if paired:
        reps = np.mean((sx < sy) + 0.5 * (sx == sy), axis=1)
    else:
        d = sx[:, :, None] - sy[:, None, :]
        reps = np.mean((d < 0) + 0.5 * (d == 0), axis=(1, 2))
    low, high = np.quantile(reps, [alpha, 1.0 - alpha])
    return p, float(low), float(high)


def run_score_distribution(
    scores: np.ndarray, thresholds: np.ndarray, lower_is_better: bool = True
) -> np.ndarray:
    """The single-task performance profile: for each threshold tau, the share of runs whose
    score is at least as good as tau (``score <= tau`` when lower is better, else
    ``score >= tau``; Agarwal et al. 2021, Sec. 4.2, the run-score distribution).

    ``scores`` has shape ``[run, ...]`` (flattened); returns ``[threshold]``."""
    s = np.asarray(scores, dtype=np.float64).ravel()
    t = np.asarray(thresholds, dtype=np.float64)
    if s.size == 0:
        raise ValueError("run_score_distribution: scores is empty")
    if lower_is_better:
        return (s[:, None] <= t[None, :]).mean(axis=0)
    return (s[:, None] >= t[None, :]).mean(axis=0)


def performance_profile(
    scores: np.ndarray,
    thresholds: np.ndarray,
    lower_is_better: bool = True,
    confidence: float = 0.95,
    n_resamples: int = 2000,
    seed: int = _SEED,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`run_score_distribution` with a percentile bootstrap band:
    ``(profile, low, high)``, each ``[threshold]``.

    ``scores`` has shape ``[unit]`` or ``[unit, run]`` (e.g. ``[trial, experiment]``): the units
    (axis 0) are resampled with replacement and every run of a drawn unit comes along, so runs
    that share a trial's room are not treated as independent."""
    s = np.asarray(scores, dtype=np.float64)
    s = s.reshape(s.shape[0], -1)
    t = np.asarray(thresholds, dtype=np.float64)
    profile = run_score_distribution(s, t, lower_is_better)
    rng = np.random.default_rng(seed)
    alpha = (1.0 - confidence) / 2.0
    # Per unit, the share of its runs at least as good as each threshold; a replicate's
    # profile is the mean over its drawn units (all units have the same number of runs).
    per_unit = np.stack([run_score_distribution(u, t, lower_is_better) for u in s])
    counts = rng.multinomial(s.shape[0], np.full(s.shape[0], 1.0 / s.shape[0]), n_resamples)
    reps = counts @ per_unit / s.shape[0]
    low, high = np.quantile(reps, [alpha, 1.0 - alpha], axis=0)
    return profile, low, high


def iqm_curve(
    curves: np.ndarray,
    confidence: float = 0.95,
    n_resamples: int = 1000,
    seed: int = _SEED,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """IQM learning curve with a percentile bootstrap band (Agarwal et al. 2021, Fig. 9 style).

    ``curves`` has shape ``[run, episode]`` (the book passes trials' curves); returns
    ``(iqm[episode], low[episode], high[episode])``. The runs are resampled once per replicate
    and the same resample is used for every episode (as :func:`bootstrap_band`)."""
    c = np.asarray(curves, dtype=np.float64)
    if c.ndim != 2:
        raise ValueError(f"curves must have shape [run, episode], got {c.shape}")
    if np.isnan(c).any():
        raise ValueError("iqm_curve: curves contain NaN")
    centre = sps.trim_mean(c, IQM_TRIM, axis=0)
    rng = np.random.default_rng(seed)
    alpha = (1.0 - confidence) / 2.0
    idx = rng.integers(0, c.shape[0], size=(n_resamples, c.shape[0]))
    reps = np.empty((n_resamples, c.shape[1]))
    # _IQM_CHUNK resamples at a time: one trim_mean call per chunk (not per resample) with
    # memory at _IQM_CHUNK x [run, episode]; the same bits as one resample at a time
    for r in range(0, n_resamples, _IQM_CHUNK):
        reps[r : r + _IQM_CHUNK] = sps.trim_mean(c[idx[r : r + _IQM_CHUNK]], IQM_TRIM, axis=1)
    low, high = np.quantile(reps, [alpha, 1.0 - alpha], axis=0)
    return centre, low, high


def holm(pvalues) -> np.ndarray:
    """Holm-Bonferroni adjusted p-values (step-down; Holm 1979), in the input order.

    With p_(1) <= ... <= p_(m) sorted, the adjusted value of p_(k) is
    ``min(1, max_{j <= k} (m - j + 1) p_(j))``; rejecting where the adjusted p < alpha controls
    the family-wise error rate at alpha for any dependence between the tests. NaN p-values
    (undefined tests) stay NaN and do not count in m."""
    p = np.asarray(pvalues, dtype=np.float64)
    out = np.full(p.shape, np.nan)
    flat = p.ravel()
    ok = np.flatnonzero(np.isfinite(flat))
    if ok.size == 0:
        return out
    if ((flat[ok] < 0) | (flat[ok] > 1)).any():
        raise ValueError("holm: p-values must lie in [0, 1]")
    m = ok.size
    order = ok[np.argsort(flat[ok], kind="stable")]
    scaled = (m - np.arange(m)) * flat[order]
    adjusted = np.minimum(1.0, np.maximum.accumulate(scaled))
    res = out.ravel()
    res[order] = adjusted
    return res.reshape(p.shape)


def robust_table(results: Results, seed: int = _SEED) -> pd.DataFrame:
    """Per method (index): the IQM over trials of the trial's mean steps with its 95% bootstrap
    CI (``iqm``, ``iqm_low``, ``iqm_high``) beside the mean (``mean``), and the same for the
    steps relative to the trial's shortest path (``iqm_ratio`` ...)."""
    values = trial_statistic(results, "all")
    ratio = values / np.asarray(results.shortest_path, dtype=np.float64)[None, :]
    rows = {}
    for i, m in enumerate(results.methods):
        centre, low, high = iqm_ci(values[i], seed=seed)
        r_centre, r_low, r_high = iqm_ci(ratio[i], seed=seed)
        rows[m] = {
            "mean": float(values[i].mean()),
            "iqm": centre,
            "iqm_low": low,
            "iqm_high": high,
            "iqm_ratio": r_centre,
            "iqm_ratio_low": r_low,
            "iqm_ratio_high": r_high,
        }
    frame = pd.DataFrame.from_dict(rows, orient="index")
    frame.index.name = "method"
    return frame


def improvement_table(results: Results, seed: int = _SEED) -> pd.DataFrame:
    """For every pair (a, b) of methods (METHODS order, both directions of the claim "b beats
    a" read as ``P(b < a)``): the paired share of trials where b needs fewer mean steps than a
    and the Mann-Whitney form, each with a 95% bootstrap CI, and the paired t-test p-value
    beside them (Holm-adjusted over the pairs in ``p_holm``)."""
    values = trial_statistic(results, "all")
    rows = []
    for a, b in _pairs(results.methods):
        x, y = values[results.index(b)], values[results.index(a)]
        pp, pl, ph = probability_of_improvement_ci(x, y, paired=True, seed=seed)
        up, ul, uh = probability_of_improvement_ci(x, y, paired=False, seed=seed)
        rows.append(
            {"better": b, "than": a, "paired": pp, "paired_low": pl, "paired_high": ph,
             "mann_whitney": up, "mw_low": ul, "mw_high": uh, "p": paired_t(x, y)[1]}
        )  # fmt: skip
    frame = pd.DataFrame(rows)
    frame["p_holm"] = holm(frame["p"].to_numpy())
    return frame
