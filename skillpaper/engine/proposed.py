"""The proposed method: skill values with intrinsic reward biasing action selection
(Sec. III, Algorithm 1).

Action values are learned by eq. (4). In parallel the skill value Q_Lambda(s, Lambda) is
learned in the SMDP sense,

    Q_L(s_L, L) <- (1 - alpha) Q_L(s_L, L)
                   + alpha (r_int + R_L + gamma^T_L max_a'' Q(s'', a''))           eq. (5)
    R_L = sum_{t_L = 1}^{T_L} gamma^(t_L - 1) r_ext(t + t_L)                         eq. (6)
    r_int(M, M_L) = r_p exp(-|M - M_L| / rho)                                       eq. (7)

updated when the skill's action sequence is complete or the destination is reached, and once
more when the episode ends (Algorithm 1). At step t_L of the active skill its action
a_L(t_L) is biased, for this selection only,

    Q(s, a_L) <-bias- Q(s, a_L) + beta gamma^-(t_L - 1) Q_L(s_L, L)                  eq. (8)

and the action is drawn by soft-max over the four biased values.

Interpretations (SPEC §6 [choice]; defaults first, alternatives as config fields):
- A skill runs its T_L steps whatever actions are actually chosen (``skill_execution=
  "fixed_length"``; ``"until_deviation"`` ends it after the first step whose chosen action is
  not a_L(t_L)); xi is recorded along the actual trajectory (T_L + 1 readings, the first at
  s_L); the next skill is chosen by soft-max over Q_L(s', .) right after.
- A cut-short execution (destination, step limit or deviation after k < T_L steps) is
  updated with k in place of T_L (gamma^k, R_L over k steps); its r_int comes from the
  partial sequence when each half has at least one reading (``cut_short_intrinsic=
  "partial"``), else, or always with ``"zero"``, it is 0. An execution with k = 0 (a skill
  just chosen when the step limit hits) is not updated.
- The half point splits the k + 1 readings by ``feature_split`` (SPEC §3).
- Actions and skills are drawn from two separate random streams, so with beta = 0 this
  learner is Q-learning bit for bit.
- Fig. 11's statistic: the mean r_int over the skill executions updated in an episode.

Remedies for skills that do not fit the task (beyond the paper, SPEC §11; both off by
default, which is the paper's method bit for bit):

- ``intrinsic_centred``: the r_int that enters eq. (5) is r_int minus its running mean over
  the experiment's skill executions so far (this one included), so that it carries no
  constant bonus; Fig. 11's statistic stays the raw r_int.
- ``bias_tempered``: the bias of eq. (8) is multiplied by tau / tau0, so that its term
  b / tau in the soft-max keeps the size it has in the first episode instead of growing as
  tau falls.

Diagnostics (:data:`DIAGNOSTICS`): :func:`_proposed_recorded` is the same kernel that also
sums, per episode, the terms of eq. (5) as they enter it, the bias of eq. (8) and b / tau,
the steps that follow the favoured action a_Lambda(t_Lambda), the steps taken from a marked
region and whether the destination was reached. :func:`_proposed_experiment` is it with
nothing recorded (empty arrays), the path every run takes.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .environment import _move, _odometer, _reward, _slip
from .invariant_feature import _half_split, _invariant_feature
from .q_learning import _log_episode, _max4, _q_update
from .records import (
    FORM_SQUARED,
    ORIGIN_EPISODE,
    ORIGIN_SKILL,
    PARTIAL_SEQUENCE,
    STOP,
    UNTIL_DEVIATION,
    _count_action,
)
from .softmax import _softmax_sample, _temperature

#: The per-episode sums :func:`_proposed_recorded` writes into its ``diag[episode, :]``, in
#: this order: skill-value updates (eq. (5)); the r_int, R_Lambda and gamma^k max Q terms of
#: their targets (as they enter them: 0 for a term switched off, r_int after centring); action
#: selections; the bias b = beta gamma^-(t_Lambda - 1) Q_Lambda of eq. (8) and b / tau summed
#: over them; selections of the favoured action a_Lambda(t_Lambda); selections made in a cell
#: of the region; 1 if the destination was reached.
DIAGNOSTICS = (
    "updates",
    "r_int",
    "extrinsic",
    "bootstrap",
    "steps",
    "bias",
    "bias_over_tau",
    "favoured",
    "in_region",
    "reached",
)
(D_UPDATES, D_RINT, D_EXTRINSIC, D_BOOTSTRAP, D_STEPS, D_BIAS, D_BIAS_TAU, D_FAVOURED,
 D_REGION, D_REACHED) = range(len(DIAGNOSTICS))  # fmt: skip


@njit(cache=True, nogil=True, inline="always")
def _intrinsic_reward(M, M_skill, r_p, rho):
    """eq. (7)."""
    return r_p * math.exp(-abs(M - M_skill) / rho)  # eq. (7)


@njit(cache=True, nogil=True)
def _execution_reward(xi_buf, k, M_skill, rule, complete):
    """r_int of an execution of k >= 1 steps whose k + 1 readings are ``xi_buf[:k + 1]``:
    eq. (7) of M (eqs. (1)-(3), the half point by ``rule.split_rule``, SPEC §3) when both
    halves are non-empty and the execution is ``complete`` or ``rule.partial_rule`` is
    ``"partial"``; else 0 (SPEC §6)."""
    n = k + 1
    split = _half_split(n, rule.split_rule)  # SPEC §3: default Xi_a = the first floor(k/2)
    if 1 <= split <= n - 1 and (complete or rule.partial_rule == PARTIAL_SEQUENCE):
        M = _invariant_feature(xi_buf, n, split, rule.singular_mode, rule.ridge_eps, rule.rcond)
        if rule.form == FORM_SQUARED:  # the printed-magnitude hypothesis (SPEC §10)
            M = M * M
        return _intrinsic_reward(M, M_skill, rule.r_p, rule.rho)  # eq. (7)
    return 0.0


@njit(cache=True, nogil=True)
def _skill_update(QL, Q, s_skill, lam, k, R, r_int, s2, rule, schedule):
    """Update of eq. (5) of Q_Lambda(s_skill, lam) after k >= 1 steps ending in ``s2``,
    with R_Lambda = ``R`` (eq. (6)) and ``r_int`` (eq. (7)); the ablation switches of
    ``rule`` drop R_Lambda or the bootstrap term. Returns the R_Lambda and bootstrap terms
    as they entered the target (0 when dropped)."""
    target = r_int
    extrinsic = 0.0
    bootstrap = 0.0
    if rule.use_extrinsic:
        extrinsic = R
        target += R  # R_Lambda of eq. (6)
    if rule.use_bootstrap:
        bootstrap = schedule.gamma**k * _max4(Q, s2)
        target += bootstrap
    QL[s_skill, lam] = (1.0 - schedule.alpha) * QL[s_skill, lam] + schedule.alpha * target  # (5)
    return extrinsic, bootstrap


@njit(cache=True, nogil=True)
def _proposed_experiment(grid, schedule, rule, skills, rng_action, rng_skill, log, control):
    """One experiment of Algorithm 1 in ``grid``; per-episode results into ``log``.

    ``skills`` is a :class:`~skillpaper.engine.records.SkillTable` (``actions[k,
    :lengths[k]]`` is A_Lambda of skill k, ``M[k]`` its M_Lambda), ``rule`` a
    :class:`~skillpaper.engine.records.SkillRule`. ``log.intrinsic[e]`` is NaN in an
    episode without a skill update; ``log.visits`` accumulates the actions taken in each
    state, ``log.first_tried`` the episode of the first; ``control``: see :mod:`skillpaper.engine.records`. Returns (Q, Q_Lambda)."""
    diag = np.zeros((0, len(DIAGNOSTICS)))
    region = np.zeros(0, dtype=np.uint8)
    return _proposed_recorded(
        grid, schedule, rule, skills, rng_action, rng_skill, log, control, diag, region
    )


class _Memory(NamedTuple):
    """What one experiment of the proposed method learns and works in (allocated by
    :func:`_proposed_recorded`).

    Fields
        Q: ``float64[n_states, 4]``, the action values of eq. (4).
        QL: ``float64[n_states, n_skills]``, the skill values Q_Lambda of eq. (5).
        qb: ``float64[1, 4]``, the row Q(s, .) biased by eq. (8) for one selection.
        buf: soft-max scratch.
        xi_buf: ``float64[max T_Lambda + 1, 2]``, the readings xi of the current execution.
        running: ``float64[2]``, the mean r_int over the experiment's skill executions so
            far and their count (remedy ``intrinsic_centred``, SPEC §11).
    """

    Q: np.ndarray
    QL: np.ndarray
    qb: np.ndarray
    buf: np.ndarray
    xi_buf: np.ndarray
    running: np.ndarray


@njit(cache=True, nogil=True, inline="always")
def _skill_bias(q_skill, k, tau, rule, schedule):
    """The bias b = beta gamma^-(t_Lambda - 1) Q_Lambda(s_Lambda, Lambda) of eq. (8) at
    t_Lambda = k + 1, with ``q_skill`` = Q_Lambda(s_Lambda, Lambda); times tau / tau0 under
    the remedy ``bias_tempered`` (SPEC §11), so that b / tau keeps its first-episode size."""
    bias = rule.beta * schedule.gamma ** (-k) * q_skill  # eq. (8)
    if rule.temper_bias:
        bias = bias * (tau / schedule.tau0)
    return bias


@njit(cache=True, nogil=True, inline="always")
def _centred_intrinsic(r_int, running):
    """The r_int that enters eq. (5) under the remedy ``intrinsic_centred`` (SPEC §11):
    ``r_int`` minus the running mean ``running[0]`` over the ``running[1]`` executions so
    far, this one included (both updated here)."""
    running[1] += 1.0
    running[0] += (r_int - running[0]) / running[1]
    return r_int - running[0]


@njit(cache=True, nogil=True)
def _proposed_episode(e, grid, schedule, rule, skills, rng_action, rng_skill, mem, log, recording):
    """Episode ``e`` of Algorithm 1 (the inner "repeat"); returns (steps, extrinsic return,
    collisions, sum of r_int, skill executions updated, destination reached).
    ``recording`` is the pair (``diag``, ``region``) of :func:`_proposed_recorded`.

    The per-step code stays in this loop, on arrays taken out of the records beforehand:
    helpers that take arrays and branch cost numba's kernels time in every step (see
    :func:`~skillpaper.engine.records._count_action`)."""
    diag, region = recording
    record = diag.shape[0] > 0
    Q, QL, qb, buf, xi_buf = mem.Q, mem.QL, mem.qb, mem.buf, mem.xi_buf
    visits, first_tried, range_sum = log.visits, log.first_tried, grid.range_sum
    width, metric, n_skills = grid.width, rule.odo_metric, QL.shape[1]
    tau = _temperature(e, schedule)
    # --- initialize s; select skill Lambda using Q_Lambda(s, .) ---
    s = grid.start
    lam = _softmax_sample(QL, s, n_skills, tau, rng_skill.random(), buf)
    s_skill = s
    k = 0  # actions executed in the current skill; t_Lambda = k + 1
    R = 0.0
    origin = grid.start if rule.odo_origin == ORIGIN_EPISODE else s_skill
    xi_buf[0, 0] = _odometer(s, origin, width, metric)  # xi (Sec. II, SPEC §2)
    xi_buf[0, 1] = range_sum[s]
    ret, coll, rsum, nexec, t = 0.0, 0, 0.0, 0, 0
    while t < schedule.max_steps:
        # --- bias Q(s, a_Lambda) by (8); select a using the biased values ---
        for a in range(4):
            qb[0, a] = Q[s, a]
        a_lam = skills.actions[lam, k]
        bias = _skill_bias(QL[s_skill, lam], k, tau, rule, schedule)
        qb[0, a_lam] = qb[0, a_lam] + bias  # eq. (8), for this selection only
        a = _softmax_sample(qb, np.int64(0), np.int64(4), tau, rng_action.random(), buf)
        if record:
            diag[e, D_BIAS] += bias
            diag[e, D_BIAS_TAU] += bias / tau
            diag[e, D_FAVOURED] += 1.0 if a == a_lam else 0.0
            diag[e, D_REGION] += 1.0 if region[s] != 0 else 0.0
        _count_action(visits, first_tried, s, a, e)
        # --- act; get sensor data and calculate xi; observe r_ext and s' ---
        s2, collided = _move(grid.blocked, s, _slip(a, grid.action_success, rng_action), width)
        done = s2 == grid.goal
        r = _reward(collided, done, grid.rewards)
        # --- update Q(s, a) by (4) and R by (6) ---
        _q_update(Q, s, a, r, s2, schedule.alpha, schedule.gamma)  # eq. (4)
        R += schedule.gamma**k * r  # eq. (6), gamma^(t_Lambda - 1)
        k += 1
        xi_buf[k, 0] = _odometer(s2, origin, width, metric)
        xi_buf[k, 1] = range_sum[s2]
        ret += r
        coll += collided
        t += 1
        # --- if t_Lambda = T_Lambda (or s' is the destination, or the skill was left
        # under until_deviation): update Q_Lambda by (5), then select the next skill;
        # at the step limit, Algorithm 1's end-of-episode update of an execution cut
        # short (no next skill) ---
        complete = k == skills.lengths[lam]
        ends = complete or done or (rule.exec_rule == UNTIL_DEVIATION and a != a_lam)
        if ends or t == schedule.max_steps:
            # "calculate M and r_int by (1) and (7); update Q_Lambda by (5)" (Algorithm 1)
            r_int = _execution_reward(xi_buf, k, skills.M[lam], rule, complete)  # (1), (7)
            r_used = r_int
            if rule.centre_intrinsic:  # remedy (SPEC §11): no constant bonus
                r_used = _centred_intrinsic(r_int, mem.running)
            ext, boot = _skill_update(QL, Q, s_skill, lam, k, R, r_used, s2, rule, schedule)
            if record:
                diag[e, D_UPDATES] += 1.0
                diag[e, D_RINT] += r_used
                diag[e, D_EXTRINSIC] += ext
                diag[e, D_BOOTSTRAP] += boot
            rsum += r_int
            nexec += 1
            k = 0
            R = 0.0
            if ends and not done:
                # select next skill Lambda' using Q_Lambda(s', .)
                lam = _softmax_sample(QL, s2, n_skills, tau, rng_skill.random(), buf)
                s_skill = s2
                if rule.odo_origin == ORIGIN_SKILL:
                    origin = s_skill
                xi_buf[0, 0] = _odometer(s2, origin, width, metric)
                xi_buf[0, 1] = range_sum[s2]
        s = s2
        if done:
            return t, ret, coll, rsum, nexec, True
    return t, ret, coll, rsum, nexec, False


@njit(cache=True, nogil=True)
def _proposed_recorded(
    grid, schedule, rule, skills, rng_action, rng_skill, log, control, diag, region
):
    """:func:`_proposed_experiment` that also writes the sums of :data:`DIAGNOSTICS` into
    ``diag[e, :]`` (float64, one row per episode, zeroed by the caller), with ``region``
    (uint8 per state) the cells counted by ``in_region``. A ``diag`` with no rows records
    nothing; what is recorded never changes what is learned."""
    n_states, n_skills = grid.blocked.size, skills.lengths.shape[0]
    mem = _Memory(
        np.zeros((n_states, 4)),  # initially Q = 0 (Sec. IV-A)
        np.full((n_states, n_skills), rule.qlam_init),  # Q_Lambda = 1 (Sec. IV-A)
        np.empty((1, 4)),
        np.empty(max(4, n_skills)),
        np.empty((skills.lengths.max() + 1, 2)),
        np.zeros(2),
    )
    for e in range(schedule.episodes):
        if control[STOP] != 0:
            break
        t, ret, coll, rsum, nexec, reached = _proposed_episode(
            e, grid, schedule, rule, skills, rng_action, rng_skill, mem, log, (diag, region)
        )
        if diag.shape[0] > 0:
            diag[e, D_STEPS] = t
            diag[e, D_REACHED] = 1.0 if reached else 0.0
        log.intrinsic[e] = rsum / nexec if nexec > 0 else np.nan
        _log_episode(log, e, t, ret, coll, nexec, control)
    return mem.Q, mem.QL
