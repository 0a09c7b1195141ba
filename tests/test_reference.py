"""The plain-Python reference (``benchmarks/reference.py``) against the engine.

The reference re-implements the room's rules, soft-max, eq. (4), the invariant feature of
eqs. (1)-(3) and Algorithm 1 (eqs. (5)-(8)) from SPEC, with Python's :mod:`random` in place of
the engine's PCG64 streams. So the two agree exactly where no randomness enters (one step of
the room, one M, one soft-max draw from a given uniform) and *in distribution* over learning
runs: on one fixed trial, ~20 experiments of each give per-experiment mean steps per episode
whose difference must lie within its sampling error (Welch's t-test), early (episodes 0-49)
and late (250-299), for Q-learning and for the proposed method. With 20 experiments the
standard error of a difference is about 1-2.5% of the mean, so a few per cent is detected
(a different beta, gamma, alpha or no r_int is). A negative control shows the same test
rejects a real difference (Q-learning against the proposed method).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from benchmarks import reference as ref  # the repository root is on pythonpath (pyproject)
from skillpaper import PaperConfig, invariant_feature, prepare_trial, run_experiment
from skillpaper.engine.environment import _reward, reward_params
from skillpaper.engine.softmax import softmax_probabilities  # noqa: E402

#: Experiments per implementation in the distribution tests.
N_EXPERIMENTS = 20
#: Episode windows compared: the learning phase and the learned phase (300 episodes, Sec. IV-A).
WINDOWS = {"episodes 0-49": slice(0, 50), "episodes 250-299": slice(250, 300)}
#: Significance level of each comparison (five comparisons: family-wise error <= 0.5%).
ALPHA = 0.001


@pytest.fixture(scope="module")
def config() -> PaperConfig:
    return PaperConfig()


@pytest.fixture(scope="module")
def trial(config):
    """Trial 0 of seed 0: test room, five skills (SPEC §4)."""
    return prepare_trial(config, seed=0, trial=0)


@pytest.fixture(scope="module")
def runs(config, trial) -> dict:
    """``runs[method][impl][metric]``: arrays ``[experiment, episode]`` for the reference and
    the engine, N_EXPERIMENTS experiments each on the same trial."""
    out = {}
    for method in ref.REFERENCE_METHODS:
        out[method] = {}
        for impl, run in (("reference", ref.run_reference), ("engine", run_experiment)):
            res = [run(method, config, trial, 0, x) for x in range(N_EXPERIMENTS)]
            out[method][impl] = {
                k: np.array([r[k] for r in res], dtype=float)
                for k in ("steps", "returns", "collisions", "intrinsic")
                if k in res[0]
            }
    return out


def welch(a, b) -> tuple[float, float, float]:
    """(p-value, mean difference, its standard error) of Welch's t-test on two samples."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    se = math.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
    p = stats.ttest_ind(a, b, equal_var=False).pvalue
    return float(p), float(a.mean() - b.mean()), se


# ---------------------------------------------------------------------------------------
# Exact agreement where no randomness enters
# ---------------------------------------------------------------------------------------
def test_move_and_reward_match_the_room(config, trial):
    """Every state and action of the test room: the same cell, collision and reward."""
    room = trial.room
    blocked = room.blocked.tolist()
    rewards = reward_params(
        config.step_reward, config.collision_reward, config.goal_reward, config.reward_rule
    )
    for s in range(room.blocked.size):
        if blocked[s]:
            continue
        for a in range(4):
            s2, collided = ref.move(blocked, room.width, s, a)
            assert (s2, collided) == room.step(s, a)
            at_goal = s2 == room.goal_state
            assert ref.reward(config, collided, at_goal) == _reward(collided, at_goal, rewards)


@pytest.mark.parametrize("rule", ["additive", "exclusive"])
def test_reward_rules(config, rule):
    """Both reward rules of SPEC §1 against the engine's kernel, every case."""
    cfg = config.replace(reward_rule=rule)
    rewards = reward_params(cfg.step_reward, cfg.collision_reward, cfg.goal_reward, rule)
    for collided in (False, True):
        for at_goal in (False, True):
            assert ref.reward(cfg, collided, at_goal) == pytest.approx(
                _reward(collided, at_goal, rewards)
            )


def test_softmax_choice_is_the_inverse_cdf():
    """A draw from uniform u picks the first index whose cumulative probability exceeds u."""
    values = [0.3, -1.0, 0.25, 0.0, 2.0]
    tau = 0.7
    cum = np.cumsum(softmax_probabilities(values, tau))
    edges = np.concatenate([[0.0], cum])
    for i in range(len(values)):
        u = 0.5 * (edges[i] + edges[i + 1])  # the middle of index i's interval

        class Fixed:
            def random(self, u=u):
                return u

        assert ref.softmax_choice(values, tau, Fixed()) == i


