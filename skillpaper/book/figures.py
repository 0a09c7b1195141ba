"""Figures of the grid world, the invariant feature, skills and options (Figs. 3, 4, 6, 7, 8).

One function per figure of the paper, each returning a :class:`matplotlib.figure.Figure`
(built without pyplot, so a notebook shows it once) with titles, labelled axes and legends:

- :func:`figure_3`, :func:`figure_4`, :func:`figure_3_4`: the constructed paths of
  :mod:`skillpaper.analysis.paths` (Sec. II) and their feature sequences.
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
from cycler import cycler
from matplotlib.collections import PatchCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from skillpaper.config import PaperConfig
from skillpaper.engine.environment import (
    ACTION_ARROWS,
    ACTION_DELTAS,
    ACTION_NAMES,
    Room,
    action_arrows,
)

__all__ = [
    "OBSTACLE_COLOR",
    "METHOD_COLORS",
    "VARIANT_COLORS",
    "BOOK_RC",
    "COLUMN_WIDTH",
    "SMALLEST_TEXT",
    "book_style",
    "variant_name",
    "add_patches",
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
    "plot_paired_trials",
    "figure_1_schematic",
    "figure_2_schematic",
    "figure_5_schematic",
]

#: Obstacles are "depicted as green box" (Sec. II).
OBSTACLE_COLOR = "#4daf4a"

#: One colour per learner in every figure of the book (Okabe-Ito, colour-blind safe).
METHOD_COLORS = {
    "q_learning": "#0072B2",
    "options": "#E69F00",
    "proposed": "#009E73",
}

#: Colours of the variants of a sweep, in the order a panel uses them: the Okabe-Ito colours
#: the learners do not use (vermilion, black, reddish purple, sky blue), then three of Paul
#: Tol's. The first four differ in hue and lightness for every common colour-vision
#: deficiency, and none is a learner's colour, so a colour means one thing on every figure. A
#: panel draws at most four curves.
VARIANT_COLORS = ("#D55E00", "#000000", "#CC79A7", "#56B4E9", "#882255", "#999933", "#DDCC77")

#: Colours of the two paths of Figs. 3-4, the paper's "red" and "blue" lines: a red and a
#: blue that read as those words (Paul Tol's "vibrant" red and blue).
RED, BLUE = "#CC3311", "#0077BB"

#: Arrows of a policy (Fig. 8): dark blue.
POLICY_COLOR = "#332288"

#: Colour of the local goals and area numbers of Fig. 8 (purple).
AREA_COLOR = "#7B3294"

#: Width in inches of a figure that fills the book's column.
COLUMN_WIDTH = 6.4

#: Smallest text of a figure, in points. A figure COLUMN_WIDTH wide is shown at its natural
#: width (614 px) in the 1280-px page, where 11 pt is 14.7 px (92 % of the 16-px body text),
#: and at about 360 px in a 390-px phone's column, where 11 pt is 8.6 px.
SMALLEST_TEXT = 11

#: Matplotlib settings of the book's figures: drawn for the column (:data:`COLUMN_WIDTH`),
#: no text smaller than :data:`SMALLEST_TEXT` (mathtext's sub- and superscripts aside).
BOOK_RC = {
    "figure.figsize": (COLUMN_WIDTH, 4.0),
    "font.size": SMALLEST_TEXT,
    "axes.titlesize": 12,
    "axes.labelsize": SMALLEST_TEXT,
    "xtick.labelsize": SMALLEST_TEXT,
    "ytick.labelsize": SMALLEST_TEXT,
    "legend.fontsize": SMALLEST_TEXT,
    "legend.title_fontsize": SMALLEST_TEXT,
    "figure.titlesize": 12.5,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "svg.fonttype": "none",
    "axes.prop_cycle": cycler(color=list(VARIANT_COLORS)),
    "font.family": ["DejaVu Sans", "sans-serif"],
}


#: Reader's names of the alternatives the book runs (:func:`variant_name`); a setting not
#: listed is shown as ``field = value``.
VARIANT_NAMES = {
    ("reward_rule", "exclusive"): "one reward per step (exclusive)",
    ("odometer_origin", "skill_start"): "odometer from the skill's start",
    ("odometer_metric", "manhattan"): "Manhattan odometer",
    ("feature_split", "ceil"): "half point rounded up",
    ("skill_acceptance", "shortest"): "skills accepted on a shortest path",
    ("skill_acceptance", "no_revisit"): "skills accepted without a revisit",
    ("goal_placement", "random"): "goal placed at random",
    ("feature_form", "squared"): "M without the square root",
    ("skill_source", "random"): "random skills (M_Λ kept)",
    ("skill_source", "other_goal"): "skills for another goal",
    ("option_termination", "area_exit"): "options end only on leaving the area",
    ("options_share_rooms", False): "options from other rooms than the skills",
    ("skill_execution", "until_deviation"): "skill ends at a deviation",
    ("cut_short_intrinsic", "zero"): "no intrinsic reward when cut short",
    ("skill_value_extrinsic", False): "without R_Λ in eq. (5)",
    ("skill_value_bootstrap", False): "without the bootstrap of eq. (5)",
    ("singular_handling", "ridge"): "ridge inverse",
}

#: Names of variants that change several settings at once.
_COMBINED_NAMES = {
    frozenset({("skill_value_extrinsic", False), ("skill_value_bootstrap", False)}):
        "neither R_Λ nor bootstrap in eq. (5)",
}  # fmt: skip

#: Symbols of numeric settings in :func:`variant_name`.
_SYMBOLS = {
    "beta": "β", "rho": "ρ", "r_p": "rₚ", "n_obstacles": "obstacles", "n_skills": "skills",
    "ridge_eps": "ε", "pinv_rcond": "pinv cut-off", "skill_episodes": "acquisition episodes",
    "tau_episode_origin": "first episode of the τ schedule",
}  # fmt: skip


def variant_name(changes) -> str:
    """A reader's name for a variant given as its changes to :class:`PaperConfig`, e.g.
    ``{"rho": 1.0}`` -> ``"ρ = 1"``, ``{}`` -> ``"paper's setting"`` (never a raw config
    string such as ``skill_value_extrinsic=False``)."""
    if not changes:
        return "paper's setting"
    items = frozenset(changes.items())
    if items in _COMBINED_NAMES:
        return _COMBINED_NAMES[items]
    parts = []
    for field, value in changes.items():
        if (field, value) in VARIANT_NAMES:
            parts.append(VARIANT_NAMES[field, value])
        elif isinstance(value, float | int) and not isinstance(value, bool):
            parts.append(f"{_SYMBOLS.get(field, field)} = {value:g}")
        else:
            parts.append(f"{field} = {value}")
    return ", ".join(parts)


def book_style(svg: bool = True) -> None:
    """Use the book's figure settings (:data:`BOOK_RC`) and, in IPython, show figures as
    SVG (sharp at any width). Called once at the top of each chapter."""
    import matplotlib as mpl

    mpl.rcParams.update(BOOK_RC)
    if svg:
        try:
            from matplotlib_inline.backend_inline import set_matplotlib_formats
        except ImportError:  # pragma: no cover - outside Jupyter
            return
        set_matplotlib_formats("svg")


WALL_COLOR = "0.55"

#: Hatching of the cells a learner never acted in (visit maps).
NEVER_COLOR = "0.6"


def _new_axes(ax, figsize=(5.0, 5.0)):
    if ax is not None:
        return ax.figure, ax
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


def _path_cells(room: Room, path) -> np.ndarray:
    """Cells (x, y) of ``path``: a :class:`skillpaper.analysis.paths.GridPath`, a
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


