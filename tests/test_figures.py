"""Figures of Figs. 3, 4, 6, 7, 8 (skillpaper.book.figures) and the constructed paths of
Figs. 3 and 4 (skillpaper.analysis.paths, Sec. II)."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

from skillpaper import PaperConfig, Room, invariant_feature, prepare_trial
from skillpaper.analysis import paths as P
from skillpaper.book import figures as F
from skillpaper.engine.environment import LEFT


@pytest.fixture(scope="module")
def trial0():
    """Trial 0 of master seed 0 at the paper's settings (test room, five skills, 45 options)."""
    return prepare_trial(PaperConfig(), seed=0, trial=0)


@pytest.fixture
def small_room() -> Room:
    """A 5 x 5 room with obstacles (2,2), (4,3), (3,4) (x right, y up, SPEC §1)."""
    return Room(size=5, obstacles=np.array([(2, 2), (4, 3), (3, 4)]), sensor_range=2)


def _check_labelled(fig):
    """Every visible axes has a title and both axis labels."""
    assert isinstance(fig, Figure)
    visible = [ax for ax in fig.get_axes() if ax.axison]
    assert visible
    for ax in visible:
        assert ax.get_title(), "axes without a title"
        assert ax.get_xlabel() and ax.get_ylabel(), f"axes {ax.get_title()!r} lacks labels"


@pytest.mark.parametrize(
    "draw",
    [
        lambda tr: F.figure_6(tr, shortest_path=True),
        lambda tr: F.figure_7(tr.skills[0]),
        lambda tr: F.figure_8(tr, area=4),
        lambda tr: F.plot_skills(tr.skills),
        lambda tr: F.plot_sensors(F.sensor_table(tr.skills[0].room, tr.skills[0])),
        lambda tr: F.plot_skill_distribution(
            [[sk.M for sk in tr.skills]], [[sk.length for sk in tr.skills]]
        ),
        lambda tr: F.plot_room(tr.room, title="room"),
        lambda tr: F.figure_3(),
        lambda tr: F.figure_4(),
        lambda tr: F.figure_3_4(),
    ],
    ids=[
        "fig6",
        "fig7",
        "fig8",
        "skills",
        "sensors",
        "skill_dist",
        "room",
        "fig3",
        "fig4",
        "fig34",
    ],
)
def test_figure_functions_return_labelled_figures(trial0, draw):
    _check_labelled(draw(trial0))


def test_m_magnitudes_figure():
    table = P.m_table(P.random_paths(np.random.default_rng(0), 5))
    _check_labelled(F.plot_m_magnitudes(table))


def test_sensor_table_hand_computed(small_room):
    # Right along y = 1 from (1, 1): (2, 2) is an obstacle, so "up" at (2, 1) reads 0.
    table = F.sensor_table(small_room, np.array([(1, 1), (2, 1), (3, 1)]))
    assert table["range up"].tolist() == [2, 0, 2]
    assert table["range left"].tolist() == [0, 1, 2]
    assert table["xi_2"].tolist() == [4.0, 3.0, 6.0]
    assert np.allclose(table["xi_1"], [0, 1, 2])


def test_figure_3_pair_is_affinely_related_with_equal_M():
    room, red, blue = P.figure_3_paths()
    xr, xb = red.xi, blue.xi
    assert np.array_equal(xr[:, 0], xb[:, 0])  # xi_1 sequences equal
    assert not np.array_equal(xr[:, 1], xb[:, 1])  # xi_2 sequences differ
    A, c, residual = P.affine_fit(xr, xb)
    assert residual < 1e-9
    assert np.allclose(A, [[1, 0], [0, 2]]) and np.allclose(c, [0, -8])
    assert red.M() == pytest.approx(blue.M(), rel=1e-12)
    assert red.M() > 0
    # both paths are mirror images from one start, never colliding
    assert np.array_equal(P.mirror_actions(red.actions), blue.actions)
    assert tuple(red.cells[0]) == tuple(blue.cells[0]) == P.FIG3_START


def test_figure_3_M_is_invariant_under_random_affine_maps():
    _, red, _ = P.figure_3_paths()
    rng = np.random.default_rng(1)
    for _ in range(50):
        A, c = P.random_affine(rng)
        assert invariant_feature(red.xi @ A.T + c) == pytest.approx(red.M(), rel=1e-8)


