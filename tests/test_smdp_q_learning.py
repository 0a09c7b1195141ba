"""skillpaper.engine.smdp_q_learning: SMDP Q-learning over primitive options in four rooms
learns and is deterministic for one seed."""

from __future__ import annotations

import numpy as np

from skillpaper.analysis.rooms_example import (
    G1,
    START,
)
from skillpaper.engine.environment import (
    four_rooms,
)
from skillpaper.engine.planning import (
    primitive_options,
    room_mdp,
)
from skillpaper.engine.smdp_q_learning import smdp_q_learning


# --- claim 4 --------------------------------------------------------------------------------
def test_smdp_q_learning_learns_and_is_deterministic():
    room = four_rooms(START, G1)
    mdp = room_mdp(room, 2 / 3)
    A = primitive_options(mdp)
    s1, _ = smdp_q_learning(room, A, 200, 0.125, np.random.default_rng(1))
    s2, _ = smdp_q_learning(room, A, 200, 0.125, np.random.default_rng(1))
    assert np.array_equal(s1, s2)
    assert s1[-50:].mean() < s1[:10].mean() / 3
    assert s1.min() >= room.shortest_path_length() + 1  # + the action taken in the goal