def add_patches(ax, patches, **style) -> None:
    """Draw ``patches`` on ``ax`` as one collection in one ``style`` (PatchCollection
    keywords), nothing if there are none: the same picture as a patch each, without
    matplotlib's per-patch bookkeeping (seconds for a figure of many cells). The axes'
    limits are not updated: the caller sets them."""
    if patches:
        ax.add_collection(PatchCollection(patches, **style), autolim=False)


def plot_room(
    room: Room,
    ax=None,
    path=None,
    *,
    paths=(),
    title: str | None = None,
    label: str | None = None,
    color: str = RED,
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
    walls = [
        Rectangle((x - 0.5, y - 0.5), 1, 1)
        for x in range(n + 2)
        for y in range(n + 2)
        if x in (0, n + 1) or y in (0, n + 1)
    ]
    add_patches(ax, walls, color=WALL_COLOR, lw=0)
    obstacles = [Rectangle((x - 0.45, y - 0.45), 0.9, 0.9) for x, y in room.obstacles]
    add_patches(ax, obstacles, facecolor=OBSTACLE_COLOR, edgecolor="k", lw=0.5)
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
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.15), ncols=2)
    elif legend:  # True or "right"
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def plot_policy(
    room: Room,
    policy,
    ax=None,
    *,
    cells=None,
    random_cells=(),
    title: str | None = None,
    color: str = POLICY_COLOR,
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

    from skillpaper.engine.skills import feature_sequence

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
    fig = Figure(figsize=(COLUMN_WIDTH, 6.2), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    t = table["t"].to_numpy()
    ax1.plot(t, table["xi_1"], "o-", color="k", label=r"$\xi_1$ (odometer)")
    ax1.set(xlabel="reading t (0 = start cell)", ylabel=r"$\xi_1$ (cells from start)")
    ax1.set_title(r"Odometer $\xi_1$")
    ax1.legend(loc="upper left")
    bottom = np.zeros(len(t))
    for name in ACTION_NAMES:
        vals = table[f"range {name}"].to_numpy()
        ax2.bar(t, vals, bottom=bottom, width=0.7, label=f"range {name}", alpha=0.9)
        bottom = bottom + vals
    ax2.plot(t, table["xi_2"], "o-", color="k", label=r"$\xi_2$ (sum)")
    ax2.set(xlabel="reading t (0 = start cell)", ylabel="free cells (stacked readings)")
    ax2.set_ylim(0, max(8.0, float(table["xi_2"].max())) + 0.5)
    ax2.set_title(r"Range readings and $\xi_2$")
    ax2.legend(loc="upper center", bbox_to_anchor=(0.5, -0.22), ncols=3)
    fig.suptitle(title)
    return fig


# ---------------------------------------------------------------------------------------
# Figs. 3 and 4 (Sec. II)
# ---------------------------------------------------------------------------------------
def _xi_panel(ax, paths_styles, which: int, ylabel: str):
    """xi_1 or xi_2 against t, each path's half-point split (SPEC §3) marked."""
    from skillpaper.engine.invariant_feature import half_split

    for p, style in paths_styles:
        xi = p.xi
        (line,) = ax.plot(np.arange(len(xi)), xi[:, which], marker=".", **style)
        ax.axvline(half_split(len(xi)) - 0.5, color=line.get_color(), ls=":", lw=0.8)
    ax.set(xlabel="reading t", ylabel=ylabel)


def _paths_figure(room, styles, title, room_title, xi_titles):
    """The layout of Figs. 3 and 4 for the book's column: the room and its paths on top, the
    xi_1 and xi_2 sequences side by side below. ``styles``: ``(path, style)`` pairs as for
    :func:`plot_room` (``offset`` shifts a path to keep overlapping lines apart)."""
    fig = Figure(figsize=(COLUMN_WIDTH, 6.9), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=(1.3, 1))
    ax0 = top.add_subplot()
    plot_room(
        room, ax0, paths=styles, show_goal=False, title=room_title, arrows=True,
        legend="right",
    )  # fmt: skip
    ax1, ax2 = bottom.subplots(1, 2)
    plain = [(p, {k: v for k, v in st.items() if k != "offset"}) for p, st in styles]
    _xi_panel(ax1, plain, 0, r"$\xi_1$ (distance from the initial state)")
    _xi_panel(ax2, plain, 1, r"$\xi_2$ (sum of range readings)")
    ax1.set_title(xi_titles[0])
    ax2.set_title(xi_titles[1])
    bottom.legend(
        handles=[Line2D([], [], color="0.4", ls=":", lw=0.8, label=r"half-point split $\Xi_a$ | $\Xi_b$")],
        loc="outside lower center",
    )  # fmt: skip
    fig.suptitle(title)
    return fig


def figure_3(paths=None, **m_kwargs):
    """Fig. 3, "Symmetric trajectories": the red and blue paths of
    :func:`skillpaper.analysis.paths.figure_3_paths` in their room, and their xi_1 and xi_2 sequences,
    with M_1 and M_2 (eq. (1); ``m_kwargs`` go to :func:`invariant_feature`)."""
    from skillpaper.analysis.paths import figure_3_paths

    room, red, blue = figure_3_paths() if paths is None else paths
    M1, M2 = red.M(**m_kwargs), blue.M(**m_kwargs)
    styles = [
        (red, {"color": RED, "label": f"red path\n$M_1$ = {M1:.3f}", "offset": -0.08}),
        (blue, {"color": BLUE, "label": f"blue path\n$M_2$ = {M2:.3f}", "offset": 0.08}),
    ]
    return _paths_figure(
        room, styles, "Fig. 3: symmetric trajectories", "Room and paths",
        (r"$\xi_1$: equal", r"$\xi_2$: $\xi_2^{blue} = 2\,\xi_2^{red} - 8$"),
    )  # fmt: skip


def figure_4(paths=None, no_walk=None, **m_kwargs):
    """Fig. 4, "Asymmetric trajectories": the shorter (red dashed, M_4) and longer (blue
    dashed, M_3) walk-around paths of :func:`skillpaper.analysis.paths.figure_4_paths`, the
    no-walk-around red path of Fig. 3 (M_1) faint, and their xi_1 and xi_2 sequences."""
    from skillpaper.analysis.paths import figure_3_paths, figure_4_paths

    room, shorter, longer = figure_4_paths() if paths is None else paths
    red = figure_3_paths()[1] if no_walk is None else no_walk
    M1, M3, M4 = red.M(**m_kwargs), longer.M(**m_kwargs), shorter.M(**m_kwargs)
    styles = [
        (red, {"color": "0.6", "lw": 1.2, "label": f"no walk-around\n$M_1$ = {M1:.3f}"}),
        (shorter, {"color": RED, "ls": "--", "label": f"shorter\n$M_4$ = {M4:.3f}"}),
        (longer, {"color": BLUE, "ls": "--", "label": f"longer\n$M_3$ = {M3:.3f}"}),
    ]
    offsets = (0.0, -0.08, 0.08)
    drawn = [(p, st | {"offset": o}) for (p, st), o in zip(styles, offsets, strict=True)]
    return _paths_figure(
        room, drawn, "Fig. 4: asymmetric trajectories with a walk-around",
        "Room and walk-around paths", (r"$\xi_1$", r"$\xi_2$"),
    )  # fmt: skip


def figure_3_4(**m_kwargs):
    """Figs. 3 and 4 one above the other: the two rooms with their paths and M values."""
    from skillpaper.analysis.paths import figure_3_paths, figure_4_paths

    room, red, blue = figure_3_paths()
    _, shorter, longer = figure_4_paths()
    M = {k: p.M(**m_kwargs) for k, p in (("1", red), ("2", blue), ("3", longer), ("4", shorter))}
    fig = Figure(figsize=(COLUMN_WIDTH, 11.0), layout="constrained")
    ax0, ax1 = fig.subplots(2, 1)
    fig3 = [
        (red, {"color": RED, "offset": -0.08, "label": f"red, $M_1$ = {M['1']:.3f}"}),
        (blue, {"color": BLUE, "offset": 0.08, "label": f"blue, $M_2$ = {M['2']:.3f}"}),
    ]
    fig4 = [
        (shorter, {"color": RED, "ls": "--", "offset": -0.08,
                   "label": f"shorter, $M_4$ = {M['4']:.3f}"}),
        (longer, {"color": BLUE, "ls": "--", "offset": 0.08,
                  "label": f"longer, $M_3$ = {M['3']:.3f}"}),
    ]  # fmt: skip
    plot_room(room, ax0, paths=fig3, show_goal=False, legend="right")
    ax0.set_title("Fig. 3: symmetric trajectories")
    plot_room(room, ax1, paths=fig4, show_goal=False, legend="right")
    ax1.set_title("Fig. 4: asymmetric trajectories")
    return fig


def plot_m_magnitudes(table, paper_values=None, ax=None, title=None):
    """M under each variant of eq. (1) (a box per variant, from
    :func:`skillpaper.analysis.paths.m_table`), on a log axis, with the magnitudes the paper prints
    (Sec. II) as horizontal lines. Returns the Figure."""
    from skillpaper.analysis.paths import PAPER_M

    paper_values = PAPER_M if paper_values is None else paper_values
    fig, ax = _new_axes(ax, figsize=(COLUMN_WIDTH, 4.8))
    variants = list(dict.fromkeys(table["variant"]))
    data = [np.maximum(table.loc[table["variant"] == v, "M"].to_numpy(), 1e-3) for v in variants]
    ax.boxplot(data, orientation="horizontal", whis=(0, 100), widths=0.6)
    ax.set_yticks(np.arange(1, len(variants) + 1), variants)
    ax.set_xscale("log")
    for name, val in sorted(paper_values.items(), key=lambda kv: kv[1]):
        if name == "M2":
            continue
        ax.axvline(abs(val), color=RED, ls=":", lw=1)
        ax.text(
            abs(val), len(variants) + 0.6, f"|{name}| = {abs(val):g}", color=RED,
            rotation=90, ha="center", va="bottom", fontsize=SMALLEST_TEXT,
        )  # fmt: skip
    ax.set_ylim(0.4, len(variants) + 3.0)
    ax.plot([], [], color=RED, ls=":", label="magnitudes printed in the paper (Sec. II)")
    ax.set(xlabel="M (log scale; whiskers: min to max)", ylabel="variant of eq. (1)")
    ax.set_title(title or "Range of M over random grid paths")
    ax.legend(loc="upper left")
    return fig


# ---------------------------------------------------------------------------------------
# Figs. 6, 7 (Sec. IV-A)
# ---------------------------------------------------------------------------------------
def _default_trial(trial):
    if trial is not None:
        return trial
    from skillpaper.config import PaperConfig
    from skillpaper.engine.protocol import prepare_trial

    return prepare_trial(PaperConfig(), 0, 0)


def figure_6(trial=None, shortest_path: bool = False):
    """Fig. 6, "Example of task": the test room of a trial (default: trial 0 of seed 0) with
    its start (1, 1) (circle), destination (15, 15) (star) and obstacles; optionally a BFS
    shortest path."""
    trial = _default_trial(trial)
    room = trial.room
    fig = Figure(figsize=(COLUMN_WIDTH, 4.8), layout="constrained")
    ax = fig.add_subplot()
    path = None
    if shortest_path:
        path = shortest_path_cells(room)
    plot_room(
        room, ax, path=path, label=f"a shortest path ({trial.shortest_path} moves)",
        color="0.15", linestyle=":",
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
        skill.room, ax, path=skill, label=f"skill {arrows}", color=RED, arrows=True,
        title=f"Fig. 7: acquisition room, skill {index + 1}\n"
        f"$T_\\Lambda$ = {skill.length}, $M_\\Lambda$ = {skill.M:.3f}",
    )  # fmt: skip
    return fig


def plot_skills(skills, ncols: int = 3, title: str = "Skills of a trial (Fig. 7 style)"):
    """Small multiples in the style of Fig. 7: each skill's acquisition room and path, with
    its actions, T_Lambda, M_Lambda and acquisition episodes. Returns the Figure."""
    n = len(skills)
    ncols = min(ncols, n)
    nrows = -(-n // ncols)
    fig = Figure(figsize=(COLUMN_WIDTH, COLUMN_WIDTH / ncols * 1.3 * nrows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrows, ncols)).ravel()
    for k, (ax, sk) in enumerate(zip(axes, skills, strict=False)):
        arrows = action_string(sk.actions)
        plot_room(
            sk.room, ax, path=sk, color=RED, arrows=True, legend=False,
            label="skill path",
            title=f"skill {k + 1}: {arrows}\n$T_\\Lambda$={sk.length}, "
            f"$M_\\Lambda$={sk.M:.2f}",
        )  # fmt: skip
    for ax in axes[n:]:
        ax.set_axis_off()
    if n < len(axes):  # the legend in the first empty panel
        axes[n].legend(
            handles=axes[0].get_legend_handles_labels()[0]
            + [Patch(facecolor=OBSTACLE_COLOR, edgecolor="k", lw=0.5, label="obstacle")],
            labels=["skill path", "obstacle"],
            loc="center",
        )
    fig.suptitle(title)
    return fig


def plot_skill_distribution(skill_M, skill_lengths, title=None, shortest: int | None = None):
    """Histograms of M_Lambda and T_Lambda over every skill of every trial
    (``skill_M[trial, skill]``, ``skill_lengths[trial, skill]``), the bar of the shortest
    possible length ``shortest`` labelled (default :attr:`PaperConfig.skill_length
    <skillpaper.config.PaperConfig.skill_length>` of the paper's settings: 8 moves from
    (1, 1) to (5, 5)). Returns the Figure."""
    shortest = PaperConfig().skill_length if shortest is None else int(shortest)
    M = np.asarray(skill_M, dtype=float).ravel()
    T = np.asarray(skill_lengths).ravel()
    fig = Figure(figsize=(COLUMN_WIDTH, 3.4), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    ax1.hist(M, bins=30, color="0.35", edgecolor="w")
    ax1.set(xlabel=r"$M_\Lambda$", ylabel="skills", title=r"Invariant feature $M_\Lambda$")
    lengths, counts = np.unique(T, return_counts=True)
    ax2.bar(lengths, counts, width=0.8, color="0.35")
    lo = min(shortest, int(lengths.min()))
    ax2.set_xticks(np.arange(lo, lengths.max() + 1, max(1, -(-(int(lengths.max()) - lo) // 6))))
    at_shortest = int(counts[lengths == shortest].sum())
    ax2.set_xlim(shortest - 1.5, max(float(lengths.max()), shortest + 3.0) + 0.5)
    ax2.set_ylim(0, 1.3 * counts.max())
    ax2.annotate(
        f"{shortest} = shortest possible", (shortest, at_shortest),
        xytext=(shortest, at_shortest + 0.12 * counts.max()), ha="left",
        va="bottom", arrowprops={"arrowstyle": "-", "color": "0.3"},
    )  # fmt: skip
    ax2.set(xlabel=r"$T_\Lambda$ (actions)", ylabel="skills", title=r"Length $T_\Lambda$")
    n_trials = np.asarray(skill_M).shape[0] if np.ndim(skill_M) == 2 else None
    fig.suptitle(title or f"{M.size} skills of {n_trials} trials")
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
    fig = Figure(figsize=(COLUMN_WIDTH, 10.6), layout="constrained")
    sub = fig.subfigures(2, 1, height_ratios=(1.25, 1))
    ax0 = sub[0].add_subplot()
    goals = [(size * i + size, size * j + size) for j in range(3) for i in range(3)]
    _option_layer(ax0, room, trial, option, None, size, width=0.005)
    plot_room(
        room, ax0, areas=size, legend=False,
        title=f"Nine areas (index 3j + i)\noption policy {option + 1} in every area",
    )  # fmt: skip
    gx, gy = np.array(goals).T
    ax0.plot(gx, gy, "s", ms=9, mfc="none", mec=AREA_COLOR, mew=2)
    for k, (x, y) in enumerate(goals):
        ax0.text(
            x - size + 0.6, y - 0.4, f"{k}", fontsize=14, weight="bold", color=AREA_COLOR,
            ha="center", va="center", zorder=5,
            bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": AREA_COLOR},
        )  # fmt: skip
    ax0.legend(
        handles=[
            Patch(facecolor=OBSTACLE_COLOR, edgecolor="k", lw=0.5, label="obstacle"),
            Line2D([], [], marker="s", ls="", mfc="none", mec=AREA_COLOR, mew=2, label="local goal"),
            Line2D([], [], marker=r"$\rightarrow$", ls="", color=POLICY_COLOR, label="option action"),
            Line2D([], [], marker=r"$\rightarrow$", ls="", color="0.6", label="random action"),
        ],
        loc="upper left", bbox_to_anchor=(1.02, 1.0), ncols=1,
    )  # fmt: skip
    axes = sub[1].subplots(2, 3).ravel()
    i, j = area % 3, area // 3
    for k in range(opts.n_policies):
        ax = axes[k]
        _option_layer(ax, room, trial, k, area, size)
        plot_room(room, ax, legend=False, show_start=False, show_goal=False)
        ax.plot(*goals[area], "s", ms=9, mfc="none", mec=AREA_COLOR, mew=2)
        ax.set(
            xlim=(size * i + 0.5 - 0.6, size * i + size + 0.5 + 0.6),
            ylim=(size * j + 0.5 - 0.6, size * j + size + 0.5 + 0.6),
            title=f"option {k + 1}",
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
    ncols: int = 2,
):
    """One map of ``room`` per learner, each cell coloured by how often an action was taken
    in it (a colour-blind-safe sequential map, light blue for few to dark blue for many, on a
    log scale shared by the panels; cells never acted in are hatched grey), with the
    obstacles, walls, start and goal of :func:`plot_room` drawn on top (x right, y up, as
    Fig. 6).

    Parameters
        room: the test room.
        counts: ``[panel, state]`` or ``[panel, state, action]`` (summed over actions),
            e.g. :func:`skillpaper.analysis.exploration.visit_counts` of one trial divided by its
            experiments.
        labels: one panel title per row of ``counts``.
        band: if given, dashed lines bound the cells with ``|x - y| <= band`` (the band
            around the start-goal diagonal of
            :func:`skillpaper.analysis.exploration.diagonal_band`).
        ncols: maps per row (two fit the book's column).

    Returns
        the Figure.
    """
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap, LogNorm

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
    # light (few) to dark (many) blue: no green, so obstacles stay visible; the lightest end is
    # cut off, so that the least-visited cell is still clearly not the "never" hatching
    cmap = ListedColormap(colormaps["Blues"](np.linspace(0.22, 1.0, 256))).with_extremes(
        bad=(0, 0, 0, 0)
    )
    n, w = room.size, room.width
    ncols = max(1, min(ncols, len(labels)))
    nrows = -(-len(labels) // ncols)
    width = COLUMN_WIDTH if ncols > 1 else min(COLUMN_WIDTH, 5.6)
    fig = Figure(figsize=(width, (width / ncols + 0.5) * nrows + 0.4), layout="constrained")
    grid_axes = np.atleast_1d(fig.subplots(nrows, ncols)).ravel()
    axes = grid_axes[: len(labels)]
    for ax in grid_axes[len(labels) :]:
        ax.set_axis_off()
    for k, (ax, label) in enumerate(zip(axes, labels, strict=True)):
        grid = np.ma.masked_less_equal(counts[k].reshape(w, w), 0)  # [y, x]
        # under the map, seen where a cell was never acted in
        never = Rectangle((0.5, 0.5), n, n, fc="0.93", ec=NEVER_COLOR, hatch="////", lw=0)
        ax.add_patch(never).set_zorder(-1)
        image = ax.imshow(
            grid, origin="lower", extent=(-0.5, w - 0.5, -0.5, w - 0.5), cmap=cmap,
            norm=norm, interpolation="nearest", zorder=0,
        )  # fmt: skip
        plot_room(room, ax, title=label, legend=False)
        if band is not None:
            for sign in (-1, 1):
                x = np.array([0.5, n + 0.5])
                ax.plot(x, x + sign * (band + 0.5), color="w", ls="--", lw=1.0)
                ax.plot(x, x + sign * (band + 0.5), color="k", ls=":", lw=1.0)
            ax.set(xlim=(-0.5, n + 1.5), ylim=(-0.5, n + 1.5))
    handles = [
        Patch(facecolor=OBSTACLE_COLOR, edgecolor="k", lw=0.5, label="obstacle"),
        Patch(facecolor="0.93", edgecolor=NEVER_COLOR, hatch="////", lw=0, label="never acted in"),
        Line2D([], [], marker="o", ls="", ms=9, mfc="none", mec="k", mew=2, label="start"),
        Line2D([], [], marker="*", ls="", ms=12, color="gold", mec="k", label="goal"),
    ]
    if len(grid_axes) > len(labels):  # colour bar and legend in the first empty panel
        spare = grid_axes[len(labels)]
        cax = spare.inset_axes((0.05, 0.72, 0.9, 0.08))
        fig.colorbar(image, cax=cax, orientation="horizontal", label=colorbar_label)
        spare.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0.05))
    else:
        fig.colorbar(image, ax=list(axes), label=colorbar_label, shrink=0.8, location="bottom")
        fig.legend(handles=handles, loc="outside lower center", ncols=2)
    fig.suptitle(title)
    return fig


# ---------------------------------------------------------------------------------------
# The tested statistic (Sec. IV-B, SPEC §8; not a figure of the paper)
# ---------------------------------------------------------------------------------------
def plot_paired_trials(statistic, methods, *, ylabel="mean steps per episode", title=None):
    """The statistic of the paired t-tests, one point per trial and method
    (``statistic[method, trial]``, e.g. :func:`skillpaper.analysis.stats.trial_statistic`), with the
    points of one trial joined across the methods (the pairing), and each method's mean over
    trials as a bar. ``methods``: the method names, in the order of the rows. Returns the
    Figure."""
    from .presentation import METHOD_LABELS

    stat = np.asarray(statistic, dtype=float)
    if stat.ndim != 2 or stat.shape[0] != len(methods):
        raise ValueError(f"statistic of shape {stat.shape} needs one row per method {methods}")
    fig = Figure(figsize=(COLUMN_WIDTH, 4.4), layout="constrained")
    ax = fig.add_subplot()
    x = np.arange(len(methods))
    for trial in range(stat.shape[1]):
        ax.plot(x, stat[:, trial], color="0.6", lw=0.8, alpha=0.7, zorder=1)
    for k, m in enumerate(methods):
        color = METHOD_COLORS.get(m, "0.3")
        ax.scatter(np.full(stat.shape[1], x[k]), stat[k], s=22, color=color, zorder=2,
                   edgecolor="w", linewidth=0.5)  # fmt: skip
        ax.hlines(stat[k].mean(), x[k] - 0.28, x[k] + 0.28, color=color, lw=3, zorder=3)
    ax.plot([], [], color="0.6", lw=0.8, label=f"one trial ({stat.shape[1]} in all)")
    ax.plot([], [], color="0.2", lw=3, label="mean over trials")
    ax.set_xticks(x, [METHOD_LABELS.get(m, m) for m in methods])
    ax.set(xlabel="method", ylabel=ylabel, ylim=(0, None), xlim=(-0.5, len(methods) - 0.5))
    ax.set_title(title or "The paired statistic: each trial's mean steps, by method")
    fig.legend(loc="outside lower center", ncols=2)
    return fig


# ---------------------------------------------------------------------------------------
# Schematics of the paper's Figs. 1, 2 and 5 (Sec. I-III)
# ---------------------------------------------------------------------------------------
def _box(ax, xy, w, h, text, face="white", edge="0.2", size=11, weight="normal"):
    from matplotlib.patches import FancyBboxPatch

    ax.add_patch(
        FancyBboxPatch(
            (xy[0] - w / 2, xy[1] - h / 2), w, h, boxstyle="round,pad=0.02,rounding_size=0.04",
            facecolor=face, edgecolor=edge, lw=1.2,
        )
    )  # fmt: skip
    ax.text(xy[0], xy[1], text, ha="center", va="center", fontsize=size, weight=weight)


def _arrow(
    ax, a, b, text=None, color="0.2", offset=(0.0, 0.0), style="-|>", rad=0.0, size=SMALLEST_TEXT
):
    from matplotlib.patches import FancyArrowPatch

    ax.add_patch(
        FancyArrowPatch(
            a, b, arrowstyle=style, mutation_scale=14, color=color, lw=1.4,
            connectionstyle=f"arc3,rad={rad}", shrinkA=2, shrinkB=2,
        )
    )  # fmt: skip
    if text:
        mid = ((a[0] + b[0]) / 2 + offset[0], (a[1] + b[1]) / 2 + offset[1])
        ax.text(*mid, text, ha="center", va="center", fontsize=size, color=color,
                bbox={"facecolor": "white", "edgecolor": "none", "pad": 1.0})  # fmt: skip


def figure_1_schematic(config=None):
    """A schematic of the paper's Fig. 1, "Framework of proposed method" (Sec. I-A, III):
    the action value Q(s, a) learned by Q-learning (eq. (4)) from the extrinsic reward, the
    skill value Q_Lambda(s, Lambda) learned in the SMDP sense (eq. (5)) from the intrinsic
    reward (eq. (7)), the skill's discounted extrinsic reward R_Lambda (eq. (6)) and Q, and
    the bias of eq. (8) from Q_Lambda on the soft-max choice of actions. The parameters shown
    are ``config``'s (default: the paper's). Our drawing: the paper's figure is not
    available to us, only its caption and the text around it."""
    from skillpaper.config import PaperConfig

    cfg = PaperConfig() if config is None else config
    fig = Figure(figsize=(COLUMN_WIDTH, 5.8), layout="constrained")
    ax = fig.add_subplot()
    ax.set(xlim=(0, 10), ylim=(0, 7.6), aspect="equal")
    ax.set_axis_off()
    green = METHOD_COLORS["proposed"]
    _box(ax, (5.2, 0.7), 9.2, 1.0, "environment: the test room (Sec. IV-A)", face="#F2F2F2")
    _box(ax, (2.7, 3.3), 3.4, 1.2, "action value $Q(s, a)$\nQ-learning, eq. (4)", face="#DDEEFF")
    _box(
        ax, (7.7, 3.3), 3.8, 1.2, "skill value $Q_\\Lambda(s, \\Lambda)$\nSMDP, eq. (5)",
        face="#DDF2EA",
    )  # fmt: skip
    _box(
        ax, (2.7, 6.5), 3.4, 1.2,
        f"soft-max choice of $a$\n$\\tau = {cfg.tau0:g}\\,e^{{-e/{cfg.tau_decay:g}}}$",
    )  # fmt: skip
    _box(
        ax, (7.7, 6.5), 3.8, 1.2,
        f"{cfg.n_skills} skills $\\Lambda = (A_\\Lambda, M_\\Lambda)$\nfrom past tasks",
        face="#FFF5D6",
    )  # fmt: skip
    _arrow(ax, (2.7, 3.9), (2.7, 5.9), "values")
    _arrow(ax, (5.8, 6.5), (4.4, 6.5), "skill's action\n$a_\\Lambda(t_\\Lambda)$", offset=(0, 0.6))
    _arrow(
        ax, (5.8, 3.9), (4.4, 5.9), f"bias, eq. (8)\n$\\beta$ = {cfg.beta:g}", color=green,
        offset=(0.35, -0.1),
    )  # fmt: skip
    _arrow(ax, (7.7, 5.9), (7.7, 3.9), "$M_\\Lambda$, $T_\\Lambda$")
    _arrow(ax, (4.4, 3.3), (5.8, 3.3), "max $Q$ where\nthe skill ends", offset=(0, 0.5))
    _arrow(ax, (0.7, 6.5), (0.7, 1.2))
    _arrow(ax, (1.0, 6.5), (0.7, 6.5), style="-")
    ax.text(0.5, 4.7, "action $a$", rotation=90, ha="center", va="center", fontsize=SMALLEST_TEXT)
    _arrow(ax, (2.7, 1.2), (2.7, 2.7), "$r^{ext}$, next state")
    _arrow(
        ax, (7.7, 1.2), (7.7, 2.7),
        f"$r^{{int}}$ (eq. (7), $\\rho$ = {cfg.rho:g}), $R_\\Lambda$ (eq. (6))",
    )  # fmt: skip
    ax.set_title("How the proposed method learns (after the paper's Fig. 1)")
    return fig


def figure_2_schematic(length: int = 8, sensor_range: int = 2):
    """A schematic of the paper's Fig. 2, "Identifiable experiences accompanied by skill
    execution" (Sec. II): a robot follows a wall on its left, and a second one the mirror
    image, a wall on its right. The range readings differ direction by direction, but the
    feature vector xi = (distance from the start, sum of the range readings) of the two runs
    is the same, so eq. (1) cannot tell them apart: the two experiences are identified. Drawn
    from the package's own rooms, sensors and feature (:class:`Room`,
    :func:`skillpaper.analysis.paths.make_path`); our drawing of the paper's example."""
    from skillpaper.analysis.paths import make_path
    from skillpaper.engine.environment import RIGHT

    n = length + 5
    wall_left = [(x, 4) for x in range(2, length + 4)]  # above the first corridor
    wall_right = [(x, n - 3) for x in range(2, length + 4)]  # below the second one
    room = Room(n, np.array(wall_left + wall_right), start=(2, 3), sensor_range=sensor_range)
    left = make_path(room, (2, 3), [RIGHT] * length, "wall on the left")
    right = make_path(room, (2, n - 2), [RIGHT] * length, "wall on the right")
    fig = Figure(figsize=(COLUMN_WIDTH, 6.4), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=(1.25, 1))
    ax0 = top.add_subplot()
    plot_room(
        room, ax0, paths=[
            (left, {"color": RED, "label": f"wall on the left: M = {left.M():.3f}"}),
            (right, {"color": BLUE, "label": f"wall on the right: M = {right.M():.3f}"}),
        ], show_start=False, show_goal=False, arrows=True, legend="below",
        title="Two runs along a wall, mirror images of each other",
    )  # fmt: skip
    ax1, ax2 = bottom.subplots(1, 2)
    mid = length // 2
    x = np.arange(4)
    for k, (p, color) in enumerate(((left, RED), (right, BLUE))):
        readings = room.range_readings(*p.cells[mid])
        ax1.bar(x + (k - 0.5) * 0.38, readings, width=0.38, color=color, label=p.name)
    ax1.set_xticks(x, [ACTION_ARROWS[a] for a in range(4)])
    ax1.set_xlabel("range sensor")
    ax1.set(ylabel="free cells", ylim=(0, sensor_range + 0.5),
            title=f"Readings at step {mid}: differ")  # fmt: skip
    t = np.arange(length + 1)
    for p, color, ls in ((left, RED, "-"), (right, BLUE, "--")):
        ax2.plot(t, p.xi[:, 1], color=color, ls=ls, marker=".", lw=2, label=p.name)
    ax2.set(xlabel="reading t", ylabel=r"$\xi_2$ (sum of readings)",
            title=r"$\xi_2$ (and $\xi_1$): equal", ylim=(0, 4 * sensor_range + 0.5))  # fmt: skip
    bottom.legend(*ax2.get_legend_handles_labels(), loc="outside lower center", ncols=2)
    fig.suptitle("Identifiable experiences (after the paper's Fig. 2)")
    return fig


def figure_5_schematic(config=None, skill_values=(1.0, -1.0), q_values=(-0.3, -0.1, -0.4, -0.2),
                       skill_action: int = 1, t_skill: int = 1):  # fmt: skip
    """A schematic of the paper's Fig. 5, "Relationship between action value Q(s,a) and skill
    value Q_Lambda(s,Lambda)" (Sec. III-B), computed with the package's own soft-max and the
    bias of eq. (8): for one state with action values ``q_values`` (up, right, down, left),
    the skill's action ``skill_action`` at step ``t_skill`` of the skill gets
    beta gamma^-(t-1) Q_Lambda added for that one choice. Left: the values; right: the
    selection probabilities at the initial temperature tau0, without and with the bias. One
    row per value in ``skill_values``: a positive skill value makes the skill's action likelier,
    a negative one less likely. Our drawing of the paper's figure."""
    from skillpaper.config import PaperConfig
    from skillpaper.engine.softmax import softmax_probabilities

    cfg = PaperConfig() if config is None else config
    q = np.asarray(q_values, dtype=float)
    fig = Figure(figsize=(COLUMN_WIDTH, 3.0 * len(skill_values) + 0.6), layout="constrained")
    axes = np.atleast_2d(fig.subplots(len(skill_values), 2))
    x = np.arange(4)
    names = [ACTION_ARROWS[a] for a in range(4)]
    for (ax_q, ax_p), qs in zip(axes, skill_values, strict=True):
        bias = cfg.beta * cfg.gamma ** (-(t_skill - 1)) * qs
        biased = q.copy()
        biased[skill_action] += bias
        ax_q.bar(x, q, color="#B8CFE8", edgecolor="0.3", label="$Q(s, a)$")
        ax_q.bar([skill_action], [bias], bottom=[q[skill_action]], color=METHOD_COLORS["proposed"],
                 edgecolor="0.3", alpha=0.85, label="bias of eq. (8)")  # fmt: skip
        ax_q.axhline(0, color="0.3", lw=0.8)
        ax_q.set_xticks(x, names)
        ax_q.set(ylabel="value", title=f"$Q_\\Lambda(s_\\Lambda, \\Lambda)$ = {qs:+g}: values")
        p0 = softmax_probabilities(q, cfg.tau0)
        p1 = softmax_probabilities(biased, cfg.tau0)
        ax_p.bar(x - 0.2, p0, width=0.4, color="#B8CFE8", edgecolor="0.3", label="without bias")
        ax_p.bar(x + 0.2, p1, width=0.4, color=METHOD_COLORS["proposed"], edgecolor="0.3",
                 label="with bias")  # fmt: skip
        ax_p.set_xticks(x, names)
        ax_p.set(ylabel="probability", ylim=(0, 1.15), title=f"choice at $\\tau$ = {cfg.tau0:g}")
        ax_p.annotate(
            f"{p0[skill_action]:.2f} → {p1[skill_action]:.2f}",
            (skill_action, max(p0[skill_action], p1[skill_action])),
            xytext=(0, 6), textcoords="offset points", ha="center", fontsize=SMALLEST_TEXT,
        )  # fmt: skip
    fig.legend(
        handles=[
            Patch(facecolor="#B8CFE8", edgecolor="0.3", label="$Q(s, a)$; probability without bias"),
            Patch(facecolor=METHOD_COLORS["proposed"], edgecolor="0.3", alpha=0.85,
                  label="bias of eq. (8); probability with bias"),
        ], loc="outside lower center", ncols=1,
    )  # fmt: skip
    fig.suptitle(
        f"How the skill value biases the choice of the skill's action ({ACTION_ARROWS[skill_action]}), "
        f"β = {cfg.beta:g}\n(after the paper's Fig. 5)"
    )
    return fig