def test_figure_4_paths_are_walk_arounds_of_the_figure_3_paths():
    room, red, blue = P.figure_3_paths()
    _, shorter, longer = P.figure_4_paths()
    assert shorter.length == red.length + 4 and longer.length == blue.length + 8
    # a walk-around returns to the cell it left: same end cell as the base path
    assert tuple(shorter.cells[-1]) == tuple(red.cells[-1])
    assert tuple(longer.cells[-1]) == tuple(blue.cells[-1])
    M1, M3, M4 = red.M(), longer.M(), shorter.M()
    rel = P.figure_4_relations(M1, M3, M4)
    assert rel["first"] == (abs(M1 - M3) > abs(M1 - M4))
    assert rel["second_printed"] != rel["second_numbers"] or abs(M1 - M4) == abs(M3 - M4)


def test_paper_numbers_satisfy_first_relation_but_not_the_printed_second():
    m = P.PAPER_M
    rel = P.figure_4_relations(m["M1"], m["M3"], m["M4"])
    assert rel == {"first": True, "second_printed": False, "second_numbers": True}


def test_walk_around_rejects_collisions():
    room = P.figure_3_room()
    with pytest.raises(ValueError, match="collides"):
        P.make_path(room, P.FIG3_START, [LEFT] * 8)


def test_m_variants():
    _, red, _ = P.figure_3_paths()
    xi = red.xi
    assert P.m_variant(xi, "eq. (1), pinv") == pytest.approx(invariant_feature(xi))
    assert P.m_variant(xi, "no square root, pinv") == pytest.approx(invariant_feature(xi) ** 2)
    # unnormalised covariances: sum instead of mean in eq. (3), by hand
    k = (len(xi) - 1) // 2
    a, b = xi[:k], xi[k:]
    S = (a - a.mean(0)).T @ (a - a.mean(0)) + (b - b.mean(0)).T @ (b - b.mean(0))
    d = a.mean(0) - b.mean(0)
    assert P.m_variant(xi, "unnormalised covariances, pinv") == pytest.approx(
        np.sqrt(d @ np.linalg.solve(S, d))
    )


def test_singular_example_pinv_ignores_the_step_ridge_blows_it_up():
    path = P.singular_example()
    xi = path.xi
    M_pinv = invariant_feature(xi)
    M_1d = invariant_feature(xi[:, :1])  # xi_1 alone
    assert M_pinv == pytest.approx(M_1d)
    assert invariant_feature(xi, singular_handling="ridge", ridge_eps=1e-6) > 100 * M_pinv


def test_random_paths_are_self_avoiding():
    for p in P.random_paths(np.random.default_rng(2), 5, lengths=(5, 12)):
        assert len(set(p.states.tolist())) == p.length + 1
        assert 5 <= p.length <= 12


# --- the book's figure style, palettes and reader's names ---------------------------------
def test_book_style_sets_the_column_settings():
    import matplotlib as mpl

    F.book_style(svg=False)
    assert mpl.rcParams["font.size"] >= 10 and mpl.rcParams["xtick.labelsize"] >= 10
    assert tuple(mpl.rcParams["figure.figsize"]) == (F.COLUMN_WIDTH, 4.0)
    cycle = [c["color"].upper() for c in mpl.rcParams["axes.prop_cycle"]]
    assert not set(cycle) & {c.upper() for c in F.METHOD_COLORS.values()}


def test_variant_palette_never_uses_a_methods_colour():
    methods = {c.upper() for c in F.METHOD_COLORS.values()}
    assert len(F.VARIANT_COLORS) >= 6
    assert not methods & {c.upper() for c in F.VARIANT_COLORS}
    assert F.BLUE.upper() not in methods and F.POLICY_COLOR.upper() not in methods


@pytest.mark.parametrize(
    ("changes", "name"),
    [
        ({}, "paper's setting"),
        ({"rho": 1.0}, "ρ = 1"),
        ({"beta": 0.25}, "β = 0.25"),
        ({"skill_value_extrinsic": False}, "without R_Λ in eq. (5)"),
        ({"singular_handling": "ridge", "ridge_eps": 1e-6}, "ridge inverse, ε = 1e-06"),
        ({"n_obstacles": 60}, "obstacles = 60"),
    ],
)
def test_variant_name(changes, name):
    assert F.variant_name(changes) == name


