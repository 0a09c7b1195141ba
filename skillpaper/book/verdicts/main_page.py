"""The numbers and tables of the Main results chapter, computed from the shared run (the page
only draws and glues them). p-values are text that names the test, the runs and whether they
are adjusted; every CI is a 95 % percentile bootstrap CI over trials
(:data:`skillpaper.book.verdicts.book.CI_METHOD`)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from skillpaper.analysis import stats
from skillpaper.book.presentation import METHOD_LABELS, format_p, format_p_value

__all__ = ["main_numbers", "paired_shown", "summary_shown", "robust_shown", "improvement_shown",
           "exploration_shown", "SHORT"]  # fmt: skip

SHORT = {"q_learning": "q", "options": "o", "proposed": "p"}


def _p(p: float, n: int, test: str = "paired t-test", adjusted: str = "unadjusted") -> str:
    return f"{format_p(p)}, {test} over {n} trials, {adjusted}"


def main_numbers(runs) -> dict:
    """Every number of the chapter's prose that is not a shared fact of the verdict."""
    r = runs.results
    n = r.trials
    out: dict = {"n_runs_experiments": r.experiments}
    lo, hi = int(r.shortest_path.min()), int(r.shortest_path.max())
    out["shortest_range"] = f"{lo} moves in every trial" if lo == hi else f"{lo} to {hi} moves"
    mean_curves = r.trial_curves("steps").mean(axis=1)
    o = r.index("options")
    out["options_peak"] = float(mean_curves[o].max())
    out["options_peak_episode"] = int(mean_curves[o].argmax())
    tests = {w: stats.paired_tests(r, w) for w in stats.STATISTICS}
    for w, table in tests.items():
        for row in table.itertuples():
            pair = f"{w}_{SHORT[row.a]}{SHORT[row.b]}"
            out[f"{pair}_mean_diff"] = float(row.mean_diff)
            out[f"{pair}_t"] = float(row.t)
            out[f"{pair}_df"] = int(row.df)
            out[f"{pair}_p"] = _p(float(row.p), n)
            out[f"{pair}_wilcoxon_p"] = _p(float(row.wilcoxon_p), n, "Wilcoxon signed-rank test")
    out["max_p_all"] = _p(float(tests["all"].p.max()), n)
    summary = stats.summary_table(r)
    for m, row in summary.iterrows():
        out[f"final_steps_{m}"] = float(row["final_steps"])
    robust, improve = stats.robust_table(r), stats.improvement_table(r)
    for m, row in robust.iterrows():
        for col in ("iqm", "iqm_low", "iqm_high", "iqm_ratio"):
            out[f"r_{col}_{m}"] = float(row[col])
    for row in improve.itertuples():
        pair = f"{SHORT[row.better]}{SHORT[row.than]}"
        for col in ("paired", "paired_low", "paired_high", "mann_whitney"):
            out[f"poi_{pair}_{col}"] = float(getattr(row, col))
    out["poi_min_paired"] = float(improve.paired.min())
    out["poi_min_mw"] = float(improve.mann_whitney.min())
    spans = sorted((row.iqm_low, row.iqm_high) for row in robust.itertuples())
    apart = all(h < lo_ for (_, h), (lo_, _) in zip(spans, spans[1:], strict=False))
    out["iqm_overlap"] = "do not overlap" if apart else "overlap for some pairs"
    out["holm_all_below"] = ("leaves every pair below 0.001" if (improve.p_holm < 1e-3).all()
                             else "leaves some pair at or above 0.001")  # fmt: skip
    out["max_p_holm"] = _p(float(improve.p_holm.max()), n, adjusted="Holm-adjusted over the 3")
    run_steps = r.steps.mean(axis=-1)
    for a, b in (("proposed", "options"), ("proposed", "q_learning"), ("options", "q_learning")):
        x, y = run_steps[r.index(a)].ravel(), run_steps[r.index(b)].ravel()
        pair = f"{SHORT[a]}{SHORT[b]}"
        out[f"poi_run_{pair}_paired"] = stats.probability_of_improvement(x, y, paired=True)
        out[f"poi_run_{pair}_mw"] = stats.probability_of_improvement(x, y)
    out["runs_total"] = int(run_steps[0].size)
    early, late, _ = stats.intrinsic_windows(r)
    out["rint_rise_rp"] = float(100 * (np.nanmean(late) - np.nanmean(early)) / r.config.r_p)
    out["r_p"] = f"{r.config.r_p:g}"
    execs = r.trial_curves("executions")[r.index("proposed")].mean(axis=0)
    out["exec_first"], out["exec_last"] = float(execs[0]), float(execs[-1])
    from skillpaper.engine.protocol import prepare_trial

    moves = np.concatenate([sk.actions for t in range(n) for sk in
                            prepare_trial(r.config, r.seed, t).skills])  # fmt: skip
    out["skill_up_right"] = float(np.isin(moves, [0, 1]).mean())  # UP=0, RIGHT=1
    other = runs.variant("intrinsic", skill_source="other_goal")
    out["other_last50"] = float(other.trial_curves("steps")[0][:, -50:].mean())
    out.update(_exploration_numbers(runs))
    return out


