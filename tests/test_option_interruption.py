"""option_interruption (SPEC §10): False runs every option to its termination."""

from __future__ import annotations

import numpy as np
import pytest

from skillpaper import PaperConfig, prepare_trial
from skillpaper.engine.environment import LEFT, Room
from skillpaper.engine.options import _options_experiment
from skillpaper.engine.protocol import run_experiment
from skillpaper.engine.records import (
    TERM_AREA_EXIT,
    EpisodeLog,
    Grid,
    OptionTable,
    Schedule,
    new_control,
)


def _run(interruption: bool):
    """A 3 x 3 room without obstacles that is one area; one option that moves LEFT in every
    cell and never terminates (area_exit, and the agent cannot leave the area). Once chosen
    without interruption it pushes the agent against the left wall (away from the goal (3,3)) until the step limit."""
    cfg = PaperConfig(episodes=40, max_steps=50)
    room = Room(size=3, obstacles=np.zeros((0, 2), dtype=np.int64), sensor_range=2)
    n = room.blocked.size
    interior = room.blocked == 0
    action = np.where(interior, LEFT, -1).astype(np.int64).reshape(n, 1)
    area = np.where(interior, 0, -1).astype(np.int64)
    table = OptionTable(action, area, np.zeros(n, dtype=np.uint8), TERM_AREA_EXIT, interruption)
    log = EpisodeLog.allocate(cfg.episodes, n)
    _options_experiment(
        Grid.from_room(room, cfg), Schedule.from_config(cfg), table,
        np.random.default_rng(5), log, new_control(),
    )  # fmt: skip
    return log, cfg


def test_without_interruption_an_option_runs_to_the_step_limit():
    log, cfg = _run(False)
    used = log.executions > 0
    assert used.any()
    assert (log.steps[used] == cfg.max_steps).all()


def test_with_interruption_the_agent_gets_out():
    log, cfg = _run(True)
    used = log.executions > 0
    assert used.any()
    assert (log.steps[used] < cfg.max_steps).any()


@pytest.mark.parametrize("interruption", [True, False])
def test_option_interruption_through_the_protocol(interruption):
    cfg = PaperConfig(episodes=30, option_interruption=interruption)
    trial = prepare_trial(cfg, seed=0, trial=0)
    out = run_experiment("options", cfg, trial, seed=0, experiment=0)
    base = run_experiment("options", PaperConfig(episodes=30), trial, seed=0, experiment=0)
    assert np.array_equal(out["steps"], base["steps"]) == interruption
