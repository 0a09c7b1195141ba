"""Figures of the chapter "The options framework on its home ground": value iteration in the
rooms example drawn as in the value-iteration figures of Sutton, Precup & Singh (1999) (a disk
per cell whose area is the value, a full cell = 1), SMDP Q-learning curves as in their
learning-curve figure, and the paper's methods in four rooms (at most four curves a panel)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Rectangle
from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter

from skillpaper.analysis.rooms_example import OPTION_SETS, smoothed_curve

from .figures import COLUMN_WIDTH, add_patches

__all__ = ["value_panels", "learning_panels", "four_rooms_curves", "SET_COLORS"]

SET_COLORS = {"A": "#1b9e77", "H": "#d95f02", "A∪H": "#7570b3"}


def _panel(ax, V, run, title):
    w = run.width
    walls, disks = [], []
    for s in range(w * w):
        x, y = s % w, s // w
        if not run.free[s]:
            walls.append(Rectangle((x - 0.5, y - 0.5), 1, 1))
            continue
        v = float(V[s])
        if v > 0:
            disks.append(Circle((x, y), 0.5 * np.sqrt(min(v, 1.0))))
    add_patches(ax, walls, color="0.35", lw=0)
    add_patches(ax, disks, color="#2b5797", lw=0)
    gx, gy = run.goal
    ax.add_patch(Rectangle((gx - 0.5, gy - 0.5), 1, 1, fill=False, ec="#d7301f", lw=1.4))
    ax.set(xlim=(-0.5, w - 0.5), ylim=(-0.5, w - 0.5), aspect="equal", xticks=[], yticks=[])
    ax.set_title(title)


def value_panels(rows, title: str | None = None) -> Figure:
    """One row of panels per ``(label, run, iterations)``: V_k of ``run`` (a
    :class:`~skillpaper.analysis.rooms_example.PlanningRun`) at each iteration k, a disk per cell of
    area proportional to the value (a disk filling its cell is 1), the goal outlined."""
    ncol = max(len(its) for _, _, its in rows)
    side = COLUMN_WIDTH / ncol  # drawn for the column: the book's text sizes at any width
    fig = Figure(figsize=(COLUMN_WIDTH, (side + 0.45) * len(rows) + 0.5), layout="constrained")
    axes = np.atleast_2d(fig.subplots(len(rows), ncol, squeeze=False))
    for r, (label, run, its) in enumerate(rows):
        for c in range(ncol):
            ax = axes[r, c]
            if c >= len(its):
                ax.set_axis_off()
                continue
            _panel(ax, run.V[its[c]], run, f"k = {its[c]}")
            if c == 0:
                ax.set_ylabel(label)
    if title:
        fig.suptitle(title)
    return fig


def learning_panels(curves, title: str | None = None) -> Figure:
    """Steps per episode (mean over runs; the first 100 episodes one by one, then groups of
    10) on log-log axes, one panel per goal, one line per option set."""
    fig = Figure(figsize=(COLUMN_WIDTH, 5.2), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    for ax, goal in zip(axes, ("G1", "G2"), strict=True):
        for o in OPTION_SETS:
            x, y = smoothed_curve(curves[o, goal])
            ax.plot(x, y, color=SET_COLORS[o], lw=1.1, label=o)
        ax.set(xscale="log", yscale="log", title=f"goal {goal}")
        ax.grid(True, which="major", lw=0.3, alpha=0.5)
    for ax in axes:
        ax.set_ylabel("steps per episode")
    axes[0].legend()
    axes[-1].set_xlabel("episode")
    if title:
        fig.suptitle(title)
    return fig


_LEARNER_STYLE = {
    ("q_learning", None): ("Q-learning", "#4d4d4d", "-"),
    ("options", None): ("options (hallway)", "#d95f02", "-"),
    ("macro_actions", "down_right"): ("macro-actions ↘", "#7b3294", "-"),
    ("macro_actions", "up_right"): ("macro-actions ↗ (paper's skills)", "#7b3294", "-"),
    ("proposed", "down_right"): ("proposed ↘", "#1b7837", "-"),
    ("proposed", "up_right"): ("proposed ↗ (paper's skills)", "#1b7837", "-"),
}


def four_rooms_curves(study, skills: str = "down_right") -> Figure:
    """Mean steps per episode over trials and experiments, one panel per (goal, moves) case
    of :func:`~skillpaper.analysis.rooms_example.four_rooms_study`, four lines a panel: Q-learning, the
    hallway options, and the macro-actions and the proposed method with the skill set
    ``skills`` (``"down_right"``, ↘: skills for the task's direction; ``"up_right"``, ↗: the
    paper's skills)."""
    from skillpaper.analysis.rooms_example import FOUR_ROOMS_CASES, SKILL_SETS, moves_label

    if skills not in SKILL_SETS:
        raise ValueError(f"skills={skills!r} is not one of {tuple(SKILL_SETS)}")
    learners = [k for k in _LEARNER_STYLE if k[1] in (None, skills)]
    fig = Figure(figsize=(COLUMN_WIDTH, 6.0), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True, sharey=True)
    for ax, (g, p) in zip(axes.ravel(), FOUR_ROOMS_CASES, strict=True):
        for m, k in learners:
            label, color, ls = _LEARNER_STYLE[m, k]
            ax.plot(study[g, p, m, k].mean(axis=(0, 1)), color=color, ls=ls, lw=1.0, label=label)
        ax.set(yscale="log", title=f"{g}, {moves_label(p)}")
        ax.yaxis.set_major_locator(FixedLocator([10, 20, 50, 100, 200, 300]))
        ax.yaxis.set_major_formatter(ScalarFormatter())
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.grid(True, lw=0.3, alpha=0.5)
    for ax in axes[1]:
        ax.set_xlabel("episode")
    for ax in axes[:, 0]:
        ax.set_ylabel("steps")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside lower center", ncol=2)
    return fig
