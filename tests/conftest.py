"""Shared fixtures: a hand-drawn room, the paper's configuration and one prepared trial;
:func:`fake_results`, the one factory of hand-made :class:`Results`, and :func:`fake_sweep`
of hand-made sweeps (import them, ``from conftest import fake_results``); and ``--shuffle SEED``, which runs the tests in a shuffled order (the same on every xdist
worker), to find a test that depends on another's order or leftovers.

The hand-drawn 5 x 5 room (``X`` obstacle, ``S`` start (1, 1), ``G`` goal (5, 5); x to the
right, y up, SPEC §1)::

    y=5  . . . . G
    y=4  . . X . .
    y=3  . . . X .
    y=2  . X . . .
    y=1  S . . . .
         1 2 3 4 5
"""

from __future__ import annotations

import random
import signal

import numpy as np
import pandas as pd
import pytest

from skillpaper import PaperConfig, Room, prepare_trial
from skillpaper.engine.protocol import METHODS
from skillpaper.engine.softmax import softmax_probabilities
from skillpaper.runs.results import Results

DRAWN_OBSTACLES = ((2, 2), (4, 3), (3, 4))


def softmax_choice(values, tau, u):
    """The index soft-max picks for uniform ``u``: the first whose cumulative probability
    exceeds u (inverse-CDF draw, one uniform per choice as in the kernels, Sec. IV-A)."""
    p = softmax_probabilities(values, tau)
    return int(min(np.searchsorted(np.cumsum(p), u, side="right"), len(p) - 1))


def fake_results(
    steps,
    methods=METHODS,
    *,
    intrinsic=None,
    shortest_path=None,
    skill_lengths=None,
    skill_M=None,
    collisions=None,
    executions=None,
    config: PaperConfig | None = None,
    seed: int = 0,
    meta: dict | None = None,
    visits=None,
    first_tried=None,
) -> Results:
    """Results from hand-made ``steps[method, trial, experiment, episode]``, the other arrays
    derived so that a well-formed ``steps`` gives a result
    :func:`skillpaper.runs.validate.check_results` accepts: ``config`` (default the paper's)
    with ``episodes`` set to the last axis, no collisions, one execution per episode,
    ``returns`` the sum of the rewards (the goal reached whenever ``steps < max_steps``),
    ``intrinsic`` NaN, ``shortest_path`` 10 and, unless every method is Q-learning,
    ``config.n_skills`` skills of the skill length 2 (n - 1) with M = 1 (else no skills), and
    visit tables that put every step of a trial on one state-action pair (the start cell,
    "up"), first tried in episode 1 of each experiment that took a step."""
    steps = np.asarray(steps, dtype=np.int32)
    m, t, x, e = steps.shape
    if len(methods) != m:
        raise ValueError(f"steps has {m} methods, methods names {len(methods)}")
    config = (config or PaperConfig()).replace(episodes=e)
    collisions = np.zeros_like(steps) if collisions is None else np.asarray(collisions, np.int32)
    goal = (steps < config.max_steps).astype(np.float64)
    if config.reward_rule == "additive":
        returns = config.step_reward * steps + config.collision_reward * collisions
    else:
        returns = config.step_reward * (steps - collisions - goal)
        returns = returns + config.collision_reward * collisions
    returns = returns + config.goal_reward * goal
    n_sk = config.n_skills if any(mt != "q_learning" for mt in methods) else 0
    if skill_lengths is None:
        skill_lengths = np.full((t, n_sk), 2 * (config.skill_room_size - 1))
    skill_lengths = np.asarray(skill_lengths, dtype=np.int32)
    if skill_M is None:
        skill_M = np.ones(skill_lengths.shape)
    n_states = (config.room_size + 2) ** 2
    start = config.start[1] * (config.room_size + 2) + config.start[0]
    if visits is None:
        visits = np.zeros((m, t, n_states, 4), dtype=np.int64)
        visits[:, :, start, 0] = steps.sum(axis=(2, 3))
    if first_tried is None:
        first_tried = np.zeros((m, t, x, n_states, 4), dtype=np.int32)
        first_tried[:, :, :, start, 0] = (steps.sum(axis=3) > 0).astype(np.int32)
    return Results(
        config=config,
        methods=tuple(methods),
        seed=seed,
        visits=np.asarray(visits, dtype=np.int64),
        first_tried=np.asarray(first_tried, dtype=np.int32),
        steps=steps,
        returns=np.asarray(returns, dtype=np.float64),
        collisions=collisions,
        intrinsic=(
            np.full(steps.shape, np.nan) if intrinsic is None else np.asarray(intrinsic, float)
        ),
        executions=(
            np.ones_like(steps) if executions is None else np.asarray(executions, np.int32)
        ),
        shortest_path=np.asarray(
            np.full(t, 10) if shortest_path is None else shortest_path, dtype=np.int32
        ),
        skill_lengths=skill_lengths,
        skill_M=np.asarray(skill_M, dtype=np.float64),
        meta={} if meta is None else dict(meta),
    )


