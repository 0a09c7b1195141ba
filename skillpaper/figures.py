"""Figures of the grid world, the invariant feature, skills and options (Figs. 3, 4, 6, 7, 8).

One function per figure of the paper, each returning a :class:`matplotlib.figure.Figure`
(built without pyplot, so a notebook shows it once) with titles, labelled axes and legends:

- :func:`figure_3`, :func:`figure_4`, :func:`figure_3_4`: the constructed paths of
  :mod:`skillpaper.paths` (Sec. II) and their feature sequences.
- :func:`figure_6`: a test room (Sec. IV-A): start circle, goal star, obstacles.
- :func:`figure_7`: an acquisition room and its acquired skill's path (Sec. IV-A).
- :func:`figure_8`: the nine areas of the test room and the option policies (Sec. IV-A).
- :func:`plot_visit_maps`: how often each cell of a test room was acted in, one map per
  learner (Sec. III, IV-B "the agent explores in accordance with skills"; not a figure of
  the paper).

Building blocks: :func:`plot_room` (a room, optionally with paths), :func:`plot_policy`
(a policy as an arrow field), :func:`plot_sensors` and :func:`sensor_table` (the readings
xi_1, the four range readings and xi_2 along a path), :func:`plot_skills` (small multiples
of skills), :func:`plot_skill_distribution` (M_Lambda and T_Lambda over trials) and
:func:`plot_m_magnitudes` (M under variants of eq. (1), against the paper's values).

Drawing conventions (SPEC §1 [choice]): cells (x, y) with x to the right and y up, (1, 1)
at the lower left; the walls are the cells 0 and size+1 (drawn grey); obstacles are green
boxes, as in the paper's Figs. 3-4. No global state: every function draws on the axes it
is given or on a new figure.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from .engine.environment import ACTION_DELTAS, ACTION_NAMES, Room, action_arrows

__all__ = [
    "OBSTACLE_COLOR",
    "plot_room",
    "plot_policy",
    "sensor_table",
    "plot_sensors",
    "plot_skills",
    "plot_skill_distribution",
    "plot_m_magnitudes",
    "figure_3",
    "figure_4",
    "figure_3_4",
    "figure_6",
    "figure_7",
    "figure_8",
    "action_string",
    "shortest_path_cells",
    "plot_visit_maps",
]

#: Obstacles are "depicted as green box" (Sec. II).
OBSTACLE_COLOR = "#4daf4a"
WALL_COLOR = "0.55"


def _new_axes(ax, figsize=(5.0, 5.0)):
    if ax is not None:
        return ax.figure, ax
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


def _path_cells(room: Room, path) -> np.ndarray:
    """Cells (x, y) of ``path``: a :class:`skillpaper.paths.GridPath`, a
    :class:`skillpaper.engine.skills.Skill` (its actions walked from the room's start), an array of
    flat states (1-D) or of cells (``(n, 2)``)."""
    if hasattr(path, "cells"):
        return np.asarray(path.cells)
    if hasattr(path, "actions") and hasattr(path, "M"):
        states, _ = room.walk(path.actions)
        return np.array([room.cell(s) for s in states])
    arr = np.asarray(path)
    if arr.ndim == 1:
        return np.array([room.cell(s) for s in arr])
    return arr.reshape(-1, 2)


def plot_room(
    room: Room,
    ax=None,
    path=None,
    *,
    paths=(),
    title: str | None = None,
    label: str | None = None,
    color: str = "#d62728",
    linestyle: str = "-",
    show_start: bool = True,
    show_goal: bool = True,
    goal=None,
    areas: int | None = None,
    legend: bool | str = True,
    arrows: bool = False,
):
    """Draw ``room``: walls, green obstacles, the start (circle) and the goal (star).

    Parameters
        room: the room.
        ax: axes to draw on (a new figure if ``None``).
        path: one path to draw (anything :func:`_path_cells` takes), with ``label``,
            ``color``, ``linestyle``.
        paths: more paths, as ``(path, style)`` pairs; ``style`` is a dict of
            :meth:`Axes.plot` keywords, plus ``offset`` (shift in cells, to keep
            overlapping paths apart).
        show_start, show_goal: mark ``room.start`` and the goal (``goal`` or ``room.goal``).
        areas: draw the grid of areas of this size (Fig. 8's nine 5 x 5 areas).
        arrows: mark each move of the path(s) with an arrow head.
        legend: ``True`` (right of the axes), ``"below"`` or ``False``.

    Returns
        the Figure.
    """
    fig, ax = _new_axes(ax)
    n = room.size
    for x in range(n + 2):
        for y in range(n + 2):
            if x in (0, n + 1) or y in (0, n + 1):
                ax.add_patch(Rectangle((x - 0.5, y - 0.5), 1, 1, color=WALL_COLOR, lw=0))
    for x, y in room.obstacles:
        ax.add_patch(
            Rectangle(
                (x - 0.45, y - 0.45), 0.9, 0.9, facecolor=OBSTACLE_COLOR, edgecolor="k", lw=0.5
            )
        )
    ax.set_xticks(np.arange(0.5, n + 1, 1), minor=True)
    ax.set_yticks(np.arange(0.5, n + 1, 1), minor=True)
    ax.grid(which="minor", color="0.85", linewidth=0.5)
    ax.tick_params(which="minor", length=0)
    ticks = [1, *range(5, n + 1, 5)] if n > 6 else list(range(1, n + 1))
    ax.set_xticks(ticks)
    ax.set_yticks(ticks)
    if areas:
        for k in range(areas, n, areas):
            ax.axvline(k + 0.5, color="k", linestyle="--", linewidth=1.2)
            ax.axhline(k + 0.5, color="k", linestyle="--", linewidth=1.2)
    handles = [Patch(facecolor=OBSTACLE_COLOR, edgecolor="k", lw=0.5, label="obstacle")]
    all_paths = list(paths)
    if path is not None:
        all_paths.insert(0, (path, {"color": color, "linestyle": linestyle, "label": label}))
    for p, style in all_paths:
        style = dict(style)
        off = style.pop("offset", 0.0)
        cells = _path_cells(room, p).astype(float) + off
        if "lw" not in style:
            style.setdefault("linewidth", 2.0)
        (line,) = ax.plot(cells[:, 0], cells[:, 1], **style)
        if arrows and len(cells) > 1:
            mid = 0.5 * (cells[1:] + cells[:-1])
            d = cells[1:] - cells[:-1]
            ax.quiver(
                mid[:, 0], mid[:, 1], d[:, 0], d[:, 1], color=line.get_color(),
                angles="xy", scale_units="xy", scale=2.5, width=0.012, headwidth=4,
            )  # fmt: skip
        if style.get("label"):
            handles.append(line)
    if show_start:
        sx, sy = room.start
        ax.plot(sx, sy, "o", ms=11, mfc="none", mec="w", mew=4)  # halo: visible on dark cells
        ax.plot(sx, sy, "o", ms=11, mfc="none", mec="k", mew=2)
        handles.append(
            Line2D([], [], marker="o", ls="", ms=9, mfc="none", mec="k", mew=2, label="start")
        )
    if show_goal:
        gx, gy = room.goal if goal is None else goal
        ax.plot(gx, gy, "*", ms=16, color="gold", mec="k")
        handles.append(
            Line2D([], [], marker="*", ls="", ms=12, color="gold", mec="k", label="goal")
        )
    ax.set(xlim=(-0.5, n + 1.5), ylim=(-0.5, n + 1.5), xlabel="x", ylabel="y", aspect="equal")
    if title:
        ax.set_title(title)
    if legend == "below":
        ax.legend(
            handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncols=2, fontsize=8
        )
    elif legend:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return fig


def plot_policy(
    room: Room,
    policy,
    ax=None,
    *,
    cells=None,
    random_cells=(),
    title: str | None = None,
    color: str = "#1f77b4",
    width: float = 0.01,
):
    """Draw a deterministic policy as an arrow field: one arrow per free cell of ``cells``
    (default: every free cell), pointing along ``policy[state]``. Cells in ``random_cells``
    (the acquisition room's obstacles, where the option policy acts at random, Sec. IV-A) get
    grey arrows; ``width`` is the arrow shaft width as a fraction of the axes. Returns the
    Figure."""
    fig, ax = _new_axes(ax)
    if cells is None:
        cells = [(x, y) for x in range(1, room.size + 1) for y in range(1, room.size + 1)]
    random_cells = {tuple(map(int, c)) for c in random_cells}
    blocked = room.blocked
    for kind in ("learned", "random"):
        pts, vec = [], []
        for x, y in cells:
            s = room.state(x, y)
            if blocked[s] or policy[s] < 0 or ((x, y) in random_cells) != (kind == "random"):
                continue
            pts.append((x, y))
            vec.append(ACTION_DELTAS[int(policy[s])])
        if pts:
            p, v = np.array(pts, float), np.array(vec, float)
            ax.quiver(
                p[:, 0] - 0.3 * v[:, 0], p[:, 1] - 0.3 * v[:, 1], v[:, 0], v[:, 1],
                color=color if kind == "learned" else "0.6", angles="xy",
                scale_units="xy", scale=1.6, width=width, headwidth=4,
            )  # fmt: skip
    if title:
        ax.set_title(title)
    return fig


# ---------------------------------------------------------------------------------------
# Sensors (Sec. II, IV-A; SPEC §2)
# ---------------------------------------------------------------------------------------
def sensor_table(room: Room, path, origin=None, metric: str = "euclidean"):
    """The sensor readings along a path, one row per visited cell: t, x, y, the odometer
    xi_1 (distance from ``origin``, default the path's first cell, SPEC §2), the four range
    readings (up, right, down, left: free cells before the first wall or obstacle, capped at
    the sensor range, SPEC §2) and xi_2 (their sum). A :class:`pandas.DataFrame`."""
    import pandas as pd

    from .engine.skills import feature_sequence

    cells = _path_cells(room, path)
    states = [room.state(x, y) for x, y in cells]
    origin = states[0] if origin is None else origin
    xi = feature_sequence(room, states, metric, origin)
    rows = []
    for t, ((x, y), (x1, x2)) in enumerate(zip(cells, xi, strict=True)):
        r = room.range_readings(x, y)
        rows.append(
            {"t": t, "x": int(x), "y": int(y), "xi_1": x1}
            | {f"range {ACTION_NAMES[a]}": int(r[a]) for a in range(4)}
            | {"xi_2": x2}
        )
    return pd.DataFrame(rows)


def plot_sensors(table, title: str = "Sensor readings along the path"):
    """Two panels over the reading index t: the odometer xi_1, and the four range readings
    with their sum xi_2 (from :func:`sensor_table`). Returns the Figure."""
    fig = Figure(figsize=(8.0, 3.4), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    t = table["t"].to_numpy()
    ax1.plot(t, table["xi_1"], "o-", color="k", label=r"$\xi_1$ (odometer)")
    ax1.set(xlabel="reading t (0 = start cell)", ylabel=r"$\xi_1$ (cells from the start)")
    ax1.set_title(r"Odometer $\xi_1$")
    ax1.legend(loc="upper left", fontsize=8)
    bottom = np.zeros(len(t))
    for name in ACTION_NAMES:
        vals = table[f"range {name}"].to_numpy()
        ax2.bar(t, vals, bottom=bottom, width=0.7, label=f"range {name}", alpha=0.85)
        bottom = bottom + vals
    ax2.plot(t, table["xi_2"], "o-", color="k", label=r"$\xi_2$ (sum)")
    ax2.set(xlabel="reading t (0 = start cell)", ylabel="free cells (stacked readings)")
    ax2.set_ylim(0, max(8.0, float(table["xi_2"].max())) + 0.5)
    ax2.set_title(r"Range readings and $\xi_2$")
    ax2.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    fig.suptitle(title)
    return fig


# ---------------------------------------------------------------------------------------
# Figs. 3 and 4 (Sec. II)
# ---------------------------------------------------------------------------------------
def _xi_panel(ax, paths_styles, which: int, ylabel: str):
    """xi_1 or xi_2 against t, each path's half-point split (SPEC §3) marked."""
    from .engine.invariant_feature import half_split

    for p, style in paths_styles:
        xi = p.xi
        (line,) = ax.plot(np.arange(len(xi)), xi[:, which], marker=".", **style)
        ax.axvline(half_split(len(xi)) - 0.5, color=line.get_color(), ls=":", lw=0.8)
    ax.plot([], [], color="0.4", ls=":", lw=0.8, label=r"split $\Xi_a$ | $\Xi_b$")
    ax.set(xlabel="reading t (0 = initial state)", ylabel=ylabel)
    ax.legend(fontsize=7)


def figure_3(paths=None, **m_kwargs):
    """Fig. 3, "Symmetric trajectories": the red and blue paths of
    :func:`skillpaper.paths.figure_3_paths` in their room, and their xi_1 and xi_2 sequences,
    with M_1 and M_2 (eq. (1); ``m_kwargs`` go to :func:`invariant_feature`)."""
    from .paths import figure_3_paths

    room, red, blue = figure_3_paths() if paths is None else paths
    M1, M2 = red.M(**m_kwargs), blue.M(**m_kwargs)
    fig = Figure(figsize=(12.0, 4.8), layout="constrained")
    ax0, ax1, ax2 = fig.subplots(1, 3, width_ratios=(1.1, 1, 1))
    styles = [
        (red, {"color": "#d62728", "label": f"red path, $M_1$ = {M1:.3f}", "offset": -0.08}),
        (blue, {"color": "#1f77b4", "label": f"blue path, $M_2$ = {M2:.3f}", "offset": 0.08}),
    ]
    plot_room(
        room, ax0, paths=styles, show_goal=False, title="Room and paths", arrows=True,
        legend="below",
    )  # fmt: skip
    ps = [(p, {k: v for k, v in s.items() if k != "offset"}) for p, s in styles]
    _xi_panel(ax1, ps, 0, r"$\xi_1$ (distance from the initial state)")
    ax1.set_title(r"$\xi_1$: equal")
    _xi_panel(ax2, ps, 1, r"$\xi_2$ (sum of range readings)")
    ax2.set_title(r"$\xi_2$: different; $\xi_2^{blue} = 2\,\xi_2^{red} - 8$")
    fig.suptitle("Fig. 3: symmetric trajectories")
    return fig


def figure_4(paths=None, no_walk=None, **m_kwargs):
    """Fig. 4, "Asymmetric trajectories": the shorter (red dashed, M_4) and longer (blue
    dashed, M_3) walk-around paths of :func:`skillpaper.paths.figure_4_paths`, the
    no-walk-around red path of Fig. 3 (M_1) faint, and their xi_1 and xi_2 sequences."""
    from .paths import figure_3_paths, figure_4_paths

    room, shorter, longer = figure_4_paths() if paths is None else paths
    red = figure_3_paths()[1] if no_walk is None else no_walk
    M1, M3, M4 = red.M(**m_kwargs), longer.M(**m_kwargs), shorter.M(**m_kwargs)
    fig = Figure(figsize=(12.0, 4.8), layout="constrained")
    ax0, ax1, ax2 = fig.subplots(1, 3, width_ratios=(1.1, 1, 1))
    styles = [
        (red, {"color": "0.6", "lw": 1.2, "label": f"no walk-around, $M_1$ = {M1:.3f}"}),
        (shorter, {"color": "#d62728", "ls": "--", "label": f"shorter, $M_4$ = {M4:.3f}"}),
        (longer, {"color": "#1f77b4", "ls": "--", "label": f"longer, $M_3$ = {M3:.3f}"}),
    ]
    offsets = (0.0, -0.08, 0.08)
    drawn = [(p, s | {"offset": o}) for (p, s), o in zip(styles, offsets, strict=True)]
    plot_room(
        room, ax0, paths=drawn,
        show_goal=False, title="Room and walk-around paths", legend="below",
    )  # fmt: skip
    _xi_panel(ax1, styles, 0, r"$\xi_1$ (distance from the initial state)")
    ax1.set_title(r"$\xi_1$")
    _xi_panel(ax2, styles, 1, r"$\xi_2$ (sum of range readings)")
    ax2.set_title(r"$\xi_2$")
    fig.suptitle("Fig. 4: asymmetric trajectories with a walk-around")
    return fig


def figure_3_4(**m_kwargs):
    """Figs. 3 and 4 side by side: the two rooms with their paths and M values."""
    from .paths import figure_3_paths, figure_4_paths

    room, red, blue = figure_3_paths()
    _, shorter, longer = figure_4_paths()
    M = {k: p.M(**m_kwargs) for k, p in (("1", red), ("2", blue), ("3", longer), ("4", shorter))}
    fig = Figure(figsize=(11.0, 5.4), layout="constrained")
    ax0, ax1 = fig.subplots(1, 2)
    fig3 = [
        (red, {"color": "#d62728", "offset": -0.08, "label": f"red, $M_1$ = {M['1']:.3f}"}),
        (blue, {"color": "#1f77b4", "offset": 0.08, "label": f"blue, $M_2$ = {M['2']:.3f}"}),
    ]
    fig4 = [
        (shorter, {"color": "#d62728", "ls": "--", "offset": -0.08,
                   "label": f"shorter, $M_4$ = {M['4']:.3f}"}),
        (longer, {"color": "#1f77b4", "ls": "--", "offset": 0.08,
                  "label": f"longer, $M_3$ = {M['3']:.3f}"}),
    ]  # fmt: skip
    plot_room(room, ax0, paths=fig3, show_goal=False, legend="below")
    ax0.set_title("Fig. 3: symmetric trajectories")
    plot_room(room, ax1, paths=fig4, show_goal=False, legend="below")
    ax1.set_title("Fig. 4: asymmetric trajectories")
    return fig


def plot_m_magnitudes(table, paper_values=None, ax=None, title=None):
    """M under each variant of eq. (1) (a box per variant, from
    :func:`skillpaper.paths.m_table`), on a log axis, with the magnitudes the paper prints
    (Sec. II) as horizontal lines. Returns the Figure."""
    from .paths import PAPER_M

    paper_values = PAPER_M if paper_values is None else paper_values
    fig, ax = _new_axes(ax, figsize=(9.0, 4.2))
    variants = list(dict.fromkeys(table["variant"]))
    data = [np.maximum(table.loc[table["variant"] == v, "M"].to_numpy(), 1e-3) for v in variants]
    ax.boxplot(data, orientation="horizontal", whis=(0, 100), widths=0.6)
    ax.set_yticks(np.arange(1, len(variants) + 1), variants)
    ax.set_xscale("log")
    for name, val in sorted(paper_values.items(), key=lambda kv: kv[1]):
        if name == "M2":
            continue
        ax.axvline(abs(val), color="#d62728", ls=":", lw=1)
        ax.text(
            abs(val), len(variants) + 0.6, f"|{name}| = {abs(val):g}", color="#d62728",
            rotation=90, ha="center", va="bottom", fontsize=7,
        )  # fmt: skip
    ax.set_ylim(0.4, len(variants) + 2.3)
    ax.plot([], [], color="#d62728", ls=":", label="magnitudes printed in the paper (Sec. II)")
    ax.set(xlabel="M (log scale; whiskers: min to max)", ylabel="variant of eq. (1)")
    ax.set_title(title or "Range of M over random grid paths")
    ax.legend(loc="upper left", fontsize=8)
    return fig


# ---------------------------------------------------------------------------------------
# Figs. 6, 7 (Sec. IV-A)
# ---------------------------------------------------------------------------------------
def _default_trial(trial):
    if trial is not None:
        return trial
    from .config import PaperConfig
    from .engine.protocol import prepare_trial

    return prepare_trial(PaperConfig(), 0, 0)


def figure_6(trial=None, shortest_path: bool = False):
    """Fig. 6, "Example of task": the test room of a trial (default: trial 0 of seed 0) with
    its start (1, 1) (circle), destination (15, 15) (star) and obstacles; optionally a BFS
    shortest path."""
    trial = _default_trial(trial)
    room = trial.room
    fig = Figure(figsize=(6.6, 4.8), layout="constrained")
    ax = fig.add_subplot()
    path = None
    if shortest_path:
        path = shortest_path_cells(room)
    plot_room(
        room, ax, path=path, label=f"a shortest path ({trial.shortest_path} moves)",
        color="#1f77b4", linestyle=":",
        title=f"Fig. 6: test room of trial {trial.index} ({len(room.obstacles)} obstacles)",
    )  # fmt: skip
    return fig


def shortest_path_cells(room: Room) -> np.ndarray:
    """Cells of one shortest path from the start to the goal (BFS, first action in
    up/right/down/left order that decreases the distance)."""
    dist = room.distances_to_goal()
    s = room.start_state
    cells = [room.cell(s)]
    while s != room.goal_state:
        for a in range(4):
            s2, collided = room.step(s, a)
            if not collided and dist[s2] == dist[s] - 1:
                s = s2
                break
        cells.append(room.cell(s))
    return np.array(cells)


def figure_7(skill=None, index: int = 0, ax=None):
    """Fig. 7, "Environment for skill setting": an acquisition room (destination (5, 5),
    five obstacles) and the path of the skill acquired in it, with T_Lambda and M_Lambda
    (default: skill ``index`` of trial 0 of seed 0)."""
    if skill is None:
        skill = _default_trial(None).skills[index]
    arrows = action_string(skill.actions)
    fig, ax = _new_axes(ax, figsize=(5.6, 4.2))
    plot_room(
        skill.room, ax, path=skill, label=f"skill {arrows}", color="#d62728", arrows=True,
        title=f"Fig. 7: acquisition room, skill {index + 1}\n"
        f"$T_\\Lambda$ = {skill.length}, $M_\\Lambda$ = {skill.M:.3f}",
    )  # fmt: skip
    return fig


def plot_skills(skills, ncols: int = 5, title: str = "Skills of a trial (Fig. 7 style)"):
    """Small multiples in the style of Fig. 7: each skill's acquisition room and path, with
    its actions, T_Lambda, M_Lambda and acquisition episodes. Returns the Figure."""
    n = len(skills)
    ncols = min(ncols, n)
    nrows = -(-n // ncols)
    fig = Figure(figsize=(2.9 * ncols, 3.3 * nrows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrows, ncols)).ravel()
    for k, (ax, sk) in enumerate(zip(axes, skills, strict=False)):
        arrows = action_string(sk.actions)
        plot_room(
            sk.room, ax, path=sk, color="#d62728", arrows=True, legend=(k == n - 1),
            label="skill path",
            title=f"skill {k + 1}: {arrows}\n$T_\\Lambda$={sk.length}, "
            f"$M_\\Lambda$={sk.M:.3f}, {sk.episodes} ep.",
        )  # fmt: skip
        ax.title.set_fontsize(9)
    for ax in axes[n:]:
        ax.set_axis_off()
    fig.suptitle(title)
    return fig


def plot_skill_distribution(skill_M, skill_lengths, title=None):
    """Histograms of M_Lambda and T_Lambda over every skill of every trial
    (``skill_M[trial, skill]``, ``skill_lengths[trial, skill]``), the shortest possible
    length (8 moves from (1, 1) to (5, 5)) marked. Returns the Figure."""
    M = np.asarray(skill_M, dtype=float).ravel()
    T = np.asarray(skill_lengths).ravel()
    fig = Figure(figsize=(9.0, 3.4), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    ax1.hist(M, bins=30, color="#1f77b4", edgecolor="w", label=f"{M.size} skills")
    ax1.set(xlabel=r"$M_\Lambda$", ylabel="skills", title=r"Invariant feature $M_\Lambda$")
    ax1.legend(fontsize=8)
    lengths, counts = np.unique(T, return_counts=True)
    ax2.bar(lengths, counts, width=0.8, color="#ff7f0e", label=f"{T.size} skills")
    ax2.set_xticks(np.arange(min(8, lengths.min()), lengths.max() + 1, 1))
    ax2.axvline(8, color="k", ls=":", label="shortest possible (8)")
    ax2.set(xlabel=r"$T_\Lambda$ (actions)", ylabel="skills", title=r"Length $T_\Lambda$")
    ax2.legend(fontsize=8)
    n_trials = np.asarray(skill_M).shape[0] if np.ndim(skill_M) == 2 else None
    fig.suptitle(title or f"Skills over {n_trials} trials")
    return fig


# ---------------------------------------------------------------------------------------
# Fig. 8 (Sec. IV-A, SPEC §5)
# ---------------------------------------------------------------------------------------
def figure_8(trial=None, area: int = 4, option: int = 0):
    """Fig. 8, "Settings of option": the test room cut into nine 5 x 5 areas, with option
    ``option``'s policy drawn in every area (the same acquisition policy tiled over all nine
    areas), the local goal of each area (the cell corresponding to (5, 5), where options are
    not available and terminate, SPEC §5) and, for area ``area`` (index 3j + i), the five
    option policies side by side. Grey arrows: cells that were obstacles in the acquisition
    room, where the policy acts at random (Sec. IV-A)."""
    trial = _default_trial(trial)
    room, opts = trial.room, trial.options
    size = room.size // 3
    fig = Figure(figsize=(13.0, 6.4), layout="constrained")
    sub = fig.subfigures(1, 2, width_ratios=(1.05, 1.6))
    ax0 = sub[0].add_subplot()
    goals = [(size * i + size, size * j + size) for j in range(3) for i in range(3)]
    _option_layer(ax0, room, trial, option, None, size, width=0.005)
    plot_room(
        room, ax0, areas=size, legend=False,
        title=f"Nine areas (index 3j + i); option policy {option + 1} in every area",
    )  # fmt: skip
    gx, gy = np.array(goals).T
    ax0.plot(gx, gy, "s", ms=9, mfc="none", mec="#9467bd", mew=2)
    for k, (x, y) in enumerate(goals):
        ax0.text(
            x - size / 2 + 0.5, y - size / 2 + 0.5, f"{k}", fontsize=28, color="#9467bd",
            alpha=0.35, ha="center", va="center", zorder=0,
        )  # fmt: skip
    ax0.legend(
        handles=[
            Patch(facecolor=OBSTACLE_COLOR, edgecolor="k", lw=0.5, label="obstacle"),
            Line2D([], [], marker="s", ls="", mfc="none", mec="#9467bd", mew=2, label="local goal"),
            Line2D([], [], marker=r"$\rightarrow$", ls="", color="#1f77b4", label="option action"),
            Line2D([], [], marker=r"$\rightarrow$", ls="", color="0.6", label="random action"),
        ],
        loc="upper left", bbox_to_anchor=(0.0, -0.08), ncols=2, fontsize=8,
    )  # fmt: skip
    axes = sub[1].subplots(2, 3).ravel()
    i, j = area % 3, area // 3
    for k in range(opts.n_policies):
        ax = axes[k]
        _option_layer(ax, room, trial, k, area, size)
        plot_room(room, ax, legend=False, show_start=False, show_goal=False)
        ax.plot(*goals[area], "s", ms=9, mfc="none", mec="#9467bd", mew=2)
        ax.set(
            xlim=(size * i + 0.5 - 0.6, size * i + size + 0.5 + 0.6),
            ylim=(size * j + 0.5 - 0.6, size * j + size + 0.5 + 0.6),
            title=f"option {k + 1} in area {area}",
        )
        ax.set_xticks(range(size * i + 1, size * i + size + 1))
        ax.set_yticks(range(size * j + 1, size * j + size + 1))
    for ax in axes[opts.n_policies :]:
        ax.set_axis_off()
    sub[1].suptitle(f"The {opts.n_policies} option policies of area {area}")
    fig.suptitle(f"Fig. 8: settings of option (trial {trial.index}, {opts.n_options} options)")
    return fig


def _option_layer(ax, room, trial, k, area, size, width=0.012):
    """Arrows of option policy ``k`` over one area (or all nine if ``area`` is None)."""
    opts = trial.options
    src = trial.option_sources[k].room
    local_obstacles = {(int(x), int(y)) for x, y in src.obstacles}
    cells, random_cells = [], []
    for x in range(1, room.size + 1):
        for y in range(1, room.size + 1):
            s = room.state(x, y)
            if area is not None and opts.area[s] != area:
                continue
            if opts.local_goal[s]:
                continue  # no option is available at the local goal (SPEC §5)
            cells.append((x, y))
            if ((x - 1) % size + 1, (y - 1) % size + 1) in local_obstacles:
                random_cells.append((x, y))
    plot_policy(room, opts.action[k], ax, cells=cells, random_cells=random_cells, width=width)


def action_string(actions) -> str:
    """Arrows for an action sequence (UP=0 ↑, RIGHT=1 →, DOWN=2 ↓, LEFT=3 ←)."""
    return action_arrows(actions)


# ---------------------------------------------------------------------------------------
# Where the learners explore (Sec. III, IV-B; not a figure of the paper)
# ---------------------------------------------------------------------------------------
def plot_visit_maps(
    room: Room,
    counts,
    labels,
    *,
    title: str = "Actions taken in each cell",
    band: int | None = None,
    colorbar_label: str = "actions taken in the cell",
):
    """One map of ``room`` per learner, each cell coloured by how often an action was taken
    in it (log colour scale shared by the panels; cells never acted in are white), with the
    obstacles, walls, start and goal of :func:`plot_room` drawn on top (x right, y up, as
    Fig. 6).

    Parameters
        room: the test room.
        counts: ``[panel, state]`` or ``[panel, state, action]`` (summed over actions),
            e.g. :func:`skillpaper.exploration.visit_counts` of one trial divided by its
            experiments.
        labels: one panel title per row of ``counts``.
        band: if given, dashed lines bound the cells with ``|x - y| <= band`` (the band
            around the start-goal diagonal of
            :func:`skillpaper.exploration.diagonal_band`).

    Returns
        the Figure.
    """
    from matplotlib import colormaps
    from matplotlib.colors import LogNorm

    counts = np.asarray(counts, dtype=float)
    if counts.ndim == 3:
        counts = counts.sum(axis=2)
    labels = list(labels)
    if counts.ndim != 2 or counts.shape[0] != len(labels):
        raise ValueError(f"counts of shape {counts.shape} need one row per label ({len(labels)})")
    positive = counts[counts > 0]
    if positive.size == 0:
        raise ValueError("counts has no positive entry to draw")
    norm = LogNorm(vmin=positive.min(), vmax=positive.max())
    cmap = colormaps["magma"].with_extremes(bad="white")  # no green: obstacles stay visible
    n, w = room.size, room.width
    fig = Figure(figsize=(4.4 * len(labels) + 1.2, 5.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(labels)))
    for k, (ax, label) in enumerate(zip(axes, labels, strict=True)):
        grid = np.ma.masked_less_equal(counts[k].reshape(w, w), 0)  # [y, x]
        image = ax.imshow(
            grid, origin="lower", extent=(-0.5, w - 0.5, -0.5, w - 0.5), cmap=cmap,
            norm=norm, interpolation="nearest", zorder=0,
        )  # fmt: skip
        plot_room(room, ax, title=label, legend="below" if k == 0 else False)
        if band is not None:
            for sign in (-1, 1):
                x = np.array([0.5, n + 0.5])
                ax.plot(x, x + sign * (band + 0.5), color="w", ls="--", lw=1.0)
                ax.plot(x, x + sign * (band + 0.5), color="k", ls=":", lw=1.0)
            ax.set(xlim=(-0.5, n + 1.5), ylim=(-0.5, n + 1.5))
    fig.colorbar(image, ax=list(axes), label=colorbar_label, shrink=0.8)
    fig.suptitle(title)
    return fig
