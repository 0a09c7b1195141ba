"""skillpaper.engine.hallway_learner: the options learner on the four-rooms hallway options is
Q-learning bit for bit without options, and uses the eight options when it has them."""

from __future__ import annotations

import numpy as np
import pytest

from skillpaper.analysis.rooms_example import (
    G1,
    START,
)
from skillpaper.engine.environment import (
    four_rooms,
)
from skillpaper.engine.planning import (
    OptionSet,
)
from skillpaper.engine.protocol import prepare_trial, run_experiment


# --- the paper's methods in four rooms -------------------------------------------------------
def test_hallway_learner_without_options_is_q_learning():
    from skillpaper.analysis.rooms_example import four_rooms_config
    from skillpaper.engine.hallway_learner import hallway_options_experiment
    from skillpaper.engine.protocol import stream
    from skillpaper.engine.records import EpisodeLog, Grid, Schedule, new_control

    cfg = four_rooms_config("G1", 2 / 3, episodes=8)
    room = four_rooms(START, G1)
    grid, sched = Grid.from_room(room, cfg), Schedule.from_config(cfg)
    n = room.blocked.size
    none = OptionSet((), np.zeros((0, n), np.int64), np.zeros((0, n), bool), np.zeros((0, n)),
                     np.zeros(0, bool))  # fmt: skip
    log = EpisodeLog.allocate(8, n)
    Q = hallway_options_experiment(grid, sched, none, True, stream(0, 0, 4, 0, 0), log,
                                   new_control())  # fmt: skip
    trial = prepare_trial(cfg.replace(n_skills=0), 0, 0, with_skills=False)
    q = run_experiment("q_learning", cfg.replace(n_skills=0), trial, 0, 0)
    assert np.array_equal(log.steps, q["steps"]) and np.array_equal(Q, q["Q"])


@pytest.mark.parametrize("p", [1.0, 2 / 3])
def test_options_learner_uses_the_hallway_options(p):
    from skillpaper.analysis.rooms_example import four_rooms_config

    cfg = four_rooms_config("G2", p, episodes=10).replace(n_skills=0)
    trial = prepare_trial(cfg, 0, 0, with_skills=False)
    out = run_experiment("options", cfg, trial, 0, 0)
    assert out["Q"].shape[1] == 4 + 8 and out["executions"].sum() > 0
    assert out["steps"].min() >= trial.shortest_path
