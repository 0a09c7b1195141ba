"""Soft-max selection (Sec. IV-A, [1] Sutton & Barto Sec. 2.3), the one implementation used
for actions, skills and options.

P(i) = exp(v_i / tau) / sum_j exp(v_j / tau); computed as exp((v_i - max v) / tau) for
numerical safety. A draw consumes exactly one uniform number ``u`` in [0, 1), so two learners
that make the same choices from the same values stay in step on the same stream.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .records import Schedule

__all__ = ["softmax_probabilities", "temperature"]


@njit(cache=True, nogil=True)
def _softmax_sample(table, row, n, tau, u, buf):
    """Index in ``[0, n)`` drawn with probability softmax(table[row, :n] / tau), from the
    uniform ``u`` (inverse-CDF draw).

    The row is indexed in place (no view is made in the hot loop); ``buf`` is scratch space of
    length >= n. The largest value's weight is exp(0) = 1 exactly, so its exp is skipped.

    Callers pass ``row`` and ``n`` as int64 variables, never as bare constants (write
    ``np.int64(4)``, not ``4``): numba compiles a separate specialization for each literal
    argument, so every learner would pay for its own compilation of this one function."""
    im = 0
    m = table[row, 0]
    for i in range(1, n):
        if table[row, i] > m:
            m = table[row, i]
            im = i
    total = 0.0
    for i in range(n):
        if i == im:
            w = 1.0
        else:
            w = math.exp((table[row, i] - m) / tau)
        buf[i] = w
        total += w
    threshold = u * total
    acc = 0.0
    for i in range(n - 1):
        acc += buf[i]
        if threshold < acc:
            return i
    return n - 1


@njit(cache=True, nogil=True, inline="always")
def _temperature(e, schedule):
    """The temperature of episode ``e`` (0-based) under ``schedule`` (a
    :class:`~skillpaper.engine.records.Schedule`): tau = tau0 exp(-(e + origin) / tau_decay),
    Sec. IV-A, with origin the index of the first episode (SPEC §7). The one implementation
    of the schedule: the learners, the skill acquisition and :func:`temperature` call it."""
    return schedule.tau0 * math.exp(-(e + schedule.tau_origin) / schedule.tau_decay)


@njit(cache=True, nogil=True)
def _temperatures(episodes, schedule, out):
    for i in range(episodes.size):
        out[i] = _temperature(episodes[i], schedule)


def temperature(episode, tau0: float = 0.2, tau_decay: float = 200.0, origin: int = 0):
    """Temperature schedule of Sec. IV-A, tau = tau0 exp(-(e + origin)/tau_decay) (0.2
    exp(-e/200) in the paper), for an episode index (a float) or an array of them."""
    e = np.asarray(episode)
    if not np.issubdtype(e.dtype, np.integer):
        raise ValueError(f"episode={episode!r} must be an integer or an array of integers")
    sched = Schedule(0, 0, 0.0, 0.0, float(tau0), float(tau_decay), int(origin))
    flat = np.ascontiguousarray(e, dtype=np.int64).reshape(-1)
    out = np.empty(flat.size)
    _temperatures(flat, sched, out)
    return float(out[0]) if e.ndim == 0 else out.reshape(e.shape)


def softmax_probabilities(values, tau: float) -> np.ndarray:
    """The selection probabilities of soft-max with temperature ``tau`` (for plots and tests)."""
    v = np.asarray(values, dtype=np.float64)
    if not tau > 0:
        raise ValueError(f"tau={tau!r} must be > 0")
    w = np.exp((v - v.max()) / tau)
    return w / w.sum()