def test_temperature(config):
    for e in (0, 1, 150, 299):
        assert ref.temperature(config, e) == pytest.approx(config.tau(e), rel=1e-15)


@pytest.mark.parametrize("mode", ["pinv", "ridge"])
def test_invariant_feature_matches_the_engine(mode):
    """The 2 x 2 closed form against skillpaper.engine.invariant_feature: random sequences, and
    grid-like ones (integer xi_2, repeated readings) where Sigma_a + Sigma_b is singular."""
    rng = np.random.default_rng(5)
    cases = [rng.normal(size=(n, 2)) for n in (3, 4, 7, 12)]
    cases += [np.column_stack([np.arange(n, dtype=float), np.full(n, 4.0)]) for n in (3, 6)]
    cases.append(np.array([[0.0, 3.0], [0.0, 3.0], [1.0, 4.0], [1.0, 4.0], [1.0, 4.0]]))
    cases += [
        np.column_stack([np.sqrt(np.arange(n)), rng.integers(0, 9, size=n)]).astype(float)
        for n in (5, 9, 14)
    ]
    for xi in cases:
        split = (len(xi) - 1) // 2  # SPEC §3
        got = ref.invariant_feature(xi.tolist(), split, mode)
        want = invariant_feature(xi, split=split, singular_handling=mode)
        assert got == pytest.approx(want, rel=1e-7, abs=1e-9), xi


def test_skill_M_from_the_reference(config, trial):
    """M_Lambda of every skill of the trial, recomputed along its acquisition walk."""
    for sk in trial.skills:
        states, _ = sk.room.walk(sk.actions)
        xi = [(ref.odometer(int(s), sk.room.start_state, sk.room.width, "euclidean"),
               sk.room.range_sum[int(s)]) for s in states]  # fmt: skip
        if len(xi) < 3:
            continue
        assert ref.invariant_feature(xi, (len(xi) - 1) // 2) == pytest.approx(sk.M, abs=1e-9)


def test_proposed_with_beta_zero_is_q_learning(config, trial):
    """SPEC §6: with beta = 0 the proposed method is Q-learning on the same action stream."""
    cfg = config.replace(episodes=40, beta=0.0)
    q = ref.run_reference("q_learning", cfg, trial, 3, 1)
    p = ref.run_reference("proposed", cfg, trial, 3, 1)
    for key in ("steps", "returns", "collisions"):
        assert p[key] == q[key]


# ---------------------------------------------------------------------------------------
# Agreement in distribution
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("window", list(WINDOWS))
@pytest.mark.parametrize("method", ref.REFERENCE_METHODS)
def test_mean_steps_agree(runs, method, window):
    """Per-experiment mean steps per episode in ``window``: reference and engine do not differ
    beyond sampling error (Welch's t-test at ALPHA)."""
    sl = WINDOWS[window]
    a = runs[method]["reference"]["steps"][:, sl].mean(axis=1)
    b = runs[method]["engine"]["steps"][:, sl].mean(axis=1)
    p, diff, se = welch(a, b)
    assert p > ALPHA, (
        f"{method}, {window}: reference {a.mean():.1f} vs engine {b.mean():.1f} steps "
        f"(difference {diff:.1f} +- {se:.1f}, p = {p:.2g})"
    )
    # and the comparison is sharp enough to mean something: at ALPHA a difference of about
    # four standard errors is detected; that must be a small fraction of the mean
    assert 4 * se < 0.15 * b.mean(), f"{method}, {window}: too few experiments (se {se:.2f})"


def test_mean_intrinsic_reward_agrees(runs):
    """Fig. 11's statistic, the mean r_int per skill execution over all episodes."""
    a = np.nanmean(runs["proposed"]["reference"]["intrinsic"], axis=1)
    b = np.nanmean(runs["proposed"]["engine"]["intrinsic"], axis=1)
    p, diff, se = welch(a, b)
    assert p > ALPHA, f"r_int {a.mean():.3f} vs {b.mean():.3f} (p = {p:.2g})"


@pytest.mark.parametrize("window", list(WINDOWS))
def test_the_comparison_detects_a_real_difference(runs, window):
    """Negative control: the same test on Q-learning against the proposed method (both
    from the reference) rejects, so the agreement above is not for lack of power."""
    sl = WINDOWS[window]
    a = runs["q_learning"]["reference"]["steps"][:, sl].mean(axis=1)
    b = runs["proposed"]["reference"]["steps"][:, sl].mean(axis=1)
    p, _, _ = welch(a, b)
    assert p < ALPHA
