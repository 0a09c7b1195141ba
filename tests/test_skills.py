"""skillpaper.engine.skills: the skills acquired in the 5 x 5 rooms (Sec. IV-A, SPEC §4) reach
the goal without revisits and carry the invariant feature of their walk; the skill sources;
and skill_acceptance: "optimal" stops acquisition only when the greedy policy is optimal in
every free cell that can reach the goal, checked against BFS; "no_revisit" and "shortest"
stop earlier."""

from __future__ import annotations

import numpy as np
import pytest

from skillpaper import (
    PaperConfig,
    invariant_feature,
    prepare_trial,
)
from skillpaper.engine.environment import DOWN, LEFT, RIGHT, UP
from skillpaper.engine.skills import feature_sequence, optimal_action_share, policy_is_optimal


def _hand_optimal_policy(room):
    """An optimal policy of the hand-drawn room of conftest.py, written out cell by cell:
    RIGHT along y=1 to x=5, then UP along x=5 to the goal, and elsewhere a move that lowers
    the BFS distance (chosen by hand below)."""
    pol = np.zeros(room.blocked.size, dtype=np.int64)
    # y=5 row: move right to the goal; x=5 column: move up.
    for x in range(1, 5):
        pol[room.state(x, 5)] = RIGHT
    for y in range(1, 5):
        pol[room.state(5, y)] = UP
    # the rest (obstacles at (2,2), (4,3), (3,4)):
    for x, y, a in [
        (1, 1, RIGHT), (2, 1, RIGHT), (3, 1, RIGHT), (4, 1, RIGHT),
        (1, 2, UP), (3, 2, RIGHT), (4, 2, RIGHT),
        (1, 3, UP), (2, 3, UP), (3, 3, LEFT),
        (1, 4, UP), (2, 4, UP), (4, 4, RIGHT),
    ]:  # fmt: skip
        pol[room.state(x, y)] = a
    return pol


def test_policy_is_optimal_by_hand(drawn_room):
    room = drawn_room
    pol = _hand_optimal_policy(room)
    d = room.distances_to_goal()
    # (3,3) is 6 moves away by LEFT (2,3) -> (2,4) -> (2,5) -> ... or by DOWN (3,2) -> (4,2) ...
    assert d[room.state(3, 3)] == 6 and d[room.state(3, 2)] == 5
    assert policy_is_optimal(pol, room) and optimal_action_share(pol, room) == 1.0
    # one wrong cell: (3,3) RIGHT runs into the obstacle (4,3)
    bad = pol.copy()
    bad[room.state(3, 3)] = RIGHT
    free = 25 - 3 - 1  # free cells but the goal; every one of them reaches the goal here
    assert not policy_is_optimal(bad, room)
    assert optimal_action_share(bad, room) == pytest.approx((free - 1) / free)
    # another optimal action is fine: (1,1) UP, as (1,2) is 7 moves away like (2,1); a move
    # away from the goal is not: (3,2) DOWN to (3,1), 6 moves away
    alt = pol.copy()
    alt[room.state(1, 1)] = UP
    assert policy_is_optimal(alt, room)
    alt[room.state(3, 2)] = DOWN
    assert not policy_is_optimal(alt, room)


@pytest.mark.parametrize("seed", [0, 3])
def test_optimal_acceptance_gives_optimal_policies_and_shortest_skills(seed):
    cfg = PaperConfig()  # the default
    assert cfg.skill_acceptance == "optimal"
    trial = prepare_trial(cfg, seed=seed, trial=0)
    for sk in (*trial.skills, *trial.option_sources):
        assert policy_is_optimal(sk.policy, sk.room)
        assert sk.length == sk.room.shortest_path_length()
        assert sk.rooms >= 1 and 1 <= sk.episodes <= cfg.skill_episodes


