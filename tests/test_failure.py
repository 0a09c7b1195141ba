"""skillpaper.analysis.failure: the decision rules of the failure's mechanism and of its control
on numbers made up for the test, the diagnostic run against the protocol's (and cached), its
mechanism table, and the corner region it counts."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from skillpaper import PaperConfig, prepare_trial
from skillpaper.analysis import failure
from skillpaper.analysis.failure import corner_region
from skillpaper.engine.proposed import DIAGNOSTICS
from skillpaper.runs.cache import cached_protocol
from skillpaper.runs.scale import Scale

TINY = Scale("smoke", trials=2, experiments=2, episodes=30)


# --- the mechanism ----------------------------------------------------------------------
def test_episode_windows():
    assert failure.episode_windows(300)[0] == (0, 10) and failure.episode_windows(300)[-1] == (
        250,
        300,
    )
    w = failure.episode_windows(60)
    assert w[0][0] == 0 and w[-1][1] == 60 and all(b > a for a, b in w)
    with pytest.raises(ValueError):
        failure.episode_windows(0)


def _table(**cols):
    return pd.DataFrame(cols, index=["0–9", "250–299"])


def test_mechanism_explains_failure_rule():
    ok = dict(target=[0.9, 0.8], R_Lambda=[-0.6, -0.7], bootstrap=[-0.2, -0.3])
    ok |= {"b / tau": [2.6, 9.3], "corner": [0.3, 0.87], "reached": [0.01, 0.001]}
    assert failure.mechanism_explains_failure(_table(**ok))["holds"]
    for key, bad in (
        ("target", [0.9, -0.1]),
        ("b / tau", [9.3, 2.6]),
        ("corner", [0.3, 0.4]),
        ("reached", [0.01, 0.2]),
    ):
        out = failure.mechanism_explains_failure(_table(**(ok | {key: bad})))
        assert not out["holds"], key


def test_control_recovers_rule():
    p = np.array([300.0, 290.0, 299.0, 280.0])
    out = failure.control_recovers(p, p - [180, 170, 185, 160], p - 220)
    assert out["recovers"] and out["control"] < out["proposed"]
    assert not failure.control_recovers(p, p + [1, -1, 2, -2], p - 220)["recovers"]


@pytest.fixture(scope="module")
def diag_run(tmp_path_factory):
    return failure.diagnostic_run(scale=TINY, directory=tmp_path_factory.mktemp("diag"))


def test_the_diagnostic_run_is_the_protocol_run(diag_run, tmp_path):
    """The diagnostics path learns exactly what the protocol run learns (same steps)."""
    res = cached_protocol(
        PaperConfig().replace(**failure.FAILING_GOAL), ("proposed",), TINY, directory=tmp_path
    )
    assert np.array_equal(diag_run["steps"], res.steps[0])
    d = diag_run["diag"]
    assert d.shape == (2, 2, 30, len(DIAGNOSTICS))
    col = DIAGNOSTICS.index
    assert np.array_equal(d[..., col("steps")], res.steps[0])
    assert np.all(d[..., col("favoured")] <= d[..., col("steps")])
    assert np.all(d[..., col("in_region")] <= d[..., col("steps")])
    np.testing.assert_array_equal(d[..., col("updates")], res.executions[0])


def test_the_diagnostic_run_is_cached(diag_run, tmp_path_factory):
    directory = tmp_path_factory.mktemp("diag2")
    a = failure.diagnostic_run(scale=TINY, directory=directory)
    assert list(directory.glob("diag-*.npz"))
    b = failure.diagnostic_run(scale=TINY, directory=directory)
    assert failure.fingerprint(a) == failure.fingerprint(b) == failure.fingerprint(diag_run)


def test_mechanism_table_of_a_run(diag_run):
    table = failure.mechanism_table(diag_run)
    assert len(table) == len(failure.episode_windows(30))
    for col in ("favoured", "corner", "reached", "r_int share"):
        assert table[col].between(0, 1).all(), col
    np.testing.assert_allclose(
        table["target"], table[["r_int", "R_Lambda", "bootstrap"]].sum(axis=1)
    )
    cfg = diag_run["config"]
    assert table["tau"].iloc[0] == pytest.approx(np.mean([cfg.tau(e) for e in range(1)]))


SEED = 0


#: Short runs whose temperature falls fast, so that tau / tau0 is far from 1.
BASE = PaperConfig(episodes=6, max_steps=80, tau0=0.5, tau_decay=3.0, goal_x=15, goal_y=1)


@pytest.fixture(scope="module")
def trial():
    return prepare_trial(BASE, SEED, 1)


def test_corner_region(trial):
    room = trial.room
    mask = corner_region(room)
    expected = {
        room.state(x, y)
        for x in range(11, 16)
        for y in range(11, 16)
        if not room.blocked[room.state(x, y)]
    }
    assert set(np.flatnonzero(mask)) == expected and room.state(15, 15) in expected
    with pytest.raises(ValueError, match="side"):
        corner_region(room, 0)