#: Per-trial noise of :func:`fake_sweep`, shared by its variants (common random numbers).
SWEEP_WOBBLE = np.array([0, 3, 1, 4, 2, 5])


def fake_sweep(levels_by_variant, field: str = "beta", values=None, episodes: int = 5):
    """A :class:`~skillpaper.runs.sweep.SweepResult` of hand-made runs (:func:`fake_results`,
    three methods, six trials, one experiment, ``episodes`` episodes): in variant v, method i's
    trial j takes ``levels_by_variant[v][i] + (i + 1) * SWEEP_WOBBLE[j]`` steps in every
    episode; variant v sets ``field`` to ``values[v]`` (default 0.5, 1.5, ...)."""
    import pandas as pd

    from skillpaper.runs.sweep import SweepResult, _trial_frame, variant_label

    values = values or [0.5 + v for v in range(len(levels_by_variant))]
    results, frames, variants = [], [], []
    for v, levels in enumerate(levels_by_variant):
        per = np.array([lv + (i + 1) * SWEEP_WOBBLE for i, lv in enumerate(levels)])
        res = fake_results(np.broadcast_to(per[:, :, None, None], (*per.shape, 1, episodes)))
        results.append(res)
        variants.append({field: values[v]})
        frames.append(_trial_frame(res, v, variant_label(variants[-1]), {field: values[v]}))
    frame = pd.concat(frames, ignore_index=True)
    frame["method"] = pd.Categorical(frame["method"], categories=list(results[0].methods))
    return SweepResult(variants, [variant_label(v) for v in variants], [field], results, frame)


def pytest_addoption(parser):
    parser.addoption(
        "--shuffle",
        metavar="SEED",
        default=None,
        help="run the tests in an order shuffled by SEED (the same on every xdist worker), "
        "to find a test that depends on another's order or leftovers",
    )


def pytest_configure(config):
    # registered here too, so that a run without xdist (-p no:xdist, JOBS=1) knows the mark
    config.addinivalue_line("markers", "xdist_group(name): tests xdist runs on one worker")


def pytest_collection_modifyitems(config, items):
    seed = config.getoption("--shuffle")
    if seed is not None:
        random.Random(seed).shuffle(items)
    for item in items:
        _group_by_module_fixture(item)


def _group_by_module_fixture(item) -> None:
    """Put a test that uses a module-scoped fixture in the xdist group of that fixture's
    module: under ``--dist loadgroup`` (``make test``) every test of the group runs on one
    worker, so the fixture is computed once per session instead of once per worker (a
    module fixture of reproduce's complete outputs takes tens of CPU seconds). Tests without
    such a fixture are spread over the workers as before; the order does not change."""
    info = getattr(item, "_fixtureinfo", None)
    if info is None:
        return
    for name in info.names_closure:
        for fixturedef in info.name2fixturedefs.get(name, ()):
            if fixturedef.scope == "module":
                item.add_marker(pytest.mark.xdist_group(f"module-fixture:{item.module.__name__}"))
                return


