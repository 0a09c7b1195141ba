"""skillpaper.engine.proposed, the kernel of Algorithm 1 on hand-computed tiny cases: r_int of
eq. (7); one update of eq. (5) with R_L of eq. (6); the bias of eq. (8) at t_Lambda = 1 and 3;
the cut-short rule at the step limit. Each kernel is called exactly as the learners call it."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import hand_M, softmax_choice

from skillpaper import RIGHT, UP, PaperConfig
from skillpaper.engine.environment import _reward, reward_params
from skillpaper.engine.proposed import (
    _execution_reward,
    _intrinsic_reward,
    _proposed_experiment,
    _skill_update,
)
from skillpaper.engine.q_learning import _q_update
from skillpaper.engine.records import (
    PARTIAL_SEQUENCE,
    PARTIAL_ZERO,
    EpisodeLog,
    Grid,
    Schedule,
    SkillRule,
    SkillTable,
    new_control,
)

REWARDS = reward_params(-0.1, -1.0, 5.0, "additive")


#: The paper's rule and schedule, changed by field name in each test.
PAPER = PaperConfig()


RULE = SkillRule.from_config(PAPER)


SCHEDULE = Schedule.from_config(PAPER)


# --- eqs. (5)-(7) --------------------------------------------------------------------------------
def test_eq7_intrinsic_reward():
    assert _intrinsic_reward(1.3, 2.5, 2.0, 10.0) == pytest.approx(2.0 * math.exp(-0.12))
    assert _intrinsic_reward(2.5, 2.5, 2.0, 10.0) == pytest.approx(2.0)  # peak r_p at M = M_L
    assert _intrinsic_reward(7.0, 2.0, 2.0, 10.0) == _intrinsic_reward(-3.0, 2.0, 2.0, 10.0)


@pytest.mark.parametrize(("extrinsic", "bootstrap"), [(True, True), (False, True), (True, False)])
def test_one_update_of_eq5(extrinsic, bootstrap):
    alpha, gamma, r_p, rho, m_skill = 0.2, 0.95, 2.0, 10.0, 1.5
    readings = [[0.0, 4.0], [1.0, 3.0], [2.0, 4.0], [2.0, 2.0], [3.0, 4.0]]  # k = 4 actions
    xi_buf = np.full((8, 2), 99.0)  # rows past k + 1 must be ignored
    xi_buf[:5] = readings
    rewards = [-0.1, -1.1, -0.1, -0.1]
    R = sum(gamma**t * r for t, r in enumerate(rewards))  # eq. (6), gamma^(t_L - 1)
    QL = np.full((10, 3), 1.0)
    Q = np.zeros((10, 4))
    Q[7] = [0.3, 0.5, -0.2, 0.1]
    rule = RULE._replace(r_p=r_p, rho=rho, use_extrinsic=extrinsic, use_bootstrap=bootstrap)
    schedule = SCHEDULE._replace(alpha=alpha, gamma=gamma)
    r_int = _execution_reward(xi_buf, 4, m_skill, rule, True)
    _skill_update(QL, Q, 2, 1, 4, R, r_int, 7, rule, schedule)
    M = hand_M(readings, split=2)  # SPEC §3: Xi_a = the first floor(4/2) readings
    expected_rint = r_p * math.exp(-abs(M - m_skill) / rho)  # eq. (7)
    target = expected_rint + (R if extrinsic else 0.0) + (gamma**4 * 0.5 if bootstrap else 0.0)
    assert r_int == pytest.approx(expected_rint, rel=1e-12)
    assert QL[2, 1] == pytest.approx((1 - alpha) * 1.0 + alpha * target, rel=1e-12)  # eq. (5)
    QL[2, 1] = 1.0
    assert np.all(QL == 1.0)  # only (s_L, L) moves


def test_eq5_after_one_step_has_no_intrinsic_reward():
    """k = 1: the first half is empty, so r_int = 0 (SPEC §6)."""
    QL = np.full((4, 1), 1.0)
    Q = np.zeros((4, 4))
    Q[3] = [0.0, 0.2, 0.0, 0.0]
    xi_buf = np.array([[0.0, 4.0], [1.0, 3.0]])
    r_int = _execution_reward(xi_buf, 1, 2.0, RULE, True)
    _skill_update(QL, Q, 0, 0, 1, -1.1, r_int, 3, RULE, SCHEDULE)
    assert r_int == 0.0
    assert QL[0, 0] == pytest.approx(0.8 + 0.2 * (-1.1 + 0.95 * 0.2))


# --- the proposed kernel, driven directly -----------------------------------------------------
def run_proposed(
    room, skills, skill_M, rng_action, rng_skill, *, episodes=1, max_steps=3, beta=0.5,
    gamma=0.95, tau0=0.2, qlam_init=1.0, alpha=0.2, partial_rule=PARTIAL_SEQUENCE,
):  # fmt: skip
    """One call of the Algorithm 1 kernel, with records built by field name."""
    table = SkillTable.from_skills(
        [SimpleNamespace(actions=a, M=m) for a, m in zip(skills, skill_M, strict=True)]
    )
    grid = Grid.from_room(room, PAPER)
    schedule = SCHEDULE._replace(
        episodes=episodes, max_steps=max_steps, alpha=alpha, gamma=gamma, tau0=tau0
    )
    rule = RULE._replace(beta=beta, qlam_init=qlam_init, partial_rule=partial_rule)
    log = EpisodeLog.allocate(episodes, room.blocked.size)
    out = log._asdict()
    out["Q"], out["QL"] = _proposed_experiment(
        grid, schedule, rule, table, rng_action, rng_skill, log, new_control()
    )
    return out


def test_skill_execution_updates_eq5_with_eq6_and_eq7(drawn_room):
    """A tiny temperature forces the biased action (Q = 0 elsewhere): the skill
    (RIGHT, UP, RIGHT) walks (1,1) -> (2,1) -> bump into (2,2) -> (3,1), and eq. (5) is applied
    once with R_L of eq. (6) over the three rewards and r_int of eq. (7)."""
    r = drawn_room
    gamma, m_skill = 0.95, 0.5
    out = run_proposed(
        r, [[RIGHT, UP, RIGHT]], [m_skill], np.random.default_rng(1), np.random.default_rng(2),
        tau0=1e-6, gamma=gamma,
    )  # fmt: skip
    assert (out["steps"][0], out["collisions"][0], out["executions"][0]) == (3, 1, 1)
    assert out["returns"][0] == pytest.approx(-0.1 - 1.1 - 0.1)
    # Readings (odometer from (1,1), range sum): (1,1) [0, 4], (2,1) [1, 3] twice, (3,1) [2, 6].
    # Split 1 | 3: mu_a = (0, 4), mu_b = (4/3, 4); Sigma_b = [[2/9, 2/3], [2/3, 2]] has rank 1
    # along v = (1, 3)/sqrt(10) with eigenvalue 20/9; the pseudo-inverse gives
    # M^2 = (delta . v)^2 / (20/9) = (16/90) (9/20) = 0.08.
    M = math.sqrt(0.08)
    r_int = 2.0 * math.exp(-abs(M - m_skill) / 10.0)
    R = -0.1 + gamma * -1.1 + gamma**2 * -0.1
    assert out["intrinsic"][0] == pytest.approx(r_int, rel=1e-9)
    # bootstrap gamma^3 max_a Q((3,1), a) = 0: (3,1) was never left
    assert out["QL"][r.start_state, 0] == pytest.approx(0.8 * 1.0 + 0.2 * (r_int + R), rel=1e-9)
    untouched = np.delete(out["QL"][:, 0], r.start_state)
    assert np.all(untouched == 1.0)
    Q = np.zeros_like(out["Q"])
    Q[r.state(1, 1), RIGHT] = 0.2 * -0.1
    Q[r.state(2, 1), UP] = 0.2 * -1.1
    Q[r.state(2, 1), RIGHT] = 0.2 * -0.1
    np.testing.assert_allclose(out["Q"], Q, atol=1e-15)  # eq. (4); the bias is never stored


def test_bias_of_eq8_at_steps_1_and_3(drawn_room):
    """At t_L = 1 and t_L = 3 the kernel draws from softmax(Q(s, .) + beta gamma^-(t_L - 1)
    Q_L e_{a_L(t_L)}). Replaying each run's uniforms through those probabilities (built here
    with softmax_probabilities) must give the kernel's trajectory, over many runs. gamma = 0.5
    makes gamma^-2 = 4 so that a wrong exponent changes the probabilities a lot."""
    r = drawn_room
    beta, gamma, qlam, tau = 0.5, 0.5, 0.25, 0.2
    skill = [RIGHT, UP, UP, RIGHT]  # longer than the episode: t_L = 1, 2, 3, one skill
    took_skill_action = np.zeros(3)
    for seed in range(250):
        out = run_proposed(
            r, [skill], [1.0], np.random.default_rng(seed), np.random.default_rng(seed + 1000),
            beta=beta, gamma=gamma, qlam_init=qlam, tau0=tau,
        )  # fmt: skip
        replay = np.random.default_rng(seed)
        Q = np.zeros_like(out["Q"])
        s, ret, coll = r.start_state, 0.0, 0
        for t_l in (1, 2, 3):
            values = Q[s].copy()
            values[skill[t_l - 1]] += beta * gamma ** (-(t_l - 1)) * qlam  # eq. (8)
            a = softmax_choice(values, tau, replay.random())
            took_skill_action[t_l - 1] += a == skill[t_l - 1]
            s2, collided = r.step(s, a)
            rew = _reward(collided, s2 == r.goal_state, REWARDS)
            _q_update(Q, s, a, rew, s2, 0.2, gamma)  # eq. (4), unbiased values
            s, ret, coll = s2, ret + rew, coll + collided
        assert out["collisions"][0] == coll and out["returns"][0] == pytest.approx(ret)
        assert np.array_equal(out["Q"], Q), seed
    # the bias is felt: P(a_L) = e^(b/tau) / (e^(b/tau) + 3) at a fresh cell, b = 0.125 at
    # t_L = 1 (P = 0.38) and b = 0.5 at t_L = 3 (P = 0.80 at a fresh cell)
    assert 0.28 < took_skill_action[0] / 250 < 0.48
    assert took_skill_action[2] / 250 > 0.6


def test_bias_of_eq8_decides_a_forced_choice(drawn_room):
    """Tiny temperature: the agent bumps UP into (2,2) at t_L = 2, so Q((2,1), UP) = -0.22;
    at t_L = 3 the skill asks UP again. With gamma = 0.5, beta = 0.5, Q_L = 0.15 the bias is
    0.075, 0.15, 0.3 at t_L = 1, 2, 3: only gamma^-(t_L - 1) at t_L = 3 outweighs -0.22, so the
    agent bumps a second time (an exponent of t_L - 2 or 0 would avoid it)."""
    r = drawn_room
    out = run_proposed(
        r, [[RIGHT, UP, UP, RIGHT]], [1.0], np.random.default_rng(0), np.random.default_rng(1),
        beta=0.5, gamma=0.5, qlam_init=0.15, tau0=1e-6,
    )  # fmt: skip
    assert out["collisions"][0] == 2
    assert out["Q"][r.state(2, 1), UP] == pytest.approx(0.8 * -0.22 + 0.2 * -1.1)
    low = run_proposed(
        r, [[RIGHT, UP, UP, RIGHT]], [1.0], np.random.default_rng(0), np.random.default_rng(1),
        beta=0.5, gamma=0.5, qlam_init=0.10, tau0=1e-6,
    )  # fmt: skip
    # bias 0.2 < 0.22: UP is not taken again (Q((2,1), UP) keeps its first update)
    assert low["Q"][r.state(2, 1), UP] == pytest.approx(-0.22)


@pytest.mark.parametrize(
    ("skill", "partial_rule", "has_rint"),
    [
        ([RIGHT] * 5, PARTIAL_SEQUENCE, True),  # cut short by the step limit: partial M
        ([RIGHT] * 5, PARTIAL_ZERO, False),  # ... or r_int = 0 (SPEC §6)
        ([RIGHT] * 3, PARTIAL_ZERO, True),  # complete at the step limit: never cut short
    ],
)
def test_cut_short_rule_at_the_step_limit(drawn_room, skill, partial_rule, has_rint):
    """A skill followed for 3 steps along y = 1 when the step limit (3) ends the episode:
    one execution, updated at the episode's end; its r_int follows cut_short_intrinsic
    only if the skill was cut short (k = 3 < T_L = 5), with both halves of its 4 readings
    non-empty."""
    out = run_proposed(
        drawn_room, [skill], [1.0], np.random.default_rng(0), np.random.default_rng(1),
        beta=1e3, tau0=1e-6, partial_rule=partial_rule,
    )  # fmt: skip
    assert out["steps"][0] == 3 and out["collisions"][0] == 0 and out["executions"][0] == 1
    assert (out["intrinsic"][0] > 0) == has_rint
