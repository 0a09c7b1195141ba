"""The numbers, figures and tables of the β ablation chapter (the page only glues them)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from skillpaper.book.figures import COLUMN_WIDTH, METHOD_COLORS, VARIANT_COLORS
from skillpaper.book.presentation import count_noun
from skillpaper.book.sweep_grids import BETA_GRID

from .ablation_page import beta_shown, beta_table, converge_change

__all__ = ["beta_page"]

#: β = 0 is Q-learning and β = 0.5 the paper's proposed method: they keep the learners'
#: colours; the other values get the variants' palette.
BETA_COLORS = {0.0: METHOD_COLORS["q_learning"], 0.5: METHOD_COLORS["proposed"],
               **dict(zip([-0.5, 0.1, 0.25, 1.0, 2.0, 4.0], VARIANT_COLORS, strict=False))}  # fmt: skip


def _curves_figure(runs, curves, base):
    episodes = np.arange(curves.shape[1])
    panels = [([-0.5, 0.0, 0.1, 0.25, 0.5], (0, 310), "β from −0.5 to 0.5"),
              ([0.5, 1.0, 2.0, 4.0], (20, 80), "β from 0.5 to 4 (zoom)")]  # fmt: skip
    fig = Figure(figsize=(COLUMN_WIDTH, 8.4), layout="constrained")
    for ax, (betas, ylim, title) in zip(fig.subplots(2, 1), panels, strict=True):
        for beta in betas:
            label = {0.0: "β = 0 (Q-learning)", 0.5: "β = 0.5 (paper)"}.get(beta, f"β = {beta:g}")
            ax.plot(episodes, curves[runs.index(beta=beta)], color=BETA_COLORS[beta],
                    lw=2.0 if beta in (0.0, 0.5) else 1.3, label=label)  # fmt: skip
        ax.axhline(base.shortest_path.mean(), color="k", ls=":", lw=1, label="shortest path (mean)")
        ax.set(xlabel="episode", ylabel="steps per episode", ylim=ylim, title=title)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncols=3)
    fig.suptitle("Proposed method for each bias intensity β (mean over trials)")
    return fig


def _ci_figure(table, betas):
    pos = np.arange(len(betas))
    fig = Figure(figsize=(COLUMN_WIDTH, 6.4), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    for ax, (col, lo, hi, name) in zip(axes, [
        ("mean", "ci_low", "ci_high", "all episodes"),
        ("mean_last50", "ci_low_last50", "ci_high_last50", "last 50 episodes"),
    ], strict=True):  # fmt: skip
        y = table[col].to_numpy()
        err = np.vstack([y - table[lo].to_numpy(), table[hi].to_numpy() - y])
        ax.errorbar(pos, y, yerr=err, fmt="o-", color=METHOD_COLORS["proposed"], capsize=3,
                    label="proposed, 95 % percentile CI")  # fmt: skip
        ax.scatter([pos[betas.index(0.5)]], [y[betas.index(0.5)]], s=120, facecolors="none",
                   edgecolors="k", label="paper's β = 0.5")  # fmt: skip
        ax.set(xlabel="β (one mark per value tried)", ylabel="mean steps per episode",
               title=f"Mean steps, {name}")  # fmt: skip
        ax.set_xticks(pos, [f"{b:g}" for b in betas])
        ax.legend()
    fig.suptitle("Mean steps against bias intensity β")
    return fig


def _visits_figure(frac):
    styles = {"q_learning": ("Q-learning (β = 0)", METHOD_COLORS["q_learning"]),
              "options": ("options", METHOD_COLORS["options"]),
              "proposed": ("proposed, β = 0.5", METHOD_COLORS["proposed"]),
              "proposed, β = 2": ("proposed, β = 2", BETA_COLORS[2.0])}  # fmt: skip
    fig = Figure(figsize=(COLUMN_WIDTH, 4.2), layout="constrained")
    ax = fig.subplots()
    for col, (label, color) in styles.items():
        ax.plot(frac.index, frac[col], "o-", color=color, label=label)
    ax.set(xscale="log", xlabel="episodes played", ylim=(0, 1.02),
           ylabel="fraction of state-action pairs tried",
           title="How much of the state-action space has been tried")  # fmt: skip
    ax.legend()
    return fig


def beta_page(book_runs):
    """``(numbers, figures, tables)`` of the β chapter from the β sweep and the shared run of
    ``book_runs`` (:class:`skillpaper.book.verdicts.runs.BookRuns`), with the tried pairs of
    :func:`skillpaper.analysis.exploration.visited_fraction` (read off the runs' own visit
    tables)."""
    from skillpaper.analysis.exploration import visited_fraction

    base, runs, scale = book_runs.results, book_runs.sweep("beta"), book_runs.scale
    betas = [v["beta"] for v in BETA_GRID]
    beta0 = runs.results[runs.index(beta=0.0)]
    for name in ("steps", "returns", "collisions"):  # β = 0 is Q-learning bit for bit
        if not np.array_equal(base.metric(name)[base.index("q_learning")], beta0.metric(name)[0]):
            raise RuntimeError(f"β = 0 is not Q-learning: the {name} differ")
    out = {"beta_n_variants": len(runs), "beta0_cells": int(beta0.steps[0].size)}
    curves = runs.curves("steps", "proposed").mean(axis=1)  # [variant, episode]
    table = beta_table(runs)
    out["best_beta"] = f"{table['mean'].idxmin():g}"
    out["best_beta_last"] = f"{table['mean_last50'].idxmin():g}"
    for key, beta, col in (("steps_b05", 0.5, "mean"), ("steps_b0", 0.0, "mean"),
                           ("steps_bneg", -0.5, "mean"), ("steps_b4", 4.0, "mean"),
                           ("last_b025", 0.25, "mean_last50"), ("last_b05", 0.5, "mean_last50"),
                           ("last_b4", 4.0, "mean_last50"), ("last_b0", 0.0, "mean_last50"),
                           ("conv_b05", 0.5, "episodes_to_converge"),
                           ("conv_b2", 2.0, "episodes_to_converge")):  # fmt: skip
        out[key] = float(table.loc[beta, col])
    out["conv_change"] = converge_change(out["conv_b05"], out["conv_b2"])
    out["conv_n_b05"] = str(table.loc[0.5, "converged"])
    out["conv_n_b2"] = str(table.loc[2.0, "converged"])
    early = curves[:, :25].mean(axis=1)  # mean steps over the first 25 episodes, [variant]
    out["early_b05"] = float(early[runs.index(beta=0.5)])
    out["early_b2"] = float(early[runs.index(beta=2.0)])
    checkpoints = [e for e in (1, 10, 30, 100, scale.episodes) if e <= base.episodes]
    visits = visited_fraction(base, checkpoints)
    visits_beta = visited_fraction(runs.results[runs.index(beta=2.0)], checkpoints)
    frac = visits.groupby(["method", "episodes"], observed=True)["pairs"].mean().unstack(0)
    frac["proposed, β = 2"] = visits_beta.groupby("episodes")["pairs"].mean()
    cells = visits.groupby(["method", "episodes"], observed=True)["cells"].mean().unstack(0)
    last_e = frac.index.max()
    for key, col in (("pairs_q", "q_learning"), ("pairs_o", "options"), ("pairs_p", "proposed"),
                     ("pairs_p2", "proposed, β = 2")):  # fmt: skip
        out[key] = float(100 * frac.loc[last_e, col])
    out["cells_q"] = float(100 * cells.loc[last_e, "q_learning"])
    out["cells_p"] = float(100 * cells.loc[last_e, "proposed"])
    visits_shown = frac.rename(columns={"q_learning": "Q-learning", "options": "options",
                                        "proposed": "proposed, β = 0.5"})  # fmt: skip
    visits_shown = visits_shown.map("{:.1%}".format)
    visits_shown.index = [f"after {count_noun(e, 'episode')}" for e in visits_shown.index]
    visits_shown.columns.name = None
    figures = {"fig_beta_curves": _curves_figure(runs, curves, base),
               "fig_beta_ci": _ci_figure(table, betas), "fig_beta_visits": _visits_figure(frac)}  # fmt: skip
    return out, figures, {"beta": beta_shown(runs), "visits": visits_shown}
