"""The stress-test settings (skillpaper.analysis.stress): valid configs and the scaling of the
room-size study (the headline numbers: test_stress_tables)."""

from __future__ import annotations

import pytest

from skillpaper import PaperConfig
from skillpaper.analysis.stress import (
    GOAL_PLACEMENTS,
    ROOM_SIDES,
    size_config,
    size_scale,
)
from skillpaper.runs.scale import Scale


def test_goal_placements_are_valid_and_distinct():
    goals = set()
    for changes in GOAL_PLACEMENTS.values():
        cfg = PaperConfig(**changes)
        goals.add((cfg.start, cfg.goal, cfg.goal_placement))
    assert len(goals) == len(GOAL_PLACEMENTS)


@pytest.mark.parametrize("side", ROOM_SIDES)
def test_size_config_keeps_density_and_scales_the_schedule(side):
    base = PaperConfig()
    cfg = size_config(base, side)
    f = (side / 15) ** 2
    assert cfg.room_size == side and cfg.skill_room_size == 5
    assert cfg.n_obstacles / (side - 2) ** 2 == pytest.approx(30 / 169, abs=0.5 / (side - 2) ** 2)
    assert cfg.episodes == round(300 * f) and cfg.tau_decay == pytest.approx(200 * f)
    assert cfg.max_steps == round(300 * side / 15)
    # the stretched schedule: the same temperature at the same share of the episodes
    assert cfg.tau(cfg.episodes - 1) == pytest.approx(base.tau(299), rel=0.02)
    assert size_scale(Scale("x", 1, 1, 7), cfg).episodes == cfg.episodes