@pytest.fixture(autouse=True, scope="session")
def sigint_delivered():
    """SIGINT raises KeyboardInterrupt in the tests and in the commands they start, however
    the test run was started. A background job of a non-interactive shell (``make test &``,
    a CI runner) inherits SIGINT ignored, and Python then installs no handler: the tests of
    Ctrl-C and of signals held during a cache write would test nothing. Restored at the end."""
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        yield
        return
    signal.signal(signal.SIGINT, signal.default_int_handler)  # children start with SIG_DFL
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)


@pytest.fixture
def drawn_room() -> Room:
    """The hand-drawn 5 x 5 room of this module's docstring (sensor range 2, Sec. IV-A)."""
    return Room(size=5, obstacles=np.array(DRAWN_OBSTACLES), sensor_range=2)


@pytest.fixture(scope="session")
def paper_config() -> PaperConfig:
    """The paper's settings (Sec. IV-A), every [choice] at its SPEC default."""
    return PaperConfig()


@pytest.fixture(scope="session")
def paper_trial(paper_config):
    """Trial 0 of master seed 0 at the paper's settings: test room, five skills, 45 options."""
    return prepare_trial(paper_config, seed=0, trial=0)


# --- hand-made Results for the verdict rules: every method flat at a level per trial ---------
#: The episodes and trials of :func:`make_results` (the paper's 300 episodes, eight trials).
EPISODES = 300
TRIALS = 8


def make_results(levels, intrinsic=None, skill_lengths=None, episodes=EPISODES) -> Results:
    """Results in which method i, trial j takes ``levels[i][j]`` steps in every episode and
    the proposed method's r_int per episode of trial j is ``intrinsic[j]``."""
    levels = np.asarray(levels, dtype=np.int32)
    m, t = levels.shape
    steps = np.broadcast_to(levels[:, :, None, None], (m, t, 1, episodes))
    intr = np.full(steps.shape, np.nan)
    if intrinsic is not None:
        intr[METHODS.index("proposed"), :, 0, :] = intrinsic
    return fake_results(
        steps, intrinsic=intr, skill_lengths=skill_lengths, shortest_path=np.full(t, 28)
    )


def ramp(plateau: float, episodes: int = EPISODES, trials: int = TRIALS) -> np.ndarray:
    """r_int rising linearly by about 0.5 until episode ``plateau``, flat after; a small
    per-trial offset and rise keep the paired tests defined."""
    e = np.arange(episodes)
    j = np.arange(trials)[:, None]
    return 1.0 + 0.01 * j + 0.5 * (1 + 0.05 * j) * np.minimum(e, plateau) / plateau


def paper_order(noise: int = 0) -> np.ndarray:
    """Q-learning 130, options 80, proposed 35 steps (+ a per-trial wobble)."""
    wobble = noise * (np.arange(TRIALS) % 3)
    return np.array([130 + wobble, 80 + 2 * wobble, 35 + wobble])


def marks(card: pd.DataFrame) -> dict[str, str]:
    """The mark of each row of a scorecard, by the row's key."""
    return dict(zip(card["key"], card["mark"], strict=True))


def hand_M(readings, split):
    """Eqs. (1)-(3) written out, apart from the engine: the halves' means, their biased
    covariances (1/k), and the solve."""
    a, b = np.asarray(readings[:split]), np.asarray(readings[split:])
    mu_a, mu_b = a.mean(axis=0), b.mean(axis=0)
    S = (a - mu_a).T @ (a - mu_a) / len(a) + (b - mu_b).T @ (b - mu_b) / len(b)
    delta = mu_a - mu_b
    return float(np.sqrt(delta @ np.linalg.solve(S, delta)))


def synthetic_rooms_study(rng, level):
    """A made-up four-rooms study: each learner's steps around its level,
    ``{(goal, moves, method, skills): [trial, experiment, episode]}``."""
    from skillpaper.analysis import rooms_example as rx

    return {
        (g, p, m, k): level[m] + rng.normal(0, 0.5, (12, 2, 5))
        for g, p in rx.FOUR_ROOMS_CASES for m, k in rx.FOUR_ROOMS_LEARNERS
    }  # fmt: skip
