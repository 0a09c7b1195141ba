"""Start and goal as settings (SPEC §10): validation, obstacle placement around them, the
random goal per trial, and every learner's kernel in a room with a moved start and goal."""

from __future__ import annotations

import numpy as np
import pytest

from skillpaper import PaperConfig, prepare_trial
from skillpaper.engine.environment import generate_room
from skillpaper.engine.protocol import run_experiment


def test_defaults_are_the_papers():
    c = PaperConfig()
    assert (c.start, c.goal, c.goal_placement) == ((1, 1), (15, 15), "fixed")
    assert PaperConfig(room_size=6, n_obstacles=5, n_skills=0).goal == (6, 6)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"goal_x": 16}, "goal_x=16 must be in"),
        ({"start_y": 0}, "start_y=0 must be in"),
        ({"start_x": 15, "start_y": 15}, "must differ"),
        ({"goal_placement": "random", "goal_x": 3}, "must be left at 0"),
        ({"goal_placement": "middle"}, "goal_placement='middle' is not one of"),
    ],
)
def test_bad_start_or_goal_is_named(changes, message):
    with pytest.raises(ValueError, match=message):
        PaperConfig(**changes)


def test_default_room_draws_are_unchanged():
    """The paper's start and goal lie on the free ring: the same draws as the plain rule."""
    a = generate_room(np.random.default_rng(7), 15, 30)
    rng = np.random.default_rng(7)
    idx = np.sort(rng.choice(13 * 13, size=30, replace=False))
    expect = np.stack([2 + idx % 13, 2 + idx // 13], axis=1)
    assert np.array_equal(a.obstacles, expect)


def test_interior_goal_is_never_an_obstacle_and_is_reachable():
    for seed in range(40):
        room = generate_room(np.random.default_rng(seed), 15, 60, goal=(8, 8), start=(3, 3))
        cells = {tuple(map(int, c)) for c in room.obstacles}
        assert (8, 8) not in cells and (3, 3) not in cells and len(cells) == 60
        assert room.shortest_path_length() > 0
    with pytest.raises(ValueError, match="with its start and goal off the obstacle cells"):
        generate_room(np.random.default_rng(0), 5, 9, goal=(3, 3))


def test_random_goal_per_trial():
    cfg = PaperConfig(goal_placement="random")
    goals = [prepare_trial(cfg, seed=0, trial=t, with_skills=False).room.goal for t in range(8)]
    assert len(set(goals)) > 1 and (1, 1) not in goals
    again = [prepare_trial(cfg, seed=0, trial=t, with_skills=False).room.goal for t in range(8)]
    assert goals == again
    for t in range(8):
        room = prepare_trial(cfg, seed=0, trial=t, with_skills=False).room
        assert room.shortest_path_length() > 0
    # the obstacles are those of the fixed goal: the goal is drawn after them
    fixed = prepare_trial(PaperConfig(), seed=0, trial=2, with_skills=False).room
    rand = prepare_trial(cfg, seed=0, trial=2, with_skills=False).room
    assert np.array_equal(fixed.obstacles, rand.obstacles)


@pytest.mark.parametrize(
    "changes",
    [{"goal_x": 8, "goal_y": 8, "start_x": 15, "start_y": 1}, {"goal_placement": "random"}],
)
@pytest.mark.parametrize("method", ["q_learning", "options", "proposed"])
def test_every_kernel_runs_with_a_moved_start_and_goal(changes, method):
    cfg = PaperConfig(episodes=20, **changes)
    trial = prepare_trial(cfg, seed=1, trial=0)
    out = run_experiment(method, cfg, trial, seed=1, experiment=0)
    room = trial.room
    if "goal_x" in changes:
        assert room.start == (15, 1) and room.goal == (8, 8)
    # an episode that ends before the step limit ended at the goal: at least the BFS length
    done = out["steps"] < cfg.max_steps
    assert (out["steps"][done] >= room.shortest_path_length()).all()
    assert out["visits"].sum() == out["steps"].sum()
    assert out["visits"][room.goal_state].sum() == 0  # the episode ends on entering the goal
