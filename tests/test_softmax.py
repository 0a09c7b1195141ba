"""skillpaper.engine.softmax: the soft-max selection every learner uses (Sec. IV-A), its
temperature schedule, and the kernel's inverse-CDF draw against the probabilities, ties
included."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import softmax_choice

from skillpaper.engine.softmax import _softmax_sample, softmax_probabilities, temperature


# --- soft-max (Sec. IV-A) --------------------------------------------------------------------
def test_softmax_probabilities_and_schedule():
    p = softmax_probabilities([1.0, 0.0, 0.0, 0.5], tau=0.5)
    e = np.exp(np.array([1.0, 0.0, 0.0, 0.5]) / 0.5)
    np.testing.assert_allclose(p, e / e.sum())
    assert temperature(0) == pytest.approx(0.2)
    assert temperature(200) == pytest.approx(0.2 * math.exp(-1))
    with pytest.raises(ValueError, match="tau=0"):
        softmax_probabilities([0.0, 1.0], 0)


def test_softmax_kernel_draws_by_the_probabilities():
    rng = np.random.default_rng(0)
    buf = np.empty(6)
    for _ in range(2000):
        n = int(rng.integers(1, 7))
        values = rng.normal(size=6)
        tau = float(rng.uniform(0.05, 2.0))
        u = float(rng.random())
        assert _softmax_sample(values.reshape(1, -1), 0, n, tau, u, buf) == softmax_choice(
            values[:n], tau, u
        )


def test_softmax_gives_tied_values_equal_shares():
    """Tied best values share the soft-max probability equally, wherever the tie stands."""
    for values in ([0.5, 0.1, 0.5, 0.5], [0.5, 0.5, 0.1, 0.1], [0.1, 0.1, 0.5, 0.5]):
        table = np.array([values])
        buf = np.empty(4)
        draws = [_softmax_sample(table, 0, 4, 0.01, u, buf) for u in np.linspace(0, 1, 999, False)]
        counts = np.bincount(draws, minlength=4)
        tied = np.flatnonzero(np.array(values) == 0.5)
        assert counts[tied].min() >= counts[tied].max() - 1, (values, counts)
