"""The affine invariant feature M, eqs. (1)-(3) of Sec. II, with SPEC §3's split and singular
handling: invariance as a property, agreement with scipy, singular cases, bad input."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.spatial.distance import mahalanobis

from skillpaper import generate_room, invariant_feature
from skillpaper.engine.invariant_feature import half_split, invariant_features
from skillpaper.engine.skills import feature_sequence


def parts(xi, split):
    """Means (eq. (2)) and biased covariances (eq. (3)) of Xi_a = xi[:split], Xi_b = the rest."""
    a, b = xi[:split], xi[split:]
    d = xi.shape[1]
    cov_a = np.atleast_2d(np.cov(a.T, bias=True)).reshape(d, d)
    cov_b = np.atleast_2d(np.cov(b.T, bias=True)).reshape(d, d)
    return a.mean(axis=0), b.mean(axis=0), cov_a + cov_b


def scipy_M(xi, split):
    """eq. (1) through scipy: Mahalanobis distance of the means with VI = (Sigma_a+Sigma_b)^-1."""
    mu_a, mu_b, S = parts(xi, split)
    return mahalanobis(mu_a, mu_b, np.linalg.inv(S))


def well_conditioned(S, limit=1e6):
    w = np.linalg.eigvalsh(S)
    return w[0] > 1e-9 * max(1.0, w[-1]) and w[-1] / w[0] < limit


floats = st.floats(-10, 10, allow_nan=False, allow_infinity=False, width=64)


@st.composite
def sequences(draw):
    """A sequence xi of shape (n, d), n in 4..12, d in 1..3, with enough readings in each half
    for Sigma_a + Sigma_b to be invertible."""
    d = draw(st.integers(1, 3))
    n = draw(st.integers(max(4, d + 4), 12))
    return draw(hnp.arrays(np.float64, (n, d), elements=floats))


@st.composite
def affine_maps(draw, d):
    A = draw(hnp.arrays(np.float64, (d, d), elements=st.floats(-3, 3, width=64)))
    c = draw(hnp.arrays(np.float64, (d,), elements=st.floats(-100, 100, width=64)))
    return A, c


# --- eq. (1)-(3) on non-singular cases ----------------------------------------------------
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(data=st.data())
def test_affine_invariance(data):
    """M(A xi + c) = M(xi) for invertible A (Sec. II; SPEC §3: tested as a property)."""
    xi = data.draw(sequences())
    n, d = xi.shape
    split = half_split(n)
    assume(well_conditioned(parts(xi, split)[2]))
    A, c = data.draw(affine_maps(d))
    assume(np.linalg.cond(A) < 100 and abs(np.linalg.det(A)) > 1e-3)
    moved = xi @ A.T + c
    assert invariant_feature(moved) == pytest.approx(invariant_feature(xi), rel=1e-6)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(xi=sequences(), split_frac=st.floats(0.0, 1.0))
def test_agrees_with_scipy_mahalanobis(xi, split_frac):
    n = xi.shape[0]
    split = 1 + int(split_frac * (n - 2))  # any split with two non-empty parts
    assume(well_conditioned(parts(xi, split)[2]))
    assert invariant_feature(xi, split=split) == pytest.approx(scipy_M(xi, split), rel=1e-6)
    default = half_split(n)
    if well_conditioned(parts(xi, default)[2]):
        assert invariant_feature(xi) == pytest.approx(scipy_M(xi, default), rel=1e-6)


def test_nearly_diagonal_covariance_agrees_with_scipy():
    """Sigma_a + Sigma_b close to diagonal (off-diagonal at roundoff level) with unequal
    variances: a well-conditioned case, so eq. (1) must agree with scipy."""
    rng = np.random.default_rng(1)
    z = np.sqrt(2.0) * np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    for _ in range(3000):
        a = rng.uniform(0.5, 2.0)
        c = a * 10 ** rng.uniform(0, 4)
        b = np.sqrt(a * c) * 10 ** rng.uniform(-16, -4) * rng.choice([-1.0, 1.0])
        L = np.linalg.cholesky(np.array([[a, b], [b, c]]) / 2)
        xi = np.vstack([rng.normal(size=2) + z @ L.T, 3 * rng.normal(size=2) + z @ L.T])
        S = parts(xi, 4)[2]
        if not well_conditioned(S, 1e5):
            continue
        assert invariant_feature(xi, split=4) == pytest.approx(scipy_M(xi, 4), rel=1e-6), S


def test_hand_computed_one_dimensional_case():
    # Xi_a = (0, 2): mu_a = 1, Sigma_a = 1; Xi_b = (4, 6, 8): mu_b = 6, Sigma_b = 8/3.
    # M = |1 - 6| / sqrt(1 + 8/3) = 5 / sqrt(11/3).
    xi = np.array([[0.0], [2.0], [4.0], [6.0], [8.0]])
    assert invariant_feature(xi, split=2) == pytest.approx(5 / np.sqrt(11 / 3))
    assert half_split(5) == 2 and invariant_feature(xi) == invariant_feature(xi, split=2)


def test_half_point_split():
    """SPEC §3: T actions give T + 1 readings, Xi_a = the first floor(T/2)."""
    assert [half_split(n) for n in (3, 4, 5, 9, 10)] == [1, 1, 2, 4, 4]
    xi = np.random.default_rng(2).normal(size=(9, 2))
    assert invariant_feature(xi) == invariant_feature(xi, split=4)
    assert invariant_feature(xi) != invariant_feature(xi, split=5)


# --- singular cases: finite, never NaN, and the pseudo-inverse's meaning ------------------
@pytest.mark.parametrize("mode", ["pinv", "ridge"])
@pytest.mark.parametrize("d", [1, 2, 3])
def test_singular_sequences_give_finite_values(mode, d):
    rng = np.random.default_rng(d)
    cases = [
        np.zeros((6, d)),  # constant
        np.tile(rng.normal(size=d), (9, 1)),  # constant, non-zero
        np.vstack([np.tile(rng.normal(size=d), (3, 1)), np.tile(rng.normal(size=d), (4, 1))]),
        np.outer(np.arange(7.0), rng.normal(size=d)) + rng.normal(size=d),  # collinear
        rng.normal(size=(2, d)),  # one reading in each half
        rng.normal(size=(3, d)),  # one reading in the first half
        np.vstack([rng.normal(size=(1, d)), np.tile(rng.normal(size=d), (5, 1))]),
    ]
    for xi in cases:
        m = invariant_feature(xi, singular_handling=mode)
        assert np.isfinite(m) and m >= 0, xi


@pytest.mark.parametrize("d", [1, 2, 3])
def test_constant_sequence_gives_zero(d):
    """A constant sequence has mu_a = mu_b, so M = 0 (with either inverse)."""
    for v in (np.sqrt(2.0), 0.1, np.sqrt(13.0), 1 / 3):
        for n in range(2, 13):
            xi = np.full((n, d), v)
            assert invariant_feature(xi) == pytest.approx(0.0, abs=1e-9), (v, n)
            assert invariant_feature(xi, singular_handling="ridge") == pytest.approx(0, abs=1e-6)


def test_two_constant_halves_with_pinv():
    """Sigma_a + Sigma_b = 0 exactly: its pseudo-inverse is 0, so M = 0 (SPEC §3)."""
    for v, w in [(np.sqrt(5.0), np.sqrt(8.0)), (0.1, 0.3), (1.0, 2.0)]:
        for n in range(3, 10):
            k = half_split(n)
            xi = np.array([[v, 4.0]] * k + [[w, 4.0]] * (n - k))
            assert invariant_feature(xi) == pytest.approx(0.0, abs=1e-9), (v, w, n)


@pytest.mark.parametrize("d", [2, 3])
def test_collinear_sequence_reduces_to_one_dimension(d):
    """xi_t = c + t v: mu_a - mu_b lies in the range of Sigma_a + Sigma_b, so the
    pseudo-inverse keeps affine invariance and M is the 1-D M of t (SPEC §3)."""
    rng = np.random.default_rng(10 + d)
    for _ in range(50):
        n = int(rng.integers(4, 13))
        t = rng.normal(size=n)
        xi = np.outer(t, rng.normal(size=d)) + rng.normal(size=d)
        assert invariant_feature(xi) == pytest.approx(invariant_feature(t[:, None]), rel=1e-6)


def test_pinv_drops_only_negligible_directions():
    # xi_2 has variance 1e-12 x that of xi_1: below rcond = 1e-10, so it counts as zero.
    xi = np.array([[0.0, 0.0], [2.0, 1e-6], [4.0, 0.0], [6.0, 1e-6], [8.0, 0.0]])
    expected = invariant_feature(xi[:, :1], split=2)
    assert invariant_feature(xi, split=2) == pytest.approx(expected, rel=1e-9)
    # variance ratio 1e-6, above rcond: the direction is kept, and the value matches scipy
    xi[:, 1] *= 1e3
    assert invariant_feature(xi, split=2) == pytest.approx(scipy_M(xi, 2), rel=1e-6)
    assert invariant_feature(xi, split=2) > 1.05 * expected  # and it matters


def test_ridge_mode_is_the_ridge_formula():
    rng = np.random.default_rng(3)
    for eps in (1e-6, 1e-3, 1e-1):
        for xi in (
            rng.normal(size=(7, 2)),
            np.outer(np.arange(6.0), [1.0, 2.0]),
            rng.normal(size=(3, 3)),
        ):
            split = half_split(len(xi))
            mu_a, mu_b, S = parts(xi, split)
            delta = mu_a - mu_b
            ref = np.sqrt(delta @ np.linalg.solve(S + eps * np.eye(xi.shape[1]), delta))
            got = invariant_feature(xi, singular_handling="ridge", ridge_eps=eps)
            assert got == pytest.approx(ref, rel=1e-6)
    xi = np.array([[0.0, 0.0], [1.0, 0.0]])  # Sigma = 0: ridge M = |delta| / sqrt(eps)
    assert invariant_feature(xi, singular_handling="ridge", ridge_eps=1e-2) == pytest.approx(10)
    assert invariant_feature(xi) == 0.0  # pseudo-inverse of 0 is 0


def exact_pinv_M(xi, split, rcond=1e-10):
    """Reference for grid data: means and covariances in exact rational arithmetic on the
    given floats, then numpy's pseudo-inverse with the same relative cut-off."""
    rows = [[Fraction(float(v)) for v in r] for r in xi]
    d = len(rows[0])

    def moments(part):
        k = len(part)
        mu = [sum(r[i] for r in part) / k for i in range(d)]
        S = [
            [sum((r[i] - mu[i]) * (r[j] - mu[j]) for r in part) / k for j in range(d)]
            for i in range(d)
        ]
        return mu, S

    (ma, Sa), (mb, Sb) = moments(rows[:split]), moments(rows[split:])
    S = np.array([[float(Sa[i][j] + Sb[i][j]) for j in range(d)] for i in range(d)])
    delta = np.array([float(ma[i] - mb[i]) for i in range(d)])
    if not S.any():
        return 0.0
    return float(np.sqrt(delta @ np.linalg.pinv(S, rcond=rcond, hermitian=True) @ delta))


