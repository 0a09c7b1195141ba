"""skillpaper.engine.hallway_options: the eight hallway options of the four-rooms example
(Sutton, Precup & Singh (1999)): where they start, one policy entry, and the two readings of
their policies agreeing when moves are deterministic."""

from __future__ import annotations

import numpy as np

from skillpaper.engine.environment import (
    four_rooms,
    four_rooms_cell,
)
from skillpaper.engine.hallway_options import hallway_options
from skillpaper.engine.planning import (
    room_mdp,
)

GAMMA = 0.9


def test_hallway_options_structure():
    room = four_rooms()
    H = hallway_options(room, room_mdp(room, 2 / 3, goal=None), GAMMA)
    assert len(H) == 8
    # every free cell can start some hallway option; a room cell exactly two, a hallway two
    counts = H.initiation[:, :-1].sum(axis=0)[room.blocked == 0]
    assert set(counts.tolist()) == {2}
    # the policy of "upper-left room -> upper hallway" at the cell left of the hallway is right
    o = H.names.index("upper-left room → upper hallway")
    assert H.policy[o, room.state(*four_rooms_cell(3, 5))] == 1
    det = hallway_options(room, room_mdp(room, 1.0, goal=None), GAMMA)
    short = hallway_options(room, room_mdp(room, 1.0, goal=None), GAMMA, "shortest_path")
    assert np.array_equal(det.policy, short.policy)  # deterministic moves: the readings agree
