"""Tables of the ablation chapters, with the book's one CI method (a 95 % percentile bootstrap
CI over trials, :func:`skillpaper.analysis.stats.summary_table`, the same as Main results: the same
trials give the same interval on every page)."""

from __future__ import annotations

import pandas as pd

from skillpaper.analysis.stats import summary_table

__all__ = ["beta_table", "beta_shown", "converge_cell", "converge_change"]


def beta_table(sweep) -> pd.DataFrame:
    """Per β of the β sweep (index): mean steps over all and over the last 50 episodes with
    their CIs (``mean``, ``ci_low``, ``ci_high``, ``mean_last50``, ...) and the episodes to
    converge (censored at the number of episodes)."""
    rows = {}
    for v, res in zip(sweep.variants, sweep.results, strict=True):
        s = summary_table(res).loc["proposed"]
        rows[v["beta"]] = {"mean": s.steps_all, "ci_low": s.steps_all_low,
                           "ci_high": s.steps_all_high, "mean_last50": s.steps_last50,
                           "ci_low_last50": s.steps_last50_low,
                           "ci_high_last50": s.steps_last50_high,
                           "episodes_to_converge": s.to_converge,
                           "converged": f"{int(s.converged)} of {int(s.trials)}"}  # fmt: skip
    return pd.DataFrame.from_dict(rows, orient="index").sort_index().rename_axis("beta")


def beta_shown(sweep) -> pd.DataFrame:
    """:func:`beta_table` as text, one row per β."""
    t = beta_table(sweep)

    def ci(col, suffix=""):
        return [f"{m:.1f} ({lo:.1f}–{hi:.1f})" for m, lo, hi in
                t[[col, f"ci_low{suffix}", f"ci_high{suffix}"]].to_numpy()]  # fmt: skip

    return pd.DataFrame({
        "mean steps, all episodes (95 % percentile CI)": ci("mean"),
        "mean steps, last 50 (95 % percentile CI)": ci("mean_last50", "_last50"),
        "episodes to converge": [converge_cell(x) for x in t["episodes_to_converge"]],
        "trials converged": t["converged"].to_numpy(),
    }, index=[f"β = {b:g}" for b in t.index])  # fmt: skip


def converge_cell(value: float) -> str:
    """A mean of the episodes to converge as the table shows it: whole episodes, or the words
    "not computed" for a missing value (never "nan")."""
    return f"{value:.0f}" if value == value else "not computed"


def converge_change(before: float, after: float) -> str:
    """The verb of the β chapter's sentence on the episodes to converge from ``before``
    (β = 0.5) to ``after`` (β = 2), read as whole episodes: "grow", "fall" or "stay the same"."""
    a, b = round(before), round(after)
    return "grow" if b > a else "fall" if b < a else "stay the same"
