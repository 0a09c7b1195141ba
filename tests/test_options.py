"""skillpaper.engine.options: the options built from the acquisition policies (Fig. 8, SPEC
§5), one intra-option update and one interruption by hand, the two termination rules, and
``option_interruption`` (SPEC §10): False runs every option to its termination."""

from __future__ import annotations

import numpy as np
import pytest

from skillpaper import (
    DOWN,
    LEFT,
    RIGHT,
    UP,
    PaperConfig,
    Room,
    prepare_trial,
)
from skillpaper.engine.options import _options_experiment
from skillpaper.engine.protocol import run_experiment
from skillpaper.engine.records import (
    TERM_AREA_EXIT,
    TERM_AREA_OR_GOAL,
    EpisodeLog,
    Grid,
    OptionTable,
    Schedule,
    new_control,
)

#: The paper's schedule, changed by field name in each test.
PAPER = PaperConfig()


SCHEDULE = Schedule.from_config(PAPER)


# --- the options kernel: one intra-option update, one interruption -------------------------
def run_options(room, opt_action, area, local_goal, termination, rng, *, episodes=1,
                max_steps=3, tau0=1e-6, alpha=0.2, gamma=0.95):  # fmt: skip
    grid = Grid.from_room(room, PAPER)
    schedule = SCHEDULE._replace(
        episodes=episodes, max_steps=max_steps, alpha=alpha, gamma=gamma, tau0=tau0
    )
    options = OptionTable(action=opt_action, area=area, local_goal=local_goal,
                          termination=termination)  # fmt: skip
    log = EpisodeLog.allocate(episodes, room.blocked.size)
    out = log._asdict()
    out["Q"] = _options_experiment(grid, schedule, options, rng, log, new_control())
    out["option_steps"] = out["executions"]
    return out


def seed_whose_first_draw_is(index, n):
    """A seed whose first uniform picks ``index`` among ``n`` equal soft-max values."""
    for seed in range(10_000):
        if int(np.random.default_rng(seed).random() * n) == index:
            return seed
    raise AssertionError("no seed found")  # pragma: no cover


def test_one_intra_option_update_and_one_interruption():
    """3 x 3 empty room, one area, two options. Option 0: RIGHT at (1,1), DOWN at (2,1);
    option 1: UP at (1,1), DOWN at (2,1).

    Step 1: option 0 is drawn at (1,1) and moves RIGHT to (2,1); intra-option learning
    updates the primitive RIGHT and option 0 (consistent), not option 1 (UP):
    Q = 0.2 * (-0.1 + 0.95 * 0) = -0.02.
    Step 2: option 0 continues (Q((2,1), o0) = 0 = max), bumps DOWN into the wall; both options
    take DOWN there, so DOWN, o0 and o1 at (2,1) become 0.2 * (-1.1 + 0.95 * 0) = -0.22.
    Step 3: Q((2,1), o0) = -0.22 < max = 0: the option is interrupted and soft-max draws
    again among the three zero-valued primitives, so there is no second bump."""
    room = Room(size=3, obstacles=np.zeros((0, 2)))
    w = room.width
    s0, s1 = room.state(1, 1), room.state(2, 1)
    interior = room.blocked == 0
    opt_action = np.full((w * w, 2), -1, dtype=np.int64)  # [state, option], as the kernel takes
    opt_action[interior] = LEFT
    opt_action[s0, 0], opt_action[s1, 0] = RIGHT, DOWN
    opt_action[s0, 1], opt_action[s1, 1] = UP, DOWN
    area = np.where(interior, 0, -1).astype(np.int64)
    local_goal = np.zeros(w * w, dtype=np.uint8)
    seed = seed_whose_first_draw_is(4, 6)  # choices: 4 primitives, then o0, o1
    out = run_options(room, opt_action, area, local_goal, TERM_AREA_OR_GOAL,
                      np.random.default_rng(seed))  # fmt: skip
    replay = np.random.default_rng(seed)
    replay.random()
    third = [UP, RIGHT, LEFT][int(replay.random() * 3)]  # uniform among the zero-valued
    assert out["steps"][0] == 3 and out["collisions"][0] == 1
    assert out["option_steps"][0] == 2  # steps 1-2 inside option 0, step 3 a primitive
    assert out["returns"][0] == pytest.approx(-1.3)
    Q = np.zeros((w * w, 6))
    Q[s0, RIGHT] = Q[s0, 4] = 0.2 * -0.1  # intra-option: primitive and consistent option
    Q[s1, DOWN] = Q[s1, 4] = Q[s1, 5] = 0.2 * -1.1
    Q[s1, third] = 0.2 * (-0.1 + 0.95 * 0.0)
    np.testing.assert_allclose(out["Q"], Q, atol=1e-15)


