"""skillpaper.book.rooms_figures: the four-rooms curves (four curves a panel), the learning
panels (one line per option set and goal, at the values drawn) and the value panels (one disk
per cell of positive value)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import synthetic_rooms_study
from matplotlib.patches import Circle

from skillpaper.analysis import rooms_example as rx
from skillpaper.analysis.rooms_example import OPTION_SETS
from skillpaper.book.rooms_figures import SET_COLORS, learning_panels, value_panels


def test_stronger_text_and_the_four_rooms_figure_has_four_curves_a_panel():
    from skillpaper.book.rooms_figures import four_rooms_curves
    from skillpaper.book.verdicts.rooms_page import stronger_text

    assert stronger_text({"1": True, "2": True, "3": True}) == "claims 1, 2 and 3"
    assert stronger_text({"1": False, "2": True, "3": False}) == "claim 2"
    assert stronger_text({"1": False, "2": False, "3": False}) == "no claim"
    rng = np.random.default_rng(2)
    study = synthetic_rooms_study(rng, {"proposed": 10, "options": 20, "q_learning": 30,
                                   "macro_actions": 15})  # fmt: skip
    for skills in rx.SKILL_SETS:
        fig = four_rooms_curves(study, skills)
        panels = [ax for ax in fig.axes if ax.lines]
        assert len(panels) == 4 and all(len(ax.lines) <= 4 for ax in panels)
        assert all(skills_mark in " ".join(ln.get_label() for ln in panels[0].lines)
                   for skills_mark in ("Q-learning", "↘" if skills == "down_right" else "↗"))  # fmt: skip
    with pytest.raises(ValueError, match="skills"):
        four_rooms_curves(study, "left")


def test_learning_panels_draw_one_line_per_option_set_and_goal():
    """Constant curves, a different level per (option set, goal): each panel is one goal, each
    line one option set in its colour, at its own level, smoothed to 100 + 20 points."""
    level = {(o, g): 10.0 * (i + 1) + (5.0 if g == "G2" else 0.0)
             for i, o in enumerate(OPTION_SETS) for g in ("G1", "G2")}  # fmt: skip
    fig = learning_panels({k: np.full((2, 300), v) for k, v in level.items()}, title="t")
    panels = [ax for ax in fig.axes if ax.lines]
    assert [ax.get_title() for ax in panels] == ["goal G1", "goal G2"]
    for ax, goal in zip(panels, ("G1", "G2"), strict=True):
        assert [ln.get_label() for ln in ax.lines] == list(OPTION_SETS)
        for ln, o in zip(ax.lines, OPTION_SETS, strict=True):
            assert ln.get_color() == SET_COLORS[o]
            assert len(ln.get_ydata()) == 120 and np.all(ln.get_ydata() == level[o, goal])


def test_value_panels_draw_a_disk_per_cell_of_positive_value():
    from matplotlib.colors import to_rgba

    run = rx.planning_run("H", rx.G1, rx.with_reading(), iterations=3)
    fig = value_panels([("H", run, [0, 2]), ("H again", run, [1])])
    drawn = [ax for ax in fig.axes if ax.patches]  # the goal's outline
    assert [ax.get_title() for ax in drawn] == ["k = 0", "k = 2", "k = 1"]

    def paths(ax, color):  # the cells drawn in one colour (one collection a colour)
        return sum(len(c.get_paths()) for c in ax.collections
                   if tuple(c.get_facecolor()[0]) == to_rgba(color))  # fmt: skip

    free = run.free.astype(bool)
    for ax, k in zip(drawn, (0, 2, 1), strict=True):
        assert paths(ax, "#2b5797") == int(((run.V[k] > 0) & free).sum()), k  # the disks
        assert paths(ax, "0.35") == int((~free[: run.width**2]).sum())  # the walls
        assert sum(isinstance(p, Circle) for p in ax.patches) == 0
    assert drawn[0].get_ylabel() == "H" and drawn[2].get_ylabel() == "H again"
