"""A plain-Python reference of Q-learning (eq. (4)) and of the proposed method (Sec. III,
Algorithm 1, eqs. (1)-(8)), written the way a careful researcher would without numba.

What it shares with the package, and what it does not
    The room and the skills are the package's: the test room's ``Room.blocked`` and
    ``Room.range_sum`` (as Python lists) and the skills of
    :func:`skillpaper.engine.protocol.prepare_trial`. Everything a step does is written again here,
    from SPEC: the dynamics and rewards (SPEC §1), soft-max selection with
    tau = 0.2 exp(-e/200) (Sec. IV-A, SPEC §7), the update of eq. (4), the feature vector xi
    (SPEC §2), the invariant feature M of eqs. (1)-(3) as a 2 x 2 closed form with the
    pseudo-inverse or ridge rule of SPEC §3, the intrinsic reward (7), the skill value (5)-(6)
    and the bias (8), with the cut-short rule of SPEC §6.
Style
    Lists, floats and the :mod:`random` module; no numpy in the inner loop. Randomness comes
    from two :class:`random.Random` streams per experiment (actions; skills, SPEC §6), so the
    reference agrees with the engine *in distribution*, not bit for bit
    (``tests/test_reference.py`` checks that; ``benchmarks/run.py`` times both).
"""

from __future__ import annotations

import math
import random

from skillpaper.config import PaperConfig
from skillpaper.engine.protocol import Trial

__all__ = [
    "REFERENCE_METHODS",
    "invariant_feature",
    "softmax_choice",
    "q_learning_experiment",
    "proposed_experiment",
    "run_reference",
]

#: The learners the reference implements.
REFERENCE_METHODS = ("q_learning", "proposed")


# ---------------------------------------------------------------------------------------
# The room's rules (SPEC §1, §2)
# ---------------------------------------------------------------------------------------
def move(blocked: list, width: int, s: int, a: int) -> tuple[int, bool]:
    """The cell reached from ``s`` by action ``a`` (0 up, 1 right, 2 down, 3 left) and
    whether the move collided: into a wall or obstacle the agent stays (SPEC §1)."""
    s2 = s + (width, 1, -width, -1)[a]
    if blocked[s2]:
        return s, True
    return s2, False


def reward(config: PaperConfig, collided: bool, at_goal: bool) -> float:
    """Extrinsic reward of one step (Sec. IV-A; the combination rule is SPEC §1 [choice])."""
    if config.reward_rule == "additive":
        r = config.step_reward
        if collided:
            r += config.collision_reward
        if at_goal:
            r += config.goal_reward
        return r
    if at_goal:
        return config.goal_reward
    if collided:
        return config.collision_reward
    return config.step_reward


def odometer(s: int, origin: int, width: int, metric: str) -> float:
    """xi_1: the distance of cell ``s`` from cell ``origin`` (SPEC §2 [choice])."""
    dx = s % width - origin % width
    dy = s // width - origin // width
    if metric == "manhattan":
        return float(abs(dx) + abs(dy))
    return math.sqrt(dx * dx + dy * dy)


def temperature(config: PaperConfig, episode: int) -> float:
    """tau = 0.2 exp(-e / 200), Sec. IV-A (origin of e: SPEC §7 [choice])."""
    return config.tau0 * math.exp(-(episode + config.tau_episode_origin) / config.tau_decay)


def softmax_choice(values: list, tau: float, rnd: random.Random) -> int:
    """An index drawn with probability exp(v_i / tau) / sum_j exp(v_j / tau) (Sec. IV-A);
    the largest value is subtracted first so that small tau does not overflow."""
    top = max(values)
    weights = [math.exp((v - top) / tau) for v in values]
    u = rnd.random() * sum(weights)
    acc = 0.0
    for i, w in enumerate(weights):
        acc += w
        if u < acc:
            return i
    return len(weights) - 1


# ---------------------------------------------------------------------------------------
# The invariant feature, eqs. (1)-(3), for two-dimensional xi
# ---------------------------------------------------------------------------------------
def _mean_and_cov(part: list) -> tuple[float, float, float, float, float]:
    """Mean (eq. (2)) and biased 1/k covariance (eq. (3)) of a list of (xi_1, xi_2).

    The mean is summed relative to the first reading, so a part that stays in one cell (a
    run of collisions) has its mean and a zero covariance exactly, and a singular sum is
    recognised as singular (SPEC §3)."""
    k = len(part)
    x0, y0 = part[0]
    mx = x0 + sum(p[0] - x0 for p in part) / k
    my = y0 + sum(p[1] - y0 for p in part) / k
    sxx = sum((p[0] - mx) ** 2 for p in part) / k
    sxy = sum((p[0] - mx) * (p[1] - my) for p in part) / k
    syy = sum((p[1] - my) ** 2 for p in part) / k
    return mx, my, sxx, sxy, syy


