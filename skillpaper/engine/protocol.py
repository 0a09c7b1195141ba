"""The experimental protocol of Sec. IV-B (SPEC §8): trials, experiments, seeds and results.

A *trial* draws a test-room layout, the skills and the options (Sec. IV-B: "obstacle, skill,
and option settings are initialized for every trial"). An *experiment* is one learning run of
``config.episodes`` episodes in that trial; experiments differ only in their learning random
streams. The paper uses 30 trials x 10 experiments x 300 episodes.

Randomness (SPEC §8 [choice]): one master ``seed``; every stream is
``SeedSequence(seed, spawn_key=key)`` with a key naming what it is for, so a stream depends
only on (seed, trial, experiment, purpose) — never on the number of trials, the methods
asked for or the number of workers. The three methods see the same layouts, acquisition
rooms and learning streams (common random numbers).
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable
from concurrent.futures import FIRST_EXCEPTION, ThreadPoolExecutor, wait
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np

from skillpaper.config import PaperConfig

from .environment import Room, four_rooms, generate_room
from .hallway_learner import hallway_options_experiment
from .hallway_options import four_rooms_hallway_options
from .macro_actions import _macro_actions_experiment
from .options import Options, _options_experiment, build_options
from .proposed import DIAGNOSTICS, _proposed_experiment, _proposed_recorded
from .q_learning import _q_learning_experiment
from .records import (
    DTYPES,
    EPISODES_DONE,
    METRICS,
    STOP,
    VISIT_DTYPES,
    EpisodeLog,
    Grid,
    MacroRule,
    Schedule,
    SkillRule,
    SkillTable,
    new_control,
)
from .skills import Skill, acquire_skill, random_skill

__all__ = [
    "METHODS",
    "LEARNERS",
    "Trial",
    "prepare_trial",
    "run_experiment",
    "check_run",
    "run_experiments",
    "ProtocolRun",
    "stream",
]

#: The three learners, in the order of every results array.
METHODS = ("q_learning", "options", "proposed")

#: Every learner :func:`run_experiment` runs: the paper's three and, beyond the paper, the
#: skills as macro-actions (SMDP Q-learning, SPEC §10). Runs default to :data:`METHODS`.
LEARNERS = (*METHODS, "macro_actions")

# Purposes in the spawn key of a stream.
_LAYOUT, _ACQUISITION, _OPTION_ACQUISITION, _SKILL_VARIANT, _LEARNING = range(5)
_ACTION_STREAM, _SKILL_STREAM = 0, 1


def stream(seed: int, *key: int) -> np.random.Generator:
    """The generator for spawn key ``key`` under master ``seed`` (PCG64)."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=key)))


