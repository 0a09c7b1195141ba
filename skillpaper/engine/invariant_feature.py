"""The affine transformation invariant feature M of Sec. II, eqs. (1)-(3).

For a sequence Xi of feature vectors split into a first part Xi_a and the rest Xi_b,

    M = sqrt((mu_a - mu_b)^T (Sigma_a + Sigma_b)^{-1} (mu_a - mu_b))        eq. (1)

with mu and Sigma the mean (2) and the biased (1/k) covariance (3) of each part. Replacing
every xi by A xi + c with an invertible A leaves M unchanged.

On a grid, Sigma_a + Sigma_b is often singular (a straight walk keeps xi_2 constant, say).
SPEC §3 [choice]: the default inverse is the Moore-Penrose pseudo-inverse (eigenvalues below
``rcond * largest`` count as zero), so M stays finite, and stays affine invariant whenever
mu_a - mu_b lies in the range of Sigma_a + Sigma_b; the alternative is a ridge
(Sigma_a + Sigma_b + eps I)^{-1}. M is never NaN.

The split: a skill execution of T actions yields T+1 readings; "segmented in the half point"
(Sec. IV-A) is read as Xi_a = the first floor(T/2) readings, Xi_b = the rest (SPEC §3
[choice]), i.e. ``split = (n - 1) // 2`` for n readings.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .records import PINV, RIDGE, SPLIT_CEIL, kernel_code

__all__ = ["invariant_feature", "invariant_features", "half_split"]


@njit(cache=True, nogil=True, inline="always")
def _half_split(n, rule):
    """Kernel of :func:`half_split`."""
    if rule == SPLIT_CEIL:
        return n - (n - 1) // 2
    return (n - 1) // 2


def half_split(n: int, rule: str = "floor") -> int:
    """Readings in Xi_a for a sequence of ``n`` readings (``n - 1`` actions), SPEC §3.

    ``rule="floor"`` (default): the first floor((n - 1)/2); ``"ceil"``: the mirror split,
    Xi_b gets floor((n - 1)/2). Either way both parts are non-empty for n >= 3."""
    return int(_half_split(int(n), kernel_code("feature_split", rule)))


@njit(cache=True, nogil=True)
def _invariant_feature(xi, n, split, mode, eps, rcond):
    """Kernel of eqs. (1)-(3) on the first ``n`` rows of ``xi`` (shape (>= n, d)).

    Xi_a = rows [0, split), Xi_b = rows [split, n); both must be non-empty."""
    d = xi.shape[1]
    ka = split
    kb = n - split
    mu_a = np.zeros(d)
    mu_b = np.zeros(d)
    # === eq. (2): means of the two parts (summed relative to each part's first reading, so a
    # constant part has its mean, and a zero covariance, exactly) === #
    for t in range(ka):
        for i in range(d):
            mu_a[i] += xi[t, i] - xi[0, i]
    for t in range(split, n):
        for i in range(d):
            mu_b[i] += xi[t, i] - xi[split, i]
    for i in range(d):
        mu_a[i] = xi[0, i] + mu_a[i] / ka
        mu_b[i] = xi[split, i] + mu_b[i] / kb
    # === eq. (3): biased covariances, summed: S = Sigma_a + Sigma_b === #
    S = np.zeros((d, d))
    for t in range(ka):
        for i in range(d):
            for j in range(d):
                S[i, j] += (xi[t, i] - mu_a[i]) * (xi[t, j] - mu_a[j]) / ka
    for t in range(split, n):
        for i in range(d):
            for j in range(d):
                S[i, j] += (xi[t, i] - mu_b[i]) * (xi[t, j] - mu_b[j]) / kb
    delta = mu_a - mu_b
    if mode == RIDGE:
        for i in range(d):
            S[i, i] += eps
    # === eq. (1): delta^T S^{-1} delta through the eigen-decomposition of S === #
    if d == 1:
        lam = S[0, 0]
        if mode == PINV and lam <= 0.0:
            return 0.0
        return np.sqrt(delta[0] * delta[0] / lam)
    if d == 2:
        a = S[0, 0]
        b = S[0, 1]
        c = S[1, 1]
        half_tr = 0.5 * (a + c)
        disc = np.sqrt(0.25 * (a - c) * (a - c) + b * b)
        l1 = half_tr + disc  # largest eigenvalue
        l2 = half_tr - disc
        if l1 <= 0.0:
            return 0.0
        if abs(b) > 0.0:
            # eigenvector of l1 in whichever form has no cancellation (l1 - c >= a - c, or
            # l1 - a >= c - a); both components cannot vanish since b != 0
            if a >= c:
                v1x, v1y = l1 - c, b
            else:
                v1x, v1y = b, l1 - a
        elif a >= c:
            v1x, v1y = 1.0, 0.0
        else:
            v1x, v1y = 0.0, 1.0
        norm = np.hypot(v1x, v1y)  # no underflow to 0 for tiny b
        v1x /= norm
        v1y /= norm
        p1 = v1x * delta[0] + v1y * delta[1]
        p2 = -v1y * delta[0] + v1x * delta[1]
        q = p1 * p1 / l1
        if mode == RIDGE or l2 > rcond * l1:
            q += p2 * p2 / l2
        return np.sqrt(q)
    w, V = np.linalg.eigh(S)
    lmax = w[d - 1]
    if lmax <= 0.0:
        return 0.0
    q = 0.0
    for i in range(d):
        if mode == RIDGE or w[i] > rcond * lmax:
            p = 0.0
            for j in range(d):
                p += V[j, i] * delta[j]
            q += p * p / w[i]
    return np.sqrt(q)


def invariant_feature(
    xi,
    split: int | None = None,
    singular_handling: str = "pinv",
    ridge_eps: float = 1e-3,
    rcond: float = 1e-10,
) -> float:
    """Affine invariant feature M of a sequence of feature vectors, eqs. (1)-(3).

    Parameters
        xi: array of shape (n, d), the readings xi_1..xi_n in time order.
        split: number of readings in the first part Xi_a; default the half point of SPEC §3,
            ``(n - 1) // 2``. Both parts must hold at least one reading.
        singular_handling: ``"pinv"`` (default) or ``"ridge"``, SPEC §3.
        ridge_eps: eps of the ridge alternative.
        rcond: relative eigenvalue cut-off of the pseudo-inverse.

    Returns
        M >= 0, finite.
    """
    arr = np.asarray(xi, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[0] < 2 or arr.shape[1] < 1:
        raise ValueError(f"xi must have shape (n, d) with n >= 2 and d >= 1, got {arr.shape}")
    n, split, mode = _checked(arr, split, singular_handling, ridge_eps)
    return float(
        _invariant_feature(
            np.ascontiguousarray(arr),
            n,
            int(split),
            mode,
            float(ridge_eps),
            float(rcond),
        )
    )


def _checked(arr, split, singular_handling, ridge_eps) -> tuple[int, int, int]:
    """``(n, split, mode)`` of readings ``arr`` (``(..., n, d)``), each argument checked."""
    if not np.all(np.isfinite(arr)):
        raise ValueError("xi must be finite")
    n = arr.shape[-2]
    if split is None:
        split = max(half_split(n), 1)
    if not 1 <= split <= n - 1:
        raise ValueError(f"split={split} must be in [1, {n - 1}] for n={n} readings")
    mode = kernel_code("singular_handling", singular_handling)
    if not ridge_eps > 0:
        raise ValueError(f"ridge_eps={ridge_eps!r} must be > 0")
    return n, int(split), mode


def invariant_features(
    xis,
    split: int | None = None,
    singular_handling: str = "pinv",
    ridge_eps: float = 1e-3,
    rcond: float = 1e-10,
) -> np.ndarray:
    """M of each of ``k`` sequences of the same length, eqs. (1)-(3): the values
    :func:`invariant_feature` gives each, bit for bit, with the arguments checked once.

    Parameters
        xis: array of shape (k, n, d), ``k`` sequences of ``n`` readings, for example one
            sequence under ``k`` affine maps.
        split, singular_handling, ridge_eps, rcond: as :func:`invariant_feature`, for all.

    Returns
        array of shape (k,), each M >= 0 and finite.
    """
    arr = np.asarray(xis, dtype=np.float64)
    if arr.ndim != 3 or arr.shape[1] < 2 or arr.shape[2] < 1:
        raise ValueError(f"xis must have shape (k, n, d) with n >= 2 and d >= 1, got {arr.shape}")
    n, split, mode = _checked(arr, split, singular_handling, ridge_eps)
    arr = np.ascontiguousarray(arr)
    eps, cut = float(ridge_eps), float(rcond)
    return np.array([_invariant_feature(x, n, split, mode, eps, cut) for x in arr], dtype=float)
