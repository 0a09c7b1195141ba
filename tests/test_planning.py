"""skillpaper.engine.planning: option models and value iteration on hand-worked cases
(Sutton, Precup & Singh (1999), the four-rooms example), and the option set's validation."""

from __future__ import annotations

import numpy as np
import pytest

from skillpaper.engine.environment import (
    Room,
    four_rooms,
)
from skillpaper.engine.planning import (
    OptionSet,
    converged_values,
    option_model,
    primitive_options,
    room_mdp,
    smdp_models,
    value_iteration,
)

GAMMA = 0.9


# --- option models and value iteration: hand-worked cases -----------------------------------
def test_option_model_solves_the_hand_worked_equations():
    """An option "right" in an empty 3 x 3 room that continues in (1,1) and (2,1) and stops
    anywhere else, with the 2/3 slip. From (2,1): 2/3 to (3,1) (stop), 1/9 up to (2,2)
    (stop), 1/9 down into the wall (stay, continue), 1/9 left to (1,1) (continue); from (1,1):
    2/3 to (2,1), 1/9 up to (1,2) (stop), 2/9 into walls (stay). Hence, for M(., (3,1)):
    m2 = g (2/3 + m2/9 + m1/9) and m1 = g (2/3 m2 + 2/9 m1)."""
    room = Room(size=3, obstacles=np.zeros((0, 2)), goal=(3, 3))
    mdp = room_mdp(room, 2 / 3, goal=None)
    s1, s2, s31 = room.state(1, 1), room.state(2, 1), room.state(3, 1)
    beta = np.ones(mdp.n)
    beta[[s1, s2]] = 0.0
    R, M = option_model(mdp, np.full(mdp.n, 1), beta, GAMMA)
    g = GAMMA
    m1_over_m2 = (2 / 3 * g) / (1 - 2 / 9 * g)
    m2 = (2 / 3 * g) / (1 - g / 9 - g / 9 * m1_over_m2)
    assert M[s2, s31] == pytest.approx(m2, rel=1e-12)
    assert M[s1, s31] == pytest.approx(m1_over_m2 * m2, rel=1e-12)
    assert np.allclose(R, 0.0)  # no goal, no reward
    # a row of M sums to E[gamma^k]: e2 = g (2/3 + 1/9 + e2/9 + e1/9), e1 = g (2/3 e2 + 1/9
    # + 2/9 e1), two linear equations in (e1, e2)
    e1, e2 = np.linalg.solve([[1 - 2 / 9 * g, -2 / 3 * g], [-g / 9, 1 - g / 9]],
                             [g / 9, g * (2 / 3 + 1 / 9)])  # fmt: skip
    assert M[s1].sum() == pytest.approx(e1, rel=1e-12)
    assert M[s2].sum() == pytest.approx(e2, rel=1e-12)


def test_value_iteration_by_hand_with_primitives():
    """Deterministic empty 3 x 3 room, goal (3,3), V_0 = 0: V_1 is 1 at the goal only, V_2
    adds gamma next to it, V_3 gamma^2 two moves away; V* = gamma^d."""
    room = Room(size=3, obstacles=np.zeros((0, 2)), goal=(3, 3))
    mdp = room_mdp(room, 1.0)
    models = smdp_models(mdp, primitive_options(mdp), GAMMA)
    V = value_iteration(models, 3, 0.0, room.goal_state)
    cell = room.state
    assert V[1][cell(3, 3)] == 1.0 and V[1].sum() == 1.0
    assert V[2][cell(2, 3)] == pytest.approx(GAMMA) and V[2][cell(2, 2)] == 0.0
    assert V[3][cell(2, 2)] == pytest.approx(GAMMA**2)
    Vs = converged_values(models)
    d = room.distances_to_goal()
    free = np.flatnonzero(room.blocked == 0)
    assert np.allclose(Vs[free], GAMMA ** d[free].astype(float))


def test_option_set_validation():
    mdp = room_mdp(four_rooms(), 2 / 3)
    A = primitive_options(mdp)
    with pytest.raises(ValueError, match="no action"):
        OptionSet(("x",), np.full((1, mdp.n), -1), A.initiation[:1], A.termination[:1],
                  np.ones(1, bool))  # fmt: skip
