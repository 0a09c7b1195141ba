"""skillpaper.book.verdicts.runs: a method's mean steps and per-trial means against the
hand-made steps, and the named runs of one build (the shared run read once, an unknown name
refused)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import fake_results

from skillpaper.analysis.stress import GOAL_PLACEMENTS, ROOM_SIDES
from skillpaper.book.verdicts.runs import RUN_NAMES, BookRuns, mean_steps, trial_means
from skillpaper.runs.scale import Scale


def test_mean_steps_and_trial_means_follow_the_steps():
    rng = np.random.default_rng(4)
    steps = rng.integers(10, 200, size=(3, 4, 2, 6))  # [method, trial, experiment, episode]
    res = fake_results(steps)
    np.testing.assert_allclose(trial_means(res, "options"), steps[1].mean(axis=(1, 2)))
    assert mean_steps(res) == pytest.approx(steps[2].mean(axis=(1, 2)).mean())
    assert mean_steps(res, "q_learning", last=2) == pytest.approx(
        steps[0][:, :, -2:].mean(axis=(1, 2)).mean()
    )


def test_run_names_cover_every_placement_and_side():
    assert len(set(RUN_NAMES)) == len(RUN_NAMES)
    assert {f"goal:{g}" for g in GOAL_PLACEMENTS} | {f"size:{s}" for s in ROOM_SIDES} <= set(
        RUN_NAMES
    )
    assert {"base", "macro", "macro:strongest", "noint", "squared"} <= set(RUN_NAMES)


def test_the_shared_run_stands_for_the_papers_placement_and_side(tmp_path, monkeypatch):
    monkeypatch.setenv("SKILLPAPER_CACHE", str(tmp_path))
    runs = BookRuns(Scale("tiny", 1, 1, 3))
    (paper,) = [g for g, changes in GOAL_PLACEMENTS.items() if not changes]
    assert runs.run("base") is runs.results
    assert runs.run(f"goal:{paper}") is runs.results
    assert runs.run(f"size:{runs.config.room_size}") is runs.results
    assert runs.results.steps.shape[1:] == (1, 1, 3)
    with pytest.raises(KeyError, match="no run named 'goal:nowhere'"):
        runs.run("goal:nowhere")