def test_grid_walk_features_agree_with_an_exact_reference():
    """Feature sequences of random walks in test rooms (xi of Sec. IV-A, split of SPEC §3)."""
    rng = np.random.default_rng(4)
    checked = 0
    for _ in range(6):
        room = generate_room(rng, 15, 30)
        s = room.start_state
        states = [s]
        for _ in range(200):
            s, _ = room.step(s, int(rng.integers(4)))
            states.append(s)
        xi_all = feature_sequence(room, states)
        pos = 0
        while pos < 180:
            k = int(rng.integers(2, 15))
            xi = xi_all[pos : pos + k + 1]
            pos += k
            got = invariant_feature(xi, split=k // 2)
            assert got == pytest.approx(exact_pinv_M(xi, k // 2), rel=1e-6, abs=1e-9), xi
            checked += 1
    assert checked > 100


# --- bad input ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"xi": np.arange(5.0)}, r"xi must have shape \(n, d\).*got \(5,\)"),
        ({"xi": np.zeros((1, 2))}, r"n >= 2.*got \(1, 2\)"),
        ({"xi": np.zeros((4, 0))}, r"d >= 1.*got \(4, 0\)"),
        ({"xi": np.zeros((2, 3, 1))}, r"got \(2, 3, 1\)"),
        ({"xi": [[0.0, 1.0], [np.nan, 2.0], [1.0, 1.0]]}, "xi must be finite"),
        ({"xi": [[0.0], [np.inf], [1.0]]}, "xi must be finite"),
        ({"xi": np.zeros((5, 2)), "split": 0}, r"split=0 must be in \[1, 4\] for n=5"),
        ({"xi": np.zeros((5, 2)), "split": 5}, r"split=5 must be in \[1, 4\] for n=5"),
        ({"xi": np.zeros((5, 2)), "singular_handling": "svd"}, r"singular_handling='svd'"),
        (
            {"xi": np.zeros((5, 2)), "singular_handling": "ridge", "ridge_eps": 0.0},
            r"ridge_eps=0\.0",
        ),
    ],
)
def test_bad_input(kwargs, message):
    with pytest.raises(ValueError, match=message):
        invariant_feature(**kwargs)


@pytest.mark.parametrize("kw", [{}, {"singular_handling": "ridge", "ridge_eps": 1e-6},
                                {"split": 2}])  # fmt: skip
def test_a_batch_gives_each_sequence_the_bits_of_one_call(kw):
    rng = np.random.default_rng(5)
    xis = rng.normal(size=(40, 9, 2))
    xis[3, :, 1] = 1.0  # a constant reading: the singular case
    want = [invariant_feature(x, **kw) for x in xis]
    got = invariant_features(xis, **kw)
    assert got.shape == (40,) and got.tolist() == want  # bit for bit
    assert invariant_features(xis[:0], **kw).shape == (0,)


def test_a_batch_is_checked_like_one_call():
    with pytest.raises(ValueError, match=r"shape \(k, n, d\).*got \(9, 2\)"):
        invariant_features(np.zeros((9, 2)))
    bad = np.zeros((3, 9, 2))
    bad[2, 4, 0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        invariant_features(bad)
    with pytest.raises(ValueError, match="split=8 must be in"):
        invariant_features(np.zeros((3, 8, 2)), split=8)
    with pytest.raises(ValueError, match="ridge_eps"):
        invariant_features(np.zeros((3, 8, 2)), singular_handling="ridge", ridge_eps=0.0)
