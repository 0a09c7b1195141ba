"""Tabular Q-learning with soft-max selection: eq. (4), the baseline of Sec. IV.

    Q(s, a) <- (1 - alpha) Q(s, a) + alpha (r_ext + gamma max_a' Q(s', a'))      eq. (4)

The same update is the action-value law of the proposed method (Sec. III-A) and the
primitive-action update of the options learner: all three call :func:`_td_update` (Q-learning
and the proposed method through :func:`_q_update`).
The destination's values are never updated and stay 0, which is the usual terminal value.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .environment import _move, _reward, _slip
from .records import EPISODES_DONE, STOP, _count_action
from .softmax import _softmax_sample, _temperature

__all__ = ["greedy_policy"]


@njit(cache=True, nogil=True, inline="always")
def _max4(Q, s):
    """max_a Q(s, a) over the four primitive actions."""
    m = Q[s, 0]
    for a in range(1, 4):
        if Q[s, a] > m:
            m = Q[s, a]
    return m


@njit(cache=True, nogil=True, inline="always")
def _td_update(Q, s, a, r, v_next, alpha, gamma):
    """The primitive update, eq. (4) with the value ``v_next`` of the next state:
    Q(s, a) <- (1 - alpha) Q(s, a) + alpha (r + gamma v_next). The one implementation:
    Q-learning and the proposed method pass max_a' Q(s', a') (:func:`_q_update`), the options
    learner the max over the choices available in s' or an option's U(s', o)."""
    Q[s, a] = (1.0 - alpha) * Q[s, a] + alpha * (r + gamma * v_next)  # eq. (4)


@njit(cache=True, nogil=True, inline="always")
def _log_episode(log, e, steps, ret, collisions, executions, control):
    """Write episode ``e``'s steps, return, collisions and executions into ``log`` (an
    :class:`~skillpaper.engine.records.EpisodeLog`) and count it done in ``control``: the
    end of an episode of the learners that execute options or skills."""
    log.steps[e] = steps
    log.returns[e] = ret
    log.collisions[e] = collisions
    log.executions[e] = executions
    control[EPISODES_DONE] += 1


@njit(cache=True, nogil=True, inline="always")
def _q_update(Q, s, a, r, s2, alpha, gamma):
    """One update of eq. (4): :func:`_td_update` with v_next = max_a' Q(s', a')."""
    _td_update(Q, s, a, r, _max4(Q, s2), alpha, gamma)  # eq. (4)


@njit(cache=True, nogil=True)
def _q_learning_episode(Q, grid, schedule, e, rng, buf, visits, first_tried):
    """Episode ``e`` (0-based) of Q-learning in ``grid`` (a
    :class:`~skillpaper.engine.records.Grid`), at the temperature of episode e; returns
    (steps, extrinsic return, collisions).

    ``visits[s, a]`` counts the actions taken in each state and ``first_tried[s, a]`` keeps
    the episode of the first (:func:`~skillpaper.engine.records._count_action`); ``buf``:
    scratch of length 4."""
    tau = _temperature(e, schedule)
    s = grid.start
    ret = 0.0
    collisions = 0
    t = 0
    while t < schedule.max_steps:
        a = _softmax_sample(Q, s, np.int64(4), tau, rng.random(), buf)  # int64: see softmax
        _count_action(visits, first_tried, s, a, e)
        s2, collided = _move(grid.blocked, s, _slip(a, grid.action_success, rng), grid.width)
        r = _reward(collided, s2 == grid.goal, grid.rewards)
        _q_update(Q, s, a, r, s2, schedule.alpha, schedule.gamma)  # eq. (4)
        ret += r
        collisions += collided
        t += 1
        s = s2
        if s == grid.goal:
            break
    return t, ret, collisions


@njit(cache=True, nogil=True)
def _q_learning_experiment(grid, schedule, rng, log, control):
    """One experiment: ``schedule.episodes`` episodes from Q = 0 in ``grid``; per-episode
    results into ``log`` (an :class:`~skillpaper.engine.records.EpisodeLog`; ``log.visits``
    accumulates the actions taken in each state, ``log.first_tried`` the episode of the
    first). ``control``: see
    :mod:`skillpaper.engine.records` (stop flag, episodes completed). Returns Q."""
    Q = np.zeros((grid.blocked.size, 4))
    buf = np.empty(4)
    for e in range(schedule.episodes):
        if control[STOP] != 0:
            break
        n, ret, coll = _q_learning_episode(
            Q, grid, schedule, e, rng, buf, log.visits, log.first_tried
        )
        log.steps[e] = n
        log.returns[e] = ret
        log.collisions[e] = coll
        control[EPISODES_DONE] += 1
    return Q


@njit(cache=True, nogil=True)
def _greedy_policy(Q, blocked, rng):
    """argmax_a Q(s, a) in every free state, ties broken at random once (SPEC §5).

    Blocked cells get a uniformly random action too (Sec. IV-A: "randomly selected actions
    are assigned to states corresponding to obstacles")."""
    n = Q.shape[0]
    policy = np.empty(n, dtype=np.int64)
    ties = np.empty(4, dtype=np.int64)
    for s in range(n):
        m = Q[s, 0]
        for a in range(1, 4):
            if Q[s, a] > m:
                m = Q[s, a]
        k = 0
        for a in range(4):
            if Q[s, a] == m:
                ties[k] = a
                k += 1
        if blocked[s] or k == 4:
            policy[s] = rng.integers(0, 4)
        elif k == 1:
            policy[s] = ties[0]
        else:
            policy[s] = ties[rng.integers(0, k)]
    return policy


@njit(cache=True, nogil=True)
def _greedy_rollout(policy, blocked, width, start, goal, max_len, actions):
    """Follow ``policy`` from ``start``; stops at the goal, on a revisited cell or after
    ``max_len`` moves. Returns (moves, reached_goal_without_revisit); actions written into
    ``actions``."""
    visited = np.zeros(blocked.size, dtype=np.uint8)
    s = start
    visited[s] = 1
    for t in range(max_len):
        a = policy[s]
        actions[t] = a
        s2, collided = _move(blocked, s, a, width)
        if collided or visited[s2]:
            return t + 1, False
        visited[s2] = 1
        s = s2
        if s == goal:
            return t + 1, True
    return max_len, False


def greedy_policy(Q: np.ndarray, blocked: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Greedy policy of ``Q`` (shape (n_states, 4)) with random tie-breaking (SPEC §5)."""
    room = np.ascontiguousarray(blocked, dtype=np.uint8).view()
    room.flags.writeable = False  # a room's read-only type: the kernel the learners compile
    return _greedy_policy(np.ascontiguousarray(Q, dtype=np.float64), room, rng)