def test_every_alternative_of_a_choice_has_a_readers_name():
    """No axis label or table row shows a raw ``field=value`` of a [choice] alternative."""
    from skillpaper.config import CHOICES

    for field, values in CHOICES.items():
        default = getattr(PaperConfig(), field)
        for value in values:
            if value != default and not isinstance(value, int | float):
                assert (field, value) in F.VARIANT_NAMES, (field, value)


# --- the tested statistic and the schematics of Figs. 1, 2 and 5 -----------------------
def test_paired_trials_joins_each_trial():
    stat = np.array([[3.0, 4.0, 5.0, 6.0], [2.0, 2.5, 3.0, 3.5]])
    fig = F.plot_paired_trials(stat, ["q_learning", "proposed"])
    ax = fig.axes[0]
    joined = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == 2]
    assert len(joined) == 4  # one line per trial, across the two methods
    for line, trial in zip(joined, stat.T, strict=True):
        np.testing.assert_array_equal(line.get_ydata(), trial)
    _check_labelled(fig)
    with pytest.raises(ValueError, match="one row per method"):
        F.plot_paired_trials(stat, ["q_learning"])


def test_figure_2_runs_are_identified_by_the_feature():
    fig = F.figure_2_schematic()
    labels = fig.axes[0].get_legend_handles_labels()[1]
    m = [float(lab.rsplit("= ", 1)[1]) for lab in labels if "M =" in lab]
    assert len(m) == 2 and m[0] == pytest.approx(m[1], rel=1e-12)
    bars = [p.get_height() for p in fig.axes[1].patches]
    left, right = bars[:4], bars[4:]
    assert left != right and sum(left) == sum(right)  # readings differ, xi_2 equal


def test_figure_5_bias_raises_or_lowers_the_skill_action():
    fig = F.figure_5_schematic(skill_values=(1.0, -1.0))
    notes = [t.get_text() for ax in fig.axes for t in ax.texts if "→" in t.get_text()]
    (up0, up1), (down0, down1) = [tuple(map(float, n.split(" → "))) for n in notes]
    assert up1 > up0 and down1 < down0


def test_figure_1_schematic_names_the_equations():
    fig = F.figure_1_schematic()
    text = " ".join(t.get_text() for t in fig.axes[0].texts)
    for eq in ("eq. (4)", "eq. (5)", "eq. (6)", "eq. (7)", "eq. (8)"):
        assert eq in text
    assert "β = 0.5" in text.replace("$\\beta$", "β")


def test_figure_11_axis_shows_the_ceiling_r_p():
    """Fig. 11's reward axis runs from 0 past r_p (issue: a 1.75-1.925 axis exaggerated a 5 %
    rise); the ceiling is drawn."""
    from test_stats import claims_results

    from skillpaper.book.curves import figure_11

    res = claims_results()
    top = figure_11(res).axes[0]
    low, high = top.get_ylim()
    assert low == 0 and high >= res.config.r_p
    assert any(np.allclose(ln.get_ydata(), res.config.r_p) for ln in top.get_lines())


def test_plot_room_draws_a_wall_per_border_cell_and_an_obstacle_per_obstacle():
    from matplotlib.colors import to_rgba

    room = prepare_trial(PaperConfig(), seed=0, trial=0, with_skills=False).room
    ax = F.plot_room(room).axes[0]
    by_colour = {to_rgba(c.get_facecolor()[0]): c for c in ax.collections}
    walls, obstacles = by_colour[to_rgba(F.WALL_COLOR)], by_colour[to_rgba(F.OBSTACLE_COLOR)]
    n = room.size
    assert len(walls.get_paths()) == 4 * (n + 1)  # the border of the (n + 2) x (n + 2) grid
    assert len(obstacles.get_paths()) == len(room.obstacles) > 0
    centres = sorted(tuple(np.round(p.vertices[:4].mean(axis=0), 6)) for p in obstacles.get_paths())
    assert centres == sorted((float(x), float(y)) for x, y in room.obstacles)
    assert ax.get_xlim() == (-0.5, n + 1.5) and ax.get_ylim() == (-0.5, n + 1.5)
