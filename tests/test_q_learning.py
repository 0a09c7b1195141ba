"""skillpaper.engine.q_learning: one update of eq. (4) by hand (a collision uses the old
max), the greedy policy's random tie-breaking (SPEC §5), and learning against the BFS shortest
path at the paper's scale."""

from __future__ import annotations

import numpy as np
import pytest

from skillpaper.engine.protocol import (
    run_experiment,
)
from skillpaper.engine.q_learning import _q_update, greedy_policy


# --- eq. (4) -------------------------------------------------------------------------------------
def test_one_update_of_eq4():
    Q = np.zeros((3, 4))
    Q[0, 1] = 0.5
    Q[2] = [0.1, -0.3, 0.7, 0.2]
    before = Q.copy()
    _q_update(Q, 0, 1, -0.1, 2, 0.2, 0.95)
    # (1 - 0.2) * 0.5 + 0.2 * (-0.1 + 0.95 * 0.7) = 0.4 + 0.113
    assert Q[0, 1] == pytest.approx(0.513)
    mask = np.ones_like(Q, dtype=bool)
    mask[0, 1] = False
    assert np.array_equal(Q[mask], before[mask])  # nothing else moves


def test_eq4_on_a_collision_uses_the_old_max():
    Q = np.zeros((2, 4))
    Q[1] = [0.4, 0.0, -0.2, 0.1]
    _q_update(Q, 1, 0, -1.1, 1, 0.2, 0.95)  # s' = s, max_a' Q(s', a') = 0.4 before the update
    assert Q[1, 0] == pytest.approx(0.8 * 0.4 + 0.2 * (-1.1 + 0.95 * 0.4))


SEED = 0


# --- learning works ----------------------------------------------------------------------------
def test_q_learning_approaches_the_shortest_path(paper_config, paper_trial):
    """Paper scale (300 episodes): the last 50 episodes average within 2x the BFS shortest
    path (soft-max still explores at episode 300)."""
    shortest = paper_trial.room.shortest_path_length()
    assert shortest == paper_trial.shortest_path
    lasts = []
    for x in range(4):
        steps = run_experiment("q_learning", paper_config, paper_trial, SEED, x)["steps"]
        assert steps.min() >= shortest  # no episode beats BFS
        lasts.append(steps[-50:].mean())
        assert steps[-50:].mean() < steps[:50].mean()  # it learned something
    assert np.mean(lasts) < 2 * shortest, lasts


# --- ties --------------------------------------------------------------------------------------
def test_greedy_policy_breaks_ties_at_random():
    """SPEC §5: argmax ties are broken at random, not to the first action. A state with a
    tie between RIGHT and LEFT, one with a three-way tie, one with a unique best action, one
    with four equal values and a blocked cell, over 400 draws."""
    Q = np.zeros((5, 4))
    Q[0] = [0.1, 0.5, 0.2, 0.5]  # RIGHT = LEFT
    Q[1] = [0.3, 0.3, 0.3, -1.0]  # UP = RIGHT = DOWN
    Q[2] = [0.0, 0.0, 0.7, 0.0]  # DOWN
    Q[3] = [-0.2, -0.2, -0.2, -0.2]  # all equal
    blocked = np.array([0, 0, 0, 0, 1], dtype=np.uint8)
    picks = np.array([greedy_policy(Q, blocked, np.random.default_rng(i)) for i in range(400)])
    for s, allowed in ((0, {1, 3}), (1, {0, 1, 2}), (2, {2}), (3, {0, 1, 2, 3}), (4, {0, 1, 2, 3})):
        counts = np.bincount(picks[:, s], minlength=4)
        assert set(np.flatnonzero(counts)) == allowed, (s, counts)
        share = counts[list(allowed)] / 400
        assert share.min() > 0.6 / len(allowed), (s, counts)  # each about 1/len(allowed)