def _exploration_numbers(runs) -> dict:
    from skillpaper.analysis.exploration import (
        DIAGONAL_BAND,
        free_cells,
        start_distances,
        trial_rooms,
    )

    r, explore = runs.results, runs.explore
    rooms = trial_rooms(r.config, r.trials, seed=r.seed)
    out = {
        "band_k": DIAGONAL_BAND,
        "x_walled": int(sum((free_cells(x) & (start_distances(x) < 0)).sum() for x in rooms)),
    }
    per = explore.groupby("method", observed=True).mean(numeric_only=True)
    for m, row in per.iterrows():
        for col in ("cells", "pairs", "pairs_any", "half_cells", "band_share", "band_cells"):
            out[f"x_{col}_{m}"] = float(100 * row[col])
        out[f"x_start_r2_{m}"] = float(row["start_r2"])
    wide = {
        c: explore.pivot(index="trial", columns="method", values=c) for c in explore.columns[2:]
    }
    out["x_trials_half_cells"] = int(
        (wide["half_cells"]["proposed"] < wide["half_cells"]["q_learning"]).sum()
    )
    out["x_trials_start_r2"] = int(
        (wide["start_r2"]["proposed"] < wide["start_r2"]["q_learning"]).sum()
    )
    out["x_trials_band_share"] = int(
        (wide["band_share"]["proposed"] > wide["band_share"]["q_learning"]).sum()
    )
    out["x_trials_pairs"] = int((wide["pairs"]["proposed"] < wide["pairs"]["options"]).sum())
    return out


_PAIRED = {"mean_diff": "a − b (steps)", "ci": "95 % percentile CI of a − b", "t": "t",
           "df": "df", "p": "p (paired t, unadjusted)", "dz": "paired effect size d",
           "wilcoxon_p": "p (Wilcoxon, unadjusted)"}  # fmt: skip


def paired_shown(results, which: str) -> pd.DataFrame:
    """The paired tests over trials of statistic ``which``, one row per pair, as text."""
    t = stats.paired_tests(results, which)
    out = pd.DataFrame({
        _PAIRED["mean_diff"]: t.mean_diff.map("{:.1f}".format),
        _PAIRED["ci"]: [f"{a:.1f}–{b:.1f}" for a, b in zip(t.ci_low, t.ci_high, strict=True)],
        _PAIRED["t"]: t.t.map("{:.1f}".format), _PAIRED["df"]: t.df.astype(int).astype(str),
        _PAIRED["p"]: t.p.map(format_p_value), _PAIRED["dz"]: t.dz.map("{:.2f}".format),
        _PAIRED["wilcoxon_p"]: t.wilcoxon_p.map(format_p_value),
    })  # fmt: skip
    out.index = [f"{METHOD_LABELS[a]} − {METHOD_LABELS[b]}" for a, b in zip(t.a, t.b, strict=True)]
    return out


def summary_shown(results) -> pd.DataFrame:
    """Per method: each statistic's mean over trials with its 95 % percentile CI over trials."""
    s = stats.summary_table(results)

    def ci(col, d=1):
        return [f"{r[col]:.{d}f} ({r[col + '_low']:.{d}f}–{r[col + '_high']:.{d}f})"
                for _, r in s.iterrows()]  # fmt: skip

    return pd.DataFrame({
        "mean steps, all episodes (95 % CI)": ci("steps_all"),
        "mean steps, last 50 (95 % CI)": ci("steps_last50"),
        "episodes to converge (95 % CI)": ci("to_converge", 0),
        "trials converged": [f"{r.converged} of {r.trials}" for r in s.itertuples()],
        "collisions per episode": s["collisions"].map("{:.2f}".format).to_numpy(),
        "steps, final episode": s["final_steps"].map("{:.1f}".format).to_numpy(),
    }, index=[METHOD_LABELS.get(m, m) for m in s.index])  # fmt: skip