def test_no_revisit_stops_earlier_and_is_not_always_optimal():
    cfg = PaperConfig()
    shares, eps_opt, eps_nr = [], [], []
    for t in range(4):
        nr = prepare_trial(cfg.replace(skill_acceptance="no_revisit"), seed=0, trial=t)
        op = prepare_trial(cfg, seed=0, trial=t)
        shares += [optimal_action_share(sk.policy, sk.room) for sk in nr.skills]
        eps_nr += [sk.episodes for sk in nr.skills]
        eps_opt += [sk.episodes for sk in op.skills]
    assert min(shares) < 1.0  # some early-stopped policy is suboptimal somewhere
    assert np.mean(eps_opt) > np.mean(eps_nr)


def test_optimal_acceptance_without_shared_rooms_checks_skills_along_their_path():
    cfg = PaperConfig(options_share_rooms=False)
    trial = prepare_trial(cfg, seed=1, trial=0)
    for sk in trial.option_sources:  # the options' policies: optimal everywhere
        assert policy_is_optimal(sk.policy, sk.room)
    for sk in trial.skills:  # the skills: a shortest rollout
        assert sk.length == sk.room.shortest_path_length()


SEED = 0


def walk_is_clean(room, actions):
    """The final cell of ``actions`` from (1,1), whether it revisits a cell or collides."""
    s, seen, clean = room.start_state, {room.start_state}, True
    for a in actions:
        s2, collided = room.step(s, int(a))
        clean &= not collided and s2 not in seen
        seen.add(s2)
        s = s2
    return room.cell(s), clean


def test_acquired_skills_reach_the_goal_without_revisits(paper_config, paper_trial):
    """Sec. IV-A / SPEC §4: each skill's A_L, walked in its acquisition room from (1,1),
    ends at (5,5) without revisiting a cell; M_L is the invariant feature of that walk."""
    assert len(paper_trial.skills) == paper_config.n_skills
    for sk in paper_trial.skills:
        assert sk.room.size == 5 and len(sk.room.obstacles) == paper_config.skill_room_obstacles
        end, clean = walk_is_clean(sk.room, sk.actions)
        assert end == (5, 5) and clean
        assert sk.length >= sk.room.shortest_path_length() == 8
        states, _ = sk.room.walk(sk.actions)
        xi = feature_sequence(sk.room, states)
        assert sk.M == pytest.approx(invariant_feature(xi), rel=1e-12)  # SPEC §3 split
        assert 1 <= sk.episodes <= paper_config.skill_episodes
        # the stored greedy policy reproduces A_L
        s, acts = sk.room.start_state, []
        for _ in range(sk.length):
            acts.append(int(sk.policy[s]))
            s, _ = sk.room.step(s, acts[-1])
        assert acts == list(sk.actions) and s == sk.room.goal_state


def test_shortest_acceptance_gives_shortest_skills():
    cfg = PaperConfig(skill_acceptance="shortest")
    trial = prepare_trial(cfg, seed=5, trial=1)
    for sk in trial.skills:
        end, clean = walk_is_clean(sk.room, sk.actions)
        assert end == (5, 5) and clean
        assert sk.length == sk.room.shortest_path_length()


def test_skill_sources(paper_config, paper_trial):
    """SPEC §4 ablation: random skills keep length and M_L; other-goal skills reach (5,1)."""
    rnd = prepare_trial(paper_config.replace(skill_source="random"), SEED, 0)
    assert [s.length for s in rnd.skills] == [s.length for s in paper_trial.skills]
    assert [s.M for s in rnd.skills] == [s.M for s in paper_trial.skills]
    assert any(
        not np.array_equal(a.actions, b.actions)
        for a, b in zip(rnd.skills, paper_trial.skills, strict=True)
    )
    other = prepare_trial(paper_config.replace(skill_source="other_goal"), SEED, 0)
    for sk in other.skills:
        assert sk.room.goal == (5, 1)
        end, clean = walk_is_clean(sk.room, sk.actions)
        assert end == (5, 1) and clean
    # the options still come from the (5,5) acquisitions
    for a, b in zip(other.option_sources, paper_trial.skills, strict=True):
        assert np.array_equal(a.policy, b.policy)
