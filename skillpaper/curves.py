"""Learning curves of Sec. IV-B: Figs. 9, 10 and 11.

One function per figure of the paper, each taking a :class:`skillpaper.results.Results`
(arrays ``[method, trial, experiment, episode]``) and returning a
:class:`matplotlib.figure.Figure` with a title, labelled axes and a legend. The axes are the
paper's: "Elapsed time step" against "Episode" (Figs. 9-10), "Intrinsic reward per one
skill execution" against "Episode" (Fig. 11). Figures are built with
:class:`matplotlib.figure.Figure`, not pyplot, so a notebook shows each once.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from .results import Results
from .stats import METHOD_LABELS, bootstrap_band

__all__ = ["METHOD_COLORS", "METHOD_LABELS", "figure_9", "figure_10", "figure_11"]

#: One colour per method in every figure (Okabe-Ito palette, colour-blind safe).
METHOD_COLORS = {
    "q_learning": "#0072B2",
    "options": "#E69F00",
    "proposed": "#009E73",
}

_SHORTEST = dict(color="0.3", linestyle="--", linewidth=1.0)


def _episodes(results: Results) -> np.ndarray:
    return np.arange(results.episodes)


def _shortest_line(ax, results: Results, trial: int | None = None) -> None:
    sp = results.shortest_path if trial is None else results.shortest_path[[trial]]
    label = "shortest path (BFS)" if np.all(sp == sp[0]) else "mean shortest path (BFS)"
    ax.axhline(float(np.mean(sp)), label=label, **_SHORTEST)


def _steps_axes(ax, results: Results, title: str, trial: int | None = None) -> None:
    """The axes of Figs. 9-10: "Elapsed time step" against "Episode", the BFS shortest path
    (of ``trial``, or the mean over trials) as a dashed line, the legend upper right."""
    _shortest_line(ax, results, trial)
    ax.set(
        title=title,
        xlabel="Episode",
        ylabel="Elapsed time step",
        xlim=(0, results.episodes - 1),
        ylim=(0, results.config.max_steps * 1.02),
    )
    ax.legend(loc="upper right")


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
    fig = Figure(figsize=(7.0, 4.2), layout="constrained")
    ax = fig.add_subplot()
    x = _episodes(results)
    for i, m in enumerate(results.methods):
        ax.plot(x, curves[i], color=METHOD_COLORS[m], linewidth=1.0, label=METHOD_LABELS[m])
    title = (
        f"Fig. 9: elapsed time step per episode, trial {trial} "
        f"(mean of {results.experiments} experiments)"
    )
    _steps_axes(ax, results, title, trial)
    return fig


def figure_10(results: Results, seed: int = 0) -> Figure:
    """Fig. 10: mean steps per episode over the trials, with 95% percentile bootstrap bands
    over trials (:func:`skillpaper.stats.bootstrap_band`)."""
    curves = results.trial_curves("steps")
    fig = Figure(figsize=(7.0, 4.2), layout="constrained")
    ax = fig.add_subplot()
    x = _episodes(results)
    for i, m in enumerate(results.methods):
        _band_plot(ax, x, curves[i], METHOD_COLORS[m], METHOD_LABELS[m], seed)
    title = f"Fig. 10: mean elapsed time step over {results.trials} trials (95% bootstrap band)"
    _steps_axes(ax, results, title)
    return fig


def figure_11(results: Results, seed: int = 0, mark_episode: int | None = 200) -> Figure:
    """Fig. 11: intrinsic reward per skill execution (eq. (7)) of the proposed method, mean
    over trials with a 95% bootstrap band (left); skill executions per episode (right).

    ``mark_episode`` draws a dotted line where the paper places the stagnation ("from around
    200 episode", Sec. IV-B); ``None`` or a value beyond the episodes draws none."""
    m = "proposed"
    i = results.index(m)
    x = _episodes(results)
    color = METHOD_COLORS[m]
    fig = Figure(figsize=(11.0, 4.2), layout="constrained")
    left, right = fig.subplots(1, 2)
    _band_plot(left, x, results.trial_curves("intrinsic")[i], color, METHOD_LABELS[m], seed)
    _band_plot(right, x, results.trial_curves("executions")[i], color, METHOD_LABELS[m], seed)
    if mark_episode is not None and 0 < mark_episode < results.episodes:
        for ax in (left, right):
            ax.axvline(
                mark_episode, color="0.5", linestyle=":", linewidth=1.0,
                label=f"episode {mark_episode}",
            )  # fmt: skip
    left.set(
        title="Intrinsic reward per one skill execution",
        xlabel="Episode",
        ylabel="Intrinsic reward per one skill execution",
        xlim=(0, results.episodes - 1),
    )
    right.set(
        title="Skill executions per episode",
        xlabel="Episode",
        ylabel="Skill executions",
        xlim=(0, results.episodes - 1),
        ylim=(0, None),
    )
    for ax in (left, right):
        ax.legend(loc="lower right" if ax is left else "upper right")
    fig.suptitle(
        f"Fig. 11: intrinsic reward of the proposed method, mean over {results.trials} trials "
        "(95% bootstrap band)"
    )
    return fig
