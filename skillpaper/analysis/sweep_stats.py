"""The statistics of a sweep (:func:`skillpaper.runs.sweep.sweep`): per-variant means with
bootstrap intervals, each variant against a reference, and the paper's ordering in every
variant (Sec. IV-B), all on the per-trial statistics of the sweep's ``frame`` (the trial is
the paired unit, SPEC §8)."""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
import pandas as pd

from skillpaper.runs.sweep import SweepResult

from .stats import bootstrap_ci, holm, paired_t

__all__ = ["summary", "versus", "ordering"]


def summary(
    sweep: SweepResult,
    statistic: str = "mean_steps",
    confidence: float = 0.95,
    n_resamples: int = 9999,
    seed: int = 0,
):
    """Mean of the per-trial ``statistic`` for every (variant, method), with the book's one
    confidence interval over trials: the percentile bootstrap of
    :func:`skillpaper.analysis.stats.bootstrap_ci` (SPEC §8). One trial gives its value as
    both bounds; no finite trial gives NaN.

    Returns a DataFrame with columns variant, label, fields..., method, n, mean,
    ci_low, ci_high."""
    rows = []
    keys = ["variant", "label", *sweep.fields, "method"]
    for key, group in sweep.frame.groupby(keys, sort=False, observed=True, dropna=False):
        data = group[statistic].to_numpy(dtype=np.float64)
        data = data[np.isfinite(data)]
        mean = float(data.mean()) if len(data) else np.nan
        if len(data) >= 2:
            lo, hi = bootstrap_ci(data, confidence=confidence, n_resamples=n_resamples, seed=seed)
        else:
            lo = hi = mean
        rows.append((*key, len(data), mean, lo, hi))
    return pd.DataFrame(rows, columns=[*keys, "n", "mean", "ci_low", "ci_high"])


def versus(
    sweep: SweepResult,
    reference: int = 0,
    method: str = "proposed",
    statistic: str = "mean_steps",
):
    """Each variant's ``method`` against variant ``reference``'s, trial by trial.

    The trials of two variants share their seeds (SPEC §8 common random numbers), so the
    comparison is paired: mean of the per-trial ``statistic``, its mean difference from
    the reference and the two-sided p of the paired t-test
    (:func:`skillpaper.analysis.stats.paired_t`, as in :func:`ordering`).
    Returns a DataFrame with one row per variant: variant, label, fields..., mean,
    diff, p, and p_holm: the p-values Holm-adjusted over the variants other than the
    reference (:func:`skillpaper.analysis.stats.holm`; NaN for the reference), so that a grid of
    comparisons is not read as that many separate findings."""
    ref = _trial_values(sweep, reference, method, statistic)
    rows = []
    for i, label in enumerate(sweep.labels):
        x = _trial_values(sweep, i, method, statistic)
        row = {"variant": i, "label": label}
        row.update({f: getattr(sweep.results[i].config, f) for f in sweep.fields})
        row.update(mean=float(x.mean()), diff=float((x - ref).mean()), p=paired_t(x, ref)[1])
        rows.append(row)
    frame = pd.DataFrame(rows)
    others = frame["variant"] != reference
    frame["p_holm"] = np.nan
    frame.loc[others, "p_holm"] = holm(frame.loc[others, "p"].to_numpy())
    return frame


def _trial_values(sweep: SweepResult, variant: int, method: str, statistic: str) -> np.ndarray:
    f = sweep.frame
    sub = f[(f["variant"] == variant) & (f["method"] == method)].sort_values("trial")
    if sub.empty:
        raise ValueError(f"variant {sweep.labels[variant]!r} has no runs of {method!r}")
    return sub[statistic].to_numpy(dtype=np.float64)


def ordering(
    sweep: SweepResult,
    statistic: str = "mean_steps",
    order: Sequence[str] = ("proposed", "options", "q_learning"),
    alpha: float = 0.001,
):
    """Does the paper's ordering hold in every variant? (Sec. IV-B: proposed < options
    < Q-learning in steps, paired t-test between every two methods, p < 0.001.)

    The paired unit is the trial (SPEC §8 [choice]); the test is
    :func:`skillpaper.analysis.stats.paired_t` (``scipy.stats.ttest_rel``, two-sided, the test of
    :func:`skillpaper.analysis.stats.paired_tests`) on the per-trial ``statistic``. Returns a
    DataFrame with one row per variant: the mean of each method, the p-value of every
    pair (``p_<a>_<b>``), ``ordered`` (the means are in ``order``) and ``holds``
    (ordered and every p < ``alpha``); ``p_holm_<a>_<b>`` and ``holds_holm`` are the same
    with every p-value Holm-adjusted over the whole table (every pair of every variant,
    :func:`skillpaper.analysis.stats.holm`)."""
    pairs = list(itertools.combinations(order, 2))
    rows = []
    for i, label in enumerate(sweep.labels):
        sub = sweep.frame[sweep.frame["variant"] == i]
        wide = sub.pivot(index="trial", columns="method", values=statistic)
        missing = [m for m in order if m not in wide.columns]
        if missing:
            raise ValueError(f"variant {label!r} has no runs of {missing}")
        row = {"variant": i, "label": label}
        row.update({f: getattr(sweep.results[i].config, f) for f in sweep.fields})
        row.update({m: float(wide[m].mean()) for m in order})
        ps = []
        for a, b in pairs:
            p = paired_t(wide[a].to_numpy(), wide[b].to_numpy())[1]
            row[f"p_{a}_{b}"] = p
            ps.append(p)
        row["ordered"] = all(row[a] < row[b] for a, b in itertools.pairwise(order))
        row["holds"] = bool(row["ordered"] and all(p < alpha for p in ps))
        rows.append(row)
    frame = pd.DataFrame(rows)
    pcols = [f"p_{a}_{b}" for a, b in pairs]
    adjusted = holm(frame[pcols].to_numpy(dtype=np.float64))
    holm_cols = [f"p_holm_{a}_{b}" for a, b in pairs]
    for k, col in enumerate(holm_cols):
        frame[col] = adjusted[:, k]
    frame["holds_holm"] = frame["ordered"] & (frame[holm_cols] < alpha).all(axis=1)
    return frame