def invariant_feature(
    xi: list,
    split: int,
    singular_handling: str = "pinv",
    ridge_eps: float = 1e-3,
    rcond: float = 1e-10,
) -> float:
    """M = sqrt(d^T (Sigma_a + Sigma_b)^-1 d), d = mu_a - mu_b, eq. (1), with Xi_a the first
    ``split`` readings of ``xi`` and Xi_b the rest.

    SPEC §3 [choice]: ``"pinv"`` is the Moore-Penrose inverse (an eigenvalue below
    ``rcond`` x the largest counts as zero); ``"ridge"`` inverts S + eps I. For the 2 x 2 sum
    S = [[a, b], [b, c]] with eigenvalues l1 >= l2 both are closed forms:
    full rank, d^T S^-1 d = (c d0^2 - 2 b d0 d1 + a d1^2) / (a c - b^2);
    rank one, S^+ = v v^T / l1 with v v^T = (S - l2 I) / (l1 - l2)."""
    ax, ay, asxx, asxy, asyy = _mean_and_cov(xi[:split])
    bx, by, bsxx, bsxy, bsyy = _mean_and_cov(xi[split:])
    a, b, c = asxx + bsxx, asxy + bsxy, asyy + bsyy
    d0, d1 = ax - bx, ay - by
    if singular_handling == "ridge":
        a += ridge_eps
        c += ridge_eps
        q = (c * d0 * d0 - 2.0 * b * d0 * d1 + a * d1 * d1) / (a * c - b * b)
        return math.sqrt(max(q, 0.0))
    half_trace = 0.5 * (a + c)
    disc = math.sqrt(0.25 * (a - c) ** 2 + b * b)
    l1, l2 = half_trace + disc, half_trace - disc
    if l1 <= 0.0:
        return 0.0
    if l2 > rcond * l1:
        q = (c * d0 * d0 - 2.0 * b * d0 * d1 + a * d1 * d1) / (a * c - b * b)
    else:
        dsd = a * d0 * d0 + 2.0 * b * d0 * d1 + c * d1 * d1
        q = (dsd - l2 * (d0 * d0 + d1 * d1)) / (l1 * (l1 - l2))
    return math.sqrt(max(q, 0.0))


# ---------------------------------------------------------------------------------------
# The learners
# ---------------------------------------------------------------------------------------
def _room_lists(trial: Trial) -> tuple[list, list, int, int, int]:
    """The test room as plain Python: ``blocked`` and ``range_sum`` (xi_2) per flat state
    ``s = y * width + x``, the width, the start and the goal state."""
    room = trial.room
    blocked, range_sum = room.blocked.tolist(), room.range_sum.tolist()
    return blocked, range_sum, room.width, room.start_state, room.goal_state


def q_learning_experiment(config: PaperConfig, trial: Trial, rnd: random.Random) -> dict:
    """One experiment of Q-learning with soft-max selection (eq. (4), Sec. IV) in the test
    room of ``trial``; per-episode lists ``steps``, ``returns``, ``collisions``."""
    blocked, _, width, start, goal = _room_lists(trial)
    alpha, gamma = config.alpha, config.gamma
    Q = [[0.0] * 4 for _ in blocked]  # Q = 0 initially (Sec. IV-A)
    steps, returns, collisions = [], [], []
    for e in range(config.episodes):
        tau = temperature(config, e)
        s = start
        ret, coll, t = 0.0, 0, 0
        while t < config.max_steps:
            a = softmax_choice(Q[s], tau, rnd)
            s2, collided = move(blocked, width, s, a)
            r = reward(config, collided, s2 == goal)
            Q[s][a] = (1 - alpha) * Q[s][a] + alpha * (r + gamma * max(Q[s2]))  # eq. (4)
            ret += r
            coll += collided
            t += 1
            s = s2
            if s == goal:
                break
        steps.append(t)
        returns.append(ret)
        collisions.append(coll)
    return {"steps": steps, "returns": returns, "collisions": collisions}


