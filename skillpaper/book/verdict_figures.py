"""Figures of the one-screen verdict and of the stress-test chapter, drawn from the tables of
:mod:`skillpaper.book.verdicts.stress_tables` and the named runs of
:class:`skillpaper.book.verdicts.runs.BookRuns` (panels stacked, for the column at 1280 and 390 px).

Each function returns ``(figure, layout)``: ``layout`` says in words where the panels are
(``"one panel"``, ``"three panels, top to bottom: ..."``), so that a caption that names a
panel is written with the layout it describes.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from .figures import COLUMN_WIDTH, METHOD_COLORS

__all__ = ["COLORS", "figure_verdict", "figure_macro", "figure_goal", "figure_size",
           "figure_form"]  # fmt: skip

#: Width in inches of the one-screen verdict's figure: 10-pt text (to keep the verdict within
#: one screen) stays >= 8 px when the figure is shrunk to a 390-px phone's column (366 px).
VERDICT_WIDTH = 4.8

COLORS = {**METHOD_COLORS, "macro_actions": "#7b3294", "options_noint": "#a6611a"}


def figure_verdict(goal_table):
    """The proposed method's mean steps over Q-learning's for each goal placement of
    :func:`~skillpaper.book.verdicts.stress_tables.goal_table`, ordered by the angle between the
    skills' direction and the goal's (a log axis; left of 1 the proposed method is faster)."""
    from .verdicts.stress_tables import LABELS

    t = goal_table.sort_values("angle (°)")
    ratio = t[LABELS["proposed"]] / t[LABELS["q_learning"]]
    names = [n.replace("paper: ", "").replace(" per trial", "").replace("swapped: ", "")
             .replace("start (15,15), goal (1,1)", "start ↔ goal") for n in t.index]  # fmt: skip
    from matplotlib.ticker import NullFormatter

    # narrower than the column, at 10 pt: on a 390-px phone the figure fills the column at
    # about 1 px per pt (text >= 8 px), at 1280 px it is shown at its natural size
    fig = Figure(figsize=(VERDICT_WIDTH, 2.2), layout="constrained")
    ax = fig.subplots()
    y = np.arange(len(t))[::-1]
    colours = [METHOD_COLORS["proposed"] if r < 1 else "#b3261e" for r in ratio]
    ax.barh(y, ratio - 1, left=1, color=colours, height=0.7)  # from 1: faster left, slower right
    ax.set_xscale("log")
    ticks = [0.25, 0.5, 1, 2, 4]
    ax.set_xticks(ticks, [f"{x:g}" for x in ticks], fontsize=10)
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlim(min(0.2, ratio.min() / 1.3), max(5, ratio.max() * 1.3))
    ax.axvline(1.0, color="0.2", lw=1)
    ax.set_yticks(y, [f"{n} ({a:.0f}°)" for n, a in zip(names, t["angle (°)"], strict=True)],
                  fontsize=10)  # fmt: skip
    ax.set_xlabel("proposed ÷ Q-learning, mean steps (< 1: proposed faster)", fontsize=10)
    return fig, "one panel"


def figure_macro(runs):
    """Mean steps per episode over the trials of the learners of
    :data:`~skillpaper.book.verdicts.stress_tables.RIVALS` (log axis)."""
    from .verdicts.stress_tables import LABELS, RIVALS

    fig = Figure(figsize=(COLUMN_WIDTH, 3.6), layout="constrained")
    ax = fig.subplots()
    for key, (name, m) in RIVALS.items():
        res = runs.run(name)
        curve = res.trial_curves("steps")[res.index(m)].mean(axis=0)
        ax.plot(np.arange(res.episodes), curve, color=COLORS[key], lw=1.2, label=LABELS[key],
                ls="--" if key == "options_noint" else "-")  # fmt: skip
    ax.set(xlabel="episode", ylabel="steps (mean over trials)", yscale="log")
    ax.legend(ncol=2, loc="upper right")
    return fig, "one panel"


def figure_goal(goal_table, goal_trials):
    """The proposed method's mean steps over Q-learning's against the angle between the
    skills' direction and the goal's: each fixed placement (mean over trials) and every trial
    with a random goal."""
    from .verdicts.stress_tables import LABELS

    fig = Figure(figsize=(COLUMN_WIDTH, 3.8), layout="constrained")
    ax = fig.subplots()
    rnd = goal_trials[goal_trials.placement == "random free cell per trial"]
    ax.scatter(rnd["angle"], rnd["proposed"] / rnd["q_learning"], s=16, color="0.55",
               label="random goal, one trial")  # fmt: skip
    fixed = goal_table[~goal_table.index.str.startswith("random")]
    ratio = fixed[LABELS["proposed"]] / fixed[LABELS["q_learning"]]
    ax.scatter(fixed["angle (°)"], ratio, s=50, color=COLORS["proposed"], edgecolor="k",
               zorder=3, label="fixed goal, mean over trials")  # fmt: skip
    ax.axhline(1.0, color="0.3", ls=":", lw=1)
    ax.set(xlabel="angle between the skills and the goal (°)",
           ylabel="proposed ÷ Q-learning", yscale="log", xlim=(-5, 190))  # fmt: skip
    ax.legend(loc="upper left")
    return fig, "one panel"


def figure_size(runs, sides):
    """Mean steps per episode over the mean shortest path in each room side of ``sides``, one
    panel per side, stacked."""
    from skillpaper.analysis.stress import LEARNERS4

    from .verdicts.stress_tables import LABELS

    fig = Figure(figsize=(COLUMN_WIDTH, 2.3 * len(sides)), layout="constrained")
    axes = fig.subplots(len(sides), 1)
    for ax, n in zip(axes, sides, strict=True):
        for m in LEARNERS4:
            res, name = runs.learner(f"size:{n}", m)
            c = res.trial_curves("steps")[res.index(name)].mean(axis=0) / res.shortest_path.mean()
            ax.plot(np.arange(c.size), c, color=COLORS[m], lw=1.1, label=LABELS[m])
        ax.axhline(1.0, color="0.3", ls=":", lw=1)
        ax.set(title=f"{n} × {n}", ylabel="steps ÷ shortest", yscale="log")
    axes[-1].set_xlabel("episode")
    axes[0].legend(ncol=2, loc="upper right")
    layout = f"{len(sides)} panels, top to bottom: " + ", ".join(f"{n} × {n}" for n in sides)
    return fig, layout


def figure_form(runs):
    """The proposed method's mean intrinsic reward per skill execution with eq. (1) as
    printed (solid) and squared (dashed)."""
    base = runs.run("base")
    fig = Figure(figsize=(COLUMN_WIDTH, 3.2), layout="constrained")
    ax = fig.subplots()
    for name, ls, label in (("base", "-", "eq. (1) as printed"), ("squared", "--", "squared")):
        res = runs.run(name)
        c = np.nanmean(res.trial_curves("intrinsic")[res.index("proposed")], axis=0)
        ax.plot(np.arange(c.size), c, color=COLORS["proposed"], ls=ls, lw=1.2, label=label)
    r_p = base.config.r_p
    ax.axhline(r_p, color="0.3", ls=":", lw=1, label="peak r_p")
    ax.set(xlabel="episode", ylabel="r_int per skill execution", ylim=(0, r_p * 1.05))
    ax.legend(loc="lower right")
    return fig, "one panel"


def figure_robust(results):
    """Run-score distributions (performance profiles, Agarwal et al. 2021) of the three
    methods over all runs with 95 % bootstrap bands over trials (top) and the IQM over trials
    of the steps per episode with 95 % bootstrap bands (bottom)."""
    from matplotlib.ticker import NullFormatter

    from skillpaper.analysis import stats

    from .presentation import METHOD_LABELS

    scores = results.steps.mean(axis=-1) / results.shortest_path[None, :, None]
    taus = np.linspace(1.0, float(np.ceil(scores.max())), 200)
    curves = results.trial_curves("steps")
    fig = Figure(figsize=(COLUMN_WIDTH, 6.4), layout="constrained")
    ax_p, ax_c = fig.subplots(2, 1)
    episodes = np.arange(results.episodes)
    for i, m in enumerate(results.methods):
        color = METHOD_COLORS[m]
        prof, low, high = stats.performance_profile(scores[i], taus)
        ax_p.fill_between(taus, low, high, color=color, alpha=0.25, lw=0)
        ax_p.plot(taus, prof, color=color, label=METHOD_LABELS[m])
        centre, low, high = stats.iqm_curve(curves[i])
        ax_c.fill_between(episodes, low, high, color=color, alpha=0.25, lw=0)
        ax_c.plot(episodes, centre, color=color, lw=1.0, label=METHOD_LABELS[m])
    ax_p.set(xlabel="mean steps ÷ shortest path (τ)", ylabel="share of runs ≤ τ",
             xscale="log", ylim=(0, 1.02), title="Run-score distributions")  # fmt: skip
    ax_c.set(xlabel="episode", ylabel="steps (IQM over trials)", yscale="log",
             title="IQM learning curves")  # fmt: skip
    ax_p.xaxis.set_minor_formatter(NullFormatter())
    ax_p.set_xticks(ticks := [1, 1.5, 2, 3, 4, 6], [f"{t:g}" for t in ticks])
    ax_c.yaxis.set_minor_formatter(NullFormatter())
    ax_c.set_yticks(ticks := [30, 50, 100, 200, 300], [f"{t:g}" for t in ticks])
    ax_p.legend(loc="lower right")
    return fig, "two panels, top: run-score distributions; bottom: IQM learning curves"
