"""Figures of Figs. 3, 4, 6, 7, 8 (skillpaper.figures) and the constructed paths of
Figs. 3 and 4 (skillpaper.paths, Sec. II)."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

from skillpaper import PaperConfig, Room, invariant_feature, prepare_trial
from skillpaper import figures as F
from skillpaper import paths as P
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
