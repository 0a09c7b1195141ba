"""skillpaper.book.verdicts.stress_tables: the stress chapter's headline numbers on a tiny
scale are the runs' own means, recomputed here from their arrays."""

from __future__ import annotations

import pytest

from skillpaper.analysis.stress import ROOM_SIDES
from skillpaper.book.verdicts.stress_tables import headline
from skillpaper.runs.scale import Scale


def test_headline_on_a_tiny_scale(tmp_path, monkeypatch):
    """The headline numbers are the runs' own means, recomputed here from their arrays: mean
    steps per episode of each learner, and steps over the BFS shortest path in the room-size
    study, which no learner can bring below 1."""
    from skillpaper.analysis.stress import LEARNERS4
    from skillpaper.book.verdicts.runs import BookRuns

    monkeypatch.setenv("SKILLPAPER_CACHE", str(tmp_path))
    scale = Scale("tiny", 1, 1, 3)
    out = headline(scale)
    runs = BookRuns(scale)  # the same runs, read back from the cache

    def steps(res, method):
        return float(res.steps[res.index(method)].mean())

    for m in ("q_learning", "options", "proposed"):
        assert out[m] == pytest.approx(steps(runs.results, m)), m
    assert out["macro_actions"] == pytest.approx(
        steps(runs.run("macro:strongest"), "macro_actions")
    )
    assert out["squared"] == pytest.approx(steps(runs.run("squared"), "proposed"))
    for m in LEARNERS4:
        for key, side in (("big", max(ROOM_SIDES)), ("base", runs.config.room_size)):
            res, name = runs.learner(f"size:{side}", m)
            per_trial = res.steps[res.index(name)].mean(axis=(1, 2)) / res.shortest_path
            assert out[f"ratio_{key}_{m}"] == pytest.approx(per_trial.mean()), (key, m)
            assert out[f"ratio_{key}_{m}"] >= 1.0, (key, m)
