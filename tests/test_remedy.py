"""skillpaper.analysis.remedy: the rules that pick a remedy and judge it on numbers made up for
the test, and the separation of the development and test seeds."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from skillpaper.analysis import remedy
from skillpaper.analysis.stress import GOAL_PLACEMENTS
from skillpaper.runs import cache as cache_mod
from skillpaper.runs.scale import Scale

TINY = Scale("smoke", trials=2, experiments=2, episodes=30)


# --- the remedy -------------------------------------------------------------------------
def _dev_table(overall, kept):
    cols = ["q_learning", "proposed", *overall]
    t = pd.DataFrame(index=["all placements", "kept gain, default room"], columns=cols)
    t.loc["all placements"] = [150.0, 120.0, *overall.values()]
    t.loc["kept gain, default room"] = [0.0, 1.0, *kept.values()]
    return t.astype(float)


def test_pick_remedy_rule():
    t = _dev_table({"a": 100.0, "b": 90.0, "c": 95.0}, {"a": 0.95, "b": 0.5, "c": 0.92})
    assert remedy.pick_remedy(t) == {"pick": "c", "kept": True, "eligible": ["a", "c"]}
    t = _dev_table({"a": 100.0, "b": 90.0}, {"a": 0.5, "b": 0.6})
    assert remedy.pick_remedy(t) == {"pick": "b", "kept": False, "eligible": []}
    t = _dev_table({"a": 130.0}, {"a": 1.0})
    assert remedy.pick_remedy(t)["pick"] is None


def test_remedy_verdict_rule():
    rng = np.random.default_rng(0)
    q = 130 + rng.normal(0, 5, 30)
    p = 35 + rng.normal(0, 3, 30)
    default_ok = {
        "q_learning": q,
        "proposed": p,
        "remedy": p + 2 + rng.normal(0, 1, 30),
    }  # keeps ~98 %
    default_bad = {
        "q_learning": q,
        "proposed": p,
        "remedy": p + 30 + rng.normal(0, 1, 30),
    }  # keeps ~68 %
    rq = 80 + rng.normal(0, 5, 30)
    random_ok = {"q_learning": rq, "proposed": rq + 100, "remedy": rq - 1 + rng.normal(0, 1, 30)}
    random_bad = {"q_learning": rq, "proposed": rq + 100, "remedy": rq + 20 + rng.normal(0, 1, 30)}
    ok = remedy.remedy_verdict({"default room": default_ok, "random goals": random_ok})
    assert ok["success"] and ok["kept"] > 0.9
    assert not remedy.remedy_verdict({"default room": default_bad, "random goals": random_ok})[
        "success"
    ]
    bad = remedy.remedy_verdict({"default room": default_ok, "random goals": random_bad})
    assert not bad["success"] and bad["p_worse_holm"] < 0.05
    assert bad["p_kept_holm"] >= bad["p_kept"]


def test_the_test_seed_is_never_used_by_the_development_runs(monkeypatch, tmp_path):
    """Every run of the development set (and of the stress chapter's shared runs it reads)
    is at DEV_SEED; TEST_SEED is another seed, used by the held-out runs only."""
    seeds = []

    def spy(*args, **kwargs):
        seeds.append(kwargs.get("seed", 0))
        kwargs["directory"] = tmp_path
        return cache_mod.cached_protocol(*args, **kwargs)

    monkeypatch.setattr(remedy, "cached_protocol", spy)
    runs = remedy.development_runs(TINY)
    assert set(runs) == set(GOAL_PLACEMENTS)
    assert len(seeds) == len(GOAL_PLACEMENTS) * (1 + len(remedy.CANDIDATES))
    assert set(seeds) == {remedy.DEV_SEED} and remedy.TEST_SEED != remedy.DEV_SEED
    table = remedy.development_table(runs)
    assert table.loc["kept gain, default room", "proposed"] == pytest.approx(1.0)
    seeds.clear()
    held = remedy.held_out_runs(next(iter(remedy.CANDIDATES)), TINY)
    assert set(seeds) == {remedy.TEST_SEED}
    assert set(held) == {"default room", "random goals"}
