"""The options learner of the paper (Sec. IV-A; SPEC §5) over options with their own
initiation and termination sets, such as the hallway options of the rooms example
(:mod:`skillpaper.engine.hallway_options`); beyond the paper, SPEC §10.

It is the learner of :mod:`skillpaper.engine.options` with the nine-area structure replaced
by arrays: soft-max among the 4 primitives and the options whose initiation set holds s,
intra-option Q-learning after every primitive step (every option that may act in s and picks
the action taken, with U(s', o) = (1 - beta_o(s')) Q(s', o) + beta_o(s') max Q(s', .)), and
interruption (a running option stops when another available choice is worth more). With no
options it is Q-learning, bit for bit (a test checks it).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .environment import _move, _reward, _slip
from .q_learning import _log_episode, _td_update
from .records import STOP, _count_action
from .softmax import _softmax_sample, _temperature

__all__ = ["hallway_options_experiment"]


@njit(cache=True, nogil=True, inline="always")
def _available(initiation, s, avail):
    """The choices available in s into ``avail`` (0-3 the primitives, 4 + k option k);
    returns their number (int64 from the start: a literal 4 would have numba compile
    :func:`_softmax_sample` once more, for the literal)."""
    n = np.int64(4)
    for a in range(4):
        avail[a] = a
    for k in range(initiation.shape[0]):
        if initiation[k, s]:
            avail[n] = 4 + k
            n += 1
    return n


@njit(cache=True, nogil=True, inline="always")
def _best(Q, s, avail, n):
    m = Q[s, avail[0]]
    for i in range(1, n):
        if Q[s, avail[i]] > m:
            m = Q[s, avail[i]]
    return m


@njit(cache=True, nogil=True)
def _hallway_experiment(grid, schedule, policy, initiation, termination, interruption, rng,
                        log, control):  # fmt: skip
    """One experiment; per-episode results into ``log`` (``executions``: primitive steps
    taken inside options). ``policy``, ``initiation``: ``[n_options, n_states]``;
    ``termination``: beta in {0, 1}, same shape. Returns Q over the 4 primitives and the
    options."""
    blocked, width, goal, rewards = grid.blocked, grid.width, grid.goal, grid.rewards
    alpha, gamma = schedule.alpha, schedule.gamma
    n_opt = policy.shape[0]
    Q = np.zeros((blocked.size, 4 + n_opt))
    row = np.empty((1, 4 + n_opt))
    buf = np.empty(4 + n_opt)
    avail = np.empty(4 + n_opt, dtype=np.int64)
    avail2 = np.empty(4 + n_opt, dtype=np.int64)
    for e in range(schedule.episodes):
        if control[STOP] != 0:
            break
        tau = _temperature(e, schedule)
        s = grid.start
        current = -1
        c = 0
        ret = 0.0
        coll = 0
        in_opt = 0
        t = 0
        while t < schedule.max_steps:
            n_av = _available(initiation, s, avail)
            if current >= 0 and interruption and Q[s, current] < _best(Q, s, avail, n_av):
                current = -1
            if current < 0:
                for i in range(n_av):
                    row[0, i] = Q[s, avail[i]]
                c = avail[_softmax_sample(row, np.int64(0), n_av, tau, rng.random(), buf)]
                if c >= 4:
                    current = c
            if current >= 0:
                a = policy[current - 4, s]
                in_opt += 1
            else:
                a = c
            _count_action(log.visits, log.first_tried, s, a, e)
            s2, collided = _move(blocked, s, _slip(a, grid.action_success, rng), width)
            r = _reward(collided, s2 == goal, rewards)
            n_av2 = _available(initiation, s2, avail2)
            best2 = _best(Q, s2, avail2, n_av2)
            _td_update(Q, s, a, r, best2, alpha, gamma)  # the primitive: eq. (4)
            for k in range(n_opt):  # intra-option learning
                if initiation[k, s] and policy[k, s] == a:
                    b = termination[k, s2]
                    u = (1.0 - b) * Q[s2, 4 + k] + b * best2
                    _td_update(Q, s, 4 + k, r, u, alpha, gamma)
            if current >= 0 and termination[current - 4, s2] >= 1.0:
                current = -1
            ret += r
            coll += collided
            t += 1
            s = s2
            if s == goal:
                break
        _log_episode(log, e, t, ret, coll, in_opt, control)
    return Q


def hallway_options_experiment(grid, schedule, options, interruption, rng, log, control):
    """Run :func:`_hallway_experiment` with an
    :class:`~skillpaper.engine.planning.OptionSet` over the room's flat states (its terminal
    column dropped); beta must be 0 or 1."""
    n = grid.blocked.size
    beta = np.ascontiguousarray(options.termination[:, :n], dtype=np.float64)
    if not np.all((beta == 0.0) | (beta == 1.0)):
        raise ValueError("this learner needs termination probabilities of 0 or 1")
    init = np.ascontiguousarray(options.initiation[:, :n], dtype=np.uint8)
    policy = np.ascontiguousarray(options.policy[:, :n], dtype=np.int64)
    return _hallway_experiment(grid, schedule, policy, init, beta, bool(interruption), rng, log,
                               control)  # fmt: skip