def _check_index(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
        raise ValueError(f"{name}={value!r} must be a non-negative integer")
    return int(value)


def _check_seed(seed) -> int:
    return _check_index("seed", seed)


@dataclass(frozen=True, eq=False)
class Trial:
    """What one trial draws: the test room, the skills and the options (Sec. IV-B).

    Attributes
        index: trial number.
        room: the test room (start (1,1), goal (15,15)).
        skills: the skills of the proposed method (empty if not needed).
        option_sources: the acquisitions whose greedy policies make the options.
        options: the 45 options in kernel form (None if not needed).
    """

    index: int
    room: Room
    skills: tuple[Skill, ...] = ()
    option_sources: tuple[Skill, ...] = ()
    options: Options | None = None

    @cached_property
    def skill_table(self) -> SkillTable:
        """The skills in kernel form (:class:`~skillpaper.engine.records.SkillTable`), built
        once."""
        return SkillTable.from_skills(self.skills)

    @property
    def shortest_path(self) -> int:
        """Moves on a shortest path from start to goal in the test room (BFS)."""
        return self.room.shortest_path_length()


def prepare_trial(
    config: PaperConfig,
    seed: int,
    trial: int,
    with_skills: bool = True,
    between_acquisitions: Callable[[], None] | None = None,
) -> Trial:
    """Draw trial ``trial``: the test room, then (if ``with_skills``) skills and options.

    ``between_acquisitions()``, if given, is called after every skill acquisition (for
    progress; it may raise to stop); it does not change what is drawn."""
    tick = between_acquisitions or (lambda: None)

    def acquire(rng, goal=None, for_options=True):
        skill = acquire_skill(rng, config, goal=goal, for_options=for_options)
        tick()
        return skill

    seed = _check_seed(seed)
    trial = _check_index("trial", trial)
    if config.layout == "four_rooms":  # a fixed map: the layout stream is not drawn
        room = four_rooms(config.start, config.goal, config.sensor_range)
    else:
        room = generate_room(
            stream(seed, trial, _LAYOUT), config.room_size, config.n_obstacles,
            config.sensor_range, goal=config.goal, start=config.start,
            random_goal=config.goal_placement == "random",
        )  # fmt: skip
    if not with_skills or config.n_skills == 0:
        options = None
        if with_skills:
            options = _area_options(room, [], config)
        return Trial(trial, room, options=options)
    acq = stream(seed, trial, _ACQUISITION)
    shared = config.options_share_rooms  # then the skills' policies are the options' too
    base = tuple(acquire(acq, for_options=shared) for _ in range(config.n_skills))
    if config.options_share_rooms:
        sources = base
    else:
        opt = stream(seed, trial, _OPTION_ACQUISITION)
        sources = tuple(acquire(opt) for _ in range(config.n_skills))
    variant = stream(seed, trial, _SKILL_VARIANT)
    if config.skill_source == "acquired":
        skills = base
    elif config.skill_source == "random":
        skills = tuple(random_skill(variant, sk) for sk in base)
    else:  # "other_goal": acquired for the goal (size, 1) of the acquisition room
        goal = (config.skill_room_size, 1)
        skills = tuple(acquire(variant, goal, for_options=False) for _ in base)
    options = _area_options(room, [sk.policy for sk in sources], config)
    return Trial(trial, room, skills, sources, options)


def _area_options(room, policies, config):
    """The options of Fig. 8 (areas of the acquisition room's size); None in the four-rooms
    layout, whose rooms are not cut into such areas."""
    if config.layout == "four_rooms":
        return None
    return build_options(room, policies, config.skill_room_size, config.option_termination)


def _check_method(method: str) -> None:
    if method not in LEARNERS:
        raise ValueError(f"method {method!r} is not one of the methods {LEARNERS}")


def _checked_control(control: np.ndarray | None) -> np.ndarray:
    """``control``, or a fresh one if None; a clear error if it is not a kernel's control
    array."""
    if control is None:
        return new_control()
    if not (
        isinstance(control, np.ndarray)
        and control.dtype == np.int64
        and control.shape == (2,)
        and control.flags.c_contiguous
    ):
        raise ValueError("control must be a contiguous int64 array of shape (2,) (new_control())")
    return control


def run_experiment(
    method: str,
    config: PaperConfig,
    trial: Trial,
    seed: int,
    experiment: int,
    control: np.ndarray | None = None,
    diagnostics: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """One experiment (``config.episodes`` episodes) of ``method`` in ``trial``.

    Returns per-episode arrays ``steps``, ``returns``, ``collisions``, ``intrinsic`` (mean
    r_int per skill execution; NaN where there is none or for other methods) and
    ``executions`` (skill executions for ``"proposed"``, steps inside options for
    ``"options"``, steps inside macro-actions for ``"macro_actions"``, 0 for
    ``"q_learning"``), ``visits`` (int64 ``[state, action]``: how often
    each primitive action was taken in each state over the experiment), ``first_tried``
    (int32 ``[state, action]``: the episode, 1-based, in which it was first taken there; 0
    if never), plus the learned ``Q`` (and ``Q_skill`` for ``"proposed"``).

    ``control`` (default: a fresh zero array) is the kernel's ``int64[2]`` control array,
    see :mod:`skillpaper.engine.records`: a non-zero ``control[0]`` stops the experiment
    before its next episode (the arrays keep their initial values from there on),
    ``control[1]`` counts the episodes completed.

    ``diagnostics`` (``"proposed"`` only; default None: nothing recorded) is a uint8 mask
    over the room's flat states: the run then also returns ``diagnostics``, float64
    ``[episode, len(DIAGNOSTICS)]``, the per-episode sums of
    :data:`skillpaper.engine.proposed.DIAGNOSTICS` with the mask as their region (the same
    run: every other array is unchanged).
    """
    _check_method(method)
    if diagnostics is not None and method != "proposed":
        raise ValueError(f"diagnostics are recorded by the proposed method only, not {method!r}")
    seed = _check_seed(seed)
    experiment = _check_index("experiment", experiment)
    room = trial.room
    log = EpisodeLog.allocate(config.episodes, room.blocked.size)
    grid = Grid.from_room(room, config)
    schedule = Schedule.from_config(config)
    control = _checked_control(control)
    rng_action = stream(seed, trial.index, _LEARNING, experiment, _ACTION_STREAM)
    out = log._asdict()
    if method == "q_learning":
        out["Q"] = _q_learning_experiment(grid, schedule, rng_action, log, control)
    elif method == "options" and config.layout == "four_rooms":  # the hallway options
        out["Q"] = hallway_options_experiment(
            grid, schedule, four_rooms_hallway_options(config.action_success, config.gamma),
            config.option_interruption, rng_action, log, control,
        )  # fmt: skip
    elif method == "options":
        if trial.options is None:
            raise ValueError(
                "this trial has no area options (prepared with with_skills=False, or the "
                "four_rooms layout, whose options are the hallway options of "
                "skillpaper.engine.hallway_options)"
            )
        out["Q"] = _options_experiment(
            grid,
            schedule,
            trial.options.table._replace(interruption=config.option_interruption),
            rng_action,
            log,
            control,
        )
    elif method == "macro_actions":
        if trial.skills:
            table = trial.skill_table
        else:  # no skills: SMDP Q-learning over the primitives, i.e. Q-learning
            table = SkillTable(np.zeros((0, 1), np.int64), np.zeros(0, np.int64), np.zeros(0))
        rule = MacroRule.from_config(config)
        out["Q"] = _macro_actions_experiment(grid, schedule, table, rule, rng_action, log, control)
    else:
        if not trial.skills:
            raise ValueError("the proposed method needs skills: n_skills must be >= 1")
        rule = SkillRule.from_config(config)
        rng_skill = stream(seed, trial.index, _LEARNING, experiment, _SKILL_STREAM)
        if diagnostics is None:
            out["Q"], out["Q_skill"] = _proposed_experiment(
                grid, schedule, rule, trial.skill_table, rng_action, rng_skill, log, control
            )
        else:
            region = np.ascontiguousarray(diagnostics, dtype=np.uint8)
            if region.shape != room.blocked.shape:
                raise ValueError(
                    f"diagnostics must be a mask of shape {room.blocked.shape} (one entry a "
                    f"flat state), got {np.shape(diagnostics)}"
                )
            diag = np.zeros((config.episodes, len(DIAGNOSTICS)))
            out["Q"], out["Q_skill"] = _proposed_recorded(
                grid, schedule, rule, trial.skill_table, rng_action, rng_skill, log, control,
                diag, region,
            )  # fmt: skip
            out["diagnostics"] = diag
    return out


def _check_count(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ValueError(f"{name}={value!r} must be an integer >= 1")
    return int(value)


def check_run(config, methods, trials, experiments, seed, workers):
    """Validate the arguments of a protocol run (see :func:`run_protocol`); returns them
    normalised: ``(config, methods, trials, experiments, seed, workers)``."""
    config = PaperConfig() if config is None else config
    if not isinstance(config, PaperConfig):
        raise ValueError(f"config must be a PaperConfig, got {type(config).__name__}")
    methods = tuple(methods)
    if not methods:
        raise ValueError(f"methods must name at least one of {LEARNERS}")
    for m in methods:
        _check_method(m)
    if len(set(methods)) != len(methods):
        raise ValueError(f"methods {methods} repeat a method")
    if "proposed" in methods and config.n_skills == 0:
        raise ValueError("the proposed method needs skills: n_skills must be >= 1")
    trials = _check_count("trials", trials)
    experiments = _check_count("experiments", experiments)
    seed = _check_seed(seed)
    if workers is None:
        workers = os.cpu_count() or 1
    workers = _check_count("workers", workers)
    return config, methods, trials, experiments, seed, workers


def _needs_skills(methods) -> bool:
    return any(m != "q_learning" for m in methods)


def prepare_trials(config, methods, trials, seed, pool):
    """Trials ``0..trials-1`` drawn on ``pool`` (skills and options only if ``methods``
    need them), yielded in order."""
    with_skills = _needs_skills(methods)
    return pool.map(lambda t: prepare_trial(config, seed, t, with_skills), range(trials))


class _TrialsOnDemand:
    """Trials prepared in the workers: the first worker that needs trial t draws it (one
    lock a trial, so it is drawn once) while the other workers go on with their kernels.
    A trial depends only on (config, seed, t), so who draws it does not change a bit."""

    def __init__(self, config, seed, trials, with_skills, between_acquisitions=None):
        self._args = (config, seed, with_skills)
        self._hook = between_acquisitions
        self._locks = [threading.Lock() for _ in range(trials)]
        self.trials: list[Trial | None] = [None] * trials

    def get(self, t: int) -> tuple[Trial, bool]:
        """Trial ``t`` and whether this call drew it."""
        trial = self.trials[t]
        if trial is not None:
            return trial, False
        with self._locks[t]:
            if self.trials[t] is not None:
                return self.trials[t], False
            config, seed, with_skills = self._args
            self.trials[t] = prepare_trial(config, seed, t, with_skills, self._hook)
            return self.trials[t], True


class ProtocolRun(NamedTuple):
    """What the engine returns for a protocol run: the metric arrays
    ``[method, trial, experiment, episode]`` (:data:`~skillpaper.engine.records.METRICS`),
    every experiment's ``visits`` and ``first_tried`` tables
    (:class:`~skillpaper.engine.records.EpisodeLog`;
    ``[method, trial, experiment, state, action]``, dtypes
    :data:`~skillpaper.engine.records.VISIT_DTYPES`) and the trials it drew, in order.
    :func:`skillpaper.runs.protocol.run_protocol` assembles them into a
    :class:`~skillpaper.runs.results.Results` with the run's provenance."""

    arrays: dict
    tables: dict
    trials: list
    seconds: float


def run_experiments(
    config: PaperConfig,
    methods: tuple[str, ...],
    trials: int,
    experiments: int,
    seed: int,
    workers: int,
    report: Callable[[int, int], None] | None = None,
) -> ProtocolRun:
    """The ``trials`` x ``experiments`` learning runs of each method of Sec. IV-B, on
    ``workers`` threads (the kernels release the GIL); the arguments as
    :func:`check_run` returns them. ``report(done, total)`` is called about ten times a
    second while the kernels run, counted in skill acquisitions, trials drawn and episodes.

    A ``KeyboardInterrupt`` (Ctrl-C; SIGTERM in the command line) stops the run within
    about one episode: the kernels' stop flag is set, queued experiments do not start and
    a trial being drawn stops before its next acquisition; then it propagates."""
    shape = (len(methods), trials, experiments, config.episodes)
    arrays = {name: np.zeros(shape, dtype=DTYPES[name]) for name in METRICS}
    arrays["intrinsic"].fill(np.nan)
    n_states = (config.room_size + 2) ** 2  # every layout's rooms are (size + 2)^2 cells
    table_shape = (*shape[:3], n_states, 4)
    tables = {name: np.zeros(table_shape, dtype=dt) for name, dt in VISIT_DTYPES.items()}
    tasks = [
        (mi, t, x) for t in range(trials) for x in range(experiments) for mi in range(len(methods))
    ]
    with_skills = _needs_skills(methods)
    # progress units: one per acquisition, one per trial drawn, one per episode
    per_trial = 1 + (_acquisitions(config) if with_skills else 0)
    total = trials * per_trial + len(tasks) * config.episodes
    started = time.perf_counter()

    stop = threading.Event()
    acquired = [0]  # acquisitions so far
    count_lock = threading.Lock()

    def between_acquisitions():
        if stop.is_set():
            raise _Stopped
        with count_lock:
            acquired[0] += 1

    on_demand = _TrialsOnDemand(config, seed, trials, with_skills, between_acquisitions)
    # one control row per experiment (see skillpaper.engine.records): column 0 stops the
    # kernels, column 1 counts their episodes
    controls = new_control(len(tasks))

    def experiment_task(i):
        if stop.is_set():
            return
        mi, t, x = tasks[i]
        try:
            trial, _ = on_demand.get(t)
        except _Stopped:
            return
        out = run_experiment(methods[mi], config, trial, seed, x, controls[i])
        for name in METRICS:
            arrays[name][mi, t, x] = out[name]
        for name in VISIT_DTYPES:
            tables[name][mi, t, x] = out[name]

    def units() -> int:
        drawn = sum(tr is not None for tr in on_demand.trials)
        return acquired[0] + drawn + int(controls[:, EPISODES_DONE].sum())

    pool = ThreadPoolExecutor(max_workers=workers)
    try:
        pending = {pool.submit(experiment_task, i) for i in range(len(tasks))}
        while pending:
            # wake up to report progress; a Ctrl-C (or SIGTERM) arrives here, in the main
            # thread, within this timeout
            finished, pending = wait(pending, timeout=0.1, return_when=FIRST_EXCEPTION)
            for fut in finished:
                fut.result()  # an error in a task stops the run
            if report is not None:
                report(units(), total)
    except BaseException:
        # stop: queued tasks do not start, running kernels return within one episode, a
        # trial being drawn stops before its next acquisition
        stop.set()
        controls[:, STOP] = 1
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    finally:
        pool.shutdown(wait=True)
    return ProtocolRun(arrays, tables, on_demand.trials, time.perf_counter() - started)


class _Stopped(Exception):
    """Raised between acquisitions when a run is being stopped."""


def _acquisitions(config: PaperConfig) -> int:
    """Skill acquisitions of one trial (:func:`prepare_trial`)."""
    if config.n_skills == 0:
        return 0
    rounds = 1 + (not config.options_share_rooms) + (config.skill_source == "other_goal")
    return rounds * config.n_skills