def test_option_terminates_on_leaving_its_area_or_at_its_local_goal():
    """SPEC §5: an option stops on leaving its area, or on reaching the area's local goal
    (``area_or_goal``; ``area_exit`` runs through it). One option: RIGHT at (1,1), DOWN
    elsewhere. It is drawn at (1,1) and moves to (2,1); if it goes on, step 2 bumps DOWN
    inside the option; if it stops, step 2 is a fresh draw, here a primitive."""
    room = Room(size=3, obstacles=np.zeros((0, 2)))
    w = room.width
    s0, s1 = room.state(1, 1), room.state(2, 1)
    interior = room.blocked == 0
    opt_action = np.full((w * w, 1), -1, dtype=np.int64)
    opt_action[interior] = DOWN
    opt_action[s0, 0] = RIGHT
    seed = next(
        sd
        for sd in range(10_000)
        if int(np.random.default_rng(sd).random() * 5) == 4
        and int(np.random.default_rng(sd).random(2)[1] * 5) < 4
    )
    cases = [  # (area of (2,1), (2,1) is a local goal, termination, option steps)
        (0, False, TERM_AREA_OR_GOAL, 2),
        (1, False, TERM_AREA_OR_GOAL, 1),
        (0, True, TERM_AREA_OR_GOAL, 1),
        (0, True, TERM_AREA_EXIT, 2),
        (1, False, TERM_AREA_EXIT, 1),
    ]
    for area_s1, goal_s1, termination, expected in cases:
        area = np.where(interior, 0, -1).astype(np.int64)
        area[s1] = area_s1
        local_goal = np.zeros(w * w, dtype=np.uint8)
        local_goal[s1] = goal_s1
        out = run_options(room, opt_action, area, local_goal, termination,
                          np.random.default_rng(seed), max_steps=2, tau0=0.2)  # fmt: skip
        assert out["option_steps"][0] == expected, (area_s1, goal_s1, termination)
        # intra-option update of step 1 (U = 0 either way: (2,1) is fresh)
        assert out["Q"][s0, RIGHT] == pytest.approx(-0.02) and out["Q"][s0, 4] == pytest.approx(
            -0.02
        )
        if expected == 2:
            assert out["collisions"][0] == 1  # the option's DOWN at (2,1)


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


SEED = 0


def test_options_are_built_from_the_acquisition_policies(paper_config, paper_trial):
    """Fig. 8 / SPEC §5: nine 5 x 5 areas, each with all five acquisition policies."""
    opts, room = paper_trial.options, paper_trial.room
    assert opts.n_policies == 5 and opts.n_options == 45
    assert [
        s.policy is t.policy
        for s, t in zip(paper_trial.option_sources, paper_trial.skills, strict=True)
    ] == [True] * 5
    assert opts.local_goal.sum() == 9
    for x in range(1, 16):
        for y in range(1, 16):
            s = room.state(x, y)
            i, j = (x - 1) // 5, (y - 1) // 5
            lx, ly = x - 5 * i, y - 5 * j
            assert opts.area[s] == 3 * j + i
            assert opts.local_goal[s] == (lx == 5 and ly == 5)
            for k, src in enumerate(paper_trial.option_sources):
                assert opts.action[k, s] == src.policy[src.room.state(lx, ly)]
                assert opts.by_state[s, k] == opts.action[k, s]
    walls = np.flatnonzero(room.blocked)
    walls = walls[[room.cell(w)[0] in (0, 16) or room.cell(w)[1] in (0, 16) for w in walls]]
    assert np.all(opts.area[walls] == -1) and np.all(opts.action[:, walls] == -1)
    separate = prepare_trial(paper_config.replace(options_share_rooms=False), SEED, 0)
    assert not any(
        np.array_equal(a.policy, b.policy)
        for a, b in zip(separate.option_sources, separate.skills, strict=True)
    )