def proposed_experiment(
    config: PaperConfig, trial: Trial, rnd_action: random.Random, rnd_skill: random.Random
) -> dict:
    """One experiment of Algorithm 1 in the test room of ``trial`` with its skills.

    Per-episode lists ``steps``, ``returns``, ``collisions``, ``intrinsic`` (mean r_int over
    the skill executions updated in the episode, NaN if none; Fig. 11) and ``executions``.
    The [choice]s of SPEC §6: a skill runs its T_Lambda steps whatever actions are chosen, xi
    is read along the actual path; an execution cut short after k steps is updated with k in
    place of T_Lambda, with r_int = 0 unless both halves hold a reading (k >= 2)."""
    if not trial.skills:
        raise ValueError("the proposed method needs skills: prepare the trial with skills")
    blocked, range_sum, width, start, goal = _room_lists(trial)
    c = config
    alpha, gamma, beta = c.alpha, c.gamma, c.beta
    skill_actions = [sk.actions.tolist() for sk in trial.skills]
    skill_M = [float(sk.M) for sk in trial.skills]
    n_skills = len(skill_actions)
    Q = [[0.0] * 4 for _ in blocked]  # Q = 0 (Sec. IV-A)
    QL = [[c.skill_value_init] * n_skills for _ in blocked]  # Q_Lambda = 1 (Sec. IV-A)

    def reading(s, origin):
        return (odometer(s, origin, width, c.odometer_metric), range_sum[s])

    def update_skill(s_skill, lam, k, R, s_next, xi):
        """eq. (5) after k steps of skill ``lam`` begun in ``s_skill``; returns r_int."""
        split = k // 2  # Xi_a: the first floor(k/2) of the k + 1 readings (SPEC §3)
        if split >= 1:
            M = invariant_feature(xi, split, c.singular_handling, c.ridge_eps, c.pinv_rcond)
            r_int = c.r_p * math.exp(-abs(M - skill_M[lam]) / c.rho)  # eq. (7)
        else:
            r_int = 0.0
        target = r_int
        if c.skill_value_extrinsic:
            target += R  # R_Lambda, eq. (6)
        if c.skill_value_bootstrap:
            target += gamma**k * max(Q[s_next])
        QL[s_skill][lam] = (1 - alpha) * QL[s_skill][lam] + alpha * target  # eq. (5)
        return r_int

    out = {k: [] for k in ("steps", "returns", "collisions", "intrinsic", "executions")}
    for e in range(c.episodes):
        tau = temperature(c, e)
        s = start
        lam = softmax_choice(QL[s], tau, rnd_skill)  # select skill using Q_Lambda(s, .)
        s_skill, k, R = s, 0, 0.0  # k actions done in the skill: t_Lambda = k + 1
        origin = start  # both odometer origins coincide at the episode's first skill
        xi = [reading(s, origin)]
        ret, coll, t, r_sum, n_exec = 0.0, 0, 0, 0.0, 0
        done = False
        while t < c.max_steps and not done:
            biased = list(Q[s])
            a_skill = skill_actions[lam][k]
            biased[a_skill] += beta * gamma ** (-k) * QL[s_skill][lam]  # eq. (8), not stored
            a = softmax_choice(biased, tau, rnd_action)
            s2, collided = move(blocked, width, s, a)
            done = s2 == goal
            r = reward(c, collided, done)
            Q[s][a] = (1 - alpha) * Q[s][a] + alpha * (r + gamma * max(Q[s2]))  # eq. (4)
            R += gamma**k * r  # eq. (6): gamma^(t_Lambda - 1) r_ext
            k += 1
            xi.append(reading(s2, origin))
            ret += r
            coll += collided
            t += 1
            if k == len(skill_actions[lam]) or done:
                r_sum += update_skill(s_skill, lam, k, R, s2, xi)
                n_exec += 1
                k, R = 0, 0.0
                if not done:
                    lam = softmax_choice(QL[s2], tau, rnd_skill)  # next skill, Q_Lambda(s', .)
                    s_skill = s2
                    if c.odometer_origin == "skill_start":
                        origin = s2
                    xi = [reading(s2, origin)]
            s = s2
        if k > 0:  # the episode ended mid-skill: Algorithm 1's last update
            r_sum += update_skill(s_skill, lam, k, R, s, xi)
            n_exec += 1
        out["steps"].append(t)
        out["returns"].append(ret)
        out["collisions"].append(coll)
        out["executions"].append(n_exec)
        out["intrinsic"].append(r_sum / n_exec if n_exec else math.nan)
    return out


def run_reference(
    method: str, config: PaperConfig, trial: Trial, seed: int, experiment: int
) -> dict:
    """One experiment of ``method`` (``"q_learning"`` or ``"proposed"``) in ``trial``, the
    counterpart of :func:`skillpaper.engine.protocol.run_experiment` (per-episode lists).

    The streams are :class:`random.Random` seeded by (seed, trial, experiment, purpose),
    independent of the engine's PCG64 streams."""
    if method not in REFERENCE_METHODS:
        raise ValueError(f"the reference implements {REFERENCE_METHODS}, not {method!r}")
    key = f"skillpaper-reference/{seed}/{trial.index}/{experiment}"
    rnd_action = random.Random(key + "/action")
    if method == "q_learning":
        return q_learning_experiment(config, trial, rnd_action)
    return proposed_experiment(config, trial, rnd_action, random.Random(key + "/skill"))
