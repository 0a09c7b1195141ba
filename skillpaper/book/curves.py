"""Learning curves of Sec. IV-B: Figs. 9, 10 and 11.

One function per figure of the paper, each taking a :class:`skillpaper.runs.results.Results`
(arrays ``[method, trial, experiment, episode]``) and returning a
:class:`matplotlib.figure.Figure` with a title, labelled axes and a legend. The axes are the
paper's: "Elapsed time step" against "Episode" (Figs. 9-10), "Intrinsic reward per one
skill execution" against "Episode" (Fig. 11). Figures are built with
:class:`matplotlib.figure.Figure`, not pyplot, so a notebook shows each once.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from skillpaper.analysis.stats import bootstrap_band
from skillpaper.runs.results import Results

from .figures import COLUMN_WIDTH, METHOD_COLORS, SMALLEST_TEXT
from .presentation import METHOD_LABELS

__all__ = ["figure_9", "figure_10", "figure_11"]


_SHORTEST = dict(color="0.3", linestyle="--", linewidth=1.0)


def _episodes(results: Results) -> np.ndarray:
    return np.arange(results.episodes)


def _shortest_line(ax, results: Results, trial: int | None = None) -> None:
    sp = results.shortest_path if trial is None else results.shortest_path[[trial]]
    label = "shortest path (BFS)" if np.all(sp == sp[0]) else "mean shortest path (BFS)"
    ax.axhline(float(np.mean(sp)), label=label, **_SHORTEST)


def _steps_axes(ax, results: Results, title: str, trial: int | None = None) -> None:
    """The axes of Figs. 9-10: "Elapsed time step" against "Episode", the BFS shortest path
    (of ``trial``, or the mean over trials) as a dashed line, the legend below the axes
    (outside the data)."""
    _shortest_line(ax, results, trial)
    ax.set(
        title=title,
        xlabel="Episode",
        ylabel="Elapsed time step",
        xlim=(0, results.episodes - 1),
        ylim=(0, results.config.max_steps * 1.02),
    )
    ax.figure.legend(loc="outside lower center", ncols=2)


def _band_plot(ax, x, curves, color, label, seed=0) -> None:
    """Mean over trials (``curves[trial, episode]``) with its 95% bootstrap band."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(curves, axis=0)
    low, high = bootstrap_band(curves, seed=seed)
    ax.fill_between(x, low, high, color=color, alpha=0.25, linewidth=0)
    ax.plot(x, mean, color=color, linewidth=1.2, label=label)


def figure_9(results: Results, trial: int = 0) -> Figure:
    """Fig. 9: steps per episode in one trial, three methods, each the mean of the trial's
    experiments (Sec. IV-B: "For one trial, mean of 10 experiments was used")."""
    if not 0 <= trial < results.trials:
        raise ValueError(f"trial={trial} is not in 0..{results.trials - 1}")
    curves = results.trial_curves("steps")[:, trial]
    fig = Figure(figsize=(COLUMN_WIDTH, 4.6), layout="constrained")
    ax = fig.add_subplot()
    x = _episodes(results)
    for i, m in enumerate(results.methods):
        ax.plot(x, curves[i], color=METHOD_COLORS[m], linewidth=1.0, label=METHOD_LABELS[m])
    title = (
        f"Fig. 9: elapsed time step per episode, trial {trial}\n"
        f"(mean of {results.experiments} experiments)"
    )
    _steps_axes(ax, results, title, trial)
    return fig


def figure_10(results: Results, seed: int = 0) -> Figure:
    """Fig. 10: mean steps per episode over the trials, with 95% percentile bootstrap bands
    over trials (:func:`skillpaper.analysis.stats.bootstrap_band`)."""
    curves = results.trial_curves("steps")
    fig = Figure(figsize=(COLUMN_WIDTH, 4.6), layout="constrained")
    ax = fig.add_subplot()
    x = _episodes(results)
    for i, m in enumerate(results.methods):
        _band_plot(ax, x, curves[i], METHOD_COLORS[m], METHOD_LABELS[m], seed)
    title = f"Fig. 10: mean elapsed time step over {results.trials} trials\n(95% bootstrap band)"
    _steps_axes(ax, results, title)
    return fig