def robust_shown(results) -> pd.DataFrame:
    """Per method: the IQM over trials of the mean steps and of the steps over the shortest
    path, with 95 % percentile CIs over trials."""
    r = stats.robust_table(results)
    return pd.DataFrame({
        "mean steps": r["mean"].map("{:.1f}".format),
        "IQM steps (95 % CI)": [f"{a:.1f} ({b:.1f}–{c:.1f})" for a, b, c in
                                zip(r.iqm, r.iqm_low, r.iqm_high, strict=True)],
        "IQM ÷ shortest (95 % CI)": [f"{a:.2f} ({b:.2f}–{c:.2f})" for a, b, c in
                                     zip(r.iqm_ratio, r.iqm_ratio_low, r.iqm_ratio_high,
                                         strict=True)],
    }).set_axis([METHOD_LABELS.get(m, m) for m in r.index])  # fmt: skip


def improvement_shown(results) -> pd.DataFrame:
    """Per pair: the probability of improvement, paired and Mann–Whitney, with 95 % percentile
    CIs over trials, and the t-test's p unadjusted and Holm-adjusted over the 3 pairs."""
    t = stats.improvement_table(results)
    return pd.DataFrame({
        "P(A < B), paired (95 % CI)": [f"{a:.3f} ({b:.3f}–{c:.3f})" for a, b, c in
                                       zip(t.paired, t.paired_low, t.paired_high, strict=True)],
        "P(A < B), Mann–Whitney (95 % CI)": [f"{a:.3f} ({b:.3f}–{c:.3f})" for a, b, c in
                                             zip(t.mann_whitney, t.mw_low, t.mw_high, strict=True)],
        "p (paired t, unadjusted)": t.p.map(format_p_value),
        "p (paired t, Holm over 3)": t.p_holm.map(format_p_value),
    }).set_axis([f"A = {METHOD_LABELS[a]}, B = {METHOD_LABELS[b]}"
                 for a, b in zip(t.better, t.than, strict=True)])  # fmt: skip


_EXPLORE = {"cells": "cells", "pairs": "pairs", "cells_any": "cells, any experiment",
            "pairs_any": "pairs, any experiment", "half_cells": "half of actions in",
            "start_r2": "distance from start R²", "band_share": "in diagonal band",
            "band_cells": "band's share of cells"}  # fmt: skip


def exploration_shown(runs) -> pd.DataFrame:
    """Per method: the mean over trials of the exploration measures, as text."""
    per = runs.explore.groupby("method", observed=True).mean(numeric_only=True)
    per = per.drop(columns="trial", errors="ignore").rename(columns=_EXPLORE)
    out = pd.DataFrame(index=[METHOD_LABELS[m] for m in per.index])
    for col in per.columns:
        fmt = "{:.2f}" if col == "distance from start R²" else "{:.1%}"
        out[col] = [fmt.format(x) for x in per[col]]
    return out


def main_figures(runs) -> dict:
    """The chapter's figures: Figs. 9-11, the paired statistic per trial, the run-score
    distributions (and their layout, ``fig_robust_layout``) and the visit maps of trial 0."""
    from skillpaper.analysis.exploration import DIAGONAL_BAND, trial_rooms
    from skillpaper.book.curves import figure_9, figure_10, figure_11
    from skillpaper.book.figures import plot_paired_trials, plot_visit_maps
    from skillpaper.book.verdict_figures import figure_robust

    r = runs.results
    fig_robust, layout = figure_robust(r)
    visits = plot_visit_maps(
        trial_rooms(r.config, 1, seed=r.seed)[0], r.visits[:, 0] / r.experiments,
        [METHOD_LABELS[m] for m in r.methods], band=DIAGONAL_BAND,
        title="Actions taken in each cell of trial 0 (mean of its experiments)",
        colorbar_label="actions taken in the cell per experiment",
    )  # fmt: skip
    return {"fig9": figure_9(r, trial=0), "fig10": figure_10(r), "fig11": figure_11(r),
            "fig_robust": fig_robust, "fig_robust_layout": layout, "fig_visits": visits,
            "fig_paired": plot_paired_trials(stats.trial_statistic(r, "all"), r.methods)}  # fmt: skip