def figure_11(results: Results, seed: int = 0, mark_episode: int | None = 200) -> Figure:
    """Fig. 11: intrinsic reward per skill execution (eq. (7)) of the proposed method, mean
    over trials with a 95% bootstrap band (top); skill executions per episode (bottom).

    The reward axis runs from 0 to the ceiling r_p of eq. (7) (``config.r_p``, dashed), so
    the size of the rise is seen against what eq. (7) allows; an inset zooms on the curve.
    ``mark_episode`` draws a dotted line where the paper places the stagnation ("from around
    200 episode", Sec. IV-B); ``None`` or a value beyond the episodes draws none."""
    import warnings

    m = "proposed"
    i = results.index(m)
    x = _episodes(results)
    color = METHOD_COLORS[m]
    r_p = float(results.config.r_p)
    reward = results.trial_curves("intrinsic")[i]
    fig = Figure(figsize=(COLUMN_WIDTH, 7.6), layout="constrained")
    top, bottom = fig.subplots(2, 1, height_ratios=(1.25, 1))
    _band_plot(top, x, reward, color, METHOD_LABELS[m], seed)
    _band_plot(bottom, x, results.trial_curves("executions")[i], color, METHOD_LABELS[m], seed)
    top.axhline(r_p, color="0.3", ls="--", lw=1.0, label=f"ceiling $r_p^{{int}}$ = {r_p:g}")
    marks = mark_episode is not None and 0 < mark_episode < results.episodes
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(reward, axis=0)
    has_inset = bool(np.isfinite(mean).any())
    inset_box = (0.45, 0.3, 0.52, 0.4)  # axes fraction: x0, y0, width, height
    if marks:
        mark = dict(color="0.5", linestyle=":", linewidth=1.0, label=f"episode {mark_episode}")
        bottom.axvline(mark_episode, **mark)
        where = mark_episode / max(results.episodes - 1, 1)
        if has_inset and inset_box[0] <= where <= inset_box[0] + inset_box[2]:
            # not through the inset and its title, where it would read as a mark of the
            # inset's own axis: below it and above its title only
            top.axvline(mark_episode, ymax=inset_box[1] - 0.02, **mark)
            mark.pop("label")
            top.axvline(mark_episode, ymin=inset_box[1] + inset_box[3] + 0.1, **mark)
        else:
            top.axvline(mark_episode, **mark)
    top.set(
        title="Intrinsic reward per one skill execution",
        xlabel="Episode",
        ylabel="Intrinsic reward",
        xlim=(0, results.episodes - 1),
        ylim=(0, 1.08 * r_p if r_p > 0 else 1.0),
    )
    bottom.set(
        title="Skill executions per episode",
        xlabel="Episode",
        ylabel="Skill executions",
        xlim=(0, results.episodes - 1),
        ylim=(0, None),
    )
    top.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncols=2)
    if has_inset:
        # opaque and above the main axes' lines; it draws its own mark at the same episode
        inset = top.inset_axes(inset_box, zorder=5)
        inset.set_facecolor("white")
        _band_plot(inset, x, reward, color, None, seed)
        lo, hi = np.nanmin(mean), np.nanmax(mean)
        pad = max(0.15 * (hi - lo), 1e-3)
        inset.set(xlim=(0, results.episodes - 1), ylim=(lo - pad, hi + pad))
        if marks:
            inset.axvline(mark_episode, color="0.5", linestyle=":", linewidth=1.0)
        inset.set_title("zoom (same curve)", fontsize=SMALLEST_TEXT)
        inset.tick_params(labelsize=SMALLEST_TEXT)
    fig.suptitle(
        f"Fig. 11: intrinsic reward of the proposed method, mean over {results.trials} trials"
    )
    return fig
